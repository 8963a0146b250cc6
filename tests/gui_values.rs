//! Behaviour tests of what the window applies, writes and says: typed values apply on Enter and a
//! refused one keeps the old value; saved files pass `check` or say why; loads over unsaved edits
//! ask first; the Presets menu names the folders it looks in; typed paths and messages are
//! absolute; undo and redo say what they did, an edit that changes nothing is no step, and a
//! confirmation is retired by the next action; typed text that is no number says so. Headless,
//! without GPU (egui_kittest).

mod common;
#[path = "common/tabs.rs"]
mod tabs;

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use common::{harness, settle};
use egui::accesskit::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::{NodeT as _, Queryable as _};
use pfc_workbench::engine::scenario::Scenario;
use pfc_workbench::engine::scenario::presets;
use pfc_workbench::engine::studies::verify_expected;
use pfc_workbench::gui::command::FileAction;
use pfc_workbench::gui::files::{DialogFuture, DialogSupport, Dialogs};
use pfc_workbench::gui::persisted::MainTab;
use pfc_workbench::gui::questions::Question;
use pfc_workbench::gui::{Command, WorkbenchApp};
use tabs::{open_tab, settle_all};

fn message(harness: &Harness<'static, WorkbenchApp>) -> String {
    harness
        .state()
        .message()
        .map(|m| m.text.clone())
        .unwrap_or_default()
}

/// Edits the speed-loop CLRT of the default (cascaded) preset, which moves the metrics it
/// expects.
fn edit_clrt(harness: &mut Harness<'static, WorkbenchApp>) {
    harness
        .get_by_role_and_label(Role::Slider, "CLRT")
        .set_value_accesskit(150.0);
    settle(harness);
    assert!(harness.state().is_unsaved(), "the CLRT is edited");
}

#[test]
fn a_typed_value_applies_on_enter_and_a_refused_one_keeps_the_old_value_visibly() {
    let mut harness = harness();
    let before = harness.state().scenario().clone();
    let m1 = before.plant.m1_kg;
    harness
        .get_by_role_and_label(Role::SpinButton, "m1")
        .click();
    harness.run();
    // Typed one key at a time, as a user types: no keystroke applies anything.
    for key in ["1", "e", "9"] {
        harness
            .get_by_role_and_label(Role::SpinButton, "m1")
            .type_text(key);
        settle(&mut harness);
        assert_eq!(
            harness.state().scenario(),
            &before,
            "typing `{key}` applies nothing before Enter"
        );
        assert!(
            harness.state().rejection().is_none(),
            "nor refuses anything"
        );
    }
    harness.key_press(egui::Key::Enter);
    settle(&mut harness);
    assert_eq!(
        harness.state().scenario(),
        &before,
        "the refused 1e9 kg leaves the scenario as it was, not at 1 kg"
    );
    let banner = harness.get_by_label_contains("Refused: plant.m1_kg = 1000000000");
    let text = banner
        .accesskit_node()
        .value()
        .or_else(|| banner.accesskit_node().label())
        .unwrap_or_default();
    let kept = format!("plant.m1_kg stays at {m1} kg");
    assert!(text.contains(&kept), "the banner says what stays: {text}");
    let shown = harness
        .get_by_role_and_label(Role::SpinButton, "m1")
        .accesskit_node()
        .numeric_value();
    assert_eq!(shown, Some(m1), "the value box shows the value kept");
    let runs = harness.state().runs().expect("the runs arrived");
    assert_eq!(
        runs.scenario.get(),
        &before,
        "the traces are of the scenario kept"
    );

    // An allowed typed value applies on Enter.
    harness
        .get_by_role_and_label(Role::SpinButton, "m1")
        .click();
    harness.run();
    harness
        .get_by_role_and_label(Role::SpinButton, "m1")
        .type_text("3");
    settle(&mut harness);
    assert_eq!(harness.state().scenario(), &before, "not before Enter");
    harness.key_press(egui::Key::Enter);
    settle(&mut harness);
    assert!(
        (harness.state().scenario().plant.m1_kg - 3.0).abs() < 1e-12,
        "3 kg applies on Enter"
    );
    assert!(harness.state().rejection().is_none(), "and is not refused");
}

