//! The scenario schema: one table of every scenario field, read by the checks, by `--set`, by
//! the GUI's sliders and tooltips and by the manual's scenario table (docs/scenario-format.md).
//!
//! An entry names a field by its path as `--set` takes it (`plant.m1_kg`) and gives its unit, its
//! allowed range (a bound may depend on another field: a PFC rise time starts at 2·Te, the base
//! functions are at most the coincidence points), for numbers the GUI slider's scale and typical
//! range in SI, for optional numbers the value they take when switched on, a one-line doc, and
//! typed access to the value (function pointers, no lookup by name). The defaults are the
//! configuration types' own `Default`, read through that access, so each exists once. The four PFC
//! tunings share one list of fields ([`PFC_FIELDS`]), placed under each tuning's path by a
//! [`PfcLoop`]. Adding a field is one entry in [`TABLE`] (or in [`PFC_FIELDS`]); the test
//! `every_scenario_field_is_in_the_schema` fails for a field that has none. This module judges
//! values; it runs nothing.

use std::fmt::Write as _;

use serde::Serialize;
use serde::de::DeserializeOwned;

use super::{FORMAT_VERSION, Scenario, expected};
use crate::engine::control::pfc::{
    MAX_BASE_FUNCTIONS, MAX_POINTS, ModelAlignment, PfcTuning, SetpointHandling,
};
use crate::engine::control::strategy::{
    FiltersConfig, SpeedLoopReading, SpeedLoopTimeConstant, Strategy, UNREAD_SPEED,
};
use crate::engine::error::{ScenarioError, check_count, check_range};
use crate::engine::model::disturbance::{DisturbanceKind, ForcePoint};
use crate::engine::model::filter::{DriveFilter, FilterConfig, FilterPlace, MAX_SECTIONS};
use crate::engine::model::plant::{ChainMass, MAX_CHAIN, MAX_MASSES};
use crate::engine::model::shaper::ShaperKind;
use crate::engine::model::trajectory::Profile;
use crate::engine::run::metrics::metric_keys;

mod field;

pub use field::{
    Bound, Context, Count, Entry, Field, Flag, Group, Number, Optional, PfcLoop, Range, Real,
    Scale, Slider, Value, join, number,
};

/// The largest coincidence point, in samples.
pub const MAX_POINT_SAMPLES: u32 = 100_000;
/// The highest degree of the polynomial set-point handling.
pub const MAX_SETPOINT_DEGREE: u8 = 3;

/// Every row of the table, in order (the order of the checks: the first error found is the
/// first in this order).
#[must_use]
pub fn entries() -> Vec<Entry> {
    each_entry().collect()
}

/// The rows of [`entries`], one after the other.
fn each_entry() -> impl Iterator<Item = Entry> {
    TABLE.iter().flat_map(|group| {
        let (fields, tuning) = match group {
            Group::Fields(fields) => (*fields, None),
            Group::Pfc(l) => (&[][..], Some(l)),
        };
        let tuning_fields = tuning
            .into_iter()
            .flat_map(|l| PFC_FIELDS.iter().map(move |&f| Entry::Pfc(l, f)));
        fields
            .iter()
            .map(|&f| Entry::Scenario(f))
            .chain(tuning_fields)
    })
}

/// The row of `path`, if the schema has one.
#[must_use]
pub fn find(path: &str) -> Option<Entry> {
    entries().into_iter().find(|e| e.path() == path)
}

/// The paths of the fields whose values differ between `a` and `b`, in the table's order (the
/// expected metrics are not fields of the table).
#[must_use]
pub fn changed(a: &Scenario, b: &Scenario) -> Vec<String> {
    entries()
        .into_iter()
        .filter(|e| e.text(a) != e.text(b))
        .map(|e| e.path())
        .collect()
}

/// The three known paths nearest to `path` (by edit distance), nearest first.
#[must_use]
pub fn nearest(path: &str) -> Vec<String> {
    nearest_of(path, entries())
}

/// [`nearest`] among the fields that hold a number (those a sweep can vary).
#[must_use]
pub fn nearest_number(path: &str) -> Vec<String> {
    nearest_of(path, entries().into_iter().filter(|e| e.range().is_some()))
}

/// The three paths of `among` nearest to `path`.
fn nearest_of(path: &str, among: impl IntoIterator<Item = Entry>) -> Vec<String> {
    let mut paths: Vec<(usize, String)> = among
        .into_iter()
        .map(|e| {
            let p = e.path();
            (strsim::levenshtein(path, &p), p)
        })
        .collect();
    paths.sort();
    paths.into_iter().take(3).map(|(_, p)| p).collect()
}

/// Checks every field of `scenario`, in the table's order.
///
/// # Errors
/// The first field that is wrong, naming its path, the value and what is allowed.
pub fn check(scenario: &Scenario) -> Result<(), ScenarioError> {
    each_entry().try_for_each(|e| e.check(scenario))
}

/// The manual's scenario table, in Markdown: one row per field.
#[must_use]
pub fn markdown() -> String {
    let mut out =
        String::from("| field | unit | default | allowed | what it is |\n|---|---|---|---|---|\n");
    for e in entries() {
        let cell = |s: &str| s.replace('|', "\\|");
        // Writing to a String cannot fail.
        let _ = writeln!(
            out,
            "| `{}` | {} | {} | {} | {} |",
            e.path(),
            cell(e.unit()),
            cell(&e.default_text()),
            cell(&e.allowed()),
            cell(e.doc())
        );
    }
    out
}

/// Reads `text` as JSON, else as RON, else as a bare word (a JSON string), into `slot`.
fn parse_into<T: DeserializeOwned>(slot: &mut T, text: &str) -> Result<(), String> {
    let parsed = serde_json::from_str::<T>(text)
        .ok()
        .or_else(|| ron::from_str::<T>(text).ok())
        .map_or_else(
            || serde_json::from_value::<T>(serde_json::Value::String(text.to_owned())),
            Ok,
        );
    match parsed {
        Ok(value) => {
            *slot = value;
            Ok(())
        }
        Err(e) => Err(format!("value `{text}` does not fit: {e}")),
    }
}

fn ron_text<T: Serialize>(value: &T) -> String {
    // Serialising plain data cannot fail; an empty text would show it.
    ron::to_string(value).unwrap_or_default()
}

fn names<T: Serialize>(values: &[T]) -> String {
    values
        .iter()
        .map(|v| format!("`{}`", ron_text(v)))
        .collect::<Vec<_>>()
        .join(", ")
}

