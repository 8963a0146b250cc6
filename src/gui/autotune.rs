//! The "Auto-tune" tab: the engine's search for the shortest cycle time within the motor
//! overshoot specification and a load-ringing bound, for one strategy, optionally with `Tj`
//! and robustly over plant mismatches; then the engine's scores before and after, and Accept (an
//! ordinary undoable edit) or Reject.
//!
//! "Run auto-tune" returns [`Command::RunAutoTune`] with the tab's settings (their defaults are
//! the engine's [`AutoTuneConfig`]); the workbench then runs [`search_work`]
//! ([`autotune::autotune`]) on a worker, with its progress (simulations run) and its cancel flag
//! wired to the window. The overshoot specification is the scenario's
//! `simulation.overshoot_spec_m`, editable here for the search only. Nothing here simulates.

use std::time::{Duration, Instant};

use egui::{Color32, DragValue, Grid, RichText, Ui};

use super::command::{Command, Study};
use super::job::{Progress, Worker, fmt_elapsed};
use super::parameters::shown_field;
use super::widgets::{BAD, GOOD, fmt_gain, strategy_choice_ui};
use crate::engine::control::strategy::Strategy;
use crate::engine::run::metrics::Metric;
use crate::engine::scenario::{CheckedScenario, Scenario};
use crate::engine::studies::autotune::{
    self, AutoTuneConfig, AutoTuneResult, COST_EXPLAINED, Score,
};

/// One finished search.
#[derive(Debug)]
pub struct TuneOutcome {
    /// The scenario the search started from.
    pub start: Scenario,
    /// The engine's result, or why it could not run.
    pub result: Result<AutoTuneResult, String>,
    /// The load-ringing bound the search used [m].
    pub ringing_bound_m: f64,
    /// Wall time.
    pub elapsed: Duration,
}

/// The tab's settings.
#[derive(Debug)]
pub struct AutoTuneTab {
    /// The strategy tuned; `None` follows the scenario's tuned strategy.
    pub strategy: Option<Strategy>,
    /// Motor overshoot specification for the search [m]; `None` takes the scenario's.
    pub overshoot_spec_m: Option<f64>,
    /// Largest load ringing allowed [m].
    pub ringing_bound_m: f64,
    /// Also tune the jerk time.
    pub tune_jerk_time: bool,
    /// Tune for the worst case over random mismatches.
    pub robust: bool,
    /// Mismatched cases of the robust search.
    pub robust_cases: usize,
    /// Most Nelder-Mead iterations.
    pub max_iterations: u64,
}

impl Default for AutoTuneTab {
    fn default() -> Self {
        let config = AutoTuneConfig::default();
        Self {
            strategy: None,
            overshoot_spec_m: None,
            ringing_bound_m: config.ringing_bound_m,
            tune_jerk_time: config.tune_jerk_time,
            robust: config.robust.is_some(),
            robust_cases: AutoTuneConfig::ROBUST_CASES,
            max_iterations: config.max_iterations,
        }
    }
}

/// A length [m] typed or dragged in mm, labelled by `label`; the new value when it changed.
fn length_mm_ui(ui: &mut Ui, label: egui::Id, value_m: f64, hover: &str) -> Option<f64> {
    let mut mm = value_m * 1e3;
    let drag = DragValue::new(&mut mm)
        .speed(0.005)
        .suffix(" mm")
        .max_decimals(4);
    ui.add(drag)
        .labelled_by(label)
        .on_hover_text(hover)
        .changed()
        .then_some(mm * 1e-3)
}

/// The engine call of one search from `scenario` (its overshoot specification possibly
/// replaced: `checked`), to run on a worker.
pub fn search_work(
    checked: CheckedScenario,
    scenario: Scenario,
    strategy: Strategy,
    config: AutoTuneConfig,
) -> impl FnOnce(&Progress) -> TuneOutcome + Send + 'static {
    move |progress| {
        let start = Instant::now();
        let result = autotune::autotune(
            &checked,
            strategy,
            &config,
            &|done| progress.set(done),
            &progress.cancel,
        )
        .map_err(|e| e.to_string());
        TuneOutcome {
            start: scenario,
            result,
            ringing_bound_m: config.ringing_bound_m,
            elapsed: start.elapsed(),
        }
    }
}

impl AutoTuneTab {
    /// The search the settings ask for on `scenario`.
    fn run_command(&self, scenario: &Scenario) -> Command {
        Command::RunAutoTune {
            strategy: self.strategy.unwrap_or(scenario.strategy),
            config: AutoTuneConfig {
                tune_jerk_time: self.tune_jerk_time,
                ringing_bound_m: self.ringing_bound_m,
                robust: self
                    .robust
                    .then(|| AutoTuneConfig::robust_set(self.robust_cases)),
                max_iterations: self.max_iterations,
            },
            overshoot_spec_m: self.overshoot_spec_m,
        }
    }

