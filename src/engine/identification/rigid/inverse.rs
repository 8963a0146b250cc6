//! The inverse-dynamics least squares (IDIM-LS, Gautier and Khalil; Janot et al.): the rigid
//! model `F = m·a + fv·v + fc·sgn(v) + f0` written at the samples of the record's band-limited
//! view and solved by least squares. It needs no start at rest and holds on closed-loop records
//! of any length.
//!
//! Position and force go through the same zero-phase low-pass ([`BandLimited`]), so the filtered
//! force is `m·a + fv·v + f0` of the filtered position's derivatives exactly; the direction
//! column `sgn(v)` goes through it too, so that `fc` sees the filter as the force does. Samples
//! where the speed is below the zero-speed level, or near enough to a reversal or a stop that the
//! filtered direction differs from ±1 by more than 0.02, are left out (there a stuck axis is held
//! by a friction the model does not know), and so are the samples the filter's ends reach. The
//! rows are decimated to about four per cut-off period (the filtered signals hold nothing above
//! twice the cut-off). The bound is Newey–West's on the filtered residuals
//! ([`regression`](super::regression)).

use nalgebra::DMatrix;

use super::options::{IdentifyError, Undetermined};
use super::record::{BandLimited, Regressors, RigidRecord, Solution, each_way};
use super::regression::{correlation_lag, newey_west, sensitivity, solve};

/// The rows the regression may use: the samples kept and their filtered direction.
#[derive(Clone, Debug)]
pub(super) struct Inverse<'a> {
    record: RigidRecord<'a>,
    band: &'a BandLimited,
    rows: Vec<usize>,
    direction: Vec<f64>,
    /// Kept rows moving each way.
    pub(super) each_way: (usize, usize),
    /// Every how many samples a row is kept.
    pub(super) decimation: usize,
}

impl<'a> Inverse<'a> {
    /// The rows of `record`'s view `band`.
    pub(super) fn new(record: RigidRecord<'a>, band: &'a BandLimited) -> Self {
        let n = record.len();
        let sign = band.direction();
        let filtered = band.low.zero_phase(&sign);
        let decimation = ((0.25 / (band.cutoff.hz * record.dt)).floor() as usize).max(1);
        let settle = band.low.settle;
        let rows: Vec<usize> = (settle..n.saturating_sub(settle))
            .step_by(decimation)
            .filter(|&k| sign[k] != 0.0 && (filtered[k] - sign[k]).abs() <= 0.02)
            .collect();
        let kept: Vec<f64> = rows.iter().map(|&k| sign[k]).collect();
        Self {
            record,
            band,
            each_way: each_way(&kept),
            rows,
            direction: filtered,
            decimation,
        }
    }

    /// The fit of `columns`.
    pub(super) fn fit(&self, columns: Regressors) -> Result<Solution, IdentifyError> {
        let p = columns.count();
        if self.rows.len() < 10 * p {
            return Err(IdentifyError::NotExcited);
        }
        let b = self.band;
        let phi = DMatrix::from_fn(self.rows.len(), p, |i, j| {
            let k = self.rows[i];
            match (j, columns.dry) {
                (0, _) => b.acceleration[k],
                (1, _) => b.speed[k],
                (2, true) => self.direction[k],
                _ => 1.0,
            }
        });
        let y: Vec<f64> = self.rows.iter().map(|&k| b.force[k]).collect();
        let solved = solve(&phi, &y).ok_or(IdentifyError::NotExcited)?;
        let residual: Vec<f64> = y.iter().zip(&solved.fitted).map(|(a, f)| a - f).collect();
        let lag = 5 * correlation_lag(&residual);
        let covariance = newey_west(
            &solved.inverse_normal,
            &phi,
            &residual,
            lag.min(self.rows.len() / 3),
        )
        .ok_or(Undetermined::TooFewSamples);
        // Half a sample of the force: the rows lie within the record, away from its ends.
        let half: Vec<f64> = self
            .rows
            .iter()
            .map(|&k| {
                0.25 * (b.force[(k + 1).min(b.force.len() - 1)] - b.force[k.saturating_sub(1)])
            })
            .collect();
        let timing = sensitivity(&solved.inverse_normal, &phi, &half);
        let time_s = self.rows.iter().map(|&k| self.record.t[k]).collect();
        Ok(Solution::of(solved, p, covariance, timing, time_s, y))
    }
}
