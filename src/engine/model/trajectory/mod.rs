//! Motion profiles of the paper's section 3, as exact piecewise polynomials.
//!
//! A profile is a list of segments of constant jerk; position, speed and acceleration are exact
//! at any time, so controllers can read future set-points (the planner knows the whole move). The
//! bang-bang-acceleration profile is the time-optimal move under speed and acceleration limits;
//! the bang-bang-jerk profile replaces every acceleration step by a jerk pulse of duration `Tj`
//! (Fig. 3), which cancels a vibration mode of period `Tj` (eq. 3). Either move can be convolved
//! with an input shaper ([`super::shaper`]): the shaped move `Σ Aᵢ·r(t − tᵢ)` is again a list of
//! segments of constant jerk, cut at every shifted break of the move, so it stays exact. This
//! module plans; it does not control.

use std::ops::Range;

use serde::{Deserialize, Serialize};

use super::shaper::{Shaper, ShaperKind};

/// The shape of the motion.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Profile {
    /// Time-optimal under `vmax` and `amax`: square acceleration pulses.
    BangBangAcceleration,
    /// Trapezoidal acceleration with jerk pulses of duration `jerk_time_s`: the fastest such
    /// move under `vmax` and `amax`.
    #[default]
    BangBangJerk,
    /// A position step at `t = 0`, for checking a loop's rise time.
    Step,
}

impl Profile {
    /// All profiles, in menu order.
    pub const ALL: [Self; 3] = [Self::BangBangAcceleration, Self::BangBangJerk, Self::Step];

    /// A short human name.
    #[must_use]
    pub fn label(self) -> &'static str {
        match self {
            Self::BangBangAcceleration => "bang-bang acceleration",
            Self::BangBangJerk => "bang-bang jerk",
            Self::Step => "position step",
        }
    }
}

/// A move as stored in a scenario (SI units). The allowed ranges are the scenario schema's
/// (`engine::scenario::schema`), which checks them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrajectoryConfig {
    /// Profile shape. Default bang-bang jerk.
    pub profile: Profile,
    /// Start position \[m]. Default 0, range -100 to 100.
    pub start_m: f64,
    /// Signed length of the move \[m]. Default 0.9 (the paper's), range -100 to 100, not 0.
    pub stroke_m: f64,
    /// Speed limit `vmax` [m/s]. Default 2 (the paper's 120 m/min), range 1e-3 to 100.
    pub max_velocity_m_per_s: f64,
    /// Acceleration limit `amax` [m/s²]. Default 4 (the paper's), range 1e-3 to 1000.
    pub max_acceleration_m_per_s2: f64,
    /// Duration `Tj` of each jerk pulse \[s], used by the bang-bang-jerk profile. Default 0.07884,
    /// the period of the default load mode `2π/√(k/m2)`; range 0 to 10.
    pub jerk_time_s: f64,
    /// The input shaper convolved with the move, `None` for the move as planned. Ignored by the
    /// position step. Default `None`.
    pub shaper: Option<ShaperKind>,
    /// The mode frequency the shaper is designed for \[Hz]. Default 12.683, the default load mode
    /// `√(k/m2)/2π`; range 0.1 to 1000. With `shaper_follows_load_mode`, the plant's own.
    pub shaper_frequency_hz: f64,
    /// Design the shaper for the plant's load mode, `√(k/m2)/2π` and the plant's damping ratio,
    /// whenever the scenario is checked, instead of the two numbers stored (which it then
    /// overwrites). The extra load is a mismatch the design does not know. Default `false`.
    pub shaper_follows_load_mode: bool,
    /// The damping ratio of that mode, as the shaper assumes it [-]. Default 0.03 (the default
    /// plant's); range 0 to 0.9.
    pub shaper_damping_ratio: f64,
    /// The vibration the EI shapers are designed to leave at an undamped design mode, relative
    /// to the unshaped move's [-]: their forms are Klipper's, which at a damped design mode leave
    /// less (EI: 4.5 % at ζ 0.03, 3.6 % at ζ 0.1, for 0.05; 2-hump EI: none at the mode, its two
    /// humps reach the tolerance on either side). Default 0.05 (Klipper's); range 0.001 to 0.3.
    pub shaper_vibration_tolerance: f64,
    /// A second shaper, for a second mode, convolved with the first (or alone, or after the jerk
    /// time of the bang-bang-jerk profile): a two-mode shaper. Its EI forms take
    /// `shaper_vibration_tolerance`. Default `None`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub second_shaper: Option<ModeShaper>,
}