fn no_check<S>(_: &S, _: &Context, _: &str) -> Result<(), ScenarioError> {
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// The scenario itself.

/// `version`.
pub const VERSION: Value<Scenario> = Value {
    path: "version",
    unit: "-",
    doc: "format version; a file without it is read as version 1",
    allowed: || FORMAT_VERSION.to_string(),
    text: |s| s.version.to_string(),
    assign: |s, v| parse_into(&mut s.version, v),
    check: |s, _, _| {
        if s.version == FORMAT_VERSION {
            Ok(())
        } else {
            Err(ScenarioError::Version {
                found: s.version,
                supported: FORMAT_VERSION,
            })
        }
    },
};
/// `name`.
pub const NAME: Value<Scenario> = Value {
    path: "name",
    unit: "text",
    doc: "a name for menus and captions",
    allowed: || "any text".to_owned(),
    text: |s| ron_text(&s.name),
    assign: |s, v| parse_into(&mut s.name, v),
    check: no_check,
};
/// `strategy`.
pub const STRATEGY: Value<Scenario> = Value {
    path: "strategy",
    unit: "-",
    doc: "the strategy that runs by default, whose tuning the workbench edits",
    allowed: || names(Strategy::ALL),
    text: |s| ron_text(&s.strategy),
    assign: |s, v| parse_into(&mut s.strategy, v),
    check: no_check,
};

// ---------------------------------------------------------------------------------------------
// simulation

/// `simulation.sample_time_s`.
pub const SAMPLE_TIME_S: Real<Scenario> = Real {
    path: "simulation.sample_time_s",
    unit: "s",
    doc: "control sample time Te",
    range: Range::new(1e-5, 1e-2),
    slider: Slider::log(5e-5, 5e-3),
    get: |s| s.simulation.sample_time_s,
    get_mut: |s| &mut s.simulation.sample_time_s,
};
/// `simulation.settling_window_s`.
pub const SETTLING_WINDOW_S: Real<Scenario> = Real {
    path: "simulation.settling_window_s",
    unit: "s",
    doc: "time simulated after the move ends",
    range: Range::new(0.0, 60.0),
    slider: Slider::linear(0.0, 5.0),
    get: |s| s.simulation.settling_window_s,
    get_mut: |s| &mut s.simulation.settling_window_s,
};

// ---------------------------------------------------------------------------------------------
// spec

/// `spec.overshoot_limit_m`.
pub const OVERSHOOT_LIMIT_M: Real<Scenario> = Real {
    path: "spec.overshoot_limit_m",
    unit: "m",
    doc: "largest motor overshoot allowed (the paper's 0.2 mm; formerly simulation.overshoot_spec_m)",
    range: Range::new(0.0, 1.0),
    slider: Slider::linear(0.0, 2e-3),
    get: |s| s.spec.overshoot_limit_m,
    get_mut: |s| &mut s.spec.overshoot_limit_m,
};
/// `spec.ringing_bound_m`.
pub const RINGING_BOUND_M: Real<Scenario> = Real {
    path: "spec.ringing_bound_m",
    unit: "m",
    doc: "largest load ringing allowed after the move: the auto-tuner's bound (20 µm: the \
          paper's jerk move leaves 14 µm)",
    range: Range::new(0.0, 1.0),
    slider: Slider::log(1e-6, 1e-3),
    get: |s| s.spec.ringing_bound_m,
    get_mut: |s| &mut s.spec.ringing_bound_m,
};
/// `spec.motor_window_m`.
pub const MOTOR_WINDOW_M: Real<Scenario> = Real {
    path: "spec.motor_window_m",
    unit: "m",
    doc: "the motor's in-position window around the target, which also ends the cycle (the \
          paper's 0.5 mm; formerly simulation.position_tolerance_m)",
    range: Range::new(1e-7, 1.0),
    slider: Slider::log(1e-5, 1e-2),
    get: |s| s.spec.motor_window_m,
    get_mut: |s| &mut s.spec.motor_window_m,
};
/// `spec.load_window_m`.
pub const LOAD_WINDOW_M: Real<Scenario> = Real {
    path: "spec.load_window_m",
    unit: "m",
    doc: "the end effector's (load's) in-position window around the target (0.2 mm: the \
          tighter of the paper's figures, since the end effector places the part)",
    range: Range::new(1e-7, 1.0),
    slider: Slider::log(1e-5, 1e-2),
    get: |s| s.spec.load_window_m,
    get_mut: |s| &mut s.spec.load_window_m,
};
/// `spec.dwell_s`.
pub const DWELL_S: Real<Scenario> = Real {
    path: "spec.dwell_s",
    unit: "s",
    doc: "how long motor and load must both stay in their windows after the move has ended \
          before the axis is in position (a drive's in-position time)",
    range: Range::new(0.0, 10.0),
    slider: Slider::linear(0.0, 0.2),
    get: |s| s.spec.dwell_s,
    get_mut: |s| &mut s.spec.dwell_s,
};
/// `spec.peak_current_headroom`.
pub const PEAK_CURRENT_HEADROOM: Optional<Scenario> = Optional {
    path: "spec.peak_current_headroom",
    unit: "",
    doc: "share of the current limit a search keeps free at the peak: peak current at most \
          (1 − headroom)·current limit",
    off: "no headroom asked",
    when_on: 0.2,
    range: Range::new(0.0, 0.9),
    slider: Slider::linear(0.0, 0.9),
    get: |s| s.spec.peak_current_headroom,
    get_mut: |s| &mut s.spec.peak_current_headroom,
};

// ---------------------------------------------------------------------------------------------
// uncertainty

/// `uncertainty.stiffness_factor_min`.
pub const STIFFNESS_FACTOR_MIN: Real<Scenario> = Real {
    path: "uncertainty.stiffness_factor_min",
    unit: "",
    doc: "smallest stiffness of the uncertainty set, as a factor of plant.stiffness_n_per_m (belt tension, temperature)",
    range: Range::new(0.1, 1.0),
    slider: Slider::linear(0.5, 1.0),
    get: |s| s.uncertainty.stiffness_factor_min,
    get_mut: |s| &mut s.uncertainty.stiffness_factor_min,
};
/// `uncertainty.stiffness_factor_max`.
pub const STIFFNESS_FACTOR_MAX: Real<Scenario> = Real {
    path: "uncertainty.stiffness_factor_max",
    unit: "",
    doc: "largest stiffness factor of the uncertainty set",
    range: Range::new(1.0, 10.0),
    slider: Slider::linear(1.0, 2.0),
    get: |s| s.uncertainty.stiffness_factor_max,
    get_mut: |s| &mut s.uncertainty.stiffness_factor_max,
};
/// `uncertainty.load_mass_fraction_min`.
pub const LOAD_MASS_FRACTION_MIN: Real<Scenario> = Real {
    path: "uncertainty.load_mass_fraction_min",
    unit: "",
    doc: "lightest load of the uncertainty set, as a fraction of the load added to it (negative: lighter)",
    range: Range::new(-0.5, 0.0),
    slider: Slider::linear(-0.5, 0.0),
    get: |s| s.uncertainty.load_mass_fraction_min,
    get_mut: |s| &mut s.uncertainty.load_mass_fraction_min,
};
/// `uncertainty.load_mass_fraction_max`.
pub const LOAD_MASS_FRACTION_MAX: Real<Scenario> = Real {
    path: "uncertainty.load_mass_fraction_max",
    unit: "",
    doc: "heaviest load of the uncertainty set, as a fraction of the load added to it (the payload)",
    range: Range::new(0.0, 10.0),
    slider: Slider::linear(0.0, 1.0),
    get: |s| s.uncertainty.load_mass_fraction_max,
    get_mut: |s| &mut s.uncertainty.load_mass_fraction_max,
};
/// `uncertainty.damping_factor_min`.
pub const DAMPING_FACTOR_MIN: Real<Scenario> = Real {
    path: "uncertainty.damping_factor_min",
    unit: "",
    doc: "smallest load-mode damping ratio of the uncertainty set, as a factor of plant.damping_ratio",
    range: Range::new(0.0, 1.0),
    slider: Slider::linear(0.0, 1.0),
    get: |s| s.uncertainty.damping_factor_min,
    get_mut: |s| &mut s.uncertainty.damping_factor_min,
};
/// `uncertainty.damping_factor_max`.
pub const DAMPING_FACTOR_MAX: Real<Scenario> = Real {
    path: "uncertainty.damping_factor_max",
    unit: "",
    doc: "largest damping factor of the uncertainty set (the ratio kept within 2)",
    range: Range::new(1.0, 100.0),
    slider: Slider::linear(1.0, 10.0),
    get: |s| s.uncertainty.damping_factor_max,
    get_mut: |s| &mut s.uncertainty.damping_factor_max,
};
/// `uncertainty.samples`.
pub const UNCERTAINTY_SAMPLES: Count<Scenario> = Count {
    path: "uncertainty.samples",
    doc: "random cases drawn inside the uncertainty set besides the nominal plant and its corners",
    min: 0,
    max: 64,
    at_most_points: false,
    get: |s| s.uncertainty.samples,
    get_mut: |s| &mut s.uncertainty.samples,
};
/// `uncertainty.seed`.
pub const UNCERTAINTY_SEED: Count<Scenario> = Count {
    path: "uncertainty.seed",
    doc: "seed of the uncertainty set's random cases (ChaCha8): the same seed, the same cases",
    min: 0,
    max: u8::MAX,
    at_most_points: false,
    get: |s| s.uncertainty.seed,
    get_mut: |s| &mut s.uncertainty.seed,
};

// ---------------------------------------------------------------------------------------------
// plant

/// `plant.m1_kg`.
pub const M1_KG: Real<Scenario> = Real {
    path: "plant.m1_kg",
    unit: "kg",
    doc: "motor-side mass m1: carriage plus reflected rotor inertia",
    range: Range::new(0.1, 1e4),
    slider: Slider::log(0.5, 500.0),
    get: |s| s.plant.m1_kg,
    get_mut: |s| &mut s.plant.m1_kg,
};
/// `plant.m2_kg`.
pub const M2_KG: Real<Scenario> = Real {
    path: "plant.m2_kg",
    unit: "kg",
    doc: "load mass m2",
    range: Range::new(0.1, 1e4),
    slider: Slider::log(0.5, 500.0),
    get: |s| s.plant.m2_kg,
    get_mut: |s| &mut s.plant.m2_kg,
};
/// `plant.extra_load_on`.
pub const EXTRA_LOAD_ON: Flag<Scenario> = Flag {
    path: "plant.extra_load_on",
    doc: "whether the extra load rides on m2 (in the plant only: a model mismatch)",
    get: |s| s.plant.extra_load_on,
    get_mut: |s| &mut s.plant.extra_load_on,
};
/// `plant.extra_load_kg`.
pub const EXTRA_LOAD_KG: Real<Scenario> = Real {
    path: "plant.extra_load_kg",
    unit: "kg",
    doc: "the extra load, added to m2 when it is on (the paper's robustness test)",
    range: Range::new(0.0, 1e4),
    slider: Slider::linear(0.0, 100.0),
    get: |s| s.plant.extra_load_kg,
    get_mut: |s| &mut s.plant.extra_load_kg,
};
/// `plant.stiffness_n_per_m`.
pub const STIFFNESS_N_PER_M: Real<Scenario> = Real {
    path: "plant.stiffness_n_per_m",
    unit: "N/m",
    doc: "spring stiffness k between motor and load",
    range: Range::new(1.0, 1e9),
    slider: Slider::log(1e3, 1e7),
    get: |s| s.plant.stiffness_n_per_m,
    get_mut: |s| &mut s.plant.stiffness_n_per_m,
};
/// `plant.damping_ratio`.
pub const DAMPING_RATIO: Real<Scenario> = Real {
    path: "plant.damping_ratio",
    unit: "",
    doc: "damping ratio ζ of the load mode; the damper is c = 2ζ·√(k·m2) with the unloaded m2",
    range: Range::new(0.0, 2.0),
    slider: Slider::linear(0.0, 0.5),
    get: |s| s.plant.damping_ratio,
    get_mut: |s| &mut s.plant.damping_ratio,
};
/// `plant.viscous_friction_n_s_per_m`.
pub const VISCOUS_FRICTION_N_S_PER_M: Real<Scenario> = Real {
    path: "plant.viscous_friction_n_s_per_m",
    unit: "N·s/m",
    doc: "viscous friction fv on the motor side",
    range: Range::new(0.0, 1e5),
    slider: Slider::linear(0.0, 500.0),
    get: |s| s.plant.viscous_friction_n_s_per_m,
    get_mut: |s| &mut s.plant.viscous_friction_n_s_per_m,
};
/// `plant.dry_friction_n`.
pub const DRY_FRICTION_N: Real<Scenario> = Real {
    path: "plant.dry_friction_n",
    unit: "N",
    doc: "Coulomb (dry) friction fc on the motor side",
    range: Range::new(0.0, 1e5),
    slider: Slider::linear(0.0, 100.0),
    get: |s| s.plant.dry_friction_n,
    get_mut: |s| &mut s.plant.dry_friction_n,
};
/// `plant.force_constant_n_per_a`.
pub const FORCE_CONSTANT_N_PER_A: Real<Scenario> = Real {
    path: "plant.force_constant_n_per_a",
    unit: "N/A",
    doc: "motor force constant kf: force = kf·current",
    range: Range::new(0.01, 1e4),
    slider: Slider::log(1.0, 200.0),
    get: |s| s.plant.force_constant_n_per_a,
    get_mut: |s| &mut s.plant.force_constant_n_per_a,
};
/// `plant.current_limit_a`.
pub const CURRENT_LIMIT_A: Real<Scenario> = Real {
    path: "plant.current_limit_a",
    unit: "A",
    doc: "largest current the drive delivers; the drive clips commands beyond it",
    range: Range::new(0.01, 1e5),
    slider: Slider::log(1.0, 300.0),
    get: |s| s.plant.current_limit_a,
    get_mut: |s| &mut s.plant.current_limit_a,
};
/// `plant.current_loop_bandwidth_hz`.
pub const CURRENT_LOOP_BANDWIDTH_HZ: Optional<Scenario> = Optional {
    path: "plant.current_loop_bandwidth_hz",
    unit: "Hz",
    doc: "bandwidth of the current loop as a first-order lag",
    off: "ideal current loop, as in the paper",
    when_on: 1000.0,
    range: Range::new(1.0, 1e6),
    slider: Slider::log(10.0, 1e4),
    get: |s| s.plant.current_loop_bandwidth_hz,
    get_mut: |s| &mut s.plant.current_loop_bandwidth_hz,
};
/// `plant.encoder_resolution_m`.
pub const ENCODER_RESOLUTION_M: Optional<Scenario> = Optional {
    path: "plant.encoder_resolution_m",
    unit: "m",
    doc: "motor encoder resolution: the measured motor position is rounded to it",
    off: "exact measurement",
    when_on: 1e-6,
    range: Range::new(1e-10, 1e-2),
    slider: Slider::log(1e-8, 1e-4),
    get: |s| s.plant.encoder_resolution_m,
    get_mut: |s| &mut s.plant.encoder_resolution_m,
};

/// `plant.chain`.
pub const CHAIN: Value<Scenario> = Value {
    path: "plant.chain",
    unit: "list",
    doc: "further masses behind the load, each on its own spring from the mass before it (a chain m1 – m2 – m3 – …): `[(mass_kg: 5, stiffness_n_per_m: 3.2e5, damping_ratio: 0.02)]`; the damper is c = 2ζ·√(k·m) with the mass",
    allowed: || {
        let each: Vec<String> = CHAIN_FIELDS
            .iter()
            .map(|f| format!("{} {} {}", f.path, f.range.describe(), f.unit))
            .map(|text| text.trim_end().to_owned())
            .collect();
        format!(
            "at most {MAX_CHAIN} masses (four modes); each {}",
            each.join(", ")
        )
    },
    text: |s| ron_text(&s.plant.chain),
    assign: |s, v| parse_into(&mut s.plant.chain, v),
    check: |s, _, path| {
        let chain = &s.plant.chain;
        check_count(path, chain.len(), 0, MAX_CHAIN)?;
        for (i, mass) in chain.iter().enumerate() {
            for field in CHAIN_FIELDS {
                let name = format!("{path}[{i}].{}", field.path);
                field
                    .range
                    .check(&name, (field.get)(mass), field.unit, 0.0)?;
            }
        }
        Ok(())
    },
};
/// The fields of each mass of `plant.chain`, under `plant.chain[i]`.
pub const CHAIN_FIELDS: [&Real<ChainMass>; 3] = [&CHAIN_MASS_KG, &CHAIN_STIFFNESS, &CHAIN_DAMPING];
/// `mass_kg` of a chain mass.
pub const CHAIN_MASS_KG: Real<ChainMass> = Real {
    path: "mass_kg",
    unit: "kg",
    doc: "a mass behind the load",
    range: Range::new(0.1, 1e4),
    slider: Slider::log(0.1, 100.0),
    get: |m| m.mass_kg,
    get_mut: |m| &mut m.mass_kg,
};
/// `stiffness_n_per_m` of a chain mass.
pub const CHAIN_STIFFNESS: Real<ChainMass> = Real {
    path: "stiffness_n_per_m",
    unit: "N/m",
    doc: "the spring from the mass before it",
    range: Range::new(1.0, 1e9),
    slider: Slider::log(1e3, 1e8),
    get: |m| m.stiffness_n_per_m,
    get_mut: |m| &mut m.stiffness_n_per_m,
};
/// `damping_ratio` of a chain mass.
pub const CHAIN_DAMPING: Real<ChainMass> = Real {
    path: "damping_ratio",
    unit: "",
    doc: "damping ratio ζ of the mass on its spring; the damper is c = 2ζ·√(k·m)",
    range: Range::new(0.0, 2.0),
    slider: Slider::linear(0.0, 0.5),
    get: |m| m.damping_ratio,
    get_mut: |m| &mut m.damping_ratio,
};
/// A strategy's `tuning.filters.<key>` row.
macro_rules! filters_row {
    ($name:ident, $strategy:expr, $field:ident, $whose:literal, $reads_speed:expr) => {
        #[doc = concat!("`tuning.filters.", stringify!($field), "`.")]
        pub const $name: Value<Scenario> = Value {
            path: FiltersConfig::path($strategy),
            unit: "list",
            doc: concat!(
                "the drive filters of ",
                $whose,
                ", in the order the signal passes them: `[(place: CurrentSetpoint, filter: \
                 Notch(frequency_hz: 40, depth: 0.1, width_hz: 20))]`; `place` SpeedFeedback or \
                 CurrentSetpoint, `filter` Notch, LowPass(frequency_hz, damping_ratio) or \
                 Biquad(numerator_hz, numerator_damping, denominator_hz, denominator_damping), \
                 discretised by the bilinear transform pre-warped at its frequency"
            ),
            allowed: filters_allowed,
            text: |s| ron_text(&s.tuning.filters.$field),
            assign: |s, v| parse_into(&mut s.tuning.filters.$field, v),
            check: |s, _, path| {
                let reads_speed: fn(&Scenario) -> bool = $reads_speed;
                check_filters(
                    &s.tuning.filters.$field,
                    s.simulation.sample_time_s,
                    reads_speed(s),
                    path,
                )
            },
        };
    };
}
filters_row!(
    FILTERS_INDUSTRIAL,
    Strategy::Industrial,
    industrial,
    "the industrial cascade's speed loop",
    |_| true
);
filters_row!(
    FILTERS_PFC,
    Strategy::Pfc,
    pfc,
    "the global PFC (on its speed feedback with the velocity-realigned model only)",
    |s| s.tuning.pfc.model == ModelAlignment::VelocityRealigned
);
filters_row!(
    FILTERS_CASCADED,
    Strategy::CascadedPfc,
    cascaded,
    "cascaded PFC's speed loop",
    |_| true
);
filters_row!(
    FILTERS_COMPOSITE,
    Strategy::CompositePfc,
    composite,
    "composite PFC's speed loop",
    |_| true
);

/// The highest filter frequency as a fraction of the sampling frequency `1/Te` (0.9 of the
/// Nyquist frequency, where the pre-warping's tangent stays finite).
pub const FILTER_MAX_FREQUENCY_PER_SAMPLING: f64 = 0.45;

/// What a strategy's filters allow, in words.
fn filters_allowed() -> String {
    format!(
        "at most {MAX_SECTIONS} sections; every frequency 0.1 Hz to \
         {FILTER_MAX_FREQUENCY_PER_SAMPLING}/Te (0.9 × Nyquist); a notch's depth 0 to 1 and \
         width 0.01 Hz to 4 × its frequency; damping ratios 0.05 to 5 (a biquad's numerator's 0 to 5)"
    )
}

/// Judges `filters` at sample time `te_s` \[s] of a controller that reads a measured speed or
/// not (`reads_speed`), naming `path[i].field` for a wrong one.
fn check_filters(
    filters: &[DriveFilter],
    te_s: f64,
    reads_speed: bool,
    path: &str,
) -> Result<(), ScenarioError> {
    check_count(path, filters.len(), 0, MAX_SECTIONS)?;
    if let Some(i) = filters
        .iter()
        .position(|f| f.place == FilterPlace::SpeedFeedback)
        .filter(|_| !reads_speed)
    {
        return Err(ScenarioError::Inconsistent {
            field: format!("{path}[{i}].place"),
            message: UNREAD_SPEED.to_owned(),
        });
    }
    for (i, f) in filters.iter().enumerate() {
        let mut filter = f.filter.clone();
        for n in filter_numbers(&mut filter, te_s) {
            let name = format!("{path}[{i}].{}", n.field);
            check_range(&name, *n.value, n.range.0, n.range.1, n.unit)?;
        }
    }
    Ok(())
}

/// One number of a drive filter: its field, a short name and its unit for a front end, its
/// value, and the range the check allows.
pub struct FilterNumber<'a> {
    /// The field's name (`frequency_hz`).
    pub field: &'static str,
    /// A short name (`f`, `depth`).
    pub name: &'static str,
    /// Its unit (`Hz`, or empty).
    pub unit: &'static str,
    /// What it is, in a few words.
    pub doc: &'static str,
    /// The value.
    pub value: &'a mut f64,
    /// The smallest and largest value allowed.
    pub range: (f64, f64),
}

