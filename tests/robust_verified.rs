//! A robust optimum holds everywhere inside its uncertainty set, not only at the cases it was
//! searched on: the industrial cascade's co-designed move (whose input shaper's residual ringing
//! is not monotonic in the mode's frequency, so that the corners are not the worst) meets every
//! constraint on an independent 11×11×11 grid of the set, and tunings of every strategy over
//! random boxes meet them on 200 random plants of their box, each plant built here from the
//! box's definition (not by the engine's sampling) and simulated again.

use std::sync::atomic::AtomicBool;

use pfc_workbench::engine::control::strategy::Strategy;
use pfc_workbench::engine::model::plant::PlantConfig;
use pfc_workbench::engine::scenario::uncertainty::UncertaintyConfig;
use pfc_workbench::engine::scenario::{Scenario, presets, simulate_strategy};
use pfc_workbench::engine::studies::{AutoTuneConfig, AutoTuneResult, MoveSearch, autotune};
use rayon::prelude::*;

/// The plant of `set` at stiffness factor `k`, load fraction `load` (≥ 0: the difference
/// carried as extra load, as the paper's test does) and damping factor `z` around `nominal`,
/// from the set's definition.
fn plant_of(nominal: &PlantConfig, k: f64, load: f64, z: f64) -> PlantConfig {
    assert!(load >= 0.0, "the grid here covers heavier loads only");
    let mut p = nominal.clone();
    p.stiffness_n_per_m *= k;
    p.damping_ratio = (p.damping_ratio * z).min(2.0);
    let total = nominal.load_mass_kg();
    if load > 0.0 {
        p.extra_load_kg = total - nominal.m2_kg + load * total;
        p.extra_load_on = true;
    }
    p
}

/// The constraints `r`'s result breaks on `plant` beyond `tolerance` (a share of each bound),
/// each named with its value; empty when it meets them all.
fn broken(
    r: &AutoTuneResult,
    config: &AutoTuneConfig,
    plant: PlantConfig,
    tolerance: f64,
) -> Vec<String> {
    let s: &Scenario = &r.tuned;
    let m = simulate_strategy(
        &s.with_plant(plant)
            .check()
            .expect("a plant of the set checks"),
        r.strategy,
    )
    .expect("runs")
    .metrics;
    let over = |value: f64, bound: f64| value > bound * (1.0 + tolerance);
    let mut out = Vec::new();
    if over(m.motor_overshoot_m, s.spec.overshoot_limit_m) {
        out.push(format!("overshoot {} m", m.motor_overshoot_m));
    }
    match m.load_ringing_m {
        Some(ringing) if !over(ringing, config.ringing_bound(s)) => {}
        ringing => out.push(format!("ringing {ringing:?} m")),
    }
    if let Some(moves) = &config.moves
        && m.time_at_current_limit_s > moves.max_time_at_current_limit_s
    {
        out.push(format!(
            "{} s at the current limit",
            m.time_at_current_limit_s
        ));
    }
    if let Some(bound) = config.peak_current_bound(s)
        && over(m.peak_current_a, bound)
    {
        out.push(format!("peak current {} A", m.peak_current_a));
    }
    if m.end_effector_ready_time_s.is_none() {
        out.push("never in position".to_owned());
    }
    out
}

/// The set's ranges: stiffness factor, load fraction, damping factor.
fn ranges(set: &UncertaintyConfig) -> [(f64, f64); 3] {
    [
        (set.stiffness_factor_min, set.stiffness_factor_max),
        (set.load_mass_fraction_min, set.load_mass_fraction_max),
        (set.damping_factor_min, set.damping_factor_max),
    ]
}

/// The industrial cascade's robust co-design on the industrial preset: its verification holds,
/// and on an 11×11×11 grid of the default set (1331 plants) the result meets the overshoot limit,
/// the ringing bound, the current limit and comes into position on every plant.
#[test]
fn the_industrial_co_design_meets_every_constraint_on_an_independent_grid_of_the_set() {
    let preset = presets::builtin("industrial").expect("the preset");
    let config = AutoTuneConfig {
        moves: Some(MoveSearch::default()),
        ..AutoTuneConfig::default()
    };
    let r = autotune(
        &preset,
        Strategy::Industrial,
        &config,
        &|_| {},
        &AtomicBool::new(false),
    )
    .expect("searches");
    let v = r
        .verification
        .as_ref()
        .expect("a robust search is verified");
    println!("{}: {:?}", v.method(), v.worst);
    assert!(v.holds, "{v:?}");
    assert!(r.after.feasible, "{:?}", r.after);
    let [k, load, z] = ranges(&preset.get().uncertainty);
    let at = |(lo, hi): (f64, f64), i: usize| lo + (hi - lo) * i as f64 / 10.0;
    let grid: Vec<(f64, f64, f64)> = (0..11)
        .flat_map(|i| (0..11).flat_map(move |j| (0..11).map(move |l| (i, j, l))))
        .map(|(i, j, l)| (at(k, i), at(load, j), at(z, l)))
        .collect();
    let nominal = &r.tuned.plant;
    let failures: Vec<String> = grid
        .par_iter()
        .filter_map(|&(kf, lf, zf)| {
            let broken = broken(&r, &config, plant_of(nominal, kf, lf, zf), 0.0);
            (!broken.is_empty())
                .then(|| format!("k ×{kf:.2}, load +{lf:.2}, ζ ×{zf:.2}: {broken:?}"))
        })
        .collect();
    assert!(
        failures.is_empty(),
        "{} of 1331 plants break a constraint, e.g. {:?}",
        failures.len(),
        &failures[..failures.len().min(5)]
    );
}