/// A shaper for one mode, designed where it says: its kind, the mode's frequency \[Hz] and
/// damping ratio [-].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModeShaper {
    /// The shaper's kind.
    pub kind: ShaperKind,
    /// The mode's frequency \[Hz], 0.1 to 1000.
    pub frequency_hz: f64,
    /// The mode's damping ratio [-], 0 to 0.9.
    pub damping_ratio: f64,
}

impl TrajectoryConfig {
    /// The shaper of this configuration, designed, when there is one and the profile is a move:
    /// the first shaper, convolved with the second when there is one.
    #[must_use]
    pub fn designed_shaper(&self) -> Option<Shaper> {
        if self.profile == Profile::Step {
            return None;
        }
        let tolerance = self.shaper_vibration_tolerance;
        let first = self.shaper.map(|kind| {
            Shaper::design(
                kind,
                self.shaper_frequency_hz,
                self.shaper_damping_ratio,
                tolerance,
            )
        });
        let second = self
            .second_shaper
            .map(|m| Shaper::design(m.kind, m.frequency_hz, m.damping_ratio, tolerance));
        match (first, second) {
            (Some(a), Some(b)) => Some(a.convolved(&b)),
            (a, b) => a.or(b),
        }
    }
}

impl Default for TrajectoryConfig {
    fn default() -> Self {
        Self {
            profile: Profile::BangBangJerk,
            start_m: 0.0,
            stroke_m: 0.9,
            max_velocity_m_per_s: 2.0,
            max_acceleration_m_per_s2: 4.0,
            jerk_time_s: 0.078_84,
            shaper: None,
            shaper_frequency_hz: 12.683,
            shaper_follows_load_mode: false,
            shaper_damping_ratio: 0.03,
            shaper_vibration_tolerance: 0.05,
            second_shaper: None,
        }
    }
}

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
    pub fn duration_s(&self) -> f64 {
        4.0 * self.jerk_s + 2.0 * self.acceleration_s + self.velocity_s
    }

    /// The fastest move of `distance_m` (> 0) with jerk pulses of `jerk_s` under the limits.
    ///
    /// With `Tj` fixed, the move is faster the higher its acceleration and speed plateaus, so
    /// each limit is reached when the distance allows it: the four cases are `amax` and `vmax`
    /// both reached, only `vmax` (the pulses are too long to reach `amax`), only `amax`, neither.
    #[must_use]
    pub fn fastest(distance_m: f64, vmax: f64, amax: f64, jerk_s: f64) -> Self {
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

/// A trajectory sampled every `Te`: index `n` is time `n·Te`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SampledReference {
    /// Position \[m].
    pub position_m: Vec<f64>,
    /// Speed [m/s].
    pub velocity_m_per_s: Vec<f64>,
    /// Acceleration [m/s²].
    pub acceleration_m_per_s2: Vec<f64>,
    /// Jerk [m/s³].
    pub jerk_m_per_s3: Vec<f64>,
}

/// The planner's set-point by sample index `n` (time `n·Te`), as the controllers read it: from
/// a [`SampledReference`] kept in memory, or computed on demand ([`OnDemand`]) for runs too long
/// to keep.
pub trait Setpoints {
    /// Position at sample `n` \[m].
    fn position_m(&self, n: usize) -> f64;
    /// Speed at sample `n` [m/s].
    fn velocity_m_per_s(&self, n: usize) -> f64;
    /// Acceleration at sample `n` [m/s²].
    fn acceleration_m_per_s2(&self, n: usize) -> f64;
    /// Jerk at sample `n` [m/s³].
    fn jerk_m_per_s3(&self, n: usize) -> f64;

