//! The load mode's frequency and damping from the ringing a load signal records after a move.
//!
//! When the move has ended and the loop holds the motor, the load rings freely at its mode. A
//! recorded load signal (the load position \[m], an accelerometer on the load [m/s²], or the
//! deflection `x2 − x1` \[m]) from a time `from_s` to the record's end is fitted with one damped
//! mode over a straight line,
//! `y(t) = offset + slope·τ + A·e^{−ζωn·τ}·cos(ωd·τ + φ)`, `τ = t − from_s`,
//! `ωd = ωn·√(1 − ζ²)`. The line absorbs what is not the mode: the signal's zero (a load position
//! rings around the target, a deflection around the spring's stretch) and the slow settling of
//! the motor under its loop, to first order. It is not a model of another mode: start the window
//! where the loop's own, better damped modes have died out (a few of their time constants after
//! the move's end), or their tail biases the fit.
//!
//! **The start** is the textbook reading of a ringing. The signal less its least-squares line
//! crosses zero every half damped period: outside a noise band (four times the noise's standard
//! deviation, estimated from the second differences, and at least one quantisation step) a
//! crossing counts only when the signal passes from one side of the band to the other, so noise
//! near zero makes no crossing. The longest run of regularly spaced crossings is the ringing
//! above the noise; its spacing gives `ωd`. The extremes between its crossings (the tops of
//! parabolas fitted to the samples near each) decay as the envelope `e^{−ζωn·τ}`: the slope of
//! their logarithms over time, weighted by their squares (the noise's share of a peak is
//! `σ/a`), is the decay rate `ζωn`, and the logarithmic decrement per period `δ = ζωn·2π/ωd` gives
//! `ζ = δ/√(4π² + δ²)`. The line, the amplitude and the phase then follow by linear least
//! squares at that decay and frequency; the crossings and peaks are read a second time around
//! that line, which is closer to the signal's zero than the first.
//!
//! **The fit** refines all six parameters together by Levenberg–Marquardt
//! ([`super::least_squares`]), with `ωn` and `ζ` as logarithms so that their 95 % bounds
//! (`1.96` standard errors from the fit's covariance) are relative, like the flexible model's
//! ([`super::flexible`]), and the mode's amplitude as its cosine and sine parts, so that the
//! fit is linear in them. The start's figures are kept beside the fit's as a cross-check.
//!
//! This is not the frequency-response identification of the two-mass model ([`super::flexible`]):
//! it gives one mode's frequency and damping, not the masses and the stiffness. The mode is the
//! closed loop's: a loop holding the motor by a dynamic stiffness `Z` lowers the load's
//! `√(k/m2)` by about `½·Re(k/Z)` and adds about `½·Im(−k/Z)` to its damping ratio (a stiff
//! industrial cascade on the paper's axis: −1 % and +0.016), and a soft loop may have no mode
//! near it at all. Dry friction that holds the motor at times makes the ringing nonlinear.

use std::f64::consts::TAU;

use nalgebra::{Matrix3, Matrix4, Vector3, Vector4};
use thiserror::Error;

use super::flexible::Estimate;
use super::least_squares::{self, Budget, Options};
use super::statistics::{median, white_noise_rms};

/// Fewest samples in the window.
const MIN_SAMPLES: usize = 24;
/// Fewest zero crossings of the ringing above the noise: three periods.
const MIN_CROSSINGS: usize = 6;
/// Fewest periods the window must span.
const MIN_PERIODS: f64 = 3.0;
/// A spacing of crossings is regular within this share of the median spacing.
const REGULAR_SPACING: f64 = 0.4;
/// The noise band's half-width in standard deviations of the noise.
const NOISE_BAND_SIGMAS: f64 = 4.0;
/// Largest damping ratio read as a ringing mode.
const MAX_DAMPING_RATIO: f64 = 0.5;
/// Smallest damping ratio the fit starts from (a start at 0 has no logarithm).
const MIN_START_DAMPING_RATIO: f64 = 1e-4;

