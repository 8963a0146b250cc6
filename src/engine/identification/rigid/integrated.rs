//! The rigid model from one move that starts at rest (section 2: "very easy to obtain from a
//! single experiment"), by double integration: no signal is differentiated.
//!
//! `m·ẍ + fv·ẋ + fc·sgn(ẋ) + f0 = F` integrated twice from the record's first sample is
//! `∬F = m·(x − x0) + fv·∫(x − x0) + fc·∬sgn(ẋ) + f0·(t − t0)²/2`, so encoder quantisation
//! enters only through the positions themselves. The direction of motion comes from position
//! differences over five samples with a dead band of 3 encoder counts; samples after the axis
//! has stopped for good are left out, since a stuck axis is held by a friction force the model
//! does not know. A record that does not start at rest gets a column `t − t0` more (its
//! coefficient is `−m·v0`, a nuisance).
//!
//! **The bound**: an error `w` of the force at each sample reaches the integrated side as `∬w`,
//! so the parameters' error is `P·(LᵀΦ)ᵀ·w` with `L` the double integration: Newey–West's
//! estimate ([`regression`](super::regression)) with `G = LᵀΦ` and `w` the force-domain
//! residual of the record's band-limited view, plus the position's own error `e` (white, its
//! variance that of the position above the cut-off, at least a count²/12), which reaches the
//! parameters as `P·(m·Φ + fv·CᵀΦ)ᵀ·e` (`C` one integration).

use nalgebra::DMatrix;

use super::options::{IdentifyError, Undetermined};
use super::record::{BandLimited, Regressors, RigidRecord, Solution, each_way};
use super::regression::{correlation_lag, newey_west, sensitivity, solve};

/// The integrated columns of one record, from its start to its last motion.
#[derive(Clone, Debug)]
pub(super) struct Integrated<'a> {
    record: RigidRecord<'a>,
    band: Option<&'a BandLimited>,
    count: f64,
    /// Samples used: from the first to the last in motion.
    used: usize,
    direction: Vec<f64>,
    /// Whether the first sample is in motion (the record gets its `t − t0` column).
    pub(super) moving_at_start: bool,
    /// Used samples moving each way.
    pub(super) each_way: (usize, usize),
    p1: Vec<f64>,
    p2: Vec<f64>,
    p3: Vec<f64>,
    p4: Vec<f64>,
    y: Vec<f64>,
    /// `∬` of half a sample's change of the force.
    half: Vec<f64>,
}

/// The running trapezoidal integral of `f` over `t`, from 0.
fn integrate(t: &[f64], f: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; f.len()];
    for k in 1..f.len() {
        out[k] = out[k - 1] + 0.5 * (f[k] + f[k - 1]) * (t[k] - t[k - 1]);
    }
    out
}

/// `Cᵀ·g` for the running trapezoidal integral `C` over `t`.
fn integrate_adjoint(t: &[f64], g: &[f64]) -> Vec<f64> {
    let n = g.len();
    let mut tail = vec![0.0; n + 1];
    for k in (0..n).rev() {
        tail[k] = tail[k + 1] + g[k];
    }
    (0..n)
        .map(|j| {
            let before = if j >= 1 {
                0.5 * (t[j] - t[j - 1]) * tail[j]
            } else {
                0.0
            };
            let after = if j + 1 < n {
                0.5 * (t[j + 1] - t[j]) * tail[j + 1]
            } else {
                0.0
            };
            before + after
        })
        .collect()
}

impl<'a> Integrated<'a> {
    /// The columns of `record` with the encoder `count`; `band` (for an evenly sampled record)
    /// gives the bound's force-domain residual.
    pub(super) fn new(
        record: RigidRecord<'a>,
        band: Option<&'a BandLimited>,
        count: f64,
    ) -> Result<Self, IdentifyError> {
        let (t, x, n) = (record.t, record.x, record.len());
        let stride = 5.min(n / 2);
        let dead_band = 3.0 * count;
        let direction: Vec<f64> = (0..n)
            .map(|k| {
                let (a, b) = (k.saturating_sub(stride), (k + stride).min(n - 1));
                let dx = x[b] - x[a];
                if dx.abs() > dead_band && dx != 0.0 {
                    dx.signum()
                } else {
                    0.0
                }
            })
            .collect();
        let last_motion = direction
            .iter()
            .rposition(|d| *d != 0.0)
            .ok_or(IdentifyError::NotExcited)?;
        let used = (last_motion + 1).min(n);
        let (t, x) = (&t[..used], &x[..used]);
        let x0 = x[0];
        let force = integrate(t, &record.f[..used]);
        let y = integrate(t, &force);
        let f = &record.f[..used];
        let change: Vec<f64> = (0..used)
            .map(|k| 0.25 * (f[(k + 1).min(used - 1)] - f[k.saturating_sub(1)]))
            .collect();
        let half = integrate(t, &integrate(t, &change));
        let p1: Vec<f64> = x.iter().map(|x| x - x0).collect();
        let p2 = integrate(t, &p1);
        let p3 = integrate(t, &integrate(t, &direction[..used]));
        let p4: Vec<f64> = t.iter().map(|t| 0.5 * (t - record.t[0]).powi(2)).collect();
        Ok(Self {
            record,
            band,
            count,
            used,
            moving_at_start: direction[0] != 0.0,
            each_way: each_way(&direction[..used]),
            direction,
            p1,
            p2,
            p3,
            p4,
            y,
            half,
        })
    }

