//! Controllers: the PFC building block, the industrial P/PI cascade and the four strategies.
//!
//! Every controller reads the measured motor position (and a speed derived from it), the
//! planner's reference, and returns the current command for the next sample. None of them sees
//! the load. The configuration types (`*Tuning`) are stored in scenarios; the running types hold
//! integrators and model states and are rebuilt for every simulation.

pub mod industrial;
pub mod pfc;
pub mod strategy;