/// What each number of a filter is: its field, short name, unit and a few words.
const FILTER_FIELDS: [(&str, &str, &str, &str); 9] = [
    ("frequency_hz", "f", "Hz", "the filter's frequency"),
    (
        "depth",
        "depth",
        "",
        "the notch's gain at its frequency (0.1: −20 dB)",
    ),
    (
        "width_hz",
        "width",
        "Hz",
        "the notch poles' half-power width",
    ),
    (
        "damping_ratio",
        "ζ",
        "",
        "damping ratio (0.707: Butterworth)",
    ),
    (
        "numerator_hz",
        "fn",
        "Hz",
        "the numerator's natural frequency",
    ),
    (
        "numerator_damping",
        "ζn",
        "",
        "the numerator's damping ratio",
    ),
    (
        "denominator_hz",
        "fd",
        "Hz",
        "the denominator's natural frequency",
    ),
    (
        "denominator_damping",
        "ζd",
        "",
        "the denominator's damping ratio",
    ),
    ("", "", "", ""),
];

/// The numbers of `filter` with the ranges allowed at sample time `te_s` \[s], in their order.
pub fn filter_numbers(filter: &mut FilterConfig, te_s: f64) -> Vec<FilterNumber<'_>> {
    let top_hz = FILTER_MAX_FREQUENCY_PER_SAMPLING / te_s;
    let number = |field: &str, value, range| {
        let (field, name, unit, doc) = FILTER_FIELDS
            .into_iter()
            .find(|f| f.0 == field)
            .unwrap_or(FILTER_FIELDS[8]);
        FilterNumber {
            field,
            name,
            unit,
            doc,
            value,
            range,
        }
    };
    let damping = (0.05, 5.0);
    match filter {
        FilterConfig::Notch {
            frequency_hz,
            depth,
            width_hz,
        } => {
            let widest = 4.0 * *frequency_hz;
            vec![
                number("frequency_hz", frequency_hz, (0.1, top_hz)),
                number("depth", depth, (0.0, 1.0)),
                number("width_hz", width_hz, (0.01, widest)),
            ]
        }
        FilterConfig::LowPass {
            frequency_hz,
            damping_ratio,
        } => vec![
            number("frequency_hz", frequency_hz, (0.1, top_hz)),
            number("damping_ratio", damping_ratio, damping),
        ],
        FilterConfig::Biquad {
            numerator_hz,
            numerator_damping,
            denominator_hz,
            denominator_damping,
        } => vec![
            number("numerator_hz", numerator_hz, (0.1, top_hz)),
            number("numerator_damping", numerator_damping, (0.0, 5.0)),
            number("denominator_hz", denominator_hz, (0.1, top_hz)),
            number("denominator_damping", denominator_damping, damping),
        ],
    }
}

