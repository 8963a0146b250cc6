//! `path=value` overrides of any scenario field, as `--set` and sweeps use them: the path is
//! looked up in the [`schema`], which also reads the value into the field's type.

use super::{Scenario, schema};
use crate::engine::error::ScenarioError;

/// Paths that older versions took, with the field each names now (files read the former
/// filters' keys too, `engine::scenario::filters`).
pub const FORMER_PATHS: &[(&str, &str)] = &[
    ("simulation.position_tolerance_m", "spec.motor_window_m"),
    ("simulation.overshoot_spec_m", "spec.overshoot_limit_m"),
    ("tuning.filters.cascaded", "tuning.filters.cascaded_pfc"),
    ("tuning.filters.composite", "tuning.filters.composite_pfc"),
];

impl Scenario {
    /// Applies a `path=value` override such as `plant.m2_kg=32` or `strategy=CascadedPfc`.
    /// Numbers, switches (`true`, `false`) and optional numbers (`null` or `None` for off) are
    /// read as such; other values as JSON, as RON (`Polynomial(2)`, `Samples([10, 30])`) or as a
    /// bare word (`BangBangJerk`). A path of [`FORMER_PATHS`] sets the field it names now. The
    /// result is not checked; call [`Scenario::check`].
    ///
    /// # Errors
    /// [`ScenarioError::UnknownField`] with the nearest known paths when the path is not in the
    /// schema; [`ScenarioError::Override`] when the value does not fit the field.
    pub fn set(&mut self, assignment: &str) -> Result<(), ScenarioError> {
        let (path, value) = assignment
            .split_once('=')
            .ok_or_else(|| ScenarioError::Override {
                path: assignment.to_owned(),
                message: "expected path=value".to_owned(),
            })?;
        let path = FORMER_PATHS
            .iter()
            .find(|(former, _)| *former == path)
            .map_or(path, |(_, now)| now);
        let entry = schema::find(path).ok_or_else(|| ScenarioError::UnknownField {
            path: path.to_owned(),
            nearest: schema::nearest(path),
        })?;
        entry
            .assign(self, value)
            .map_err(|message| ScenarioError::Override {
                path: path.to_owned(),
                message,
            })
    }
}
