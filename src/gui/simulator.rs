//! The background simulation worker: checked scenarios in, engine results out, off the UI thread.
//!
//! The window sends the scenario whenever it changes; the worker always runs the newest request
//! (older ones still queued are dropped, and a run is dropped between two strategies when a
//! newer scenario arrives), calls [`simulate_strategy`] on every strategy, the
//! engine's [`scorecard`] of them and the loop analysis of each ([`LoopAnalyses`]: the verdict
//! beside the tuning sliders and the Stability tab both read it) and, when asked, the paper's
//! [`Comparison`], then wakes the UI. Until a result arrives the window keeps showing the
//! previous one. This module calls the engine; it computes nothing itself.

use std::sync::mpsc::{self, Receiver, RecvTimeoutError, Sender};
use std::sync::{Arc, Mutex, PoisonError};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use crate::engine::control::strategy::Strategy;
use crate::engine::error::ScenarioError;
use crate::engine::linear::{self, LoopAnalysis};
use crate::engine::run::SimResult;
use crate::engine::scenario::CheckedScenario;
use crate::engine::scenario::simulate_strategy;
use crate::engine::studies::{Comparison, ScoreRow, scorecard};

/// The runs of every strategy on one scenario, and the engine's scorecard of them.
#[derive(Debug)]
pub struct RunSet {
    /// The request this answers (increasing).
    pub id: u64,
    /// The scenario that was simulated.
    pub scenario: CheckedScenario,
    /// The runs that could be designed, in [`Strategy::ALL`] order.
    pub results: Vec<SimResult>,
    /// The strategies that could not run, and why.
    pub errors: Vec<(Strategy, ScenarioError)>,
    /// The engine's scorecard of `results` (percentages against the industrial run).
    pub scores: Vec<ScoreRow>,
    /// Wall time the engine took for the runs.
    pub elapsed: Duration,
    /// Each strategy's loop against the flexible plant: the verdict beside the tuning sliders
    /// and the Stability tab.
    pub stability: LoopAnalyses,
}

/// The engine's loop analysis ([`linear::analyse`]) of every strategy on one scenario.
#[derive(Debug)]
pub struct LoopAnalyses {
    /// Each strategy's analysis, or why it could not be made, in [`Strategy::ALL`] order.
    by_strategy: Vec<(Strategy, Result<LoopAnalysis, ScenarioError>)>,
    /// Wall time of the analyses.
    pub elapsed: Duration,
}

impl LoopAnalyses {
    /// Analyses every strategy of `scenario`.
    #[must_use]
    pub fn of_scenario(scenario: &CheckedScenario) -> Self {
        let start = Instant::now();
        let by_strategy = Strategy::ALL
            .iter()
            .map(|&s| (s, linear::analyse(scenario, s)))
            .collect();
        Self {
            by_strategy,
            elapsed: start.elapsed(),
        }
    }

    /// How many strategies were analysed.
    #[must_use]
    pub fn len(&self) -> usize {
        self.by_strategy.len()
    }

    /// The analysis of `strategy`, or why it could not be made.
    #[must_use]
    pub fn of(&self, strategy: Strategy) -> Option<&Result<LoopAnalysis, ScenarioError>> {
        self.by_strategy
            .iter()
            .find(|(s, _)| *s == strategy)
            .map(|(_, a)| a)
    }
}

impl RunSet {
    /// The result of `strategy`, if it ran without error.
    #[must_use]
    pub fn result(&self, strategy: Strategy) -> Option<&SimResult> {
        self.results.iter().find(|r| r.strategy == strategy)
    }

    /// The outcome of `strategy`, error included.
    #[must_use]
    pub fn outcome(&self, strategy: Strategy) -> Option<Result<&SimResult, &ScenarioError>> {
        self.result(strategy).map(Ok).or_else(|| {
            self.errors
                .iter()
                .find(|(s, _)| *s == strategy)
                .map(|(_, e)| Err(e))
        })
    }

    /// The scorecard row of `strategy`, if it ran.
    #[must_use]
    pub fn score(&self, strategy: Strategy) -> Option<&ScoreRow> {
        self.scores.iter().find(|r| r.strategy == strategy)
    }
}

/// The paper's tables for one scenario.
#[derive(Debug)]
pub(super) struct ComparisonSet {
    /// The request this answers.
    pub id: u64,
    /// The tables, or why they could not be computed.
    pub comparison: Result<Comparison, ScenarioError>,
    /// Wall time of the 16 runs.
    pub elapsed: Duration,
}

struct Request {
    id: u64,
    scenario: CheckedScenario,
    compare: bool,
}

enum Outcome {
    Runs(Box<RunSet>),
    Comparison(ComparisonSet),
}

type SharedContext = Arc<Mutex<Option<egui::Context>>>;

/// Handle on the worker thread. Dropping it stops the worker.
pub(super) struct Simulator {
    requests: Option<Sender<Request>>,
    outcomes: Receiver<Outcome>,
    ctx: SharedContext,
    worker: Option<JoinHandle<()>>,
    /// Outcomes computed on this thread when the worker is gone.
    inline: Vec<Outcome>,
    next_id: u64,
    runs_sent: u64,
    comparison_sent: u64,
    runs_received: u64,
    comparison_received: u64,
}

