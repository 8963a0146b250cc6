//! Data in and out: measured drive-scope traces, the rigid model identified from one of them,
//! the frequency-response experiment (its excitation, its simulation on the workbench's plant,
//! the estimate from its record, the flexible two-mass model fitted to that estimate by the
//! least-squares solver beside it), the load mode's frequency and damping read from the ringing
//! of a load signal after a move, the tuned strategies in drive terms and as generated C controller code.

pub mod codegen;
pub mod excitation;
pub mod export;
pub mod flexible;
pub mod frf;
pub mod identify;
pub mod least_squares;
pub mod measured;
pub mod ringing;
