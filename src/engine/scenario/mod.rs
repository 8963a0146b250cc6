//! A scenario: everything one simulation needs, stored as RON.
//!
//! [`Scenario`] is the raw, editable, serialisable form (what the GUI edits and undoes, what the
//! files hold). [`CheckedScenario`] is the same after every value has been checked; the simulation
//! accepts only that, so it cannot meet a negative mass. Files are read with
//! `#[serde(deny_unknown_fields)]` and a format [`FORMAT_VERSION`], and written atomically
//! ([`mod@file`]); [`schema`] is the table of every field (unit, default, range, doc) that the check,
//! the overrides, the GUI's sliders and the manual read; [`overrides`] sets any field by its path;
//! [`filters`] keeps each strategy's drive filters under its key;
//! [`mod@simulate`] turns a checked scenario into the parts of a run and runs it.

use serde::{Deserialize, Serialize};

use crate::engine::control::strategy::{ModelConfig, Strategy, TuningConfig};
use crate::engine::error::ScenarioError;
use crate::engine::model::disturbance::DisturbanceConfig;
use crate::engine::model::plant::PlantConfig;
use crate::engine::model::trajectory::TrajectoryConfig;
use expected::Expectations;
use uncertainty::UncertaintyConfig;

pub mod caption;
pub mod expected;
pub mod file;
pub mod filters;
pub mod overrides;
pub mod presets;
pub mod schema;
pub mod simulate;
pub mod strategies;
pub mod uncertainty;

pub use file::write_atomically;
pub use simulate::{simulate, simulate_all, simulate_strategy};

/// The scenario format this build reads and writes.
pub const FORMAT_VERSION: u32 = 1;

/// Sampling settings. Allowed ranges: [`schema`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimulationConfig {
    /// Control sample time `Te` \[s]. Default 5e-4 (the paper's), range 1e-5 to 1e-2.
    pub sample_time_s: f64,
    /// Time simulated after the trajectory ends \[s]. Default 1, range 0 to 60.
    pub settling_window_s: f64,
    /// The former `simulation.position_tolerance_m` \[m], read from older files into
    /// [`SpecConfig::motor_window_m`] and never written.
    #[serde(skip_serializing, deserialize_with = "former_number")]
    pub position_tolerance_m: Option<f64>,
    /// The former `simulation.overshoot_spec_m` \[m], read from older files into
    /// [`SpecConfig::overshoot_limit_m`] and never written.
    #[serde(skip_serializing, deserialize_with = "former_number")]
    pub overshoot_spec_m: Option<f64>,
}

/// A number an older file wrote plainly, read as present.
fn former_number<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Option<f64>, D::Error> {
    f64::deserialize(d).map(Some)
}

impl Default for SimulationConfig {
    fn default() -> Self {
        Self {
            sample_time_s: 5e-4,
            settling_window_s: 1.0,
            position_tolerance_m: None,
            overshoot_spec_m: None,
        }
    }
}

/// What a move must meet, in one place: the limits every score is judged against, the windows
/// and the dwell that say when the axis is in position, and the auto-tuner's constraints.
/// Allowed ranges: [`schema`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SpecConfig {
    /// Largest motor overshoot allowed \[m]. Default 2e-4 (the paper's 0.2 mm), range 0 to 1.
    pub overshoot_limit_m: f64,
    /// Largest load ringing allowed after the move \[m]: the auto-tuner's bound. Default 2e-5
    /// (20 µm), range 0 to 1.
    pub ringing_bound_m: f64,
    /// The motor's in-position window, ± around the target \[m]: the cycle time is when the motor
    /// enters it for good, and the axis is in position only with the motor inside it. Default
    /// 5e-4 (the paper's 0.5 mm), range 1e-7 to 1.
    pub motor_window_m: f64,
    /// The end effector's (the load's) in-position window, ± around the target \[m]. Default 2e-4
    /// (0.2 mm: the tighter of the paper's two figures, its motor overshoot limit, since the end
    /// effector is what places the part), range 1e-7 to 1.
    pub load_window_m: f64,
    /// How long the motor and the load must both stay inside their windows, after the
    /// set-point generator has finished, before the axis is in position \[s]. Default 0.02
    /// (a drive's usual in-position time), range 0 to 10.
    pub dwell_s: f64,
    /// The share of the current limit kept free at the peak \[-]: a search keeps the peak
    /// current at most `(1 − headroom)·current_limit_a`. Default `None` (no headroom asked);
    /// switched on: 0.2, range 0 to 0.9.
    pub peak_current_headroom: Option<f64>,
}

impl Default for SpecConfig {
    fn default() -> Self {
        Self {
            overshoot_limit_m: 2e-4,
            ringing_bound_m: 2e-5,
            motor_window_m: 5e-4,
            load_window_m: 2e-4,
            dwell_s: 0.02,
            peak_current_headroom: None,
        }
    }
}

impl SpecConfig {
    /// The largest peak current the headroom allows at `current_limit_a` \[A], if any is asked.
    #[must_use]
    pub fn peak_current_bound_a(&self, current_limit_a: f64) -> Option<f64> {
        self.peak_current_headroom
            .map(|h| (1.0 - h) * current_limit_a)
    }
}

