//! The co-design of the move and the tuning: on the default axis, with the speed kept at most 2 m/s
//! and the acceleration bounded only by what the 30 A current limit allows, the fastest cascaded
//! PFC move beats the paper-tuned one in end-effector ready time by at least 20 %, within every
//! constraint, checked by simulating the result again; searched over the uncertainty set, the
//! fastest move meets the constraints on every plant of the set.

use std::sync::atomic::AtomicBool;

use pfc_workbench::engine::control::strategy::Strategy;
use pfc_workbench::engine::scenario::{presets, simulate_strategy};
use pfc_workbench::engine::studies::{AutoTuneConfig, MoveSearch, fastest_moves};

#[test]
fn the_co_designed_cascaded_pfc_move_is_at_least_20_percent_faster_within_every_constraint() {
    let paper = presets::builtin("cascaded_pfc").expect("the preset");
    let start = simulate_strategy(&paper, Strategy::CascadedPfc)
        .expect("runs")
        .metrics;
    let start_ready = start
        .end_effector_ready_time_s
        .expect("the paper's move settles");
    let config = AutoTuneConfig {
        moves: Some(MoveSearch::default()),
        nominal: true,
        ..AutoTuneConfig::default()
    };
    let results = fastest_moves(
        &paper,
        Strategy::ALL,
        &config,
        &|_| {},
        &AtomicBool::new(false),
    )
    .expect("searches");
    assert_eq!(results.len(), 4, "one row per strategy");
    for r in &results {
        // Simulated again from the tuned scenario alone: the numbers are the scenario's.
        let tuned = r.tuned.check().expect("the tuned scenario checks");
        let m = simulate_strategy(&tuned, r.strategy).expect("runs").metrics;
        let t = &r.tuned.trajectory;
        let plant = &r.tuned.plant;
        assert!(t.max_velocity_m_per_s <= 2.0, "{:?}: speed", r.strategy);
        let allowed =
            plant.force_constant_n_per_a * plant.current_limit_a / (plant.m1_kg + plant.m2_kg);
        assert!(
            t.max_acceleration_m_per_s2 <= allowed,
            "{:?}: acceleration",
            r.strategy
        );
        assert_eq!(
            m.time_at_current_limit_s, 0.0,
            "{:?}: never clipped",
            r.strategy
        );
        assert!(
            m.peak_current_a <= plant.current_limit_a,
            "{:?}",
            r.strategy
        );
        assert!(m.overshoot_within_spec, "{:?}: overshoot", r.strategy);
        assert!(
            m.load_ringing_m
                .is_some_and(|x| x <= config.ringing_bound(&r.tuned)),
            "{:?}: ringing {:?}",
            r.strategy,
            m.load_ringing_m
        );
        assert_eq!(
            m.end_effector_ready_time_s,
            r.after.end_effector_ready_time_s
        );
        assert!(r.after.feasible && r.after.cost <= r.before.cost);
    }
    let cascaded = results
        .iter()
        .find(|r| r.strategy == Strategy::CascadedPfc)
        .expect("cascaded PFC");
    let ready = cascaded.after.end_effector_ready_time_s.expect("settles");
    assert!(
        ready <= 0.8 * start_ready,
        "co-designed {ready} s against the paper's {start_ready} s"
    );
}

/// The default co-design holds over the uncertainty set (stiffness ±10 %, load +0..+20 %,
/// damping ×0.5..×2, corners and samples): the move it writes, simulated again on each of the
/// set's plants, stays within the overshoot limit, the ringing bound and the current limit, and
/// its slowest ready time at most the one reported as the worst case (which covers the plants the
/// verification found).
#[test]
fn the_robust_fastest_move_meets_every_constraint_on_every_plant_of_the_set() {
    let paper = presets::builtin("cascaded_pfc").expect("the preset");
    let config = AutoTuneConfig {
        moves: Some(MoveSearch::default()),
        ..AutoTuneConfig::default()
    };
    let results = fastest_moves(
        &paper,
        &[Strategy::CascadedPfc],
        &config,
        &|_| {},
        &AtomicBool::new(false),
    )
    .expect("searches");
    let r = &results[0];
    assert_eq!(r.cases, 17);
    assert!(r.after.feasible, "{:?}", r.after);
    let plants = r.tuned.uncertainty.plants(&r.tuned.plant);
    let mut slowest: f64 = 0.0;
    for (i, plant) in plants.into_iter().enumerate() {
        let case = r.tuned.with_plant(plant);
        let m = simulate_strategy(&case.check().expect("checks"), r.strategy)
            .expect("runs")
            .metrics;
        assert!(
            m.overshoot_within_spec,
            "case {i}: overshoot {}",
            m.motor_overshoot_m
        );
        assert!(
            m.load_ringing_m
                .is_some_and(|x| x <= config.ringing_bound(&r.tuned)),
            "case {i}: ringing {:?}",
            m.load_ringing_m
        );
        assert_eq!(m.time_at_current_limit_s, 0.0, "case {i}: never clipped");
        slowest = slowest.max(m.end_effector_ready_time_s.expect("in position"));
    }
    // The worst case reported covers the plants the verification found too.
    assert!(
        r.after
            .end_effector_ready_time_s
            .is_some_and(|t| slowest <= t)
    );
    assert!(
        r.after_nominal.end_effector_ready_time_s <= r.after.end_effector_ready_time_s,
        "the nominal plant is one of the cases"
    );
}
