//! The scorecard under the plots: the engine's metrics, one row per visible strategy, and a tab
//! with the paper's Tables 1 and 2 as the engine's comparison computes them for this plant.
//!
//! Every figure is the engine's: [`Metrics`], the percentages of its scorecard
//! ([`ScoreRow`](crate::engine::studies::ScoreRow)) and its [`Comparison`]; this module only
//! formats them.

use egui::{Grid, Label, RichText, ScrollArea, Ui};

use super::persisted::{ScoreTab, ViewState};
use super::simulator::{ComparisonSet, RunSet};
use super::widgets::{BAD, GOOD, fmt_si, strategy_color};
use crate::engine::control::strategy::Strategy;
use crate::engine::model::trajectory::Profile;
use crate::engine::run::{DISTURBANCE_METRICS, Metric, Metrics};
use crate::engine::studies::{Comparison, Figure, paper_cell};

fn pct_text(p: Option<f64>) -> String {
    p.map_or_else(|| "—".to_owned(), |p| format!("{p:+.0} %"))
}

fn cycle_text(m: &Metrics) -> String {
    Metric::CycleTime.format(m)
}

/// The one-line summary of the tuned strategy, as shown above the table.
#[must_use]
pub(super) fn headline(runs: &RunSet) -> String {
    let strategy = runs.scenario.get().strategy;
    match runs.outcome(strategy) {
        Some(Ok(r)) => {
            let pct = runs
                .score(strategy)
                .and_then(|row| row.relative.cycle_time_pct);
            format!(
                "{} cycle time: {} ({} vs industrial) · end effector ready {} · overshoot {} · load ringing {}",
                strategy.label(),
                cycle_text(&r.metrics),
                pct_text(pct),
                Metric::EndEffectorReadyTime.format(&r.metrics),
                Metric::MotorOvershoot.format(&r.metrics),
                Metric::LoadRinging.format(&r.metrics),
            )
        }
        Some(Err(e)) => format!("{} cannot run: {e}", strategy.label()),
        None => String::new(),
    }
}

/// The scorecard with its two tabs.
pub(super) fn scorecard_ui(
    ui: &mut Ui,
    runs: Option<&RunSet>,
    comparison: Option<&ComparisonSet>,
    comparison_pending: bool,
    view: &mut ViewState,
) {
    ui.horizontal_wrapped(|ui| {
        ui.selectable_value(&mut view.score_tab, ScoreTab::Metrics, "Scorecard");
        ui.selectable_value(
            &mut view.score_tab,
            ScoreTab::PaperTables,
            "Paper tables 1-2",
        );
        ui.separator();
        if let Some(runs) = runs {
            ui.label(RichText::new(headline(runs)).strong());
        }
    });
    ui.separator();
    let text_width = ui.available_width() - 16.0;
    // The bars stay shown: a table wider than a small window says that it goes on.
    ScrollArea::both()
        .auto_shrink([false, false])
        .scroll_bar_visibility(egui::scroll_area::ScrollBarVisibility::AlwaysVisible)
        .show(ui, |ui| match view.score_tab {
            ScoreTab::Metrics => {
                if let Some(runs) = runs {
                    metrics_ui(ui, runs, view, text_width);
                }
            }
            ScoreTab::PaperTables => match comparison {
                Some(c) => tables_ui(ui, c, comparison_pending),
                None => {
                    ui.label("Running the paper's 16 cases (4 strategies × 2 profiles × 2 loads)…");
                }
            },
        });
}

