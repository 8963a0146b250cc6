//! A control law, written once: a discrete linear controller plus its explicit nonlinear
//! elements. The simulation steps it ([`ControlLaw::step`]); the stability view reads its
//! matrices; nothing else restates a strategy's equations.
//!
//! The linear part is `xc(n+1) = A·xc(n) + B·[y(n); w(n)]`, `u(n) = C·xc(n) + D·[y(n); w(n)]`,
//! with `y` the measured motor position [m], `w` the reference signals read from the planner
//! ([`ReferenceSignal`]) and `u` the current command [A]. It holds the speed-from-position
//! difference, the PFC models, the integrals and the planner feed-forward. The nonlinear elements
//! act only when the drive clips the command to `±current_limit_a`:
//! - the states that model the applied input (a PFC model whose output is the current) see the
//!   applied current: `xc(n+1) += E·(u_applied − u)`;
//! - each integral follows its anti-windup rule ([`Windup`]) and holds its value.
//!
//! The encoder rounding (before `y`) and the dry friction belong to the plant, not to the law.
//! Strategies write their equations with a [`LawBuilder`] in a small linear algebra of
//! expressions ([`Expr`]); `control::pfc` and `control::industrial` provide the blocks.

use std::ops::{Add, Mul, Sub};

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use crate::engine::model::trajectory::Setpoints;

/// One reference signal a controller reads at sample `n`, taken from the planner.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
pub enum ReferenceSignal {
    /// The set-point `c(n + ahead_samples)` [m] (held at its last value beyond the end).
    Position {
        /// How many samples ahead of `n` [samples].
        ahead_samples: usize,
    },
    /// The planner's speed at `n` [m/s].
    Velocity,
    /// The planner's acceleration at `n` [m/s²].
    Acceleration,
    /// The planner's jerk at `n` [m/s³].
    Jerk,
}

impl ReferenceSignal {
    /// The signal's value at sample `n` of the planner's `setpoints`.
    #[must_use]
    pub fn sample<S: Setpoints + ?Sized>(self, setpoints: &S, n: usize) -> f64 {
        match self {
            Self::Position { ahead_samples } => setpoints.position_m(n + ahead_samples),
            Self::Velocity => setpoints.velocity_m_per_s(n),
            Self::Acceleration => setpoints.acceleration_m_per_s2(n),
            Self::Jerk => setpoints.jerk_m_per_s3(n),
        }
    }

    /// A short human name, e.g. `c(n+17)`.
    #[must_use]
    pub fn label(self) -> String {
        match self {
            Self::Position { ahead_samples: 0 } => "c(n)".to_owned(),
            Self::Position { ahead_samples } => format!("c(n+{ahead_samples})"),
            Self::Velocity => "planner speed".to_owned(),
            Self::Acceleration => "planner acceleration".to_owned(),
            Self::Jerk => "planner jerk".to_owned(),
        }
    }
}

/// When an integral holds its value while the drive clips the current (anti-windup).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Windup {
    /// Conditional integration (the P/PI speed loop): it holds while the current is clipped and
    /// its increment has the sign of the unclipped command, i.e. would deepen the saturation.
    SameSignAsCommand,
    /// It holds whenever the current is clipped (the PFC integral actions).
    WhileClipped,
}

/// A state of the law that integrates, and its anti-windup rule.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct Integrator {
    /// The state's index.
    pub state: usize,
    /// When it holds.
    pub rule: Windup,
}

/// A variable of the law's equations.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Var {
    /// Controller state `i`.
    State(usize),
    /// The measured motor position `y(n)`.
    Measured,
    /// Reference signal `k`.
    Reference(usize),
}

/// A linear combination of the law's variables (states, the measurement, reference signals).
#[derive(Clone, Debug, Default)]
pub struct Expr(Vec<(Var, f64)>);

impl Expr {
    /// Zero.
    #[must_use]
    pub fn zero() -> Self {
        Self(Vec::new())
    }

    /// The measured motor position `y(n)` [m].
    #[must_use]
    pub fn measured() -> Self {
        Self(vec![(Var::Measured, 1.0)])
    }

    /// The state `index` now.
    #[must_use]
    pub fn state(index: usize) -> Self {
        Self(vec![(Var::State(index), 1.0)])
    }
}

impl Add for Expr {
    type Output = Self;
    fn add(mut self, other: Self) -> Self {
        self.0.extend(other.0);
        self
    }
}

impl Sub for Expr {
    type Output = Self;
    fn sub(self, other: Self) -> Self {
        self + other * -1.0
    }
}

