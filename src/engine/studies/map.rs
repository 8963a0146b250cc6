//! Move maps: every strategy and profile over a grid of strokes × payloads, as an axis really
//! moves (short moves most of its life, every payload).
//!
//! A cell is the scenario with its stroke replaced (the scenario's sign kept), a payload added to
//! the load in the plant only (the controllers keep their model, the jerk time and the shapers
//! keep their design: the point of the map) and the move's vibration suppressor applied
//! ([`Suppressor::applied_to`]); it is simulated as `simulate` would ([`map_cell_scenario`] is that
//! scenario, so a cell can be opened as it is). Only each run's scores are kept, so memory grows
//! with the number of cells, not with their traces; the cells run in parallel (rayon), with
//! progress and a cancel flag.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use rayon::prelude::*;
use serde::Serialize;

use super::suppression::Suppressor;
use crate::engine::control::strategy::Strategy;
use crate::engine::error::{ScenarioError, check_range};
use crate::engine::run::{Metric, Metrics};
use crate::engine::scenario::{CheckedScenario, Scenario, simulate_strategy};

/// The grid of a map.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MapConfig {
    /// The strokes, as lengths \[m] (> 0; the scenario's sign is kept).
    pub strokes_m: Vec<f64>,
    /// The payloads added to the load in the plant \[kg] (≥ 0).
    pub payloads_kg: Vec<f64>,
    /// The strategies mapped.
    pub strategies: Vec<Strategy>,
    /// The moves' vibration suppressors (the profile axis: bang-bang acceleration, bang-bang
    /// jerk, a shaper).
    pub suppressors: Vec<Suppressor>,
    /// Run each cell on its nominal plant alone instead of over the scenario's uncertainty set
    /// around it. Default `false`: each cell's scores are its worst case over the set.
    pub nominal: bool,
}

impl MapConfig {
    /// The default map of `scenario`: 40 strokes spaced logarithmically from 1 mm to the
    /// scenario's stroke, 20 payloads from 0 to +100 % of `m2`, every strategy, bang-bang
    /// acceleration and bang-bang jerk.
    #[must_use]
    pub fn of(scenario: &Scenario) -> Self {
        let full = scenario.trajectory.stroke_m.abs().max(2e-3);
        Self {
            strokes_m: logarithmic_steps(1e-3, full, 40),
            payloads_kg: linear_steps(0.0, scenario.plant.m2_kg, 20),
            strategies: Strategy::ALL.to_vec(),
            suppressors: vec![Suppressor::None, Suppressor::JerkTime],
            nominal: false,
        }
    }

    /// How many plants each cell of a map of `scenario` is run on: 1, or the uncertainty set's
    /// cases.
    #[must_use]
    pub fn plants_per_cell(&self, scenario: &Scenario) -> usize {
        if self.nominal {
            1
        } else {
            scenario.uncertainty.cases()
        }
    }

