//! The flexible axis against closed forms: free oscillation, the load mode, dry friction.

use std::f64::consts::TAU;

use nalgebra::SVector;
use pfc_workbench::engine::model::plant::{Plant, PlantConfig, PlantState, V1, V2, X1, X2};

/// Runs `steps` samples with a constant current and records `f(state)` after each.
fn run(
    plant: &Plant,
    state: &mut PlantState,
    current_a: f64,
    steps: usize,
    f: impl Fn(&PlantState) -> f64,
) -> Vec<f64> {
    (0..steps)
        .map(|_| {
            plant.step(state, current_a);
            f(state)
        })
        .collect()
}

/// Mean period from upward zero crossings (linear interpolation) and decay rate from the peaks.
fn period_and_decay(signal: &[f64], dt: f64) -> (f64, f64) {
    let mut crossings = Vec::new();
    for (i, w) in signal.windows(2).enumerate() {
        if w[0] < 0.0 && w[1] >= 0.0 {
            crossings.push((i as f64 + w[0] / (w[0] - w[1])) * dt);
        }
    }
    let periods = (crossings.len() - 1) as f64;
    let period = (crossings[crossings.len() - 1] - crossings[0]) / periods;
    let peak = |from: f64| {
        let start = (from / dt) as usize;
        let len = (period / dt) as usize;
        signal[start..start + len]
            .iter()
            .fold(0.0_f64, |m, v| m.max(*v))
    };
    let (first, last) = (peak(crossings[0]), peak(crossings[crossings.len() - 2]));
    let decay = (first / last).ln() / (periods - 1.0) / period;
    (period, decay)
}

#[test]
fn free_oscillation_matches_analytic_frequency_and_decay() {
    let config = PlantConfig {
        viscous_friction_n_s_per_m: 0.0,
        dry_friction_n: 0.0,
        ..PlantConfig::default()
    };
    let dt = 1e-4;
    let plant = Plant::new(&config, dt);
    let mut x = SVector::zeros();
    x[X2] = 1e-3;
    let mut state = plant.state_from(x, 0.0);
    let relative = run(&plant, &mut state, 0.0, 20_000, |s| s.x[X2] - s.x[X1]);
    // Relative coordinate: reduced mass μ, ω = √(k/μ), ζr = c / (2√(kμ)).
    let (m1, m2, k) = (config.m1_kg, config.m2_kg, config.stiffness_n_per_m);
    let mu = m1 * m2 / (m1 + m2);
    let w = (k / mu).sqrt();
    let zeta = config.damping_n_s_per_m() / (2.0 * (k * mu).sqrt());
    let expected_period = TAU / (w * (1.0 - zeta * zeta).sqrt());
    let (period, decay) = period_and_decay(&relative, dt);
    assert!(
        (period / expected_period - 1.0).abs() < 0.005,
        "period {period} vs {expected_period}"
    );
    assert!(
        (decay / (zeta * w) - 1.0).abs() < 0.005,
        "decay {decay} vs {}",
        zeta * w
    );
    assert!(
        (config.figures().resonance_rad_per_s / w - 1.0).abs() < 1e-12,
        "the figures' resonance is √(k/μ)"
    );
}

#[test]
fn motor_held_by_friction_rings_at_the_load_mode() {
    let config = PlantConfig {
        dry_friction_n: 1e4,
        ..PlantConfig::default()
    };
    let dt = 1e-4;
    let plant = Plant::new(&config, dt);
    let mut x = SVector::zeros();
    x[X2] = 1e-3;
    let mut state = plant.state_from(x, 0.0);
    assert!(state.stuck, "the spring force is far below the friction");
    let load = run(&plant, &mut state, 0.0, 20_000, |s| s.x[X2]);
    assert!(
        state.stuck && state.x[X1] == 0.0,
        "the motor must not move at all"
    );
    let figures = config.figures();
    let w = figures.load_mode_rad_per_s;
    let zeta = config.damping_ratio;
    let (period, decay) = period_and_decay(&load, dt);
    let expected_period = TAU / (w * (1.0 - zeta * zeta).sqrt());
    assert!(
        (period / expected_period - 1.0).abs() < 0.005,
        "period {period} vs {expected_period}"
    );
    assert!(
        (decay / (zeta * w) - 1.0).abs() < 0.005,
        "decay {decay} vs {}",
        zeta * w
    );
    assert!(
        (figures.cancelling_jerk_time_s - TAU / w).abs() < 1e-15,
        "Tj = 2π/√(k/m2)"
    );
}

