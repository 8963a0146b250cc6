//! Scores of one run, computed from its traces and a small [`Scoring`] configuration: cycle
//! time, end-effector ready time, overshoot, static error, load ringing and deflection, and
//! current. Every field carries its unit in its name, as in the JSON output.
//!
//! # In position
//! [`Metrics::end_effector_ready_time_s`] is when the axis is in position as a drive signals it
//! (CiA 402's "target reached" with its position window and window time, TwinCAT's target
//! position monitoring): the set-point generator has finished (the planned move has ended), and
//! the motor has been inside its window around the target and the end effector (the load) inside
//! its own, both without a break, for the dwell time. It is never before the move's end plus the
//! dwell. The paper's cycle time ([`Metrics::cycle_time_s`], the motor inside its window for
//! good, and [`Metrics::cycle_time_first_entry_s`]) keeps its own name and reading.
//!
//! # Load ringing
//! The load's deflection `d = x2 − x1` after a move holds two things: the spring's quasi-static
//! stretch (`m2·ẍ1/k` while the motor still accelerates or brakes, released without any
//! oscillation when the motor slows smoothly) and the oscillation of the load mode about it.
//! [`Metrics::load_ringing_m`] is the second alone: `d` minus its centred moving average over one
//! load-mode period `T = 2π/√(k/m2)` (an average over one period removes a sinusoid at the mode
//! and reproduces a stretch that varies slowly or linearly), the largest magnitude of that
//! difference at the instants whose whole averaging window lies after the move's end, i.e. from
//! `T/2` after it on. A window reaching back into the move's last jerk ramp would read the
//! ramp's changing stretch as ringing. The average weighs the two samples at its edges by the
//! fraction of a sample they cover, so that it spans exactly `T`.
//!
//! # Disturbance rejection
//! A disturbed run ([`crate::engine::model::disturbance`]) is scored against the same run without
//! the disturbance, stepped in lockstep: the deviations `x1 − x1°` and `x2 − x2°` of the
//! disturbed motor and load from the undisturbed ones, from the disturbance's start on, give the
//! peak deviations and the recovery time (when both deviations are back inside the tolerance band
//! for good); the current is the disturbed run's own. The move's tracking error is in both runs
//! and cancels.

use serde::Serialize;

use super::traces::Traces;
use crate::engine::model::plant::MAX_CHAIN;

/// The scores of one simulation.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Metrics {
    /// Duration of the planned move \[s].
    pub trajectory_duration_s: f64,
    /// From the start until the motor enters its window around the target and stays in it to the
    /// end of the run \[s]; `None` when it never settles.
    pub cycle_time_s: Option<f64>,
    /// When the motor first enters its window, whether or not it stays (the paper's literal
    /// reading of the cycle time) \[s]; `None` when it never enters.
    pub cycle_time_first_entry_s: Option<f64>,
    /// When the axis is in position (see the module's documentation): the move has ended and the
    /// motor and the load have been inside their windows for the dwell, the moment a gripper may
    /// act \[s]; `None` when that does not happen within the run.
    pub end_effector_ready_time_s: Option<f64>,
    /// Largest motor excursion beyond the target, in the direction of the move \[m] (≥ 0).
    pub motor_overshoot_m: f64,
    /// Whether the motor overshoot meets the specification (the paper's 0.2 mm).
    pub overshoot_within_spec: bool,
    /// Target minus final motor position, in the direction of the move \[m]: positive when the
    /// motor stops short.
    pub static_error_m: f64,
    /// Largest |reference − motor position| \[m].
    pub max_tracking_error_m: f64,
    /// Largest load excursion beyond the target, in the direction of the move \[m] (≥ 0).
    pub load_overshoot_m: f64,
    /// Amplitude of the load's oscillation about its quasi-static position after the move's end
    /// (see the module's documentation) \[m]; `None` when the run ends less than one load-mode
    /// period after the move.
    pub load_ringing_m: Option<f64>,
    /// Largest |x2 − x1| after the planned move has ended \[m]: mostly spring stretch when the
    /// motor is still braking then, the ringing included.
    pub load_peak_deflection_after_move_m: f64,
    /// When the load enters its window around the target for good \[s]; `None` when it never
    /// settles.
    pub load_settling_time_s: Option<f64>,
    /// Largest |current| \[A].
    pub peak_current_a: f64,
    /// Root mean square of the current over the run \[A].
    pub rms_current_a: f64,
    /// Time spent with the current clipped at its limit \[s].
    pub time_at_current_limit_s: f64,
    /// Largest |x1 − x1°| of the motor from the undisturbed run's, from the disturbance's start
    /// on \[m]; `None` without a disturbance.
    pub disturbance_motor_deviation_m: Option<f64>,
    /// Largest |x2 − x2°| of the load from the undisturbed run's, from the disturbance's start on
    /// \[m]; `None` without a disturbance.
    pub disturbance_load_deviation_m: Option<f64>,
    /// From the disturbance's start until both deviations are inside their windows for good
    /// \[s]; `None` without a disturbance, or when they never come back (a force step the loop
    /// holds off with a static offset larger than the band).
    pub disturbance_recovery_s: Option<f64>,
    /// Largest |current| from the disturbance's start on \[A]; `None` without a disturbance.
    pub disturbance_peak_current_a: Option<f64>,
    /// When the run was stopped because it diverged \[s]; `None` for a run that stayed bounded.
    pub diverged_at_s: Option<f64>,
}

