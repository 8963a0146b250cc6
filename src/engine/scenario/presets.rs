//! The built-in presets: the files of `presets/`, compiled into the binary so that the program
//! needs no file to start.

use crate::engine::control::strategy::Strategy;
use crate::engine::error::ScenarioError;
use crate::engine::scenario::{CheckedScenario, Scenario};

/// Built-in presets as (key, RON text): one per strategy with the paper's tuning, then the
/// readings of the paper that work best, then an axis with a second mode (a 5 kg tool on a
/// 40 Hz spring behind the load).
pub const BUILTIN: &[(&str, &str)] = &[
    (
        "industrial",
        include_str!("../../../presets/industrial.ron"),
    ),
    ("pfc", include_str!("../../../presets/pfc.ron")),
    (
        "cascaded_pfc",
        include_str!("../../../presets/cascaded_pfc.ron"),
    ),
    (
        "composite_pfc",
        include_str!("../../../presets/composite_pfc.ron"),
    ),
    (
        "cascaded_pfc_following_speed_loop",
        include_str!("../../../presets/cascaded_pfc_following_speed_loop.ron"),
    ),
    (
        "gantry_two_modes",
        include_str!("../../../presets/gantry_two_modes.ron"),
    ),
];

/// The name of the scenario the workbench opens on, accepted wherever a preset's key is.
pub const DEFAULT: &str = "default";

/// The preset [`DEFAULT`] names: the cascaded-PFC preset with the paper's tuning.
pub const DEFAULT_PRESET: &str = "cascaded_pfc";

/// The built-in presets' keys, in [`BUILTIN`]'s order.
#[must_use]
pub fn keys() -> Vec<String> {
    BUILTIN.iter().map(|(k, _)| (*k).to_owned()).collect()
}

/// The names a preset is accepted by: [`DEFAULT`], then the keys.
#[must_use]
fn names() -> Vec<String> {
    std::iter::once(DEFAULT.to_owned()).chain(keys()).collect()
}

/// The built-in preset named `key` (e.g. `cascaded_pfc`, or [`DEFAULT`]).
///
/// # Errors
/// [`ScenarioError::UnknownPreset`] for an unknown key (listing the known ones), or the preset's
/// own error if it does not check (a build defect the tests catch).
pub fn builtin(key: &str) -> Result<CheckedScenario, ScenarioError> {
    let key = if key == DEFAULT { DEFAULT_PRESET } else { key };
    let (_, text) =
        BUILTIN
            .iter()
            .find(|(k, _)| *k == key)
            .ok_or_else(|| ScenarioError::UnknownPreset {
                name: key.to_owned(),
                known: names(),
            })?;
    Scenario::from_ron(text)
}

/// The preset of a strategy.
///
/// # Errors
/// As [`builtin`].
pub fn for_strategy(strategy: Strategy) -> Result<CheckedScenario, ScenarioError> {
    builtin(strategy.key())
}

/// The scenario the workbench opens on, [`DEFAULT`]: the cascaded-PFC preset.
#[must_use]
pub fn default_scenario() -> Scenario {
    builtin(DEFAULT).map_or_else(|_| Scenario::default(), |s| s.get().clone())
}

/// A built-in preset's key, or a path to a scenario file.
///
/// # Errors
/// [`ScenarioError::NotFound`] when no file and no preset has that name; otherwise as
/// [`builtin`] or [`Scenario::load`].
pub fn resolve(name_or_path: &str) -> Result<CheckedScenario, ScenarioError> {
    let path = std::path::Path::new(name_or_path);
    if path.exists() {
        Scenario::load(path)
    } else if names().iter().any(|k| k == name_or_path) {
        builtin(name_or_path)
    } else {
        Err(ScenarioError::NotFound {
            name: name_or_path.to_owned(),
            presets: names(),
        })
    }
}
