//! The physics, free of any controller: the two-mass axis and its exact integration, the
//! zero-order-hold discretisation both the plant and the PFC models use, the planned motion
//! profiles, the load's response under ideal motor tracking, and what disturbs the axis.

pub mod discrete;
pub mod disturbance;
pub mod eigen;
pub mod ideal;
pub mod plant;
pub mod shaper;
pub mod trajectory;
