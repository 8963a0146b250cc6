//! The "Jerk designer" tab: the engine's `Tj` sweep (load ringing and cycle time from
//! 0 to a few load-mode periods) with the cancelling `Tj = 2π/ω` and its multiples marked, the
//! scenario's `Tj`, and the cancellation's robustness to an error in the mode frequency.
//!
//! The sweep is [`jerk::sweep`] and [`jerk::frequency_robustness`] over the engine's
//! [`JerkDesignConfig::fine`] (the command line's default range, drawn finer). The workbench runs [`sweep_work`] on a
//! worker whenever the scenario changes while the tab is shown (one at a time; the newest
//! scenario wins), so dragging a slider never waits for it; the tab only draws the last result.
//! "Use this Tj" is an ordinary undoable edit.

use std::time::{Duration, Instant};

use egui::{Color32, RichText, Ui};
use egui_plot::{Corner, Legend, Line, LineStyle, Plot, PlotPoints, VLine};

use super::command::Command;
use super::job::{Progress, Worker, fmt_elapsed};
use super::widgets::{BAD, fmt_si, nice_axes, strategy_choice_ui, strategy_color};
use crate::engine::control::strategy::Strategy;
use crate::engine::model::trajectory::Profile;
use crate::engine::scenario::{CheckedScenario, Scenario};
use crate::engine::studies::jerk::{self, FrequencyPoint, JerkDesignConfig, JerkSweep};

/// One finished sweep.
#[derive(Debug)]
pub struct JerkOutcome {
    /// The scenario swept.
    pub scenario: Scenario,
    /// The strategy simulated.
    pub strategy: Strategy,
    /// How far and how finely it was swept.
    pub config: JerkDesignConfig,
    /// The engine's sweep, or why it failed.
    pub sweep: Result<JerkSweep, String>,
    /// The robustness of the scenario's `Tj` to the mode frequency.
    pub robustness: Vec<FrequencyPoint>,
    /// Wall time.
    pub elapsed: Duration,
}

/// The engine calls of one sweep of `scenario` for `strategy`, to run on a worker.
pub fn sweep_work(
    scenario: CheckedScenario,
    strategy: Strategy,
    config: JerkDesignConfig,
) -> impl FnOnce(&Progress) -> JerkOutcome + Send + 'static {
    move |_| {
        let start = Instant::now();
        let sweep = jerk::sweep(&scenario, strategy, config.max_periods, config.steps)
            .map_err(|e| e.to_string());
        let robustness =
            jerk::frequency_robustness(&scenario, config.robustness_pct, config.robustness_steps);
        JerkOutcome {
            scenario: scenario.get().clone(),
            strategy,
            config,
            sweep,
            robustness,
            elapsed: start.elapsed(),
        }
    }
}

/// The tab's settings.
#[derive(Debug, Default)]
pub struct JerkTab {
    /// The strategy swept; `None` follows the scenario's tuned strategy.
    pub strategy: Option<Strategy>,
}

impl JerkTab {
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
        worker: &Worker<JerkOutcome>,
    ) -> Option<Command> {
        ui.horizontal(|ui| {
            strategy_choice_ui(ui, "strategy swept", &mut self.strategy, scenario.strategy);
            if worker.job.is_running() {
                ui.spinner();
                ui.weak("sweeping Tj…");
            } else if let Some(r) = &worker.result {
                ui.weak(format!(
                    "{} runs in {}",
                    r.config.steps,
                    fmt_elapsed(r.elapsed)
                ));
            }
        });
        if let Some(e) = &worker.error {
            ui.label(RichText::new(format!("Jerk designer: {e}")).color(BAD));
        }
        let Some(outcome) = &worker.result else {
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
        let command = header_ui(ui, scenario, sweep);
        if outcome.scenario != *scenario && worker.job.is_running() {
            ui.weak("(showing the previous scenario's sweep until the new one is done)");
        }
        let tj_ms = scenario.trajectory.jerk_time_s * 1e3;
        plots_ui(ui, outcome, sweep, tj_ms);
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
            command = Some(Command::Edit {
                scenario: Box::new(target),
                group: None,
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
fn points(sweep: &JerkSweep, f: impl Fn(&jerk::JerkPoint) -> Option<f64>) -> Vec<[f64; 2]> {
    sweep
        .points
        .iter()
        .filter_map(|p| f(p).map(|y| [p.jerk_time_s * 1e3, y]))
        .collect()
}

fn plots_ui(ui: &mut Ui, outcome: &JerkOutcome, sweep: &JerkSweep, tj_ms: f64) {
    let look = Look {
        color: strategy_color(sweep.strategy),
        ink: ui.visuals().strong_text_color(),
        ideal: Color32::from_gray(120),
        link: egui::Id::unique("jerk-tj-axis"),
        height: ui.available_height().max(160.0),
        period_ms: sweep.period_s * 1e3,
        tj_ms,
        max_periods: outcome.config.max_periods,
    };
    ui.columns(3, |cols| {
        let [a, b, c] = cols else { return };
        residual_plot_ui(a, sweep, &look);
        time_plot_ui(b, sweep, &look);
        robustness_plot_ui(c, &outcome.robustness, &look);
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

fn robustness_plot_ui(ui: &mut Ui, robustness: &[FrequencyPoint], look: &Look) {
    ui.label(RichText::new("Robustness of the scenario Tj to the mode frequency").strong());
    let series = |f: fn(&FrequencyPoint) -> f64| -> Vec<[f64; 2]> {
        robustness
            .iter()
            .map(|p| [p.frequency_error_pct, f(p) * 1e3])
            .collect()
    };
    nice_axes(Plot::new("jerk-robustness"), "%")
        .height(look.height - 24.0)
        .legend(legend())
        .x_axis_label("error of the load-mode frequency [%]")
        .y_axis_label("residual vibration, ideal tracking [mm]")
        .include_y(0.0)
        .show(ui, |plot| {
            plot.line(
                Line::new(
                    format!("bang-bang jerk, Tj {}", fmt_si(look.tj_ms, 4, "ms")),
                    PlotPoints::from(series(|p| p.jerk_residual_m)),
                )
                .color(look.color)
                .width(2.0),
            );
            plot.line(
                Line::new(
                    "bang-bang acceleration",
                    PlotPoints::from(series(|p| p.acceleration_residual_m)),
                )
                .color(look.ideal)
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
}
