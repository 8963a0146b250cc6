//! One simulation: a discretised plant, a control law and a sampled reference in; the traces and
//! their metrics out. Deterministic, with no clock and no scenario: the scenario layer builds the
//! parts ([`crate::engine::scenario::simulate()`]).
//!
//! Its files, from the floor up; a file uses only the ones before it here:
//!
//! - `traces`: the signals of a run, sample by sample ([`Traces`]).
//! - `metrics/`: the scores computed from them ([`Metrics`], every [`Metric`] described once in
//!   [`METRICS`], and what scores them, [`Scoring`]).
//! - `sim`: the run itself ([`SimResult`], and an [`ExternalLaw`] stepped in place of the
//!   engine's own).

mod metrics;
mod sim;
mod traces;

pub use metrics::{
    DISTURBANCE_METRICS, Descriptor, METRICS, Metric, Metrics, Scoring, ShownUnit, metric_keys,
};
pub(crate) use sim::{Disturbed, DivergenceBounds, RunSetup, run_streamed, run_traced};
pub use sim::{ExternalLaw, Loop, SimResult};
pub use traces::Traces;
