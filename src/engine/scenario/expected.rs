//! Expected metrics with tolerances, carried by a scenario: the data of a regression check
//! (the check itself is [`crate::engine::studies::verify_expected`]).
//!
//! A scenario may list metrics it expects (by their JSON key, e.g. `cycle_time_s`) with an
//! absolute tolerance in the metric's unit.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::engine::error::{ScenarioError, check_range};
use crate::engine::run::{Metric, metric_keys};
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

/// Checks that every key is a metric and every tolerance is valid.
///
/// # Errors
/// The first unknown key or bad value, as `expected.KEY`.
pub fn validate(expectations: &Expectations) -> Result<(), ScenarioError> {
    for (key, e) in expectations {
        if Metric::from_key(key).is_none() {
            return Err(ScenarioError::OutOfRange {
                field: format!("expected.{key}"),
                value: key.clone(),
                allowed: format!("one of {}", metric_keys().join(", ")),
            });
        }
        let under = |err: ScenarioError| err.rename_field(|name| format!("expected.{key}.{name}"));
        check_range("value", e.value, -1e6, 1e6, "").map_err(under)?;
        check_range("tolerance", e.tolerance, 0.0, 1e6, "").map_err(under)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn refused_field(value: f64, tolerance: f64) -> Option<String> {
        let expectations =
            Expectations::from([("cycle_time_s".to_owned(), Expected { value, tolerance })]);
        match validate(&expectations) {
            Err(ScenarioError::OutOfRange { field, .. }) => Some(field),
            _ => None,
        }
    }

    #[test]
    fn a_bad_value_or_tolerance_is_refused_by_its_whole_path() {
        assert_eq!(refused_field(1.0, 0.01), None, "accepted");
        assert_eq!(
            refused_field(f64::NAN, 0.01).as_deref(),
            Some("expected.cycle_time_s.value"),
            "a value that is not a number"
        );
        assert_eq!(
            refused_field(1.0, -0.01).as_deref(),
            Some("expected.cycle_time_s.tolerance"),
            "a negative tolerance"
        );
    }
}
