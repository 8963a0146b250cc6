//! The control law as the simulation steps it: [`ControlLaw`], its matrices, nonlinear elements
//! and equations compiled for the per-sample loop (`Program`: each equation's feedback row and
//! its planner terms apart), its running state ([`LawState`]), and its step: one sample reading
//! the planner's set-points ([`ControlLaw::step`]), its feedback part compiled for the law's
//! number of states. The planner's part computed beforehand is `planned`'s.

use nalgebra::{DMatrix, DVector};

use super::elements::{Integrator, LawFilters, Windup};
use super::expr::ReferenceSignal;
use crate::engine::control::filter::SectionsState;
use crate::engine::model::trajectory::Setpoints;

/// Most states a control law has: the cascade with both integrals has 6. (The feedback rows
/// are this wide, plus two, in the per-sample loop; a wider law needs a larger constant.)
pub const MAX_LAW_STATES: usize = 6;

/// The width of a feedback row `[xc; y; applied; vf]` of the widest law (`vf` the filtered
/// speed).
const WIDTH: usize = MAX_LAW_STATES + 3;

/// The equations of the widest law: its command and one update per state.
pub(super) const EQUATIONS: usize = MAX_LAW_STATES + 1;

/// The equations compiled for the per-sample loop: the command (equation 0) and each state
/// update (equation `1 + i`) split into their feedback part, a row over the values
/// `[xc; y; applied; vf]` padded to [`WIDTH`] (`vf` the filtered speed, last: a law without
/// speed filters never reads it), and their planner terms over the reference signals (signals
/// substituted, zeros dropped).
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Program {
    pub(super) states: usize,
    /// Every equation's feedback row.
    pub(super) feedback: Vec<[f64; WIDTH]>,
    /// The state updates' feedback rows by column: `next_columns[k][i]` is the coefficient of
    /// value `k` in state `i`'s update, so that the per-sample loop computes every update at
    /// once, value by value (each update still summed in the order of its row).
    next_columns: [[f64; MAX_LAW_STATES]; WIDTH],
    /// Every equation's planner terms, one equation after the other.
    pub(super) planner: Vec<Term>,
    /// How many planner terms each equation has.
    pub(super) planner_counts: Vec<usize>,
    /// Each state's anti-windup rule, if it integrates ([`Program::hold_while_clipped`]).
    windup: [Option<Windup>; MAX_LAW_STATES],
}

/// `coef · w[value]` of a reference signal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Term {
    pub(super) value: usize,
    pub(super) coef: f64,
}

impl Program {
    /// From the expanded equations over `[xc; y; w; vf; applied]`, for at most
    /// [`MAX_LAW_STATES`] states.
    pub(super) fn new(equations: &[&[f64]], states: usize, inputs: usize) -> Self {
        let mut feedback = Vec::with_capacity(equations.len());
        let (mut planner, mut planner_counts) = (Vec::new(), Vec::new());
        for row in equations {
            let before = planner.len();
            let mut own = [0.0; WIDTH];
            for (j, &coef) in row.iter().enumerate().filter(|(_, c)| **c != 0.0) {
                if j <= states {
                    own[j] = coef;
                } else if j < states + inputs {
                    planner.push(Term {
                        value: j - states - 1,
                        coef,
                    });
                } else if j == states + inputs {
                    own[states + 2] = coef;
                } else {
                    own[states + 1] = coef;
                }
            }
            feedback.push(own);
            planner_counts.push(planner.len() - before);
        }
        let mut next_columns = [[0.0; MAX_LAW_STATES]; WIDTH];
        for (i, row) in feedback.iter().skip(1).take(MAX_LAW_STATES).enumerate() {
            for (column, &coef) in next_columns.iter_mut().zip(row) {
                column[i] = coef;
            }
        }
        Self {
            states,
            feedback,
            next_columns,
            planner,
            planner_counts,
            windup: [None; MAX_LAW_STATES],
        }
    }

