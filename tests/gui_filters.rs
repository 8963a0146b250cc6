//! The Stability tab's drive filters, headless: a filter added there is in the scenario and undone
//! in one step, a notch at the resonance short of margin; "Place notches" applies the engine's
//! placement as one edit and shows each mode's margin before and after it, and in plain words why
//! a mode needs no notch; the phase budget is the scenario's field, edited there; the loop
//! analysed is the filtered one.

mod common;
#[path = "common/tabs.rs"]
mod tabs;

use common::harness;
use egui::accesskit::Role;
use egui_kittest::kittest::{NodeT as _, Queryable as _};
use pfc_workbench::engine::control::filter::{FilterConfig, FilterPlace};
use pfc_workbench::engine::control::strategy::Strategy;
use pfc_workbench::engine::linear::place_notches;
use pfc_workbench::engine::scenario::presets;
use pfc_workbench::gui::Command;
use pfc_workbench::gui::persisted::MainTab;
use tabs::{open_tab, settle_all};

#[test]
fn a_notch_added_in_the_stability_tab_is_in_the_scenario_and_undone_in_one_step() {
    let mut harness = harness();
    open_tab(&mut harness, MainTab::Stability);
    harness.get_by_label("Drive filters");
    harness.get_by_label_contains("0 of 4 sections");
    harness.get_by_label("add a notch").click_accesskit();
    settle_all(&mut harness);
    let scenario = harness.state().scenario().clone();
    let edited = scenario.strategy;
    let filters = scenario.tuning.filters.of(edited);
    assert_eq!(filters.len(), 1, "one filter: {filters:?}");
    assert_eq!(filters[0].place, FilterPlace::CurrentSetpoint);
    let FilterConfig::Notch { frequency_hz, .. } = filters[0].filter else {
        panic!("a notch: {:?}", filters[0]);
    };
    let mode = scenario.plant.free_modes()[0].frequency_hz;
    assert!(
        (frequency_hz - mode).abs() < 1e-9,
        "at the axis's resonance"
    );
    harness.get_by_label_contains("1 of 4 sections");
    harness.get_by_label_contains("filters (dashed)");
    // The analysis the tab shows is of the filtered loop: its feedback has two more states.
    let runs = harness.state().runs().expect("runs");
    let analysis = runs
        .stability
        .of(edited)
        .expect("analysed")
        .as_ref()
        .expect("a loop");
    assert_eq!(
        analysis
            .controller
            .state_names
            .iter()
            .filter(|n| n.contains("current filter"))
            .count(),
        2
    );
    harness.state_mut().queue(Command::Undo);
    settle_all(&mut harness);
    assert!(
        harness
            .state()
            .scenario()
            .tuning
            .filters
            .of(edited)
            .is_empty(),
        "one undo removes it"
    );
}

#[test]
fn place_notches_applies_the_engines_placement_and_shows_the_margins_before_and_after() {
    let mut harness = harness();
    let mut gantry = presets::builtin("gantry_two_modes")
        .expect("the preset")
        .get()
        .clone();
    gantry.strategy = Strategy::Industrial;
    gantry.tuning.industrial.kv_a_per_m_per_s = 200.0;
    harness.state_mut().queue(Command::Edit {
        scenario: Box::new(gantry.clone()),
        group: None,
    });
    settle_all(&mut harness);
    open_tab(&mut harness, MainTab::Stability);
    harness.get_by_label("Place notches").click_accesskit();
    settle_all(&mut harness);
    let expected = place_notches(
        &gantry.clone().check().expect("checks"),
        Strategy::Industrial,
        6.0,
    )
    .expect("placed");
    let scenario = harness.state().scenario().clone();
    assert_eq!(
        scenario.tuning.filters.of(Strategy::Industrial),
        expected.filters,
        "the engine's placement, applied"
    );
    let mode = &expected.modes[0];
    harness.get_by_label_contains(&format!(
        "mode {:.2} Hz: margin {:.1} dB before, {:.1} dB after",
        mode.frequency_hz, mode.margin_without_db, mode.margin_with_db
    ));
    harness.state_mut().queue(Command::Undo);
    settle_all(&mut harness);
    assert!(
        harness
            .state()
            .scenario()
            .tuning
            .filters
            .of(Strategy::Industrial)
            .is_empty()
    );
}

#[test]
fn add_a_notch_goes_to_the_mode_short_of_margin_not_the_highest_resonance() {
    // The gantry's load mode (15.18 Hz) lifts |L| above 1; its tool's mode (40.26 Hz, the
    // highest) keeps 12.8 dB under cascaded PFC.
    let mut harness = harness();
    let gantry = presets::builtin("gantry_two_modes")
        .expect("the preset")
        .get()
        .clone();
    harness.state_mut().queue(Command::Edit {
        scenario: Box::new(gantry.clone()),
        group: None,
    });
    settle_all(&mut harness);
    open_tab(&mut harness, MainTab::Stability);
    harness.get_by_label("add a notch").click_accesskit();
    settle_all(&mut harness);
    let scenario = harness.state().scenario().clone();
    let filters = scenario.tuning.filters.of(gantry.strategy);
    let [filter] = filters else {
        panic!("one filter: {filters:?}");
    };
    let FilterConfig::Notch { frequency_hz, .. } = filter.filter else {
        panic!("a notch: {filter:?}");
    };
    let modes = gantry.plant.free_modes();
    assert!(
        (frequency_hz - modes[0].frequency_hz).abs() < 1e-9,
        "at the load's mode {:.2} Hz, not the highest {:.2} Hz: {frequency_hz:.2} Hz",
        modes[0].frequency_hz,
        modes[1].frequency_hz
    );
}

#[test]
fn place_notches_on_the_default_scenario_says_in_plain_words_why_no_notch_is_needed() {
    let mut harness = harness();
    open_tab(&mut harness, MainTab::Stability);
    let scenario = harness.state().scenario().clone();
    harness.get_by_label("Place notches").click_accesskit();
    settle_all(&mut harness);
    let expected = place_notches(
        &scenario.clone().check().expect("checks"),
        scenario.strategy,
        6.0,
    )
    .expect("placed");
    assert!(
        expected.concerns.is_empty(),
        "nothing in red: {:?}",
        expected.concerns
    );
    let mode = &expected.modes[0];
    harness.get_by_label_contains(&format!(
        "mode {:.2} Hz: margin {:.1} dB before, {:.1} dB after; no notch needed: phase-stabilised",
        mode.frequency_hz, mode.margin_without_db, mode.margin_with_db
    ));
    harness.get_by_label_contains("budget 15.0°");
    assert_eq!(
        harness.state().scenario(),
        &scenario,
        "nothing placed, nothing changed"
    );
}

#[test]
fn the_phase_budget_is_edited_in_the_tab_as_the_scenarios_field() {
    let mut harness = harness();
    open_tab(&mut harness, MainTab::Stability);
    let budget = harness.get_by_role_and_label(Role::SpinButton, "phase budget");
    assert_eq!(
        budget.accesskit_node().numeric_value(),
        Some(15.0),
        "the default budget shown"
    );
    budget.set_value_accesskit(40.0);
    settle_all(&mut harness);
    assert_eq!(
        harness.state().scenario().tuning.filters.phase_budget_deg,
        40.0,
        "the scenario's field"
    );
    harness.state_mut().queue(Command::Undo);
    settle_all(&mut harness);
    assert_eq!(
        harness.state().scenario().tuning.filters.phase_budget_deg,
        15.0,
        "one undo restores it"
    );
}
