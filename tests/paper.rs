//! The paper's qualitative results (section 5, Tables 1 and 2) on the default scenario, and the
//! behaviour of the strategies under saturation, friction and load.

use pfc_workbench::engine::control::strategy::Strategy;
use pfc_workbench::engine::model::ideal;
use pfc_workbench::engine::model::trajectory::Profile;
use pfc_workbench::engine::scenario::presets;
use pfc_workbench::engine::scenario::simulate_strategy;
use pfc_workbench::engine::scenario::{CheckedScenario, Scenario};
use pfc_workbench::engine::studies::{Case, Comparison};

fn comparison() -> Comparison {
    Comparison::run(&presets::default_scenario().check().expect("default checks"))
        .expect("comparison runs")
}

fn scenario(edit: impl FnOnce(&mut Scenario)) -> CheckedScenario {
    let mut s = presets::default_scenario();
    edit(&mut s);
    s.check().expect("edited scenario checks")
}

#[test]
fn pfc_and_cascaded_pfc_cut_cycle_time_by_at_least_15_pct() {
    let c = comparison();
    for strategy in [Strategy::Pfc, Strategy::CascadedPfc] {
        let pct = c
            .case(strategy, Profile::BangBangAcceleration, false)
            .and_then(|case| case.relative.cycle_time_pct)
            .expect("settles");
        assert!(
            pct <= -15.0,
            "{strategy:?}: cycle time {pct:+.1} % against the industrial baseline"
        );
    }
}

#[test]
fn jerk_profile_cuts_cascaded_pfc_load_ringing_by_70_pct_against_the_baseline() {
    // The paper's Table 2 (−91 % / −83 %) against the industrial bang-bang-acceleration run; the
    // cut against cascaded PFC's own bang-bang-acceleration run is smaller on the ringing than it
    // was on the peak deflection, whose stretch the smooth profile removes as well.
    let c = comparison();
    for loaded in [false, true] {
        let accel = c
            .case(Strategy::CascadedPfc, Profile::BangBangAcceleration, loaded)
            .expect("case");
        let jerk = c
            .case(Strategy::CascadedPfc, Profile::BangBangJerk, loaded)
            .expect("case");
        let ringing = |c: &Case| c.metrics.load_ringing_m.expect("read");
        let cut = 1.0 - ringing(jerk) / ringing(accel);
        assert!(
            cut >= 0.4,
            "loaded {loaded}: the jerk profile cuts only {:.0} %",
            100.0 * cut
        );
        let against_baseline = jerk.relative.load_ringing_pct.expect("relative figure");
        assert!(
            against_baseline <= -70.0,
            "loaded {loaded}: {against_baseline:+.0} % against the baseline"
        );
    }
}

#[test]
fn global_pfc_stops_short_under_dry_friction_and_more_so_with_more_friction() {
    let c = comparison();
    for profile in [Profile::BangBangAcceleration, Profile::BangBangJerk] {
        let pfc = c
            .case(Strategy::Pfc, profile, false)
            .expect("case")
            .metrics
            .static_error_m;
        let cascaded = c
            .case(Strategy::CascadedPfc, profile, false)
            .expect("case")
            .metrics
            .static_error_m;
        assert!(
            pfc > 0.0,
            "{profile:?}: PFC must stop short of the target, static error {pfc}"
        );
        assert!(
            pfc.abs() >= 10.0 * cascaded.abs(),
            "{profile:?}: PFC {pfc} m vs cascaded {cascaded} m"
        );
    }
    let static_error = |fc: f64| {
        let s = scenario(|s| s.plant.dry_friction_n = fc);
        simulate_strategy(&s, Strategy::Pfc)
            .expect("runs")
            .metrics
            .static_error_m
    };
    let errors: Vec<f64> = [0.0, 1.0, 2.0, 4.0]
        .iter()
        .map(|&fc| static_error(fc))
        .collect();
    assert!(
        errors[0].abs() < 1e-5,
        "no friction, no static error: {}",
        errors[0]
    );
    assert!(
        errors.windows(2).all(|w| w[1] > w[0]),
        "static error grows with friction: {errors:?}"
    );
}

#[test]
fn composite_pfc_is_not_faster_than_pfc() {
    let c = comparison();
    for profile in [Profile::BangBangAcceleration, Profile::BangBangJerk] {
        let pfc = c
            .case(Strategy::Pfc, profile, false)
            .and_then(|c| c.metrics.cycle_time_s)
            .expect("settles");
        let composite = c
            .case(Strategy::CompositePfc, profile, false)
            .and_then(|c| c.metrics.cycle_time_s)
            .expect("settles");
        assert!(
            composite >= pfc,
            "{profile:?}: composite {composite} s vs PFC {pfc} s"
        );
    }
}

