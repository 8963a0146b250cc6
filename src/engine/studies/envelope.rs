//! Robustness envelopes: the nominal run and a set of plant mismatches around it, with min-max
//! bands of the traces and the worst case of every metric.
//!
//! Only the plant varies; the controllers keep their model, as in the paper's extra-load test.
//! The set is a grid over the ranges or a seeded random sample (ChaCha8, reproducible), and is
//! run in parallel.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use rand::{RngExt as _, SeedableRng as _};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::engine::control::strategy::Strategy;
use crate::engine::error::{ScenarioError, check_range};
use crate::engine::model::plant::PlantConfig;
use crate::engine::run::{Metrics, SimResult, Traces};
use crate::engine::scenario::CheckedScenario;
use crate::engine::scenario::simulate_strategy;

/// The ranges of the mismatches, as factors or fractions of the nominal plant.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MismatchRanges {
    /// Extra load as a fraction of `m2` [-]. Default 0 to 1 (+100 %).
    pub extra_load_fraction: (f64, f64),
    /// Stiffness factor [-]. Default 0.8 to 1.2.
    pub stiffness_factor: (f64, f64),
    /// Damping factor [-]. Default 0.5 to 2.
    pub damping_factor: (f64, f64),
    /// Viscous friction factor [-]. Default 0 to 2.
    pub viscous_factor: (f64, f64),
    /// Dry friction factor [-]. Default 0 to 2.
    pub dry_factor: (f64, f64),
}

impl Default for MismatchRanges {
    fn default() -> Self {
        Self {
            extra_load_fraction: (0.0, 1.0),
            stiffness_factor: (0.8, 1.2),
            damping_factor: (0.5, 2.0),
            viscous_factor: (0.0, 2.0),
            dry_factor: (0.0, 2.0),
        }
    }
}

/// How the mismatches are chosen.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Sampling {
    /// Every combination of `per_axis` values per range (`per_axis⁵` cases).
    Grid {
        /// Values per range (≥ 1; 1 takes the middle).
        per_axis: usize,
    },
    /// `cases` uniform random draws from the ranges with `seed`.
    Random {
        /// Number of cases.
        cases: usize,
        /// Seed of the generator.
        seed: u64,
    },
}

impl Default for Sampling {
    fn default() -> Self {
        Self::Random {
            cases: 200,
            seed: 1,
        }
    }
}

impl MismatchRanges {
    fn axes(&self) -> [(f64, f64); 5] {
        [
            self.extra_load_fraction,
            self.stiffness_factor,
            self.damping_factor,
            self.viscous_factor,
            self.dry_factor,
        ]
    }

    /// Checks that every range is ordered and physical.
    ///
    /// # Errors
    /// The first range out of order or out of bounds.
    fn validate(&self) -> Result<(), ScenarioError> {
        let names = [
            "extra_load_fraction",
            "stiffness_factor",
            "damping_factor",
            "viscous_factor",
            "dry_factor",
        ];
        for (name, (lo, hi)) in names.iter().zip(self.axes()) {
            check_range(&format!("envelope.{name}.0"), lo, 0.0, 10.0, "")?;
            check_range(&format!("envelope.{name}.1"), hi, lo, 10.0, "")?;
        }
        check_range(
            "envelope.stiffness_factor.0",
            self.stiffness_factor.0,
            1e-3,
            10.0,
            "",
        )?;
        Ok(())
    }

    /// The plant with the mismatch `u` (each in 0..=1 across its range) applied.
    fn apply(&self, nominal: &PlantConfig, u: [f64; 5]) -> PlantConfig {
        let at = |(lo, hi): (f64, f64), u: f64| lo + (hi - lo) * u;
        let a = self.axes();
        let mut p = nominal.clone();
        p.extra_load_on = true;
        p.extra_load_kg = at(a[0], u[0]) * nominal.m2_kg
            + if nominal.extra_load_on {
                nominal.extra_load_kg
            } else {
                0.0
            };
        p.stiffness_n_per_m *= at(a[1], u[1]);
        p.damping_ratio *= at(a[2], u[2]);
        p.viscous_friction_n_s_per_m *= at(a[3], u[3]);
        p.dry_friction_n *= at(a[4], u[4]);
        p
    }

