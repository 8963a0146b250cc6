//! Identification: what the axis is, read from records of it. It writes nothing for a drive:
//! that is [`export`](super::export).
//!
//! - [`measured`]: measured drive-scope traces, their columns mapped and their units.
//! - [`rigid`]: the rigid model fitted to one move by least squares.
//! - [`excitation`]: the frequency-response experiment's excitation (chirp, multisine, PRBS) and
//!   its simulation on the workbench's plant under a stabilising loop.
//! - [`frf`]: the frequency response and its coherence estimated from the experiment's record.
//! - [`flexible`]: the flexible models fitted to that estimate (the two-mass model and the chain
//!   of masses with more modes, [`flexible::chain`]) and the order the record asks for.
//! - [`ringing`]: the load mode's frequency and damping read from the ringing of a load signal
//!   after a move.
//! - [`least_squares`]: the Levenberg–Marquardt solver the fits share.

pub mod excitation;
pub mod flexible;
pub mod frf;
pub mod least_squares;
pub mod measured;
pub mod rigid;
pub mod ringing;
