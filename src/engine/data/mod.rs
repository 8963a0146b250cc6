//! Data in and out: measured drive-scope traces, the rigid model identified from one of them,
//! and the tuned strategies in drive terms.

pub mod export;
pub mod identify;
pub mod measured;
