//! A frequency response estimated from a record: the H1 estimator with Welch averaging, and its
//! coherence.
//!
//! The record is cut into segments of `L` samples overlapping by half; each is rid of its
//! least-squares line, weighted by a Hann window and transformed (`realfft`, any even length).
//! Over the segments the auto-spectrum of the reference `S_rr`, those of the outputs `S_yy` and
//! the cross-spectra `S_ry = Σ conj(R)·Y` are summed. Then:
//! - the H1 estimate from `r` to `y` is `S_ry / S_rr`, its coherence `|S_ry|² / (S_rr·S_yy)`
//!   (1 where `y` is `r` through a linear system, lower with noise or nonlinearity);
//! - in closed loop the current `u` is not independent of the noise (the loop feeds the measured
//!   position back into it), so the response from `u` to `y` is estimated from the excitation `r`
//!   (the reference signal) as `S_ry / S_ru`: noise uncorrelated with `r` averages out of both
//!   cross-spectra, where the naive `S_uy / S_uu` would be biased toward the inverse of the
//!   controller. There the output, a position, is differenced twice before its spectra and the
//!   response divided by the difference's own, `(1 − e^{−jωTe})²`, exactly: a position's slow
//!   drift, a hundred times its oscillation at the lowest frequencies, would otherwise leak
//!   through the window into every line.
//!
//! The segment is the longest that still gives [`MIN_AVERAGES`] of them: the finest resolution
//! the record allows, hence the least bias at a lightly damped resonance. It resolves from four
//! lines up, `f ≥ 4/(L·Te)` ([`resolved_from_hz`]); [`segment_for`] refuses a record too short
//! to resolve a frequency asked for, with how long it must be.

use std::f64::consts::PI;

use realfft::RealFftPlanner;
use realfft::num_complex::Complex64;
use thiserror::Error;

/// Fewest segments averaged.
const MIN_AVERAGES: usize = 4;

/// Why a response cannot be estimated.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum FrfError {
    /// The record is too short for the lowest frequency.
    #[error(
        "the record holds {samples} samples ({duration_s:.3} s); resolving {f_min_hz} Hz takes \
         segments of {segment} samples and at least {MIN_AVERAGES} of them, {needed_s:.3} s: \
         record longer or raise the lowest frequency"
    )]
    TooShort {
        /// Samples in the record.
        samples: usize,
        /// Its length \[s].
        duration_s: f64,
        /// The lowest frequency asked for \[Hz].
        f_min_hz: f64,
        /// The segment length \[samples].
        segment: usize,
        /// The shortest record that would do \[s].
        needed_s: f64,
    },
    /// The columns differ in length or the sample time is not positive.
    #[error("{0}")]
    Malformed(String),
}

/// A frequency response at the FFT's lines.
#[derive(Clone, Debug, PartialEq)]
pub struct Frf {
    /// Frequency of each line \[Hz], from `Δf` up to below the Nyquist frequency.
    pub frequency_hz: Vec<f64>,
    /// The response at each line (output unit per input unit).
    pub response: Vec<Complex64>,
    /// The coherence at each line, in `[0, 1]`.
    pub coherence: Vec<f64>,
    /// The input's power at each line that the reference drives, per segment [input unit² per
    /// line]: `|S_ru|²/S_rr` (the input's auto-spectrum when the input is the reference): where
    /// the excitation put its power into the axis, whatever the reference's own unit (a
    /// current added to the command, or a set-point the loop follows).
    pub input_power: Vec<f64>,
    /// Samples per segment.
    pub segment_samples: usize,
    /// Segments averaged.
    pub averages: usize,
}

/// Lines of the estimate's resolution below the lowest frequency it resolves: a line closer to
/// 0 Hz than this is smeared by the Hann window's leakage of the record's slow drift.
pub const RESOLVED_LINES: f64 = 4.0;

/// The lowest frequency a segment of `segment` samples every `sample_time_s` resolves,
/// [`RESOLVED_LINES`] lines of `1/(L·Te)` \[Hz].
#[must_use]
pub(super) fn resolved_from_hz(segment: usize, sample_time_s: f64) -> f64 {
    RESOLVED_LINES / (segment.max(1) as f64 * sample_time_s)
}

