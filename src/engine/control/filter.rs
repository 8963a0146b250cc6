//! The second-order filters a servo drive puts in its loops: notch, low-pass and a general
//! biquad, each designed in continuous time and discretised as drives discretise them, by the
//! bilinear transform pre-warped at the filter's own frequency. They are a block of the control
//! laws, beside the PFC and the PI: a strategy's law runs its filters on its speed loop's
//! feedback and its current set-point ([`law_filters`](super::strategy::law_filters)), so the
//! simulation, the linear analysis and the generated C see them as part of the controller. This
//! module designs and steps sections; which strategy carries which is the scenario's.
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
//! elsewhere: a continuous `ω` lands on `(2/Te)·atan(ω/K)`. The section is
//! `y(n) = b₀·x(n) + b₁·x(n−1) + b₂·x(n−2) − a₁·y(n−1) − a₂·y(n−2)`, stepped in the transposed
//! direct form II.

use std::f64::consts::TAU;

use nalgebra::{Complex, DMatrix, DVector};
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

    /// The filter in a few words: `notch at 40.26 Hz, depth 0.100 (-20.0 dB), width 20.00 Hz`.
    #[must_use]
    pub fn describe(&self) -> String {
        match *self {
            Self::Notch {
                frequency_hz,
                depth,
                width_hz,
            } => format!(
                "notch at {frequency_hz:.2} Hz, depth {depth:.3} ({:.1} dB), width {width_hz:.2} Hz",
                20.0 * depth.log10()
            ),
            Self::LowPass {
                frequency_hz,
                damping_ratio,
            } => format!("low-pass at {frequency_hz:.2} Hz, damping {damping_ratio:.3}"),
            Self::Biquad {
                numerator_hz,
                numerator_damping,
                denominator_hz,
                denominator_damping,
            } => format!(
                "biquad: numerator {numerator_hz:.2} Hz (damping {numerator_damping:.3}), \
                 denominator {denominator_hz:.2} Hz (damping {denominator_damping:.3})"
            ),
        }
    }

    /// The continuous response at `frequency_hz` \[Hz].
    #[cfg(test)]
    #[must_use]
    fn continuous_response(&self, frequency_hz: f64) -> Complex<f64> {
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
    fn step(&self, state: &mut BiquadState, x: f64) -> f64 {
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
    #[cfg(test)]
    #[must_use]
    fn pole_radius(&self) -> f64 {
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

/// Most second-order sections a strategy's drive filters have, on its speed feedback and its
/// current set-point together.
pub const MAX_SECTIONS: usize = 4;

/// Where a drive filter sits in a speed loop.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum FilterPlace {
    /// On the measured speed the speed loop compares with its reference (the speed estimated
    /// from the encoder).
    SpeedFeedback,
    /// On the current set-point the speed loop sends to the current loop; the drive clips the
    /// filtered set-point to its limit.
    #[default]
    CurrentSetpoint,
}

impl FilterPlace {
    /// Both, in the order a front end offers them.
    pub const ALL: [Self; 2] = [Self::SpeedFeedback, Self::CurrentSetpoint];

    /// A short human name.
    #[must_use]
    pub fn label(self) -> &'static str {
        match self {
            Self::SpeedFeedback => "speed feedback",
            Self::CurrentSetpoint => "current set-point",
        }
    }
}

/// One drive filter of a strategy: the section and where it sits.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DriveFilter {
    /// Where it sits. Default: the current set-point.
    #[serde(default)]
    pub place: FilterPlace,
    /// The section.
    pub filter: FilterConfig,
}

/// Sections in series (at most [`MAX_SECTIONS`]), compiled for the per-sample loop.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sections {
    biquads: [Biquad; MAX_SECTIONS],
    count: usize,
}

/// The delayed values of every section of a [`Sections`].
pub type SectionsState = [BiquadState; MAX_SECTIONS];

impl Default for Sections {
    fn default() -> Self {
        Self::none()
    }
}

impl Sections {
    /// No section: the signal passes unchanged.
    #[must_use]
    fn none() -> Self {
        Self {
            biquads: [Biquad {
                b: [1.0, 0.0, 0.0],
                a: [0.0, 0.0],
            }; MAX_SECTIONS],
            count: 0,
        }
    }

    /// `biquads` in series, the first applied first; beyond [`MAX_SECTIONS`] they are dropped
    /// (the scenario's check refuses more).
    #[must_use]
    pub fn new(biquads: &[Biquad]) -> Self {
        let mut sections = Self::none();
        for (slot, b) in sections.biquads.iter_mut().zip(biquads) {
            *slot = *b;
        }
        sections.count = biquads.len().min(MAX_SECTIONS);
        sections
    }

    /// The sections, in their order.
    #[must_use]
    pub fn as_slice(&self) -> &[Biquad] {
        self.biquads.get(..self.count).unwrap_or_default()
    }

