//! The eigenvalues of a small real matrix, bounded: checked finite and taken from a real Schur
//! form whose QR iterations are limited, so that a matrix built from extreme
//! parameters (as an optimiser's trial step may give) returns `None` instead of iterating forever
//! (nalgebra's `complex_eigenvalues` has no limit). What the axis's modes, the flexible fits'
//! models and the closed loops' poles are computed with; it knows nothing of them.

use nalgebra::linalg::Schur;
use nalgebra::{Complex, DMatrix};

/// The QR iterations a matrix of `n` rows may take: LAPACK's `30·max(10, n)` (its `dhseqr`), far
/// beyond the two to four per eigenvalue a regular matrix needs.
#[must_use]
pub fn iteration_limit(n: usize) -> usize {
    30 * n.max(10)
}

/// The eigenvalues of `a`, from its real Schur form in at most `max_iterations` QR iterations
/// (not balanced: a caller whose matrices are badly scaled balances them first); `None` when an entry is not finite, when the iterations run out, or when an
/// eigenvalue comes out not finite. An empty matrix has none.
#[must_use]
pub fn eigenvalues_within(a: &DMatrix<f64>, max_iterations: usize) -> Option<Vec<Complex<f64>>> {
    if a.nrows() == 0 {
        return Some(Vec::new());
    }
    if a.nrows() != a.ncols() || a.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let schur = Schur::try_new(a.clone(), f64::EPSILON, max_iterations)?;
    let eigenvalues: Vec<Complex<f64>> = schur.complex_eigenvalues().iter().copied().collect();
    eigenvalues
        .iter()
        .all(|l| l.re.is_finite() && l.im.is_finite())
        .then_some(eigenvalues)
}

/// The eigenvalues of `a` within [`iteration_limit`] QR iterations (see
/// [`eigenvalues_within`]).
#[must_use]
pub fn eigenvalues(a: &DMatrix<f64>) -> Option<Vec<Complex<f64>>> {
    eigenvalues_within(a, iteration_limit(a.nrows()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sorted(mut v: Vec<Complex<f64>>) -> Vec<Complex<f64>> {
        v.sort_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)));
        v
    }

    #[test]
    fn an_oscillator_and_a_decay_have_their_closed_form_eigenvalues() {
        // x'' + 2ζω x' + ω² x = 0 beside y' = −a y: −ζω ± jω√(1 − ζ²) and −a.
        let (w, z, decay) = (80.0_f64, 0.05, 3.0);
        let a = DMatrix::from_row_slice(
            3,
            3,
            &[0.0, 1.0, 0.0, -w * w, -2.0 * z * w, 0.0, 0.0, 0.0, -decay],
        );
        let got = sorted(eigenvalues(&a).expect("a regular matrix"));
        let d = w * (1.0 - z * z).sqrt();
        let want = sorted(vec![
            Complex::new(-z * w, -d),
            Complex::new(-z * w, d),
            Complex::new(-decay, 0.0),
        ]);
        for (g, e) in got.iter().zip(&want) {
            assert!((g - e).norm() < 1e-9 * w, "{got:?} against {want:?}");
        }
    }

    #[test]
    fn a_matrix_that_is_not_finite_or_not_square_has_no_eigenvalues_and_no_hang() {
        let mut a = DMatrix::from_element(3, 3, 1.0);
        a[(1, 2)] = f64::NAN;
        assert_eq!(eigenvalues(&a), None, "NaN entry");
        a[(1, 2)] = f64::INFINITY;
        assert_eq!(eigenvalues(&a), None, "infinite entry");
        assert_eq!(eigenvalues(&DMatrix::from_element(2, 3, 1.0)), None, "2×3");
        assert_eq!(
            eigenvalues(&DMatrix::zeros(0, 0)),
            Some(Vec::new()),
            "empty"
        );
    }

    #[test]
    fn a_companion_matrix_of_extreme_coefficients_answers_at_once() {
        // The two-mass model's companion matrix at the parameters a diverging least-squares
        // step gives (masses of 1e-200 kg, stiffness 1e250 N/m): an answer or None, never a
        // hang, and never a value that is not finite.
        for (b2, b1, b0) in [
            (1e300, 1e-300, 1e300),
            (-1e308, 1e308, -1e308),
            (1e-320, 1e300, 1e-320),
            (0.0, 0.0, 0.0),
        ] {
            let a = DMatrix::from_row_slice(3, 3, &[-b2, -b1, -b0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0]);
            if let Some(values) = eigenvalues(&a) {
                assert!(
                    values.iter().all(|l| l.re.is_finite() && l.im.is_finite()),
                    "{values:?}"
                );
            }
        }
    }
}