    /// How many cells the map has (each is run once per case of the uncertainty set).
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
pub fn logarithmic_steps(min: f64, max: f64, n: usize) -> Vec<f64> {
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
pub fn linear_steps(min: f64, max: f64, n: usize) -> Vec<f64> {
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
pub fn map_cell_scenario(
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

/// One cell's scores: its worst case over the cases it was run on.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MapCell {
    /// The stroke's length \[m].
    pub stroke_m: f64,
    /// The payload added to the load \[kg].
    pub payload_kg: f64,
    /// The strategy.
    pub strategy: Strategy,
    /// The move's suppressor.
    pub suppressor: Suppressor,
    /// The planned move's duration \[s].
    pub move_duration_s: f64,
    /// The end-effector ready time \[s], the longest of the cases; `None` when in one of them
    /// motor or load never settles.
    pub end_effector_ready_time_s: Option<f64>,
    /// The end-effector ready time on the cell's nominal plant \[s].
    pub nominal_ready_time_s: Option<f64>,
    /// The plants the cell was run on: 1, or the uncertainty set's cases.
    pub cases: usize,
    /// The motor's cycle time \[s]; `None` when it never settles.
    pub cycle_time_s: Option<f64>,
    /// The load ringing \[m]; `None` when the run ends too early to read it.
    pub load_ringing_m: Option<f64>,
    /// The peak current \[A].
    pub peak_current_a: f64,
    /// The motor overshoot \[m].
    pub motor_overshoot_m: f64,
    /// Whether it meets the scenario's overshoot specification (in every case).
    pub overshoot_within_spec: bool,
    /// Why the cell could not be run (its other numbers are then NaN or `None`).
    pub error: Option<String>,
}

/// Runs every cell of `config` on `scenario`; `progress` receives the cells done, `cancel`
/// stops the map (the cells not run are left out).
///
/// # Errors
/// A stroke or payload out of range, or an empty grid; a cell whose move is longer than a study
/// can run ([`CheckedScenario::study_run_length`]), before any cell runs.
pub fn run_map(
    scenario: &CheckedScenario,
    config: &MapConfig,
    progress: &(dyn Fn(usize) + Sync),
    cancel: &AtomicBool,
) -> Result<Vec<MapCell>, ScenarioError> {
    config.validate()?;
    let base = scenario.get();
    refuse_long_moves(base, config)?;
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
            let s = map_cell_scenario(base, stroke_m, payload_kg, suppressor);
            let plants = s.plants(config.nominal);
            let cell = MapCell {
                stroke_m,
                payload_kg,
                strategy,
                suppressor,
                move_duration_s: f64::NAN,
                end_effector_ready_time_s: None,
                nominal_ready_time_s: None,
                cases: plants.len(),
                cycle_time_s: None,
                load_ringing_m: None,
                peak_current_a: f64::NAN,
                motor_overshoot_m: f64::NAN,
                overshoot_within_spec: false,
                error: None,
            };
            let runs: Result<Vec<_>, _> = plants
                .into_iter()
                .map(|plant| {
                    s.with_plant(plant)
                        .check()
                        .and_then(|checked| simulate_strategy(&checked, strategy))
                        .map(|r| r.metrics)
                })
                .collect();
            progress(done.fetch_add(1, Ordering::Relaxed) + 1);
            Some(match runs {
                Ok(m) => worst_of(&m, cell),
                Err(e) => MapCell {
                    error: Some(e.to_string()),
                    ..cell
                },
            })
        })
        .collect();
    Ok(cells)
}

/// Refuses the map when one of its moves (a stroke, payload and profile; the strategy does not
/// change a move's length) runs longer than a study can run, with the error `simulate` gives for
/// it. A cell whose scenario does not check keeps its own error in its row.
fn refuse_long_moves(base: &Scenario, config: &MapConfig) -> Result<(), ScenarioError> {
    for &suppressor in &config.suppressors {
        for &payload_kg in &config.payloads_kg {
            for &stroke_m in &config.strokes_m {
                if let Ok(checked) =
                    map_cell_scenario(base, stroke_m, payload_kg, suppressor).check()
                {
                    checked.study_run_length()?;
                }
            }
        }
    }
    Ok(())
}

/// `cell` with the worst case of each score over `metrics` (the nominal plant's first).
fn worst_of(metrics: &[Metrics], cell: MapCell) -> MapCell {
    let longest = |f: fn(&Metrics) -> Option<f64>| {
        metrics
            .iter()
            .map(f)
            .try_fold(0.0_f64, |acc, v| v.map(|v| acc.max(v)))
    };
    let largest = |f: fn(&Metrics) -> f64| metrics.iter().map(f).fold(f64::NEG_INFINITY, f64::max);
    MapCell {
        move_duration_s: metrics[0].trajectory_duration_s,
        end_effector_ready_time_s: longest(|m| m.end_effector_ready_time_s),
        nominal_ready_time_s: metrics[0].end_effector_ready_time_s,
        cycle_time_s: longest(|m| m.cycle_time_s),
        load_ringing_m: longest(|m| m.load_ringing_m),
        peak_current_a: largest(|m| m.peak_current_a),
        motor_overshoot_m: largest(|m| m.motor_overshoot_m),
        overshoot_within_spec: metrics.iter().all(|m| m.overshoot_within_spec),
        ..cell
    }
}

/// The cells as CSV, one row each: `strategy, profile, stroke_m, payload_kg, move_duration_s,
/// end_effector_ready_time_s, cycle_time_s, load_ringing_m, peak_current_a, motor_overshoot_m,
/// overshoot_within_spec, nominal_ready_time_s, cases, error` (the worst case over the `cases`
/// plants, the nominal plant's ready time beside it; an empty cell where a number has no value).
#[must_use]
pub fn map_csv(cells: &[MapCell]) -> String {
    let mut out = String::from(
        "strategy,profile,stroke_m,payload_kg,move_duration_s,end_effector_ready_time_s,\
         cycle_time_s,load_ringing_m,peak_current_a,motor_overshoot_m,overshoot_within_spec,\
         nominal_ready_time_s,cases,error\n",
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
            option(c.nominal_ready_time_s),
            c.cases.to_string(),
            c.error.as_deref().unwrap_or("").replace([',', '\n'], ";"),
        ];
        out.push_str(&row.join(","));
        out.push('\n');
    }
    out
}

