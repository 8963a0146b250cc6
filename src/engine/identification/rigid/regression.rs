//! The linear least squares both rigid methods solve, and the parameters' covariance from
//! correlated errors. It builds no regressor: that is each method's.
//!
//! **The solve**: the columns are scaled to unit norm (so the solve does not depend on the
//! units), then the singular value decomposition; a column space whose smallest singular value
//! is below `1e-9` of its largest does not determine the parameters.
//!
//! **The covariance** (Newey–West): the least-squares error is `δθ = P·Gᵀ·w`, `P = (ΦᵀΦ)⁻¹`,
//! with `w` the force-domain errors sample by sample and `G` how each sample's error reaches the
//! normal equations (`G = Φ` for a regression in the force domain; for the double integration,
//! `G = LᵀΦ` with `L` the double integration). The errors of a closed-loop record, filtered, are
//! correlated, so `σ²·P` understates the scatter; Newey and West's estimate
//! `S = Σ_ℓ κ_ℓ·Σ_k (g_k·w_k)(g_{k−ℓ}·w_{k−ℓ})ᵀ` (both signs of `ℓ`, Bartlett weights
//! `κ_ℓ = 1 − |ℓ|/(L + 1)`) does not, with `L` five times the lag where the errors'
//! autocorrelation first falls below 0.05 (at most a third of the samples). The covariance is
//! `n/(n − p)·P·S·P`.
//!
//! **The timing**: a record does not say whether the force written at a sample acts from it
//! (a drive's command held over the next period) or up to it (a current averaged over the last
//! one): half a sample either way. The parameters' shift when the force moves by half a sample
//! (`P·Φᵀ·d`, [`sensitivity`]) is added to the 95 % bound, which holds either way.

use nalgebra::{DMatrix, DVector};

/// A least-squares solution.
#[derive(Clone, Debug)]
pub(super) struct Solved {
    /// The parameters, in the columns' units.
    pub(super) theta: Vec<f64>,
    /// `Φ·θ` at every row.
    pub(super) fitted: Vec<f64>,
    /// `(ΦᵀΦ)⁻¹` in the columns' units.
    pub(super) inverse_normal: DMatrix<f64>,
}

/// Solves `Φ·θ ≈ y` by least squares; `None` when the columns do not determine `θ`.
pub(super) fn solve(phi: &DMatrix<f64>, y: &[f64]) -> Option<Solved> {
    let (rows, columns) = phi.shape();
    if rows <= columns || y.len() != rows {
        return None;
    }
    let scales: Vec<f64> = (0..columns)
        .map(|c| phi.column(c).norm().max(f64::MIN_POSITIVE))
        .collect();
    let mut scaled = phi.clone();
    for (c, s) in scales.iter().enumerate() {
        scaled.column_mut(c).scale_mut(1.0 / s);
    }
    let svd = scaled.clone().svd(true, true);
    let (smallest, largest) = (svd.singular_values.min(), svd.singular_values.max());
    if !(smallest.is_finite() && smallest > 1e-9 * largest) {
        return None;
    }
    let rhs = DVector::from_column_slice(y);
    let theta_scaled = svd.solve(&rhs, 1e-12).ok()?;
    let fitted = (&scaled * &theta_scaled).iter().copied().collect();
    let v = svd.v_t.as_ref()?.transpose();
    let inverse_singular = DMatrix::from_diagonal(&svd.singular_values.map(|s| 1.0 / (s * s)));
    let scaled_inverse = &v * inverse_singular * v.transpose();
    let inverse_normal = DMatrix::from_fn(columns, columns, |i, j| {
        scaled_inverse[(i, j)] / (scales[i] * scales[j])
    });
    Some(Solved {
        theta: theta_scaled
            .iter()
            .zip(&scales)
            .map(|(t, s)| t / s)
            .collect(),
        fitted,
        inverse_normal,
    })
}

/// `|P·Φᵀ·d|`: how far each parameter moves when the measured side `y` moves by `d`.
pub(super) fn sensitivity(
    inverse_normal: &DMatrix<f64>,
    phi: &DMatrix<f64>,
    d: &[f64],
) -> Vec<f64> {
    let shift = inverse_normal * phi.tr_mul(&DMatrix::from_column_slice(d.len(), 1, d));
    shift.iter().map(|v| v.abs()).collect()
}

