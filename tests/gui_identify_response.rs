//! The flexible identification window on a measured frequency response, headless
//! (egui_kittest): a response exported as a drive tool writes it (the engine's own estimate of
//! the simulated default axis, in mm/A with its coherence) is read through File › Import
//! measured frequency response…, chosen and fitted to the time record's m1, m2 and k; Apply
//! writes them in one undoable edit, and notches are placed on it as on a record. A file
//! without a unit shows the engine's refusal and no fit, and reads once the unit is typed; one
//! without coherence is fitted and says so.

mod common;
#[path = "common/stiff_axis.rs"]
mod stiff_axis;

use std::path::Path;

use common::{harness, settle};
use egui::accesskit::Role;
use egui_kittest::kittest::Queryable as _;
use pfc_workbench::engine::control::strategy::Strategy;
use pfc_workbench::engine::identification::FlexibleFit;
use pfc_workbench::engine::linear::{DEFAULT_TARGET_DB, place_notches_on};
use pfc_workbench::gui::{Command, WorkbenchApp};
use stiff_axis::stiff_industrial_axis;

/// The fitted band's lines of `fit`'s motor response as a drive tool's export: frequency in Hz,
/// real and imaginary parts in mm/A (`unit` in the header, or none), and the coherence.
fn export(fit: &FlexibleFit, unit: bool) -> String {
    let motor = &fit.responses[0];
    let named = |part: &str| {
        if unit {
            format!("{part} [mm/A]")
        } else {
            part.to_owned()
        }
    };
    let mut text = format!("f [Hz],{},{},coherence\n", named("re"), named("im"));
    for k in (0..motor.frf.frequency_hz.len()).filter(|&k| motor.used[k]) {
        let h = motor.frf.response[k] * 1e3;
        text += &format!(
            "{},{},{},{}\n",
            motor.frf.frequency_hz[k], h.re, h.im, motor.frf.coherence[k]
        );
    }
    text
}

/// Opens the flexible window on the simulated experiment (the time record), writes its fit's
/// response to `path` (the unit in the header when `unit`) and imports it: the time record's
/// fit and the lines written.
fn import_the_time_fit(
    harness: &mut egui_kittest::Harness<'static, WorkbenchApp>,
    path: &Path,
    unit: bool,
) -> (FlexibleFit, usize) {
    harness.state_mut().queue(Command::ShowIdentifyFlexible);
    settle(harness);
    let time_fit = harness
        .state()
        .flexible_window()
        .and_then(|w| w.fit().cloned())
        .expect("the simulated experiment is identified");
    let text = export(&time_fit, unit);
    std::fs::write(path, &text).expect("written");
    harness
        .state_mut()
        .queue(Command::ImportResponse(path.to_owned()));
    settle(harness);
    (time_fit, text.lines().count() - 1)
}

/// Chooses the measured response `file` of `n` lines in the flexible window: its fit.
fn choose(
    harness: &mut egui_kittest::Harness<'static, WorkbenchApp>,
    file: &str,
    n: usize,
) -> FlexibleFit {
    harness
        .get_by_label(&format!("measured response {file} ({n} lines)"))
        .click();
    settle(harness);
    let window = harness.state().flexible_window().expect("open");
    window
        .fit()
        .cloned()
        .unwrap_or_else(|| panic!("not fitted: {:?}", window.refusal()))
}

#[test]
fn a_measured_response_is_imported_chosen_fitted_to_the_time_records_fit_and_applied_undoably() {
    let mut harness = harness();
    let before = harness.state().scenario().clone();
    let dir = tempfile::tempdir().expect("a temporary folder");
    let (time_fit, n) = import_the_time_fit(&mut harness, &dir.path().join("drive-frf.csv"), true);
    assert!(n > 100, "the band's lines: {n}");
    let read = harness.state().measured_response().expect("read");
    assert_eq!(read.frf.frequency_hz.len(), n, "every line read");
    assert!(
        (read.frf.sample_time_s - before.simulation.sample_time_s).abs() < 1e-15,
        "at the scenario's sample rate: {} s",
        read.frf.sample_time_s
    );
    let fit = choose(&mut harness, "drive-frf.csv", n);
    assert_eq!(fit.responses.len(), 1, "the file's one motor response");
    for (name, given, time) in [
        ("m1", fit.m1_kg.value, time_fit.m1_kg.value),
        ("m2", fit.m2_kg.value, time_fit.m2_kg.value),
        (
            "k",
            fit.stiffness_n_per_m.value,
            time_fit.stiffness_n_per_m.value,
        ),
    ] {
        assert!(
            (given / time - 1.0).abs() < 0.01,
            "{name} from the response {given} is the time record's {time} within 1 %"
        );
    }
    harness.get_by_label_contains(&format!("from a measured response of {n} lines"));
    harness.get_by_label(&fit.stiffness_n_per_m.text(0, "N/m"));
    harness
        .get_by_role_and_label(Role::Button, "Apply to plant")
        .click();
    settle(&mut harness);
    let after = harness.state().scenario().clone();
    assert!(
        (after.plant.stiffness_n_per_m - fit.stiffness_n_per_m.value).abs() < 1e-9,
        "Apply writes the response's stiffness into the plant: {}",
        after.plant.stiffness_n_per_m
    );
    assert!(
        (after.plant.m1_kg - fit.m1_kg.value).abs() < 1e-12,
        "and its m1: {}",
        after.plant.m1_kg
    );
    assert!(
        (after.plant.figures().load_mass_kg - fit.m2_kg.value).abs() < 1e-9,
        "and its m2: {}",
        after.plant.figures().load_mass_kg
    );
    harness.state_mut().queue(Command::Undo);
    settle(&mut harness);
    assert_eq!(
        harness.state().scenario(),
        &before,
        "one Undo restores the plant, the model and the jerk time"
    );
}

