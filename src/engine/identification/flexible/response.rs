//! What a flexible model is fitted to and how: the measured response and the lines the fit uses
//! ([`MeasuredResponse`], the resonances and anti-resonances it shows), a fitted figure with its
//! bound ([`Estimate`]), and a model with a sampled response ([`SampledModel`]): its residuals
//! against the measured lines, its fit by Levenberg–Marquardt
//! ([`least_squares`](crate::engine::identification::least_squares)) on the logarithms of its
//! parameters, and the RMS and the information criterion of a fit. Both models (the two-mass model and
//! the chain) stand on it; it names neither. **The drive's delay** (its computation, a current
//! loop it is not told about) is a pure delay `e^{−jωτ}` on the model, fitted with either model's
//! parameters in samples (not on its logarithm: it may be 0) and kept only where its 95 %
//! interval excludes 0 ([`fit_delay`]), so that a record without one keeps the fit without.
//!
//! **The residual** of a line is the complex logarithm of model over measurement, its real part
//! the log of the magnitude ratio and its imaginary part the phase difference, weighted by the
//! inverse of the estimate's standard deviation, `√(2·n·γ²/(1 − γ²))` for `n` averages and the
//! coherence `γ²` (capped at 0.999). A resonance and a notch then weigh as much as the mass
//! lines between them, and a noisy line less. The parameters' 95 % bounds are `1.96` standard
//! errors from the fit's covariance (in logarithms, hence relative), the derived figures' by the
//! same covariance through their gradients. The Bayesian (Schwarz) information criterion over the
//! same residuals, `L·ln(RSS/L) + p·ln(L)` for `L` residuals and `p` parameters, compares fits of
//! different orders: its penalty, `ln L` a parameter where Akaike's is 2, keeps a mode fitted to
//! noise out.

use std::f64::consts::TAU;

use realfft::num_complex::Complex64;

use super::record::{DriveSetup, OutputSignal};
use super::sampled::Sampled;
use crate::engine::identification::digits::{percent_text, quantity_text};
use crate::engine::identification::frf::Frf;
use crate::engine::identification::least_squares::{self, Budget, Covariance, Minimum, Options};
use crate::engine::identification::statistics::median;

/// The phase of `response` at each line \[deg], unwrapped: continuous from the first line, each
/// step the shortest turn (for plots that would otherwise jump at ±180°).
#[must_use]
pub fn unwrapped_phase_deg(response: &[Complex64]) -> Vec<f64> {
    let mut previous: Option<f64> = None;
    response
        .iter()
        .map(|h| {
            let raw = h.arg().to_degrees();
            let value = previous.map_or(raw, |p| p + (raw - p + 180.0).rem_euclid(360.0) - 180.0);
            previous = Some(value);
            value
        })
        .collect()
}

/// A fitted figure and its 95 % bound.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimate {
    /// The value, in the figure's unit.
    pub value: f64,
    /// Half-width of its 95 % confidence interval, relative to the value [-]; `None` where the
    /// fit cannot compute one ([`Estimate::UNDETERMINED`]).
    pub relative_95: Option<f64>,
}

/// The widest 95 % bound of a figure the record determines, relative [-]: beyond it (or without
/// a bound) the figure is shown as not determined and not applied without confirmation.
pub const DETERMINED_BOUND: f64 = 0.5;

impl Estimate {
    /// Why a bound is undetermined: the fit's information matrix `JᵀJ` is singular, so the
    /// record does not pin the parameters down apart.
    pub const UNDETERMINED: &'static str =
        "undetermined: the record does not tell this figure's parameters apart";

    /// Whether the record determines the figure: its value finite and its bound within
    /// [`DETERMINED_BOUND`].
    #[must_use]
    pub fn determined(&self) -> bool {
        self.value.is_finite() && self.relative_95.is_some_and(|b| b <= DETERMINED_BOUND)
    }

