//! The schema's rows of the axis (`plant`: the two masses, the chain behind the load, the
//! drive's limits and sensors, which mass is the end effector) and of the controllers' rigid model
//! of it (`model`). Rows only; the table that orders them is the [schema](super)'s.

use super::{Flag, Optional, Range, Real, Scenario, Slider, Value, parse_into, ron_text};
use crate::engine::error::check_count;
use crate::engine::model::plant::{ChainMass, MAX_CHAIN, MAX_MASSES};
/// `plant.m1_kg`.
pub const M1_KG: Real<Scenario> = Real {
    path: "plant.m1_kg",
    unit: "kg",
    doc: "motor-side mass m1: carriage plus reflected rotor inertia",
    range: Range::new(0.1, 1e4),
    slider: Slider::log(0.5, 500.0),
    get: |s| s.plant.m1_kg,
    get_mut: |s| &mut s.plant.m1_kg,
};
/// `plant.m2_kg`.
pub const M2_KG: Real<Scenario> = Real {
    path: "plant.m2_kg",
    unit: "kg",
    doc: "load mass m2",
    range: Range::new(0.1, 1e4),
    slider: Slider::log(0.5, 500.0),
    get: |s| s.plant.m2_kg,
    get_mut: |s| &mut s.plant.m2_kg,
};
/// `plant.extra_load_on`.
pub const EXTRA_LOAD_ON: Flag<Scenario> = Flag {
    path: "plant.extra_load_on",
    doc: "whether the extra load rides on m2 (in the plant only: a model mismatch)",
    get: |s| s.plant.extra_load_on,
    get_mut: |s| &mut s.plant.extra_load_on,
};
/// `plant.extra_load_kg`.
pub const EXTRA_LOAD_KG: Real<Scenario> = Real {
    path: "plant.extra_load_kg",
    unit: "kg",
    doc: "the extra load, added to m2 when it is on (the paper's robustness test)",
    range: Range::new(0.0, 1e4),
    slider: Slider::linear(0.0, 100.0),
    get: |s| s.plant.extra_load_kg,
    get_mut: |s| &mut s.plant.extra_load_kg,
};
/// `plant.stiffness_n_per_m`.
pub const STIFFNESS_N_PER_M: Real<Scenario> = Real {
    path: "plant.stiffness_n_per_m",
    unit: "N/m",
    doc: "spring stiffness k between motor and load",
    range: Range::new(1.0, 1e9),
    slider: Slider::log(1e3, 1e7),
    get: |s| s.plant.stiffness_n_per_m,
    get_mut: |s| &mut s.plant.stiffness_n_per_m,
};
/// `plant.damping_ratio`.
pub const DAMPING_RATIO: Real<Scenario> = Real {
    path: "plant.damping_ratio",
    unit: "",
    doc: "damping ratio ζ of the load mode; the damper is c = 2ζ·√(k·m2) with the unloaded m2",
    range: Range::new(0.0, 2.0),
    slider: Slider::linear(0.0, 0.5),
    get: |s| s.plant.damping_ratio,
    get_mut: |s| &mut s.plant.damping_ratio,
};
/// `plant.viscous_friction_n_s_per_m`.
pub const VISCOUS_FRICTION_N_S_PER_M: Real<Scenario> = Real {
    path: "plant.viscous_friction_n_s_per_m",
    unit: "N·s/m",
    doc: "viscous friction fv on the motor side",
    range: Range::new(0.0, 1e5),
    slider: Slider::linear(0.0, 500.0),
    get: |s| s.plant.viscous_friction_n_s_per_m,
    get_mut: |s| &mut s.plant.viscous_friction_n_s_per_m,
};
/// `plant.dry_friction_n`.
pub const DRY_FRICTION_N: Real<Scenario> = Real {
    path: "plant.dry_friction_n",
    unit: "N",
    doc: "Coulomb (dry) friction fc on the motor side",
    range: Range::new(0.0, 1e5),
    slider: Slider::linear(0.0, 100.0),
    get: |s| s.plant.dry_friction_n,
    get_mut: |s| &mut s.plant.dry_friction_n,
};
/// `plant.force_constant_n_per_a`.
pub const FORCE_CONSTANT_N_PER_A: Real<Scenario> = Real {
    path: "plant.force_constant_n_per_a",
    unit: "N/A",
    doc: "motor force constant kf: force = kf·current",
    range: Range::new(0.01, 1e4),
    slider: Slider::log(1.0, 200.0),
    get: |s| s.plant.force_constant_n_per_a,
    get_mut: |s| &mut s.plant.force_constant_n_per_a,
};
/// `plant.current_limit_a`.
pub const CURRENT_LIMIT_A: Real<Scenario> = Real {
    path: "plant.current_limit_a",
    unit: "A",
    doc: "largest current the drive delivers; the drive clips commands beyond it",
    range: Range::new(0.01, 1e5),
    slider: Slider::log(1.0, 300.0),
    get: |s| s.plant.current_limit_a,
    get_mut: |s| &mut s.plant.current_limit_a,
};
/// `plant.current_loop_bandwidth_hz`.
pub const CURRENT_LOOP_BANDWIDTH_HZ: Optional<Scenario> = Optional {
    path: "plant.current_loop_bandwidth_hz",
    unit: "Hz",
    doc: "bandwidth of the current loop as a first-order lag",
    off: "ideal current loop, as in the paper",
    when_on: 1000.0,
    range: Range::new(1.0, 1e6),
    slider: Slider::log(10.0, 1e4),
    get: |s| s.plant.current_loop_bandwidth_hz,
    get_mut: |s| &mut s.plant.current_loop_bandwidth_hz,
};
/// `plant.encoder_resolution_m`.
pub const ENCODER_RESOLUTION_M: Optional<Scenario> = Optional {
    path: "plant.encoder_resolution_m",
    unit: "m",
    doc: "motor encoder resolution: the measured motor position is rounded to it",
    off: "exact measurement",
    when_on: 1e-6,
    range: Range::new(1e-10, 1e-2),
    slider: Slider::log(1e-8, 1e-4),
    get: |s| s.plant.encoder_resolution_m,
    get_mut: |s| &mut s.plant.encoder_resolution_m,
};