    /// The fit of `columns`.
    pub(super) fn fit(&self, columns: Regressors) -> Result<Solution, IdentifyError> {
        let p = columns.count();
        let nuisance = usize::from(self.moving_at_start);
        let t0 = self.record.t[0];
        let phi = DMatrix::from_fn(self.used, p + nuisance, |k, j| {
            match (j, columns.dry, columns.constant) {
                (0, _, _) => self.p1[k],
                (1, _, _) => self.p2[k],
                (2, true, _) => self.p3[k],
                (2, false, true) | (3, true, true) => self.p4[k],
                _ => self.record.t[k] - t0,
            }
        });
        let solved = solve(&phi, &self.y).ok_or(IdentifyError::NotExcited)?;
        let covariance = self.covariance(&phi, &solved.theta, &solved.inverse_normal, columns);
        let timing = sensitivity(&solved.inverse_normal, &phi, &self.half);
        let time_s = self.record.t[..self.used].to_vec();
        Ok(Solution::of(
            solved,
            p,
            covariance,
            timing,
            time_s,
            self.y.clone(),
        ))
    }

    /// The parameters' covariance (see the module's notes).
    fn covariance(
        &self,
        phi: &DMatrix<f64>,
        theta: &[f64],
        inverse_normal: &DMatrix<f64>,
        columns: Regressors,
    ) -> Result<DMatrix<f64>, Undetermined> {
        let band = self.band.ok_or(Undetermined::Uneven)?;
        let (n, width) = phi.shape();
        let t = &self.record.t[..n];
        let dry = if columns.dry { theta[2] } else { 0.0 };
        let constant = if columns.constant {
            theta[2 + usize::from(columns.dry)]
        } else {
            0.0
        };
        let direction = band.low.zero_phase(&self.direction);
        let w: Vec<f64> = (0..n)
            .map(|k| {
                band.force[k]
                    - theta[0] * band.acceleration[k]
                    - theta[1] * band.speed[k]
                    - dry * direction[k]
                    - constant
            })
            .collect();
        let mut g = DMatrix::zeros(n, width);
        let mut position_g = DMatrix::zeros(n, width);
        for c in 0..width {
            let column: Vec<f64> = phi.column(c).iter().copied().collect();
            let once = integrate_adjoint(t, &column);
            let twice = integrate_adjoint(t, &once);
            for k in 0..n {
                g[(k, c)] = twice[k];
                position_g[(k, c)] = theta[0] * column[k] + theta[1] * once[k];
            }
        }
        let lag = (5 * correlation_lag(&w)).min(n / 3);
        let force_part =
            newey_west(inverse_normal, &g, &w, lag).ok_or(Undetermined::TooFewSamples)?;
        let smooth = band.low.zero_phase(&self.record.x[..n]);
        let above = self.record.x[..n]
            .iter()
            .zip(&smooth)
            .map(|(x, s)| (x - s).powi(2))
            .sum::<f64>()
            / n as f64;
        let variance = above.max(self.count * self.count / 12.0);
        let position_part =
            inverse_normal * position_g.tr_mul(&position_g) * inverse_normal * variance;
        Ok(force_part + position_part)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn the_adjoint_of_the_integral_is_its_transpose() {
        // ⟨C·f, g⟩ = ⟨f, Cᵀ·g⟩ on uneven steps.
        let t: Vec<f64> = (0..30)
            .map(|k| 0.01 * k as f64 + 1e-4 * (k * k) as f64)
            .collect();
        let f: Vec<f64> = (0..30).map(|k| (0.3 * k as f64).sin()).collect();
        let g: Vec<f64> = (0..30).map(|k| (0.2 * k as f64).cos() + 0.1).collect();
        let left: f64 = integrate(&t, &f).iter().zip(&g).map(|(a, b)| a * b).sum();
        let right: f64 = f
            .iter()
            .zip(&integrate_adjoint(&t, &g))
            .map(|(a, b)| a * b)
            .sum();
        assert_relative_eq!(left, right, max_relative = 1e-12);
    }
}