impl Mul<f64> for Expr {
    type Output = Self;
    fn mul(mut self, k: f64) -> Self {
        for term in &mut self.0 {
            term.1 *= k;
        }
        self
    }
}

/// Collects the states, their updates, the reference signals and the nonlinear elements while
/// a law's equations are written.
#[derive(Debug)]
pub struct LawBuilder {
    te_s: f64,
    names: Vec<String>,
    initial: Vec<f64>,
    next: Vec<Expr>,
    saturation: Vec<f64>,
    references: Vec<ReferenceSignal>,
    integrators: Vec<Integrator>,
    previous_position: Vec<usize>,
}

impl LawBuilder {
    /// An empty law at sample time `te_s` [s].
    #[must_use]
    pub fn new(te_s: f64) -> Self {
        Self {
            te_s,
            names: Vec::new(),
            initial: Vec::new(),
            next: Vec::new(),
            saturation: Vec::new(),
            references: Vec::new(),
            integrators: Vec::new(),
            previous_position: Vec::new(),
        }
    }

    /// The sample time `Te` [s].
    #[must_use]
    pub fn sample_time_s(&self) -> f64 {
        self.te_s
    }

    /// A new state named `name` (with its unit) starting at `initial`; its update is zero until
    /// [`Self::set_next`].
    pub fn add_state(&mut self, name: impl Into<String>, initial: f64) -> usize {
        self.names.push(name.into());
        self.initial.push(initial);
        self.next.push(Expr::zero());
        self.saturation.push(0.0);
        self.names.len() - 1
    }

    /// The update `xc_state(n+1) = next`.
    pub fn set_next(&mut self, state: usize, next: Expr) {
        if let Some(slot) = self.next.get_mut(state) {
            *slot = next;
        }
    }

    /// Marks `state` as an integral with anti-windup `rule`.
    pub fn integrate(&mut self, state: usize, rule: Windup) {
        self.integrators.push(Integrator { state, rule });
    }

    /// Feeds the clipped part of the current into `state`: `xc(n+1) += gain·(u_applied − u)`,
    /// for a model that must see the applied input.
    pub fn feed_applied_current(&mut self, state: usize, gain: f64) {
        if let Some(slot) = self.saturation.get_mut(state) {
            *slot = gain;
        }
    }

    /// The planner's `signal` at sample `n`.
    pub fn reference(&mut self, signal: ReferenceSignal) -> Expr {
        let k = self
            .references
            .iter()
            .position(|&r| r == signal)
            .unwrap_or_else(|| {
                self.references.push(signal);
                self.references.len() - 1
            });
        Expr(vec![(Var::Reference(k), 1.0)])
    }

    /// The speed from the last two measured positions, `(y(n) − y(n−1))/Te` [m/s]; at the first
    /// sample `y(−1) = y(0)`, so it starts at 0.
    pub fn speed_estimate(&mut self) -> Expr {
        let previous = self.add_state("previous position [m]", 0.0);
        self.set_next(previous, Expr::measured());
        self.previous_position.push(previous);
        (Expr::measured() - Expr::state(previous)) * (1.0 / self.te_s)
    }

    /// The law with output `current` [A], clipped to `±current_limit_a`.
    #[must_use]
    pub fn finish(self, current: &Expr, current_limit_a: f64) -> ControlLaw {
        let n = self.names.len();
        let m = 1 + self.references.len();
        let mut a = DMatrix::zeros(n, n);
        let mut b = DMatrix::zeros(n, m);
        for (row, expr) in self.next.iter().enumerate() {
            for &(v, coef) in &expr.0 {
                match v {
                    Var::State(i) => a[(row, i)] += coef,
                    Var::Measured => b[(row, 0)] += coef,
                    Var::Reference(k) => b[(row, 1 + k)] += coef,
                }
            }
        }
        let mut c = DMatrix::zeros(1, n);
        let mut d = DMatrix::zeros(1, m);
        for &(v, coef) in &current.0 {
            match v {
                Var::State(i) => c[(0, i)] += coef,
                Var::Measured => d[(0, 0)] += coef,
                Var::Reference(k) => d[(0, 1 + k)] += coef,
            }
        }
        let compiled = Compiled::new(&a, &b, &c, &d, &self.saturation);
        ControlLaw {
            sample_time_s: self.te_s,
            a,
            b,
            c,
            d,
            applied_current_feed: DVector::from_vec(self.saturation),
            references: self.references,
            state_names: self.names,
            initial_state: DVector::from_vec(self.initial),
            previous_position_states: self.previous_position,
            integrators: self.integrators,
            current_limit_a,
            compiled,
        }
    }
}

