//! Input shapers on the move, against closed forms: with the motor following the shaped move
//! exactly (`engine::model::ideal`), the load's residual oscillation relative to the unshaped
//! move's is each shaper's vibration function, and a jerk pulse's is the |sinc| law of eq. 3.

use std::f64::consts::TAU;

use pfc_workbench::engine::model::ideal::residual_amplitude_m;
use pfc_workbench::engine::model::plant::PlantConfig;
use pfc_workbench::engine::model::shaper::{ShaperKind, jerk_pulse_vibration};
use pfc_workbench::engine::model::trajectory::{Profile, Trajectory, TrajectoryConfig};

/// The default plant with its load mode moved to `mode_hz` (through the stiffness) and damping
/// ratio `zeta`.
fn plant(mode_hz: f64, zeta: f64) -> PlantConfig {
    let p = PlantConfig::default();
    PlantConfig {
        stiffness_n_per_m: p.m2_kg * (TAU * mode_hz).powi(2),
        damping_ratio: zeta,
        ..p
    }
}

const DESIGN_HZ: f64 = 12.683;

#[test]
fn the_shaped_residual_over_the_unshaped_is_each_shapers_vibration_function() {
    let mut worst: f64 = 0.0;
    for kind in ShaperKind::ALL {
        for zeta in [0.0, 0.03, 0.1] {
            for error in [-0.5, -0.3, -0.1, -0.02, 0.0, 0.05, 0.2, 0.5] {
                let real_hz = DESIGN_HZ * (1.0 + error);
                let p = plant(real_hz, zeta);
                for (profile, stroke_m) in [
                    (Profile::BangBangAcceleration, 0.9),
                    (Profile::BangBangAcceleration, 3.0),
                    (Profile::BangBangJerk, 0.9),
                ] {
                    let unshaped = TrajectoryConfig {
                        profile,
                        stroke_m,
                        // Not a cancelling jerk time, so that the unshaped move rings.
                        jerk_time_s: 0.031,
                        ..TrajectoryConfig::default()
                    };
                    let shaped = TrajectoryConfig {
                        shaper: Some(kind),
                        shaper_frequency_hz: DESIGN_HZ,
                        shaper_damping_ratio: zeta,
                        ..unshaped.clone()
                    };
                    let ratio = residual_amplitude_m(&p, &Trajectory::new(&shaped))
                        / residual_amplitude_m(&p, &Trajectory::new(&unshaped));
                    let expected = shaped
                        .designed_shaper()
                        .expect("a move is shaped")
                        .vibration(real_hz, zeta);
                    let gap = (ratio - expected).abs();
                    worst = worst.max(gap);
                    assert!(
                        gap < 1e-6,
                        "{kind:?}, ζ {zeta}, mode {error:+}, {profile:?} {stroke_m} m: \
                         ratio {ratio} against {expected}"
                    );
                }
            }
        }
    }
    assert!(worst > 0.0, "the comparison ran");
}

#[test]
fn a_zero_vibration_shaper_tuned_to_the_exact_undamped_mode_cancels_it_to_rounding() {
    let p = plant(DESIGN_HZ, 0.0);
    for kind in [ShaperKind::Zv, ShaperKind::Zvd, ShaperKind::Mzv] {
        let unshaped = TrajectoryConfig {
            profile: Profile::BangBangAcceleration,
            ..TrajectoryConfig::default()
        };
        let shaped = TrajectoryConfig {
            shaper: Some(kind),
            shaper_frequency_hz: DESIGN_HZ,
            shaper_damping_ratio: 0.0,
            ..unshaped.clone()
        };
        let left = residual_amplitude_m(&p, &Trajectory::new(&shaped));
        let before = residual_amplitude_m(&p, &Trajectory::new(&unshaped));
        assert!(
            left < 1e-10 * before,
            "{kind:?}: {left} m left of {before} m"
        );
    }
}

#[test]
fn a_jerk_pulse_leaves_the_sinc_law_of_the_acceleration_step_it_replaces() {
    // Both limits reached (3 m at 2 m/s and 4 m/s²): the jerk move is the acceleration move
    // convolved with a box of width Tj, so their residuals differ by the pulse's vibration.
    for zeta in [0.0, 0.03, 0.1] {
        let p = plant(DESIGN_HZ, zeta);
        let accel = TrajectoryConfig {
            profile: Profile::BangBangAcceleration,
            stroke_m: 3.0,
            ..TrajectoryConfig::default()
        };
        let before = residual_amplitude_m(&p, &Trajectory::new(&accel));
        for periods in [0.13, 0.5, 0.77, 1.0, 1.5, 2.0, 2.31] {
            let tj = periods / DESIGN_HZ;
            let jerk = TrajectoryConfig {
                profile: Profile::BangBangJerk,
                jerk_time_s: tj,
                ..accel.clone()
            };
            let ratio = residual_amplitude_m(&p, &Trajectory::new(&jerk)) / before;
            let expected = jerk_pulse_vibration(tj, DESIGN_HZ, zeta);
            assert!(
                (ratio - expected).abs() < 1e-6,
                "ζ {zeta}, Tj {periods} periods: {ratio} against {expected}"
            );
            if zeta == 0.0 {
                let x = std::f64::consts::PI * periods;
                let sinc = (x.sin() / x).abs();
                assert!(
                    (expected - sinc).abs() < 1e-12,
                    "{expected} against |sinc| {sinc}"
                );
            }
        }
    }
}
