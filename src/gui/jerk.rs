//! The "Jerk designer" tab: the engine's `Tj` sweep (residual load vibration and cycle time from
//! 0 to 3 load-mode periods) with the cancelling `Tj = 2π/ω` and its multiples marked, the
//! scenario's `Tj`, and the cancellation's robustness to a ±30 % error in the mode frequency.
//!
//! The sweep is [`jerk::sweep`] and [`jerk::frequency_robustness`], run on a [`Job`] thread
//! whenever the scenario changes while the tab is shown (one at a time; the newest scenario wins),
//! so dragging a slider never waits for it. "Use this Tj" is an ordinary undoable edit.

use std::time::{Duration, Instant};

use egui::{Color32, RichText, Ui};
use egui_plot::{Corner, Legend, Line, LineStyle, Plot, PlotPoints, VLine};

use super::command::Command;
use super::job::{Worker, fmt_elapsed};
use super::widgets::{BAD, fmt_si, strategy_choice_ui, strategy_color};
use crate::engine::control::strategy::Strategy;
use crate::engine::model::trajectory::Profile;
use crate::engine::scenario::Scenario;
use crate::engine::studies::jerk::{self, FrequencyPoint, JerkSweep};

/// Load-mode periods swept.
pub const MAX_PERIODS: f64 = 3.0;
/// Points of the sweep (a thirtieth of a period apart).
pub const STEPS: usize = 91;
/// Mode-frequency error of the robustness curve, ± [%].
pub const ROBUSTNESS_PCT: f64 = 30.0;
/// Points of the robustness curve.
pub const ROBUSTNESS_STEPS: usize = 25;

/// One finished sweep.
#[derive(Debug)]
pub struct JerkOutcome {
    /// The scenario swept.
    pub scenario: Scenario,
    /// The strategy simulated.
    pub strategy: Strategy,
    /// The engine's sweep, or why it failed.
    pub sweep: Result<JerkSweep, String>,
    /// The robustness of the scenario's `Tj` to the mode frequency.
    pub robustness: Vec<FrequencyPoint>,
    /// Wall time.
    pub elapsed: Duration,
}

/// The tab's state.
#[derive(Debug, Default)]
pub struct JerkTab {
    /// The strategy swept; `None` follows the scenario's tuned strategy.
    pub strategy: Option<Strategy>,
    worker: Worker<JerkOutcome>,
    requested: Option<(Scenario, Strategy)>,
}

impl JerkTab {
    /// The last finished sweep.
    #[must_use]
    pub fn outcome(&self) -> Option<&JerkOutcome> {
        self.worker.result.as_ref()
    }

    /// Waits for a running sweep (tests).
    pub fn wait(&mut self, timeout: Duration) {
        self.worker.wait(timeout);
    }

    /// Takes a finished sweep and starts one for `scenario` if it is not the last one asked for.
    pub fn update(&mut self, ctx: &egui::Context, scenario: &Scenario) {
        self.worker.poll();
        let strategy = self.strategy.unwrap_or(scenario.strategy);
        let asked = self
            .requested
            .as_ref()
            .is_some_and(|(s, st)| s == scenario && *st == strategy);
        if self.worker.job.is_running() || asked {
            return;
        }
        let key = (scenario.clone(), strategy);
        let checked = match scenario.check() {
            Ok(c) => c,
            Err(e) => {
                self.worker.error = Some(e.to_string());
                self.requested = Some(key);
                return;
            }
        };
        let work = move |_: &super::job::Progress| {
            let start = Instant::now();
            let sweep =
                jerk::sweep(&checked, strategy, MAX_PERIODS, STEPS).map_err(|e| e.to_string());
            let robustness = jerk::frequency_robustness(&checked, ROBUSTNESS_PCT, ROBUSTNESS_STEPS);
            JerkOutcome {
                scenario: checked.get().clone(),
                strategy,
                sweep,
                robustness,
                elapsed: start.elapsed(),
            }
        };
        self.worker.start(ctx, work);
        self.requested = Some(key);
    }

    /// Draws the tab; returns the edit of "Use this Tj".
    pub fn ui(&mut self, ui: &mut Ui, scenario: &Scenario) -> Option<Command> {
        let mut command = None;
        ui.horizontal(|ui| {
            strategy_choice_ui(ui, "strategy swept", &mut self.strategy, scenario.strategy);
            if self.worker.job.is_running() {
                ui.spinner();
                ui.weak("sweeping Tj…");
            } else if let Some(r) = &self.worker.result {
                ui.weak(format!("{} runs in {}", STEPS, fmt_elapsed(r.elapsed)));
            }
        });
        if let Some(e) = &self.worker.error {
            ui.label(RichText::new(format!("Jerk designer: {e}")).color(BAD));
        }
        let Some(outcome) = &self.worker.result else {
            ui.centered_and_justified(|ui| ui.label("Sweeping the jerk time…"));
            return None;
        };
        let sweep = match &outcome.sweep {
            Ok(s) => s,
            Err(e) => {
                ui.label(RichText::new(format!("The sweep failed: {e}")).color(BAD));
                return None;
            }
        };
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
                command = Some(Command::Edit {
                    scenario: Box::new(target),
                    group: None,
                });
            }
        });
        if outcome.scenario != *scenario && self.worker.job.is_running() {
            ui.weak("(showing the previous scenario's sweep until the new one is done)");
        }
        plots_ui(ui, sweep, &outcome.robustness, tj_ms);
        command
    }
}

