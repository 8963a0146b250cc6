//! The second-order filters a servo drive puts in its loops: notch, low-pass and a general
//! biquad, each designed in continuous time and discretised as drives discretise them, by the
//! bilinear transform pre-warped at the filter's own frequency.
//!
//! **Continuous forms** (`ω₀ = 2π·f₀`):
//!
//! - notch: `H(s) = (s² + 2·ζz·ω₀·s + ω₀²)/(s² + 2·ζp·ω₀·s + ω₀²)` with `ζp = width/(2·f₀)` and
//!   `ζz = depth·ζp`: unit gain far from `f₀`, `depth` at `f₀` (the poles' half-power band is
//!   `width` wide);
//! - low-pass: `H(s) = ω₀²/(s² + 2·ζ·ω₀·s + ω₀²)`;
//! - general biquad: `H(s) = (s²/ωn² + 2·ζn·s/ωn + 1)/(s²/ωd² + 2·ζd·s/ωd + 1)`, unit gain at DC.
//!
//! **Discretisation**: `s = K·(z − 1)/(z + 1)` with `K = ω₀/tan(ω₀·Te/2)` (for the general biquad
//! `ω₀` is the denominator's `ωd`): the discrete filter's response at `f₀` is the continuous one's
//! there exactly (the notch's depth sits where it is designed), and the frequency axis is warped
//! elsewhere: a continuous `ω` lands on `(2/Te)·atan(ω/K)` ([`warped_hz`]). The section is
//! `y(n) = b₀·x(n) + b₁·x(n−1) + b₂·x(n−2) − a₁·y(n−1) − a₂·y(n−2)`, stepped in the transposed
//! direct form II.

use std::f64::consts::TAU;

use nalgebra::Complex;
use serde::{Deserialize, Serialize};

/// A drive filter as a scenario stores it (SI units). The allowed ranges are checked with the
/// sample time: every frequency below the Nyquist frequency `1/(2·Te)`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum FilterConfig {
    /// A notch at `frequency_hz` \[Hz], its gain there `depth` [-] (0 to 1: 0.1 is −20 dB) and
    /// the half-power width of its poles `width_hz` \[Hz].
    Notch {
        /// Centre frequency \[Hz], above 0 and below Nyquist.
        frequency_hz: f64,
        /// Gain at the centre [-], 0 to 1.
        depth: f64,
        /// Width \[Hz], above 0.
        width_hz: f64,
    },
    /// A second-order low-pass at `frequency_hz` \[Hz] with damping ratio `damping_ratio` [-]
    /// (0.707: Butterworth).
    LowPass {
        /// Natural frequency \[Hz], above 0 and below Nyquist.
        frequency_hz: f64,
        /// Damping ratio [-], above 0.
        damping_ratio: f64,
    },
    /// A general biquad of unit DC gain: its numerator's and denominator's natural frequencies
    /// \[Hz] and damping ratios [-].
    Biquad {
        /// Numerator's natural frequency \[Hz], above 0.
        numerator_hz: f64,
        /// Numerator's damping ratio [-], 0 or more.
        numerator_damping: f64,
        /// Denominator's natural frequency \[Hz], above 0 and below Nyquist.
        denominator_hz: f64,
        /// Denominator's damping ratio [-], above 0.
        denominator_damping: f64,
    },
}

/// A continuous second-order section `(n₂·s² + n₁·s + n₀)/(d₂·s² + d₁·s + d₀)`, coefficients from
/// the constant term up, and the frequency its discretisation is pre-warped at \[rad/s].
#[derive(Clone, Copy, Debug, PartialEq)]
struct Continuous {
    numerator: [f64; 3],
    denominator: [f64; 3],
    warp_rad_per_s: f64,
}

impl FilterConfig {
    /// The section in continuous time.
    fn continuous(&self) -> Continuous {
        match *self {
            Self::Notch {
                frequency_hz,
                depth,
                width_hz,
            } => {
                let w = TAU * frequency_hz;
                let zeta_p = width_hz / (2.0 * frequency_hz);
                let zeta_z = depth * zeta_p;
                Continuous {
                    numerator: [w * w, 2.0 * zeta_z * w, 1.0],
                    denominator: [w * w, 2.0 * zeta_p * w, 1.0],
                    warp_rad_per_s: w,
                }
            }
            Self::LowPass {
                frequency_hz,
                damping_ratio,
            } => {
                let w = TAU * frequency_hz;
                Continuous {
                    numerator: [w * w, 0.0, 0.0],
                    denominator: [w * w, 2.0 * damping_ratio * w, 1.0],
                    warp_rad_per_s: w,
                }
            }
            Self::Biquad {
                numerator_hz,
                numerator_damping,
                denominator_hz,
                denominator_damping,
            } => {
                let (wn, wd) = (TAU * numerator_hz, TAU * denominator_hz);
                Continuous {
                    numerator: [1.0, 2.0 * numerator_damping / wn, 1.0 / (wn * wn)],
                    denominator: [1.0, 2.0 * denominator_damping / wd, 1.0 / (wd * wd)],
                    warp_rad_per_s: wd,
                }
            }
        }
    }