impl std::fmt::Debug for Simulator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Simulator")
            .field("runs_sent", &self.runs_sent)
            .field("runs_received", &self.runs_received)
            .finish()
    }
}

/// What arrived since the last poll.
#[derive(Debug, Default)]
pub(super) struct Arrivals {
    /// The newest runs, if any arrived.
    pub runs: Option<RunSet>,
    /// The newest tables, if any arrived.
    pub comparison: Option<ComparisonSet>,
}

impl Simulator {
    /// Starts the worker thread.
    #[must_use]
    pub(super) fn start() -> Self {
        let (request_tx, request_rx) = mpsc::channel::<Request>();
        let (outcome_tx, outcome_rx) = mpsc::channel::<Outcome>();
        let ctx: SharedContext = Arc::new(Mutex::new(None));
        let worker_ctx = Arc::clone(&ctx);
        let worker = std::thread::Builder::new()
            .name("pfc-simulation".to_owned())
            .spawn(move || worker_loop(&request_rx, &outcome_tx, &worker_ctx))
            .ok();
        Self {
            requests: Some(request_tx),
            outcomes: outcome_rx,
            ctx,
            worker,
            inline: Vec::new(),
            next_id: 0,
            runs_sent: 0,
            comparison_sent: 0,
            runs_received: 0,
            comparison_received: 0,
        }
    }

    /// Tells the worker which context to wake when a result is ready.
    pub(super) fn set_context(&self, ctx: &egui::Context) {
        let mut slot = self.ctx.lock().unwrap_or_else(PoisonError::into_inner);
        if slot.is_none() {
            *slot = Some(ctx.clone());
        }
    }

    /// Asks for every strategy's run of `scenario`, and the paper's tables too if `compare`.
    pub(super) fn request(&mut self, scenario: CheckedScenario, compare: bool) {
        self.next_id += 1;
        let id = self.next_id;
        self.runs_sent = id;
        if compare {
            self.comparison_sent = id;
        }
        let sent = self.requests.as_ref().is_some_and(|tx| {
            tx.send(Request {
                id,
                scenario: scenario.clone(),
                compare,
            })
            .is_ok()
        });
        if !sent {
            // No worker (it could not start or has died): run here so the window still works.
            let request = Request {
                id,
                scenario,
                compare,
            };
            if let Some(runs) = run_strategies(&request, || false) {
                self.inline.push(Outcome::Runs(Box::new(runs)));
            }
            if compare {
                self.inline
                    .push(Outcome::Comparison(run_comparison(&request)));
            }
        }
    }

    fn accept(&mut self, outcome: &Outcome) {
        match outcome {
            Outcome::Runs(r) => self.runs_received = self.runs_received.max(r.id),
            Outcome::Comparison(c) => self.comparison_received = self.comparison_received.max(c.id),
        }
    }

    /// Whether a requested run has not arrived yet.
    #[must_use]
    pub(super) fn runs_pending(&self) -> bool {
        self.runs_received < self.runs_sent
    }

    /// Whether requested tables have not arrived yet.
    #[must_use]
    pub(super) fn comparison_pending(&self) -> bool {
        self.comparison_received < self.comparison_sent
    }

    /// Takes what has arrived, without waiting; only the newest of each kind is kept.
    pub(super) fn poll(&mut self) -> Arrivals {
        let mut arrivals = Arrivals::default();
        let inline = std::mem::take(&mut self.inline);
        let received: Vec<Outcome> = inline.into_iter().chain(self.outcomes.try_iter()).collect();
        for outcome in received {
            self.accept(&outcome);
            keep_newest(&mut arrivals, outcome);
        }
        arrivals
    }

    /// Waits up to `timeout` until every request sent so far has been answered, and returns what
    /// arrived (for tests and headless use; the window itself never waits).
    pub(super) fn wait(&mut self, timeout: Duration) -> Arrivals {
        let deadline = Instant::now() + timeout;
        let mut arrivals = self.poll();
        while self.runs_pending() || self.comparison_pending() {
            let left = deadline.saturating_duration_since(Instant::now());
            match self.outcomes.recv_timeout(left) {
                Ok(outcome) => {
                    self.accept(&outcome);
                    keep_newest(&mut arrivals, outcome);
                }
                Err(RecvTimeoutError::Timeout | RecvTimeoutError::Disconnected) => break,
            }
        }
        arrivals
    }
}

impl Drop for Simulator {
    fn drop(&mut self) {
        // Closing the channel ends the worker's loop once its current run is done.
        self.requests = None;
        if let Some(worker) = self.worker.take() {
            let _ = worker.join();
        }
    }
}

fn keep_newest(arrivals: &mut Arrivals, outcome: Outcome) {
    match outcome {
        Outcome::Runs(r) => {
            if arrivals.runs.as_ref().is_none_or(|old| old.id < r.id) {
                arrivals.runs = Some(*r);
            }
        }
        Outcome::Comparison(c) => {
            if arrivals.comparison.as_ref().is_none_or(|old| old.id < c.id) {
                arrivals.comparison = Some(c);
            }
        }
    }
}

