//! What an auto-tune is asked and what it answers: the configuration ([`AutoTuneConfig`], with
//! the move's part of a co-design, [`MoveSearch`], and the [`Objective`]), the [`Score`] of one
//! tuning over the plants of the search, and the outcome ([`AutoTuneResult`] with its
//! [`SpecMargins`]). The floor of the auto-tuner: it names neither the search nor the problem it
//! solves.

use serde::Serialize;

use crate::engine::control::strategy::Strategy;
use crate::engine::model::plant::PlantConfig;
use crate::engine::run::Metrics;
use crate::engine::scenario::Scenario;
use crate::engine::scenario::uncertainty::Factors;
use crate::engine::studies::suppression::Suppressor;

/// The move's part of a co-design: its bounds and the constraints a faster move meets.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MoveSearch {
    /// Highest speed limit the move may have (the axis's mechanical limit) [m/s]. Default 2 (the
    /// paper's 120 m/min).
    pub max_velocity_m_per_s: f64,
    /// Highest acceleration limit [m/s²]; `None` is what the current limit allows the whole mass,
    /// `kf·Imax/(m1 + m2)` ([`MoveSearch::acceleration_bound`]). Default `None`.
    pub max_acceleration_m_per_s2: Option<f64>,
    /// The vibration suppressors to try, each searched on its own. Default: all of
    /// [`Suppressor::all`].
    pub suppressors: Vec<Suppressor>,
    /// Time the current may spend clipped at its limit \[s]. Default 0.
    pub max_time_at_current_limit_s: f64,
    /// Largest RMS current over the run (motor heating) \[A]; `None` for no bound. Default `None`.
    pub rms_current_bound_a: Option<f64>,
    /// Largest peak current \[A], below the drive's limit to keep headroom for a payload or a
    /// friction the plan does not know; `None` for the limit itself. Default `None`.
    pub peak_current_bound_a: Option<f64>,
}

impl Default for MoveSearch {
    fn default() -> Self {
        Self {
            max_velocity_m_per_s: 2.0,
            max_acceleration_m_per_s2: None,
            suppressors: Suppressor::all(),
            max_time_at_current_limit_s: 0.0,
            rms_current_bound_a: None,
            peak_current_bound_a: None,
        }
    }
}

impl MoveSearch {
    /// The acceleration bound on `plant`: the configured one, else
    /// [`Self::current_limited_acceleration`] [m/s²].
    #[must_use]
    pub fn acceleration_bound(&self, plant: &PlantConfig) -> f64 {
        self.max_acceleration_m_per_s2
            .unwrap_or_else(|| Self::current_limited_acceleration(plant))
    }

    /// What the current limit allows the whole mass, `kf·Imax/(m1 + m2)` [m/s²].
    #[must_use]
    pub fn current_limited_acceleration(plant: &PlantConfig) -> f64 {
        plant.force_constant_n_per_a * plant.current_limit_a / plant.figures().total_mass_kg
    }
}

/// What to tune and against what.
#[derive(Clone, Debug, PartialEq)]
pub struct AutoTuneConfig {
    /// Also tune the jerk time (the profile becomes bang-bang jerk); a co-design ignores it.
    pub tune_jerk_time: bool,
    /// Largest load ringing allowed ([`crate::engine::run::Metrics::load_ringing_m`])
    /// \[m]. Default `None`: the scenario's `spec.ringing_bound_m`.
    pub ringing_bound_m: Option<f64>,
    /// Search on the nominal plant alone instead of over the scenario's uncertainty set
    /// ([`crate::engine::scenario::uncertainty`]). Default `false`: the worst case over the set.
    pub nominal: bool,
    /// What the search minimises. Default [`Objective::ReadyTime`].
    pub objective: Objective,
    /// Most Nelder-Mead iterations of each search. Default 120.
    pub max_iterations: u64,
    /// Searches restarted from the best point after the first. Default 2.
    pub restarts: usize,
    /// Search the move too (co-design). Default `None`.
    pub moves: Option<MoveSearch>,
    /// The share of each bound on a size (the overshoot limit, the ringing bound, the RMS- and
    /// peak-current bounds) the search keeps free, so that a verdict does not hang on a sample or
    /// on a plant between those it scored [-]. Default [`DEFAULT_MARGIN`] (2 %), range 0 to 0.5.
    pub margin: f64,
}

