//! Minimal realisations: the part of a discrete linear system that its inputs reach and its
//! outputs see, by an orthogonal staircase (a Kalman decomposition computed with singular value
//! decompositions), and the modes it leaves out. It works on any [`DiscreteSystem`]; which
//! states a controller names and runs is [`super::controller`]'s business, not this file's.
//!
//! The reachable subspace is grown from `B` by `A`: at each step the new directions are the part
//! of `A·Vₖ` (first `B`) outside the basis so far, kept where their singular values exceed
//! [`MINIMAL_TOLERANCE`] times the step's scale; the subspace is `A`-invariant when no direction
//! is left. In the orthonormal basis `[V V⊥]`, `A` is block upper triangular and `B = [V'B; 0]`:
//! the modes of `V⊥'AV⊥` are the ones no input drives. The same on `(A', C')` inside the
//! reachable part gives the modes no output reads. What is left, `(P'AP, P'B, CP, D)` with `P`
//! the product of both bases, has the same transfer matrix and no mode to remove.

use nalgebra::{Complex, DMatrix};

use super::system::{DiscreteSystem, eigenvalues};
use crate::engine::error::ScenarioError;

/// A direction counts as reached (or seen) when its singular value exceeds this fraction of its
/// step's scale: the largest of `‖A‖` and 1 (Frobenius norms), the inputs and outputs scaled to
/// `‖B‖ = ‖C‖ = 1`. A mode coupled more weakly than this to every input (or output) is removed.
/// \[-], `1e-10`: a million times the rounding of the matrices (`1e-16`), and below every
/// coupling of the strategies' named states (the staircase removes none of them, the tests of
/// `engine::linear` check it on the default scenario, a chain and a filtered loop).
pub const MINIMAL_TOLERANCE: f64 = 1e-10;

/// Why a mode is left out of a minimal realisation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Hidden {
    /// No output reads it (unobservable): it never changes the output.
    NotRead,
    /// No input drives it (uncontrollable): it keeps its own motion whatever the inputs.
    NotDriven,
}

impl Hidden {
    /// In words, as the exports write it.
    #[must_use]
    pub fn label(self) -> &'static str {
        match self {
            Self::NotRead => "not read by any output",
            Self::NotDriven => "not driven by any input",
        }
    }
}

/// A system's minimal realisation: the part its inputs reach and its outputs see.
#[derive(Clone, Debug, PartialEq)]
pub struct Reduction {
    /// The minimal realisation: the same inputs, outputs and transfer matrix.
    pub system: DiscreteSystem,
    /// Its states as combinations of the original ones, `x_min = basis'·x` (order × minimal
    /// order, orthonormal columns).
    pub basis: DMatrix<f64>,
    /// The state matrix of the modes no input drives (`V⊥'AV⊥`, possibly empty).
    pub not_driven: DMatrix<f64>,
    /// The state matrix of the reachable modes no output reads (possibly empty).
    pub not_read: DMatrix<f64>,
}

impl Reduction {
    /// Whether nothing was removed.
    #[must_use]
    pub fn is_whole(&self) -> bool {
        self.not_driven.nrows() == 0 && self.not_read.nrows() == 0
    }

    /// The modes left out: their eigenvalues and why, those no input drives first.
    ///
    /// # Errors
    /// [`ScenarioError::Inconsistent`] if their eigenvalues do not converge.
    pub fn hidden_modes(&self) -> Result<Vec<(Complex<f64>, Hidden)>, ScenarioError> {
        let mut hidden = Vec::new();
        for (block, why) in [
            (&self.not_driven, Hidden::NotDriven),
            (&self.not_read, Hidden::NotRead),
        ] {
            hidden.extend(eigenvalues(block)?.into_iter().map(|l| (l, why)));
        }
        Ok(hidden)
    }
}