/// `plant.chain`.
pub const CHAIN: Value<Scenario> = Value {
    path: "plant.chain",
    unit: "list",
    doc: "further masses behind the load, each on its own spring from the mass before it (a chain m1 – m2 – m3 – …): `[(mass_kg: 5, stiffness_n_per_m: 3.2e5, damping_ratio: 0.02)]`; the damper is c = 2ζ·√(k·m) with the mass",
    allowed: || {
        let each: Vec<String> = CHAIN_FIELDS
            .iter()
            .map(|f| format!("{} {} {}", f.path, f.range.describe(), f.unit))
            .map(|text| text.trim_end().to_owned())
            .collect();
        format!(
            "at most {MAX_CHAIN} masses (four modes); each {}",
            each.join(", ")
        )
    },
    text: |s| ron_text(&s.plant.chain),
    assign: |s, v| parse_into(&mut s.plant.chain, v),
    check: |s, _, path| {
        let chain = &s.plant.chain;
        check_count(path, chain.len(), 0, MAX_CHAIN)?;
        for (i, mass) in chain.iter().enumerate() {
            for field in CHAIN_FIELDS {
                let name = format!("{path}[{i}].{}", field.path);
                field
                    .range
                    .check(&name, (field.get)(mass), field.unit, 0.0)?;
            }
        }
        Ok(())
    },
};
/// The fields of each mass of `plant.chain`, under `plant.chain[i]`.
pub const CHAIN_FIELDS: [&Real<ChainMass>; 3] = [&CHAIN_MASS_KG, &CHAIN_STIFFNESS, &CHAIN_DAMPING];
/// `mass_kg` of a chain mass.
pub const CHAIN_MASS_KG: Real<ChainMass> = Real {
    path: "mass_kg",
    unit: "kg",
    doc: "a mass behind the load",
    range: Range::new(0.1, 1e4),
    slider: Slider::log(0.1, 100.0),
    get: |m| m.mass_kg,
    get_mut: |m| &mut m.mass_kg,
};
/// `stiffness_n_per_m` of a chain mass.
pub const CHAIN_STIFFNESS: Real<ChainMass> = Real {
    path: "stiffness_n_per_m",
    unit: "N/m",
    doc: "the spring from the mass before it",
    range: Range::new(1.0, 1e9),
    slider: Slider::log(1e3, 1e8),
    get: |m| m.stiffness_n_per_m,
    get_mut: |m| &mut m.stiffness_n_per_m,
};
/// `damping_ratio` of a chain mass.
pub const CHAIN_DAMPING: Real<ChainMass> = Real {
    path: "damping_ratio",
    unit: "",
    doc: "damping ratio ζ of the mass on its spring; the damper is c = 2ζ·√(k·m)",
    range: Range::new(0.0, 2.0),
    slider: Slider::linear(0.0, 0.5),
    get: |m| m.damping_ratio,
    get_mut: |m| &mut m.damping_ratio,
};

/// `plant.end_effector_mass`.
pub const END_EFFECTOR_MASS: Value<Scenario> = Value {
    path: "plant.end_effector_mass",
    unit: "-",
    doc: "which mass is the end effector, numbered from the motor (1): the one the load traces, the ringing and the in-position metrics follow; `None` is the last",
    allowed: || {
        format!("None, or Some(n) with n from 2 to the number of masses (at most {MAX_MASSES})")
    },
    text: |s| ron_text(&s.plant.end_effector_mass),
    assign: |s, v| parse_into(&mut s.plant.end_effector_mass, v),
    check: |s, _, path| match s.plant.end_effector_mass {
        Some(m) => check_count(path, m, 2, s.plant.masses()).map(|_| ()),
        None => Ok(()),
    },
};

// ---------------------------------------------------------------------------------------------
// model

/// `model.mass_kg`.
pub const MODEL_MASS_KG: Real<Scenario> = Real {
    path: "model.mass_kg",
    unit: "kg",
    doc: "the controllers' total moving mass m_tot (eq. 2); by default m1 + m2",
    range: Range::new(0.1, 2e4),
    slider: Slider::log(0.5, 1000.0),
    get: |s| s.model.mass_kg,
    get_mut: |s| &mut s.model.mass_kg,
};
/// `model.viscous_friction_n_s_per_m`.
pub const MODEL_VISCOUS_FRICTION_N_S_PER_M: Real<Scenario> = Real {
    path: "model.viscous_friction_n_s_per_m",
    unit: "N·s/m",
    doc: "the controllers' viscous friction fv",
    range: Range::new(0.0, 1e5),
    slider: Slider::linear(0.0, 500.0),
    get: |s| s.model.viscous_friction_n_s_per_m,
    get_mut: |s| &mut s.model.viscous_friction_n_s_per_m,
};
