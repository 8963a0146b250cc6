//! The workbench's logic: take what the workers finished, run the frame's commands, start work.
//!
//! [`WorkbenchApp::logic`] runs before the layout of every frame: it keeps what the simulator,
//! the tabs' workers, the dialogs and the screenshots delivered, and hands the queued commands to
//! [`WorkbenchApp::run`]. `run`, at the end of the frame, is the one place that executes
//! [`Command`]s (each by `WorkbenchApp::execute`, in `execute.rs`) and then starts the work the
//! new state asks for: every strategy's run (and the paper's tables) of a changed scenario, the
//! jerk sweep while its tab is shown, the studies a command asked for, and the identification
//! windows' fits of their records. Nothing here lays anything out.

use std::sync::Arc;

use super::super::autotune::search_work;
use super::super::command::{Command, Study};
use super::super::envelope::envelope_work;
use super::super::files;
use super::super::map::map_work;
use super::super::persisted::{MainTab, ScoreTab};
use super::super::simulator::Arrivals;
use super::super::suppression::sweep_work;
use super::{Work, WorkbenchApp};
use crate::engine::control::strategy::Strategy;
use crate::engine::studies::{AutoTuneConfig, JerkDesignConfig, MapConfig, Sampling};

impl Work {
    /// Keeps what arrived from the simulator.
    pub(super) fn take(&mut self, arrivals: Arrivals) {
        if let Some(runs) = arrivals.runs {
            self.runs = Some(Arc::new(runs));
        }
        if let Some(c) = arrivals.comparison {
            self.comparison = Some(c);
        }
    }
}

impl WorkbenchApp {
    /// The logic half of a frame: takes finished results and runs the queued commands (dialog
    /// answers, tests).
    pub fn logic(&mut self, ctx: &egui::Context) {
        let work = &mut self.work;
        work.simulator.set_context(ctx);
        let arrivals = work.simulator.poll();
        work.take(arrivals);
        for worker in self.tabs.workers() {
            worker.poll();
        }
        self.receive_screenshots();
        if let Some(c) = self.window.dialogs.poll(ctx) {
            self.window.queue.push(c);
        }
        let queued = std::mem::take(&mut self.window.queue);
        self.run(queued, ctx);
    }

    /// Executes `commands`, then starts the work the state asks for. The one place where
    /// commands run and workers start.
    pub fn run(&mut self, commands: Vec<Command>, ctx: &egui::Context) {
        if !commands.is_empty() {
            // Show the outcome (a message, a new scenario) in the next frame.
            ctx.request_repaint();
        }
        for command in commands {
            self.execute(command, ctx);
        }
        self.request_simulation();
        self.start_jerk_sweep(ctx);
        self.refit(ctx);
        self.reidentify(ctx);
    }

    /// Refits the identification window when its record or options changed, and shows the new
    /// fit in the next frame.
    fn refit(&mut self, ctx: &egui::Context) {
        let Some(w) = self.window.floating.identify.as_mut() else {
            return;
        };
        if w.refresh(
            self.work.runs.as_deref(),
            self.window.measured.trace.as_deref(),
        ) {
            ctx.request_repaint();
        }
    }

    /// Takes the flexible-model window's finished fit, and starts one when its record, the plant,
    /// its noise, band or order changed.
    fn reidentify(&mut self, ctx: &egui::Context) {
        let Some(w) = self.window.floating.identify_flexible.as_mut() else {
            return;
        };
        let records = (
            self.window.measured.trace.clone(),
            self.window.measured.response.clone(),
        );
        if w.refresh(ctx, &self.state.scenario, records) {
            ctx.request_repaint();
        }
    }

    fn receive_screenshots(&mut self) {
        while let Ok((path, image)) = self.window.screenshots.rx.try_recv() {
            self.window.screenshots.pending = None;
            match files::save_png(&path, &image) {
                Ok(()) => self.info(format!(
                    "Saved screenshot {} ({}×{} px).",
                    path.display(),
                    image.size[0],
                    image.size[1]
                )),
                Err(e) => self.error(format!("Could not save the screenshot: {e}")),
            }
        }
    }