impl DiscreteSystem {
    /// The minimal realisation with [`MINIMAL_TOLERANCE`] (see [`DiscreteSystem::reduce_with`]).
    #[must_use]
    pub fn reduce(&self) -> Reduction {
        self.reduce_with(MINIMAL_TOLERANCE)
    }

    /// The minimal realisation: first the reachable part, then of it the observable part, each
    /// by an orthogonal staircase whose rank decisions use `tolerance` (as
    /// [`MINIMAL_TOLERANCE`] describes). A system with nothing to remove comes back unchanged
    /// (its basis the identity).
    #[must_use]
    pub fn reduce_with(&self, tolerance: f64) -> Reduction {
        let n = self.order();
        let reach = invariant_basis(&self.a, &self.b, tolerance);
        let outside = complement(&reach);
        let not_driven = outside.transpose() * &self.a * &outside;
        // Inside the reachable part, the observable part: the subspace (A', C') reaches.
        let a_r = reach.transpose() * &self.a * &reach;
        let c_r = &self.c * &reach;
        let seen = invariant_basis(&a_r.transpose(), &c_r.transpose(), tolerance);
        let unseen = complement(&seen);
        let not_read = unseen.transpose() * &a_r * &unseen;
        if seen.ncols() == n {
            return Reduction {
                system: self.clone(),
                basis: DMatrix::identity(n, n),
                not_driven,
                not_read,
            };
        }
        let basis = &reach * &seen;
        Reduction {
            system: DiscreteSystem {
                a: basis.transpose() * &self.a * &basis,
                b: basis.transpose() * &self.b,
                c: &self.c * &basis,
                d: self.d.clone(),
                sample_time_s: self.sample_time_s,
            },
            basis,
            not_driven,
            not_read,
        }
    }
}

/// An orthonormal basis of the smallest `a`-invariant subspace holding `b`'s columns (the
/// reachable subspace of `(a, b)`), by the staircase the module describes.
fn invariant_basis(a: &DMatrix<f64>, b: &DMatrix<f64>, tolerance: f64) -> DMatrix<f64> {
    let n = a.nrows();
    let mut basis = DMatrix::<f64>::zeros(n, 0);
    let b_size = b.norm();
    if n == 0 || b_size == 0.0 || !b_size.is_finite() {
        return basis;
    }
    let a_scale = a.norm().max(1.0);
    let mut step = b / b_size;
    let mut scale = 1.0;
    while basis.ncols() < n {
        // The part outside the basis so far, projected out twice (one projection leaves the
        // rounding of the basis' own directions).
        let mut residual = step.clone();
        for _ in 0..2 {
            residual -= &basis * (basis.transpose() * &residual);
        }
        let svd = residual.svd(true, false);
        let Some(u) = svd.u else {
            break;
        };
        let threshold = tolerance * scale;
        let rank = svd
            .singular_values
            .iter()
            .filter(|&&s| s > threshold)
            .count()
            .min(n - basis.ncols());
        if rank == 0 {
            break;
        }
        // The singular values come sorted, largest first: the first `rank` columns.
        let mut order: Vec<usize> = (0..svd.singular_values.len()).collect();
        order.sort_by(|&i, &j| svd.singular_values[j].total_cmp(&svd.singular_values[i]));
        let mut new = u.select_columns(order[..rank].iter());
        for _ in 0..2 {
            new -= &basis * (basis.transpose() * &new);
        }
        for mut column in new.column_iter_mut() {
            let size = column.norm();
            column /= size;
        }
        step = a * &new;
        scale = a_scale;
        let width = basis.ncols();
        basis = basis.insert_columns(width, rank, 0.0);
        basis.columns_mut(width, rank).copy_from(&new);
    }
    basis
}

