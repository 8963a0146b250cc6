//! A scenario: everything one simulation needs, stored as RON.
//!
//! [`Scenario`] is the raw, editable, serialisable form (what the GUI edits and undoes, what the
//! files hold). [`CheckedScenario`] is the same after every value has been checked; the simulation
//! accepts only that, so it cannot meet a negative mass. Files are read with
//! `#[serde(deny_unknown_fields)]` and a format [`FORMAT_VERSION`], and written atomically.

use std::io::Write as _;
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::control::strategy::{ModelConfig, Strategy, TuningConfig};
use super::error::{ScenarioError, check_range};
use super::expect::{self, Expectations};
use super::plant::PlantConfig;
use super::trajectory::TrajectoryConfig;

/// The scenario format this build reads and writes.
pub const FORMAT_VERSION: u32 = 1;

/// Sampling and scoring settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimulationConfig {
    /// Control sample time `Te` [s]. Default 5e-4 (the paper's), range 1e-5 to 1e-2.
    pub sample_time_s: f64,
    /// Time simulated after the trajectory ends [s]. Default 1, range 0 to 60.
    pub settling_window_s: f64,
    /// Band around the target that ends the cycle [m]: the cycle time is when the motor enters it
    /// for good. Default 5e-4 (the paper's 0.5 mm), range 1e-7 to 1.
    pub position_tolerance_m: f64,
    /// Largest motor overshoot allowed [m]. Default 2e-4 (the paper's 0.2 mm), range 0 to 1.
    pub overshoot_spec_m: f64,
}

impl Default for SimulationConfig {
    fn default() -> Self {
        Self {
            sample_time_s: 5e-4,
            settling_window_s: 1.0,
            position_tolerance_m: 5e-4,
            overshoot_spec_m: 2e-4,
        }
    }
}

impl SimulationConfig {
    /// Checks every field.
    ///
    /// # Errors
    /// The first field out of range, with its path under `prefix`.
    pub fn validate(&self, prefix: &str) -> Result<(), ScenarioError> {
        let f = |name: &str| format!("{prefix}.{name}");
        check_range(&f("sample_time_s"), self.sample_time_s, 1e-5, 1e-2, "s")?;
        check_range(
            &f("settling_window_s"),
            self.settling_window_s,
            0.0,
            60.0,
            "s",
        )?;
        check_range(
            &f("position_tolerance_m"),
            self.position_tolerance_m,
            1e-7,
            1.0,
            "m",
        )?;
        check_range(&f("overshoot_spec_m"), self.overshoot_spec_m, 0.0, 1.0, "m")?;
        Ok(())
    }
}

/// Everything one simulation needs: the axis, the controllers' model, the move, the strategy and
/// every strategy's tuning, and the simulation settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Format version; must be [`FORMAT_VERSION`].
    pub version: u32,
    /// A name for menus and captions.
    #[serde(default)]
    pub name: String,
    /// The axis.
    #[serde(default)]
    pub plant: PlantConfig,
    /// The controllers' rigid model.
    #[serde(default)]
    pub model: ModelConfig,
    /// The move.
    #[serde(default)]
    pub trajectory: TrajectoryConfig,
    /// The strategy that runs by default.
    #[serde(default)]
    pub strategy: Strategy,
    /// Every strategy's tuning.
    #[serde(default)]
    pub tuning: TuningConfig,
    /// Sampling and scoring.
    #[serde(default)]
    pub simulation: SimulationConfig,
    /// Expected metrics with tolerances, for `pfc-workbench check` (none by default).
    #[serde(default, skip_serializing_if = "Expectations::is_empty")]
    pub expected: Expectations,
}

impl Default for Scenario {
    fn default() -> Self {
        Self {
            version: FORMAT_VERSION,
            name: "default".to_owned(),
            plant: PlantConfig::default(),
            model: ModelConfig::default(),
            trajectory: TrajectoryConfig::default(),
            strategy: Strategy::default(),
            tuning: TuningConfig::default(),
            simulation: SimulationConfig::default(),
            expected: Expectations::new(),
        }
    }
}

