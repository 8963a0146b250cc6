//! The band-limited view of a record that the inverse-dynamics fit regresses on: a fourth-order
//! Butterworth low-pass run forward and backward (zero phase, so that position and force keep
//! their timing), speed and acceleration by central differences of the filtered position, and
//! the cut-off chosen from the record. It fits nothing.
//!
//! The low-pass is the drives' second-order low-pass ([`FilterConfig::LowPass`]) twice, with the
//! damping ratios `cos(π/8)` and `cos(3π/8)` of a fourth-order Butterworth, both pre-warped at the
//! cut-off: the bilinear transform of the analogue Butterworth, exact at the cut-off. Run forward
//! then backward its gain is squared (−6 dB at the cut-off) and its phase zero. Each end is
//! extended by the signal's odd reflection over four cut-off periods, so that the filter starts
//! on a continuation of the record rather than a step.
//!
//! **The cut-off from the record**: the spectrum of the position (estimated from its first
//! differences, whose spectrum is flatter, by Welch's averaged periodograms with a Hann window,
//! then divided by the difference's gain `4·sin²(π·f·Te)`) falls from the motion's lines to a
//! floor that encoder quantisation and noise make flat; the floor is the median over the upper
//! half of the band (`fs/4` to `fs/2`). The cut-off is the lowest frequency where the smoothed
//! spectrum comes within 20 dB of the floor (what lies below keeps at least 20 dB over the
//! noise), at most [`HIGHEST_CUTOFF_SHARE`] of the sample rate.

use std::f64::consts::PI;

use nalgebra::{DMatrix, DVector};
use realfft::RealFftPlanner;

use super::options::HIGHEST_CUTOFF_SHARE;

use crate::engine::control::filter::{FilterConfig, MAX_SECTIONS, Sections, SectionsState};

/// How the cut-off was chosen.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CutoffReason {
    /// Given by the caller.
    Given,
    /// Where the position's spectrum comes within 20 dB of the record's noise floor.
    NoiseFloor,
    /// The highest cut-off ([`HIGHEST_CUTOFF_SHARE`] of the sample rate): the spectrum stands
    /// 20 dB above the noise floor beyond it, or the record is too short to see the floor.
    Highest,
}

/// The low-pass cut-off a fit used and why.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cutoff {
    /// The Butterworth's cut-off \[Hz] (−3 dB one way, −6 dB forward and backward).
    pub hz: f64,
    /// How it was chosen.
    pub reason: CutoffReason,
}

impl std::fmt::Display for Cutoff {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let why = match self.reason {
            CutoffReason::Given => "as given",
            CutoffReason::NoiseFloor => "where the position's spectrum meets its noise floor",
            CutoffReason::Highest => "the highest, a twentieth of the sample rate",
        };
        write!(
            f,
            "{} Hz ({why})",
            crate::engine::identification::digits::significant_text(self.hz, 3)
        )
    }
}

/// A zero-phase fourth-order Butterworth low-pass at a sample time.
#[derive(Clone, Copy, Debug)]
pub(super) struct LowPass {
    sections: Sections,
    /// The state that holds a unit constant input, and the one a unit slope adds (minus):
    /// `x(n) = a + b·n` is held from its start by `a·level − b·slope`.
    level: SectionsState,
    slope: SectionsState,
    /// Samples of odd reflection added at each end.
    pad: usize,
    /// Samples at each end the filter's start still reaches (two cut-off periods).
    pub(super) settle: usize,
}

impl LowPass {
    /// The low-pass at `cutoff_hz` for samples every `sample_time_s`.
    pub(super) fn butterworth(cutoff_hz: f64, sample_time_s: f64) -> Self {
        let section = |damping_ratio: f64| {
            FilterConfig::LowPass {
                frequency_hz: cutoff_hz,
                damping_ratio,
            }
            .discretise(sample_time_s)
        };
        let period = 1.0 / (cutoff_hz * sample_time_s);
        let sections = Sections::new(&[section((PI / 8.0).cos()), section((3.0 * PI / 8.0).cos())]);
        // A ramp `a + b·n` is held by `s(n) = p + q·n` with `q = (I − A)⁻¹·B·b` and
        // `p = (I − A)⁻¹·(B·a − q)`.
        let (a, b, _, _) = sections.state_space();
        let states = a.nrows();
        let inverse = (DMatrix::identity(states, states) - a)
            .try_inverse()
            .unwrap_or_else(|| DMatrix::zeros(states, states));
        let level = &inverse * b;
        let slope = &inverse * &level;
        let to_state = |v: &DVector<f64>| {
            let mut state: SectionsState = [[0.0; 2]; MAX_SECTIONS];
            for (k, value) in v.iter().enumerate() {
                state[k / 2][k % 2] = *value;
            }
            state
        };
        Self {
            sections,
            level: to_state(&level),
            slope: to_state(&slope),
            pad: (4.0 * period).ceil() as usize,
            settle: (2.0 * period).ceil() as usize,
        }
    }

