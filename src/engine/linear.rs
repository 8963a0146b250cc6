//! The strategies as linear systems: equivalent discrete controllers, the loop against the
//! flexible axis, its frequency response, stability margins and closed-loop poles.
//!
//! Without constraints (no current limit, no dry friction, no encoder rounding) every strategy is
//! a linear, time-invariant discrete controller. [`LinearController`] derives it from the PFC gains
//! and the P/PI tuning, state for state as [`crate::engine::control::strategy::Controller`] runs it
//! (the speed-from-position difference, the PFC models, the integrals):
//! `xc(n+1) = Ac xc + Bc [y(n); w(n)]`, `u(n) = Cc xc + Dc [y(n); w(n)]`, with `y` the measured
//! motor position, `w` the reference signals the controller reads ([`ReferenceSignal`]) and `u`
//! the current. Its first input column is the feedback `K(z) = u/y`, the others the
//! feed-forward. Integral actions are linear too and are kept (their anti-windup acts only on a
//! clipped current).
//!
//! Against the flexible two-mass plant ([`plant_model`], zero-order hold from current to motor
//! position, `fc = 0`), the loop broken at the plant input is `L(z) = −K(z)·P(z)`.
//! [`analyse`] returns its Bode data on a logarithmic grid up to Nyquist, the gain and phase
//! margins with their crossover frequencies, the sensitivity peak `Ms = max |1/(1+L)|`, and the
//! stability verdict from the eigenvalues of the closed-loop state matrix.
//!
//! This module is not the simulation: limits, friction and quantisation are ignored here, and the
//! time-domain truth stays [`crate::engine::sim`]. The tests prove that, with those inactive, the
//! two agree to rounding.

use std::f64::consts::{PI, TAU};
use std::ops::{Add, Mul, Sub};

use nalgebra::linalg::Schur;
use nalgebra::linalg::balancing::balance_parlett_reinsch;
use nalgebra::{Complex, DMatrix, DVector};
use serde::Serialize;

use super::control::pfc::{PfcDesign, SetpointHandling};
use super::control::strategy::{Controller, Strategy};
use super::error::ScenarioError;
use super::plant::{CURRENT, Plant, PlantConfig, STATES, X1, X2};
use super::scenario::CheckedScenario;
use super::trajectory::{SampledReference, Trajectory};

