//! The "Identify flexible model" window: the engine's frequency-response identification of the
//! flexible axis (the two-mass model of eq. 1-2, or a chain of masses with more modes) from a
//! measured experiment, a measured frequency response or the experiment simulated on the
//! scenario's plant, and "Apply to plant" through the normal, undoable scenario edit.
//!
//! The experiment is [`simulate_experiment`](crate::engine::identification::simulate_experiment),
//! the estimate and the fit [`identify_flexible_watched`](crate::engine::identification::identify_flexible_watched)
//! (the command line's `excite --simulate` and `identify --flexible [--band] [--modes]`), a
//! measured response's fit
//! [`identify_flexible_from_frf_watched`](crate::engine::identification::identify_flexible_from_frf_watched)
//! (`identify --frf`). The window chooses the record, the noise, the band and the model's order,
//! and runs the fit on a worker when they change ([`FlexibleWindow::refresh`], run by the
//! workbench after the layout), showing its stage, its time and Cancel while the last result
//! stays greyed; it draws the model the fit gives, the engine's measured and fitted responses,
//! their coherence and the modes. Nothing here estimates or fits.
//!
//! Its files, from the floor up: `fitting` (what a fit depends on, its work on the worker and
//! the progress line), `options` (record, noise, band and order), `results` (the model shown and
//! the stages behind it), `apply` (Apply to plant and the notches), `plots` (the responses);
//! this file holds the window's state and lays them out.

mod apply;
mod fitting;
mod options;
mod plots;
mod results;

use std::sync::Arc;
use std::time::Duration;

use egui::{RichText, Ui};

use self::fitting::{Fitted, Key, NoFit, fit_work, progress_ui};
use self::options::ModelOrder;
use self::options::band_refusal;
use super::command::Command;
use super::filters::PlacementOutcome;
use super::job::{Background as _, Worker, fmt_elapsed};
use super::measured::Measured;
use super::measured_response::MeasuredFrf;
use super::record_choice;
use super::widgets::{BAD, WARNING, side_window};
use crate::engine::identification::FlexibleFit;
use crate::engine::model::plant::PlantConfig;
use crate::engine::scenario::Scenario;

/// Which record is identified.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FlexibleSource {
    /// The imported measured trace (it needs current and excitation columns).
    Measured,
    /// The imported measured frequency response.
    Response,
    /// The default experiment simulated on the scenario's plant (its encoder, dry friction and
    /// current limit), with the window's current noise.
    Simulated,
}

/// The records imported: the measured trace and the measured frequency response, each if any.
pub(super) type Records<'a> = (Option<&'a Measured>, Option<&'a MeasuredFrf>);

/// The records a fit may read, shared with its worker: the measured trace and the measured
/// frequency response, each if any.
pub(super) type Shared = (Option<Arc<Measured>>, Option<Arc<MeasuredFrf>>);

/// The flexible-identification window's state.
#[derive(Debug)]
pub struct FlexibleWindow {
    /// The record identified.
    pub source: FlexibleSource,
    /// RMS of the white noise on the simulated experiment's current \[A], ≥ 0.
    pub noise_a_rms: f64,
    /// Apply also writes the controllers' rigid model (the moving mass, and `fv` where the fit
    /// determines it).
    pub apply_model: bool,
    /// Apply also sets the bang-bang-jerk profile's jerk time to the cancelling one, the
    /// anti-resonance's period.
    pub apply_jerk_time: bool,
    /// The band fitted, lowest and highest \[Hz]; `None` for the one the excitation put its
    /// power in (either cut to what the record resolves).
    pub band_hz: Option<(f64, f64)>,
    /// The model's order asked for (default: the one the response asks for).
    pub order: ModelOrder,
    /// The fit on its worker, and the last one finished.
    worker: Worker<Fitted>,
    /// What the running (or last started) fit is for.
    started: Option<Key>,
    /// Why no fit is started for the options (a band the engine would refuse), if so.
    refused_options: Option<String>,
    /// "apply anyway" ticked for the fit shown: it lets Apply write a fit with concerns; cleared
    /// whenever a new fit starts.
    apply_anyway: bool,
    /// The last notch placement from the record: the scenario it wrote and what it found (or
    /// why it failed), shown while the scenario is that one.
    placed: Option<PlacementOutcome>,
    /// The plant "Apply to plant" last wrote: while the scenario holds it, the fit stays the one
    /// applied (the experiment is not simulated again on the plant it wrote).
    applied_plant: Option<PlantConfig>,
}

impl FlexibleWindow {
    /// A window on the measured trace if it holds an excitation and a current, else on the
    /// measured response if one is loaded, else on the simulated experiment with 0.05 A RMS of
    /// current noise.
    #[must_use]
    pub fn new(measured: Option<&Measured>, response: Option<&MeasuredFrf>) -> Self {
        let otherwise = if response.is_some() {
            FlexibleSource::Response
        } else {
            FlexibleSource::Simulated
        };
        Self {
            source: record_choice::initial(measured, FlexibleSource::Measured, otherwise),
            noise_a_rms: 0.05,
            apply_model: true,
            apply_jerk_time: true,
            band_hz: None,
            order: ModelOrder::Auto,
            worker: Worker::default(),
            started: None,
            refused_options: None,
            apply_anyway: false,
            placed: None,
            applied_plant: None,
        }
    }

    /// The last finished fit's outcome, shown (greyed while a new fit runs).
    fn last(&self) -> Option<&Result<FlexibleFit, NoFit>> {
        self.worker.result.as_ref().map(|f| &f.outcome)
    }

    /// The current fit, if one could be made: none while a new fit runs or the options are
    /// refused.
    #[must_use]
    pub fn fit(&self) -> Option<&FlexibleFit> {
        if self.is_fitting() || self.refused_options.is_some() {
            return None;
        }
        self.last().and_then(|f| f.as_ref().ok())
    }

