//! Notches placed from an identified record in the window: the flexible identification window's
//! "Place notches from this record" applies the engine's placement on the record's measured
//! response (not the model) as one undoable edit, and says what it found.

mod common;
#[path = "common/stiff_axis.rs"]
mod stiff_axis;

use common::{harness, settle};
use egui_kittest::kittest::Queryable as _;
use pfc_workbench::engine::control::strategy::Strategy;
use pfc_workbench::engine::linear::{AxisResponse, DEFAULT_TARGET_DB, place_notches_on};
use pfc_workbench::gui::Command;
use stiff_axis::stiff_industrial_axis;

#[test]
fn notches_placed_from_the_record_are_the_engines_on_its_measured_response_and_undone_in_one_step()
{
    let mut harness = harness();
    let scenario = stiff_industrial_axis(&mut harness);
    harness.state_mut().queue(Command::ShowIdentifyFlexible);
    settle(&mut harness);
    let window = harness.state().flexible_window().expect("open");
    let fit = window
        .fit()
        .cloned()
        .unwrap_or_else(|| panic!("not identified: {:?}", window.refusal()));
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
    // The loop crosses over below the record's lowest line: read on the fitted model there, it
    // is the loop's own crossover, not the resonance's peak.
    let on_model = place_notches_on(
        &scenario.clone().check().expect("checks"),
        Strategy::Industrial,
        DEFAULT_TARGET_DB,
        &[AxisResponse::of_plant(
            &scenario.plant,
            scenario.simulation.sample_time_s,
        )],
    )
    .expect("placed on the model");
    let (seen, truth) = (
        expected.crossover_hz.expect("a crossover"),
        on_model.crossover_hz.expect("a crossover"),
    );
    assert!(
        (seen / truth - 1.0).abs() < 0.05,
        "{seen} Hz against {truth} Hz"
    );
    assert!(
        fit.band_hz.0 > seen,
        "the record starts above it: {:?}",
        fit.band_hz
    );
    harness
        .get_by_label("Place notches from this record")
        .click_accesskit();
    settle(&mut harness);
    let placed = harness.state().scenario().clone();
    assert_eq!(
        placed.tuning.filters.of(Strategy::Industrial),
        expected.filters
    );
    assert_eq!(placed.plant, scenario.plant, "the plant stays as it was");
    harness.get_by_label_contains("on one axis");
    let mode = &expected.modes[0];
    harness.get_by_label_contains(&format!(
        "mode {:.2} Hz: margin {:.1} dB before",
        mode.frequency_hz, mode.margin_without_db
    ));
    harness.state_mut().queue(Command::Undo);
    settle(&mut harness);
    assert_eq!(
        harness.state().scenario(),
        &scenario,
        "one undo removes them"
    );
}
