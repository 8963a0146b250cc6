//! The "Move maps" tab, headless: a map runs on a worker with progress and cancel, the tab shows
//! the engine's cells, and a cell opens as its own scenario; hovering a cell says what it holds and
//! a click what it set.

mod common;
#[path = "common/tabs.rs"]
mod tabs;

use common::{harness, settle};
use egui::accesskit::Role;
use egui_kittest::kittest::Queryable as _;
use pfc_workbench::engine::control::strategy::Strategy;
use pfc_workbench::engine::scenario::simulate_strategy;
use pfc_workbench::engine::studies::{
    MapConfig, MapLayer, MapQuantity, Suppressor, linear_steps, logarithmic_steps,
};
use pfc_workbench::gui::Command;
use pfc_workbench::gui::command::Study;
use pfc_workbench::gui::map::{MapTab, MapView};
use pfc_workbench::gui::persisted::MainTab;
use tabs::{open_tab, settle_all};

fn small_map(scenario: &pfc_workbench::engine::scenario::Scenario) -> MapConfig {
    MapConfig {
        strokes_m: logarithmic_steps(2e-3, 0.9, 4),
        payloads_kg: linear_steps(0.0, 20.0, 3),
        ..MapConfig::of(scenario)
    }
}

#[test]
fn a_map_runs_and_shows_the_engines_difference_and_a_cell_opens_as_its_scenario() {
    let mut harness = harness();
    open_tab(&mut harness, MainTab::Maps);
    harness.get_by_label("Run map");
    let scenario = harness.state().scenario().clone();
    let config = small_map(&scenario);
    harness.state_mut().queue(Command::RunMap(config.clone()));
    settle_all(&mut harness);
    let outcome = harness
        .state()
        .tabs()
        .map
        .worker
        .result
        .as_ref()
        .expect("the map arrived");
    let cells = outcome.cells.as_ref().expect("the map ran");
    assert_eq!(cells.len(), config.cells(), "every cell");
    // The tab's default view: cascaded PFC's ready time minus the industrial one's, jerk profile.
    let tab = MapTab::default();
    assert_eq!(
        tab.view,
        MapView::Difference(Strategy::CascadedPfc, Strategy::Industrial)
    );
    let of = |s| {
        MapLayer::of(
            cells,
            &config,
            s,
            Suppressor::JerkTime,
            MapQuantity::ReadyTime,
        )
    };
    let difference = of(Strategy::CascadedPfc).minus(&of(Strategy::Industrial));
    let (a, b, _) = difference.wins();
    harness.get_by_label_contains(&format!(
        "Cascaded PFC better in {a} cells, Industrial P/PI in {b}"
    ));
    assert_eq!(tab.layer(outcome, cells), difference, "the layer drawn");

    // A cell opens as the scenario the map ran there: its run gives the cell's numbers.
    let Command::Apply {
        scenario: opened, ..
    } = tab.open_cell(outcome, &difference, (2, 1))
    else {
        panic!("opening a cell is an edit");
    };
    assert_eq!(
        opened.strategy,
        Strategy::CascadedPfc,
        "the first strategy tuned"
    );
    let checked = opened.clone().check().expect("the cell's scenario checks");
    let run = simulate_strategy(&checked, Strategy::CascadedPfc).expect("runs");
    let cell = cells
        .iter()
        .find(|c| {
            c.strategy == Strategy::CascadedPfc
                && c.suppressor == Suppressor::JerkTime
                && c.stroke_m == config.strokes_m[2]
                && c.payload_kg == config.payloads_kg[1]
        })
        .expect("the cell");
    assert_eq!(
        run.metrics.end_effector_ready_time_s, cell.nominal_ready_time_s,
        "the same run as the cell's nominal plant"
    );
    // The map shows the worst case over the uncertainty set around the cell.
    assert_eq!(cell.cases, scenario.uncertainty.cases());
    assert_eq!(
        of(Strategy::CascadedPfc).at(2, 1),
        cell.end_effector_ready_time_s
    );
    assert!(cell.end_effector_ready_time_s >= cell.nominal_ready_time_s);
    harness.state_mut().queue(Command::Edit {
        scenario: opened.clone(),
        group: None,
    });
    settle_all(&mut harness);
    assert_eq!(
        harness.state().scenario(),
        &*opened,
        "the window shows that cell"
    );
}