/// A nearly rigid axis (stiff spring, light load) so that dry friction has a closed form.
fn rigid_config(dry_friction_n: f64) -> PlantConfig {
    PlantConfig {
        m2_kg: 0.1,
        stiffness_n_per_m: 1e7,
        viscous_friction_n_s_per_m: 0.0,
        dry_friction_n,
        ..PlantConfig::default()
    }
}

#[test]
fn coasting_axis_stops_where_dry_friction_says_and_then_sticks() {
    let fc = 5.0;
    let config = rigid_config(fc);
    let dt = 5e-4;
    let plant = Plant::new(&config, dt);
    let v0 = 0.2;
    let mut x = SVector::zeros();
    x[V1] = v0;
    x[3] = v0;
    let mut state = plant.state_from(x, 0.0);
    let m = config.m1_kg + config.m2_kg;
    let stop_time = v0 * m / fc;
    let stop_distance = v0 * v0 * m / (2.0 * fc);
    let speeds = run(
        &plant,
        &mut state,
        0.0,
        (2.0 * stop_time / dt) as usize,
        |s| s.x[V1],
    );
    let stopped_at = speeds
        .iter()
        .position(|v| *v == 0.0)
        .expect("the axis must stop") as f64
        * dt;
    assert!(
        (stopped_at - stop_time).abs() <= dt,
        "stopped at {stopped_at} s, closed form {stop_time} s"
    );
    assert!(
        (state.x[X1] / stop_distance - 1.0).abs() < 1e-3,
        "stopped at {} m, closed form {stop_distance} m",
        state.x[X1]
    );
    let first_stop = speeds.iter().position(|v| *v == 0.0).unwrap_or(0);
    assert!(
        speeds[first_stop..].iter().all(|v| *v == 0.0),
        "no chattering once stopped"
    );
    // Held: a current whose force is half the friction neither moves nor drifts it.
    let held = state.x[X1];
    let positions = run(
        &plant,
        &mut state,
        0.5 * fc / config.force_constant_n_per_a,
        4000,
        |s| s.x[X1],
    );
    assert!(
        positions.iter().all(|x| *x == held),
        "a stuck axis must not drift"
    );
}

#[test]
fn current_above_breakaway_accelerates_by_net_force() {
    let fc = 5.0;
    let config = rigid_config(fc);
    let dt = 5e-4;
    let plant = Plant::new(&config, dt);
    let mut state = plant.rest_state(0.0);
    assert!(state.stuck, "starts held");
    let current = 2.0 * fc / config.force_constant_n_per_a;
    let _ = run(&plant, &mut state, current, 200, |s| s.x[X1]);
    let a = (config.force_constant_n_per_a * current - fc) / (config.m1_kg + config.m2_kg);
    let t = 200.0 * dt;
    assert!(!state.stuck, "breaks away");
    assert!(
        (state.x[X1] / (0.5 * a * t * t) - 1.0).abs() < 1e-3,
        "x = a t²/2 with a = (kf i − fc)/m"
    );
}

