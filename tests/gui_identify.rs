//! The identification windows, headless and without GPU (egui_kittest): the rigid model fitted
//! from the tuned strategy's run and the flexible model (a two-mass axis or a chain) from the
//! simulated experiment show the engine's fit, Apply writes it in one undoable edit and confirms,
//! a band of one's choosing refits, and a record or a setting the engine refuses says what to
//! change.

mod common;
#[path = "common/flexible_window.rs"]
#[expect(
    dead_code,
    reason = "the window's helpers serve several test files; this one needs no fit check"
)]
mod flexible_window;

use common::{harness, settle};
use egui::accesskit::Role;
use egui_kittest::kittest::{NodeT as _, Queryable as _};
use flexible_window::{open_flexible, refit};
use pfc_workbench::gui::Command;

#[test]
fn identifying_a_simulated_run_shows_the_fit_and_apply_is_undoable() {
    let mut harness = harness();
    let before = harness.state().scenario().model.clone();
    harness.state_mut().queue(Command::ShowIdentify);
    settle(&mut harness);
    harness.get_by_label("Identify rigid model");
    let fit = harness
        .state()
        .identify_window()
        .and_then(|w| w.fit().cloned())
        .expect("the tuned strategy's run is fitted");
    let plant = &harness.state().scenario().plant;
    let total = plant.m1_kg + plant.m2_kg;
    assert!(
        (fit.mass_kg / total - 1.0).abs() < 0.02,
        "the fitted mass {} kg is the axis's {total} kg",
        fit.mass_kg
    );
    harness.get_by_label(&format!("{:.4} kg", fit.mass_kg));
    harness.get_by_label_contains("residual (RMS)");
    harness.get_by_label("Apply as controllers' model").click();
    settle(&mut harness);
    let model = &harness.state().scenario().model;
    assert!(
        (model.mass_kg - fit.mass_kg).abs() < 1e-12,
        "Apply writes the fitted mass into the controllers' model"
    );
    assert!(
        (model.viscous_friction_n_s_per_m - fit.viscous_friction_n_s_per_m.max(0.0)).abs() < 1e-12,
        "and the viscous friction"
    );
    harness.state_mut().queue(Command::Undo);
    settle(&mut harness);
    assert_eq!(
        harness.state().scenario().model,
        before,
        "Undo restores the controllers' model"
    );
}

#[test]
fn identifying_the_flexible_model_from_the_simulated_experiment_shows_it_and_apply_is_undoable() {
    let mut harness = harness();
    let before = harness.state().scenario().clone();
    open_flexible(&mut harness);
    harness.get_by_label("Identify flexible model");
    let fit = harness
        .state()
        .flexible_window()
        .and_then(|w| w.fit().cloned())
        .expect("the simulated experiment is identified");
    let figures = before.plant.figures();
    let resonance_hz = figures.resonance_rad_per_s / std::f64::consts::TAU;
    assert!(
        (fit.resonance_hz.value / resonance_hz - 1.0).abs() < 0.01,
        "the fitted resonance {} Hz is the plant's {resonance_hz} Hz",
        fit.resonance_hz.value
    );
    // The engine's figures, as the engine formats them, beside the scenario's.
    harness.get_by_label(&fit.resonance_hz.text(4, "Hz"));
    harness.get_by_label(&fit.stiffness_n_per_m.text(0, "N/m"));
    harness.get_by_label_contains("mean coherence");
    // The model order the measurement shows: one resonance, one anti-resonance.
    assert_eq!(fit.measured_resonances_hz.len(), 1);
    harness.get_by_label_contains(&format!(
        "The measured response shows resonances at {} and",
        pfc_workbench::gui::widgets::hz(fit.measured_resonances_hz[0])
    ));
    harness.get_by_label("Apply to plant").click();
    settle(&mut harness);
    let after = harness.state().scenario().clone();
    assert!(
        (after.plant.stiffness_n_per_m - fit.stiffness_n_per_m.value).abs() < 1e-9,
        "Apply writes the fitted stiffness into the plant"
    );
    assert!((after.plant.m1_kg - fit.m1_kg.value).abs() < 1e-12);
    assert!(
        (after.model.mass_kg - fit.total_mass_kg.value).abs() < 1e-12,
        "and, as ticked by default, m1 + m2 into the controllers' model"
    );
    assert!(
        (after.trajectory.jerk_time_s - 1.0 / fit.anti_resonance_hz.value).abs() < 1e-12,
        "and the cancelling jerk time"
    );
    harness.state_mut().queue(Command::Undo);
    settle(&mut harness);
    assert_eq!(
        harness.state().scenario(),
        &before,
        "one Undo restores the plant, the model and the jerk time"
    );
}

/// The window fits over the excited band unless a band is ticked and typed; the engine cuts it
/// to what the record resolves, and a new band refits.
#[test]
fn apply_to_plant_confirms_and_the_flexible_window_does_not_invite_applying_again() {
    let mut harness = harness();
    open_flexible(&mut harness);
    harness
        .get_by_role_and_label(Role::Button, "Apply to plant")
        .click();
    settle(&mut harness);
    settle(&mut harness);
    assert!(
        harness.state().message().is_some_and(|m| m
            .text
            .starts_with("Applied the identified flexible model to the plant")),
        "Apply to plant confirms in the status line: {:?}",
        harness.state().message()
    );
    let applied = harness.state().scenario().clone();
    assert!(
        harness
            .get_by_role_and_label(Role::Button, "Apply to plant")
            .accesskit_node()
            .is_disabled(),
        "the window keeps the fit it applied: nothing more to apply"
    );
    harness.get_by_label_contains("Applied: the plant holds this fit");
    settle(&mut harness);
    assert_eq!(
        harness.state().scenario(),
        &applied,
        "the plant stays as applied"
    );
}