fn worker_loop(requests: &Receiver<Request>, outcomes: &Sender<Outcome>, ctx: &SharedContext) {
    let wake = || {
        if let Some(c) = ctx.lock().unwrap_or_else(PoisonError::into_inner).as_ref() {
            c.request_repaint();
        }
    };
    let mut queued: Option<Request> = None;
    loop {
        let Some(mut request) = queued.take().or_else(|| requests.recv().ok()) else {
            return;
        };
        request = newest(request, requests);
        // A newer scenario arriving between two strategies' runs supersedes these: they are
        // dropped and the newest runs at once (it inherits the wish for tables).
        let mut newer: Option<Request> = None;
        let superseded = || {
            if newer.is_none() {
                newer = requests.try_recv().ok();
            }
            newer.is_some()
        };
        let Some(runs) = run_strategies(&request, superseded) else {
            queued = newer.map(|n| Request {
                compare: n.compare || request.compare,
                ..n
            });
            continue;
        };
        if outcomes.send(Outcome::Runs(Box::new(runs))).is_err() {
            return;
        }
        wake();
        if !request.compare {
            continue;
        }
        // A newer scenario supersedes these tables; its request inherits the wish for tables,
        // so they are not lost while the engineer drags a slider.
        if let Ok(newer) = requests.try_recv() {
            queued = Some(Request {
                compare: true,
                ..newer
            });
            continue;
        }
        if outcomes
            .send(Outcome::Comparison(run_comparison(&request)))
            .is_err()
        {
            return;
        }
        wake();
    }
}

/// The newest of `request` and every request queued behind it.
fn newest(mut request: Request, requests: &Receiver<Request>) -> Request {
    for newer in requests.try_iter() {
        let compare = newer.compare || request.compare;
        request = Request { compare, ..newer };
    }
    request
}

/// Every strategy's run of the request's scenario and their loop analyses; `None` as soon as
/// `superseded` (asked before each strategy and before the analyses) says a newer scenario waits.
fn run_strategies(request: &Request, mut superseded: impl FnMut() -> bool) -> Option<RunSet> {
    let start = Instant::now();
    let mut results = Vec::with_capacity(Strategy::ALL.len());
    let mut errors = Vec::new();
    for &strategy in Strategy::ALL {
        if superseded() {
            return None;
        }
        match simulate_strategy(&request.scenario, strategy) {
            Ok(r) => results.push(r),
            Err(e) => errors.push((strategy, e)),
        }
    }
    let scores = scorecard(&results);
    let elapsed = start.elapsed();
    if superseded() {
        return None;
    }
    Some(RunSet {
        id: request.id,
        scenario: request.scenario.clone(),
        results,
        errors,
        scores,
        elapsed,
        stability: LoopAnalyses::of_scenario(&request.scenario),
    })
}

fn run_comparison(request: &Request) -> ComparisonSet {
    let start = Instant::now();
    let comparison = Comparison::run(&request.scenario);
    ComparisonSet {
        id: request.id,
        comparison,
        elapsed: start.elapsed(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::scenario::presets;

    fn request() -> Request {
        Request {
            id: 1,
            scenario: presets::builtin(presets::DEFAULT).expect("the default checks"),
            compare: false,
        }
    }

    #[test]
    fn a_run_superseded_between_two_strategies_is_dropped() {
        let mut asked = 0;
        let runs = run_strategies(&request(), || {
            asked += 1;
            asked > 1
        });
        assert!(
            runs.is_none(),
            "superseded after the first strategy: dropped"
        );
        assert_eq!(
            asked, 2,
            "asked before the second strategy, and not run further"
        );
    }

    #[test]
    fn a_run_not_superseded_holds_every_strategy_and_its_analyses() {
        let runs = run_strategies(&request(), || false).expect("not superseded");
        assert_eq!(
            runs.results.len(),
            Strategy::ALL.len(),
            "every strategy ran"
        );
        assert_eq!(
            runs.stability.len(),
            Strategy::ALL.len(),
            "and was analysed"
        );
    }

    #[test]
    fn the_worker_answers_the_newest_of_requests_sent_while_it_ran() {
        let (request_tx, request_rx) = mpsc::channel();
        let (outcome_tx, outcome_rx) = mpsc::channel();
        let scenario = request().scenario;
        for id in 1..=3 {
            request_tx
                .send(Request {
                    id,
                    scenario: scenario.clone(),
                    compare: false,
                })
                .expect("sent");
        }
        drop(request_tx);
        worker_loop(&request_rx, &outcome_tx, &Arc::new(Mutex::new(None)));
        let ids: Vec<u64> = outcome_rx
            .try_iter()
            .map(|o| match o {
                Outcome::Runs(r) => r.id,
                Outcome::Comparison(c) => c.id,
            })
            .collect();
        assert_eq!(ids, vec![3], "only the newest is answered");
    }
}
