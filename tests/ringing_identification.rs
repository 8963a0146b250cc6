//! The load mode read from the ringing after a move on the engine's own simulation: the
//! deflection, an accelerometer on the load and the load position of an industrial loop that
//! tracks its plan, against the linear closed loop's pole and the plant's closed forms; and the
//! paper's soft loop, which leaves no ringing to read.
//!
//! The loop is the industrial cascade with both feed-forwards (so that the motor stops with the
//! plan, and the bang-bang acceleration's last step leaves the load ringing), a stiff speed loop
//! (`kv` = 2000 A/(m/s), twenty times the paper's: the paper's is too soft to hold the motor at
//! the load's mode, see the last test) and `ζ` = 0.01. Without dry friction the loop is linear
//! once the move has ended, so the ringing is exactly the closed loop's lightly damped mode.

use std::f64::consts::TAU;

use nalgebra::Complex;
use pfc_workbench::engine::control::strategy::Strategy;
use pfc_workbench::engine::identification::{RingingError, RingingFit, load_mode_from_ringing};
use pfc_workbench::engine::linear::{ClosedLoop, LinearController, plant_model};
use pfc_workbench::engine::model::trajectory::Profile;
use pfc_workbench::engine::run::SimResult;
use pfc_workbench::engine::scenario::{CheckedScenario, Scenario, presets, simulate};

/// The window starts this long after the plan's end [s]: the loop's fast modes (a pair at
/// 345 Hz, ζ ≈ 0.5) are long gone, its real modes (36/s and 14/s) mostly.
const AFTER_END_S: f64 = 0.1;

fn stiff_industrial() -> Scenario {
    let mut s = presets::default_scenario();
    s.strategy = Strategy::Industrial;
    s.trajectory.profile = Profile::BangBangAcceleration;
    s.simulation.settling_window_s = 2.0;
    s.plant.damping_ratio = 0.01;
    s.plant.dry_friction_n = 0.0;
    s.tuning.industrial.kv_a_per_m_per_s = 2000.0;
    s.tuning.industrial.velocity_feedforward = true;
    s.tuning.industrial.acceleration_feedforward = true;
    s
}

fn run(s: &Scenario) -> (CheckedScenario, SimResult) {
    let checked = s.clone().check().expect("a valid scenario");
    let result = simulate(&checked).expect("runs");
    assert!(result.metrics.diverged_at_s.is_none(), "the loop is stable");
    (checked, result)
}

/// The closed loop's lightly damped pair: `(frequency [Hz], ζ)` of the pole nearest the load
/// mode, `λ = ln(p)/Te`.
fn closed_loop_mode(checked: &CheckedScenario) -> (f64, f64) {
    let s = checked.get();
    let te = s.simulation.sample_time_s;
    let controller = LinearController::new(checked, s.strategy).expect("a linear controller");
    let poles = ClosedLoop::new(&plant_model(&s.plant, te), &controller)
        .poles()
        .expect("poles");
    let load_mode_hz = s.plant.figures().load_mode_rad_per_s / TAU;
    poles
        .iter()
        .filter(|p| p.im > 0.0)
        .map(|p| {
            let lambda = p.ln() / te;
            (lambda.norm() / TAU, -lambda.re / lambda.norm())
        })
        .min_by(|a, b| {
            (a.0 - load_mode_hz)
                .abs()
                .total_cmp(&(b.0 - load_mode_hz).abs())
        })
        .expect("a complex pair near the load mode")
}

