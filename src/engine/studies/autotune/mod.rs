//! Auto-tuning: search a strategy's tuning (and optionally the jerk time) for the shortest
//! end-effector ready time (or the paper's cycle time) that meets the motor-overshoot limit and
//! the load-ringing bound, in the worst case over the scenario's uncertainty set (every plant of
//! [`crate::engine::scenario::uncertainty`], the spec met in each), or on the nominal plant alone
//! when asked; or, as a co-design ([`MoveSearch`]), the move too, within the current limit as
//! well.
//!
//! Method: Nelder-Mead (argmin) on the logarithms of the tuned quantities, with the constraints
//! as penalties, restarted from its best point (`search`). The cost is not smooth (the cycle
//! time moves in whole samples), which rules out gradient methods; with two to five parameters a
//! simplex search converges in tens to hundreds of simulations. The search is deterministic
//! (fixed initial simplices, seeded mismatches), starts from the scenario, and returns the start
//! unchanged when nothing better is found, so the result is never worse than where it started.
//!
//! A co-design searches, for each vibration suppressor it is given (the unshaped move, the jerk
//! time, each input shaper: a discrete choice), the move's speed and acceleration limits and the
//! jerk time or the shaper's frequency together with the strategy's tuning; the suppressors are
//! searched side by side (rayon) and the best feasible one wins. [`fastest_moves`] does it for
//! every strategy: the answer to "which strategy lets this axis run fastest".
//!
//! Its files, each using only those before it: `config` (what an auto-tune is asked and what it
//! answers), `problem` (what a search varies and how it scores a candidate), `search` (the simplex
//! search with restarts); this file plans the searches and runs them.

mod config;
mod problem;
mod rounds;
mod search;
mod verify;

use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use super::suppression::Suppressor;
use crate::engine::control::strategy::Strategy;
use crate::engine::error::{ScenarioError, check_range};
use crate::engine::model::trajectory::Profile;
use crate::engine::scenario::uncertainty::Factors;
use crate::engine::scenario::{CheckedScenario, Scenario};
pub use config::{
    AutoTuneConfig, AutoTuneResult, COST_EXPLAINED, Constraint, DEFAULT_MARGIN, MoveSearch,
    Objective, Score, SpecMargins, Verification, WorstPlant,
};
use problem::{Problem, Searched, move_knobs, tuning_knobs};
use rounds::Rounds;

/// One search of the co-design (or the only one): its base scenario and what it varies.
struct Plan {
    base: Scenario,
    knobs: Vec<Searched>,
    suppressor: Option<Suppressor>,
}

/// The searches `config` asks for from `base`.
fn plans(base: &Scenario, strategy: Strategy, config: &AutoTuneConfig) -> Vec<Plan> {
    let te = base.simulation.sample_time_s;
    let Some(moves) = &config.moves else {
        let mut base = base.clone();
        if config.tune_jerk_time {
            base.trajectory.profile = Profile::BangBangJerk;
        }
        return vec![Plan {
            base,
            knobs: tuning_knobs(strategy, te, config.tune_jerk_time),
            suppressor: None,
        }];
    };
    let mode_hz = base.plant.load_mode().0;
    moves
        .suppressors
        .iter()
        .map(|&suppressor| {
            let mut s = base.clone();
            s.trajectory = suppressor.applied_to(&base.trajectory);
            // The search sets the shaper's frequency: it no longer follows the plant.
            s.trajectory.shaper_follows_load_mode = false;
            let mut knobs = tuning_knobs(strategy, te, false);
            knobs.extend(move_knobs(
                suppressor,
                moves.max_velocity_m_per_s,
                moves.acceleration_bound(&base.plant),
                mode_hz,
            ));
            Plan {
                base: s,
                knobs,
                suppressor: Some(suppressor),
            }
        })
        .collect()
}

/// Checks the configuration's numbers.
fn validate(config: &AutoTuneConfig) -> Result<(), ScenarioError> {
    if let Some(bound) = config.ringing_bound_m {
        check_range("autotune.ringing_bound_m", bound, 1e-9, 1.0, "m")?;
    }
    if let Some(m) = &config.moves {
        check_range(
            "autotune.move.max_velocity_m_per_s",
            m.max_velocity_m_per_s,
            1e-3,
            100.0,
            "m/s",
        )?;
        if let Some(a) = m.max_acceleration_m_per_s2 {
            check_range(
                "autotune.move.max_acceleration_m_per_s2",
                a,
                1e-3,
                1000.0,
                "m/s²",
            )?;
        }
        check_range(
            "autotune.move.max_time_at_current_limit_s",
            m.max_time_at_current_limit_s,
            0.0,
            60.0,
            "s",
        )?;
        if let Some(rms) = m.rms_current_bound_a {
            check_range("autotune.move.rms_current_bound_a", rms, 1e-3, 1e5, "A")?;
        }
        if let Some(peak) = m.peak_current_bound_a {
            check_range("autotune.move.peak_current_bound_a", peak, 1e-3, 1e5, "A")?;
        }
        if m.suppressors.is_empty() {
            return Err(ScenarioError::Solver {
                study: "autotune".to_owned(),
                message: "a move search needs at least one suppressor to try".to_owned(),
            });
        }
    }
    Ok(())
}

