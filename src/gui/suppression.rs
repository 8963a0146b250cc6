//! The "Vibration suppression" tab: the jerk time and the input shapers side by side. A table of
//! every suppressor (its price in move duration, the strategy's ready time and ringing, its
//! tolerance bands, a "Use" button), the engine's `Tj` sweep (load ringing and cycle time from 0
//! to a few load-mode periods, the cancelling `Tj = 2π/ω` and its multiples marked), and each
//! suppressor's robustness to an error in the mode frequency, with ideal tracking and with the
//! strategy in the loop.
//!
//! The numbers are [`sweep_jerk_time`] over the engine's [`JerkDesignConfig::fine`] and
//! [`suppression_study`] with its default configuration (the command line's `shapers`). The
//! workbench runs [`sweep_work`] on a worker whenever the scenario changes while the tab is shown
//! (one at a time; the newest scenario wins), so dragging a slider never waits for it; the tab
//! only draws the last result. "Use this Tj" and "Use" are ordinary undoable edits.

use std::time::{Duration, Instant};

use egui::{Color32, Grid, RichText, Ui};
use egui_plot::{Corner, HLine, Legend, Line, LineStyle, Plot, PlotPoints, VLine};

use super::command::Command;
use super::job::{Progress, Worker, fmt_elapsed};
use super::widgets::{BAD, fmt_si, nice_axes, strategy_choice_ui, strategy_color};
use crate::engine::control::strategy::Strategy;
use crate::engine::model::trajectory::Profile;
use crate::engine::run::Metric;
use crate::engine::scenario::caption::mode_shaper_text;
use crate::engine::scenario::{CheckedScenario, Scenario};
use crate::engine::studies::{
    JerkDesignConfig, JerkPoint, JerkSweep, SuppressionConfig, SuppressionStudy, Suppressor,
    SuppressorRow, ToleranceBand, suppression_study, sweep_jerk_time,
};

/// One finished sweep.
#[derive(Debug)]
pub struct SuppressionOutcome {
    /// The scenario swept.
    pub scenario: Scenario,
    /// How far and how finely it was swept.
    pub config: JerkDesignConfig,
    /// The engine's sweep, or why it failed.
    pub sweep: Result<JerkSweep, String>,
    /// The jerk time and every shaper side by side, or why it failed.
    pub suppression: Result<SuppressionStudy, String>,
    /// Wall time.
    pub elapsed: Duration,
}

/// The engine calls of one sweep of `scenario` for `strategy`, to run on a worker.
pub(super) fn sweep_work(
    scenario: CheckedScenario,
    strategy: Strategy,
    config: JerkDesignConfig,
) -> impl FnOnce(&Progress) -> SuppressionOutcome + Send + 'static {
    move |_| {
        let start = Instant::now();
        let sweep = sweep_jerk_time(&scenario, strategy, config.max_periods, config.steps)
            .map_err(|e| e.to_string());
        let suppression = suppression_study(&scenario, strategy, &SuppressionConfig::default())
            .map_err(|e| e.to_string());
        SuppressionOutcome {
            scenario: scenario.get().clone(),
            config,
            sweep,
            suppression,
            elapsed: start.elapsed(),
        }
    }
}

/// The tab's settings.
#[derive(Debug, Default)]
pub struct SuppressionTab {
    /// The strategy swept; `None` follows the scenario's tuned strategy.
    pub strategy: Option<Strategy>,
}

impl SuppressionTab {
    /// The strategy to sweep on `scenario`.
    #[must_use]
    pub fn strategy_for(&self, scenario: &Scenario) -> Strategy {
        self.strategy.unwrap_or(scenario.strategy)
    }

