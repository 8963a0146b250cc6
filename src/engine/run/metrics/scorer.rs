//! Scoring a run: what the scores are measured against ([`Scoring`]), and the [`Scorer`] that
//! takes the samples one by one (gathered in blocks of 64) or a whole run's traces at once and
//! scores each stretch in one pass: overshoot, tracking error, deflection, current, the
//! in-position and settling times and a disturbance's deviations; the load ringing goes to
//! [`Ringing`]. What each score means is the catalogue's ([`Metrics`]) and the parent module's
//! documentation.

use super::catalogue::Metrics;
use super::maxima::{raise, raise_over, raise_over_pairs};
use super::ringing::Ringing;
use crate::engine::model::plant::MAX_CHAIN;
use crate::engine::run::Traces;

/// What the scores are measured against: the move's target and direction, the in-position
/// windows and dwell, the overshoot limit and the drive's limit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scoring {
    /// The move's target \[m].
    pub target_m: f64,
    /// The sign of the move (+1 or −1): overshoot and static error are measured along it.
    pub direction: f64,
    /// When the planned move ends \[s].
    pub trajectory_duration_s: f64,
    /// The motor's window around the target \[m]: it ends the cycle.
    pub motor_window_m: f64,
    /// The load's window around the target \[m].
    pub load_window_m: f64,
    /// How long both must stay in their windows after the move before the axis is in position \[s].
    pub dwell_s: f64,
    /// Largest motor overshoot allowed \[m].
    pub overshoot_limit_m: f64,
    /// The drive's current limit \[A].
    pub current_limit_a: f64,
    /// Sample time `Te` \[s].
    pub sample_time_s: f64,
    /// The load mode's period with the motor held, `2π/√(k/m2)` \[s]: the ringing's averaging
    /// window (with a chain, its lowest mode's).
    pub load_mode_period_s: f64,
    /// The periods of a chain's further modes with the motor held \[s], 0 where there is none:
    /// each adds its own averaging window in series with the first (see [the run's
    /// documentation](crate::engine::run#load-ringing)).
    pub further_mode_periods_s: [f64; MAX_CHAIN],
    /// From when a disturbance is scored \[s]; `None` for an undisturbed run.
    pub disturbance_from_s: Option<f64>,
}

/// The metrics of a run accumulated as its samples come, so that a run can be scored without
/// keeping its traces, or from its traces at once ([`Scorer::add_traces`], what
/// [`Metrics::compute`] does). Either way the samples are scored a stretch at a time, each score
/// over the stretch in one pass (the samples given one by one are gathered in blocks of 64): the
/// same scores as sample by sample, since maxima and counts do not depend on the
/// order, and the sums and the ringing's window still take the samples in their order.
#[derive(Clone, Debug)]
pub(crate) struct Scorer {
    scores: Scores,
    /// The samples given one by one and not scored yet.
    block: Box<Block>,
}

/// The scores so far.
#[derive(Clone, Debug)]
struct Scores {
    scoring: Scoring,
    samples: usize,
    motor_overshoot_m: f64,
    load_overshoot_m: f64,
    max_tracking_error_m: f64,
    peak_deflection_m: f64,
    ringing: Ringing,
    peak_current_a: f64,
    sum_current_squared: f64,
    /// From which current a sample counts as at the drive's limit \[A].
    at_limit_a: f64,
    at_limit: usize,
    last_motor_m: Option<f64>,
    /// When the motor first entered the band \[s].
    motor_first_inside_s: Option<f64>,
    /// Start of the motor's last stretch inside the band (`None` while outside) \[s].
    motor_inside_since_s: Option<f64>,
    /// The same for the load, in its window \[s].
    load_inside_since_s: Option<f64>,
    /// The first sample of the last stretch after the move with both inside their windows.
    in_position_since: Option<usize>,
    /// The time of the sample the dwell after that, once scored \[s]: when the axis came in
    /// position (and has stayed so since).
    in_position_s: Option<f64>,
    /// The disturbance's scores, for a disturbed run.
    disturbance: Option<DisturbanceScore>,
}

/// How many samples given one by one a [`Scorer`] gathers before it scores them.
const BLOCK: usize = 64;