    /// The positions of samples `0..samples` \[m].
    fn positions_m(&self, samples: usize) -> Vec<f64> {
        (0..samples).map(|n| self.position_m(n)).collect()
    }

    /// The speeds of samples `0..samples` [m/s].
    fn velocities_m_per_s(&self, samples: usize) -> Vec<f64> {
        (0..samples).map(|n| self.velocity_m_per_s(n)).collect()
    }
}

impl Setpoints for SampledReference {
    /// Held at its last value beyond the samples (0 when there are none).
    fn position_m(&self, n: usize) -> f64 {
        self.position_m
            .get(n)
            .or(self.position_m.last())
            .copied()
            .unwrap_or(0.0)
    }

    /// 0 beyond the samples.
    fn velocity_m_per_s(&self, n: usize) -> f64 {
        self.velocity_m_per_s.get(n).copied().unwrap_or(0.0)
    }

    /// 0 beyond the samples.
    fn acceleration_m_per_s2(&self, n: usize) -> f64 {
        self.acceleration_m_per_s2.get(n).copied().unwrap_or(0.0)
    }

    /// 0 beyond the samples.
    fn jerk_m_per_s3(&self, n: usize) -> f64 {
        self.jerk_m_per_s3.get(n).copied().unwrap_or(0.0)
    }

    fn positions_m(&self, samples: usize) -> Vec<f64> {
        match self.position_m.get(..samples) {
            Some(kept) => kept.to_vec(),
            None => (0..samples).map(|n| self.position_m(n)).collect(),
        }
    }

    fn velocities_m_per_s(&self, samples: usize) -> Vec<f64> {
        match self.velocity_m_per_s.get(..samples) {
            Some(kept) => kept.to_vec(),
            None => (0..samples).map(|n| self.velocity_m_per_s(n)).collect(),
        }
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

/// The times `n·te_s` \[s] of the samples `n` in `0..samples` (the index converted exactly below
/// 2^53 samples). Each time on its own, so that a loop that only collects them is not held up
/// by a running count.
pub fn sample_times(samples: usize, te_s: f64) -> impl ExactSizeIterator<Item = f64> {
    (0..samples).map(move |n| n as f64 * te_s)
}

/// Which series of a move to sample besides its position and speed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Series {
    /// The acceleration.
    pub acceleration: bool,
    /// The jerk.
    pub jerk: bool,
}

impl Series {
    /// Every series.
    pub const ALL: Self = Self {
        acceleration: true,
        jerk: true,
    };
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn config(profile: Profile, stroke: f64, vmax: f64, amax: f64, tj: f64) -> TrajectoryConfig {
        TrajectoryConfig {
            profile,
            start_m: 0.0,
            stroke_m: stroke,
            max_velocity_m_per_s: vmax,
            max_acceleration_m_per_s2: amax,
            jerk_time_s: tj,
            ..TrajectoryConfig::default()
        }
    }

