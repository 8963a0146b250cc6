//! The flexible model with more than one mode: a chain of masses `m1 – m2 – … – mN` on springs
//! and dampers, fitted to the frequency response as the two-mass model is ([`super::TwoMass`]),
//! from the same residuals (the folder's `response`) and starting from the two-mass fit. It does
//! not choose how many modes a record asks for.
//!
//! **The model** is the chain's exact sampled response. Its impedance is tridiagonal,
//! `Z(s) = M s² + C s + K` with `fv·s` on the motor's diagonal, so `D(s) = det Z` and the
//! numerators are continuants: the motor's `X1/I = kf·det Z₂..N/det Z`, the last mass's
//! `XN/I = kf·Π(cⱼ s + kⱼ)/det Z`. `D(s) = s·D̃(s)`: the roots of `D̃` are the eigenvalues of
//! the chain written in its springs' deflections and the masses' speeds (`2N − 1` states, the
//! rigid body's translation left out), held over a sample as the two-mass model's (the folder's
//! `sampled`).
//!
//! **The start** comes from the spectra the measured response shows: a chain is fixed by its
//! resonances (the free modes `ω²`), its anti-resonances (the modes with the motor held) and its
//! total mass (Gladwell's inverse problem). The first components of the free modes' shapes follow
//! from the two spectra, `u₀ᵢ² = Πⱼ(μⱼ − λᵢ)/Πₖ≠ᵢ(λₖ − λᵢ)`; Lanczos on `diag(λ)` from `u₀`
//! rebuilds the Jacobi matrix `M^-½·K·M^-½`, whose rigid mode gives the masses (`√mⱼ`) and whose
//! off-diagonal the springs (the folder's `chain_start`).
//!
//! **The fit** is Levenberg–Marquardt on the logarithms of the masses, stiffnesses and dampers,
//! the residual and weights the two-mass fit's; `fv` is held at the two-mass fit's (the rigid
//! body's lines decide it, not the modes). Its information criterion over the same residuals,
//! `L·ln(RSS/L) + p·ln(L)` for `L` residuals and `p` parameters, compares it with the two-mass fit.

use std::f64::consts::TAU;

use nalgebra::DMatrix;
use realfft::num_complex::Complex64;

use super::chain_start::{from_spectra, interlaced};
use super::record::{DriveSetup, OutputSignal};
use super::response::{
    DelayFit, Estimate, MeasuredResponse, SampledModel, bias_factor, fit_delay, fit_logarithms,
    information, residual_rms,
};
use super::sampled::{Sampled, multiply, sampled_response};
use super::two_mass::TwoMass;
use crate::engine::identification::least_squares::Budget;
use crate::engine::model::eigen::eigenvalues;
use crate::engine::model::plant::{ChainMass, MAX_CHAIN, Mode, PlantConfig, Structure};

/// A chain of masses on springs and dampers, from the motor on.
#[derive(Clone, Debug, PartialEq)]
pub struct Chain {
    /// The masses from the motor along the chain \[kg].
    pub masses_kg: Vec<f64>,
    /// The springs between neighbours, `springs[j]` between masses `j` and `j + 1`: stiffness
    /// [N/m] and damper [N·s/m].
    pub springs: Vec<(f64, f64)>,
    /// Viscous friction on the motor [N·s/m].
    pub viscous_friction_n_s_per_m: f64,
    /// The mass a load signal measures, 1-based from the motor (2 to the last); `None`: the last
    /// (as [`PlantConfig::end_effector_mass`]).
    pub load_mass: Option<usize>,
}

impl Chain {
    /// The chain of `plant`, as carried (the extra load on `m2` when it is on).
    #[must_use]
    pub fn of(plant: &PlantConfig) -> Self {
        let structure = plant.structure(true);
        Self {
            masses_kg: structure.masses,
            springs: structure.springs,
            viscous_friction_n_s_per_m: plant.viscous_friction_n_s_per_m,
            load_mass: plant.end_effector_mass,
        }
    }

