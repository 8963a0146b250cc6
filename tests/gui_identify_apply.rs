//! Apply to plant in the flexible identification window, headless (egui_kittest): a fit the
//! engine has concerns about (here a two-mass model asked for on a five-mass axis, which an Apply
//! would shorten) lists them above the button and keeps Apply disabled until "apply anyway" is
//! ticked; then Apply writes the fit in one undoable edit, and a new fit asks again.

mod common;
#[path = "common/flexible_window.rs"]
mod flexible_window;

use common::{harness, settle};
use egui::accesskit::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::{NodeT as _, Queryable as _};
use flexible_window::{has_fit, open_flexible, refit};
use pfc_workbench::engine::model::plant::ChainMass;
use pfc_workbench::engine::scenario::Scenario;
use pfc_workbench::gui::{Command, WorkbenchApp};

/// The default axis with three further masses behind its load (five masses, four modes), set as
/// the scenario; the scenario.
fn five_mass_axis(harness: &mut Harness<'static, WorkbenchApp>) -> Scenario {
    let mut five = harness.state().scenario().clone();
    let on_spring = |mass_kg: f64, mode_hz: f64| ChainMass {
        mass_kg,
        stiffness_n_per_m: mass_kg * (std::f64::consts::TAU * mode_hz).powi(2),
        damping_ratio: 0.02,
    };
    five.plant.chain = vec![
        on_spring(3.0, 8.0),
        on_spring(2.0, 20.0),
        on_spring(1.0, 40.0),
    ];
    five.model.mass_kg = five.plant.rigid_mass_kg();
    harness.state_mut().queue(Command::Edit {
        scenario: Box::new(five.clone()),
        group: None,
    });
    settle(harness);
    assert_eq!(harness.state().scenario().plant.masses(), 5, "five masses");
    five
}

fn apply_is_disabled(harness: &Harness<'static, WorkbenchApp>) -> bool {
    harness
        .get_by_role_and_label(Role::Button, "Apply to plant")
        .accesskit_node()
        .is_disabled()
}

#[test]
fn a_fit_that_removes_masses_is_applied_only_after_apply_anyway_and_in_one_undoable_edit() {
    let mut harness = harness();
    let five = five_mass_axis(&mut harness);
    open_flexible(&mut harness);
    harness
        .get_by_role_and_label(Role::RadioButton, "two-mass")
        .click_accesskit();
    settle(&mut harness);
    let window = harness.state().flexible_window().expect("open");
    let fit = window
        .fit()
        .cloned()
        .unwrap_or_else(|| panic!("not fitted: {:?}", window.refusal()));
    assert_eq!(
        fit.modes, 1,
        "the two-mass model, as asked: {}",
        fit.order_note
    );
    let concerns = fit.apply_concerns(&five.plant);
    let removes = concerns
        .iter()
        .find(|c| c.starts_with("applying removes m3, m4, m5"))
        .unwrap_or_else(|| panic!("the masses an Apply removes: {concerns:?}"));
    // Each concern is listed above the button, as the engine words it.
    harness.get_by_label(&format!("• {removes}."));
    for concern in &concerns {
        harness.get_by_label(&format!("• {concern}."));
    }
    assert!(
        apply_is_disabled(&harness),
        "Apply waits for a confirmation"
    );
    harness
        .get_by_role_and_label(Role::CheckBox, "apply anyway")
        .click_accesskit();
    settle(&mut harness);
    assert!(!apply_is_disabled(&harness), "confirmed, Apply is enabled");
    harness
        .get_by_role_and_label(Role::Button, "Apply to plant")
        .click_accesskit();
    settle(&mut harness);
    let after = harness.state().scenario().clone();
    assert_eq!(after.plant.masses(), 2, "the two-mass model applied");
    assert!(
        (after.plant.stiffness_n_per_m - fit.model.stiffness_n_per_m).abs() < 1e-9,
        "its stiffness {} written",
        after.plant.stiffness_n_per_m
    );
    assert_eq!(
        after.plant,
        fit.applied_to(&five.plant),
        "the engine's applied plant"
    );
    harness.state_mut().queue(Command::Undo);
    settle(&mut harness);
    assert_eq!(
        harness.state().scenario(),
        &five,
        "one Undo restores the five masses, the model and the jerk time"
    );
    // A new fit (another noise) asks again.
    refit!(harness, noise_a_rms = 0.06);
    assert!(has_fit(&harness), "refitted");
    assert!(
        apply_is_disabled(&harness),
        "a new fit clears \"apply anyway\""
    );
}

#[test]
fn a_fit_without_concerns_shows_no_apply_anyway_and_applies_at_once() {
    let mut harness = harness();
    open_flexible(&mut harness);
    let plant = harness.state().scenario().plant.clone();
    let fit = harness
        .state()
        .flexible_window()
        .and_then(|w| w.fit().cloned())
        .expect("fitted");
    assert!(
        fit.apply_concerns(&plant).is_empty(),
        "{:?}",
        fit.apply_concerns(&plant)
    );
    assert!(
        harness.query_by_label("apply anyway").is_none(),
        "nothing to confirm"
    );
    assert!(!apply_is_disabled(&harness), "Apply is enabled");
}