/// Samples gathered for scoring, signal by signal.
#[derive(Clone, Debug)]
struct Block {
    len: usize,
    t_s: [f64; BLOCK],
    reference_m: [f64; BLOCK],
    motor_m: [f64; BLOCK],
    load_m: [f64; BLOCK],
    current_a: [f64; BLOCK],
}

impl Block {
    /// The samples gathered so far.
    fn stretch(&self) -> Stretch<'_> {
        let len = self.len.min(BLOCK);
        Stretch {
            t_s: &self.t_s[..len],
            reference_m: &self.reference_m[..len],
            motor_m: &self.motor_m[..len],
            load_m: &self.load_m[..len],
            current_a: &self.current_a[..len],
        }
    }
}

/// A stretch of consecutive samples to score, signal by signal (all of one length).
#[derive(Clone, Copy, Debug)]
struct Stretch<'a> {
    /// Times \[s], increasing.
    t_s: &'a [f64],
    /// The planner's positions \[m].
    reference_m: &'a [f64],
    /// Motor positions \[m].
    motor_m: &'a [f64],
    /// Load positions \[m].
    load_m: &'a [f64],
    /// Currents \[A].
    current_a: &'a [f64],
}

/// The disturbance's scores accumulated sample by sample.
#[derive(Clone, Copy, Debug)]
struct DisturbanceScore {
    from_s: f64,
    motor_deviation_m: f64,
    load_deviation_m: f64,
    peak_current_a: f64,
    /// Start of the last stretch with both deviations inside the band (`None` while outside).
    inside_since_s: Option<f64>,
}

impl Scorer {
    /// Nothing scored yet.
    #[must_use]
    pub(crate) fn new(scoring: &Scoring) -> Self {
        let scores = Scores {
            scoring: *scoring,
            samples: 0,
            motor_overshoot_m: 0.0,
            load_overshoot_m: 0.0,
            max_tracking_error_m: 0.0,
            peak_deflection_m: 0.0,
            ringing: Ringing::new(
                scoring.load_mode_period_s,
                &scoring.further_mode_periods_s,
                scoring.sample_time_s,
            ),
            peak_current_a: 0.0,
            sum_current_squared: 0.0,
            at_limit_a: scoring.current_limit_a * (1.0 - 1e-12),
            at_limit: 0,
            last_motor_m: None,
            motor_first_inside_s: None,
            motor_inside_since_s: None,
            load_inside_since_s: None,
            in_position_since: None,
            in_position_s: None,
            disturbance: scoring.disturbance_from_s.map(|from_s| DisturbanceScore {
                from_s,
                motor_deviation_m: 0.0,
                load_deviation_m: 0.0,
                peak_current_a: 0.0,
                inside_since_s: None,
            }),
        };
        let block = Box::new(Block {
            len: 0,
            t_s: [0.0; BLOCK],
            reference_m: [0.0; BLOCK],
            motor_m: [0.0; BLOCK],
            load_m: [0.0; BLOCK],
            current_a: [0.0; BLOCK],
        });
        Self { scores, block }
    }

    /// Scores the disturbance's effect at one sample: time \[s], the deviations of the disturbed
    /// motor and load from the undisturbed run's \[m], the disturbed run's current \[A]. Samples
    /// before the disturbance's start, and every sample of an undisturbed run, are ignored.
    #[inline]
    pub(crate) fn add_deviation(&mut self, t_s: f64, motor_m: f64, load_m: f64, current_a: f64) {
        let (motor_window, load_window) = (
            self.scores.scoring.motor_window_m,
            self.scores.scoring.load_window_m,
        );
        let Some(d) = self.scores.disturbance.as_mut().filter(|d| t_s >= d.from_s) else {
            return;
        };
        raise(&mut d.motor_deviation_m, motor_m.abs());
        raise(&mut d.load_deviation_m, load_m.abs());
        raise(&mut d.peak_current_a, current_a.abs());
        d.inside_since_s = if motor_m.abs() > motor_window || load_m.abs() > load_window {
            None
        } else {
            d.inside_since_s.or(Some(t_s))
        };
    }

