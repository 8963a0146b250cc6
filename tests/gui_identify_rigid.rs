//! The "Identify rigid model" window on an imported closed-loop record whose encoder counts
//! against the command (headless, egui_kittest): the engine's warning is shown with its cause,
//! Apply stays disabled until "apply anyway" confirms it, and then applies the corrected fit in
//! one undoable edit.

mod common;
#[path = "common/rigid_axis.rs"]
mod rigid_axis;

use common::{harness, settle};
use egui::accesskit::Role;
use egui_kittest::kittest::{NodeT as _, Queryable as _};
use pfc_workbench::gui::Command;
use rigid_axis::ball_screw;

#[test]
fn a_fit_with_warnings_is_not_applied_until_apply_anyway_confirms_it() {
    let mut harness = harness();
    let dir = tempfile::tempdir().expect("a temporary folder");
    let path = dir.path().join("scope.csv");
    // The ball-screw-like record with its position reversed, its command in A at 35.15 N/A.
    let (t, x, f) = ball_screw().record();
    let mut text = String::from("t_s,motor_pos_m,current_a\n");
    for ((t, x), f) in t.iter().zip(&x).zip(&f) {
        text.push_str(&format!("{t},{},{}\n", -x, f / 35.15));
    }
    std::fs::write(&path, text).expect("write the scope CSV");
    harness.state_mut().queue(Command::ImportMeasured(path));
    settle(&mut harness);
    harness.get_by_label("Overlay measured trace").click();
    settle(&mut harness);
    assert!(
        harness.state().measured().is_some(),
        "the trace is imported"
    );
    harness.state_mut().queue(Command::ShowIdentify);
    settle(&mut harness);
    if let Some(w) = harness.state_mut().identify_window_mut() {
        w.force_constant_n_per_a = 35.15;
        w.count_m = 1e-6;
    }
    settle(&mut harness);
    let fit = harness
        .state()
        .identify_window()
        .and_then(|w| w.fit().cloned())
        .expect("the measured trace is fitted");
    assert!(fit.position_reversed, "the reversed encoder is found");
    assert!(
        (fit.mass_kg / 95.1 - 1.0).abs() < 0.03,
        "and fitted on the corrected sign: {} kg",
        fit.mass_kg
    );
    harness.get_by_label_contains(
        "warning: the position counts against the command: fitted with its sign reversed",
    );
    let apply = || "Apply as controllers' model";
    assert!(
        harness
            .get_by_role_and_label(Role::Button, apply())
            .accesskit_node()
            .is_disabled(),
        "Apply is disabled while the fit has warnings"
    );
    let before = harness.state().scenario().model.clone();
    harness
        .get_by_label("apply anyway: I have read the warnings")
        .click();
    settle(&mut harness);
    let button = harness.get_by_role_and_label(Role::Button, apply());
    assert!(
        !button.accesskit_node().is_disabled(),
        "confirmed, Apply is enabled"
    );
    button.click();
    settle(&mut harness);
    let model = &harness.state().scenario().model;
    assert!(
        (model.mass_kg - fit.mass_kg).abs() < 1e-12,
        "Apply writes the fitted mass"
    );
    harness.state_mut().queue(Command::Undo);
    settle(&mut harness);
    assert_eq!(
        harness.state().scenario().model,
        before,
        "Undo restores the controllers' model"
    );
}