    /// The state that holds the ramp `a + b·n` from its start, so that a pass starts without
    /// a transient on a signal that starts as a line.
    fn ramp(&self, a: f64, b: f64) -> SectionsState {
        let mut state = [[0.0; 2]; MAX_SECTIONS];
        for ((s, l), q) in state.iter_mut().zip(&self.level).zip(&self.slope) {
            *s = [a * l[0] - b * q[0], a * l[1] - b * q[1]];
        }
        state
    }

    /// `x` filtered forward and backward, each pass started on the line of its first samples.
    pub(super) fn zero_phase(&self, x: &[f64]) -> Vec<f64> {
        let n = x.len();
        let (Some(&first), Some(&last)) = (x.first(), x.last()) else {
            return Vec::new();
        };
        let pad = self.pad.min(n - 1);
        let mut extended = Vec::with_capacity(n + 2 * pad);
        extended.extend((1..=pad).rev().map(|i| 2.0 * first - x[i]));
        extended.extend_from_slice(x);
        extended.extend((1..=pad).map(|i| 2.0 * last - x[n - 1 - i]));
        let span = self.settle.clamp(1, extended.len() - 1);
        let last = extended.len() - 1;
        let mut state = self.ramp(extended[0], (extended[span] - extended[0]) / span as f64);
        for v in &mut extended {
            *v = self.sections.step(&mut state, *v);
        }
        let mut state = self.ramp(
            extended[last],
            (extended[last - span] - extended[last]) / span as f64,
        );
        for v in extended.iter_mut().rev() {
            *v = self.sections.step(&mut state, *v);
        }
        extended.drain(..pad);
        extended.truncate(n);
        extended
    }
}

/// Speed and acceleration of `x` sampled every `dt` by central differences; the end samples
/// repeat their neighbours'.
pub(super) fn central_differences(x: &[f64], dt: f64) -> (Vec<f64>, Vec<f64>) {
    let n = x.len();
    let mut v = vec![0.0; n];
    let mut a = vec![0.0; n];
    for k in 1..n.saturating_sub(1) {
        v[k] = (x[k + 1] - x[k - 1]) / (2.0 * dt);
        a[k] = (x[k + 1] - 2.0 * x[k] + x[k - 1]) / (dt * dt);
    }
    if n >= 3 {
        v[0] = v[1];
        a[0] = a[1];
        v[n - 1] = v[n - 2];
        a[n - 1] = a[n - 2];
    }
    (v, a)
}

/// The cut-off for a record of positions `x` sampled every `dt` (see the module's notes).
pub(super) fn cutoff_from_record(x: &[f64], dt: f64) -> Cutoff {
    let highest = Cutoff {
        hz: HIGHEST_CUTOFF_SHARE / dt,
        reason: CutoffReason::Highest,
    };
    let differences: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
    let mut segment = 64;
    while segment * 8 <= differences.len() && segment < 4096 {
        segment *= 2;
    }
    if differences.len() < 2 * segment {
        return highest;
    }
    let power = welch(&differences, segment);
    // Position-equivalent spectrum per line (line 0, the mean, left out).
    let position: Vec<f64> = power
        .iter()
        .enumerate()
        .skip(1)
        .map(|(k, p)| {
            let gain = 2.0 * (PI * k as f64 / segment as f64).sin();
            p / (gain * gain)
        })
        .collect();
    // `position[j]` is line j + 1, at (j + 1)/(segment·dt).
    let upper = &position[segment / 4..];
    let mut sorted = upper.to_vec();
    sorted.sort_by(f64::total_cmp);
    let floor = sorted[sorted.len() / 2];
    let lowest_line = (segment / 4).min(position.len());
    let smoothed = |j: usize| {
        let window = &position[j.saturating_sub(2)..(j + 3).min(position.len())];
        window.iter().sum::<f64>() / window.len() as f64
    };
    let edge = (0..lowest_line).find(|&j| smoothed(j) < 100.0 * floor);
    match edge {
        Some(j) => {
            let hz = (j + 1) as f64 / (segment as f64 * dt);
            if hz >= highest.hz {
                highest
            } else {
                Cutoff {
                    // Never below two lines: the motion's fundamental passes.
                    hz: hz.max(2.0 / (segment as f64 * dt)),
                    reason: CutoffReason::NoiseFloor,
                }
            }
        }
        None => highest,
    }
}