/// The textbook reading of the ringing: the fit's start, kept as a cross-check of the fit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Decrement {
    /// The damped frequency `ωd/2π` from the mean spacing of the zero crossings \[Hz].
    pub damped_frequency_hz: f64,
    /// The logarithmic decrement per period `δ = ln(aₖ/aₖ₊₁)` of successive peaks a period
    /// apart, from the envelope's decay rate fitted to all the peaks [-].
    pub logarithmic_decrement: f64,
    /// `ζ = δ/√(4π² + δ²)` [-].
    pub damping_ratio: f64,
    /// The undamped natural frequency `fd/√(1 − ζ²)` \[Hz].
    pub frequency_hz: f64,
    /// Zero crossings of the ringing above the noise (the longest regular run) [-].
    pub crossings: usize,
    /// Peaks between them whose decay gave `δ` [-].
    pub peaks: usize,
}

/// The load mode fitted to the ringing.
#[derive(Clone, Debug, PartialEq)]
pub struct RingingFit {
    /// The undamped natural frequency `ωn/2π` \[Hz].
    pub frequency_hz: Estimate,
    /// The damped frequency `ωd/2π = ωn·√(1 − ζ²)/2π` \[Hz].
    pub damped_frequency_hz: Estimate,
    /// The damping ratio `ζ` [-].
    pub damping_ratio: Estimate,
    /// The mode's amplitude `A` at `from_s`, in the signal's unit.
    pub amplitude: Estimate,
    /// The mode's phase `φ` at `from_s` \[rad].
    pub phase_rad: f64,
    /// The line's value at `from_s`, in the signal's unit.
    pub offset: f64,
    /// The line's slope, in the signal's unit per second.
    pub slope_per_s: f64,
    /// Where the window starts \[s].
    pub from_s: f64,
    /// The window's length, `from_s` to the record's last sample \[s].
    pub window_s: f64,
    /// Samples in the window [-].
    pub samples: usize,
    /// Periods of ringing above the noise, between the first and the last crossing the start
    /// used [-].
    pub periods: f64,
    /// The noise band's half-width, in the signal's unit: four standard deviations of the
    /// noise, at least one quantisation step.
    pub noise_band: f64,
    /// RMS of the fit's residuals relative to the amplitude `A` [-]: the noise-to-ringing
    /// ratio when the model fits.
    pub relative_residual_rms: f64,
    /// The start from the crossings and the peaks.
    pub decrement: Decrement,
    /// Iterations of the fit.
    pub iterations: usize,
    /// Whether the fit converged (rather than running out of iterations).
    pub converged: bool,
}

impl RingingFit {
    /// The fitted model at `t_s` \[s], in the signal's unit.
    #[cfg(test)]
    #[must_use]
    fn model_at(&self, t_s: f64) -> f64 {
        let tau = t_s - self.from_s;
        let wn = TAU * self.frequency_hz.value;
        let wd = TAU * self.damped_frequency_hz.value;
        let zeta = self.damping_ratio.value;
        self.offset
            + self.slope_per_s * tau
            + self.amplitude.value * (-zeta * wn * tau).exp() * (wd * tau + self.phase_rad).cos()
    }
}