    /// The continuous response at `frequency_hz` \[Hz].
    #[must_use]
    pub fn continuous_response(&self, frequency_hz: f64) -> Complex<f64> {
        let c = self.continuous();
        let s = Complex::new(0.0, TAU * frequency_hz);
        let eval = |p: &[f64; 3]| s * s * p[2] + s * p[1] + p[0];
        eval(&c.numerator) / eval(&c.denominator)
    }

    /// The section discretised at `sample_time_s` \[s] (see the module's notes). The frequencies
    /// must lie below the Nyquist frequency.
    #[must_use]
    pub fn discretise(&self, sample_time_s: f64) -> Biquad {
        let c = self.continuous();
        let k = c.warp_rad_per_s / (0.5 * c.warp_rad_per_s * sample_time_s).tan();
        // (p₂·K²(z − 1)² + p₁·K(z − 1)(z + 1) + p₀(z + 1)²) over z², in powers of z⁻¹.
        let bilinear = |p: &[f64; 3]| {
            let (a, b) = (p[2] * k * k, p[1] * k);
            [a + b + p[0], 2.0 * (p[0] - a), a - b + p[0]]
        };
        let n = bilinear(&c.numerator);
        let d = bilinear(&c.denominator);
        Biquad {
            b: [n[0] / d[0], n[1] / d[0], n[2] / d[0]],
            a: [d[1] / d[0], d[2] / d[0]],
        }
    }
}

/// A discrete second-order section `(b₀ + b₁z⁻¹ + b₂z⁻²)/(1 + a₁z⁻¹ + a₂z⁻²)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Biquad {
    /// The numerator's coefficients.
    pub b: [f64; 3],
    /// The denominator's `a₁, a₂`.
    pub a: [f64; 2],
}

/// The two delayed values of a [`Biquad`]'s transposed direct form II.
pub type BiquadState = [f64; 2];

impl Biquad {
    /// The output for the input `x`, the state advanced.
    #[inline]
    pub fn step(&self, state: &mut BiquadState, x: f64) -> f64 {
        let y = self.b[0] * x + state[0];
        state[0] = self.b[1] * x - self.a[0] * y + state[1];
        state[1] = self.b[2] * x - self.a[1] * y;
        y
    }

    /// The response at `frequency_hz` \[Hz] sampled every `sample_time_s` \[s].
    #[must_use]
    pub fn response(&self, frequency_hz: f64, sample_time_s: f64) -> Complex<f64> {
        let zi = Complex::from_polar(1.0, -TAU * frequency_hz * sample_time_s);
        (zi * zi * self.b[2] + zi * self.b[1] + self.b[0])
            / (zi * zi * self.a[1] + zi * self.a[0] + 1.0)
    }

    /// The largest magnitude of its poles: below 1 for a stable section.
    #[must_use]
    pub fn pole_radius(&self) -> f64 {
        // z² + a₁z + a₂: complex poles have |z|² = a₂; real ones are the roots.
        let (a1, a2) = (self.a[0], self.a[1]);
        let discriminant = a1 * a1 - 4.0 * a2;
        if discriminant < 0.0 {
            a2.sqrt()
        } else {
            let root = discriminant.sqrt();
            (0.5 * (-a1 - root)).abs().max((0.5 * (-a1 + root)).abs())
        }
    }
}

/// The Nyquist frequency of `sample_time_s` \[Hz].
#[must_use]
pub fn nyquist_hz(sample_time_s: f64) -> f64 {
    0.5 / sample_time_s
}

/// The bilinear transform's map of a continuous frequency `frequency_hz` to the discrete one it
/// lands on, pre-warped at `warp_hz` (both \[Hz]), sampled every `sample_time_s` \[s].
#[must_use]
pub fn warped_hz(frequency_hz: f64, warp_hz: f64, sample_time_s: f64) -> f64 {
    let w0 = TAU * warp_hz;
    let k = w0 / (0.5 * w0 * sample_time_s).tan();
    (2.0 / sample_time_s) * (TAU * frequency_hz / k).atan() / TAU
}

#[cfg(test)]
mod tests {
    use super::*;

    const TE: f64 = 5e-4;