/// Coefficients at most this small relative to the terms beside them count as structural zeros
/// when dead states are removed ([`LinearController::minimal`]).
const STRUCTURAL_ZERO: f64 = 1e-12;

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
    /// The signal's value at sample `n` of `reference`, as the controllers read it (0 where the
    /// planner has no sample, the last position beyond the end).
    #[must_use]
    pub fn sample(self, reference: &SampledReference, n: usize) -> f64 {
        match self {
            Self::Position { ahead_samples } => reference
                .position_m
                .get(n + ahead_samples)
                .or(reference.position_m.last())
                .copied()
                .unwrap_or(0.0),
            Self::Velocity => reference.velocity_m_per_s.get(n).copied().unwrap_or(0.0),
            Self::Acceleration => reference
                .acceleration_m_per_s2
                .get(n)
                .copied()
                .unwrap_or(0.0),
            Self::Jerk => reference.jerk_m_per_s3.get(n).copied().unwrap_or(0.0),
        }
    }

    /// The signal's complex amplitude per unit of a sinusoidal set-point `c(t) = e^{jωt}` at
    /// `frequency_hz`, sampled every `te_s`: `z^ahead` for a future set-point, `(jω)^m` for the
    /// m-th derivative.
    #[must_use]
    pub fn per_setpoint(self, frequency_hz: f64, te_s: f64) -> Complex<f64> {
        let jw = Complex::new(0.0, TAU * frequency_hz);
        match self {
            Self::Position { ahead_samples } => {
                let z = unit_circle_point(frequency_hz, te_s);
                z.powi(i32::try_from(ahead_samples).unwrap_or(i32::MAX))
            }
            Self::Velocity => jw,
            Self::Acceleration => jw * jw,
            Self::Jerk => jw * jw * jw,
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

/// `z = e^{j·2π·f·Te}`, exactly `−1` at Nyquist so that responses there are exactly real.
#[must_use]
pub fn unit_circle_point(frequency_hz: f64, te_s: f64) -> Complex<f64> {
    let theta = TAU * frequency_hz * te_s;
    if (theta - PI).abs() <= 1e-12 * PI {
        Complex::new(-1.0, 0.0)
    } else {
        Complex::from_polar(1.0, theta)
    }
}

/// A discrete linear system `x(n+1) = A x + B u`, `y = C x + D u`.
#[derive(Clone, Debug, PartialEq)]
pub struct DiscreteSystem {
    /// State matrix `A` (order × order).
    pub a: DMatrix<f64>,
    /// Input matrix `B` (order × inputs).
    pub b: DMatrix<f64>,
    /// Output matrix `C` (outputs × order).
    pub c: DMatrix<f64>,
    /// Feed-through `D` (outputs × inputs).
    pub d: DMatrix<f64>,
    /// Sample time `Te` [s].
    pub sample_time_s: f64,
}

impl DiscreteSystem {
    /// Number of states.
    #[must_use]
    pub fn order(&self) -> usize {
        self.a.nrows()
    }

    /// Number of inputs.
    #[must_use]
    pub fn inputs(&self) -> usize {
        self.b.ncols()
    }

    /// Number of outputs.
    #[must_use]
    pub fn outputs(&self) -> usize {
        self.c.nrows()
    }

    /// The subsystem from the inputs `columns` to every output.
    #[must_use]
    pub fn with_inputs(&self, columns: std::ops::Range<usize>) -> Self {
        let cols: Vec<usize> = columns.collect();
        Self {
            a: self.a.clone(),
            b: self.b.select_columns(cols.iter()),
            c: self.c.clone(),
            d: self.d.select_columns(cols.iter()),
            sample_time_s: self.sample_time_s,
        }
    }

    /// The transfer matrix `C (zI − A)⁻¹ B + D` at the complex point `z`; `None` when `z` is an
    /// eigenvalue of `A`.
    #[must_use]
    pub fn response_at(&self, z: Complex<f64>) -> Option<DMatrix<Complex<f64>>> {
        let d = self.d.map(|v| Complex::new(v, 0.0));
        if self.order() == 0 {
            return Some(d);
        }
        let n = self.order();
        let resolvent = DMatrix::<Complex<f64>>::from_fn(n, n, |r, c| {
            let diagonal = if r == c { z } else { Complex::new(0.0, 0.0) };
            diagonal - self.a[(r, c)]
        });
        let x = resolvent
            .lu()
            .solve(&self.b.map(|v| Complex::new(v, 0.0)))?;
        let response = self.c.map(|v| Complex::new(v, 0.0)) * x + d;
        response.iter().all(|v| v.is_finite()).then_some(response)
    }

    /// The frequency response at `frequency_hz` (`z = e^{jωTe}`); `None` at a pole on the unit
    /// circle.
    #[must_use]
    pub fn frequency_response(&self, frequency_hz: f64) -> Option<DMatrix<Complex<f64>>> {
        self.response_at(unit_circle_point(frequency_hz, self.sample_time_s))
    }

    /// The scalar response from input `input` to output `output` at `z`.
    #[must_use]
    pub fn scalar_response_at(
        &self,
        z: Complex<f64>,
        input: usize,
        output: usize,
    ) -> Option<Complex<f64>> {
        self.with_inputs(input..input + 1)
            .response_at(z)
            .and_then(|m| m.get((output, 0)).copied())
    }

    /// The eigenvalues of `A` (the poles of the realisation), from a balanced real Schur form.
    ///
    /// # Errors
    /// [`ScenarioError::Inconsistent`] if the Schur iteration does not converge.
    pub fn poles(&self) -> Result<Vec<Complex<f64>>, ScenarioError> {
        eigenvalues(&self.a)
    }

    /// The rational transfer function from input `input` to output `output`, in powers of `z`.
    ///
    /// # Errors
    /// As [`DiscreteSystem::poles`]; [`ScenarioError::Inconsistent`] for an input or output that
    /// does not exist.
    pub fn transfer_function(
        &self,
        input: usize,
        output: usize,
    ) -> Result<TransferFunction, ScenarioError> {
        if input >= self.inputs() || output >= self.outputs() {
            return Err(inconsistent(
                "linear",
                format!(
                    "no path from input {input} to output {output} in a system with {} inputs and {} outputs",
                    self.inputs(),
                    self.outputs()
                ),
            ));
        }
        let b = self.b.column(input).into_owned();
        let c = self.c.row(output).into_owned();
        let d = self.d[(output, input)];
        let denominator = characteristic_polynomial(&self.a)?;
        let mut numerator: Vec<f64> = denominator.iter().map(|p| d * p).collect();
        let bc = &b * &c;
        let bc_size = bc.amax();
        if bc_size > 0.0 {
            // det(zI − A + κ b c) − det(zI − A) = κ · c adj(zI − A) b (rank-one update): with κ
            // chosen so that κ b c is as large as A, the difference loses no digits.
            let kappa = self.a.amax().max(1.0) / bc_size;
            let perturbed = characteristic_polynomial(&(&self.a - bc * kappa))?;
            for ((n, p), q) in numerator.iter_mut().zip(&perturbed).zip(&denominator) {
                *n += (p - q) / kappa;
            }
        }
        Ok(TransferFunction {
            numerator,
            denominator,
        })
    }
}

/// A rational transfer function `N(z)/D(z)`, coefficients in descending powers of `z`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TransferFunction {
    /// `N(z)`, same length as the denominator (leading coefficients may be zero).
    pub numerator: Vec<f64>,
    /// `D(z)`, monic: the characteristic polynomial of the realisation.
    pub denominator: Vec<f64>,
}

impl TransferFunction {
    /// `N(z)/D(z)` at `z`.
    #[must_use]
    pub fn evaluate(&self, z: Complex<f64>) -> Complex<f64> {
        let horner = |p: &[f64]| {
            p.iter()
                .fold(Complex::new(0.0, 0.0), |acc, &coef| acc * z + coef)
        };
        horner(&self.numerator) / horner(&self.denominator)
    }
}

/// A strategy as a linear controller: inputs `[y(n); w(n)]`, output the current `u(n)` [A].
#[derive(Clone, Debug, PartialEq)]
pub struct LinearController {
    /// The strategy it stands for.
    pub strategy: Strategy,
    /// The realisation: input 0 is the measured motor position `y` [m], inputs `1..` are
    /// [`LinearController::references`]; the output is the current [A].
    pub system: DiscreteSystem,
    /// The reference signals `w`, in the order of the inputs `1..`.
    pub references: Vec<ReferenceSignal>,
    /// What each state is, e.g. `previous position [m]`.
    pub state_names: Vec<String>,
    /// The state at rest at the trajectory's start, as the engine's controller starts.
    pub initial_state: DVector<f64>,
}

impl LinearController {
    /// Derives the controller of `strategy` from the scenario's tuning, with every limit
    /// inactive. The realisation keeps every state the engine's controller runs (see
    /// [`LinearController::minimal`] for the loop analysis).
    ///
    /// # Errors
    /// A PFC tuning that cannot be designed, naming its field.
    pub fn new(scenario: &CheckedScenario, strategy: Strategy) -> Result<Self, ScenarioError> {
        let s = scenario.get();
        let te = s.simulation.sample_time_s;
        let start = s.trajectory.start_m;
        let controller = Controller::new(strategy, &s.tuning, &s.model, &s.plant, te, start)?;
        let designs = controller.designs();
        let missing = |which: &str| {
            inconsistent(
                &format!("tuning.{}", strategy.key()),
                format!("the strategy has no {which} PFC design"),
            )
        };
        let mut b = Builder::new(te);
        let y = Expr::var(Var::Measured);
        let u = match strategy {
            Strategy::Industrial => {
                let t = &s.tuning.industrial;
                let speed = b.speed_estimate(start);
                let x_ref = b.reference(ReferenceSignal::Position { ahead_samples: 0 });
                let mut v_ref = (x_ref - y) * t.kp_per_s;
                if t.velocity_feedforward {
                    v_ref = v_ref + b.reference(ReferenceSignal::Velocity);
                }
                let error = v_ref - speed;
                let integral = b.add_state("speed PI integral [m/s]", 0.0);
                let integral_now = Expr::var(Var::State(integral));
                b.set_next(
                    integral,
                    integral_now.clone() + error.clone() * (te / t.integral_time_s),
                );
                let mut u = (error + integral_now) * t.kv_a_per_m_per_s;
                if t.acceleration_feedforward {
                    let kf = s.plant.force_constant_n_per_a;
                    let a_ref = b.reference(ReferenceSignal::Acceleration);
                    let v_traj = b.reference(ReferenceSignal::Velocity);
                    u = u
                        + a_ref * (s.model.mass_kg / kf)
                        + v_traj * (s.model.viscous_friction_n_s_per_m / kf);
                }
                u
            }
            Strategy::Pfc => {
                let design = designs.inner.as_ref().ok_or_else(|| missing("global"))?;
                let c_now = b.reference(ReferenceSignal::Position { ahead_samples: 0 });
                b.pfc(design, "PFC", &c_now, true, &y, start)
            }
            Strategy::CompositePfc => {
                let design = designs.inner.as_ref().ok_or_else(|| missing("speed"))?;
                let t = &s.tuning.composite;
                let speed = b.speed_estimate(start);
                let x_ref = b.reference(ReferenceSignal::Position { ahead_samples: 0 });
                let mut v_ref = (x_ref - y) * t.kp_per_s;
                if t.velocity_feedforward {
                    v_ref = v_ref + b.reference(ReferenceSignal::Velocity);
                }
                b.pfc(design, "speed PFC", &v_ref, false, &speed, 0.0)
            }
            Strategy::CascadedPfc => {
                let inner = designs.inner.as_ref().ok_or_else(|| missing("speed"))?;
                let outer = designs.outer.as_ref().ok_or_else(|| missing("position"))?;
                let speed = b.speed_estimate(start);
                let c_now = b.reference(ReferenceSignal::Position { ahead_samples: 0 });
                let v_ref = b.pfc(outer, "position PFC", &c_now, true, &y, start);
                b.pfc(inner, "speed PFC", &v_ref, false, &speed, 0.0)
            }
        };
        Ok(b.finish(strategy, &u))
    }

    /// The number of reference signals.
    #[must_use]
    pub fn reference_count(&self) -> usize {
        self.references.len()
    }

    /// The reference inputs `w(n)` read from the planner's samples.
    #[must_use]
    pub fn reference_inputs(&self, reference: &SampledReference, n: usize) -> DVector<f64> {
        DVector::from_iterator(
            self.references.len(),
            self.references.iter().map(|r| r.sample(reference, n)),
        )
    }

    /// The feedback part `K(z) = u/y` (reference inputs at zero): one input [m], one output [A].
    #[must_use]
    pub fn feedback(&self) -> DiscreteSystem {
        self.system.with_inputs(0..1)
    }

    /// The feed-forward part: from the reference inputs `w` to the current.
    #[must_use]
    pub fn feedforward(&self) -> DiscreteSystem {
        self.system.with_inputs(1..self.system.inputs())
    }

    /// The feedback transfer function `K(z) = u/y` in powers of `z`, from the minimal realisation.
    ///
    /// # Errors
    /// As [`DiscreteSystem::poles`].
    pub fn feedback_transfer_function(&self) -> Result<TransferFunction, ScenarioError> {
        self.minimal().system.transfer_function(0, 0)
    }

    /// The feed-forward transfer functions `u/w_k`, one per reference signal, in the order of
    /// [`LinearController::references`], from the minimal realisation.
    ///
    /// # Errors
    /// As [`DiscreteSystem::poles`].
    pub fn feedforward_transfer_functions(&self) -> Result<Vec<TransferFunction>, ScenarioError> {
        let minimal = self.minimal();
        (1..minimal.system.inputs())
            .map(|k| minimal.system.transfer_function(k, 0))
            .collect()
    }

    /// The current per unit sinusoidal set-point at `frequency_hz` through the feed-forward
    /// alone, `Σ_k (u/w_k)(z)·w_k/c` with [`ReferenceSignal::per_setpoint`]; `None` at a
    /// controller pole on the unit circle.
    #[must_use]
    pub fn setpoint_feedforward_response(&self, frequency_hz: f64) -> Option<Complex<f64>> {
        let te = self.system.sample_time_s;
        let response = self.feedforward().frequency_response(frequency_hz)?;
        Some(
            self.references
                .iter()
                .enumerate()
                .map(|(k, r)| response[(0, k)] * r.per_setpoint(frequency_hz, te))
                .sum(),
        )
    }

    /// The same controller without its dead states: states that nothing drives (an integral of
    /// zero gain) and states that reach neither the output nor another state (the position of an
    /// integrating PFC model, whose gain `vx₀` is zero). Inputs, outputs and responses are
    /// unchanged; the closed loop of this realisation has no spurious poles on the unit circle.
    #[must_use]
    pub fn minimal(&self) -> Self {
        let mut keep: Vec<usize> = (0..self.system.order()).collect();
        loop {
            let sub = self.restricted(&keep);
            let dead = (0..keep.len()).find(|&j| sub.is_undriven(j) || sub.is_unseen(j));
            match dead {
                Some(j) => {
                    keep.remove(j);
                }
                None => return sub.into_controller(self),
            }
        }
    }

    fn restricted(&self, keep: &[usize]) -> Restricted {
        let s = &self.system;
        Restricted {
            a: s.a.select_rows(keep.iter()).select_columns(keep.iter()),
            b: s.b.select_rows(keep.iter()),
            c: s.c.select_columns(keep.iter()),
            d: s.d.clone(),
            names: keep.iter().map(|&i| self.state_names[i].clone()).collect(),
            initial: DVector::from_iterator(
                keep.len(),
                keep.iter().map(|&i| self.initial_state[i]),
            ),
        }
    }
}

/// A realisation restricted to some states, while dead states are searched.
struct Restricted {
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    c: DMatrix<f64>,
    d: DMatrix<f64>,
    names: Vec<String>,
    initial: DVector<f64>,
}

impl Restricted {
    /// Nothing but itself drives state `j`: its row of `[A B]` is zero off the diagonal.
    fn is_undriven(&self, j: usize) -> bool {
        let a_cols = self.a.ncols();
        (0..a_cols + self.b.ncols()).all(|k| {
            if k == j {
                return true;
            }
            let (entry, column_size) = if k < a_cols {
                (
                    self.a[(j, k)],
                    self.a.column(k).amax().max(self.c.column(k).amax()),
                )
            } else {
                let i = k - a_cols;
                (
                    self.b[(j, i)],
                    self.b.column(i).amax().max(self.d.column(i).amax()),
                )
            };
            entry.abs() <= STRUCTURAL_ZERO * column_size
        })
    }

    /// State `j` reaches nothing but itself: its column of `[A; C]` is zero off the diagonal.
    fn is_unseen(&self, j: usize) -> bool {
        let rows = self.a.nrows();
        (0..rows + self.c.nrows()).all(|k| {
            if k == j {
                return true;
            }
            let (entry, row_size) = if k < rows {
                (
                    self.a[(k, j)],
                    self.a.row(k).amax().max(self.b.row(k).amax()),
                )
            } else {
                let i = k - rows;
                (
                    self.c[(i, j)],
                    self.c.row(i).amax().max(self.d.row(i).amax()),
                )
            };
            entry.abs() <= STRUCTURAL_ZERO * row_size
        })
    }

    fn into_controller(self, full: &LinearController) -> LinearController {
        LinearController {
            strategy: full.strategy,
            system: DiscreteSystem {
                a: self.a,
                b: self.b,
                c: self.c,
                d: self.d,
                sample_time_s: full.system.sample_time_s,
            },
            references: full.references.clone(),
            state_names: self.names,
            initial_state: self.initial,
        }
    }
}

/// A variable of the controller's equations.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Var {
    /// Controller state `i`.
    State(usize),
    /// The measured motor position `y(n)`.
    Measured,
    /// Reference signal `k`.
    Reference(usize),
}