/// The share of each bound a search keeps free by default [-]: 2 %, against a reading that moves
/// with where a sample falls (the ringing's largest sampled magnitude, read from a swing's flank)
/// and the plants between those verified.
pub const DEFAULT_MARGIN: f64 = 0.02;

impl Default for AutoTuneConfig {
    fn default() -> Self {
        Self {
            tune_jerk_time: false,
            ringing_bound_m: None,
            nominal: false,
            objective: Objective::ReadyTime,
            max_iterations: 120,
            restarts: 2,
            moves: None,
            margin: DEFAULT_MARGIN,
        }
    }
}

/// What a search minimises.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub enum Objective {
    /// The end-effector ready time: the move has ended and motor and load are in position.
    #[default]
    ReadyTime,
    /// The motor's cycle time (the paper's, read in the motor's window alone).
    CycleTime,
}

impl Objective {
    /// Both, in the order menus list them.
    pub const ALL: [Self; 2] = [Self::ReadyTime, Self::CycleTime];

    /// Its key on the command line: `ready-time`, `cycle-time`.
    #[must_use]
    pub fn key(self) -> &'static str {
        match self {
            Self::ReadyTime => "ready-time",
            Self::CycleTime => "cycle-time",
        }
    }

    /// Its value in `score`, `None` when a run does not settle.
    #[must_use]
    fn of(self, score: &Score) -> Option<f64> {
        match self {
            Self::ReadyTime => score.end_effector_ready_time_s,
            Self::CycleTime => score.cycle_time_s,
        }
    }

    /// Its value in one run's `metrics`, `None` when it does not settle.
    #[must_use]
    pub(super) fn of_metrics(self, metrics: &crate::engine::run::Metrics) -> Option<f64> {
        match self {
            Self::ReadyTime => metrics.end_effector_ready_time_s,
            Self::CycleTime => metrics.cycle_time_s,
        }
    }

    /// Its name in tables: "ready time" or "cycle time".
    #[must_use]
    pub fn label(self) -> &'static str {
        match self {
            Self::ReadyTime => "ready time",
            Self::CycleTime => "cycle time",
        }
    }
}

impl AutoTuneConfig {
    /// The ringing bound a search of `scenario` holds: the configured one, else the scenario's
    /// `spec.ringing_bound_m` \[m].
    #[must_use]
    pub fn ringing_bound(&self, scenario: &Scenario) -> f64 {
        self.ringing_bound_m
            .unwrap_or(scenario.spec.ringing_bound_m)
    }

    /// The peak-current bound a search of `scenario` holds, if any: the co-design's configured
    /// one, else what the scenario's `spec.peak_current_headroom` leaves of the current limit \[A].
    #[must_use]
    pub fn peak_current_bound(&self, scenario: &Scenario) -> Option<f64> {
        self.moves
            .as_ref()
            .and_then(|m| m.peak_current_bound_a)
            .or_else(|| {
                scenario
                    .spec
                    .peak_current_bound_a(scenario.plant.current_limit_a)
            })
    }

    /// The plants a search of `scenario` scores on: the nominal plant alone when asked (or when
    /// the uncertainty set is a point), else the scenario's uncertainty set, the nominal first.
    #[must_use]
    pub fn plants(&self, scenario: &Scenario) -> Vec<PlantConfig> {
        scenario.plants(self.nominal)
    }
}

/// The score of one tuning (the worst case over the plants of the search).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Score {
    /// Cycle time \[s]; `None` when a run does not settle.
    pub cycle_time_s: Option<f64>,
    /// End-effector ready time \[s]; `None` when a run's motor or load does not settle.
    pub end_effector_ready_time_s: Option<f64>,
    /// Motor overshoot \[m].
    pub motor_overshoot_m: f64,
    /// Load ringing (infinite when a run is too short after the move to read it) \[m].
    pub load_ringing_m: f64,
    /// Peak current \[A].
    pub peak_current_a: f64,
    /// RMS current over the run \[A].
    pub rms_current_a: f64,
    /// Time with the current clipped at its limit \[s].
    pub time_at_current_limit_s: f64,
    /// Whether every constraint holds and every run settles.
    pub feasible: bool,
    /// The penalised cost the search minimises \[s].
    pub cost: f64,
}