/// One score of [`Metrics`] that has a number, as files, tables and plots name it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
pub enum Metric {
    /// [`Metrics::trajectory_duration_s`].
    TrajectoryDuration,
    /// [`Metrics::cycle_time_s`].
    CycleTime,
    /// [`Metrics::cycle_time_first_entry_s`].
    CycleTimeFirstEntry,
    /// [`Metrics::end_effector_ready_time_s`].
    EndEffectorReadyTime,
    /// [`Metrics::motor_overshoot_m`].
    MotorOvershoot,
    /// [`Metrics::static_error_m`].
    StaticError,
    /// [`Metrics::max_tracking_error_m`].
    MaxTrackingError,
    /// [`Metrics::load_overshoot_m`].
    LoadOvershoot,
    /// [`Metrics::load_ringing_m`].
    LoadRinging,
    /// [`Metrics::load_peak_deflection_after_move_m`].
    LoadPeakDeflectionAfterMove,
    /// [`Metrics::load_settling_time_s`].
    LoadSettlingTime,
    /// [`Metrics::peak_current_a`].
    PeakCurrent,
    /// [`Metrics::rms_current_a`].
    RmsCurrent,
    /// [`Metrics::time_at_current_limit_s`].
    TimeAtCurrentLimit,
    /// [`Metrics::disturbance_motor_deviation_m`].
    DisturbanceMotorDeviation,
    /// [`Metrics::disturbance_load_deviation_m`].
    DisturbanceLoadDeviation,
    /// [`Metrics::disturbance_recovery_s`].
    DisturbanceRecovery,
    /// [`Metrics::disturbance_peak_current_a`].
    DisturbancePeakCurrent,
}

/// The unit a metric is shown in (its value is SI inside).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum ShownUnit {
    /// Seconds, from seconds.
    Seconds,
    /// Millimetres, from metres.
    Millimetres,
    /// Amperes, from amperes.
    Amperes,
}

impl ShownUnit {
    /// The symbol, e.g. `mm`.
    #[must_use]
    pub fn symbol(self) -> &'static str {
        match self {
            Self::Seconds => "s",
            Self::Millimetres => "mm",
            Self::Amperes => "A",
        }
    }

    /// Shown value per SI value.
    #[must_use]
    pub fn per_si(self) -> f64 {
        match self {
            Self::Seconds | Self::Amperes => 1.0,
            Self::Millimetres => 1e3,
        }
    }
}

/// What a metric is and how it is shown: the one description every table, file and plot uses.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Descriptor {
    /// The metric.
    pub metric: Metric,
    /// Its key in JSON, CSV and scenario files, with its SI unit, e.g. `cycle_time_s`.
    pub key: &'static str,
    /// Its name for people, e.g. `cycle time`.
    pub label: &'static str,
    /// The unit it is shown in.
    pub unit: ShownUnit,
    /// Decimals shown in that unit.
    pub decimals: usize,
    /// What is shown when it has no value (a move that never settled).
    pub missing: &'static str,
    /// What it measures, in one line.
    pub doc: &'static str,
}

