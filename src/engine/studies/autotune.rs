//! Auto-tuning: search a strategy's tuning (and optionally the jerk time) for the shortest cycle
//! time that meets the motor-overshoot specification and a load-ringing bound, on the nominal
//! plant or robustly over a set of plant mismatches.
//!
//! Method: Nelder-Mead (argmin) on the logarithms of the tuned quantities, with the constraints
//! as penalties. The cost is not smooth (the cycle time moves in whole samples), which rules out
//! gradient methods; with two or three parameters per strategy a simplex search converges in a
//! few hundred simulations, a fraction of a second each at most. The search is deterministic
//! (fixed initial simplex), starts from the scenario's tuning, and returns the start unchanged
//! when nothing better is found, so the result is never worse than where it started.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Mutex, PoisonError};

use argmin::core::{CostFunction, Error as ArgminError, Executor};

use argmin::solver::neldermead::NelderMead;
use rayon::prelude::*;
use serde::Serialize;

use super::envelope::{MismatchRanges, Sampling};
use crate::engine::control::strategy::Strategy;
use crate::engine::error::{ScenarioError, check_range};
use crate::engine::model::trajectory::Profile;
use crate::engine::run::metrics::Metrics;
use crate::engine::scenario::simulate_strategy;
use crate::engine::scenario::{CheckedScenario, Scenario};

/// What to tune and against what.
#[derive(Clone, Debug, PartialEq)]
pub struct AutoTuneConfig {
    /// Also tune the jerk time (the profile becomes bang-bang jerk).
    pub tune_jerk_time: bool,
    /// Largest load ringing allowed ([`Metrics::load_ringing_m`]) [m]. Default 1e-4 (0.1 mm).
    pub ringing_bound_m: f64,
    /// Tune for the worst case over these mismatches instead of the nominal plant.
    pub robust: Option<(MismatchRanges, Sampling)>,
    /// Most Nelder-Mead iterations. Default 120.
    pub max_iterations: u64,
}

impl Default for AutoTuneConfig {
    fn default() -> Self {
        Self {
            tune_jerk_time: false,
            ringing_bound_m: 1e-4,
            robust: None,
            max_iterations: 120,
        }
    }
}

impl AutoTuneConfig {
    /// Mismatched cases of a robust search unless asked otherwise. 16.
    pub const ROBUST_CASES: usize = 16;
    /// Seed of a robust search's random cases. 1.
    pub const ROBUST_SEED: u64 = 1;

    /// The mismatches of a robust search: `cases` random plants (seed [`Self::ROBUST_SEED`]) over
    /// the envelope's default ranges ([`MismatchRanges::default`]).
    #[must_use]
    pub fn robust_set(cases: usize) -> (MismatchRanges, Sampling) {
        (
            MismatchRanges::default(),
            Sampling::Random {
                cases,
                seed: Self::ROBUST_SEED,
            },
        )
    }
}

/// The score of one tuning.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Score {
    /// Cycle time (worst case when robust) [s]; `None` when a run does not settle.
    pub cycle_time_s: Option<f64>,
    /// Motor overshoot (worst case) [m].
    pub motor_overshoot_m: f64,
    /// Load ringing (worst case; infinite when a run is too short after the move to read it) [m].
    pub load_ringing_m: f64,
    /// Whether both constraints hold and every run settles.
    pub feasible: bool,
    /// The penalised cost the search minimises [s].
    pub cost: f64,
}