/// Why a load signal's ringing cannot be read; each says what to change in the record.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum RingingError {
    /// The time and the signal columns differ in length.
    #[error(
        "the time column has {time} samples and the signal {signal}: give both columns over the \
         same samples"
    )]
    LengthMismatch {
        /// Samples of the time column.
        time: usize,
        /// Samples of the signal.
        signal: usize,
    },
    /// A value is NaN or infinite.
    #[error("the {column} is not finite at sample {index}: remove or repair that sample")]
    NotFinite {
        /// "time column", "signal" or "window start".
        column: &'static str,
        /// The sample.
        index: usize,
    },
    /// The time does not increase.
    #[error(
        "the time does not increase at sample {index} ({previous_s} s, then {t_s} s): sort the \
         record by time and remove repeated samples"
    )]
    TimeNotIncreasing {
        /// The sample.
        index: usize,
        /// The time before it \[s].
        previous_s: f64,
        /// Its time \[s].
        t_s: f64,
    },
    /// Too few samples after `from_s`.
    #[error(
        "{samples} samples from {from_s} s to the record's end at {end_s} s, at least \
         {MIN_SAMPLES} needed: record longer after the move, or start the window earlier"
    )]
    TooFewSamples {
        /// Samples in the window.
        samples: usize,
        /// The window's start \[s].
        from_s: f64,
        /// The record's last time \[s].
        end_s: f64,
    },
    /// The window spans fewer than three periods of the ringing.
    #[error(
        "the window from {from_s} s holds {periods:.1} periods of the {frequency_hz:.3} Hz \
         ringing ({window_s:.4} s), at least 3 needed: record longer after the move, or start \
         the window earlier"
    )]
    TooShort {
        /// The window's start \[s].
        from_s: f64,
        /// Its length \[s].
        window_s: f64,
        /// The ringing's damped frequency read from its crossings \[Hz].
        frequency_hz: f64,
        /// Periods in the window.
        periods: f64,
    },
    /// No ringing above the noise: too few regular zero crossings.
    #[error(
        "after {from_s} s the signal crosses its mean regularly {crossings} times beyond its \
         noise band of ±{noise_band:.3e}, at least {MIN_CROSSINGS} (three periods) needed: the \
         ringing is below the noise or the quantisation, or damped out within three periods; \
         record the load signal finer or with less noise, make the ringing larger (a harder \
         move), or start the window earlier"
    )]
    NoOscillation {
        /// The window's start \[s].
        from_s: f64,
        /// The longest run of regularly spaced crossings.
        crossings: usize,
        /// The band's half-width, in the signal's unit.
        noise_band: f64,
    },
    /// The peaks grow: not a free ringing.
    #[error(
        "the ringing's peaks grow (logarithmic decrement {decrement:.4} per period): it is not \
         the free ringing of a damped mode; start the window after the move has ended, or check \
         that the loop is stable"
    )]
    NotDecaying {
        /// The logarithmic decrement per period [-].
        decrement: f64,
    },
    /// The peaks fall too fast for a lightly damped mode.
    #[error(
        "the ringing decays with a damping ratio of {damping_ratio:.3} (logarithmic decrement \
         {decrement:.3} per period), at least {MAX_DAMPING_RATIO}: too damped to be read as one \
         mode's ringing (overdamped, or not a mode: friction, a move still under way); start \
         the window after the move has ended, or identify the mode from a frequency response"
    )]
    Overdamped {
        /// The damping ratio [-].
        damping_ratio: f64,
        /// The logarithmic decrement per period [-].
        decrement: f64,
    },
}

/// Fits the load mode to the ringing of `signal` (sampled at the times `t_s` \[s]) from `from_s`
/// \[s] to the record's end (see the module's notes).
///
/// # Errors
/// A record from which no mode can be read, with what to change in it.
pub fn load_mode_from_ringing(
    t_s: &[f64],
    signal: &[f64],
    from_s: f64,
) -> Result<RingingFit, RingingError> {
    let w = window(t_s, signal, from_s)?;
    // First read around the signal's least-squares line, then around the line fitted with the
    // mode (unless that reads fewer crossings).
    let first = read_ringing(&w, straight_line(&w.tau, &w.y))?;
    let line = linear_fit(&w, &first)?;
    let decrement = read_ringing(&w, (line[0], line[1]))
        .ok()
        .filter(|second| second.crossings >= first.crossings)
        .unwrap_or(first);
    let start = linear_fit(&w, &decrement)?;
    refine(&w, &decrement, start)
}

/// The samples from the window's start, times from it.
struct FitSamples {
    /// The window's start \[s].
    from_s: f64,
    /// Times from `from_s` \[s].
    tau: Vec<f64>,
    /// The signal.
    y: Vec<f64>,
    /// The noise band's half-width, in the signal's unit.
    band: f64,
}