#[test]
fn a_cancelled_map_keeps_the_cells_it_ran() {
    let mut harness = harness();
    open_tab(&mut harness, MainTab::Maps);
    let scenario = harness.state().scenario().clone();
    // 80 000 runs: minutes, so that the cancel lands while it runs.
    let config = MapConfig {
        strokes_m: logarithmic_steps(1e-3, 0.9, 100),
        payloads_kg: linear_steps(0.0, 20.0, 100),
        ..MapConfig::of(&scenario)
    };
    harness.state_mut().queue(Command::RunMap(config.clone()));
    harness.run_ok();
    harness.get_by_label("Cancel");
    harness.state_mut().queue(Command::CancelStudy(Study::Map));
    settle_all(&mut harness);
    let outcome = harness
        .state()
        .tabs()
        .map
        .worker
        .result
        .as_ref()
        .expect("the cancelled map arrived");
    let ran = outcome.cells.as_ref().expect("ran").len();
    assert!(outcome.cancelled, "marked cancelled");
    assert!(ran < config.cells(), "{ran} of {} cells", config.cells());
    harness.get_by_label_contains("(cancelled:");
}

#[test]
fn a_map_cell_shows_its_stroke_payload_and_value_and_a_click_says_what_it_set() {
    let mut harness = harness();
    let before = harness.state().scenario().clone();
    open_tab(&mut harness, MainTab::Maps);
    let config = MapConfig {
        strokes_m: logarithmic_steps(2e-3, 0.9, 4),
        payloads_kg: linear_steps(0.0, 20.0, 3),
        ..MapConfig::of(&before)
    };
    harness.state_mut().queue(Command::RunMap(config.clone()));
    harness.state_mut().tabs_mut().map.settings.view = MapView::Strategy(Strategy::CascadedPfc);
    settle_all(&mut harness);
    let plants = before.uncertainty.cases();
    harness.get_by_label_contains(&format!(
        "12 cells × 4 strategies × 2 profiles = {} runs, each the worst of {plants} plants",
        config.cells()
    ));
    let map = harness
        .get_by_role_and_label(Role::Image, "move map")
        .rect();
    harness.hover_at(map.center());
    harness.run();
    let readout = harness
        .query_all_by_label_contains("click to open this cell")
        .find_map(|n| n.value())
        .expect("hovering a cell shows its read-out");
    assert!(
        readout.contains("stroke ") && readout.contains("payload ") && readout.contains(" s"),
        "the read-out names the cell's stroke, payload and value: {readout}"
    );
    harness
        .get_by_role_and_label(Role::Image, "move map")
        .click();
    settle_all(&mut harness);
    let opened = harness.state().scenario().clone();
    assert_ne!(opened, before, "the click opened the cell");
    assert!(
        harness
            .state()
            .message()
            .is_some_and(|m| m.text.starts_with("Opened the map's cell: stroke ")),
        "the click says what it set: {:?}",
        harness.state().message()
    );
    assert_eq!(
        harness
            .query_all_by_label_contains("has changed since this map ran")
            .count(),
        0,
        "a cell of the map does not make the map stale"
    );
    harness
        .get_by_role_and_label(Role::Image, "move map")
        .click();
    settle_all(&mut harness);
    assert_eq!(harness.state().scenario(), &opened, "the same cell again");
    assert!(
        harness
            .state()
            .message()
            .is_some_and(|m| m.text.starts_with("Nothing changed")),
        "a click that sets what is set says so: {:?}",
        harness.state().message()
    );
    harness.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    settle(&mut harness);
    assert_eq!(
        harness.state().scenario(),
        &before,
        "one undo goes back from the cell"
    );
}
