//! The industrial cascade of section 3: a P position loop feeding a PI speed loop.
//!
//! `v_ref = kp·(x_ref − x) [+ v_traj]`, `i = kv·(e_v + ∫e_v dt / τv) [+ (m·a_traj + fv·v_traj)/kf]`.
//! The integral stops while the current is clipped and the error would push it further
//! (conditional integration), so a saturated loop does not wind up.

use serde::{Deserialize, Serialize};

/// Tuning of the industrial cascade, as stored in a scenario. The allowed ranges are the scenario
/// schema's (`engine::scenario::schema`), which checks them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct IndustrialTuning {
    /// Position-loop gain `kp` [1/s]. Default 14 (the paper's), range 0.01 to 1e4.
    pub kp_per_s: f64,
    /// Speed-loop gain `kv` [A/(m/s)]. Default 100, range 0.01 to 1e6.
    pub kv_a_per_m_per_s: f64,
    /// Speed-loop integral time `τv` [s]. Default 0.03, range 1e-4 to 100.
    pub integral_time_s: f64,
    /// Add the planner's speed to the speed reference. Default off (the paper's baseline).
    pub velocity_feedforward: bool,
    /// Add the current for the planner's acceleration and speed on the rigid model. Default off.
    pub acceleration_feedforward: bool,
}

impl Default for IndustrialTuning {
    fn default() -> Self {
        Self {
            kp_per_s: 14.0,
            kv_a_per_m_per_s: 100.0,
            integral_time_s: 0.03,
            velocity_feedforward: false,
            acceleration_feedforward: false,
        }
    }
}

/// A PI speed controller with conditional integration.
#[derive(Clone, Debug)]
pub struct SpeedPi {
    kv: f64,
    te_over_ti: f64,
    integral: f64,
}

impl SpeedPi {
    /// A controller at rest.
    #[must_use]
    pub fn new(kv: f64, integral_time_s: f64, te_s: f64) -> Self {
        Self {
            kv,
            te_over_ti: te_s / integral_time_s,
            integral: 0.0,
        }
    }

    /// The current for speed error `error` plus `feedforward`, clipped to `±limit`; updates the
    /// integral unless that would deepen a saturation.
    pub fn step(&mut self, error: f64, feedforward: f64, limit: f64) -> f64 {
        let unclipped = self.kv * (error + self.integral) + feedforward;
        let applied = unclipped.clamp(-limit, limit);
        let pushing_further = applied != unclipped && error.signum() == unclipped.signum();
        if !pushing_further {
            self.integral += error * self.te_over_ti;
        }
        applied
    }
}