    /// The integrals' rules by state. A state given several rules holds whenever one of them
    /// would: a held value no longer moves, so a later rule finds nothing to undo.
    pub(super) fn hold_while_clipped(mut self, integrators: &[Integrator]) -> Self {
        for integrator in integrators {
            if let Some(rule) = self.windup.get_mut(integrator.state) {
                *rule = match (*rule, integrator.rule) {
                    (Some(Windup::WhileClipped), _) | (_, Windup::WhileClipped) => {
                        Some(Windup::WhileClipped)
                    }
                    _ => Some(Windup::SameSignAsCommand),
                };
            }
        }
        self
    }
}

/// A control law: the linear controller's matrices, its nonlinear elements, and its equations
/// as written.
#[derive(Clone, Debug, PartialEq)]
pub struct ControlLaw {
    /// Sample time `Te` \[s].
    pub sample_time_s: f64,
    /// `A` (states × states).
    pub a: DMatrix<f64>,
    /// `B` (states × inputs): input 0 is the measured position `y` \[m], inputs `1..` the
    /// [`ControlLaw::references`].
    pub b: DMatrix<f64>,
    /// `C` (1 × states), to the current command \[A].
    pub c: DMatrix<f64>,
    /// `D` (1 × inputs).
    pub d: DMatrix<f64>,
    /// The reference signals `w`, in the order of the inputs `1..`.
    pub references: Vec<ReferenceSignal>,
    /// What each state is, with its unit.
    pub state_names: Vec<String>,
    /// What each intermediate signal is, with its unit; the last is the current command.
    pub signal_names: Vec<String>,
    /// The state at rest at the move's start (the previous-position states at 0 until
    /// [`ControlLaw::rest_state`] sets them).
    pub initial_state: DVector<f64>,
    /// The states that hold the previous measured position.
    pub previous_position_states: Vec<usize>,
    /// The integrals and their anti-windup rules.
    pub integrators: Vec<Integrator>,
    /// The drive's limit \[A]: the command is clipped to `±current_limit_a`.
    pub current_limit_a: f64,
    /// The drive filters: on the speed estimate and on the command before the clip. The
    /// matrices hold their states after the law's own (`[xc; speed filter; current filter]`).
    pub filters: LawFilters,
    pub(super) program: Program,
}

/// The running state of a law: the values of one sample (states, inputs, signals, applied
/// current) and the next states.
#[derive(Clone, Debug, PartialEq)]
pub struct LawState {
    /// `[xc; y; applied; vf]`, padded.
    values: [f64; WIDTH],
    states: usize,
    /// The speed filters' previous measured position \[m] and their sections' states.
    previous_m: f64,
    speed: SectionsState,
    /// The current filters' sections' states.
    current: SectionsState,
}

impl LawState {
    /// The states `xc(n)` of the law's own equations (the filters' states apart).
    #[must_use]
    pub fn states(&self) -> &[f64] {
        self.values.get(..self.states).unwrap_or_default()
    }
}

impl ControlLaw {
    /// Number of states, the filters' included.
    #[must_use]
    pub fn order(&self) -> usize {
        self.a.nrows()
    }