#[test]
fn perfect_motor_tracking_without_jerk_leaves_the_load_ringing() {
    // Fig. 10: cascaded PFC tracks the motor well, yet with bang-bang acceleration the load rings
    // about as much as under industrial control; the jerk profile removes it.
    let c = comparison();
    let casc = c
        .case(Strategy::CascadedPfc, Profile::BangBangAcceleration, false)
        .expect("case");
    let ind = c
        .case(Strategy::Industrial, Profile::BangBangAcceleration, false)
        .expect("case");
    assert!(
        casc.metrics.max_tracking_error_m < 0.1 * ind.metrics.max_tracking_error_m,
        "cascaded PFC tracks far better"
    );
    assert!(
        casc.metrics.load_ringing_m > ind.metrics.load_ringing_m.map(|r| 0.2 * r),
        "but the load still rings: {:?} vs {:?}",
        casc.metrics.load_ringing_m,
        ind.metrics.load_ringing_m
    );
}

#[test]
fn comparison_has_sixteen_runs_and_a_zero_baseline() {
    let c = comparison();
    assert_eq!(c.cases.len(), 16, "4 strategies × 2 profiles × 2 loads");
    for loaded in [false, true] {
        let base = c
            .case(Strategy::Industrial, Profile::BangBangAcceleration, loaded)
            .expect("baseline");
        assert_eq!(
            base.relative.cycle_time_pct,
            Some(0.0),
            "the baseline is 0 % against itself"
        );
    }
    let markdown = c.to_markdown();
    assert!(
        markdown.contains("Table 1") && markdown.contains("Table 2"),
        "both tables are printed"
    );
}

#[test]
fn saturated_inner_loop_does_not_wind_up_the_cascade() {
    // A 0.1 m step with the current limited to a third of what it asks: long saturation.
    for strategy in [Strategy::CascadedPfc, Strategy::Industrial] {
        let s = scenario(|s| {
            s.trajectory.profile = Profile::Step;
            s.trajectory.stroke_m = 0.1;
            s.plant.current_limit_a = 10.0;
        });
        let m = simulate_strategy(&s, strategy).expect("runs").metrics;
        assert!(
            m.time_at_current_limit_s > 0.1,
            "{strategy:?} saturates: {} s",
            m.time_at_current_limit_s
        );
        assert!(
            m.motor_overshoot_m < 0.01,
            "{strategy:?}: overshoot {} m after saturation",
            m.motor_overshoot_m
        );
        assert!(
            m.cycle_time_s.is_some_and(|t| t < 1.0),
            "{strategy:?} settles within 1 s: {:?}",
            m.cycle_time_s
        );
    }
}

#[test]
fn pfc_integral_action_reduces_the_dry_friction_static_error() {
    let without = simulate_strategy(&scenario(|_| {}), Strategy::Pfc)
        .expect("runs")
        .metrics
        .static_error_m;
    let with = simulate_strategy(
        &scenario(|s| s.tuning.pfc.integral_gain = 100.0),
        Strategy::Pfc,
    )
    .expect("runs")
    .metrics
    .static_error_m;
    assert!(
        with.abs() < 0.5 * without.abs(),
        "integral {with} m vs none {without} m"
    );
}

#[test]
fn a_fast_current_loop_moves_the_axis_from_its_dry_friction_as_the_ideal_one_does() {
    // An 800 Hz current loop lags by 0.2 ms, against closed loops of some 40 ms: every strategy
    // breaks the motor away from its dry friction, makes the move and settles nearly as with the
    // ideal current loop of the paper.
    for profile in [Profile::BangBangAcceleration, Profile::BangBangJerk] {
        let ideal = scenario(|s| s.trajectory.profile = profile);
        let lagging = scenario(|s| {
            s.trajectory.profile = profile;
            s.plant.current_loop_bandwidth_hz = Some(800.0);
        });
        for &strategy in Strategy::ALL {
            let run = |c: &CheckedScenario| simulate_strategy(c, strategy).expect("runs").metrics;
            let (a, b) = (run(&ideal), run(&lagging));
            let (Some(ta), Some(tb)) = (a.cycle_time_s, b.cycle_time_s) else {
                panic!("{strategy:?}, {profile:?}: settles: ideal {a:?}, lagging {b:?}");
            };
            assert!(
                (tb - ta).abs() <= 0.01 * ta,
                "{strategy:?}, {profile:?}: cycle time {tb} s lagging vs {ta} s ideal"
            );
            assert!(
                (b.static_error_m - a.static_error_m).abs() < 5e-5,
                "{strategy:?}, {profile:?}: static error {} m lagging vs {} m ideal",
                b.static_error_m,
                a.static_error_m
            );
        }
    }
}