/// The outcome: the scenario before and after, with their scores.
#[derive(Clone, Debug)]
pub struct AutoTuneResult {
    /// The strategy tuned.
    pub strategy: Strategy,
    /// The tuned quantities' paths and their values before and after.
    pub changes: Vec<(&'static str, f64, f64)>,
    /// The tuned scenario (the start itself when nothing better was found).
    pub tuned: Scenario,
    /// Score of the start.
    pub before: Score,
    /// Score of the result.
    pub after: Score,
    /// Simulations run.
    pub evaluations: usize,
    /// Whether the search was cancelled.
    pub cancelled: bool,
}

/// A tuned quantity: its path, accessor and allowed range.
struct Knob {
    path: &'static str,
    field: fn(&mut Scenario) -> &mut f64,
    min: f64,
    max: f64,
}

fn knobs(strategy: Strategy, te: f64, jerk: bool) -> Vec<Knob> {
    let clrt = |path, field| Knob {
        path,
        field,
        min: 4.0 * te,
        max: 2.0,
    };
    let mut k = match strategy {
        Strategy::Industrial => vec![
            Knob {
                path: "tuning.industrial.kp_per_s",
                field: |s| &mut s.tuning.industrial.kp_per_s,
                min: 0.5,
                max: 500.0,
            },
            Knob {
                path: "tuning.industrial.kv_a_per_m_per_s",
                field: |s| &mut s.tuning.industrial.kv_a_per_m_per_s,
                min: 1.0,
                max: 5000.0,
            },
            Knob {
                path: "tuning.industrial.integral_time_s",
                field: |s| &mut s.tuning.industrial.integral_time_s,
                min: 1e-3,
                max: 1.0,
            },
        ],
        Strategy::Pfc => vec![clrt("tuning.pfc.clrt_s", |s| &mut s.tuning.pfc.clrt_s)],
        Strategy::CascadedPfc => vec![
            clrt("tuning.cascaded.position.clrt_s", |s| {
                &mut s.tuning.cascaded.position.clrt_s
            }),
            clrt("tuning.cascaded.speed.clrt_s", |s| {
                &mut s.tuning.cascaded.speed.clrt_s
            }),
        ],
        Strategy::CompositePfc => vec![
            Knob {
                path: "tuning.composite.kp_per_s",
                field: |s| &mut s.tuning.composite.kp_per_s,
                min: 0.5,
                max: 500.0,
            },
            clrt("tuning.composite.speed.clrt_s", |s| {
                &mut s.tuning.composite.speed.clrt_s
            }),
        ],
    };
    if jerk {
        k.push(Knob {
            path: "trajectory.jerk_time_s",
            field: |s| &mut s.trajectory.jerk_time_s,
            min: 1e-3,
            max: 1.0,
        });
    }
    k
}

struct Problem<'a> {
    base: Scenario,
    strategy: Strategy,
    knobs: Vec<Knob>,
    plants: Vec<crate::engine::model::plant::PlantConfig>,
    config: &'a AutoTuneConfig,
    evaluations: AtomicUsize,
    progress: &'a (dyn Fn(usize) + Sync),
    cancel: &'a AtomicBool,
    /// The lowest cost evaluated so far and its log-parameters, kept for a cancelled search.
    best: Mutex<Option<(f64, Vec<f64>)>>,
}

impl Problem<'_> {
    fn scenario(&self, logs: &[f64]) -> Scenario {
        let mut s = self.base.clone();
        for (knob, log) in self.knobs.iter().zip(logs) {
            *(knob.field)(&mut s) = log.exp().clamp(knob.min, knob.max);
        }
        s
    }

    fn score(&self, s: &Scenario) -> Score {
        let run = |plant: &crate::engine::model::plant::PlantConfig| -> Option<Metrics> {
            let mut s = s.clone();
            s.plant = plant.clone();
            let checked = s.check().ok()?;
            simulate_strategy(&checked, self.strategy)
                .ok()
                .map(|r| r.metrics)
        };
        let metrics: Vec<Option<Metrics>> = self.plants.par_iter().map(run).collect();
        let done = self.evaluations.fetch_add(metrics.len(), Ordering::Relaxed) + metrics.len();
        (self.progress)(done);
        let spec = s.simulation.overshoot_spec_m.max(1e-9);
        let bound = self.config.ringing_bound_m.max(1e-12);
        let worst = |f: fn(&Metrics) -> f64| {
            metrics
                .iter()
                .map(|m| m.as_ref().map_or(f64::INFINITY, f))
                .fold(0.0, f64::max)
        };
        let overshoot = worst(|m| m.motor_overshoot_m);
        let ringing = worst(|m| m.load_ringing_m.unwrap_or(f64::INFINITY));
        let cycle = metrics
            .iter()
            .map(|m| m.as_ref().and_then(|m| m.cycle_time_s))
            .try_fold(0.0_f64, |acc, c| c.map(|c| acc.max(c)));
        // An unsettled run costs the whole simulated time; violations cost 10 s per unit of excess.
        let horizon = metrics
            .iter()
            .flatten()
            .map(|m| m.trajectory_duration_s + s.simulation.settling_window_s)
            .fold(s.simulation.settling_window_s, f64::max);
        let excess = |v: f64, limit: f64| {
            if v.is_finite() {
                (v / limit - 1.0).max(0.0)
            } else {
                100.0
            }
        };
        let penalty = 10.0 * (excess(overshoot, spec) + excess(ringing, bound));
        // The cycle time moves in whole samples; a small smooth term keeps the simplex moving on
        // its plateaus (at most a few milliseconds' worth inside the constraints).
        let tie_break = if overshoot.is_finite() && ringing.is_finite() {
            1e-3 * (overshoot / spec + ringing / bound)
        } else {
            0.0
        };
        let cost = cycle.unwrap_or(horizon + 1.0) + penalty + tie_break;
        Score {
            cycle_time_s: cycle,
            motor_overshoot_m: overshoot,
            load_ringing_m: ringing,
            feasible: cycle.is_some() && penalty == 0.0,
            cost,
        }
    }
}