    /// The number of modes: one per spring.
    #[must_use]
    fn modes(&self) -> usize {
        self.springs.len()
    }

    /// `plant` with this chain's mechanics: the masses (`m2` less the extra load when it is on),
    /// the springs, each damper as the damping ratio the scenario defines, and `fv`. The end
    /// effector becomes the mass the load signal measures ([`Self::load_mass`]; the last by
    /// default).
    #[must_use]
    pub fn applied_to(&self, plant: &PlantConfig) -> PlantConfig {
        let extra = if plant.extra_load_on {
            plant.extra_load_kg
        } else {
            0.0
        };
        let m2 = (self.masses_kg[1] - extra).max(1e-3);
        let zeta = |(k, c): (f64, f64), m: f64| c / (2.0 * (k * m).sqrt());
        PlantConfig {
            m1_kg: self.masses_kg[0],
            m2_kg: m2,
            stiffness_n_per_m: self.springs[0].0,
            damping_ratio: zeta(self.springs[0], m2),
            viscous_friction_n_s_per_m: self.viscous_friction_n_s_per_m,
            chain: self.springs[1..]
                .iter()
                .zip(&self.masses_kg[2..])
                .map(|(&spring, &m)| ChainMass {
                    mass_kg: m,
                    stiffness_n_per_m: spring.0,
                    damping_ratio: zeta(spring, m),
                })
                .collect(),
            end_effector_mass: self.load_mass.filter(|&m| m < self.masses_kg.len()),
            ..plant.clone()
        }
    }

    /// The free modes (the resonances) and the modes with the motor held (the anti-resonances).
    #[must_use]
    pub fn spectra(&self) -> (Vec<Mode>, Vec<Mode>) {
        let structure = Structure {
            masses: self.masses_kg.clone(),
            springs: self.springs.clone(),
            end_effector: self.masses_kg.len() - 1,
        };
        (structure.free_modes(), structure.clamped_modes())
    }

    /// The logarithms of the fitted parameters: masses, stiffnesses, dampers.
    fn logarithms(&self) -> Vec<f64> {
        self.masses_kg
            .iter()
            .copied()
            .chain(self.springs.iter().map(|s| s.0))
            .chain(self.springs.iter().map(|s| s.1))
            .map(f64::ln)
            .collect()
    }

    /// The chain of `theta` ([`Self::logarithms`]) for `masses` masses, `fv` held at `fv`, the load
    /// signal on the last mass.
    fn from_logarithms(theta: &[f64], masses: usize, fv: f64) -> Self {
        let n = masses - 1;
        Self {
            masses_kg: theta[..masses].iter().map(|t| t.exp()).collect(),
            springs: (0..n)
                .map(|j| (theta[masses + j].exp(), theta[masses + n + j].exp()))
                .collect(),
            viscous_friction_n_s_per_m: fv,
            load_mass: None,
        }
    }

    /// The roots of `D̃(s) = D(s)/s`: the eigenvalues of the chain in its deflections and speeds.
    /// The slow real one (the friction's), then the others.
    fn roots(&self) -> (f64, Vec<Complex64>) {
        let n = self.masses_kg.len();
        // States: the speeds v0..v(n−1), then the deflections u_j = x(j+1) − x(j).
        let dim = 2 * n - 1;
        let mut a = DMatrix::zeros(dim, dim);
        for (j, &(k, c)) in self.springs.iter().enumerate() {
            let u = n + j;
            a[(u, j + 1)] = 1.0;
            a[(u, j)] = -1.0;
            // The spring pulls mass j forward and mass j + 1 back.
            for (mass, sign) in [(j, 1.0), (j + 1, -1.0)] {
                let m = self.masses_kg[mass];
                a[(mass, u)] += sign * k / m;
                a[(mass, j + 1)] += sign * c / m;
                a[(mass, j)] -= sign * c / m;
            }
        }
        a[(0, 0)] -= self.viscous_friction_n_s_per_m / self.masses_kg[0];
        // Not finite where they cannot be computed (a trial step's extreme parameters): the
        // residuals are not either, and the step is refused.
        let mut roots: Vec<Complex64> =
            eigenvalues(&a).unwrap_or_else(|| vec![Complex64::new(f64::NAN, f64::NAN); dim]);
        let real = |r: &Complex64| r.im.abs() <= 1e-9 * r.norm().max(1e-300);
        roots.sort_by(|a, b| real(b).cmp(&real(a)).then(a.norm().total_cmp(&b.norm())));
        let slow = roots.remove(0).re;
        (slow, roots)
    }