    /// `value unit ± x %`, the value with `decimals` decimals and at least four significant
    /// digits ([`figure_text`](crate::engine::identification::figure_text)), said not determined
    /// beyond [`DETERMINED_BOUND`]; `value unit, bound undetermined: …` without a bound.
    #[must_use]
    pub fn text(&self, decimals: usize, unit: &str) -> String {
        let value = quantity_text(self.value, decimals, unit);
        match self.relative_95 {
            Some(bound) if bound > DETERMINED_BOUND => {
                format!(
                    "{value} ± {} % (not determined by the record)",
                    percent_text(bound)
                )
            }
            Some(bound) => format!("{value} ± {} %", percent_text(bound)),
            None => format!("{value}, bound {}", Self::UNDETERMINED),
        }
    }

    /// The bound alone: `± x %`, or `bound undetermined`.
    #[must_use]
    pub fn bound_text(&self) -> String {
        self.relative_95.map_or_else(
            || "bound undetermined".to_owned(),
            |bound| format!("± {} %", percent_text(bound)),
        )
    }

    /// The figure `value` whose logarithm has `gradient` in the logarithms of a fit's parameters,
    /// its bound `1.96·√(gᵀ·C·g)` by the fit's `covariance` `C` (`None` without one or where
    /// it is not finite).
    pub(crate) fn from_covariance(
        value: f64,
        covariance: Option<&Covariance>,
        gradient: &[f64],
    ) -> Self {
        // A variance that is not finite is no bound (`NaN.max(0.0)` would read as a certain one).
        let relative_95 = covariance
            .and_then(|cov| cov.variance(gradient))
            .map(|variance| 1.96 * variance.sqrt());
        Self { value, relative_95 }
    }
}

impl Estimate {
    /// The estimate with its bound multiplied by `factor` (≥ 1): a bound that holds the
    /// residuals' bias as well as their noise ([`bias_factor`]).
    #[must_use]
    pub(crate) fn widened(self, factor: f64) -> Self {
        Self {
            relative_95: self.relative_95.map(|b| b * factor),
            ..self
        }
    }
}

/// Most a bound is widened for the correlation of the residuals between lines [-].
const MAX_BIAS_FACTOR: f64 = 10.0;

/// How much wider than the noise's alone a bound must be for the residuals' bias [-], ≥ 1:
/// `√((1 + ρ)/(1 − ρ))` for `ρ` the correlation of each line's residual with the next line's
/// (`residuals` as [`SampledModel::residuals`] gives them, real and imaginary part of each line
/// in turn). Noise leaves the lines' residuals about independent (`ρ` near 0, the bound the
/// covariance's); a misfit the model cannot follow (friction, a lag, a mode left out) runs over
/// many lines, and the fewer independent lines it leaves are what the bound stands on, as for a
/// first-order autoregressive error. At most [`MAX_BIAS_FACTOR`].
pub(crate) fn bias_factor(residuals: &[f64]) -> f64 {
    let power: f64 = residuals.iter().map(|r| r * r).sum();
    let next: f64 = residuals
        .iter()
        .zip(residuals.iter().skip(2))
        .map(|(a, b)| a * b)
        .sum();
    if !(power > 0.0 && next.is_finite()) {
        return 1.0;
    }
    let rho = (next / power).clamp(0.0, 1.0);
    ((1.0 + rho) / (1.0 - rho).max(1e-12))
        .sqrt()
        .min(MAX_BIAS_FACTOR)
}

/// A measured response and the lines the fit used.
#[derive(Clone, Debug, PartialEq)]
pub struct MeasuredResponse {
    /// What it measures.
    pub output: OutputSignal,
    /// The estimate at every line.
    pub frf: Frf,
    /// The fitted model at the same lines.
    pub model: Vec<Complex64>,
    /// Which lines the fit used.
    pub used: Vec<bool>,
}

/// How far a maximum (a minimum) of the measured accelerance must stand above (below) the
/// response on either side to count as a resonance (an anti-resonance) \[dB].
pub const PROMINENCE_DB: f64 = 6.0;