/// The longest even segment that still gives [`MIN_AVERAGES`] half-overlapping ones in a
/// record of `samples`: the finest resolution the record allows.
#[must_use]
pub(super) fn longest_segment(samples: usize) -> usize {
    (2 * samples / (MIN_AVERAGES + 1)) & !1
}

/// The segment length for a record of `samples` every `sample_time_s` that must resolve
/// `f_min_hz`.
///
/// # Errors
/// [`FrfError::TooShort`] when the record does not hold [`MIN_AVERAGES`] half-overlapping
/// segments.
fn segment_for(samples: usize, sample_time_s: f64, f_min_hz: f64) -> Result<usize, FrfError> {
    if !(sample_time_s > 0.0 && f_min_hz > 0.0) {
        return Err(FrfError::Malformed(format!(
            "sample time {sample_time_s} s and lowest frequency {f_min_hz} Hz must be positive"
        )));
    }
    let segment = longest_segment(samples);
    if segment < shortest_segment(sample_time_s, f_min_hz) {
        return Err(too_short(samples, sample_time_s, f_min_hz));
    }
    Ok(segment)
}

/// The shortest segment that resolves `f_min_hz` (at least 8 samples).
fn shortest_segment(sample_time_s: f64, f_min_hz: f64) -> usize {
    ((RESOLVED_LINES / (f_min_hz * sample_time_s)).ceil() as usize).max(8)
}

/// [`FrfError::TooShort`] for a record of `samples` that must resolve `f_min_hz`: the segment
/// that takes and the record's length that gives [`MIN_AVERAGES`] of them.
#[must_use]
pub(super) fn too_short(samples: usize, sample_time_s: f64, f_min_hz: f64) -> FrfError {
    let shortest = shortest_segment(sample_time_s, f_min_hz);
    let needed = shortest * (MIN_AVERAGES + 1) / 2;
    FrfError::TooShort {
        samples,
        duration_s: samples as f64 * sample_time_s,
        f_min_hz,
        segment: shortest,
        needed_s: needed as f64 * sample_time_s,
    }
}

/// The summed spectra of a reference and its outputs over the half-overlapping segments.
struct Spectra {
    rr: Vec<f64>,
    yy: Vec<Vec<f64>>,
    ry: Vec<Vec<Complex64>>,
    averages: usize,
}

impl Spectra {
    /// `|S_r,input|²/S_rr` per segment at `lines`, the input the output `input` of the
    /// spectra (`S_rr` itself when the reference is the input).
    fn input_power(&self, input: Option<usize>, lines: std::ops::Range<usize>) -> Vec<f64> {
        let averages = self.averages.max(1) as f64;
        lines
            .map(|k| {
                let power = match input {
                    Some(i) if self.rr[k] > 0.0 => self.ry[i][k].norm_sqr() / self.rr[k],
                    Some(_) => 0.0,
                    None => self.rr[k],
                };
                power / averages
            })
            .collect()
    }
}

fn spectra(reference: &[f64], outputs: &[&[f64]], segment: usize) -> Spectra {
    let lines = segment / 2 + 1;
    let mut fft = RealFftPlanner::<f64>::new();
    let plan = fft.plan_fft_forward(segment);
    let window: Vec<f64> = (0..segment)
        .map(|n| 0.5 - 0.5 * (2.0 * PI * n as f64 / segment as f64).cos())
        .collect();
    let mut acc = Spectra {
        rr: vec![0.0; lines],
        yy: vec![vec![0.0; lines]; outputs.len()],
        ry: vec![vec![Complex64::default(); lines]; outputs.len()],
        averages: 0,
    };
    let mut buffer = plan.make_input_vec();
    let mut r_spectrum = plan.make_output_vec();
    let mut y_spectrum = plan.make_output_vec();
    let mut transform = |signal: &[f64], out: &mut Vec<Complex64>| {
        let (offset, slope) = linear_trend(signal);
        for (n, ((slot, x), w)) in buffer.iter_mut().zip(signal).zip(&window).enumerate() {
            *slot = (x - offset - slope * n as f64) * w;
        }
        // The lengths are the plan's own: the transform cannot fail.
        let _ = plan.process(&mut buffer, out);
    };
    let step = segment / 2;
    let mut start = 0;
    while start + segment <= reference.len() {
        transform(&reference[start..start + segment], &mut r_spectrum);
        for (k, r) in r_spectrum.iter().enumerate() {
            acc.rr[k] += r.norm_sqr();
        }
        for (j, output) in outputs.iter().enumerate() {
            transform(&output[start..start + segment], &mut y_spectrum);
            for (k, (r, y)) in r_spectrum.iter().zip(&y_spectrum).enumerate() {
                acc.yy[j][k] += y.norm_sqr();
                acc.ry[j][k] += r.conj() * y;
            }
        }
        acc.averages += 1;
        start += step;
    }
    acc
}

