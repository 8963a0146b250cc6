//! The parameters panel in the window, headless and without GPU (egui_kittest): every slider
//! found by its label, each strategy's own tuning controls, an edit that reruns the strategies
//! (the headline follows the rise time, the speed loop's reading, the uncertainty set) and is
//! undone and redone, a typed value out of range refused with the engine's reason, the tuned
//! loop's verdict beside the sliders, and a mass added behind the load shown with its modes.

mod common;
#[path = "common/headline.rs"]
mod headline;

use common::{harness, settle};
use egui::accesskit::Role;
use egui_kittest::kittest::{NodeT as _, Queryable as _};
use headline::shown_cycle_time;
use pfc_workbench::engine::control::strategy::Strategy;
use pfc_workbench::engine::linear::analyse;
use pfc_workbench::gui::Command;

#[test]
fn every_parameter_slider_is_found_by_its_label() {
    let mut harness = harness();
    // Four groups start collapsed.
    harness.get_by_label("Controller model").click_accesskit();
    harness.get_by_label("Specification").click_accesskit();
    harness.get_by_label("Uncertainty").click_accesskit();
    harness.get_by_label("Simulation").click_accesskit();
    harness.run();
    for label in [
        "m1",
        "m2",
        "extra load",
        "stiffness k",
        "damping ratio ζ",
        "viscous friction",
        "dry friction",
        "force constant kf",
        "current limit",
        "model mass",
        "model viscous friction",
        "stroke",
        "vmax",
        "amax",
        "jerk time Tj",
        "CLRT",
        "position-loop CLRT",
        "base functions",
        "Te",
        "settling window",
        "overshoot limit",
        "load ringing bound",
        "motor window",
        "end-effector window",
        "in-position dwell",
        "stiffness ×min",
        "stiffness ×max",
        "load change min",
        "load change max",
        "damping ×min",
        "damping ×max",
    ] {
        let slider = harness.get_by_role_and_label(Role::Slider, label);
        assert!(
            slider.value().is_some() || slider.accesskit_node().numeric_value().is_some(),
            "slider {label} has a value"
        );
    }
    harness.get_by_label_contains("searches and maps hold the spec over: stiffness ×0.9..×1.1");
}

/// The uncertainty set is edited in the window as any field: a wider stiffness range is one
/// undoable edit, and the set's description follows it.
#[test]
fn the_uncertainty_set_is_edited_in_the_parameters_panel() {
    let mut harness = harness();
    harness.get_by_label("Uncertainty").click_accesskit();
    harness.run();
    harness
        .get_by_role_and_label(Role::Slider, "stiffness ×min")
        .set_value_accesskit(0.8);
    settle(&mut harness);
    assert_eq!(
        harness.state().scenario().uncertainty.stiffness_factor_min,
        0.8
    );
    harness.get_by_label_contains("stiffness ×0.8..×1.1");
    harness.state_mut().queue(Command::Undo);
    settle(&mut harness);
    assert_eq!(
        harness.state().scenario().uncertainty.stiffness_factor_min,
        0.9
    );
}

#[test]
fn moving_clrt_changes_the_shown_cycle_time() {
    let mut harness = harness();
    assert_eq!(
        harness.state().scenario().strategy,
        Strategy::CascadedPfc,
        "opens on the cascaded preset"
    );
    let before = shown_cycle_time(&harness);
    harness
        .get_by_role_and_label(Role::Slider, "CLRT")
        .set_value_accesskit(150.0);
    settle(&mut harness);
    let clrt = harness.state().scenario().tuning.cascaded.speed.clrt_s;
    assert!(
        (clrt - 0.150).abs() < 1e-9,
        "the speed-loop CLRT is now 150 ms, got {clrt}"
    );
    let after = shown_cycle_time(&harness);
    assert_ne!(before, after, "the shown cycle time must follow the CLRT");
    assert!(
        harness.state().is_unsaved(),
        "an edit marks the scenario unsaved"
    );
    harness.get_by_label("• unsaved changes");
}

#[test]
fn a_typed_value_out_of_range_is_refused_with_the_engines_reason() {
    let mut harness = harness();
    let before = harness.state().scenario().clone();
    harness
        .get_by_role_and_label(Role::Slider, "m1")
        .set_value_accesskit(-3.0);
    settle(&mut harness);
    assert_eq!(
        harness.state().scenario(),
        &before,
        "the refused value is not applied"
    );
    let nodes = harness
        .query_all_by_label_contains("plant.m1_kg = -3 is out of range (allowed: 0.1 to 10000 kg)")
        .count();
    assert!(nodes >= 1, "the engine's message is shown");
}

#[test]
fn undo_restores_an_edit_and_redo_reapplies_it() {
    let mut harness = harness();
    let before = harness.state().scenario().clone();
    harness
        .get_by_role_and_label(Role::Slider, "m2")
        .set_value_accesskit(40.0);
    settle(&mut harness);
    let edited = harness.state().scenario().clone();
    assert!((edited.plant.m2_kg - 40.0).abs() < 1e-9, "m2 edited");
    harness.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    settle(&mut harness);
    assert_eq!(
        harness.state().scenario(),
        &before,
        "Ctrl+Z restores the previous scenario"
    );
    harness.key_press_modifiers(
        egui::Modifiers::COMMAND | egui::Modifiers::SHIFT,
        egui::Key::Z,
    );
    settle(&mut harness);
    assert_eq!(
        harness.state().scenario(),
        &edited,
        "Ctrl+Shift+Z redoes it"
    );
}