/// The first lag where the autocorrelation of `w` falls below 0.05 (at least 1).
pub(super) fn correlation_lag(w: &[f64]) -> usize {
    let n = w.len();
    let mean = w.iter().sum::<f64>() / n.max(1) as f64;
    let centred: Vec<f64> = w.iter().map(|x| x - mean).collect();
    let zero: f64 = centred.iter().map(|x| x * x).sum();
    if zero <= 0.0 {
        return 1;
    }
    (1..n / 3)
        .find(|&l| {
            let c: f64 = centred[l..].iter().zip(&centred).map(|(a, b)| a * b).sum();
            c / zero < 0.05
        })
        .unwrap_or(n / 3)
        .max(1)
}

/// Newey–West's covariance `n/(n − p)·P·S·P` of the parameters whose errors are `P·Gᵀ·w`
/// (see the module's notes), with the Bartlett window `lag` samples long; `None` when there are
/// no more rows than parameters.
pub(super) fn newey_west(
    inverse_normal: &DMatrix<f64>,
    g: &DMatrix<f64>,
    w: &[f64],
    lag: usize,
) -> Option<DMatrix<f64>> {
    let (n, p) = g.shape();
    if n <= p || w.len() != n {
        return None;
    }
    // Scores: row k is g_k·w_k.
    let scores = DMatrix::from_fn(n, p, |k, j| g[(k, j)] * w[k]);
    let mut s = scores.tr_mul(&scores);
    for l in 1..=lag.min(n - 1) {
        let weight = 1.0 - l as f64 / (lag as f64 + 1.0);
        let gamma = scores.rows(l, n - l).tr_mul(&scores.rows(0, n - l));
        s += (&gamma + gamma.transpose()) * weight;
    }
    let covariance = inverse_normal * s * inverse_normal * (n as f64 / (n - p) as f64);
    covariance
        .iter()
        .all(|c| c.is_finite())
        .then_some(covariance)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use rand::SeedableRng as _;
    use rand_chacha::ChaCha8Rng;
    use rand_distr::{Distribution as _, Normal};

    #[test]
    fn the_solve_recovers_a_line_whatever_the_columns_units() {
        let phi = DMatrix::from_fn(20, 2, |k, j| if j == 0 { 1e6 } else { 1e-6 * k as f64 });
        // Both terms of the same size, the parameters twelve decades apart.
        let y: Vec<f64> = (0..20).map(|k| 3.0 + 2.0 * k as f64).collect();
        let s = solve(&phi, &y).expect("determined");
        assert_relative_eq!(s.theta[0], 3e-6, max_relative = 1e-9);
        assert_relative_eq!(s.theta[1], 2e6, max_relative = 1e-9);
        let exact = phi.tr_mul(&phi).try_inverse().expect("regular");
        for (a, b) in s.inverse_normal.iter().zip(exact.iter()) {
            assert_relative_eq!(*a, *b, max_relative = 1e-6);
        }
    }

    #[test]
    fn collinear_columns_are_refused() {
        let phi = DMatrix::from_fn(20, 2, |k, _| k as f64);
        assert!(solve(&phi, &[1.0; 20]).is_none(), "two equal columns");
    }

    #[test]
    fn newey_west_covers_the_mean_of_correlated_noise_where_the_naive_bound_does_not() {
        // The mean of an AR(1) series with coefficient 0.9: its variance is 19 times the white
        // one. Over 400 seeds the 95 % bound from Newey–West holds the true mean (0) about 95 %
        // of the time, the naive σ²/n bound far less often.
        let normal = Normal::new(0.0, 1.0).expect("a normal");
        let (mut covered, mut naive_covered, runs) = (0, 0, 400);
        for seed in 0..runs {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let mut e = 0.0;
            let w: Vec<f64> = (0..2000)
                .map(|_| {
                    e = 0.9 * e + normal.sample(&mut rng);
                    e
                })
                .collect();
            let phi = DMatrix::from_element(w.len(), 1, 1.0);
            let s = solve(&phi, &w).expect("a mean");
            let residual: Vec<f64> = w.iter().zip(&s.fitted).map(|(a, b)| a - b).collect();
            let lag = 5 * correlation_lag(&residual);
            let cov = newey_west(&s.inverse_normal, &phi, &residual, lag).expect("covariance");
            let mean = s.theta[0];
            covered += usize::from(mean.abs() <= 1.96 * cov[(0, 0)].sqrt());
            let naive = residual.iter().map(|r| r * r).sum::<f64>() / (w.len() - 1) as f64
                * s.inverse_normal[(0, 0)];
            naive_covered += usize::from(mean.abs() <= 1.96 * naive.sqrt());
        }
        let share = covered as f64 / runs as f64;
        let naive_share = naive_covered as f64 / runs as f64;
        assert!(share > 0.9, "Newey–West covers {share}");
        assert!(
            naive_share < 0.5,
            "the naive bound covers only {naive_share}"
        );
    }
}
