//! The planned move, exact: [`Trajectory`] as pieces of constant jerk, the bang-bang profiles
//! planned from their limits ([`Timing`]), a position step, or either move convolved with its
//! input shapers; its [`Setpoint`] at any time, its pieces as the generated C planner evaluates
//! them ([`Piece`]), and the move sampled every `Te`: kept in a [`SampledReference`], or read
//! sample by sample keeping nothing ([`OnDemand`]). Above `setpoints`, whose [`Setpoints`] it
//! fills and implements.
use std::ops::Range;

use super::config::{Profile, TrajectoryConfig};
use super::setpoints::{SampledReference, Series, Setpoints, sample_times};
use crate::engine::model::shaper::Shaper;

/// One piece of constant jerk.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Segment {
    t0: f64,
    p0: f64,
    v0: f64,
    a0: f64,
    jerk: f64,
}

impl Segment {
    fn sample(&self, t: f64) -> Setpoint {
        let tau = t - self.t0;
        Setpoint {
            position_m: self.p0 + tau * (self.v0 + tau * (self.a0 / 2.0 + tau * self.jerk / 6.0)),
            velocity_m_per_s: self.v0 + tau * (self.a0 + tau * self.jerk / 2.0),
            acceleration_m_per_s2: self.a0 + tau * self.jerk,
            jerk_m_per_s3: self.jerk,
        }
    }

    /// Writes the segment's samples at `times` \[s] into the samples `range` of each series `r`
    /// holds, one pass a series.
    fn sample_over(&self, times: &[f64], r: &mut SampledReference, range: Range<usize>) {
        let positions = r.position_m.get_mut(range.clone()).unwrap_or_default();
        let velocities = r
            .velocity_m_per_s
            .get_mut(range.clone())
            .unwrap_or_default();
        for ((position, velocity), &t) in positions.iter_mut().zip(velocities).zip(times) {
            let s = self.sample(t);
            (*position, *velocity) = (s.position_m, s.velocity_m_per_s);
        }
        if let Some(accelerations) = r.acceleration_m_per_s2.get_mut(range.clone()) {
            for (acceleration, &t) in accelerations.iter_mut().zip(times) {
                *acceleration = self.sample(t).acceleration_m_per_s2;
            }
        }
        if let Some(jerks) = r.jerk_m_per_s3.get_mut(range) {
            jerks.fill(self.jerk);
        }
    }
}

/// One piece of a planned move as the planner evaluates it (for the generated C planner): from
/// `start_s` until the next piece's start, at `τ = t − start_s`,
/// `position = p0 + τ·(v0 + τ·(a0/2 + τ·j/6))`, `speed = v0 + τ·(a0 + τ·j/2)`,
/// `acceleration = a0 + τ·j`, jerk `j`, each evaluated in that order.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Piece {
    /// Where the piece starts \[s].
    pub start_s: f64,
    /// Position at its start `p0` \[m].
    pub position_m: f64,
    /// Speed at its start `v0` [m/s].
    pub velocity_m_per_s: f64,
    /// Acceleration at its start `a0` [m/s²].
    pub acceleration_m_per_s2: f64,
    /// Its constant jerk `j` [m/s³].
    pub jerk_m_per_s3: f64,
}

/// Position and its derivatives at one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Setpoint {
    /// Position \[m].
    pub position_m: f64,
    /// Speed [m/s].
    pub velocity_m_per_s: f64,
    /// Acceleration [m/s²].
    pub acceleration_m_per_s2: f64,
    /// Jerk [m/s³].
    pub jerk_m_per_s3: f64,
}

/// The durations that define a jerk-limited move (Fig. 3), all in seconds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Timing {
    /// Each jerk pulse `Tj` \[s].
    pub jerk_s: f64,
    /// Each constant-acceleration plateau `Ta` \[s].
    pub acceleration_s: f64,
    /// The constant-speed plateau `Tv` \[s].
    pub velocity_s: f64,
    /// Acceleration reached [m/s²] (≤ amax).
    pub peak_acceleration_m_per_s2: f64,
    /// Speed reached [m/s] (≤ vmax).
    pub peak_velocity_m_per_s: f64,
}

impl Timing {
    /// Total duration of the move `4Tj + 2Ta + Tv` \[s].
    #[must_use]
    fn duration_s(&self) -> f64 {
        4.0 * self.jerk_s + 2.0 * self.acceleration_s + self.velocity_s
    }

