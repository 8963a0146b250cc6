//! The study tabs, headless and without GPU (egui_kittest): the jerk designer shows the engine's
//! cancelling jerk time and "Use this Tj" is undoable, the envelope its worst-case table, the
//! Stability tab the engine's margins with an unstable tuning flagged, and an accepted auto-tune
//! changes the tuning (the runs before it pinned) and is undone; a refused tuning or auto-tune
//! setting changes nothing and names the field.

mod common;
#[path = "common/tabs.rs"]
mod tabs;

use common::{harness, settle};
use egui::accesskit::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable as _;
use pfc_workbench::engine::control::strategy::Strategy;
use pfc_workbench::engine::linear::{LoopAnalysis, analyse};
use pfc_workbench::engine::studies::{AutoTuneResult, JerkDesignConfig};
use pfc_workbench::gui::persisted::MainTab;
use pfc_workbench::gui::{Command, WorkbenchApp};
use tabs::{open_tab, settle_all};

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
        &pfc_workbench::engine::run::Metric::PeakCurrent
            .descriptor()
            .format(Some(worst.1)),
    );
}

/// The auto-tune tab's finished search, if it succeeded.
fn tune_result<'h>(harness: &'h Harness<'static, WorkbenchApp>) -> Option<&'h AutoTuneResult> {
    harness
        .state()
        .tabs()
        .autotune
        .worker
        .result
        .as_ref()
        .and_then(|o| o.result.as_ref().ok())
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
    let tuned = tune_result(&harness)
        .map(|r| r.tuned.tuning.clone())
        .expect("the search finished");
    assert_ne!(tuned, before.tuning, "the search found a better tuning");
    // Over the uncertainty set by default: each score on the nominal plant and in the worst case.
    harness.get_by_label("before, nominal");
    harness.get_by_label("after, worst case");
    harness.get_by_label_contains("Worst case over the uncertainty set: stiffness ×0.9..×1.1");
    // What the verification inside the set did, as the engine says it.
    let verification = tune_result(&harness)
        .and_then(|r| r.verification.clone())
        .expect("a robust search is verified");
    harness.get_by_label(&format!(
        "Verified inside the set: {}.",
        verification.summary()
    ));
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