/// The prominent maxima and minima of `response`'s measured accelerance over its used lines
/// (smoothed over five lines): its resonances and anti-resonances \[Hz]. Prominent: standing
/// [`PROMINENCE_DB`] beyond the response on either side, and four standard deviations of the
/// difference of two smoothed levels as noisy as the extreme's (from the coherence) where that
/// is more: the largest of many lines of noise alone reaches about that, so that a noisy stretch
/// of the response adds no mode.
pub(super) fn measured_extremes(response: &MeasuredResponse) -> (Vec<f64>, Vec<f64>) {
    let frf = &response.frf;
    let lines: Vec<usize> = (0..frf.frequency_hz.len())
        .filter(|&k| response.used[k])
        .collect();
    let per_acceleration = |f: f64| match response.output {
        OutputSignal::LoadAcceleration => 1.0,
        OutputSignal::MotorPosition | OutputSignal::LoadPosition => (TAU * f).powi(2),
    };
    let level: Vec<f64> = lines
        .iter()
        .map(|&k| {
            let f = frf.frequency_hz[k];
            20.0 * (frf.response[k].norm() * per_acceleration(f)).log10()
        })
        .collect();
    let smooth: Vec<f64> = (0..level.len())
        .map(|i| {
            let window = &level[i.saturating_sub(2)..(i + 3).min(level.len())];
            window.iter().sum::<f64>() / window.len() as f64
        })
        .collect();
    // The smoothed level's standard deviation at each line [dB]: over the smoothing's five
    // lines, each 20·log10(e)/w ([`noise_weight`]: the coherence corrected for its few averages),
    // their mean's.
    let noise_db: Vec<f64> = (0..lines.len())
        .map(|i| {
            let window = &lines[i.saturating_sub(2)..(i + 3).min(lines.len())];
            let variance: f64 = window
                .iter()
                .map(|&k| (8.686 / noise_weight(frf.coherence[k], frf.averages)).powi(2))
                .sum();
            variance.sqrt() / window.len() as f64
        })
        .collect();
    let prominent = |curve: &[f64]| -> Vec<f64> {
        (1..curve.len().saturating_sub(1))
            .filter(|&i| curve[i] > curve[i - 1] && curve[i] >= curve[i + 1])
            .filter(|&i| {
                // The lowest point between this maximum and a higher one (or the end), each side.
                let side = |range: &mut dyn Iterator<Item = usize>| {
                    let mut low = (curve[i], i);
                    for j in range {
                        if curve[j] > curve[i] {
                            break;
                        }
                        if curve[j] < low.0 {
                            low = (curve[j], j);
                        }
                    }
                    low
                };
                let left = side(&mut (0..i).rev());
                let right = side(&mut (i + 1..curve.len()));
                let base = left.0.max(right.0);
                curve[i] - base >= PROMINENCE_DB.max(4.0 * std::f64::consts::SQRT_2 * noise_db[i])
            })
            .map(|i| frf.frequency_hz[lines[i]])
            .collect()
    };
    let inverted: Vec<f64> = smooth.iter().map(|v| -v).collect();
    (prominent(&smooth), prominent(&inverted))
}

/// Whether `response` counts against the current: below `below_hz` (under the first
/// anti-resonance, where every mass moves together) a position lags the force by 180° and an
/// acceleration follows it, each less the drive's hold (half a sample over `te`) and current
/// loop; a response whose lines there mostly point the other way (its sign reversed: an encoder
/// or an accelerometer mounted the other way round) does. `false` with fewer than three used
/// lines below `below_hz`.
pub(super) fn counts_against(
    response: &MeasuredResponse,
    setup: &DriveSetup,
    te: f64,
    below_hz: f64,
) -> bool {
    let frf = &response.frf;
    let expected = |f: f64| {
        let w = TAU * f;
        let lag = setup
            .current_loop_bandwidth_hz
            .map_or(0.0, |fc| (f / fc).atan());
        let sign = match response.output {
            OutputSignal::MotorPosition | OutputSignal::LoadPosition => -1.0,
            OutputSignal::LoadAcceleration => 1.0,
        };
        Complex64::from_polar(sign, -0.5 * w * te - lag)
    };
    let votes: Vec<f64> = (0..frf.frequency_hz.len())
        .filter(|&k| response.used[k] && frf.frequency_hz[k] < below_hz)
        .map(|k| {
            let h = frf.response[k];
            (h / expected(frf.frequency_hz[k])).re / h.norm().max(f64::MIN_POSITIVE)
        })
        .collect();
    votes.len() >= 3 && votes.iter().filter(|v| **v < 0.0).count() * 4 > votes.len() * 3
}