    /// Draws the tab from the sweep `worker`; returns the edit of "Use this Tj".
    pub fn ui(
        &mut self,
        ui: &mut Ui,
        scenario: &Scenario,
        worker: &Worker<SuppressionOutcome>,
    ) -> Option<Command> {
        ui.horizontal(|ui| {
            strategy_choice_ui(ui, "strategy swept", &mut self.strategy, scenario.strategy);
            if worker.job.is_running() {
                ui.spinner();
                ui.weak("sweeping Tj and the shapers…");
            } else if let Some(r) = &worker.result {
                ui.weak(format!(
                    "{} runs in {}",
                    r.config.steps,
                    fmt_elapsed(r.elapsed)
                ));
            }
        });
        if let Some(e) = &worker.error {
            ui.label(RichText::new(format!("Vibration suppression: {e}")).color(BAD));
        }
        let Some(outcome) = &worker.result else {
            ui.centered_and_justified(|ui| ui.label("Sweeping the jerk time and the shapers…"));
            return None;
        };
        let sweep = match &outcome.sweep {
            Ok(s) => s,
            Err(e) => {
                ui.label(RichText::new(format!("The sweep failed: {e}")).color(BAD));
                return None;
            }
        };
        let mut command = header_ui(ui, scenario, sweep);
        if outcome.scenario != *scenario && worker.job.is_running() {
            ui.weak("(showing the previous scenario's sweep until the new one is done)");
        }
        let study = match &outcome.suppression {
            Ok(study) => {
                command = table_ui(ui, scenario, study).or(command);
                Some(study)
            }
            Err(e) => {
                ui.label(RichText::new(format!("The shaper study failed: {e}")).color(BAD));
                None
            }
        };
        let tj_ms = scenario.trajectory.jerk_time_s * 1e3;
        plots_ui(ui, outcome, sweep, study, tj_ms);
        command
    }
}

/// The cancelling `Tj`, the scenario's, and "Use this Tj".
fn header_ui(ui: &mut Ui, scenario: &Scenario, sweep: &JerkSweep) -> Option<Command> {
    let mut command = None;
    let period_ms = sweep.period_s * 1e3;
    let tj_ms = scenario.trajectory.jerk_time_s * 1e3;
    ui.horizontal_wrapped(|ui| {
        ui.label(
            RichText::new(format!(
                "cancelling Tj = 2π/ω = {period_ms:.2} ms (load mode {:.2} Hz)",
                1.0 / sweep.period_s
            ))
            .strong(),
        );
        ui.separator();
        let profile = if scenario.trajectory.profile == Profile::BangBangJerk {
            String::new()
        } else {
            format!(
                " (profile: {}, Tj unused)",
                scenario.trajectory.profile.label()
            )
        };
        ui.label(format!(
            "scenario Tj = {tj_ms:.2} ms = {:.3} periods{profile}",
            scenario.jerk_time_ratio()
        ));
        let mut target = scenario.clone();
        target.trajectory.jerk_time_s = sweep.period_s;
        target.trajectory.profile = Profile::BangBangJerk;
        let button = ui
            .add_enabled(target != *scenario, egui::Button::new("Use this Tj"))
            .on_hover_text(format!(
                "set the trajectory's jerk time to {period_ms:.2} ms (one load-mode period) \
                 with the bang-bang-jerk profile; undoable"
            ));
        if button.clicked() {
            command = Some(Command::Apply {
                scenario: Box::new(target),
                what: "using the cancelling jerk time".to_owned(),
                done: format!(
                    "The jerk time is {period_ms:.2} ms, one load-mode period (Edit > Undo \
                     reverts it)."
                ),
            });
        }
    });
    command
}

/// What the three plots share: colours, the linked `Tj` axis, the marks.
struct Look {
    color: Color32,
    ink: Color32,
    ideal: Color32,
    link: egui::Id,
    height: f32,
    period_ms: f64,
    tj_ms: f64,
    max_periods: f64,
}

impl Look {
    /// The cancelling multiples `k·2π/ω` and the scenario's `Tj`.
    fn marks(&self, plot: &mut egui_plot::PlotUi<'_>) {
        for k in 1..=self.max_periods as usize {
            plot.vline(
                VLine::new("k·2π/ω (cancelling)", k as f64 * self.period_ms)
                    .color(Color32::from_rgb(60, 150, 60))
                    .style(LineStyle::dashed_dense())
                    .width(1.2),
            );
        }
        plot.vline(
            VLine::new("scenario Tj", self.tj_ms)
                .color(self.ink)
                .width(1.6),
        );
    }
}

fn legend() -> Legend {
    Legend::default()
        .position(Corner::RightTop)
        .background_alpha(0.85)
        .text_style(egui::TextStyle::Small)
}

/// `f` of every point of the sweep against `Tj` [ms].
fn points(sweep: &JerkSweep, f: impl Fn(&JerkPoint) -> Option<f64>) -> Vec<[f64; 2]> {
    sweep
        .points
        .iter()
        .filter_map(|p| f(p).map(|y| [p.jerk_time_s * 1e3, y]))
        .collect()
}

