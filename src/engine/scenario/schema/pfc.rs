//! The fields every PFC tuning shares ([`PFC_FIELDS`]: rise time, integral gain, coincidence
//! points, base functions, set-point handling, internal model) and the [`PfcLoop`]s that place
//! them under each tuning's path. The bounds that depend on the tuning (the base functions are at
//! most the points) are judged here. Rows only; it runs nothing.

use super::{Count, Field, PfcLoop, Range, Real, Slider, Value, parse_into, ron_text};
use crate::engine::control::pfc::{
    MAX_BASE_FUNCTIONS, MAX_POINTS, ModelAlignment, PfcTuning, SetpointHandling,
};
use crate::engine::error::{ScenarioError, check_count};

/// The largest coincidence point, in samples.
pub const MAX_POINT_SAMPLES: u32 = 100_000;
/// The highest degree of the polynomial set-point handling.
pub const MAX_SETPOINT_DEGREE: u8 = 3;

/// `clrt_s` of a PFC tuning.
pub const CLRT_S: Real<PfcTuning> = Real {
    path: "clrt_s",
    unit: "s",
    doc: "closed-loop rise time: α = exp(−3·Te/CLRT) (eq. 13)",
    range: Range::from_sample_times(2.0, 10.0),
    slider: Slider::log(1e-3, 1.0),
    get: |t| t.clrt_s,
    get_mut: |t| &mut t.clrt_s,
};
/// `integral_gain` of a PFC tuning.
pub const INTEGRAL_GAIN: Real<PfcTuning> = Real {
    path: "integral_gain",
    unit: "1/s",
    doc: "integral action on the tracking error, 0 for none",
    range: Range::new(0.0, 1e6),
    slider: Slider::linear(0.0, 100.0),
    get: |t| t.integral_gain,
    get_mut: |t| &mut t.integral_gain,
};
/// `coincidence` of a PFC tuning.
pub const COINCIDENCE: Value<PfcTuning> = Value {
    path: "coincidence",
    unit: "-",
    doc: "coincidence points: eq. 14's [CLRT/3, CLRT/2, CLRT]/Te, or explicit sample counts",
    allowed: || {
        format!(
            "`RuleOfThumb`, or `Samples([h1, …])`: 1 to {MAX_POINTS} strictly increasing sample \
             counts from 1 to {MAX_POINT_SAMPLES}"
        )
    },
    text: |t| ron_text(&t.coincidence),
    assign: |t, v| parse_into(&mut t.coincidence, v),
    check: |t, ctx, path| check_points(&t.points(ctx.te_s), path),
};
/// `base_functions` of a PFC tuning.
pub const BASE_FUNCTIONS: Count<PfcTuning> = Count {
    path: "base_functions",
    doc: "number of polynomial base functions nB (eq. 7)",
    min: 1,
    // MAX_BASE_FUNCTIONS is 3, well within a u8.
    max: MAX_BASE_FUNCTIONS as u8,
    at_most_points: true,
    get: |t| t.base_functions,
    get_mut: |t| &mut t.base_functions,
};
/// `setpoint` of a PFC tuning.
pub const SETPOINT: Value<PfcTuning> = Value {
    path: "setpoint",
    unit: "-",
    doc: "future set-point: the planner's exact values, or eq. 10-12's polynomial of degree d",
    allowed: || format!("`Exact`, or `Polynomial(d)` with d from 0 to {MAX_SETPOINT_DEGREE}"),
    text: |t| ron_text(&t.setpoint),
    assign: |t, v| parse_into(&mut t.setpoint, v),
    check: |t, _, path| match t.setpoint {
        SetpointHandling::Exact => Ok(()),
        SetpointHandling::Polynomial(d) => {
            check_count(path, usize::from(d), 0, usize::from(MAX_SETPOINT_DEGREE)).map(|_| ())
        }
    },
};

/// `model` of a PFC tuning.
pub const MODEL: Value<PfcTuning> = Value {
    path: "model",
    unit: "-",
    doc: "the internal model: `Independent` (the paper's), or for a position loop `VelocityRealigned` (its velocity re-aligned on the measured speed each sample, the standard treatment of an integrating model)",
    allowed: || "`Independent`, or `VelocityRealigned` for a position loop".to_owned(),
    text: |t| ron_text(&t.model),
    assign: |t, v| parse_into(&mut t.model, v),
    check: |t, ctx, path| {
        if t.model == ModelAlignment::VelocityRealigned && ctx.integrating == Some(false) {
            return Err(ScenarioError::OutOfRange {
                field: path.to_owned(),
                value: ron_text(&t.model),
                allowed: "`Independent`: a speed loop's first-order model does not integrate"
                    .to_owned(),
            });
        }
        Ok(())
    },
};

fn check_points(points: &[u32], path: &str) -> Result<(), ScenarioError> {
    check_count(path, points.len(), 1, MAX_POINTS)?;
    let increasing = points.windows(2).all(|w| w[0] < w[1]);
    if !increasing
        || points.first().is_some_and(|&p| p == 0)
        || points.last().is_some_and(|&p| p > MAX_POINT_SAMPLES)
    {
        return Err(ScenarioError::OutOfRange {
            field: path.to_owned(),
            value: format!("{points:?}"),
            allowed: format!(
                "1 to {MAX_POINTS} strictly increasing sample counts from 1 to {MAX_POINT_SAMPLES}"
            ),
        });
    }
    Ok(())
}

/// The fields of a PFC tuning, in the order they are checked (the base functions after the
/// points they depend on).
pub const PFC_FIELDS: &[Field<PfcTuning>] = &[
    Field::Real(&CLRT_S),
    Field::Real(&INTEGRAL_GAIN),
    Field::Value(&COINCIDENCE),
    Field::Count(&BASE_FUNCTIONS),
    Field::Value(&SETPOINT),
    Field::Value(&MODEL),
];

/// `tuning.pfc`: the global PFC on the rigid model.
pub const TUNING_PFC: PfcLoop = PfcLoop {
    path: "tuning.pfc",
    get: |s| &s.tuning.pfc,
    get_mut: |s| &mut s.tuning.pfc,
    integrating: true,
};
/// `tuning.cascaded.position`: the cascade's position PFC on eq. 15.
pub const CASCADED_POSITION: PfcLoop = PfcLoop {
    path: "tuning.cascaded.position",
    get: |s| &s.tuning.cascaded.position,
    get_mut: |s| &mut s.tuning.cascaded.position,
    integrating: true,
};
/// `tuning.cascaded.speed`: the cascade's speed PFC on the rigid speed model.
pub const CASCADED_SPEED: PfcLoop = PfcLoop {
    path: "tuning.cascaded.speed",
    get: |s| &s.tuning.cascaded.speed,
    get_mut: |s| &mut s.tuning.cascaded.speed,
    integrating: false,
};
/// `tuning.composite.speed`: the composite strategy's speed PFC.
pub const COMPOSITE_SPEED: PfcLoop = PfcLoop {
    path: "tuning.composite.speed",
    get: |s| &s.tuning.composite.speed,
    get_mut: |s| &mut s.tuning.composite.speed,
    integrating: false,
};