    /// Sends the scenario to the simulator when it differs from the last one sent.
    fn request_simulation(&mut self) {
        let scenario = &self.state.scenario;
        let work = &mut self.work;
        let wants_tables = self.state.view.score_tab == ScoreTab::PaperTables;
        let runs_stale = work.runs_for.as_ref() != Some(scenario);
        let tables_stale = wants_tables && work.comparison_for.as_ref() != Some(scenario);
        if !runs_stale && !tables_stale {
            return;
        }
        work.runs_for = Some(scenario.clone());
        match scenario.check() {
            Ok(checked) => {
                work.simulator.request(checked, wants_tables);
                if wants_tables {
                    work.comparison_for = Some(scenario.clone());
                }
            }
            // Only checked scenarios get here; a defect if not, but say so rather than hang.
            Err(e) => self.error(format!("Cannot simulate: {e}")),
        }
    }

    /// Starts the jerk sweep while its tab is shown, when the scenario or the swept strategy
    /// differ from the last sweep's (after the running one, if any, has finished).
    fn start_jerk_sweep(&mut self, ctx: &egui::Context) {
        if self.state.view.tab != MainTab::VibrationSuppression {
            return;
        }
        let scenario = &self.state.scenario;
        let tab = &mut self.tabs.suppression;
        let strategy = tab.settings.strategy_for(scenario);
        if tab.started_for(scenario, strategy) || tab.worker.job.is_running() {
            return;
        }
        tab.started_for = Some((scenario.clone(), strategy));
        let worker = &mut tab.worker;
        match scenario.check() {
            Ok(checked) => {
                worker.start(ctx, sweep_work(checked, strategy, JerkDesignConfig::fine()))
            }
            Err(e) => worker.error = Some(e.to_string()),
        }
    }

    /// Starts the envelope of `strategy` on the scenario.
    pub(super) fn run_envelope(
        &mut self,
        strategy: Strategy,
        sampling: Sampling,
        ctx: &egui::Context,
    ) {
        let tab = &mut self.tabs.envelope;
        tab.started_for = Some((self.state.scenario.clone(), strategy));
        let worker = &mut tab.worker;
        match self.state.scenario.check() {
            Ok(checked) => worker.start(ctx, envelope_work(checked, strategy, sampling)),
            Err(e) => worker.error = Some(e.to_string()),
        }
    }

    /// Starts the move map of `config` on the scenario.
    pub(super) fn run_map(&mut self, config: MapConfig, ctx: &egui::Context) {
        let tab = &mut self.tabs.map;
        tab.started_for = Some((self.state.scenario.clone(), self.state.scenario.strategy));
        let worker = &mut tab.worker;
        match self.state.scenario.check() {
            Ok(checked) => worker.start(ctx, map_work(checked, config)),
            Err(e) => worker.error = Some(e.to_string()),
        }
    }

    /// Starts the auto-tuner on the scenario, its overshoot specification replaced if asked.
    pub(super) fn run_autotune(
        &mut self,
        strategy: Strategy,
        every_strategy: bool,
        config: AutoTuneConfig,
        overshoot_spec_m: Option<f64>,
        ctx: &egui::Context,
    ) {
        let start = self.state.scenario.clone();
        let mut base = start.clone();
        if let Some(spec) = overshoot_spec_m {
            base.spec.overshoot_limit_m = spec;
        }
        let tab = &mut self.tabs.autotune;
        tab.started_for = Some((start.clone(), strategy));
        let worker = &mut tab.worker;
        match base.check() {
            Ok(checked) => {
                worker.result = None;
                worker.start(
                    ctx,
                    search_work(checked, start, strategy, every_strategy, config),
                );
            }
            Err(e) => worker.error = Some(e.to_string()),
        }
    }

    pub(super) fn cancel_study(&mut self, study: Study) {
        let tabs = &mut self.tabs;
        match study {
            Study::Envelope => tabs.envelope.worker.job.request_cancel(),
            Study::AutoTune => tabs.autotune.worker.job.request_cancel(),
            Study::Map => tabs.map.worker.job.request_cancel(),
        }
    }

    pub(super) fn dismiss_study(&mut self, study: Study) {
        let tabs = &mut self.tabs;
        match study {
            Study::Envelope => tabs.envelope.worker.result = None,
            Study::AutoTune => tabs.autotune.worker.result = None,
            Study::Map => tabs.map.worker.result = None,
        }
    }
}