fn plots_ui(
    ui: &mut Ui,
    outcome: &SuppressionOutcome,
    sweep: &JerkSweep,
    study: Option<&SuppressionStudy>,
    tj_ms: f64,
) {
    let look = Look {
        color: strategy_color(sweep.strategy),
        ink: ui.visuals().strong_text_color(),
        ideal: Color32::from_gray(120),
        link: egui::Id::unique("jerk-tj-axis"),
        height: ((ui.available_height() - 8.0) / 2.0).max(160.0),
        period_ms: sweep.period_s * 1e3,
        tj_ms,
        max_periods: outcome.config.max_periods,
    };
    ui.columns(2, |cols| {
        let [a, b] = cols else { return };
        residual_plot_ui(a, sweep, &look);
        time_plot_ui(b, sweep, &look);
    });
    if let Some(study) = study {
        let error_link = egui::Id::unique("suppression-error-axis");
        let first = RelativeCurve {
            id: "suppression-relative",
            title:
                "Vibration left vs mode-frequency error (ideal tracking; colours as in the table)"
                    .to_owned(),
            axis: "error of the load-mode frequency [%]".to_owned(),
            curve: |row| &row.relative_vibration,
        };
        if let Some(second) = &study.second_mode {
            let second = RelativeCurve {
                id: "suppression-relative-second",
                title: format!(
                    "Vibration left at the second mode ({}) vs its error (ideal tracking)",
                    fmt_si(second.frequency_hz, 4, "Hz")
                ),
                axis: "error of the second mode's frequency [%]".to_owned(),
                curve: |row| &row.second_mode_vibration,
            };
            ui.columns(3, |cols| {
                let [a, b, c] = cols else { return };
                relative_plot_ui(a, study, &first, &look, error_link);
                relative_plot_ui(b, study, &second, &look, error_link);
                loop_plot_ui(c, study, &look, error_link);
            });
        } else {
            ui.columns(2, |cols| {
                let [a, b] = cols else { return };
                relative_plot_ui(a, study, &first, &look, error_link);
                loop_plot_ui(b, study, &look, error_link);
            });
        }
    }
}

/// A colour per suppressor, in [`Suppressor::all`]'s order: grey for the unsuppressed move.
fn suppressor_color(index: usize) -> Color32 {
    const COLORS: [Color32; 7] = [
        Color32::from_gray(130),
        Color32::from_rgb(31, 119, 180),
        Color32::from_rgb(255, 127, 14),
        Color32::from_rgb(44, 160, 44),
        Color32::from_rgb(214, 39, 40),
        Color32::from_rgb(148, 103, 189),
        Color32::from_rgb(140, 86, 75),
    ];
    COLORS[index % COLORS.len()]
}

/// A suppressor's name with the design it uses.
fn suppressor_name(suppressor: Suppressor, scenario: &Scenario) -> String {
    let t = &scenario.trajectory;
    match suppressor {
        Suppressor::None => "none (bang-bang acceleration)".to_owned(),
        Suppressor::JerkTime => format!("jerk time {}", fmt_si(t.jerk_time_s * 1e3, 4, "ms")),
        Suppressor::Shaper(kind) => kind.label().to_owned(),
    }
}