/// A linear combination of variables.
#[derive(Clone, Debug, Default)]
struct Expr(Vec<(Var, f64)>);

impl Expr {
    fn var(v: Var) -> Self {
        Self(vec![(v, 1.0)])
    }

    fn zero() -> Self {
        Self(Vec::new())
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

/// Collects states, their updates and the reference signals while a strategy is written out.
struct Builder {
    te_s: f64,
    names: Vec<String>,
    initial: Vec<f64>,
    next: Vec<Expr>,
    references: Vec<ReferenceSignal>,
}

impl Builder {
    fn new(te_s: f64) -> Self {
        Self {
            te_s,
            names: Vec::new(),
            initial: Vec::new(),
            next: Vec::new(),
            references: Vec::new(),
        }
    }

    fn add_state(&mut self, name: impl Into<String>, initial: f64) -> usize {
        self.names.push(name.into());
        self.initial.push(initial);
        self.next.push(Expr::zero());
        self.names.len() - 1
    }

    fn set_next(&mut self, state: usize, next: Expr) {
        if let Some(slot) = self.next.get_mut(state) {
            *slot = next;
        }
    }

    fn reference(&mut self, signal: ReferenceSignal) -> Expr {
        let k = self
            .references
            .iter()
            .position(|&r| r == signal)
            .unwrap_or_else(|| {
                self.references.push(signal);
                self.references.len() - 1
            });
        Expr::var(Var::Reference(k))
    }

    /// The speed from the last two positions, `(y(n) − y(n−1))/Te`, with `y(−1) = y(0)`.
    fn speed_estimate(&mut self, start_m: f64) -> Expr {
        let previous = self.add_state("previous position [m]", start_m);
        self.set_next(previous, Expr::var(Var::Measured));
        (Expr::var(Var::Measured) - Expr::var(Var::State(previous))) * (1.0 / self.te_s)
    }

    /// A PFC loop (eq. 12 with the engine's sign convention, plus its integral) tracking
    /// `setpoint` with the process output `process`; `future` adds the set-point increments (or
    /// polynomial terms) read from the planner. Returns its output.
    fn pfc(
        &mut self,
        d: &PfcDesign,
        label: &str,
        setpoint: &Expr,
        future: bool,
        process: &Expr,
        initial_output: f64,
    ) -> Expr {
        let model: Vec<usize> = (0..d.order)
            .map(|r| {
                let initial = if r == 0 { initial_output } else { 0.0 };
                self.add_state(format!("{label} model state {r}"), initial)
            })
            .collect();
        let integral =
            (d.integral_gain > 0.0).then(|| self.add_state(format!("{label} integral"), 0.0));
        let integral_now = integral.map_or_else(Expr::zero, |i| Expr::var(Var::State(i)));
        let mut future_term = Expr::zero();
        if future {
            match d.setpoint {
                SetpointHandling::Exact => {
                    for (&h, &vj) in d.points.iter().zip(&d.v) {
                        let ahead = self.reference(ReferenceSignal::Position {
                            ahead_samples: h as usize,
                        });
                        future_term = future_term + (ahead - setpoint.clone()) * vj;
                    }
                }
                SetpointHandling::Polynomial(degree) => {
                    let te = d.te_s;
                    let signals = [
                        (ReferenceSignal::Velocity, te),
                        (ReferenceSignal::Acceleration, te * te / 2.0),
                        (ReferenceSignal::Jerk, te * te * te / 6.0),
                    ];
                    for (m, (signal, scale)) in
                        signals.iter().enumerate().take(usize::from(degree).min(3))
                    {
                        future_term = future_term + self.reference(*signal) * (d.km[m] * scale);
                    }
                }
            }
        }
        let mut vx_term = Expr::zero();
        for (r, &i) in model.iter().enumerate() {
            vx_term = vx_term + Expr::var(Var::State(i)) * d.vx[r];
        }
        let error = setpoint.clone() - process.clone();
        let u = error.clone() * d.k0 + future_term - vx_term + integral_now.clone();
        for (r, &i) in model.iter().enumerate() {
            let mut next = (u.clone() - integral_now.clone()) * d.g[r];
            for (c, &j) in model.iter().enumerate() {
                next = next + Expr::var(Var::State(j)) * d.f[(r, c)];
            }
            self.set_next(i, next);
        }
        if let Some(i) = integral {
            self.set_next(i, integral_now + error * (d.integral_gain * d.te_s));
        }
        u
    }

    fn finish(self, strategy: Strategy, output: &Expr) -> LinearController {
        let n = self.names.len();
        let m = 1 + self.references.len();
        let column = |v: Var| match v {
            Var::State(i) => (true, i),
            Var::Measured => (false, 0),
            Var::Reference(k) => (false, 1 + k),
        };
        let mut a = DMatrix::zeros(n, n);
        let mut b = DMatrix::zeros(n, m);
        for (row, expr) in self.next.iter().enumerate() {
            for &(v, coef) in &expr.0 {
                match column(v) {
                    (true, i) => a[(row, i)] += coef,
                    (false, k) => b[(row, k)] += coef,
                }
            }
        }
        let mut c = DMatrix::zeros(1, n);
        let mut d = DMatrix::zeros(1, m);
        for &(v, coef) in &output.0 {
            match column(v) {
                (true, i) => c[(0, i)] += coef,
                (false, k) => d[(0, k)] += coef,
            }
        }
        LinearController {
            strategy,
            system: DiscreteSystem {
                a,
                b,
                c,
                d,
                sample_time_s: self.te_s,
            },
            references: self.references,
            state_names: self.names,
            initial_state: DVector::from_vec(self.initial),
        }
    }
}

/// The flexible two-mass axis without dry friction, discretised by zero-order hold: input the
/// commanded current [A], output the motor position `x1` [m]; states `[x1, v1, x2, v2]`, and the
/// actual current `i` as a fifth when the current loop has a bandwidth. The same equations as
/// [`crate::engine::plant::Plant`] in its slipping mode.
#[must_use]
pub fn plant_model(config: &PlantConfig, sample_time_s: f64) -> DiscreteSystem {
    let n = if config.current_loop_bandwidth_hz.is_some() {
        STATES
    } else {
        CURRENT
    };
    // Without a current loop the current state is decoupled (its row and column of the
    // continuous matrix are zero), so the leading block is the exact four-state propagator.
    let (f, g) = Plant::new(config, sample_time_s).slip_propagator();
    let mut out = DMatrix::zeros(1, n);
    out[(0, X1)] = 1.0;
    DiscreteSystem {
        a: f.view((0, 0), (n, n)).into_owned(),
        b: g.view((0, 0), (n, 1)).into_owned(),
        c: out,
        d: DMatrix::zeros(1, 1),
        sample_time_s,
    }
}

/// The state of [`plant_model`] at rest with motor and load at `position_m`.
#[must_use]
pub fn plant_rest_state(plant: &DiscreteSystem, position_m: f64) -> DVector<f64> {
    let mut x = DVector::zeros(plant.order());
    x[X1] = position_m;
    x[X2] = position_m;
    x
}

/// The loop closed around a plant: input the reference signals `w`, outputs the motor position
/// [m] (0) and the current [A] (1); states the plant's, then the controller's.
#[derive(Clone, Debug, PartialEq)]
pub struct ClosedLoop {
    /// The closed-loop realisation.
    pub system: DiscreteSystem,
    /// The reference signals, as the controller's.
    pub references: Vec<ReferenceSignal>,
    /// Number of plant states (the first ones).
    pub plant_order: usize,
}

/// What a linear closed loop does with a planned move, one entry per sample.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LinearRun {
    /// Time [s].
    pub t_s: Vec<f64>,
    /// Motor position `x1` [m].
    pub motor_pos_m: Vec<f64>,
    /// Current from this sample to the next [A].
    pub current_a: Vec<f64>,
}

impl ClosedLoop {
    /// Closes `controller` around `plant` (one input, the motor position as first output, no
    /// feed-through).
    #[must_use]
    pub fn new(plant: &DiscreteSystem, controller: &LinearController) -> Self {
        let (np, nc) = (plant.order(), controller.system.order());
        let nw = controller.reference_count();
        let ctrl = &controller.system;
        let (fp, gp) = (&plant.a, plant.b.column(0));
        let cp = plant.c.row(0);
        let dy = ctrl.d[(0, 0)];
        let by = ctrl.b.column(0);
        let bw = ctrl.b.columns(1, nw);
        let dw = ctrl.d.columns(1, nw);
        let mut a = DMatrix::zeros(np + nc, np + nc);
        a.view_mut((0, 0), (np, np)).copy_from(&(fp + gp * cp * dy));
        a.view_mut((0, np), (np, nc)).copy_from(&(gp * &ctrl.c));
        a.view_mut((np, 0), (nc, np)).copy_from(&(by * cp));
        a.view_mut((np, np), (nc, nc)).copy_from(&ctrl.a);
        let mut b = DMatrix::zeros(np + nc, nw);
        b.view_mut((0, 0), (np, nw)).copy_from(&(gp * dw));
        b.view_mut((np, 0), (nc, nw)).copy_from(&bw);
        let mut c = DMatrix::zeros(2, np + nc);
        c.view_mut((0, 0), (1, np)).copy_from(&cp);
        c.view_mut((1, 0), (1, np)).copy_from(&(cp * dy));
        c.view_mut((1, np), (1, nc)).copy_from(&ctrl.c);
        let mut d = DMatrix::zeros(2, nw);
        d.view_mut((1, 0), (1, nw)).copy_from(&dw);
        Self {
            system: DiscreteSystem {
                a,
                b,
                c,
                d,
                sample_time_s: plant.sample_time_s,
            },
            references: controller.references.clone(),
            plant_order: np,
        }
    }

