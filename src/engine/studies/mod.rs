//! What an engineer asks of many runs: the paper's comparison and its cell-by-cell fidelity,
//! parameter sweeps, the jerk-time designer, robustness envelopes, auto-tuning and regression
//! checks of tuned sets.

pub mod autotune;
pub mod compare;
pub mod envelope;
pub mod fidelity;
pub mod jerk;
pub mod regression;
pub mod suppression;
pub mod sweep;
