//! The uncertainty set: how far the real axis may differ from the scenario's plant, the set every
//! optimum the workbench proposes is judged over (the auto-tuner, the co-design, the fastest-move
//! table, a map's cells).
//!
//! A real axis differs from its model by its payload, its belt tension or its temperature: the
//! set is a box of factors on the load mode's stiffness and damping and of a fraction of the load
//! mass, around the nominal plant. Its cases are the nominal plant, the box's corners (where a
//! two-mass axis is worst: its overshoot and ringing are monotonic in each factor over ranges of
//! this size) and seeded random samples inside it (ChaCha8, reproducible), in that order. Only the
//! plant varies; the controllers keep their model, as in the paper's extra-load test.

use rand::{RngExt as _, SeedableRng as _};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::engine::model::plant::PlantConfig;

/// The box of plant mismatches a recommendation must hold over. Allowed ranges:
/// [`super::schema`] (each range contains the nominal plant: a minimum at most 1, or 0 for the
/// load, and a maximum at least that).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct UncertaintyConfig {
    /// Smallest stiffness, as a factor of `plant.stiffness_n_per_m` [-]. Default 0.9, range 0.1
    /// to 1.
    pub stiffness_factor_min: f64,
    /// Largest stiffness factor [-]. Default 1.1, range 1 to 10.
    pub stiffness_factor_max: f64,
    /// Smallest load mass, as a fraction of the nominal load added to it (negative: lighter)
    /// [-]. Default 0, range −0.5 to 0.
    pub load_mass_fraction_min: f64,
    /// Largest load-mass fraction added [-]. Default 0.2 (+20 %), range 0 to 10.
    pub load_mass_fraction_max: f64,
    /// Smallest damping ratio of the load mode, as a factor of `plant.damping_ratio` [-].
    /// Default 0.5, range 0 to 1.
    pub damping_factor_min: f64,
    /// Largest damping factor [-] (the damped ratio is kept within the plant's 2). Default 2,
    /// range 1 to 100.
    pub damping_factor_max: f64,
    /// Random cases drawn inside the box besides the nominal plant and the corners. Default 8,
    /// range 0 to 64.
    pub samples: u8,
    /// Seed of the random cases (ChaCha8): the same seed, the same cases. Default 1.
    pub seed: u8,
}

impl Default for UncertaintyConfig {
    fn default() -> Self {
        Self {
            stiffness_factor_min: 0.9,
            stiffness_factor_max: 1.1,
            load_mass_fraction_min: 0.0,
            load_mass_fraction_max: 0.2,
            damping_factor_min: 0.5,
            damping_factor_max: 2.0,
            samples: 8,
            seed: 1,
        }
    }
}

/// The largest damping ratio a case is given: the schema's bound of `plant.damping_ratio`.
const MAX_DAMPING_RATIO: f64 = 2.0;

/// Where a plant lies in the box: its factors on the nominal plant.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Factors {
    /// Stiffness, as a factor of the nominal [-].
    pub stiffness_factor: f64,
    /// Load mass, as a fraction of the nominal load added to it [-].
    pub load_mass_fraction: f64,
    /// Load-mode damping ratio, as a factor of the nominal [-].
    pub damping_factor: f64,
}

impl Factors {
    /// The nominal plant's: ×1, +0, ×1.
    pub const NOMINAL: Self = Self {
        stiffness_factor: 1.0,
        load_mass_fraction: 0.0,
        damping_factor: 1.0,
    };

    fn of(f: [f64; 3]) -> Self {
        Self {
            stiffness_factor: f[0],
            load_mass_fraction: f[1],
            damping_factor: f[2],
        }
    }

    fn array(self) -> [f64; 3] {
        [
            self.stiffness_factor,
            self.load_mass_fraction,
            self.damping_factor,
        ]
    }

    /// In a few words: "stiffness ×0.92, load +20 %, damping ×0.5".
    #[must_use]
    pub fn describe(&self) -> String {
        format!(
            "stiffness ×{:.3}, load {:+.1} %, damping ×{:.3}",
            self.stiffness_factor,
            100.0 * self.load_mass_fraction,
            self.damping_factor
        )
    }
}

impl UncertaintyConfig {
    /// The three ranges: stiffness factor, load-mass fraction, damping factor.
    fn axes(&self) -> [(f64, f64); 3] {
        [
            (self.stiffness_factor_min, self.stiffness_factor_max),
            (self.load_mass_fraction_min, self.load_mass_fraction_max),
            (self.damping_factor_min, self.damping_factor_max),
        ]
    }

    /// Whether the set is the nominal plant alone (every range a single value, no samples that
    /// could differ).
    #[must_use]
    fn is_nominal(&self) -> bool {
        self.axes().iter().all(|(lo, hi)| lo == hi)
    }

    /// The set's cases around `nominal`: the nominal plant first, then the corners (2 per range
    /// that is not a single value: 8 by default), then the random samples, in a fixed order.
    #[must_use]
    pub fn plants(&self, nominal: &PlantConfig) -> Vec<PlantConfig> {
        self.factors()
            .into_iter()
            .map(|f| self.plant_at(nominal, f))
            .collect()
    }

