//! Property tests over the whole scenario schema: every numeric field at its minimum, at its
//! maximum and at random values inside, with every strategy, profile and option (sample time,
//! coincidence points, base functions, set-point handling, integral gains, encoder, current-loop
//! lag, feed-forward switches). No run panics, yields NaN, leaves the current limit or overruns
//! its wall-time budget, and the stability view of each gives a verdict with finite margins.

use std::time::{Duration, Instant};

use pfc_workbench::engine::control::strategy::Strategy;
use pfc_workbench::engine::error::ScenarioError;
use pfc_workbench::engine::linear;
use pfc_workbench::engine::run::METRICS;
use pfc_workbench::engine::scenario::schema;
use pfc_workbench::engine::scenario::simulate::MAX_TRACED_SAMPLES;
use pfc_workbench::engine::scenario::{CheckedScenario, presets, simulate_strategy};
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;

#[path = "common/allowed.rs"]
mod allowed;

use allowed::{Pick, case, numeric_entries, place, scenario};

/// A scenario whose run is too long for traces is refused at once with the fields that set its
/// length; nothing runs.
fn too_long_is_refused(checked: &CheckedScenario, strategy: Strategy) -> Result<(), TestCaseError> {
    match simulate_strategy(checked, strategy) {
        Err(e @ ScenarioError::RunTooLong { .. }) => {
            prop_assert!(names_a_schema_path(&e.to_string()), "names the fields: {e}");
            Ok(())
        }
        other => Err(TestCaseError::fail(format!(
            "a run over {MAX_TRACED_SAMPLES} samples must be refused, got {:?}",
            other.map(|r| r.metrics)
        ))),
    }
}

/// The longest a run may take: 1 s of wall time; in the test build (lightly optimised, with debug
/// assertions, several times slower than the release build) 1 s per 50,000 samples, a margin for
/// a loaded machine that still catches a run stuck in a loop.
fn budget(samples: usize) -> Duration {
    let seconds = if cfg!(debug_assertions) {
        samples.div_ceil(50_000).max(1)
    } else {
        1
    };
    Duration::from_secs(u64::try_from(seconds).unwrap_or(u64::MAX))
}

fn names_a_schema_path(message: &str) -> bool {
    schema::entries()
        .iter()
        .any(|e| message.contains(&e.path()))
}

/// Runs `strategy` on `checked` and its stability view, and checks both.
fn run_is_sound(
    checked: &CheckedScenario,
    strategy: Strategy,
    samples: usize,
) -> Result<(), TestCaseError> {
    let start = Instant::now();
    let outcome = simulate_strategy(checked, strategy);
    let took = start.elapsed();
    prop_assert!(
        took <= budget(samples),
        "{strategy:?} took {took:?} for {samples} samples"
    );
    match outcome {
        Ok(r) => {
            let t = &r.traces;
            for trace in [
                &t.motor_pos_m,
                &t.motor_vel_m_s,
                &t.load_pos_m,
                &t.load_vel_m_s,
                &t.current_a,
                &t.ref_pos_m,
            ] {
                prop_assert!(
                    trace.iter().all(|v| v.is_finite()),
                    "non-finite trace value"
                );
            }
            let limit = checked.get().plant.current_limit_a;
            prop_assert!(
                t.current_a.iter().all(|i| i.abs() <= limit * (1.0 + 1e-12)),
                "current limit held"
            );
            let m = &r.metrics;
            for d in &METRICS {
                if let Some(v) = d.metric.value(m) {
                    prop_assert!(v.is_finite(), "non-finite {}", d.key);
                }
            }
            prop_assert!(
                m.cycle_time_s.is_none_or(f64::is_finite)
                    && m.load_settling_time_s.is_none_or(f64::is_finite),
                "settling times finite or not settled"
            );
            prop_assert!(
                m.diverged_at_s.is_none_or(|d| d.is_finite() && d >= 0.0),
                "a divergence is reported with its time"
            );
        }
        Err(e) => prop_assert!(
            names_a_schema_path(&e.to_string()),
            "a refused run names a field: {e}"
        ),
    }

    // The stability view of the same scenario: a verdict, finite margins, never a panic.
    match linear::analyse(checked, strategy) {
        Ok(a) => {
            prop_assert!(a.spectral_radius.is_finite(), "finite spectral radius");
            prop_assert_eq!(a.stable, a.spectral_radius < 1.0, "verdict from the poles");
            for g in &a.margins.gain_margins {
                prop_assert!(
                    g.margin_db.is_finite() && g.frequency_hz > 0.0,
                    "finite gain margin"
                );
            }
            for p in &a.margins.phase_margins {
                prop_assert!(
                    p.margin_deg.is_finite() && p.frequency_hz > 0.0,
                    "finite phase margin"
                );
            }
            prop_assert!(
                a.open_loop.iter().all(|b| b.frequency_hz.is_finite()),
                "finite grid"
            );
        }
        Err(e) => prop_assert!(
            names_a_schema_path(&e.to_string()),
            "a refused analysis names a field: {e}"
        ),
    }
    Ok(())
}

#[test]
fn every_numeric_field_at_its_minimum_and_maximum_runs_soundly() {
    for (i, entry) in numeric_entries().iter().enumerate() {
        for (j, pick) in [Pick::Min, Pick::Max].into_iter().enumerate() {
            let mut s = presets::default_scenario();
            place(entry, pick, &mut s);
            let checked = s
                .check()
                .unwrap_or_else(|e| panic!("{} at a limit is allowed: {e}", entry.path()));
            let samples = checked.samples(&checked.trajectory());
            let strategy = Strategy::ALL[(2 * i + j) % Strategy::ALL.len()];
            if samples > MAX_TRACED_SAMPLES {
                too_long_is_refused(&checked, strategy)
                    .unwrap_or_else(|e| panic!("{} at {pick:?}: {e}", entry.path()));
                continue;
            }
            run_is_sound(&checked, strategy, samples)
                .unwrap_or_else(|e| panic!("{} at {pick:?}, {strategy:?}: {e}", entry.path()));
        }
    }
}

#[test]
fn a_motor_creeping_at_the_friction_threshold_runs_within_its_budget() {
    let mut s = presets::for_strategy(Strategy::Industrial)
        .expect("the industrial preset")
        .get()
        .clone();
    s.simulation.settling_window_s = 2.0;
    let checked = s.check().expect("a valid scenario");
    let samples = checked.samples(&checked.trajectory());
    let start = Instant::now();
    let _ = simulate_strategy(&checked, Strategy::Industrial);
    let took = start.elapsed();
    assert!(
        took <= budget(samples),
        "{samples} samples took {took:?}: the integrator holds the motor at the friction threshold"
    );
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 64,
        // A failing case may be slow; shrinking stops after a minute.
        max_shrink_time: 60_000,
        ..ProptestConfig::default()
    })]

    #[test]
    fn any_allowed_scenario_runs_without_panic_nan_or_overrun(case in case()) {
        let checked = match scenario(&case).check() {
            Ok(checked) => checked,
            // A run too long for any entry point is refused when checked, naming its fields.
            Err(e @ ScenarioError::RunTooLong { .. }) => {
                prop_assert!(names_a_schema_path(&e.to_string()), "names the fields: {e}");
                return Ok(());
            }
            Err(e) => return Err(TestCaseError::fail(format!("values drawn inside the allowed ranges: {e}"))),
        };
        let samples = checked.samples(&checked.trajectory());
        if samples > MAX_TRACED_SAMPLES {
            too_long_is_refused(&checked, case.strategy)?;
        } else {
            run_is_sound(&checked, case.strategy, samples)?;
        }
    }
}
