//! Nonlinear least squares by Levenberg–Marquardt, for the few-parameter fits of identification.
//!
//! Minimises `½·Σ rᵢ(θ)²`. Each step solves `(JᵀJ + λ·diag(JᵀJ))·δ = −Jᵀr` (Marquardt's scaling,
//! so that the step does not depend on the parameters' units) by Cholesky; a step that lowers
//! the cost is taken and `λ` divided by three, one that does not is refused and `λ` doubled. The
//! Jacobian is taken by central differences.
//!
//! **Bounded, always.** A minimisation takes at most [`Options::max_iterations`] steps; a step
//! whose residuals are not finite, or that leaves the box of [`Options::max_distance`] about the
//! start, is refused; a start or a Jacobian that is not finite ends it; and it stops at a
//! [`Budget`]'s deadline or when its cancel flag is set. [`Minimum::stop`] says which.
//!
//! Why not a crate: `levenberg-marquardt` 0.15 is built on nalgebra 0.34 and argmin-math's
//! nalgebra backend stops at 0.34 too (the workbench is on 0.35), and argmin's `Vec` backend
//! has no matrix inverse, so its Gauss–Newton solvers cannot run on it.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use nalgebra::{DMatrix, DVector};

/// How a minimisation stops.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Options {
    /// Most iterations (steps tried, taken or refused).
    pub max_iterations: usize,
    /// Stop when a taken step lowers the cost by less than this share of it.
    pub relative_tolerance: f64,
    /// Central-difference step, relative to `1 + |θᵢ|`.
    pub difference_step: f64,
    /// The farthest a parameter may go from its start, `|θᵢ − startᵢ|` (for a fit on logarithms,
    /// `ln` of the factor); a step beyond is refused. Infinite: no box.
    pub max_distance: f64,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            max_iterations: 200,
            relative_tolerance: 1e-12,
            difference_step: 1e-6,
            max_distance: f64::INFINITY,
        }
    }
}

/// What else may end a minimisation: a deadline and a flag the caller sets to cancel it.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Budget<'a> {
    /// When to stop, whatever the iterations.
    pub deadline: Option<Instant>,
    /// Set (by another thread) to stop.
    pub cancel: Option<&'a AtomicBool>,
}

impl Budget<'_> {
    /// Why the budget ends the work now, if it does.
    pub(super) fn spent(&self) -> Option<Stop> {
        if self.cancel.is_some_and(|c| c.load(Ordering::Relaxed)) {
            Some(Stop::Cancelled)
        } else if self.deadline.is_some_and(|d| Instant::now() >= d) {
            Some(Stop::OutOfTime)
        } else {
            None
        }
    }
}

/// Why a minimisation stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Stop {
    /// The cost stopped falling: the minimum is reached.
    Converged,
    /// The iterations ran out.
    Iterations,
    /// The residuals or their Jacobian were not finite where the minimisation stood.
    NotFinite,
    /// The budget's deadline passed.
    OutOfTime,
    /// The budget's cancel flag was set.
    Cancelled,
}

/// A minimisation's end.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Minimum {
    /// The parameters at the minimum.
    pub parameters: Vec<f64>,
    /// The residuals there.
    pub residuals: Vec<f64>,
    /// The Jacobian there, one row per residual.
    pub jacobian: DMatrix<f64>,
    /// Iterations made.
    pub iterations: usize,
    /// Whether the cost stopped falling (rather than the iterations running out).
    pub converged: bool,
    /// Why it stopped.
    pub stop: Stop,
}

impl Minimum {
    /// `Σ rᵢ²`.
    #[must_use]
    pub(super) fn sum_of_squares(&self) -> f64 {
        self.residuals.iter().map(|r| r * r).sum()
    }

    /// The parameters' covariance `s²·(JᵀJ)⁻¹`, `s² = Σr²/(m − n)` with `m` residuals and `n`
    /// parameters ([`Covariance`]: over the directions the Jacobian determines, the others
    /// undetermined). `None` when the residuals do not outnumber the parameters or the Jacobian is
    /// not finite.
    #[must_use]
    pub(super) fn covariance(&self) -> Option<Covariance> {
        let (m, n) = self.jacobian.shape();
        if m <= n {
            return None;
        }
        Covariance::from_jacobian(&self.jacobian, self.sum_of_squares() / (m - n) as f64)
    }
}

/// Singular values of the Jacobian below this share of its largest are directions the data do
/// not determine [-].
const NULL_SHARE: f64 = 1e-9;