    /// Checks the profile numerically: ends on target at rest, continuity, limits held.
    fn assert_consistent(t: &Trajectory, cfg: &TrajectoryConfig) {
        let n = 20_000;
        let dt = t.duration_s() / f64::from(n);
        let timing = t.timing().expect("a move has a timing");
        let jmax = if timing.jerk_s > 0.0 {
            timing.peak_acceleration_m_per_s2 / timing.jerk_s
        } else {
            0.0
        };
        // The trapezoidal rule is exact to dt³·j/12, and to dt²·a across an acceleration step.
        let tolerance = cfg.max_acceleration_m_per_s2 * dt * dt + jmax * dt.powi(3) + 1e-12;
        let mut prev = t.sample(0.0);
        for i in 1..=n {
            let s = t.sample(dt * f64::from(i));
            assert!(
                s.velocity_m_per_s.abs() <= cfg.max_velocity_m_per_s * (1.0 + 1e-9),
                "vmax exceeded"
            );
            assert!(
                s.acceleration_m_per_s2.abs() <= cfg.max_acceleration_m_per_s2 * (1.0 + 1e-9),
                "amax exceeded"
            );
            assert!(
                (s.position_m - prev.position_m).abs() < 100.0 * dt,
                "position jumps"
            );
            // Speed integrates to position within the trapezoidal rule's error.
            let dp = (s.velocity_m_per_s + prev.velocity_m_per_s) / 2.0 * dt;
            assert!(
                (s.position_m - prev.position_m - dp).abs() < tolerance,
                "speed is not d/dt position"
            );
            prev = s;
        }
        let end = t.sample(t.duration_s() - 1e-12);
        assert_relative_eq!(end.position_m, cfg.stroke_m, epsilon = 1e-9);
        assert!(end.velocity_m_per_s.abs() < 1e-6, "must end at rest");
    }

    #[test]
    fn bang_bang_acceleration_triangular_matches_closed_form() {
        // 0.9 m at 4 m/s² without reaching 2 m/s: T = 2√(d/a).
        let cfg = config(Profile::BangBangAcceleration, 0.9, 2.0, 4.0, 0.0);
        let t = Trajectory::new(&cfg);
        assert_relative_eq!(
            t.duration_s(),
            2.0 * (0.9_f64 / 4.0).sqrt(),
            max_relative = 1e-12
        );
        assert_consistent(&t, &cfg);
    }

    #[test]
    fn bang_bang_acceleration_trapezoidal_matches_closed_form() {
        // T = d/v + v/a when vmax is reached.
        let cfg = config(Profile::BangBangAcceleration, 3.0, 2.0, 4.0, 0.0);
        let t = Trajectory::new(&cfg);
        assert_relative_eq!(t.duration_s(), 3.0 / 2.0 + 2.0 / 4.0, max_relative = 1e-12);
        assert_consistent(&t, &cfg);
    }

    #[test]
    fn bang_bang_jerk_covers_every_case() {
        let cases = [
            // (stroke, vmax, amax, Tj, expected duration)
            (3.0, 2.0, 4.0, 0.08, 3.0 / 2.0 + 2.0 / 4.0 + 0.08), // both limits: T = d/v + v/a + Tj
            (3.0, 0.2, 4.0, 0.08, 3.0 / 0.2 + 2.0 * 0.08), // vmax only: A = v/Tj, T = d/v + 2Tj
            (0.9, 2.0, 4.0, 0.08, f64::NAN),               // amax only
            (0.01, 2.0, 4.0, 0.08, 4.0 * 0.08),            // neither: T = 4Tj
        ];
        for (stroke, vmax, amax, tj, expected) in cases {
            let cfg = config(Profile::BangBangJerk, stroke, vmax, amax, tj);
            let t = Trajectory::new(&cfg);
            if expected.is_finite() {
                assert_relative_eq!(t.duration_s(), expected, max_relative = 1e-12);
            }
            assert_consistent(&t, &cfg);
        }
    }

    #[test]
    fn jerk_profile_amax_only_closed_form() {
        // d = a(Tj + Ta)(2Tj + Ta), T = 4Tj + 2Ta.
        let (d, a, tj) = (0.9_f64, 4.0_f64, 0.08_f64);
        let t = Trajectory::new(&config(Profile::BangBangJerk, d, 2.0, a, tj));
        let timing = t.timing().expect("a move has a timing");
        let ta = timing.acceleration_s;
        assert_relative_eq!(a * (tj + ta) * (2.0 * tj + ta), d, max_relative = 1e-12);
        assert_relative_eq!(timing.peak_acceleration_m_per_s2, a, max_relative = 1e-12);
        assert!(
            timing.peak_velocity_m_per_s < 2.0,
            "vmax must not be reached"
        );
    }

