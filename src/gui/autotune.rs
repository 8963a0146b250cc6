//! The "Auto-tune" tab: the engine's search for the shortest cycle time within the motor
//! overshoot specification and a load-ringing bound, for one strategy, optionally with `Tj`
//! and robustly over plant mismatches, or with the move searched too (the co-design: its speed
//! and acceleration up to bounds, the jerk time or a shaper's frequency, for the shortest
//! end-effector ready time within the current limit), then optionally for every strategy as the
//! "fastest move" table; then the engine's scores before and after, and Accept (an ordinary
//! undoable edit) or Reject.
//!
//! "Run auto-tune" returns [`Command::RunAutoTune`] with the tab's settings (their defaults are
//! the engine's [`AutoTuneConfig`]); the workbench then runs [`search_work`]
//! ([`autotune::autotune`]) on a worker, with its progress (simulations run) and its cancel flag
//! wired to the window. The overshoot limit and the ringing bound are the scenario's
//! (`spec.overshoot_limit_m`, `spec.ringing_bound_m`), editable here for the search only.
//! Nothing here simulates.

use std::time::{Duration, Instant};

use egui::{Color32, DragValue, Grid, RichText, Ui};

use super::command::{Command, Study};
use super::job::{Progress, Worker, fmt_elapsed};
use super::parameters::shown_field;
use super::widgets::{BAD, GOOD, WARNING, fmt_gain, strategy_choice_ui};
use crate::engine::control::strategy::Strategy;
use crate::engine::run::Metric;
use crate::engine::scenario::{CheckedScenario, Scenario};
use crate::engine::studies::{
    AutoTuneConfig, AutoTuneResult, COST_EXPLAINED, MoveSearch, Objective, Score, Suppressor,
    autotune, fastest_moves, second_shaper_note,
};

/// One finished search.
#[derive(Debug)]
pub struct TuneOutcome {
    /// The scenario the search started from.
    pub start: Scenario,
    /// The engine's result for the tuned strategy, or why it could not run.
    pub result: Result<AutoTuneResult, String>,
    /// With "every strategy", the fastest move of each strategy, the tuned one included.
    pub fastest: Vec<AutoTuneResult>,
    /// The configuration searched.
    pub config: AutoTuneConfig,
    /// The load-ringing bound the search used \[m].
    pub ringing_bound_m: f64,
    /// Wall time.
    pub elapsed: Duration,
}

/// The tab's settings.
#[derive(Debug)]
pub struct AutoTuneTab {
    /// The strategy tuned; `None` follows the scenario's tuned strategy.
    pub strategy: Option<Strategy>,
    /// Motor overshoot limit for the search \[m]; `None` takes the scenario's spec.
    pub overshoot_spec_m: Option<f64>,
    /// Largest load ringing allowed \[m]; `None` takes the scenario's spec.
    pub ringing_bound_m: Option<f64>,
    /// Also tune the jerk time.
    pub tune_jerk_time: bool,
    /// Search on the nominal plant alone instead of over the scenario's uncertainty set.
    pub nominal: bool,
    /// Most Nelder-Mead iterations.
    pub max_iterations: u64,
    /// Search the move too; `None` keeps the scenario's move.
    pub moves: Option<MoveSearch>,
    /// With the move searched, every strategy's fastest move too.
    pub every_strategy: bool,
}

impl Default for AutoTuneTab {
    fn default() -> Self {
        let config = AutoTuneConfig::default();
        Self {
            strategy: None,
            overshoot_spec_m: None,
            ringing_bound_m: None,
            tune_jerk_time: config.tune_jerk_time,
            nominal: config.nominal,
            max_iterations: config.max_iterations,
            moves: config.moves,
            every_strategy: false,
        }
    }
}

/// A length \[m] typed or dragged in mm, labelled by `label`; the new value when it changed.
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
pub(super) fn search_work(
    checked: CheckedScenario,
    scenario: Scenario,
    strategy: Strategy,
    every_strategy: bool,
    config: AutoTuneConfig,
) -> impl FnOnce(&Progress) -> TuneOutcome + Send + 'static {
    move |progress| {
        let start = Instant::now();
        let report = |done| progress.set(done);
        let (result, fastest) = if every_strategy && config.moves.is_some() {
            // The tuned strategy first, so that a cancel keeps its result.
            let order: Vec<Strategy> = std::iter::once(strategy)
                .chain(Strategy::ALL.iter().copied().filter(|&s| s != strategy))
                .collect();
            match fastest_moves(&checked, &order, &config, &report, &progress.cancel) {
                Ok(all) => (Ok(all[0].clone()), all),
                Err(e) => (Err(e.to_string()), Vec::new()),
            }
        } else {
            let one = autotune(&checked, strategy, &config, &report, &progress.cancel)
                .map_err(|e| e.to_string());
            (one, Vec::new())
        };
        TuneOutcome {
            ringing_bound_m: config.ringing_bound(checked.get()),
            start: scenario,
            result,
            fastest,
            config,
            elapsed: start.elapsed(),
        }
    }
}

