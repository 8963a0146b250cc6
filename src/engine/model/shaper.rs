//! Input shapers (Singer and Seering; the forms Klipper and the drive makers use): a short train
//! of impulses `Aᵢ·δ(t − tᵢ)`, `ΣAᵢ = 1`, convolved with a move so that a mode of frequency `f`
//! and damping `ζ` is left (nearly) still after it.
//!
//! With `K = e^{−ζπ/√(1−ζ²)}` and the damped period `Td = 1/(f·√(1−ζ²))`:
//! - ZV: `[1, K]/(1 + K)` at `[0, Td/2]`: no vibration at the design mode;
//! - ZVD: `[1, 2K, K²]/(1 + K)²` at `[0, Td/2, Td]`: also no slope of the vibration there;
//! - MZV: Klipper's `[1 − 1/√2, (√2 − 1)·K', (1 − 1/√2)·K'²]` normalised, at
//!   `[0, 3Td/8, 3Td/4]` with `K' = e^{−0.75·ζπ/√(1−ζ²)}`;
//! - EI: `[(1 + V)/4, (1 − V)/2·K, (1 + V)/4·K²]` at `[0, Td/2, Td]`, which leaves the
//!   tolerated vibration `V` at the design mode and widens the band where it stays below `V`;
//! - 2-hump EI: `x = (V²·(√(1 − V²) + 1))^{1/3}`, `a1 = (3x² + 2x + 3V²)/(16x)`,
//!   `[a1, (1/2 − a1)·K, (1/2 − a1)·K², a1·K³]` at `[0, Td/2, Td, 3Td/2]`.
//!
//! The residual vibration of a shaped step on a mode `(ω, ζ)`, relative to the unshaped step's,
//! is the classic `V(ω, ζ) = e^{−ζω·t_n}·|Σ Aᵢ·e^{ζω·tᵢ}·e^{jωd·tᵢ}|`, `ωd = ω·√(1−ζ²)`, `t_n`
//! the last impulse ([`Shaper::vibration`]).

use std::f64::consts::{PI, SQRT_2, TAU};

use serde::{Deserialize, Serialize};

/// The shaper types.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum ShaperKind {
    /// Zero vibration: two impulses, half a damped period long.
    Zv,
    /// Zero vibration and derivative: three impulses, one damped period.
    Zvd,
    /// Klipper's modified ZV: three impulses, three quarters of a damped period.
    Mzv,
    /// Extra insensitive, with a tolerated vibration: three impulses, one damped period.
    Ei,
    /// Two-hump extra insensitive: four impulses, one and a half damped periods.
    TwoHumpEi,
}

impl ShaperKind {
    /// Every kind, shortest first.
    pub const ALL: [Self; 5] = [Self::Zv, Self::Mzv, Self::Zvd, Self::Ei, Self::TwoHumpEi];

    /// Its name in a table.
    #[must_use]
    pub fn label(self) -> &'static str {
        match self {
            Self::Zv => "ZV",
            Self::Zvd => "ZVD",
            Self::Mzv => "MZV",
            Self::Ei => "EI",
            Self::TwoHumpEi => "2-hump EI",
        }
    }
}

/// A shaper designed for one mode.
#[derive(Clone, Debug, PartialEq)]
pub struct Shaper {
    /// The impulses' amplitudes, summing to 1 [-].
    pub amplitudes: Vec<f64>,
    /// Their times from the first \[s].
    pub times_s: Vec<f64>,
}