    /// The closed-loop poles.
    ///
    /// # Errors
    /// As [`DiscreteSystem::poles`].
    pub fn poles(&self) -> Result<Vec<Complex<f64>>, ScenarioError> {
        self.system.poles()
    }

    /// Runs `samples` samples from `initial_state` with the reference signals read from
    /// `reference`.
    #[must_use]
    pub fn run(
        &self,
        initial_state: &DVector<f64>,
        reference: &SampledReference,
        samples: usize,
    ) -> LinearRun {
        let s = &self.system;
        let mut x = initial_state.clone();
        let mut run = LinearRun {
            t_s: Vec::with_capacity(samples),
            motor_pos_m: Vec::with_capacity(samples),
            current_a: Vec::with_capacity(samples),
        };
        for n in 0..samples {
            let w = DVector::from_iterator(
                self.references.len(),
                self.references.iter().map(|r| r.sample(reference, n)),
            );
            let y = &s.c * &x + &s.d * &w;
            run.t_s.push(n as f64 * s.sample_time_s);
            run.motor_pos_m.push(y[0]);
            run.current_a.push(y[1]);
            x = &s.a * &x + &s.b * &w;
        }
        run
    }
}

/// Runs `strategy` on the scenario as a linear closed loop (flexible plant, limits inactive),
/// over the same samples as [`crate::engine::sim::simulate_strategy`].
///
/// # Errors
/// A PFC tuning that cannot be designed, naming its field.
pub fn simulate_linear(
    scenario: &CheckedScenario,
    strategy: Strategy,
) -> Result<LinearRun, ScenarioError> {
    let s = scenario.get();
    let te = s.simulation.sample_time_s;
    let controller = LinearController::new(scenario, strategy)?;
    let plant = plant_model(&s.plant, te);
    let closed = ClosedLoop::new(&plant, &controller);
    let trajectory = Trajectory::new(&s.trajectory);
    let samples =
        ((trajectory.duration_s() + s.simulation.settling_window_s) / te).ceil() as usize + 1;
    let horizon = controller
        .references
        .iter()
        .map(|r| match r {
            ReferenceSignal::Position { ahead_samples } => *ahead_samples,
            _ => 0,
        })
        .max()
        .unwrap_or(0);
    let reference = trajectory.sampled(te, samples + horizon + 1);
    let mut initial = plant_rest_state(&plant, trajectory.start_m());
    initial = DVector::from_iterator(
        initial.len() + controller.initial_state.len(),
        initial
            .iter()
            .chain(controller.initial_state.iter())
            .copied(),
    );
    Ok(closed.run(&initial, &reference, samples))
}

/// The frequencies of a loop analysis.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FrequencyGrid {
    /// Lowest frequency [Hz]. Default 0.1; must be positive and below Nyquist.
    pub min_frequency_hz: f64,
    /// Points per decade of the logarithmic grid [-]. Default 200, at least 1.
    pub points_per_decade: usize,
}

