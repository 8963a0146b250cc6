//! The flexible two-mass model of eq. 1-2: its parameters and figures ([`TwoMass`]), its exact
//! sampled response, its start from the measured response and its fit. It stands on the shared
//! response and estimate ([`super::response`]) and knows nothing of the chain or of the order a
//! record asks for.
//!
//! **The model is the exact sampled one.** With `D(s) = (m1 s + fv)(m2 s² + c s + k) +
//! m2 s (c s + k)`, the continuous responses are `X1/I = kf·(m2 s² + c s + k)/(s·D)`,
//! `X2/I = kf·(c s + k)/(s·D)` and `A2/I = kf·s·(c s + k)/D`, each times `ωc/(s + ωc)` with a
//! current loop, each held over a sample as the drive holds the current ([`super::sampled`]).
//!
//! **The fit** is Levenberg–Marquardt on the logarithms of `m1, m2, k, c, fv` (all positive),
//! with the force constant, the sample time and the current loop known from the drive; `fv` is
//! held when the band does not determine it.
//!
//! **The start** comes from the peaks of the accelerance `ω²·|X1/I|`: its minimum is the load's
//! mode `√(k/m2)` (the anti-resonance), its maximum the two masses' resonance
//! `√(k·(1/m1 + 1/m2))`, its level above the resonance `kf/m1`; their ratio gives `m1 + m2`.

use std::f64::consts::TAU;

use nalgebra::DMatrix;
use realfft::num_complex::Complex64;

use super::error::FlexibleError;
use super::record::{DriveSetup, OutputSignal};
use super::response::{
    DelayFit, MeasuredResponse, SampledModel, delay_of, fit_delay, fit_logarithms, split_delay,
};
use super::sampled::{Sampled, sampled_response};
use crate::engine::identification::least_squares::{Budget, Covariance, Minimum};
use crate::engine::model::eigen::eigenvalues;
use crate::engine::model::plant::PlantConfig;

/// The two-mass model's physical parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TwoMass {
    /// Motor-side mass `m1` \[kg].
    pub m1_kg: f64,
    /// Load mass `m2` \[kg].
    pub m2_kg: f64,
    /// Spring stiffness `k` [N/m].
    pub stiffness_n_per_m: f64,
    /// Damper `c` [N·s/m].
    pub damper_n_s_per_m: f64,
    /// Viscous friction on the motor side `fv` [N·s/m].
    pub viscous_friction_n_s_per_m: f64,
}

impl TwoMass {
    /// The model of `plant` (its load with the extra load when it is on).
    #[must_use]
    pub fn of(plant: &PlantConfig) -> Self {
        let figures = plant.figures();
        Self {
            m1_kg: plant.m1_kg,
            m2_kg: figures.load_mass_kg,
            stiffness_n_per_m: plant.stiffness_n_per_m,
            damper_n_s_per_m: figures.damping_n_s_per_m,
            viscous_friction_n_s_per_m: plant.viscous_friction_n_s_per_m,
        }
    }

    fn logarithms(&self) -> [f64; 5] {
        [
            self.m1_kg.ln(),
            self.m2_kg.ln(),
            self.stiffness_n_per_m.ln(),
            self.damper_n_s_per_m.ln(),
            self.viscous_friction_n_s_per_m.ln(),
        ]
    }

    /// The model of the parameters' logarithms `[m1, m2, k, c, fv]`, or of the first four with
    /// `fv` held at `fixed_fv`.
    pub(super) fn from_logarithms(theta: &[f64], fixed_fv: f64) -> Self {
        Self {
            m1_kg: theta[0].exp(),
            m2_kg: theta[1].exp(),
            stiffness_n_per_m: theta[2].exp(),
            damper_n_s_per_m: theta[3].exp(),
            viscous_friction_n_s_per_m: theta.get(4).map_or(fixed_fv, |t| t.exp()),
        }
    }

    /// The two masses' free resonance `√(k·(1/m1 + 1/m2))` \[Hz].
    #[must_use]
    pub fn resonance_hz(&self) -> f64 {
        (self.stiffness_n_per_m * (1.0 / self.m1_kg + 1.0 / self.m2_kg)).sqrt() / TAU
    }

    /// The anti-resonance of the motor's response, the load's mode with the motor held,
    /// `√(k/m2)` \[Hz].
    #[must_use]
    pub fn anti_resonance_hz(&self) -> f64 {
        (self.stiffness_n_per_m / self.m2_kg).sqrt() / TAU
    }

    /// The anti-resonance's damping ratio `c/(2·√(k·m2))` [-].
    #[must_use]
    pub fn anti_resonance_damping(&self) -> f64 {
        self.damper_n_s_per_m / (2.0 * (self.stiffness_n_per_m * self.m2_kg).sqrt())
    }