impl Shaper {
    /// The `kind` shaper for the mode `frequency_hz` (undamped, > 0) with damping ratio
    /// `damping_ratio` (0 to below 1) and, for the EI shapers, the tolerated vibration
    /// `tolerance` (0 to below 1; Klipper's 0.05).
    #[must_use]
    pub fn design(kind: ShaperKind, frequency_hz: f64, damping_ratio: f64, tolerance: f64) -> Self {
        let root = (1.0 - damping_ratio * damping_ratio).sqrt();
        let k = (-damping_ratio * PI / root).exp();
        let td = 1.0 / (frequency_hz * root);
        let (amplitudes, periods): (Vec<f64>, Vec<f64>) = match kind {
            ShaperKind::Zv => (vec![1.0, k], vec![0.0, 0.5]),
            ShaperKind::Zvd => (vec![1.0, 2.0 * k, k * k], vec![0.0, 0.5, 1.0]),
            ShaperKind::Mzv => {
                let k = (-0.75 * damping_ratio * PI / root).exp();
                let a1 = 1.0 - 1.0 / SQRT_2;
                (
                    vec![a1, (SQRT_2 - 1.0) * k, a1 * k * k],
                    vec![0.0, 0.375, 0.75],
                )
            }
            ShaperKind::Ei => {
                let v = tolerance;
                (
                    vec![
                        0.25 * (1.0 + v),
                        0.5 * (1.0 - v) * k,
                        0.25 * (1.0 + v) * k * k,
                    ],
                    vec![0.0, 0.5, 1.0],
                )
            }
            ShaperKind::TwoHumpEi => {
                let v2 = tolerance * tolerance;
                let x = (v2 * ((1.0 - v2).sqrt() + 1.0)).cbrt();
                let a1 = (3.0 * x * x + 2.0 * x + 3.0 * v2) / (16.0 * x);
                let a2 = (0.5 - a1) * k;
                (
                    vec![a1, a2, a2 * k, a1 * k * k * k],
                    vec![0.0, 0.5, 1.0, 1.5],
                )
            }
        };
        let sum: f64 = amplitudes.iter().sum();
        Self {
            amplitudes: amplitudes.iter().map(|a| a / sum).collect(),
            times_s: periods.iter().map(|p| p * td).collect(),
        }
    }

    /// This shaper convolved with `other`: an impulse at every `tᵢ + τⱼ` of amplitude `Aᵢ·Bⱼ`
    /// (impulses that coincide merged), so that its vibration on any mode is the product of the
    /// two (the transform of a convolution is the product of the transforms): a two-mode shaper,
    /// each factor designed for its mode. It lasts the sum of their durations.
    #[must_use]
    pub fn convolved(&self, other: &Self) -> Self {
        let mut impulses: Vec<(f64, f64)> = self
            .times_s
            .iter()
            .zip(&self.amplitudes)
            .flat_map(|(t, a)| {
                other
                    .times_s
                    .iter()
                    .zip(&other.amplitudes)
                    .map(move |(u, b)| (t + u, a * b))
            })
            .collect();
        impulses.sort_by(|x, y| x.0.total_cmp(&y.0));
        let mut merged: Vec<(f64, f64)> = Vec::with_capacity(impulses.len());
        for (t, a) in impulses {
            match merged.last_mut() {
                Some(last) if (t - last.0).abs() <= 1e-12 => last.1 += a,
                _ => merged.push((t, a)),
            }
        }
        Self {
            times_s: merged.iter().map(|m| m.0).collect(),
            amplitudes: merged.iter().map(|m| m.1).collect(),
        }
    }

    /// How much the shaper lengthens a move: its last impulse's time \[s].
    #[must_use]
    pub fn duration_s(&self) -> f64 {
        self.times_s.last().copied().unwrap_or(0.0)
    }

    /// The residual vibration of a shaped step on the mode `frequency_hz`, `damping_ratio`,
    /// relative to the unshaped step's [-] (see the module's notes).
    #[must_use]
    pub fn vibration(&self, frequency_hz: f64, damping_ratio: f64) -> f64 {
        let w = TAU * frequency_hz;
        let wd = w * (1.0 - damping_ratio * damping_ratio).sqrt();
        let decay = damping_ratio * w;
        let (c, s) =
            self.amplitudes
                .iter()
                .zip(&self.times_s)
                .fold((0.0, 0.0), |(c, s), (a, t)| {
                    let g = a * (decay * (t - self.duration_s())).exp();
                    (c + g * (wd * t).cos(), s + g * (wd * t).sin())
                });
        c.hypot(s)
    }