#[test]
fn unstable_tuning_is_reported_as_diverged_not_nan() {
    let s = scenario(|s| {
        s.strategy = Strategy::Industrial;
        s.tuning.industrial.kv_a_per_m_per_s = 1e5;
        s.plant.current_limit_a = 1e5;
    });
    let r = simulate_strategy(&s, Strategy::Industrial).expect("runs");
    assert!(
        r.metrics.diverged_at_s.is_some(),
        "a speed gain of 1e5 A/(m/s) must diverge"
    );
    assert!(
        r.metrics.cycle_time_s.is_none(),
        "a diverged run has no cycle time"
    );
    assert!(
        r.traces.motor_pos_m.iter().all(|x| x.is_finite()),
        "no NaN in the traces"
    );
}

/// Why cascaded PFC still rings with the cancelling jerk time: not the damper, not the metric,
/// but the motor, which does not follow the cancelling profile exactly (the closed loop yields
/// to the spring's pull at the load mode), and the dry friction's stick at the end of the move.
#[test]
fn cascaded_pfc_rings_with_the_cancelling_jerk_time_because_its_motor_does_not_track_exactly() {
    let run = |zeta: f64, friction_n: f64| {
        let checked = scenario(|s| {
            s.strategy = Strategy::CascadedPfc;
            s.trajectory.profile = Profile::BangBangJerk;
            s.plant.damping_ratio = zeta;
            s.plant.dry_friction_n = friction_n;
            s.trajectory.jerk_time_s = s.plant.figures().cancelling_jerk_time_s;
        });
        let r = simulate_strategy(&checked, Strategy::CascadedPfc).expect("runs");
        let trajectory = checked.trajectory();
        let ideal = ideal::ringing_m(&checked.get().plant, &trajectory, 1.0, 1e-5);
        (r.metrics.load_ringing_m.expect("read"), ideal)
    };
    let (undamped_frictionless, ideal) = run(0.0, 0.0);
    assert!(
        ideal < 1e-3 * undamped_frictionless,
        "with exact tracking the undamped mode is cancelled ({ideal} m); the closed loop rings \
         at {undamped_frictionless} m"
    );
    let (undamped, _) = run(0.0, 1.0);
    let (damped, _) = run(0.03, 1.0);
    assert!(
        (damped - undamped).abs() < 0.05 * undamped,
        "the damper changes little: {damped} m against {undamped} m"
    );
    assert!(
        undamped > 1.2 * undamped_frictionless,
        "dry friction adds to it: {undamped} m against {undamped_frictionless} m without"
    );
}

/// The reading that makes eq. 15's assumption hold: a speed PFC with one coincidence point one
/// sample ahead closes on the rigid model exactly as its reference trajectory, reaching 95 % of a
/// step at its CLRT (within one sample); the literal eq. 14 points close about 2.5 times slower.
#[test]
fn a_speed_loop_that_follows_its_reference_reaches_95_pct_at_its_clrt() {
    use pfc_workbench::engine::control::strategy::{Controller, SpeedLoopReading};
    for strategy in [Strategy::CascadedPfc, Strategy::CompositePfc] {
        for reading in [
            SpeedLoopReading::Literal,
            SpeedLoopReading::FollowsReference,
        ] {
            let checked = scenario(|s| {
                s.tuning.cascaded.speed_loop = reading;
                s.tuning.composite.speed_loop = reading;
            });
            let s = checked.get();
            let te = s.simulation.sample_time_s;
            let c =
                Controller::new(strategy, &s.tuning, &s.model, &s.plant, te, 0.0).expect("designs");
            let speed = c.designs.inner.expect("a speed PFC");
            let clrt = match strategy {
                Strategy::CascadedPfc => s.tuning.cascaded.speed.clrt_s,
                _ => s.tuning.composite.speed.clrt_s,
            };
            // The closed loop on the first-order model: y(n) = 1 − pⁿ for a unit step.
            let pole = (-te / speed.first_order_closed_loop_time_constant_s()).exp();
            let reaches = (1..100_000)
                .find(|&n| 1.0 - pole.powi(n) >= 0.95)
                .expect("settles");
            let at_s = f64::from(reaches) * te;
            match reading {
                SpeedLoopReading::FollowsReference => assert!(
                    (at_s - clrt).abs() <= te,
                    "{strategy:?}: 95 % at {at_s} s, CLRT {clrt} s"
                ),
                SpeedLoopReading::Literal => assert!(
                    at_s > 2.0 * clrt,
                    "{strategy:?}: the literal loop is slower than its CLRT: {at_s} s"
                ),
            }
        }
    }
}

