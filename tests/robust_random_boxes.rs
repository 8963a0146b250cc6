//! The property behind a verified worst case: on random uncertainty boxes and strategies, a
//! robust tuning that says it meets the constraints meets them on 200 random plants of its box
//! that an independent search draws (its own generator, each plant built here from the box's
//! definition and simulated again), within the margin the search keeps (2 %).

use std::sync::atomic::AtomicBool;

use pfc_workbench::engine::control::strategy::Strategy as Control;
use pfc_workbench::engine::model::plant::PlantConfig;
use pfc_workbench::engine::scenario::uncertainty::UncertaintyConfig;
use pfc_workbench::engine::scenario::{presets, simulate_strategy};
use pfc_workbench::engine::studies::{AutoTuneConfig, DEFAULT_MARGIN, autotune};
use proptest::prelude::*;
use proptest::test_runner::{RngAlgorithm, RngSeed};
use rand::SeedableRng as _;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

/// How far past a bound a plant the search did not see may go: the margin the search keeps
/// ([`DEFAULT_MARGIN`]), which covers the sampled readings' dependence on where a sample falls.
const RESOLUTION: f64 = DEFAULT_MARGIN;

/// `nominal` at stiffness factor `k`, load fraction `load` ≥ 0 (carried as extra load) and
/// damping factor `z`, from the box's definition.
fn plant_of(nominal: &PlantConfig, k: f64, load: f64, z: f64) -> PlantConfig {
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
