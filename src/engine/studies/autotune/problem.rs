//! What the search varies and how it scores a candidate: the tuned quantities (the strategy's
//! gains or CLRTs, and for a co-design the move's speed and acceleration limits and its jerk time
//! or shaper frequency), each searched on its logarithm within its bounds, and the penalised cost
//! of a scenario over the plants of the search.

use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use rayon::prelude::*;

use super::config::{AutoTuneConfig, Constraint, Objective, Score};
use crate::engine::control::strategy::Strategy;
use crate::engine::model::plant::PlantConfig;
use crate::engine::run::Metrics;
use crate::engine::scenario::schema::{self, Entry, Field, Real};
use crate::engine::scenario::strategies::Knob;
use crate::engine::scenario::{Scenario, simulate_strategy};
use crate::engine::studies::suppression::Suppressor;

/// A searched quantity: its schema row and the range searched.
pub(super) struct Searched {
    pub row: Entry,
    pub min: f64,
    pub max: f64,
}

impl Searched {
    /// A knob of the strategy's descriptor at the sample time `te_s`.
    fn of(knob: &Knob, te_s: f64) -> Self {
        let (min, max) = knob.range(te_s);
        Self {
            row: knob.row,
            min,
            max,
        }
    }

    fn real(row: &'static Real<Scenario>, min: f64, max: f64) -> Self {
        Self {
            row: Entry::Scenario(Field::Real(row)),
            min,
            max,
        }
    }

    /// Its value in `scenario` (every searched row is a number).
    pub(super) fn value(&self, scenario: &Scenario) -> f64 {
        self.row.number(scenario).unwrap_or(f64::NAN)
    }
}

/// The strategy's tuned quantities (its descriptor's knobs), and the jerk time when `jerk`.
pub(super) fn tuning_knobs(strategy: Strategy, te: f64, jerk: bool) -> Vec<Searched> {
    let mut k: Vec<Searched> = strategy
        .descriptor()
        .knobs
        .iter()
        .map(|knob| Searched::of(knob, te))
        .collect();
    if jerk {
        k.push(jerk_time_knob());
    }
    k
}

fn jerk_time_knob() -> Searched {
    Searched::real(&schema::JERK_TIME_S, 1e-3, 1.0)
}

/// The move's quantities a co-design searches with `suppressor`: the speed limit up to
/// `max_velocity` [m/s], the acceleration limit up to `max_acceleration` [m/s²], and the jerk
/// time or the shaper's frequency (within half to twice `mode_hz`).
pub(super) fn move_knobs(
    suppressor: Suppressor,
    max_velocity: f64,
    max_acceleration: f64,
    mode_hz: f64,
) -> Vec<Searched> {
    let mut k = vec![
        Searched::real(
            &schema::MAX_VELOCITY_M_PER_S,
            (0.01 * max_velocity).max(1e-3),
            max_velocity,
        ),
        Searched::real(
            &schema::MAX_ACCELERATION_M_PER_S2,
            (0.01 * max_acceleration).max(1e-3),
            max_acceleration,
        ),
    ];
    match suppressor {
        Suppressor::None => {}
        Suppressor::JerkTime => k.push(jerk_time_knob()),
        Suppressor::Shaper(_) => k.push(Searched::real(
            &schema::SHAPER_FREQUENCY_HZ,
            (0.5 * mode_hz).max(0.1),
            (2.0 * mode_hz).min(1000.0),
        )),
    }
    k
}

/// One search: the scenario it starts from, what it varies, the plants it scores on.
pub(super) struct Problem<'a> {
    pub base: Scenario,
    pub strategy: Strategy,
    pub knobs: Vec<Searched>,
    pub plants: Vec<PlantConfig>,
    pub config: &'a AutoTuneConfig,
    /// Simulations run, shared by the searches that run side by side.
    pub evaluations: &'a AtomicUsize,
    pub progress: &'a (dyn Fn(usize) + Sync),
    pub cancel: &'a AtomicBool,
    /// The lowest cost evaluated so far and its log-parameters.
    pub best: Mutex<Option<(f64, Vec<f64>)>>,
}