impl Default for FrequencyGrid {
    fn default() -> Self {
        Self {
            min_frequency_hz: 0.1,
            points_per_decade: 200,
        }
    }
}

impl FrequencyGrid {
    /// The grid for sample time `te_s`: logarithmic from the lowest frequency to Nyquist
    /// `1/(2·Te)` (both included), with the `extra_hz` frequencies that lie inside merged in.
    ///
    /// # Errors
    /// [`ScenarioError::OutOfRange`] naming `frequency_grid.min_frequency_hz` when it is not in
    /// `(0, Nyquist)`, or `frequency_grid.points_per_decade` when it is 0.
    pub fn frequencies_hz(&self, te_s: f64, extra_hz: &[f64]) -> Result<Vec<f64>, ScenarioError> {
        let nyquist = 0.5 / te_s;
        let min = self.min_frequency_hz;
        if !(min.is_finite() && min > 0.0 && min < nyquist) {
            return Err(ScenarioError::OutOfRange {
                field: "frequency_grid.min_frequency_hz".to_owned(),
                value: format!("{min}"),
                allowed: format!("above 0 and below Nyquist {nyquist} Hz"),
            });
        }
        if self.points_per_decade == 0 {
            return Err(ScenarioError::OutOfRange {
                field: "frequency_grid.points_per_decade".to_owned(),
                value: "0".to_owned(),
                allowed: "at least 1".to_owned(),
            });
        }
        let decades = (nyquist / min).log10();
        let intervals = ((decades * self.points_per_decade as f64).ceil() as usize).max(1);
        let mut grid: Vec<f64> = (0..=intervals)
            .map(|i| min * (nyquist / min).powf(i as f64 / intervals as f64))
            .collect();
        if let Some(last) = grid.last_mut() {
            *last = nyquist;
        }
        grid.extend(
            extra_hz
                .iter()
                .copied()
                .filter(|f| f.is_finite() && *f > min && *f < nyquist),
        );
        grid.sort_by(f64::total_cmp);
        grid.dedup();
        Ok(grid)
    }
}

/// One point of a frequency response.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct BodePoint {
    /// Frequency [Hz].
    pub frequency_hz: f64,
    /// Magnitude `20·log10|H|` [dB].
    pub magnitude_db: f64,
    /// Phase, unwrapped along the grid from a start in (−270°, 90°] [deg].
    pub phase_deg: f64,
}

/// A gain margin: the factor by which the loop gain may grow (positive dB) or shrink (negative
/// dB) before the Nyquist curve passes through −1, at a phase crossover.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct GainMargin {
    /// Phase crossover: `L` is real and negative there [Hz].
    pub frequency_hz: f64,
    /// `−20·log10|L|` at the crossover [dB].
    pub margin_db: f64,
}

/// A phase margin: the extra phase lag that brings the loop to −1, at a gain crossover.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PhaseMargin {
    /// Gain crossover: `|L| = 1` there [Hz].
    pub frequency_hz: f64,
    /// `180° + arg L`, wrapped to (−180°, 180°] [deg].
    pub margin_deg: f64,
}

/// Stability margins of an open loop `L` over a frequency range.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Margins {
    /// The smallest gain margin in absolute dB; `None` when the phase never crosses −180°. It is
    /// negative for a conditionally stable loop whose gain may not drop (MATLAB's `margin`
    /// reports this one).
    pub gain_margin: Option<GainMargin>,
    /// The smallest positive gain margin: how far the gain may rise before the loop goes
    /// unstable; `None` when no phase crossover limits it.
    pub upward_gain_margin: Option<GainMargin>,
    /// The smallest phase margin in absolute degrees; `None` when `|L|` never crosses 1.
    pub phase_margin: Option<PhaseMargin>,
    /// Every phase crossover, by frequency.
    pub gain_margins: Vec<GainMargin>,
    /// Every gain crossover, by frequency.
    pub phase_margins: Vec<PhaseMargin>,
    /// `Ms = max |1/(1 + L)|` [-] (meaningful for a stable closed loop).
    pub sensitivity_peak: f64,
    /// Where `Ms` is reached [Hz].
    pub sensitivity_peak_hz: f64,
}

