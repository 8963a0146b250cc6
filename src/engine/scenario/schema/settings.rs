//! The schema's rows of the scenario's own fields (`version`, `name`, `strategy`), of its
//! sampling (`simulation`), of what a move must meet (`spec`) and of the plants it is judged on
//! (`uncertainty`). Rows only; the table that orders them is the [schema](super)'s.

use super::{Count, Optional};
use super::{Range, Real, Scenario, Slider, Value, names, no_check, parse_into, ron_text};
use crate::engine::control::strategy::Strategy;
use crate::engine::error::ScenarioError;
use crate::engine::scenario::FORMAT_VERSION;
/// `version`.
pub const VERSION: Value<Scenario> = Value {
    path: "version",
    unit: "-",
    doc: "format version; a file without it is read as version 1",
    allowed: || FORMAT_VERSION.to_string(),
    text: |s| s.version.to_string(),
    assign: |s, v| parse_into(&mut s.version, v),
    check: |s, _, _| {
        if s.version == FORMAT_VERSION {
            Ok(())
        } else {
            Err(ScenarioError::Version {
                found: s.version,
                supported: FORMAT_VERSION,
            })
        }
    },
};
/// `name`.
pub const NAME: Value<Scenario> = Value {
    path: "name",
    unit: "text",
    doc: "a name for menus and captions",
    allowed: || "any text".to_owned(),
    text: |s| ron_text(&s.name),
    assign: |s, v| parse_into(&mut s.name, v),
    check: no_check,
};
/// `strategy`.
pub const STRATEGY: Value<Scenario> = Value {
    path: "strategy",
    unit: "-",
    doc: "the strategy that runs by default, whose tuning the workbench edits",
    allowed: || names(Strategy::ALL),
    text: |s| ron_text(&s.strategy),
    assign: |s, v| parse_into(&mut s.strategy, v),
    check: no_check,
};

// ---------------------------------------------------------------------------------------------
// simulation

/// `simulation.sample_time_s`.
pub const SAMPLE_TIME_S: Real<Scenario> = Real {
    path: "simulation.sample_time_s",
    unit: "s",
    doc: "control sample time Te",
    range: Range::new(1e-5, 1e-2),
    slider: Slider::log(5e-5, 5e-3),
    get: |s| s.simulation.sample_time_s,
    get_mut: |s| &mut s.simulation.sample_time_s,
};
/// `simulation.settling_window_s`.
pub const SETTLING_WINDOW_S: Real<Scenario> = Real {
    path: "simulation.settling_window_s",
    unit: "s",
    doc: "time simulated after the move ends",
    range: Range::new(0.0, 60.0),
    slider: Slider::linear(0.0, 5.0),
    get: |s| s.simulation.settling_window_s,
    get_mut: |s| &mut s.simulation.settling_window_s,
};

// ---------------------------------------------------------------------------------------------
// spec

/// `spec.overshoot_limit_m`.
pub const OVERSHOOT_LIMIT_M: Real<Scenario> = Real {
    path: "spec.overshoot_limit_m",
    unit: "m",
    doc: "largest motor overshoot allowed (the paper's 0.2 mm; formerly simulation.overshoot_spec_m)",
    range: Range::new(0.0, 1.0),
    slider: Slider::linear(0.0, 2e-3),
    get: |s| s.spec.overshoot_limit_m,
    get_mut: |s| &mut s.spec.overshoot_limit_m,
};
/// `spec.ringing_bound_m`.
pub const RINGING_BOUND_M: Real<Scenario> = Real {
    path: "spec.ringing_bound_m",
    unit: "m",
    doc: "largest load ringing allowed after the move: the auto-tuner's bound (20 µm: the \
          paper's jerk move leaves 14 µm)",
    range: Range::new(0.0, 1.0),
    slider: Slider::log(1e-6, 1e-3),
    get: |s| s.spec.ringing_bound_m,
    get_mut: |s| &mut s.spec.ringing_bound_m,
};
/// `spec.motor_window_m`.
pub const MOTOR_WINDOW_M: Real<Scenario> = Real {
    path: "spec.motor_window_m",
    unit: "m",
    doc: "the motor's in-position window around the target, which also ends the cycle (the \
          paper's 0.5 mm; formerly simulation.position_tolerance_m)",
    range: Range::new(1e-7, 1.0),
    slider: Slider::log(1e-5, 1e-2),
    get: |s| s.spec.motor_window_m,
    get_mut: |s| &mut s.spec.motor_window_m,
};
/// `spec.load_window_m`.
pub const LOAD_WINDOW_M: Real<Scenario> = Real {
    path: "spec.load_window_m",
    unit: "m",
    doc: "the end effector's (load's) in-position window around the target (0.2 mm: the \
          tighter of the paper's figures, since the end effector places the part)",
    range: Range::new(1e-7, 1.0),
    slider: Slider::log(1e-5, 1e-2),
    get: |s| s.spec.load_window_m,
    get_mut: |s| &mut s.spec.load_window_m,
};
/// `spec.dwell_s`.
pub const DWELL_S: Real<Scenario> = Real {
    path: "spec.dwell_s",
    unit: "s",
    doc: "how long motor and load must both stay in their windows after the move has ended \
          before the axis is in position (a drive's in-position time)",
    range: Range::new(0.0, 10.0),
    slider: Slider::linear(0.0, 0.2),
    get: |s| s.spec.dwell_s,
    get_mut: |s| &mut s.spec.dwell_s,
};
/// `spec.peak_current_headroom`.
pub const PEAK_CURRENT_HEADROOM: Optional<Scenario> = Optional {
    path: "spec.peak_current_headroom",
    unit: "",
    doc: "share of the current limit a search keeps free at the peak: peak current at most \
          (1 − headroom)·current limit",
    off: "no headroom asked",
    when_on: 0.2,
    range: Range::new(0.0, 0.9),
    slider: Slider::linear(0.0, 0.9),
    get: |s| s.spec.peak_current_headroom,
    get_mut: |s| &mut s.spec.peak_current_headroom,
};