/// The outcome: the scenario before and after, with their scores.
#[derive(Clone, Debug)]
pub struct AutoTuneResult {
    /// The strategy tuned.
    pub strategy: Strategy,
    /// The tuned quantities' paths and their values before and after.
    pub changes: Vec<(String, f64, f64)>,
    /// The tuned scenario (the start itself when nothing better was found).
    pub tuned: Scenario,
    /// Score of the start: its worst case over the plants of the search.
    pub before: Score,
    /// Score of the result: its worst case over the plants of the search.
    pub after: Score,
    /// Score of the start on the nominal plant alone (`before` for a nominal search).
    pub before_nominal: Score,
    /// Score of the result on the nominal plant alone (`after` for a nominal search).
    pub after_nominal: Score,
    /// The plants each candidate was scored on: 1 for a nominal search, the uncertainty set's
    /// cases otherwise.
    pub cases: usize,
    /// For a co-design, the suppressor of the move found (`None` when the start was kept or
    /// without a co-design).
    pub suppressor: Option<Suppressor>,
    /// Simulations run.
    pub evaluations: usize,
    /// Restarts run, over all searches.
    pub restarts: usize,
    /// Restarts that found a lower cost than the search before them.
    pub restarts_improved: usize,
    /// Whether the search was cancelled.
    pub cancelled: bool,
    /// For a robust search, what its verification inside the whole set did and found (`None`
    /// for a nominal search). `after` is the result's worst case over the set's cases and the
    /// plants the verification added or found worst.
    pub verification: Option<Verification>,
}

/// How close a result comes to each constraint, as shares of its limit [-] (1 is on the limit).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SpecMargins {
    /// Motor overshoot over the specification.
    pub overshoot_of_spec: f64,
    /// Load ringing over its bound.
    pub ringing_of_bound: f64,
    /// Peak current over the current limit.
    pub peak_current_of_limit: f64,
    /// RMS current over its bound, when there is one.
    pub rms_current_of_bound: Option<f64>,
    /// Peak current over its bound, when there is one.
    pub peak_current_of_bound: Option<f64>,
}

impl AutoTuneResult {
    /// The tuned result's margins under `config` (the configuration it was searched with).
    #[must_use]
    pub fn margins(&self, config: &AutoTuneConfig) -> SpecMargins {
        let s = &self.after;
        SpecMargins {
            overshoot_of_spec: s.motor_overshoot_m / self.tuned.spec.overshoot_limit_m.max(1e-12),
            ringing_of_bound: s.load_ringing_m / config.ringing_bound(&self.tuned),
            peak_current_of_limit: s.peak_current_a / self.tuned.plant.current_limit_a,
            rms_current_of_bound: config
                .moves
                .as_ref()
                .and_then(|m| m.rms_current_bound_a)
                .map(|b| s.rms_current_a / b),
            peak_current_of_bound: config
                .peak_current_bound(&self.tuned)
                .map(|b| s.peak_current_a / b),
        }
    }

    /// How much shorter the objective is after than before, relative to before [-]; `None` when
    /// either does not settle.
    #[must_use]
    pub fn gain(&self, objective: Objective) -> Option<f64> {
        Some(1.0 - objective.of(&self.after)? / objective.of(&self.before)?)
    }
}

/// A constraint a search holds, read on a run as a share of its bound (1 on the bound).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Constraint {
    /// The motor's overshoot over the scenario's `spec.overshoot_limit_m`.
    MotorOvershoot,
    /// The load's ringing over the ringing bound.
    LoadRinging,
    /// A co-design's time at the current limit: 1 plus its excess over the time allowed, per
    /// that time (or per ten samples when none is allowed).
    TimeAtCurrentLimit,
    /// A co-design's RMS current over its bound.
    RmsCurrent,
    /// The peak current over its bound (the co-design's, or what the spec's headroom leaves).
    PeakCurrent,
}

impl Constraint {
    /// The constraints `config` holds `s` to, in this order.
    pub(super) fn of(config: &AutoTuneConfig, s: &Scenario) -> Vec<Self> {
        let mut c = vec![Self::MotorOvershoot, Self::LoadRinging];
        if let Some(moves) = &config.moves {
            c.push(Self::TimeAtCurrentLimit);
            if moves.rms_current_bound_a.is_some() {
                c.push(Self::RmsCurrent);
            }
        }
        if config.peak_current_bound(s).is_some() {
            c.push(Self::PeakCurrent);
        }
        c
    }

