//! Behaviour tests of the workbench window, headless and without GPU (egui_kittest): controls
//! are found by role and label as a screen reader would, and file commands are sent with
//! temporary paths instead of dialogs.

mod common;
#[path = "common/tabs.rs"]
mod tabs;

use common::{harness, harness_with, settle};
use egui::accesskit::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::{NodeT as _, Queryable as _};
use pfc_workbench::engine::control::law::Precision;
use pfc_workbench::engine::control::strategy::Strategy;
use pfc_workbench::engine::export::codegen::{
    CodeOptions, controller_module, listing_name, module_name,
};
use pfc_workbench::engine::linear::{LoopAnalysis, analyse};
use pfc_workbench::engine::scenario::Scenario;
use pfc_workbench::engine::scenario::caption::caption;
use pfc_workbench::engine::scenario::presets;
use pfc_workbench::engine::studies::jerk::JerkDesignConfig;
use pfc_workbench::gui::persisted::{MainTab, ViewState};
use pfc_workbench::gui::{Command, PersistedState, WorkbenchApp};
use tabs::{open_tab, settle_all};

/// The text of the scorecard's headline for the tuned strategy.
fn shown_cycle_time(harness: &Harness<'static, WorkbenchApp>) -> String {
    let node = harness.get_by_label_contains("cycle time:");
    node.accesskit_node().value().unwrap_or_default()
}

/// The entries of the legend above the three plots labelled `label`.
fn legend_rows(harness: &Harness<'static, WorkbenchApp>, label: &str) -> usize {
    harness
        .query_all_by_role_and_label(Role::ListItem, label)
        .count()
}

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
fn toggling_a_strategy_adds_its_legend_row() {
    let view = ViewState {
        visible: vec![Strategy::CascadedPfc],
        ..ViewState::default()
    };
    let mut harness = harness_with(PersistedState {
        view,
        ..PersistedState::default()
    });
    assert_eq!(legend_rows(&harness, "PFC"), 0, "PFC is hidden at first");
    assert_eq!(
        legend_rows(&harness, "Cascaded PFC"),
        1,
        "one legend row above the three plots"
    );
    harness.get_by_role_and_label(Role::Button, "PFC").click();
    harness.run();
    assert_eq!(legend_rows(&harness, "PFC"), 1, "PFC now has a legend row");
    harness.get_by_role_and_label(Role::Button, "PFC").click();
    harness.run();
    assert_eq!(
        legend_rows(&harness, "PFC"),
        0,
        "and hiding it removes them"
    );
}

#[test]
fn loading_a_preset_switches_the_strategy() {
    let mut harness = harness();
    harness.get_by_label("Presets").click();
    harness.run();
    let name = presets::builtin("pfc")
        .expect("the pfc preset checks")
        .get()
        .name
        .clone();
    harness.get_by_label(&format!("pfc — {name}")).click();
    settle(&mut harness);
    assert_eq!(
        harness.state().scenario().strategy,
        Strategy::Pfc,
        "the preset's strategy is selected"
    );
    let combo = harness.get_by_role_and_label(Role::ComboBox, "tuned strategy");
    assert_eq!(
        combo.value().as_deref(),
        Some("PFC"),
        "the tuning panel shows the PFC"
    );
    assert!(
        !harness.state().is_unsaved(),
        "a freshly loaded preset has no unsaved changes"
    );
    assert!(
        shown_cycle_time(&harness).starts_with("PFC cycle time:"),
        "the headline follows the strategy"
    );
}

