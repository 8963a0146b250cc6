//! The flexible identification window's fit on its worker and its options, headless
//! (egui_kittest): the model order chosen is the one fitted (a 2-mode chain on a two-mass
//! record when 2 modes are asked for, back to the response's own when Auto), a band the engine
//! would refuse is said without a fit, and a long fit shows its stage and time while it runs,
//! keeps the last result greyed, and stops on Cancel.

mod common;
#[path = "common/flexible_window.rs"]
mod flexible_window;

use common::{harness, settle};
use egui::accesskit::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable as _;
use flexible_window::{has_fit, open_flexible, refit};
use pfc_workbench::gui::{Command, WorkbenchApp};

/// The number of modes of the window's current fit.
fn modes(harness: &Harness<'static, WorkbenchApp>) -> usize {
    let window = harness.state().flexible_window().expect("open");
    window
        .fit()
        .map(|f| f.modes)
        .unwrap_or_else(|| panic!("not fitted: {:?}", window.refusal()))
}

#[test]
fn the_order_chosen_is_the_order_fitted_and_auto_is_the_responses() {
    let mut harness = harness();
    open_flexible(&mut harness);
    assert_eq!(modes(&harness), 1, "a two-mass axis asks for one mode");
    harness.get_by_label_contains("Flexible two-mass model, fitted in");
    // The drive's rows too, each beside the plant's drive.
    harness.get_by_label("drive delay");
    harness.get_by_label("current loop");
    harness.get_by_label("none (the plant has no delay)");
    harness
        .get_by_role_and_label(Role::RadioButton, "2 modes")
        .click_accesskit();
    settle(&mut harness);
    assert_eq!(modes(&harness), 2, "two modes, as asked");
    let fit = harness
        .state()
        .flexible_window()
        .and_then(|w| w.fit().cloned())
        .expect("fitted");
    let chain = fit.chosen_chain().expect("the chain is the model shown");
    assert_eq!(chain.model.masses_kg.len(), 3, "three masses");
    harness.get_by_label_contains("Flexible 2-mode chain, fitted in");
    harness.get_by_label_contains("Model order: 2 modes as asked");
    // The chain's rows, not the two-mass stage's (collapsed in "Stages of the fit").
    harness.get_by_label(&chain.masses_kg[2].text(3, "kg"));
    assert!(
        harness
            .query_by_label(&fit.stiffness_n_per_m.text(0, "N/m"))
            .is_none(),
        "the two-mass stiffness is not shown as a result"
    );
    harness.get_by_label("Stages of the fit");
    harness.get_by_label("drive delay");
    harness.get_by_label("current loop");
    harness
        .get_by_role_and_label(Role::RadioButton, "Auto")
        .click_accesskit();
    settle(&mut harness);
    assert_eq!(modes(&harness), 1, "Auto: the order the response asks for");
}

#[test]
fn a_band_the_engine_would_refuse_is_said_without_a_fit() {
    let mut harness = harness();
    open_flexible(&mut harness);
    refit!(harness, band_hz = Some((50.0, 10.0)));
    let window = harness.state().flexible_window().expect("open");
    assert!(window.fit().is_none(), "no fit over a reversed band");
    let reason = window.refusal().expect("a refusal").to_owned();
    assert!(reason.contains("from 50 Hz to 10 Hz"), "{reason}");
    harness.get_by_label(&format!("No fit: {reason}"));
    refit!(harness, band_hz = Some((5.0, 50.0)));
    assert!(has_fit(&harness), "an ordered band is fitted");
}

/// A plant so soft (k = 5 N/m: a 0.1 Hz resonance) that its experiment lasts 500 s, a million
/// samples at 2 kHz: a fit that runs for a while.
fn soften(harness: &mut Harness<'static, WorkbenchApp>) {
    let mut soft = harness.state().scenario().clone();
    soft.plant.stiffness_n_per_m = 5.0;
    harness.state_mut().queue(Command::Edit {
        scenario: Box::new(soft),
        group: None,
    });
}

/// Runs frames until `label` (a part of it) is shown, at most `frames`.
fn frames_until(harness: &mut Harness<'static, WorkbenchApp>, label: &str, frames: usize) -> bool {
    for _ in 0..frames {
        harness.step();
        if harness.query_by_label_contains(label).is_some() {
            return true;
        }
    }
    false
}

#[test]
fn a_running_fit_shows_its_stage_and_time_and_keeps_the_last_result_greyed() {
    let mut harness = harness();
    open_flexible(&mut harness);
    let first = harness
        .state()
        .flexible_window()
        .and_then(|w| w.fit().cloned())
        .expect("fitted");
    soften(&mut harness);
    assert!(
        frames_until(&mut harness, "simulating the experiment… ", 5),
        "the progress line names the stage"
    );
    let window = harness.state().flexible_window().expect("open");
    assert!(window.is_fitting(), "the fit runs on its worker");
    assert!(window.fit().is_none(), "no current fit while it runs");
    harness.get_by_role_and_label(Role::Button, "Cancel");
    harness.get_by_label("The last fit, for other options, while the new one runs:");
    harness.get_by_label(&first.stiffness_n_per_m.text(0, "N/m"));
    assert!(
        harness.query_by_label("Apply to plant").is_none(),
        "nothing to apply while it runs"
    );
}

#[test]
fn cancel_stops_a_running_fit_and_the_window_says_so() {
    let mut harness = harness();
    soften(&mut harness);
    settle(&mut harness);
    harness.state_mut().queue(Command::ShowIdentifyFlexible);
    assert!(
        frames_until(&mut harness, "simulating the experiment… ", 5),
        "the fit runs"
    );
    harness
        .get_by_role_and_label(Role::Button, "Cancel")
        .click_accesskit();
    harness.step();
    settle(&mut harness);
    let window = harness.state().flexible_window().expect("open");
    assert!(!window.is_fitting(), "it stopped");
    assert!(window.was_cancelled(), "cancelled, not fitted");
    assert!(window.fit().is_none(), "no fit");
    harness.get_by_label("The fit was cancelled: no model.");
    harness.get_by_role_and_label(Role::Button, "Fit again");
}
