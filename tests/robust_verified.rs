//! A robust optimum holds everywhere inside its uncertainty set, not only at the cases it was
//! searched on: the industrial cascade's co-designed move (whose input shaper's residual ringing
//! is not monotonic in the mode's frequency, so that the corners are not the worst) meets every
//! constraint on an independent 11×11×11 grid of the set, and tunings of every strategy over
//! random boxes meet them on 200 random plants of their box, each plant built here from the
//! box's definition (not by the engine's sampling) and simulated again, within the margin the
//! search keeps (2 %).

use std::sync::atomic::AtomicBool;

use pfc_workbench::engine::control::strategy::Strategy as Control;
use pfc_workbench::engine::model::plant::PlantConfig;
use pfc_workbench::engine::scenario::uncertainty::UncertaintyConfig;
use pfc_workbench::engine::scenario::{Scenario, presets, simulate_strategy};
use pfc_workbench::engine::studies::{
    AutoTuneConfig, AutoTuneResult, DEFAULT_MARGIN, MoveSearch, autotune,
};
use proptest::prelude::*;
use proptest::test_runner::{RngAlgorithm, RngSeed};
use rand::SeedableRng as _;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

/// The plant of `set` at stiffness factor `k`, load fraction `load` (≥ 0: the difference
/// carried as extra load, as the paper's test does) and damping factor `z` around `nominal`,
/// from the set's definition.
fn plant_of(nominal: &PlantConfig, k: f64, load: f64, z: f64) -> PlantConfig {
    assert!(load >= 0.0, "the grid here covers heavier loads only");
    let mut p = nominal.clone();
    p.stiffness_n_per_m *= k;
    p.damping_ratio = (p.damping_ratio * z).min(2.0);
    let total = nominal.load_mass_kg();
    if load > 0.0 {
        p.extra_load_kg = total - nominal.m2_kg + load * total;
        p.extra_load_on = true;
    }
    p
}

/// The constraints `r`'s result breaks on `plant` beyond `tolerance` (a share of each bound),
/// each named with its value; empty when it meets them all.
fn broken(
    r: &AutoTuneResult,
    config: &AutoTuneConfig,
    plant: PlantConfig,
    tolerance: f64,
) -> Vec<String> {
    let s: &Scenario = &r.tuned;
    let m = simulate_strategy(
        &s.with_plant(plant)
            .check()
            .expect("a plant of the set checks"),
        r.strategy,
    )
    .expect("runs")
    .metrics;
    let over = |value: f64, bound: f64| value > bound * (1.0 + tolerance);
    let mut out = Vec::new();
    if over(m.motor_overshoot_m, s.spec.overshoot_limit_m) {
        out.push(format!("overshoot {} m", m.motor_overshoot_m));
    }
    match m.load_ringing_m {
        Some(ringing) if !over(ringing, config.ringing_bound(s)) => {}
        ringing => out.push(format!("ringing {ringing:?} m")),
    }
    if let Some(moves) = &config.moves
        && m.time_at_current_limit_s > moves.max_time_at_current_limit_s
    {
        out.push(format!(
            "{} s at the current limit",
            m.time_at_current_limit_s
        ));
    }
    if let Some(bound) = config.peak_current_bound(s)
        && over(m.peak_current_a, bound)
    {
        out.push(format!("peak current {} A", m.peak_current_a));
    }
    if m.end_effector_ready_time_s.is_none() {
        out.push("never in position".to_owned());
    }
    out
}

/// The set's ranges: stiffness factor, load fraction, damping factor.
fn ranges(set: &UncertaintyConfig) -> [(f64, f64); 3] {
    [
        (set.stiffness_factor_min, set.stiffness_factor_max),
        (set.load_mass_fraction_min, set.load_mass_fraction_max),
        (set.damping_factor_min, set.damping_factor_max),
    ]
}

/// The industrial cascade's robust co-design on the industrial preset: its verification holds,
/// and on an 11×11×11 grid of the default set (1331 plants) the result meets the overshoot limit,
/// the ringing bound, the current limit and comes into position on every plant.
#[test]
fn the_industrial_co_design_meets_every_constraint_on_an_independent_grid_of_the_set() {
    let preset = presets::builtin("industrial").expect("the preset");
    let config = AutoTuneConfig {
        moves: Some(MoveSearch::default()),
        ..AutoTuneConfig::default()
    };
    let r = autotune(
        &preset,
        Control::Industrial,
        &config,
        &|_| {},
        &AtomicBool::new(false),
    )
    .expect("searches");
    let v = r
        .verification
        .as_ref()
        .expect("a robust search is verified");
    println!("{}: {:?}", v.method(), v.worst);
    assert!(v.holds, "{v:?}");
    assert!(r.after.feasible, "{:?}", r.after);
    let [k, load, z] = ranges(&preset.get().uncertainty);
    let at = |(lo, hi): (f64, f64), i: usize| lo + (hi - lo) * i as f64 / 10.0;
    let grid: Vec<(f64, f64, f64)> = (0..11)
        .flat_map(|i| (0..11).flat_map(move |j| (0..11).map(move |l| (i, j, l))))
        .map(|(i, j, l)| (at(k, i), at(load, j), at(z, l)))
        .collect();
    let nominal = &r.tuned.plant;
    let failures: Vec<String> = grid
        .par_iter()
        .filter_map(|&(kf, lf, zf)| {
            let broken = broken(&r, &config, plant_of(nominal, kf, lf, zf), 0.0);
            (!broken.is_empty())
                .then(|| format!("k ×{kf:.2}, load +{lf:.2}, ζ ×{zf:.2}: {broken:?}"))
        })
        .collect();
    assert!(
        failures.is_empty(),
        "{} of 1331 plants break a constraint, e.g. {:?}",
        failures.len(),
        &failures[..failures.len().min(5)]
    );
}

