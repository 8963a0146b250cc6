//! The physics, free of any controller: the two-mass axis and its exact integration, the
//! zero-order-hold discretisation both the plant and the PFC models use, the planned motion
//! profiles, and the load's response under ideal motor tracking.

pub mod discrete;
pub mod ideal;
pub mod plant;
pub mod shaper;
pub mod trajectory;
