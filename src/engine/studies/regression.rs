//! Tuned sets as regression checks: [`verify_expected`] re-simulates a scenario and reports every
//! expected metric that left its band; [`bless_expected`] rewrites the expected values from a fresh
//! run; [`for_saving`] applies the choice a user makes for stale expectations before a file is
//! written.
//!
//! [`scenario_to_write`] and [`write_scenario`] are the one writer of a scenario that a command or
//! the window changed (a tuning, an identification, an override): its name says what changed, and
//! its expected metrics, when the changed scenario no longer meets them, are re-blessed from it (or
//! dropped, or kept as asked), so that what the workbench writes passes its own `check`.

use std::path::Path;

use crate::engine::error::ScenarioError;
use crate::engine::run::Metric;
use crate::engine::scenario::expected::{Expectations, Expected};
use crate::engine::scenario::simulate;
use crate::engine::scenario::{CheckedScenario, Scenario, write_atomically};

/// A metric that left its band.
#[derive(Clone, Debug, PartialEq)]
pub struct Deviation {
    /// The metric's key.
    pub key: String,
    /// What the run gave (`None`: no value, e.g. not settled).
    pub actual: Option<f64>,
    /// What was expected.
    pub expected: Expected,
}

impl std::fmt::Display for Deviation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let actual = self
            .actual
            .map_or_else(|| "no value".to_owned(), |v| format!("{v:.6e}"));
        write!(
            f,
            "{} = {actual}, expected {:.6e} ± {:.3e}",
            self.key, self.expected.value, self.expected.tolerance
        )
    }
}

/// Re-simulates `scenario` and returns the metrics that left their tolerance.
///
/// # Errors
/// A tuning that cannot be designed.
pub fn verify_expected(scenario: &CheckedScenario) -> Result<Vec<Deviation>, ScenarioError> {
    let metrics = simulate(scenario)?.metrics;
    Ok(scenario
        .get()
        .expected
        .iter()
        .filter_map(|(key, expected)| {
            let actual = Metric::from_key(key).and_then(|m| m.value(&metrics));
            let within = actual.is_some_and(|a| (a - expected.value).abs() <= expected.tolerance);
            (!within).then(|| Deviation {
                key: key.clone(),
                actual,
                expected: expected.clone(),
            })
        })
        .collect())
}

/// Expectations from a fresh run of `scenario`: the keys it already expects (or a default set
/// when it has none), each with its tolerance kept or a default of 1 % of the value plus
/// `floor` (1 µm, 1 ms or 1 mA by unit).
///
/// # Errors
/// A tuning that cannot be designed.
pub fn bless_expected(scenario: &CheckedScenario) -> Result<Expectations, ScenarioError> {
    let metrics = simulate(scenario)?.metrics;
    let current = &scenario.get().expected;
    let keys: Vec<String> = if current.is_empty() {
        [
            "cycle_time_s",
            "motor_overshoot_m",
            "static_error_m",
            "load_ringing_m",
            "load_peak_deflection_after_move_m",
            "end_effector_ready_time_s",
            "peak_current_a",
        ]
        .iter()
        .map(|k| (*k).to_owned())
        .collect()
    } else {
        current.keys().cloned().collect()
    };
    Ok(keys
        .into_iter()
        .filter_map(|key| {
            let value = Metric::from_key(&key)?.value(&metrics)?;
            let floor = if key.ends_with("_m") { 1e-6 } else { 1e-3 };
            let tolerance = current
                .get(&key)
                .map_or(0.01 * value.abs() + floor, |e| e.tolerance);
            Some((key, Expected { value, tolerance }))
        })
        .collect())
}

/// What becomes of expected metrics that a run no longer meets when a scenario is written.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StaleExpectations {
    /// Rewrite them from a fresh run ([`bless_expected`]): `check` passes on the file.
    Rebless,
    /// Remove them: `check` says the file has no expected metrics.
    Drop,
    /// Keep them as they are: `check` fails on the file.
    Keep,
}

/// The scenario to write, its expected metrics re-blessed, dropped or kept.
///
/// # Errors
/// As [`bless_expected`].
fn for_saving(
    scenario: &CheckedScenario,
    stale: StaleExpectations,
) -> Result<Scenario, ScenarioError> {
    let mut out = scenario.get().clone();
    match stale {
        StaleExpectations::Rebless => out.expected = bless_expected(scenario)?,
        StaleExpectations::Drop => out.expected.clear(),
        StaleExpectations::Keep => {}
    }
    Ok(out)
}

/// `name` saying that `change` was made to it: `"name (change)"`, once (a name that already ends
/// so is kept).
#[must_use]
fn named_for(name: &str, change: &str) -> String {
    let suffix = format!("({change})");
    if name.ends_with(&suffix) {
        name.to_owned()
    } else if name.is_empty() {
        suffix
    } else {
        format!("{name} {suffix}")
    }
}

/// The scenario to write after `change` (`None`: written as edited): named for the change, and,
/// when its run no longer meets its expected metrics, those settled as `stale` says. With
/// [`StaleExpectations::Rebless`] or [`StaleExpectations::Drop`] the result passes `check`.
///
/// # Errors
/// The scenario's check error, or a tuning that cannot be designed.
pub fn scenario_to_write(
    scenario: &Scenario,
    change: Option<&str>,
    stale: StaleExpectations,
) -> Result<Scenario, ScenarioError> {
    let mut out = scenario.clone();
    if let Some(change) = change {
        out.name = named_for(&out.name, change);
    }
    let checked = out.check()?;
    if checked.get().expected.is_empty() || verify_expected(&checked)?.is_empty() {
        return Ok(checked.get().clone());
    }
    for_saving(&checked, stale)
}

/// [`scenario_to_write`], written atomically to `path` (a failed write leaves the old file intact);
/// returns what was written.
///
/// # Errors
/// As [`scenario_to_write`]; [`ScenarioError::Io`] when the file cannot be written.
pub fn write_scenario(
    path: &Path,
    scenario: &Scenario,
    change: Option<&str>,
    stale: StaleExpectations,
) -> Result<Scenario, ScenarioError> {
    let out = scenario_to_write(scenario, change, stale)?;
    write_atomically(path, out.to_ron().as_bytes())?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_name_says_what_changed_once() {
        assert_eq!(named_for("axis", "auto-tuned"), "axis (auto-tuned)");
        assert_eq!(
            named_for("axis (auto-tuned)", "auto-tuned"),
            "axis (auto-tuned)",
            "not twice"
        );
        assert_eq!(
            named_for("axis (auto-tuned)", "rigid model identified"),
            "axis (auto-tuned) (rigid model identified)",
            "each change named"
        );
        assert_eq!(
            named_for("", "auto-tuned"),
            "(auto-tuned)",
            "an unnamed scenario"
        );
    }
}
