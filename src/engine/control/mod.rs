//! Controllers: the PFC building block, the industrial P/PI cascade, the drives' filters
//! ([`filter`]: notch, low-pass and biquad sections on a speed loop's feedback and its current
//! set-point) and the strategies composed of them, each written once as a control law ([`law`]).
//!
//! Every controller reads the measured motor position (and a speed derived from it), the
//! planner's reference, and returns the current command for the next sample. None of them sees
//! the load. The configuration types (`*Tuning`) are stored in scenarios; a strategy's
//! [`strategy::Controller`] is its law built from them, whose running state is rebuilt for every
//! simulation.

pub mod filter;
pub mod industrial;
pub mod law;
pub mod pfc;
pub mod strategy;