#[test]
fn a_lagging_current_loop_breaks_the_motor_away_when_its_current_reaches_the_friction() {
    // A rigid axis held by `fc`, a current step of `2·fc/kf` behind a first-order current loop
    // of time constant `tau`: the force `kf·i(t) = 2·fc·(1 − e^(−t/tau))` reaches `fc` at
    // `tb = tau·ln 2`, after which `m·ẍ = kf·i(t) − fc`.
    let fc = 5.0;
    let bandwidth_hz = 100.0;
    let config = PlantConfig {
        current_loop_bandwidth_hz: Some(bandwidth_hz),
        ..rigid_config(fc)
    };
    let dt = 5e-4;
    let steps = 200;
    let plant = Plant::new(&config, dt);
    let mut state = plant.rest_state(0.0);
    assert!(state.stuck, "starts held");
    let current = 2.0 * fc / config.force_constant_n_per_a;
    let positions = run(&plant, &mut state, current, steps, |s| s.x[X1]);
    assert!(!state.stuck, "breaks away");
    let tau = 1.0 / (TAU * bandwidth_hz);
    let tb = tau * 2.0_f64.ln();
    let force = config.force_constant_n_per_a * current;
    let m = config.m1_kg + config.m2_kg;
    let x = |t: f64| {
        let s = t - tb;
        let lag = (-tb / tau).exp() * s - tau * ((-tb / tau).exp() - (-t / tau).exp());
        ((force - fc) * s * s / 2.0 - force * tau * lag) / m
    };
    let held = positions.iter().take_while(|p| **p == 0.0).count();
    let t_held = held as f64 * dt;
    assert!(
        (t_held - tb).abs() <= dt,
        "held until the current reaches the friction: {t_held} s, tb = {tb} s"
    );
    let t = steps as f64 * dt;
    assert!(
        (positions[steps - 1] / x(t) - 1.0).abs() < 1e-3,
        "x(t) of the lagging force: {} vs {}",
        positions[steps - 1],
        x(t)
    );
}

#[test]
fn current_loop_lag_is_first_order() {
    let config = PlantConfig {
        current_loop_bandwidth_hz: Some(100.0),
        dry_friction_n: 0.0,
        ..PlantConfig::default()
    };
    let dt = 1e-4;
    let plant = Plant::new(&config, dt);
    let mut state = plant.rest_state(0.0);
    let current = run(&plant, &mut state, 1.0, 100, |s| s.x[4]);
    let expected = 1.0 - (-TAU * 100.0 * 100.0 * dt).exp();
    assert!(
        (current[99] - expected).abs() < 1e-9,
        "i(t) = 1 − e^(−ωc t): {} vs {expected}",
        current[99]
    );
}

#[test]
fn encoder_rounds_to_its_resolution() {
    let config = PlantConfig {
        encoder_resolution_m: Some(1e-6),
        ..PlantConfig::default()
    };
    let plant = Plant::new(&config, 5e-4);
    let state = plant.rest_state(0.123_456_7);
    assert!(
        (plant.measure(&state) - 0.123_457).abs() < 1e-12,
        "rounded to the nearest micrometre"
    );
}

/// The pull `k·y + c·ẏ` of the spring and damper on a held motor at time `t_s` after its load
/// left the unstretched spring at `u0` m/s: `y = x2 − x1` swings as the damped load mode.
fn swing_pull_n(config: &PlantConfig, u0: f64, t_s: f64) -> f64 {
    let (k, m2, c) = (
        config.stiffness_n_per_m,
        config.load_mass_kg(),
        config.damping_n_s_per_m(),
    );
    let w = (k / m2).sqrt();
    let zeta = c / (2.0 * (k * m2).sqrt());
    let wd = w * (1.0 - zeta * zeta).sqrt();
    let decay = (-zeta * w * t_s).exp();
    let y = u0 / wd * decay * (wd * t_s).sin();
    let dy = u0 * decay * ((wd * t_s).cos() - zeta * w / wd * (wd * t_s).sin());
    k * y + c * dy
}