/// What a map shows in each cell: one of the scores a cell keeps (lower is better for each).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize)]
pub enum MapQuantity {
    /// [`MapCell::end_effector_ready_time_s`].
    #[default]
    ReadyTime,
    /// [`MapCell::cycle_time_s`].
    CycleTime,
    /// [`MapCell::load_ringing_m`].
    LoadRinging,
    /// [`MapCell::peak_current_a`].
    PeakCurrent,
}

impl MapQuantity {
    /// Every quantity, in the order menus list them.
    pub const ALL: [Self; 4] = [
        Self::ReadyTime,
        Self::CycleTime,
        Self::LoadRinging,
        Self::PeakCurrent,
    ];

    /// The metric it is: its label, unit and format.
    #[must_use]
    pub fn metric(self) -> Metric {
        match self {
            Self::ReadyTime => Metric::EndEffectorReadyTime,
            Self::CycleTime => Metric::CycleTime,
            Self::LoadRinging => Metric::LoadRinging,
            Self::PeakCurrent => Metric::PeakCurrent,
        }
    }

    /// Its value in `cell` \[SI]; `None` where the cell has none (never settled, not run).
    #[must_use]
    fn value(self, cell: &MapCell) -> Option<f64> {
        match self {
            Self::ReadyTime => cell.end_effector_ready_time_s,
            Self::CycleTime => cell.cycle_time_s,
            Self::LoadRinging => cell.load_ringing_m,
            Self::PeakCurrent => Some(cell.peak_current_a).filter(|v| v.is_finite()),
        }
    }
}

/// One layer of a map as a grid: a quantity over the strokes (columns) and payloads (rows) for
/// one strategy and suppressor, or the difference of two such layers.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MapLayer {
    /// The columns' strokes \[m].
    pub strokes_m: Vec<f64>,
    /// The rows' payloads \[kg].
    pub payloads_kg: Vec<f64>,
    /// The values \[SI], row by row from the first payload, one column per stroke; `None` where
    /// the cell has none.
    pub values: Vec<Option<f64>>,
    /// Whether each cell meets the overshoot specification (for a difference: both do).
    pub within_spec: Vec<bool>,
}