    /// Scores one sample: time \[s], reference, motor and load positions \[m], current \[A]. The
    /// times increase from one sample to the next.
    #[inline]
    pub(crate) fn add(
        &mut self,
        t_s: f64,
        reference_m: f64,
        motor_m: f64,
        load_m: f64,
        current_a: f64,
    ) {
        let b = &mut *self.block;
        let (Some(t), Some(r), Some(m), Some(l), Some(c)) = (
            b.t_s.get_mut(b.len),
            b.reference_m.get_mut(b.len),
            b.motor_m.get_mut(b.len),
            b.load_m.get_mut(b.len),
            b.current_a.get_mut(b.len),
        ) else {
            return;
        };
        (*t, *r, *m, *l, *c) = (t_s, reference_m, motor_m, load_m, current_a);
        b.len += 1;
        if b.len == BLOCK {
            self.score_block();
        }
    }

    /// Scores every sample of `traces`, after the samples scored before.
    pub(crate) fn add_traces(&mut self, traces: &Traces) {
        self.score_block();
        self.scores.score(Stretch {
            t_s: &traces.t_s,
            reference_m: &traces.ref_pos_m,
            motor_m: &traces.motor_pos_m,
            load_m: &traces.load_pos_m,
            current_a: &traces.current_a,
        });
    }

    /// Scores the samples gathered one by one, and empties the block.
    #[inline(never)]
    fn score_block(&mut self) {
        self.scores.score(self.block.stretch());
        self.block.len = 0;
    }

    /// The metrics of the samples scored; `diverged_at_s` is when the run was stopped, if it was.
    #[must_use]
    pub(crate) fn finish(mut self, diverged_at_s: Option<f64>) -> Metrics {
        self.score_block();
        self.scores.metrics(diverged_at_s)
    }
}

impl Scores {
    /// Scores the samples of `stretch`, which follow those scored before.
    fn score(&mut self, stretch: Stretch<'_>) {
        let s = self.scoring;
        let (target, dir) = (s.target_m, s.direction);
        let Stretch {
            t_s: t,
            reference_m: reference,
            motor_m: motor,
            load_m: load,
            current_a: current,
        } = stretch;
        let Some(&last_motor) = motor.last() else {
            return;
        };
        let first_sample = self.samples;
        self.samples += motor.len();
        raise_over(&mut self.motor_overshoot_m, motor, |m| dir * (m - target));
        raise_over(&mut self.load_overshoot_m, load, |l| dir * (l - target));
        raise_over_pairs(&mut self.max_tracking_error_m, reference, motor, |r, m| {
            (r - m).abs()
        });
        raise_over(&mut self.peak_current_a, current, f64::abs);
        for c in current {
            self.sum_current_squared += c * c;
        }
        let at_limit_a = self.at_limit_a;
        self.at_limit += current.iter().filter(|c| c.abs() >= at_limit_a).count();
        self.last_motor_m = Some(last_motor);
        // After the move: the deflection's peak and its ringing.
        let after = t.partition_point(|&t| t < s.trajectory_duration_s);
        let load_after = load.get(after..).unwrap_or_default();
        let motor_after = motor.get(after..).unwrap_or_default();
        raise_over_pairs(
            &mut self.peak_deflection_m,
            load_after,
            motor_after,
            |l, m| (l - m).abs(),
        );
        let deflections = load_after.iter().zip(motor_after).map(|(l, m)| l - m);
        self.ringing.add_all(deflections);
        // Each stretch inside a window starts where the position enters it: after the last
        // sample outside, or before these samples when every one is inside.
        let motor_outside = |x: &f64| (x - target).abs() > s.motor_window_m;
        let load_outside = |x: &f64| (x - target).abs() > s.load_window_m;
        if self.motor_first_inside_s.is_none() {
            self.motor_first_inside_s = motor
                .iter()
                .position(|x| !motor_outside(x))
                .and_then(|k| t.get(k).copied());
        }
        self.in_position(first_sample, after, t, motor_after, load_after);
        self.motor_inside_since_s =
            inside_since(self.motor_inside_since_s, t, motor, motor_outside);
        self.load_inside_since_s = inside_since(self.load_inside_since_s, t, load, load_outside);
    }

