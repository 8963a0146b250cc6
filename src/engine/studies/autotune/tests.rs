//! The auto-tuner's own tests: constraints met, never worse than the start, deterministic,
//! cancellable; a co-design within its bounds.

use super::*;
use crate::engine::scenario::presets;
use crate::engine::scenario::simulate_strategy;

/// A search on the nominal plant alone (these tests are about the search, not the set).
fn nominal() -> AutoTuneConfig {
    AutoTuneConfig {
        nominal: true,
        ..AutoTuneConfig::default()
    }
}

fn tune(strategy: Strategy, config: &AutoTuneConfig) -> AutoTuneResult {
    let checked = presets::default_scenario().check().expect("checks");
    autotune(&checked, strategy, config, &|_| {}, &AtomicBool::new(false)).expect("tunes")
}

#[test]
fn tuned_result_meets_its_constraints_and_is_no_worse_than_the_preset() {
    for strategy in [Strategy::CascadedPfc, Strategy::Pfc] {
        let r = tune(
            strategy,
            &AutoTuneConfig {
                ringing_bound_m: Some(1.5e-4),
                ..nominal()
            },
        );
        assert!(
            r.after.cost <= r.before.cost,
            "{strategy:?}: {} s vs {} s",
            r.after.cost,
            r.before.cost
        );
        if r.before.feasible {
            assert!(r.after.feasible, "{strategy:?}: stays feasible");
        }
        if r.after.feasible {
            assert!(
                r.after.motor_overshoot_m <= 2e-4,
                "{strategy:?}: overshoot {}",
                r.after.motor_overshoot_m
            );
            assert!(r.after.load_ringing_m <= 1.5e-4, "{strategy:?}: ringing");
        }
        // The tuned scenario reproduces the score.
        let again = simulate_strategy(&r.tuned.check().expect("checks"), strategy)
            .expect("runs")
            .metrics;
        assert_eq!(
            again.cycle_time_s, r.after.cycle_time_s,
            "{strategy:?}: the result is the tuned scenario's"
        );
    }
}

/// The paper's cascaded PFC tuning overshoots 0.055 mm and rings 14 µm: the search keeps it in
/// position as early as any tuning can, the dwell after the move's end, with no overshoot.
#[test]
fn cascaded_pfc_comes_into_position_as_the_move_ends_within_the_spec() {
    let r = tune(
        Strategy::CascadedPfc,
        &AutoTuneConfig {
            ringing_bound_m: Some(1.5e-4),
            ..nominal()
        },
    );
    assert!(r.after.feasible, "feasible: {:?}", r.after);
    let m = simulate_strategy(&r.tuned.check().expect("checks"), Strategy::CascadedPfc)
        .expect("runs")
        .metrics;
    let earliest = m.trajectory_duration_s + r.tuned.spec.dwell_s;
    let te = r.tuned.simulation.sample_time_s;
    let after = r.after.end_effector_ready_time_s.expect("in position");
    assert!(
        after >= earliest - 1e-12 && after <= earliest + te + 1e-12,
        "ready {after} s, the move ends at {} s",
        m.trajectory_duration_s
    );
    assert!(r.after.motor_overshoot_m < r.before.motor_overshoot_m);
}

#[test]
fn search_is_deterministic_and_an_early_cancel_returns_the_start() {
    let config = AutoTuneConfig {
        max_iterations: 15,
        ..nominal()
    };
    let a = tune(Strategy::Pfc, &config);
    let b = tune(Strategy::Pfc, &config);
    assert_eq!(a.changes, b.changes, "same search, same result");
    let checked = presets::default_scenario().check().expect("checks");
    let r = autotune(
        &checked,
        Strategy::Pfc,
        &config,
        &|_| {},
        &AtomicBool::new(true),
    )
    .expect("runs");
    assert!(
        r.cancelled && r.tuned.tuning == checked.get().tuning,
        "cancelled: the start comes back"
    );
}

/// Cancelled after some simulations, the search offers the best tuning it had seen: no worse
/// than the start, and reproduced by its scenario.
#[test]
fn a_cancelled_search_keeps_the_best_so_far() {
    let checked = presets::default_scenario().check().expect("checks");
    let cancel = AtomicBool::new(false);
    let r = autotune(
        &checked,
        Strategy::CascadedPfc,
        &nominal(),
        &|evaluations| {
            if evaluations >= 12 {
                cancel.store(true, Ordering::Relaxed);
            }
        },
        &cancel,
    )
    .expect("runs");
    assert!(r.cancelled, "cancelled");
    assert!(r.evaluations < 20, "stopped early: {}", r.evaluations);
    assert!(r.after.cost <= r.before.cost, "no worse than the start");
    assert!(
        r.after.cost < r.before.cost,
        "the default cascaded tuning improves within 12 runs: {} vs {}",
        r.after.cost,
        r.before.cost
    );
    let again = simulate_strategy(&r.tuned.check().expect("checks"), Strategy::CascadedPfc)
        .expect("runs")
        .metrics;
    assert_eq!(
        again.cycle_time_s, r.after.cycle_time_s,
        "the tuned scenario's score"
    );
}

