//! The worst case verified inside the whole uncertainty set, not only at its cases. A search
//! scores each candidate on the set's cases (the nominal plant, the box's corners, its seeded
//! samples); a tuning that meets every constraint there can still break one inside the box,
//! where a constraint is not monotonic in the factors (an input shaper's residual vibration in
//! the mode's frequency). After a search, the tuning found is run on a grid of the box and, from
//! the worst plants of each constraint, its share of the bound is maximised by a compass search
//! on the box's factors: the plants found beyond the search's margin go back into the search's
//! set and it is run again (the cutting-plane method of robust design; `mod.rs` repeats it).
//! What was verified (how many plants, the worst share of each constraint and where) is part of
//! the result. This file searches plants for one scenario; it tunes nothing.

use rayon::prelude::*;

use super::config::{AutoTuneConfig, Constraint, Verification, WorstPlant};
use super::problem::run_on;
use crate::engine::control::strategy::Strategy;
use crate::engine::run::Metrics;
use crate::engine::scenario::Scenario;
use crate::engine::scenario::uncertainty::{Factors, UncertaintyConfig};

/// Points of the grid on each open factor of the box (its ends and its middle) [-].
const GRID_POINTS: usize = 3;
/// Worst plants of each constraint a compass search starts from.
const STARTS: usize = 2;
/// The compass search's first step, as a share of each factor's range [-].
const FIRST_STEP: f64 = 0.25;
/// The compass search stops when its step falls below this share of each factor's range [-].
const LAST_STEP: f64 = 1.0 / 32.0;

impl Verification {
    /// What was verified and found, a line: whether the result holds on every plant found, the
    /// method ([`Self::method`]) and the worst share of each bound on a size and where.
    #[must_use]
    pub fn summary(&self) -> String {
        let worst: Vec<String> = self
            .worst
            .iter()
            .filter(|w| w.constraint != Constraint::TimeAtCurrentLimit)
            .map(|w| {
                format!(
                    "{} {:.1} % of its bound at {}",
                    w.constraint.label(),
                    100.0 * w.share_of_bound,
                    w.factors.describe()
                )
            })
            .collect();
        format!(
            "{}: {}; worst {}",
            if self.holds {
                "meets the constraints on every plant found"
            } else {
                "BREAKS a constraint on a plant found"
            },
            self.method(),
            worst.join(", ")
        )
    }

    /// The method in one sentence, for reports.
    #[must_use]
    pub fn method(&self) -> String {
        format!(
            "verified on {} plants inside the set (a {GRID_POINTS}-point grid on each factor, \
             then a compass search on the factors from the {STARTS} worst plants of each \
             constraint){}",
            self.plants_simulated,
            match self.rounds {
                0 => String::new(),
                1 => format!(
                    "; 1 search run again with {} plant{} found added",
                    self.added.len(),
                    if self.added.len() == 1 { "" } else { "s" }
                ),
                r => format!(
                    "; {r} searches run again with {} plants found added",
                    self.added.len()
                ),
            }
        )
    }
}

/// One plant of the box the result ran on: its factors and its run (`None`: it could not run).
#[derive(Clone, Debug)]
struct Visited {
    factors: Factors,
    metrics: Option<Metrics>,
}

/// What one verification round found on `tuned`.
pub(super) struct Round {
    /// The plants simulated.
    pub simulated: usize,
    /// The worst plant of each constraint.
    pub worst: Vec<WorstPlant>,
    /// The longest objective found and where (`None` when a plant does not come into position).
    pub worst_time_s: Option<(f64, Factors)>,
    /// The plants beyond the search's margin on some constraint (the worst of each such
    /// constraint, or not in position), to add to the search's set.
    pub beyond_margin: Vec<Factors>,
    /// Whether every plant found meets every constraint and comes into position.
    pub holds: bool,
}