/// The load mode with the motor held by the loop's dynamic stiffness
/// `Z(s) = m1·s² + fv·s + kf·kv·(1 + 1/(τv·s))·(s + kp)` (the cascade, continuous), to first
/// order in `1/Z`: the load on `k + c·s` in series with `Z` has `m2·s² + Kc − Kc²/Z = 0`, so its
/// pole moves from the plant's own `s₀` by `Kc(s₀)²/(Z(s₀)·(2·m2·s₀ + c))`. `(frequency [Hz],
/// ζ)`.
fn held_by_the_loop(s: &Scenario) -> (f64, f64) {
    let (p, tuning) = (&s.plant, &s.tuning.industrial);
    let figures = p.figures();
    let (m2, k, c) = (
        figures.load_mass_kg,
        p.stiffness_n_per_m,
        figures.damping_n_s_per_m,
    );
    let (w0, zeta) = (figures.load_mode_rad_per_s, p.damping_ratio);
    let s0 = Complex::new(-zeta * w0, w0 * (1.0 - zeta * zeta).sqrt());
    let z = p.m1_kg * s0 * s0
        + p.viscous_friction_n_s_per_m * s0
        + p.force_constant_n_per_a
            * tuning.kv_a_per_m_per_s
            * (1.0 + 1.0 / (tuning.integral_time_s * s0))
            * (s0 + tuning.kp_per_s);
    let kc = k + c * s0;
    let pole = s0 + kc * kc / (z * (2.0 * m2 * s0 + c));
    (pole.norm() / TAU, -pole.re / pole.norm())
}

fn fit(result: &SimResult, signal: &[f64]) -> RingingFit {
    let from = result.metrics.trajectory_duration_s + AFTER_END_S;
    load_mode_from_ringing(&result.traces.t_s, signal, from).expect("a ringing to read")
}

fn relative(measured: f64, truth: f64) -> f64 {
    (measured - truth).abs() / truth
}

#[test]
fn the_deflection_after_a_move_rings_at_the_closed_loop_s_load_mode() {
    let s = stiff_industrial();
    let (checked, result) = run(&s);
    let t = &result.traces;
    let deflection: Vec<f64> = t
        .load_pos_m
        .iter()
        .zip(&t.motor_pos_m)
        .map(|(x2, x1)| x2 - x1)
        .collect();
    let ringing = fit(&result, &deflection);
    assert!(ringing.converged, "converged");
    assert!(ringing.periods > 20.0, "{} periods", ringing.periods);
    // The truth of this linear run is the closed loop's pole: only the tails of its other,
    // better damped modes differ from one mode (they make the 0.03 % residual), so the fit
    // reads the pole to a part in 10⁴ (measured: 2e-6 in frequency, 5e-4 in ζ).
    let (pole_hz, pole_zeta) = closed_loop_mode(&checked);
    assert!(
        relative(ringing.frequency_hz.value, pole_hz) < 1e-4,
        "{} Hz against the closed loop's {pole_hz} Hz",
        ringing.frequency_hz.value
    );
    assert!(
        relative(ringing.damping_ratio.value, pole_zeta) < 1e-2,
        "ζ = {} against the closed loop's {pole_zeta}",
        ringing.damping_ratio.value
    );
    assert!(
        relative(ringing.decrement.frequency_hz, pole_hz) < 1e-3
            && relative(ringing.decrement.damping_ratio, pole_zeta) < 2e-2,
        "the decrement's cross-check: {:?}",
        ringing.decrement
    );
    // Against the plant: a loop holding the motor by a finite dynamic stiffness `Z` lowers the
    // load's mode by about ½·Re(k/Z) and damps it by about ½·Im(−k/Z) (with this loop −0.96 %
    // and +0.016 on ζ = 0.01); the first-order closed form agrees with the ringing to its
    // neglected terms, `(k/Z)²` ≈ 1e-3, and the sampling's delay of the speed (`ω·Te/2` of
    // Z's phase, 0.1 % of the frequency and 1.5 % of ζ here): 0.3 % and 5 % are allowed.
    let figures = s.plant.figures();
    let load_mode_hz = figures.load_mode_rad_per_s / TAU;
    let (held_hz, held_zeta) = held_by_the_loop(&s);
    assert!(
        relative(ringing.frequency_hz.value, held_hz) < 3e-3,
        "{} Hz against {held_hz} Hz held by the loop",
        ringing.frequency_hz.value
    );
    assert!(
        relative(ringing.damping_ratio.value, held_zeta) < 5e-2,
        "ζ = {} against {held_zeta} held by the loop",
        ringing.damping_ratio.value
    );
    let shift = ringing.frequency_hz.value / load_mode_hz - 1.0;
    assert!(
        (-0.02..0.0).contains(&shift),
        "the loop lowers √(k/m2) = {load_mode_hz} Hz by 1 to 2 %: {:+.3} %",
        100.0 * shift
    );
}