/// One row per suppressor: its price, what the strategy makes of it, its bands, and "Use".
fn table_ui(ui: &mut Ui, scenario: &Scenario, study: &SuppressionStudy) -> Option<Command> {
    const WITHIN_PCT: f64 = 20.0;
    let t = &scenario.trajectory;
    ui.label(format!(
        "Shapers designed for {} (ζ {}, EI tolerance {} %); load mode {}; {} in the loop",
        fmt_si(t.shaper_frequency_hz, 4, "Hz"),
        t.shaper_damping_ratio,
        t.shaper_vibration_tolerance * 100.0,
        fmt_si(study.load_mode_hz, 4, "Hz"),
        study.strategy.label()
    ));
    let second = study.second_mode.is_some();
    if let Some(mode) = &study.second_mode {
        ui.label(format!(
            "Second mode {} (ζ {:.3}): {}",
            fmt_si(mode.frequency_hz, 4, "Hz"),
            mode.damping_ratio,
            mode.shaper.map_or_else(
                || "no shaper for it; set one under the trajectory's second shaper".to_owned(),
                |m| format!("every move below also carries the {}", mode_shaper_text(&m)),
            )
        ));
    }
    let ready = Metric::EndEffectorReadyTime.descriptor();
    let ringing = Metric::LoadRinging.descriptor();
    let band = |b: Option<ToleranceBand>| b.map_or_else(|| "—".to_owned(), |b| b.text());
    let mut command = None;
    Grid::new("suppression-table")
        .striped(true)
        .num_columns(if second { 11 } else { 9 })
        .show(ui, |ui| {
            let mut heads = vec![
                "suppressor",
                "move",
                "added",
                "ready time",
                "load ringing",
                "worst ±20 %",
                "band ≤ 5 %",
                "band ≤ 10 %",
            ];
            if second {
                heads.extend(["mode 2 band ≤ 5 %", "mode 2 band ≤ 10 %"]);
            }
            heads.push("");
            for head in heads {
                ui.label(RichText::new(head).strong());
            }
            ui.end_row();
            for (index, row) in study.rows.iter().enumerate() {
                ui.label(
                    RichText::new(suppressor_name(row.suppressor, scenario))
                        .color(suppressor_color(index)),
                );
                ui.label(fmt_si(row.move_duration_s * 1e3, 4, "ms"));
                ui.label(fmt_si(row.added_duration_s * 1e3, 3, "ms"));
                ui.label(ready.format(row.nominal.end_effector_ready_time_s));
                ui.label(ringing.format(row.nominal.load_ringing_m));
                ui.label(ringing.format(row.worst_ringing_within_m(WITHIN_PCT)));
                ui.label(band(row.band_5pct));
                ui.label(band(row.band_10pct));
                if second {
                    ui.label(band(row.second_band_5pct));
                    ui.label(band(row.second_band_10pct));
                }
                let target = Scenario {
                    trajectory: row.suppressor.applied_to(t),
                    ..scenario.clone()
                };
                let use_it = ui
                    .add_enabled(target != *scenario, egui::Button::new("Use"))
                    .on_hover_text(format!(
                        "move with {} (profile {}); undoable",
                        suppressor_name(row.suppressor, scenario),
                        target.trajectory.profile.label()
                    ));
                if use_it.clicked() {
                    let name = suppressor_name(row.suppressor, scenario);
                    command = Some(Command::Apply {
                        scenario: Box::new(target),
                        what: format!("moving with {name}"),
                        done: format!("The move uses {name} (Edit > Undo reverts it)."),
                    });
                }
                ui.end_row();
            }
        });
    ui.weak(
        "ready time and load ringing: the strategy on the nominal plant; worst: its largest \
         ringing with the load mode off by up to ±20 %; bands: the mode errors over which the \
         vibration left with ideal tracking, relative to the move the suppressor filters, stays \
         at or below 5 % and 10 %",
    );
    if second {
        ui.weak(
            "mode 2 bands: the errors of the second mode's frequency over which the vibration \
             left on it stays at or below 5 % and 10 %",
        );
    }
    command
}

/// A robustness plot: which mode's relative vibration, under which title and axis.
struct RelativeCurve {
    id: &'static str,
    title: String,
    axis: String,
    curve: fn(&SuppressorRow) -> &[f64],
}

/// Each suppressor's relative vibration against a mode's error, ideal tracking, in %.
fn relative_plot_ui(
    ui: &mut Ui,
    study: &SuppressionStudy,
    relative: &RelativeCurve,
    look: &Look,
    link: egui::Id,
) {
    ui.label(RichText::new(&relative.title).strong());
    // The unsuppressed move leaves all of its vibration (a flat 100 %) unless a second shaper
    // rides on every move.
    let skip = usize::from(study.second_mode.and_then(|m| m.shaper).is_none());
    nice_axes(Plot::new(relative.id), "%")
        .height(look.height - 24.0)
        .link_axis(link, [true, false])
        .link_cursor(link, [true, false])
        .x_axis_label(relative.axis.as_str())
        .y_axis_label("vibration left [%]")
        .default_y_bounds(0.0, 40.0)
        .show(ui, |plot| {
            for (index, row) in study.rows.iter().enumerate().skip(skip) {
                let points: Vec<[f64; 2]> = study
                    .ideal_errors_pct
                    .iter()
                    .zip((relative.curve)(row))
                    .map(|(&e, &v)| [e, 100.0 * v])
                    .collect();
                plot.line(
                    Line::new(row.suppressor.label(), PlotPoints::from(points))
                        .color(suppressor_color(index))
                        .width(1.8),
                );
            }
            for level in [5.0, 10.0] {
                plot.hline(
                    HLine::new(format!("{level:.0} %"), level)
                        .color(look.ideal)
                        .style(LineStyle::dashed_dense())
                        .width(1.0),
                );
            }
        });
}