/// `plant.end_effector_mass`.
pub const END_EFFECTOR_MASS: Value<Scenario> = Value {
    path: "plant.end_effector_mass",
    unit: "-",
    doc: "which mass is the end effector, numbered from the motor (1): the one the load traces, the ringing and the in-position metrics follow; `None` is the last",
    allowed: || {
        format!("None, or Some(n) with n from 2 to the number of masses (at most {MAX_MASSES})")
    },
    text: |s| ron_text(&s.plant.end_effector_mass),
    assign: |s, v| parse_into(&mut s.plant.end_effector_mass, v),
    check: |s, _, path| match s.plant.end_effector_mass {
        Some(m) => check_count(path, m, 2, s.plant.masses()).map(|_| ()),
        None => Ok(()),
    },
};

// ---------------------------------------------------------------------------------------------
// model

/// `model.mass_kg`.
pub const MODEL_MASS_KG: Real<Scenario> = Real {
    path: "model.mass_kg",
    unit: "kg",
    doc: "the controllers' total moving mass m_tot (eq. 2); by default m1 + m2",
    range: Range::new(0.1, 2e4),
    slider: Slider::log(0.5, 1000.0),
    get: |s| s.model.mass_kg,
    get_mut: |s| &mut s.model.mass_kg,
};
/// `model.viscous_friction_n_s_per_m`.
pub const MODEL_VISCOUS_FRICTION_N_S_PER_M: Real<Scenario> = Real {
    path: "model.viscous_friction_n_s_per_m",
    unit: "N·s/m",
    doc: "the controllers' viscous friction fv",
    range: Range::new(0.0, 1e5),
    slider: Slider::linear(0.0, 500.0),
    get: |s| s.model.viscous_friction_n_s_per_m,
    get_mut: |s| &mut s.model.viscous_friction_n_s_per_m,
};

