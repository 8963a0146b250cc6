//! The exact zero-order-hold propagators of an axis: for each mode (slipping, or the motor stuck
//! by dry friction) the one-sample propagator and those of its halvings down to the finest
//! bisection level, stored column by column as they are applied, over the fewest states that
//! hold the axis (two, three, or four and five masses), with the mechanical states alone when an
//! ideal current loop feeds none of them. They propagate a state; when the mode changes is the
//! step's to decide.

use nalgebra::{DMatrix, SMatrix, SVector};

use super::structure::{CURRENT, STATES};
use crate::engine::model::discrete::zero_order_hold;

/// Finest bisection level: events are located within `Te / 2^MAX_LEVEL`.
pub(super) const MAX_LEVEL: usize = 16;

/// Inputs of the propagators' matrices `g`: the commanded current \[A] and a constant force on the
/// motor \[N] (the dry friction and any disturbing force). A constant force on the end effector
/// \[N], the third input, has its own column, applied only when it is not zero.
const INPUTS: usize = 2;

pub(super) type Input = [f64; INPUTS];
pub(super) type State = SVector<f64, STATES>;

/// The index in [`State`] of a propagator's `i`-th state: all of them in order (`full`), or the
/// mechanical ones, [`CURRENT`] left out.
#[inline(always)]
const fn row_of(i: usize, full: bool) -> usize {
    if full || i < CURRENT { i } else { i + 1 }
}

/// One propagator over `S` states, column by column as it is applied: `f`'s columns, `g`'s
/// columns (commanded current, constant motor force) and the constant load force's column.
#[derive(Clone, Copy, Debug)]
struct Columns<const S: usize> {
    f: [[f64; S]; S],
    g: [[f64; S]; INPUTS],
    load: [f64; S],
}

impl<const S: usize> Columns<S> {
    /// The propagator of `S` states (the first ones, or the mechanical ones when not `full`),
    /// from the whole `f` and `gl` (`g`'s two input columns, then the load's).
    fn new<const N: usize>(f: &SMatrix<f64, N, N>, gl: &SMatrix<f64, N, 3>, full: bool) -> Self {
        let rows: [usize; S] = std::array::from_fn(|i| row_of(i, full));
        Self {
            f: std::array::from_fn(|c| rows.map(|r| f[(r, rows[c])])),
            g: std::array::from_fn(|c| rows.map(|r| gl[(r, c)])),
            load: rows.map(|r| gl[(r, 2)]),
        }
    }

    /// `x` propagated with the inputs `u` and the load force `load_n` \[N] held: `f·x + g·u`,
    /// each product summed column after column as nalgebra's matrix product sums it (the
    /// propagator the linear analysis reads is applied to the same bits), then the load's
    /// column when the force is not zero. Inlined into the step, a few dozen instructions every
    /// sample.
    #[inline(always)]
    fn apply(&self, x: &[f64; S], u: Input, load_n: f64) -> [f64; S] {
        let mut next = self.f[0].map(|c| c * x[0]);
        for (column, &value) in self.f[1..].iter().zip(&x[1..]) {
            for (sum, c) in next.iter_mut().zip(column) {
                *sum += c * value;
            }
        }
        for ((sum, g0), g1) in next.iter_mut().zip(&self.g[0]).zip(&self.g[1]) {
            *sum += g0 * u[0] + g1 * u[1];
        }
        if load_n != 0.0 {
            for (sum, c) in next.iter_mut().zip(&self.load) {
                *sum += c * load_n;
            }
        }
        next
    }
}

/// Exact one-interval propagators for one mode (slipping or stuck) at every bisection level, of an
/// axis of `S` states (`M = S − 1` of them mechanical).
#[derive(Clone, Debug)]
pub(super) struct Propagators<const S: usize, const M: usize> {
    /// `full[l]` propagates over `Te / 2^l`.
    full: Vec<Columns<S>>,
    /// The same for the mechanical states alone, when the current state is the commanded
    /// current (an ideal current loop, whose state the step sets) and feeds none of them: the
    /// terms left out are exact zeros. Not for a lagging current loop, whose current changes
    /// even where it moves nothing (a motor held by dry friction).
    mechanical: Option<Vec<Columns<M>>>,
}