    /// The mismatched plants of a sampling, in a fixed order.
    #[must_use]
    fn plants(&self, nominal: &PlantConfig, sampling: Sampling) -> Vec<PlantConfig> {
        match sampling {
            Sampling::Grid { per_axis } => {
                let n = per_axis.max(1);
                let level = |k: usize| {
                    if n == 1 {
                        0.5
                    } else {
                        k as f64 / (n - 1) as f64
                    }
                };
                (0..n.pow(5))
                    .map(|mut index| {
                        let mut u = [0.0; 5];
                        for slot in u.iter_mut().rev() {
                            *slot = level(index % n);
                            index /= n;
                        }
                        self.apply(nominal, u)
                    })
                    .collect()
            }
            Sampling::Random { cases, seed } => {
                let mut rng = ChaCha8Rng::seed_from_u64(seed);
                (0..cases)
                    .map(|_| {
                        let u = [(); 5].map(|()| rng.random_range(0.0..=1.0));
                        self.apply(nominal, u)
                    })
                    .collect()
            }
        }
    }
}

/// Lower and upper bound of a signal at each sample.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TraceBand {
    /// Smallest value over the cases.
    pub min: Vec<f64>,
    /// Largest value over the cases.
    pub max: Vec<f64>,
}

impl TraceBand {
    fn new(n: usize) -> Self {
        Self {
            min: vec![f64::INFINITY; n],
            max: vec![f64::NEG_INFINITY; n],
        }
    }

    fn add(&mut self, values: impl Iterator<Item = f64>) {
        for ((lo, hi), v) in self.min.iter_mut().zip(self.max.iter_mut()).zip(values) {
            *lo = lo.min(v);
            *hi = hi.max(v);
        }
    }

    fn merge(&mut self, other: &Self) {
        for (lo, v) in self.min.iter_mut().zip(&other.min) {
            *lo = lo.min(*v);
        }
        for (hi, v) in self.max.iter_mut().zip(&other.max) {
            *hi = hi.max(*v);
        }
    }
}

/// The three bands being accumulated.
struct Bands {
    motor: TraceBand,
    load: TraceBand,
    current: TraceBand,
}

impl Bands {
    fn new(n: usize) -> Self {
        Self {
            motor: TraceBand::new(n),
            load: TraceBand::new(n),
            current: TraceBand::new(n),
        }
    }

    fn add(&mut self, t: &Traces) {
        self.motor.add((0..t.len()).map(|n| t.tracking_error_m(n)));
        self.load.add((0..t.len()).map(|n| t.deflection_m(n)));
        self.current.add(t.current_a.iter().copied());
    }

    fn merge(&mut self, other: &Self) {
        self.motor.merge(&other.motor);
        self.load.merge(&other.load);
        self.current.merge(&other.current);
    }
}

/// The worst case of each metric over the envelope.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct WorstCase {
    /// Longest cycle time \[s]; `None` when some case did not settle.
    pub cycle_time_s: Option<f64>,
    /// Largest motor overshoot \[m].
    pub motor_overshoot_m: f64,
    /// Largest |static error| \[m].
    pub static_error_m: f64,
    /// Largest load ringing \[m]; `None` when some case ran too short after the move to read it.
    pub load_ringing_m: Option<f64>,
    /// Largest peak current \[A].
    pub peak_current_a: f64,
    /// Cases that did not settle or diverged.
    pub unsettled_cases: usize,
}

/// The nominal run and the bands of its mismatches.
#[derive(Clone, Debug)]
pub struct Envelope {
    /// The nominal run.
    pub nominal: SimResult,
    /// Number of mismatched cases run (fewer than `requested` when cancelled).
    pub cases: usize,
    /// Number of mismatched cases the sampling asked for.
    pub requested: usize,
    /// Whether the run was cancelled: the bands, the worst case and `metrics` then hold the
    /// nominal run and the `cases` that had finished.
    pub cancelled: bool,
    /// Band of the motor tracking error `reference − x1` \[m], on the nominal time base.
    pub motor_error_m: TraceBand,
    /// Band of the load deflection `x2 − x1` \[m].
    pub load_deflection_m: TraceBand,
    /// Band of the current \[A].
    pub current_a: TraceBand,
    /// Worst case of every metric, the nominal included.
    pub worst: WorstCase,
    /// Every case's metrics, in the sampling's order (of the cases run, when cancelled).
    pub metrics: Vec<Metrics>,
}

/// Runs `strategy` on the nominal scenario and on each mismatched plant.
///
/// # Errors
/// Ranges out of bounds, or a tuning that cannot be designed.
pub fn run_envelope(
    scenario: &CheckedScenario,
    strategy: Strategy,
    ranges: &MismatchRanges,
    sampling: Sampling,
) -> Result<Envelope, ScenarioError> {
    let never = AtomicBool::new(false);
    run_envelope_with_progress(scenario, strategy, ranges, sampling, &|_, _| {}, &never)
}

