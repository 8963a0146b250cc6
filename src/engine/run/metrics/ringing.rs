//! The load ringing read as the samples come: the deflection after the move minus its centred
//! average over one load-mode period ([`AverageWindow`], slid a sample at a time with its
//! [`Cursor`] kept in registers over a stretch), or with a chain's further modes over the
//! windows of every period in series ([`Cascade`]). The parent module's documentation defines
//! the reading; which deflections it reads is the scorer's.

use super::maxima::raise;

/// The load ringing read as the samples come (see [the run's
/// documentation](crate::engine::run#load-ringing)): the deflection minus its centred average over
/// one load-mode period, largest over the windows after the move.
///
/// The window's weights are `w(k) = clamp(h + 1/2 − |k|, 0, 1)` over the samples `k` around the
/// centre, `h = T/(2·Te)`: full weight up to `h − 1/2`, one edge sample a side weighted by the
/// fraction it covers, `Σw = 2h` (a box of exactly one period, sampled).
#[derive(Clone, Debug)]
pub(super) struct Ringing {
    /// The window's shape.
    shape: AverageWindow,
    /// The last `len` deflections \[m], twice over (each sample is written at `i` and `i + len`),
    /// so that the window is always the contiguous `buffer[start..start + len]`.
    buffer: Vec<f64>,
    /// Where it stands.
    at: Cursor,
    /// With further modes, the windows in series that read the ringing instead.
    cascade: Option<Cascade>,
}

/// The ringing of an axis with several modes: the deflection minus its centred average over one
/// period of each mode in turn (a box average over each period, in series: the convolution of
/// the boxes, which removes a sinusoid at every mode and reproduces a linear stretch), largest
/// over the windows after the move.
#[derive(Clone, Debug)]
struct Cascade {
    /// The weights of the averaging kernel, symmetric, of odd length `len`, summing to 1.
    weights: Vec<f64>,
    /// The last `len` deflections \[m], twice over as in [`Ringing`].
    buffer: Vec<f64>,
    /// Where the oldest sample is.
    start: usize,
    /// How many samples it holds (up to `len`).
    filled: usize,
    /// The largest ringing read, negative before the first full window \[m].
    largest_m: f64,
}

impl Cascade {
    /// The windows of the periods `periods_s` \[s] sampled every `te_s` \[s] (a period spanning
    /// fewer than two samples is left out, as [`Ringing`] leaves it); `None` when none is left.
    fn new(periods_s: impl Iterator<Item = f64>, te_s: f64) -> Option<Self> {
        let mut weights = vec![1.0];
        for period_s in periods_s {
            let half = 0.5 * period_s / te_s;
            if !(half.is_finite() && half >= 1.0) {
                continue;
            }
            let reach = (half - 0.5).floor() as usize + 1;
            let boxed: Vec<f64> = (0..=2 * reach)
                .map(|i| (half + 0.5 - i.abs_diff(reach) as f64).clamp(0.0, 1.0) / (2.0 * half))
                .collect();
            let mut wider = vec![0.0; weights.len() + boxed.len() - 1];
            for (i, w) in weights.iter().enumerate() {
                for (j, b) in boxed.iter().enumerate() {
                    wider[i + j] += w * b;
                }
            }
            weights = wider;
        }
        (weights.len() > 1).then(|| Self {
            buffer: vec![0.0; 2 * weights.len()],
            weights,
            start: 0,
            filled: 0,
            largest_m: -1.0,
        })
    }

    /// Reads one deflection \[m].
    fn add(&mut self, deflection_m: f64) {
        let len = self.weights.len();
        if self.filled < len {
            self.buffer[self.filled] = deflection_m;
            self.buffer[self.filled + len] = deflection_m;
            self.filled += 1;
            if self.filled < len {
                return;
            }
        } else {
            self.buffer[self.start] = deflection_m;
            self.buffer[self.start + len] = deflection_m;
            self.start = (self.start + 1) % len;
        }
        let window = &self.buffer[self.start..self.start + len];
        let average: f64 = window.iter().zip(&self.weights).map(|(d, w)| d * w).sum();
        raise(&mut self.largest_m, (window[len / 2] - average).abs());
    }
}