    /// Draws the tab from the search `worker`; returns Run, Cancel, Accept or Reject.
    pub fn ui(
        &mut self,
        ui: &mut Ui,
        scenario: &Scenario,
        worker: &Worker<TuneOutcome>,
    ) -> Option<Command> {
        self.settings_ui(ui, scenario);
        let mut command = self.run_ui(ui, scenario, worker);
        if let Some(e) = &worker.error {
            ui.label(RichText::new(format!("Auto-tune: {e}")).color(BAD));
        }
        if let Some(outcome) = &worker.result {
            command = command.or(result_ui(ui, scenario, outcome));
        }
        command
    }

    /// The progress and Cancel of a running search, or Run.
    fn run_ui(
        &self,
        ui: &mut Ui,
        scenario: &Scenario,
        worker: &Worker<TuneOutcome>,
    ) -> Option<Command> {
        let mut command = None;
        ui.horizontal(|ui| {
            if worker.job.is_running() {
                ui.spinner();
                let (done, elapsed) = worker.job.progress().unwrap_or_default();
                ui.label(format!(
                    "searching… {done} simulations, {}",
                    fmt_elapsed(elapsed)
                ));
                let cancelling = worker.job.is_cancelling();
                if ui
                    .add_enabled(!cancelling, egui::Button::new("Cancel"))
                    .on_hover_text(
                        "stop the search; its best tuning so far is offered to accept or reject",
                    )
                    .clicked()
                {
                    command = Some(Command::CancelStudy(Study::AutoTune));
                }
            } else if ui.button("Run auto-tune").clicked() {
                command = Some(self.run_command(scenario));
            }
        });
        command
    }

    /// The settings grid.
    fn settings_ui(&mut self, ui: &mut Ui, scenario: &Scenario) {
        let spec_now = self
            .overshoot_spec_m
            .unwrap_or(scenario.simulation.overshoot_spec_m);
        Grid::new("autotune-settings")
            .num_columns(2)
            .spacing([12.0, 4.0])
            .show(ui, |ui| {
                ui.label("tuned");
                ui.horizontal(|ui| {
                    strategy_choice_ui(ui, "strategy", &mut self.strategy, scenario.strategy);
                });
                ui.end_row();

                let label = ui.label("overshoot spec");
                ui.horizontal(|ui| {
                    let hover = "largest motor overshoot allowed (the paper's 0.2 mm)";
                    if let Some(m) = length_mm_ui(ui, label.id, spec_now, hover) {
                        self.overshoot_spec_m = Some(m);
                    }
                    if self.overshoot_spec_m.is_some() && ui.small_button("scenario's").clicked() {
                        self.overshoot_spec_m = None;
                    }
                });
                ui.end_row();

                let label = ui.label("ringing bound");
                let hover = "largest load ringing after the move: the oscillation about the quasi-static deflection";
                if let Some(m) = length_mm_ui(ui, label.id, self.ringing_bound_m, hover) {
                    self.ringing_bound_m = m;
                }
                ui.end_row();

                ui.label("also");
                ui.checkbox(
                    &mut self.tune_jerk_time,
                    "tune the jerk time Tj (bang-bang jerk)",
                );
                ui.end_row();

                ui.label("robust");
                ui.horizontal(|ui| {
                    ui.checkbox(&mut self.robust, "worst case over mismatches")
                        .on_hover_text(format!(
                            "the envelope's ranges, random cases with seed {}",
                            AutoTuneConfig::ROBUST_SEED
                        ));
                    if self.robust {
                        let label = ui.label("cases");
                        ui.add(DragValue::new(&mut self.robust_cases).range(1..=500))
                            .labelled_by(label.id);
                    }
                });
                ui.end_row();

                let label = ui.label("iterations");
                ui.add(DragValue::new(&mut self.max_iterations).range(1..=2000))
                    .labelled_by(label.id)
                    .on_hover_text("most Nelder-Mead iterations");
                ui.end_row();
            });
    }
}