    /// Its name in tables: "motor overshoot", "load ringing", ….
    #[must_use]
    pub fn label(self) -> &'static str {
        match self {
            Self::MotorOvershoot => "motor overshoot",
            Self::LoadRinging => "load ringing",
            Self::TimeAtCurrentLimit => "time at the current limit",
            Self::RmsCurrent => "RMS current",
            Self::PeakCurrent => "peak current",
        }
    }

    /// Its share of its bound on the run `m` of `s` under `config` [-]: infinite for a run that
    /// could not be made, or whose ringing could not be read.
    pub(super) fn share(self, m: Option<&Metrics>, s: &Scenario, config: &AutoTuneConfig) -> f64 {
        let Some(m) = m else {
            return f64::INFINITY;
        };
        match self {
            Self::MotorOvershoot => m.motor_overshoot_m / s.spec.overshoot_limit_m.max(1e-9),
            Self::LoadRinging => {
                m.load_ringing_m.unwrap_or(f64::INFINITY) / config.ringing_bound(s).max(1e-12)
            }
            Self::TimeAtCurrentLimit => {
                let allowed = config
                    .moves
                    .as_ref()
                    .map_or(0.0, |mv| mv.max_time_at_current_limit_s);
                let scale = allowed.max(10.0 * s.simulation.sample_time_s);
                1.0 + (m.time_at_current_limit_s - allowed) / scale
            }
            Self::RmsCurrent => {
                let bound = config.moves.as_ref().and_then(|mv| mv.rms_current_bound_a);
                bound.map_or(0.0, |b| m.rms_current_a / b.max(1e-9))
            }
            Self::PeakCurrent => config
                .peak_current_bound(s)
                .map_or(0.0, |b| m.peak_current_a / b.max(1e-9)),
        }
    }

    /// The largest share of its bound a search accepts [-]: `1 − config.margin` for a bound on a
    /// size (overshoot, ringing, currents), 1 for the time at the current limit (its allowance
    /// is a time, already exact).
    pub(super) fn allowed_share(self, config: &AutoTuneConfig) -> f64 {
        match self {
            Self::TimeAtCurrentLimit => 1.0,
            _ => 1.0 - config.margin,
        }
    }
}

/// The worst plant found for one constraint.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct WorstPlant {
    /// The constraint.
    pub constraint: Constraint,
    /// Its largest share of its bound found (1 is on the bound; infinite for a run that could
    /// not be read) [-].
    pub share_of_bound: f64,
    /// Where: the plant's factors in the box.
    pub factors: Factors,
}

/// What the verification of a robust result did and found.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Verification {
    /// Plants the verification simulated the result on, over every round (beyond the search's
    /// own cases).
    pub plants_simulated: usize,
    /// Searches run again with the plants found added to their set (0: the first search held).
    pub rounds: usize,
    /// The plants added to the search's set, in the order found.
    pub added: Vec<Factors>,
    /// The worst plant found for each constraint the search holds, on the result.
    pub worst: Vec<WorstPlant>,
    /// The longest objective (ready or cycle time) found on the result and where; `None` when
    /// a plant found does not come into position \[s].
    pub worst_time_s: Option<(f64, Factors)>,
    /// Whether every plant found meets every constraint (its share of the bound at most 1) and
    /// comes into position.
    pub holds: bool,
}

/// The cost [`Score::cost`] in words, for the tables that show it (the formula is in the search's
/// scoring, beside which this stands).
pub const COST_EXPLAINED: &str = "The cost is what the search minimises, in seconds: the \
    end-effector ready time (or the cycle time when asked), in the worst case over the \
    uncertainty set unless the search is nominal (a run that does not settle or never comes into \
    position counts as the whole simulated time plus 1001 s, more than any settled run), plus \
    10 s per unit of relative excess over the overshoot limit, the ringing bound or the RMS- or \
    peak-current bound (+10 s for an overshoot 100 % over it) and per ten samples at the current \
    limit beyond the time allowed, plus a tie-break of at most a few milliseconds inside the \
    constraints.";