/// The misfit of `responses`' models (their `model` filled) beyond the estimate's noise [-]: the
/// RMS over the used lines of `√max(0, |rₖ|² − nₖ²)`, `rₖ` a line's `ln(model/measured)` and
/// `nₖ²` what noise alone gives it, the larger of the coherence's figure (`2/w²`, `w` its
/// [`noise_weight`]) and the residual's own scatter from line to line about it (the median of
/// `|rₖ − rₖ₊₂|²` over the 41 lines about it, over `2·ln 2`, that of white noise: noise differs from one line to the next
/// but one, a model's misfit hardly does, and the median ignores the few lines of a sharp mode
/// it misses). Over the lines the noise does not dominate ([`JUDGED_COHERENCE`]). A correct model on a noisy
/// record leaves about 0; the coherence of few averages reads high, and the scatter reads the
/// noise the record has.
pub(super) fn misfit_beyond_noise(responses: &[MeasuredResponse]) -> f64 {
    let (mut lines, mut squares) = (0usize, 0.0);
    for m in responses {
        if m.model.len() != m.frf.response.len() {
            continue;
        }
        let used: Vec<usize> = (0..m.used.len()).filter(|&k| m.used[k]).collect();
        let residual = |k: usize| (m.model[k] / m.frf.response[k]).ln();
        // |rₖ − rₖ₊₂|² at each used line but the last two, then the local median of it.
        let scatter: Vec<f64> = used
            .windows(3)
            .map(|pair| (residual(pair[2]) - residual(pair[0])).norm_sqr())
            .collect();
        for (i, &k) in used.iter().enumerate() {
            if corrected_coherence(m.frf.coherence[k], m.frf.averages) < JUDGED_COHERENCE {
                continue;
            }
            let near = &scatter[i.saturating_sub(SCATTER_LINES).min(scatter.len())
                ..(i + SCATTER_LINES + 1).min(scatter.len())];
            let floor = median(&mut near.to_vec()) / (2.0 * std::f64::consts::LN_2);
            let noise = (2.0 / noise_weight(m.frf.coherence[k], m.frf.averages).powi(2)).max(floor);
            lines += 1;
            squares += (residual(k).norm_sqr() - noise).max(0.0);
        }
    }
    (squares / lines.max(1) as f64).sqrt()
}

/// The lowest corrected coherence of a line a misfit is judged on [-]: its signal four times its
/// noise's power at least, where the logarithm's error is the coherence's.
const JUDGED_COHERENCE: f64 = 0.8;

/// Lines either side of a line over which the residual's scatter is read: a sharp mode's few
/// lines do not move the median of 41.
const SCATTER_LINES: usize = 20;

/// The [`weight`] of a line as the noise figures take it: with the coherence estimated from `n`
/// averages corrected for its bias, `(n·γ̂² − 1)/(n − 1)` (an estimate from few averages reads
/// high where the true coherence is low).
fn noise_weight(coherence: f64, averages: usize) -> f64 {
    weight(corrected_coherence(coherence, averages), averages)
}

/// The coherence estimated from `averages` averages corrected for its bias,
/// `(n·γ̂² − 1)/(n − 1)`, in `[10⁻³, 0.999]`.
fn corrected_coherence(coherence: f64, averages: usize) -> f64 {
    let n = averages.max(2) as f64;
    ((n * coherence - 1.0) / (n - 1.0)).clamp(1e-3, 0.999)
}

/// Each used line's weight, `√(2·n·γ²/(1 − γ²))`: the inverse of the standard deviation of
/// each part of the estimate's complex logarithm.
fn weight(coherence: f64, averages: usize) -> f64 {
    let g = coherence.min(0.999);
    (2.0 * averages as f64 * g / (1.0 - g)).sqrt()
}

/// A model of the axis with an exact sampled response (see [`super::sampled`]): what fitting
/// and evaluating a flexible model needs of it, written once for the two-mass model and the
/// chain.
pub(super) trait SampledModel {
    /// The sampled response of `output`, for the drive `setup` holding the current over `te`
    /// \[s].
    fn sampled(&self, output: OutputSignal, setup: &DriveSetup, te: f64) -> Sampled;