// ---------------------------------------------------------------------------------------------
// trajectory

/// `trajectory.profile`.
pub const PROFILE: Value<Scenario> = Value {
    path: "trajectory.profile",
    unit: "-",
    doc: "shape of the move",
    allowed: || names(&Profile::ALL),
    text: |s| ron_text(&s.trajectory.profile),
    assign: |s, v| parse_into(&mut s.trajectory.profile, v),
    check: no_check,
};
/// `trajectory.start_m`.
pub const START_M: Real<Scenario> = Real {
    path: "trajectory.start_m",
    unit: "m",
    doc: "start position",
    range: Range::new(-100.0, 100.0),
    slider: Slider::linear(-1.0, 1.0),
    get: |s| s.trajectory.start_m,
    get_mut: |s| &mut s.trajectory.start_m,
};
/// `trajectory.stroke_m`.
pub const STROKE_M: Real<Scenario> = Real {
    path: "trajectory.stroke_m",
    unit: "m",
    doc: "signed length of the move",
    range: Range::new(-100.0, 100.0).away_from_zero(1e-6),
    slider: Slider::log(1e-3, 3.0),
    get: |s| s.trajectory.stroke_m,
    get_mut: |s| &mut s.trajectory.stroke_m,
};
/// `trajectory.max_velocity_m_per_s`.
pub const MAX_VELOCITY_M_PER_S: Real<Scenario> = Real {
    path: "trajectory.max_velocity_m_per_s",
    unit: "m/s",
    doc: "speed limit vmax (the paper's 120 m/min)",
    range: Range::new(1e-3, 100.0),
    slider: Slider::log(0.05, 10.0),
    get: |s| s.trajectory.max_velocity_m_per_s,
    get_mut: |s| &mut s.trajectory.max_velocity_m_per_s,
};
/// `trajectory.max_acceleration_m_per_s2`.
pub const MAX_ACCELERATION_M_PER_S2: Real<Scenario> = Real {
    path: "trajectory.max_acceleration_m_per_s2",
    unit: "m/s²",
    doc: "acceleration limit amax",
    range: Range::new(1e-3, 1000.0),
    slider: Slider::log(0.1, 100.0),
    get: |s| s.trajectory.max_acceleration_m_per_s2,
    get_mut: |s| &mut s.trajectory.max_acceleration_m_per_s2,
};
/// `trajectory.jerk_time_s`.
pub const JERK_TIME_S: Real<Scenario> = Real {
    path: "trajectory.jerk_time_s",
    unit: "s",
    doc: "duration Tj of each jerk pulse of the bang-bang-jerk profile; 2π/√(k/m2) cancels the \
          load mode (eq. 3)",
    range: Range::new(0.0, 10.0),
    slider: Slider::linear(0.0, 0.3),
    get: |s| s.trajectory.jerk_time_s,
    get_mut: |s| &mut s.trajectory.jerk_time_s,
};
/// `trajectory.shaper`.
pub const SHAPER: Value<Scenario> = Value {
    path: "trajectory.shaper",
    unit: "-",
    doc: "input shaper convolved with the move (Singer and Seering; ignored by the position step)",
    allowed: || format!("`None`, {}", names(&ShaperKind::ALL)),
    text: |s| {
        s.trajectory
            .shaper
            .map_or_else(|| "None".to_owned(), |k| ron_text(&k))
    },
    assign: |s, v| {
        let word = v.trim();
        if word.eq_ignore_ascii_case("none") {
            s.trajectory.shaper = None;
        } else if let Some(kind) = ShaperKind::ALL
            .into_iter()
            .find(|k| ron_text(k).eq_ignore_ascii_case(word))
        {
            s.trajectory.shaper = Some(kind);
        } else {
            return parse_into(&mut s.trajectory.shaper, v);
        }
        Ok(())
    },
    check: no_check,
};
/// `trajectory.shaper_frequency_hz`.
pub const SHAPER_FREQUENCY_HZ: Real<Scenario> = Real {
    path: "trajectory.shaper_frequency_hz",
    unit: "Hz",
    doc: "mode frequency the shaper cancels (12.683 Hz: the default plant's load mode \
          √(k/m2)/2π; the plant's own with trajectory.shaper_follows_load_mode)",
    range: Range::new(0.1, 1000.0),
    slider: Slider::log(1.0, 200.0),
    get: |s| s.trajectory.shaper_frequency_hz,
    get_mut: |s| &mut s.trajectory.shaper_frequency_hz,
};
/// `trajectory.shaper_follows_load_mode`.
pub const SHAPER_FOLLOWS_LOAD_MODE: Flag<Scenario> = Flag {
    path: "trajectory.shaper_follows_load_mode",
    doc: "design the shaper for the plant's load mode √(k/m2)/2π and damping ratio whenever the \
          scenario is checked (the extra load, a mismatch, not included; within the two fields' \
          ranges), overwriting the two numbers stored",
    get: |s| s.trajectory.shaper_follows_load_mode,
    get_mut: |s| &mut s.trajectory.shaper_follows_load_mode,
};
/// `trajectory.shaper_damping_ratio`.
pub const SHAPER_DAMPING_RATIO: Real<Scenario> = Real {
    path: "trajectory.shaper_damping_ratio",
    unit: "",
    doc: "damping ratio of that mode, as the shaper assumes it (the plant's with \
          trajectory.shaper_follows_load_mode)",
    range: Range::new(0.0, 0.9),
    slider: Slider::linear(0.0, 0.3),
    get: |s| s.trajectory.shaper_damping_ratio,
    get_mut: |s| &mut s.trajectory.shaper_damping_ratio,
};
/// `trajectory.shaper_vibration_tolerance`.
pub const SHAPER_VIBRATION_TOLERANCE: Real<Scenario> = Real {
    path: "trajectory.shaper_vibration_tolerance",
    unit: "",
    doc: "vibration the EI shapers leave at an undamped design mode, as a share of the unshaped \
          move's; at a damped one Klipper's forms leave less (EI 4.5 % at ζ 0.03 for 0.05)",
    range: Range::new(1e-3, 0.3),
    slider: Slider::linear(1e-3, 0.3),
    get: |s| s.trajectory.shaper_vibration_tolerance,
    get_mut: |s| &mut s.trajectory.shaper_vibration_tolerance,
};

/// `trajectory.second_shaper`.
pub const SECOND_SHAPER: Value<Scenario> = Value {
    path: "trajectory.second_shaper",
    unit: "-",
    doc: "a second shaper for a second mode, convolved with the first (or after the jerk time): \
          `Some((kind: Zv, frequency_hz: 40.22, damping_ratio: 0.02))`; its EI forms take \
          `trajectory.shaper_vibration_tolerance`",
    allowed: || {
        format!(
            "None, or Some((kind, frequency_hz, damping_ratio)) with kind one of {}, \
             frequency_hz 0.1 to 1000 Hz, damping_ratio 0 to 0.9",
            names(&ShaperKind::ALL)
        )
    },
    text: |s| ron_text(&s.trajectory.second_shaper),
    assign: |s, v| parse_into(&mut s.trajectory.second_shaper, v),
    check: |s, _, path| match s.trajectory.second_shaper {
        Some(m) => {
            check_range(
                &format!("{path}.frequency_hz"),
                m.frequency_hz,
                0.1,
                1000.0,
                "Hz",
            )?;
            check_range(
                &format!("{path}.damping_ratio"),
                m.damping_ratio,
                0.0,
                0.9,
                "",
            )?;
            Ok(())
        }
        None => Ok(()),
    },
};

// ---------------------------------------------------------------------------------------------
// disturbance

