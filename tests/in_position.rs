//! The end-effector ready time is when the axis is in position as a drive signals it: the move
//! has ended, the motor is inside its window and the load inside its own, both for the dwell, and
//! they stay so. Proved on constructed motions, each written in closed form here and scored by
//! the engine's metrics: a 1 mm stroke that is inside the window halfway through, the default
//! move whose last jerk pulse lies inside the motor's window, a load that rings out of its window
//! after the motor has settled, a motor that leaves its window during the dwell.

use std::f64::consts::TAU;

use pfc_workbench::engine::model::trajectory::{Trajectory, TrajectoryConfig};
use pfc_workbench::engine::run::{Metrics, Scoring, Traces};
use pfc_workbench::engine::scenario::SpecConfig;

const TE_S: f64 = 5e-4;

/// The default spec's windows and dwell for a move to `target_m` ending at `end_s`.
fn scoring(target_m: f64, end_s: f64) -> Scoring {
    let spec = SpecConfig::default();
    Scoring {
        target_m,
        direction: 1.0,
        trajectory_duration_s: end_s,
        motor_window_m: spec.motor_window_m,
        load_window_m: spec.load_window_m,
        dwell_s: spec.dwell_s,
        overshoot_limit_m: spec.overshoot_limit_m,
        current_limit_a: 30.0,
        sample_time_s: TE_S,
        load_mode_period_s: 0.078_85,
        further_mode_periods_s: [0.0; 3],
        disturbance_from_s: None,
    }
}

/// `samples` samples of a motor at `motor(t)` following a reference `reference(t)`, with the
/// load at `load(t)`.
fn traces(
    samples: usize,
    reference: impl Fn(f64) -> f64,
    motor: impl Fn(f64) -> f64,
    load: impl Fn(f64) -> f64,
) -> Traces {
    let t: Vec<f64> = (0..samples).map(|n| n as f64 * TE_S).collect();
    Traces {
        ref_pos_m: t.iter().map(|&t| reference(t)).collect(),
        ref_vel_m_s: vec![0.0; samples],
        motor_pos_m: t.iter().map(|&t| motor(t)).collect(),
        motor_vel_m_s: vec![0.0; samples],
        load_pos_m: t.iter().map(|&t| load(t)).collect(),
        load_vel_m_s: vec![0.0; samples],
        current_a: vec![0.0; samples],
        t_s: t,
    }
}

/// The first sample at or after `t_s`.
fn sample_at_or_after(t_s: f64) -> f64 {
    (t_s / TE_S - 1e-9).ceil() * TE_S
}

/// A move of `stroke_m` with the default limits and jerk time, its end and its target.
fn planned(stroke_m: f64) -> (Trajectory, f64, f64) {
    let move_ = Trajectory::new(&TrajectoryConfig {
        stroke_m,
        ..TrajectoryConfig::default()
    });
    let (end, target) = (move_.duration_s(), move_.target_m());
    (move_, end, target)
}

#[test]
fn a_one_millimetre_stroke_is_in_position_only_once_the_move_has_ended_and_the_dwell_passed() {
    let (move_, end, target) = planned(1e-3);
    let at = |t: f64| move_.sample(t).position_m;
    // Tracked exactly, motor and load together: inside ±0.5 mm of the target from half-way on.
    let halfway = (0..)
        .map(|n| f64::from(n) * TE_S)
        .find(|&t| (at(t) - target).abs() <= 5e-4)
        .expect("the move reaches the window");
    assert!(
        halfway < 0.6 * end,
        "the motor is in its window long before the move ends ({halfway} s of {end} s)"
    );
    let samples = ((end + 0.5) / TE_S) as usize;
    let m = Metrics::compute(&traces(samples, at, at, at), &scoring(target, end), None);
    let dwell = SpecConfig::default().dwell_s;
    assert_eq!(
        m.end_effector_ready_time_s,
        Some(sample_at_or_after(end + dwell)),
        "in position the dwell after the move's end ({end} s), not half-way ({halfway} s)"
    );
}