/// A scenario whose every value has been checked. Build it with [`Scenario::check`].
#[derive(Clone, Debug, PartialEq)]
pub struct CheckedScenario(Scenario);

impl CheckedScenario {
    /// The checked values.
    #[must_use]
    pub fn get(&self) -> &Scenario {
        &self.0
    }

    /// The same scenario with another strategy selected.
    #[must_use]
    pub fn with_strategy(&self, strategy: Strategy) -> Self {
        let mut s = self.0.clone();
        s.strategy = strategy;
        Self(s)
    }
}

impl Scenario {
    /// The jerk time over the load mode's period, `Tj / (2π/√(k/m2))` [-]: 1 (or a whole number)
    /// cancels the mode (eq. 3). Shown beside the jerk-time slider and by `simulate`.
    #[must_use]
    pub fn jerk_time_ratio(&self) -> f64 {
        self.trajectory.jerk_time_s / self.plant.figures().cancelling_jerk_time_s
    }

    /// Checks every value against its allowed range.
    ///
    /// # Errors
    /// The first value that is wrong, naming its field, the value and what is allowed.
    pub fn check(&self) -> Result<CheckedScenario, ScenarioError> {
        if self.version != FORMAT_VERSION {
            return Err(ScenarioError::Version {
                found: self.version,
                supported: FORMAT_VERSION,
            });
        }
        self.simulation.validate("simulation")?;
        self.plant.validate("plant")?;
        self.model.validate("model")?;
        self.trajectory.validate("trajectory")?;
        self.tuning
            .validate("tuning", self.simulation.sample_time_s)?;
        expect::validate(&self.expected)?;
        Ok(CheckedScenario(self.clone()))
    }

    /// Reads a scenario from RON text and checks it.
    ///
    /// # Errors
    /// [`ScenarioError::Parse`] with line and column for bad syntax, unknown fields or wrong
    /// types; the check's error for values out of range.
    pub fn from_ron(text: &str) -> Result<CheckedScenario, ScenarioError> {
        let scenario: Self = ron::from_str(text).map_err(|e| ScenarioError::Parse {
            message: e.to_string(),
        })?;
        scenario.check()
    }

    /// The scenario as pretty RON text.
    #[must_use]
    pub fn to_ron(&self) -> String {
        let config = ron::ser::PrettyConfig::new()
            .depth_limit(4)
            .struct_names(false);
        // Serialising plain data to a string cannot fail; an empty string would show it.
        ron::ser::to_string_pretty(self, config).unwrap_or_default()
    }

    /// Reads and checks a scenario file.
    ///
    /// # Errors
    /// [`ScenarioError::Io`] when the file cannot be read; otherwise as [`Scenario::from_ron`],
    /// with the file name in front of parse errors.
    pub fn load(path: &Path) -> Result<CheckedScenario, ScenarioError> {
        let text = std::fs::read_to_string(path).map_err(|e| ScenarioError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Self::from_ron(&text).map_err(|e| match e {
            ScenarioError::Parse { message } => ScenarioError::Parse {
                message: format!("{}:{message}", path.display()),
            },
            other => other,
        })
    }

    /// Writes the scenario to `path` atomically: a failed save leaves the old file intact.
    ///
    /// # Errors
    /// [`ScenarioError::Io`] when the file cannot be written.
    pub fn save(&self, path: &Path) -> Result<(), ScenarioError> {
        write_atomically(path, self.to_ron().as_bytes())
    }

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

/// Writes `bytes` to a temporary file beside `path`, syncs it and renames it over `path`.
///
/// # Errors
/// [`ScenarioError::Io`] naming `path`; the old file is then untouched.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), ScenarioError> {
    let io = |e: std::io::Error| ScenarioError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    };
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or_else(|| Path::new("."));
    let file_name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = dir.join(format!(".{file_name}.tmp-{}", std::process::id()));
    let result = (|| {
        let mut file = std::fs::File::create(&tmp)?;
        file.write_all(bytes)?;
        file.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        // Best effort: the temporary file is ours and useless now.
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(io)
}