/// The shape of [`Ringing`]'s window.
#[derive(Clone, Copy, Debug)]
struct AverageWindow {
    /// Half the window \[samples]; 0 when the mode is too fast for the sampling to see.
    half: f64,
    /// Full-weight samples on each side of the centre.
    full: usize,
    /// Weight of each edge sample.
    edge: f64,
    /// The window's length `2·full + 3` \[samples].
    len: usize,
}

/// Where [`Ringing`] stands: copied out for a stretch of samples and back, so that the loop over
/// them keeps it in registers (its buffer's writes cannot alias locals).
#[derive(Clone, Copy, Debug)]
struct Cursor {
    start: usize,
    /// How many samples it holds (up to `len`).
    filled: usize,
    /// The sum of the window's inner (full-weight) samples \[m].
    inner_sum_m: f64,
    /// Slides until the inner sum is summed afresh (once a window, so that its rounding does not
    /// grow over a long run).
    until_resum: usize,
    /// The largest ringing read, negative before the first full window \[m].
    largest_m: f64,
}

impl Ringing {
    /// The ringing of the load mode of period `period_s` \[s], and of the `further_s` \[s]
    /// (0 for none), sampled every `te_s` \[s].
    pub(super) fn new(period_s: f64, further_s: &[f64], te_s: f64) -> Self {
        let cascade = further_s
            .iter()
            .any(|&p| p > 0.0)
            .then(|| {
                let periods = std::iter::once(period_s).chain(further_s.iter().copied());
                Cascade::new(periods.filter(|&p| p > 0.0), te_s)
            })
            .flatten();
        let half = 0.5 * period_s / te_s;
        // A mode whose period spans fewer than two samples is above the Nyquist frequency: no
        // average over it can be formed, and the ringing is not read.
        let (half, full, edge) = if half.is_finite() && half >= 1.0 {
            let full = (half - 0.5).floor();
            (half, full as usize, half + 0.5 - (full + 1.0))
        } else {
            (0.0, 0, 0.0)
        };
        let len = 2 * full + 3;
        Self {
            shape: AverageWindow {
                half,
                full,
                edge,
                len,
            },
            buffer: vec![0.0; 2 * len],
            at: Cursor {
                start: 0,
                filled: 0,
                inner_sum_m: 0.0,
                until_resum: 0,
                largest_m: -1.0,
            },
            cascade,
        }
    }

    /// The largest ringing read, negative before the first full window \[m].
    pub(super) fn largest_m(&self) -> f64 {
        self.cascade
            .as_ref()
            .map_or(self.at.largest_m, |c| c.largest_m)
    }

    /// Reads the deflections `deflections_m` \[m], in their order.
    pub(super) fn add_all(&mut self, deflections_m: impl Iterator<Item = f64>) {
        if let Some(cascade) = &mut self.cascade {
            deflections_m.for_each(|d| cascade.add(d));
            return;
        }
        let shape = self.shape;
        if shape.half == 0.0 {
            return;
        }
        let mut at = self.at;
        let buffer = self.buffer.as_mut_slice();
        for deflection_m in deflections_m {
            at.add(&shape, buffer, deflection_m);
        }
        self.at = at;
    }
}

impl Cursor {
    /// Reads one deflection \[m] into `buffer`, a window of `shape`.
    #[inline(always)]
    fn add(&mut self, shape: &AverageWindow, buffer: &mut [f64], deflection_m: f64) {
        let len = shape.len;
        if self.filled < len {
            buffer[self.filled] = deflection_m;
            buffer[self.filled + len] = deflection_m;
            self.filled += 1;
            if self.filled < len {
                return;
            }
        } else {
            // Slide by one: the first inner sample becomes the leading edge, the trailing edge
            // an inner sample, and the new sample, written over the oldest, the trailing edge.
            let window = &buffer[self.start..self.start + len];
            self.inner_sum_m += window[len - 1] - window[1];
            buffer[self.start] = deflection_m;
            buffer[self.start + len] = deflection_m;
            self.start = if self.start + 1 == len {
                0
            } else {
                self.start + 1
            };
        }
        let window = &buffer[self.start..self.start + len];
        if self.until_resum == 0 {
            self.inner_sum_m = window[1..len - 1].iter().sum();
            self.until_resum = len;
        }
        self.until_resum -= 1;
        let edges = window[0] + window[len - 1];
        let average = (self.inner_sum_m + shape.edge * edges) / (2.0 * shape.half);
        let ringing = (window[shape.full + 1] - average).abs();
        raise(&mut self.largest_m, ringing);
    }
}
