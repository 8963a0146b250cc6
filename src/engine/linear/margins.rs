//! Frequency grids, Bode data and stability margins of an open loop.

use nalgebra::Complex;
use serde::Serialize;

use crate::engine::error::ScenarioError;

/// The frequencies of a loop analysis.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FrequencyGrid {
    /// Lowest frequency \[Hz]. Default 0.1; must be positive and below Nyquist.
    pub min_frequency_hz: f64,
    /// Points per decade of the logarithmic grid [-]. Default 200, at least 1.
    pub points_per_decade: usize,
}

impl Default for FrequencyGrid {
    fn default() -> Self {
        Self {
            min_frequency_hz: 0.1,
            points_per_decade: 200,
        }
    }
}

impl FrequencyGrid {
    /// The grid for sample time `te_s`: logarithmic from the lowest frequency to Nyquist
    /// `1/(2·Te)` (both included), with the `extra_hz` frequencies that lie inside merged in.
    ///
    /// # Errors
    /// [`ScenarioError::OutOfRange`] naming `frequency_grid.min_frequency_hz` when it is not in
    /// `(0, Nyquist)`, or `frequency_grid.points_per_decade` when it is 0.
    pub fn frequencies_hz(&self, te_s: f64, extra_hz: &[f64]) -> Result<Vec<f64>, ScenarioError> {
        let nyquist = 0.5 / te_s;
        let min = self.min_frequency_hz;
        if !(min.is_finite() && min > 0.0 && min < nyquist) {
            return Err(ScenarioError::OutOfRange {
                field: "frequency_grid.min_frequency_hz".to_owned(),
                value: format!("{min}"),
                allowed: format!("above 0 and below Nyquist {nyquist} Hz"),
            });
        }
        if self.points_per_decade == 0 {
            return Err(ScenarioError::OutOfRange {
                field: "frequency_grid.points_per_decade".to_owned(),
                value: "0".to_owned(),
                allowed: "at least 1".to_owned(),
            });
        }
        let decades = (nyquist / min).log10();
        let intervals = ((decades * self.points_per_decade as f64).ceil() as usize).max(1);
        let mut grid: Vec<f64> = (0..=intervals)
            .map(|i| min * (nyquist / min).powf(i as f64 / intervals as f64))
            .collect();
        if let Some(last) = grid.last_mut() {
            *last = nyquist;
        }
        grid.extend(
            extra_hz
                .iter()
                .copied()
                .filter(|f| f.is_finite() && *f > min && *f < nyquist),
        );
        grid.sort_by(f64::total_cmp);
        grid.dedup();
        Ok(grid)
    }
}

/// One point of a frequency response.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct BodePoint {
    /// Frequency \[Hz].
    pub frequency_hz: f64,
    /// Magnitude `20·log10|H|` \[dB].
    pub magnitude_db: f64,
    /// Phase, unwrapped along the grid from a start in (−270°, 90°] \[deg].
    pub phase_deg: f64,
}

/// A gain margin: the factor by which the loop gain may grow (positive dB) or shrink (negative
/// dB) before the Nyquist curve passes through −1, at a phase crossover.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct GainMargin {
    /// Phase crossover: `L` is real and negative there \[Hz].
    pub frequency_hz: f64,
    /// `−20·log10|L|` at the crossover \[dB].
    pub margin_db: f64,
}

/// A phase margin: the extra phase lag that brings the loop to −1, at a gain crossover.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PhaseMargin {
    /// Gain crossover: `|L| = 1` there \[Hz].
    pub frequency_hz: f64,
    /// `180° + arg L`, wrapped to (−180°, 180°] \[deg].
    pub margin_deg: f64,
}

/// Stability margins of an open loop `L` over a frequency range.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Margins {
    /// The smallest gain margin in absolute dB; `None` when the phase never crosses −180°. It is
    /// negative for a conditionally stable loop whose gain may not drop (MATLAB's `margin`
    /// reports this one).
    pub gain_margin: Option<GainMargin>,
    /// The smallest positive gain margin: how far the gain may rise before the loop goes
    /// unstable; `None` when no phase crossover limits it.
    pub upward_gain_margin: Option<GainMargin>,
    /// The smallest phase margin in absolute degrees; `None` when `|L|` never crosses 1.
    pub phase_margin: Option<PhaseMargin>,
    /// Every phase crossover, by frequency.
    pub gain_margins: Vec<GainMargin>,
    /// Every gain crossover, by frequency.
    pub phase_margins: Vec<PhaseMargin>,
    /// `Ms = max |1/(1 + L)|` [-] (meaningful for a stable closed loop).
    pub sensitivity_peak: f64,
    /// Where `Ms` is reached \[Hz].
    pub sensitivity_peak_hz: f64,
}

