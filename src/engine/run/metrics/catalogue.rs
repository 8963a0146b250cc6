//! The catalogue of a run's scores: [`Metrics`], every score of one run with its unit in its
//! name as in the JSON output, and each score that has a number as a [`Metric`] with its one
//! [`Descriptor`] in [`METRICS`] (key, label, shown unit, decimals, the text without a value),
//! which the tables, files and plots read. It scores nothing: the scorer fills [`Metrics`].

use serde::Serialize;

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
    /// When the axis is in position (see [the run's
    /// documentation](crate::engine::run#in-position)): the move has ended and the motor and the
    /// load have been inside their windows for the dwell, the moment a gripper may act \[s]; `None`
    /// when that does not happen within the run.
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
    /// (see [the run's documentation](crate::engine::run#load-ringing)) \[m]; `None` when the run
    /// ends less than one load-mode period after the move.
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
    fn format_number(&self, value_si: f64) -> String {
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
const FORMER_DEFLECTION_KEY: &str = "load_residual_vibration_m";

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