/// The least-squares line `offset + slope·n` through `signal` over its samples `n`.
fn linear_trend(signal: &[f64]) -> (f64, f64) {
    let n = signal.len() as f64;
    let centre = 0.5 * (n - 1.0);
    let mean = signal.iter().sum::<f64>() / n;
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (k, x) in signal.iter().enumerate() {
        let d = k as f64 - centre;
        sxy += d * (x - mean);
        sxx += d * d;
    }
    let slope = if sxx > 0.0 { sxy / sxx } else { 0.0 };
    (mean - slope * centre, slope)
}

fn check_lengths(columns: &[&[f64]], sample_time_s: f64) -> Result<usize, FrfError> {
    let n = columns.first().map_or(0, |c| c.len());
    if columns.iter().any(|c| c.len() != n) {
        return Err(FrfError::Malformed(
            "the record's columns differ in length".to_owned(),
        ));
    }
    if !(sample_time_s.is_finite() && sample_time_s > 0.0) {
        return Err(FrfError::Malformed(format!(
            "sample time {sample_time_s} s: it must be positive"
        )));
    }
    Ok(n)
}

/// The lines from the first at or above `f_min_hz` to below the Nyquist frequency (which is
/// left out): their indices and frequencies \[Hz].
fn lines(segment: usize, sample_time_s: f64, f_min_hz: f64) -> (std::ops::Range<usize>, Vec<f64>) {
    let df = 1.0 / (segment as f64 * sample_time_s);
    let first = ((f_min_hz / df).ceil() as usize).max(1);
    let range = first..segment / 2;
    let frequencies = range.clone().map(|k| k as f64 * df).collect();
    (range, frequencies)
}

/// The H1 estimate from `input` to `output`, sampled every `sample_time_s`, resolving
/// `f_min_hz`.
///
/// # Errors
/// Columns of different lengths, or a record too short for `f_min_hz`.
#[cfg(test)]
fn h1(input: &[f64], output: &[f64], sample_time_s: f64, f_min_hz: f64) -> Result<Frf, FrfError> {
    let n = check_lengths(&[input, output], sample_time_s)?;
    let segment = segment_for(n, sample_time_s, f_min_hz)?;
    h1_with(input, output, sample_time_s, f_min_hz, segment)
}

/// As [`h1`] with segments of `segment` samples (even, at least 8, at most the record's length).
///
/// # Errors
/// Columns of different lengths, or a segment outside its range.
#[cfg(test)]
fn h1_with(
    input: &[f64],
    output: &[f64],
    sample_time_s: f64,
    f_min_hz: f64,
    segment: usize,
) -> Result<Frf, FrfError> {
    let n = check_lengths(&[input, output], sample_time_s)?;
    if segment < 8 || !segment.is_multiple_of(2) || segment > n {
        return Err(FrfError::Malformed(format!(
            "segment of {segment} samples: it must be even, at least 8 and at most the record's {n}"
        )));
    }
    let s = spectra(input, &[output], segment);
    let (lines, frequency_hz) = lines(segment, sample_time_s, f_min_hz);
    Ok(Frf {
        frequency_hz,
        response: lines.clone().map(|k| s.ry[0][k] / s.rr[k]).collect(),
        coherence: lines
            .clone()
            .map(|k| coherence(s.ry[0][k], s.rr[k], s.yy[0][k]))
            .collect(),
        input_power: s.input_power(None, lines),
        segment_samples: segment,
        averages: s.averages,
    })
}

/// What an output column measures, hence how its spectra are taken.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum OutputKind {
    /// A position, which drifts: differenced twice before its spectra, and the response divided
    /// by the difference's own, `(1 − e^{−jωTe})²`.
    Position,
    /// A signal without drift (an acceleration): taken as it is.
    Direct,
}

