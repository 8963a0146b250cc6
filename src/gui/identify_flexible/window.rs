//! The flexible window's state ([`FlexibleWindow`]): the options a fit is made with, the fit on
//! its worker and the last one finished, "apply anyway", the last notch placement and the plant
//! the window wrote; and when a fit starts ([`FlexibleWindow::refresh`]). It draws nothing.

use std::time::Duration;

use super::super::filters::PlacementOutcome;
use super::super::job::{Background as _, Worker};
use super::super::measured::Measured;
use super::super::measured_response::MeasuredFrf;
use super::super::record_choice;
use super::fitting::{
    Fitted, FlexibleSource, Key, ModelOrder, NoFit, Shared, band_refusal, fit_work,
};
use crate::engine::identification::{FitOptions, FlexibleFit};
use crate::engine::model::plant::PlantConfig;
use crate::engine::scenario::Scenario;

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
    pub(super) worker: Worker<Fitted>,
    /// What the running (or last started) fit is for.
    pub(super) started: Option<Key>,
    /// Why no fit is started for the options (a band the engine would refuse), if so.
    pub(super) refused_options: Option<String>,
    /// "apply anyway" ticked for the fit shown: it lets Apply write a fit with concerns; cleared
    /// whenever a new fit starts.
    pub(super) apply_anyway: bool,
    /// The last notch placement from the record: the scenario it wrote and what it found (or
    /// why it failed), shown while the scenario is that one.
    pub(super) placed: Option<PlacementOutcome>,
    /// The plant "Apply to plant" last wrote: while the scenario holds it, the fit stays the one
    /// applied (the experiment is not simulated again on the plant it wrote).
    pub(super) applied_plant: Option<PlantConfig>,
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
    pub(super) fn last(&self) -> Option<&Result<FlexibleFit, NoFit>> {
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

    /// The engine's options of the fit the window asks for.
    pub(super) fn fit_options(&self) -> FitOptions {
        FitOptions {
            band_hz: self.band_hz,
            modes: self.order.modes(),
            ..FitOptions::default()
        }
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
}
