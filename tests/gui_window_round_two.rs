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
use pfc_workbench::gui::persisted::{MainTab, MotorView, ViewState};
use pfc_workbench::gui::{Command, PersistedState, WorkbenchApp};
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

/// The value after "`name`: " in the read-out `text`, in its unit.
fn read_value(text: &str, name: &str) -> Option<f64> {
    text.lines()
        .find_map(|l| l.strip_prefix(&format!("{name}: ")))
        .and_then(|rest| rest.split_whitespace().next())
        .and_then(|v| v.replace('\u{2212}', "-").parse().ok())
}

#[test]
fn the_hover_read_out_shows_each_traces_value_at_the_pointers_time_not_its_height() {
    let mut harness = common::harness_with(PersistedState {
        view: ViewState {
            motor: MotorView::Error,
            ..ViewState::default()
        },
        ..PersistedState::default()
    });
    let frame = harness.state().plots().frames()[0].expect("the motor plot is drawn");
    let [t0, t1] = harness.state().plots().time_ranges()[0].expect("drawn");
    let runs = harness.state().runs().expect("the runs arrived");
    let strategy = runs.scenario.get().strategy;
    let move_end = runs.results[0].metrics.trajectory_duration_s;
    let traces = runs
        .result(strategy)
        .expect("the tuned strategy ran")
        .traces
        .clone();
    // Half-way through the move, near the top of the plot: far above the error trace.
    let t = 0.5 * move_end;
    let x = frame.left() + ((t - t0) / (t1 - t0)) as f32 * frame.width();
    harness.hover_at(egui::pos2(x, frame.top() + 4.0));
    harness.run();
    let text = harness
        .query_all_by_label_contains(" at t = ")
        .find_map(|n| n.value())
        .expect("the read-out is shown");
    let shown_t: f64 = text
        .split(" at t = ")
        .nth(1)
        .and_then(|r| r.split_whitespace().next())
        .and_then(|v| v.parse().ok())
        .expect("the read-out names its time");
    assert!(
        (shown_t - t).abs() < 0.02 * move_end,
        "the read-out is at the pointer's time {t} s: {text}"
    );
    let n = traces.t_s.partition_point(|&x| x < shown_t);
    let expected = traces.tracking_error_m(n) * 1e3;
    let shown = read_value(&text, strategy.label()).expect("the tuned strategy's value is shown");
    let [y0, y1] = harness.state().plots().value_ranges()[0].expect("drawn");
    assert!(
        (shown - expected).abs() < 0.01 * (y1 - y0),
        "the read-out shows the trace's {expected} mm at {shown_t} s, not the pointer's \
         height near {y1} mm: {text}"
    );
}
