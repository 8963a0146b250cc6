//! Disturbance rejection: a disturbed run against the same run without the disturbance, the linear
//! loop with the disturbances as inputs, and the sensitivity functions against the textbook loop
//! algebra and closed forms.

use std::f64::consts::TAU;

use nalgebra::Complex;
use pfc_workbench::engine::control::strategy::Strategy;
use pfc_workbench::engine::linear::{
    DisturbanceLoop, LOAD_FORCE, LOAD_POSITION, LinearController, MOTOR_FORCE, MOTOR_POSITION,
    analyse, plant_model, plant_model_with_forces, unit_circle_point,
};
use pfc_workbench::engine::model::disturbance::{DisturbanceKind, ForcePoint};
use pfc_workbench::engine::run::SimResult;
use pfc_workbench::engine::scenario::presets::default_scenario;
use pfc_workbench::engine::scenario::{CheckedScenario, Scenario, simulate_strategy};

/// The default scenario with every nonlinearity off: no dry friction, a current limit never
/// reached, no encoder rounding.
fn linear_scenario() -> Scenario {
    let mut s = default_scenario();
    s.plant.dry_friction_n = 0.0;
    s.plant.current_limit_a = 1e5;
    s.plant.encoder_resolution_m = None;
    s
}

fn check(s: &Scenario) -> CheckedScenario {
    s.clone().check().expect("valid scenario")
}

fn run(s: &Scenario, strategy: Strategy) -> SimResult {
    let r = simulate_strategy(&check(s), strategy).expect("runs");
    assert_eq!(r.metrics.diverged_at_s, None, "{strategy:?} stays bounded");
    r
}

/// The disturbed run's motor and load positions and current minus the undisturbed run's.
fn deviation(s: &Scenario, strategy: Strategy) -> [Vec<f64>; 3] {
    let disturbed = run(s, strategy);
    // The same disturbance with no force and no noise: the undisturbed run, as long.
    let mut calm = s.clone();
    calm.disturbance.force_n = 0.0;
    calm.disturbance.encoder_noise_m = None;
    let calm = run(&calm, strategy);
    assert_eq!(calm.traces.len(), disturbed.traces.len(), "as long");
    let n = disturbed.traces.len();
    let diff = |a: &[f64], b: &[f64]| -> Vec<f64> { (0..n).map(|i| a[i] - b[i]).collect() };
    let (d, c) = (&disturbed.traces, &calm.traces);
    [
        diff(&d.motor_pos_m, &c.motor_pos_m),
        diff(&d.load_pos_m, &c.load_pos_m),
        diff(&d.current_a, &c.current_a),
    ]
}