impl Descriptor {
    /// The value shown with its unit, e.g. `0.100 mm`, or the missing text.
    #[must_use]
    pub fn format(&self, value_si: Option<f64>) -> String {
        value_si.map_or_else(
            || self.missing.to_owned(),
            |v| format!("{} {}", self.format_number(v), self.unit.symbol()),
        )
    }

    /// The value in the shown unit without the unit, e.g. `0.100`.
    #[must_use]
    pub fn format_number(&self, value_si: f64) -> String {
        format!("{:.*}", self.decimals, value_si * self.unit.per_si())
    }

    /// The label with its unit, e.g. `motor overshoot [mm]`.
    #[must_use]
    pub fn heading(&self) -> String {
        format!("{} [{}]", self.label, self.unit.symbol())
    }

    /// A table column's title, e.g. `Motor overshoot (mm)`.
    #[must_use]
    pub fn title(&self) -> String {
        let mut label = self.label.to_owned();
        if let Some(first) = label.get_mut(..1) {
            first.make_ascii_uppercase();
        }
        format!("{label} ({})", self.unit.symbol())
    }

    /// A table cell: the number in the shown unit, or the missing text.
    #[must_use]
    pub fn cell(&self, value_si: Option<f64>) -> String {
        value_si.map_or_else(|| self.missing.to_owned(), |v| self.format_number(v))
    }
}