    /// Whether there is none.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// The output for the input `x`, every section's state advanced.
    #[inline]
    pub fn step(&self, state: &mut SectionsState, x: f64) -> f64 {
        let mut v = x;
        for (biquad, s) in self.as_slice().iter().zip(state.iter_mut()) {
            v = biquad.step(s, v);
        }
        v
    }

    /// The state that holds a constant input `x0`: each section (of unit DC gain) passes it,
    /// `s₀ = (b₁ + b₂ − a₁ − a₂)·x0`, `s₁ = (b₂ − a₂)·x0`.
    #[must_use]
    pub fn rest(&self, x0: f64) -> SectionsState {
        let mut state = [[0.0; 2]; MAX_SECTIONS];
        for (s, b) in state.iter_mut().zip(self.as_slice()) {
            *s = [
                (b.b[1] + b.b[2] - b.a[0] - b.a[1]) * x0,
                (b.b[2] - b.a[1]) * x0,
            ];
        }
        state
    }

    /// The response of the series at `frequency_hz` \[Hz] sampled every `sample_time_s` \[s].
    #[must_use]
    pub fn response(&self, frequency_hz: f64, sample_time_s: f64) -> Complex<f64> {
        self.as_slice()
            .iter()
            .map(|b| b.response(frequency_hz, sample_time_s))
            .product()
    }

    /// The series as a state-space system `s(n+1) = A·s(n) + B·x(n)`, `y(n) = C·s(n) + D·x(n)`
    /// whose states are each section's two delayed values in turn (as [`Self::step`] holds
    /// them): `(A, B, C, D)`.
    #[must_use]
    pub fn state_space(&self) -> (DMatrix<f64>, DVector<f64>, DVector<f64>, f64) {
        let n = 2 * self.count;
        let mut a = DMatrix::zeros(n, n);
        let mut b = DVector::zeros(n);
        // The signal between sections, `cv·s + dv·x`.
        let mut cv = DVector::zeros(n);
        let mut dv = 1.0;
        for (k, q) in self.as_slice().iter().enumerate() {
            let (i, j) = (2 * k, 2 * k + 1);
            let (g0, g1) = (q.b[1] - q.a[0] * q.b[0], q.b[2] - q.a[1] * q.b[0]);
            for c in 0..n {
                a[(i, c)] += g0 * cv[c];
                a[(j, c)] += g1 * cv[c];
            }
            a[(i, i)] -= q.a[0];
            a[(i, j)] += 1.0;
            a[(j, i)] -= q.a[1];
            b[i] = g0 * dv;
            b[j] = g1 * dv;
            cv *= q.b[0];
            cv[i] += 1.0;
            dv *= q.b[0];
        }
        (a, b, cv, dv)
    }
}

/// The Nyquist frequency of `sample_time_s` \[Hz].
#[cfg(test)]
#[must_use]
fn nyquist_hz(sample_time_s: f64) -> f64 {
    0.5 / sample_time_s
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
    fn sections_in_series_step_rest_and_realise_their_product() {
        let configs = [
            notch(),
            FilterConfig::LowPass {
                frequency_hz: 150.0,
                damping_ratio: 0.5,
            },
            FilterConfig::Biquad {
                numerator_hz: 70.0,
                numerator_damping: 0.05,
                denominator_hz: 90.0,
                denominator_damping: 0.4,
            },
        ];
        let biquads: Vec<Biquad> = configs.iter().map(|c| c.discretise(TE)).collect();
        let sections = Sections::new(&biquads);
        // At rest on a constant, every sample gives the constant back.
        let mut state = sections.rest(0.37);
        for _ in 0..5 {
            assert!((sections.step(&mut state, 0.37) - 0.37).abs() < 1e-14);
        }
        // The realisation's response is the product of the sections'.
        let (a, b, c, d) = sections.state_space();
        assert_eq!(a.nrows(), 6);
        for f in [1.0, 33.0, 40.0, 88.0, 400.0] {
            let z = Complex::from_polar(1.0, TAU * f * TE);
            let resolvent = (DMatrix::<Complex<f64>>::identity(6, 6) * z - a.map(Complex::from))
                .try_inverse()
                .expect("no pole on the circle");
            let realised =
                (c.map(Complex::from).transpose() * resolvent * b.map(Complex::from))[(0, 0)] + d;
            let product = sections.response(f, TE);
            assert!(
                (realised - product).norm() < 1e-10 * product.norm().max(1e-3),
                "{f} Hz: {realised} vs {product}"
            );
        }
        // The step follows the realisation sample by sample.
        let mut stepped = [[0.0; 2]; MAX_SECTIONS];
        let mut x = DVector::zeros(6);
        for n in 0..200 {
            let u = (0.3 * n as f64).sin() + 0.1;
            let y = sections.step(&mut stepped, u);
            let realised = c.dot(&x) + d * u;
            assert!((y - realised).abs() < 1e-12, "sample {n}");
            x = &a * &x + &b * u;
        }
        assert!(Sections::none().is_empty());
        assert_eq!(
            Sections::none().step(&mut stepped, 2.5),
            2.5,
            "no section passes"
        );
    }
}
