//! Allowed scenarios drawn from the schema, shared by the test files that sample the whole
//! parameter space (included by path): every numeric field at its minimum, its maximum, a random
//! point of its allowed range or of its slider's typical range, or switched off; every flag;
//! every strategy and profile; each PFC loop's coincidence points, base functions and set-point
//! handling.

use pfc_workbench::engine::control::pfc::{Coincidence, SetpointHandling};
use pfc_workbench::engine::control::strategy::{SpeedLoopTimeConstant, Strategy};
use pfc_workbench::engine::model::trajectory::Profile;
use pfc_workbench::engine::scenario::schema::{self, Entry, Scale};
use pfc_workbench::engine::scenario::{Scenario, presets};
use proptest::prelude::*;
use proptest::strategy::Strategy as Generator;

/// Where a numeric field is put.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Pick {
    /// Its allowed minimum.
    Min,
    /// Its allowed maximum.
    Max,
    /// A random point of its allowed range (over its decades for a log-scale field).
    Inside(f64),
    /// A random point of its slider's typical range.
    Typical(f64),
    /// Switched off, if it is optional (else a typical value).
    Off,
}

pub(crate) fn pick() -> impl Generator<Value = Pick> {
    prop_oneof![
        1 => Just(Pick::Min),
        1 => Just(Pick::Max),
        1 => (0.0..=1.0_f64).prop_map(Pick::Inside),
        8 => (0.0..=1.0_f64).prop_map(Pick::Typical),
        1 => Just(Pick::Off),
    ]
}

pub(crate) fn numeric_entries() -> Vec<Entry> {
    schema::entries()
        .into_iter()
        .filter(|e| e.range().is_some())
        .collect()
}

pub(crate) fn flag_entries() -> Vec<Entry> {
    let mut probe = Scenario::default();
    schema::entries()
        .into_iter()
        .filter(|e| e.set_flag(&mut probe, false))
        .collect()
}

pub(crate) fn between(lo: f64, hi: f64, u: f64, log: bool) -> f64 {
    if log && lo > 0.0 {
        lo * (hi / lo).powf(u)
    } else {
        lo + (hi - lo) * u
    }
}

/// Puts `entry` where `pick` says, within its limits in `s` (a bound on Te read from `s`).
pub(crate) fn place(entry: &Entry, pick: Pick, s: &mut Scenario) {
    let (Some((min, max)), Some(range), Some(slider)) =
        (entry.limits(s), entry.range(), entry.slider())
    else {
        return;
    };
    let log = slider.scale == Scale::Log;
    let typical = |u| between(slider.min_si.max(min), slider.max_si.min(max), u, log);
    let value = match pick {
        Pick::Min => min,
        Pick::Max => max,
        Pick::Inside(u) => between(min, max, u, log),
        Pick::Typical(u) => typical(u),
        Pick::Off if entry.switch_off(s) => return,
        Pick::Off => typical(0.5),
    };
    let gap = range.away_from_zero.unwrap_or(0.0);
    let value = if value.abs() < gap {
        gap.copysign(value)
    } else {
        value
    };
    assert!(entry.set_number(s, value), "{} is numeric", entry.path());
}

/// One PFC tuning's options: explicit points (else eq. 14), base functions, set-point degree.
pub(crate) type PfcOptions = (Option<Vec<u32>>, u8, Option<u8>);

pub(crate) fn point() -> impl Generator<Value = u32> {
    prop_oneof![
        Just(1_u32),
        Just(schema::MAX_POINT_SAMPLES),
        (0.0..=1.0_f64).prop_map(|u| f64::from(schema::MAX_POINT_SAMPLES).powf(u).round() as u32),
    ]
}

pub(crate) fn pfc_options() -> impl Generator<Value = PfcOptions> {
    (
        prop::option::weighted(
            0.4,
            prop::collection::vec(point(), 1..=5).prop_map(|mut p| {
                p.sort_unstable();
                p.dedup();
                p
            }),
        ),
        1..=3_u8,
        prop::option::of(0..=schema::MAX_SETPOINT_DEGREE),
    )
}

/// Everything one case varies.
#[derive(Clone, Debug)]
pub(crate) struct Case {
    /// The strategy the scenario selects.
    pub strategy: Strategy,
    /// The move's profile.
    pub profile: Profile,
    /// Where each numeric field goes, in schema order.
    pub picks: Vec<Pick>,
    /// Each PFC loop's options.
    pub pfc: Vec<PfcOptions>,
    /// Each flag, in schema order.
    pub flags: Vec<bool>,
    /// The cascade's speed-loop time constant from the design (else CLRT/3).
    pub tau_from_design: bool,
}

pub(crate) fn case() -> impl Generator<Value = Case> {
    (
        prop::sample::select(Strategy::ALL.to_vec()),
        prop::sample::select(Profile::ALL.to_vec()),
        prop::collection::vec(pick(), numeric_entries().len()),
        prop::collection::vec(pfc_options(), 4),
        prop::collection::vec(any::<bool>(), flag_entries().len()),
        any::<bool>(),
    )
        .prop_map(
            |(strategy, profile, picks, pfc, flags, tau_from_design)| Case {
                strategy,
                profile,
                picks,
                pfc,
                flags,
                tau_from_design,
            },
        )
}

/// The scenario of `case`: the default with every field where the case puts it.
pub(crate) fn scenario(case: &Case) -> Scenario {
    let mut s = presets::default_scenario();
    s.strategy = case.strategy;
    s.trajectory.profile = case.profile;
    // In table order, so that the sample time is placed before the rise times it bounds.
    for (entry, &pick) in numeric_entries().iter().zip(&case.picks) {
        place(entry, pick, &mut s);
    }
    for (entry, &on) in flag_entries().iter().zip(&case.flags) {
        entry.set_flag(&mut s, on);
    }
    s.tuning.cascaded.speed_loop_time_constant = if case.tau_from_design {
        SpeedLoopTimeConstant::FromDesign
    } else {
        SpeedLoopTimeConstant::ClrtOverThree
    };
    let te = s.simulation.sample_time_s;
    let loops = [
        &schema::TUNING_PFC,
        &schema::CASCADED_POSITION,
        &schema::CASCADED_SPEED,
        &schema::COMPOSITE_SPEED,
    ];
    for (l, (points, base, degree)) in loops.into_iter().zip(&case.pfc) {
        let t = (l.get_mut)(&mut s);
        t.coincidence = points
            .clone()
            .map_or(Coincidence::RuleOfThumb, Coincidence::Samples);
        let most = u8::try_from(t.points(te).len().min(3)).unwrap_or(1);
        t.base_functions = 1 + (base - 1) % most;
        t.setpoint = degree.map_or(SetpointHandling::Exact, SetpointHandling::Polynomial);
    }
    s
}
