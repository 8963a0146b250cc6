//! What the window reads and writes, headless and without GPU (egui_kittest), file commands sent
//! with temporary paths instead of dialogs: a preset loaded switches the strategy and a malformed
//! one leaves the scenario as it was, Save As writes a file that reopens identically, an
//! unreadable stored state falls back to the default and says so, the status bar names the
//! scenario held, and the exports (the visible traces as CSV, the report, the drive's parameters
//! by extension, the controller code) write what the engine and the command line write.

mod common;
#[path = "common/headline.rs"]
mod headline;

use common::{harness, harness_with, settle};
use egui::accesskit::Role;
use egui_kittest::kittest::Queryable as _;
use headline::shown_cycle_time;
use pfc_workbench::engine::control::law::Precision;
use pfc_workbench::engine::control::strategy::Strategy;
use pfc_workbench::engine::export::codegen::{
    CodeOptions, controller_module, listing_name, module_name,
};
use pfc_workbench::engine::scenario::Scenario;
use pfc_workbench::engine::scenario::caption::caption;
use pfc_workbench::engine::scenario::presets;
use pfc_workbench::gui::persisted::ViewState;
use pfc_workbench::gui::{Command, PersistedState};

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

#[test]
fn the_status_bar_shows_the_engines_caption_of_the_scenario() {
    let harness = harness();
    let state = harness.state();
    let expected = caption(state.scenario(), &state.view().visible).one_line();
    harness.get_by_label(&expected);
}