    /// The sampled response of `output` at each of `frequency_hz`.
    fn at_lines(
        &self,
        output: OutputSignal,
        setup: &DriveSetup,
        te: f64,
        frequency_hz: &[f64],
    ) -> Vec<Complex64> {
        self.sampled(output, setup, te).at_lines(te, frequency_hz)
    }

    /// The model's response at each measured response's lines, delayed by `delay_s` \[s]
    /// (`e^{−jωτ}`; 0: none).
    fn model_responses(
        &self,
        responses: &[MeasuredResponse],
        setup: &DriveSetup,
        te: f64,
        delay_s: f64,
    ) -> Vec<Vec<Complex64>> {
        responses
            .iter()
            .map(|m| {
                let lines = self.at_lines(m.output, setup, te, &m.frf.frequency_hz);
                lines
                    .into_iter()
                    .zip(&m.frf.frequency_hz)
                    .map(|(h, f)| h * delay_factor(*f, delay_s))
                    .collect()
            })
            .collect()
    }

    /// The model's weighted complex-log residuals against every response, the model delayed by
    /// `delay_s` \[s], into `out`.
    fn residuals(
        &self,
        responses: &[MeasuredResponse],
        setup: &DriveSetup,
        te: f64,
        delay_s: f64,
        out: &mut Vec<f64>,
    ) {
        out.clear();
        for m in responses {
            let sampled = self.sampled(m.output, setup, te);
            for (k, f) in m.frf.frequency_hz.iter().enumerate() {
                if !m.used[k] {
                    continue;
                }
                let z = Complex64::from_polar(1.0, TAU * f * te);
                let h = sampled.at(z) * delay_factor(*f, delay_s);
                let ratio = (h / m.frf.response[k]).ln();
                let w = weight(m.frf.coherence[k], m.frf.averages);
                out.push(w * ratio.re);
                out.push(w * ratio.im);
            }
        }
    }
}

/// How far a fitted parameter may move from its start: a factor of 10⁴ either way [-]. A fit
/// that would go further (a spring collapsing to 10⁻⁶ N/m, a mass to 400 kg) is on a model the
/// response does not support; its steps there are refused.
pub(super) const MAX_FACTOR_FROM_START: f64 = 1e4;

/// A pure delay of `delay_s` \[s] at `f` \[Hz]: `e^{−j·2πf·τ}` (1 for none).
fn delay_factor(f: f64, delay_s: f64) -> Complex64 {
    if delay_s == 0.0 {
        Complex64::new(1.0, 0.0)
    } else {
        Complex64::from_polar(1.0, -TAU * f * delay_s)
    }
}

/// The model's parameters and the delay \[s] of a fit's `theta`: with `delayed`, its last entry
/// is the delay in samples of `te` (not a logarithm: it may be 0), the others the model's.
pub(super) fn split_delay(theta: &[f64], delayed: bool, te: f64) -> (&[f64], f64) {
    match theta.split_last() {
        Some((samples, parameters)) if delayed => (parameters, samples * te),
        _ => (theta, 0.0),
    }
}

/// The minimum over `responses` of the residuals of the model `model_of(θ)` of the parameters'
/// logarithms `θ`, from `start`, each within [`MAX_FACTOR_FROM_START`] of it, within `budget`.
/// With `delayed`, `start`'s last entry is a pure delay in samples ([`split_delay`]) fitted with
/// them, within `ln 10⁴ ≈ 9.2` samples of its start.
pub(super) fn fit_logarithms<M: SampledModel>(
    responses: &[MeasuredResponse],
    (setup, te): (&DriveSetup, f64),
    (start, delayed): (&[f64], bool),
    model_of: impl Fn(&[f64]) -> M,
    budget: Budget<'_>,
) -> Minimum {
    least_squares::minimise(
        |theta, out| {
            let (parameters, delay_s) = split_delay(theta, delayed, te);
            model_of(parameters).residuals(responses, setup, te, delay_s, out);
        },
        start,
        Options {
            max_distance: MAX_FACTOR_FROM_START.ln(),
            ..Options::default()
        },
        budget,
    )
}

