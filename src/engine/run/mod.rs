//! One simulation: a discretised plant, a control law and a sampled reference in; the traces and
//! their metrics out. Deterministic, with no clock and no scenario: the scenario layer builds the
//! parts ([`crate::engine::scenario::simulate()`]).
//!
//! The scores ([`Metrics`]) are computed from the traces and a small [`Scoring`] configuration:
//! cycle time, end-effector ready time, overshoot, static error, load ringing and deflection, and
//! current. Every field carries its unit in its name, as in the JSON output.
//!
//! # In position
//! [`Metrics::end_effector_ready_time_s`] is when the axis is in position as a drive signals it
//! (CiA 402's "target reached" with its position window and window time, TwinCAT's target
//! position monitoring): the set-point generator has finished (the planned move has ended), and
//! the motor has been inside its window around the target and the end effector (the load) inside
//! its own, both without a break, for the dwell time. It is never before the move's end plus the
//! dwell. The paper's cycle time ([`Metrics::cycle_time_s`], the motor inside its window for
//! good, and [`Metrics::cycle_time_first_entry_s`]) keeps its own name and reading.
//!
//! # Load ringing
//! The load's deflection `d = x2 − x1` after a move holds two things: the spring's quasi-static
//! stretch (`m2·ẍ1/k` while the motor still accelerates or brakes, released without any
//! oscillation when the motor slows smoothly) and the oscillation of the load mode about it.
//! [`Metrics::load_ringing_m`] is the second alone: `d` minus its centred moving average over one
//! load-mode period `T = 2π/√(k/m2)` (an average over one period removes a sinusoid at the mode
//! and reproduces a stretch that varies slowly or linearly), the largest magnitude of that
//! difference at the instants whose whole averaging window lies after the move's end, i.e. from
//! `T/2` after it on. A window reaching back into the move's last jerk ramp would read the
//! ramp's changing stretch as ringing. The average weighs the two samples at its edges by the
//! fraction of a sample they cover, so that it spans exactly `T`.
//!
//! # Disturbance rejection
//! A disturbed run ([`crate::engine::model::disturbance`]) is scored against the same run without
//! the disturbance, stepped in lockstep: the deviations `x1 − x1°` and `x2 − x2°` of the
//! disturbed motor and load from the undisturbed ones, from the disturbance's start on, give the
//! peak deviations and the recovery time (when both deviations are back inside the tolerance band
//! for good); the current is the disturbed run's own. The move's tracking error is in both runs
//! and cancels.
//!
//! # Where it is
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