#[test]
fn saving_an_edited_preset_asks_about_its_expected_metrics_and_a_reblessed_file_passes_check() {
    let mut harness = harness();
    let preset_name = harness.state().scenario().name.clone();
    edit_clrt(&mut harness);
    let dir = tempfile::tempdir().expect("a temporary directory");
    let path = dir.path().join("tuned.ron");
    harness.state_mut().queue(Command::SaveAs(path.clone()));
    settle(&mut harness);
    let Some(Question::Expectations { deviations, .. }) = harness.state().question() else {
        panic!("the stale expectations are asked about");
    };
    assert!(!deviations.is_empty(), "the engine names the moved metrics");
    assert!(!path.exists(), "nothing is written before the answer");
    harness.get_by_label("The expected metrics no longer hold");
    harness
        .get_by_label("Re-bless them from the current run")
        .click();
    settle(&mut harness);
    let saved = Scenario::load(&path).expect("the saved file loads");
    assert_eq!(
        verify_expected(&saved).expect("the file simulates"),
        Vec::new(),
        "`check` passes on the file the workbench wrote"
    );
    assert!(!saved.get().expected.is_empty(), "it still expects metrics");
    assert_eq!(saved.get().name, "tuned", "renamed after its new file");
    assert_ne!(saved.get().name, preset_name, "no longer the preset's name");
    assert_eq!(
        saved.get(),
        harness.state().scenario(),
        "the window holds what it saved"
    );
    assert!(!harness.state().is_unsaved(), "and nothing is unsaved");
    let text = message(&harness);
    assert!(
        text.contains("re-blessed") && text.contains(&path.display().to_string()),
        "the message says where and what: {text}"
    );
}

#[test]
fn dropped_or_kept_expectations_are_said_and_the_report_asks_too() {
    let mut harness = harness();
    edit_clrt(&mut harness);
    let dir = tempfile::tempdir().expect("a temporary directory");

    let kept = dir.path().join("kept.ron");
    harness.state_mut().queue(Command::SaveAs(kept.clone()));
    settle(&mut harness);
    harness.get_by_label("Keep them (check will fail)").click();
    settle(&mut harness);
    let file = Scenario::load(&kept).expect("the kept file loads");
    assert!(
        !verify_expected(&file).expect("simulates").is_empty(),
        "the kept expectations fail `check`"
    );
    harness.get_by_label_contains("`pfc-workbench check` will fail on it");

    // The report's scenario.ron: the same question, the same answers.
    let report = dir.path().join("report");
    harness
        .state_mut()
        .queue(Command::ExportReport(report.clone()));
    settle(&mut harness);
    assert!(
        matches!(
            harness.state().question(),
            Some(Question::Expectations { .. })
        ),
        "the report asks too"
    );
    harness.get_by_label("Drop the expected metrics").click();
    settle(&mut harness);
    let file = Scenario::load(&report.join("scenario.ron")).expect("the report's scenario");
    assert!(
        file.get().expected.is_empty(),
        "the report's scenario expects nothing"
    );
    assert!(
        message(&harness).contains("expected metrics dropped"),
        "and says so: {}",
        message(&harness)
    );

    // Cancel writes nothing.
    let cancelled = dir.path().join("cancelled.ron");
    harness
        .state_mut()
        .queue(Command::SaveAs(cancelled.clone()));
    settle(&mut harness);
    harness.get_by_label("Cancel").click();
    settle(&mut harness);
    assert!(!cancelled.exists(), "a cancelled save writes nothing");
    assert!(
        harness.state().question().is_none(),
        "and closes the question"
    );
}

#[test]
fn loading_a_preset_over_unsaved_edits_asks_first() {
    let mut harness = harness();
    harness
        .get_by_role_and_label(Role::Slider, "m2")
        .set_value_accesskit(40.0);
    settle(&mut harness);
    let edited = harness.state().scenario().clone();
    let name = presets::builtin("pfc")
        .expect("the pfc preset checks")
        .get()
        .name
        .clone();
    let pick = |harness: &mut Harness<'static, WorkbenchApp>| {
        harness.get_by_label("Presets").click();
        harness.run();
        harness.get_by_label(&format!("pfc — {name}")).click();
        settle(harness);
    };
    pick(&mut harness);
    harness.get_by_label("Discard the unsaved changes?");
    assert_eq!(
        harness.state().scenario(),
        &edited,
        "nothing is loaded before the answer"
    );
    harness.get_by_label("Cancel").click();
    settle(&mut harness);
    assert_eq!(
        harness.state().scenario(),
        &edited,
        "Cancel keeps the edits"
    );
    assert!(
        harness.state().question().is_none(),
        "and closes the question"
    );

    pick(&mut harness);
    harness.get_by_label("Discard the changes and load").click();
    settle(&mut harness);
    assert_eq!(
        harness.state().scenario(),
        presets::builtin("pfc").expect("checks").get(),
        "the answer loads the preset"
    );
    assert!(
        !harness.state().is_unsaved(),
        "which has no unsaved changes"
    );
}