/// An orthonormal basis of the orthogonal complement of `basis`'s columns (orthonormal): the
/// unit vectors taken one by one, the one furthest outside what is spanned so far first, their
/// parts outside it orthonormalised (Gram–Schmidt, each projection done twice).
fn complement(basis: &DMatrix<f64>) -> DMatrix<f64> {
    let (n, r) = basis.shape();
    let mut spanned = basis.clone();
    let mut out = DMatrix::<f64>::zeros(n, 0);
    while spanned.ncols() < n {
        let outside = |j: usize| {
            let mut v = DMatrix::<f64>::zeros(n, 1);
            v[(j, 0)] = 1.0;
            for _ in 0..2 {
                v -= &spanned * (spanned.transpose() * &v);
            }
            v
        };
        let Some(v) = (0..n)
            .map(outside)
            .max_by(|u, v| u.norm().total_cmp(&v.norm()))
        else {
            break;
        };
        let v = &v / v.norm();
        let width = spanned.ncols();
        spanned = spanned.insert_columns(width, 1, 0.0);
        spanned.columns_mut(width, 1).copy_from(&v);
        let k = out.ncols();
        out = out.insert_columns(k, 1, 0.0);
        out.columns_mut(k, 1).copy_from(&v);
    }
    debug_assert_eq!(out.ncols(), n - r, "the complement's dimension");
    out
}

#[cfg(test)]
pub(crate) mod tests {
    use nalgebra::Complex;

    use super::*;
    use crate::engine::linear::system::unit_circle_point;

    /// A rotation-and-shear of `n` states, deterministic: `T = I + 0.3·(pseudo-random)`.
    pub(crate) fn mixing(n: usize) -> DMatrix<f64> {
        let mut seed = 0x9e37_79b9_u64;
        DMatrix::from_fn(n, n, |r, c| {
            seed = seed.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
            let noise = ((seed >> 33) as f64 / f64::from(u32::MAX)) - 0.5;
            f64::from(u8::from(r == c)) + 0.6 * noise
        })
    }

    /// `(T A T⁻¹, T B, C T⁻¹, D)`: the same system in other coordinates.
    pub(crate) fn transformed(s: &DiscreteSystem, t: &DMatrix<f64>) -> DiscreteSystem {
        let inverse = t.clone().try_inverse().expect("invertible mixing");
        DiscreteSystem {
            a: t * &s.a * &inverse,
            b: t * &s.b,
            c: &s.c * &inverse,
            d: s.d.clone(),
            sample_time_s: s.sample_time_s,
        }
    }

    /// A minimal system of order 2 (a resonance at 0.9 ± 0.3i, two inputs, one output) beside
    /// a mode at 0.7 that no output reads and a pair at −0.5 ± 0.4i that no input drives,
    /// coupled among themselves as a Kalman decomposition allows.
    fn with_hidden_modes() -> DiscreteSystem {
        #[rustfmt::skip]
        let a = DMatrix::from_row_slice(5, 5, &[
            // reachable and seen | reachable, unseen | unreached
            0.9, 0.3, 0.0, 0.2, -0.1,
            -0.3, 0.9, 0.0, 0.4, 0.3,
            0.5, -0.2, 0.7, 0.1, 0.6,
            0.0, 0.0, 0.0, -0.5, 0.4,
            0.0, 0.0, 0.0, -0.4, -0.5,
        ]);
        #[rustfmt::skip]
        let b = DMatrix::from_row_slice(5, 2, &[
            1.0, 0.0,
            0.5, 2.0,
            0.3, -1.0,
            0.0, 0.0,
            0.0, 0.0,
        ]);
        let c = DMatrix::from_row_slice(1, 5, &[1.5, -0.5, 0.0, 0.8, 0.2]);
        DiscreteSystem {
            a,
            b,
            c,
            d: DMatrix::from_row_slice(1, 2, &[0.1, 0.0]),
            sample_time_s: 1e-3,
        }
    }

