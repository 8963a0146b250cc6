//! The arguments every scenario command shares: the scenario's name or file, its `--set`
//! overrides, and strategies named by key.

use clap::Args;

use super::help;
use crate::engine::control::strategy::Strategy;
use crate::engine::error::ScenarioError;
use crate::engine::scenario::{CheckedScenario, presets};

/// The scenario to start from and the overrides to apply to it.
#[derive(Debug, Args)]
pub struct ScenarioArgs {
    /// A scenario file (.ron) or a built-in preset (`--help` lists them).
    #[arg(help = help::scenario())]
    pub scenario: String,
    /// Override a field by its path, e.g. `--set plant.m2_kg=32` (repeatable).
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub overrides: Vec<String>,
}

impl ScenarioArgs {
    /// The scenario these arguments name, with their overrides applied and checked.
    ///
    /// # Errors
    /// As [`load_with_overrides`].
    pub fn load(&self) -> Result<CheckedScenario, ScenarioError> {
        load_with_overrides(&self.scenario, &self.overrides)
    }

    /// [`Self::load`] for a study, which runs the scenario's move as often as it has cases: a
    /// move longer than a study can run is refused before the study starts
    /// ([`CheckedScenario::study_run_length`]), with the message `simulate` gives for it.
    ///
    /// # Errors
    /// As [`Self::load`]; [`ScenarioError::RunTooLong`].
    pub fn load_for_study(&self) -> Result<CheckedScenario, ScenarioError> {
        let checked = self.load()?;
        checked.study_run_length()?;
        Ok(checked)
    }
}

/// Loads `name_or_path` and applies the overrides in order.
///
/// # Errors
/// The first load, override or check error.
pub fn load_with_overrides(
    name_or_path: &str,
    overrides: &[String],
) -> Result<CheckedScenario, ScenarioError> {
    let mut scenario = presets::resolve(name_or_path)?.get().clone();
    for assignment in overrides {
        scenario.set(assignment)?;
    }
    scenario.check()
}

/// A strategy by its key ([`Strategy::key`]); an unknown key is refused naming the known ones.
pub(super) fn parse_strategy(key: &str) -> Result<Strategy, String> {
    Strategy::from_key(key).ok_or_else(|| {
        let known: Vec<&str> = Strategy::ALL.iter().map(|s| s.key()).collect();
        format!("unknown strategy `{key}` (known: {})", known.join(", "))
    })
}

/// The strategies asked for, or every strategy when none were.
pub(super) fn or_all(strategies: &[Strategy]) -> Vec<Strategy> {
    if strategies.is_empty() {
        Strategy::ALL.to_vec()
    } else {
        strategies.to_vec()
    }
}