/// Every metric that has a number, in the order of [`Metrics`].
pub const METRICS: [Descriptor; 18] = [
    Descriptor {
        metric: Metric::TrajectoryDuration,
        key: "trajectory_duration_s",
        label: "trajectory duration",
        unit: ShownUnit::Seconds,
        decimals: 4,
        missing: "-",
        doc: "duration of the planned move",
    },
    Descriptor {
        metric: Metric::CycleTime,
        key: "cycle_time_s",
        label: "cycle time",
        unit: ShownUnit::Seconds,
        decimals: 4,
        missing: "not settled",
        doc: "until the motor enters its window around the target for good",
    },
    Descriptor {
        metric: Metric::CycleTimeFirstEntry,
        key: "cycle_time_first_entry_s",
        label: "cycle time, first entry",
        unit: ShownUnit::Seconds,
        decimals: 4,
        missing: "never entered",
        doc: "until the motor first enters its window (the paper's literal reading)",
    },
    Descriptor {
        metric: Metric::EndEffectorReadyTime,
        key: "end_effector_ready_time_s",
        label: "end-effector ready time",
        unit: ShownUnit::Seconds,
        decimals: 4,
        missing: "not in position",
        doc: "until the move has ended and the motor and the load have both been inside their \
              windows for the dwell: in position",
    },
    Descriptor {
        metric: Metric::MotorOvershoot,
        key: "motor_overshoot_m",
        label: "motor overshoot",
        unit: ShownUnit::Millimetres,
        decimals: 3,
        missing: "-",
        doc: "largest motor excursion beyond the target, along the move",
    },
    Descriptor {
        metric: Metric::StaticError,
        key: "static_error_m",
        label: "static error",
        unit: ShownUnit::Millimetres,
        decimals: 4,
        missing: "-",
        doc: "target minus final motor position, along the move (positive: stopped short)",
    },
    Descriptor {
        metric: Metric::MaxTrackingError,
        key: "max_tracking_error_m",
        label: "largest tracking error",
        unit: ShownUnit::Millimetres,
        decimals: 3,
        missing: "-",
        doc: "largest |reference − motor position|",
    },
    Descriptor {
        metric: Metric::LoadOvershoot,
        key: "load_overshoot_m",
        label: "load overshoot",
        unit: ShownUnit::Millimetres,
        decimals: 3,
        missing: "-",
        doc: "largest load excursion beyond the target, along the move",
    },
    Descriptor {
        metric: Metric::LoadRinging,
        key: "load_ringing_m",
        label: "load ringing",
        unit: ShownUnit::Millimetres,
        decimals: 4,
        missing: "run too short",
        doc: "amplitude of the load's oscillation about its quasi-static position after the move",
    },
    Descriptor {
        metric: Metric::LoadPeakDeflectionAfterMove,
        key: "load_peak_deflection_after_move_m",
        label: "load peak deflection after move",
        unit: ShownUnit::Millimetres,
        decimals: 3,
        missing: "-",
        doc: "largest |x2 − x1| after the planned move has ended: spring stretch and ringing",
    },
    Descriptor {
        metric: Metric::LoadSettlingTime,
        key: "load_settling_time_s",
        label: "load settling time",
        unit: ShownUnit::Seconds,
        decimals: 4,
        missing: "not settled",
        doc: "until the load enters its window around the target for good",
    },
    Descriptor {
        metric: Metric::PeakCurrent,
        key: "peak_current_a",
        label: "peak current",
        unit: ShownUnit::Amperes,
        decimals: 1,
        missing: "-",
        doc: "largest |current|",
    },
    Descriptor {
        metric: Metric::RmsCurrent,
        key: "rms_current_a",
        label: "RMS current",
        unit: ShownUnit::Amperes,
        decimals: 2,
        missing: "-",
        doc: "root mean square of the current over the run",
    },
    Descriptor {
        metric: Metric::TimeAtCurrentLimit,
        key: "time_at_current_limit_s",
        label: "time at current limit",
        unit: ShownUnit::Seconds,
        decimals: 4,
        missing: "-",
        doc: "time spent with the current clipped at the drive's limit",
    },
    Descriptor {
        metric: Metric::DisturbanceMotorDeviation,
        key: "disturbance_motor_deviation_m",
        label: "motor deviation under the disturbance",
        unit: ShownUnit::Millimetres,
        decimals: 4,
        missing: "no disturbance",
        doc: "largest |x1 − x1°| from the undisturbed run, from the disturbance's start on",
    },
    Descriptor {
        metric: Metric::DisturbanceLoadDeviation,
        key: "disturbance_load_deviation_m",
        label: "load deviation under the disturbance",
        unit: ShownUnit::Millimetres,
        decimals: 4,
        missing: "no disturbance",
        doc: "largest |x2 − x2°| from the undisturbed run, from the disturbance's start on",
    },
    Descriptor {
        metric: Metric::DisturbanceRecovery,
        key: "disturbance_recovery_s",
        label: "recovery from the disturbance",
        unit: ShownUnit::Seconds,
        decimals: 4,
        missing: "not recovered",
        doc: "from the disturbance's start until motor and load deviations stay inside the band",
    },
    Descriptor {
        metric: Metric::DisturbancePeakCurrent,
        key: "disturbance_peak_current_a",
        label: "peak current under the disturbance",
        unit: ShownUnit::Amperes,
        decimals: 2,
        missing: "no disturbance",
        doc: "largest |current| from the disturbance's start on",
    },
];

/// The scores of a disturbance's rejection, which tables show when a run is disturbed.
pub const DISTURBANCE_METRICS: [Metric; 4] = [
    Metric::DisturbanceMotorDeviation,
    Metric::DisturbanceLoadDeviation,
    Metric::DisturbanceRecovery,
    Metric::DisturbancePeakCurrent,
];

/// The key [`Metric::LoadPeakDeflectionAfterMove`] had when it was called a vibration.
pub const FORMER_DEFLECTION_KEY: &str = "load_residual_vibration_m";

