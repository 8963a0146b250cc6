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

/// A shaper that follows the plant is designed, when the scenario is checked, for the plant's
/// load mode `√(k/m2)/2π` and damping ratio: a stiffer axis moves it, the extra load (a mismatch
/// the design does not know) does not, and a study of mismatches (`with_plant`) keeps the
/// nominal axis's design, as the controllers keep their model.
#[test]
fn a_shaper_that_follows_the_load_mode_is_designed_for_the_plant_it_is_checked_with() {
    use pfc_workbench::engine::scenario::Scenario;

    let mut s = Scenario::default();
    s.trajectory.shaper = Some(ShaperKind::Zv);
    s.trajectory.shaper_follows_load_mode = true;
    s.trajectory.shaper_frequency_hz = 3.0;
    s.plant.stiffness_n_per_m *= 1.21;
    s.plant.damping_ratio = 0.05;
    let mode_hz = (s.plant.stiffness_n_per_m / s.plant.m2_kg).sqrt() / TAU;
    let checked = s.check().expect("checks");
    let t = &checked.get().trajectory;
    assert!(
        (t.shaper_frequency_hz - mode_hz).abs() < 1e-12,
        "{}",
        t.shaper_frequency_hz
    );
    assert!((t.shaper_frequency_hz - 1.1 * DESIGN_HZ).abs() < 2e-3);
    assert_eq!(t.shaper_damping_ratio, 0.05);

    let mut loaded = s.clone();
    loaded.plant.extra_load_on = true;
    let t2 = loaded.check().expect("checks").get().trajectory.clone();
    assert_eq!(
        t2.shaper_frequency_hz, t.shaper_frequency_hz,
        "the extra load is a mismatch"
    );

    let mut softer = s.plant.clone();
    softer.stiffness_n_per_m *= 0.81;
    let mismatched = checked.get().with_plant(softer).check().expect("checks");
    let t3 = &mismatched.get().trajectory;
    assert!(!t3.shaper_follows_load_mode);
    assert_eq!(
        t3.shaper_frequency_hz, t.shaper_frequency_hz,
        "the nominal design kept"
    );

    // Followed, the ZV shaper cancels the mode it follows (ideal tracking): the shaped move
    // leaves nothing of the bang-bang-acceleration move's residual.
    let p = &checked.get().plant;
    let shaped = residual_amplitude_m(p, &Trajectory::new(t));
    let plain = residual_amplitude_m(
        p,
        &Trajectory::new(&TrajectoryConfig {
            shaper: None,
            ..t.clone()
        }),
    );
    assert!(shaped < 1e-6 * plain, "{shaped} against {plain}");
}

/// On Klipper's basis (designed for ζ 0.1 with a 5 % tolerance, held over ζ 0.05 to 0.2) the
/// bands of ZVD and 2-hump EI are Klipper's published ones to within three points of frequency
/// error, EI's within four, and MZV's 10 % band within three. ZV and MZV lose the rest at the
/// basis's heavily damped end: at ζ 0.2 they leave more than the level at the design frequency
/// itself (ZV over 10 %, MZV over 5 %). Held over ζ 0.05 to 0.15, every published band is met
/// within three points: Klipper's "approx. from 0.05 to 0.2" is nearer 0.15.
#[test]
fn on_klippers_basis_the_bands_are_klippers_published_ones() {
    use pfc_workbench::engine::studies::{
        KlipperRow, ToleranceBand, klipper_basis, klipper_basis_over,
    };

    let within = |points: f64| {
        move |b: Option<ToleranceBand>, published: Option<(f64, f64)>, row: &KlipperRow| {
            let (b, (lo, hi)) = (b.expect("a band"), published.expect("a published band"));
            assert!(
                (b.below_pct - lo).abs() <= points && (b.above_pct - hi).abs() <= points,
                "{:?}: {} against Klipper's {lo} … {hi} %",
                row.kind,
                b.text()
            );
        }
    };
    let near = within(3.0);
    for row in klipper_basis() {
        match row.kind {
            ShaperKind::Zv => {
                assert!(row.band_5pct.is_none() && row.band_10pct.is_none());
                assert!(row.worst_at_design > 0.10, "{}", row.worst_at_design);
                assert!(row.at_design < 1e-12, "ZV cancels its design mode");
            }
            ShaperKind::Mzv => {
                assert!(row.band_5pct.is_none() && row.worst_at_design > 0.05);
                near(row.band_10pct, row.published.1, &row);
            }
            ShaperKind::Ei => {
                // Its 5 % band's upper edge falls to +16.3 % at ζ 0.2.
                within(4.0)(row.band_5pct, row.published.0, &row);
                near(row.band_10pct, row.published.1, &row);
            }
            _ => {
                near(row.band_5pct, row.published.0, &row);
                near(row.band_10pct, row.published.1, &row);
            }
        }
    }
    let to_015: Vec<f64> = (5..=15).map(|k| f64::from(k) / 100.0).collect();
    for row in klipper_basis_over(&to_015) {
        if row.published.0.is_some() {
            near(row.band_5pct, row.published.0, &row);
        }
        near(row.band_10pct, row.published.1, &row);
    }
}

/// The EI shapers' tolerance is what they leave at an undamped design mode; at a damped one
/// Klipper's forms leave less, as the schema says (EI: 4.5 % at ζ 0.03, 3.6 % at ζ 0.1), and
/// the 2-hump EI leaves none at the mode itself.
#[test]
fn the_ei_shapers_leave_what_the_schema_says_at_their_design_mode() {
    use pfc_workbench::engine::model::shaper::Shaper;

    let at = |kind, zeta| Shaper::design(kind, DESIGN_HZ, zeta, 0.05).vibration(DESIGN_HZ, zeta);
    assert!((at(ShaperKind::Ei, 0.0) - 0.05).abs() < 1e-12);
    assert!(
        (at(ShaperKind::Ei, 0.03) - 0.0454).abs() < 1e-4,
        "{}",
        at(ShaperKind::Ei, 0.03)
    );
    assert!(
        (at(ShaperKind::Ei, 0.1) - 0.0355).abs() < 1e-4,
        "{}",
        at(ShaperKind::Ei, 0.1)
    );
    assert!(at(ShaperKind::TwoHumpEi, 0.03) < 1e-12);
}