/// As [`run_envelope`], calling `progress(done, total)` from the worker threads after each case,
/// and stopping soon after `cancel` is set: the cases not yet started are skipped, and the envelope
/// of the nominal run and of the cases that finished is returned, marked `cancelled`. The cases run
/// in parallel (rayon) and are folded into the bands as they finish, so memory stays one trace per
/// thread however large the grid; the result does not depend on the order.
///
/// # Errors
/// As [`run_envelope`].
pub fn run_envelope_with_progress(
    scenario: &CheckedScenario,
    strategy: Strategy,
    ranges: &MismatchRanges,
    sampling: Sampling,
    progress: &(dyn Fn(usize, usize) + Sync),
    cancel: &AtomicBool,
) -> Result<Envelope, ScenarioError> {
    ranges.validate()?;
    let nominal = simulate_strategy(scenario, strategy)?;
    let plants = ranges.plants(&scenario.get().plant, sampling);
    let total = plants.len();
    let n = nominal.traces.len();
    let done = AtomicUsize::new(0);
    let empty = || (Bands::new(n), Vec::new());
    let (cases_bands, mut indexed) = plants
        .into_par_iter()
        .enumerate()
        .map(|(i, plant)| {
            if cancel.load(Ordering::Relaxed) {
                return Ok(None);
            }
            let s = scenario.get().with_plant(plant);
            let r = simulate_strategy(&s.check()?, strategy)?;
            progress(done.fetch_add(1, Ordering::Relaxed) + 1, total);
            Ok(Some((i, r)))
        })
        .try_fold(empty, |(mut bands, mut metrics), case| {
            let case: Option<(usize, SimResult)> = case?;
            if let Some((i, r)) = case {
                bands.add(&r.traces);
                metrics.push((i, r.metrics));
            }
            Ok::<_, ScenarioError>((bands, metrics))
        })
        .try_reduce(empty, |(mut a, mut ma), (b, mb)| {
            a.merge(&b);
            ma.extend(mb);
            Ok((a, ma))
        })?;
    indexed.sort_by_key(|(i, _)| *i);
    let mut bands = Bands::new(n);
    bands.add(&nominal.traces);
    bands.merge(&cases_bands);
    let Bands {
        motor,
        load,
        current,
    } = bands;
    let all: Vec<Metrics> = indexed.into_iter().map(|(_, m)| m).collect();
    let everything = || std::iter::once(&nominal.metrics).chain(&all);
    let unsettled_cases = everything().filter(|m| m.cycle_time_s.is_none()).count();
    let worst = WorstCase {
        cycle_time_s: if unsettled_cases == 0 {
            everything().filter_map(|m| m.cycle_time_s).reduce(f64::max)
        } else {
            None
        },
        motor_overshoot_m: everything()
            .map(|m| m.motor_overshoot_m)
            .fold(0.0, f64::max),
        static_error_m: everything()
            .map(|m| m.static_error_m.abs())
            .fold(0.0, f64::max),
        load_ringing_m: everything()
            .map(|m| m.load_ringing_m)
            .try_fold(0.0, |worst: f64, r| r.map(|r| worst.max(r))),
        peak_current_a: everything().map(|m| m.peak_current_a).fold(0.0, f64::max),
        unsettled_cases,
    };
    let cases = all.len();
    Ok(Envelope {
        nominal,
        cases,
        requested: total,
        cancelled: cases < total,
        motor_error_m: motor,
        load_deflection_m: load,
        current_a: current,
        worst,
        metrics: all,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::scenario::presets;

    #[test]
    fn random_sampling_is_reproducible_and_inside_the_ranges() {
        let nominal = PlantConfig::default();
        let ranges = MismatchRanges::default();
        let a = ranges.plants(&nominal, Sampling::Random { cases: 50, seed: 7 });
        assert_eq!(
            a,
            ranges.plants(&nominal, Sampling::Random { cases: 50, seed: 7 }),
            "same seed, same cases"
        );
        assert_ne!(
            a,
            ranges.plants(&nominal, Sampling::Random { cases: 50, seed: 8 }),
            "another seed, other cases"
        );
        for p in &a {
            assert!(
                (0.0..=nominal.m2_kg).contains(&p.extra_load_kg),
                "extra load within +100 % of m2"
            );
            let k = p.stiffness_n_per_m / nominal.stiffness_n_per_m;
            assert!((0.8..=1.2).contains(&k), "stiffness factor {k}");
        }
    }

    #[test]
    fn grid_covers_the_corners() {
        let plants = MismatchRanges::default()
            .plants(&PlantConfig::default(), Sampling::Grid { per_axis: 2 });
        assert_eq!(plants.len(), 32, "2⁵ corners");
        assert!(
            plants
                .iter()
                .any(|p| p.dry_friction_n == 0.0 && p.extra_load_kg == 20.0),
            "a corner"
        );
    }

    #[test]
    fn bands_contain_the_nominal_run_and_worst_case_dominates_it() {
        let checked = presets::default_scenario().check().expect("checks");
        let e = run_envelope(
            &checked,
            Strategy::CascadedPfc,
            &MismatchRanges::default(),
            Sampling::Random { cases: 24, seed: 3 },
        )
        .expect("runs");
        let t = &e.nominal.traces;
        for n in (0..t.len()).step_by(97) {
            let err = t.ref_pos_m[n] - t.motor_pos_m[n];
            assert!(
                e.motor_error_m.min[n] <= err && err <= e.motor_error_m.max[n],
                "nominal inside the band"
            );
        }
        assert!(
            e.worst.load_ringing_m >= e.nominal.metrics.load_ringing_m,
            "worst ≥ nominal"
        );
        assert!(
            e.worst.peak_current_a > e.nominal.metrics.peak_current_a,
            "more load needs more current"
        );
        assert_eq!(e.cases, 24, "every case ran");
    }

    /// The parallel fold gives the same bands and metrics as simulating each case in order, and
    /// reports every case once.
    #[test]
    fn parallel_fold_matches_the_cases_one_by_one_and_reports_progress() {
        let checked = presets::default_scenario().check().expect("checks");
        let ranges = MismatchRanges::default();
        let sampling = Sampling::Random { cases: 12, seed: 5 };
        let calls = AtomicUsize::new(0);
        let last = AtomicUsize::new(0);
        let e = run_envelope_with_progress(
            &checked,
            Strategy::Industrial,
            &ranges,
            sampling,
            &|done, total| {
                assert_eq!(total, 12, "total cases");
                calls.fetch_add(1, Ordering::Relaxed);
                last.fetch_max(done, Ordering::Relaxed);
            },
            &AtomicBool::new(false),
        )
        .expect("runs");
        assert!(!e.cancelled, "not cancelled");
        assert_eq!(calls.load(Ordering::Relaxed), 12, "one report per case");
        assert_eq!(last.load(Ordering::Relaxed), 12, "counts up to the total");
        let mut max_current = e.nominal.traces.current_a.clone();
        for (plant, metrics) in ranges
            .plants(&checked.get().plant, sampling)
            .iter()
            .zip(&e.metrics)
        {
            let s = checked.get().with_plant(plant.clone());
            let r =
                simulate_strategy(&s.check().expect("checks"), Strategy::Industrial).expect("runs");
            assert_eq!(&r.metrics, metrics, "metrics in the sampling's order");
            for (m, c) in max_current.iter_mut().zip(&r.traces.current_a) {
                *m = m.max(*c);
            }
        }
        assert_eq!(
            e.current_a.max, max_current,
            "the band is the pointwise maximum"
        );
    }

    #[test]
    fn a_cancelled_envelope_stops_early_and_returns_the_cases_it_ran() {
        let checked = presets::default_scenario().check().expect("checks");
        let cancel = AtomicBool::new(false);
        let started = AtomicUsize::new(0);
        let e = run_envelope_with_progress(
            &checked,
            Strategy::Industrial,
            &MismatchRanges::default(),
            Sampling::Random {
                cases: 400,
                seed: 2,
            },
            &|_, _| {
                started.fetch_add(1, Ordering::Relaxed);
                cancel.store(true, Ordering::Relaxed);
            },
            &cancel,
        )
        .expect("no error");
        let ran = started.load(Ordering::Relaxed);
        assert!(e.cancelled, "marked cancelled");
        assert!(ran < 400, "cases after the cancel are skipped ({ran} ran)");
        assert_eq!(e.requested, 400, "the cases asked for");
        assert_eq!(e.cases, ran, "every case that finished is counted");
        assert_eq!(e.metrics.len(), ran, "and its metrics kept");
        assert!(
            e.worst.peak_current_a >= e.nominal.metrics.peak_current_a,
            "the worst case covers the nominal run"
        );
        let t = &e.nominal.traces;
        assert!(
            (0..t.len())
                .all(|n| e.current_a.min[n] <= t.current_a[n]
                    && t.current_a[n] <= e.current_a.max[n]),
            "the bands hold the nominal run"
        );
    }
}