fn plots_ui(ui: &mut Ui, sweep: &JerkSweep, robustness: &[FrequencyPoint], tj_ms: f64) {
    let color = strategy_color(sweep.strategy);
    let ink = ui.visuals().strong_text_color();
    let ideal = Color32::from_gray(120);
    let period_ms = sweep.period_s * 1e3;
    let link = egui::Id::unique("jerk-tj-axis");
    let height = ui.available_height().max(160.0);
    let multiples = |plot: &mut egui_plot::PlotUi<'_>| {
        for k in 1..=MAX_PERIODS as usize {
            plot.vline(
                VLine::new("k·2π/ω (cancelling)", k as f64 * period_ms)
                    .color(Color32::from_rgb(60, 150, 60))
                    .style(LineStyle::dashed_dense())
                    .width(1.2),
            );
        }
        plot.vline(VLine::new("scenario Tj", tj_ms).color(ink).width(1.6));
    };
    let legend = || {
        Legend::default()
            .position(Corner::RightTop)
            .background_alpha(0.85)
            .text_style(egui::TextStyle::Small)
    };
    ui.columns(3, |cols| {
        let [a, b, c] = cols else { return };
        let points = |f: &dyn Fn(&jerk::JerkPoint) -> Option<f64>| -> Vec<[f64; 2]> {
            sweep
                .points
                .iter()
                .filter_map(|p| f(p).map(|y| [p.jerk_time_s * 1e3, y]))
                .collect()
        };
        a.label(RichText::new("Residual load vibration vs Tj").strong());
        Plot::new("jerk-residual")
            .height(height - 24.0)
            .link_axis(link, [true, false])
            .link_cursor(link, [true, false])
            .legend(legend())
            .x_axis_label("jerk time Tj [ms]")
            .y_axis_label("load residual vibration [mm]")
            .include_y(0.0)
            .show(a, |plot| {
                plot.line(
                    Line::new(
                        format!("{} (simulated)", sweep.strategy.label()),
                        PlotPoints::from(points(&|p| Some(p.load_residual_vibration_m * 1e3))),
                    )
                    .color(color)
                    .width(2.0),
                );
                plot.line(
                    Line::new(
                        "ideal tracking",
                        PlotPoints::from(points(&|p| Some(p.ideal_residual_m * 1e3))),
                    )
                    .color(ideal)
                    .style(LineStyle::dashed_loose())
                    .width(1.5),
                );
                multiples(plot);
            });
        b.label(RichText::new("Cycle time and move duration vs Tj").strong());
        Plot::new("jerk-time")
            .height(height - 24.0)
            .link_axis(link, [true, false])
            .link_cursor(link, [true, false])
            .legend(legend().position(Corner::LeftTop))
            .x_axis_label("jerk time Tj [ms]")
            .y_axis_label("time [s]")
            .show(b, |plot| {
                // A cycle time that does not settle leaves a gap.
                let mut segment: Vec<[f64; 2]> = Vec::new();
                let name = format!("{} cycle time", sweep.strategy.label());
                for p in &sweep.points {
                    match p.cycle_time_s {
                        Some(c) => segment.push([p.jerk_time_s * 1e3, c]),
                        None if !segment.is_empty() => {
                            plot.line(
                                Line::new(
                                    name.clone(),
                                    PlotPoints::from(std::mem::take(&mut segment)),
                                )
                                .color(color)
                                .width(2.0),
                            );
                        }
                        None => {}
                    }
                }
                if !segment.is_empty() {
                    plot.line(
                        Line::new(name, PlotPoints::from(segment))
                            .color(color)
                            .width(2.0),
                    );
                }
                plot.line(
                    Line::new(
                        "move duration",
                        PlotPoints::from(points(&|p| Some(p.trajectory_duration_s))),
                    )
                    .color(ideal)
                    .style(LineStyle::dashed_loose())
                    .width(1.5),
                );
                multiples(plot);
            });
        c.label(RichText::new("Robustness of the scenario Tj to the mode frequency").strong());
        let jerk_pts: Vec<[f64; 2]> = robustness
            .iter()
            .map(|p| [p.frequency_error_pct, p.jerk_residual_m * 1e3])
            .collect();
        let acc_pts: Vec<[f64; 2]> = robustness
            .iter()
            .map(|p| [p.frequency_error_pct, p.acceleration_residual_m * 1e3])
            .collect();
        Plot::new("jerk-robustness")
            .height(height - 24.0)
            .legend(legend())
            .x_axis_label("error of the load-mode frequency [%]")
            .y_axis_label("residual vibration, ideal tracking [mm]")
            .include_y(0.0)
            .show(c, |plot| {
                plot.line(
                    Line::new(
                        format!("bang-bang jerk, Tj {}", fmt_si(tj_ms, 4, "ms")),
                        PlotPoints::from(jerk_pts),
                    )
                    .color(color)
                    .width(2.0),
                );
                plot.line(
                    Line::new("bang-bang acceleration", PlotPoints::from(acc_pts))
                        .color(ideal)
                        .style(LineStyle::dashed_loose())
                        .width(1.5),
                );
                plot.vline(
                    VLine::new("designed frequency", 0.0)
                        .color(Color32::from_rgb(60, 150, 60))
                        .style(LineStyle::dashed_dense())
                        .width(1.2),
                );
            });
    });
}