impl Metric {
    /// Its description.
    #[must_use]
    pub fn descriptor(self) -> &'static Descriptor {
        // The table lists every metric once, in declaration order.
        &METRICS[self as usize]
    }

    /// The metric whose key is `key`, e.g. `cycle_time_s`; the former key
    /// `load_residual_vibration_m` reads as [`Metric::LoadPeakDeflectionAfterMove`], the same
    /// quantity under the name of what it is.
    #[must_use]
    pub fn from_key(key: &str) -> Option<Self> {
        if key == FORMER_DEFLECTION_KEY {
            return Some(Self::LoadPeakDeflectionAfterMove);
        }
        METRICS.iter().find(|d| d.key == key).map(|d| d.metric)
    }

    /// Its value in `metrics` \[SI]; `None` when it has none (a move that never settled).
    #[must_use]
    pub fn value(self, metrics: &Metrics) -> Option<f64> {
        let m = metrics;
        match self {
            Self::TrajectoryDuration => Some(m.trajectory_duration_s),
            Self::CycleTime => m.cycle_time_s,
            Self::CycleTimeFirstEntry => m.cycle_time_first_entry_s,
            Self::EndEffectorReadyTime => m.end_effector_ready_time_s,
            Self::MotorOvershoot => Some(m.motor_overshoot_m),
            Self::StaticError => Some(m.static_error_m),
            Self::MaxTrackingError => Some(m.max_tracking_error_m),
            Self::LoadOvershoot => Some(m.load_overshoot_m),
            Self::LoadRinging => m.load_ringing_m,
            Self::LoadPeakDeflectionAfterMove => Some(m.load_peak_deflection_after_move_m),
            Self::LoadSettlingTime => m.load_settling_time_s,
            Self::PeakCurrent => Some(m.peak_current_a),
            Self::RmsCurrent => Some(m.rms_current_a),
            Self::TimeAtCurrentLimit => Some(m.time_at_current_limit_s),
            Self::DisturbanceMotorDeviation => m.disturbance_motor_deviation_m,
            Self::DisturbanceLoadDeviation => m.disturbance_load_deviation_m,
            Self::DisturbanceRecovery => m.disturbance_recovery_s,
            Self::DisturbancePeakCurrent => m.disturbance_peak_current_a,
        }
    }

    /// Its value in `metrics`, shown with its unit.
    #[must_use]
    pub fn format(self, metrics: &Metrics) -> String {
        match self.value(metrics) {
            Some(value) => self.descriptor().format(Some(value)),
            None => self.missing(metrics).to_owned(),
        }
    }

    /// Its value in `metrics` as a table cell, in the shown unit without the unit.
    #[must_use]
    pub fn cell(self, metrics: &Metrics) -> String {
        match self.value(metrics) {
            Some(value) => self.descriptor().cell(Some(value)),
            None => self.missing(metrics).to_owned(),
        }
    }

    /// Why it has no value in `metrics`: its missing text, except that a run without a
    /// disturbance has no disturbance to recover from (rather than "not recovered").
    fn missing(self, metrics: &Metrics) -> &'static str {
        let undisturbed = metrics.disturbance_peak_current_a.is_none();
        if DISTURBANCE_METRICS.contains(&self) && undisturbed {
            Metric::DisturbancePeakCurrent.descriptor().missing
        } else {
            self.descriptor().missing
        }
    }
}