    /// The roots of `D(s)`: the real one of the friction and the resonance's pair; not finite
    /// where they cannot be computed (parameters a trial step drove out of range), so that the
    /// residuals are not either and the step is refused.
    fn denominator_roots(&self) -> [Complex64; 3] {
        let (m1, m2, k, c, fv) = (
            self.m1_kg,
            self.m2_kg,
            self.stiffness_n_per_m,
            self.damper_n_s_per_m,
            self.viscous_friction_n_s_per_m,
        );
        let lead = m1 * m2;
        let b2 = ((m1 + m2) * c + fv * m2) / lead;
        let b1 = ((m1 + m2) * k + fv * c) / lead;
        let b0 = fv * k / lead;
        let companion =
            DMatrix::from_row_slice(3, 3, &[-b2, -b1, -b0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0]);
        match eigenvalues(&companion).as_deref() {
            Some(&[a, b, c]) => [a, b, c],
            _ => [Complex64::new(f64::NAN, f64::NAN); 3],
        }
    }

    /// The resonance's damping ratio, from the complex pair of `D(s)`'s roots [-].
    #[must_use]
    pub fn resonance_damping(&self) -> f64 {
        self.denominator_roots()
            .iter()
            .max_by(|a, b| a.im.abs().total_cmp(&b.im.abs()))
            .map_or(0.0, |root| -root.re / root.norm())
    }

    /// The sampled response of `output` at each of `frequency_hz`, for a drive holding the
    /// current over `sample_time_s` with force constant `kf` and a current loop of bandwidth
    /// `current_loop_hz` (`None`: ideal).
    #[must_use]
    pub fn response(
        &self,
        output: OutputSignal,
        setup: &DriveSetup,
        sample_time_s: f64,
        frequency_hz: &[f64],
    ) -> Vec<Complex64> {
        self.at_lines(output, setup, sample_time_s, frequency_hz)
    }
}

impl SampledModel for TwoMass {
    /// The sampled response of `output` (see [`Sampled`]).
    fn sampled(&self, output: OutputSignal, setup: &DriveSetup, te: f64) -> Sampled {
        let (m2, k, c) = (self.m2_kg, self.stiffness_n_per_m, self.damper_n_s_per_m);
        // The slow real root of D (the friction's `−fv/(m1 + m2)` when lightly damped) apart
        // from the others.
        let mut roots = self.denominator_roots().to_vec();
        // A real cubic has a real root: the slow one is the smallest real root. Sorted by
        // |imaginary part| first, the real ones come before the pair's.
        roots.sort_by(|a, b| {
            let real = |r: &Complex64| r.im.abs() <= 1e-9 * r.norm();
            real(b).cmp(&real(a)).then(a.norm().total_cmp(&b.norm()))
        });
        let mechanics = match output {
            OutputSignal::MotorPosition => vec![k, c, m2],
            OutputSignal::LoadPosition => vec![k, c],
            OutputSignal::LoadAcceleration => vec![0.0, k, c],
        };
        sampled_response(
            &mechanics,
            (roots[0].re, &roots[1..]),
            self.m1_kg * m2,
            output,
            setup,
            te,
        )
    }
}

