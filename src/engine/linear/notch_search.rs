//! The search for one mode's notch: over widths on a geometric grid, the shallowest notch of
//! each that keeps the loop the margin below 1 over the mode's band on every plant, and of those
//! the one with the least phase lag at the crossover (see `notch`'s notes). It judges no budget
//! and says nothing of why a mode gets no notch (that is `notch_verdict`'s).

use nalgebra::Complex;

use crate::engine::control::filter::FilterConfig;

/// Widths tried per mode.
const WIDTHS: usize = 48;

/// `n` points from `lo` to `hi`, geometrically spaced.
pub(super) fn geometric(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    let ratio = (hi / lo).ln();
    (0..n)
        .map(|i| lo * (ratio * i as f64 / (n - 1).max(1) as f64).exp())
        .collect()
}

/// A mode's band as a search reads it: its frequencies, the loop on every plant there
/// (`loops[plant][frequency]`) and the gain of the notches placed before.
pub(super) struct ModeBand<'a> {
    pub(super) frequencies_hz: &'a [f64],
    pub(super) loops: &'a [Vec<Complex<f64>>],
    pub(super) placed_gain: &'a [f64],
}

/// The notch at `frequency_hz` with the least phase lag at `crossover_hz` that keeps
/// `|L·G·N| ≤ target` over the `band` (`G` the notches placed before), with that lag \[deg];
/// `None` when no width on the grid reaches it.
pub(super) fn search(
    frequency_hz: f64,
    band: &ModeBand<'_>,
    target: f64,
    crossover_hz: Option<f64>,
    te: f64,
) -> Option<(f64, FilterConfig)> {
    let notch = |width_hz: f64, depth: f64| FilterConfig::Notch {
        frequency_hz,
        depth,
        width_hz,
    };
    let fits = |n: &FilterConfig| {
        let biquad = n.discretise(te);
        band.loops.iter().all(|row| {
            row.iter()
                .zip(band.frequencies_hz)
                .zip(band.placed_gain)
                .all(|((l, &f), g)| l.norm() * g * biquad.response(f, te).norm() <= target)
        })
    };
    let lag = |n: &FilterConfig| {
        crossover_hz.map_or(0.0, |fc| {
            -n.discretise(te).response(fc, te).arg().to_degrees()
        })
    };
    let mut best: Option<(f64, FilterConfig)> = None;
    for width_hz in geometric(0.01 * frequency_hz, 2.0 * frequency_hz, WIDTHS) {
        if !fits(&notch(width_hz, 0.0)) {
            continue;
        }
        // The largest depth that fits: the shallowest notch of this width.
        let (mut lo, mut hi) = (0.0, 1.0);
        if fits(&notch(width_hz, 1.0)) {
            lo = 1.0;
        } else {
            for _ in 0..40 {
                let mid = 0.5 * (lo + hi);
                if fits(&notch(width_hz, mid)) {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
        }
        let candidate = notch(width_hz, lo);
        let cost = lag(&candidate);
        if best.as_ref().is_none_or(|(c, _)| cost < *c) {
            best = Some((cost, candidate));
        }
    }
    best
}
