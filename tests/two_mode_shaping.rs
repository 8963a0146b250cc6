//! Every mode suppressed in the move (issue 28 §3): two shapers convolved, or the jerk time on the
//! dominant mode with a shaper on the other, leave each of the gantry's two modes under 10 % of
//! the unshaped move's residual under ideal tracking; the modal residual they are read by is the
//! two-mass closed form on one mode.

use pfc_workbench::engine::model::ideal::{modal_residuals_m, residual_amplitude_m};
use pfc_workbench::engine::model::plant::{Mode, PlantConfig};
use pfc_workbench::engine::model::shaper::ShaperKind;
use pfc_workbench::engine::model::trajectory::{ModeShaper, Profile, Trajectory, TrajectoryConfig};
use pfc_workbench::engine::scenario::presets;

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