impl Margins {
    /// The gain margin as an engineer reads it: the upward margin, and the downward one as well
    /// when the loop is conditionally stable; e.g. `+35.5 dB @ 496.7 Hz, −12.6 dB @ 3.31 Hz`.
    #[must_use]
    pub fn gain_margin_summary(&self) -> String {
        let text = |g: &GainMargin| format!("{:+.1} dB @ {:.3} Hz", g.margin_db, g.frequency_hz);
        let downward = self
            .gain_margin
            .filter(|g| g.margin_db < 0.0)
            .map(|g| text(&g));
        match (self.upward_gain_margin.as_ref().map(text), downward) {
            (Some(up), Some(down)) => format!("{up}, {down}"),
            (Some(one), None) | (None, Some(one)) => one,
            (None, None) => "none (the phase never crosses −180°)".to_owned(),
        }
    }

    /// The phase margin with its crossover, e.g. `58.6° @ 5.61 Hz`.
    #[must_use]
    pub fn phase_margin_summary(&self) -> String {
        self.phase_margin.map_or_else(
            || "none (|L| never crosses 0 dB)".to_owned(),
            |p| format!("{:.1}° @ {:.3} Hz", p.margin_deg, p.frequency_hz),
        )
    }
}

/// The margins and sensitivity peak of the open loop `open_loop(f)` sampled at the increasing
/// `frequencies_hz`, with every crossover refined by bisection and every sensitivity maximum by
/// golden-section search between the neighbouring grid points. Points where `open_loop` is not
/// finite are skipped. A response that is exactly real at a grid point (Nyquist, with
/// [`unit_circle_point`](super::system::unit_circle_point)) counts as crossing the real axis there.
#[must_use]
pub fn loop_margins(open_loop: &dyn Fn(f64) -> Complex<f64>, frequencies_hz: &[f64]) -> Margins {
    let points: Vec<(f64, Complex<f64>)> = frequencies_hz
        .iter()
        .map(|&f| (f, open_loop(f)))
        .filter(|(_, l)| l.is_finite())
        .collect();
    let freqs: Vec<f64> = points.iter().map(|p| p.0).collect();
    let imag: Vec<f64> = points.iter().map(|p| p.1.im).collect();
    let log_gain: Vec<f64> = points.iter().map(|p| p.1.norm().ln()).collect();
    let gain_margins: Vec<GainMargin> = crossings(&freqs, &imag, &|f| open_loop(f).im)
        .into_iter()
        .filter_map(|f| {
            let l = open_loop(f);
            (l.re < 0.0).then(|| GainMargin {
                frequency_hz: f,
                margin_db: -20.0 * l.norm().log10(),
            })
        })
        .collect();
    let phase_margins: Vec<PhaseMargin> =
        crossings(&freqs, &log_gain, &|f| open_loop(f).norm().ln())
            .into_iter()
            .map(|f| PhaseMargin {
                frequency_hz: f,
                margin_deg: wrap_deg(180.0 + open_loop(f).arg().to_degrees()),
            })
            .collect();
    let sensitivity = |f: f64| 1.0 / (1.0 + open_loop(f)).norm();
    let values: Vec<f64> = points.iter().map(|(_, l)| 1.0 / (1.0 + l).norm()).collect();
    let peak = refined_maximum(&freqs, &values, &sensitivity);
    let by_abs = |a: f64, b: f64| a.abs().total_cmp(&b.abs());
    Margins {
        gain_margin: gain_margins
            .iter()
            .copied()
            .min_by(|a, b| by_abs(a.margin_db, b.margin_db)),
        upward_gain_margin: gain_margins
            .iter()
            .copied()
            .filter(|g| g.margin_db > 0.0)
            .min_by(|a, b| a.margin_db.total_cmp(&b.margin_db)),
        phase_margin: phase_margins
            .iter()
            .copied()
            .min_by(|a, b| by_abs(a.margin_deg, b.margin_deg)),
        gain_margins,
        phase_margins,
        sensitivity_peak: peak.1,
        sensitivity_peak_hz: peak.0,
    }
}

/// The largest value of `g` from its samples `values = g(freqs)`: the largest sample, and every
/// local maximum of the samples refined by golden-section search between its neighbours;
/// `(frequency [Hz], value)`, `(NaN, 0)` when no sample is finite.
#[must_use]
pub(super) fn refined_maximum(freqs: &[f64], values: &[f64], g: &dyn Fn(f64) -> f64) -> (f64, f64) {
    let mut peak = (f64::NAN, 0.0);
    for (i, (&f, &v)) in freqs.iter().zip(values).enumerate() {
        if v.is_finite() && (peak.0.is_nan() || v > peak.1) {
            peak = (f, v);
        }
        let before = i
            .checked_sub(1)
            .and_then(|j| freqs.get(j).zip(values.get(j)));
        let after = freqs.get(i + 1).zip(values.get(i + 1));
        if let (Some((&lo, &v_lo)), Some((&hi, &v_hi))) = (before, after)
            && v >= v_lo
            && v >= v_hi
        {
            let (f_max, v_max) = golden_maximum(g, lo, hi);
            if v_max > peak.1 {
                peak = (f_max, v_max);
            }
        }
    }
    peak
}