/// Tunes `strategy` on `scenario`; `progress` receives the number of simulations so far and
/// `cancel` stops the search, which then returns the best tuning evaluated before it (or the
/// start, when none was better), with `cancelled` set.
///
/// A robust search (over an uncertainty set that is not a point) is verified inside the whole
/// set (`verify`): the plants found beyond the margin are added to the set and the search run
/// again from where it stood, up to three times (`rounds`); the result is scored on the set's
/// cases and the plants added.
///
/// # Errors
/// A bound out of range, a move search with no suppressor;
/// [`ScenarioError::Solver`] if the optimiser cannot start.
pub fn autotune(
    scenario: &CheckedScenario,
    strategy: Strategy,
    config: &AutoTuneConfig,
    progress: &(dyn Fn(usize) + Sync),
    cancel: &AtomicBool,
) -> Result<AutoTuneResult, ScenarioError> {
    validate(config)?;
    let mut start = scenario.get().clone();
    start.strategy = strategy;
    let plants = config.plants(&start);
    let cases = plants.len();
    let set = start.uncertainty.clone();
    let case_factors = if cases > 1 {
        set.factors()
    } else {
        vec![Factors::NOMINAL]
    };
    let evaluations = AtomicUsize::new(0);
    let problem = |plan: Plan| Problem {
        base: plan.base,
        strategy,
        knobs: plan.knobs,
        plants: plants.clone(),
        config,
        evaluations: &evaluations,
        progress,
        cancel,
        best: Mutex::new(None),
    };
    let plans = plans(&start, strategy, config);
    let suppressors: Vec<Option<Suppressor>> = plans.iter().map(|p| p.suppressor).collect();
    let mut problems: Vec<Problem<'_>> = plans.into_iter().map(problem).collect();
    let robust = (cases > 1).then_some((&set, &case_factors[..]));
    let Rounds {
        best,
        found,
        before,
        restarts,
        restarts_improved,
        verification,
    } = rounds::run(&mut problems, &start, robust, config)?;
    let scored = best.map(|i| {
        let tuned = problems[i].scenario(&found[i].logs);
        (problems[i].score(&tuned), tuned, suppressors[i])
    });
    let (after, tuned, suppressor) = match scored {
        Some(s) if s.0.cost < before.cost => s,
        // Nothing better (on the plants found too): the start itself, bit for bit.
        _ => (before.clone(), start.clone(), None),
    };
    let (before_nominal, after_nominal) = if cases > 1 {
        let nominal = Problem {
            base: start.clone(),
            strategy,
            knobs: Vec::new(),
            plants: vec![start.plant.clone()],
            config,
            evaluations: &evaluations,
            progress,
            cancel,
            best: Mutex::new(None),
        };
        (nominal.score(&start), nominal.score(&tuned))
    } else {
        (before.clone(), after.clone())
    };
    let knobs = best.map_or(&problems[0].knobs, |i| &problems[i].knobs);
    let changes = knobs
        .iter()
        .map(|k| (k.row.path(), k.value(&start), k.value(&tuned)))
        .collect();
    Ok(AutoTuneResult {
        strategy,
        changes,
        tuned,
        before,
        after,
        before_nominal,
        after_nominal,
        cases,
        suppressor,
        evaluations: evaluations.load(Ordering::Relaxed),
        restarts,
        restarts_improved,
        cancelled: cancel.load(Ordering::Relaxed),
        verification,
    })
}

/// The fastest move of each of `strategies` on `scenario`: a co-design per strategy (with
/// `config.moves`, or its default when `None`), one after the other, with the simulations of all
/// counted by `progress`.
///
/// # Errors
/// As [`autotune`].
pub fn fastest_moves(
    scenario: &CheckedScenario,
    strategies: &[Strategy],
    config: &AutoTuneConfig,
    progress: &(dyn Fn(usize) + Sync),
    cancel: &AtomicBool,
) -> Result<Vec<AutoTuneResult>, ScenarioError> {
    let config = AutoTuneConfig {
        moves: Some(config.moves.clone().unwrap_or_default()),
        ..config.clone()
    };
    let mut done = 0;
    strategies
        .iter()
        .map(|&strategy| {
            let before = done;
            let r = autotune(
                scenario,
                strategy,
                &config,
                &|n| progress(before + n),
                cancel,
            )?;
            done += r.evaluations;
            Ok(r)
        })
        .collect()
}

#[cfg(test)]
mod tests;