/// The start of the fit from the accelerance's extremes (see the module's notes).
pub(super) fn start_from_peaks(
    motor: &MeasuredResponse,
    setup: &DriveSetup,
    band: (f64, f64),
) -> Result<TwoMass, FlexibleError> {
    let frf = &motor.frf;
    let lines: Vec<usize> = (0..frf.frequency_hz.len())
        .filter(|&k| motor.used[k])
        .collect();
    let accelerance = |k: usize| frf.response[k].norm() * (TAU * frf.frequency_hz[k]).powi(2);
    let by = |a: &usize, b: &usize| accelerance(*a).total_cmp(&accelerance(*b));
    let (Some(peak), Some(notch)) = (
        lines.iter().copied().max_by(by),
        lines.iter().copied().min_by(by),
    ) else {
        return Err(FlexibleError::LowCoherence {
            from_hz: band.0,
            to_hz: band.1,
            mean: 0.0,
        });
    };
    let at_edge = |k: usize| lines.len() < 8 || k == lines[0] || k == lines[lines.len() - 1];
    let no_mode = |extreme, k: usize, edge| FlexibleError::NoMode {
        from_hz: band.0,
        to_hz: band.1,
        extreme,
        at_hz: frf.frequency_hz[k],
        edge,
    };
    if at_edge(peak) {
        return Err(no_mode(
            "maximum (the resonance)",
            peak,
            "at the band's edge",
        ));
    }
    if at_edge(notch) {
        return Err(no_mode(
            "minimum (the anti-resonance)",
            notch,
            "at the band's edge",
        ));
    }
    if notch > peak {
        return Err(no_mode(
            "minimum (the anti-resonance)",
            notch,
            "above the maximum, where a motor-side response has it below",
        ));
    }
    let kf = setup.force_constant_n_per_a;
    let (f_peak, f_notch) = (frf.frequency_hz[peak], frf.frequency_hz[notch]);
    // The mass line above the resonance: the median accelerance over the lines beyond 1.5× it
    // (or the top fifth of the band).
    let mut above: Vec<f64> = lines
        .iter()
        .filter(|&&k| frf.frequency_hz[k] > 1.5 * f_peak)
        .map(|&k| accelerance(k))
        .collect();
    if above.len() < 4 {
        above = lines[lines.len() * 4 / 5..]
            .iter()
            .map(|&k| accelerance(k))
            .collect();
    }
    above.sort_by(f64::total_cmp);
    let m1 = kf / above[above.len() / 2];
    let total = m1 * (f_peak / f_notch).powi(2);
    let m2 = (total - m1).max(0.05 * m1);
    let k = m2 * (TAU * f_notch).powi(2);
    let c = 2.0 * 0.05 * (k * m2).sqrt();
    // fv from the lowest lines, where X1/I ≈ kf/(jω·(m·jω + fv)): fv = kf·Re(1/(jω·X1/I)).
    let mut low: Vec<f64> = lines
        .iter()
        .take(10)
        .map(|&k| {
            let jw = Complex64::new(0.0, TAU * frf.frequency_hz[k]);
            kf * (1.0 / (jw * frf.response[k])).re
        })
        .collect();
    low.sort_by(f64::total_cmp);
    let fv_floor = 1e-3 * total * TAU * band.0;
    let fv = low.get(low.len() / 2).copied().unwrap_or(0.0).max(fv_floor);
    Ok(TwoMass {
        m1_kg: m1,
        m2_kg: m2,
        stiffness_n_per_m: k,
        damper_n_s_per_m: c,
        viscous_friction_n_s_per_m: fv,
    })
}

/// The two-mass model fitted to a record: its minimum, its parameters' covariance and whether
/// `fv` was held, with the drive's delay when the record shows one.
pub(super) struct TwoMassFit {
    /// The minimum (the delay in samples its last parameter when kept).
    pub(super) minimum: Minimum,
    /// The parameters' logarithms `[m1, m2, k, c, (fv)]`, without the delay.
    pub(super) parameters: Vec<f64>,
    /// The covariance of the minimum's parameters.
    pub(super) covariance: Option<Covariance>,
    /// Whether `fv` was held.
    pub(super) fv_fixed: bool,
    /// The delay fitted with the model.
    pub(super) delay: DelayFit,
}

impl TwoMassFit {
    /// The gradient over the covariance's parameters of a figure whose logarithm has `gradient`
    /// in `[m1, m2, k, c, fv]`: `[m1, m2, k, c, fv]`, `[m1, m2, k, c, fv, τ]`, or with `fv` held
    /// `[m1, m2, k, c, τ, fv]` (the held `fv` padded after the delay).
    pub(super) fn gradient(&self, gradient: [f64; 5]) -> Vec<f64> {
        let mut g = gradient[..4].to_vec();
        match (self.delay.estimate().is_some(), self.fv_fixed) {
            (false, _) => g.push(gradient[4]),
            (true, false) => g.extend([gradient[4], 0.0]),
            (true, true) => g.extend([0.0, gradient[4]]),
        }
        g
    }
}

