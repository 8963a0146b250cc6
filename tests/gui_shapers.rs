//! The input shapers in the window: the trajectory panel's shaper choice shapes the move, and the
//! "Vibration suppression" tab shows the engine's study of the jerk time and every shaper, whose
//! "Use" is an undoable edit. Headless, without GPU (egui_kittest).

mod common;
#[path = "common/tabs.rs"]
mod tabs;

use common::{harness, settle};
use egui::accesskit::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable as _;
use pfc_workbench::engine::model::shaper::ShaperKind;
use pfc_workbench::engine::model::trajectory::{Profile, Trajectory};
use pfc_workbench::engine::studies::SuppressionStudy;
use pfc_workbench::gui::persisted::MainTab;
use pfc_workbench::gui::widgets::fmt_si;
use pfc_workbench::gui::{Command, WorkbenchApp};
use tabs::{open_tab, settle_all};

/// The suppression study the tab last received.
fn suppression_study(harness: &Harness<'static, WorkbenchApp>) -> SuppressionStudy {
    harness
        .state()
        .tabs()
        .suppression
        .worker
        .result
        .as_ref()
        .and_then(|o| o.suppression.as_ref().ok())
        .cloned()
        .expect("the study arrived")
}

#[test]
fn choosing_a_shaper_shapes_the_move_and_says_how_much_longer_it_lasts() {
    let mut harness = harness();
    let before = harness.state().scenario().clone();
    assert!(
        harness.query_by_label("shaper frequency").is_none(),
        "no shaper, no design sliders"
    );
    harness
        .get_by_role_and_label(Role::ComboBox, "input shaper")
        .click();
    harness.run();
    harness.get_by_label("ZVD").click();
    settle(&mut harness);
    let shaped = harness.state().scenario().clone();
    assert_eq!(shaped.trajectory.shaper, Some(ShaperKind::Zvd));
    let shaper = shaped.trajectory.designed_shaper().expect("a move");
    let longer = Trajectory::new(&shaped.trajectory).duration_s()
        - Trajectory::new(&before.trajectory).duration_s();
    assert!((longer - shaper.duration_s()).abs() < 1e-12);
    harness.get_by_label_contains(&format!(
        "3 impulses, the move {} longer",
        fmt_si(shaper.duration_s() * 1e3, 4, "ms")
    ));
    harness.get_by_role_and_label(Role::Slider, "shaper frequency");
    assert!(
        harness.query_by_label("EI tolerance").is_none(),
        "the tolerance is an EI shaper's"
    );
    harness.state_mut().queue(Command::Undo);
    settle(&mut harness);
    assert_eq!(harness.state().scenario(), &before, "one undo step");
}

#[test]
fn the_suppression_tab_tabulates_every_suppressor_and_use_is_undoable() {
    let mut harness = harness();
    let before = harness.state().scenario().clone();
    open_tab(&mut harness, MainTab::VibrationSuppression);
    let study = suppression_study(&harness);
    assert_eq!(study.rows.len(), 7, "none, the jerk time and five shapers");
    let zvd = &study.rows[4];
    let band = zvd.band_5pct.expect("ZVD cancels its design mode");
    harness.get_by_label(&band.text());
    assert!(harness.query_all_by_label("2-hump EI").count() >= 1);
    let uses: Vec<_> = harness.query_all_by_label("Use").collect();
    assert_eq!(uses.len(), 7, "one Use per row");
    uses[4].click();
    settle_all(&mut harness);
    let t = &harness.state().scenario().trajectory;
    assert_eq!(
        (t.shaper, t.profile),
        (Some(ShaperKind::Zvd), Profile::BangBangAcceleration),
        "Use moves with ZVD on the bang-bang-acceleration profile"
    );
    harness.state_mut().queue(Command::Undo);
    settle_all(&mut harness);
    assert_eq!(
        harness.state().scenario(),
        &before,
        "Undo restores the move"
    );
}

#[test]
fn the_auto_tune_tab_searches_the_move_and_tabulates_every_strategys_fastest() {
    let mut harness = harness();
    let before = harness.state().scenario().clone();
    open_tab(&mut harness, MainTab::AutoTune);
    harness.get_by_label_contains("search the move too").click();
    harness.run();
    harness.get_by_label("speed bound");
    harness.get_by_label_contains("(kf·Imax/(m1 + m2))");
    harness
        .get_by_label("every strategy too: the fastest-move table")
        .click();
    harness.run();
    harness.get_by_label("Run auto-tune").click();
    settle_all(&mut harness);
    let outcome = harness
        .state()
        .tabs()
        .autotune
        .worker
        .result
        .as_ref()
        .expect("the search finished");
    let result = outcome.result.as_ref().expect("it ran").clone();
    assert_eq!(outcome.fastest.len(), 4, "one row per strategy");
    assert_eq!(result.strategy, before.strategy, "the tuned strategy first");
    assert!(result.suppressor.is_some() && result.after.feasible);
    harness.get_by_label("Fastest move of each strategy");
    for strategy in ["Industrial P/PI", "PFC", "Composite PFC"] {
        assert!(
            harness.query_all_by_label(strategy).count() >= 1,
            "{strategy}"
        );
    }
    harness.get_by_label("Accept").scroll_to_me();
    harness.run();
    harness.get_by_label("Accept").click();
    settle(&mut harness);
    assert_eq!(
        harness.state().scenario().trajectory,
        result.tuned.trajectory,
        "Accept moves as the search found"
    );
    harness.state_mut().queue(Command::Undo);
    settle(&mut harness);
    assert_eq!(harness.state().scenario(), &before, "one undo step");
}