    /// The band of mode frequencies around `design_hz` over which the vibration stays at or
    /// below `level`, as relative errors `(below, above)` of the design frequency (negative,
    /// positive) [-], searched to ±90 % in steps of 0.01 %.
    #[cfg(test)]
    #[must_use]
    fn tolerance_band(&self, design_hz: f64, damping_ratio: f64, level: f64) -> (f64, f64) {
        let within = |e: f64| self.vibration(design_hz * (1.0 + e), damping_ratio) <= level;
        let step = 1e-4;
        let reach = |sign: f64| {
            let mut e = 0.0;
            while e < 0.9 && within(sign * (e + step)) {
                e += step;
            }
            sign * e
        };
        (reach(-1.0), reach(1.0))
    }
}

/// The residual vibration a jerk pulse of `jerk_time_s` leaves on the mode `frequency_hz`,
/// `damping_ratio`, relative to the acceleration step it replaces [-]: the bang-bang-jerk move is
/// the bang-bang-acceleration one convolved with a box of width `Tj`, a continuous shaper whose
/// vibration is `|1 − e^{−λ·Tj}|/(|λ|·Tj)` with `λ = ζω + jωd`; undamped, the `|sinc(ω·Tj/2)|`
/// of eq. 3, zero at every multiple of the period.
#[must_use]
pub fn jerk_pulse_vibration(jerk_time_s: f64, frequency_hz: f64, damping_ratio: f64) -> f64 {
    if jerk_time_s <= 0.0 {
        return 1.0;
    }
    let w = TAU * frequency_hz;
    let (sigma, wd) = (
        damping_ratio * w,
        w * (1.0 - damping_ratio * damping_ratio).sqrt(),
    );
    let decay = (-sigma * jerk_time_s).exp();
    let (re, im) = (
        1.0 - decay * (wd * jerk_time_s).cos(),
        decay * (wd * jerk_time_s).sin(),
    );
    re.hypot(im) / (sigma.hypot(wd) * jerk_time_s)
}

#[cfg(test)]
mod tests {
    use super::*;

    const F: f64 = 12.68;

    #[test]
    fn every_shaper_sums_to_one_and_lasts_what_its_design_says() {
        for zeta in [0.0_f64, 0.03, 0.1] {
            let td = 1.0 / (F * (1.0 - zeta * zeta).sqrt());
            for (kind, periods) in [
                (ShaperKind::Zv, 0.5),
                (ShaperKind::Mzv, 0.75),
                (ShaperKind::Zvd, 1.0),
                (ShaperKind::Ei, 1.0),
                (ShaperKind::TwoHumpEi, 1.5),
            ] {
                let s = Shaper::design(kind, F, zeta, 0.05);
                let sum: f64 = s.amplitudes.iter().sum();
                assert!((sum - 1.0).abs() < 1e-15, "{kind:?}: {sum}");
                assert!(s.amplitudes.iter().all(|a| *a > 0.0));
                assert!((s.duration_s() - periods * td).abs() < 1e-15, "{kind:?}");
            }
        }
    }

    #[test]
    fn zero_vibration_shapers_cancel_their_mode_to_rounding_and_ei_leaves_its_tolerance() {
        for zeta in [0.0, 0.03, 0.1] {
            for kind in [ShaperKind::Zv, ShaperKind::Zvd] {
                let v = Shaper::design(kind, F, zeta, 0.05).vibration(F, zeta);
                assert!(v < 1e-14, "{kind:?}, ζ {zeta}: {v}");
            }
            // EI leaves exactly the tolerated vibration at its design mode when undamped.
            let v = Shaper::design(ShaperKind::Ei, F, 0.0, 0.05).vibration(F, 0.0);
            assert!((v - 0.05).abs() < 1e-14, "EI: {v}");
        }
        // The unshaped step: one unit impulse leaves all the vibration.
        let unit = Shaper {
            amplitudes: vec![1.0],
            times_s: vec![0.0],
        };
        assert!((unit.vibration(F, 0.03) - 1.0).abs() < 1e-15);
    }