impl<const S: usize, const M: usize> Propagators<S, M> {
    /// The propagators of `ẋ = a·x + b·u` (`S` states) over `period_s / 2^l`, `b`'s columns the
    /// current, the motor force and the load force; `ideal_current` when the current state is
    /// the commanded current.
    fn new(a: &DMatrix<f64>, b: &DMatrix<f64>, period_s: f64, ideal_current: bool) -> Self {
        // One exponential at the finest level, then squaring: F(2h) = F(h)², G(2h) = F(h)G(h) + G(h).
        let finest = zero_order_hold(a, b, period_s / f64::from(1_u32 << MAX_LEVEL));
        let mut f = vec![SMatrix::<f64, S, S>::from_fn(|r, c| finest.f[(r, c)])];
        let mut g = vec![SMatrix::<f64, S, 3>::from_fn(|r, c| finest.g[(r, c)])];
        for _ in 0..MAX_LEVEL {
            let (fl, gl) = (f[f.len() - 1], g[g.len() - 1]);
            f.push(fl * fl);
            g.push(fl * gl + gl);
        }
        f.reverse();
        g.reverse();
        let decoupled = ideal_current
            && f.iter()
                .all(|fl| (0..M).all(|i| fl[(row_of(i, false), CURRENT)] == 0.0));
        let levels = f.iter().zip(&g);
        Self {
            full: levels
                .clone()
                .map(|(fl, gl)| Columns::new(fl, gl, true))
                .collect(),
            mechanical: decoupled
                .then(|| levels.map(|(fl, gl)| Columns::new(fl, gl, false)).collect()),
        }
    }

    /// `x` propagated over `Te / 2^level` with the inputs `u` and the load force `load_n` \[N]
    /// held (inlined like [`Columns::apply`]); the states beyond the axis's are left as they are.
    #[inline(always)]
    pub(super) fn apply(&self, level: usize, x: &State, input: (Input, f64)) -> State {
        let mut next = *x;
        self.apply_in_place(level, &mut next, input);
        next
    }

    /// [`Self::apply`] in place: `x`'s states of the axis propagated, the others left as they are.
    #[inline(always)]
    pub(super) fn apply_in_place(&self, level: usize, x: &mut State, (u, load_n): (Input, f64)) {
        match &self.mechanical {
            Some(mechanical) => {
                let part = std::array::from_fn(|i| x[row_of(i, false)]);
                let part = mechanical[level].apply(&part, u, load_n);
                for (i, value) in part.into_iter().enumerate() {
                    x[row_of(i, false)] = value;
                }
            }
            None => {
                let part = std::array::from_fn(|i| x[i]);
                let part = self.full[level].apply(&part, u, load_n);
                x.as_mut_slice()[..S].copy_from_slice(&part);
            }
        }
    }

    /// The one-sample propagator over the `S` states: `f`, and `g`'s three columns.
    pub(super) fn one_sample(&self) -> (DMatrix<f64>, DMatrix<f64>) {
        let p = &self.full[0];
        (
            DMatrix::from_fn(S, S, |r, c| p.f[c][r]),
            DMatrix::from_fn(S, 3, |r, c| p.g.get(c).map_or(p.load[r], |g| g[r])),
        )
    }
}

/// The mechanical states of the largest axis.
const MECHANICAL: usize = STATES - 1;

/// The slipping and the stuck propagators of an axis of `S` states.
#[derive(Clone, Debug)]
pub(super) struct Modes<const S: usize, const M: usize> {
    pub(super) slip: Propagators<S, M>,
    pub(super) stick: Propagators<S, M>,
}

/// An axis's propagators, for its number of states: the run of a two-mass axis steps five, a
/// chain's the fewest that hold it.
#[derive(Clone, Debug)]
pub(super) enum Body {
    /// Two masses.
    Two(Modes<5, 4>),
    /// Three masses.
    Three(Modes<7, 6>),
    /// Four or five masses (a four-mass axis's last mass is held at rest, uncoupled).
    Five(Modes<STATES, MECHANICAL>),
}

impl Body {
    /// The propagators of the slipping (`matrices[0]`, `[1]`) and the stuck (`[2]`, `[3]`)
    /// axis's `ẋ = a·x + b·u` over `te` \[s].
    pub(super) fn new(matrices: [&DMatrix<f64>; 4], te: f64, ideal: bool) -> Self {
        fn modes<const S: usize, const M: usize>(
            a: [&DMatrix<f64>; 4],
            te: f64,
            ideal: bool,
        ) -> Modes<S, M> {
            let grown = |m: &DMatrix<f64>, cols: usize| {
                let mut out = DMatrix::zeros(S, cols);
                out.view_mut((0, 0), (m.nrows(), m.ncols())).copy_from(m);
                out
            };
            Modes {
                slip: Propagators::new(&grown(a[0], S), &grown(a[1], 3), te, ideal),
                stick: Propagators::new(&grown(a[2], S), &grown(a[3], 3), te, ideal),
            }
        }
        match matrices[0].nrows() {
            5 => Self::Two(modes(matrices, te, ideal)),
            7 => Self::Three(modes(matrices, te, ideal)),
            _ => Self::Five(modes(matrices, te, ideal)),
        }
    }
}