/// The two-mass model's fit to `responses` from `start` within `budget` (its covariance 5×5
/// without a delay, `fv`'s row and column zero when held at `fixed_fv`), then with the drive's
/// delay from that minimum ([`fit_delay`]), kept when significant.
pub(super) fn fit_two_mass(
    responses: &[MeasuredResponse],
    start: &TwoMass,
    setup: &DriveSetup,
    te: f64,
    fixed_fv: f64,
    budget: Budget<'_>,
) -> TwoMassFit {
    let model_of = |theta: &[f64]| TwoMass::from_logarithms(theta, fixed_fv);
    let run =
        |start: &[f64]| fit_logarithms(responses, (setup, te), (start, false), model_of, budget);
    let mut minimum = run(&start.logarithms());
    let mut covariance = minimum.covariance();
    // fv shows only in the phase below the friction's pole `fv/(m1 + m2)`, often far below
    // the band: undetermined (a bound over 50 %, or driven toward 0), it is held instead.
    let fv_fixed = covariance.as_ref().is_none_or(|c| {
        c.variance(&[0.0, 0.0, 0.0, 0.0, 1.0])
            .is_none_or(|v| 1.96 * v.sqrt() >= 0.5)
    });
    if fv_fixed {
        minimum = run(&start.logarithms()[..4]);
        covariance = minimum.covariance().map(|c| c.padded(1));
    }
    let mut parameters = minimum.parameters.clone();
    let mut delay = fit_delay(responses, (setup, te), &minimum, model_of, budget);
    let mut fv_fixed = fv_fixed;
    // A delay the fit without it could not tell from `fv`'s phase may have held `fv`: with the
    // delay fitted, `fv` is fitted again and kept where the band determines it.
    if let (
        true,
        DelayFit::Kept {
            minimum: delayed, ..
        },
    ) = (fv_fixed, &delay)
    {
        let mut free = delayed.parameters[..4].to_vec();
        free.extend([start.logarithms()[4], delayed.parameters[4]]);
        let refit = fit_logarithms(responses, (setup, te), (&free, true), model_of, budget);
        let determined = refit.covariance().is_some_and(|c| {
            c.variance(&[0.0, 0.0, 0.0, 0.0, 1.0, 0.0])
                .is_some_and(|v| 1.96 * v.sqrt() < 0.5)
        });
        if determined && budget.spent().is_none() {
            let refit_delay = delay_of(refit, te);
            if refit_delay.estimate().is_some() {
                delay = refit_delay;
                fv_fixed = false;
            }
        }
    }
    if let DelayFit::Kept {
        minimum: delayed,
        covariance: delayed_covariance,
        ..
    } = &delay
    {
        minimum = (**delayed).clone();
        parameters = split_delay(&minimum.parameters, true, te).0.to_vec();
        covariance = delayed_covariance.clone();
        if fv_fixed {
            covariance = covariance.map(|c| c.padded(1));
        }
    }
    TwoMassFit {
        minimum,
        parameters,
        covariance,
        fv_fixed,
        delay,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::linear::plant_model;
    use crate::engine::model::plant::{V1, V2, X2};
    use crate::engine::scenario::presets;

    #[test]
    fn the_modal_response_is_the_zero_order_hold_plant_of_the_simulation() {
        for (current_loop, fv) in [(None, 50.0), (Some(300.0), 50.0), (None, 1e-3), (None, 5e3)] {
            let plant = PlantConfig {
                current_loop_bandwidth_hz: current_loop,
                viscous_friction_n_s_per_m: fv,
                ..presets::default_scenario().plant
            };
            let te = 5e-4;
            let mut system = plant_model(&plant, te);
            let model = TwoMass::of(&plant);
            let setup = DriveSetup::of(&plant);
            let frequencies: Vec<f64> = (1..200).map(|i| 0.5 * f64::from(i)).collect();
            let figures = plant.figures();
            let (k, c, m2) = (
                plant.stiffness_n_per_m,
                figures.damping_n_s_per_m,
                figures.load_mass_kg,
            );
            let rows: [(OutputSignal, Vec<(usize, f64)>); 3] = [
                (OutputSignal::MotorPosition, vec![(0, 1.0)]),
                (OutputSignal::LoadPosition, vec![(X2, 1.0)]),
                (
                    OutputSignal::LoadAcceleration,
                    vec![(0, k / m2), (X2, -k / m2), (V1, c / m2), (V2, -c / m2)],
                ),
            ];
            for (output, row) in rows {
                system.c.fill(0.0);
                for (i, v) in row {
                    system.c[(0, i)] = v;
                }
                let modal = model.response(output, &setup, te, &frequencies);
                for (f, h) in frequencies.iter().zip(&modal) {
                    let exact = system.frequency_response(*f).expect("off the poles")[(0, 0)];
                    let error = (h - exact).norm() / exact.norm();
                    assert!(
                        error < 1e-8,
                        "{output:?}, current loop {current_loop:?}, fv {fv}, {f} Hz: {error:e}"
                    );
                }
            }
        }
    }

    #[test]
    fn the_figures_are_the_plants() {
        let plant = presets::default_scenario().plant;
        let model = TwoMass::of(&plant);
        let figures = plant.figures();
        assert!((model.resonance_hz() * TAU - figures.resonance_rad_per_s).abs() < 1e-9);
        assert!((model.anti_resonance_hz() * TAU - figures.load_mode_rad_per_s).abs() < 1e-9);
        assert!((model.anti_resonance_damping() - plant.damping_ratio).abs() < 1e-12);
        // The resonance's damping from the discrete plant's complex poles, `λ = ln(p)/Te`.
        let te = 5e-4;
        let poles = plant_model(&plant, te).a.complex_eigenvalues();
        let pair = poles
            .iter()
            .max_by(|a, b| a.im.abs().total_cmp(&b.im.abs()))
            .expect("four poles");
        let root = pair.ln() / te;
        let expected = -root.re / root.norm();
        assert!(
            (model.resonance_damping() - expected).abs() < 1e-9,
            "{} against {expected}",
            model.resonance_damping()
        );
    }
}
