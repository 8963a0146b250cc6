//! The load-ringing metric against constructed motions whose answer is known without the
//! engine: the load's deflection `e = x2 − x1` is integrated here (fourth-order Runge-Kutta on
//! `ë + 2ζω·ė + ω²·e = −ẍ1`, 40 steps a sample) or written in closed form, and the metric must
//! read the oscillation, not the spring's stretch.

use std::f64::consts::TAU;

use pfc_workbench::engine::control::strategy::Strategy;
use pfc_workbench::engine::model::ideal;
use pfc_workbench::engine::model::plant::PlantConfig;
use pfc_workbench::engine::model::trajectory::{Profile, Trajectory, TrajectoryConfig};
use pfc_workbench::engine::run::{Metrics, Scoring, Traces};
use pfc_workbench::engine::scenario::{presets, simulate_strategy};

const TE_S: f64 = 5e-4;

/// The paper's load mode: 20 kg on 1.27e5 N/m.
fn omega() -> f64 {
    (1.27e5_f64 / 20.0).sqrt()
}

fn period() -> f64 {
    TAU / omega()
}

fn scoring(end_s: f64, target_m: f64) -> Scoring {
    Scoring {
        target_m,
        direction: 1.0,
        trajectory_duration_s: end_s,
        motor_window_m: 5e-4,
        load_window_m: 2e-4,
        dwell_s: 0.02,
        overshoot_limit_m: 2e-4,
        current_limit_a: 30.0,
        sample_time_s: TE_S,
        load_mode_period_s: period(),
        further_mode_periods_s: [0.0; 3],
        disturbance_from_s: None,
    }
}

/// Traces of a motor at `motor(t)` and a load deflected by `deflection(t)`, every `TE_S`.
fn traces(samples: usize, motor: impl Fn(f64) -> f64, deflection: &[f64]) -> Traces {
    let t: Vec<f64> = (0..samples).map(|n| n as f64 * TE_S).collect();
    let x1: Vec<f64> = t.iter().map(|&t| motor(t)).collect();
    Traces {
        ref_pos_m: x1.clone(),
        ref_vel_m_s: vec![0.0; samples],
        motor_vel_m_s: vec![0.0; samples],
        load_pos_m: x1.iter().zip(deflection).map(|(x, e)| x + e).collect(),
        load_vel_m_s: vec![0.0; samples],
        current_a: vec![0.0; samples],
        motor_pos_m: x1,
        t_s: t,
    }
}

/// The deflection at every sample for the motor acceleration `accel(t)`, from rest.
fn deflection(samples: usize, zeta: f64, accel: impl Fn(f64) -> f64) -> Vec<f64> {
    let w = omega();
    let f = |t: f64, e: f64, de: f64| (de, -2.0 * zeta * w * de - w * w * e - accel(t));
    let (mut e, mut de) = (0.0, 0.0);
    let sub = 40;
    let h = TE_S / f64::from(sub);
    let mut out = Vec::with_capacity(samples);
    for n in 0..samples {
        out.push(e);
        for k in 0..sub {
            let t = n as f64 * TE_S + f64::from(k) * h;
            let (k1e, k1v) = f(t, e, de);
            let (k2e, k2v) = f(t + h / 2.0, e + h / 2.0 * k1e, de + h / 2.0 * k1v);
            let (k3e, k3v) = f(t + h / 2.0, e + h / 2.0 * k2e, de + h / 2.0 * k2v);
            let (k4e, k4v) = f(t + h, e + h * k3e, de + h * k3v);
            e += h / 6.0 * (k1e + 2.0 * k2e + 2.0 * k3e + k4e);
            de += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
        }
    }
    out
}

fn ringing(m: &Metrics) -> f64 {
    m.load_ringing_m
        .expect("the run lasts more than a load period after the move")
}

#[test]
fn a_long_deceleration_left_through_a_one_period_ramp_reads_no_ringing() {
    // Motor acceleration: a ramp to −a over one load period, −a for ten periods, a ramp back to
    // 0 over one period; the move ends there and the motor rests. The stretch m2·a/k is large
    // all through the deceleration; the one-period ramps leave no oscillation behind.
    let (a, t) = (4.0, period());
    let (entered, left) = (t, 11.0 * t);
    let end = left + t;
    let accel = move |s: f64| {
        if s < 0.0 || s >= end {
            0.0
        } else if s < entered {
            -a * s / t
        } else if s < left {
            -a
        } else {
            -a * (end - s) / t
        }
    };
    let samples = ((end + 0.5) / TE_S) as usize;
    let e = deflection(samples, 0.0, accel);
    let stretch = a / (omega() * omega());
    let largest_deflection = e.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    assert!(
        largest_deflection > 0.9 * stretch,
        "the deceleration stretches the spring: {largest_deflection} m"
    );
    let m = Metrics::compute(&traces(samples, |_| 0.0, &e), &scoring(end, 0.0), None);
    assert!(
        ringing(&m) < 0.02 * stretch,
        "ringing {} m against a stretch of {stretch} m",
        ringing(&m)
    );
    // The same deflection read from half a period earlier, i.e. with the average reaching back
    // into the last ramp, reads its changing stretch: the reason the metric waits.
    let early = Metrics::compute(
        &traces(samples, |_| 0.0, &e),
        &scoring(end - 0.5 * t, 0.0),
        None,
    );
    assert!(
        ringing(&early) > 0.05 * stretch,
        "the ramp read as ringing: {} m",
        ringing(&early)
    );
}