impl Margins {
    /// The gain margin as an engineer reads it: the upward margin, and the downward one as well
    /// when the loop is conditionally stable; e.g. `+35.5 dB @ 496.7 Hz, −12.6 dB @ 3.31 Hz`.
    #[must_use]
    pub fn gain_margin_summary(&self) -> String {
        let text = |g: &GainMargin| format!("{:+.1} dB @ {:.3} Hz", g.margin_db, g.frequency_hz);
        let downward = self
            .gain_margin
            .filter(|g| g.margin_db < 0.0)
            .map(|g| text(&g));
        match (self.upward_gain_margin.as_ref().map(text), downward) {
            (Some(up), Some(down)) => format!("{up}, {down}"),
            (Some(one), None) | (None, Some(one)) => one,
            (None, None) => "none (the phase never crosses −180°)".to_owned(),
        }
    }

    /// The phase margin with its crossover, e.g. `58.6° @ 5.61 Hz`.
    #[must_use]
    pub fn phase_margin_summary(&self) -> String {
        self.phase_margin.map_or_else(
            || "none (|L| never crosses 0 dB)".to_owned(),
            |p| format!("{:.1}° @ {:.3} Hz", p.margin_deg, p.frequency_hz),
        )
    }
}

/// The margins and sensitivity peak of the open loop `open_loop(f)` sampled at the increasing
/// `frequencies_hz`, with every crossover refined by bisection and every sensitivity maximum by
/// golden-section search between the neighbouring grid points. Points where `open_loop` is not
/// finite are skipped. A response that is exactly real at a grid point (Nyquist, with
/// [`unit_circle_point`]) counts as crossing the real axis there.
#[must_use]
pub fn loop_margins(open_loop: &dyn Fn(f64) -> Complex<f64>, frequencies_hz: &[f64]) -> Margins {
    let points: Vec<(f64, Complex<f64>)> = frequencies_hz
        .iter()
        .map(|&f| (f, open_loop(f)))
        .filter(|(_, l)| l.is_finite())
        .collect();
    let freqs: Vec<f64> = points.iter().map(|p| p.0).collect();
    let imag: Vec<f64> = points.iter().map(|p| p.1.im).collect();
    let log_gain: Vec<f64> = points.iter().map(|p| p.1.norm().ln()).collect();
    let gain_margins: Vec<GainMargin> = crossings(&freqs, &imag, &|f| open_loop(f).im)
        .into_iter()
        .filter_map(|f| {
            let l = open_loop(f);
            (l.re < 0.0).then(|| GainMargin {
                frequency_hz: f,
                margin_db: -20.0 * l.norm().log10(),
            })
        })
        .collect();
    let phase_margins: Vec<PhaseMargin> =
        crossings(&freqs, &log_gain, &|f| open_loop(f).norm().ln())
            .into_iter()
            .map(|f| PhaseMargin {
                frequency_hz: f,
                margin_deg: wrap_deg(180.0 + open_loop(f).arg().to_degrees()),
            })
            .collect();
    let sensitivity = |f: f64| 1.0 / (1.0 + open_loop(f)).norm();
    let mut peak = (f64::NAN, 0.0);
    for (i, (f, l)) in points.iter().enumerate() {
        let s = 1.0 / (1.0 + l).norm();
        if s.is_finite() && (peak.0.is_nan() || s > peak.1) {
            peak = (*f, s);
        }
        let before = i.checked_sub(1).and_then(|j| points.get(j));
        let after = points.get(i + 1);
        if let (Some(&(lo, l_lo)), Some(&(hi, l_hi))) = (before, after) {
            let local_max = s >= 1.0 / (1.0 + l_lo).norm() && s >= 1.0 / (1.0 + l_hi).norm();
            if local_max {
                let (f_max, s_max) = golden_maximum(&sensitivity, lo, hi);
                if s_max > peak.1 {
                    peak = (f_max, s_max);
                }
            }
        }
    }
    let by_abs = |a: f64, b: f64| a.abs().total_cmp(&b.abs());
    Margins {
        gain_margin: gain_margins
            .iter()
            .copied()
            .min_by(|a, b| by_abs(a.margin_db, b.margin_db)),
        upward_gain_margin: gain_margins
            .iter()
            .copied()
            .filter(|g| g.margin_db > 0.0)
            .min_by(|a, b| a.margin_db.total_cmp(&b.margin_db)),
        phase_margin: phase_margins
            .iter()
            .copied()
            .min_by(|a, b| by_abs(a.margin_deg, b.margin_deg)),
        gain_margins,
        phase_margins,
        sensitivity_peak: peak.1,
        sensitivity_peak_hz: peak.0,
    }
}

/// The zeros of `h` located from its samples `values` at `freqs`: exact zeros at grid points,
/// and sign changes between neighbours refined by bisection in log-frequency.
fn crossings(freqs: &[f64], values: &[f64], h: &dyn Fn(f64) -> f64) -> Vec<f64> {
    let mut out = Vec::new();
    for (i, (&f, &v)) in freqs.iter().zip(values).enumerate() {
        if v == 0.0 {
            if i == 0 || values[i - 1] != 0.0 {
                out.push(f);
            }
            continue;
        }
        let (Some(&f_next), Some(&v_next)) = (freqs.get(i + 1), values.get(i + 1)) else {
            continue;
        };
        if v_next != 0.0 && (v < 0.0) != (v_next < 0.0) {
            out.push(bisect(h, f, f_next, v < 0.0));
        }
    }
    out
}