    #[test]
    fn zvd_has_a_flat_vibration_at_its_mode_where_zv_has_a_slope() {
        let slope = |kind| {
            let s = Shaper::design(kind, F, 0.0, 0.05);
            let h = 1e-4 * F;
            (s.vibration(F + h, 0.0) - s.vibration(F - h, 0.0)) / (2.0 * h)
        };
        let zv = Shaper::design(ShaperKind::Zv, F, 0.0, 0.05);
        // |cos(π·f/(2F))| about F: its slope is π/(2F) on each side.
        let h = 1e-6 * F;
        let right = zv.vibration(F + h, 0.0) / h;
        assert!((right - PI / (2.0 * F)).abs() < 1e-6, "{right}");
        assert!(slope(ShaperKind::Zvd).abs() < 1e-6);
    }

    #[test]
    fn the_undamped_tolerance_bands_are_the_textbook_ones() {
        // ZV's vibration undamped is |cos(π·r/2)|, r = f/F: below 5 % for |1 − r| ≤
        // 1 − (2/π)·acos(0.05) = 3.18 %; ZVD's cos² gives 14.4 %.
        let zv = Shaper::design(ShaperKind::Zv, F, 0.0, 0.05).tolerance_band(F, 0.0, 0.05);
        let expected = 1.0 - 2.0 / PI * 0.05_f64.acos();
        assert!((zv.1 - expected).abs() < 2e-4, "{zv:?} against {expected}");
        let zvd = Shaper::design(ShaperKind::Zvd, F, 0.0, 0.05).tolerance_band(F, 0.0, 0.05);
        let expected = 1.0 - 2.0 / PI * 0.05_f64.sqrt().acos();
        assert!(
            (zvd.1 - expected).abs() < 2e-4,
            "{zvd:?} against {expected}"
        );
        assert!((zvd.0 + expected).abs() < 2e-4, "symmetric: {zvd:?}");
    }

    #[test]
    fn a_convolved_shaper_leaves_the_product_of_its_factors_vibrations() {
        let low = Shaper::design(ShaperKind::Zv, F, 0.03, 0.05);
        let high = Shaper::design(ShaperKind::Ei, 40.2, 0.02, 0.05);
        let both = low.convolved(&high);
        assert_eq!(both.amplitudes.len(), 6, "2 × 3 impulses, none coincide");
        assert!((both.amplitudes.iter().sum::<f64>() - 1.0).abs() < 1e-15);
        assert!((both.duration_s() - low.duration_s() - high.duration_s()).abs() < 1e-15);
        for (f, zeta) in [
            (F, 0.03),
            (40.2, 0.02),
            (7.0, 0.0),
            (25.0, 0.1),
            (90.0, 0.05),
        ] {
            let product = low.vibration(f, zeta) * high.vibration(f, zeta);
            let v = both.vibration(f, zeta);
            assert!((v - product).abs() < 1e-13, "{f} Hz: {v} vs {product}");
        }
        assert!(both.vibration(F, 0.03) < 1e-13, "ZV still cancels its mode");
        // Two ZV at one frequency: the ZVD (its middle impulses coincide and merge).
        let zv = Shaper::design(ShaperKind::Zv, F, 0.0, 0.05);
        let zvd = Shaper::design(ShaperKind::Zvd, F, 0.0, 0.05);
        let twice = zv.convolved(&zv);
        assert_eq!(twice.times_s.len(), 3);
        for (a, b) in twice.amplitudes.iter().zip(&zvd.amplitudes) {
            assert!((a - b).abs() < 1e-15);
        }
    }
}