#[test]
fn a_free_oscillation_at_the_load_mode_reads_its_amplitude() {
    let end = 0.3;
    let samples = ((end + 1.0) / TE_S) as usize;
    let amplitude = 5e-5;
    for zeta in [0.0, 0.03] {
        let w = omega();
        let (sigma, wd) = (zeta * w, w * (1.0 - zeta * zeta).sqrt());
        // Ringing since well before the move's end, at the mode, decaying at its rate.
        let free = |t: f64| amplitude * (-sigma * t).exp() * (wd * t + 0.4).sin();
        let e: Vec<f64> = (0..samples).map(|n| free(n as f64 * TE_S)).collect();
        let m = Metrics::compute(&traces(samples, |_| 0.2, &e), &scoring(end, 0.2), None);
        // Its known decay: the largest |e| from half a period after the end, on a fine grid.
        let from = end + 0.5 * TAU / w;
        let expected = (0..200_000)
            .map(|k| free(from + f64::from(k) * 1e-6).abs())
            .fold(0.0, f64::max);
        assert!(
            (ringing(&m) - expected).abs() < 0.01 * expected,
            "ζ = {zeta}: {} m read, {expected} m expected",
            ringing(&m)
        );
        assert!(
            m.load_peak_deflection_after_move_m >= ringing(&m) * 0.99,
            "the peak deflection includes the ringing"
        );
    }
}

#[test]
fn ideal_tracking_reads_the_closed_form_residual_of_the_damped_mode() {
    // A jerk time of one undamped period cancels the undamped mode; on the damped one (ζ = 0.03)
    // it leaves a small residual, which the closed form of `engine::ideal` gives.
    let plant = PlantConfig::default();
    assert!(
        (plant.damping_ratio - 0.03).abs() < 1e-12,
        "the paper's damping"
    );
    let config = TrajectoryConfig {
        profile: Profile::BangBangJerk,
        jerk_time_s: period(),
        ..TrajectoryConfig::default()
    };
    let trajectory = Trajectory::new(&config);
    let end = trajectory.duration_s();
    let samples = ((end + 1.0) / TE_S) as usize;
    let e = deflection(samples, plant.damping_ratio, |t| {
        trajectory.sample(t).acceleration_m_per_s2
    });
    let m = Metrics::compute(
        &traces(samples, |t| trajectory.sample(t).position_m, &e),
        &scoring(end, trajectory.target_m()),
        None,
    );
    let closed_form = ideal::ringing_m(&plant, &trajectory, 1.0, 1e-5);
    let undamped_reference = ideal::residual_vibration_m(
        &PlantConfig {
            damping_ratio: 0.0,
            ..plant.clone()
        },
        &trajectory,
        1.0,
        1e-5,
    );
    assert!(
        closed_form > 1e3 * undamped_reference.max(1e-15),
        "the damped mode keeps a residual ({closed_form} m), the undamped one not \
         ({undamped_reference} m)"
    );
    assert!(
        (ringing(&m) - closed_form).abs() < 0.01 * closed_form,
        "{} m read, {closed_form} m in closed form",
        ringing(&m)
    );
}

#[test]
fn the_industrial_baseline_rings_far_less_than_its_spring_stretches() {
    // The lagging motor still brakes when the plan ends: the peak deflection is its stretch,
    // m2·|ẍ1|/k, and the ringing a small part of it.
    let mut s = presets::for_strategy(Strategy::Industrial)
        .expect("preset")
        .get()
        .clone();
    s.trajectory.profile = Profile::BangBangAcceleration;
    let checked = s.check().expect("checks");
    let r = simulate_strategy(&checked, Strategy::Industrial).expect("runs");
    let end = r.metrics.trajectory_duration_s;
    let n = (end / s.simulation.sample_time_s).ceil() as usize;
    let t = &r.traces;
    let dt = s.simulation.sample_time_s;
    let braking = (t.motor_vel_m_s[n + 1] - t.motor_vel_m_s[n - 1]) / (2.0 * dt);
    let figures = s.plant.figures();
    let stretch = figures.load_mass_kg * braking.abs() / s.plant.stiffness_n_per_m;
    let peak = r.metrics.load_peak_deflection_after_move_m;
    assert!(
        (peak - stretch).abs() < 0.15 * stretch,
        "peak deflection {peak} m, stretch at the plan's end {stretch} m"
    );
    assert!(
        ringing(&r.metrics) < 0.15 * peak,
        "ringing {} m of a peak deflection of {peak} m",
        ringing(&r.metrics)
    );
}