#[test]
fn a_motor_inside_its_window_during_the_last_jerk_pulse_is_not_in_position_before_the_move_ends() {
    let (move_, end, target) = planned(0.9);
    let tj = TrajectoryConfig::default().jerk_time_s;
    let at = |t: f64| move_.sample(t).position_m;
    // The last jerk pulse covers a·Tj²/6 = 4 mm; its last 39 ms lie inside the 0.5 mm window,
    // with the motor still moving.
    let inside_from = end - (6.0 * 5e-4 * tj / 4.0_f64).cbrt();
    assert!(
        (at(inside_from + 1e-3) - target).abs() < 5e-4
            && move_.sample(inside_from + 1e-3).velocity_m_per_s > 1e-3,
        "inside the window and still moving during the last jerk pulse"
    );
    // The load follows, deflected by the spring's stretch under the braking: inside its
    // 0.2 mm window only once the acceleration has died out.
    let load = |t: f64| at(t) - 20.0 / 1.27e5 * move_.sample(t).acceleration_m_per_s2;
    let samples = ((end + 0.5) / TE_S) as usize;
    let m = Metrics::compute(&traces(samples, at, at, load), &scoring(target, end), None);
    let dwell = SpecConfig::default().dwell_s;
    assert_eq!(
        m.end_effector_ready_time_s,
        Some(sample_at_or_after(end + dwell)),
        "in position the dwell after the move's end"
    );
    assert!(
        m.cycle_time_first_entry_s.is_some_and(|c| c < end),
        "the paper's literal cycle time reads the motor's first entry, before the move ends: {:?}",
        m.cycle_time_first_entry_s
    );
}

#[test]
fn a_load_ringing_out_of_its_window_is_in_position_the_dwell_after_its_last_swing_out() {
    // The motor stands on the target from 1 s on; the load rings about it at the load mode,
    // from 0.4 mm (inside the motor's window, twice the load's), decaying with ζ = 0.03.
    let (end, target) = (1.0, 0.9);
    let (omega, zeta) = (TAU / 0.078_85, 0.03);
    let load = move |t: f64| {
        let tau = (t - end).max(0.0);
        target + 4e-4 * (-zeta * omega * tau).exp() * (omega * tau).cos()
    };
    let samples = ((end + 1.5) / TE_S) as usize;
    let traces = traces(samples, |_| target, |_| target, load);
    let m = Metrics::compute(&traces, &scoring(target, end), None);
    let window = SpecConfig::default().load_window_m;
    // Its swings stay outside its window until the envelope has decayed to 0.2 mm:
    // e^{−ζωτ} = 1/2 at τ = ln 2/(ζω) = 0.29 s; the last sample outside is found in the trace.
    let last_out = (0..samples)
        .rev()
        .find(|&n| (traces.load_pos_m[n] - target).abs() > window)
        .expect("the load swings out");
    let last_out_s = last_out as f64 * TE_S;
    assert!(
        (last_out_s - end - 2.0_f64.ln() / (zeta * omega)).abs() < 0.08,
        "the last swing out at {last_out_s} s, about a period from the envelope's crossing"
    );
    let dwell = SpecConfig::default().dwell_s;
    // Between its last swings the load stays inside for longer than the dwell: a drive's
    // in-position signal would rise there and fall again.
    let first_after = (end / TE_S).ceil() as usize;
    let mut longest_inside = 0;
    let mut run = 0;
    for n in first_after..last_out {
        run = if (traces.load_pos_m[n] - target).abs() > window {
            0
        } else {
            run + 1
        };
        longest_inside = longest_inside.max(run);
    }
    assert!(
        longest_inside as f64 * TE_S > dwell,
        "an inside stretch of {} samples before the last swing out",
        longest_inside
    );
    assert_eq!(
        m.end_effector_ready_time_s,
        Some(sample_at_or_after(last_out_s + TE_S + dwell)),
        "in position the dwell after the load's last swing out of its window"
    );
    assert_eq!(
        m.load_settling_time_s,
        Some((last_out + 1) as f64 * TE_S),
        "the load settles in its own window"
    );
}

#[test]
fn a_motor_that_leaves_its_window_during_the_dwell_starts_the_dwell_again() {
    let (end, target) = (0.5, 0.1);
    // Inside from the move's end, out for one sample 10 ms later, inside for good after it.
    let out_at = end + 0.01;
    let motor = move |t: f64| {
        if (t - out_at).abs() < 0.25 * TE_S {
            target + 6e-4
        } else {
            target
        }
    };
    let samples = ((end + 0.2) / TE_S) as usize;
    let m = Metrics::compute(
        &traces(samples, |_| target, motor, |_| target),
        &scoring(target, end),
        None,
    );
    let dwell = SpecConfig::default().dwell_s;
    assert_eq!(
        m.end_effector_ready_time_s,
        Some(sample_at_or_after(out_at + TE_S + dwell)),
        "the dwell counted again from the sample after the excursion"
    );
}

#[test]
fn a_run_that_ends_within_the_dwell_is_not_in_position() {
    let (end, target) = (0.5, 0.1);
    let dwell = SpecConfig::default().dwell_s;
    let samples = ((end + 0.5 * dwell) / TE_S) as usize;
    let m = Metrics::compute(
        &traces(samples, |_| target, |_| target, |_| target),
        &scoring(target, end),
        None,
    );
    assert_eq!(
        m.end_effector_ready_time_s, None,
        "the dwell has not passed when the run ends"
    );
}