impl AutoTuneTab {
    /// The search the settings ask for on `scenario`.
    fn run_command(&self, scenario: &Scenario) -> Command {
        Command::RunAutoTune {
            strategy: self.strategy.unwrap_or(scenario.strategy),
            every_strategy: self.every_strategy && self.moves.is_some(),
            config: AutoTuneConfig {
                tune_jerk_time: self.tune_jerk_time,
                ringing_bound_m: self.ringing_bound_m,
                nominal: self.nominal,
                max_iterations: self.max_iterations,
                moves: self.moves.clone(),
                ..AutoTuneConfig::default()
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
            .unwrap_or(scenario.spec.overshoot_limit_m);
        let bound_now = self
            .ringing_bound_m
            .unwrap_or(scenario.spec.ringing_bound_m);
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
                ui.horizontal(|ui| {
                    let hover = "largest load ringing after the move: the oscillation about the \
                                 quasi-static deflection (the scenario's spec.ringing_bound_m unless \
                                 changed here)";
                    if let Some(m) = length_mm_ui(ui, label.id, bound_now, hover) {
                        self.ringing_bound_m = Some(m);
                    }
                    if self.ringing_bound_m.is_some() && ui.small_button("scenario's bound").clicked() {
                        self.ringing_bound_m = None;
                    }
                });
                ui.end_row();

                ui.label("also");
                ui.add_enabled(
                    self.moves.is_none(),
                    egui::Checkbox::new(
                        &mut self.tune_jerk_time,
                        "tune the jerk time Tj (bang-bang jerk)",
                    ),
                );
                ui.end_row();

                self.move_ui(ui, scenario);

                ui.label("plants");
                ui.checkbox(
                    &mut self.nominal,
                    "nominal plant only (off: the worst case over the uncertainty set)",
                )
                .on_hover_text(format!(
                    "the uncertainty set (edited under Uncertainty in the parameters): {}",
                    scenario.uncertainty.describe()
                ));
                ui.end_row();

                let label = ui.label("iterations");
                ui.add(DragValue::new(&mut self.max_iterations).range(1..=2000))
                    .labelled_by(label.id)
                    .on_hover_text("most Nelder-Mead iterations");
                ui.end_row();
            });
    }
}

impl AutoTuneTab {
    /// The co-design's rows: whether to search the move, its bounds and constraints.
    fn move_ui(&mut self, ui: &mut Ui, scenario: &Scenario) {
        ui.label("move");
        let mut on = self.moves.is_some();
        ui.checkbox(
            &mut on,
            "search the move too: speed, acceleration, jerk time or shaper frequency \
             (shortest end-effector ready time)",
        )
        .on_hover_text(
            "the co-design: every suppressor (unshaped, jerk time, each input shaper) is \
             searched with the tuning, within the bounds below and the current limit",
        );
        ui.end_row();
        if let Some(note) = on
            .then(|| second_shaper_note(&scenario.trajectory))
            .flatten()
        {
            ui.label("");
            ui.label(note);
            ui.end_row();
        }
        match (on, self.moves.is_some()) {
            (true, false) => self.moves = Some(MoveSearch::default()),
            (false, true) => self.moves = None,
            _ => {}
        }
        let Some(moves) = &mut self.moves else {
            return;
        };
        let label = ui.label("speed bound");
        ui.add(
            DragValue::new(&mut moves.max_velocity_m_per_s)
                .range(0.01..=100.0)
                .speed(0.01)
                .suffix(" m/s"),
        )
        .labelled_by(label.id)
        .on_hover_text("the axis's mechanical speed limit");
        ui.end_row();
        acceleration_bound_ui(ui, moves, scenario);
        let label = ui.label("at current limit");
        let mut ms = moves.max_time_at_current_limit_s * 1e3;
        if ui
            .add(
                DragValue::new(&mut ms)
                    .range(0.0..=10_000.0)
                    .speed(0.5)
                    .suffix(" ms"),
            )
            .labelled_by(label.id)
            .on_hover_text("time the current may spend clipped at its limit; 0: never")
            .changed()
        {
            moves.max_time_at_current_limit_s = ms * 1e-3;
        }
        ui.end_row();
        let limit = scenario.plant.current_limit_a;
        current_bound_ui(
            ui,
            "RMS current",
            "bounded (motor heating)",
            &mut moves.rms_current_bound_a,
            limit / 3.0,
        );
        current_bound_ui(
            ui,
            "peak current",
            "below the drive's limit (headroom)",
            &mut moves.peak_current_bound_a,
            0.8 * limit,
        );
        ui.label("strategies");
        ui.checkbox(
            &mut self.every_strategy,
            "every strategy too: the fastest-move table",
        );
        ui.end_row();
    }
}

