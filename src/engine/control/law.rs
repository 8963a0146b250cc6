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

use std::borrow::Cow;
use std::ops::{Add, Mul, Sub};

mod codegen;

pub use codegen::{CModule, CodegenOptions, Precision};

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use crate::engine::control::filter::{Sections, SectionsState};
use crate::engine::error::ScenarioError;
use crate::engine::model::trajectory::{SampledReference, Setpoints};

/// One reference signal a controller reads at sample `n`, taken from the planner.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
pub enum ReferenceSignal {
    /// The set-point `c(n + ahead_samples)` \[m] (held at its last value beyond the end).
    Position {
        /// How many samples ahead of `n` \[samples].
        ahead_samples: usize,
    },
    /// The planner's speed at `n` [m/s].
    Velocity,
    /// The planner's acceleration at `n` [m/s²].
    Acceleration,
    /// The planner's jerk at `n` [m/s³].
    Jerk,
}

/// Adds the `(coefficient, signal)` terms to every sample of `row`, in their order:
/// `((row + a·x) + b·y) + …`, one pass for each four of them.
fn add_terms(row: &mut [f64], terms: &[(f64, Cow<'_, [f64]>)]) {
    for chunk in terms.chunks(4) {
        match chunk {
            [(a, x)] => {
                for (s, x) in row.iter_mut().zip(x.iter()) {
                    *s += a * x;
                }
            }
            [(a, x), (b, y)] => {
                for ((s, x), y) in row.iter_mut().zip(x.iter()).zip(y.iter()) {
                    *s = *s + a * x + b * y;
                }
            }
            [(a, x), (b, y), (c, z)] => {
                let signals = x.iter().zip(y.iter()).zip(z.iter());
                for (s, ((x, y), z)) in row.iter_mut().zip(signals) {
                    *s = *s + a * x + b * y + c * z;
                }
            }
            [(a, x), (b, y), (c, z), (d, w), ..] => {
                let signals = x.iter().zip(y.iter()).zip(z.iter()).zip(w.iter());
                for (s, (((x, y), z), w)) in row.iter_mut().zip(signals) {
                    *s = *s + a * x + b * y + c * z + d * w;
                }
            }
            // A chunk is never empty.
            [] => {}
        }
    }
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

    /// Its SI unit: `m`, `m/s`, `m/s²` or `m/s³`.
    #[must_use]
    pub fn unit(self) -> &'static str {
        match self {
            Self::Position { .. } => "m",
            Self::Velocity => "m/s",
            Self::Acceleration => "m/s²",
            Self::Jerk => "m/s³",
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
    /// Controller state `i` now.
    State(usize),
    /// The measured motor position `y(n)`.
    Measured,
    /// Reference signal `k`.
    Reference(usize),
    /// Intermediate signal `k`, computed before the state updates.
    Signal(usize),
    /// The speed estimate through the speed-feedback filters.
    FilteredSpeed,
    /// The current the drive applies: the command clipped to the limit.
    Applied,
}

/// A linear combination of the law's variables.
#[derive(Clone, Debug, Default)]
pub struct Expr(Vec<(Var, f64)>);

impl Expr {
    /// Zero.
    #[must_use]
    pub fn zero() -> Self {
        Self(Vec::new())
    }

    /// The measured motor position `y(n)` \[m].
    #[must_use]
    pub fn measured() -> Self {
        Self(vec![(Var::Measured, 1.0)])
    }

    /// The state `index` now.
    #[must_use]
    pub fn state(index: usize) -> Self {
        Self(vec![(Var::State(index), 1.0)])
    }

    /// The current the drive applies (the law's command clipped to the limit; the command
    /// itself in the linear part).
    #[must_use]
    pub fn applied_current() -> Self {
        Self(vec![(Var::Applied, 1.0)])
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

/// A law's drive filters: on the speed estimate its speed loop reads, and on the current
/// set-point it sends (before the clip).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LawFilters {
    /// On the speed estimate `(y(n) − y(n−1))/Te`.
    pub speed: Sections,
    /// On the current command, the drive clipping their output.
    pub current: Sections,
}

impl LawFilters {
    /// Whether there is none.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.speed.is_empty() && self.current.is_empty()
    }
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

/// A law's linear part, the applied current being the command: `(A, B, C, D)` over the states
/// `[xc; speed filter; current filter]`, the speed filter's states its previous position and
/// its sections' (see [`Sections::state_space`]).
struct LinearPart {
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    c: DMatrix<f64>,
    d: DMatrix<f64>,
}

impl LinearPart {
    /// From the expanded command `u` and updates `next` over `[xc; y; w; vf; applied]`
    /// (`states` states, `inputs` inputs), and the `filters` at sample time `te_s`.
    fn new(
        u: &[f64],
        next: &[Vec<f64>],
        states: usize,
        inputs: usize,
        filters: &LawFilters,
        te_s: f64,
    ) -> Self {
        let (speed_sections, current_sections) = (
            filters.speed.as_slice().len(),
            filters.current.as_slice().len(),
        );
        let nq = if speed_sections == 0 {
            0
        } else {
            1 + 2 * speed_sections
        };
        let nr = 2 * current_sections;
        let order = states + nq + nr;
        // Rows over [X; y; w], X the whole state.
        let width = order + inputs;
        let (q0, r0) = (states, states + nq);
        let (vf_col, applied_col) = (states + inputs, states + inputs + 1);
        // A core row over [xc; y; w] placed in the whole state's columns.
        let place = |row: &[f64]| -> Vec<f64> {
            let mut out = vec![0.0; width];
            out[..states].copy_from_slice(&row[..states]);
            out[order..].copy_from_slice(&row[states..states + inputs]);
            out
        };
        let add = |out: &mut [f64], k: f64, row: &[f64]| {
            if k != 0.0 {
                for (o, r) in out.iter_mut().zip(row) {
                    *o += k * r;
                }
            }
        };
        // The filtered speed: its sections on (y − p)/Te, p the previous position.
        let mut vf = vec![0.0; width];
        let mut speed_rows: Vec<Vec<f64>> = Vec::with_capacity(nq);
        if nq > 0 {
            let (sa, sb, sc, sd) = filters.speed.state_space();
            vf[q0] = -sd / te_s;
            vf[order] = sd / te_s;
            let mut previous = vec![0.0; width];
            previous[order] = 1.0;
            speed_rows.push(previous);
            for i in 0..2 * speed_sections {
                vf[q0 + 1 + i] = sc[i];
                let mut row = vec![0.0; width];
                row[q0] = -sb[i] / te_s;
                row[order] = sb[i] / te_s;
                for j in 0..2 * speed_sections {
                    row[q0 + 1 + j] = sa[(i, j)];
                }
                speed_rows.push(row);
            }
        }
        let mut raw = place(u);
        add(&mut raw, u[vf_col], &vf);
        // The command through the current filters.
        let mut command = raw.clone();
        let mut current_rows: Vec<Vec<f64>> = Vec::with_capacity(nr);
        if nr > 0 {
            let (ca, cb, cc, cd) = filters.current.state_space();
            command = raw.iter().map(|v| cd * v).collect();
            for i in 0..nr {
                command[r0 + i] += cc[i];
                let mut row: Vec<f64> = raw.iter().map(|v| cb[i] * v).collect();
                for j in 0..nr {
                    row[r0 + j] += ca[(i, j)];
                }
                current_rows.push(row);
            }
        }
        let mut rows: Vec<Vec<f64>> = next
            .iter()
            .map(|row| {
                let mut out = place(row);
                add(&mut out, row[vf_col], &vf);
                add(&mut out, row[applied_col], &command);
                out
            })
            .collect();
        rows.extend(speed_rows);
        rows.extend(current_rows);
        let mut a = DMatrix::zeros(order, order);
        let mut b = DMatrix::zeros(order, inputs);
        for (i, row) in rows.iter().enumerate() {
            for (j, &coef) in row.iter().enumerate() {
                if j < order {
                    a[(i, j)] = coef;
                } else {
                    b[(i, j - order)] = coef;
                }
            }
        }
        Self {
            a,
            b,
            c: DMatrix::from_row_slice(1, order, &command[..order]),
            d: DMatrix::from_row_slice(1, inputs, &command[order..]),
        }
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

/// Most states a control law has: the cascade with both integrals has 6. (The feedback rows
/// are this wide, plus two, in the per-sample loop; a wider law needs a larger constant.)
pub const MAX_LAW_STATES: usize = 6;

/// The width of a feedback row `[xc; y; applied; vf]` of the widest law (`vf` the filtered
/// speed).
const WIDTH: usize = MAX_LAW_STATES + 3;

/// The equations of the widest law: its command and one update per state.
const EQUATIONS: usize = MAX_LAW_STATES + 1;

/// The equations compiled for the per-sample loop: the command (equation 0) and each state
/// update (equation `1 + i`) split into their feedback part, a row over the values
/// `[xc; y; applied; vf]` padded to [`WIDTH`] (`vf` the filtered speed, last: a law without
/// speed filters never reads it), and their planner terms over the reference signals (signals
/// substituted, zeros dropped).
#[derive(Clone, Debug, PartialEq)]
struct Program {
    states: usize,
    /// Every equation's feedback row.
    feedback: Vec<[f64; WIDTH]>,
    /// The state updates' feedback rows by column: `next_columns[k][i]` is the coefficient of
    /// value `k` in state `i`'s update, so that the per-sample loop computes every update at
    /// once, value by value (each update still summed in the order of its row).
    next_columns: [[f64; MAX_LAW_STATES]; WIDTH],
    /// Every equation's planner terms, one equation after the other.
    planner: Vec<Term>,
    /// How many planner terms each equation has.
    planner_counts: Vec<usize>,
    /// Each state's anti-windup rule, if it integrates ([`Program::hold_while_clipped`]).
    windup: [Option<Windup>; MAX_LAW_STATES],
}

/// `coef · w[value]` of a reference signal.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Term {
    value: usize,
    coef: f64,
}

impl Program {
    /// From the expanded equations over `[xc; y; w; vf; applied]`, for at most
    /// [`MAX_LAW_STATES`] states.
    fn new(equations: &[&[f64]], states: usize, inputs: usize) -> Self {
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
    fn hold_while_clipped(mut self, integrators: &[Integrator]) -> Self {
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

/// The planner's part of every equation of a law over a whole run, evaluated at once before
/// the feedback loop: it depends on the planned move only.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Feedforward {
    /// Each equation's planner part (0: the command, `1 + i`: state `i`) at every sample;
    /// empty for an equation without one, whose part is 0.
    parts: [Vec<f64>; EQUATIONS],
}

impl Feedforward {
    /// The planner parts of the first `equations` equations at sample `n`, the others 0 (0
    /// where an equation has none, or beyond the run).
    #[inline(always)]
    fn plan(&self, n: usize, equations: usize) -> [f64; EQUATIONS] {
        let mut plan = [0.0; EQUATIONS];
        for (slot, part) in plan.iter_mut().zip(&self.parts).take(equations) {
            *slot = part.get(n).copied().unwrap_or(0.0);
        }
        plan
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
    program: Program,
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

    /// The planner's part of every equation over the first `samples` samples of `reference`
    /// (which must hold the law's horizon beyond them), for [`Self::step_with`].
    #[must_use]
    pub(crate) fn feedforward(&self, reference: &SampledReference, samples: usize) -> Feedforward {
        let p = &self.program;
        let mut start = 0;
        let mut parts: [Vec<f64>; EQUATIONS] = Default::default();
        for (part, &count) in parts.iter_mut().zip(&p.planner_counts) {
            let terms = &p.planner[start..start + count];
            start += count;
            // Each term's signal over the samples: the sampled move where it reaches, the
            // set-points' own reading beyond (borrowed when the move holds them all).
            let signals: Vec<(f64, Cow<'_, [f64]>)> = terms
                .iter()
                .map(|t| {
                    let signal = self.references[t.value];
                    let (series, offset) = match signal {
                        ReferenceSignal::Position { ahead_samples } => {
                            (&reference.position_m, ahead_samples)
                        }
                        ReferenceSignal::Velocity => (&reference.velocity_m_per_s, 0),
                        ReferenceSignal::Acceleration => (&reference.acceleration_m_per_s2, 0),
                        ReferenceSignal::Jerk => (&reference.jerk_m_per_s3, 0),
                    };
                    let available = series.get(offset..).unwrap_or_default();
                    let available = available.get(..samples).unwrap_or(available);
                    let values = if available.len() == samples {
                        Cow::Borrowed(available)
                    } else {
                        let beyond =
                            (available.len()..samples).map(|n| signal.sample(reference, n));
                        Cow::Owned(available.iter().copied().chain(beyond).collect())
                    };
                    (t.coef, values)
                })
                .collect();
            // The terms are summed from 0.0 in their order, as the per-sample `step` sums them:
            // the first one writes the row, the others are added up to four a pass.
            let Some(((a, x), others)) = signals.split_first() else {
                continue;
            };
            let mut row: Vec<f64> = x.iter().map(|x| 0.0 + a * x).collect();
            add_terms(&mut row, others);
            *part = row;
        }
        Feedforward { parts }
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

    /// As [`Self::step`], with the planner's part computed before the loop
    /// ([`Self::feedforward`]): the same current, at a fraction of the cost.
    #[cfg(test)]
    pub(crate) fn step_with(
        &self,
        state: &mut LawState,
        measured_m: f64,
        feedforward: &Feedforward,
        n: usize,
    ) -> f64 {
        self.feedback_step(state, measured_m, &feedforward.plan(n, EQUATIONS))
    }

    /// Runs `visitor` with [`Self::step_with`] compiled for the law's number of states
    /// ([`Planned`]), for a loop that steps it to be compiled for it too; gives the visitor back
    /// for a law wider than [`MAX_LAW_STATES`] (which [`LawBuilder::finish`] refuses).
    pub(crate) fn with_planned<'a, V: WithPlanned>(
        &'a self,
        feedforward: &'a Feedforward,
        visitor: V,
    ) -> Result<V::Output, V> {
        let law = self;
        Ok(match self.program.states {
            0 => visitor.run(Planned::<0> { law, feedforward }),
            1 => visitor.run(Planned::<1> { law, feedforward }),
            2 => visitor.run(Planned::<2> { law, feedforward }),
            3 => visitor.run(Planned::<3> { law, feedforward }),
            4 => visitor.run(Planned::<4> { law, feedforward }),
            5 => visitor.run(Planned::<5> { law, feedforward }),
            6 => visitor.run(Planned::<6> { law, feedforward }),
            _ => return Err(visitor),
        })
    }

    /// The feedback part of one sample, with the planner part of equation `e` in `plan[e]`:
    /// compiled for the law's number of states, so that every row is as wide as it is.
    #[inline]
    fn feedback_step(&self, state: &mut LawState, measured_m: f64, plan: &[f64; EQUATIONS]) -> f64 {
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
    /// Inlined into the loop a [`Planned`] step is compiled for.
    #[inline(always)]
    fn feedback<const N: usize>(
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

/// [`ControlLaw::step_with`] of a law with `N` states, compiled for them
/// ([`ControlLaw::with_planned`]).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Planned<'a, const N: usize> {
    law: &'a ControlLaw,
    feedforward: &'a Feedforward,
}

impl<const N: usize> Planned<'_, N> {
    /// [`ControlLaw::step_with`] at sample `n`: the same current, bit for bit.
    #[inline(always)]
    pub fn step(&self, state: &mut LawState, measured_m: f64, n: usize) -> f64 {
        // Only the equations the law has: the others' parts are empty.
        let plan = self.feedforward.plan(n, N + 1);
        self.law.feedback::<N>(state, measured_m, &plan)
    }
}

/// What runs with a law's [`Planned`] step, whatever its number of states
/// ([`ControlLaw::with_planned`]).
pub(crate) trait WithPlanned {
    /// What the run gives.
    type Output;

    /// Runs with `step`.
    fn run<const N: usize>(self, step: Planned<'_, N>) -> Self::Output;
}

#[cfg(test)]
mod tests {
    use super::*;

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
        law.finish(u, 1.0).expect("a small law")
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

    /// Steps a law `samples` times through its [`Planned`] step: the currents and states.
    struct PlannedSteps {
        samples: usize,
    }

    impl WithPlanned for PlannedSteps {
        type Output = Vec<(f64, Vec<f64>)>;

        fn run<const N: usize>(self, step: Planned<'_, N>) -> Self::Output {
            let mut state = step.law.rest_state(0.0);
            (0..self.samples)
                .map(|n| {
                    let u = step.step(&mut state, 0.02 * n as f64, n);
                    (u, state.states().to_vec())
                })
                .collect()
        }
    }

    #[test]
    fn the_planned_step_compiled_for_the_states_is_the_step_with_its_planner_part() {
        // Three states, two of them integrals (one rule each), a planner part on the command
        // and on the last update, and a limit the command reaches: the clip and both rules act.
        let mut law = LawBuilder::new(1e-3);
        let c = law.reference(ReferenceSignal::Position { ahead_samples: 2 });
        let v = law.reference(ReferenceSignal::Velocity);
        let p = law.add_state("previous", 0.0);
        let i1 = law.add_state("integral 1", 0.0);
        let i2 = law.add_state("integral 2", 0.0);
        law.set_next(p, Expr::measured());
        law.set_next(i1, Expr::state(i1) + (c.clone() - Expr::measured()) * 0.3);
        law.set_next(
            i2,
            Expr::state(i2) + v.clone() * 0.2 - Expr::applied_current() * 1e-3,
        );
        law.integrate(i1, Windup::SameSignAsCommand);
        law.integrate(i2, Windup::WhileClipped);
        let u = (c - Expr::measured()) * 40.0 + Expr::state(i1) + Expr::state(i2) * 0.5
            - (Expr::measured() - Expr::state(p)) * 3.0
            + v * 0.8;
        let law = law.finish(u, 2.0).expect("a small law");
        let samples = 60;
        let wave = |f: fn(f64) -> f64| -> Vec<f64> {
            (0..samples + 2).map(|n| f(0.21 * n as f64)).collect()
        };
        let reference = SampledReference {
            position_m: wave(|t| t.sin()),
            velocity_m_per_s: wave(|t| 0.21 * t.cos()),
            acceleration_m_per_s2: Vec::new(),
            jerk_m_per_s3: Vec::new(),
        };
        let feedforward = law.feedforward(&reference, samples);
        let planned = law
            .with_planned(&feedforward, PlannedSteps { samples })
            .unwrap_or_else(|_| panic!("three states are compiled for"));
        let mut state = law.rest_state(0.0);
        let mut clipped = 0;
        for (n, (u, states)) in planned.iter().enumerate() {
            let expected = law.step_with(&mut state, 0.02 * n as f64, &feedforward, n);
            assert_eq!(
                u.to_bits(),
                expected.to_bits(),
                "sample {n}: {u} vs {expected}"
            );
            assert_eq!(states.as_slice(), state.states(), "sample {n}: states");
            clipped += usize::from(u.abs() == 2.0);
        }
        assert!(
            clipped > 0 && clipped < samples,
            "{clipped} clipped samples"
        );
    }

    #[test]
    fn the_planner_parts_computed_beforehand_are_the_sums_of_every_sample() {
        // Six planner terms on one equation (the first written, then more than a pass of four),
        // two on the command, and a sampled move too short for the samples read ahead of it.
        let mut law = LawBuilder::new(1e-3);
        let signals = [
            ReferenceSignal::Position { ahead_samples: 0 },
            ReferenceSignal::Position { ahead_samples: 3 },
            ReferenceSignal::Velocity,
            ReferenceSignal::Acceleration,
            ReferenceSignal::Jerk,
            ReferenceSignal::Position { ahead_samples: 1 },
        ];
        let refs: Vec<Expr> = signals.iter().map(|&s| law.reference(s)).collect();
        let x = law.add_state("x", 0.0);
        let next = refs
            .iter()
            .zip([0.3, -1.7, 2.9, 1e-3, -4e-6, 0.11])
            .fold(Expr::state(x) * 0.5, |sum, (r, k)| sum + r.clone() * k);
        law.set_next(x, next);
        let u =
            refs[0].clone() * 2.0 - Expr::measured() + Expr::state(x) * 0.1 + refs[1].clone() * 0.7;
        let law = law.finish(u, 1e3).expect("a small law");
        let samples = 40;
        let wave = |len: usize, f: fn(f64) -> f64| -> Vec<f64> {
            (0..len).map(|n| f(0.37 * n as f64)).collect()
        };
        let reference = SampledReference {
            position_m: wave(samples - 2, f64::sin),
            velocity_m_per_s: wave(samples, f64::cos),
            acceleration_m_per_s2: wave(samples, |t| (2.0 * t).sin()),
            jerk_m_per_s3: wave(samples, |t| (3.0 * t).cos()),
        };
        let feedforward = law.feedforward(&reference, samples);
        let (mut each, mut beforehand) = (law.rest_state(0.0), law.rest_state(0.0));
        for n in 0..samples {
            let y = 0.01 * n as f64;
            let a = law.step(&mut each, y, &reference, n);
            let b = law.step_with(&mut beforehand, y, &feedforward, n);
            assert_eq!(a.to_bits(), b.to_bits(), "sample {n}: current {a} vs {b}");
            assert_eq!(each.states(), beforehand.states(), "sample {n}: states");
        }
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
    fn a_command_that_overflows_is_not_clipped_to_a_current() {
        // x(n+1) = 2·x(n) + y, u = x: with y = 1 the state is infinite after about a thousand
        // samples.
        let mut law = LawBuilder::new(1e-3);
        let x = law.add_state("x", 0.0);
        law.set_next(x, Expr::state(x) * 2.0 + Expr::measured());
        let law = law.finish(Expr::state(x), 5.0).expect("a small law");
        let mut state = law.rest_state(1.0);
        let currents: Vec<f64> = (0..1100)
            .map(|_| law.step(&mut state, 1.0, &reference(0.0, 0.0), 0))
            .collect();
        assert_eq!(currents[10], 5.0, "clipped while finite");
        assert!(
            currents[1099].is_nan(),
            "not a current once the state is infinite"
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
        let law = law.finish(u, 10.0).expect("a small law");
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
