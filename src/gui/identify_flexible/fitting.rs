//! The flexible window's fit off the frame: what a fit depends on ([`Key`]: the record, the
//! plant, the noise, the band checked as the engine checks it, the [`ModelOrder`]), the engine calls run
//! on a worker ([`fit_work`]: the experiment simulated when it is the record, then
//! [`identify_flexible_watched`] or [`identify_flexible_from_frf_watched`] with the window's
//! [`FitOptions`]), the stage they report as the worker's progress, and the progress line with
//! its Cancel button. It estimates and fits nothing itself.

use std::sync::Arc;
use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

use egui::Ui;

use super::super::job::{Progress, Worker, fmt_elapsed};
use super::super::measured::Measured;
use super::super::measured_response::MeasuredFrf;
use super::super::record_choice;
use crate::engine::identification::{
    DriveSetup, Experiment, FitOptions, FitStage, FitWatch, FlexibleError, FlexibleFit, GivenFrf,
    LoadSignal, Record, identify_flexible_from_frf_watched, identify_flexible_watched,
    simulate_experiment,
};
use crate::engine::model::plant::PlantConfig;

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

/// The model's order asked for.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ModelOrder {
    /// The order the response asks for (the engine's choice).
    #[default]
    Auto,
    /// The two-mass model (eq. 1-2), one mode.
    TwoMass,
    /// A chain of this many modes, 2 to
    /// [`MAX_MODES`](crate::engine::identification::MAX_MODES).
    Modes(usize),
}

impl ModelOrder {
    /// The engine's [`FitOptions::modes`] for this order.
    #[must_use]
    pub fn modes(self) -> Option<usize> {
        match self {
            Self::Auto => None,
            Self::TwoMass => Some(1),
            Self::Modes(n) => Some(n),
        }
    }
}

/// Why the engine would refuse `band_hz` (the check of `identify --band`: both ends above 0 and
/// finite, the lowest below the highest), in words naming the fields; `None` for a band it fits.
pub(super) fn band_refusal(band_hz: Option<(f64, f64)>) -> Option<String> {
    let (lo, hi) = band_hz?;
    (!(lo > 0.0 && hi > lo && hi.is_finite())).then(|| {
        format!(
            "the band from {lo} Hz to {hi} Hz cannot be fitted: \"from\" must be above 0 Hz and \
             below \"to\""
        )
    })
}

/// Why a window on the measured response has nothing to fit: none is loaded.
const NO_RESPONSE: &str =
    "no measured frequency response is loaded (File › Import measured frequency response…)";

/// What a fit depends on; the fit is redone when it changes.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Key {
    pub(super) source: FlexibleSource,
    pub(super) record_id: u64,
    pub(super) response_id: u64,
    pub(super) plant: PlantConfig,
    pub(super) sample_time_s: f64,
    pub(super) noise_a_rms: f64,
    pub(super) options: FitOptions,
}

/// Why a finished fit gave no model.
#[derive(Clone, Debug, PartialEq)]
pub(super) enum NoFit {
    /// The record, the response or an option was refused: the reason.
    Refused(String),
    /// Cancel was pressed.
    Cancelled,
}

/// A finished fit: what it was made for, and its outcome.
#[derive(Debug)]
pub(super) struct Fitted {
    pub(super) key: Key,
    pub(super) outcome: Result<FlexibleFit, NoFit>,
    /// How long the experiment's simulation and the fit took.
    pub(super) elapsed: Duration,
}

/// The stage a fit reports as its worker's progress: 0 before the engine's fit starts (the
/// experiment simulated, the record read), then each [`FitStage`].
fn stage_code(stage: FitStage) -> usize {
    match stage {
        FitStage::Estimating => 1,
        FitStage::TwoMass => 2,
        FitStage::Chain(modes) => 1 + modes.max(2),
    }
}

/// The stage of [`stage_code`] in words.
fn stage_text(code: usize, source: FlexibleSource) -> String {
    match code {
        0 if source == FlexibleSource::Simulated => "simulating the experiment".to_owned(),
        0 => "reading the record".to_owned(),
        1 => FitStage::Estimating.text(),
        2 => FitStage::TwoMass.text(),
        n => FitStage::Chain(n - 1).text(),
    }
}

/// The work of a fit for `key` on the records `shared`, for a [`Worker`].
pub(super) fn fit_work(key: Key, shared: Shared) -> impl FnOnce(&Progress) -> Fitted + Send {
    move |progress| {
        let started = Instant::now();
        let report = |stage: FitStage| progress.set(stage_code(stage));
        let watch = FitWatch {
            progress: &report,
            cancel: &progress.cancel,
        };
        let outcome = fit(&key, &shared, &watch).map_err(|e| match e {
            Refusal::Engine(FlexibleError::Cancelled) => NoFit::Cancelled,
            Refusal::Engine(e) => NoFit::Refused(e.to_string()),
            Refusal::Other(text) => NoFit::Refused(text),
        });
        Fitted {
            key,
            outcome,
            elapsed: started.elapsed(),
        }
    }
}