    /// The plant of the box at `factors` around `nominal` (each factor clamped into its range;
    /// the nominal plant itself at [`Factors::NOMINAL`]).
    #[must_use]
    pub fn plant_at(&self, nominal: &PlantConfig, factors: Factors) -> PlantConfig {
        if factors == Factors::NOMINAL {
            return nominal.clone();
        }
        let [stiffness, load, damping] = factors.array();
        apply(nominal, stiffness, load, damping)
    }

    /// The points of a grid of `points` values on each range that is not a single value (its
    /// ends and evenly between; the nominal value on a closed one), `points` ≥ 2.
    #[must_use]
    pub fn grid(&self, points: usize) -> Vec<Factors> {
        let points = points.max(2);
        let values: Vec<Vec<f64>> = self
            .axes()
            .iter()
            .zip(Factors::NOMINAL.array())
            .map(|(&(lo, hi), nominal)| {
                if lo < hi {
                    (0..points)
                        .map(|i| lo + (hi - lo) * i as f64 / (points - 1) as f64)
                        .collect()
                } else {
                    vec![if (lo..=hi).contains(&nominal) {
                        nominal
                    } else {
                        lo
                    }]
                }
            })
            .collect();
        let mut grid = Vec::new();
        for &k in &values[0] {
            for &m in &values[1] {
                for &z in &values[2] {
                    grid.push(Factors::of([k, m, z]));
                }
            }
        }
        grid
    }

    /// The neighbours of `at` a `step` (a share of each range) up and down each range that is
    /// not a single value, kept inside the box; those that would not move left out.
    #[must_use]
    pub fn neighbours(&self, at: Factors, step: f64) -> Vec<Factors> {
        let axes = self.axes();
        let mut out = Vec::new();
        for (i, &(lo, hi)) in axes.iter().enumerate() {
            if lo >= hi {
                continue;
            }
            for sign in [-1.0, 1.0] {
                let mut f = at.array();
                f[i] = (f[i] + sign * step * (hi - lo)).clamp(lo, hi);
                if f[i] != at.array()[i] {
                    out.push(Factors::of(f));
                }
            }
        }
        out
    }

    /// The factors of the set's cases ([`Self::plants`], in its order).
    #[must_use]
    pub fn factors(&self) -> Vec<Factors> {
        let axes = self.axes();
        let nominal_factors = Factors::NOMINAL.array();
        let mut factors: Vec<[f64; 3]> = vec![nominal_factors];
        let open: Vec<usize> = (0..3).filter(|&i| axes[i].0 < axes[i].1).collect();
        if open.is_empty() {
            return vec![Factors::NOMINAL];
        }
        for corner in 0..(1_usize << open.len()) {
            let mut f = nominal_factors;
            for (bit, &axis) in open.iter().enumerate() {
                let (lo, hi) = axes[axis];
                f[axis] = if corner >> bit & 1 == 0 { lo } else { hi };
            }
            factors.push(f);
        }
        let mut rng = ChaCha8Rng::seed_from_u64(u64::from(self.seed));
        for _ in 0..self.samples {
            factors.push(axes.map(|(lo, hi)| rng.random_range(lo..=hi)));
        }
        factors.into_iter().map(Factors::of).collect()
    }

    /// How many cases [`Self::plants`] gives.
    #[must_use]
    pub fn cases(&self) -> usize {
        let open = self.axes().iter().filter(|(lo, hi)| lo < hi).count();
        if open == 0 {
            1
        } else {
            1 + (1 << open) + usize::from(self.samples)
        }
    }

    /// The set in one line, for captions and reports: "stiffness ×0.9..×1.1, load +0..+20 %,
    /// damping ×0.5..×2; 17 cases (nominal, 8 corners, 8 samples, seed 1)".
    #[must_use]
    pub fn describe(&self) -> String {
        if self.is_nominal() {
            return "the nominal plant alone".to_owned();
        }
        let cases = self.cases();
        let corners = cases - 1 - usize::from(self.samples);
        let percent = |fraction: f64| format!("{:+}", (fraction * 1e5).round() / 1e3);
        format!(
            "stiffness ×{}..×{}, load {}..{} %, damping ×{}..×{}; {cases} cases (nominal, \
             {corners} corners, {} samples, seed {})",
            self.stiffness_factor_min,
            self.stiffness_factor_max,
            percent(self.load_mass_fraction_min),
            percent(self.load_mass_fraction_max),
            self.damping_factor_min,
            self.damping_factor_max,
            self.samples,
            self.seed,
        )
    }
}

