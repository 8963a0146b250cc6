//! Identification: what the axis is, read from records of it. Measured drive-scope traces, the
//! rigid model fitted to one move, the frequency-response experiment (its excitation, its
//! simulation on the workbench's plant, the estimate from its record, the flexible two-mass model
//! fitted to that estimate by the least-squares solver beside it), and the load mode's frequency
//! and damping read from the ringing of a load signal after a move. It writes nothing for a
//! drive: that is [`export`](super::export).

pub mod chain;
pub mod excitation;
pub mod flexible;
pub mod frf;
pub mod least_squares;
pub mod measured;
pub mod rigid;
pub mod ringing;