/// Welch's estimate of the power per line of `x` (segments of `segment` samples, Hann window,
/// half overlapping, each segment's mean removed), lines 0 to `segment/2`, unscaled.
fn welch(x: &[f64], segment: usize) -> Vec<f64> {
    let mut planner = RealFftPlanner::<f64>::new();
    let fft = planner.plan_fft_forward(segment);
    let window: Vec<f64> = (0..segment)
        .map(|k| 0.5 - 0.5 * (2.0 * PI * k as f64 / segment as f64).cos())
        .collect();
    let mut input = fft.make_input_vec();
    let mut output = fft.make_output_vec();
    let mut power = vec![0.0; segment / 2 + 1];
    let mut start = 0;
    while start + segment <= x.len() {
        let chunk = &x[start..start + segment];
        let mean = chunk.iter().sum::<f64>() / segment as f64;
        for ((slot, v), w) in input.iter_mut().zip(chunk).zip(&window) {
            *slot = (v - mean) * w;
        }
        if fft.process(&mut input, &mut output).is_ok() {
            for (p, c) in power.iter_mut().zip(&output) {
                *p += c.norm_sqr();
            }
        }
        start += segment / 2;
    }
    power
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use rand::SeedableRng as _;
    use rand_chacha::ChaCha8Rng;
    use rand_distr::{Distribution as _, Normal};

    #[test]
    fn the_zero_phase_low_pass_passes_a_slow_sine_unshifted_and_halves_one_at_the_cutoff() {
        let dt = 1e-3;
        let low = LowPass::butterworth(20.0, dt);
        for (f, gain) in [(1.0, 1.0), (20.0, 0.5)] {
            let x: Vec<f64> = (0..4000)
                .map(|k| (2.0 * PI * f * k as f64 * dt).sin())
                .collect();
            let y = low.zero_phase(&x);
            // In the middle, away from the ends: gain |H|² and no phase.
            let fitted: f64 = (1000..3000).map(|k| y[k] * x[k]).sum::<f64>()
                / (1000..3000).map(|k| x[k] * x[k]).sum::<f64>();
            let quadrature: f64 = (1000..3000)
                .map(|k| y[k] * (2.0 * PI * f * k as f64 * dt).cos())
                .sum::<f64>()
                / 1000.0;
            assert_relative_eq!(fitted, gain, max_relative = 2e-3);
            assert!(
                quadrature.abs() < 1e-3,
                "no phase shift at {f} Hz: {quadrature}"
            );
        }
    }

    #[test]
    fn the_odd_reflection_keeps_a_ramp_exact_to_its_ends() {
        let dt = 1e-3;
        let x: Vec<f64> = (0..500).map(|k| 0.3 + 2.0 * k as f64 * dt).collect();
        let y = LowPass::butterworth(10.0, dt).zero_phase(&x);
        for (a, b) in x.iter().zip(&y) {
            assert_relative_eq!(*a, *b, epsilon = 1e-9);
        }
    }

    #[test]
    fn central_differences_of_a_parabola_are_exact() {
        let dt = 1e-3;
        let x: Vec<f64> = (0..50).map(|k| 1.5 * (k as f64 * dt).powi(2)).collect();
        let (v, a) = central_differences(&x, dt);
        for k in 1..49 {
            assert_relative_eq!(v[k], 3.0 * k as f64 * dt, epsilon = 1e-9);
            assert_relative_eq!(a[k], 3.0, epsilon = 1e-6);
        }
    }

    #[test]
    fn the_cutoff_falls_with_the_noise_and_rises_to_the_highest_without_it() {
        // A slow motion (a 0.5 Hz sine of 0.1 m) at 1 kHz: with 10 µm of white noise the
        // spectrum meets the floor within a few Hz; exact, it never does.
        let dt = 1e-3;
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let noise = Normal::new(0.0, 1e-5).expect("a normal");
        let exact: Vec<f64> = (0..20_000)
            .map(|k| 0.1 * (PI * k as f64 * dt).sin())
            .collect();
        let noisy: Vec<f64> = exact.iter().map(|x| x + noise.sample(&mut rng)).collect();
        let c = cutoff_from_record(&noisy, dt);
        assert_eq!(c.reason, CutoffReason::NoiseFloor, "{c:?}");
        assert!(c.hz > 0.5 && c.hz < 10.0, "{c:?}");
        let c = cutoff_from_record(&exact, dt);
        assert_eq!(c.reason, CutoffReason::Highest, "{c:?}");
        assert_relative_eq!(c.hz, 50.0);
    }
}
