//! The flexible fit's 95 % bounds checked against the truth: over seeded records of the shipped
//! presets' axes (each distinct plant of `presets/*.ron`: the two-mass axis and the gantry with
//! its tool mode), simulated by the engine with the preset's dry friction, 0.05 A RMS of current
//! noise and 2 µm RMS of white position noise, each bound of the model the fit chose (its masses,
//! stiffnesses, resonances and anti-resonances; the load position given to the fit) must hold
//! the truth in at least 90 % of the records. A model of another order than the axis's, or a
//! figure without a bound, counts as a miss. Not a test of the figures' accuracy: of whether
//! their bounds say how far they may be off.

#[path = "common/flexible_records.rs"]
#[expect(
    dead_code,
    reason = "the zoo serves several test files; this one uses some builders"
)]
mod flexible_records;

use std::collections::BTreeMap;
use std::sync::Mutex;

use flexible_records::{
    ChainAxis, Load, OwnedRecord, PositionNoise, TE_2_KHZ, chirp_experiment, with_position_noise,
};
use pfc_workbench::engine::identification::{
    Estimate, FlexibleFit, identify_flexible, simulate_experiment,
};
use pfc_workbench::engine::model::plant::PlantConfig;
use pfc_workbench::engine::scenario::presets;

/// Records per distinct preset axis.
const SEEDS: u64 = 25;
/// Least share of records whose bound holds the truth, per figure [-].
const COVERAGE: f64 = 0.9;

/// The distinct plants of the shipped presets, each with its key.
fn preset_axes() -> Vec<(String, PlantConfig)> {
    let mut axes: Vec<(String, PlantConfig)> = Vec::new();
    for key in presets::keys() {
        let plant = presets::builtin(&key)
            .expect("a shipped preset")
            .get()
            .plant
            .clone();
        if !axes
            .iter()
            .any(|(_, p)| format!("{p:?}") == format!("{plant:?}"))
        {
            axes.push((key, plant));
        }
    }
    axes
}

/// The record of seed `seed` on `plant`: the chirp an engineer runs on it (from a fifth of its
/// lowest mode to 2.5× its highest, 10 s at 2 kHz, 6 A, 0.05 A RMS of current noise, the noise
/// seeded by `seed`) on the engine's simulator, then 2 µm RMS of position noise.
fn record(plant: &PlantConfig, seed: u64) -> OwnedRecord {
    let mut experiment = chirp_experiment(&ChainAxis::of(plant), TE_2_KHZ, 6.0);
    experiment.excitation.seed = seed;
    let record = simulate_experiment(plant, &experiment).expect("the default experiment");
    with_position_noise(
        OwnedRecord::of_experiment(record, TE_2_KHZ),
        PositionNoise::Absolute(2e-6),
        1000 + seed,
    )
}

/// The truth of `plant`'s figures by name: masses, stiffnesses, free (resonance) and held
/// (anti-resonance) modes.
fn truth(plant: &PlantConfig) -> Vec<(String, f64)> {
    let axis = ChainAxis::of(plant);
    let mut figures = Vec::new();
    for (i, m) in axis.masses_kg.iter().enumerate() {
        figures.push((format!("m{}", i + 1), *m));
    }
    for (j, s) in axis.springs.iter().enumerate() {
        figures.push((format!("k{}", j + 1), s.stiffness_n_per_m));
    }
    for (j, (f, _)) in axis.modes(false, TE_2_KHZ).iter().enumerate() {
        figures.push((format!("resonance {}", j + 1), *f));
    }
    for (j, (f, _)) in axis.modes(true, TE_2_KHZ).iter().enumerate() {
        figures.push((format!("anti-resonance {}", j + 1), *f));
    }
    figures
}

/// The same figures of the model `fit` chose, in [`truth`]'s order.
fn fitted(fit: &FlexibleFit) -> Vec<Estimate> {
    match (&fit.chain, fit.modes) {
        (Some(chain), modes) if modes > 1 => chain
            .masses_kg
            .iter()
            .chain(&chain.stiffness_n_per_m)
            .chain(&chain.resonances_hz)
            .chain(&chain.anti_resonances_hz)
            .copied()
            .collect(),
        _ => vec![
            fit.m1_kg,
            fit.m2_kg,
            fit.stiffness_n_per_m,
            fit.resonance_hz,
            fit.anti_resonance_hz,
        ],
    }
}

/// Per figure: (records whose bound holds the truth, records with a bound, records); and per
/// outcome of the fit (` fit: ` in its key), its records in the last.
type Tally = BTreeMap<String, (usize, usize, usize)>;

/// Fits the record of `seed` on `plant` (its load position given) and counts, per figure, whether
/// its bound holds the truth.
fn tally(name: &str, plant: &PlantConfig, seed: u64, tally: &Mutex<Tally>) {
    let owned = record(plant, seed);
    let setup = ChainAxis::of(plant).setup();
    let truth = truth(plant);
    let fit = identify_flexible(&owned.record(Load::Position), &setup);
    let estimates = fit.as_ref().map(fitted).unwrap_or_default();
    let same_order = estimates.len() == truth.len();
    let mut tally = tally.lock().expect("a tally");
    let outcome = match &fit {
        Ok(_) if same_order => "the axis's order".to_owned(),
        Ok(fit) => format!("{} modes", fit.modes),
        Err(e) => format!("refused: {e}"),
    };
    tally.entry(format!("{name} fit: {outcome}")).or_default().2 += 1;
    for (i, (figure, value)) in truth.iter().enumerate() {
        let entry = tally.entry(format!("{name} {figure}")).or_default();
        entry.2 += 1;
        if !same_order {
            continue;
        }
        let estimate = estimates[i];
        if let Some(bound) = estimate.relative_95 {
            entry.1 += 1;
            if (value - estimate.value).abs() <= bound * estimate.value.abs() {
                entry.0 += 1;
            }
        }
    }
}

#[test]
fn each_95_percent_bound_holds_the_truth_in_nine_records_of_ten() {
    let axes = preset_axes();
    assert!(
        axes.len() >= 2,
        "the presets ship a two-mass and a three-mass axis"
    );
    let counts = Mutex::new(Tally::new());
    let jobs: Vec<(&str, &PlantConfig, u64)> = axes
        .iter()
        .flat_map(|(name, plant)| (0..SEEDS).map(move |seed| (name.as_str(), plant, seed + 1)))
        .collect();
    let next = Mutex::new(0usize);
    std::thread::scope(|scope| {
        for _ in 0..2 {
            scope.spawn(|| {
                loop {
                    let job = {
                        let mut next = next.lock().expect("a job counter");
                        *next += 1;
                        jobs.get(*next - 1).copied()
                    };
                    let Some((name, plant, seed)) = job else {
                        break;
                    };
                    tally(name, plant, seed, &counts);
                }
            });
        }
    });
    let counts = counts.into_inner().expect("a tally");
    let mut short = Vec::new();
    for (figure, (held, bounded, records)) in &counts {
        if figure.contains(" fit: ") {
            eprintln!("{figure}: {records} records");
            continue;
        }
        let coverage = *held as f64 / *records as f64;
        eprintln!(
            "{figure:<40} {held:>3} of {records:>3} ({bounded} bounded): {:.0} %",
            100.0 * coverage
        );
        if coverage < COVERAGE {
            short.push(figure.clone());
        }
    }
    assert!(short.is_empty(), "coverage under 90 % for {short:?}");
}