/// Why [`fit`] gave no model: the engine's fit refused or was cancelled, or the record could not
/// be made.
enum Refusal {
    Engine(FlexibleError),
    Other(String),
}

impl From<FlexibleError> for Refusal {
    fn from(e: FlexibleError) -> Self {
        Self::Engine(e)
    }
}

/// The engine's fit of `key`'s record.
fn fit(key: &Key, shared: &Shared, watch: &FitWatch<'_>) -> Result<FlexibleFit, Refusal> {
    let setup = DriveSetup::of(&key.plant);
    let of_record = |record: &Record<'_>| {
        identify_flexible_watched(record, &setup, key.options, watch).map_err(Refusal::Engine)
    };
    match key.source {
        FlexibleSource::Response => {
            let r = shared
                .1
                .as_deref()
                .ok_or_else(|| Refusal::Other(NO_RESPONSE.to_owned()))?;
            let given = GivenFrf::of_axis(&r.frf);
            Ok(identify_flexible_from_frf_watched(
                &given,
                &setup,
                key.options,
                watch,
            )?)
        }
        FlexibleSource::Measured => {
            let m = record_choice::loaded(shared.0.as_deref())
                .map_err(|e| Refusal::Other(e.to_owned()))?;
            let record = Record::of_trace(&m.trace).map_err(Refusal::Engine)?;
            of_record(&record)
        }
        FlexibleSource::Simulated => {
            let mut experiment = Experiment::for_plant(&key.plant, key.sample_time_s);
            experiment.current_noise_a_rms = key.noise_a_rms;
            let r = simulate_experiment(&key.plant, &experiment)
                .map_err(|e| Refusal::Other(format!("the experiment is refused: {e}")))?;
            // Cancelled while the experiment ran: no fit started.
            if watch.cancel.load(Ordering::Relaxed) {
                return Err(Refusal::Engine(FlexibleError::Cancelled));
            }
            let record = Record {
                sample_time_s: experiment.excitation.sample_time_s,
                excitation_a: Some(&r.excitation_a),
                current_a: &r.current_a,
                motor_pos_m: &r.motor_pos_m,
                load: Some(LoadSignal::Position(&r.load_pos_m)),
            };
            of_record(&record)
        }
    }
}

/// The line of a running fit: a spinner, its stage and time so far, and Cancel (which asks the
/// engine to stop; the worker's result then says it was cancelled).
pub(super) fn progress_ui(ui: &mut Ui, worker: &Worker<Fitted>, source: FlexibleSource) {
    ui.horizontal(|ui| {
        ui.spinner();
        let (code, elapsed) = worker.job.progress().unwrap_or_default();
        let cancelling = worker.job.is_cancelling();
        ui.label(format!(
            "{}{}… {}",
            if cancelling { "cancelling: " } else { "" },
            stage_text(code, source),
            fmt_elapsed(elapsed)
        ));
        if ui
            .add_enabled(!cancelling, egui::Button::new("Cancel"))
            .on_hover_text("stop the fit; the last result stays shown, greyed")
            .clicked()
        {
            worker.job.request_cancel();
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn a_band_is_refused_as_the_engine_refuses_it() {
        assert_eq!(band_refusal(None), None, "the excited band");
        assert_eq!(band_refusal(Some((2.0, 150.0))), None, "an ordered band");
        for bad in [(150.0, 2.0), (0.0, 50.0), (5.0, 5.0), (5.0, f64::INFINITY)] {
            let text = band_refusal(Some(bad)).expect("refused");
            assert!(text.contains("must be above 0 Hz"), "{bad:?}: {text}");
        }
    }

    #[test]
    fn each_order_asks_the_engine_for_its_modes() {
        assert_eq!(ModelOrder::Auto.modes(), None, "the engine's choice");
        assert_eq!(ModelOrder::TwoMass.modes(), Some(1), "one mode");
        assert_eq!(ModelOrder::Modes(3).modes(), Some(3), "three modes");
    }

    #[test]
    fn each_stage_reads_back_as_the_engines_words() {
        for stage in [
            FitStage::Estimating,
            FitStage::TwoMass,
            FitStage::Chain(2),
            FitStage::Chain(4),
        ] {
            assert_eq!(
                stage_text(stage_code(stage), FlexibleSource::Measured),
                stage.text(),
                "{stage:?}"
            );
        }
        assert_eq!(
            stage_text(0, FlexibleSource::Simulated),
            "simulating the experiment",
            "before the engine's first stage"
        );
    }
}