    /// The fastest move of `distance_m` (> 0) with jerk pulses of `jerk_s` under the limits.
    ///
    /// With `Tj` fixed, the move is faster the higher its acceleration and speed plateaus, so
    /// each limit is reached when the distance allows it: the four cases are `amax` and `vmax`
    /// both reached, only `vmax` (the pulses are too long to reach `amax`), only `amax`, neither.
    #[must_use]
    fn fastest(distance_m: f64, vmax: f64, amax: f64, jerk_s: f64) -> Self {
        let d = distance_m;
        // Acceleration phase to vmax: A·(Tj + Ta) = vmax with A = amax, or Ta = 0 and A = vmax/Tj.
        let (a_v, ta_v) = if vmax / amax >= jerk_s {
            (amax, vmax / amax - jerk_s)
        } else {
            (vmax / jerk_s, 0.0)
        };
        let accel_time = 2.0 * jerk_s + ta_v;
        // Distance of both acceleration phases when vmax is reached: vmax·(2Tj + Ta).
        if vmax * accel_time <= d {
            return Self {
                jerk_s,
                acceleration_s: ta_v,
                velocity_s: d / vmax - accel_time,
                peak_acceleration_m_per_s2: a_v,
                peak_velocity_m_per_s: vmax,
            };
        }
        // vmax not reached, Tv = 0: d = A(Tj + Ta)(2Tj + Ta).
        let ta = (-3.0 * jerk_s + (jerk_s * jerk_s + 4.0 * d / amax).sqrt()) / 2.0;
        if ta >= 0.0 && a_v >= amax {
            Self {
                jerk_s,
                acceleration_s: ta,
                velocity_s: 0.0,
                peak_acceleration_m_per_s2: amax,
                peak_velocity_m_per_s: amax * (jerk_s + ta),
            }
        } else {
            // Neither limit: Ta = 0, d = 2A·Tj².
            let a = d / (2.0 * jerk_s * jerk_s);
            Self {
                jerk_s,
                acceleration_s: 0.0,
                velocity_s: 0.0,
                peak_acceleration_m_per_s2: a,
                peak_velocity_m_per_s: a * jerk_s,
            }
        }
    }
}

/// A planned move, exact at any time.
#[derive(Clone, Debug, PartialEq)]
pub struct Trajectory {
    segments: Vec<Segment>,
    start_m: f64,
    target_m: f64,
    duration_s: f64,
    timing: Option<Timing>,
    shaper_duration_s: f64,
}

impl Trajectory {
    /// Plans the move of a validated configuration, shaped when it names a shaper.
    #[must_use]
    pub fn new(config: &TrajectoryConfig) -> Self {
        let planned = Self::unshaped(config);
        match config.designed_shaper() {
            Some(shaper) => planned.shaped(&shaper),
            None => planned,
        }
    }

    /// The move of `config` without its shaper.
    fn unshaped(config: &TrajectoryConfig) -> Self {
        let start = config.start_m;
        let target = config.start_m + config.stroke_m;
        let jerk_s = match config.profile {
            Profile::BangBangAcceleration => 0.0,
            Profile::BangBangJerk => config.jerk_time_s,
            Profile::Step => {
                return Self {
                    segments: Vec::new(),
                    start_m: start,
                    target_m: target,
                    duration_s: 0.0,
                    timing: None,
                    shaper_duration_s: 0.0,
                };
            }
        };
        let timing = Timing::fastest(
            config.stroke_m.abs(),
            config.max_velocity_m_per_s,
            config.max_acceleration_m_per_s2,
            jerk_s,
        );
        let sign = config.stroke_m.signum();
        let (tj, ta, tv) = (timing.jerk_s, timing.acceleration_s, timing.velocity_s);
        let a = sign * timing.peak_acceleration_m_per_s2;
        // Jerk during each of the seven phases (a pulse of Tj = 0 is an acceleration step).
        let phases: [(f64, f64, f64); 7] = if tj > 0.0 {
            let j = a / tj;
            [
                (tj, 0.0, j),
                (ta, a, 0.0),
                (tj, a, -j),
                (tv, 0.0, 0.0),
                (tj, 0.0, -j),
                (ta, -a, 0.0),
                (tj, -a, j),
            ]
        } else {
            [
                (0.0, 0.0, 0.0),
                (ta, a, 0.0),
                (0.0, 0.0, 0.0),
                (tv, 0.0, 0.0),
                (0.0, 0.0, 0.0),
                (ta, -a, 0.0),
                (0.0, 0.0, 0.0),
            ]
        };
        let mut segments = Vec::with_capacity(7);
        let mut cursor = Segment {
            t0: 0.0,
            p0: start,
            v0: 0.0,
            a0: 0.0,
            jerk: 0.0,
        };
        for (duration, a0, jerk) in phases {
            if duration <= 0.0 {
                continue;
            }
            let seg = Segment { a0, jerk, ..cursor };
            let end = seg.sample(seg.t0 + duration);
            segments.push(seg);
            cursor = Segment {
                t0: seg.t0 + duration,
                p0: end.position_m,
                v0: end.velocity_m_per_s,
                a0: 0.0,
                jerk: 0.0,
            };
        }
        Self {
            segments,
            start_m: start,
            target_m: target,
            duration_s: timing.duration_s(),
            timing: Some(timing),
            shaper_duration_s: 0.0,
        }
    }