// ---------------------------------------------------------------------------------------------
// uncertainty

/// `uncertainty.stiffness_factor_min`.
pub const STIFFNESS_FACTOR_MIN: Real<Scenario> = Real {
    path: "uncertainty.stiffness_factor_min",
    unit: "",
    doc: "smallest stiffness of the uncertainty set, as a factor of plant.stiffness_n_per_m (belt tension, temperature)",
    range: Range::new(0.1, 1.0),
    slider: Slider::linear(0.5, 1.0),
    get: |s| s.uncertainty.stiffness_factor_min,
    get_mut: |s| &mut s.uncertainty.stiffness_factor_min,
};
/// `uncertainty.stiffness_factor_max`.
pub const STIFFNESS_FACTOR_MAX: Real<Scenario> = Real {
    path: "uncertainty.stiffness_factor_max",
    unit: "",
    doc: "largest stiffness factor of the uncertainty set",
    range: Range::new(1.0, 10.0),
    slider: Slider::linear(1.0, 2.0),
    get: |s| s.uncertainty.stiffness_factor_max,
    get_mut: |s| &mut s.uncertainty.stiffness_factor_max,
};
/// `uncertainty.load_mass_fraction_min`.
pub const LOAD_MASS_FRACTION_MIN: Real<Scenario> = Real {
    path: "uncertainty.load_mass_fraction_min",
    unit: "",
    doc: "lightest load of the uncertainty set, as a fraction of the load added to it (negative: lighter)",
    range: Range::new(-0.5, 0.0),
    slider: Slider::linear(-0.5, 0.0),
    get: |s| s.uncertainty.load_mass_fraction_min,
    get_mut: |s| &mut s.uncertainty.load_mass_fraction_min,
};
/// `uncertainty.load_mass_fraction_max`.
pub const LOAD_MASS_FRACTION_MAX: Real<Scenario> = Real {
    path: "uncertainty.load_mass_fraction_max",
    unit: "",
    doc: "heaviest load of the uncertainty set, as a fraction of the load added to it (the payload)",
    range: Range::new(0.0, 10.0),
    slider: Slider::linear(0.0, 1.0),
    get: |s| s.uncertainty.load_mass_fraction_max,
    get_mut: |s| &mut s.uncertainty.load_mass_fraction_max,
};
/// `uncertainty.damping_factor_min`.
pub const DAMPING_FACTOR_MIN: Real<Scenario> = Real {
    path: "uncertainty.damping_factor_min",
    unit: "",
    doc: "smallest load-mode damping ratio of the uncertainty set, as a factor of plant.damping_ratio",
    range: Range::new(0.0, 1.0),
    slider: Slider::linear(0.0, 1.0),
    get: |s| s.uncertainty.damping_factor_min,
    get_mut: |s| &mut s.uncertainty.damping_factor_min,
};
/// `uncertainty.damping_factor_max`.
pub const DAMPING_FACTOR_MAX: Real<Scenario> = Real {
    path: "uncertainty.damping_factor_max",
    unit: "",
    doc: "largest damping factor of the uncertainty set (the ratio kept within 2)",
    range: Range::new(1.0, 100.0),
    slider: Slider::linear(1.0, 10.0),
    get: |s| s.uncertainty.damping_factor_max,
    get_mut: |s| &mut s.uncertainty.damping_factor_max,
};
/// `uncertainty.samples`.
pub const UNCERTAINTY_SAMPLES: Count<Scenario> = Count {
    path: "uncertainty.samples",
    doc: "random cases drawn inside the uncertainty set besides the nominal plant and its corners",
    min: 0,
    max: 64,
    at_most_points: false,
    get: |s| s.uncertainty.samples,
    get_mut: |s| &mut s.uncertainty.samples,
};
/// `uncertainty.seed`.
pub const UNCERTAINTY_SEED: Count<Scenario> = Count {
    path: "uncertainty.seed",
    doc: "seed of the uncertainty set's random cases (ChaCha8): the same seed, the same cases",
    min: 0,
    max: u8::MAX,
    at_most_points: false,
    get: |s| s.uncertainty.seed,
    get_mut: |s| &mut s.uncertainty.seed,
};
