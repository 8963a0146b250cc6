//! The jerk-time designer: load ringing and cycle time against `Tj`, and the
//! cancellation's robustness to an error in the mode frequency.
//!
//! For each `Tj` of a sweep from 0 to a multiple of the load-mode period, the scenario's strategy
//! is simulated with the bang-bang-jerk profile, and the residual under ideal motor tracking
//! ([`ideal`](crate::engine::model::ideal)) is computed beside it: the first is what the engineer gets, the second what
//! the profile alone can do. The cancelling `Tj = 2π/ω` and its multiples are the minima of the
//! second. [`JerkDesignConfig`] holds how far and how finely both curves are computed: its
//! default is the command line's table, [`JerkDesignConfig::fine`] the window's curves.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::engine::control::strategy::Strategy;
use crate::engine::error::ScenarioError;
use crate::engine::model::ideal::{residual_vibration_m, ringing_m};
use crate::engine::model::trajectory::{Profile, Trajectory};
use crate::engine::scenario::CheckedScenario;
use crate::engine::scenario::simulate_strategy;

/// How far and how finely the designer computes its two curves.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct JerkDesignConfig {
    /// `Tj` is swept from 0 to this many load-mode periods [-]. Default 3.
    pub max_periods: f64,
    /// Points of the `Tj` sweep (at least 2; a tenth of a period apart by default). Default 31.
    pub steps: usize,
    /// The robustness curve moves the load mode by ± this much [%]. Default 30.
    pub robustness_pct: f64,
    /// Points of the robustness curve (at least 2; 5 % apart by default). Default 13.
    pub robustness_steps: usize,
}

impl Default for JerkDesignConfig {
    fn default() -> Self {
        Self {
            max_periods: 3.0,
            steps: 31,
            robustness_pct: 30.0,
            robustness_steps: 13,
        }
    }
}

impl JerkDesignConfig {
    /// The default range, fine enough to draw as curves: `Tj` a thirtieth of a period apart
    /// (91 points) and the mode frequency 2.5 % apart (25 points), where the default's 5 % miss
    /// the peaks of the bang-bang-acceleration residual.
    #[must_use]
    pub fn fine() -> Self {
        Self {
            steps: 91,
            robustness_steps: 25,
            ..Self::default()
        }
    }
}

/// One `Tj` of the sweep.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct JerkPoint {
    /// The jerk time \[s].
    pub jerk_time_s: f64,
    /// `Tj` over the load-mode period [-].
    pub period_ratio: f64,
    /// The planned move's duration \[s].
    pub trajectory_duration_s: f64,
    /// The strategy's cycle time \[s]; `None` when it does not settle.
    pub cycle_time_s: Option<f64>,
    /// The strategy's load ringing ([`crate::engine::run::Metrics::load_ringing_m`]) \[m].
    pub load_ringing_m: Option<f64>,
    /// The ringing with the motor following the profile exactly, read over the same window
    /// (from half a load period after the move's end) \[m].
    pub ideal_ringing_m: f64,
}

/// A `Tj` sweep for one strategy.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct JerkSweep {
    /// The strategy simulated.
    pub strategy: Strategy,
    /// The load-mode period `2π/√(k/m2)` of the scenario's plant \[s].
    pub period_s: f64,
    /// The points, by increasing `Tj`.
    pub points: Vec<JerkPoint>,
}

/// Sweeps `Tj` over `[0, max_periods·period]` in `steps` points (≥ 2) for `strategy`.
///
/// # Errors
/// A tuning that cannot be designed.
pub fn sweep_jerk_time(
    scenario: &CheckedScenario,
    strategy: Strategy,
    max_periods: f64,
    steps: usize,
) -> Result<JerkSweep, ScenarioError> {
    let base = scenario.get();
    let period_s = base.plant.figures().cancelling_jerk_time_s;
    let steps = steps.max(2);
    let points = (0..steps)
        .into_par_iter()
        .map(|k| {
            let jerk_time_s = max_periods * period_s * k as f64 / (steps - 1) as f64;
            let mut s = base.clone();
            s.trajectory.profile = Profile::BangBangJerk;
            s.trajectory.jerk_time_s = jerk_time_s;
            let checked = s.check()?;
            let r = simulate_strategy(&checked, strategy)?;
            let trajectory = Trajectory::new(&s.trajectory);
            Ok(JerkPoint {
                jerk_time_s,
                period_ratio: jerk_time_s / period_s,
                trajectory_duration_s: trajectory.duration_s(),
                cycle_time_s: r.metrics.cycle_time_s,
                load_ringing_m: r.metrics.load_ringing_m,
                ideal_ringing_m: ringing_m(&s.plant, &trajectory, 1.0, 2e-4),
            })
        })
        .collect::<Result<Vec<_>, ScenarioError>>()?;
    Ok(JerkSweep {
        strategy,
        period_s,
        points,
    })
}