    /// Follows the last stretch after the move's end with motor and load inside their windows,
    /// over a stretch of samples whose first is the run's sample `first_sample`, of which those
    /// from `after` on follow the move's end (`motor` and `load` are theirs): the axis is in
    /// position from the sample the dwell (rounded to whole samples) after the stretch's start.
    fn in_position(
        &mut self,
        first_sample: usize,
        after: usize,
        t: &[f64],
        motor: &[f64],
        load: &[f64],
    ) {
        let s = self.scoring;
        let outside = |(m, l): (&f64, &f64)| {
            (m - s.target_m).abs() > s.motor_window_m || (l - s.target_m).abs() > s.load_window_m
        };
        match motor.iter().zip(load).rposition(outside) {
            Some(k) => {
                self.in_position_since = Some(first_sample + after + k + 1);
                self.in_position_s = None;
            }
            None if self.in_position_since.is_none() && !motor.is_empty() => {
                self.in_position_since = Some(first_sample + after);
            }
            None => {}
        }
        if let (Some(since), None) = (self.in_position_since, self.in_position_s) {
            let dwell = (s.dwell_s / s.sample_time_s).round() as usize;
            self.in_position_s = (since + dwell)
                .checked_sub(first_sample)
                .and_then(|k| t.get(k))
                .copied();
        }
    }

    /// The metrics of the samples scored; `diverged_at_s` is when the run was stopped, if it was.
    fn metrics(&self, diverged_at_s: Option<f64>) -> Metrics {
        let s = &self.scoring;
        let settled = |since: Option<f64>| since.filter(|_| diverged_at_s.is_none());
        let motor = settled(self.motor_inside_since_s);
        let load = settled(self.load_inside_since_s);
        Metrics {
            trajectory_duration_s: s.trajectory_duration_s,
            cycle_time_s: motor,
            cycle_time_first_entry_s: self.motor_first_inside_s,
            end_effector_ready_time_s: settled(self.in_position_s),
            motor_overshoot_m: self.motor_overshoot_m,
            overshoot_within_spec: self.motor_overshoot_m <= s.overshoot_limit_m,
            static_error_m: self
                .last_motor_m
                .map_or(0.0, |x| s.direction * (s.target_m - x)),
            max_tracking_error_m: self.max_tracking_error_m,
            load_overshoot_m: self.load_overshoot_m,
            load_ringing_m: Some(self.ringing.largest_m()).filter(|r| *r >= 0.0),
            load_peak_deflection_after_move_m: self.peak_deflection_m,
            load_settling_time_s: load,
            peak_current_a: self.peak_current_a,
            rms_current_a: (self.sum_current_squared / self.samples.max(1) as f64).sqrt(),
            time_at_current_limit_s: self.at_limit as f64 * s.sample_time_s,
            disturbance_motor_deviation_m: self.disturbance.map(|d| d.motor_deviation_m),
            disturbance_load_deviation_m: self.disturbance.map(|d| d.load_deviation_m),
            disturbance_recovery_s: self
                .disturbance
                .and_then(|d| settled(d.inside_since_s).map(|t| t - d.from_s)),
            disturbance_peak_current_a: self.disturbance.map(|d| d.peak_current_a),
            diverged_at_s,
        }
    }
}

/// The start \[s] of the stretch inside the band that the samples `xs` at times `t` \[s] end in
/// (`None` when the last is `outside`), given the stretch `since` \[s] that was open before them.
#[inline(always)]
fn inside_since(
    since: Option<f64>,
    t: &[f64],
    xs: &[f64],
    outside: impl Fn(&f64) -> bool,
) -> Option<f64> {
    match xs.iter().rposition(outside) {
        Some(k) => t.get(k + 1).copied(),
        None => since.or_else(|| t.first().copied()),
    }
}

impl Metrics {
    /// Scores `traces` against `scoring`; `diverged_at_s` is when the run was stopped, if it was.
    /// Traces hold no undisturbed run: a disturbance is not scored here.
    #[must_use]
    pub fn compute(traces: &Traces, scoring: &Scoring, diverged_at_s: Option<f64>) -> Self {
        let mut scorer = Scorer::new(&Scoring {
            disturbance_from_s: None,
            ..*scoring
        });
        scorer.add_traces(traces);
        scorer.finish(diverged_at_s)
    }
}