    /// The sampled response of `output` (the last mass's for a load signal) at each of
    /// `frequency_hz`, for the drive `setup` holding the current over `sample_time_s`.
    #[cfg(test)]
    #[must_use]
    fn response(
        &self,
        output: OutputSignal,
        setup: &DriveSetup,
        sample_time_s: f64,
        frequency_hz: &[f64],
    ) -> Vec<Complex64> {
        self.at_lines(output, setup, sample_time_s, frequency_hz)
    }

    /// The numerator of `output`'s response, without `kf`: the continuant `det Z₂..N` for the
    /// motor; for the load signal's mass `j` ([`Self::load_mass`]) `Π_{i<j}(cᵢ s + kᵢ)` times the
    /// continuant `det Z_{j+1..N}` of the masses behind it (1 for the last), times `s` for its
    /// acceleration over `D̃`.
    fn numerator(&self, output: OutputSignal) -> Vec<f64> {
        let n = self.masses_kg.len();
        match output {
            OutputSignal::MotorPosition => self.continuant_from(1),
            OutputSignal::LoadPosition | OutputSignal::LoadAcceleration => {
                let load = self.load_mass.map_or(n - 1, |m| m.clamp(2, n) - 1);
                let product = self.springs[..load]
                    .iter()
                    .fold(vec![1.0], |p, &(k, c)| multiply(&p, &[k, c]));
                let position = multiply(&product, &self.continuant_from(load + 1));
                if output == OutputSignal::LoadAcceleration {
                    multiply(&position, &[0.0, 1.0])
                } else {
                    position
                }
            }
        }
    }

    /// The continuant `det Z_{first..N}` of the masses from `first` (0-based) to the last, each
    /// diagonal `mⱼ s² + (cⱼ₋₁ + cⱼ) s + kⱼ₋₁ + kⱼ`; 1 beyond the last mass.
    fn continuant_from(&self, first: usize) -> Vec<f64> {
        let n = self.masses_kg.len();
        if first >= n {
            return vec![1.0];
        }
        let diagonal = |j: usize| {
            let before = j.checked_sub(1).map_or((0.0, 0.0), |i| self.springs[i]);
            let after = self.springs.get(j).copied().unwrap_or((0.0, 0.0));
            vec![before.0 + after.0, before.1 + after.1, self.masses_kg[j]]
        };
        // T_j = z_j·T_(j+1) − b_j²·T_(j+2) from the last mass back to `first`.
        let (mut next, mut current) = (vec![1.0], diagonal(n - 1));
        for j in (first..n - 1).rev() {
            let (k, c) = self.springs[j];
            let coupling = multiply(&[k, c], &[k, c]);
            let t = subtract(
                &multiply(&diagonal(j), &current),
                &multiply(&coupling, &next),
            );
            next = current;
            current = t;
        }
        current
    }
}

impl SampledModel for Chain {
    /// The sampled response of `output` (see [`super::sampled`]).
    fn sampled(&self, output: OutputSignal, setup: &DriveSetup, te: f64) -> Sampled {
        let (slow, fast) = self.roots();
        sampled_response(
            &self.numerator(output),
            (slow, &fast),
            self.masses_kg.iter().product(),
            output,
            setup,
            te,
        )
    }
}

/// The difference of two polynomials, coefficients from the constant term up.
fn subtract(a: &[f64], b: &[f64]) -> Vec<f64> {
    (0..a.len().max(b.len()))
        .map(|i| a.get(i).unwrap_or(&0.0) - b.get(i).unwrap_or(&0.0))
        .collect()
}

