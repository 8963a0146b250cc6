//! Move maps: every strategy and profile over a grid of strokes × payloads, as an axis really
//! moves (short moves most of its life, every payload).
//!
//! A cell is the scenario with its stroke replaced (the scenario's sign kept), a payload added to
//! the load in the plant only (the controllers keep their model, the jerk time and the shapers
//! keep their design: the point of the map) and the move's vibration suppressor applied
//! ([`Suppressor::applied_to`]); it is simulated as `simulate` would ([`cell_scenario`] is that
//! scenario, so a cell can be opened as it is). Only each run's scores are kept, so memory grows
//! with the number of cells, not with their traces; the cells run in parallel (rayon), with
//! progress and a cancel flag.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use rayon::prelude::*;
use serde::Serialize;

use super::suppression::Suppressor;
use crate::engine::control::strategy::Strategy;
use crate::engine::error::{ScenarioError, check_range};
use crate::engine::scenario::{CheckedScenario, Scenario, simulate_strategy};

/// The grid of a map.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MapConfig {
    /// The strokes, as lengths [m] (> 0; the scenario's sign is kept).
    pub strokes_m: Vec<f64>,
    /// The payloads added to the load in the plant [kg] (≥ 0).
    pub payloads_kg: Vec<f64>,
    /// The strategies mapped.
    pub strategies: Vec<Strategy>,
    /// The moves' vibration suppressors (the profile axis: bang-bang acceleration, bang-bang
    /// jerk, a shaper).
    pub suppressors: Vec<Suppressor>,
}

impl MapConfig {
    /// The default map of `scenario`: 40 strokes spaced logarithmically from 1 mm to the
    /// scenario's stroke, 20 payloads from 0 to +100 % of `m2`, every strategy, bang-bang
    /// acceleration and bang-bang jerk.
    #[must_use]
    pub fn of(scenario: &Scenario) -> Self {
        let full = scenario.trajectory.stroke_m.abs().max(2e-3);
        Self {
            strokes_m: logarithmic(1e-3, full, 40),
            payloads_kg: linear(0.0, scenario.plant.m2_kg, 20),
            strategies: Strategy::ALL.to_vec(),
            suppressors: vec![Suppressor::None, Suppressor::JerkTime],
        }
    }

    /// How many runs the map makes.
    #[must_use]
    pub fn cells(&self) -> usize {
        self.strokes_m.len()
            * self.payloads_kg.len()
            * self.strategies.len()
            * self.suppressors.len()
    }

    fn validate(&self) -> Result<(), ScenarioError> {
        for &s in &self.strokes_m {
            check_range("map.strokes_m", s, 1e-6, 100.0, "m")?;
        }
        for &p in &self.payloads_kg {
            check_range("map.payloads_kg", p, 0.0, 1e4, "kg")?;
        }
        if self.cells() == 0 {
            return Err(ScenarioError::Solver {
                study: "map".to_owned(),
                message: "a map needs at least one stroke, payload, strategy and profile"
                    .to_owned(),
            });
        }
        Ok(())
    }
}

/// `n` values from `min` to `max` (both > 0), equally spaced on a logarithmic scale.
#[must_use]
pub fn logarithmic(min: f64, max: f64, n: usize) -> Vec<f64> {
    if n < 2 {
        return vec![min];
    }
    let ratio = (max / min).ln();
    (0..n)
        .map(|k| min * (ratio * k as f64 / (n - 1) as f64).exp())
        .collect()
}

/// `n` values from `min` to `max`, equally spaced.
#[must_use]
pub fn linear(min: f64, max: f64, n: usize) -> Vec<f64> {
    if n < 2 {
        return vec![min];
    }
    (0..n)
        .map(|k| min + (max - min) * k as f64 / (n - 1) as f64)
        .collect()
}

/// The scenario of one cell: `base` with the stroke `stroke_m` (its sign kept), `payload_kg` on
/// the load in the plant and the move of `suppressor`.
#[must_use]
pub fn cell_scenario(
    base: &Scenario,
    stroke_m: f64,
    payload_kg: f64,
    suppressor: Suppressor,
) -> Scenario {
    let mut s = base.clone();
    let sign = if base.trajectory.stroke_m < 0.0 {
        -1.0
    } else {
        1.0
    };
    s.trajectory = suppressor.applied_to(&base.trajectory);
    s.trajectory.stroke_m = sign * stroke_m;
    if payload_kg > 0.0 {
        let carried = if base.plant.extra_load_on {
            base.plant.extra_load_kg
        } else {
            0.0
        };
        s.plant.extra_load_on = true;
        s.plant.extra_load_kg = carried + payload_kg;
    }
    s
}

