//! Every mode suppressed in the move: two shapers convolved, or the jerk time on the dominant mode
//! with a shaper on the other, leave each of the gantry's two modes under 10 % of the unshaped
//! move's residual under ideal tracking; the modal residual they are read by is the two-mass closed
//! form on one mode.

use pfc_workbench::engine::control::strategy::Strategy;
use pfc_workbench::engine::model::ideal::{modal_residuals_m, residual_amplitude_m};
use pfc_workbench::engine::model::plant::{Mode, PlantConfig};
use pfc_workbench::engine::model::shaper::ShaperKind;
use pfc_workbench::engine::model::trajectory::{ModeShaper, Profile, Trajectory, TrajectoryConfig};
use pfc_workbench::engine::scenario::presets;
use pfc_workbench::engine::studies::{SuppressionConfig, Suppressor, suppression_study};

fn gantry() -> (PlantConfig, TrajectoryConfig) {
    let s = presets::builtin("gantry_two_modes")
        .expect("the preset")
        .get()
        .clone();
    (s.plant, s.trajectory)
}

/// Each held mode's residual of `config`'s move on `plant`.
fn residuals(plant: &PlantConfig, config: &TrajectoryConfig) -> Vec<(Mode, f64)> {
    modal_residuals_m(plant, &Trajectory::new(config))
}

#[test]
fn on_one_mode_the_modal_residual_is_the_two_mass_closed_form() {
    let plant = PlantConfig::default();
    for profile in [Profile::BangBangAcceleration, Profile::BangBangJerk] {
        for tj in [0.02, 0.05, 0.11] {
            let config = TrajectoryConfig {
                profile,
                jerk_time_s: tj,
                ..TrajectoryConfig::default()
            };
            let modal = residuals(&plant, &config);
            assert_eq!(modal.len(), 1);
            let closed = residual_amplitude_m(&plant, &Trajectory::new(&config));
            assert!(
                (modal[0].1 - closed).abs() <= 1e-9 * closed.max(1e-9),
                "{profile:?}, Tj {tj}: {} vs {closed}",
                modal[0].1
            );
        }
    }
}

#[test]
fn two_mode_suppressors_leave_each_mode_under_a_tenth_of_the_unshaped_move() {
    let (plant, trajectory) = gantry();
    let modes = plant.clamped_modes(true);
    assert_eq!(modes.len(), 2, "{modes:?}");
    let (low, high) = (modes[0], modes[1]);
    let unshaped = TrajectoryConfig {
        profile: Profile::BangBangAcceleration,
        shaper: None,
        second_shaper: None,
        ..trajectory.clone()
    };
    let reference = residuals(&plant, &unshaped);
    assert!(reference.iter().all(|(_, r)| *r > 1e-6), "{reference:?}");
    let on = |kind, m: Mode| ModeShaper {
        kind,
        frequency_hz: m.frequency_hz,
        damping_ratio: m.damping_ratio,
    };
    let two_shapers = |first: ShaperKind, second: ShaperKind| TrajectoryConfig {
        shaper: Some(first),
        shaper_frequency_hz: low.frequency_hz,
        shaper_damping_ratio: low.damping_ratio,
        second_shaper: Some(on(second, high)),
        ..unshaped.clone()
    };
    let jerk_and_shaper = TrajectoryConfig {
        profile: Profile::BangBangJerk,
        jerk_time_s: 1.0 / low.frequency_hz,
        second_shaper: Some(on(ShaperKind::Zv, high)),
        ..unshaped.clone()
    };
    let cases = [
        ("ZV ⊗ ZV", two_shapers(ShaperKind::Zv, ShaperKind::Zv)),
        ("ZVD ⊗ EI", two_shapers(ShaperKind::Zvd, ShaperKind::Ei)),
        ("MZV ⊗ ZVD", two_shapers(ShaperKind::Mzv, ShaperKind::Zvd)),
        ("jerk time ⊗ ZV", jerk_and_shaper),
    ];
    eprintln!("unshaped: {reference:?}");
    for (name, config) in &cases {
        let left = residuals(&plant, config);
        eprintln!(
            "{name}: the move {:.1} ms longer",
            1e3 * (Trajectory::new(config).duration_s() - Trajectory::new(&unshaped).duration_s())
        );
        for ((mode, r), (_, r0)) in left.iter().zip(&reference) {
            let share = r / r0;
            eprintln!(
                "{name}: {:.2} Hz keeps {:.4} %",
                mode.frequency_hz,
                100.0 * share
            );
            assert!(
                share < 0.1,
                "{name}: {:.2} Hz keeps {share:.3}",
                mode.frequency_hz
            );
        }
    }
    // One shaper on the dominant mode alone leaves the second as it was, or worse.
    let one = TrajectoryConfig {
        second_shaper: None,
        ..two_shapers(ShaperKind::Zv, ShaperKind::Zv)
    };
    let left = residuals(&plant, &one);
    assert!(left[0].1 / reference[0].1 < 1e-3, "ZV cancels its mode");
    assert!(
        left[1].1 / reference[1].1 > 0.5,
        "the second mode keeps {:.2} of its residual",
        left[1].1 / reference[1].1
    );
}