/// A control law: the linear controller's matrices and its nonlinear elements.
#[derive(Clone, Debug, PartialEq)]
pub struct ControlLaw {
    /// Sample time `Te` [s].
    pub sample_time_s: f64,
    /// `A` (states × states).
    pub a: DMatrix<f64>,
    /// `B` (states × inputs): input 0 is the measured position `y` [m], inputs `1..` the
    /// [`ControlLaw::references`].
    pub b: DMatrix<f64>,
    /// `C` (1 × states), to the current command [A].
    pub c: DMatrix<f64>,
    /// `D` (1 × inputs).
    pub d: DMatrix<f64>,
    /// `E`: how the clipped part of the command `u_applied − u` enters each state.
    pub applied_current_feed: DVector<f64>,
    /// The reference signals `w`, in the order of the inputs `1..`.
    pub references: Vec<ReferenceSignal>,
    /// What each state is, with its unit.
    pub state_names: Vec<String>,
    /// The state at rest at the move's start (the previous-position states at 0 until
    /// [`ControlLaw::rest_state`] sets them).
    pub initial_state: DVector<f64>,
    /// The states that hold the previous measured position.
    pub previous_position_states: Vec<usize>,
    /// The integrals and their anti-windup rules.
    pub integrators: Vec<Integrator>,
    /// The drive's limit [A]: the command is clipped to `±current_limit_a`.
    pub current_limit_a: f64,
    compiled: Compiled,
}

/// The matrices row by row in flat arrays, for the per-sample loop.
#[derive(Clone, Debug, PartialEq)]
struct Compiled {
    states: usize,
    inputs: usize,
    a: Vec<f64>,
    b: Vec<f64>,
    c: Vec<f64>,
    d: Vec<f64>,
    e: Vec<f64>,
}