/// The response from the applied `current` to `output` (a position) of a closed-loop record
/// whose loop was driven by `excitation`: `S_ry / S_ru` with `r` the excitation; its coherence
/// is the lower of those from `r` to `u` and from `r` to `y`.
///
/// # Errors
/// Columns of different lengths, or a record too short for `f_min_hz`.
pub fn closed_loop_frf(
    excitation: &[f64],
    current: &[f64],
    output: &[f64],
    sample_time_s: f64,
    f_min_hz: f64,
) -> Result<Frf, FrfError> {
    let n = check_lengths(&[excitation, current, output], sample_time_s)?;
    let segment = segment_for(n, sample_time_s, f_min_hz)?;
    closed_loop_frf_with(
        excitation,
        current,
        (output, OutputKind::Position),
        sample_time_s,
        f_min_hz,
        segment,
    )
}

/// As [`closed_loop_frf`] with segments of `segment` samples (even, at least 8, at most the
/// record's length): shorter ones average more and resolve less.
///
/// # Errors
/// Columns of different lengths, or a segment outside its range.
pub(super) fn closed_loop_frf_with(
    excitation: &[f64],
    current: &[f64],
    (output, kind): (&[f64], OutputKind),
    sample_time_s: f64,
    f_min_hz: f64,
    segment: usize,
) -> Result<Frf, FrfError> {
    let n = check_lengths(&[excitation, current, output], sample_time_s)?;
    if segment < 8 || !segment.is_multiple_of(2) || segment > n {
        return Err(FrfError::Malformed(format!(
            "segment of {segment} samples: it must be even, at least 8 and at most the record's {n}"
        )));
    }
    let differenced;
    let taken = match kind {
        OutputKind::Position => {
            differenced = second_difference(output);
            &differenced
        }
        OutputKind::Direct => output,
    };
    let s = spectra(excitation, &[current, taken], segment);
    let (lines, frequency_hz) = lines(segment, sample_time_s, f_min_hz);
    let undo = |f: f64| match kind {
        OutputKind::Position => second_difference_response(f, sample_time_s),
        OutputKind::Direct => Complex64::new(1.0, 0.0),
    };
    Ok(Frf {
        response: lines
            .clone()
            .zip(&frequency_hz)
            .map(|(k, f)| s.ry[1][k] / s.ry[0][k] / undo(*f))
            .collect(),
        frequency_hz,
        coherence: lines
            .clone()
            .map(|k| {
                coherence(s.ry[0][k], s.rr[k], s.yy[0][k])
                    .min(coherence(s.ry[1][k], s.rr[k], s.yy[1][k]))
            })
            .collect(),
        input_power: s.input_power(Some(0), lines),
        segment_samples: segment,
        averages: s.averages,
    })
}

/// `y(n) − 2·y(n−1) + y(n−2)`, with `y(−1) = y(−2) = y(0)`.
fn second_difference(y: &[f64]) -> Vec<f64> {
    (0..y.len())
        .map(|n| {
            let at = |k: usize| y[n.saturating_sub(k)];
            at(0) - 2.0 * at(1) + at(2)
        })
        .collect()
}

/// The response of [`second_difference`] at `f_hz`, `(1 − e^{−jωTe})²`.
fn second_difference_response(f_hz: f64, sample_time_s: f64) -> Complex64 {
    let one =
        Complex64::new(1.0, 0.0) - Complex64::from_polar(1.0, -2.0 * PI * f_hz * sample_time_s);
    one * one
}