fn metrics_ui(ui: &mut Ui, runs: &RunSet, view: &ViewState, text_width: f32) {
    if view.visible.is_empty() {
        ui.label("No strategy is shown: switch one on in the toolbar.");
        return;
    }
    let spec = &runs.scenario.get().spec;
    let disturbed = runs.scenario.get().disturbance.is_active();
    // A value and, for the figures the paper compares, its change against the industrial run.
    let against = |value: String, pct: Option<f64>| match pct {
        Some(_) => format!("{value} ({})", pct_text(pct)),
        None => value,
    };
    Grid::new("metrics")
        .striped(true)
        .spacing([12.0, 4.0])
        .show(ui, |ui| {
            ui.label(RichText::new("strategy").strong());
            if disturbed {
                // The disturbance's scores first: with a disturbance on, they are the question.
                for (m, h) in DISTURBANCE_METRICS.iter().zip(DISTURBANCE_HEADINGS) {
                    ui.label(RichText::new(h).strong()).on_hover_text(format!(
                        "{}: {}",
                        m.descriptor().label,
                        m.descriptor().doc
                    ));
                }
            }
            for h in [
                "cycle time (vs industrial)",
                "first entry",
                "end effector ready (vs ind.)",
                "motor overshoot",
                "static error",
                "load ringing (vs ind.)",
                "peak deflection",
                "peak current",
                "RMS current",
                "at limit",
            ] {
                ui.label(RichText::new(h).strong());
            }
            ui.end_row();
            for &s in &view.visible {
                ui.label(RichText::new(s.label()).color(strategy_color(s)).strong());
                match runs.outcome(s) {
                    Some(Ok(r)) => {
                        let m = &r.metrics;
                        if disturbed {
                            for metric in DISTURBANCE_METRICS {
                                ui.label(metric.format(m));
                            }
                        }
                        let relative = runs.score(s).map(|row| row.relative).unwrap_or_default();
                        ui.label(against(cycle_text(m), relative.cycle_time_pct));
                        ui.label(Metric::CycleTimeFirstEntry.format(m));
                        ui.label(against(
                            Metric::EndEffectorReadyTime.format(m),
                            relative.end_effector_ready_time_pct,
                        ));
                        let spec = format!(
                            "{} {} {}",
                            Metric::MotorOvershoot.format(m),
                            if m.overshoot_within_spec { "≤" } else { ">" },
                            Metric::MotorOvershoot
                                .descriptor()
                                .format(Some(spec.overshoot_limit_m))
                        );
                        ui.label(RichText::new(spec).color(if m.overshoot_within_spec {
                            GOOD
                        } else {
                            BAD
                        }));
                        ui.label(Metric::StaticError.format(m));
                        ui.label(against(
                            Metric::LoadRinging.format(m),
                            relative.load_ringing_pct,
                        ));
                        ui.label(Metric::LoadPeakDeflectionAfterMove.format(m));
                        ui.label(Metric::PeakCurrent.format(m));
                        ui.label(Metric::RmsCurrent.format(m));
                        let mut at_limit = Metric::TimeAtCurrentLimit.format(m);
                        if let Some(t) = m.diverged_at_s {
                            at_limit.push_str(&format!(" · diverged at {t:.3} s"));
                        }
                        ui.label(at_limit);
                    }
                    Some(Err(e)) => {
                        ui.label(RichText::new(format!("cannot run: {e}")).color(BAD));
                    }
                    None => {
                        ui.weak("—");
                    }
                }
                ui.end_row();
            }
        });
    let note = metrics_note(runs, disturbed);
    ui.scope(|ui| {
        ui.set_max_width(text_width);
        ui.add(Label::new(RichText::new(note).weak()).wrap());
    });
}

/// The columns of [`DISTURBANCE_METRICS`], short (their descriptors' labels are the tooltips).
const DISTURBANCE_HEADINGS: [&str; 4] = [
    "disturbance: motor dev.",
    "load dev.",
    "recovery",
    "current",
];

/// What the scorecard's columns mean, under it.
fn metrics_note(runs: &RunSet, disturbed: bool) -> String {
    let spec = &runs.scenario.get().spec;
    let disturbance_note = if disturbed {
        " Under the disturbance: the motor's and the load's largest deviation from the same run without it, from the disturbance's start on, and the time until both deviations stay within the tolerance band."
    } else {
        ""
    };
    format!(
        "Cycle time: until the motor stays within ±{} of the target (first entry: the first time it is within). End effector ready: in position, the move ended and motor and end effector within their windows (±{}, ±{}) for {}. Load ringing: the load's oscillation about its quasi-static position after the move (the deflection minus its average over one load period); peak deflection: the largest |x2 − x1| after the move, spring stretch included. Percentages against Industrial P/PI on the same move.{disturbance_note} Engine time for the {}: {:.1} ms.",
        fmt_si(spec.motor_window_m * 1e3, 2, "mm"),
        fmt_si(spec.motor_window_m * 1e3, 2, "mm"),
        fmt_si(spec.load_window_m * 1e3, 2, "mm"),
        fmt_si(spec.dwell_s * 1e3, 2, "ms"),
        runs_text(runs.results.len()),
        runs.elapsed.as_secs_f64() * 1e3
    )
}