impl Compiled {
    fn new(
        a: &DMatrix<f64>,
        b: &DMatrix<f64>,
        c: &DMatrix<f64>,
        d: &DMatrix<f64>,
        e: &[f64],
    ) -> Self {
        let rows = |m: &DMatrix<f64>| m.transpose().as_slice().to_vec();
        Self {
            states: a.nrows(),
            inputs: b.ncols(),
            a: rows(a),
            b: rows(b),
            c: rows(c),
            d: rows(d),
            e: e.to_vec(),
        }
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// The running state of a law: its states and the buffers of one step.
#[derive(Clone, Debug, PartialEq)]
pub struct LawState {
    x: Vec<f64>,
    next: Vec<f64>,
    inputs: Vec<f64>,
}

impl LawState {
    /// The states `xc(n)`.
    #[must_use]
    pub fn states(&self) -> &[f64] {
        &self.x
    }
}

impl ControlLaw {
    /// Number of states.
    #[must_use]
    pub fn order(&self) -> usize {
        self.a.nrows()
    }

    /// How many samples of future set-points the law reads.
    #[must_use]
    pub fn horizon(&self) -> usize {
        self.references
            .iter()
            .map(|r| match r {
                ReferenceSignal::Position { ahead_samples } => *ahead_samples,
                _ => 0,
            })
            .max()
            .unwrap_or(0)
    }

    /// The state at rest with the first measured position `y0_m` [m] as the previous position.
    #[must_use]
    pub fn rest_state(&self, y0_m: f64) -> LawState {
        let mut x: Vec<f64> = self.initial_state.iter().copied().collect();
        for &i in &self.previous_position_states {
            if let Some(slot) = x.get_mut(i) {
                *slot = y0_m;
            }
        }
        LawState {
            next: vec![0.0; x.len()],
            x,
            inputs: vec![0.0; self.compiled.inputs],
        }
    }

    /// One sample: the applied (clipped) current for the measured position `measured_m` [m]
    /// and the planner's `reference` at sample `n` [A]; advances `state`.
    pub fn step<S: Setpoints + ?Sized>(
        &self,
        state: &mut LawState,
        measured_m: f64,
        reference: &S,
        n: usize,
    ) -> f64 {
        let k = &self.compiled;
        let LawState { x, next, inputs } = state;
        if let Some((y, w)) = inputs.split_first_mut() {
            *y = measured_m;
            for (slot, r) in w.iter_mut().zip(&self.references) {
                *slot = r.sample(reference, n);
            }
        }
        let command = dot(&k.c, x) + dot(&k.d, inputs);
        let applied = command.clamp(-self.current_limit_a, self.current_limit_a);
        let excess = applied - command;
        for (i, slot) in next.iter_mut().enumerate() {
            let a = &k.a[i * k.states..(i + 1) * k.states];
            let b = &k.b[i * k.inputs..(i + 1) * k.inputs];
            *slot = dot(a, x) + dot(b, inputs) + k.e[i] * excess;
        }
        if applied != command {
            for integrator in &self.integrators {
                let i = integrator.state;
                let holds = match integrator.rule {
                    Windup::WhileClipped => true,
                    Windup::SameSignAsCommand => (next[i] - x[i]).signum() == command.signum(),
                };
                if holds {
                    next[i] = x[i];
                }
            }
        }
        std::mem::swap(x, next);
        applied
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::model::trajectory::SampledReference;

    /// A law whose command is `10·(c(n) − y(n)) + I(n)`, clipped to ±1 A, with an integral
    /// `I(n+1) = I(n) + v(n)` of the planner's speed `v` under `rule`.
    fn integrating_law(rule: Windup) -> ControlLaw {
        let mut law = LawBuilder::new(1e-3);
        let c = law.reference(ReferenceSignal::Position { ahead_samples: 0 });
        let v = law.reference(ReferenceSignal::Velocity);
        let integral = law.add_state("integral", 0.0);
        law.set_next(integral, Expr::state(integral) + v);
        law.integrate(integral, rule);
        let u = (c - Expr::measured()) * 10.0 + Expr::state(integral);
        law.finish(&u, 1.0)
    }

    /// Set-point `c`, planner speed `v`.
    fn reference(c: f64, v: f64) -> SampledReference {
        SampledReference {
            position_m: vec![c; 2],
            velocity_m_per_s: vec![v; 2],
            acceleration_m_per_s2: vec![0.0; 2],
            jerk_m_per_s3: vec![0.0; 2],
        }
    }

    /// The integral after one step from rest with set-point `c` (measurement 0) and increment
    /// `v`, and the current applied.
    fn one_step(rule: Windup, c: f64, v: f64) -> (f64, f64) {
        let law = integrating_law(rule);
        let mut state = law.rest_state(0.0);
        let applied = law.step(&mut state, 0.0, &reference(c, v), 0);
        (state.states()[0], applied)
    }

    #[test]
    fn conditional_integration_holds_only_when_it_would_deepen_the_saturation() {
        assert_eq!(
            one_step(Windup::SameSignAsCommand, 1.0, 0.5),
            (0.0, 1.0),
            "command +10 clipped to +1, increment +0.5: held"
        );
        assert_eq!(
            one_step(Windup::SameSignAsCommand, 1.0, -0.5),
            (-0.5, 1.0),
            "clipped, but the increment unwinds it: integrates"
        );
        assert_eq!(
            one_step(Windup::SameSignAsCommand, -1.0, -0.5),
            (0.0, -1.0),
            "command −10 clipped to −1, increment −0.5: held"
        );
        assert_eq!(
            one_step(Windup::SameSignAsCommand, 0.01, 0.5),
            (0.5, 0.1),
            "not clipped: integrates"
        );
    }

    #[test]
    fn a_pfc_integral_holds_whenever_the_current_is_clipped() {
        assert_eq!(
            one_step(Windup::WhileClipped, 1.0, -0.5),
            (0.0, 1.0),
            "clipped: held, whatever the increment's sign"
        );
        assert_eq!(
            one_step(Windup::WhileClipped, 0.01, -0.5),
            (-0.5, 0.1),
            "not clipped: integrates"
        );
    }

    #[test]
    fn the_matrices_are_the_equations_written() {
        let mut law = LawBuilder::new(0.5);
        let w = law.reference(ReferenceSignal::Velocity);
        let speed = law.speed_estimate();
        let x = law.add_state("x", 3.0);
        law.set_next(x, Expr::state(x) * 0.5 + w.clone() * 2.0);
        let u = speed * 4.0 + Expr::state(x) - w;
        let law = law.finish(&u, 10.0);
        // States: previous position, x. Inputs: y, planner speed.
        assert_eq!(law.a, DMatrix::from_row_slice(2, 2, &[0.0, 0.0, 0.0, 0.5]));
        assert_eq!(law.b, DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 2.0]));
        assert_eq!(law.c, DMatrix::from_row_slice(1, 2, &[-8.0, 1.0]));
        assert_eq!(law.d, DMatrix::from_row_slice(1, 2, &[8.0, -1.0]));
        assert_eq!(
            law.rest_state(0.7).states(),
            &[0.7, 3.0],
            "previous position is y(0)"
        );
        assert_eq!(law.horizon(), 0, "no future set-point read");
    }
}