/// What fitting a pure delay with a model gave: kept (its 95 % interval excludes 0), or left out.
#[derive(Clone, Debug, PartialEq)]
pub(super) enum DelayFit {
    /// The delay is significant and positive: the minimum with it (its last parameter the delay
    /// in samples), its covariance and the delay \[s] with its bound.
    Kept {
        /// The minimum, the delay its last parameter.
        minimum: Box<Minimum>,
        /// Its covariance.
        covariance: Option<Covariance>,
        /// The delay \[s].
        delay_s: Estimate,
    },
    /// Left out: not significant (its 95 % interval holds 0), or the fit stopped.
    NotSignificant,
    /// Left out: significant but negative (the response leads the model by this much \[s]), which
    /// no drive does.
    Negative(f64),
}

impl DelayFit {
    /// The delay kept \[s], 0 when left out.
    pub(super) fn seconds(&self) -> f64 {
        match self {
            Self::Kept { delay_s, .. } => delay_s.value,
            Self::NotSignificant | Self::Negative(_) => 0.0,
        }
    }

    /// The delay kept with its bound, `None` when left out.
    pub(super) fn estimate(&self) -> Option<Estimate> {
        match self {
            Self::Kept { delay_s, .. } => Some(*delay_s),
            Self::NotSignificant | Self::Negative(_) => None,
        }
    }
}

/// The model of `without` (a minimum of [`fit_logarithms`] without a delay) fitted again with a
/// pure delay, from its parameters and no delay, within `budget`; the delay kept when its 95 %
/// interval (`1.96` standard errors) excludes 0 and it is positive. A record without a delay
/// keeps `without` as it is.
pub(super) fn fit_delay<M: SampledModel>(
    responses: &[MeasuredResponse],
    (setup, te): (&DriveSetup, f64),
    without: &Minimum,
    model_of: impl Fn(&[f64]) -> M,
    budget: Budget<'_>,
) -> DelayFit {
    let mut start = without.parameters.clone();
    start.push(0.0);
    let minimum = fit_logarithms(responses, (setup, te), (&start, true), model_of, budget);
    if budget.spent().is_some() || minimum.sum_of_squares() >= without.sum_of_squares() {
        return DelayFit::NotSignificant;
    }
    delay_of(minimum, te)
}

/// The shortest lead (a negative delay) said as a record's defect \[samples].
const NEGATIVE_SAID_SAMPLES: f64 = 0.5;

/// The delay of a `minimum` whose last parameter is a delay in samples of `te`: kept when its
/// 95 % interval excludes 0 and it is positive.
pub(super) fn delay_of(minimum: Minimum, te: f64) -> DelayFit {
    let covariance = minimum.covariance();
    let count = minimum.parameters.len();
    let samples = minimum.parameters[count - 1];
    let mut gradient = vec![0.0; count];
    gradient[count - 1] = 1.0;
    let Some(sigma) = covariance
        .as_ref()
        .and_then(|c| c.variance(&gradient))
        .map(f64::sqrt)
    else {
        return DelayFit::NotSignificant;
    };
    if samples.abs() <= 1.96 * sigma || !samples.is_finite() {
        return DelayFit::NotSignificant;
    }
    if samples < 0.0 {
        // A lead of less than half a sample is the model's own small phase error (a
        // friction held, dry friction's bias), not a record's defect (whole samples): left out unsaid.
        return if samples < -NEGATIVE_SAID_SAMPLES {
            DelayFit::Negative(-samples * te)
        } else {
            DelayFit::NotSignificant
        };
    }
    // The bound relative to the delay: `1.96·σ/τ`, its gradient `1/τ` in samples.
    gradient[count - 1] = 1.0 / samples;
    let delay_s = Estimate::from_covariance(samples * te, covariance.as_ref(), &gradient);
    DelayFit::Kept {
        minimum: Box::new(minimum),
        covariance,
        delay_s,
    }
}