/// An optional bound on a current, a grid row: `label`, a checkbox `what` that switches it on
/// at `start` \[A], and its value.
fn current_bound_ui(ui: &mut Ui, label: &str, what: &str, bound: &mut Option<f64>, start: f64) {
    let label = ui.label(label);
    ui.horizontal(|ui| {
        let mut bounded = bound.is_some();
        ui.checkbox(&mut bounded, what);
        match (bounded, *bound) {
            (true, None) => *bound = Some(start),
            (false, Some(_)) => *bound = None,
            _ => {}
        }
        if let Some(value) = bound {
            ui.add(
                DragValue::new(value)
                    .range(0.01..=1e5)
                    .speed(0.1)
                    .suffix(" A"),
            )
            .labelled_by(label.id);
        }
    });
    ui.end_row();
}

/// The co-design's acceleration bound: the current limit's, or the engineer's own.
fn acceleration_bound_ui(ui: &mut Ui, moves: &mut MoveSearch, scenario: &Scenario) {
    let label = ui.label("acceleration bound");
    ui.horizontal(|ui| {
        let allowed = MoveSearch::current_limited_acceleration(&scenario.plant);
        let mut own = moves.max_acceleration_m_per_s2.is_some();
        ui.checkbox(&mut own, "own bound").on_hover_text(format!(
            "otherwise what the current limit allows the whole mass, kf·Imax/(m1 + m2) = \
                 {allowed:.2} m/s²"
        ));
        match (own, moves.max_acceleration_m_per_s2) {
            (true, None) => moves.max_acceleration_m_per_s2 = Some(allowed),
            (false, Some(_)) => moves.max_acceleration_m_per_s2 = None,
            _ => {}
        }
        match &mut moves.max_acceleration_m_per_s2 {
            Some(a) => {
                ui.add(
                    DragValue::new(a)
                        .range(0.01..=1000.0)
                        .speed(0.05)
                        .suffix(" m/s²"),
                )
                .labelled_by(label.id);
            }
            None => {
                ui.label(format!("{allowed:.2} m/s² (kf·Imax/(m1 + m2))"));
            }
        }
    });
    ui.end_row();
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
            .add_enabled(
                !stale && !unchanged && !applied,
                egui::Button::new("Accept"),
            )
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
    ui.label(shown(
        Metric::EndEffectorReadyTime,
        s.end_effector_ready_time_s,
    ));
    ui.label(shown(Metric::PeakCurrent, Some(s.peak_current_a)));
    ui.label(shown(
        Metric::TimeAtCurrentLimit,
        Some(s.time_at_current_limit_s),
    ));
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

/// The set the result holds under, and what its verification inside the set found.
fn coverage_ui(ui: &mut Ui, r: &AutoTuneResult) {
    ui.label(if r.cases > 1 {
        format!(
            "Worst case over the uncertainty set: {}; the search holds the constraints in every \
             case.",
            r.tuned.uncertainty.describe()
        )
    } else {
        "On the nominal plant alone: no uncertainty is covered.".to_owned()
    });
    if let Some(v) = &r.verification {
        let text = format!("Verified inside the set: {}.", v.summary());
        if v.holds {
            ui.label(text);
        } else {
            ui.label(RichText::new(text).color(WARNING));
        }
    }
}

fn comparison_ui(ui: &mut Ui, outcome: &TuneOutcome, r: &AutoTuneResult) {
    let spec = r.tuned.spec.overshoot_limit_m;
    let ringing_bound = outcome.ringing_bound_m;
    let found = match r.suppressor {
        Some(s) => format!("; the move found: {}", s.label()),
        None if outcome.config.moves.is_some() => "; the start's move is kept".to_owned(),
        None => String::new(),
    };
    let others = if outcome.fastest.len() > 1 {
        let total: usize = outcome.fastest.iter().map(|f| f.evaluations).sum();
        format!(
            "; with the other strategies' searches {total} simulations in {}",
            fmt_elapsed(outcome.elapsed)
        )
    } else {
        format!(" in {}", fmt_elapsed(outcome.elapsed))
    };
    ui.label(
        RichText::new(format!(
            "{}: {} simulations, {} restarts of which {} found a better point{found}{others}",
            r.strategy.label(),
            r.evaluations,
            r.restarts,
            r.restarts_improved
        ))
        .strong(),
    );
    Grid::new("autotune-scores")
        .num_columns(9)
        .striped(true)
        .spacing([20.0, 2.0])
        .show(ui, |ui| {
            for h in [
                "",
                "cycle time",
                "end effector ready",
                "peak current",
                "at current limit",
                "motor overshoot",
                "load ringing",
                "within constraints",
                "cost (see below)",
            ] {
                ui.strong(h);
            }
            ui.end_row();
            let rows: &[(&str, &Score)] = if r.cases > 1 {
                &[
                    ("before, nominal", &r.before_nominal),
                    ("before, worst case", &r.before),
                    ("after, nominal", &r.after_nominal),
                    ("after, worst case", &r.after),
                ]
            } else {
                &[("before", &r.before), ("after", &r.after)]
            };
            for (label, score) in rows {
                ui.label(*label);
                score_cells(ui, score, spec, ringing_bound);
                ui.end_row();
            }
        });
    coverage_ui(ui, r);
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
                        ui.label(path.as_str());
                        ui.label(fmt_gain(*before));
                        ui.label(fmt_gain(*after));
                    }
                }
                ui.end_row();
            }
        });
    if !outcome.fastest.is_empty() {
        fastest_ui(ui, outcome);
    }
    ui.add(egui::Label::new(RichText::new(COST_EXPLAINED).weak()).wrap());
}

