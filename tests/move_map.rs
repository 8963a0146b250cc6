//! Move maps: a cell is the single run of its scenario (or its worst case over the uncertainty set
//! around it), a short stroke plans the move that reaches neither limit, and the payload rides on
//! the load in the plant only.

use std::sync::atomic::AtomicBool;

use pfc_workbench::engine::control::strategy::Strategy;
use pfc_workbench::engine::model::trajectory::{Profile, Trajectory};
use pfc_workbench::engine::scenario::{presets, simulate_strategy};
use pfc_workbench::engine::studies::{MapCell, MapConfig, Suppressor, map_cell_scenario, run_map};

fn run(config: &MapConfig) -> Vec<MapCell> {
    let checked = presets::default_scenario().check().expect("checks");
    run_map(&checked, config, &|_| {}, &AtomicBool::new(false)).expect("maps")
}

#[test]
fn the_map_reproduces_the_single_move_at_its_grid_point() {
    let base = presets::default_scenario();
    let cells = run(&MapConfig {
        strokes_m: vec![0.05, base.trajectory.stroke_m],
        payloads_kg: vec![0.0],
        strategies: Strategy::ALL.to_vec(),
        suppressors: vec![Suppressor::JerkTime],
        nominal: true,
    });
    assert_eq!(cells.len(), 8);
    for c in cells
        .iter()
        .filter(|c| c.stroke_m == base.trajectory.stroke_m)
    {
        // The scenario itself (bang-bang jerk, no payload): the same run as `simulate`.
        let m = simulate_strategy(&base.check().expect("checks"), c.strategy)
            .expect("runs")
            .metrics;
        assert_eq!(c.end_effector_ready_time_s, m.end_effector_ready_time_s);
        assert_eq!(c.cycle_time_s, m.cycle_time_s);
        assert_eq!(c.load_ringing_m, m.load_ringing_m);
        assert_eq!(c.peak_current_a, m.peak_current_a);
        assert!(c.error.is_none());
    }
}

#[test]
fn a_stroke_too_short_to_reach_amax_lasts_four_jerk_times() {
    let base = presets::default_scenario();
    let tj = base.trajectory.jerk_time_s;
    let amax = base.trajectory.max_acceleration_m_per_s2;
    // amax is reached from d = 2·amax·Tj² (about 50 mm) on.
    let short = 0.5 * 2.0 * amax * tj * tj;
    let cells = run(&MapConfig {
        strokes_m: vec![short],
        payloads_kg: vec![0.0],
        strategies: vec![Strategy::CascadedPfc],
        suppressors: vec![Suppressor::JerkTime, Suppressor::None],
        nominal: true,
    });
    let jerk = &cells[0];
    assert_eq!(jerk.suppressor, Suppressor::JerkTime);
    assert!(
        (jerk.move_duration_s - 4.0 * tj).abs() < 1e-12,
        "{}",
        jerk.move_duration_s
    );
    let plan =
        Trajectory::new(&map_cell_scenario(&base, short, 0.0, Suppressor::JerkTime).trajectory);
    let timing = plan.timing().expect("a move");
    assert!(
        timing.peak_acceleration_m_per_s2 < 0.51 * amax,
        "{timing:?}"
    );
    // The bang-bang-acceleration move of the same stroke reaches amax: T = 2·√(d/amax).
    let accel = &cells[1];
    assert!((accel.move_duration_s - 2.0 * (short / amax).sqrt()).abs() < 1e-12);
    assert!(jerk.end_effector_ready_time_s.is_some() && accel.end_effector_ready_time_s.is_some());
}

#[test]
fn a_payload_rides_on_the_load_in_the_plant_only() {
    let base = presets::default_scenario();
    let payload = base.plant.m2_kg;
    let s = map_cell_scenario(&base, 0.3, payload, Suppressor::None);
    assert!(s.plant.extra_load_on && (s.plant.extra_load_kg - payload).abs() < 1e-12);
    assert_eq!(s.model, base.model, "the controllers keep their model");
    assert_eq!(s.trajectory.profile, Profile::BangBangAcceleration);
    assert!((s.trajectory.stroke_m - 0.3).abs() < 1e-15);
    let cells = run(&MapConfig {
        strokes_m: vec![0.3],
        payloads_kg: vec![0.0, payload],
        strategies: vec![Strategy::Industrial],
        suppressors: vec![Suppressor::JerkTime],
        nominal: true,
    });
    let loaded = simulate_strategy(
        &map_cell_scenario(&base, 0.3, payload, Suppressor::JerkTime)
            .check()
            .expect("checks"),
        Strategy::Industrial,
    )
    .expect("runs")
    .metrics;
    assert_eq!(cells[1].payload_kg, payload);
    assert_eq!(cells[1].load_ringing_m, loaded.load_ringing_m);
    // Doubling the load halves the mode's frequency squared: the designed jerk time no longer
    // cancels it, and the loaded axis rings more.
    assert!(
        cells[1].load_ringing_m > cells[0].load_ringing_m,
        "{:?} against {:?}",
        cells[1].load_ringing_m,
        cells[0].load_ringing_m
    );
}

#[test]
fn a_bad_grid_is_refused_with_its_field() {
    let checked = presets::default_scenario().check().expect("checks");
    let config = MapConfig {
        strokes_m: vec![0.0],
        ..MapConfig::of(checked.get())
    };
    let err =
        run_map(&checked, &config, &|_| {}, &AtomicBool::new(false)).expect_err("a zero stroke");
    assert!(err.to_string().contains("map.strokes_m"), "{err}");
    assert_eq!(MapConfig::of(checked.get()).cells(), 40 * 20 * 4 * 2);
}

/// By default a cell is its worst case over the uncertainty set around its plant: its ready time
/// the longest of the set's runs, its overshoot the largest, within the spec only if every case
/// is; the nominal ready time beside it.
#[test]
fn a_robust_cell_is_the_worst_of_its_uncertainty_sets_runs() {
    let base = presets::default_scenario();
    let payload = 5.0;
    let cells = run(&MapConfig {
        strokes_m: vec![0.3],
        payloads_kg: vec![payload],
        strategies: vec![Strategy::CascadedPfc],
        suppressors: vec![Suppressor::None],
        nominal: false,
    });
    let cell_base = map_cell_scenario(&base, 0.3, payload, Suppressor::None);
    let plants = cell_base.uncertainty.plants(&cell_base.plant);
    assert_eq!(cells[0].cases, plants.len());
    assert_eq!(cells[0].cases, 17);
    let runs: Vec<_> = plants
        .into_iter()
        .map(|plant| {
            simulate_strategy(
                &cell_base.with_plant(plant).check().expect("checks"),
                Strategy::CascadedPfc,
            )
            .expect("runs")
            .metrics
        })
        .collect();
    let longest = runs
        .iter()
        .map(|m| m.end_effector_ready_time_s.expect("in position"))
        .fold(0.0, f64::max);
    let largest = runs.iter().map(|m| m.motor_overshoot_m).fold(0.0, f64::max);
    assert_eq!(cells[0].end_effector_ready_time_s, Some(longest));
    assert_eq!(
        cells[0].nominal_ready_time_s,
        runs[0].end_effector_ready_time_s
    );
    assert_eq!(cells[0].motor_overshoot_m, largest);
    assert_eq!(
        cells[0].overshoot_within_spec,
        runs.iter().all(|m| m.overshoot_within_spec)
    );
    assert!(
        longest > runs[0].end_effector_ready_time_s.expect("in position"),
        "the set's worst case is slower than the nominal plant on this axis"
    );
}
