//! The simulation engine: no GUI dependency, driven alike by the GUI, the command line and the tests.

pub mod autotune;
pub mod compare;
pub mod control;
pub mod discrete;
pub mod envelope;
pub mod error;
pub mod expect;
pub mod export;
pub mod ideal;
pub mod identify;
pub mod jerk;
pub mod linear;
pub mod measured;
pub mod metrics;
pub mod plant;
pub mod presets;
pub mod scenario;
pub mod sim;
pub mod sweep;
pub mod trajectory;
