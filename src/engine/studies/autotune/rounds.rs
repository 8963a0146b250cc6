//! The cutting-plane loop of a robust search: the searches run on the set's cases, their best
//! verified inside the whole set (`verify`), the plants found beyond the margin added to every
//! search's set and the searches run again from where they stood, until none is found or
//! [`MAX_ROUNDS`] have run. It stands on the search and the verification; `mod.rs` plans the
//! searches and reads the result.

use std::sync::PoisonError;
use std::sync::atomic::Ordering;

use rayon::prelude::*;

use super::config::{AutoTuneConfig, Score, Verification};
use super::problem::Problem;
use super::search::{self, Found};
use super::verify;
use crate::engine::error::ScenarioError;
use crate::engine::scenario::Scenario;
use crate::engine::scenario::uncertainty::{Factors, UncertaintyConfig};

/// Most searches run again with the plants a verification found beyond the margin.
pub(super) const MAX_ROUNDS: usize = 3;

/// What the rounds found.
pub(super) struct Rounds {
    /// The search whose best beats the start, if one does.
    pub best: Option<usize>,
    /// What each search found, in the last round.
    pub found: Vec<Found>,
    /// The start's score on the final set.
    pub before: Score,
    /// Restarts run over every round, and those that improved.
    pub restarts: usize,
    pub restarts_improved: usize,
    /// The verification, for a robust search.
    pub verification: Option<Verification>,
}

/// Runs `problems` from their bases, and for a `robust` search (the uncertainty set and its
/// cases' factors) verifies and repeats; `start` is the scenario the result must beat.
pub(super) fn run(
    problems: &mut [Problem<'_>],
    start: &Scenario,
    robust: Option<(&UncertaintyConfig, &[Factors])>,
    config: &AutoTuneConfig,
) -> Result<Rounds, ScenarioError> {
    let strategy = start.strategy;
    let mut plants = problems[0].plants.clone();
    let mut from: Vec<Vec<f64>> = problems.iter().map(|p| p.logs_of(&p.base)).collect();
    let (mut restarts, mut restarts_improved) = (0, 0);
    let mut verification: Option<Verification> = None;
    let (best, found, mut before) = loop {
        let found = problems
            .par_iter()
            .zip(&from)
            .map(|(p, logs)| {
                let cost = p.score(&p.scenario(logs)).cost;
                search::search(p, logs, cost, config.max_iterations, config.restarts)
            })
            .collect::<Result<Vec<_>, _>>()?;
        restarts += found.iter().map(|f| f.restarts).sum::<usize>();
        restarts_improved += found.iter().map(|f| f.restarts_improved).sum::<usize>();
        let before = problems[0].score(start);
        let best = found
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.cost.total_cmp(&b.1.cost))
            .map(|(i, _)| i)
            .filter(|&i| found[i].cost < before.cost);
        let cancelled = problems[0].cancel.load(Ordering::Relaxed);
        let Some((set, case_factors)) = robust.filter(|_| !cancelled) else {
            break (best, found, before);
        };
        let tuned = best.map_or_else(|| start.clone(), |i| problems[i].scenario(&found[i].logs));
        let round = verify::verify(&tuned, strategy, config, set, case_factors);
        let v = verification.get_or_insert_with(Verification::default);
        v.plants_simulated += round.simulated;
        v.worst = round.worst;
        v.worst_time_s = round.worst_time_s;
        v.holds = round.holds;
        let more: Vec<Factors> = round
            .beyond_margin
            .into_iter()
            .filter(|f| !v.added.contains(f))
            .collect();
        if more.is_empty() {
            break (best, found, before);
        }
        plants.extend(more.iter().map(|f| set.plant_at(&start.plant, *f)));
        v.added.extend(more);
        if v.rounds == MAX_ROUNDS {
            // The result is scored on the plants found too: its worst case says what they do.
            for p in problems.iter_mut() {
                p.plants.clone_from(&plants);
            }
            break (best, found, problems[0].score(start));
        }
        v.rounds += 1;
        from = found.iter().map(|f| f.logs.clone()).collect();
        for p in problems.iter_mut() {
            p.plants.clone_from(&plants);
            *p.best.get_mut().unwrap_or_else(PoisonError::into_inner) = None;
        }
    };
    // The result is scored on the worst plants found too (those within the margin were not
    // added to the search): its worst case is the worst found.
    if let (Some(v), Some((set, _))) = (&verification, robust) {
        let worst: Vec<Factors> = v
            .worst
            .iter()
            .map(|w| w.factors)
            .chain(v.worst_time_s.map(|(_, f)| f))
            .filter(|f| !v.added.contains(f))
            .collect();
        if !worst.is_empty() {
            plants.extend(worst.iter().map(|f| set.plant_at(&start.plant, *f)));
            for p in problems.iter_mut() {
                p.plants.clone_from(&plants);
            }
            before = problems[0].score(start);
        }
    }
    Ok(Rounds {
        best,
        found,
        before,
        restarts,
        restarts_improved,
        verification,
    })
}