#[test]
fn an_accelerometer_on_the_load_and_its_position_read_the_same_mode() {
    let s = stiff_industrial();
    let (checked, result) = run(&s);
    let t = &result.traces;
    let figures = s.plant.figures();
    let (k, c, m2) = (
        s.plant.stiffness_n_per_m,
        figures.damping_n_s_per_m,
        figures.load_mass_kg,
    );
    // The accelerometer reads the spring's and the damper's force on the load.
    let spring: Vec<f64> = (0..t.t_s.len())
        .map(|i| {
            (k * (t.motor_pos_m[i] - t.load_pos_m[i])
                + c * (t.motor_vel_m_s[i] - t.load_vel_m_s[i]))
                / m2
        })
        .collect();
    // The load position's second differences, centred (the first and last samples dropped).
    let te = s.simulation.sample_time_s;
    let second: Vec<f64> = t
        .load_pos_m
        .windows(3)
        .map(|x| (x[0] - 2.0 * x[1] + x[2]) / (te * te))
        .collect();
    let (pole_hz, pole_zeta) = closed_loop_mode(&checked);
    let n = t.t_s.len();
    let from = result.metrics.trajectory_duration_s + AFTER_END_S;
    let centred =
        load_mode_from_ringing(&t.t_s[1..n - 1], &second, from).expect("a ringing to read");
    for (name, ringing, frequency, damping) in [
        ("spring force", fit(&result, &spring), 1e-4, 1e-2),
        ("second differences", centred, 1e-4, 1e-2),
        // The load position also carries the motor's settling on its real modes (36/s and
        // 14/s), which the line absorbs only to first order: ten times looser (measured: 6e-5
        // and 1.3 %).
        ("load position", fit(&result, &t.load_pos_m), 1e-3, 5e-2),
    ] {
        assert!(
            relative(ringing.frequency_hz.value, pole_hz) < frequency
                && relative(ringing.damping_ratio.value, pole_zeta) < damping,
            "{name}: {} Hz, ζ = {}, against the closed loop's {pole_hz} Hz, ζ = {pole_zeta}",
            ringing.frequency_hz.value,
            ringing.damping_ratio.value
        );
    }
}

#[test]
fn the_paper_s_soft_loop_leaves_no_load_ringing_to_read() {
    // With the paper's kv = 100 A/(m/s) and no feed-forward the loop does not hold the motor at
    // the load's mode: its closed-loop pairs are at 6.2 Hz (ζ ≈ 0.3) and 16.7 Hz (ζ ≈ 0.17),
    // none near √(k/m2) = 12.68 Hz, and the lagging motor still brakes long after the plan's
    // end. The deflection then has no three periods of one mode's ringing.
    let mut s = stiff_industrial();
    s.tuning.industrial = presets::default_scenario().tuning.industrial;
    let (_, result) = run(&s);
    let t = &result.traces;
    let deflection: Vec<f64> = t
        .load_pos_m
        .iter()
        .zip(&t.motor_pos_m)
        .map(|(x2, x1)| x2 - x1)
        .collect();
    let from = result.metrics.trajectory_duration_s + 0.05;
    let error = load_mode_from_ringing(&t.t_s, &deflection, from).expect_err("no ringing");
    assert!(
        matches!(error, RingingError::NoOscillation { .. }),
        "{error}"
    );
}