    /// This move convolved with `shaper`: `Σ Aᵢ·r(t − tᵢ)`, cut at every break of every shifted
    /// copy, each piece of constant jerk `Σ Aᵢ·jᵢ`. It lasts the shaper's length longer.
    fn shaped(&self, shaper: &Shaper) -> Self {
        let mut breaks: Vec<f64> = shaper
            .times_s
            .iter()
            .flat_map(|&ti| {
                self.segments
                    .iter()
                    .map(move |s| ti + s.t0)
                    .chain(std::iter::once(ti + self.duration_s))
            })
            .collect();
        breaks.sort_by(f64::total_cmp);
        breaks.dedup();
        let segments = breaks
            .windows(2)
            .filter(|w| w[1] > w[0])
            .map(|w| {
                // Each copy's piece is chosen at the interval's middle, away from its breaks,
                // and its polynomial read at the interval's start.
                let middle = 0.5 * (w[0] + w[1]);
                shaper.amplitudes.iter().zip(&shaper.times_s).fold(
                    Segment {
                        t0: w[0],
                        p0: 0.0,
                        v0: 0.0,
                        a0: 0.0,
                        jerk: 0.0,
                    },
                    |sum, (&a, &ti)| {
                        let s = self.piece_at(middle - ti).sample(w[0] - ti);
                        Segment {
                            p0: sum.p0 + a * s.position_m,
                            v0: sum.v0 + a * s.velocity_m_per_s,
                            a0: sum.a0 + a * s.acceleration_m_per_s2,
                            jerk: sum.jerk + a * s.jerk_m_per_s3,
                            ..sum
                        }
                    },
                )
            })
            .collect();
        Self {
            segments,
            start_m: self.start_m,
            target_m: self.target_m,
            duration_s: self.duration_s + shaper.duration_s(),
            timing: self.timing,
            shaper_duration_s: shaper.duration_s(),
        }
    }

    /// The piece that holds time `t_s`: the rest at the start before the move, the rest on the
    /// target after it.
    fn piece_at(&self, t_s: f64) -> Segment {
        let rest = |p0| Segment {
            t0: t_s,
            p0,
            v0: 0.0,
            a0: 0.0,
            jerk: 0.0,
        };
        if t_s < 0.0 {
            return rest(self.start_m);
        }
        if t_s >= self.duration_s {
            return rest(self.target_m);
        }
        let index = self
            .segments
            .partition_point(|s| s.t0 <= t_s)
            .saturating_sub(1);
        self.segments
            .get(index)
            .copied()
            .unwrap_or_else(|| rest(self.target_m))
    }

    /// The set-point at time `t_s` (before the start: at rest at the start; after the end: at rest
    /// on the target).
    #[must_use]
    pub fn sample(&self, t_s: f64) -> Setpoint {
        self.piece_at(t_s).sample(t_s)
    }

    /// Duration of the move \[s] (0 for a step).
    #[must_use]
    pub fn duration_s(&self) -> f64 {
        self.duration_s
    }

    /// Start position \[m].
    #[must_use]
    pub fn start_m(&self) -> f64 {
        self.start_m
    }

    /// Target position \[m].
    #[must_use]
    pub fn target_m(&self) -> f64 {
        self.target_m
    }