/// Everything one simulation needs: the axis, the controllers' model, the move, the strategy and
/// every strategy's tuning, and the simulation settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Format version; must be [`FORMAT_VERSION`], which a file without it is read as.
    #[serde(default = "format_version")]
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
    /// Sampling.
    #[serde(default)]
    pub simulation: SimulationConfig,
    /// What a move must meet.
    #[serde(default)]
    pub spec: SpecConfig,
    /// How far the real axis may differ from the plant: the set a recommendation holds over.
    #[serde(default)]
    pub uncertainty: UncertaintyConfig,
    /// What disturbs the run (nothing by default).
    #[serde(default)]
    pub disturbance: DisturbanceConfig,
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
            spec: SpecConfig::default(),
            uncertainty: UncertaintyConfig::default(),
            disturbance: DisturbanceConfig::default(),
            expected: Expectations::new(),
        }
    }
}

fn format_version() -> u32 {
    FORMAT_VERSION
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

    /// Moves the values of fields an older file named differently to their fields: the former
    /// `simulation.position_tolerance_m` to `spec.motor_window_m` and
    /// `simulation.overshoot_spec_m` to `spec.overshoot_limit_m`.
    ///
    /// # Errors
    /// [`ScenarioError::Inconsistent`] when a file gives a value under both names, differing.
    pub fn migrate(&mut self) -> Result<(), ScenarioError> {
        let defaults = SpecConfig::default();
        let moves = [
            (
                self.simulation.position_tolerance_m.take(),
                &mut self.spec.motor_window_m,
                defaults.motor_window_m,
                "simulation.position_tolerance_m",
                "spec.motor_window_m",
            ),
            (
                self.simulation.overshoot_spec_m.take(),
                &mut self.spec.overshoot_limit_m,
                defaults.overshoot_limit_m,
                "simulation.overshoot_spec_m",
                "spec.overshoot_limit_m",
            ),
        ];
        for (former, field, default, former_path, path) in moves {
            let Some(value) = former else {
                continue;
            };
            if *field != default && *field != value {
                return Err(ScenarioError::Inconsistent {
                    field: path.to_owned(),
                    message: format!(
                        "{former_path} = {value} is this field's former name, and they differ \
                         ({field}): give one of them"
                    ),
                });
            }
            *field = value;
        }
        Ok(())
    }

    /// The move as a check designs it: a shaper with `shaper_follows_load_mode` gets the plant's
    /// load mode ([`PlantConfig::design_mode`]), kept within the shaper fields' allowed ranges (a
    /// mode above 1 kHz or a damping ratio above 0.9 is designed for at that bound); otherwise
    /// the stored move.
    #[must_use]
    pub fn designed_trajectory(&self) -> TrajectoryConfig {
        let mut t = self.trajectory.clone();
        if t.shaper_follows_load_mode {
            let te = self.simulation.sample_time_s;
            let within = |row: &schema::Real<Scenario>, v: f64| {
                v.clamp(row.range.min.at(te), row.range.max.at(te))
            };
            let (hz, zeta) = self.plant.design_mode();
            t.shaper_frequency_hz = within(&schema::SHAPER_FREQUENCY_HZ, hz);
            t.shaper_damping_ratio = within(&schema::SHAPER_DAMPING_RATIO, zeta);
        }
        t
    }

    /// Designs what follows the plant for it ([`Self::designed_trajectory`]).
    fn follow_the_plant(&mut self) {
        self.trajectory = self.designed_trajectory();
    }

    /// The plants a recommendation for this scenario is judged on: its own alone when
    /// `nominal_only`, else its uncertainty set's cases (the nominal plant first).
    #[must_use]
    pub fn plants(&self, nominal_only: bool) -> Vec<PlantConfig> {
        if nominal_only {
            vec![self.plant.clone()]
        } else {
            self.uncertainty.plants(&self.plant)
        }
    }

    /// The scenario run on another `plant` with its designs kept: what follows the plant is
    /// designed for this scenario's plant first, then fixed, so that a study of mismatches (the
    /// uncertainty set, an envelope, a mode-frequency error) meets the designs the nominal axis
    /// has, as the controllers' model does.
    #[must_use]
    pub fn with_plant(&self, plant: PlantConfig) -> Self {
        let mut s = self.clone();
        s.follow_the_plant();
        s.trajectory.shaper_follows_load_mode = false;
        s.plant = plant;
        s
    }

    /// Checks every value against its allowed range, as the [`schema`] gives it, and that a run
    /// of the scenario has at most [`simulate::MAX_STREAMED_SAMPLES`] samples.
    ///
    /// # Errors
    /// The first value that is wrong, naming its field, the value and what is allowed; a run too
    /// long for any entry point ([`ScenarioError::RunTooLong`]).
    pub fn check(&self) -> Result<CheckedScenario, ScenarioError> {
        let mut scenario = self.clone();
        scenario.migrate()?;
        scenario.follow_the_plant();
        schema::check(&scenario)?;
        let checked = CheckedScenario(scenario);
        checked.run_length(&checked.trajectory(), simulate::MAX_STREAMED_SAMPLES)?;
        Ok(checked)
    }
}
