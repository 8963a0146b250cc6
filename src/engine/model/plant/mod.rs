//! The flexible axis of the paper's section 2: a two-mass-spring-damper driven by a motor force,
//! with up to three further masses in a chain behind the load (up to four modes).
//!
//! The motor-side mass `m1` carries the force `kf·i`, viscous friction `fv·v1` and Coulomb friction
//! `fc`; the load `m2` hangs on a spring `k` with damper `c`, and each further mass of the
//! [`PlantConfig::chain`] on its own spring and damper from the mass before it. One mass is the end
//! effector, whose position the run reports as the load's (by default the last). The linear part is integrated exactly
//! between samples (zero-order hold of the current, see [`crate::engine::model::discrete`]); Coulomb
//! friction is handled as a hybrid system, slipping or stuck, with the instants where the motor
//! stops or breaks away located by bisection of the exact solution, so that a stopped axis really
//! sticks; a sample whose bisection absolute positions cannot resolve (a motor creeping at the
//! friction threshold far from the origin) is bisected relative to where the motor stood. This
//! module knows nothing of controllers: it is driven by an applied current.
//!
//! # Where it is
//! Its files, from the floor up; a file uses only the ones before it here:
//!
//! - `structure`: the masses and springs as matrices ([`MAX_MASSES`] at most), their [`Mode`]s
//!   and the layout of the state ([`STATES`], [`X1`], ...).
//! - `config`: the axis as a scenario stores it ([`PlantConfig`], [`ChainMass`]) and what is
//!   read from it (its [`PlantFigures`], its modes, the names of its states).
//! - `propagators`: the exact zero-order-hold propagators of each mode at every bisection level,
//!   sized for the axis.
//! - `step`: the checked, discretised [`Plant`], its [`PlantState`] and its step, the dry
//!   friction's events bisected.

mod config;
mod propagators;
mod step;
mod structure;

pub use config::{ChainMass, PlantConfig, PlantFigures};
pub use step::{Plant, PlantState};
pub use structure::{CURRENT, MAX_CHAIN, MAX_MASSES, Mode, STATES, V1, V2, X1, X2};
pub(crate) use structure::{Structure, clamped_matrix};