#[test]
fn a_response_without_a_unit_shows_the_engines_refusal_and_no_fit_until_the_unit_is_typed() {
    let mut harness = harness();
    let dir = tempfile::tempdir().expect("a temporary folder");
    let (time_fit, _) = import_the_time_fit(&mut harness, &dir.path().join("no-unit.csv"), false);
    assert!(
        harness.state().measured_response().is_none(),
        "nothing is read without a unit"
    );
    harness.get_by_label("no-unit.csv could not be read:");
    assert_eq!(
        harness
            .query_all_by_label_contains("the response's unit is in no column's header")
            .count(),
        2,
        "the engine's refusal, in the window and in the status line"
    );
    assert!(
        harness
            .query_by_label_contains("measured response no-unit.csv")
            .is_none(),
        "no response to choose, so no fit of one"
    );
    harness.get_by_label("measured response (none imported)");
    // A unit that is none is refused by the engine's parser before reading again.
    harness
        .get_by_role_and_label(Role::TextInput, "response unit")
        .click();
    harness.run();
    harness
        .get_by_role_and_label(Role::TextInput, "response unit")
        .type_text("mm");
    settle(&mut harness);
    harness.get_by_label_contains("`mm` is no response per command unit");
    harness
        .get_by_role_and_label(Role::TextInput, "response unit")
        .type_text("/A");
    settle(&mut harness);
    harness.get_by_label("Read again").click();
    settle(&mut harness);
    let read = harness.state().measured_response().expect("read in mm/A");
    let first = time_fit.responses[0]
        .used
        .iter()
        .position(|u| *u)
        .expect("a used line");
    let (given, measured) = (
        read.frf.response[0],
        time_fit.responses[0].frf.response[first],
    );
    assert!(
        (given - measured).norm() < 1e-9 * measured.norm(),
        "the typed mm/A is read in m/A: {given} against {measured}"
    );
}

/// Without a coherence column every line weighs alike: the window says so in the fit's heading
/// and still finds the time record's stiffness.
#[test]
fn a_response_without_coherence_is_fitted_and_says_it_has_none() {
    let mut harness = harness();
    let dir = tempfile::tempdir().expect("a temporary folder");
    let with = dir.path().join("with.csv");
    let (time_fit, n) = import_the_time_fit(&mut harness, &with, true);
    let text: String = std::fs::read_to_string(&with)
        .expect("read back")
        .lines()
        .map(|l| format!("{}\n", l.rsplit_once(',').expect("four columns").0))
        .collect();
    let path = dir.path().join("without.csv");
    std::fs::write(&path, text).expect("written");
    harness.state_mut().queue(Command::ImportResponse(path));
    settle(&mut harness);
    assert!(
        harness
            .state()
            .measured_response()
            .is_some_and(|r| r.frf.coherence.is_none()),
        "read without a coherence"
    );
    let fit = choose(&mut harness, "without.csv", n);
    let (k, k_time) = (
        fit.stiffness_n_per_m.value,
        time_fit.stiffness_n_per_m.value,
    );
    assert!(
        (k / k_time - 1.0).abs() < 0.01,
        "k {k} is the time record's {k_time} within 1 %"
    );
    harness.get_by_label_contains(&format!(
        "from a measured response of {n} lines to the motor's position (the drive sampled at"
    ));
    harness.get_by_label_contains("; no coherence in the measured response.");
}

/// "Place notches from this record" on the measured response: the engine's placement judged on
/// the response's motor line (a 140 Hz resonance far above the cascade's crossover, as in
/// `gui_identify_notches`), one undoable edit of the filters.
#[test]
fn notches_placed_from_a_measured_response_are_the_engines_on_it_and_undone_in_one_step() {
    let mut harness = harness();
    let scenario = stiff_industrial_axis(&mut harness);
    let dir = tempfile::tempdir().expect("a temporary folder");
    let (_, n) = import_the_time_fit(&mut harness, &dir.path().join("stiff.csv"), true);
    let fit = choose(&mut harness, "stiff.csv", n);
    assert_eq!(
        fit.responses.len(),
        1,
        "the response's fit, not the record's"
    );
    let axis = fit
        .measured_axis(&scenario.plant, scenario.simulation.sample_time_s)
        .expect("a measured motor response");
    let expected = place_notches_on(
        &scenario.clone().check().expect("checks"),
        Strategy::Industrial,
        DEFAULT_TARGET_DB,
        &[axis],
    )
    .expect("placed");
    assert!(!expected.filters.is_empty(), "{expected:?}");
    harness
        .get_by_label("Place notches from this record")
        .click_accesskit();
    settle(&mut harness);
    let placed = harness.state().scenario().clone();
    assert_eq!(
        placed.tuning.filters.of(Strategy::Industrial),
        expected.filters,
        "the engine's placement on the response"
    );
    assert_eq!(placed.plant, scenario.plant, "the plant stays as it was");
    harness.state_mut().queue(Command::Undo);
    settle(&mut harness);
    assert_eq!(
        harness.state().scenario(),
        &scenario,
        "one undo removes them"
    );
}
