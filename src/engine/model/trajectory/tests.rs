//! The planner's unit tests: each profile against its closed form in every case, a mirrored
//! stroke, the shaped move as the sum of shifted moves, a step on target at once.

use approx::assert_relative_eq;

use super::*;
use crate::engine::model::shaper::ShaperKind;

fn config(profile: Profile, stroke: f64, vmax: f64, amax: f64, tj: f64) -> TrajectoryConfig {
    TrajectoryConfig {
        profile,
        start_m: 0.0,
        stroke_m: stroke,
        max_velocity_m_per_s: vmax,
        max_acceleration_m_per_s2: amax,
        jerk_time_s: tj,
        ..TrajectoryConfig::default()
    }
}

/// Checks the profile numerically: ends on target at rest, continuity, limits held.
fn assert_consistent(t: &Trajectory, cfg: &TrajectoryConfig) {
    let n = 20_000;
    let dt = t.duration_s() / f64::from(n);
    let timing = t.timing().expect("a move has a timing");
    let jmax = if timing.jerk_s > 0.0 {
        timing.peak_acceleration_m_per_s2 / timing.jerk_s
    } else {
        0.0
    };
    // The trapezoidal rule is exact to dt³·j/12, and to dt²·a across an acceleration step.
    let tolerance = cfg.max_acceleration_m_per_s2 * dt * dt + jmax * dt.powi(3) + 1e-12;
    let mut prev = t.sample(0.0);
    for i in 1..=n {
        let s = t.sample(dt * f64::from(i));
        assert!(
            s.velocity_m_per_s.abs() <= cfg.max_velocity_m_per_s * (1.0 + 1e-9),
            "vmax exceeded"
        );
        assert!(
            s.acceleration_m_per_s2.abs() <= cfg.max_acceleration_m_per_s2 * (1.0 + 1e-9),
            "amax exceeded"
        );
        assert!(
            (s.position_m - prev.position_m).abs() < 100.0 * dt,
            "position jumps"
        );
        // Speed integrates to position within the trapezoidal rule's error.
        let dp = (s.velocity_m_per_s + prev.velocity_m_per_s) / 2.0 * dt;
        assert!(
            (s.position_m - prev.position_m - dp).abs() < tolerance,
            "speed is not d/dt position"
        );
        prev = s;
    }
    let end = t.sample(t.duration_s() - 1e-12);
    assert_relative_eq!(end.position_m, cfg.stroke_m, epsilon = 1e-9);
    assert!(end.velocity_m_per_s.abs() < 1e-6, "must end at rest");
}

#[test]
fn bang_bang_acceleration_triangular_matches_closed_form() {
    // 0.9 m at 4 m/s² without reaching 2 m/s: T = 2√(d/a).
    let cfg = config(Profile::BangBangAcceleration, 0.9, 2.0, 4.0, 0.0);
    let t = Trajectory::new(&cfg);
    assert_relative_eq!(
        t.duration_s(),
        2.0 * (0.9_f64 / 4.0).sqrt(),
        max_relative = 1e-12
    );
    assert_consistent(&t, &cfg);
}

#[test]
fn bang_bang_acceleration_trapezoidal_matches_closed_form() {
    // T = d/v + v/a when vmax is reached.
    let cfg = config(Profile::BangBangAcceleration, 3.0, 2.0, 4.0, 0.0);
    let t = Trajectory::new(&cfg);
    assert_relative_eq!(t.duration_s(), 3.0 / 2.0 + 2.0 / 4.0, max_relative = 1e-12);
    assert_consistent(&t, &cfg);
}

#[test]
fn bang_bang_jerk_covers_every_case() {
    let cases = [
        // (stroke, vmax, amax, Tj, expected duration)
        (3.0, 2.0, 4.0, 0.08, 3.0 / 2.0 + 2.0 / 4.0 + 0.08), // both limits: T = d/v + v/a + Tj
        (3.0, 0.2, 4.0, 0.08, 3.0 / 0.2 + 2.0 * 0.08),       // vmax only: A = v/Tj, T = d/v + 2Tj
        (0.9, 2.0, 4.0, 0.08, f64::NAN),                     // amax only
        (0.01, 2.0, 4.0, 0.08, 4.0 * 0.08),                  // neither: T = 4Tj
    ];
    for (stroke, vmax, amax, tj, expected) in cases {
        let cfg = config(Profile::BangBangJerk, stroke, vmax, amax, tj);
        let t = Trajectory::new(&cfg);
        if expected.is_finite() {
            assert_relative_eq!(t.duration_s(), expected, max_relative = 1e-12);
        }
        assert_consistent(&t, &cfg);
    }
}

