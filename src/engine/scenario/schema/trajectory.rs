//! The schema's rows of the move (`trajectory`): its profile, stroke and limits, the jerk time
//! and the input shapers. Rows only; the table that orders them is the [schema](super)'s.

use super::{Flag, Range, Real, Scenario, Slider, Value, names, no_check, parse_into, ron_text};
use crate::engine::error::check_range;
use crate::engine::model::shaper::ShaperKind;
use crate::engine::model::trajectory::Profile;

/// `trajectory.profile`.
pub const PROFILE: Value<Scenario> = Value {
    path: "trajectory.profile",
    unit: "-",
    doc: "shape of the move",
    allowed: || names(&Profile::ALL),
    text: |s| ron_text(&s.trajectory.profile),
    assign: |s, v| parse_into(&mut s.trajectory.profile, v),
    check: no_check,
};
/// `trajectory.start_m`.
pub const START_M: Real<Scenario> = Real {
    path: "trajectory.start_m",
    unit: "m",
    doc: "start position",
    range: Range::new(-100.0, 100.0),
    slider: Slider::linear(-1.0, 1.0),
    get: |s| s.trajectory.start_m,
    get_mut: |s| &mut s.trajectory.start_m,
};
/// `trajectory.stroke_m`.
pub const STROKE_M: Real<Scenario> = Real {
    path: "trajectory.stroke_m",
    unit: "m",
    doc: "signed length of the move",
    range: Range::new(-100.0, 100.0).away_from_zero(1e-6),
    slider: Slider::log(1e-3, 3.0),
    get: |s| s.trajectory.stroke_m,
    get_mut: |s| &mut s.trajectory.stroke_m,
};
/// `trajectory.max_velocity_m_per_s`.
pub const MAX_VELOCITY_M_PER_S: Real<Scenario> = Real {
    path: "trajectory.max_velocity_m_per_s",
    unit: "m/s",
    doc: "speed limit vmax (the paper's 120 m/min)",
    range: Range::new(1e-3, 100.0),
    slider: Slider::log(0.05, 10.0),
    get: |s| s.trajectory.max_velocity_m_per_s,
    get_mut: |s| &mut s.trajectory.max_velocity_m_per_s,
};
/// `trajectory.max_acceleration_m_per_s2`.
pub const MAX_ACCELERATION_M_PER_S2: Real<Scenario> = Real {
    path: "trajectory.max_acceleration_m_per_s2",
    unit: "m/s²",
    doc: "acceleration limit amax",
    range: Range::new(1e-3, 1000.0),
    slider: Slider::log(0.1, 100.0),
    get: |s| s.trajectory.max_acceleration_m_per_s2,
    get_mut: |s| &mut s.trajectory.max_acceleration_m_per_s2,
};
/// `trajectory.jerk_time_s`.
pub const JERK_TIME_S: Real<Scenario> = Real {
    path: "trajectory.jerk_time_s",
    unit: "s",
    doc: "duration Tj of each jerk pulse of the bang-bang-jerk profile; 2π/√(k/m2) cancels the \
          load mode (eq. 3)",
    range: Range::new(0.0, 10.0),
    slider: Slider::linear(0.0, 0.3),
    get: |s| s.trajectory.jerk_time_s,
    get_mut: |s| &mut s.trajectory.jerk_time_s,
};
/// `trajectory.shaper`.
pub const SHAPER: Value<Scenario> = Value {
    path: "trajectory.shaper",
    unit: "-",
    doc: "input shaper convolved with the move (Singer and Seering; ignored by the position step)",
    allowed: || format!("`None`, {}", names(&ShaperKind::ALL)),
    text: |s| {
        s.trajectory
            .shaper
            .map_or_else(|| "None".to_owned(), |k| ron_text(&k))
    },
    assign: |s, v| {
        let word = v.trim();
        if word.eq_ignore_ascii_case("none") {
            s.trajectory.shaper = None;
        } else if let Some(kind) = ShaperKind::ALL
            .into_iter()
            .find(|k| ron_text(k).eq_ignore_ascii_case(word))
        {
            s.trajectory.shaper = Some(kind);
        } else {
            return parse_into(&mut s.trajectory.shaper, v);
        }
        Ok(())
    },
    check: no_check,
};
/// `trajectory.shaper_frequency_hz`.
pub const SHAPER_FREQUENCY_HZ: Real<Scenario> = Real {
    path: "trajectory.shaper_frequency_hz",
    unit: "Hz",
    doc: "mode frequency the shaper cancels (12.683 Hz: the default plant's load mode \
          √(k/m2)/2π; the plant's own with trajectory.shaper_follows_load_mode)",
    range: Range::new(0.1, 1000.0),
    slider: Slider::log(1.0, 200.0),
    get: |s| s.trajectory.shaper_frequency_hz,
    get_mut: |s| &mut s.trajectory.shaper_frequency_hz,
};
/// `trajectory.shaper_follows_load_mode`.
pub const SHAPER_FOLLOWS_LOAD_MODE: Flag<Scenario> = Flag {
    path: "trajectory.shaper_follows_load_mode",
    doc: "design the shaper for the plant's load mode √(k/m2)/2π and damping ratio whenever the \
          scenario is checked (the extra load, a mismatch, not included; within the two fields' \
          ranges), overwriting the two numbers stored",
    get: |s| s.trajectory.shaper_follows_load_mode,
    get_mut: |s| &mut s.trajectory.shaper_follows_load_mode,
};
/// `trajectory.shaper_damping_ratio`.
pub const SHAPER_DAMPING_RATIO: Real<Scenario> = Real {
    path: "trajectory.shaper_damping_ratio",
    unit: "",
    doc: "damping ratio of that mode, as the shaper assumes it (the plant's with \
          trajectory.shaper_follows_load_mode)",
    range: Range::new(0.0, 0.9),
    slider: Slider::linear(0.0, 0.3),
    get: |s| s.trajectory.shaper_damping_ratio,
    get_mut: |s| &mut s.trajectory.shaper_damping_ratio,
};
/// `trajectory.shaper_vibration_tolerance`.
pub const SHAPER_VIBRATION_TOLERANCE: Real<Scenario> = Real {
    path: "trajectory.shaper_vibration_tolerance",
    unit: "",
    doc: "vibration the EI shapers leave at an undamped design mode, as a share of the unshaped \
          move's; at a damped one Klipper's forms leave less (EI 4.5 % at ζ 0.03 for 0.05)",
    range: Range::new(1e-3, 0.3),
    slider: Slider::linear(1e-3, 0.3),
    get: |s| s.trajectory.shaper_vibration_tolerance,
    get_mut: |s| &mut s.trajectory.shaper_vibration_tolerance,
};

/// `trajectory.second_shaper`.
pub const SECOND_SHAPER: Value<Scenario> = Value {
    path: "trajectory.second_shaper",
    unit: "-",
    doc: "a second shaper for a second mode, convolved with the first (or after the jerk time): \
          `Some((kind: Zv, frequency_hz: 40.22, damping_ratio: 0.02))`; its EI forms take \
          `trajectory.shaper_vibration_tolerance`",
    allowed: || {
        format!(
            "None, or Some((kind, frequency_hz, damping_ratio)) with kind one of {}, \
             frequency_hz 0.1 to 1000 Hz, damping_ratio 0 to 0.9",
            names(&ShaperKind::ALL)
        )
    },
    text: |s| ron_text(&s.trajectory.second_shaper),
    assign: |s, v| parse_into(&mut s.trajectory.second_shaper, v),
    check: |s, _, path| match s.trajectory.second_shaper {
        Some(m) => {
            check_range(
                &format!("{path}.frequency_hz"),
                m.frequency_hz,
                0.1,
                1000.0,
                "Hz",
            )?;
            check_range(
                &format!("{path}.damping_ratio"),
                m.damping_ratio,
                0.0,
                0.9,
                "",
            )?;
            Ok(())
        }
        None => Ok(()),
    },
};