/// The result of a search beside its start, with Accept and Reject.
fn result_ui(ui: &mut Ui, scenario: &Scenario, outcome: &TuneOutcome) -> Option<Command> {
    let result = match &outcome.result {
        Ok(r) => r,
        Err(e) => {
            ui.label(RichText::new(format!("Auto-tune refused: {e}")).color(BAD));
            return None;
        }
    };
    ui.separator();
    let mut command = None;
    comparison_ui(ui, outcome, result);
    let mut accepted = outcome.start.clone();
    accepted.tuning = result.tuned.tuning.clone();
    accepted.trajectory = result.tuned.trajectory.clone();
    let unchanged = accepted == outcome.start;
    let applied = !unchanged && accepted == *scenario;
    let stale = outcome.start != *scenario && !applied;
    if applied {
        ui.label(
            RichText::new(
                "Accepted: the scenario holds the tuned values; the runs before are pinned \
                 (Edit > Undo reverts the tuning).",
            )
            .color(GOOD),
        );
    } else if result.cancelled && unchanged {
        ui.label("Cancelled before anything better than the current tuning was found.");
    } else if result.cancelled {
        ui.label("Cancelled: the best tuning found so far, to accept or reject.");
    } else if unchanged {
        ui.label("Nothing better than the current tuning was found.");
    }
    if stale {
        ui.label(
            RichText::new(
                "The scenario has changed since this search started: run it again to accept.",
            )
            .color(Color32::from_rgb(200, 120, 0)),
        );
    }
    ui.horizontal(|ui| {
        if ui
            .add_enabled(!stale && !unchanged, egui::Button::new("Accept"))
            .on_hover_text(
                "apply the tuned values to the scenario (undoable); the runs before are pinned",
            )
            .clicked()
        {
            command = Some(Command::AcceptTuning(Box::new(accepted.clone())));
        }
        let (forget, hover) = if applied {
            ("Dismiss", "hide this result (the accepted tuning stays)")
        } else {
            ("Reject", "forget this result")
        };
        if ui.button(forget).on_hover_text(hover).clicked() {
            command = Some(Command::DismissStudy(Study::AutoTune));
        }
    });
    command
}

fn score_cells(ui: &mut Ui, s: &Score, spec_m: f64, bound_m: f64) {
    let shown = |m: Metric, v: Option<f64>| m.descriptor().format(v);
    ui.label(shown(Metric::CycleTime, s.cycle_time_s));
    let color = |ok: bool| if ok { GOOD } else { BAD };
    ui.label(
        RichText::new(shown(Metric::MotorOvershoot, Some(s.motor_overshoot_m)))
            .color(color(s.motor_overshoot_m <= spec_m)),
    );
    ui.label(
        RichText::new(shown(Metric::LoadRinging, Some(s.load_ringing_m)))
            .color(color(s.load_ringing_m <= bound_m)),
    );
    ui.label(RichText::new(if s.feasible { "yes" } else { "no" }).color(color(s.feasible)));
    ui.label(format!("{:.3} s", s.cost))
        .on_hover_text(COST_EXPLAINED);
}

fn comparison_ui(ui: &mut Ui, outcome: &TuneOutcome, r: &AutoTuneResult) {
    let spec = r.tuned.simulation.overshoot_spec_m;
    let ringing_bound = outcome.ringing_bound_m;
    ui.label(
        RichText::new(format!(
            "{}: {} simulations in {}",
            r.strategy.label(),
            r.evaluations,
            fmt_elapsed(outcome.elapsed)
        ))
        .strong(),
    );
    Grid::new("autotune-scores")
        .num_columns(6)
        .striped(true)
        .spacing([20.0, 2.0])
        .show(ui, |ui| {
            for h in [
                "",
                "cycle time",
                "motor overshoot",
                "load ringing",
                "within constraints",
                "cost (see below)",
            ] {
                ui.strong(h);
            }
            ui.end_row();
            ui.label("before");
            score_cells(ui, &r.before, spec, ringing_bound);
            ui.end_row();
            ui.label("after");
            score_cells(ui, &r.after, spec, ringing_bound);
            ui.end_row();
        });
    Grid::new("autotune-changes")
        .num_columns(3)
        .striped(true)
        .spacing([20.0, 2.0])
        .show(ui, |ui| {
            ui.strong("tuned quantity");
            ui.strong("start");
            ui.strong("result");
            ui.end_row();
            for (path, before, after) in &r.changes {
                // As the sliders name and show it; the field's path on hover.
                match shown_field(path) {
                    Some(shown) => {
                        ui.label(&shown.label)
                            .on_hover_text(format!("scenario field {path}"));
                        ui.label(shown.value(*before));
                        ui.label(shown.value(*after));
                    }
                    None => {
                        ui.label(*path);
                        ui.label(fmt_gain(*before));
                        ui.label(fmt_gain(*after));
                    }
                }
                ui.end_row();
            }
        });
    ui.add(egui::Label::new(RichText::new(COST_EXPLAINED).weak()).wrap());
}