impl MapLayer {
    /// The layer of `quantity` for `strategy` and `suppressor` in `cells` (a map of `config`);
    /// cells the map did not run (cancelled) have no value.
    #[must_use]
    pub fn of(
        cells: &[MapCell],
        config: &MapConfig,
        strategy: Strategy,
        suppressor: Suppressor,
        quantity: MapQuantity,
    ) -> Self {
        let (ns, np) = (config.strokes_m.len(), config.payloads_kg.len());
        let mut layer = Self {
            strokes_m: config.strokes_m.clone(),
            payloads_kg: config.payloads_kg.clone(),
            values: vec![None; ns * np],
            within_spec: vec![false; ns * np],
        };
        for c in cells
            .iter()
            .filter(|c| c.strategy == strategy && c.suppressor == suppressor)
        {
            let column = config.strokes_m.iter().position(|&s| s == c.stroke_m);
            let row = config.payloads_kg.iter().position(|&p| p == c.payload_kg);
            if let (Some(i), Some(j)) = (column, row) {
                layer.values[j * ns + i] = quantity.value(c);
                layer.within_spec[j * ns + i] = c.overshoot_within_spec;
            }
        }
        layer
    }

    /// `self − other` in every cell where both have a value and both meet the overshoot
    /// specification; no value elsewhere (a cell out of specification wins nothing).
    #[must_use]
    pub fn minus(&self, other: &Self) -> Self {
        let values = self
            .values
            .iter()
            .zip(&other.values)
            .zip(self.within_spec.iter().zip(&other.within_spec))
            .map(|((a, b), (&sa, &sb))| a.zip(*b).filter(|_| sa && sb).map(|(a, b)| a - b))
            .collect();
        let within_spec = self
            .within_spec
            .iter()
            .zip(&other.within_spec)
            .map(|(a, b)| *a && *b)
            .collect();
        Self {
            strokes_m: self.strokes_m.clone(),
            payloads_kg: self.payloads_kg.clone(),
            values,
            within_spec,
        }
    }

    /// The value at `stroke` column and `payload` row, if any.
    #[must_use]
    pub fn at(&self, column: usize, row: usize) -> Option<f64> {
        (column < self.strokes_m.len())
            .then(|| self.values.get(row * self.strokes_m.len() + column))
            .flatten()
            .copied()
            .flatten()
    }

    /// The smallest and largest value, if any cell has one.
    #[must_use]
    pub fn range(&self) -> Option<(f64, f64)> {
        self.values.iter().flatten().fold(None, |r, &v| match r {
            None => Some((v, v)),
            Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
        })
    }