#[test]
fn the_presets_menu_lists_the_files_of_every_folder_it_looks_in_and_says_where() {
    let mut harness = harness();
    let folders = harness.state().preset_folders().to_vec();
    let exe_dir = std::env::current_exe()
        .expect("the test's executable")
        .parent()
        .map(Path::to_path_buf)
        .expect("its folder");
    assert!(
        folders.contains(&exe_dir.join("presets")),
        "looks beside the executable: {folders:?}"
    );
    assert!(
        folders.iter().all(|f| f.is_absolute()),
        "every folder is absolute: {folders:?}"
    );
    let cwd = std::env::current_dir().expect("a working directory");
    assert_eq!(
        folders.first(),
        Some(&cwd.join("presets")),
        "the working directory's first"
    );

    let dir = tempfile::tempdir().expect("a temporary directory");
    let mine = dir.path().join("presets");
    std::fs::create_dir(&mine).expect("a presets folder");
    let mut preset = presets::builtin("pfc").expect("checks").get().clone();
    preset.name = "mine".to_owned();
    preset.save(&mine.join("mine.ron")).expect("saved");
    let missing = dir.path().join("missing");
    harness
        .state_mut()
        .set_preset_folders(vec![missing.clone(), mine.clone()]);
    harness.get_by_label("Presets").click();
    harness.run();
    harness.get_by_label(&missing.display().to_string());
    harness.get_by_label("(no such folder)");
    harness.get_by_label(&mine.display().to_string());
    harness.get_by_label("mine.ron").click();
    settle(&mut harness);
    assert_eq!(
        harness.state().scenario().name,
        "mine",
        "a file of the folder loads"
    );
}

fn never_opens(_: FileAction, _: Option<&Path>) -> DialogFuture {
    panic!("no dialog may open on a desktop that has none")
}

fn bare_x_server() -> DialogSupport {
    DialogSupport::from_desktop(Err("no session bus".to_owned()), false)
}

/// `to` as a path relative to the working directory (through `..`), as a user might type it.
fn relative_to_cwd(to: &Path) -> PathBuf {
    let cwd = std::env::current_dir().expect("a working directory");
    let mut out = PathBuf::new();
    for _ in cwd.components().skip(1) {
        out.push("..");
    }
    out.join(to.strip_prefix("/").expect("an absolute path"))
}

#[test]
fn a_typed_path_prompt_shows_the_absolute_path_and_the_save_reports_where_it_wrote() {
    let mut harness = harness();
    harness
        .state_mut()
        .set_dialogs(Dialogs::new(never_opens, bare_x_server));
    harness.state_mut().queue(Command::Ask(FileAction::SaveAs));
    let deadline = Instant::now() + Duration::from_secs(10);
    while harness.query_by_label("path of the .ron file:").is_none() {
        assert!(Instant::now() < deadline, "the typed-path prompt opens");
        harness.run_ok();
        std::thread::sleep(Duration::from_millis(10));
    }
    let field = harness.get_by_role_and_label(Role::TextInput, "path of the .ron file:");
    let shown = PathBuf::from(field.value().unwrap_or_default());
    assert!(
        shown.is_absolute(),
        "the prompt holds an absolute path: {shown:?}"
    );
    assert_eq!(
        shown.parent(),
        Some(std::env::current_dir().expect("cwd").as_path()),
        "in the working directory, where a bare name would go"
    );

    let dir = tempfile::tempdir().expect("a temporary directory");
    let target = dir.path().join("typed.ron");
    let typed = relative_to_cwd(&target);
    harness.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::A);
    harness.run();
    harness
        .get_by_role_and_label(Role::TextInput, "path of the .ron file:")
        .type_text(&typed.display().to_string());
    harness.run();
    harness.get_by_label("OK").click();
    settle(&mut harness);
    assert!(target.is_file(), "the relative path {typed:?} was written");
    let canonical = target.canonicalize().expect("exists");
    let text = message(&harness);
    let reported = text
        .strip_prefix("Saved ")
        .and_then(|t| t.strip_suffix('.'))
        .map(PathBuf::from)
        .unwrap_or_default();
    assert!(
        reported.is_absolute(),
        "the message names an absolute path: {text}"
    );
    assert_eq!(
        reported.canonicalize().ok(),
        Some(canonical),
        "the file written: {text}"
    );
    let path = harness
        .state()
        .persisted()
        .path
        .expect("the scenario's file");
    assert!(
        path.is_absolute(),
        "the scenario's file is absolute: {path:?}"
    );
}

