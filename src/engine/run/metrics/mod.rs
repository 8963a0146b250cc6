//! Scores of one run, computed from its traces and a small [`Scoring`] configuration: cycle
//! time, end-effector ready time, overshoot, static error, load ringing and deflection, and
//! current. Every field carries its unit in its name, as in the JSON output.
//!
//! What the scores mean (in position, load ringing, disturbance rejection) is told in the run's
//! documentation ([`crate::engine::run`]).
//!
//! # Where it is
//! Its files, from the floor up; a file uses only the ones before it here:
//!
//! - `catalogue`: what the scores are ([`Metrics`], every [`Metric`] with a number and its one
//!   [`Descriptor`] in [`METRICS`]).
//! - `maxima`: the running maxima the scores are made of, a value at a time or over a block.
//! - `ringing`: the load ringing's moving average, which the scorer feeds the deflections after
//!   the move.
//! - `scorer`: what computes them ([`Scoring`] and the crate's `Scorer`), in blocks of samples
//!   or over whole traces.

mod catalogue;
mod maxima;
mod ringing;
mod scorer;
#[cfg(test)]
mod tests;

pub use catalogue::{
    DISTURBANCE_METRICS, Descriptor, METRICS, Metric, Metrics, ShownUnit, metric_keys,
};
pub(super) use scorer::Scorer;
pub use scorer::Scoring;