/// A fit's parameter covariance, by the singular value decomposition of its Jacobian
/// `J = U·Σ·Vᵀ`: `s²·V·Σ⁻²·Vᵀ` over the directions whose singular value is above
/// [`NULL_SHARE`] of the largest, and the others kept apart. A combination of the parameters
/// with a component along one of those has no variance (the data do not determine it); one
/// without (a total mass where the split is not determined) has its variance.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Covariance {
    /// `s²·V·Σ⁻²·Vᵀ` over the determined directions.
    determined: DMatrix<f64>,
    /// The undetermined directions, unit columns.
    null: DMatrix<f64>,
}

impl Covariance {
    /// The covariance of a fit whose Jacobian is `jacobian`, its residuals' variance
    /// `variance`; `None` when either is not finite.
    pub(crate) fn from_jacobian(jacobian: &DMatrix<f64>, variance: f64) -> Option<Self> {
        if !variance.is_finite() || jacobian.iter().any(|v| !v.is_finite()) {
            return None;
        }
        let n = jacobian.ncols();
        let svd = jacobian.clone().try_svd(false, true, f64::EPSILON, 1000)?;
        let v_t = svd.v_t?;
        let largest = svd.singular_values.iter().copied().fold(0.0, f64::max);
        let mut determined = DMatrix::zeros(n, n);
        let mut null = Vec::new();
        for (i, &sigma) in svd.singular_values.iter().enumerate() {
            let v = v_t.row(i).transpose();
            if sigma > NULL_SHARE * largest && sigma > 0.0 {
                determined += &v * v.transpose() * (variance / (sigma * sigma));
            } else {
                null.push(v);
            }
        }
        let null = if null.is_empty() {
            DMatrix::zeros(n, 0)
        } else {
            DMatrix::from_columns(&null)
        };
        Some(Self { determined, null })
    }

    /// The covariance with `extra` parameters after these, held (of no variance).
    #[must_use]
    pub(crate) fn padded(self, extra: usize) -> Self {
        let n = self.determined.nrows();
        let mut determined = DMatrix::zeros(n + extra, n + extra);
        determined
            .view_mut((0, 0), (n, n))
            .copy_from(&self.determined);
        let mut null = DMatrix::zeros(n + extra, self.null.ncols());
        null.view_mut((0, 0), (n, self.null.ncols()))
            .copy_from(&self.null);
        Self { determined, null }
    }

    /// The variance `gᵀ·C·g` of the combination of the parameters of gradient `g`; `None` when
    /// it has a component along a direction the data do not determine, or is not finite.
    #[must_use]
    pub(crate) fn variance(&self, gradient: &[f64]) -> Option<f64> {
        let n = self.determined.nrows();
        if gradient.len() != n || gradient.iter().any(|g| !g.is_finite()) {
            return None;
        }
        let g = DVector::from_column_slice(gradient);
        if self.null.ncols() > 0 && (self.null.transpose() * &g).norm() > 1e-6 * g.norm() {
            return None;
        }
        let variance = (g.transpose() * &self.determined * &g)[(0, 0)];
        variance.is_finite().then_some(variance.max(0.0))
    }
}

/// The Jacobian of `residuals` at `theta` by central differences, one row per residual.
fn jacobian<F>(residuals: &F, theta: &[f64], rows: usize, step: f64) -> DMatrix<f64>
where
    F: Fn(&[f64], &mut Vec<f64>),
{
    let mut jacobian = DMatrix::zeros(rows, theta.len());
    let (mut plus, mut minus) = (Vec::with_capacity(rows), Vec::with_capacity(rows));
    let mut shifted = theta.to_vec();
    for j in 0..theta.len() {
        let h = step * (1.0 + theta[j].abs());
        shifted[j] = theta[j] + h;
        residuals(&shifted, &mut plus);
        shifted[j] = theta[j] - h;
        residuals(&shifted, &mut minus);
        shifted[j] = theta[j];
        for (i, (p, m)) in plus.iter().zip(&minus).enumerate() {
            jacobian[(i, j)] = (p - m) / (2.0 * h);
        }
    }
    jacobian
}

fn sum_of_squares(r: &[f64]) -> f64 {
    r.iter().map(|x| x * x).sum()
}

