//! Motion profiles of the paper's section 3, as exact piecewise polynomials.
//!
//! A profile is a list of segments of constant jerk; position, speed and acceleration are exact
//! at any time, so controllers can read future set-points (the planner knows the whole move). The
//! bang-bang-acceleration profile is the time-optimal move under speed and acceleration limits;
//! the bang-bang-jerk profile replaces every acceleration step by a jerk pulse of duration `Tj`
//! (Fig. 3), which cancels a vibration mode of period `Tj` (eq. 3). Either move can be convolved
//! with an input shaper ([`super::shaper`]): the shaped move `Σ Aᵢ·r(t − tᵢ)` is again a list of
//! segments of constant jerk, cut at every shifted break of the move, so it stays exact. This
//! module plans; it does not control.
//!
//! # Where it is
//! Its files, from the floor up; a file uses only the ones before it here:
//!
//! - `config`: the move as a scenario stores it ([`TrajectoryConfig`], [`Profile`],
//!   [`ModeShaper`]).
//! - `setpoints`: the planner's set-points by sample as the controllers read them
//!   ([`Setpoints`]), a move sampled and kept ([`SampledReference`]), the sample times.
//! - `profile`: the move planned ([`Trajectory`]: its pieces of constant jerk, unshaped or
//!   shaped, their [`Timing`], a [`Setpoint`] at any time) and sampled every `Te`, kept or
//!   computed [`OnDemand`].

mod config;
mod profile;
mod setpoints;
#[cfg(test)]
mod tests;

pub use config::{ModeShaper, Profile, TrajectoryConfig};
pub use profile::{OnDemand, Piece, Setpoint, Timing, Trajectory};
pub use setpoints::{SampledReference, Series, Setpoints, sample_times};