#[test]
fn jerk_profile_amax_only_closed_form() {
    // d = a(Tj + Ta)(2Tj + Ta), T = 4Tj + 2Ta.
    let (d, a, tj) = (0.9_f64, 4.0_f64, 0.08_f64);
    let t = Trajectory::new(&config(Profile::BangBangJerk, d, 2.0, a, tj));
    let timing = t.timing().expect("a move has a timing");
    let ta = timing.acceleration_s;
    assert_relative_eq!(a * (tj + ta) * (2.0 * tj + ta), d, max_relative = 1e-12);
    assert_relative_eq!(timing.peak_acceleration_m_per_s2, a, max_relative = 1e-12);
    assert!(
        timing.peak_velocity_m_per_s < 2.0,
        "vmax must not be reached"
    );
}

#[test]
fn negative_stroke_mirrors_positive() {
    let pos = Trajectory::new(&config(Profile::BangBangJerk, 0.9, 2.0, 4.0, 0.08));
    let neg = Trajectory::new(&config(Profile::BangBangJerk, -0.9, 2.0, 4.0, 0.08));
    for i in 0..100 {
        let ti = f64::from(i) * 0.012;
        assert_relative_eq!(
            pos.sample(ti).position_m,
            -neg.sample(ti).position_m,
            epsilon = 1e-12
        );
    }
}

#[test]
fn zero_jerk_time_is_bang_bang_acceleration() {
    let a = Trajectory::new(&config(Profile::BangBangAcceleration, 0.9, 2.0, 4.0, 0.0));
    let j = Trajectory::new(&config(Profile::BangBangJerk, 0.9, 2.0, 4.0, 0.0));
    assert_relative_eq!(a.duration_s(), j.duration_s(), max_relative = 1e-12);
}

#[test]
fn a_shaped_move_is_the_sum_of_shifted_moves_and_lasts_the_shapers_length_longer() {
    for profile in [Profile::BangBangAcceleration, Profile::BangBangJerk] {
        for kind in ShaperKind::ALL {
            for stroke in [0.01, 0.9, -3.0] {
                let plain = config(profile, stroke, 2.0, 4.0, 0.05);
                let cfg = TrajectoryConfig {
                    shaper: Some(kind),
                    shaper_frequency_hz: 9.0,
                    shaper_damping_ratio: 0.05,
                    ..plain.clone()
                };
                let shaper = cfg.designed_shaper().expect("a move is shaped");
                let (base, shaped) = (Trajectory::new(&plain), Trajectory::new(&cfg));
                assert_relative_eq!(
                    shaped.duration_s(),
                    base.duration_s() + shaper.duration_s(),
                    max_relative = 1e-12
                );
                assert_relative_eq!(shaped.shaper_duration_s(), shaper.duration_s());
                assert_consistent(&shaped, &cfg);
                for i in 0..=997 {
                    let t = shaped.duration_s() * f64::from(i) / 997.0;
                    let sum = |f: fn(Setpoint) -> f64| -> f64 {
                        shaper
                            .amplitudes
                            .iter()
                            .zip(&shaper.times_s)
                            .map(|(a, ti)| a * f(base.sample(t - ti)))
                            .sum()
                    };
                    let s = shaped.sample(t);
                    assert_relative_eq!(s.position_m, sum(|p| p.position_m), epsilon = 1e-12);
                    assert_relative_eq!(
                        s.velocity_m_per_s,
                        sum(|p| p.velocity_m_per_s),
                        epsilon = 1e-11
                    );
                }
            }
        }
    }
}

#[test]
fn a_step_is_not_shaped() {
    let cfg = TrajectoryConfig {
        shaper: Some(ShaperKind::Zvd),
        ..config(Profile::Step, 0.01, 2.0, 4.0, 0.0)
    };
    assert!(cfg.designed_shaper().is_none());
    assert_relative_eq!(Trajectory::new(&cfg).duration_s(), 0.0);
}

#[test]
fn the_default_shaper_frequency_is_the_default_load_mode() {
    let plant = super::super::plant::PlantConfig::default();
    let mode_hz = plant.figures().load_mode_rad_per_s / std::f64::consts::TAU;
    let cfg = TrajectoryConfig::default();
    assert_relative_eq!(cfg.shaper_frequency_hz, mode_hz, max_relative = 1e-4);
    assert_relative_eq!(cfg.shaper_damping_ratio, plant.damping_ratio);
}

#[test]
fn step_is_on_target_at_once() {
    let t = Trajectory::new(&config(Profile::Step, 0.01, 2.0, 4.0, 0.0));
    assert_relative_eq!(t.sample(0.0).position_m, 0.01);
    assert_relative_eq!(t.sample(-1e-3).position_m, 0.0);
}