#[test]
fn each_strategy_shows_its_own_tuning_controls() {
    let mut harness = harness();
    for (key, sliders) in [
        ("industrial", &["kp", "kv", "integral time"][..]),
        ("pfc", &["CLRT", "base functions", "integral gain"][..]),
        (
            "cascaded_pfc",
            &["CLRT", "position-loop CLRT", "position-loop base functions"][..],
        ),
        ("composite_pfc", &["kp", "CLRT", "base functions"][..]),
    ] {
        harness
            .state_mut()
            .queue(Command::LoadBuiltin(key.to_owned()));
        settle(&mut harness);
        for label in sliders {
            harness.get_by_role_and_label(Role::Slider, label);
        }
        let gains = harness
            .query_all_by_label_contains("gains (eq. 12)")
            .count();
        let expected = match key {
            "industrial" => 0,
            "cascaded_pfc" => 2,
            _ => 1,
        };
        assert_eq!(
            gains, expected,
            "{key} shows the engine's gains of each of its PFC loops"
        );
    }
}

#[test]
fn the_tuned_loop_verdict_stands_beside_the_sliders_and_turns_red_when_unstable() {
    let mut harness = harness();
    let scenario = harness.state().scenario().clone();
    let engine = analyse(&scenario.check().expect("checks"), scenario.strategy)
        .expect("the engine analyses the tuned loop");
    assert!(engine.stable, "the default tuning is stable");
    harness.get_by_label_contains(&format!(
        "flexible plant: stable · GM {}",
        engine.margins.gain_margin_summary()
    ));
    assert_eq!(
        harness
            .query_all_by_label_contains("UNSTABLE on the flexible plant")
            .count(),
        0,
        "no red mark on a stable loop"
    );

    // 80 times the industrial kv is past its 35.5 dB gain margin.
    let mut unstable = scenario;
    unstable.strategy = Strategy::Industrial;
    unstable.tuning.industrial.kv_a_per_m_per_s *= 80.0;
    harness.state_mut().queue(Command::Edit {
        scenario: Box::new(unstable),
        group: None,
    });
    settle(&mut harness);
    harness.get_by_label_contains("UNSTABLE on the flexible plant");
}

#[test]
fn choosing_the_following_speed_loop_reruns_cascaded_pfc_with_one_coincidence_point() {
    let mut harness = harness();
    let before = shown_cycle_time(&harness);
    harness
        .query_all_by_role(Role::ComboBox)
        .find(|n| {
            n.accesskit_node()
                .value()
                .is_some_and(|v| v.contains("speed loop as tuned"))
        })
        .expect("the speed-loop choice")
        .click();
    harness.run();
    harness
        .get_by_label("speed loop follows its reference (h = 1)")
        .click();
    settle(&mut harness);
    let reading = harness.state().scenario().tuning.cascaded.speed_loop;
    assert_eq!(
        reading,
        pfc_workbench::engine::control::strategy::SpeedLoopReading::FollowsReference,
        "the choice edits the scenario"
    );
    harness.get_by_label_contains("not used: one point, h = 1");
    let after = shown_cycle_time(&harness);
    assert_ne!(before, after, "the runs follow the reading: {after}");
    assert!(after.contains("1.0330 s"), "{after}");
}

#[test]
fn a_mass_added_behind_the_load_is_edited_shown_with_its_modes_and_undone_in_one_step() {
    let mut harness = harness();
    let before = harness.state().scenario().clone();
    harness
        .get_by_label("add a mass behind the load")
        .click_accesskit();
    settle(&mut harness);
    assert_eq!(
        harness.state().scenario().plant.chain.len(),
        1,
        "one mass added"
    );
    harness
        .get_by_role_and_label(Role::Slider, "spring k3")
        .set_value_accesskit(250.0);
    settle(&mut harness);
    let plant = &harness.state().scenario().plant;
    assert!(
        (plant.chain[0].stiffness_n_per_m - 2.5e5).abs() < 1e-6,
        "k3 in kN/m"
    );
    // The engine's modes (11.2 and 40.2 Hz), shown beside the plant's sliders to three digits.
    let held: Vec<String> = plant
        .clamped_modes(true)
        .iter()
        .map(|m| format!("{:.1} Hz", m.frequency_hz))
        .collect();
    harness.get_by_label_contains(&format!("modes with the motor held {}", held.join(", ")));
    harness.get_by_label_contains("end effector m3");
    // The load plot follows the end effector, and says which.
    harness.get_by_label("End effector m3");
    harness.get_by_label("position x3");
    harness.get_by_label("remove").click_accesskit();
    settle(&mut harness);
    assert!(harness.state().scenario().plant.chain.is_empty(), "removed");
    harness.state_mut().queue(Command::Undo);
    settle(&mut harness);
    assert_eq!(
        harness.state().scenario().plant.chain.len(),
        1,
        "the removal undone"
    );
    harness.state_mut().queue(Command::Undo);
    harness.state_mut().queue(Command::Undo);
    settle(&mut harness);
    assert_eq!(
        harness.state().scenario(),
        &before,
        "back to the two-mass axis"
    );
}