/// The zeros of `h` located from its samples `values` at `freqs`: exact zeros at grid points,
/// and sign changes between neighbours refined by bisection in log-frequency.
fn crossings(freqs: &[f64], values: &[f64], h: &dyn Fn(f64) -> f64) -> Vec<f64> {
    let mut out = Vec::new();
    for (i, (&f, &v)) in freqs.iter().zip(values).enumerate() {
        if v == 0.0 {
            if i == 0 || values[i - 1] != 0.0 {
                out.push(f);
            }
            continue;
        }
        let (Some(&f_next), Some(&v_next)) = (freqs.get(i + 1), values.get(i + 1)) else {
            continue;
        };
        if v_next != 0.0 && (v < 0.0) != (v_next < 0.0) {
            out.push(bisect(h, f, f_next, v < 0.0));
        }
    }
    out
}

/// Bisection in log-frequency of `h` on `[lo, hi]`, where `h(lo) < 0` is `low_negative`.
fn bisect(h: &dyn Fn(f64) -> f64, mut lo: f64, mut hi: f64, low_negative: bool) -> f64 {
    for _ in 0..200 {
        if hi / lo - 1.0 <= 1e-14 {
            break;
        }
        let mid = (lo * hi).sqrt();
        let v = h(mid);
        if v == 0.0 {
            return mid;
        }
        if (v < 0.0) == low_negative {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    (lo * hi).sqrt()
}

/// Golden-section search for the maximum of `g` on `[lo, hi]` (in log-frequency).
fn golden_maximum(g: &dyn Fn(f64) -> f64, lo: f64, hi: f64) -> (f64, f64) {
    let ratio = (5.0_f64.sqrt() - 1.0) / 2.0;
    let (mut a, mut b) = (lo.ln(), hi.ln());
    let mut c = b - ratio * (b - a);
    let mut d = a + ratio * (b - a);
    let (mut gc, mut gd) = (g(c.exp()), g(d.exp()));
    for _ in 0..100 {
        if b - a <= 1e-12 {
            break;
        }
        if gc > gd || gd.is_nan() {
            b = d;
            d = c;
            gd = gc;
            c = b - ratio * (b - a);
            gc = g(c.exp());
        } else {
            a = c;
            c = d;
            gc = gd;
            d = a + ratio * (b - a);
            gd = g(d.exp());
        }
    }
    if gc > gd {
        (c.exp(), gc)
    } else {
        (d.exp(), gd)
    }
}

/// `deg` wrapped to (−180°, 180°].
fn wrap_deg(deg: f64) -> f64 {
    let w = deg.rem_euclid(360.0);
    if w > 180.0 { w - 360.0 } else { w }
}

/// Bode points of the complex responses `values` at `freqs`, phase unwrapped along the grid.
#[must_use]
pub fn bode(freqs: &[f64], values: &[Complex<f64>]) -> Vec<BodePoint> {
    let mut out = Vec::with_capacity(freqs.len());
    let mut previous: Option<f64> = None;
    for (&f, h) in freqs.iter().zip(values) {
        let raw = h.arg().to_degrees();
        let phase = match previous {
            None => {
                if raw > 90.0 {
                    raw - 360.0
                } else {
                    raw
                }
            }
            Some(p) => p + wrap_deg(raw - p),
        };
        if phase.is_finite() {
            previous = Some(phase);
        }
        out.push(BodePoint {
            frequency_hz: f,
            magnitude_db: 20.0 * h.norm().log10(),
            phase_deg: phase,
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn crossings_are_found_between_grid_points_and_at_exact_zeros() {
        let h = |f: f64| f - 2.0;
        let freqs = [1.0, 1.5, 3.0, 4.0];
        let values: Vec<f64> = freqs.iter().map(|&f| h(f)).collect();
        let found = crossings(&freqs, &values, &h);
        assert_eq!(found.len(), 1, "one crossing");
        assert_relative_eq!(found[0], 2.0, max_relative = 1e-12);
        let on_grid = crossings(&[1.0, 2.0, 3.0], &[-1.0, 0.0, 1.0], &h);
        assert_eq!(on_grid, vec![2.0], "an exact zero is a crossing, once");
    }

    #[test]
    fn wrapped_phase_lies_in_the_half_open_interval() {
        assert_relative_eq!(wrap_deg(190.0), -170.0);
        assert_relative_eq!(wrap_deg(-180.0), 180.0);
        assert_relative_eq!(wrap_deg(540.0), 180.0);
        assert_relative_eq!(wrap_deg(-10.0), -10.0);
    }

    #[test]
    fn grid_spans_to_nyquist_and_refuses_a_bad_lower_end() {
        let grid = FrequencyGrid::default();
        let f = grid.frequencies_hz(5e-4, &[16.4]).expect("grid");
        assert_relative_eq!(f[0], 0.1);
        assert_eq!(f.last().copied(), Some(1000.0), "ends at Nyquist");
        assert!(f.contains(&16.4), "extra frequency merged");
        assert!(f.windows(2).all(|w| w[0] < w[1]), "increasing");
        let bad = FrequencyGrid {
            min_frequency_hz: 2000.0,
            ..FrequencyGrid::default()
        };
        let err = bad.frequencies_hz(5e-4, &[]).expect_err("above Nyquist");
        assert!(
            err.to_string().contains("frequency_grid.min_frequency_hz"),
            "names the field: {err}"
        );
    }
}