    fn assert_same_responses(full: &DiscreteSystem, reduced: &DiscreteSystem) {
        for f in [0.3, 13.0, 170.0, 499.0] {
            let z = unit_circle_point(f, full.sample_time_s);
            let (x, y) = (
                full.response_at(z).expect("regular"),
                reduced.response_at(z).expect("regular"),
            );
            for (p, q) in x.iter().zip(y.iter()) {
                assert!(
                    (p - q).norm() <= 1e-9 * p.norm().max(1.0),
                    "at {f} Hz: {p} vs {q}"
                );
            }
        }
    }

    fn sorted(mut v: Vec<Complex<f64>>) -> Vec<Complex<f64>> {
        v.sort_by(|p, q| p.re.total_cmp(&q.re).then(p.im.total_cmp(&q.im)));
        v
    }

    #[test]
    fn the_staircase_removes_exactly_the_hidden_modes_in_any_coordinates() {
        let plain = with_hidden_modes();
        let mixed = transformed(&plain, &mixing(5));
        for system in [&plain, &mixed] {
            let r = system.reduce();
            assert_eq!(r.system.order(), 2, "the minimal order");
            assert_same_responses(system, &r.system);
            let hidden = r.hidden_modes().expect("eigenvalues");
            let of = |why| sorted(hidden.iter().filter(|h| h.1 == why).map(|h| h.0).collect());
            let (unread, undriven) = (of(Hidden::NotRead), of(Hidden::NotDriven));
            assert_eq!(unread.len(), 1, "one mode not read: {hidden:?}");
            assert!((unread[0] - 0.7).norm() < 1e-12, "at 0.7: {hidden:?}");
            assert_eq!(undriven.len(), 2, "a pair not driven: {hidden:?}");
            for (got, expected) in undriven
                .iter()
                .zip([Complex::new(-0.5, -0.4), Complex::new(-0.5, 0.4)])
            {
                assert!((got - expected).norm() < 1e-12, "{got} vs {expected}");
            }
            // What is left is the resonance, and has nothing more to remove.
            let poles = sorted(r.system.poles().expect("poles"));
            assert!(
                (poles[0] - Complex::new(0.9, -0.3)).norm() < 1e-12
                    && (poles[1] - Complex::new(0.9, 0.3)).norm() < 1e-12,
                "{poles:?}"
            );
            assert!(r.system.reduce().is_whole(), "minimal");
        }
    }

    #[test]
    fn a_minimal_system_comes_back_unchanged() {
        let r = with_hidden_modes().reduce();
        let again = r.system.reduce();
        assert!(again.is_whole(), "nothing to remove");
        assert_eq!(again.system, r.system, "bit for bit");
        assert_eq!(again.basis, DMatrix::identity(2, 2), "the identity basis");
    }

    #[test]
    fn a_coupling_above_the_tolerance_is_kept_and_one_below_it_removed() {
        // The mode at 0.7 read by the output through ε: kept at 100 times the tolerance,
        // removed at a hundredth of it (the scale of this system is ‖A‖ ≈ 1.8).
        for (epsilon, order) in [
            (100.0 * MINIMAL_TOLERANCE, 3),
            (MINIMAL_TOLERANCE / 100.0, 2),
        ] {
            let mut s = with_hidden_modes();
            s.c[(0, 2)] = epsilon * s.c.norm();
            let s = transformed(&s, &mixing(5));
            assert_eq!(s.reduce().system.order(), order, "ε = {epsilon:e}");
        }
    }

    #[test]
    fn a_system_without_inputs_or_outputs_has_no_minimal_state() {
        let mut s = with_hidden_modes();
        s.b.fill(0.0);
        let r = s.reduce();
        assert_eq!(r.system.order(), 0, "nothing reached");
        let hidden = r.hidden_modes().expect("eigenvalues");
        assert_eq!(hidden.len(), 5, "every mode");
        assert!(
            hidden.iter().all(|h| h.1 == Hidden::NotDriven),
            "not driven: {hidden:?}"
        );
        let mut s = with_hidden_modes();
        s.c.fill(0.0);
        assert_eq!(s.reduce().system.order(), 0, "nothing seen");
    }
}
