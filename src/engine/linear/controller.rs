//! Each strategy as an equivalent linear discrete controller: its control law's matrices
//! ([`crate::engine::control::law::ControlLaw`]) without the limits, read, not re-derived.

use std::f64::consts::TAU;

use nalgebra::{Complex, DMatrix, DVector};

use super::minimal::{Hidden, Reduction};
use super::system::{
    DiscreteSystem, NamedSignal, StateSpaceExport, TransferFunction, unit_circle_point,
};
use crate::engine::control::law::ReferenceSignal;
use crate::engine::control::strategy::Strategy;
use crate::engine::error::ScenarioError;
use crate::engine::scenario::CheckedScenario;

/// Coefficients at most this small relative to the terms beside them count as structural zeros
/// when dead states are removed ([`LinearController::minimal`]).
const STRUCTURAL_ZERO: f64 = 1e-12;

/// The complex amplitude of `signal` per unit of a sinusoidal set-point `c(t) = e^{jωt}` at
/// `frequency_hz`, sampled every `te_s`: `z^ahead` for a future set-point, `(jω)^m` for the m-th
/// derivative.
#[must_use]
pub fn per_setpoint(signal: ReferenceSignal, frequency_hz: f64, te_s: f64) -> Complex<f64> {
    let jw = Complex::new(0.0, TAU * frequency_hz);
    match signal {
        ReferenceSignal::Position { ahead_samples } => {
            let z = unit_circle_point(frequency_hz, te_s);
            z.powi(i32::try_from(ahead_samples).unwrap_or(i32::MAX))
        }
        ReferenceSignal::Velocity => jw,
        ReferenceSignal::Acceleration => jw * jw,
        ReferenceSignal::Jerk => jw * jw * jw,
    }
}

/// A strategy as a linear controller: inputs `[y(n); w(n)]`, output the current `u(n)` \[A].
#[derive(Clone, Debug, PartialEq)]
pub struct LinearController {
    /// The strategy it stands for.
    pub strategy: Strategy,
    /// The realisation: input 0 is the measured motor position `y` \[m], inputs `1..` are
    /// [`LinearController::references`]; the output is the current \[A].
    pub system: DiscreteSystem,
    /// The reference signals `w`, in the order of the inputs `1..`.
    pub references: Vec<ReferenceSignal>,
    /// What each state is, e.g. `previous position [m]`.
    pub state_names: Vec<String>,
    /// The state at rest at the trajectory's start, as the engine's controller starts.
    pub initial_state: DVector<f64>,
}

impl LinearController {
    /// The controller as another tool rebuilds it: inputs the measured motor position `y` \[m]
    /// and the reference signals, output the current \[A], every state named. The loop is
    /// closed with the plant's current as `u = K·[y; w]` and broken at the plant input as
    /// `L = −K_y·P`, `K_y` the first input's column.
    #[must_use]
    pub fn export(&self) -> StateSpaceExport {
        let inputs = std::iter::once(NamedSignal::new("measured motor position y", "m"))
            .chain(
                self.references
                    .iter()
                    .map(|r| NamedSignal::new(r.label(), r.unit())),
            )
            .collect();
        self.system.export(
            inputs,
            vec![NamedSignal::new("current command u", "A")],
            self.state_names.clone(),
        )
    }

    /// Derives the controller of `strategy` from the scenario's tuning, with every limit
    /// inactive. The realisation keeps every state the engine's controller runs (see
    /// [`LinearController::minimal`] for the loop analysis).
    ///
    /// # Errors
    /// A PFC tuning that cannot be designed, naming its field.
    pub fn new(scenario: &CheckedScenario, strategy: Strategy) -> Result<Self, ScenarioError> {
        let law = scenario.controller(strategy)?.law;
        let start = scenario.get().trajectory.start_m;
        Ok(Self {
            strategy,
            system: DiscreteSystem {
                a: law.a.clone(),
                b: law.b.clone(),
                c: law.c.clone(),
                d: law.d.clone(),
                sample_time_s: law.sample_time_s,
            },
            initial_state: DVector::from_vec(law.linear_state(&law.rest_state(start))),
            references: law.references,
            state_names: law.state_names,
        })
    }

    /// The number of reference signals.
    #[must_use]
    pub fn reference_count(&self) -> usize {
        self.references.len()
    }

    /// The feedback part `K(z) = u/y` (reference inputs at zero): one input \[m], one output \[A].
    #[must_use]
    pub fn feedback(&self) -> DiscreteSystem {
        self.system.with_inputs(0..1)
    }