#[test]
fn undo_and_redo_say_what_they_did_and_no_stale_message_stays() {
    let mut harness = harness();
    harness
        .state_mut()
        .queue(Command::LoadBuiltin("pfc".to_owned()));
    settle(&mut harness);
    harness.get_by_label("Loaded the built-in preset pfc.");
    harness.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    settle(&mut harness);
    harness.get_by_label("Undid loading the built-in preset pfc.");
    assert_eq!(
        harness
            .query_all_by_label_contains("Loaded the built-in preset")
            .count(),
        0,
        "the load's confirmation is gone after its undo"
    );
    harness.key_press_modifiers(
        egui::Modifiers::COMMAND | egui::Modifiers::SHIFT,
        egui::Key::Z,
    );
    settle(&mut harness);
    harness.get_by_label("Redid loading the built-in preset pfc.");

    // An edit retires the confirmation of what came before it; its undo names the field.
    harness
        .get_by_role_and_label(Role::Slider, "m2")
        .set_value_accesskit(40.0);
    settle(&mut harness);
    assert_eq!(
        harness.query_all_by_label_contains("Redid").count(),
        0,
        "the redo's confirmation is gone after an edit"
    );
    harness.state_mut().queue(Command::Undo);
    settle(&mut harness);
    harness.get_by_label("Undid the change of plant.m2_kg.");

    // An accepted tuning, undone: nothing says Accepted any more.
    let mut tuned = harness.state().scenario().clone();
    tuned.tuning.pfc.clrt_s *= 1.5;
    harness
        .state_mut()
        .queue(Command::AcceptTuning(Box::new(tuned)));
    settle(&mut harness);
    harness.get_by_label_contains("Accepted the tuning");
    harness.state_mut().queue(Command::Undo);
    settle(&mut harness);
    harness.get_by_label("Undid accepting the auto-tuner's tuning.");
    assert_eq!(
        harness.query_all_by_label_contains("Accepted").count(),
        0,
        "nothing says Accepted after the undo"
    );

    // A screenshot shows the window, not the message of the export before it.
    let dir = tempfile::tempdir().expect("a temporary directory");
    harness
        .state_mut()
        .queue(Command::ExportCsv(dir.path().join("traces.csv")));
    harness.run();
    harness.get_by_label_contains("Exported");
    harness
        .state_mut()
        .queue(Command::Screenshot(dir.path().join("shot.png")));
    harness.step();
    harness.step();
    assert_eq!(
        harness.query_all_by_label_contains("Exported").count(),
        0,
        "the frame captured does not show the export's message"
    );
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
fn an_edit_of_two_fields_is_named_in_the_singular_for_the_second() {
    let mut harness = harness();
    let mut edited = harness.state().scenario().clone();
    edited.plant.m1_kg += 1.0;
    edited.plant.m2_kg += 1.0;
    harness.state_mut().queue(Command::Edit {
        scenario: Box::new(edited),
        group: None,
    });
    settle(&mut harness);
    harness.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    settle(&mut harness);
    let text = message(&harness);
    assert!(
        text.contains("and 1 more field (") && !text.contains("1 more fields"),
        "one more field, singular: {text}"
    );
}

#[test]
fn undid_does_not_linger_through_a_later_run() {
    let mut harness = harness();
    harness
        .get_by_role_and_label(Role::Slider, "m2")
        .set_value_accesskit(40.0);
    settle(&mut harness);
    harness.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    settle(&mut harness);
    assert!(
        message(&harness).starts_with("Undid"),
        "{}",
        message(&harness)
    );
    open_tab(&mut harness, MainTab::Envelope);
    harness.get_by_label("Run envelope").click();
    settle_all(&mut harness);
    assert!(
        !message(&harness).starts_with("Undid"),
        "the undo's confirmation is retired by the next action: {}",
        message(&harness)
    );
}

#[test]
fn typed_garbage_says_it_is_not_a_number_and_which_value_stays() {
    let mut harness = harness();
    let before = harness.state().scenario().clone();
    harness
        .get_by_role_and_label(Role::SpinButton, "m2")
        .click();
    harness.run();
    harness
        .get_by_role_and_label(Role::SpinButton, "m2")
        .type_text("abc");
    harness.run();
    harness.key_press(egui::Key::Enter);
    settle(&mut harness);
    assert_eq!(harness.state().scenario(), &before, "nothing changes");
    harness.get_by_label("“abc” is not a number: m2 stays at 20 kg");
}