impl FitSamples {
    /// Its length \[s].
    fn length_s(&self) -> f64 {
        self.tau.last().copied().unwrap_or(0.0)
    }
}

/// The window from `from_s`, checked.
fn window(t_s: &[f64], signal: &[f64], from_s: f64) -> Result<FitSamples, RingingError> {
    if t_s.len() != signal.len() {
        return Err(RingingError::LengthMismatch {
            time: t_s.len(),
            signal: signal.len(),
        });
    }
    if !from_s.is_finite() {
        return Err(RingingError::NotFinite {
            column: "window start",
            index: 0,
        });
    }
    for (column, values) in [("time column", t_s), ("signal", signal)] {
        if let Some(index) = values.iter().position(|v| !v.is_finite()) {
            return Err(RingingError::NotFinite { column, index });
        }
    }
    if let Some(index) = (1..t_s.len()).find(|&i| t_s[i] <= t_s[i - 1]) {
        return Err(RingingError::TimeNotIncreasing {
            index,
            previous_s: t_s[index - 1],
            t_s: t_s[index],
        });
    }
    let first = t_s.partition_point(|&t| t < from_s);
    let samples = t_s.len() - first;
    if samples < MIN_SAMPLES {
        return Err(RingingError::TooFewSamples {
            samples,
            from_s,
            end_s: t_s.last().copied().unwrap_or(f64::NAN),
        });
    }
    let y = signal[first..].to_vec();
    Ok(FitSamples {
        from_s,
        tau: t_s[first..].iter().map(|t| t - from_s).collect(),
        band: noise_band(&y),
        y,
    })
}

/// The noise band's half-width: [`NOISE_BAND_SIGMAS`] standard deviations of the noise, from
/// the median absolute second difference (`√6·σ` for white noise, little of a ringing sampled
/// many times a period), at least the smallest step of a quantised signal, and at least a part
/// in 10⁹ of the signal so that rounding makes no crossing.
fn noise_band(y: &[f64]) -> f64 {
    let sigma = white_noise_rms(y);
    let step = y
        .windows(2)
        .map(|w| (w[1] - w[0]).abs())
        .filter(|d| *d > 0.0)
        .fold(f64::INFINITY, f64::min);
    let largest = y.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let step = if step.is_finite() { step } else { 0.0 };
    (NOISE_BAND_SIGMAS * sigma).max(step).max(1e-9 * largest)
}