/// How far past a bound a plant the search did not see may go: the margin the search keeps
/// ([`DEFAULT_MARGIN`]), which covers the sampled readings' dependence on where a sample falls.
const RESOLUTION: f64 = DEFAULT_MARGIN;

fn boxes() -> impl Strategy<Value = (UncertaintyConfig, Control)> {
    (
        0.8..1.0_f64,
        1.0..1.25_f64,
        0.0..0.3_f64,
        0.3..1.0_f64,
        1.0..3.0_f64,
        any::<u8>(),
        prop::sample::select(Control::ALL.to_vec()),
    )
        .prop_map(|(k_lo, k_hi, load_hi, z_lo, z_hi, seed, strategy)| {
            (
                UncertaintyConfig {
                    stiffness_factor_min: k_lo,
                    stiffness_factor_max: k_hi,
                    load_mass_fraction_min: 0.0,
                    load_mass_fraction_max: load_hi,
                    damping_factor_min: z_lo,
                    damping_factor_max: z_hi,
                    samples: 4,
                    seed,
                },
                strategy,
            )
        })
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 4,
        max_global_rejects: 64,
        // Each case is a robust search: no shrinking, the same cases every run.
        max_shrink_iters: 0,
        failure_persistence: None,
        rng_algorithm: RngAlgorithm::ChaCha,
        rng_seed: RngSeed::Fixed(38),
        ..ProptestConfig::default()
    })]

    /// A tuning verified to meet its constraints on its box meets them on 200 random plants of
    /// it, within the resolution.
    #[test]
    fn a_verified_tuning_meets_its_constraints_on_random_plants_of_its_box(
        (set, strategy) in boxes()
    ) {
        let mut scenario = presets::builtin("default").expect("the default").get().clone();
        scenario.uncertainty = set.clone();
        let checked = scenario.check().expect("a valid box");
        let config = AutoTuneConfig { max_iterations: 40, restarts: 0, ..AutoTuneConfig::default() };
        let r = autotune(&checked, strategy, &config, &|_| {}, &AtomicBool::new(false))
            .expect("searches");
        let verification = r.verification.as_ref().expect("a robust search is verified");
        prop_assume!(r.after.feasible && verification.holds);
        let mut rng = ChaCha8Rng::seed_from_u64(u64::from(set.seed) + 1000);
        let points: Vec<(f64, f64, f64)> = (0..200)
            .map(|_| {
                (
                    rng.random_range(set.stiffness_factor_min..=set.stiffness_factor_max),
                    rng.random_range(0.0..=set.load_mass_fraction_max),
                    rng.random_range(set.damping_factor_min..=set.damping_factor_max),
                )
            })
            .collect();
        let tuned = &r.tuned;
        let bound = config.ringing_bound(tuned);
        let broken: Vec<String> = points
            .par_iter()
            .filter_map(|&(k, load, z)| {
                let plant = plant_of(&tuned.plant, k, load, z);
                let run = tuned
                    .with_plant(plant)
                    .check()
                    .ok()
                    .and_then(|c| simulate_strategy(&c, strategy).ok());
                let Some(m) = run.map(|r| r.metrics) else {
                    return Some(format!("k ×{k:.3}, load +{load:.3}, ζ ×{z:.3}: does not run"));
                };
                let ringing = m.load_ringing_m.unwrap_or(f64::INFINITY);
                (m.motor_overshoot_m > tuned.spec.overshoot_limit_m * (1.0 + RESOLUTION)
                    || ringing > bound * (1.0 + RESOLUTION)
                    || m.end_effector_ready_time_s.is_none())
                .then(|| format!("k ×{k:.3}, load +{load:.3}, ζ ×{z:.3}: overshoot {} m, ringing {ringing} m", m.motor_overshoot_m))
            })
            .collect();
        prop_assert!(broken.is_empty(), "{:?}: {} of 200 plants: {:?}", strategy, broken.len(), &broken[..broken.len().min(3)]);
    }
}