fn largest(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

fn with_force(kind: DisturbanceKind, on: ForcePoint, force_n: f64) -> Scenario {
    let mut s = linear_scenario();
    s.disturbance.kind = kind;
    s.disturbance.acts_on = on;
    s.disturbance.force_n = force_n;
    s.disturbance.delay_after_move_s = 0.15;
    s.disturbance.pulse_duration_s = 0.0123;
    s
}

#[test]
fn the_linear_loop_is_what_the_simulation_deviates_by_with_the_nonlinear_elements_off() {
    for &strategy in Strategy::ALL {
        for (kind, on, noise) in [
            (DisturbanceKind::ForceStep, ForcePoint::Load, None),
            (DisturbanceKind::ForcePulse, ForcePoint::Motor, None),
            (DisturbanceKind::ForcePulse, ForcePoint::Load, Some(2e-6)),
        ] {
            let mut s = with_force(kind, on, 80.0);
            s.disturbance.encoder_noise_m = noise;
            let [motor, load, current] = deviation(&s, strategy);
            let checked = check(&s);
            let trajectory = checked.trajectory();
            let d = checked.disturbance(&trajectory).expect("disturbed");
            let controller = LinearController::new(&checked, strategy).expect("controller");
            let te = s.simulation.sample_time_s;
            let closed = DisturbanceLoop::new(&plant_model_with_forces(&s.plant, te), &controller);
            let noise: Vec<f64> = d.noise().map_or_else(
                || vec![0.0; motor.len()],
                |mut n| (0..motor.len()).map(|_| n.next_m()).collect(),
            );
            let linear = closed.run(|n| d.forces_at(n), |n| noise[n], motor.len());
            for (name, sim, lin) in [
                ("motor", &motor, &linear.motor_pos_m),
                ("load", &load, &linear.load_pos_m),
                ("current", &current, &linear.current_a),
            ] {
                let scale = largest(lin);
                assert!(scale > 0.0, "{strategy:?} {kind:?} {name}: a response");
                let gap = sim
                    .iter()
                    .zip(lin)
                    .fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
                assert!(
                    gap <= 1e-9 * scale,
                    "{strategy:?} {kind:?} on {on:?}, noise {noise:?}, {name}: {gap:e} of {scale:e}"
                );
            }
        }
    }
}

#[test]
fn the_disturbance_scores_are_the_deviations_they_name() {
    for &strategy in Strategy::ALL {
        let mut s = with_force(DisturbanceKind::ForceStep, ForcePoint::Load, 150.0);
        s.plant = default_scenario().plant;
        let [motor, load, _] = deviation(&s, strategy);
        let r = run(&s, strategy);
        let m = &r.metrics;
        let te = s.simulation.sample_time_s;
        let from_s = r.metrics.trajectory_duration_s + 0.15;
        let from = (0..motor.len())
            .find(|&n| n as f64 * te >= from_s)
            .expect("the step is inside the run");
        assert!(
            motor[..from].iter().all(|&x| x == 0.0),
            "{strategy:?}: no deviation before the step"
        );
        assert_eq!(m.disturbance_motor_deviation_m, Some(largest(&motor)));
        assert_eq!(m.disturbance_load_deviation_m, Some(largest(&load)));
        let peak_current = largest(&r.traces.current_a[from..]);
        assert_eq!(m.disturbance_peak_current_a, Some(peak_current));
        let (motor_window, load_window) = (s.spec.motor_window_m, s.spec.load_window_m);
        let back = (0..motor.len())
            .rev()
            .find(|&n| motor[n].abs() > motor_window || load[n].abs() > load_window)
            .map_or(from, |n| n + 1);
        assert_eq!(
            m.disturbance_recovery_s,
            (back < motor.len()).then_some(back as f64 * te - from_s),
            "{strategy:?}: recovery"
        );
    }
}

#[test]
fn a_held_force_on_the_load_stretches_the_spring_by_force_over_stiffness() {
    // At rest under a constant force F on the load, the spring carries all of it:
    // x2 − x1 = F/k, whatever the controller, once the loop has settled.
    let force = 120.0;
    for &strategy in Strategy::ALL {
        let mut s = with_force(DisturbanceKind::ForceStep, ForcePoint::Load, force);
        s.simulation.settling_window_s = 4.0;
        let [motor, load, current] = deviation(&s, strategy);
        let last = motor.len() - 1;
        let stretch = load[last] - motor[last];
        let expected = force / s.plant.stiffness_n_per_m;
        assert!(
            (stretch - expected).abs() < 1e-3 * expected,
            "{strategy:?}: stretch {stretch:e} vs F/k {expected:e}"
        );
        // The motor then holds the force: kf·Δi = −F.
        let held = -force / s.plant.force_constant_n_per_a;
        assert!(
            (current[last] - held).abs() < 1e-3 * held.abs(),
            "{strategy:?}: current {} vs −F/kf {held}",
            current[last]
        );
    }
    // With the speed loop's integral, the industrial cascade brings the motor back, and the
    // load too when the stretch F/k is inside the load's window (0.2 mm): 20 N stretch it by
    // 0.16 mm, 40 N by 0.31 mm.
    let recovers = |force_n| {
        let s = with_force(DisturbanceKind::ForceStep, ForcePoint::Load, force_n);
        run(&s, Strategy::Industrial)
            .metrics
            .disturbance_recovery_s
            .is_some()
    };
    assert!(recovers(20.0), "recovers within the load's window");
    assert!(!recovers(40.0), "held beyond the load's window");
}

#[test]
fn the_load_force_responses_are_the_textbook_loop_algebra() {
    // x1/F = P_F1/(1 + L), x2/F = P_F2 + P_u2·K·x1/F, with L = −K·P_u1: the loop closed with the
    // disturbances as inputs against the open-loop responses, at frequencies across the band.
    let s = check(&linear_scenario());
    let te = s.get().simulation.sample_time_s;
    let plant = plant_model_with_forces(&s.get().plant, te);
    for &strategy in Strategy::ALL {
        let controller = LinearController::new(&s, strategy).expect("controller");
        let closed = DisturbanceLoop::new(&plant, &controller);
        for f in [0.2, 3.0, 12.7, 15.6, 80.0, 600.0] {
            let z = unit_circle_point(f, te);
            let p = plant.response_at(z).expect("regular");
            let k = controller.feedback().response_at(z).expect("regular")[(0, 0)];
            let one = Complex::new(1.0, 0.0);
            let l = -(k * p[(0, 0)]);
            let x1 = p[(0, 2)] / (one + l);
            let x2 = p[(1, 2)] + p[(1, 0)] * k * x1;
            for (name, expected, got) in [
                ("x1/F", x1, closed.response(MOTOR_POSITION, LOAD_FORCE, f)),
                ("x2/F", x2, closed.response(LOAD_POSITION, LOAD_FORCE, f)),
            ] {
                assert!(
                    (got - expected).norm() <= 1e-8 * expected.norm(),
                    "{strategy:?} {name} at {f} Hz: {got} vs {expected}"
                );
            }
            // A force on the motor is a current: x1/F_motor = (x1/i)/kf·S.
            let x1_motor = p[(0, 0)] / s.get().plant.force_constant_n_per_a / (one + l);
            let got = closed.response(MOTOR_POSITION, MOTOR_FORCE, f);
            assert!(
                (got - x1_motor).norm() <= 1e-8 * x1_motor.norm(),
                "{strategy:?} x1/F_motor at {f} Hz"
            );
        }
    }
}

#[test]
fn the_pi_cascade_rejects_a_slow_force_as_its_integral_says() {
    // With the speed loop's integral, a slow force on the motor leaves x1/F ≈ τv·jω/(kf·kv·kp)
    // (the rigid axis at low frequency: i ≈ −kv·kp·x/(τv·s)).
    let s = check(&linear_scenario());
    let t = &s.get().tuning.industrial;
    let kf = s.get().plant.force_constant_n_per_a;
    let a = analyse(&s, Strategy::Industrial).expect("analysis");
    let closed = DisturbanceLoop::new(
        &plant_model_with_forces(&s.get().plant, s.get().simulation.sample_time_s),
        &a.controller,
    );
    for f in [1e-3, 3e-3] {
        let expected = t.integral_time_s * TAU * f / (kf * t.kv_a_per_m_per_s * t.kp_per_s);
        let got = closed.response(MOTOR_POSITION, MOTOR_FORCE, f).norm();
        assert!(
            (got - expected).abs() < 1e-2 * expected,
            "at {f} Hz: {got:e} vs {expected:e} m/N"
        );
    }
    // And T = 1 − S, KS = K·S on the analysis grid; the peaks are the curves' largest values.
    let sens = &a.sensitivities;
    for (s_point, t_point) in a.sensitivity.iter().zip(&sens.complementary).step_by(37) {
        let f = s_point.frequency_hz;
        let z = unit_circle_point(f, a.controller.system.sample_time_s);
        let p = plant_model(&s.get().plant, a.controller.system.sample_time_s)
            .response_at(z)
            .expect("regular")[(0, 0)];
        let k = a.controller.feedback().response_at(z).expect("regular")[(0, 0)];
        let l = -(k * p);
        let expected_t = 20.0 * (l / (Complex::new(1.0, 0.0) + l)).norm().log10();
        assert!(
            (t_point.magnitude_db - expected_t).abs() < 1e-6,
            "T at {f} Hz"
        );
    }
    let peak_db = sens
        .complementary
        .iter()
        .map(|p| p.magnitude_db)
        .fold(f64::NEG_INFINITY, f64::max);
    let refined_db = 20.0 * sens.peaks.complementary.value.log10();
    assert!(
        refined_db >= peak_db && refined_db < peak_db + 0.1,
        "Mt {refined_db} dB: the grid's largest {peak_db} dB, refined"
    );
}

#[test]
fn dry_friction_as_the_disturbance_is_nothing_without_friction() {
    let mut s = default_scenario();
    s.disturbance.kind = DisturbanceKind::DryFriction;
    let with = run(&s, Strategy::Pfc);
    assert!(
        with.metrics.disturbance_motor_deviation_m.unwrap_or(0.0) > 0.0,
        "the paper's light friction moves global PFC off its frictionless run"
    );
    s.plant.dry_friction_n = 0.0;
    let without = run(&s, Strategy::Pfc);
    assert_eq!(without.metrics.disturbance_motor_deviation_m, Some(0.0));
    assert_eq!(without.metrics.disturbance_recovery_s, Some(0.0));
}

#[test]
fn the_industrial_effort_peaks_at_nyquist_where_the_speed_loop_differences_the_position() {
    // At z = −1: K = −kv·(kp + 2/Te)·(1 − Te/(2τv)), and the ZOH plant is all but zero there
    // (a rigid axis's ZOH has its zero at z = −1 exactly), so S ≈ 1 and
    // max|KS| ≈ kv·(kp + 2/Te)·(1 − Te/(2τv)) at f = 1/(2·Te).
    let s = check(&linear_scenario());
    let te = s.get().simulation.sample_time_s;
    let t = &s.get().tuning.industrial;
    let a = analyse(&s, Strategy::Industrial).expect("analysis");
    let peak = a.sensitivities.peaks.control_effort_a_per_m;
    let expected =
        t.kv_a_per_m_per_s * (t.kp_per_s + 2.0 / te) * (1.0 - te / (2.0 * t.integral_time_s));
    assert!(
        (peak.value - expected).abs() < 1e-4 * expected,
        "{} vs {expected} A/m",
        peak.value
    );
    assert!(
        (peak.frequency_hz - 0.5 / te).abs() < 1e-9 / te,
        "at Nyquist: {} Hz",
        peak.frequency_hz
    );
}