/// The keys of every metric with a number, e.g. for a CSV header.
#[must_use]
pub fn metric_keys() -> Vec<&'static str> {
    METRICS.iter().map(|d| d.key).collect()
}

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
    /// each adds its own averaging window in series with the first (see the module's
    /// documentation).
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
    pub fn new(scoring: &Scoring) -> Self {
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
    pub fn add_deviation(&mut self, t_s: f64, motor_m: f64, load_m: f64, current_a: f64) {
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
    pub fn add(&mut self, t_s: f64, reference_m: f64, motor_m: f64, load_m: f64, current_a: f64) {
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
    pub fn add_traces(&mut self, traces: &Traces) {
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
    pub fn finish(mut self, diverged_at_s: Option<f64>) -> Metrics {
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

/// The load ringing read as the samples come (see the module's documentation): the deflection
/// minus its centred average over one load-mode period, largest over the windows after the move.
///
/// The window's weights are `w(k) = clamp(h + 1/2 − |k|, 0, 1)` over the samples `k` around the
/// centre, `h = T/(2·Te)`: full weight up to `h − 1/2`, one edge sample a side weighted by the
/// fraction it covers, `Σw = 2h` (a box of exactly one period, sampled).
#[derive(Clone, Debug)]
struct Ringing {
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
    fn new(period_s: f64, further_s: &[f64], te_s: f64) -> Self {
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
    fn largest_m(&self) -> f64 {
        self.cascade
            .as_ref()
            .map_or(self.at.largest_m, |c| c.largest_m)
    }

    /// Reads the deflections `deflections_m` \[m], in their order.
    fn add_all(&mut self, deflections_m: impl Iterator<Item = f64>) {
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

/// Raises `largest` to `value` when `value` is larger: a running maximum of the finite numbers
/// a run scores (a run stops before a value that is not finite).
#[inline(always)]
fn raise(largest: &mut f64, value: f64) {
    if value > *largest {
        *largest = value;
    }
}

/// Raises `largest` to the largest `score(x)` over `xs` ([`raise_over_pairs`]).
#[inline(always)]
fn raise_over(largest: &mut f64, xs: &[f64], score: impl Fn(f64) -> f64) {
    raise_over_pairs(largest, xs, xs, |x, _| score(x));
}

/// Raises `largest` to the largest `score(x, y)` over the pairs of `xs` and `ys`, four running
/// maxima side by side (a maximum of finite numbers does not depend on their order).
#[inline(always)]
fn raise_over_pairs(largest: &mut f64, xs: &[f64], ys: &[f64], score: impl Fn(f64, f64) -> f64) {
    let mut lanes = [*largest; 4];
    let (xs, ys) = (xs.chunks_exact(4), ys.chunks_exact(4));
    let (x_rest, y_rest) = (xs.remainder(), ys.remainder());
    for (x, y) in xs.zip(ys) {
        for ((lane, &x), &y) in lanes.iter_mut().zip(x).zip(y) {
            raise(lane, score(x, y));
        }
    }
    for (&x, &y) in x_rest.iter().zip(y_rest) {
        raise(largest, score(x, y));
    }
    for lane in lanes {
        raise(largest, lane);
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

#[cfg(test)]
mod tests {
    use super::*;

    fn scoring() -> Scoring {
        Scoring {
            target_m: 1.0,
            direction: 1.0,
            trajectory_duration_s: 2.0,
            motor_window_m: 0.05,
            load_window_m: 0.05,
            dwell_s: 0.0,
            overshoot_limit_m: 0.1,
            current_limit_a: 5.0,
            sample_time_s: 1.0,
            load_mode_period_s: 2.0,
            further_mode_periods_s: [0.0; MAX_CHAIN],
            disturbance_from_s: None,
        }
    }

    fn traces(motor: &[f64], load: &[f64], current: &[f64]) -> Traces {
        let n = motor.len();
        Traces {
            t_s: (0..n).map(|i| i as f64).collect(),
            ref_pos_m: vec![1.0; n],
            ref_vel_m_s: vec![0.0; n],
            motor_pos_m: motor.to_vec(),
            motor_vel_m_s: vec![0.0; n],
            load_pos_m: load.to_vec(),
            load_vel_m_s: vec![0.0; n],
            current_a: current.to_vec(),
        }
    }

    #[test]
    fn cycle_time_is_the_first_sample_inside_the_band_for_good() {
        let t = traces(&[0.0, 0.9, 1.2, 0.99, 1.0], &[0.0; 5], &[0.0; 5]);
        let m = Metrics::compute(&t, &scoring(), None);
        assert_eq!(m.cycle_time_s, Some(3.0), "enters at 3 s and stays");
        let t = traces(&[0.0, 0.0, 0.0, 0.0, 0.5], &[0.0; 5], &[0.0; 5]);
        let m = Metrics::compute(&t, &scoring(), None);
        assert_eq!(m.cycle_time_s, None, "never settles");
        let t = traces(&[1.0, 1.0], &[0.0; 2], &[0.0; 2]);
        let m = Metrics::compute(&t, &scoring(), Some(1.0));
        assert_eq!(m.cycle_time_s, None, "a diverged run has no cycle time");
    }

    #[test]
    fn samples_scored_one_by_one_score_as_the_whole_trace_at_once() {
        // 1000 samples (not a whole number of blocks): a motor that swings through the band and
        // leaves it again across block boundaries, a ringing load with a kick at the start of
        // a block (sample 640, read only by the window that the block before begins), a
        // current at the limit.
        let n = 1000;
        let wave = |f: fn(f64) -> f64| -> Vec<f64> { (0..n).map(|k| f(k as f64)).collect() };
        let motor = wave(|k| 1.0 + 0.3 * (0.021 * k).cos() * (-0.0037 * k).exp());
        let load = wave(|k| {
            let kick = if k == 640.0 { 0.2 } else { 0.0 };
            1.0 + 0.3 * (0.021 * k).cos() * (-0.0037 * k).exp() + 0.01 * (0.7 * k).sin() + kick
        });
        let current = wave(|k| (6.0 * (0.013 * k).sin()).clamp(-5.0, 5.0));
        let t = traces(&motor, &load, &current);
        let at_once = Metrics::compute(&t, &scoring(), None);
        let mut scorer = Scorer::new(&scoring());
        for k in 0..n {
            scorer.add(t.t_s[k], t.ref_pos_m[k], motor[k], load[k], current[k]);
        }
        assert_eq!(scorer.finish(None), at_once, "the same scores, bit for bit");
        // The kick is the ringing: 0.2 less the window's average of it (half-weight edges).
        assert!(
            at_once.load_ringing_m.is_some_and(|r| r > 0.09),
            "{:?}",
            at_once.load_ringing_m
        );
        // The cycle time is the sample after the motor's last one outside the band, here in
        // the middle of a block.
        let last_outside = motor.iter().rposition(|x| (x - 1.0).abs() > 0.05);
        let entered = last_outside.map(|k| t.t_s[k + 1]);
        assert_eq!(
            at_once.cycle_time_s, entered,
            "enters for good after the last swing out"
        );
        assert!(
            entered.is_some_and(|t| t % 64.0 != 0.0),
            "not at a block's start: {entered:?}"
        );
        // In position (no dwell here) from the sample after the last one with either outside
        // its window, the kick's sample among them: a stretch in position before the kick, in
        // an earlier block, does not count.
        let last_out =
            (0..n).rposition(|k| (motor[k] - 1.0).abs() > 0.05 || (load[k] - 1.0).abs() > 0.05);
        assert!(last_out.is_some_and(|k| k >= 640), "{last_out:?}");
        assert_eq!(
            at_once.end_effector_ready_time_s,
            last_out.map(|k| t.t_s[k + 1]),
            "in position after the last sample out"
        );
        let squares: f64 = current.iter().map(|c| c * c).sum();
        assert_eq!(
            at_once.rms_current_a,
            (squares / n as f64).sqrt(),
            "√(Σi²/n)"
        );
        assert!(
            at_once.time_at_current_limit_s > 0.0,
            "some samples at the limit"
        );
    }

    #[test]
    fn scores_follow_their_definitions_on_a_constructed_run() {
        let t = traces(
            &[0.0, 0.5, 1.2, 1.05, 1.01],
            &[0.0, 0.4, 1.3, 1.0, 0.98],
            &[5.0, -3.0, 4.0, 0.0, 0.0],
        );
        let m = Metrics::compute(&t, &scoring(), None);
        assert!((m.motor_overshoot_m - 0.2).abs() < 1e-12, "1.2 − 1");
        assert!(!m.overshoot_within_spec, "0.2 > 0.1");
        assert!((m.load_overshoot_m - 0.3).abs() < 1e-12, "1.3 − 1");
        assert!((m.static_error_m + 0.01).abs() < 1e-12, "ends 0.01 beyond");
        assert!(
            (m.max_tracking_error_m - 1.0).abs() < 1e-12,
            "|1 − 0| at t = 0"
        );
        // After the move (t ≥ 2 s): |x2 − x1| = 0.1, 0.05, 0.03.
        assert!(
            (m.load_peak_deflection_after_move_m - 0.1).abs() < 1e-12,
            "from t = 2 s"
        );
        assert!((m.peak_current_a - 5.0).abs() < 1e-12, "largest |i|");
        assert!(
            (m.rms_current_a - (50.0_f64 / 5.0).sqrt()).abs() < 1e-12,
            "√(Σi²/n)"
        );
        assert!(
            (m.time_at_current_limit_s - 1.0).abs() < 1e-12,
            "one sample at 5 A"
        );
        assert_eq!(m.load_settling_time_s, Some(3.0), "load inside from 3 s");
    }

    #[test]
    fn every_metric_has_one_descriptor_in_declaration_order() {
        for (i, d) in METRICS.iter().enumerate() {
            assert_eq!(d.metric as usize, i, "{} in order", d.key);
            assert_eq!(Metric::from_key(d.key), Some(d.metric), "{} by key", d.key);
            let si = d.key.rsplit('_').next().unwrap_or_default();
            let expected = match d.unit {
                ShownUnit::Seconds => "s",
                ShownUnit::Millimetres => "m",
                ShownUnit::Amperes => "a",
            };
            assert_eq!(si, expected, "{}: the key carries the SI unit", d.key);
        }
        let m = Metrics::compute(&traces(&[1.0], &[1.0], &[2.5]), &scoring(), None);
        let json = serde_json::to_value(&m).expect("serialises");
        for d in &METRICS {
            assert_eq!(
                json.get(d.key).and_then(serde_json::Value::as_f64),
                d.metric.value(&m),
                "{}: the descriptor reads the field of that name",
                d.key
            );
        }
        assert_eq!(Metric::PeakCurrent.format(&m), "2.5 A", "one decimal");
        assert_eq!(
            Metric::MotorOvershoot.descriptor().format(Some(1e-4)),
            "0.100 mm",
            "mm, three decimals"
        );
    }

    #[test]
    fn a_decaying_deviation_recovers_when_it_enters_the_band_for_good() {
        // Deviations A·e^(−t/τ) of the motor and half that of the load from t0 = 3 s, sampled
        // every millisecond; tolerance 0.05, A = 0.8, τ = 0.5 s: inside from
        // τ·ln(A/tol) = 1.386 s after t0, to a sample.
        let scoring = Scoring {
            sample_time_s: 1e-3,
            disturbance_from_s: Some(3.0),
            ..scoring()
        };
        let mut scorer = Scorer::new(&scoring);
        for n in 0..10_000 {
            let t = n as f64 * 1e-3;
            let deviation = if t < 3.0 {
                // Before the disturbance: large, and not scored.
                9.0
            } else {
                0.8 * (-(t - 3.0) / 0.5).exp()
            };
            scorer.add(t, 1.0, 1.0, 1.0, 0.0);
            scorer.add_deviation(
                t,
                deviation,
                -0.5 * deviation,
                if t < 3.0 { 7.0 } else { 2.0 },
            );
        }
        let m = scorer.finish(None);
        let recovery = 0.5 * (0.8_f64 / 0.05).ln();
        let got = m.disturbance_recovery_s.expect("recovered");
        assert!((got - recovery).abs() <= 1e-3, "{got} vs {recovery}");
        assert_eq!(m.disturbance_motor_deviation_m, Some(0.8));
        assert_eq!(m.disturbance_load_deviation_m, Some(0.4));
        assert_eq!(
            m.disturbance_peak_current_a,
            Some(2.0),
            "from the start on only"
        );

        // A deviation that settles at an offset beyond the band never recovers.
        let mut scorer = Scorer::new(&scoring);
        for n in 3000..6000 {
            scorer.add_deviation(n as f64 * 1e-3, 0.06, 0.0, 0.0);
        }
        let never = scorer.finish(None);
        assert_eq!(never.disturbance_recovery_s, None);
        assert_eq!(
            Metric::DisturbanceRecovery.format(&never),
            "not recovered",
            "disturbed, never back in the band"
        );

        // Undisturbed runs have none of these scores, and nothing to recover from.
        let m = Scorer::new(&super::tests::scoring()).finish(None);
        assert_eq!(m.disturbance_motor_deviation_m, None);
        assert_eq!(m.disturbance_peak_current_a, None);
        for metric in DISTURBANCE_METRICS {
            assert_eq!(
                metric.format(&m),
                "no disturbance",
                "{metric:?} undisturbed"
            );
            assert_eq!(metric.cell(&m), "no disturbance", "{metric:?} undisturbed");
        }
    }
}
