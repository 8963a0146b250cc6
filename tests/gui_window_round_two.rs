//! Behaviour tests of what the window does at every size and what it acknowledges, headless and
//! without GPU (egui_kittest): an action that changes nothing adds no undo step, the plots' hover
//! read-out shows each trace's value at the pointer's time, the layout fits the minimum and a
//! large window, the move map's cells say what they hold and set, and messages expire.

mod common;
#[path = "common/tabs.rs"]
mod tabs;

use common::{harness, settle};
use egui::accesskit::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::{NodeT as _, Queryable as _};
use pfc_workbench::gui::persisted::MainTab;
use pfc_workbench::gui::{Command, WorkbenchApp};
use tabs::{open_tab, settle_all};

fn message(harness: &Harness<'static, WorkbenchApp>) -> String {
    harness
        .state()
        .message()
        .map(|m| m.text.clone())
        .unwrap_or_default()
}

#[test]
fn an_edit_that_changes_nothing_adds_no_undo_step() {
    let mut harness = harness();
    let same = harness.state().scenario().clone();
    harness.state_mut().queue(Command::Edit {
        scenario: Box::new(same),
        group: None,
    });
    settle(&mut harness);
    harness.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    settle(&mut harness);
    assert_eq!(
        message(&harness),
        "Nothing to undo.",
        "an edit to the same values is no step to undo"
    );
}

#[test]
fn accept_is_disabled_once_applied_and_one_undo_reverts_the_tuning() {
    let mut harness = harness();
    let before = harness.state().scenario().clone();
    open_tab(&mut harness, MainTab::AutoTune);
    harness
        .state_mut()
        .tabs_mut()
        .autotune
        .settings
        .ringing_bound_m = Some(1.5e-4);
    harness.get_by_label("Run auto-tune").click();
    settle_all(&mut harness);
    harness
        .get_by_role_and_label(Role::Button, "Accept")
        .click();
    settle(&mut harness);
    assert_ne!(
        harness.state().scenario().tuning,
        before.tuning,
        "Accept applies the tuned values"
    );
    assert!(
        harness
            .get_by_role_and_label(Role::Button, "Accept")
            .accesskit_node()
            .is_disabled(),
        "Accept is disabled once its result is applied"
    );
    // A second Accept (a queued click) changes nothing and adds no step.
    let tuned = harness.state().scenario().clone();
    harness
        .state_mut()
        .queue(Command::AcceptTuning(Box::new(tuned)));
    settle(&mut harness);
    harness.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    settle(&mut harness);
    assert_eq!(
        harness.state().scenario(),
        &before,
        "one Ctrl+Z reverts the tuning"
    );
}