/// The least-squares line `(offset, slope)` through `(τ, y)`.
fn straight_line(tau: &[f64], y: &[f64]) -> (f64, f64) {
    let n = tau.len() as f64;
    let (mean_t, mean_y) = (tau.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let (mut stt, mut sty) = (0.0, 0.0);
    for (t, v) in tau.iter().zip(y) {
        stt += (t - mean_t) * (t - mean_t);
        sty += (t - mean_t) * (v - mean_y);
    }
    let slope = if stt > 0.0 { sty / stt } else { 0.0 };
    (mean_y - slope * mean_t, slope)
}

/// Reads the crossings and the peaks of the window's signal less `line` `(offset, slope)` (see
/// the module's notes).
fn read_ringing(w: &FitSamples, line: (f64, f64)) -> Result<Decrement, RingingError> {
    let e: Vec<f64> = w
        .tau
        .iter()
        .zip(&w.y)
        .map(|(t, v)| v - line.0 - line.1 * t)
        .collect();
    let all = crossings(&w.tau, &e, w.band);
    let run = regular_run(&all);
    let no_oscillation = |crossings| RingingError::NoOscillation {
        from_s: w.from_s,
        crossings,
        noise_band: w.band,
    };
    if run.len() < 2 {
        return Err(no_oscillation(run.len()));
    }
    // The half period: the slope of the crossings' times over their count.
    let counts: Vec<f64> = (0..run.len()).map(|k| k as f64).collect();
    let damped_frequency_hz = 0.5 / straight_line(&counts, run).1;
    let periods = w.length_s() * damped_frequency_hz;
    if periods < MIN_PERIODS {
        return Err(RingingError::TooShort {
            from_s: w.from_s,
            window_s: w.length_s(),
            frequency_hz: damped_frequency_hz,
            periods,
        });
    }
    if run.len() < MIN_CROSSINGS {
        return Err(no_oscillation(run.len()));
    }
    let peaks = peaks(&w.tau, &e, run);
    let (rate, standard_error) = decay_rate(&peaks);
    let decrement = rate / damped_frequency_hz;
    // Growth beyond three standard errors is no free ringing; a decay within them of zero is
    // an undamped mode read through the noise.
    if decrement < -3.0 * standard_error / damped_frequency_hz {
        return Err(RingingError::NotDecaying { decrement });
    }
    let damping_ratio = decrement / (TAU * TAU + decrement * decrement).sqrt();
    if !damping_ratio.is_finite() || damping_ratio >= MAX_DAMPING_RATIO {
        return Err(RingingError::Overdamped {
            damping_ratio,
            decrement,
        });
    }
    let start_ratio = damping_ratio.max(MIN_START_DAMPING_RATIO);
    Ok(Decrement {
        damped_frequency_hz,
        logarithmic_decrement: decrement,
        damping_ratio,
        frequency_hz: damped_frequency_hz / (1.0 - start_ratio * start_ratio).sqrt(),
        crossings: run.len(),
        peaks: peaks.len(),
    })
}

/// The times at which `e` passes from one side of `±band` to the other, each where the straight
/// line between the last sample beyond the band on one side and the first on the other crosses
/// zero.
fn crossings(tau: &[f64], e: &[f64], band: f64) -> Vec<f64> {
    let mut out = Vec::new();
    // Whether the last sample beyond the band was above it, and its index.
    let mut last: Option<(bool, usize)> = None;
    for (i, &v) in e.iter().enumerate() {
        if v.abs() <= band {
            continue;
        }
        let above = v > 0.0;
        if let Some((was_above, j)) = last
            && was_above != above
        {
            // On the straight line between the two samples beyond the band: noise inside it
            // changes the sign at random, and the last change lags more as the ringing decays.
            let share = e[j] / (e[j] - v);
            out.push(tau[j] + share * (tau[i] - tau[j]));
        }
        last = Some((above, i));
    }
    out
}

/// The longest run of crossings whose spacings are within [`REGULAR_SPACING`] of the median
/// spacing: the ringing above the noise (its tail in the noise, or a start still under the
/// move, spaces them irregularly).
fn regular_run(crossings: &[f64]) -> &[f64] {
    if crossings.len() < 3 {
        return crossings;
    }
    let spacings: Vec<f64> = crossings.windows(2).map(|w| w[1] - w[0]).collect();
    let typical = median(&mut spacings.clone());
    let regular = |s: f64| (s - typical).abs() <= REGULAR_SPACING * typical;
    let (mut best, mut from) = ((0, 0), 0);
    for (i, s) in spacings.iter().enumerate() {
        if !regular(*s) {
            from = i + 1;
        } else if i + 1 - from > best.1 - best.0 {
            best = (from, i + 1);
        }
    }
    &crossings[best.0..=best.1]
}

/// The extreme of `e` between each two successive crossings: `(time [s], |value|)`, the top of
/// the parabola fitted by least squares to the samples within an eighth of a period of the
/// largest. Its noise is averaged over those samples (a largest sample is biased up by the
/// noise), and its shape's bias is the same share of every peak, which the decay rate does not
/// see.
fn peaks(tau: &[f64], e: &[f64], crossings: &[f64]) -> Vec<(f64, f64)> {
    crossings
        .windows(2)
        .filter_map(|w| {
            let (from, to) = (
                tau.partition_point(|&t| t <= w[0]),
                tau.partition_point(|&t| t < w[1]),
            );
            let i = (from..to).max_by(|&a, &b| e[a].abs().total_cmp(&e[b].abs()))?;
            let (centre, sign, reach) = (tau[i], e[i].signum(), 0.25 * (w[1] - w[0]));
            let near = tau.partition_point(|&t| t < centre - reach)
                ..tau.partition_point(|&t| t <= centre + reach);
            let mut normal = Matrix3::zeros();
            let mut right = Vector3::zeros();
            for k in near {
                let x = (tau[k] - centre) / reach;
                let row = Vector3::new(1.0, x, x * x);
                normal += row * row.transpose();
                right += row * (sign * e[k]);
            }
            let top = normal
                .cholesky()
                .map(|c| c.solve(&right))
                .filter(|q| q[2] < 0.0)
                .map(|q| {
                    let x = -q[1] / (2.0 * q[2]);
                    (centre + x * reach, q[0] + q[1] * x + q[2] * x * x)
                })
                .filter(|(t, _)| (t - centre).abs() <= reach);
            Some(top.unwrap_or((centre, e[i].abs())))
        })
        .filter(|(_, a)| *a > 0.0)
        .collect()
}

/// The envelope's decay rate `ζωn` [1/s] and its standard error, from the slope of the peaks'
/// logarithms over time weighted by their squares.
fn decay_rate(peaks: &[(f64, f64)]) -> (f64, f64) {
    let weights: Vec<f64> = peaks.iter().map(|(_, a)| a * a).collect();
    let total: f64 = weights.iter().sum();
    let mean = |f: &dyn Fn(&(f64, f64)) -> f64| {
        peaks
            .iter()
            .zip(&weights)
            .map(|(p, w)| w * f(p))
            .sum::<f64>()
            / total
    };
    let (mean_t, mean_l) = (mean(&|p| p.0), mean(&|p| p.1.ln()));
    let (mut stt, mut stl) = (0.0, 0.0);
    for ((t, a), w) in peaks.iter().zip(&weights) {
        stt += w * (t - mean_t) * (t - mean_t);
        stl += w * (t - mean_t) * (a.ln() - mean_l);
    }
    let slope = stl / stt;
    let squares: f64 = peaks
        .iter()
        .zip(&weights)
        .map(|((t, a), w)| w * (a.ln() - mean_l - slope * (t - mean_t)).powi(2))
        .sum();
    let dof = peaks.len().saturating_sub(2).max(1) as f64;
    (-slope, (squares / dof / stt).sqrt())
}

/// The line and the mode's cosine and sine parts `[offset, slope, c, s]` by linear least
/// squares at the decay and frequency of `d`, `y ≈ offset + slope·τ + e^{−ζωn·τ}·(c·cos ωd·τ +
/// s·sin ωd·τ)`.
fn linear_fit(w: &FitSamples, d: &Decrement) -> Result<[f64; 4], RingingError> {
    let rate = TAU * d.frequency_hz * d.damping_ratio.max(MIN_START_DAMPING_RATIO);
    let wd = TAU * d.damped_frequency_hz;
    let mut normal = Matrix4::zeros();
    let mut right = Vector4::zeros();
    for (t, v) in w.tau.iter().zip(&w.y) {
        let envelope = (-rate * t).exp();
        let row = Vector4::new(
            1.0,
            *t,
            envelope * (wd * t).cos(),
            envelope * (wd * t).sin(),
        );
        normal += row * row.transpose();
        right += row * *v;
    }
    // Regular crossings of a mode damped below [`MAX_DAMPING_RATIO`] make the four columns
    // independent; a singular matrix means a decay too fast to see.
    normal
        .cholesky()
        .map(|c| {
            let x = c.solve(&right);
            [x[0], x[1], x[2], x[3]]
        })
        .ok_or(RingingError::Overdamped {
            damping_ratio: d.damping_ratio,
            decrement: d.logarithmic_decrement,
        })
}

/// The model `offset + slope·τ + e^{−ζωn·τ}·(c·cos ωd·τ + s·sin ωd·τ)` of the parameters
/// `[offset, slope, ln ωn, ln ζ, c, s]` at `τ`; NaN for `ζ > 1`, so that the fit refuses it.
fn model(theta: &[f64], tau: f64) -> f64 {
    let (wn, zeta) = (theta[2].exp(), theta[3].exp());
    let wd = wn * (1.0 - zeta * zeta).sqrt();
    theta[0]
        + theta[1] * tau
        + (-zeta * wn * tau).exp() * (theta[4] * (wd * tau).cos() + theta[5] * (wd * tau).sin())
}

/// Refines the start `[offset, slope, c, s]` at the decrement's frequency and damping by
/// Levenberg–Marquardt on all six parameters, and reads the figures and their bounds.
fn refine(w: &FitSamples, d: &Decrement, start: [f64; 4]) -> Result<RingingFit, RingingError> {
    // The fit runs on the signal less its start line, in units of the start's amplitude, so
    // that every parameter is of order one.
    let scale = start[2].hypot(start[3]);
    if !(scale > 0.0 && scale.is_finite()) {
        return Err(RingingError::NoOscillation {
            from_s: w.from_s,
            crossings: d.crossings,
            noise_band: w.band,
        });
    }
    let scaled: Vec<f64> = w
        .tau
        .iter()
        .zip(&w.y)
        .map(|(t, v)| (v - start[0] - start[1] * t) / scale)
        .collect();
    let theta = [
        0.0,
        0.0,
        (TAU * d.frequency_hz).ln(),
        d.damping_ratio.max(MIN_START_DAMPING_RATIO).ln(),
        start[2] / scale,
        start[3] / scale,
    ];
    let minimum = least_squares::minimise(
        |theta, out| {
            out.clear();
            out.extend(w.tau.iter().zip(&scaled).map(|(t, v)| model(theta, *t) - v));
        },
        &theta,
        Options::default(),
        Budget::default(),
    );
    let p = &minimum.parameters;
    let (wn, zeta) = (p[2].exp(), p[3].exp());
    let amplitude = p[4].hypot(p[5]);
    if !(zeta < MAX_DAMPING_RATIO && wn.is_finite() && amplitude > 0.0) {
        return Err(RingingError::Overdamped {
            damping_ratio: zeta,
            decrement: TAU * zeta / (1.0 - zeta * zeta).max(0.0).sqrt(),
        });
    }
    let covariance = minimum.covariance();
    // A figure whose logarithm has `gradient` in the parameters, with its 95 % bound.
    let estimate = |value: f64, gradient: [f64; 6]| {
        Estimate::from_covariance(value, covariance.as_ref(), &gradient)
    };
    // d ln ωd / d ln ζ.
    let squeeze = -zeta * zeta / (1.0 - zeta * zeta);
    let a2 = amplitude * amplitude;
    let rms = (minimum.sum_of_squares() / w.tau.len() as f64).sqrt();
    Ok(RingingFit {
        frequency_hz: estimate(wn / TAU, [0.0, 0.0, 1.0, 0.0, 0.0, 0.0]),
        damped_frequency_hz: estimate(
            wn * (1.0 - zeta * zeta).sqrt() / TAU,
            [0.0, 0.0, 1.0, squeeze, 0.0, 0.0],
        ),
        damping_ratio: estimate(zeta, [0.0, 0.0, 0.0, 1.0, 0.0, 0.0]),
        amplitude: estimate(
            amplitude * scale,
            [0.0, 0.0, 0.0, 0.0, p[4] / a2, p[5] / a2],
        ),
        // `c·cos ωd·τ + s·sin ωd·τ = A·cos(ωd·τ + φ)` with `φ = atan2(−s, c)`.
        phase_rad: (-p[5]).atan2(p[4]),
        offset: start[0] + p[0] * scale,
        slope_per_s: start[1] + p[1] * scale,
        from_s: w.from_s,
        window_s: w.length_s(),
        samples: w.tau.len(),
        periods: 0.5 * d.crossings.saturating_sub(1) as f64,
        noise_band: w.band,
        relative_residual_rms: rms / amplitude,
        decrement: *d,
        iterations: minimum.iterations,
        converged: minimum.converged,
    })
}

#[cfg(test)]
mod tests;
