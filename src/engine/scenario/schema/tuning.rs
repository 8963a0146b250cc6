//! The schema's rows of the strategies' tunings that are not a PFC loop's (`tuning.industrial`,
//! the cascade's and the composite's own fields) and of the expected metrics (`expected`). The PFC
//! loops' rows are [`PFC_FIELDS`](super::PFC_FIELDS). Rows only; the table that orders them is the
//! [schema](super)'s.

use super::{Flag, Range, Real, Scenario, Slider, Value, names, no_check, parse_into, ron_text};
use crate::engine::control::strategy::{SpeedLoopReading, SpeedLoopTimeConstant};
use crate::engine::run::metric_keys;
use crate::engine::scenario::expected;

/// `tuning.industrial.kp_per_s`.
pub const INDUSTRIAL_KP_PER_S: Real<Scenario> = Real {
    path: "tuning.industrial.kp_per_s",
    unit: "1/s",
    doc: "industrial position-loop gain kp",
    range: Range::new(0.01, 1e4),
    slider: Slider::log(0.1, 1000.0),
    get: |s| s.tuning.industrial.kp_per_s,
    get_mut: |s| &mut s.tuning.industrial.kp_per_s,
};
/// `tuning.industrial.kv_a_per_m_per_s`.
pub const INDUSTRIAL_KV_A_PER_M_PER_S: Real<Scenario> = Real {
    path: "tuning.industrial.kv_a_per_m_per_s",
    unit: "A/(m/s)",
    doc: "industrial speed-loop gain kv",
    range: Range::new(0.01, 1e6),
    slider: Slider::log(1.0, 1e4),
    get: |s| s.tuning.industrial.kv_a_per_m_per_s,
    get_mut: |s| &mut s.tuning.industrial.kv_a_per_m_per_s,
};
/// `tuning.industrial.integral_time_s`.
pub const INDUSTRIAL_INTEGRAL_TIME_S: Real<Scenario> = Real {
    path: "tuning.industrial.integral_time_s",
    unit: "s",
    doc: "industrial speed-loop integral time τv",
    range: Range::new(1e-4, 100.0),
    slider: Slider::log(1e-4, 1.0),
    get: |s| s.tuning.industrial.integral_time_s,
    get_mut: |s| &mut s.tuning.industrial.integral_time_s,
};
/// `tuning.industrial.velocity_feedforward`.
pub const INDUSTRIAL_VELOCITY_FEEDFORWARD: Flag<Scenario> = Flag {
    path: "tuning.industrial.velocity_feedforward",
    doc: "add the planner's speed to the industrial speed reference",
    get: |s| s.tuning.industrial.velocity_feedforward,
    get_mut: |s| &mut s.tuning.industrial.velocity_feedforward,
};
/// `tuning.industrial.acceleration_feedforward`.
pub const INDUSTRIAL_ACCELERATION_FEEDFORWARD: Flag<Scenario> = Flag {
    path: "tuning.industrial.acceleration_feedforward",
    doc: "add the current for the planner's acceleration and speed on the rigid model",
    get: |s| s.tuning.industrial.acceleration_feedforward,
    get_mut: |s| &mut s.tuning.industrial.acceleration_feedforward,
};
/// `tuning.cascaded.speed_loop`.
pub const CASCADED_SPEED_LOOP: Value<Scenario> = Value {
    path: "tuning.cascaded.speed_loop",
    unit: "-",
    doc: "the cascade's speed PFC as tuned (`Literal`, eq. 14's points) or following its reference trajectory (`FollowsReference`: one point at h = 1, τ = CLRT/3 as eq. 15 assumes)",
    allowed: || {
        names(&[
            SpeedLoopReading::Literal,
            SpeedLoopReading::FollowsReference,
        ])
    },
    text: |s| ron_text(&s.tuning.cascaded.speed_loop),
    assign: |s, v| parse_into(&mut s.tuning.cascaded.speed_loop, v),
    check: no_check,
};
/// `tuning.composite.speed_loop`.
pub const COMPOSITE_SPEED_LOOP: Value<Scenario> = Value {
    path: "tuning.composite.speed_loop",
    unit: "-",
    doc: "the composite speed PFC as tuned (`Literal`) or following its reference trajectory (`FollowsReference`: one point at h = 1)",
    allowed: || {
        names(&[
            SpeedLoopReading::Literal,
            SpeedLoopReading::FollowsReference,
        ])
    },
    text: |s| ron_text(&s.tuning.composite.speed_loop),
    assign: |s, v| parse_into(&mut s.tuning.composite.speed_loop, v),
    check: no_check,
};
/// `tuning.cascaded.speed_loop_time_constant`.
pub const SPEED_LOOP_TIME_CONSTANT: Value<Scenario> = Value {
    path: "tuning.cascaded.speed_loop_time_constant",
    unit: "-",
    doc: "the speed-loop time constant τ the cascade's position PFC assumes (eq. 15)",
    allowed: || {
        names(&[
            SpeedLoopTimeConstant::FromDesign,
            SpeedLoopTimeConstant::ClrtOverThree,
        ])
    },
    text: |s| ron_text(&s.tuning.cascaded.speed_loop_time_constant),
    assign: |s, v| parse_into(&mut s.tuning.cascaded.speed_loop_time_constant, v),
    check: no_check,
};
/// `tuning.composite.kp_per_s`.
pub const COMPOSITE_KP_PER_S: Real<Scenario> = Real {
    path: "tuning.composite.kp_per_s",
    unit: "1/s",
    doc: "composite position-loop gain kp",
    range: Range::new(0.01, 1e4),
    slider: Slider::log(0.1, 1000.0),
    get: |s| s.tuning.composite.kp_per_s,
    get_mut: |s| &mut s.tuning.composite.kp_per_s,
};
/// `tuning.composite.velocity_feedforward`.
pub const COMPOSITE_VELOCITY_FEEDFORWARD: Flag<Scenario> = Flag {
    path: "tuning.composite.velocity_feedforward",
    doc: "add the planner's speed to the composite speed reference",
    get: |s| s.tuning.composite.velocity_feedforward,
    get_mut: |s| &mut s.tuning.composite.velocity_feedforward,
};
/// `expected`.
pub const EXPECTED: Value<Scenario> = Value {
    path: "expected",
    unit: "-",
    doc: "metrics `check` expects, by key: `{\"cycle_time_s\": (value: 0.95, tolerance: 1e-3)}`",
    allowed: || {
        format!(
            "keys {}; values -1e6 to 1e6, tolerances 0 to 1e6",
            metric_keys().join(", ")
        )
    },
    text: |s| {
        if s.expected.is_empty() {
            "{}".to_owned()
        } else {
            ron_text(&s.expected)
        }
    },
    assign: |s, v| parse_into(&mut s.expected, v),
    check: |s, _, _| expected::validate(&s.expected),
};