/// `nominal` with its stiffness and load-mode damping ratio times `stiffness` and `damping` and
/// its load mass (`m2` with the extra load when on) changed by the fraction `load`: a heavier
/// load carries the difference as extra load (as the paper's test does), a lighter one has its
/// `m2` reduced with the damper `c` kept (its ratio rescaled), since the structure is the same.
fn apply(nominal: &PlantConfig, stiffness: f64, load: f64, damping: f64) -> PlantConfig {
    let mut p = nominal.clone();
    p.stiffness_n_per_m *= stiffness;
    p.damping_ratio = (p.damping_ratio * damping).min(MAX_DAMPING_RATIO);
    let total = nominal.load_mass_kg();
    if load > 0.0 {
        p.extra_load_kg = total - nominal.m2_kg + load * total;
        p.extra_load_on = true;
    } else if load < 0.0 {
        let m2 = (total * (1.0 + load)).max(f64::MIN_POSITIVE);
        p.damping_ratio = (p.damping_ratio * (p.m2_kg / m2).sqrt()).min(MAX_DAMPING_RATIO);
        p.m2_kg = m2;
        p.extra_load_on = false;
    }
    p
}

#[cfg(test)]
mod tests {
    use approx::assert_relative_eq;

    use super::*;

    #[test]
    fn the_default_set_is_the_nominal_plant_its_eight_corners_and_eight_samples() {
        let set = UncertaintyConfig::default();
        let nominal = PlantConfig::default();
        let plants = set.plants(&nominal);
        assert_eq!(plants.len(), 17);
        assert_eq!(set.cases(), 17);
        assert_eq!(plants[0], nominal, "the nominal plant first");
        let k0 = nominal.stiffness_n_per_m;
        let mut corners: Vec<(f64, f64, f64)> = plants[1..9]
            .iter()
            .map(|p| {
                (
                    p.stiffness_n_per_m / k0,
                    p.load_mass_kg() / nominal.m2_kg - 1.0,
                    p.damping_ratio / nominal.damping_ratio,
                )
            })
            .collect();
        corners.sort_by(|a, b| a.partial_cmp(b).expect("finite"));
        let mut expected = Vec::new();
        for k in [0.9, 1.1] {
            for m in [0.0, 0.2] {
                for z in [0.5, 2.0] {
                    expected.push((k, m, z));
                }
            }
        }
        for (got, want) in corners.iter().zip(&expected) {
            assert_relative_eq!(got.0, want.0, epsilon = 1e-12);
            assert_relative_eq!(got.1, want.1, epsilon = 1e-12);
            assert_relative_eq!(got.2, want.2, epsilon = 1e-12);
        }
        for p in &plants[9..] {
            let k = p.stiffness_n_per_m / k0;
            let m = p.load_mass_kg() / nominal.m2_kg - 1.0;
            assert!((0.9..=1.1).contains(&k), "{k}");
            assert!((0.0..=0.2).contains(&m), "{m}");
        }
        assert_eq!(
            plants,
            set.plants(&nominal),
            "seeded: the same cases each time"
        );
        let other = UncertaintyConfig {
            seed: 2,
            ..set.clone()
        };
        assert_ne!(plants[9..], other.plants(&nominal)[9..]);
    }

    #[test]
    fn a_range_of_one_value_has_no_corners_along_it_and_a_point_set_is_the_nominal_plant() {
        let set = UncertaintyConfig {
            damping_factor_min: 1.0,
            damping_factor_max: 1.0,
            samples: 0,
            ..UncertaintyConfig::default()
        };
        assert_eq!(set.plants(&PlantConfig::default()).len(), 5);
        assert_eq!(set.cases(), 5);
        let point = UncertaintyConfig {
            stiffness_factor_min: 1.0,
            stiffness_factor_max: 1.0,
            load_mass_fraction_max: 0.0,
            ..set
        };
        assert!(point.is_nominal());
        assert_eq!(
            point.plants(&PlantConfig::default()),
            [PlantConfig::default()]
        );
        assert_eq!(point.describe(), "the nominal plant alone");
    }

    #[test]
    fn a_heavier_load_is_extra_load_and_a_lighter_one_keeps_the_damper() {
        let nominal = PlantConfig {
            extra_load_on: true,
            extra_load_kg: 5.0,
            ..PlantConfig::default()
        };
        let heavy = apply(&nominal, 1.0, 0.2, 1.0);
        assert_relative_eq!(heavy.load_mass_kg(), 1.2 * 25.0, epsilon = 1e-12);
        assert_relative_eq!(heavy.m2_kg, nominal.m2_kg);
        let light = apply(&nominal, 1.0, -0.2, 1.0);
        assert_relative_eq!(light.load_mass_kg(), 0.8 * 25.0, epsilon = 1e-12);
        assert_relative_eq!(
            light.damping_n_s_per_m(),
            nominal.damping_n_s_per_m(),
            epsilon = 1e-9
        );
        let damped = apply(&nominal, 1.0, 0.0, 100.0);
        assert_relative_eq!(damped.damping_ratio, MAX_DAMPING_RATIO);
    }

    #[test]
    fn the_set_describes_itself() {
        assert_eq!(
            UncertaintyConfig::default().describe(),
            "stiffness ×0.9..×1.1, load +0..+20 %, damping ×0.5..×2; 17 cases (nominal, 8 \
             corners, 8 samples, seed 1)"
        );
    }
}