/// The most modes a fitted chain has: four, the plant's.
pub const MAX_MODES: usize = MAX_CHAIN + 1;

/// A chain fitted to a measured response, its figures with their 95 % bounds.
#[derive(Clone, Debug, PartialEq)]
pub struct ChainFit {
    /// The fitted chain (`fv` held at the two-mass fit's).
    pub model: Chain,
    /// The masses from the motor along the chain \[kg].
    pub masses_kg: Vec<Estimate>,
    /// Their sum, the moving mass \[kg]: determined where the split between them may not be.
    pub total_mass_kg: Estimate,
    /// The springs' stiffnesses [N/m].
    pub stiffness_n_per_m: Vec<Estimate>,
    /// The springs' dampers [N·s/m].
    pub dampers_n_s_per_m: Vec<Estimate>,
    /// The resonances, the free modes \[Hz], lowest first.
    pub resonances_hz: Vec<Estimate>,
    /// The anti-resonances, the modes with the motor held \[Hz], lowest first.
    pub anti_resonances_hz: Vec<Estimate>,
    /// Each anti-resonance's damping ratio [-].
    pub anti_resonance_damping: Vec<f64>,
    /// RMS over the used lines of `|ln(model/measured)|` [-], as the two-mass fit's.
    pub residual_rms: f64,
    /// The Bayesian information criterion of the fit, `L·ln(RSS/L) + p·ln(L)` over its `L` weighted residuals: the
    /// lower, the better the order.
    pub information: f64,
    /// Iterations of the fit.
    pub iterations: usize,
    /// Whether the fit converged.
    pub converged: bool,
    /// The model's response at each measured response's lines.
    pub model_responses: Vec<Vec<Complex64>>,
    /// The drive's pure delay fitted with the chain \[s], ≥ 0; `None` where the record shows
    /// none (its 95 % interval holds 0: left out, the chain fitted without it).
    pub delay_s: Option<Estimate>,
}

impl ChainFit {
    /// The number of modes.
    #[must_use]
    pub fn modes(&self) -> usize {
        self.model.modes()
    }

    /// The fitted figures as rows: name, and value with unit and 95 % bound.
    #[must_use]
    pub fn rows(&self) -> Vec<(String, String)> {
        let mut rows = Vec::new();
        for (j, m) in self.masses_kg.iter().enumerate() {
            rows.push((format!("mass m{}", j + 1), m.text(3, "kg")));
        }
        for (j, (k, c)) in self
            .stiffness_n_per_m
            .iter()
            .zip(&self.dampers_n_s_per_m)
            .enumerate()
        {
            rows.push((
                format!("stiffness k{} (m{} – m{})", j + 1, j + 1, j + 2),
                k.text(0, "N/m"),
            ));
            rows.push((format!("damper c{}", j + 1), c.text(3, "N·s/m")));
        }
        for (j, r) in self.resonances_hz.iter().enumerate() {
            rows.push((format!("resonance {}", j + 1), r.text(4, "Hz")));
        }
        for (j, (a, z)) in self
            .anti_resonances_hz
            .iter()
            .zip(&self.anti_resonance_damping)
            .enumerate()
        {
            rows.push((
                format!("anti-resonance {}", j + 1),
                format!("{}, ζ {z:.4} (a mode with the motor held)", a.text(4, "Hz")),
            ));
        }
        rows
    }
}

/// The chains of `modes` modes to start a fit from: the measured spectra and the two-mass fit's
/// total mass through [`from_spectra`] (when they give one), and the two-mass model with light
/// masses behind it on the further anti-resonances; each with its dampers at 3 % and `fv` the
/// two-mass fit's. Two starts, because a mode the motor hardly sees leaves the spectra's chain
/// and its mirror image (the light mass and the heavy one swapped) nearly the same response.
fn starts(
    modes: usize,
    two_mass: &TwoMass,
    resonances_hz: &[f64],
    anti_resonances_hz: &[f64],
) -> Vec<Chain> {
    let (r, a) = interlaced(modes, resonances_hz, anti_resonances_hz);
    let total = two_mass.m1_kg + two_mass.m2_kg;
    let behind = {
        let mut masses = vec![two_mass.m1_kg, two_mass.m2_kg];
        let mut stiffness = vec![two_mass.stiffness_n_per_m];
        for f in &a[1..] {
            let m = 0.1 * two_mass.m2_kg;
            masses.push(m);
            stiffness.push(m * (TAU * f).powi(2));
        }
        (masses, stiffness)
    };
    from_spectra(total, &r, &a)
        .into_iter()
        .chain([behind])
        .map(|(masses_kg, stiffness)| chain_of(two_mass, masses_kg, &stiffness))
        .collect()
}