/// Why composite PFC overshoots: its P position loop closes on a speed loop about as slow as
/// itself. With the speed loop's closed-loop time constant `τ`, the position loop is
/// `τ·s² + s + kp`, damped `ζ = 1/(2·√(kp·τ))`: about 0.5 with the literal speed loop, 0.85 when
/// the speed loop follows its reference (`τ = CLRT/3`), and the overshoot all but goes.
#[test]
fn composite_pfc_overshoots_because_its_position_loop_closes_on_a_speed_loop_as_slow_as_itself() {
    use pfc_workbench::engine::control::strategy::{Controller, SpeedLoopReading};
    let run = |reading: SpeedLoopReading| {
        let checked = scenario(|s| {
            s.strategy = Strategy::CompositePfc;
            s.tuning.composite.speed_loop = reading;
        });
        let s = checked.get();
        let te = s.simulation.sample_time_s;
        let c = Controller::new(
            Strategy::CompositePfc,
            &s.tuning,
            &s.model,
            &s.plant,
            te,
            0.0,
        )
        .expect("designs");
        let tau = c
            .designs
            .inner
            .expect("a speed PFC")
            .first_order_closed_loop_time_constant_s();
        let zeta = 1.0 / (2.0 * (s.tuning.composite.kp_per_s * tau).sqrt());
        let overshoot = simulate_strategy(&checked, Strategy::CompositePfc)
            .expect("runs")
            .metrics
            .motor_overshoot_m;
        (zeta, overshoot)
    };
    let (literal_zeta, literal_overshoot) = run(SpeedLoopReading::Literal);
    let (following_zeta, following_overshoot) = run(SpeedLoopReading::FollowsReference);
    assert!(
        (0.4..0.6).contains(&literal_zeta),
        "the literal loop's damping: {literal_zeta}"
    );
    assert!(following_zeta > 0.8, "following: {following_zeta}");
    assert!(
        following_overshoot < 0.05 * literal_overshoot,
        "overshoot {following_overshoot} m against {literal_overshoot} m"
    );
}

/// The industrial loop's ringing with the jerk profile is not a blurred cancellation: over a sweep
/// of `Tj` it falls steadily, with no dip at the load period, where ideal tracking has its minimum.
#[test]
fn the_industrial_loop_shows_no_dip_at_the_cancelling_jerk_time() {
    use pfc_workbench::engine::studies::{JerkPoint, sweep_jerk_time};
    let checked = scenario(|s| s.strategy = Strategy::Industrial);
    let sweep = sweep_jerk_time(&checked, Strategy::Industrial, 2.0, 21).expect("sweeps");
    let at = |ratio: f64| {
        sweep
            .points
            .iter()
            .find(|p| (p.period_ratio - ratio).abs() < 1e-9)
            .expect("point")
    };
    let (before, at_period, after) = (at(0.9), at(1.0), at(1.1));
    assert!(
        at_period.ideal_ringing_m < before.ideal_ringing_m
            && at_period.ideal_ringing_m < after.ideal_ringing_m,
        "ideal tracking has its minimum at one period"
    );
    let ringing = |p: &JerkPoint| p.load_ringing_m.expect("read");
    assert!(
        ringing(before) > ringing(at_period) && ringing(at_period) > ringing(after),
        "the loop's ringing falls through the period: {} {} {} m",
        ringing(before),
        ringing(at_period),
        ringing(after)
    );
}

/// The integrating model re-aligned on the measured speed: global PFC with the extra load then
/// settles, and its static error under dry friction goes; the literal independent model keeps
/// both defects (the paper's static error, and no settling within the window when loaded).
#[test]
fn global_pfc_with_its_model_realigned_settles_loaded_and_loses_its_static_error() {
    use pfc_workbench::engine::control::pfc::ModelAlignment;
    use pfc_workbench::engine::linear;
    let run = |model: ModelAlignment, loaded: bool| {
        let checked = scenario(|s| {
            s.strategy = Strategy::Pfc;
            s.tuning.pfc.model = model;
            s.plant.extra_load_on = loaded;
        });
        let stable = linear::analyse(&checked, Strategy::Pfc)
            .expect("a linear loop")
            .stable;
        let m = simulate_strategy(&checked, Strategy::Pfc)
            .expect("runs")
            .metrics;
        (m, stable)
    };
    let (literal, _) = run(ModelAlignment::Independent, false);
    let (literal_loaded, _) = run(ModelAlignment::Independent, true);
    let (realigned, stable) = run(ModelAlignment::VelocityRealigned, false);
    let (realigned_loaded, stable_loaded) = run(ModelAlignment::VelocityRealigned, true);
    assert!(stable && stable_loaded, "the re-aligned loops are stable");
    assert!(
        literal.static_error_m > 3e-4,
        "the literal model stops short under dry friction: {} m",
        literal.static_error_m
    );
    assert_eq!(
        literal_loaded.cycle_time_s, None,
        "and does not settle when loaded"
    );
    assert!(
        realigned.static_error_m.abs() < 0.05 * literal.static_error_m,
        "re-aligned: {} m",
        realigned.static_error_m
    );
    assert!(
        realigned_loaded.cycle_time_s.is_some(),
        "re-aligned, the loaded axis settles"
    );
}