#[test]
fn restarts_are_run_and_counted() {
    let r = tune(
        Strategy::CascadedPfc,
        &AutoTuneConfig {
            ringing_bound_m: Some(1.5e-4),
            restarts: 3,
            ..nominal()
        },
    );
    assert_eq!(r.restarts, 3);
    assert!(r.restarts_improved <= r.restarts);
    let single = tune(
        Strategy::CascadedPfc,
        &AutoTuneConfig {
            ringing_bound_m: Some(1.5e-4),
            restarts: 0,
            ..nominal()
        },
    );
    assert!(
        r.after.cost <= single.after.cost,
        "restarting from the best never loses: {} vs {}",
        r.after.cost,
        single.after.cost
    );
    assert!(r.evaluations > single.evaluations);
}

#[test]
fn a_co_design_stays_within_its_bounds_and_constraints() {
    use crate::engine::model::shaper::ShaperKind;
    let moves = MoveSearch {
        suppressors: vec![Suppressor::Shaper(ShaperKind::Zv)],
        max_velocity_m_per_s: 1.5,
        ..MoveSearch::default()
    };
    let checked = presets::default_scenario().check().expect("checks");
    let bound = moves.acceleration_bound(&checked.get().plant);
    // kf·Imax/(m1 + m2) = 20 N/A · 30 A / 50 kg.
    assert!((bound - 12.0).abs() < 1e-12, "{bound}");
    let r = tune(
        Strategy::CascadedPfc,
        &AutoTuneConfig {
            moves: Some(moves),
            ..nominal()
        },
    );
    assert_eq!(r.suppressor, Some(Suppressor::Shaper(ShaperKind::Zv)));
    let t = &r.tuned.trajectory;
    assert_eq!(t.shaper, Some(ShaperKind::Zv));
    assert!(t.max_velocity_m_per_s <= 1.5 && t.max_acceleration_m_per_s2 <= bound);
    assert!(r.after.feasible, "{:?}", r.after);
    assert!(r.after.time_at_current_limit_s == 0.0);
    let before = r.before.end_effector_ready_time_s.expect("settles");
    let after = r.after.end_effector_ready_time_s.expect("settles");
    assert!(after < before, "faster: {after} s vs {before} s");
    let again = simulate_strategy(&r.tuned.check().expect("checks"), Strategy::CascadedPfc)
        .expect("runs")
        .metrics;
    assert_eq!(
        again.end_effector_ready_time_s,
        r.after.end_effector_ready_time_s
    );
}

#[test]
fn a_move_search_with_nothing_to_try_is_refused() {
    let checked = presets::default_scenario().check().expect("checks");
    let config = AutoTuneConfig {
        moves: Some(MoveSearch {
            suppressors: Vec::new(),
            ..MoveSearch::default()
        }),
        ..nominal()
    };
    let err = autotune(
        &checked,
        Strategy::Pfc,
        &config,
        &|_| {},
        &AtomicBool::new(false),
    )
    .expect_err("nothing to search");
    assert!(err.to_string().contains("suppressor"), "{err}");
}

#[test]
fn a_peak_current_bound_keeps_headroom_below_the_limit() {
    use crate::engine::model::shaper::ShaperKind;
    let r = tune(
        Strategy::CascadedPfc,
        &AutoTuneConfig {
            moves: Some(MoveSearch {
                suppressors: vec![Suppressor::Shaper(ShaperKind::Zv)],
                peak_current_bound_a: Some(24.0),
                ..MoveSearch::default()
            }),
            ..nominal()
        },
    );
    assert!(r.after.feasible, "{:?}", r.after);
    assert!(r.after.peak_current_a <= 24.0, "{}", r.after.peak_current_a);
    let margins = r.margins(&AutoTuneConfig {
        moves: Some(MoveSearch {
            peak_current_bound_a: Some(24.0),
            ..MoveSearch::default()
        }),
        ..nominal()
    });
    assert!(margins.peak_current_of_bound.is_some_and(|m| m <= 1.0));
    assert!(margins.peak_current_of_limit <= 0.8 + 1e-12);
}

#[test]
fn a_co_design_keeps_the_second_shaper_on_every_suppressor_it_tries() {
    use crate::engine::model::shaper::ShaperKind;
    use crate::engine::model::trajectory::ModeShaper;
    let mut s = presets::builtin("gantry_two_modes")
        .expect("the preset")
        .get()
        .clone();
    let second = ModeShaper {
        kind: ShaperKind::Zv,
        frequency_hz: 40.2,
        damping_ratio: 0.02,
    };
    s.trajectory.second_shaper = Some(second);
    let config = AutoTuneConfig {
        moves: Some(MoveSearch::default()),
        ..nominal()
    };
    let plans = plans(&s, Strategy::CascadedPfc, &config);
    assert_eq!(plans.len(), Suppressor::all().len());
    for plan in &plans {
        assert_eq!(plan.base.trajectory.second_shaper, Some(second));
        assert_eq!(
            plan.base.trajectory.shaper,
            plan.suppressor.and_then(|p| match p {
                Suppressor::Shaper(kind) => Some(kind),
                _ => None,
            })
        );
    }
}