fn coherence(ry: Complex64, rr: f64, yy: f64) -> f64 {
    let denominator = rr * yy;
    if denominator > 0.0 {
        (ry.norm_sqr() / denominator).clamp(0.0, 1.0)
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng as _;
    use rand_chacha::ChaCha8Rng;
    use rand_distr::{Distribution as _, Normal};

    /// White noise of unit variance.
    fn noise(samples: usize, seed: u64) -> Vec<f64> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let normal = Normal::new(0.0, 1.0).expect("a valid normal");
        (0..samples).map(|_| normal.sample(&mut rng)).collect()
    }

    /// `y(n) = a·y(n−1) + b·u(n)`, whose response is `b / (1 − a·e^{−jωTe})`.
    fn first_order(u: &[f64], a: f64, b: f64) -> Vec<f64> {
        let mut y = 0.0;
        u.iter()
            .map(|&x| {
                y = a * y + b * x;
                y
            })
            .collect()
    }

    #[test]
    fn h1_of_a_first_order_filter_is_its_response() {
        let te = 1e-3;
        let u = noise(200_000, 3);
        let (a, b) = (0.95, 0.3);
        let y = first_order(&u, a, b);
        let frf = h1(&u, &y, te, 2.0).expect("a long record");
        assert_eq!(frf.averages, MIN_AVERAGES);
        for (k, f) in frf.frequency_hz.iter().enumerate().step_by(37) {
            let z = Complex64::from_polar(1.0, -2.0 * PI * f * te);
            let exact = b / (1.0 - a * z);
            let error = (frf.response[k] - exact).norm() / exact.norm();
            assert!(error < 0.03, "{f} Hz: relative error {error}");
            assert!(
                frf.coherence[k] > 0.97,
                "{f} Hz: coherence {}",
                frf.coherence[k]
            );
        }
    }

    #[test]
    fn noise_on_the_output_lowers_the_coherence_not_the_h1_estimate() {
        let te = 1e-3;
        let u = noise(200_000, 4);
        let v = noise(200_000, 5);
        let y: Vec<f64> = u.iter().zip(&v).map(|(x, e)| 2.0 * x + e).collect();
        let frf = h1(&u, &y, te, 2.0).expect("a long record");
        let mean_gain = frf.response.iter().map(|r| r.re).sum::<f64>() / frf.response.len() as f64;
        let mean_coherence = frf.coherence.iter().sum::<f64>() / frf.coherence.len() as f64;
        assert!((mean_gain - 2.0).abs() < 0.01, "gain {mean_gain}");
        // |S_uy|²/(S_uu·S_yy) = 4/(4 + 1) with unit noise on a gain of 2.
        assert!(
            (mean_coherence - 0.8).abs() < 0.02,
            "coherence {mean_coherence}"
        );
    }

    #[test]
    fn in_closed_loop_the_estimate_from_the_excitation_is_unbiased() {
        // y = 0.5·u(n−1) + v, measured with noise v and fed back: u = r − y. The noise enters
        // u through the loop, so the naive S_uy/S_uu is pulled toward the inverse controller
        // −1; S_ry/S_ru is the plant.
        let te = 1e-3;
        let r = noise(400_000, 6);
        let v = noise(400_000, 7);
        let (mut u, mut y) = (Vec::new(), Vec::new());
        let mut previous_u = 0.0;
        for (rn, vn) in r.iter().zip(&v) {
            let yn = 0.5 * previous_u + 0.2 * vn;
            let un = rn - yn;
            u.push(un);
            y.push(yn);
            previous_u = un;
        }
        let fair = closed_loop_frf_with(&r, &u, (&y, OutputKind::Direct), te, 4.0, 1024)
            .expect("a long record");
        let naive = h1_with(&u, &y, te, 4.0, 1024).expect("a long record");
        for (k, f) in fair.frequency_hz.iter().enumerate().step_by(29) {
            let exact = 0.5 * Complex64::from_polar(1.0, -2.0 * PI * f * te);
            let fair_error = (fair.response[k] - exact).norm() / 0.5;
            let naive_error = (naive.response[k] - exact).norm() / 0.5;
            assert!(
                fair_error < 0.05,
                "{f} Hz: from the excitation {fair_error}"
            );
            // The bias is (P + 1)·S_vv/(S_rr + S_vv), at least 0.5·0.04/1.04 here.
            assert!(
                naive_error > 0.025,
                "{f} Hz: naive {naive_error}, expected biased"
            );
        }
    }

    #[test]
    fn a_record_too_short_for_the_lowest_frequency_says_how_long_it_must_be() {
        let u = vec![0.0; 1000];
        let error = h1(&u, &u, 1e-3, 1.0).expect_err("1 s cannot resolve 1 Hz four times");
        let FrfError::TooShort { needed_s, .. } = error else {
            panic!("expected too short, got {error}");
        };
        assert!(needed_s > 1.0, "needs {needed_s} s");
        assert!(error.to_string().contains("raise the lowest frequency"));
    }
}
