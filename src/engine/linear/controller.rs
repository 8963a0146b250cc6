//! Each strategy as an equivalent linear discrete controller, derived from its tunings.

use std::f64::consts::TAU;
use std::ops::{Add, Mul, Sub};

use nalgebra::{Complex, DMatrix, DVector};
use serde::Serialize;

use super::system::{DiscreteSystem, TransferFunction, inconsistent, unit_circle_point};
use crate::engine::control::pfc::{PfcDesign, SetpointHandling};
use crate::engine::control::strategy::{Controller, Strategy};
use crate::engine::error::ScenarioError;
use crate::engine::model::trajectory::SampledReference;
use crate::engine::scenario::CheckedScenario;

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