/// Bisection in log-frequency of `h` on `[lo, hi]`, where `h(lo) < 0` is `low_negative`.
fn bisect(h: &dyn Fn(f64) -> f64, mut lo: f64, mut hi: f64, low_negative: bool) -> f64 {
    for _ in 0..200 {
        if hi / lo - 1.0 <= 1e-14 {
            break;
        }
        let mid = (lo * hi).sqrt();
        let v = h(mid);
        if v == 0.0 {
            return mid;
        }
        if (v < 0.0) == low_negative {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    (lo * hi).sqrt()
}

/// Golden-section search for the maximum of `g` on `[lo, hi]` (in log-frequency).
fn golden_maximum(g: &dyn Fn(f64) -> f64, lo: f64, hi: f64) -> (f64, f64) {
    let ratio = (5.0_f64.sqrt() - 1.0) / 2.0;
    let (mut a, mut b) = (lo.ln(), hi.ln());
    let mut c = b - ratio * (b - a);
    let mut d = a + ratio * (b - a);
    let (mut gc, mut gd) = (g(c.exp()), g(d.exp()));
    for _ in 0..100 {
        if b - a <= 1e-12 {
            break;
        }
        if gc > gd || gd.is_nan() {
            b = d;
            d = c;
            gd = gc;
            c = b - ratio * (b - a);
            gc = g(c.exp());
        } else {
            a = c;
            c = d;
            gc = gd;
            d = a + ratio * (b - a);
            gd = g(d.exp());
        }
    }
    if gc > gd {
        (c.exp(), gc)
    } else {
        (d.exp(), gd)
    }
}

/// `deg` wrapped to (−180°, 180°].
fn wrap_deg(deg: f64) -> f64 {
    let w = deg.rem_euclid(360.0);
    if w > 180.0 { w - 360.0 } else { w }
}

/// Bode points of the complex responses `values` at `freqs`, phase unwrapped along the grid.
#[must_use]
pub fn bode(freqs: &[f64], values: &[Complex<f64>]) -> Vec<BodePoint> {
    let mut out = Vec::with_capacity(freqs.len());
    let mut previous: Option<f64> = None;
    for (&f, h) in freqs.iter().zip(values) {
        let raw = h.arg().to_degrees();
        let phase = match previous {
            None => {
                if raw > 90.0 {
                    raw - 360.0
                } else {
                    raw
                }
            }
            Some(p) => p + wrap_deg(raw - p),
        };
        if phase.is_finite() {
            previous = Some(phase);
        }
        out.push(BodePoint {
            frequency_hz: f,
            magnitude_db: 20.0 * h.norm().log10(),
            phase_deg: phase,
        });
    }
    out
}

/// The loop of one strategy against the flexible plant.
#[derive(Clone, Debug, PartialEq)]
pub struct LoopAnalysis {
    /// The strategy analysed.
    pub strategy: Strategy,
    /// The equivalent controller (every state the engine runs).
    pub controller: LinearController,
    /// The open loop `L = −K·P` broken at the plant input.
    pub open_loop: Vec<BodePoint>,
    /// The sensitivity `S = 1/(1 + L)`.
    pub sensitivity: Vec<BodePoint>,
    /// The set-point to motor position response of the closed loop, feed-forward included,
    /// `P·Kff/(1 + L)` for a sinusoidal set-point (planner derivatives taken exact).
    pub tracking: Vec<BodePoint>,
    /// Gain and phase margins, sensitivity peak.
    pub margins: Margins,
    /// The closed loop's poles (minimal controller, flexible plant).
    pub closed_loop_poles: Vec<Complex<f64>>,
    /// The largest pole modulus [-].
    pub spectral_radius: f64,
    /// Whether every closed-loop pole lies strictly inside the unit circle.
    pub stable: bool,
}

/// Analyses `strategy`'s loop on the scenario's flexible plant on the default
/// [`FrequencyGrid`].
///
/// # Errors
/// A PFC tuning that cannot be designed, naming its field; an eigenvalue computation that does
/// not converge.
pub fn analyse(
    scenario: &CheckedScenario,
    strategy: Strategy,
) -> Result<LoopAnalysis, ScenarioError> {
    analyse_with(scenario, strategy, &FrequencyGrid::default())
}

/// As [`analyse`] on the frequencies of `grid` (plus the plant's resonance and anti-resonance).
///
/// # Errors
/// As [`analyse`], and the grid's own errors ([`FrequencyGrid::frequencies_hz`]).
pub fn analyse_with(
    scenario: &CheckedScenario,
    strategy: Strategy,
    grid: &FrequencyGrid,
) -> Result<LoopAnalysis, ScenarioError> {
    let s = scenario.get();
    let te = s.simulation.sample_time_s;
    let controller = LinearController::new(scenario, strategy)?;
    let minimal = controller.minimal();
    let plant = plant_model(&s.plant, te);
    let closed_loop_poles = ClosedLoop::new(&plant, &minimal).poles()?;
    let spectral_radius = closed_loop_poles
        .iter()
        .map(|p| p.norm())
        .fold(0.0, f64::max);
    let figures = s.plant.figures();
    let freqs = grid.frequencies_hz(
        te,
        &[
            figures.resonance_rad_per_s / TAU,
            figures.load_mode_rad_per_s / TAU,
        ],
    )?;
    let feedback = minimal.feedback();
    let nan = Complex::new(f64::NAN, f64::NAN);
    let at = |system: &DiscreteSystem, f: f64| {
        system
            .response_at(unit_circle_point(f, te))
            .and_then(|m| m.get((0, 0)).copied())
            .unwrap_or(nan)
    };
    let open_loop = |f: f64| -(at(&feedback, f) * at(&plant, f));
    let mut l_values = Vec::with_capacity(freqs.len());
    let mut s_values = Vec::with_capacity(freqs.len());
    let mut t_values = Vec::with_capacity(freqs.len());
    for &f in &freqs {
        let l = open_loop(f);
        let ff = minimal.setpoint_feedforward_response(f).unwrap_or(nan);
        let one_plus_l = Complex::new(1.0, 0.0) + l;
        l_values.push(l);
        s_values.push(Complex::new(1.0, 0.0) / one_plus_l);
        t_values.push(at(&plant, f) * ff / one_plus_l);
    }
    Ok(LoopAnalysis {
        strategy,
        open_loop: bode(&freqs, &l_values),
        sensitivity: bode(&freqs, &s_values),
        tracking: bode(&freqs, &t_values),
        margins: loop_margins(&open_loop, &freqs),
        stable: spectral_radius < 1.0,
        spectral_radius,
        closed_loop_poles,
        controller,
    })
}

/// Eigenvalues of a real square matrix from a balanced real Schur form.
fn eigenvalues(a: &DMatrix<f64>) -> Result<Vec<Complex<f64>>, ScenarioError> {
    if a.nrows() == 0 {
        return Ok(Vec::new());
    }
    let mut balanced = a.clone();
    let _scaling = balance_parlett_reinsch(&mut balanced);
    let schur = Schur::try_new(balanced, f64::EPSILON, 100_000).ok_or_else(|| {
        inconsistent(
            "linear",
            "the eigenvalues of the closed loop did not converge".to_owned(),
        )
    })?;
    Ok(schur.complex_eigenvalues().iter().copied().collect())
}

/// The monic characteristic polynomial `det(zI − A)`, descending powers of `z`.
fn characteristic_polynomial(a: &DMatrix<f64>) -> Result<Vec<f64>, ScenarioError> {
    let mut poly = vec![Complex::new(1.0, 0.0)];
    for root in eigenvalues(a)? {
        let mut next = vec![Complex::new(0.0, 0.0); poly.len() + 1];
        for (i, p) in poly.iter().enumerate() {
            next[i] += p;
            next[i + 1] -= p * root;
        }
        poly = next;
    }
    Ok(poly.iter().map(|p| p.re).collect())
}

fn inconsistent(field: &str, message: String) -> ScenarioError {
    ScenarioError::Inconsistent {
        field: field.to_owned(),
        message,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::presets::default_scenario;
    use approx::assert_relative_eq;

    fn linear_scenario() -> CheckedScenario {
        let mut s = default_scenario();
        s.plant.dry_friction_n = 0.0;
        s.plant.current_limit_a = 1e5;
        s.plant.encoder_resolution_m = None;
        s.check().expect("valid scenario")
    }

    const TEST_FREQUENCIES_HZ: [f64; 5] = [0.3, 2.0, 13.0, 170.0, 999.0];

    #[test]
    fn industrial_feedback_is_the_p_pi_cascade_in_closed_form() {
        // K(z) = −kv·(kp + (1 − z⁻¹)/Te)·(1 + (Te/τv)/(z − 1)).
        let scenario = linear_scenario();
        let s = scenario.get();
        let t = &s.tuning.industrial;
        let te = s.simulation.sample_time_s;
        let k = LinearController::new(&scenario, Strategy::Industrial).expect("controller");
        for f in TEST_FREQUENCIES_HZ {
            let z = unit_circle_point(f, te);
            let one = Complex::new(1.0, 0.0);
            let expected = -(Complex::new(t.kp_per_s, 0.0) + (one - one / z) / te)
                * t.kv_a_per_m_per_s
                * (one + (te / t.integral_time_s) / (z - one));
            let got = k.feedback().response_at(z).expect("regular")[(0, 0)];
            assert_relative_eq!(got.re, expected.re, max_relative = 1e-9);
            assert_relative_eq!(got.im, expected.im, max_relative = 1e-9);
        }
    }

    #[test]
    fn pfc_feedback_is_k0_over_one_plus_model_state_feedback() {
        // u = −k0·y − vx·xM, xM(n+1) = F xM + G u  ⇒  K(z) = −k0 / (1 + vx (zI − F)⁻¹ G).
        let scenario = linear_scenario();
        let s = scenario.get();
        let te = s.simulation.sample_time_s;
        let controller = Controller::new(Strategy::Pfc, &s.tuning, &s.model, &s.plant, te, 0.0)
            .expect("controller");
        let d = controller.designs().inner.expect("design");
        let k = LinearController::new(&scenario, Strategy::Pfc).expect("controller");
        for f in TEST_FREQUENCIES_HZ {
            let z = unit_circle_point(f, te);
            let model = DiscreteSystem {
                a: DMatrix::from_fn(2, 2, |r, c| d.f[(r, c)]),
                b: DMatrix::from_fn(2, 1, |r, _| d.g[r]),
                c: DMatrix::from_fn(1, 2, |_, c| d.vx[c]),
                d: DMatrix::zeros(1, 1),
                sample_time_s: te,
            };
            let loop_gain = model.response_at(z).expect("regular")[(0, 0)];
            let expected = -d.k0 / (Complex::new(1.0, 0.0) + loop_gain);
            let got = k.feedback().response_at(z).expect("regular")[(0, 0)];
            assert_relative_eq!(got.re, expected.re, max_relative = 1e-9);
            assert_relative_eq!(got.im, expected.im, max_relative = 1e-9);
        }
    }

    #[test]
    fn minimal_realisation_drops_dead_states_and_keeps_every_response() {
        let scenario = linear_scenario();
        let te = scenario.get().simulation.sample_time_s;
        for (strategy, full_order, minimal_order) in [
            (Strategy::Industrial, 2, 2),
            (Strategy::Pfc, 2, 1),
            (Strategy::CompositePfc, 2, 2),
            (Strategy::CascadedPfc, 4, 3),
        ] {
            let k = LinearController::new(&scenario, strategy).expect("controller");
            let m = k.minimal();
            assert_eq!(k.system.order(), full_order, "{strategy:?} full order");
            assert_eq!(
                m.system.order(),
                minimal_order,
                "{strategy:?} minimal order"
            );
            for f in TEST_FREQUENCIES_HZ {
                let z = unit_circle_point(f, te);
                let a = k.system.response_at(z).expect("regular");
                let b = m.system.response_at(z).expect("regular");
                for (x, y) in a.iter().zip(b.iter()) {
                    assert!(
                        (x - y).norm() <= 1e-9 * x.norm().max(1e-300),
                        "{strategy:?} at {f} Hz: {x} vs {y}"
                    );
                }
            }
        }
    }

    #[test]
    fn transfer_function_polynomials_match_the_state_space_response() {
        let scenario = linear_scenario();
        let te = scenario.get().simulation.sample_time_s;
        for strategy in Strategy::ALL {
            let k = LinearController::new(&scenario, strategy).expect("controller");
            let tf = k.feedback_transfer_function().expect("tf");
            let ff = k.feedforward_transfer_functions().expect("tf");
            assert_eq!(ff.len(), k.reference_count(), "one per reference");
            for f in TEST_FREQUENCIES_HZ {
                let z = unit_circle_point(f, te);
                let state_space = k.system.response_at(z).expect("regular");
                let fb = tf.evaluate(z);
                assert!(
                    (fb - state_space[(0, 0)]).norm() <= 1e-6 * state_space[(0, 0)].norm(),
                    "{strategy:?} feedback at {f} Hz: {fb} vs {}",
                    state_space[(0, 0)]
                );
                for (i, tf) in ff.iter().enumerate() {
                    let expected = state_space[(0, i + 1)];
                    let got = tf.evaluate(z);
                    assert!(
                        (got - expected).norm() <= 1e-6 * expected.norm().max(1e-12),
                        "{strategy:?} feed-forward {i} at {f} Hz: {got} vs {expected}"
                    );
                }
            }
        }
    }

    #[test]
    fn plant_is_rigid_at_low_frequency_and_resonates_between_its_modes() {
        let s = linear_scenario();
        let p = &s.get().plant;
        let te = s.get().simulation.sample_time_s;
        let plant = plant_model(p, te);
        // Well below the modes: kf / (m_tot s² + fv s) at s = jω.
        let f = 0.5;
        let jw = Complex::new(0.0, TAU * f);
        let rigid = p.force_constant_n_per_a
            / (jw * jw * p.figures().total_mass_kg + jw * p.viscous_friction_n_s_per_m);
        let got = plant.frequency_response(f).expect("regular")[(0, 0)];
        assert!(
            (got - rigid).norm() < 0.01 * rigid.norm(),
            "rigid at low frequency: {got} vs {rigid}"
        );
        // Anti-resonance √(k/m2) is a notch, resonance √(k(1/m1 + 1/m2)) a peak.
        let fig = p.figures();
        let gain = |f: f64| plant.frequency_response(f).expect("regular")[(0, 0)].norm();
        let (anti, res) = (fig.load_mode_rad_per_s / TAU, fig.resonance_rad_per_s / TAU);
        assert!(
            gain(anti) < 0.2 * gain(anti * 0.8),
            "notch at the load mode"
        );
        // With ζ = 0.03 the closed form gives |P| 3.7 times higher at the resonance than 10 %
        // below or 20 % above it.
        assert!(
            gain(res) > 3.0 * gain(res * 0.9) && gain(res) > 3.0 * gain(res * 1.2),
            "peak at the resonance"
        );
    }

    #[test]
    fn crossings_are_found_between_grid_points_and_at_exact_zeros() {
        let h = |f: f64| f - 2.0;
        let freqs = [1.0, 1.5, 3.0, 4.0];
        let values: Vec<f64> = freqs.iter().map(|&f| h(f)).collect();
        let found = crossings(&freqs, &values, &h);
        assert_eq!(found.len(), 1, "one crossing");
        assert_relative_eq!(found[0], 2.0, max_relative = 1e-12);
        let on_grid = crossings(&[1.0, 2.0, 3.0], &[-1.0, 0.0, 1.0], &h);
        assert_eq!(on_grid, vec![2.0], "an exact zero is a crossing, once");
    }

    #[test]
    fn wrapped_phase_lies_in_the_half_open_interval() {
        assert_relative_eq!(wrap_deg(190.0), -170.0);
        assert_relative_eq!(wrap_deg(-180.0), 180.0);
        assert_relative_eq!(wrap_deg(540.0), 180.0);
        assert_relative_eq!(wrap_deg(-10.0), -10.0);
    }

    #[test]
    fn grid_spans_to_nyquist_and_refuses_a_bad_lower_end() {
        let grid = FrequencyGrid::default();
        let f = grid.frequencies_hz(5e-4, &[16.4]).expect("grid");
        assert_relative_eq!(f[0], 0.1);
        assert_eq!(f.last().copied(), Some(1000.0), "ends at Nyquist");
        assert!(f.contains(&16.4), "extra frequency merged");
        assert!(f.windows(2).all(|w| w[0] < w[1]), "increasing");
        let bad = FrequencyGrid {
            min_frequency_hz: 2000.0,
            ..FrequencyGrid::default()
        };
        let err = bad.frequencies_hz(5e-4, &[]).expect_err("above Nyquist");
        assert!(
            err.to_string().contains("frequency_grid.min_frequency_hz"),
            "names the field: {err}"
        );
    }
}