/// `disturbance.kind`.
pub const DISTURBANCE_KIND: Value<Scenario> = Value {
    path: "disturbance.kind",
    unit: "-",
    doc: "what disturbs the run: a force step or pulse, or the dry friction scored against the \
          axis without it",
    allowed: || names(&DisturbanceKind::ALL),
    text: |s| ron_text(&s.disturbance.kind),
    assign: |s, v| parse_into(&mut s.disturbance.kind, v),
    check: no_check,
};
/// `disturbance.acts_on`.
pub const DISTURBANCE_ACTS_ON: Value<Scenario> = Value {
    path: "disturbance.acts_on",
    unit: "-",
    doc: "the mass a force step or pulse acts on",
    allowed: || names(&ForcePoint::ALL),
    text: |s| ron_text(&s.disturbance.acts_on),
    assign: |s, v| parse_into(&mut s.disturbance.acts_on, v),
    check: no_check,
};
/// `disturbance.force_n`.
pub const DISTURBANCE_FORCE_N: Real<Scenario> = Real {
    path: "disturbance.force_n",
    unit: "N",
    doc: "force of the step or pulse, positive along the axis",
    range: Range::new(-1e5, 1e5),
    slider: Slider::linear(-500.0, 500.0),
    get: |s| s.disturbance.force_n,
    get_mut: |s| &mut s.disturbance.force_n,
};
/// `disturbance.delay_after_move_s`.
pub const DISTURBANCE_DELAY_AFTER_MOVE_S: Real<Scenario> = Real {
    path: "disturbance.delay_after_move_s",
    unit: "s",
    doc: "when the step or pulse starts, from the planned move's end (negative: during the move)",
    range: Range::new(-100.0, 100.0),
    slider: Slider::linear(-1.0, 1.0),
    get: |s| s.disturbance.delay_after_move_s,
    get_mut: |s| &mut s.disturbance.delay_after_move_s,
};
/// `disturbance.pulse_duration_s`.
pub const DISTURBANCE_PULSE_DURATION_S: Real<Scenario> = Real {
    path: "disturbance.pulse_duration_s",
    unit: "s",
    doc: "how long a pulse lasts (its force is held at its mean over each sample it covers)",
    range: Range::new(1e-6, 100.0),
    slider: Slider::log(1e-4, 1.0),
    get: |s| s.disturbance.pulse_duration_s,
    get_mut: |s| &mut s.disturbance.pulse_duration_s,
};
/// `disturbance.encoder_noise_m`.
pub const ENCODER_NOISE_M: Optional<Scenario> = Optional {
    path: "disturbance.encoder_noise_m",
    unit: "m",
    doc: "standard deviation of white Gaussian noise on the measured motor position, before the \
          encoder's rounding",
    off: "no noise",
    when_on: 1e-6,
    range: Range::new(1e-12, 1e-2),
    slider: Slider::log(1e-8, 1e-4),
    get: |s| s.disturbance.encoder_noise_m,
    get_mut: |s| &mut s.disturbance.encoder_noise_m,
};
/// `disturbance.noise_seed`.
pub const NOISE_SEED: Count<Scenario> = Count {
    path: "disturbance.noise_seed",
    doc: "seed of the encoder noise (ChaCha8): the same seed, the same noise",
    min: 0,
    max: u8::MAX,
    at_most_points: false,
    get: |s| s.disturbance.noise_seed,
    get_mut: |s| &mut s.disturbance.noise_seed,
};

// ---------------------------------------------------------------------------------------------
// tuning

/// `tuning.industrial.kp_per_s`.
pub const INDUSTRIAL_KP_PER_S: Real<Scenario> = Real {
    path: "tuning.industrial.kp_per_s",
    unit: "1/s",
    doc: "industrial position-loop gain kp",
    range: Range::new(0.01, 1e4),
    slider: Slider::log(0.1, 1000.0),
    get: |s| s.tuning.industrial.kp_per_s,
    get_mut: |s| &mut s.tuning.industrial.kp_per_s,
};
/// `tuning.industrial.kv_a_per_m_per_s`.
pub const INDUSTRIAL_KV_A_PER_M_PER_S: Real<Scenario> = Real {
    path: "tuning.industrial.kv_a_per_m_per_s",
    unit: "A/(m/s)",
    doc: "industrial speed-loop gain kv",
    range: Range::new(0.01, 1e6),
    slider: Slider::log(1.0, 1e4),
    get: |s| s.tuning.industrial.kv_a_per_m_per_s,
    get_mut: |s| &mut s.tuning.industrial.kv_a_per_m_per_s,
};
/// `tuning.industrial.integral_time_s`.
pub const INDUSTRIAL_INTEGRAL_TIME_S: Real<Scenario> = Real {
    path: "tuning.industrial.integral_time_s",
    unit: "s",
    doc: "industrial speed-loop integral time τv",
    range: Range::new(1e-4, 100.0),
    slider: Slider::log(1e-4, 1.0),
    get: |s| s.tuning.industrial.integral_time_s,
    get_mut: |s| &mut s.tuning.industrial.integral_time_s,
};
/// `tuning.industrial.velocity_feedforward`.
pub const INDUSTRIAL_VELOCITY_FEEDFORWARD: Flag<Scenario> = Flag {
    path: "tuning.industrial.velocity_feedforward",
    doc: "add the planner's speed to the industrial speed reference",
    get: |s| s.tuning.industrial.velocity_feedforward,
    get_mut: |s| &mut s.tuning.industrial.velocity_feedforward,
};
/// `tuning.industrial.acceleration_feedforward`.
pub const INDUSTRIAL_ACCELERATION_FEEDFORWARD: Flag<Scenario> = Flag {
    path: "tuning.industrial.acceleration_feedforward",
    doc: "add the current for the planner's acceleration and speed on the rigid model",
    get: |s| s.tuning.industrial.acceleration_feedforward,
    get_mut: |s| &mut s.tuning.industrial.acceleration_feedforward,
};
/// `tuning.cascaded.speed_loop`.
pub const CASCADED_SPEED_LOOP: Value<Scenario> = Value {
    path: "tuning.cascaded.speed_loop",
    unit: "-",
    doc: "the cascade's speed PFC as tuned (`Literal`, eq. 14's points) or following its reference trajectory (`FollowsReference`: one point at h = 1, τ = CLRT/3 as eq. 15 assumes)",
    allowed: || {
        names(&[
            SpeedLoopReading::Literal,
            SpeedLoopReading::FollowsReference,
        ])
    },
    text: |s| ron_text(&s.tuning.cascaded.speed_loop),
    assign: |s, v| parse_into(&mut s.tuning.cascaded.speed_loop, v),
    check: no_check,
};
/// `tuning.composite.speed_loop`.
pub const COMPOSITE_SPEED_LOOP: Value<Scenario> = Value {
    path: "tuning.composite.speed_loop",
    unit: "-",
    doc: "the composite speed PFC as tuned (`Literal`) or following its reference trajectory (`FollowsReference`: one point at h = 1)",
    allowed: || {
        names(&[
            SpeedLoopReading::Literal,
            SpeedLoopReading::FollowsReference,
        ])
    },
    text: |s| ron_text(&s.tuning.composite.speed_loop),
    assign: |s, v| parse_into(&mut s.tuning.composite.speed_loop, v),
    check: no_check,
};
/// `tuning.cascaded.speed_loop_time_constant`.
pub const SPEED_LOOP_TIME_CONSTANT: Value<Scenario> = Value {
    path: "tuning.cascaded.speed_loop_time_constant",
    unit: "-",
    doc: "the speed-loop time constant τ the cascade's position PFC assumes (eq. 15)",
    allowed: || {
        names(&[
            SpeedLoopTimeConstant::FromDesign,
            SpeedLoopTimeConstant::ClrtOverThree,
        ])
    },
    text: |s| ron_text(&s.tuning.cascaded.speed_loop_time_constant),
    assign: |s, v| parse_into(&mut s.tuning.cascaded.speed_loop_time_constant, v),
    check: no_check,
};
/// `tuning.composite.kp_per_s`.
pub const COMPOSITE_KP_PER_S: Real<Scenario> = Real {
    path: "tuning.composite.kp_per_s",
    unit: "1/s",
    doc: "composite position-loop gain kp",
    range: Range::new(0.01, 1e4),
    slider: Slider::log(0.1, 1000.0),
    get: |s| s.tuning.composite.kp_per_s,
    get_mut: |s| &mut s.tuning.composite.kp_per_s,
};
/// `tuning.composite.velocity_feedforward`.
pub const COMPOSITE_VELOCITY_FEEDFORWARD: Flag<Scenario> = Flag {
    path: "tuning.composite.velocity_feedforward",
    doc: "add the planner's speed to the composite speed reference",
    get: |s| s.tuning.composite.velocity_feedforward,
    get_mut: |s| &mut s.tuning.composite.velocity_feedforward,
};
/// `expected`.
pub const EXPECTED: Value<Scenario> = Value {
    path: "expected",
    unit: "-",
    doc: "metrics `check` expects, by key: `{\"cycle_time_s\": (value: 0.95, tolerance: 1e-3)}`",
    allowed: || {
        format!(
            "keys {}; values -1e6 to 1e6, tolerances 0 to 1e6",
            metric_keys().join(", ")
        )
    },
    text: |s| {
        if s.expected.is_empty() {
            "{}".to_owned()
        } else {
            ron_text(&s.expected)
        }
    },
    assign: |s, v| parse_into(&mut s.expected, v),
    check: |s, _, _| expected::validate(&s.expected),
};

