//! `path=value` overrides of any scenario field, as `--set` and sweeps use them.

use super::Scenario;
use crate::engine::error::ScenarioError;

impl Scenario {
    /// Applies a `path=value` override such as `plant.m2_kg=32` or `strategy=CascadedPfc`.
    /// The value is read as JSON where it parses as such (numbers, `true`, `null`, arrays) and
    /// as a string otherwise. The result is not checked; call [`Scenario::check`].
    ///
    /// # Errors
    /// [`ScenarioError::Override`] when the path names no field or the value does not fit it.
    pub fn set(&mut self, assignment: &str) -> Result<(), ScenarioError> {
        let (path, value) = assignment
            .split_once('=')
            .ok_or_else(|| ScenarioError::Override {
                path: assignment.to_owned(),
                message: "expected path=value".to_owned(),
            })?;
        let err = |message: String| ScenarioError::Override {
            path: path.to_owned(),
            message,
        };
        let mut tree = serde_json::to_value(&*self).map_err(|e| err(e.to_string()))?;
        let mut node = &mut tree;
        for key in path.split('.') {
            node = node
                .get_mut(key)
                .ok_or_else(|| err(format!("no field `{key}` here")))?;
        }
        let parsed: serde_json::Value = serde_json::from_str(value)
            .unwrap_or_else(|_| serde_json::Value::String(value.to_owned()));
        // An Option field that is None is null; any JSON value may replace it.
        *node = match (&*node, parsed) {
            (serde_json::Value::String(_), serde_json::Value::Number(n)) => {
                serde_json::Value::String(n.to_string())
            }
            (_, parsed) => parsed,
        };
        *self = serde_json::from_value(tree)
            .map_err(|e| err(format!("value `{value}` does not fit: {e}")))?;
        Ok(())
    }
}
