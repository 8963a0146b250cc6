//! A control law, written once: a discrete linear controller plus its explicit nonlinear
//! elements. The simulation steps it ([`ControlLaw::step`]); the stability view reads its
//! matrices; nothing else restates a strategy's equations.
//!
//! A strategy writes its equations with a [`LawBuilder`] in a small linear algebra of
//! expressions ([`Expr`]) over the controller's states, the measured motor position `y` \[m], the
//! reference signals `w` read from the planner ([`ReferenceSignal`]), named intermediate signals
//! (a loop's output, a speed estimate) and the applied current. Its linear part is
//! `xc(n+1) = A·xc(n) + B·[y(n); w(n)]`, `u(n) = C·xc(n) + D·[y(n); w(n)]`, with `u` the current
//! command \[A]: the matrices are the equations with every signal substituted. It holds the
//! speed-from-position difference, the PFC models, the integrals and the planner feed-forward.
//! The nonlinear elements act only when the drive clips the command to `±current_limit_a`:
//! - the equations that read the applied current (a PFC model whose output is the current) see
//!   the clipped value, where the linear part sees `u`;
//! - each integral follows its anti-windup rule ([`Windup`]) and holds its value.
//!
//! The encoder rounding (before `y`) and the dry friction belong to the plant, not to the law.
//! `control::pfc` and `control::industrial` provide the blocks of the strategies. The simulation
//! evaluates the equations as written, signal by signal, rather than the expanded matrices: the
//! same law at a fraction of the cost.
//!
//! # Where it is
//! Its files, from the floor up; a file uses only the ones before it here:
//!
//! - `expr`: what the equations are written in: their variables, the reference signals among
//!   them ([`ReferenceSignal`]) and their linear combinations ([`Expr`]).
//! - `elements`: what a strategy declares beside them: the integrals' anti-windup rules
//!   ([`Windup`], [`Integrator`]) and the drive filters ([`LawFilters`]).
//! - `matrices`: the law's linear part `(A, B, C, D)`, over its states and its filters'.
//! - `compiled`: the [`ControlLaw`] itself, its equations compiled for the per-sample loop and
//!   its step ([`ControlLaw::step`], [`LawState`]).
//! - `planned`: the planner's part computed for a whole run beforehand (`Feedforward`) and the
//!   step compiled for the law's number of states (`Planned`, `ControlLaw::with_planned`).
//! - `builder`: the [`LawBuilder`] a strategy writes its law with, which turns the equations
//!   into the matrices and the compiled law.
//! - `c_module`: the law written as a C99 module ([`ControlLaw::c_module`], [`CModule`]).
//! - `c_benchmark`: the C program that times that module ([`ControlLaw::c_benchmark`]).

mod builder;
mod c_benchmark;
mod c_module;
mod compiled;
mod elements;
mod expr;
mod matrices;
mod planned;
#[cfg(test)]
mod tests;

pub use builder::LawBuilder;
pub use c_module::{CModule, CodegenOptions, Precision};
pub use compiled::{ControlLaw, LawState, MAX_LAW_STATES};
pub use elements::{Integrator, LawFilters, Windup};
pub use expr::{Expr, ReferenceSignal};
pub(crate) use planned::{Feedforward, Planned, WithPlanned};