    /// Why no fit could be made, if so: the options, the record or the engine's refusal.
    #[must_use]
    pub fn refusal(&self) -> Option<&str> {
        if let Some(reason) = &self.refused_options {
            return Some(reason);
        }
        match self.last()? {
            Err(NoFit::Refused(reason)) if !self.is_fitting() => Some(reason),
            _ => None,
        }
    }

    /// Whether a fit is running.
    #[must_use]
    pub fn is_fitting(&self) -> bool {
        self.worker.job.is_running()
    }

    /// Whether the last fit was cancelled (and no other has started).
    #[must_use]
    pub fn was_cancelled(&self) -> bool {
        !self.is_fitting() && matches!(self.last(), Some(Err(NoFit::Cancelled)))
    }

    /// Takes the fit if it has finished; starts one when the record, the plant, the noise, the
    /// band or the order changed (a band the engine would refuse is said instead). The workbench
    /// calls it where it starts work, after the layout. Whether there is something new to show.
    pub(crate) fn refresh(
        &mut self,
        ctx: &egui::Context,
        scenario: &Scenario,
        (trace, response): Shared,
    ) -> bool {
        let before = self.is_fitting();
        self.worker.poll();
        let arrived = before && !self.is_fitting();
        let key = Key {
            source: self.source,
            record_id: trace.as_ref().map_or(0, |m| m.id),
            response_id: response.as_ref().map_or(0, |r| r.id),
            plant: scenario.plant.clone(),
            sample_time_s: scenario.simulation.sample_time_s,
            noise_a_rms: self.noise_a_rms,
            options: self.fit_options(),
        };
        let refused = band_refusal(self.band_hz);
        let changed = refused != self.refused_options;
        self.refused_options = refused;
        if self.refused_options.is_some() {
            self.worker.job.cancel();
            self.started = None;
            return arrived || changed;
        }
        if self.started.as_ref() == Some(&key) {
            return arrived || changed;
        }
        // The plant this window wrote: keep the fit it came from rather than fit again on it
        // (a fit of the fitted plant differs by the experiment's noise, and invites applying
        // again).
        if self.applied_plant.as_ref() == Some(&scenario.plant)
            && let Some(k) = &self.started
            && (Key {
                plant: k.plant.clone(),
                ..key.clone()
            }) == *k
        {
            return arrived || changed;
        }
        self.apply_anyway = false;
        self.worker
            .start(ctx, fit_work(key.clone(), (trace, response)));
        self.started = Some(key);
        true
    }

    /// Waits up to `timeout` for the running fit and takes it (tests and headless use).
    pub(crate) fn wait(&mut self, timeout: Duration) {
        self.worker.wait(timeout);
    }

    /// Draws the window inside `area` (the central area under the tab strip), at its right;
    /// returns the edit of "Apply to plant". `open` is cleared when it is closed.
    pub fn ui(
        &mut self,
        ui: &Ui,
        area: egui::Rect,
        open: &mut bool,
        scenario: &Scenario,
        records: Records<'_>,
    ) -> Option<Command> {
        let mut command = None;
        side_window("Identify flexible model", area, 620.0, open).show(ui.ctx(), |ui| {
            command = self.contents_ui(ui, scenario, records);
        });
        command
    }

    fn contents_ui(
        &mut self,
        ui: &mut Ui,
        scenario: &Scenario,
        records: Records<'_>,
    ) -> Option<Command> {
        let shown = self.last().and_then(|f| f.as_ref().ok());
        ui.label(results::intro_text(shown));
        self.options_ui(ui, records);
        ui.separator();
        if let Some(reason) = self.refusal() {
            ui.label(RichText::new(format!("No fit: {reason}")).color(BAD));
            return None;
        }
        if let Some(e) = &self.worker.error {
            ui.label(RichText::new(format!("No fit: {e}")).color(BAD));
        }
        let running = self.is_fitting();
        if running {
            progress_ui(ui, &self.worker, self.source);
        } else if self.was_cancelled() {
            ui.horizontal_wrapped(|ui| {
                ui.label(RichText::new("The fit was cancelled: no model.").color(WARNING));
                if ui
                    .button("Fit again")
                    .on_hover_text("fit the record again with these options")
                    .clicked()
                {
                    self.started = None;
                }
            });
            return None;
        }
        let fitted = self.worker.result.as_ref()?;
        let Ok(fit) = &fitted.outcome else {
            return None;
        };
        // The fitted response, when it is the measured one's: its lines and coherence.
        let given = records
            .1
            .filter(|_| fitted.key.source == FlexibleSource::Response);
        let heading = given.map(|r| results::response_heading(fit, &r.frf));
        let coherence = given.is_none_or(|r| r.frf.coherence.is_some());
        let elapsed = fmt_elapsed(fitted.elapsed);
        ui.add_enabled_ui(!running, |ui| {
            if running {
                ui.weak("The last fit, for other options, while the new one runs:");
            }
            results::results_ui(ui, fit, scenario, (heading, elapsed));
        });
        let mut command = if running {
            None
        } else {
            self.apply_ui(ui, scenario)
        };
        if let Some(Ok(fit)) = self.last() {
            ui.add_enabled_ui(!running, |ui| {
                results::notes_ui(ui, fit);
            });
        }
        if !running {
            command = command.or_else(|| self.notches_ui(ui, scenario));
        }
        if let Some(Ok(fit)) = self.last() {
            ui.add_enabled_ui(!running, |ui| {
                results::stages_ui(ui, fit);
                plots::response_plots_ui(ui, fit, coherence);
            });
        }
        command
    }
}
