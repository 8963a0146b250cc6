//! The move as a scenario stores it: its [`Profile`], stroke, speed, acceleration and jerk time,
//! and the input shapers it is convolved with ([`ModeShaper`] for a second mode), checked by the
//! scenario's schema. It plans nothing: [`super::Trajectory`] does.

use serde::{Deserialize, Serialize};

use crate::engine::model::shaper::{Shaper, ShaperKind};

/// The shape of the motion.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Profile {
    /// Time-optimal under `vmax` and `amax`: square acceleration pulses.
    BangBangAcceleration,
    /// Trapezoidal acceleration with jerk pulses of duration `jerk_time_s`: the fastest such
    /// move under `vmax` and `amax`.
    #[default]
    BangBangJerk,
    /// A position step at `t = 0`, for checking a loop's rise time.
    Step,
}

impl Profile {
    /// All profiles, in menu order.
    pub const ALL: [Self; 3] = [Self::BangBangAcceleration, Self::BangBangJerk, Self::Step];

    /// A short human name.
    #[must_use]
    pub fn label(self) -> &'static str {
        match self {
            Self::BangBangAcceleration => "bang-bang acceleration",
            Self::BangBangJerk => "bang-bang jerk",
            Self::Step => "position step",
        }
    }
}

/// A move as stored in a scenario (SI units). The allowed ranges are the scenario schema's
/// (`engine::scenario::schema`), which checks them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrajectoryConfig {
    /// Profile shape. Default bang-bang jerk.
    pub profile: Profile,
    /// Start position \[m]. Default 0, range -100 to 100.
    pub start_m: f64,
    /// Signed length of the move \[m]. Default 0.9 (the paper's), range -100 to 100, not 0.
    pub stroke_m: f64,
    /// Speed limit `vmax` [m/s]. Default 2 (the paper's 120 m/min), range 1e-3 to 100.
    pub max_velocity_m_per_s: f64,
    /// Acceleration limit `amax` [m/s²]. Default 4 (the paper's), range 1e-3 to 1000.
    pub max_acceleration_m_per_s2: f64,
    /// Duration `Tj` of each jerk pulse \[s], used by the bang-bang-jerk profile. Default 0.07884,
    /// the period of the default load mode `2π/√(k/m2)`; range 0 to 10.
    pub jerk_time_s: f64,
    /// The input shaper convolved with the move, `None` for the move as planned. Ignored by the
    /// position step. Default `None`.
    pub shaper: Option<ShaperKind>,
    /// The mode frequency the shaper is designed for \[Hz]. Default 12.683, the default load mode
    /// `√(k/m2)/2π`; range 0.1 to 1000. With `shaper_follows_load_mode`, the plant's own.
    pub shaper_frequency_hz: f64,
    /// Design the shaper for the plant's load mode, `√(k/m2)/2π` and the plant's damping ratio,
    /// whenever the scenario is checked, instead of the two numbers stored (which it then
    /// overwrites). The extra load is a mismatch the design does not know. Default `false`.
    pub shaper_follows_load_mode: bool,
    /// The damping ratio of that mode, as the shaper assumes it [-]. Default 0.03 (the default
    /// plant's); range 0 to 0.9.
    pub shaper_damping_ratio: f64,
    /// The vibration the EI shapers are designed to leave at an undamped design mode, relative
    /// to the unshaped move's [-]: their forms are Klipper's, which at a damped design mode leave
    /// less (EI: 4.5 % at ζ 0.03, 3.6 % at ζ 0.1, for 0.05; 2-hump EI: none at the mode, its two
    /// humps reach the tolerance on either side). Default 0.05 (Klipper's); range 0.001 to 0.3.
    pub shaper_vibration_tolerance: f64,
    /// A second shaper, for a second mode, convolved with the first (or alone, or after the jerk
    /// time of the bang-bang-jerk profile): a two-mode shaper. Its EI forms take
    /// `shaper_vibration_tolerance`. Default `None`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub second_shaper: Option<ModeShaper>,
}

/// A shaper for one mode, designed where it says: its kind, the mode's frequency \[Hz] and
/// damping ratio [-].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModeShaper {
    /// The shaper's kind.
    pub kind: ShaperKind,
    /// The mode's frequency \[Hz], 0.1 to 1000.
    pub frequency_hz: f64,
    /// The mode's damping ratio [-], 0 to 0.9.
    pub damping_ratio: f64,
}

impl TrajectoryConfig {
    /// The shaper of this configuration, designed, when there is one and the profile is a move:
    /// the first shaper, convolved with the second when there is one.
    #[must_use]
    pub fn designed_shaper(&self) -> Option<Shaper> {
        if self.profile == Profile::Step {
            return None;
        }
        let tolerance = self.shaper_vibration_tolerance;
        let first = self.shaper.map(|kind| {
            Shaper::design(
                kind,
                self.shaper_frequency_hz,
                self.shaper_damping_ratio,
                tolerance,
            )
        });
        let second = self
            .second_shaper
            .map(|m| Shaper::design(m.kind, m.frequency_hz, m.damping_ratio, tolerance));
        match (first, second) {
            (Some(a), Some(b)) => Some(a.convolved(&b)),
            (a, b) => a.or(b),
        }
    }
}

impl Default for TrajectoryConfig {
    fn default() -> Self {
        Self {
            profile: Profile::BangBangJerk,
            start_m: 0.0,
            stroke_m: 0.9,
            max_velocity_m_per_s: 2.0,
            max_acceleration_m_per_s2: 4.0,
            jerk_time_s: 0.078_84,
            shaper: None,
            shaper_frequency_hz: 12.683,
            shaper_follows_load_mode: false,
            shaper_damping_ratio: 0.03,
            shaper_vibration_tolerance: 0.05,
            second_shaper: None,
        }
    }
}