#[test]
fn a_malformed_preset_shows_its_error_and_keeps_the_scenario() {
    let mut harness = harness();
    let before = harness.state().scenario().clone();
    let dir = tempfile::tempdir().expect("a temporary directory");
    let path = dir.path().join("broken.ron");
    std::fs::write(&path, "(version: 1, plant: (m1_kg: \"heavy\"))")
        .expect("write the broken preset");
    harness.state_mut().queue(Command::Open(path));
    settle(&mut harness);
    harness.get_by_label_contains("cannot read scenario");
    harness.get_by_label_contains("broken.ron");
    assert_eq!(
        harness.state().scenario(),
        &before,
        "the scenario is untouched"
    );
    assert!(
        !harness.state().is_unsaved(),
        "and still has no unsaved changes"
    );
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
fn save_as_writes_a_file_that_reopens_identically() {
    let mut harness = harness();
    harness
        .get_by_role_and_label(Role::Slider, "stroke")
        .set_value_accesskit(500.0);
    settle(&mut harness);
    assert!(harness.state().is_unsaved(), "edited");
    let dir = tempfile::tempdir().expect("a temporary directory");
    let path = dir.path().join("tuned.ron");
    harness.state_mut().queue(Command::SaveAs(path.clone()));
    settle(&mut harness);
    // The preset's expected metrics moved with the stroke: the window asks what to do.
    harness
        .get_by_label("Re-bless them from the current run")
        .click();
    settle(&mut harness);
    assert!(
        !harness.state().is_unsaved(),
        "saving clears the unsaved marker"
    );
    let reread = Scenario::load(&path).expect("the saved file loads");
    assert_eq!(
        reread.get(),
        harness.state().scenario(),
        "and holds the scenario"
    );

    // A save into a missing directory fails and says so.
    harness
        .state_mut()
        .queue(Command::SaveAs(dir.path().join("missing").join("x.ron")));
    harness.run();
    harness.get_by_label_contains("Could not save");
}

#[test]
fn csv_export_holds_the_visible_strategies() {
    let view = ViewState {
        visible: vec![Strategy::Industrial, Strategy::CascadedPfc],
        ..ViewState::default()
    };
    let mut harness = harness_with(PersistedState {
        view,
        ..PersistedState::default()
    });
    let dir = tempfile::tempdir().expect("a temporary directory");
    let path = dir.path().join("traces.csv");
    harness.state_mut().queue(Command::ExportCsv(path.clone()));
    harness.run();
    let csv = std::fs::read_to_string(&path).expect("the CSV was written");
    let mut lines = csv.lines();
    assert!(
        lines
            .next()
            .is_some_and(|h| h.starts_with("strategy,t_s,ref_pos_m")),
        "header names the columns"
    );
    let keys: std::collections::BTreeSet<&str> =
        lines.filter_map(|l| l.split(',').next()).collect();
    assert_eq!(
        keys.into_iter().collect::<Vec<_>>(),
        ["cascaded_pfc", "industrial"],
        "only the visible strategies"
    );
}

#[test]
fn an_unreadable_stored_state_falls_back_to_the_default_with_a_message() {
    let (state, message) = PersistedState::from_stored(Some("(scenario: 42"));
    assert_eq!(
        state,
        PersistedState::default(),
        "falls back to the default"
    );
    assert!(
        message.is_some_and(|m| m.contains("could not be restored")),
        "and says why"
    );
    let stored = PersistedState::default().to_stored();
    let (restored, message) = PersistedState::from_stored(Some(&stored));
    assert_eq!(
        restored,
        PersistedState::default(),
        "a stored state round-trips"
    );
    assert!(message.is_none(), "without a message");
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
fn report_export_writes_the_same_files_as_the_command_line() {
    let mut harness = harness();
    let dir = tempfile::tempdir().expect("a temporary directory");
    let out = dir.path().join("report");
    harness
        .state_mut()
        .queue(Command::ExportReport(out.clone()));
    harness.run();
    for file in [
        "figures.svg",
        "figures.png",
        "scorecard.md",
        "scorecard.csv",
        "tables.md",
        "tables.csv",
        "scenario.ron",
    ] {
        assert!(out.join(file).is_file(), "the report holds {file}");
    }
    let reread = Scenario::load(&out.join("scenario.ron")).expect("the report's scenario loads");
    assert_eq!(
        reread.get(),
        harness.state().scenario(),
        "the report's scenario is the one shown"
    );
    assert!(
        out.join("controller").join("controller.md").is_file(),
        "with the controller code"
    );
    let visible = harness.state().view().visible.len();
    harness.get_by_label_contains(&format!("Wrote the report ({} files)", 7 + 3 * visible + 1));
}

#[test]
fn drive_parameters_export_by_extension() {
    let mut harness = harness();
    let dir = tempfile::tempdir().expect("a temporary directory");
    for (name, marker) in [
        ("drive.md", "|"),
        ("drive.csv", ","),
        ("drive.h", "#define"),
    ] {
        let path = dir.path().join(name);
        harness
            .state_mut()
            .queue(Command::ExportDrive(path.clone()));
        harness.run();
        let text = std::fs::read_to_string(&path).expect("the table was written");
        assert!(text.contains(marker), "{name} is in its format");
    }
    harness
        .state_mut()
        .queue(Command::ExportDrive(dir.path().join("drive.txt")));
    harness.run();
    harness.get_by_label_contains("must end in .md, .csv or .h");
}

#[test]
fn controller_code_export_writes_the_engines_modules_of_the_visible_strategies_and_lists_them() {
    let mut harness = harness();
    harness.get_by_label("File").click();
    harness.run();
    // The menu's items end in their (empty) shortcut.
    harness.get_by_label("Export controller code… ");
    harness.get_by_label("Export controller code, single precision… ");
    let dir = tempfile::tempdir().expect("a temporary directory");
    let out = dir.path().join("controller");
    for precision in Precision::ALL {
        harness.state_mut().queue(Command::ExportController {
            dir: out.clone(),
            precision,
        });
        harness.run();
    }
    let visible = harness.state().view().visible.clone();
    assert!(!visible.is_empty(), "strategies are shown");
    let checked = harness.state().scenario().check().expect("checks");
    for (&strategy, precision) in visible.iter().flat_map(|s| Precision::ALL.map(|p| (s, p))) {
        let options = CodeOptions {
            precision,
            ..CodeOptions::default()
        };
        let module = controller_module(&checked, strategy, options).expect("the law builds");
        for (extension, text) in [("h", &module.header), ("c", &module.source)] {
            let written = std::fs::read_to_string(out.join(format!("{}.{extension}", module.name)))
                .expect("the module was written");
            assert_eq!(&written, text, "the engine's module of {strategy:?}");
        }
        assert!(
            out.join(format!("{}_bench.c", module.name)).is_file(),
            "with its benchmark"
        );
    }
    for precision in Precision::ALL {
        let listing =
            std::fs::read_to_string(out.join(listing_name(precision))).expect("each export's list");
        for &strategy in &visible {
            assert!(
                listing.contains(&module_name(strategy, precision)),
                "{strategy:?} is listed"
            );
        }
    }
    let files = 3 * visible.len() + 1;
    harness.get_by_label_contains(&format!(
        "Wrote the controller code (float) of {} strategies ({files} files, listed in controller_f32.md",
        visible.len()
    ));
    // A folder that cannot be made (a file is in its way) is refused with the reason.
    let blocked = dir.path().join("blocked");
    std::fs::write(&blocked, "a file").expect("a file");
    harness.state_mut().queue(Command::ExportController {
        dir: blocked.join("inside"),
        precision: Precision::Double,
    });
    harness.run();
    harness.get_by_label_contains("Could not write the controller code");
}

/// Writes the tuned strategy's simulated traces as a scope CSV (the engine's own column names).
fn simulated_scope_csv(harness: &Harness<'static, WorkbenchApp>, path: &std::path::Path) {
    let runs = harness.state().runs().expect("the runs arrived");
    let strategy = harness.state().scenario().strategy;
    let csv = runs
        .result(strategy)
        .expect("the tuned strategy ran")
        .traces
        .to_csv();
    std::fs::write(path, csv).expect("write the scope CSV");
}

#[test]
fn an_imported_trace_is_overlaid_in_the_three_plots_and_its_mapping_remembered() {
    let mut harness = harness();
    let dir = tempfile::tempdir().expect("a temporary directory");
    let path = dir.path().join("scope.csv");
    simulated_scope_csv(&harness, &path);
    harness
        .state_mut()
        .queue(Command::ImportMeasured(path.clone()));
    harness.run();
    assert_eq!(legend_rows(&harness, "measured"), 0, "not overlaid yet");
    harness.get_by_label("Overlay measured trace").click();
    harness.run();
    assert_eq!(
        legend_rows(&harness, "measured"),
        1,
        "the measured trace has a legend row"
    );
    let persisted = harness.state().persisted();
    assert_eq!(
        persisted.measured_mappings.len(),
        1,
        "the mapping is remembered for this header"
    );

    // A bad cell: the engine's line and column are shown, the overlay is left as it was.
    let before = harness.state().measured().map(|m| m.id);
    let bad = dir.path().join("bad.csv");
    let text = std::fs::read_to_string(&path).expect("read back");
    let mut lines: Vec<String> = text.lines().map(str::to_owned).collect();
    lines[2] = lines[2].replacen(|c: char| c.is_ascii_digit(), "x", 1);
    std::fs::write(&bad, lines.join("\n")).expect("write the bad CSV");
    harness.state_mut().queue(Command::ImportMeasured(bad));
    harness.run();
    harness.get_by_label("Overlay measured trace").click();
    harness.run();
    assert!(
        harness
            .query_all_by_label_contains("line 3, column")
            .count()
            >= 1,
        "the engine's line and column are shown"
    );
    assert_eq!(
        harness.state().measured().map(|m| m.id),
        before,
        "the overlay is unchanged"
    );
}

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
    harness.state_mut().queue(Command::ShowIdentifyFlexible);
    settle(&mut harness);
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
    harness.state_mut().queue(Command::ShowIdentifyFlexible);
    settle(&mut harness);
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
    harness.state_mut().queue(Command::ShowIdentifyFlexible);
    settle(&mut harness);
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
    harness
        .state_mut()
        .flexible_window_mut()
        .expect("open")
        .band_hz = Some((5.0, 40.0));
    settle(&mut harness);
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
    harness.state_mut().queue(Command::ShowIdentifyFlexible);
    settle(&mut harness);
    // 15 A RMS of noise on a 30 A drive: the current is at its limit for more than 1 % of the
    // record.
    harness
        .state_mut()
        .flexible_window_mut()
        .expect("open")
        .noise_a_rms = 15.0;
    settle(&mut harness);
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
fn jerk_designer_shows_the_engines_cancelling_tj_and_use_this_tj_is_undoable() {
    let mut harness = harness();
    harness
        .get_by_role_and_label(Role::Slider, "jerk time Tj")
        .set_value_accesskit(50.0);
    settle(&mut harness);
    let before = harness.state().scenario().clone();
    assert!(
        (before.trajectory.jerk_time_s - 0.05).abs() < 1e-12,
        "Tj set to 50 ms"
    );
    harness.get_by_label("Vibration suppression").click();
    settle_all(&mut harness);
    let (period, points) = harness
        .state()
        .tabs()
        .suppression
        .worker
        .result
        .as_ref()
        .and_then(|o| o.sweep.as_ref().ok())
        .map(|s| (s.period_s, s.points.len()))
        .expect("the sweep arrived");
    assert_eq!(
        points,
        JerkDesignConfig::fine().steps,
        "the tab sweeps as the engine's configuration for curves says"
    );
    let engine = before.plant.figures().cancelling_jerk_time_s;
    assert!(
        (period - engine).abs() < 1e-15,
        "the sweep's period is the plant's"
    );
    harness.get_by_label_contains(&format!("cancelling Tj = 2π/ω = {:.2} ms", engine * 1e3));
    harness.get_by_label("Use this Tj").click();
    settle_all(&mut harness);
    assert!(
        (harness.state().scenario().trajectory.jerk_time_s - engine).abs() < 1e-15,
        "Use this Tj sets the cancelling jerk time"
    );
    harness.state_mut().queue(Command::Undo);
    settle_all(&mut harness);
    assert_eq!(
        harness.state().scenario(),
        &before,
        "Undo restores the previous jerk time"
    );
}

#[test]
fn envelope_shows_the_worst_case_table() {
    let mut harness = harness();
    open_tab(&mut harness, MainTab::Envelope);
    harness.state_mut().tabs_mut().envelope.settings.cases = 12;
    harness.get_by_label("Run envelope").click();
    settle_all(&mut harness);
    let worst = harness
        .state()
        .tabs()
        .envelope
        .worker
        .result
        .as_ref()
        .and_then(|o| o.envelope.as_ref().ok())
        .map(|e| (e.cases, e.worst.peak_current_a))
        .expect("the envelope arrived");
    assert_eq!(worst.0, 12, "every case ran");
    harness.get_by_label("worst case");
    harness.get_by_label_contains("over 12 mismatched plants");
    harness.get_by_label(
        &pfc_workbench::engine::run::metrics::Metric::PeakCurrent
            .descriptor()
            .format(Some(worst.1)),
    );
}

#[test]
fn accepting_an_auto_tune_changes_the_tuning_and_undo_restores_it() {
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
    let tuned = harness
        .state()
        .tabs()
        .autotune
        .worker
        .result
        .as_ref()
        .and_then(|o| o.result.as_ref().ok())
        .map(|r| r.tuned.tuning.clone())
        .expect("the search finished");
    assert_ne!(tuned, before.tuning, "the search found a better tuning");
    // Over the uncertainty set by default: each score on the nominal plant and in the worst case.
    harness.get_by_label("before, nominal");
    harness.get_by_label("after, worst case");
    harness.get_by_label_contains("Worst case over the uncertainty set: stiffness ×0.9..×1.1");
    harness.get_by_label("Accept").click();
    settle(&mut harness);
    assert_eq!(
        harness.state().scenario().tuning,
        tuned,
        "Accept applies the tuned values"
    );
    let pinned = harness
        .state()
        .pinned()
        .expect("the runs before are pinned");
    assert_eq!(
        pinned.scenario.get(),
        &before,
        "the pinned reference is the run before the tuning"
    );
    harness.state_mut().queue(Command::Undo);
    settle(&mut harness);
    assert_eq!(
        harness.state().scenario(),
        &before,
        "Undo restores the tuning"
    );
}

/// The simulator's analysis of `strategy` in the last runs.
fn analysis(harness: &Harness<'static, WorkbenchApp>, strategy: Strategy) -> LoopAnalysis {
    harness
        .state()
        .runs()
        .expect("the runs arrived")
        .stability
        .of(strategy)
        .expect("every strategy is analysed")
        .clone()
        .expect("the engine analyses the loop")
}

#[test]
fn stability_tab_shows_margins_for_the_default_and_flags_an_unstable_tuning() {
    let mut harness = harness();
    open_tab(&mut harness, MainTab::Stability);
    let cascaded = analysis(&harness, Strategy::CascadedPfc);
    assert!(cascaded.stable, "the default tuning is stable");
    // The table cell holds exactly the engine's phase margin (the tuned-loop line beside the
    // sliders quotes it too, inside a longer label).
    harness.get_by_label(&cascaded.margins.phase_margin_summary());
    let unstable_loops = Strategy::ALL
        .iter()
        .filter(|&&s| !analysis(&harness, s).stable)
        .count();
    assert_eq!(
        harness
            .query_all_by_label_contains("UNSTABLE on the flexible plant")
            .count(),
        unstable_loops,
        "only the unstable loops are flagged"
    );

    // The industrial feedback is proportional to kv: beyond the upward gain margin it is unstable.
    let mut unstable = harness.state().scenario().clone();
    let industrial = analyse(&unstable.check().expect("checks"), Strategy::Industrial)
        .expect("the engine analyses the industrial loop");
    assert_eq!(
        analysis(&harness, Strategy::Industrial),
        industrial,
        "the tab shows the engine's analysis"
    );
    harness.get_by_label(&industrial.margins.gain_margin_summary());
    let upward = industrial
        .margins
        .upward_gain_margin
        .expect("the flexible plant limits the gain")
        .margin_db;
    unstable.tuning.industrial.kv_a_per_m_per_s *= 1.5 * 10f64.powf(upward / 20.0);
    harness.state_mut().queue(Command::Edit {
        scenario: Box::new(unstable),
        group: None,
    });
    settle_all(&mut harness);
    let industrial = analysis(&harness, Strategy::Industrial);
    assert!(!industrial.stable, "the engine calls this tuning unstable");
    assert!(
        harness
            .query_all_by_label_contains("UNSTABLE on the flexible plant")
            .count()
            >= 1,
        "and the tab says so"
    );
}

#[test]
fn a_refused_tuning_is_not_accepted_pins_nothing_and_shows_the_refusal() {
    let mut harness = harness();
    harness.state_mut().queue(Command::Pin);
    settle(&mut harness);
    let pinned = harness
        .state()
        .pinned()
        .map(|p| p.id)
        .expect("the runs are pinned");
    // Newer runs, which an Accept would pin.
    let mut edited = harness.state().scenario().clone();
    edited.trajectory.stroke_m *= 0.5;
    harness.state_mut().queue(Command::Edit {
        scenario: Box::new(edited),
        group: None,
    });
    settle(&mut harness);
    assert_ne!(
        harness.state().runs().map(|r| r.id),
        Some(pinned),
        "the runs have moved on"
    );
    // (The edit retired the confirmation of the pin, which spoke of the runs before it.)
    let message = harness.state().message().cloned();
    let before = harness.state().scenario().clone();
    let mut tuned = before.clone();
    tuned.tuning.pfc.clrt_s = -1.0;
    harness
        .state_mut()
        .queue(Command::AcceptTuning(Box::new(tuned)));
    settle(&mut harness);
    assert_eq!(
        harness.state().scenario(),
        &before,
        "the refused tuning is not applied"
    );
    assert_eq!(
        harness.state().pinned().map(|p| p.id),
        Some(pinned),
        "the pinned runs are the ones pinned before"
    );
    assert_eq!(
        harness.state().message(),
        message.as_ref(),
        "the message is left as it was"
    );
    assert_eq!(
        harness.query_all_by_label_contains("Accepted").count(),
        0,
        "nothing says Accepted"
    );
    harness.get_by_label_contains("Refused: tuning.pfc.clrt_s = -1");
}

#[test]
fn the_status_bar_shows_the_engines_caption_of_the_scenario() {
    let harness = harness();
    let state = harness.state();
    let expected = caption(state.scenario(), &state.view().visible).one_line();
    harness.get_by_label(&expected);
}

#[test]
fn a_refused_auto_tune_setting_names_the_field_and_changes_nothing() {
    let mut harness = harness();
    let before = harness.state().scenario().clone();
    open_tab(&mut harness, MainTab::AutoTune);
    harness
        .state_mut()
        .tabs_mut()
        .autotune
        .settings
        .ringing_bound_m = Some(0.0);
    harness.get_by_label("Run auto-tune").click();
    settle_all(&mut harness);
    harness.get_by_label_contains("autotune.ringing_bound_m");
    assert_eq!(
        harness.query_all_by_label("Accept").count(),
        0,
        "nothing to accept"
    );
    assert_eq!(
        harness.state().scenario(),
        &before,
        "the scenario is untouched"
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
    harness.state_mut().queue(Command::ShowIdentifyFlexible);
    settle(&mut harness);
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
