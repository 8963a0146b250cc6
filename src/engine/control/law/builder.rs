//! The [`LawBuilder`] a strategy writes its law with: it collects the states and their updates,
//! the named signals, the reference signals read and the integrals (the expressions of `expr`,
//! the elements of `elements`), and, once they are written, turns them into a [`ControlLaw`]
//! (its matrices and its compiled equations). It steps nothing.

use nalgebra::DVector;

use super::compiled::{ControlLaw, MAX_LAW_STATES, Program};
use super::elements::{Integrator, LawFilters, Windup};
use super::expr::{Expr, ReferenceSignal, Var};
use super::matrices::LinearPart;
use crate::engine::error::ScenarioError;

/// Collects the states, their updates, the signals, the reference signals and the nonlinear
/// elements while a law's equations are written.
#[derive(Debug)]
pub struct LawBuilder {
    te_s: f64,
    names: Vec<String>,
    initial: Vec<f64>,
    next: Vec<Expr>,
    signals: Vec<(String, Expr)>,
    references: Vec<ReferenceSignal>,
    integrators: Vec<Integrator>,
    previous_position: Vec<usize>,
    filters: LawFilters,
    /// Whether an equation reads the filtered speed.
    speed_read: bool,
}

impl LawBuilder {
    /// An empty law at sample time `te_s` \[s].
    #[must_use]
    pub fn new(te_s: f64) -> Self {
        Self {
            te_s,
            names: Vec::new(),
            initial: Vec::new(),
            next: Vec::new(),
            signals: Vec::new(),
            references: Vec::new(),
            integrators: Vec::new(),
            previous_position: Vec::new(),
            filters: LawFilters::default(),
            speed_read: false,
        }
    }

    /// Whether the law has speed-feedback filters that none of its equations reads (it asked
    /// for no [`Self::speed_estimate`]).
    #[must_use]
    pub fn filters_unread_speed(&self) -> bool {
        !self.filters.speed.is_empty() && !self.speed_read
    }

    /// The same builder with the drive's `filters`: [`Self::speed_estimate`] then reads the
    /// filtered speed, and the law's command passes the current filters before the clip.
    #[must_use]
    pub fn with_filters(mut self, filters: LawFilters) -> Self {
        self.filters = filters;
        self
    }

    /// The sample time `Te` \[s].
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

    /// A named intermediate signal equal to `value`, computed once per sample; `value` may use
    /// the signals named before it but not the applied current.
    pub fn signal(&mut self, name: impl Into<String>, value: Expr) -> Expr {
        self.signals.push((name.into(), value));
        Expr(vec![(Var::Signal(self.signals.len() - 1), 1.0)])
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
    /// sample `y(−1) = y(0)`, so it starts at 0. With speed-feedback filters
    /// ([`Self::with_filters`]), that speed through them.
    pub fn speed_estimate(&mut self) -> Expr {
        if !self.filters.speed.is_empty() {
            self.speed_read = true;
            return Expr(vec![(Var::FilteredSpeed, 1.0)]);
        }
        let previous = self.add_state("previous position [m]", 0.0);
        self.set_next(previous, Expr::measured());
        self.previous_position.push(previous);
        let speed = (Expr::measured() - Expr::state(previous)) * (1.0 / self.te_s);
        self.signal("speed estimate [m/s]", speed)
    }

    /// The law with output `current` \[A], clipped to `±current_limit_a`.
    ///
    /// # Errors
    /// [`ScenarioError::Inconsistent`] when the law has more than [`MAX_LAW_STATES`] states.
    pub fn finish(
        mut self,
        current: Expr,
        current_limit_a: f64,
    ) -> Result<ControlLaw, ScenarioError> {
        let command = self.signal("current command [A]", current);
        let n = self.names.len();
        if n > MAX_LAW_STATES {
            return Err(ScenarioError::Inconsistent {
                field: "tuning".to_owned(),
                message: format!(
                    "the control law has {n} states ({}); the engine runs at most {MAX_LAW_STATES}",
                    self.names.join(", ")
                ),
            });
        }
        let inputs = 1 + self.references.len();
        // Every equation over [xc; y; w; filtered speed; applied], its signals substituted.
        let mut expanded: Vec<Vec<f64>> = Vec::with_capacity(self.signals.len());
        for (_, value) in &self.signals {
            let row = expand(value, &expanded, n, inputs);
            expanded.push(row);
        }
        let u = expand(&command, &expanded, n, inputs);
        let next: Vec<Vec<f64>> = self
            .next
            .iter()
            .map(|e| expand(e, &expanded, n, inputs))
            .collect();
        let equations: Vec<&[f64]> = std::iter::once(u.as_slice())
            .chain(next.iter().map(Vec::as_slice))
            .collect();
        let program = Program::new(&equations, n, inputs).hold_while_clipped(&self.integrators);
        let linear = LinearPart::new(&u, &next, n, inputs, &self.filters, self.te_s);
        let mut state_names = self.names;
        let mut initial = self.initial;
        let mut previous_position_states = self.previous_position;
        if !self.filters.speed.is_empty() {
            previous_position_states.push(state_names.len());
            state_names.push("speed filter: previous position [m]".to_owned());
        }
        for (place, sections, unit) in [
            ("speed", &self.filters.speed, "m/s"),
            ("current", &self.filters.current, "A"),
        ] {
            for k in 0..sections.as_slice().len() {
                for j in 1..=2 {
                    state_names.push(format!(
                        "{place} filter {}: delayed value {j} [{unit}]",
                        k + 1
                    ));
                }
            }
        }
        initial.resize(state_names.len(), 0.0);
        Ok(ControlLaw {
            sample_time_s: self.te_s,
            a: linear.a,
            b: linear.b,
            c: linear.c,
            d: linear.d,
            references: self.references,
            state_names,
            signal_names: self.signals.into_iter().map(|(name, _)| name).collect(),
            initial_state: DVector::from_vec(initial),
            previous_position_states,
            integrators: self.integrators,
            current_limit_a,
            filters: self.filters,
            program,
        })
    }
}

/// `expr` as coefficients over `[xc; y; w; vf; applied]` (`states` states, `inputs` inputs,
/// the filtered speed, then the applied current), with the signals' own expansions substituted.
fn expand(expr: &Expr, signals: &[Vec<f64>], states: usize, inputs: usize) -> Vec<f64> {
    let width = states + inputs;
    let mut row = vec![0.0; width + 2];
    for &(var, coef) in &expr.0 {
        match var {
            Var::State(i) => row[i] += coef,
            Var::Measured => row[states] += coef,
            Var::Reference(k) => row[states + 1 + k] += coef,
            Var::FilteredSpeed => row[width] += coef,
            Var::Applied => row[width + 1] += coef,
            Var::Signal(k) => {
                for (slot, c) in row.iter_mut().zip(&signals[k]) {
                    *slot += coef * c;
                }
            }
        }
    }
    row
}