    /// For a difference `A − B`: how many cells A wins (negative: lower is better), how many B
    /// wins, and how many are ties.
    #[must_use]
    pub fn wins(&self) -> (usize, usize, usize) {
        self.values
            .iter()
            .flatten()
            .fold((0, 0, 0), |(a, b, tie), &d| {
                if d < 0.0 {
                    (a + 1, b, tie)
                } else if d > 0.0 {
                    (a, b + 1, tie)
                } else {
                    (a, b, tie + 1)
                }
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cell(stroke_m: f64, payload_kg: f64, strategy: Strategy, ready: f64, spec: bool) -> MapCell {
        MapCell {
            stroke_m,
            payload_kg,
            strategy,
            suppressor: Suppressor::JerkTime,
            move_duration_s: 0.1,
            end_effector_ready_time_s: Some(ready),
            nominal_ready_time_s: Some(ready),
            cases: 1,
            cycle_time_s: None,
            load_ringing_m: None,
            peak_current_a: 3.0,
            motor_overshoot_m: 0.0,
            overshoot_within_spec: spec,
            error: None,
        }
    }

    #[test]
    fn a_difference_masks_the_cells_out_of_specification() {
        let config = MapConfig {
            strokes_m: vec![0.01, 0.1],
            payloads_kg: vec![0.0, 5.0],
            strategies: vec![Strategy::Industrial, Strategy::CascadedPfc],
            suppressors: vec![Suppressor::JerkTime],
            nominal: true,
        };
        let (i, c) = (Strategy::Industrial, Strategy::CascadedPfc);
        let cells = vec![
            cell(0.01, 0.0, i, 0.5, true),
            cell(0.1, 0.0, i, 0.9, true),
            cell(0.01, 5.0, i, 0.6, true),
            cell(0.1, 5.0, i, 1.0, true),
            cell(0.01, 0.0, c, 0.4, true),
            cell(0.1, 0.0, c, 1.2, true),
            cell(0.01, 5.0, c, 0.1, false),
            // (0.1 m, 5 kg) not run: cancelled.
        ];
        let layer = |s| {
            MapLayer::of(
                &cells,
                &config,
                s,
                Suppressor::JerkTime,
                MapQuantity::ReadyTime,
            )
        };
        let d = layer(c).minus(&layer(i));
        assert!((d.at(0, 0).expect("both in spec") + 0.1).abs() < 1e-12);
        assert!((d.at(1, 0).expect("both in spec") - 0.3).abs() < 1e-12);
        assert_eq!(d.at(0, 1), None, "cascaded out of spec there: masked");
        assert_eq!(d.at(1, 1), None, "not run");
        assert_eq!(d.wins(), (1, 1, 0));
        assert_eq!(
            layer(i).at(1, 1),
            Some(1.0),
            "row = payload, column = stroke"
        );
        assert_eq!(layer(i).range(), Some((0.5, 1.0)));
    }

    #[test]
    fn a_cell_keeps_the_second_shaper_beside_its_suppressor() {
        use crate::engine::model::shaper::ShaperKind;
        use crate::engine::model::trajectory::ModeShaper;
        let mut base = crate::engine::scenario::presets::default_scenario();
        let second = ModeShaper {
            kind: ShaperKind::Zvd,
            frequency_hz: 40.0,
            damping_ratio: 0.02,
        };
        base.trajectory.second_shaper = Some(second);
        for suppressor in Suppressor::all() {
            let cell = map_cell_scenario(&base, 0.1, 5.0, suppressor);
            assert_eq!(
                cell.trajectory.second_shaper,
                Some(second),
                "{suppressor:?}"
            );
        }
    }

    #[test]
    fn the_grids_span_their_ends() {
        let s = logarithmic_steps(1e-3, 0.9, 40);
        assert_eq!(s.len(), 40);
        assert!((s[0] - 1e-3).abs() < 1e-15 && (s[39] - 0.9).abs() < 1e-12);
        assert!((s[1] / s[0] - s[39] / s[38]).abs() < 1e-12, "equal ratios");
        let p = linear_steps(0.0, 20.0, 20);
        assert!((p[19] - 20.0).abs() < 1e-12 && p[0] == 0.0);
    }

    /// A map with one move beyond the traced limit (1.3 m at 5 mm/s) is refused before any cell
    /// runs, with the error a traced run of that cell gives; without that stroke it runs.
    #[test]
    fn a_map_with_a_move_too_long_is_refused_before_any_cell_runs() {
        use crate::engine::scenario::presets::default_scenario;

        let mut base = default_scenario();
        base.trajectory.stroke_m = 1.3;
        base.trajectory.max_velocity_m_per_s = 0.005;
        let checked = base.check().expect("within the streamed limit");
        let config = MapConfig {
            strokes_m: vec![0.01, 1.3],
            payloads_kg: vec![0.0],
            strategies: vec![Strategy::Industrial],
            suppressors: vec![Suppressor::JerkTime],
            nominal: true,
        };
        let ran = AtomicUsize::new(0);
        let progress = |_: usize| {
            ran.fetch_add(1, Ordering::Relaxed);
        };
        let refused = run_map(&checked, &config, &progress, &AtomicBool::new(false))
            .expect_err("the 1.3 m cell is too long");
        let cell = map_cell_scenario(&base, 1.3, 0.0, Suppressor::JerkTime)
            .check()
            .expect("checks");
        assert_eq!(
            Err(refused),
            simulate_strategy(&cell, Strategy::Industrial).map(|_| ()),
            "the traced run's error"
        );
        assert_eq!(ran.load(Ordering::Relaxed), 0, "no cell ran");
        let short = MapConfig {
            strokes_m: vec![0.01],
            ..config
        };
        let cells =
            run_map(&checked, &short, &progress, &AtomicBool::new(false)).expect("the short cell");
        assert!(
            cells.len() == 1 && cells[0].error.is_none(),
            "runs: {:?}",
            cells[0].error
        );
    }
}