/// The chain of `masses_kg` on `stiffness`, its dampers at 3 % and `fv` `two_mass`'s.
fn chain_of(two_mass: &TwoMass, masses_kg: Vec<f64>, stiffness: &[f64]) -> Chain {
    let springs = stiffness
        .iter()
        .zip(&masses_kg[1..])
        .map(|(&k, &m)| (k, 2.0 * 0.03 * (k * m).sqrt()))
        .collect();
    Chain {
        masses_kg,
        springs,
        viscous_friction_n_s_per_m: two_mass.viscous_friction_n_s_per_m,
        load_mass: None,
    }
}

/// The gradient of each mode's log-frequency in the parameters' logarithms `theta` (of a chain of
/// `masses` masses, `fv` held), by forward differences: the free modes', then the held modes'.
fn mode_slopes(theta: &[f64], masses: usize, fv: f64) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
    let step = 1e-6;
    let (free, held) = Chain::from_logarithms(theta, masses, fv).spectra();
    let mut slopes = (
        vec![vec![0.0; theta.len()]; free.len()],
        vec![vec![0.0; theta.len()]; held.len()],
    );
    for i in 0..theta.len() {
        let mut shifted = theta.to_vec();
        shifted[i] += step;
        let (f, h) = Chain::from_logarithms(&shifted, masses, fv).spectra();
        for (out, (moved, at)) in [(&mut slopes.0, (&f, &free)), (&mut slopes.1, (&h, &held))] {
            for (row, (s, a)) in out.iter_mut().zip(moved.iter().zip(at.iter())) {
                row[i] = (s.frequency_hz / a.frequency_hz).ln() / step;
            }
        }
    }
    slopes
}