    #[test]
    fn negative_stroke_mirrors_positive() {
        let pos = Trajectory::new(&config(Profile::BangBangJerk, 0.9, 2.0, 4.0, 0.08));
        let neg = Trajectory::new(&config(Profile::BangBangJerk, -0.9, 2.0, 4.0, 0.08));
        for i in 0..100 {
            let ti = f64::from(i) * 0.012;
            assert_relative_eq!(
                pos.sample(ti).position_m,
                -neg.sample(ti).position_m,
                epsilon = 1e-12
            );
        }
    }

    #[test]
    fn zero_jerk_time_is_bang_bang_acceleration() {
        let a = Trajectory::new(&config(Profile::BangBangAcceleration, 0.9, 2.0, 4.0, 0.0));
        let j = Trajectory::new(&config(Profile::BangBangJerk, 0.9, 2.0, 4.0, 0.0));
        assert_relative_eq!(a.duration_s(), j.duration_s(), max_relative = 1e-12);
    }

    #[test]
    fn a_shaped_move_is_the_sum_of_shifted_moves_and_lasts_the_shapers_length_longer() {
        for profile in [Profile::BangBangAcceleration, Profile::BangBangJerk] {
            for kind in ShaperKind::ALL {
                for stroke in [0.01, 0.9, -3.0] {
                    let plain = config(profile, stroke, 2.0, 4.0, 0.05);
                    let cfg = TrajectoryConfig {
                        shaper: Some(kind),
                        shaper_frequency_hz: 9.0,
                        shaper_damping_ratio: 0.05,
                        ..plain.clone()
                    };
                    let shaper = cfg.designed_shaper().expect("a move is shaped");
                    let (base, shaped) = (Trajectory::new(&plain), Trajectory::new(&cfg));
                    assert_relative_eq!(
                        shaped.duration_s(),
                        base.duration_s() + shaper.duration_s(),
                        max_relative = 1e-12
                    );
                    assert_relative_eq!(shaped.shaper_duration_s(), shaper.duration_s());
                    assert_consistent(&shaped, &cfg);
                    for i in 0..=997 {
                        let t = shaped.duration_s() * f64::from(i) / 997.0;
                        let sum = |f: fn(Setpoint) -> f64| -> f64 {
                            shaper
                                .amplitudes
                                .iter()
                                .zip(&shaper.times_s)
                                .map(|(a, ti)| a * f(base.sample(t - ti)))
                                .sum()
                        };
                        let s = shaped.sample(t);
                        assert_relative_eq!(s.position_m, sum(|p| p.position_m), epsilon = 1e-12);
                        assert_relative_eq!(
                            s.velocity_m_per_s,
                            sum(|p| p.velocity_m_per_s),
                            epsilon = 1e-11
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn a_step_is_not_shaped() {
        let cfg = TrajectoryConfig {
            shaper: Some(ShaperKind::Zvd),
            ..config(Profile::Step, 0.01, 2.0, 4.0, 0.0)
        };
        assert!(cfg.designed_shaper().is_none());
        assert_relative_eq!(Trajectory::new(&cfg).duration_s(), 0.0);
    }

    #[test]
    fn the_default_shaper_frequency_is_the_default_load_mode() {
        let plant = super::super::plant::PlantConfig::default();
        let mode_hz = plant.figures().load_mode_rad_per_s / std::f64::consts::TAU;
        let cfg = TrajectoryConfig::default();
        assert_relative_eq!(cfg.shaper_frequency_hz, mode_hz, max_relative = 1e-4);
        assert_relative_eq!(cfg.shaper_damping_ratio, plant.damping_ratio);
    }

    #[test]
    fn step_is_on_target_at_once() {
        let t = Trajectory::new(&config(Profile::Step, 0.01, 2.0, 4.0, 0.0));
        assert_relative_eq!(t.sample(0.0).position_m, 0.01);
        assert_relative_eq!(t.sample(-1e-3).position_m, 0.0);
    }
}