/// The "fastest move" table: per strategy, the move and tuning found and its margins.
fn fastest_ui(ui: &mut Ui, outcome: &TuneOutcome) {
    ui.label(RichText::new("Fastest move of each strategy").strong());
    let shown = |m: Metric, v: Option<f64>| m.descriptor().format(v);
    let pct = |v: f64| format!("{:.0} %", v * 100.0);
    Grid::new("autotune-fastest")
        .num_columns(11)
        .striped(true)
        .spacing([14.0, 2.0])
        .show(ui, |ui| {
            for h in [
                "strategy",
                "suppressor",
                "vmax",
                "amax",
                "Tj / shaper",
                "ready",
                "start",
                "gain",
                "overshoot / spec",
                "ringing / bound",
                "peak / limit",
            ] {
                ui.strong(h);
            }
            ui.end_row();
            for r in &outcome.fastest {
                let t = &r.tuned.trajectory;
                let m = r.margins(&outcome.config);
                ui.label(r.strategy.label());
                ui.label(r.suppressor.map_or("(start kept)", Suppressor::label));
                ui.label(format!("{:.2} m/s", t.max_velocity_m_per_s));
                ui.label(format!("{:.2} m/s²", t.max_acceleration_m_per_s2));
                ui.label(
                    r.suppressor
                        .and_then(|s| s.design_text(t))
                        .unwrap_or_else(|| "—".to_owned()),
                );
                let ready = shown(
                    Metric::EndEffectorReadyTime,
                    r.after.end_effector_ready_time_s,
                );
                ui.label(RichText::new(ready).color(if r.after.feasible { GOOD } else { BAD }));
                ui.label(shown(
                    Metric::EndEffectorReadyTime,
                    r.before.end_effector_ready_time_s,
                ));
                ui.label(
                    r.gain(Objective::ReadyTime)
                        .map_or_else(|| "—".to_owned(), pct),
                );
                ui.label(pct(m.overshoot_of_spec));
                ui.label(pct(m.ringing_of_bound));
                ui.label(pct(m.peak_current_of_limit));
                ui.end_row();
            }
        });
    ui.weak(
        "Accept applies the tuned strategy's row (the first); the others are for comparison: \
         select a strategy above and run again to accept its move.",
    );
}