    /// The feed-forward part: from the reference inputs `w` to the current.
    #[must_use]
    fn feedforward(&self) -> DiscreteSystem {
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
    /// alone, `Σ_k (u/w_k)(z)·w_k/c` with [`per_setpoint`]; `None` at a
    /// controller pole on the unit circle.
    #[must_use]
    pub fn setpoint_feedforward_response(&self, frequency_hz: f64) -> Option<Complex<f64>> {
        let te = self.system.sample_time_s;
        let response = self.feedforward().frequency_response(frequency_hz)?;
        Some(
            self.references
                .iter()
                .enumerate()
                .map(|(k, r)| response[(0, k)] * per_setpoint(*r, frequency_hz, te))
                .sum(),
        )
    }

    /// The same controller without the states that have no effect on its input-output map
    /// ([`LinearController::minimal_realisation`] without the list of what was removed). Inputs,
    /// outputs and responses are unchanged; the closed loop of this realisation has no spurious
    /// poles on the unit circle.
    #[must_use]
    pub fn minimal(&self) -> Self {
        self.reduced().0
    }

    /// The controller's minimal realisation and the states it leaves out. First the dead states
    /// by name: states that nothing drives (an integral of zero gain) and states that reach
    /// neither the output nor another state (the position of an integrating PFC model, whose gain
    /// `vx₀` is zero), each exactly one mode whose eigenvalue is its diagonal entry; the states
    /// left keep their names. Then an orthogonal staircase ([`DiscreteSystem::reduce`],
    /// tolerance [`MINIMAL_TOLERANCE`](super::MINIMAL_TOLERANCE)) removes whatever combination of
    /// them still has no effect; only if it finds one are the states left combinations of the
    /// named ones (and named so).
    ///
    /// # Errors
    /// [`ScenarioError::Inconsistent`] if the eigenvalues of a removed part do not converge.
    pub fn minimal_realisation(&self) -> Result<MinimalController, ScenarioError> {
        let (controller, mut hidden, reduction) = self.reduced();
        if let Some(reduction) = reduction {
            for (eigenvalue, why) in reduction.hidden_modes()? {
                hidden.push(HiddenState::new(
                    "a combination of the controller's states".to_owned(),
                    None,
                    eigenvalue,
                    why,
                ));
            }
        }
        Ok(MinimalController { controller, hidden })
    }

    /// The minimal controller, the named states removed, and the staircase's reduction when it
    /// removed more.
    fn reduced(&self) -> (Self, Vec<HiddenState>, Option<Reduction>) {
        let mut keep: Vec<usize> = (0..self.system.order()).collect();
        let mut hidden = Vec::new();
        loop {
            let sub = self.restricted(&keep);
            let dead = (0..keep.len()).find_map(|j| {
                if sub.is_unseen(j) {
                    Some((j, Hidden::NotRead))
                } else if sub.is_undriven(j) {
                    Some((j, Hidden::NotDriven))
                } else {
                    None
                }
            });
            let Some((j, why)) = dead else {
                let named = sub.into_controller(self);
                let reduction = named.system.reduce();
                if reduction.is_whole() {
                    return (named, hidden, None);
                }
                let initial = reduction.basis.transpose() * &named.initial_state;
                let order = reduction.system.order();
                let minimal = Self {
                    strategy: self.strategy,
                    system: reduction.system.clone(),
                    references: self.references.clone(),
                    state_names: (0..order)
                        .map(|k| {
                            format!(
                                "minimal state {k} (a combination of: {})",
                                named.state_names.join(", ")
                            )
                        })
                        .collect(),
                    initial_state: initial,
                };
                return (minimal, hidden, Some(reduction));
            };
            let index = keep.remove(j);
            hidden.push(HiddenState::new(
                self.state_names[index].clone(),
                Some(index),
                Complex::new(sub.a[(j, j)], 0.0),
                why,
            ));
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

/// A controller's minimal realisation and the states it leaves out
/// ([`LinearController::minimal_realisation`]).
#[derive(Clone, Debug, PartialEq)]
pub struct MinimalController {
    /// The minimal realisation: the same inputs, output and responses.
    pub controller: LinearController,
    /// The states (or combinations of states) left out, in the order they were found.
    pub hidden: Vec<HiddenState>,
}

/// A state of the controller the engine runs that has no effect on its input-output map: its
/// eigenvalue is a mode of the controller's realisation, not a pole of the loop.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct HiddenState {
    /// Its name, as [`LinearController::state_names`] gives it.
    pub state: String,
    /// Its index among the states of the controller the engine runs (`None` for a combination
    /// of states).
    pub index: Option<usize>,
    /// Its eigenvalue, real part \[-].
    pub eigenvalue_re: f64,
    /// Its eigenvalue, imaginary part \[-].
    pub eigenvalue_im: f64,
    /// Why it has no effect.
    pub hidden: Hidden,
    /// In words, e.g. `not read by any output: its eigenvalue 1 is not a pole of the loop`.
    pub note: String,
}

impl HiddenState {
    fn new(state: String, index: Option<usize>, eigenvalue: Complex<f64>, why: Hidden) -> Self {
        let value = if eigenvalue.im == 0.0 {
            format!("{}", eigenvalue.re)
        } else {
            format!("{:.9} {:+.9}i", eigenvalue.re, eigenvalue.im)
        };
        Self {
            note: format!(
                "{}: its eigenvalue {value} is not a pole of the loop",
                why.label()
            ),
            state,
            index,
            eigenvalue_re: eigenvalue.re,
            eigenvalue_im: eigenvalue.im,
            hidden: why,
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