/// The first time the swing's pull exceeds `fc`, to 1e-12 s.
fn first_crossing_s(config: &PlantConfig, u0: f64, fc: f64) -> f64 {
    let step = 1e-5;
    let after = (1..100_000)
        .map(|n| f64::from(n) * step)
        .find(|t| swing_pull_n(config, u0, *t) > fc)
        .expect("the pull reaches the friction");
    let (mut lo, mut hi) = (after - step, after);
    while hi - lo > 1e-12 {
        let mid = 0.5 * (lo + hi);
        if swing_pull_n(config, u0, mid) > fc {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    hi
}

/// The largest pull of the first swing [N].
fn peak_pull_n(config: &PlantConfig, u0: f64) -> f64 {
    (0..40_000)
        .map(|n| swing_pull_n(config, u0, f64::from(n) * 1e-6))
        .fold(0.0, f64::max)
}

/// A motor held at `held_at_m` whose load leaves the unstretched spring at `u0` m/s.
fn swinging_load(plant: &Plant, held_at_m: f64, u0: f64) -> PlantState {
    let mut x = SVector::zeros();
    x[X1] = held_at_m;
    x[X2] = held_at_m;
    x[V2] = u0;
    plant.state_from(x, 0.0)
}

#[test]
fn a_swinging_load_breaks_a_held_motor_away_in_the_sample_where_its_pull_exceeds_the_friction() {
    let u0 = 1e-3;
    let base = PlantConfig::default();
    let fc = 0.6 * peak_pull_n(&base, u0);
    let config = PlantConfig {
        dry_friction_n: fc,
        ..base
    };
    let t_break = first_crossing_s(&config, u0, fc);
    let dt = 1e-5;
    let plant = Plant::new(&config, dt);
    for held_at in [0.0, 0.9] {
        let mut state = swinging_load(&plant, held_at, u0);
        assert!(state.stuck, "no pull at the start");
        let samples = (1..=20_000)
            .find(|_| {
                plant.step(&mut state, 0.0);
                !state.stuck || state.x[X1] != held_at
            })
            .expect("the motor breaks away");
        let breaks = f64::from(samples) * dt;
        assert!(
            !state.stuck && breaks - dt < t_break && t_break <= breaks,
            "held at {held_at} m: broke away in the sample ending at {breaks} s, the pull exceeds \
             the friction at {t_break} s"
        );
    }
}

#[test]
fn a_held_motor_stays_held_through_a_swing_whose_pull_stays_within_the_friction() {
    let u0 = 1e-3;
    let base = PlantConfig::default();
    let peak = peak_pull_n(&base, u0);
    let dt = 1e-5;
    for (margin, held) in [(1e-4, true), (-1e-4, false)] {
        let config = PlantConfig {
            dry_friction_n: peak * (1.0 + margin),
            ..base.clone()
        };
        let plant = Plant::new(&config, dt);
        for held_at in [0.0, 0.9] {
            let mut state = swinging_load(&plant, held_at, u0);
            // Five periods of the load mode.
            let positions = run(&plant, &mut state, 0.0, 40_000, |s| s.x[X1]);
            assert_eq!(
                positions.iter().all(|x| *x == held_at),
                held,
                "friction {margin:+e} from the peak pull, held at {held_at} m"
            );
        }
    }
}

/// Kinetic and spring energy of the axis [J].
fn energy_j(config: &PlantConfig, state: &PlantState) -> f64 {
    let x = &state.x;
    0.5 * config.m1_kg * x[V1].powi(2)
        + 0.5 * config.load_mass_kg() * x[V2].powi(2)
        + 0.5 * config.stiffness_n_per_m * (x[X2] - x[X1]).powi(2)
}

#[test]
fn dry_friction_dissipates_its_force_times_the_distance_slid() {
    let fc = 2.0;
    let config = PlantConfig {
        damping_ratio: 0.0,
        viscous_friction_n_s_per_m: 0.0,
        dry_friction_n: fc,
        ..PlantConfig::default()
    };
    let dt = 1e-5;
    let plant = Plant::new(&config, dt);
    let mut x = SVector::zeros();
    x[X2] = 10.0 * fc / config.stiffness_n_per_m;
    let mut state = plant.state_from(x, 0.0);
    assert!(!state.stuck, "the spring pulls ten times the friction");
    let start_j = energy_j(&config, &state);
    let (mut slid_m, mut mode_changes) = (0.0, 0);
    let (mut slowest, mut fastest) = (0.0_f64, 0.0_f64);
    for _ in 0..100_000 {
        let (x1, stuck) = (state.x[X1], state.stuck);
        plant.step(&mut state, 0.0);
        slid_m += (state.x[X1] - x1).abs();
        mode_changes += usize::from(state.stuck != stuck);
        slowest = slowest.min(state.x[V1]);
        fastest = fastest.max(state.x[V1]);
    }
    assert!(
        mode_changes >= 3 && slowest < -0.1 * fastest,
        "stick-slip both ways: {mode_changes} changes, speeds {slowest} to {fastest} m/s"
    );
    let dissipated_j = start_j - energy_j(&config, &state);
    assert!(
        (dissipated_j / (fc * slid_m) - 1.0).abs() < 1e-5,
        "dissipated {dissipated_j} J, fc·distance {} J",
        fc * slid_m
    );
}