/// Runs `tuned` (with `strategy`) on the plants of `set` around `tuned`'s plant: the grid, the
/// search's `cases`, then a compass search from the worst plants of each constraint `config`
/// holds and of the objective.
pub(super) fn verify(
    tuned: &Scenario,
    strategy: Strategy,
    config: &AutoTuneConfig,
    set: &UncertaintyConfig,
    cases: &[Factors],
) -> Round {
    let nominal = &tuned.plant;
    let run = |factors: Factors| Visited {
        factors,
        metrics: run_on(tuned, strategy, &set.plant_at(nominal, factors)),
    };
    let mut visited: Vec<Visited> = set
        .grid(GRID_POINTS)
        .into_iter()
        .chain(cases.iter().copied())
        .collect::<Vec<_>>()
        .into_par_iter()
        .map(run)
        .collect();
    let constraints = Constraint::of(config, tuned);
    let time = |m: Option<&Metrics>| -> f64 {
        m.and_then(|m| config.objective.of_metrics(m))
            .unwrap_or(f64::INFINITY)
    };
    // Each constraint's share of its bound, then the objective (`None`).
    let targets = constraints.iter().map(|&c| Some(c)).chain([None]);
    for target in targets {
        let value = |v: &Visited| match target {
            Some(c) => c.share(v.metrics.as_ref(), tuned, config),
            None => time(v.metrics.as_ref()),
        };
        let mut order: Vec<usize> = (0..visited.len()).collect();
        order.sort_by(|&a, &b| value(&visited[b]).total_cmp(&value(&visited[a])));
        let starts: Vec<Factors> = order
            .iter()
            .take(STARTS)
            .map(|&i| visited[i].factors)
            .collect();
        for start in starts {
            climb(set, start, &mut visited, &run, &value);
        }
    }
    let worst_of = |c: Constraint| {
        visited
            .iter()
            .map(|v| (c.share(v.metrics.as_ref(), tuned, config), v.factors))
            .max_by(|a, b| a.0.total_cmp(&b.0))
    };
    let worst: Vec<WorstPlant> = constraints
        .iter()
        .filter_map(|&c| {
            worst_of(c).map(|(share_of_bound, factors)| WorstPlant {
                constraint: c,
                share_of_bound,
                factors,
            })
        })
        .collect();
    let longest = visited
        .iter()
        .map(|v| (time(v.metrics.as_ref()), v.factors))
        .max_by(|a, b| a.0.total_cmp(&b.0));
    let worst_time_s = longest.filter(|(t, _)| t.is_finite());
    let mut beyond_margin: Vec<Factors> = worst
        .iter()
        .filter(|w| w.share_of_bound > w.constraint.allowed_share(config))
        .map(|w| w.factors)
        .collect();
    if worst_time_s.is_none()
        && let Some((_, factors)) = longest
    {
        beyond_margin.push(factors);
    }
    beyond_margin.dedup();
    Round {
        simulated: visited.len(),
        holds: worst_time_s.is_some() && worst.iter().all(|w| w.share_of_bound <= 1.0),
        worst,
        worst_time_s,
        beyond_margin,
    }
}

/// A compass search for the largest `value` from `start` inside the box of `set`: each open
/// factor stepped up and down by [`FIRST_STEP`] of its range (the neighbours run side by side),
/// moved to the best neighbour that raises the value, the step halved when none does, down to
/// [`LAST_STEP`]. Every plant run is added to `visited`.
fn climb(
    set: &UncertaintyConfig,
    start: Factors,
    visited: &mut Vec<Visited>,
    run: &(dyn Fn(Factors) -> Visited + Sync),
    value: &dyn Fn(&Visited) -> f64,
) {
    let Some(at) = visited.iter().position(|v| v.factors == start) else {
        return;
    };
    let mut best = (visited[at].factors, value(&visited[at]));
    if !best.1.is_finite() {
        // A plant that does not run or come into position is as bad as it gets.
        return;
    }
    let mut step = FIRST_STEP;
    while step >= LAST_STEP {
        let neighbours: Vec<Factors> = set
            .neighbours(best.0, step)
            .into_iter()
            .filter(|f| !visited.iter().any(|v| v.factors == *f))
            .collect();
        let runs: Vec<Visited> = neighbours.into_par_iter().map(run).collect();
        let better = runs
            .iter()
            .map(|v| (v.factors, value(v)))
            .filter(|(_, x)| *x > best.1)
            .max_by(|a, b| a.1.total_cmp(&b.1));
        visited.extend(runs);
        match better {
            Some(found) => {
                best = found;
                if !best.1.is_finite() {
                    return;
                }
            }
            None => step /= 2.0,
        }
    }
}
