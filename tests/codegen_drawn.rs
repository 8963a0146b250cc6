//! Generated C proved against the engine on 200 allowed scenarios drawn from the schema
//! (deterministically, the same on every machine), each with a disturbance kind and an input
//! shaper in turn: every strategy's module replays the engine's currents and its planner the
//! engine's reference signals, and every fourth scenario's closes the loop to `simulate`'s run;
//! the draw covers encoders, current-loop lags, the current limit, integral action, polynomial
//! set-points, disturbances, shapers, noise and both profiles.

use pfc_workbench::engine::control::pfc::SetpointHandling;
use pfc_workbench::engine::control::strategy::Strategy;
use pfc_workbench::engine::model::disturbance::DisturbanceKind;
use pfc_workbench::engine::model::shaper::ShaperKind;
use pfc_workbench::engine::model::trajectory::Profile;
use pfc_workbench::engine::scenario::CheckedScenario;
use proptest::strategy::{Strategy as _, ValueTree as _};
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use rayon::prelude::*;

#[path = "common/allowed.rs"]
mod allowed;
#[path = "common/c_proof.rs"]
mod c_proof;
#[path = "common/strict_cc.rs"]
mod strict_cc;

use c_proof::{Compiled, Proof, all_modules, assert_proven, prove};

/// How many allowed scenarios the random proof runs.
const DRAWN_SCENARIOS: usize = 200;

/// The longest run of a drawn scenario it keeps: each sample of the closed loop is a round trip
/// to the driver (some 10 µs), so a 500,000-sample run would take seconds per strategy.
const MOST_SAMPLES: usize = 40_000;

/// Every this many drawn scenarios the C law closes the loop too (the others replay the
/// engine's inputs only): the round trips make the closed loop the test's cost.
const CLOSING_EVERY: usize = 4;

/// `count` allowed scenarios drawn from the schema (deterministically: the same on every
/// machine), each with a disturbance kind and an input shaper (or none) in turn, none longer
/// than [`MOST_SAMPLES`].
fn drawn(count: usize) -> Vec<(allowed::Case, CheckedScenario)> {
    let mut runner = TestRunner::new_with_rng(
        Config::default(),
        TestRng::deterministic_rng(RngAlgorithm::ChaCha),
    );
    let generator = allowed::case();
    let mut out = Vec::new();
    let mut draws = 0;
    while out.len() < count && draws < 50 * count {
        draws += 1;
        let case = generator.new_tree(&mut runner).expect("a case").current();
        let mut s = allowed::scenario(&case);
        s.disturbance.kind = DisturbanceKind::ALL[draws % DisturbanceKind::ALL.len()];
        // Each input shaper in turn, and none (the draw leaves the move unshaped).
        let shapers = ShaperKind::ALL.len() + 1;
        s.trajectory.shaper = ShaperKind::ALL
            .get((draws / DisturbanceKind::ALL.len()) % shapers)
            .copied();
        // Too long to keep traces: refused, nothing to generate code for.
        let Ok(checked) = s.check() else { continue };
        // A PFC whose base functions cannot be fitted at its points: refused when designed,
        // naming the field, so no law to generate (the property tests cover the refusal).
        if Strategy::ALL
            .iter()
            .any(|&strategy| checked.controller(strategy).is_err())
        {
            continue;
        }
        if checked.samples(&checked.trajectory()) <= MOST_SAMPLES {
            out.push((case, checked));
        }
    }
    out
}

/// What the drawn scenarios exercised, counted over the strategies run.
#[derive(Debug, Default)]
struct Coverage {
    runs: usize,
    closed_loops: usize,
    refused: usize,
    encoder: usize,
    current_loop_lag: usize,
    clipped: usize,
    integral: usize,
    polynomial: usize,
    disturbed: usize,
    shaped: usize,
    noise: usize,
    diverged: usize,
    profiles: [usize; 3],
}

impl Coverage {
    fn add(&mut self, checked: &CheckedScenario, proof: Option<&Proof>) {
        let Some(proof) = proof else {
            self.refused += 1;
            return;
        };
        let s = checked.get();
        let t = &s.tuning;
        let count = |flag: bool| usize::from(flag);
        self.runs += 1;
        self.closed_loops += count(proof.closed_loop.is_some());
        self.encoder += count(s.plant.encoder_resolution_m.is_some());
        self.current_loop_lag += count(s.plant.current_loop_bandwidth_hz.is_some());
        self.clipped += count(proof.run.metrics.time_at_current_limit_s > 0.0);
        self.integral += count(
            [
                t.pfc.integral_gain,
                t.cascaded.speed.integral_gain,
                t.cascaded.position.integral_gain,
                t.composite.speed.integral_gain,
            ]
            .iter()
            .any(|&g| g > 0.0),
        );
        self.polynomial += count(
            [
                t.pfc.setpoint,
                t.cascaded.speed.setpoint,
                t.cascaded.position.setpoint,
                t.composite.speed.setpoint,
            ]
            .iter()
            .any(|&h| h != SetpointHandling::Exact),
        );
        self.disturbed += count(s.disturbance.kind != DisturbanceKind::Off);
        self.shaped +=
            count(s.trajectory.shaper.is_some() && s.trajectory.profile != Profile::Step);
        self.noise += count(s.disturbance.encoder_noise_m.is_some());
        self.diverged += count(proof.run.metrics.diverged_at_s.is_some());
        if let Some(i) = Profile::ALL.iter().position(|&p| p == s.trajectory.profile) {
            self.profiles[i] += 1;
        }
    }
}

#[test]
fn two_hundred_allowed_scenarios_in_c_are_the_engines_runs() {
    let cases = drawn(DRAWN_SCENARIOS);
    assert_eq!(
        cases.len(),
        DRAWN_SCENARIOS,
        "enough allowed scenarios drawn"
    );
    let proven: Vec<(usize, Strategy, Option<Proof>)> = cases
        .par_iter()
        .enumerate()
        .flat_map_iter(|(i, (_, checked))| {
            let compiled = Compiled::new(checked, &all_modules());
            Strategy::ALL
                .iter()
                .map(|&strategy| {
                    let closing = i % CLOSING_EVERY == 0;
                    (i, strategy, prove(&compiled, checked, strategy, closing))
                })
                .collect::<Vec<_>>()
        })
        .collect();
    let mut coverage = Coverage::default();
    for (i, strategy, proof) in &proven {
        let (case, checked) = &cases[*i];
        coverage.add(checked, proof.as_ref());
        if let Some(proof) = proof {
            assert_proven(
                proof,
                &format!("drawn scenario {i}, {strategy:?}: {case:?}"),
            );
        }
    }
    eprintln!("{coverage:?}");
    let c = &coverage;
    for (what, n) in [
        ("runs", c.runs),
        ("closing the loop", c.closed_loops),
        ("with an encoder", c.encoder),
        ("with a current-loop lag", c.current_loop_lag),
        ("at the current limit", c.clipped),
        ("with integral action", c.integral),
        ("with polynomial set-points", c.polynomial),
        ("disturbed", c.disturbed),
        ("with an input shaper", c.shaped),
        ("with encoder noise", c.noise),
        ("bang-bang acceleration", c.profiles[0]),
        ("bang-bang jerk", c.profiles[1]),
    ] {
        assert!(n >= 20, "{n} runs {what}: the draw covers too little");
    }
}
