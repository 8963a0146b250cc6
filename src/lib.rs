//! PFC Workbench: a tuning workbench for Predictive Functional Control of flexible linear axes.
//!
//! One engine, three front ends. [`engine`] holds the physics and everything computed from it:
//! the two-mass axis, the motion profiles, the controllers, the simulation, the metrics and the
//! paper's comparison; it has no GUI dependency. The command line ([`cli`]) and the desktop window
//! (`gui`, behind the default `gui` feature) only edit a [`engine::scenario::Scenario`], call the
//! engine and show its result.
//!
//! | module | what it is |
//! |---|---|
//! | [`engine::plant`] | the flexible axis, exact integration, dry friction |
//! | [`engine::trajectory`] | bang-bang acceleration and jerk profiles, steps |
//! | [`engine::control`] | PFC, the industrial P/PI cascade, the four strategies |
//! | [`engine::sim`] | one run: scenario in, traces out |
//! | [`engine::metrics`] | cycle time, overshoot, vibration, current |
//! | [`engine::compare`] | the paper's Tables 1 and 2 |
//! | [`engine::scenario`] | the stored scenario, its checks and files |
//! | [`engine::presets`] | the built-in presets |

pub mod cli;
pub mod engine;
#[cfg(feature = "gui")]
pub mod gui;
pub mod report;