/// The cost [`Score::cost`] in words, for the tables that show it (the formula is in the search's
/// scoring, beside which this stands).
pub const COST_EXPLAINED: &str = "The cost is what the search minimises, in seconds: the cycle \
    time (the worst case when robust; a run that does not settle counts as the whole simulated \
    time plus 1 s), plus 10 s per unit of relative excess over the overshoot specification or the \
    ringing bound (+10 s for an overshoot 100 % over it), plus a tie-break of at most a few \
    milliseconds inside the constraints.";

/// The cost every vertex has once the search is cancelled [s].
const CANCELLED_COST: f64 = 1e30;

/// The problem as argmin sees it (by value, borrowing the problem).
struct Cost<'a, 'b>(&'a Problem<'b>);

impl CostFunction for Cost<'_, '_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, logs: &Self::Param) -> Result<f64, ArgminError> {
        // argmin does not stop on an error from the cost: a cancelled search sees a flat cost,
        // which ends the simplex at once (its spread is zero).
        if self.0.cancel.load(Ordering::Relaxed) {
            return Ok(CANCELLED_COST);
        }
        let cost = self.0.score(&self.0.scenario(logs)).cost;
        let mut best = self.0.best.lock().unwrap_or_else(PoisonError::into_inner);
        if best.as_ref().is_none_or(|(c, _)| cost < *c) {
            *best = Some((cost, logs.clone()));
        }
        Ok(cost)
    }
}