#[test]
fn the_flexible_window_fits_over_a_band_of_ones_choosing() {
    let mut harness = harness();
    open_flexible(&mut harness);
    let excited = harness
        .state()
        .flexible_window()
        .and_then(|w| w.fit().map(|f| f.band_hz))
        .expect("a fit");
    harness.get_by_label_contains(&format!("the excited band, {:.2} to", excited.0));
    harness
        .get_by_role_and_label(Role::CheckBox, "fit over")
        .click_accesskit();
    settle(&mut harness);
    assert_eq!(
        harness.state().flexible_window().and_then(|w| w.band_hz),
        Some(excited),
        "ticked, the band starts as the one fitted"
    );
    refit!(harness, band_hz = Some((5.0, 40.0)));
    let band = harness
        .state()
        .flexible_window()
        .and_then(|w| w.fit().map(|f| f.band_hz))
        .expect("refitted");
    assert!(
        (band.0 - 5.0).abs() < 1e-9 && band.1 <= 40.0,
        "the band asked for: {band:?}"
    );
}

#[test]
fn a_flexible_experiment_the_engine_refuses_says_what_to_change() {
    let mut harness = harness();
    open_flexible(&mut harness);
    // 15 A RMS of noise on a 30 A drive: the current is at its limit for more than 1 % of the
    // record.
    refit!(harness, noise_a_rms = 15.0);
    let window = harness.state().flexible_window().expect("open");
    assert!(window.fit().is_none(), "no fit on a clipped record");
    let reason = window.refusal().expect("a refusal").to_owned();
    assert!(reason.contains("at its limit"), "{reason}");
    harness.get_by_label(&format!("No fit: {reason}"));
}

#[test]
fn identifying_without_dry_friction_says_so() {
    let mut harness = harness();
    harness.state_mut().queue(Command::ShowIdentify);
    settle(&mut harness);
    harness.get_by_label("fit fc").click();
    settle(&mut harness);
    harness.get_by_label("not fitted");
    let window = harness.state().identify_window().expect("open");
    assert!(
        window.fit().is_some_and(|f| f.dry_friction_n.is_none()),
        "the engine fitted two parameters"
    );
}

#[test]
fn identification_with_a_bad_force_constant_says_which_field() {
    let mut harness = harness();
    harness.state_mut().queue(Command::ShowIdentify);
    settle(&mut harness);
    if let Some(w) = harness.state_mut().identify_window_mut() {
        w.force_constant_n_per_a = -1.0;
    }
    settle(&mut harness);
    harness.get_by_label_contains("force constant kf = -1 N/A");
    assert!(
        harness
            .state()
            .identify_window()
            .is_some_and(|w| w.fit().is_none()),
        "no fit is offered"
    );
}

/// On an axis with a third mass behind the load, the window fits the chain the measured response
/// asks for (two modes), lists every fitted mass, spring and mode beside the plant's, marks the
/// modes, and Apply writes the whole chain in one undoable edit.
#[test]
fn a_three_mass_axis_is_identified_as_a_chain_and_applied_in_one_undoable_edit() {
    let mut harness = harness();
    let mut three = harness.state().scenario().clone();
    three.plant.chain = vec![pfc_workbench::engine::model::plant::ChainMass {
        mass_kg: 3.0,
        stiffness_n_per_m: 3.0 * (std::f64::consts::TAU * 8.0).powi(2),
        damping_ratio: 0.02,
    }];
    three.model.mass_kg = three.plant.rigid_mass_kg();
    harness.state_mut().queue(Command::Edit {
        scenario: Box::new(three.clone()),
        group: None,
    });
    settle(&mut harness);
    open_flexible(&mut harness);
    let fit = harness
        .state()
        .flexible_window()
        .and_then(|w| w.fit().cloned())
        .expect("the simulated experiment is identified");
    let chain = fit.chosen_chain().expect("a chain fitted");
    assert_eq!(chain.modes(), 2, "{}", fit.order_note);
    // The engine's rows, the third mass's among them (its slider in the plant panel has the
    // same name).
    harness.get_by_label(&chain.masses_kg[2].text(3, "kg"));
    harness.get_by_label(&chain.resonances_hz[1].text(4, "Hz"));
    harness.get_by_label_contains("Model order: 2 modes");
    harness.get_by_label("Apply to plant").click();
    settle(&mut harness);
    let after = harness.state().scenario().clone();
    assert_eq!(after.plant.chain.len(), 1, "the third mass applied");
    assert!(
        (after.plant.chain[0].mass_kg - chain.model.masses_kg[2]).abs() < 1e-12,
        "the fitted m3"
    );
    assert!(
        (after.model.mass_kg - chain.model.masses_kg.iter().sum::<f64>()).abs() < 1e-9,
        "every mass into the controllers' model"
    );
    harness.state_mut().queue(Command::Undo);
    settle(&mut harness);
    assert_eq!(
        harness.state().scenario(),
        &three,
        "one Undo restores it all"
    );
}