/// "1 run", "3 runs".
#[must_use]
pub(super) fn runs_text(count: usize) -> String {
    if count == 1 {
        "1 run".to_owned()
    } else {
        format!("{count} runs")
    }
}

fn tables_ui(ui: &mut Ui, set: &ComparisonSet, pending: bool) {
    if pending {
        ui.weak("Updating for the current scenario…");
    }
    let comparison = match &set.comparison {
        Ok(c) => c,
        Err(e) => {
            ui.label(RichText::new(format!("The comparison cannot run: {e}")).color(BAD));
            return;
        }
    };
    paper_tables_ui(ui, comparison);
    ui.weak(format!(
        "Relative to industrial control with bang-bang acceleration under the same load (Unl. = unloaded, Ld = extra load on); the jerk time is the scenario's. \"paper\": the paper's cells (NO: no oscillation). {} runs in {:.0} ms.",
        comparison.cases.len(),
        set.elapsed.as_secs_f64() * 1e3
    ));
}

/// The paper's value of a cell, e.g. `-34 %` or `NO` (no oscillation).
fn paper_text(profile: Profile, figure: Figure, strategy: Strategy, loaded: bool) -> String {
    paper_cell(profile, figure, strategy, loaded).map_or_else(|| "—".to_owned(), |c| c.paper.text())
}

/// Tables 1 and 2 in one grid: a block of rows per profile, a column per strategy and load.
fn paper_tables_ui(ui: &mut Ui, comparison: &Comparison) {
    Grid::new("paper-tables")
        .striped(true)
        .spacing([14.0, 3.0])
        .show(ui, |ui| {
            ui.label(RichText::new("profile").strong());
            ui.label("");
            for &s in Strategy::ALL {
                for loaded in [false, true] {
                    let text = format!("{} {}", s.label(), if loaded { "Ld" } else { "Unl." });
                    ui.label(RichText::new(text).color(strategy_color(s)).strong());
                }
            }
            ui.end_row();
            for (title, profile) in [
                (
                    "Table 1: bang-bang acceleration",
                    Profile::BangBangAcceleration,
                ),
                ("Table 2: bang-bang jerk", Profile::BangBangJerk),
            ] {
                for (i, (row, pick)) in [
                    ("cycle time (%)", 0_u8),
                    ("paper", 4),
                    ("load peak oscill. (%)", 1),
                    ("paper", 5),
                    ("cycle time", 2),
                    ("load ringing", 3),
                ]
                .into_iter()
                .enumerate()
                {
                    if i == 0 {
                        ui.label(RichText::new(title).strong());
                    } else {
                        ui.label("");
                    }
                    ui.label(row);
                    for &s in Strategy::ALL {
                        for loaded in [false, true] {
                            let case = comparison.case(s, profile, loaded);
                            let text = match (pick, case) {
                                (4, _) => paper_text(profile, Figure::CycleTime, s, loaded),
                                (5, _) => paper_text(profile, Figure::LoadOscillation, s, loaded),
                                (_, None) => "—".to_owned(),
                                (0, Some(c)) => pct_text(c.relative.cycle_time_pct),
                                (1, Some(c)) => pct_text(c.relative.load_ringing_pct),
                                (2, Some(c)) => cycle_text(&c.metrics),
                                (_, Some(c)) => Metric::LoadRinging.format(&c.metrics),
                            };
                            ui.label(text);
                        }
                    }
                    ui.end_row();
                }
            }
        });
}