/// Fits a chain of `modes` modes to `responses`, from the measured spectra and the two-mass fit
/// `two_mass` (whose `fv` it holds), within `budget`.
#[must_use]
pub(super) fn fit(
    responses: &[MeasuredResponse],
    modes: usize,
    two_mass: &TwoMass,
    measured: (&[f64], &[f64]),
    (setup, te, load_mass): (&DriveSetup, f64, Option<usize>),
    budget: Budget<'_>,
) -> ChainFit {
    let starts = starts(modes, two_mass, measured.0, measured.1);
    let masses = modes + 1;
    let fv = two_mass.viscous_friction_n_s_per_m;
    let model_of = |theta: &[f64]| Chain {
        load_mass,
        ..Chain::from_logarithms(theta, masses, fv)
    };
    // The fit from each start; the lower cost kept.
    let mut minimum = starts
        .iter()
        .map(|start| {
            fit_logarithms(
                responses,
                (setup, te),
                (&start.logarithms(), false),
                model_of,
                budget,
            )
        })
        .min_by(|a, b| a.sum_of_squares().total_cmp(&b.sum_of_squares()))
        .expect("at least one start");
    let mut covariance = minimum.covariance();
    let delay = fit_delay(responses, (setup, te), &minimum, model_of, budget);
    if let DelayFit::Kept {
        minimum: delayed,
        covariance: delayed_covariance,
        ..
    } = &delay
    {
        // The delay is the last parameter: no figure of the chain's has a gradient in it.
        minimum = (**delayed).clone();
        covariance = delayed_covariance.clone();
    }
    let model = model_of(&minimum.parameters);
    let widening = bias_factor(&minimum.residuals);
    let count = minimum.parameters.len();
    let direct = |i: usize, value: f64| {
        let mut g = vec![0.0; count];
        g[i] = 1.0;
        Estimate::from_covariance(value, covariance.as_ref(), &g).widened(widening)
    };
    let n = masses - 1;
    let masses_kg = (0..masses).map(|i| direct(i, model.masses_kg[i])).collect();
    let total: f64 = model.masses_kg.iter().sum();
    let mut share = vec![0.0; count];
    for (g, m) in share.iter_mut().zip(&model.masses_kg) {
        *g = m / total;
    }
    let total_mass_kg =
        Estimate::from_covariance(total, covariance.as_ref(), &share).widened(widening);
    let stiffness_n_per_m = (0..n)
        .map(|j| direct(masses + j, model.springs[j].0))
        .collect();
    let dampers_n_s_per_m = (0..n)
        .map(|j| direct(masses + n + j, model.springs[j].1))
        .collect();
    let (free, held) = model.spectra();
    let (free_slopes, held_slopes) = mode_slopes(&minimum.parameters, masses, fv);
    let estimates = |modes: &[Mode], slopes: &[Vec<f64>]| -> Vec<Estimate> {
        modes
            .iter()
            .zip(slopes)
            .map(|(mode, g)| {
                Estimate::from_covariance(mode.frequency_hz, covariance.as_ref(), g)
                    .widened(widening)
            })
            .collect()
    };
    let resonances_hz = estimates(&free, &free_slopes);
    let anti_resonances_hz = estimates(&held, &held_slopes);
    let model_responses = model.model_responses(responses, setup, te, delay.seconds());
    ChainFit {
        masses_kg,
        total_mass_kg,
        stiffness_n_per_m,
        dampers_n_s_per_m,
        resonances_hz,
        anti_resonance_damping: held.iter().map(|m| m.damping_ratio).collect(),
        anti_resonances_hz,
        residual_rms: residual_rms(responses, &model_responses),
        information: information(&minimum),
        iterations: minimum.iterations,
        converged: minimum.converged,
        model_responses,
        model,
        delay_s: delay.estimate(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::linear::plant_model;

    const TE: f64 = 5e-4;

    fn setup(plant: &PlantConfig) -> DriveSetup {
        DriveSetup {
            force_constant_n_per_a: plant.force_constant_n_per_a,
            current_loop_bandwidth_hz: plant.current_loop_bandwidth_hz,
            current_limit_a: None,
            viscous_friction_n_s_per_m: None,
        }
    }

    fn frequencies() -> Vec<f64> {
        (1..300).map(|i| 0.5 * f64::from(i)).collect()
    }

    fn largest_gap(a: &[Complex64], b: &[Complex64]) -> f64 {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).norm() / y.norm())
            .fold(0.0, f64::max)
    }

    fn three_masses() -> PlantConfig {
        PlantConfig {
            chain: vec![ChainMass {
                mass_kg: 5.0,
                stiffness_n_per_m: 2.5e5,
                damping_ratio: 0.02,
            }],
            current_loop_bandwidth_hz: Some(800.0),
            ..PlantConfig::default()
        }
    }

    #[test]
    fn a_chain_of_two_masses_responds_as_the_two_mass_model() {
        let plant = PlantConfig::default();
        let f = frequencies();
        for output in [
            OutputSignal::MotorPosition,
            OutputSignal::LoadPosition,
            OutputSignal::LoadAcceleration,
        ] {
            let chain = Chain::of(&plant).response(output, &setup(&plant), TE, &f);
            let two = TwoMass::of(&plant).response(output, &setup(&plant), TE, &f);
            let gap = largest_gap(&chain, &two);
            assert!(gap < 1e-9, "{output:?}: {gap:e}");
        }
    }

    #[test]
    fn a_chain_responds_as_the_plants_sampled_model() {
        for plant in [three_masses(), {
            let mut p = three_masses();
            p.chain.push(ChainMass {
                mass_kg: 1.0,
                stiffness_n_per_m: 6e5,
                damping_ratio: 0.05,
            });
            p.current_loop_bandwidth_hz = None;
            p
        }] {
            let f = frequencies();
            let model = plant_model(&plant, TE);
            let exact: Vec<Complex64> = f
                .iter()
                .map(|&f| {
                    let h = model.frequency_response(f).expect("regular")[(0, 0)];
                    Complex64::new(h.re, h.im)
                })
                .collect();
            let chain =
                Chain::of(&plant).response(OutputSignal::MotorPosition, &setup(&plant), TE, &f);
            let gap = largest_gap(&chain, &exact);
            assert!(gap < 1e-8, "{} masses: {gap:e}", plant.masses());
        }
    }

    #[test]
    fn the_load_signal_of_any_mass_is_the_plants_end_effector() {
        // The plant's second output is its end effector's position: on each mass in turn.
        let mut four = three_masses();
        four.chain.push(ChainMass {
            mass_kg: 1.0,
            stiffness_n_per_m: 6e5,
            damping_ratio: 0.05,
        });
        for plant in [three_masses(), four] {
            for mass in 2..=plant.masses() {
                let plant = PlantConfig {
                    end_effector_mass: Some(mass),
                    ..plant.clone()
                };
                let f = frequencies();
                let model = crate::engine::linear::plant_model_with_forces(&plant, TE);
                let exact: Vec<Complex64> = f
                    .iter()
                    .map(|&f| {
                        let h = model.frequency_response(f).expect("regular")[(1, 0)];
                        Complex64::new(h.re, h.im)
                    })
                    .collect();
                let chain = Chain::of(&plant);
                assert_eq!(chain.load_mass, Some(mass), "the chain's load mass");
                let load = chain.response(OutputSignal::LoadPosition, &setup(&plant), TE, &f);
                let gap = largest_gap(&load, &exact);
                assert!(gap < 1e-8, "m{mass} of {}: {gap:e}", plant.masses());
                let motor = chain.response(OutputSignal::MotorPosition, &setup(&plant), TE, &f);
                let exact_motor: Vec<Complex64> = f
                    .iter()
                    .map(|&f| {
                        let h = model.frequency_response(f).expect("regular")[(0, 0)];
                        Complex64::new(h.re, h.im)
                    })
                    .collect();
                let gap = largest_gap(&motor, &exact_motor);
                assert!(gap < 1e-8, "motor, sensor on m{mass}: {gap:e}");
            }
        }
    }

    #[test]
    fn the_spectra_and_the_total_mass_give_the_chain_back() {
        let chains: [&[(f64, f64)]; 3] = [
            &[(5.0, 2.5e5)],
            &[(5.0, 2.5e5), (2.0, 4e5)],
            &[(5.0, 2.5e5), (2.0, 4e5), (1.0, 6e5)],
        ];
        for tail in chains {
            let plant = PlantConfig {
                damping_ratio: 0.0,
                chain: tail
                    .iter()
                    .map(|&(mass_kg, stiffness_n_per_m)| ChainMass {
                        mass_kg,
                        stiffness_n_per_m,
                        damping_ratio: 0.0,
                    })
                    .collect(),
                ..PlantConfig::default()
            };
            let hz = |modes: Vec<Mode>| modes.iter().map(|m| m.frequency_hz).collect::<Vec<_>>();
            let (masses, stiffness) = from_spectra(
                plant.rigid_mass_kg(),
                &hz(plant.free_modes()),
                &hz(plant.clamped_modes(true)),
            )
            .expect("interlaced spectra");
            let chain = Chain::of(&plant);
            for (got, want) in masses.iter().zip(&chain.masses_kg) {
                assert!((got / want - 1.0).abs() < 1e-6, "mass {got} against {want}");
            }
            for (got, want) in stiffness.iter().zip(&chain.springs) {
                assert!(
                    (got / want.0 - 1.0).abs() < 1e-6,
                    "spring {got} against {}",
                    want.0
                );
            }
        }
        assert!(
            from_spectra(50.0, &[10.0, 30.0], &[12.0, 20.0]).is_none(),
            "not interlaced"
        );
    }
}
