//! The record both rigid methods read, checked ([`RigidRecord`]), its band-limited view (the
//! filtered position and force, speed, acceleration and their peaks: [`BandLimited`]), and what
//! a method hands back ([`Solution`]). It chooses no method and judges no fit.

use nalgebra::DMatrix;

use super::filter::{Cutoff, LowPass, central_differences};
use super::options::{IdentifyError, Undetermined, ZERO_SPEED_SHARE};
use super::regression::Solved;

/// Sampling within this share of the mean step counts as even [-].
const EVEN_SHARE: f64 = 0.01;

/// A record of time \[s], position and force, checked: equal lengths, at least 10 samples,
/// finite, time increasing.
#[derive(Clone, Copy, Debug)]
pub(super) struct RigidRecord<'a> {
    pub(super) t: &'a [f64],
    pub(super) x: &'a [f64],
    pub(super) f: &'a [f64],
    /// The mean sample time \[s].
    pub(super) dt: f64,
    /// Whether every step is within 1 % of the mean.
    pub(super) even: bool,
}

impl<'a> RigidRecord<'a> {
    /// The record, checked.
    pub(super) fn new(t: &'a [f64], x: &'a [f64], f: &'a [f64]) -> Result<Self, IdentifyError> {
        let n = t.len();
        if n < 10 || x.len() != n || f.len() != n {
            return Err(IdentifyError::TooShort(n.min(x.len()).min(f.len())));
        }
        for (column, values) in [("time", t), ("position", x), ("force", f)] {
            if let Some(sample) = values.iter().position(|v| !v.is_finite()) {
                return Err(IdentifyError::NotFinite { column, sample });
            }
        }
        if let Some(k) = t.windows(2).position(|w| w[1] <= w[0]) {
            return Err(IdentifyError::TimeNotIncreasing(k + 1));
        }
        let dt = (t[n - 1] - t[0]) / (n - 1) as f64;
        let even = t
            .windows(2)
            .all(|w| ((w[1] - w[0]) - dt).abs() <= EVEN_SHARE * dt);
        Ok(Self { t, x, f, dt, even })
    }

    /// Samples.
    pub(super) fn len(&self) -> usize {
        self.t.len()
    }
}

/// The record through the zero-phase low-pass: position and force filtered alike, speed and
/// acceleration by central differences of the filtered position.
#[derive(Clone, Debug)]
pub(super) struct BandLimited {
    pub(super) low: LowPass,
    pub(super) cutoff: Cutoff,
    pub(super) force: Vec<f64>,
    pub(super) speed: Vec<f64>,
    pub(super) acceleration: Vec<f64>,
    /// The peaks of |speed|, |acceleration| and |force| away from the ends.
    pub(super) peaks: Peaks,
    /// The speed below which the direction of motion is ambiguous: [`ZERO_SPEED_SHARE`] of the
    /// peak speed, at least 3 counts per cut-off period.
    pub(super) zero_speed: f64,
}

/// A record's peak speed, acceleration and force (in the record's units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Peaks {
    /// Peak |speed| (m/s or rad/s).
    pub speed: f64,
    /// Peak |acceleration| (m/s² or rad/s²).
    pub acceleration: f64,
    /// Peak |force| (N or N·m).
    pub force: f64,
}

impl BandLimited {
    /// The view of an evenly sampled `record` at `cutoff`; `count` is the encoder count.
    pub(super) fn new(record: &RigidRecord<'_>, cutoff: Cutoff, count: f64) -> Self {
        let low = LowPass::butterworth(cutoff.hz, record.dt);
        let position = low.zero_phase(record.x);
        let force = low.zero_phase(record.f);
        let (speed, acceleration) = central_differences(&position, record.dt);
        let n = record.len();
        let inner = low.settle.min(n / 4)..n - low.settle.min(n / 4);
        let peak = |v: &[f64]| v[inner.clone()].iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        let peaks = Peaks {
            speed: peak(&speed),
            acceleration: peak(&acceleration),
            force: peak(&force),
        };
        let zero_speed = (ZERO_SPEED_SHARE * peaks.speed).max(3.0 * count * cutoff.hz);
        Self {
            low,
            cutoff,
            force,
            speed,
            acceleration,
            peaks,
            zero_speed,
        }
    }

    /// The direction of motion at each sample: the sign of the speed, 0 below
    /// [`Self::zero_speed`].
    pub(super) fn direction(&self) -> Vec<f64> {
        self.speed
            .iter()
            .map(|v| {
                if v.abs() > self.zero_speed {
                    v.signum()
                } else {
                    0.0
                }
            })
            .collect()
    }
}

/// Which parameters a regression fits: always `m` and `fv`, then `fc` and `f0` if asked.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Regressors {
    pub(super) dry: bool,
    pub(super) constant: bool,
}

impl Regressors {
    /// How many parameters.
    pub(super) fn count(self) -> usize {
        2 + usize::from(self.dry) + usize::from(self.constant)
    }
}

/// Moving samples in each direction (positive, negative) of a direction column.
pub(super) fn each_way(direction: &[f64]) -> (usize, usize) {
    direction.iter().fold((0, 0), |(p, m), d| {
        if *d > 0.0 {
            (p + 1, m)
        } else if *d < 0.0 {
            (p, m + 1)
        } else {
            (p, m)
        }
    })
}

/// A method's fit: the parameters (`m`, `fv`, then `fc` and `f0` as fitted), their covariance
/// or why there is none, and the two sides of the fitted equation.
#[derive(Clone, Debug)]
pub(super) struct Solution {
    pub(super) theta: Vec<f64>,
    pub(super) covariance: Result<DMatrix<f64>, Undetermined>,
    /// How far each parameter moves when the force moves by half a sample.
    pub(super) timing: Vec<f64>,
    pub(super) time_s: Vec<f64>,
    pub(super) measured: Vec<f64>,
    pub(super) fitted: Vec<f64>,
}

impl Solution {
    /// The solution of `solved` with `covariance`, on the rows at `time_s` whose measured side is
    /// `measured`, the parameters' shift `timing` for half a sample of the force; only the first
    /// `parameters` of `θ` are kept (the rest are nuisances).
    pub(super) fn of(
        solved: Solved,
        parameters: usize,
        covariance: Result<DMatrix<f64>, Undetermined>,
        mut timing: Vec<f64>,
        time_s: Vec<f64>,
        measured: Vec<f64>,
    ) -> Self {
        let mut theta = solved.theta;
        theta.truncate(parameters);
        timing.truncate(parameters);
        Self {
            theta,
            timing,
            covariance: covariance.map(|c| c.view((0, 0), (parameters, parameters)).into_owned()),
            time_s,
            measured,
            fitted: solved.fitted,
        }
    }

    /// RMS of measured − fitted.
    pub(super) fn residual_rms(&self) -> f64 {
        let n = self.measured.len().max(1) as f64;
        (self
            .measured
            .iter()
            .zip(&self.fitted)
            .map(|(m, f)| (m - f).powi(2))
            .sum::<f64>()
            / n)
            .sqrt()
    }

    /// RMS of measured − fitted over the RMS of measured.
    pub(super) fn relative_residual(&self) -> f64 {
        let n = self.measured.len().max(1) as f64;
        let measured = (self.measured.iter().map(|m| m * m).sum::<f64>() / n).sqrt();
        self.residual_rms() / measured.max(f64::MIN_POSITIVE)
    }
}
