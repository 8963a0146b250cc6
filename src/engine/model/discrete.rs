//! Exact zero-order-hold discretisation of continuous linear models.
//!
//! This is the one place where a continuous `ẋ = A x + B u` becomes the discrete
//! `x(n+1) = F x(n) + G u(n)` of the paper's eq. 4: both the plant integrator and the PFC's
//! internal model are built here, from the matrix exponential of the augmented matrix
//! `[[A, B], [0, 0]]·T` (Van Loan). It is not a numerical integrator: between samples the input is
//! held constant and the result is exact up to rounding.

use nalgebra::DMatrix;

/// A discrete linear model `x(n+1) = F x(n) + G u(n)` obtained by zero-order hold.
#[derive(Clone, Debug, PartialEq)]
pub struct ZohModel {
    /// State transition matrix `F = exp(A·T)`.
    pub f: DMatrix<f64>,
    /// Input matrix `G = ∫₀ᵀ exp(A·s) ds · B`.
    pub g: DMatrix<f64>,
}

/// Discretises `ẋ = A x + B u` over `period_s` with the input held constant.
///
/// `a` must be square and `b` must have as many rows as `a`.
#[must_use]
pub fn zero_order_hold(a: &DMatrix<f64>, b: &DMatrix<f64>, period_s: f64) -> ZohModel {
    let n = a.nrows();
    let m = b.ncols();
    debug_assert_eq!(a.ncols(), n, "A must be square");
    debug_assert_eq!(b.nrows(), n, "B must have as many rows as A");
    let mut aug = DMatrix::<f64>::zeros(n + m, n + m);
    aug.view_mut((0, 0), (n, n)).copy_from(&(a * period_s));
    aug.view_mut((0, n), (n, m)).copy_from(&(b * period_s));
    let e = aug.exp();
    ZohModel {
        f: e.view((0, 0), (n, n)).into_owned(),
        g: e.view((0, n), (n, m)).into_owned(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn first_order_lag_matches_closed_form() {
        // ẋ = -x/τ + u/τ: F = e^{-T/τ}, G = 1 - e^{-T/τ}.
        let tau = 0.02;
        let t = 0.0005;
        let a = DMatrix::from_element(1, 1, -1.0 / tau);
        let b = DMatrix::from_element(1, 1, 1.0 / tau);
        let zoh = zero_order_hold(&a, &b, t);
        let f = (-t / tau).exp();
        assert_relative_eq!(zoh.f[(0, 0)], f, max_relative = 1e-12);
        assert_relative_eq!(zoh.g[(0, 0)], 1.0 - f, max_relative = 1e-12);
    }

    #[test]
    fn double_integrator_matches_closed_form() {
        // ẍ = u: F = [[1, T], [0, 1]], G = [T²/2, T].
        let t = 0.01;
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
        let zoh = zero_order_hold(&a, &b, t);
        assert_relative_eq!(zoh.f[(0, 1)], t, max_relative = 1e-12);
        assert_relative_eq!(zoh.g[(0, 0)], t * t / 2.0, max_relative = 1e-12);
        assert_relative_eq!(zoh.g[(1, 0)], t, max_relative = 1e-12);
    }
}