/// Tunes `strategy` on `scenario`; `progress` receives the number of simulations so far and
/// `cancel` stops the search, which then returns the best tuning evaluated before it (or the
/// start, when none was better), with `cancelled` set.
///
/// # Errors
/// A ringing bound out of range, or mismatch ranges out of bounds;
/// [`ScenarioError::Solver`] if the optimiser cannot start.
pub fn autotune(
    scenario: &CheckedScenario,
    strategy: Strategy,
    config: &AutoTuneConfig,
    progress: &(dyn Fn(usize) + Sync),
    cancel: &AtomicBool,
) -> Result<AutoTuneResult, ScenarioError> {
    check_range(
        "autotune.ringing_bound_m",
        config.ringing_bound_m,
        1e-9,
        1.0,
        "m",
    )?;
    let mut base = scenario.get().clone();
    base.strategy = strategy;
    if config.tune_jerk_time {
        base.trajectory.profile = Profile::BangBangJerk;
    }
    let plants = match &config.robust {
        None => vec![base.plant.clone()],
        Some((ranges, sampling)) => {
            ranges.validate()?;
            std::iter::once(base.plant.clone())
                .chain(ranges.plants(&base.plant, *sampling))
                .collect()
        }
    };
    let problem = Problem {
        knobs: knobs(
            strategy,
            base.simulation.sample_time_s,
            config.tune_jerk_time,
        ),
        base,
        strategy,
        plants,
        config,
        evaluations: AtomicUsize::new(0),
        progress,
        cancel,
        best: Mutex::new(None),
    };
    let start: Vec<f64> = problem
        .knobs
        .iter()
        .map(|k| {
            let mut s = problem.base.clone();
            (k.field)(&mut s).clamp(k.min, k.max).ln()
        })
        .collect();
    let before = problem.score(&problem.scenario(&start));
    // Initial simplex: the start and one vertex per parameter, 30 % larger.
    let mut simplex = vec![start.clone()];
    for i in 0..start.len() {
        let mut v = start.clone();
        v[i] += 0.3_f64.ln_1p();
        simplex.push(v);
    }
    let solver = NelderMead::new(simplex)
        .with_sd_tolerance(1e-7)
        .map_err(|e| ScenarioError::Solver {
            study: "autotune".to_owned(),
            message: e.to_string(),
        })?;
    let outcome = Executor::new(Cost(&problem), solver)
        .configure(|state| state.max_iters(config.max_iterations))
        .run();
    let cancelled = cancel.load(Ordering::Relaxed);
    let best = if cancelled {
        problem
            .best
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .take()
            .map(|(_, p)| p)
    } else {
        outcome.ok().and_then(|r| r.state.best_param)
    };
    let candidate = best.map(|p| (problem.score(&problem.scenario(&p)), p));
    let (after, tuned, logs) = match candidate {
        Some((score, p)) if score.cost < before.cost => (score, problem.scenario(&p), p),
        // Nothing better: the start itself, bit for bit.
        _ => (before.clone(), problem.base.clone(), start.clone()),
    };
    let changes = problem
        .knobs
        .iter()
        .zip(start.iter().zip(&logs))
        .map(|(k, (a, b))| {
            (
                k.path,
                a.exp().clamp(k.min, k.max),
                b.exp().clamp(k.min, k.max),
            )
        })
        .collect();
    Ok(AutoTuneResult {
        strategy,
        changes,
        tuned,
        before,
        after,
        evaluations: problem.evaluations.load(Ordering::Relaxed),
        cancelled,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::scenario::presets;

    fn tune(strategy: Strategy, config: &AutoTuneConfig) -> AutoTuneResult {
        let checked = presets::default_scenario().check().expect("checks");
        autotune(&checked, strategy, config, &|_| {}, &AtomicBool::new(false)).expect("tunes")
    }

    #[test]
    fn tuned_result_meets_its_constraints_and_is_no_worse_than_the_preset() {
        for strategy in [Strategy::CascadedPfc, Strategy::Pfc] {
            let r = tune(
                strategy,
                &AutoTuneConfig {
                    ringing_bound_m: 1.5e-4,
                    ..AutoTuneConfig::default()
                },
            );
            assert!(
                r.after.cost <= r.before.cost,
                "{strategy:?}: {} s vs {} s",
                r.after.cost,
                r.before.cost
            );
            if r.before.feasible {
                assert!(r.after.feasible, "{strategy:?}: stays feasible");
            }
            if r.after.feasible {
                assert!(
                    r.after.motor_overshoot_m <= 2e-4,
                    "{strategy:?}: overshoot {}",
                    r.after.motor_overshoot_m
                );
                assert!(r.after.load_ringing_m <= 1.5e-4, "{strategy:?}: ringing");
            }
            // The tuned scenario reproduces the score.
            let again = simulate_strategy(&r.tuned.check().expect("checks"), strategy)
                .expect("runs")
                .metrics;
            assert_eq!(
                again.cycle_time_s, r.after.cycle_time_s,
                "{strategy:?}: the result is the tuned scenario's"
            );
        }
    }

    #[test]
    fn cascaded_pfc_gets_faster_within_the_spec() {
        let r = tune(
            Strategy::CascadedPfc,
            &AutoTuneConfig {
                ringing_bound_m: 1.5e-4,
                ..AutoTuneConfig::default()
            },
        );
        assert!(r.after.feasible, "feasible: {:?}", r.after);
        let (before, after) = (
            r.before.cycle_time_s.expect("settles"),
            r.after.cycle_time_s.expect("settles"),
        );
        assert!(after < before, "faster: {after} s vs {before} s");
    }

    #[test]
    fn search_is_deterministic_and_an_early_cancel_returns_the_start() {
        let config = AutoTuneConfig {
            max_iterations: 15,
            ..AutoTuneConfig::default()
        };
        let a = tune(Strategy::Pfc, &config);
        let b = tune(Strategy::Pfc, &config);
        assert_eq!(a.changes, b.changes, "same search, same result");
        let checked = presets::default_scenario().check().expect("checks");
        let r = autotune(
            &checked,
            Strategy::Pfc,
            &config,
            &|_| {},
            &AtomicBool::new(true),
        )
        .expect("runs");
        assert!(
            r.cancelled && r.tuned.tuning == checked.get().tuning,
            "cancelled: the start comes back"
        );
    }

    /// Cancelled after some simulations, the search offers the best tuning it had seen: no worse
    /// than the start, and reproduced by its scenario.
    #[test]
    fn a_cancelled_search_keeps_the_best_so_far() {
        let checked = presets::default_scenario().check().expect("checks");
        let cancel = AtomicBool::new(false);
        let r = autotune(
            &checked,
            Strategy::CascadedPfc,
            &AutoTuneConfig::default(),
            &|evaluations| {
                if evaluations >= 12 {
                    cancel.store(true, Ordering::Relaxed);
                }
            },
            &cancel,
        )
        .expect("runs");
        assert!(r.cancelled, "cancelled");
        assert!(r.evaluations < 20, "stopped early: {}", r.evaluations);
        assert!(r.after.cost <= r.before.cost, "no worse than the start");
        assert!(
            r.after.cost < r.before.cost,
            "the default cascaded tuning improves within 12 runs: {} vs {}",
            r.after.cost,
            r.before.cost
        );
        let again = simulate_strategy(&r.tuned.check().expect("checks"), Strategy::CascadedPfc)
            .expect("runs")
            .metrics;
        assert_eq!(
            again.cycle_time_s, r.after.cycle_time_s,
            "the tuned scenario's score"
        );
    }
}