    /// The pieces of constant jerk as `(start [s], duration [s], acceleration at start [m/s²],
    /// jerk [m/s³])`, in time order.
    pub fn pieces(&self) -> impl Iterator<Item = (f64, f64, f64, f64)> + '_ {
        let ends = self
            .segments
            .iter()
            .skip(1)
            .map(|s| s.t0)
            .chain(std::iter::once(self.duration_s));
        self.segments
            .iter()
            .zip(ends)
            .map(|(s, end)| (s.t0, end - s.t0, s.a0, s.jerk))
    }

    /// The pieces of constant jerk as the planner evaluates them ([`Piece`]), in time order;
    /// before the first the axis rests at the start, from [`Self::duration_s`] on at the target.
    pub fn polynomial_pieces(&self) -> impl Iterator<Item = Piece> + '_ {
        self.segments.iter().map(|s| Piece {
            start_s: s.t0,
            position_m: s.p0,
            velocity_m_per_s: s.v0,
            acceleration_m_per_s2: s.a0,
            jerk_m_per_s3: s.jerk,
        })
    }

    /// The phase durations of the move before shaping, `None` for a step.
    #[must_use]
    pub fn timing(&self) -> Option<Timing> {
        self.timing
    }

    /// How much the shaper lengthened the move \[s] (0 without one).
    #[must_use]
    pub fn shaper_duration_s(&self) -> f64 {
        self.shaper_duration_s
    }
}

impl Trajectory {
    /// Samples the move at `n·te_s` for `n` in `0..samples`.
    #[must_use]
    pub fn sampled(&self, te_s: f64, samples: usize) -> SampledReference {
        self.sampled_series(te_s, samples, Series::ALL)
    }

    /// Samples the series of `series` only (the others stay empty, and read as 0): the position
    /// and speed always, the acceleration and jerk when asked for.
    #[must_use]
    pub fn sampled_series(&self, te_s: f64, samples: usize, series: Series) -> SampledReference {
        // Every sample starts as the rest at the target; those before the move's end are then
        // evaluated on their segment.
        let rest = self.sample(self.duration_s);
        let length = |wanted: bool| if wanted { samples } else { 0 };
        let mut r = SampledReference {
            position_m: vec![rest.position_m; samples],
            velocity_m_per_s: vec![rest.velocity_m_per_s; samples],
            acceleration_m_per_s2: vec![rest.acceleration_m_per_s2; length(series.acceleration)],
            jerk_m_per_s3: vec![rest.jerk_m_per_s3; length(series.jerk)],
        };
        let times: Vec<f64> = sample_times(samples, te_s)
            .take_while(|t| *t < self.duration_s)
            .collect();
        // The times increase: each segment's samples follow one another, up to the next
        // segment's start (the segment `sample`'s search finds for each, without the search). A
        // move without segments is at rest on its target throughout, as `sample` reads it.
        let mut start = 0;
        for (k, segment) in self.segments.iter().enumerate() {
            let later = times.get(start..).unwrap_or_default();
            let count = self
                .segments
                .get(k + 1)
                .map_or(later.len(), |next| later.partition_point(|&t| t < next.t0));
            let range = start..start + count;
            start += count;
            segment.sample_over(later.get(..count).unwrap_or_default(), &mut r, range);
        }
        r
    }
}

/// A planned move sampled every `te_s` when asked, keeping nothing: the same values as
/// [`Trajectory::sampled`] at every sample.
#[derive(Clone, Copy, Debug)]
pub struct OnDemand<'a> {
    /// The move.
    pub trajectory: &'a Trajectory,
    /// The sample time `Te` \[s].
    pub te_s: f64,
}

impl OnDemand<'_> {
    fn at(&self, n: usize) -> Setpoint {
        self.trajectory.sample(n as f64 * self.te_s)
    }
}

impl Setpoints for OnDemand<'_> {
    fn position_m(&self, n: usize) -> f64 {
        self.at(n).position_m
    }

    fn velocity_m_per_s(&self, n: usize) -> f64 {
        self.at(n).velocity_m_per_s
    }

    fn acceleration_m_per_s2(&self, n: usize) -> f64 {
        self.at(n).acceleration_m_per_s2
    }

    fn jerk_m_per_s3(&self, n: usize) -> f64 {
        self.at(n).jerk_m_per_s3
    }
}