// ---------------------------------------------------------------------------------------------
// The fields of every PFC tuning.

/// `clrt_s` of a PFC tuning.
pub const CLRT_S: Real<PfcTuning> = Real {
    path: "clrt_s",
    unit: "s",
    doc: "closed-loop rise time: α = exp(−3·Te/CLRT) (eq. 13)",
    range: Range::from_sample_times(2.0, 10.0),
    slider: Slider::log(1e-3, 1.0),
    get: |t| t.clrt_s,
    get_mut: |t| &mut t.clrt_s,
};
/// `integral_gain` of a PFC tuning.
pub const INTEGRAL_GAIN: Real<PfcTuning> = Real {
    path: "integral_gain",
    unit: "1/s",
    doc: "integral action on the tracking error, 0 for none",
    range: Range::new(0.0, 1e6),
    slider: Slider::linear(0.0, 100.0),
    get: |t| t.integral_gain,
    get_mut: |t| &mut t.integral_gain,
};
/// `coincidence` of a PFC tuning.
pub const COINCIDENCE: Value<PfcTuning> = Value {
    path: "coincidence",
    unit: "-",
    doc: "coincidence points: eq. 14's [CLRT/3, CLRT/2, CLRT]/Te, or explicit sample counts",
    allowed: || {
        format!(
            "`RuleOfThumb`, or `Samples([h1, …])`: 1 to {MAX_POINTS} strictly increasing sample \
             counts from 1 to {MAX_POINT_SAMPLES}"
        )
    },
    text: |t| ron_text(&t.coincidence),
    assign: |t, v| parse_into(&mut t.coincidence, v),
    check: |t, ctx, path| check_points(&t.points(ctx.te_s), path),
};
/// `base_functions` of a PFC tuning.
pub const BASE_FUNCTIONS: Count<PfcTuning> = Count {
    path: "base_functions",
    doc: "number of polynomial base functions nB (eq. 7)",
    min: 1,
    // MAX_BASE_FUNCTIONS is 3, well within a u8.
    max: MAX_BASE_FUNCTIONS as u8,
    at_most_points: true,
    get: |t| t.base_functions,
    get_mut: |t| &mut t.base_functions,
};
/// `setpoint` of a PFC tuning.
pub const SETPOINT: Value<PfcTuning> = Value {
    path: "setpoint",
    unit: "-",
    doc: "future set-point: the planner's exact values, or eq. 10-12's polynomial of degree d",
    allowed: || format!("`Exact`, or `Polynomial(d)` with d from 0 to {MAX_SETPOINT_DEGREE}"),
    text: |t| ron_text(&t.setpoint),
    assign: |t, v| parse_into(&mut t.setpoint, v),
    check: |t, _, path| match t.setpoint {
        SetpointHandling::Exact => Ok(()),
        SetpointHandling::Polynomial(d) => {
            check_count(path, usize::from(d), 0, usize::from(MAX_SETPOINT_DEGREE)).map(|_| ())
        }
    },
};

/// `model` of a PFC tuning.
pub const MODEL: Value<PfcTuning> = Value {
    path: "model",
    unit: "-",
    doc: "the internal model: `Independent` (the paper's), or for a position loop `VelocityRealigned` (its velocity re-aligned on the measured speed each sample, the standard treatment of an integrating model)",
    allowed: || "`Independent`, or `VelocityRealigned` for a position loop".to_owned(),
    text: |t| ron_text(&t.model),
    assign: |t, v| parse_into(&mut t.model, v),
    check: |t, ctx, path| {
        if t.model == ModelAlignment::VelocityRealigned && ctx.integrating == Some(false) {
            return Err(ScenarioError::OutOfRange {
                field: path.to_owned(),
                value: ron_text(&t.model),
                allowed: "`Independent`: a speed loop's first-order model does not integrate"
                    .to_owned(),
            });
        }
        Ok(())
    },
};

fn check_points(points: &[u32], path: &str) -> Result<(), ScenarioError> {
    check_count(path, points.len(), 1, MAX_POINTS)?;
    let increasing = points.windows(2).all(|w| w[0] < w[1]);
    if !increasing
        || points.first().is_some_and(|&p| p == 0)
        || points.last().is_some_and(|&p| p > MAX_POINT_SAMPLES)
    {
        return Err(ScenarioError::OutOfRange {
            field: path.to_owned(),
            value: format!("{points:?}"),
            allowed: format!(
                "1 to {MAX_POINTS} strictly increasing sample counts from 1 to {MAX_POINT_SAMPLES}"
            ),
        });
    }
    Ok(())
}

/// The fields of a PFC tuning, in the order they are checked (the base functions after the
/// points they depend on).
pub const PFC_FIELDS: &[Field<PfcTuning>] = &[
    Field::Real(&CLRT_S),
    Field::Real(&INTEGRAL_GAIN),
    Field::Value(&COINCIDENCE),
    Field::Count(&BASE_FUNCTIONS),
    Field::Value(&SETPOINT),
    Field::Value(&MODEL),
];

/// `tuning.pfc`: the global PFC on the rigid model.
pub const TUNING_PFC: PfcLoop = PfcLoop {
    path: "tuning.pfc",
    get: |s| &s.tuning.pfc,
    get_mut: |s| &mut s.tuning.pfc,
    integrating: true,
};
/// `tuning.cascaded.position`: the cascade's position PFC on eq. 15.
pub const CASCADED_POSITION: PfcLoop = PfcLoop {
    path: "tuning.cascaded.position",
    get: |s| &s.tuning.cascaded.position,
    get_mut: |s| &mut s.tuning.cascaded.position,
    integrating: true,
};
/// `tuning.cascaded.speed`: the cascade's speed PFC on the rigid speed model.
pub const CASCADED_SPEED: PfcLoop = PfcLoop {
    path: "tuning.cascaded.speed",
    get: |s| &s.tuning.cascaded.speed,
    get_mut: |s| &mut s.tuning.cascaded.speed,
    integrating: false,
};
/// `tuning.composite.speed`: the composite strategy's speed PFC.
pub const COMPOSITE_SPEED: PfcLoop = PfcLoop {
    path: "tuning.composite.speed",
    get: |s| &s.tuning.composite.speed,
    get_mut: |s| &mut s.tuning.composite.speed,
    integrating: false,
};