/// Each suppressor's load ringing with the strategy in the loop against the mode error, in mm.
fn loop_plot_ui(ui: &mut Ui, study: &SuppressionStudy, look: &Look, link: egui::Id) {
    ui.label(
        RichText::new(format!(
            "Load ringing with {} vs mode-frequency error (colours as in the table)",
            study.strategy.label()
        ))
        .strong(),
    );
    // Framed on the suppressors' worst ringing within ±30 %: the unshaped move's far larger
    // ringing at −50 % would flatten every other curve (zoom out to see it).
    let top_mm = study
        .rows
        .iter()
        .filter_map(|r| r.worst_ringing_within_m(30.0))
        .fold(0.0, f64::max)
        * 1.1e3;
    nice_axes(Plot::new("suppression-loop"), "%")
        .height(look.height - 24.0)
        .link_axis(link, [true, false])
        .link_cursor(link, [true, false])
        .x_axis_label("error of the load-mode frequency [%]")
        .y_axis_label("load ringing [mm]")
        .default_y_bounds(0.0, if top_mm > 0.0 { top_mm } else { 1.0 })
        .show(ui, |plot| {
            for (index, row) in study.rows.iter().enumerate() {
                let points: Vec<[f64; 2]> = row
                    .in_loop
                    .iter()
                    .filter_map(|p| p.load_ringing_m.map(|r| [p.error_pct, r * 1e3]))
                    .collect();
                plot.line(
                    Line::new(row.suppressor.label(), PlotPoints::from(points))
                        .color(suppressor_color(index))
                        .width(1.8),
                );
            }
        });
}

fn residual_plot_ui(ui: &mut Ui, sweep: &JerkSweep, look: &Look) {
    ui.label(RichText::new("Load ringing vs Tj").strong());
    nice_axes(Plot::new("jerk-residual"), "")
        .height(look.height - 24.0)
        .link_axis(look.link, [true, false])
        .link_cursor(look.link, [true, false])
        .legend(legend())
        .x_axis_label("jerk time Tj [ms]")
        .y_axis_label("load ringing [mm]")
        .include_y(0.0)
        .show(ui, |plot| {
            plot.line(
                Line::new(
                    format!("{} (simulated)", sweep.strategy.label()),
                    PlotPoints::from(points(sweep, |p| p.load_ringing_m.map(|r| r * 1e3))),
                )
                .color(look.color)
                .width(2.0),
            );
            plot.line(
                Line::new(
                    "ideal tracking",
                    PlotPoints::from(points(sweep, |p| Some(p.ideal_ringing_m * 1e3))),
                )
                .color(look.ideal)
                .style(LineStyle::dashed_loose())
                .width(1.5),
            );
            look.marks(plot);
        });
}

fn time_plot_ui(ui: &mut Ui, sweep: &JerkSweep, look: &Look) {
    ui.label(RichText::new("Cycle time and move duration vs Tj").strong());
    nice_axes(Plot::new("jerk-time"), "")
        .height(look.height - 24.0)
        .link_axis(look.link, [true, false])
        .link_cursor(look.link, [true, false])
        .legend(legend().position(Corner::LeftTop))
        .x_axis_label("jerk time Tj [ms]")
        .y_axis_label("time [s]")
        .show(ui, |plot| {
            // A cycle time that does not settle leaves a gap.
            let name = format!("{} cycle time", sweep.strategy.label());
            let mut segment: Vec<[f64; 2]> = Vec::new();
            let mut draw = |segment: Vec<[f64; 2]>| {
                plot.line(
                    Line::new(name.clone(), PlotPoints::from(segment))
                        .color(look.color)
                        .width(2.0),
                );
            };
            for p in &sweep.points {
                match p.cycle_time_s {
                    Some(c) => segment.push([p.jerk_time_s * 1e3, c]),
                    None if !segment.is_empty() => draw(std::mem::take(&mut segment)),
                    None => {}
                }
            }
            if !segment.is_empty() {
                draw(segment);
            }
            plot.line(
                Line::new(
                    "move duration",
                    PlotPoints::from(points(sweep, |p| Some(p.trajectory_duration_s))),
                )
                .color(look.ideal)
                .style(LineStyle::dashed_loose())
                .width(1.5),
            );
            look.marks(plot);
        });
}
