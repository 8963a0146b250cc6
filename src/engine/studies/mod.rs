//! What an engineer asks of many runs: the paper's comparison and its cell-by-cell fidelity,
//! parameter sweeps, the jerk-time designer, the vibration-suppression designer (the jerk time
//! beside the input shapers), robustness envelopes, auto-tuning and the co-design of the move,
//! and regression checks of tuned sets.

pub mod autotune;
pub mod compare;
pub mod envelope;
pub mod fidelity;
pub mod jerk;
pub mod map;
pub mod regression;
pub mod suppression;
pub mod sweep;