#[test]
fn the_designer_reads_each_modes_robustness_as_the_ratio_of_its_modal_residuals() {
    let mut scenario = presets::builtin("gantry_two_modes")
        .expect("the preset")
        .get()
        .clone();
    let modes = scenario.plant.clamped_modes(true);
    let (low, high) = (modes[0], modes[1]);
    // Both limits reached (3 m at 2 m/s and 4 m/s²), so that the jerk move is the acceleration
    // move convolved with the jerk pulse, as the shapers' moves are with their shapers.
    scenario.trajectory.stroke_m = 3.0;
    scenario.trajectory.shaper_frequency_hz = low.frequency_hz;
    scenario.trajectory.shaper_damping_ratio = low.damping_ratio;
    scenario.trajectory.second_shaper = Some(ModeShaper {
        kind: ShaperKind::Zv,
        frequency_hz: high.frequency_hz,
        damping_ratio: high.damping_ratio,
    });
    let checked = scenario.check().expect("checks");
    let study = suppression_study(
        &checked,
        Strategy::CascadedPfc,
        &SuppressionConfig {
            strategy_steps: 3,
            ..SuppressionConfig::default()
        },
    )
    .expect("runs");
    let second = study.second_mode.expect("the gantry has a second mode");
    assert!((second.frequency_hz - high.frequency_hz).abs() < 1e-12);
    assert_eq!(second.shaper, scenario.trajectory.second_shaper);
    // The reference: the bang-bang-acceleration move with no shaper at all.
    let bare = TrajectoryConfig {
        profile: Profile::BangBangAcceleration,
        shaper: None,
        second_shaper: None,
        ..scenario.trajectory.clone()
    };
    let reference = residuals(&scenario.plant, &bare);
    let zero = study
        .ideal_errors_pct
        .iter()
        .position(|e| e.abs() < 1e-12)
        .expect("0 % is on the grid");
    for row in &study.rows {
        let moved = row.suppressor.applied_to(&scenario.trajectory);
        assert_eq!(moved.second_shaper, scenario.trajectory.second_shaper);
        let left = residuals(&scenario.plant, &moved);
        for (k, (curve, name)) in [
            (&row.relative_vibration, "first"),
            (&row.second_mode_vibration, "second"),
        ]
        .into_iter()
        .enumerate()
        {
            let ratio = left[k].1 / reference[k].1;
            assert!(
                (curve[zero] - ratio).abs() < 1e-6,
                "{:?} on the {name} mode: {} against the residuals' {ratio}",
                row.suppressor,
                curve[zero]
            );
        }
    }
    // The second shaper cancels its mode on every row, and keeps it cancelled within ±5 % of
    // error only with the first mode's own suppressor beside it; a ZV ⊗ ZV's second-mode band is
    // the ZV's own.
    let zv = study
        .rows
        .iter()
        .find(|r| r.suppressor == Suppressor::Shaper(ShaperKind::Zv))
        .expect("a ZV row");
    assert!(zv.second_mode_vibration[zero] < 1e-9);
    let band = zv.second_band_5pct.expect("within at the mode");
    assert!(band.below_pct < -1.0 && band.above_pct > 1.0, "{band:?}");
    assert!(
        zv.relative_vibration[zero] < 1e-9,
        "ZV on the first mode too"
    );
    let none = &study.rows[0];
    assert!(
        none.relative_vibration[zero] > 0.5,
        "the second shaper alone leaves the first mode ringing"
    );
    assert!(none.second_mode_vibration[zero] < 1e-9);
    let csv = study.to_csv();
    assert!(
        csv.lines()
            .next()
            .is_some_and(|h| h.ends_with(",second_mode_relative_vibration"))
    );
}