/// One cell's scores.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MapCell {
    /// The stroke's length [m].
    pub stroke_m: f64,
    /// The payload added to the load [kg].
    pub payload_kg: f64,
    /// The strategy.
    pub strategy: Strategy,
    /// The move's suppressor.
    pub suppressor: Suppressor,
    /// The planned move's duration [s].
    pub move_duration_s: f64,
    /// The end-effector ready time [s]; `None` when motor or load never settles.
    pub end_effector_ready_time_s: Option<f64>,
    /// The motor's cycle time [s]; `None` when it never settles.
    pub cycle_time_s: Option<f64>,
    /// The load ringing [m]; `None` when the run ends too early to read it.
    pub load_ringing_m: Option<f64>,
    /// The peak current [A].
    pub peak_current_a: f64,
    /// The motor overshoot [m].
    pub motor_overshoot_m: f64,
    /// Whether it meets the scenario's overshoot specification.
    pub overshoot_within_spec: bool,
    /// Why the cell could not be run (its other numbers are then NaN or `None`).
    pub error: Option<String>,
}

/// Runs every cell of `config` on `scenario`; `progress` receives the cells done, `cancel`
/// stops the map (the cells not run are left out).
///
/// # Errors
/// A stroke or payload out of range, or an empty grid.
pub fn run(
    scenario: &CheckedScenario,
    config: &MapConfig,
    progress: &(dyn Fn(usize) + Sync),
    cancel: &AtomicBool,
) -> Result<Vec<MapCell>, ScenarioError> {
    config.validate()?;
    let base = scenario.get();
    let (ns, np, nt) = (
        config.strokes_m.len(),
        config.payloads_kg.len(),
        config.strategies.len(),
    );
    let done = AtomicUsize::new(0);
    let cells = (0..config.cells())
        .into_par_iter()
        .filter_map(|index| {
            if cancel.load(Ordering::Relaxed) {
                return None;
            }
            // Strokes vary fastest, then payloads, strategies and suppressors.
            let stroke_m = config.strokes_m[index % ns];
            let payload_kg = config.payloads_kg[(index / ns) % np];
            let strategy = config.strategies[(index / (ns * np)) % nt];
            let suppressor = config.suppressors[index / (ns * np * nt)];
            let s = cell_scenario(base, stroke_m, payload_kg, suppressor);
            let run = s
                .check()
                .and_then(|checked| simulate_strategy(&checked, strategy));
            progress(done.fetch_add(1, Ordering::Relaxed) + 1);
            let cell = MapCell {
                stroke_m,
                payload_kg,
                strategy,
                suppressor,
                move_duration_s: f64::NAN,
                end_effector_ready_time_s: None,
                cycle_time_s: None,
                load_ringing_m: None,
                peak_current_a: f64::NAN,
                motor_overshoot_m: f64::NAN,
                overshoot_within_spec: false,
                error: None,
            };
            Some(match run {
                Ok(r) => MapCell {
                    move_duration_s: r.metrics.trajectory_duration_s,
                    end_effector_ready_time_s: r.metrics.end_effector_ready_time_s,
                    cycle_time_s: r.metrics.cycle_time_s,
                    load_ringing_m: r.metrics.load_ringing_m,
                    peak_current_a: r.metrics.peak_current_a,
                    motor_overshoot_m: r.metrics.motor_overshoot_m,
                    overshoot_within_spec: r.metrics.overshoot_within_spec,
                    ..cell
                },
                Err(e) => MapCell {
                    error: Some(e.to_string()),
                    ..cell
                },
            })
        })
        .collect();
    Ok(cells)
}

/// The cells as CSV, one row each: `strategy, profile, stroke_m, payload_kg, move_duration_s,
/// end_effector_ready_time_s, cycle_time_s, load_ringing_m, peak_current_a, motor_overshoot_m,
/// overshoot_within_spec, error` (an empty cell where a number has no value).
#[must_use]
pub fn to_csv(cells: &[MapCell]) -> String {
    let mut out = String::from(
        "strategy,profile,stroke_m,payload_kg,move_duration_s,end_effector_ready_time_s,\
         cycle_time_s,load_ringing_m,peak_current_a,motor_overshoot_m,overshoot_within_spec,error\n",
    );
    let number = |v: f64| {
        if v.is_finite() {
            format!("{v:e}")
        } else {
            String::new()
        }
    };
    let option = |v: Option<f64>| v.map_or_else(String::new, number);
    for c in cells {
        let row = [
            c.strategy.key().to_owned(),
            c.suppressor.key().to_owned(),
            number(c.stroke_m),
            number(c.payload_kg),
            number(c.move_duration_s),
            option(c.end_effector_ready_time_s),
            option(c.cycle_time_s),
            option(c.load_ringing_m),
            number(c.peak_current_a),
            number(c.motor_overshoot_m),
            c.overshoot_within_spec.to_string(),
            c.error.as_deref().unwrap_or("").replace([',', '\n'], ";"),
        ];
        out.push_str(&row.join(","));
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_grids_span_their_ends() {
        let s = logarithmic(1e-3, 0.9, 40);
        assert_eq!(s.len(), 40);
        assert!((s[0] - 1e-3).abs() < 1e-15 && (s[39] - 0.9).abs() < 1e-12);
        assert!((s[1] / s[0] - s[39] / s[38]).abs() < 1e-12, "equal ratios");
        let p = linear(0.0, 20.0, 20);
        assert!((p[19] - 20.0).abs() < 1e-12 && p[0] == 0.0);
    }
}