    fn notch() -> FilterConfig {
        FilterConfig::Notch {
            frequency_hz: 40.0,
            depth: 0.05,
            width_hz: 12.0,
        }
    }

    fn gain(f: &FilterConfig, hz: f64) -> f64 {
        f.discretise(TE).response(hz, TE).norm()
    }

    #[test]
    fn the_notch_is_as_deep_as_designed_at_its_frequency_and_passes_elsewhere() {
        let n = notch();
        assert!((gain(&n, 40.0) - 0.05).abs() < 1e-12, "{}", gain(&n, 40.0));
        assert!((gain(&n, 0.0) - 1.0).abs() < 1e-12, "unit gain at DC");
        assert!(
            (gain(&n, nyquist_hz(TE)) - 1.0).abs() < 1e-9,
            "and at Nyquist"
        );
        // The half-power band of its poles: −3 dB of the passband about ±width/2 for a deep notch.
        for edge in [40.0 - 6.0, 40.0 + 6.0] {
            let g = gain(&n, edge);
            assert!((g - 0.5_f64.sqrt()).abs() < 0.05, "{edge} Hz: {g}");
        }
    }

    #[test]
    fn prewarping_puts_the_discrete_response_on_the_continuous_one_at_the_design_frequency() {
        let filters = [
            notch(),
            FilterConfig::LowPass {
                frequency_hz: 300.0,
                damping_ratio: 0.707,
            },
            FilterConfig::Biquad {
                numerator_hz: 60.0,
                numerator_damping: 0.1,
                denominator_hz: 80.0,
                denominator_damping: 0.5,
            },
        ];
        for f in filters {
            let at = match f {
                FilterConfig::Notch { frequency_hz, .. }
                | FilterConfig::LowPass { frequency_hz, .. } => frequency_hz,
                FilterConfig::Biquad { denominator_hz, .. } => denominator_hz,
            };
            let discrete = f.discretise(TE).response(at, TE);
            let continuous = f.continuous_response(at);
            assert!(
                (discrete - continuous).norm() < 1e-9 * continuous.norm().max(1e-3),
                "{f:?}: {discrete} against {continuous}"
            );
            // Well below Nyquist the two agree to the warp's (ωTe)² order.
            let low = at / 10.0;
            let error = (f.discretise(TE).response(low, TE) - f.continuous_response(low)).norm();
            let bound = (TAU * at * TE).powi(2);
            assert!(error < bound, "{f:?} at {low} Hz: {error:e}");
            assert!(f.discretise(TE).pole_radius() < 1.0, "{f:?} is stable");
        }
    }

    #[test]
    fn a_low_pass_settles_on_its_input_and_cuts_nyquist() {
        let lp = FilterConfig::LowPass {
            frequency_hz: 200.0,
            damping_ratio: 0.707,
        };
        let biquad = lp.discretise(TE);
        let mut state = [0.0; 2];
        let last = (0..2000).map(|_| biquad.step(&mut state, 1.0)).last();
        assert!(last.is_some_and(|y| (y - 1.0).abs() < 1e-12), "{last:?}");
        assert!(gain(&lp, nyquist_hz(TE)) < 1e-12, "a zero at Nyquist");
        // −3 dB at its frequency for ζ = 1/√2 (exact there: pre-warped).
        assert!((gain(&lp, 200.0) - 0.5_f64.sqrt()).abs() < 2e-3);
    }

    #[test]
    fn the_step_is_the_transfer_function() {
        // A sinusoid through the section settles on the response's gain and phase.
        let b = notch().discretise(TE);
        let f = 25.0;
        let mut state = [0.0; 2];
        let samples = 40_000;
        let out: Vec<f64> = (0..samples)
            .map(|n| b.step(&mut state, (TAU * f * n as f64 * TE).sin()))
            .collect();
        let h = b.response(f, TE);
        let worst = (samples - 2000..samples)
            .map(|n| {
                let t = n as f64 * TE;
                (out[n] - h.norm() * (TAU * f * t + h.arg()).sin()).abs()
            })
            .fold(0.0, f64::max);
        assert!(worst < 1e-9, "{worst:e}");
    }

    #[test]
    fn the_warp_maps_the_design_frequency_onto_itself() {
        assert!((warped_hz(40.0, 40.0, TE) - 40.0).abs() < 1e-9);
        // Above it the bilinear transform compresses toward Nyquist.
        let high = warped_hz(800.0, 40.0, TE);
        assert!(high < 800.0 && high < nyquist_hz(TE), "{high}");
        assert!((warped_hz(1e9, 40.0, TE) - nyquist_hz(TE)).abs() < 1e-3);
    }
}