impl Problem<'_> {
    /// The base scenario with the knobs at `logs` (clamped to their bounds).
    pub(super) fn scenario(&self, logs: &[f64]) -> Scenario {
        let mut s = self.base.clone();
        for (knob, log) in self.knobs.iter().zip(logs) {
            knob.row
                .set_number(&mut s, log.exp().clamp(knob.min, knob.max));
        }
        s
    }

    /// The knobs' values in `scenario`, as the search's log-parameters.
    pub(super) fn logs_of(&self, scenario: &Scenario) -> Vec<f64> {
        self.knobs
            .iter()
            .map(|k| k.value(scenario).clamp(k.min, k.max).ln())
            .collect()
    }

    /// The worst case of `s` over the search's plants, and its penalised cost.
    pub(super) fn score(&self, s: &Scenario) -> Score {
        let metrics: Vec<Option<Metrics>> = self
            .plants
            .par_iter()
            .map(|plant| run_on(s, self.strategy, plant))
            .collect();
        let done = self.evaluations.fetch_add(metrics.len(), Ordering::Relaxed) + metrics.len();
        (self.progress)(done);
        score_of(s, &metrics, self.config)
    }
}

/// The run of `s` with `strategy` on `plant`; `None` when it cannot be made.
pub(super) fn run_on(s: &Scenario, strategy: Strategy, plant: &PlantConfig) -> Option<Metrics> {
    let checked = s.with_plant(plant.clone()).check().ok()?;
    simulate_strategy(&checked, strategy)
        .ok()
        .map(|r| r.metrics)
}

/// What a run that does not settle (or never comes into position) adds to the cost \[s]: more
/// than the penalty of any finite violation a search meets in practice.
const UNSETTLED_PENALTY_S: f64 = 1000.0;

/// The worst case of `metrics` (one run per plant; `None` for a run that could not be made) and
/// the penalised cost of the scenario `s` under `config`.
fn score_of(s: &Scenario, metrics: &[Option<Metrics>], config: &AutoTuneConfig) -> Score {
    let worst = |f: fn(&Metrics) -> f64| {
        metrics
            .iter()
            .map(|m| m.as_ref().map_or(f64::INFINITY, f))
            .fold(0.0, f64::max)
    };
    let worst_time = |f: fn(&Metrics) -> Option<f64>| {
        metrics
            .iter()
            .map(|m| m.as_ref().and_then(f))
            .try_fold(0.0_f64, |acc, c| c.map(|c| acc.max(c)))
    };
    let overshoot = worst(|m| m.motor_overshoot_m);
    let ringing = worst(|m| m.load_ringing_m.unwrap_or(f64::INFINITY));
    let at_limit = worst(|m| m.time_at_current_limit_s);
    let rms = worst(|m| m.rms_current_a);
    let cycle = worst_time(|m| m.cycle_time_s);
    let ready = worst_time(|m| m.end_effector_ready_time_s);
    let horizon = metrics
        .iter()
        .flatten()
        .map(|m| m.trajectory_duration_s + s.simulation.settling_window_s)
        .fold(s.simulation.settling_window_s, f64::max);
    // Each constraint's worst share over its allowed share, beyond 1; +100 for a run that
    // could not be read.
    let mut penalty = 0.0;
    for c in Constraint::of(config, s) {
        let share = metrics
            .iter()
            .map(|m| c.share(m.as_ref(), s, config))
            .fold(0.0, f64::max);
        penalty += if share.is_finite() {
            (share / c.allowed_share(config) - 1.0).max(0.0)
        } else {
            100.0
        };
    }
    let spec = s.spec.overshoot_limit_m.max(1e-9);
    let bound = config.ringing_bound(s).max(1e-12);
    let penalty = 10.0 * penalty;
    let tie_break = if overshoot.is_finite() && ringing.is_finite() {
        1e-3 * (overshoot / spec + ringing / bound)
    } else {
        0.0
    };
    let objective = match config.objective {
        Objective::CycleTime => cycle,
        Objective::ReadyTime => ready,
    };
    Score {
        cycle_time_s: cycle,
        end_effector_ready_time_s: ready,
        motor_overshoot_m: overshoot,
        load_ringing_m: ringing,
        peak_current_a: worst(|m| m.peak_current_a),
        rms_current_a: rms,
        time_at_current_limit_s: at_limit,
        feasible: objective.is_some() && penalty == 0.0,
        // A run that never gets there costs more than any that does, whatever it violates:
        // the search never trades a settled start for a tuning that does not settle.
        cost: objective.unwrap_or(horizon + 1.0 + UNSETTLED_PENALTY_S) + penalty + tie_break,
    }
}
