//! Tuned sets as regression checks: expected metrics with tolerances, carried by a scenario.
//!
//! A scenario may list metrics it expects (by their JSON key, e.g. `cycle_time_s`) with an
//! absolute tolerance in the metric's unit. [`verify`] re-simulates and reports every metric that
//! left its band; [`bless`] rewrites the expected values from a fresh run.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::error::{ScenarioError, check_range};
use super::metrics::Metrics;
use super::scenario::CheckedScenario;
use super::sim::simulate;

/// One expected metric.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Expected {
    /// The expected value, in the metric's unit.
    pub value: f64,
    /// The allowed absolute deviation, in the metric's unit (≥ 0).
    pub tolerance: f64,
}

/// Expected metrics by their key.
pub type Expectations = BTreeMap<String, Expected>;

/// The metric keys that can be expected (the numeric ones of [`Metrics`]).
pub const METRIC_KEYS: [&str; 11] = [
    "trajectory_duration_s",
    "cycle_time_s",
    "motor_overshoot_m",
    "static_error_m",
    "max_tracking_error_m",
    "load_overshoot_m",
    "load_residual_vibration_m",
    "load_settling_time_s",
    "peak_current_a",
    "rms_current_a",
    "time_at_current_limit_s",
];

/// The value of a metric by key; `None` for an unknown key or a metric without a value
/// (a cycle that never settled).
#[must_use]
pub fn metric(metrics: &Metrics, key: &str) -> Option<f64> {
    serde_json::to_value(metrics).ok()?.get(key)?.as_f64()
}

/// Checks that every key is a metric and every tolerance is valid.
///
/// # Errors
/// The first unknown key or bad value, as `expected.KEY`.
pub fn validate(expectations: &Expectations) -> Result<(), ScenarioError> {
    for (key, e) in expectations {
        if !METRIC_KEYS.contains(&key.as_str()) {
            return Err(ScenarioError::OutOfRange {
                field: format!("expected.{key}"),
                value: key.clone(),
                allowed: format!("one of {}", METRIC_KEYS.join(", ")),
            });
        }
        check_range(&format!("expected.{key}.value"), e.value, -1e6, 1e6, "")?;
        check_range(
            &format!("expected.{key}.tolerance"),
            e.tolerance,
            0.0,
            1e6,
            "",
        )?;
    }
    Ok(())
}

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
pub fn verify(scenario: &CheckedScenario) -> Result<Vec<Deviation>, ScenarioError> {
    let metrics = simulate(scenario)?.metrics;
    Ok(scenario
        .get()
        .expected
        .iter()
        .filter_map(|(key, expected)| {
            let actual = metric(&metrics, key);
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
pub fn bless(scenario: &CheckedScenario) -> Result<Expectations, ScenarioError> {
    let metrics = simulate(scenario)?.metrics;
    let current = &scenario.get().expected;
    let keys: Vec<String> = if current.is_empty() {
        [
            "cycle_time_s",
            "motor_overshoot_m",
            "static_error_m",
            "load_residual_vibration_m",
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
            let value = metric(&metrics, &key)?;
            let floor = if key.ends_with("_m") { 1e-6 } else { 1e-3 };
            let tolerance = current
                .get(&key)
                .map_or(0.01 * value.abs() + floor, |e| e.tolerance);
            Some((key, Expected { value, tolerance }))
        })
        .collect())
}