/// Every field, in the order of the checks: the version first, then the sample time (the
/// rise times' bound), the spec, the uncertainty set, the plant, the model, the move, the tunings, the expected
/// metrics.
pub const TABLE: &[Group] = &[
    Group::Fields(&[
        Field::Value(&VERSION),
        Field::Value(&NAME),
        Field::Value(&STRATEGY),
        Field::Real(&SAMPLE_TIME_S),
        Field::Real(&SETTLING_WINDOW_S),
        Field::Real(&OVERSHOOT_LIMIT_M),
        Field::Real(&RINGING_BOUND_M),
        Field::Real(&MOTOR_WINDOW_M),
        Field::Real(&LOAD_WINDOW_M),
        Field::Real(&DWELL_S),
        Field::Optional(&PEAK_CURRENT_HEADROOM),
        Field::Real(&STIFFNESS_FACTOR_MIN),
        Field::Real(&STIFFNESS_FACTOR_MAX),
        Field::Real(&LOAD_MASS_FRACTION_MIN),
        Field::Real(&LOAD_MASS_FRACTION_MAX),
        Field::Real(&DAMPING_FACTOR_MIN),
        Field::Real(&DAMPING_FACTOR_MAX),
        Field::Count(&UNCERTAINTY_SAMPLES),
        Field::Count(&UNCERTAINTY_SEED),
        Field::Real(&M1_KG),
        Field::Real(&M2_KG),
        Field::Flag(&EXTRA_LOAD_ON),
        Field::Real(&EXTRA_LOAD_KG),
        Field::Real(&STIFFNESS_N_PER_M),
        Field::Real(&DAMPING_RATIO),
        Field::Real(&VISCOUS_FRICTION_N_S_PER_M),
        Field::Real(&DRY_FRICTION_N),
        Field::Real(&FORCE_CONSTANT_N_PER_A),
        Field::Real(&CURRENT_LIMIT_A),
        Field::Optional(&CURRENT_LOOP_BANDWIDTH_HZ),
        Field::Optional(&ENCODER_RESOLUTION_M),
        Field::Value(&CHAIN),
        Field::Value(&END_EFFECTOR_MASS),
        Field::Real(&MODEL_MASS_KG),
        Field::Real(&MODEL_VISCOUS_FRICTION_N_S_PER_M),
        Field::Value(&PROFILE),
        Field::Real(&START_M),
        Field::Real(&STROKE_M),
        Field::Real(&MAX_VELOCITY_M_PER_S),
        Field::Real(&MAX_ACCELERATION_M_PER_S2),
        Field::Real(&JERK_TIME_S),
        Field::Value(&SHAPER),
        Field::Real(&SHAPER_FREQUENCY_HZ),
        Field::Flag(&SHAPER_FOLLOWS_LOAD_MODE),
        Field::Real(&SHAPER_DAMPING_RATIO),
        Field::Real(&SHAPER_VIBRATION_TOLERANCE),
        Field::Value(&SECOND_SHAPER),
        Field::Real(&INDUSTRIAL_KP_PER_S),
        Field::Real(&INDUSTRIAL_KV_A_PER_M_PER_S),
        Field::Real(&INDUSTRIAL_INTEGRAL_TIME_S),
        Field::Flag(&INDUSTRIAL_VELOCITY_FEEDFORWARD),
        Field::Flag(&INDUSTRIAL_ACCELERATION_FEEDFORWARD),
    ]),
    Group::Pfc(&TUNING_PFC),
    Group::Fields(&[
        Field::Value(&CASCADED_SPEED_LOOP),
        Field::Value(&SPEED_LOOP_TIME_CONSTANT),
    ]),
    Group::Pfc(&CASCADED_POSITION),
    Group::Pfc(&CASCADED_SPEED),
    Group::Fields(&[
        Field::Real(&COMPOSITE_KP_PER_S),
        Field::Flag(&COMPOSITE_VELOCITY_FEEDFORWARD),
        Field::Value(&COMPOSITE_SPEED_LOOP),
    ]),
    Group::Pfc(&COMPOSITE_SPEED),
    Group::Fields(&[
        Field::Value(&FILTERS_INDUSTRIAL),
        Field::Value(&FILTERS_PFC),
        Field::Value(&FILTERS_CASCADED),
        Field::Value(&FILTERS_COMPOSITE),
        Field::Value(&DISTURBANCE_KIND),
        Field::Value(&DISTURBANCE_ACTS_ON),
        Field::Real(&DISTURBANCE_FORCE_N),
        Field::Real(&DISTURBANCE_DELAY_AFTER_MOVE_S),
        Field::Real(&DISTURBANCE_PULSE_DURATION_S),
        Field::Optional(&ENCODER_NOISE_M),
        Field::Count(&NOISE_SEED),
        Field::Value(&EXPECTED),
    ]),
];

#[cfg(test)]
mod tests {
    use super::*;

    /// The leaf paths of a JSON tree; an enum with data (a one-key object named by its
    /// variant) and the map of expected metrics count as leaves.
    fn leaves(path: &str, value: &serde_json::Value, out: &mut Vec<String>) {
        let variant = |map: &serde_json::Map<String, serde_json::Value>| {
            map.len() == 1 && map.keys().all(|k| k.starts_with(char::is_uppercase))
        };
        match value {
            serde_json::Value::Object(map)
                if ![
                    "expected",
                    "plant.end_effector_mass",
                    "trajectory.second_shaper",
                ]
                .contains(&path)
                    && !variant(map) =>
            {
                for (k, v) in map {
                    leaves(&join(path, k), v, out);
                }
            }
            _ => out.push(path.to_owned()),
        }
    }

    #[test]
    fn every_scenario_field_is_in_the_schema() {
        let mut s = Scenario::default();
        s.plant
            .chain
            .push(crate::engine::model::plant::ChainMass::default());
        s.plant.end_effector_mass = Some(3);
        s.trajectory.second_shaper = Some(crate::engine::model::trajectory::ModeShaper {
            kind: ShaperKind::Zv,
            frequency_hz: 40.0,
            damping_ratio: 0.02,
        });
        for &strategy in Strategy::ALL {
            s.tuning.filters.of_mut(strategy).push(DriveFilter {
                place: crate::engine::model::filter::FilterPlace::CurrentSetpoint,
                filter: FilterConfig::LowPass {
                    frequency_hz: 300.0,
                    damping_ratio: 0.7,
                },
            });
        }
        s.expected.insert(
            "cycle_time_s".to_owned(),
            expected::Expected {
                value: 1.0,
                tolerance: 0.1,
            },
        );
        let tree = serde_json::to_value(&s).expect("a scenario is plain data");
        let mut fields = Vec::new();
        leaves("", &tree, &mut fields);
        fields.sort();
        let mut schema: Vec<String> = entries().iter().map(Entry::path).collect();
        schema.sort();
        assert_eq!(fields, schema, "one schema entry per scenario field");
    }

    #[test]
    fn schema_paths_are_unique() {
        let mut paths: Vec<String> = entries().iter().map(Entry::path).collect();
        let count = paths.len();
        paths.sort();
        paths.dedup();
        assert_eq!(paths.len(), count, "no path twice");
    }

    #[test]
    fn the_defaults_pass_the_checks_and_lie_within_their_sliders() {
        let s = Scenario::default();
        assert_eq!(check(&s), Ok(()), "the default scenario is valid");
        for e in entries() {
            let Some((range, slider)) = e.range().zip(e.slider()) else {
                continue;
            };
            let (min, max) = range.limits(s.simulation.sample_time_s);
            assert!(
                min <= slider.min_si && slider.max_si <= max && slider.min_si < slider.max_si,
                "{}: the slider lies within the allowed range",
                e.path()
            );
            if slider.scale == Scale::Log {
                assert!(
                    slider.min_si > 0.0,
                    "{}: a log slider starts above 0",
                    e.path()
                );
            }
            if let Some(on) = e.when_on() {
                assert!(
                    (min..=max).contains(&on),
                    "{}: the on value is allowed",
                    e.path()
                );
            }
        }
    }

    #[test]
    fn a_rise_time_bound_follows_the_sample_time() {
        let mut s = Scenario::default();
        s.simulation.sample_time_s = 1e-3;
        s.tuning.cascaded.speed.clrt_s = 1.5e-3;
        let err = check(&s).expect_err("CLRT below 2·Te");
        assert_eq!(
            err.to_string(),
            "tuning.cascaded.speed.clrt_s = 0.0015 is out of range (allowed: 0.002 to 10 s)",
            "the bound is 2·Te"
        );
    }

    #[test]
    fn a_stroke_next_to_zero_is_refused_with_the_gap() {
        let mut s = Scenario::default();
        s.trajectory.stroke_m = 1e-7;
        assert_eq!(
            check(&s).expect_err("no length").to_string(),
            "trajectory.stroke_m = 0.0000001 is out of range (allowed: -100 to 100 m, at least \
             1e-6 m away from 0)",
            "same text as before the schema"
        );
    }

    #[test]
    fn nearest_paths_of_a_typo_include_the_field_meant() {
        assert!(
            nearest("plant.m1kg").contains(&"plant.m1_kg".to_owned()),
            "{:?}",
            nearest("plant.m1kg")
        );
        assert!(
            nearest("tuning.pfc.clrt").contains(&"tuning.pfc.clrt_s".to_owned()),
            "{:?}",
            nearest("tuning.pfc.clrt")
        );
    }

    #[test]
    fn table_numbers_are_short() {
        assert_eq!(
            [1e4, 1.27e5, 5e-4, 0.05, 0.07884, -100.0, 0.0, 1e-3, 0.01].map(number),
            [
                "1e4", "1.27e5", "5e-4", "0.05", "0.07884", "-100", "0", "1e-3", "0.01"
            ],
            "short forms"
        );
    }
}