    /// Every state of `state` in the matrices' order: the law's own, then the speed filters'
    /// previous position and sections', then the current filters'.
    #[must_use]
    pub fn linear_state(&self, state: &LawState) -> Vec<f64> {
        let mut all = state.states().to_vec();
        let speed = self.filters.speed.as_slice().len();
        if speed > 0 {
            all.push(state.previous_m);
            all.extend(state.speed.iter().take(speed).flatten());
        }
        let current = self.filters.current.as_slice().len();
        all.extend(state.current.iter().take(current).flatten());
        all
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

    /// The state at rest with the first measured position `y0_m` \[m] as the previous position.
    #[must_use]
    pub fn rest_state(&self, y0_m: f64) -> LawState {
        let p = &self.program;
        let mut values = [0.0; WIDTH];
        for (slot, x0) in values.iter_mut().zip(self.initial_state.iter()) {
            *slot = *x0;
        }
        for &i in &self.previous_position_states {
            if let Some(slot) = values.get_mut(i) {
                *slot = y0_m;
            }
        }
        LawState {
            values,
            states: p.states,
            previous_m: y0_m,
            speed: self.filters.speed.rest(0.0),
            current: self.filters.current.rest(0.0),
        }
    }

    /// One sample: the applied (clipped) current for the measured position `measured_m` \[m]
    /// and the planner's `reference` at sample `n` \[A]; advances `state`.
    pub fn step<S: Setpoints + ?Sized>(
        &self,
        state: &mut LawState,
        measured_m: f64,
        reference: &S,
        n: usize,
    ) -> f64 {
        let p = &self.program;
        let mut planned = [0.0; EQUATIONS];
        let mut terms = p.planner.as_slice();
        for (slot, &count) in planned.iter_mut().zip(&p.planner_counts) {
            let (own, rest) = terms.split_at(count);
            terms = rest;
            *slot = own
                .iter()
                .map(|t| t.coef * self.references[t.value].sample(reference, n))
                .sum();
        }
        self.feedback_step(state, measured_m, &planned)
    }

    /// The feedback part of one sample, with the planner part of equation `e` in `plan[e]`:
    /// compiled for the law's number of states, so that every row is as wide as it is.
    #[inline]
    pub(super) fn feedback_step(
        &self,
        state: &mut LawState,
        measured_m: f64,
        plan: &[f64; EQUATIONS],
    ) -> f64 {
        match self.program.states {
            0 => self.feedback::<0>(state, measured_m, plan),
            1 => self.feedback::<1>(state, measured_m, plan),
            2 => self.feedback::<2>(state, measured_m, plan),
            3 => self.feedback::<3>(state, measured_m, plan),
            4 => self.feedback::<4>(state, measured_m, plan),
            5 => self.feedback::<5>(state, measured_m, plan),
            6 => self.feedback::<6>(state, measured_m, plan),
            // `LawBuilder::finish` refuses a wider law.
            _ => f64::NAN,
        }
    }

    /// [`Self::feedback_step`] for `N` states, over rows `N + 2` wide (the states, `y` and the
    /// applied current), and the filtered speed after them when the law has speed filters.
    /// Inlined into the loop a [`Planned`](super::Planned) step is compiled for.
    #[inline(always)]
    pub(super) fn feedback<const N: usize>(
        &self,
        state: &mut LawState,
        measured_m: f64,
        plan: &[f64; EQUATIONS],
    ) -> f64 {
        let p = &self.program;
        let filters = &self.filters;
        let speed_filtered = !filters.speed.is_empty();
        let values = &mut state.values;
        values[N] = measured_m;
        let row = p.feedback.first().unwrap_or(&[0.0; WIDTH]);
        // The command reads the states and `y` (never the applied current).
        let mut command = 0.0;
        for k in 0..N + 1 {
            command += row[k] * values[k];
        }
        if speed_filtered {
            let speed = (measured_m - state.previous_m) / self.sample_time_s;
            state.previous_m = measured_m;
            values[N + 2] = filters.speed.step(&mut state.speed, speed);
            command += row[N + 2] * values[N + 2];
        }
        let mut command = command + plan[0];
        if !filters.current.is_empty() {
            command = filters.current.step(&mut state.current, command);
        }
        // A command that is no longer a number (the law's states overflowed) is not clipped to
        // a plausible current: it stays non-finite, for the simulation to report.
        let applied = if command.is_finite() {
            command.clamp(-self.current_limit_a, self.current_limit_a)
        } else {
            f64::NAN
        };
        values[N + 1] = applied;
        // Every update summed over the values in the order of its row, all updates at once.
        let mut next = [0.0; N];
        for (column, &value) in p.next_columns.iter().zip(values.iter()).take(N + 2) {
            for i in 0..N {
                next[i] += column[i] * value;
            }
        }
        if speed_filtered {
            let (column, value) = (&p.next_columns[N + 2], values[N + 2]);
            for i in 0..N {
                next[i] += column[i] * value;
            }
        }
        for i in 0..N {
            next[i] += plan[1 + i];
        }
        if applied != command {
            // State by state (not integral by integral), so that the updates stay in registers.
            for i in 0..N {
                let holds = match p.windup[i] {
                    None => false,
                    Some(Windup::WhileClipped) => true,
                    Some(Windup::SameSignAsCommand) => {
                        (next[i] - values[i]).signum() == command.signum()
                    }
                };
                if holds {
                    next[i] = values[i];
                }
            }
        }
        values[..N].copy_from_slice(&next);
        applied
    }
}