/// One mode-frequency error of the robustness sweep.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FrequencyPoint {
    /// Error of the real load mode against the one `Tj` was designed for [%].
    pub frequency_error_pct: f64,
    /// Residual with ideal tracking, jerk profile \[m].
    pub jerk_residual_m: f64,
    /// Residual with ideal tracking, bang-bang acceleration, same plant \[m].
    pub acceleration_residual_m: f64,
}

/// The cancellation's robustness: `Tj` stays the scenario's, the load mode is off by
/// `−max_pct..+max_pct` (stiffness scaled by `(1 + e)²`), ideal motor tracking.
#[must_use]
pub fn frequency_robustness(
    scenario: &CheckedScenario,
    max_pct: f64,
    steps: usize,
) -> Vec<FrequencyPoint> {
    let base = scenario.get();
    let steps = steps.max(2);
    (0..steps)
        .into_par_iter()
        .map(|k| {
            let error_pct = -max_pct + 2.0 * max_pct * k as f64 / (steps - 1) as f64;
            let mut plant = base.plant.clone();
            plant.stiffness_n_per_m *= (1.0 + error_pct / 100.0).powi(2);
            let mut jerk = base.trajectory.clone();
            jerk.profile = Profile::BangBangJerk;
            let mut accel = base.trajectory.clone();
            accel.profile = Profile::BangBangAcceleration;
            FrequencyPoint {
                frequency_error_pct: error_pct,
                jerk_residual_m: residual_vibration_m(&plant, &Trajectory::new(&jerk), 1.0, 2e-4),
                acceleration_residual_m: residual_vibration_m(
                    &plant,
                    &Trajectory::new(&accel),
                    1.0,
                    2e-4,
                ),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::scenario::presets;

    #[test]
    fn ideal_residual_is_smallest_at_the_load_period_and_its_multiples() {
        let mut s = presets::default_scenario();
        s.plant.damping_ratio = 0.0;
        let checked = s.check().expect("checks");
        let sweep = sweep_jerk_time(&checked, Strategy::CascadedPfc, 3.0, 61).expect("sweeps");
        let r: Vec<f64> = sweep.points.iter().map(|p| p.ideal_ringing_m).collect();
        // Over the first one and a half periods the minimum lies at one period …
        let first = (0..=30)
            .min_by(|&a, &b| r[a].total_cmp(&r[b]))
            .expect("points");
        assert!(
            (sweep.points[first].period_ratio - 1.0).abs() < 0.051,
            "minimum at {} periods",
            sweep.points[first].period_ratio
        );
        // … and every multiple cancels (to rounding, the mode is undamped here).
        for k in [20, 40, 60] {
            assert!(
                r[k] < 1e-6 * r[0],
                "Tj = {} periods: {} m vs {} m",
                sweep.points[k].period_ratio,
                r[k],
                r[0]
            );
        }
        // The price of Tj: the move lasts longer as Tj grows.
        assert!(
            sweep
                .points
                .windows(2)
                .all(|w| w[1].trajectory_duration_s >= w[0].trajectory_duration_s),
            "monotone"
        );
    }

    #[test]
    fn cancellation_degrades_gracefully_with_frequency_error() {
        let checked = presets::default_scenario().check().expect("checks");
        let points = frequency_robustness(&checked, 30.0, 13);
        let at = |pct: f64| {
            points
                .iter()
                .find(|p| (p.frequency_error_pct - pct).abs() < 1e-9)
                .expect("point")
        };
        assert!(
            at(0.0).jerk_residual_m < at(20.0).jerk_residual_m,
            "best when the frequency is right"
        );
        assert!(
            at(0.0).jerk_residual_m < at(-20.0).jerk_residual_m,
            "on both sides"
        );
        // Undamped-mode closed form of one pulse: |sinc(π·Tj/T)| = 0.156 at +20 %; four pulses
        // superpose to at most four times that of one acceleration step.
        let plant = &checked.get().plant;
        let step = checked.get().trajectory.max_acceleration_m_per_s2
            / (plant.stiffness_n_per_m * 1.44 / plant.m2_kg);
        assert!(
            at(20.0).jerk_residual_m < 4.0 * 0.16 * step,
            "bounded by the closed form"
        );
    }
}