/// RMS over the used lines of `|ln(model/measured)|` [-], `modelled` each response's model.
pub(super) fn residual_rms(responses: &[MeasuredResponse], modelled: &[Vec<Complex64>]) -> f64 {
    let (mut lines, mut squares) = (0usize, 0.0);
    for (m, model) in responses.iter().zip(modelled) {
        for (k, _) in m.used.iter().enumerate().filter(|(_, used)| **used) {
            lines += 1;
            squares += (model[k] / m.frf.response[k]).ln().norm_sqr();
        }
    }
    (squares / lines.max(1) as f64).sqrt()
}

/// The Bayesian information criterion `L·ln(RSS/L) + p·ln(L)` of a minimum over its `L`
/// residuals and `p` parameters.
pub(super) fn information(minimum: &Minimum) -> f64 {
    let l = minimum.residuals.len().max(1) as f64;
    let p = minimum.parameters.len() as f64;
    l * (minimum.sum_of_squares() / l).ln() + p * l.ln()
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    #[test]
    fn the_bias_factor_is_one_on_independent_lines_and_that_of_a_correlated_error() {
        use rand::SeedableRng as _;
        use rand_distr::{Distribution as _, Normal};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let normal = Normal::new(0.0, 1.0).expect("a normal");
        let white: Vec<f64> = (0..20_000).map(|_| normal.sample(&mut rng)).collect();
        let independent = bias_factor(&white);
        assert!((independent - 1.0).abs() < 0.03, "white: {independent}");
        // Each line's error 0.8 of the previous line's and a new part (real and imaginary parts
        // in turn): √((1 + 0.8)/(1 − 0.8)) = 3.
        let mut correlated: Vec<f64> = Vec::with_capacity(white.len());
        for (i, w) in white.iter().enumerate() {
            let previous = i.checked_sub(2).map_or(0.0, |j| correlated[j]);
            correlated.push(0.8 * previous + w);
        }
        let factor = bias_factor(&correlated);
        assert!((factor / 3.0 - 1.0).abs() < 0.05, "AR(1) at 0.8: {factor}");
        assert!(
            (bias_factor(&[]) - 1.0).abs() < 1e-12 && bias_factor(&[1.0, 1.0, 1.0]) <= 10.0,
            "no residuals, or identical ones: bounded"
        );
    }

    #[test]
    fn a_figure_without_a_bound_says_undetermined_and_never_nan() {
        // A Jacobian whose two columns are one: neither parameter alone is determined.
        let singular = Covariance::from_jacobian(&DMatrix::from_element(3, 2, 1.0), 1e-4);
        assert!(singular.is_some(), "a finite Jacobian has a covariance");
        let not_finite = Covariance::from_jacobian(&DMatrix::from_element(3, 2, f64::NAN), 1e-4);
        assert!(
            not_finite.is_none(),
            "a Jacobian that is not finite has none"
        );
        for covariance in [None, singular.as_ref()] {
            let e = Estimate::from_covariance(0.030_12, covariance, &[1.0, 0.0]);
            assert_eq!(e.relative_95, None, "no bound from {covariance:?}");
            let text = e.text(3, "kg");
            assert!(
                text.starts_with("0.03012 kg, bound undetermined") && !text.contains("NaN"),
                "{text}"
            );
            assert_eq!(e.bound_text(), "bound undetermined");
        }
        let bounded = Estimate {
            value: 127.04,
            relative_95: Some(0.0123),
        };
        assert_eq!(bounded.text(0, "N/m"), "127.0 N/m ± 1.23 %");
    }

    #[test]
    fn the_unwrapped_phase_turns_continuously_through_minus_180_degrees() {
        let degrees = [-170.0_f64, -179.0, 179.0, 170.0, 100.0, 30.0];
        let response: Vec<Complex64> = degrees
            .iter()
            .map(|d| Complex64::from_polar(1.0, d.to_radians()))
            .collect();
        let unwrapped = unwrapped_phase_deg(&response);
        let expected = [-170.0, -179.0, -181.0, -190.0, -260.0, -330.0];
        for (u, e) in unwrapped.iter().zip(expected) {
            assert!((u - e).abs() < 1e-9, "{unwrapped:?}");
        }
    }
}