/// Minimises the sum of squares of `residuals` from `start` within `options` and `budget` (see
/// the module's notes). `residuals(θ, r)` fills `r` (always with as many values); a non-finite
/// residual makes a step refused.
#[must_use]
pub(super) fn minimise<F>(
    residuals: F,
    start: &[f64],
    options: Options,
    budget: Budget<'_>,
) -> Minimum
where
    F: Fn(&[f64], &mut Vec<f64>),
{
    let mut theta = start.to_vec();
    let mut r = Vec::new();
    residuals(&theta, &mut r);
    let mut cost = sum_of_squares(&r);
    let mut j = jacobian(&residuals, &theta, r.len(), options.difference_step);
    let finite = |j: &DMatrix<f64>| j.iter().all(|v| v.is_finite());
    let mut lambda = None;
    let mut trial = Vec::with_capacity(r.len());
    let mut stop = if cost.is_finite() && finite(&j) {
        Stop::Iterations
    } else {
        Stop::NotFinite
    };
    let mut iterations = 0;
    while stop == Stop::Iterations && iterations < options.max_iterations {
        if let Some(spent) = budget.spent() {
            stop = spent;
            break;
        }
        iterations += 1;
        let normal = j.tr_mul(&j);
        let gradient = j.tr_mul(&DVector::from_column_slice(&r));
        let diagonal: Vec<f64> = (0..theta.len())
            .map(|i| normal[(i, i)].max(1e-300))
            .collect();
        let l = *lambda.get_or_insert(1e-3 * diagonal.iter().copied().fold(0.0, f64::max));
        let mut damped = normal.clone();
        for (i, d) in diagonal.iter().enumerate() {
            damped[(i, i)] += l * d;
        }
        let Some(step) = damped.cholesky().map(|c| c.solve(&(-&gradient))) else {
            lambda = Some(l * 2.0);
            continue;
        };
        let candidate: Vec<f64> = theta.iter().zip(step.iter()).map(|(t, d)| t + d).collect();
        let inside = candidate
            .iter()
            .zip(start)
            .all(|(c, s)| (c - s).abs() <= options.max_distance);
        let trial_cost = if inside {
            residuals(&candidate, &mut trial);
            sum_of_squares(&trial)
        } else {
            f64::INFINITY
        };
        if trial_cost.is_finite() && trial_cost < cost {
            let gain = (cost - trial_cost) / cost.max(f64::MIN_POSITIVE);
            theta = candidate;
            std::mem::swap(&mut r, &mut trial);
            cost = trial_cost;
            j = jacobian(&residuals, &theta, r.len(), options.difference_step);
            lambda = Some(l / 3.0);
            if !finite(&j) {
                stop = Stop::NotFinite;
            } else if gain < options.relative_tolerance {
                stop = Stop::Converged;
            }
        } else {
            lambda = Some(l * 2.0);
            // A step too small to change the parameters: the minimum is reached.
            if step
                .iter()
                .zip(&theta)
                .all(|(d, t)| d.abs() <= 1e-15 * (1.0 + t.abs()))
            {
                stop = Stop::Converged;
            }
        }
    }
    Minimum {
        parameters: theta,
        residuals: r,
        jacobian: j,
        iterations,
        converged: stop == Stop::Converged,
        stop,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn rosenbrock_as_least_squares_reaches_its_minimum_from_far() {
        // r = (10·(y − x²), 1 − x): the minimum is (1, 1), cost 0.
        let residuals = |t: &[f64], r: &mut Vec<f64>| {
            r.clear();
            r.extend([10.0 * (t[1] - t[0] * t[0]), 1.0 - t[0]]);
        };
        let minimum = minimise(
            residuals,
            &[-1.2, 1.0],
            Options::default(),
            Budget::default(),
        );
        assert!(minimum.converged);
        assert_relative_eq!(minimum.parameters[0], 1.0, epsilon = 1e-8);
        assert_relative_eq!(minimum.parameters[1], 1.0, epsilon = 1e-8);
    }

    #[test]
    fn an_exponential_fit_to_noisy_samples_has_the_textbook_standard_errors() {
        // y = a·e^(−b·t) + e, e alternating ±σ: the covariance must match s²·(JᵀJ)⁻¹ computed
        // from the closed-form Jacobian at the fitted parameters.
        let t: Vec<f64> = (0..50).map(|i| 0.1 * f64::from(i)).collect();
        let (a, b, sigma) = (3.0, 0.7, 0.01);
        let y: Vec<f64> = t
            .iter()
            .enumerate()
            .map(|(i, t)| a * (-b * t).exp() + if i % 2 == 0 { sigma } else { -sigma })
            .collect();
        let residuals = |p: &[f64], r: &mut Vec<f64>| {
            r.clear();
            r.extend(t.iter().zip(&y).map(|(t, y)| p[0] * (-p[1] * t).exp() - y));
        };
        let minimum = minimise(
            residuals,
            &[1.0, 0.1],
            Options::default(),
            Budget::default(),
        );
        assert!(minimum.converged);
        assert_relative_eq!(minimum.parameters[0], a, max_relative = 1e-2);
        assert_relative_eq!(minimum.parameters[1], b, max_relative = 1e-2);
        let (pa, pb) = (minimum.parameters[0], minimum.parameters[1]);
        let exact = DMatrix::from_fn(t.len(), 2, |i, j| {
            let e = (-pb * t[i]).exp();
            if j == 0 { e } else { -pa * t[i] * e }
        });
        let s2 = minimum.sum_of_squares() / (t.len() - 2) as f64;
        let expected = (exact.tr_mul(&exact))
            .try_inverse()
            .expect("a regular normal matrix")
            * s2;
        let covariance = minimum
            .covariance()
            .expect("more residuals than parameters");
        for g in [[1.0, 0.0], [0.0, 1.0], [1.0, 1.0], [1.0, -2.0]] {
            let v = DVector::from_column_slice(&g);
            let want = (v.transpose() * &expected * &v)[(0, 0)];
            let got = covariance.variance(&g).expect("determined");
            assert_relative_eq!(got, want, max_relative = 1e-5);
        }
        // Two parameters the data cannot tell apart (r depends on a + b only): their sum has a
        // variance, each alone none.
        let residuals = |p: &[f64], r: &mut Vec<f64>| {
            r.clear();
            r.extend(
                t.iter()
                    .zip(&y)
                    .map(|(t, y)| (p[0] + p[1]) * (-b * t).exp() - y),
            );
        };
        let minimum = minimise(
            residuals,
            &[1.0, 1.0],
            Options::default(),
            Budget::default(),
        );
        let covariance = minimum.covariance().expect("a covariance");
        assert_eq!(covariance.variance(&[1.0, 0.0]), None, "a alone");
        assert!(
            covariance
                .variance(&[1.0, 1.0])
                .is_some_and(|v| v > 0.0 && v.is_finite()),
            "a + b"
        );
    }
    #[test]
    fn a_step_into_non_finite_residuals_or_out_of_the_box_is_refused() {
        // r = (x − 3): the minimum is 3; residuals are NaN beyond x = 2.5, so the fit stops short
        // of it, at a finite cost, within its iterations.
        let residuals = |t: &[f64], r: &mut Vec<f64>| {
            r.clear();
            r.push(if t[0] > 2.5 { f64::NAN } else { t[0] - 3.0 });
        };
        let minimum = minimise(residuals, &[0.0], Options::default(), Budget::default());
        assert!(minimum.parameters[0] <= 2.5, "{:?}", minimum.parameters);
        assert!(minimum.sum_of_squares().is_finite(), "a finite cost");
        assert!(
            minimum.iterations <= Options::default().max_iterations,
            "bounded"
        );
        // A box of 1 about the start keeps the parameter within 1 of it.
        let plain = |t: &[f64], r: &mut Vec<f64>| {
            r.clear();
            r.push(t[0] - 3.0);
        };
        let boxed = Options {
            max_distance: 1.0,
            ..Options::default()
        };
        let minimum = minimise(plain, &[0.0], boxed, Budget::default());
        assert!(minimum.parameters[0] <= 1.0, "{:?}", minimum.parameters);
        assert!(
            minimum.parameters[0] > 0.9,
            "it goes to the box's edge: {:?}",
            minimum.parameters
        );
    }

    #[test]
    fn a_start_that_is_not_finite_or_a_cancelled_budget_stops_at_once() {
        let nan = |_: &[f64], r: &mut Vec<f64>| {
            r.clear();
            r.push(f64::NAN);
        };
        let minimum = minimise(nan, &[1.0], Options::default(), Budget::default());
        assert_eq!((minimum.stop, minimum.iterations), (Stop::NotFinite, 0));
        let cancel = AtomicBool::new(true);
        let plain = |t: &[f64], r: &mut Vec<f64>| {
            r.clear();
            r.push(t[0] - 3.0);
        };
        let budget = Budget {
            deadline: None,
            cancel: Some(&cancel),
        };
        let minimum = minimise(plain, &[0.0], Options::default(), budget);
        assert_eq!((minimum.stop, minimum.iterations), (Stop::Cancelled, 0));
        let past = Budget {
            deadline: Some(Instant::now()),
            cancel: None,
        };
        let minimum = minimise(plain, &[0.0], Options::default(), past);
        assert_eq!(minimum.stop, Stop::OutOfTime);
        assert!(!minimum.converged, "not converged");
    }
}