/// "follow the load mode" hands the shaper's design to the plant: its frequency slider gives way
/// to the mode it is designed for, and a stiffer spring moves the shaper the window runs.
#[test]
fn a_shaper_that_follows_the_load_mode_moves_with_the_stiffness() {
    let mut harness = harness();
    let mut shaped = harness.state().scenario().clone();
    shaped.trajectory.shaper = Some(ShaperKind::Zv);
    shaped.trajectory.shaper_frequency_hz = 5.0;
    harness.state_mut().queue(Command::Edit {
        scenario: Box::new(shaped),
        group: None,
    });
    settle(&mut harness);
    harness
        .get_by_role_and_label(Role::CheckBox, "follow the load mode √(k/m2)")
        .click_accesskit();
    settle(&mut harness);
    assert!(
        harness
            .state()
            .scenario()
            .trajectory
            .shaper_follows_load_mode
    );
    assert!(
        harness.query_by_label("shaper frequency").is_none(),
        "the plant designs it: no frequency slider"
    );
    harness.get_by_label_contains("designed for 12.68 Hz");
    harness
        .get_by_role_and_label(Role::Slider, "stiffness k")
        .set_value_accesskit(127.0 * 1.21);
    settle(&mut harness);
    let runs = harness.state().runs().expect("the workbench has run");
    let ran = runs.scenario.get().trajectory.shaper_frequency_hz;
    assert!(
        (ran - 1.1 * 12.683).abs() < 2e-3,
        "the run's shaper at {ran} Hz"
    );
    harness.get_by_label_contains("designed for 13.95 Hz");
}

#[test]
fn on_an_axis_with_two_modes_a_second_shaper_is_designed_for_the_second_and_undone_in_one_step() {
    use pfc_workbench::engine::scenario::presets;
    let mut harness = harness();
    assert!(
        harness.query_by_label("second shaper").is_none(),
        "one mode, no second shaper"
    );
    let gantry = presets::builtin("gantry_two_modes")
        .expect("the preset")
        .get()
        .clone();
    harness.state_mut().queue(Command::Edit {
        scenario: Box::new(gantry.clone()),
        group: None,
    });
    settle(&mut harness);
    harness
        .get_by_role_and_label(Role::ComboBox, "second shaper")
        .click();
    harness.run();
    // The second combo's ZV (the first shaper's list is closed).
    harness.get_by_label("ZV").click();
    settle(&mut harness);
    let shaped = harness.state().scenario().clone();
    let second = shaped.trajectory.second_shaper.expect("a second shaper");
    let mode = gantry.plant.clamped_modes(true)[1];
    assert_eq!(second.kind, ShaperKind::Zv);
    assert!(
        (second.frequency_hz - mode.frequency_hz).abs() < 1e-12,
        "{second:?}"
    );
    assert!((second.damping_ratio - mode.damping_ratio).abs() < 1e-12);
    harness.get_by_label_contains("second mode 40.22 Hz");
    harness.state_mut().queue(Command::Undo);
    settle(&mut harness);
    assert_eq!(harness.state().scenario().trajectory.second_shaper, None);
}

#[test]
fn on_an_axis_with_two_modes_the_suppression_tab_reads_each_modes_robustness() {
    use pfc_workbench::engine::model::trajectory::ModeShaper;
    use pfc_workbench::engine::scenario::presets;
    let mut harness = harness();
    let mut gantry = presets::builtin("gantry_two_modes")
        .expect("the preset")
        .get()
        .clone();
    let mode = gantry.plant.clamped_modes(true)[1];
    gantry.trajectory.second_shaper = Some(ModeShaper {
        kind: ShaperKind::Zvd,
        frequency_hz: mode.frequency_hz,
        damping_ratio: mode.damping_ratio,
    });
    harness.state_mut().queue(Command::Edit {
        scenario: Box::new(gantry),
        group: None,
    });
    settle(&mut harness);
    open_tab(&mut harness, MainTab::VibrationSuppression);
    let study = suppression_study(&harness);
    assert!(study.second_mode.is_some());
    harness.get_by_label_contains("every move below also carries the ZVD shaper at 40.2 Hz");
    harness.get_by_label("mode 2 band ≤ 5 %");
    // The ZV row's band on the second mode, as the engine reads it.
    let zv = &study.rows[2];
    harness.get_by_label(&zv.second_band_5pct.expect("ZVD on the second mode").text());
    harness.get_by_label_contains("Vibration left at the second mode (40.22 Hz)");
}
