//! The window's disturbance and sensitivity views, headless: the parameters panel's "Disturbance"
//! section sets the scenario's disturbance, the scorecard then shows the engine's disturbance
//! scores, and the Stability tab's "Sensitivities" view shows the engine's peaks.

mod common;
#[path = "common/tabs.rs"]
mod tabs;

use common::harness;
use egui_kittest::kittest::Queryable as _;
use pfc_workbench::engine::control::strategy::Strategy;
use pfc_workbench::engine::model::disturbance::DisturbanceKind;
use pfc_workbench::engine::run::Metric;
use pfc_workbench::gui::Command;
use pfc_workbench::gui::persisted::MainTab;
use tabs::{open_tab, settle_all};

#[test]
fn a_force_step_shows_the_engines_disturbance_scores_in_the_scorecard() {
    let mut harness = harness();
    assert_eq!(
        harness
            .query_all_by_label("disturbance: motor dev.")
            .count(),
        0,
        "no disturbance columns without a disturbance"
    );
    harness.get_by_label("Disturbance").click_accesskit();
    harness.run();
    let mut disturbed = harness.state().scenario().clone();
    disturbed.disturbance.kind = DisturbanceKind::ForceStep;
    harness.state_mut().queue(Command::Edit {
        scenario: Box::new(disturbed),
        group: None,
    });
    settle_all(&mut harness);
    // The section shows the step's controls.
    assert!(
        harness
            .query_all_by_label_contains("start after the move")
            .count()
            > 0,
        "the step's start is set in the section"
    );
    harness.get_by_label("disturbance: motor dev.");
    let runs = harness.state().runs().expect("runs");
    for strategy in [Strategy::Industrial, Strategy::CascadedPfc] {
        let metrics = &runs.outcome(strategy).expect("ran").expect("runs").metrics;
        assert!(metrics.disturbance_load_deviation_m.is_some(), "scored");
        harness.get_by_label(&Metric::DisturbanceLoadDeviation.format(metrics));
        let recovery = Metric::DisturbanceRecovery.format(metrics);
        assert!(
            harness.query_all_by_label(&recovery).count() > 0,
            "{strategy:?}: {recovery}"
        );
    }
}

#[test]
fn the_sensitivities_view_shows_the_engines_peaks() {
    let mut harness = harness();
    open_tab(&mut harness, MainTab::Stability);
    harness.get_by_label("Sensitivities").click_accesskit();
    harness.run();
    harness.get_by_label("Mt = max|T|");
    let runs = harness.state().runs().expect("runs");
    let industrial = runs
        .stability
        .of(Strategy::Industrial)
        .expect("every strategy is analysed")
        .as_ref()
        .expect("analysed");
    let p = industrial.sensitivities.peaks;
    harness.get_by_label_contains(&format!(
        "{:.1} A/mm",
        p.control_effort_a_per_m.value * 1e-3
    ));
    harness.get_by_label_contains(&format!(
        "{:.2} µm/N",
        p.load_compliance_m_per_n.value * 1e6
    ));
}
