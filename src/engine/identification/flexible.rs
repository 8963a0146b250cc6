//! The flexible two-mass model of eq. 1-2 identified from a frequency-response experiment.
//!
//! The response from the current to the motor position (and to the load, when a load position
//! or acceleration is recorded) is estimated from the record ([`super::frf`]: from the
//! excitation when the record has it, so that a closed-loop record is not biased by its loop).
//! Then `m1, m2, k, c, fv` are fitted to it by Levenberg–Marquardt ([`super::least_squares`]),
//! on the logarithms of the parameters (all positive), with the force constant, the sample time
//! and the current loop known from the drive.
//!
//! **The model is the exact sampled one.** With `D(s) = (m1 s + fv)(m2 s² + c s + k) +
//! m2 s (c s + k)`, the continuous responses are `X1/I = kf·(m2 s² + c s + k)/(s·D)`,
//! `X2/I = kf·(c s + k)/(s·D)` and `A2/I = kf·s·(c s + k)/D`, each times `ωc/(s + ωc)` with a
//! current loop. Written as a sum of modes `Rᵢ/(s − λᵢ)`, each is held over a sample as the
//! drive holds the current, `Rᵢ·(e^{λᵢTe} − 1)/λᵢ / (z − e^{λᵢTe})`: the response of the
//! simulation's zero-order-hold plant to the last bit, with the half-sample delay of the hold
//! and its magnitude droop, where `G(jω)·e^{−jωTe/2}` would be off by `(ωTe)²/12` at the top
//! of the band. For a position, the integrator and the friction's slow pole `a ≈ −fv/(m1 + m2)`
//! are held together as one rigid body `(α + β·s)/(s·(s − a))`: apart, their residues `±kf/fv`
//! would cancel to a part in `kf/(fv·|X1/I|)` and the friction's effect drown in rounding.
//!
//! **The residual** of a line is the complex logarithm of model over measurement, its real part
//! the log of the magnitude ratio and its imaginary part the phase difference, weighted by the
//! inverse of the estimate's standard deviation, `√(2·n·γ²/(1 − γ²))` for `n` averages and the
//! coherence `γ²` (capped at 0.999). A resonance and a notch then weigh as much as the mass
//! lines between them, and a noisy line less. The parameters' 95 % bounds are `1.96` standard
//! errors from the fit's covariance (in logarithms, hence relative), the derived figures' by the
//! same covariance through their gradients.
//!
//! **The start** comes from the peaks of the accelerance `ω²·|X1/I|`: its minimum is the load's
//! mode `√(k/m2)` (the anti-resonance), its maximum the two masses' resonance
//! `√(k·(1/m1 + 1/m2))`, its level above the resonance `kf/m1`; their ratio gives `m1 + m2`.

use std::f64::consts::TAU;

use nalgebra::Matrix3;
use realfft::num_complex::Complex64;
use thiserror::Error;

use super::chain::{self, ChainFit, MAX_MODES};
use super::frf::{self, Frf, FrfError, OutputKind};
use super::least_squares::{self, Options};
use super::measured::MeasuredTrace;
use crate::engine::linear::AxisResponse;
use crate::engine::model::plant::{Mode, PlantConfig};

/// What the drive tells about itself, known to the fit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DriveSetup {
    /// Motor force constant `kf` [N/A], > 0: the masses are in its units.
    pub force_constant_n_per_a: f64,
    /// The current loop's bandwidth as a first-order lag \[Hz]; `None` for an ideal one.
    pub current_loop_bandwidth_hz: Option<f64>,
    /// The drive's current limit \[A], to find the samples where the current was clipped;
    /// `None` when unknown.
    pub current_limit_a: Option<f64>,
    /// The motor side's viscous friction when known otherwise (the rigid fit of a move, the
    /// scenario) [N·s/m]: `fv` is held at it (or at 0 when `None`) when the band does not
    /// determine it.
    pub viscous_friction_n_s_per_m: Option<f64>,
}

impl DriveSetup {
    /// The drive of `plant`.
    #[must_use]
    pub fn of(plant: &PlantConfig) -> Self {
        Self {
            force_constant_n_per_a: plant.force_constant_n_per_a,
            current_loop_bandwidth_hz: plant.current_loop_bandwidth_hz,
            current_limit_a: Some(plant.current_limit_a),
            viscous_friction_n_s_per_m: Some(plant.viscous_friction_n_s_per_m),
        }
    }
}

/// A load signal of the record.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LoadSignal<'a> {
    /// The load position \[m].
    Position(&'a [f64]),
    /// The load acceleration [m/s²], as an accelerometer on the load reads it.
    Acceleration(&'a [f64]),
}

/// A recorded experiment, every column sampled every `sample_time_s`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Record<'a> {
    /// Sample time `Te` \[s].
    pub sample_time_s: f64,
    /// The excitation added to the current reference \[A]: the estimate's reference signal.
    /// Without it the response is estimated from the current itself, which is biased in closed
    /// loop.
    pub excitation_a: Option<&'a [f64]>,
    /// The current the drive applied \[A].
    pub current_a: &'a [f64],
    /// The motor position \[m].
    pub motor_pos_m: &'a [f64],
    /// A load signal, when one is recorded.
    pub load: Option<LoadSignal<'a>>,
}

impl<'a> Record<'a> {
    /// The record of a measured trace: its sample time the mean step, its excitation, current,
    /// motor position and load signal (the position when both are mapped).
    ///
    /// # Errors
    /// [`FlexibleError::NoCurrent`] without a current column, [`FlexibleError::UnevenSampling`]
    /// when a step differs from the mean by more than 1 %.
    pub fn of_trace(trace: &'a MeasuredTrace) -> Result<Self, FlexibleError> {
        let current_a = trace.current_a.as_deref().ok_or(FlexibleError::NoCurrent)?;
        let t = &trace.t_s;
        let n = t.len();
        let mean = (t[n - 1] - t[0]) / (n - 1) as f64;
        if let Some(k) = t
            .windows(2)
            .position(|w| ((w[1] - w[0]) - mean).abs() > 0.01 * mean)
        {
            return Err(FlexibleError::UnevenSampling {
                row: k + 3,
                step_s: t[k + 1] - t[k],
                mean_s: mean,
            });
        }
        let load = trace
            .load_pos_m
            .as_deref()
            .map(LoadSignal::Position)
            .or_else(|| trace.load_acc_m_s2.as_deref().map(LoadSignal::Acceleration));
        Ok(Self {
            sample_time_s: mean,
            excitation_a: trace.excitation_a.as_deref(),
            current_a,
            motor_pos_m: &trace.motor_pos_m,
            load,
        })
    }
}

/// The output of a response.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OutputSignal {
    /// Motor position per current [m/A].
    MotorPosition,
    /// Load position per current [m/A].
    LoadPosition,
    /// Load acceleration per current [m/s²/A].
    LoadAcceleration,
}

impl OutputSignal {
    /// Its unit.
    #[must_use]
    pub fn unit(self) -> &'static str {
        match self {
            Self::MotorPosition | Self::LoadPosition => "m/A",
            Self::LoadAcceleration => "m/s²/A",
        }
    }

    /// Its symbol on an axis: `X1/I`, `X2/I` or `A2/I`.
    #[must_use]
    pub fn symbol(self) -> &'static str {
        match self {
            Self::MotorPosition => "X1/I",
            Self::LoadPosition => "X2/I",
            Self::LoadAcceleration => "A2/I",
        }
    }

    /// Its name in a table or a legend.
    #[must_use]
    pub fn label(self) -> &'static str {
        match self {
            Self::MotorPosition => "motor position / current",
            Self::LoadPosition => "load position / current",
            Self::LoadAcceleration => "load acceleration / current",
        }
    }
}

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
    fn from_logarithms(theta: &[f64], fixed_fv: f64) -> Self {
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

    /// The roots of `D(s)`: the real one of the friction and the resonance's pair.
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
        let companion = Matrix3::new(-b2, -b1, -b0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0);
        let roots = companion.complex_eigenvalues();
        [roots[0], roots[1], roots[2]]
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
        self.sampled(output, setup, sample_time_s)
            .at_lines(sample_time_s, frequency_hz)
    }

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

/// The sampled response `kf·N(s)/(lead·(s − a)·Π(s − λⱼ))`, times `1/s` for a position `output`
/// and `ωc/(s + ωc)` with a current loop: `N`'s coefficients `mechanics` from the constant term
/// up, `a` the slow real root of the mechanics' denominator `D(s)/s` and `λⱼ` its others (`roots`),
/// `lead` its leading coefficient. Its fast modes `N(λ)/Q'(λ)` each held over a sample; for a
/// position, the integrator and the slow pole held together as one rigid body (see the module's
/// notes).
pub(super) fn sampled_response(
    mechanics: &[f64],
    (slow, fast): (f64, &[Complex64]),
    lead: f64,
    output: OutputSignal,
    setup: &DriveSetup,
    te: f64,
) -> Sampled {
    let current_loop = setup.current_loop_bandwidth_hz.map(|f| TAU * f);
    let scale = setup.force_constant_n_per_a * current_loop.unwrap_or(1.0);
    let n_coefficients: Vec<f64> = mechanics.iter().map(|m| scale * m).collect();
    let mut others: Vec<Complex64> = fast.to_vec();
    if let Some(w) = current_loop {
        others.push(Complex64::new(-w, 0.0));
    }
    let numerator = |s: Complex64| {
        n_coefficients
            .iter()
            .rev()
            .fold(Complex64::new(0.0, 0.0), |acc, c| acc * s + c)
    };
    let integrates = output != OutputSignal::LoadAcceleration;
    // The modes of the fast poles, `N(λ)/Q'(λ)` with `Q = lead·(s − a)·Π(s − λⱼ)` (times s for
    // a position).
    let mut modes: Vec<(Complex64, Complex64)> = others
        .iter()
        .enumerate()
        .map(|(i, &pole)| {
            let mut derivative: Complex64 = others
                .iter()
                .enumerate()
                .filter(|(j, _)| *j != i)
                .map(|(_, other)| pole - other)
                .product();
            derivative *= lead * (pole - slow);
            if integrates {
                derivative *= pole;
            }
            (
                numerator(pole) / derivative * hold(pole, te),
                (pole * te).exp(),
            )
        })
        .collect();
    // `f(s) = N(s)/P(s)` with `P = lead·Π(s − λⱼ)` over the fast poles, both real polynomials
    // (the fast poles are the mechanics' pairs and real roots, and the current loop's).
    let mut p_coefficients = fast
        .iter()
        .fold(vec![Complex64::new(1.0, 0.0)], |p, r| {
            let mut next = vec![Complex64::new(0.0, 0.0); p.len() + 1];
            for (i, c) in p.iter().enumerate() {
                next[i + 1] += c;
                next[i] -= c * r;
            }
            next
        })
        .iter()
        .map(|c| lead * c.re)
        .collect::<Vec<f64>>();
    if let Some(w) = current_loop {
        p_coefficients = multiply(&p_coefficients, &[w, 1.0]);
    }
    let f = |s: f64| evaluate(&n_coefficients, s) / evaluate(&p_coefficients, s);
    let slow_pole = Complex64::new(slow, 0.0);
    let p = (slow * te).exp();
    if !integrates {
        modes.push((f(slow) * hold(slow_pole, te), Complex64::new(p, 0.0)));
        return Sampled { modes, rigid: None };
    }
    // `f(s)/(s·(s − a)) = (α + β·s)/(s·(s − a)) + …` with `α = f(0)` and `β` the divided
    // difference `(f(a) − f(0))/a`, taken on the polynomials' coefficients: written so, the
    // integrator and the slow pole do not cancel each other's large residues `∓f(0)/a`.
    let alpha = f(0.0);
    let (n0, p0) = (n_coefficients[0], p_coefficients[0]);
    let beta = (divided_difference(&n_coefficients, slow) * p0
        - n0 * divided_difference(&p_coefficients, slow))
        / (evaluate(&p_coefficients, slow) * p0);
    let g2 = hold(slow_pole, te).re;
    modes.push((Complex64::new(beta * g2, 0.0), Complex64::new(p, 0.0)));
    // The ZOH of `α/(s·(s − a))`: `α·(g1·(z − p) + g2²)/((z − 1)(z − p))` with
    // `g1 = (e^{aT} − 1 − aT)/a²` and `g2 = (e^{aT} − 1)/a`.
    let at = slow * te;
    let g1 = if at.abs() < 1e-3 {
        te * te * (0.5 + at / 6.0 + at * at / 24.0 + at * at * at / 120.0)
    } else {
        (at.exp_m1() - at) / (slow * slow)
    };
    Sampled {
        modes,
        rigid: Some(RigidBody {
            z1: alpha * g1,
            z0: alpha * (g2 * g2 - g1 * p),
            pole: p,
        }),
    }
}

/// `q(x)` for the coefficients `q` from the constant term up.
fn evaluate(q: &[f64], x: f64) -> f64 {
    q.iter().rev().fold(0.0, |acc, c| acc * x + c)
}

/// `(q(x) − q(0))/x = Σ_{k≥1} q_k·x^(k−1)`, exact for any `x` (also 0).
fn divided_difference(q: &[f64], x: f64) -> f64 {
    evaluate(&q[1..], x)
}

/// The product of two polynomials, coefficients from the constant term up.
fn multiply(a: &[f64], b: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; a.len() + b.len() - 1];
    for (i, x) in a.iter().enumerate() {
        for (j, y) in b.iter().enumerate() {
            out[i + j] += x * y;
        }
    }
    out
}

/// The zero-order hold of a mode `1/(s − λ)` over `te`: `(e^{λT} − 1)/λ`, `T` at `λ = 0`.
fn hold(pole: Complex64, te: f64) -> Complex64 {
    if (pole * te).norm() < 1e-12 {
        Complex64::new(te, 0.0)
    } else if pole.im == 0.0 {
        Complex64::new((pole.re * te).exp_m1() / pole.re, 0.0)
    } else {
        ((pole * te).exp() - 1.0) / pole
    }
}

/// The rigid body's sampled `(z1·z + z0)/((z − 1)(z − p))`.
struct RigidBody {
    z1: f64,
    z0: f64,
    pole: f64,
}

/// A sampled response: `Σ gᵢ/(z − pᵢ)` over the modes, plus the rigid body's integrator and
/// slow pole for a position.
pub(super) struct Sampled {
    modes: Vec<(Complex64, Complex64)>,
    rigid: Option<RigidBody>,
}

impl Sampled {
    /// The response at each of `frequency_hz`, sampled every `te` \[s].
    pub(super) fn at_lines(&self, te: f64, frequency_hz: &[f64]) -> Vec<Complex64> {
        frequency_hz
            .iter()
            .map(|f| self.at(Complex64::from_polar(1.0, TAU * f * te)))
            .collect()
    }

    /// The response at `z`.
    pub(super) fn at(&self, z: Complex64) -> Complex64 {
        let modal: Complex64 = self
            .modes
            .iter()
            .map(|(gain, pole)| gain / (z - pole))
            .sum();
        self.rigid.as_ref().map_or(modal, |r| {
            modal + (r.z1 * z + r.z0) / ((z - 1.0) * (z - r.pole))
        })
    }
}

/// The phase of `response` at each line \[deg], unwrapped: continuous from the first line, each
/// step the shortest turn (for plots that would otherwise jump at ±180°).
#[must_use]
pub fn unwrapped_phase_deg(response: &[Complex64]) -> Vec<f64> {
    let mut previous: Option<f64> = None;
    response
        .iter()
        .map(|h| {
            let raw = h.arg().to_degrees();
            let value = previous.map_or(raw, |p| p + (raw - p + 180.0).rem_euclid(360.0) - 180.0);
            previous = Some(value);
            value
        })
        .collect()
}

/// A fitted figure and its 95 % bound.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimate {
    /// The value, in the figure's unit.
    pub value: f64,
    /// Half-width of its 95 % confidence interval, relative to the value [-].
    pub relative_95: f64,
}

impl Estimate {
    /// `value unit ± x %`, the value with `decimals` decimals.
    #[must_use]
    pub fn text(&self, decimals: usize, unit: &str) -> String {
        let percent = 100.0 * self.relative_95;
        // A bound below a hundredth of a per cent keeps two significant digits.
        let bound = if percent < 0.01 {
            format!("{percent:.1e}")
        } else {
            format!("{percent:.2}")
        };
        format!(
            "{:.decimals$}{}{unit} ± {bound} %",
            self.value,
            if unit.is_empty() { "" } else { " " },
        )
    }
}

/// A measured response and the lines the fit used.
#[derive(Clone, Debug, PartialEq)]
pub struct MeasuredResponse {
    /// What it measures.
    pub output: OutputSignal,
    /// The estimate at every line.
    pub frf: Frf,
    /// The fitted model at the same lines.
    pub model: Vec<Complex64>,
    /// Which lines the fit used.
    pub used: Vec<bool>,
}

/// The identified flexible model.
#[derive(Clone, Debug, PartialEq)]
pub struct FlexibleFit {
    /// The fitted parameters.
    pub model: TwoMass,
    /// `m1` \[kg].
    pub m1_kg: Estimate,
    /// `m2` \[kg].
    pub m2_kg: Estimate,
    /// `m1 + m2` \[kg].
    pub total_mass_kg: Estimate,
    /// `k` [N/m].
    pub stiffness_n_per_m: Estimate,
    /// `c` [N·s/m].
    pub damper_n_s_per_m: Estimate,
    /// `fv` [N·s/m].
    pub viscous_friction_n_s_per_m: Estimate,
    /// The free resonance `√(k·(1/m1 + 1/m2))` \[Hz].
    pub resonance_hz: Estimate,
    /// The resonance's damping ratio [-].
    pub resonance_damping: f64,
    /// The anti-resonance `√(k/m2)`, the load's mode \[Hz].
    pub anti_resonance_hz: Estimate,
    /// The anti-resonance's damping ratio `c/(2√(k·m2))` [-].
    pub anti_resonance_damping: Estimate,
    /// RMS over the used lines of `|ln(model/measured)|`: the fit's typical relative error [-].
    pub residual_rms: f64,
    /// The excited band the fit used \[Hz].
    pub band_hz: (f64, f64),
    /// Mean coherence over the band [-].
    pub mean_coherence: f64,
    /// Share of the samples at which the current was at its limit [-].
    pub saturated_share: f64,
    /// Whether the response was estimated from an excitation column (a closed-loop record).
    pub from_excitation: bool,
    /// The motor's response, then the load's when recorded.
    pub responses: Vec<MeasuredResponse>,
    /// Iterations of the fit.
    pub iterations: usize,
    /// Whether `fv` was held (at [`DriveSetup::viscous_friction_n_s_per_m`]) because the band does
    /// not determine it; its bound is then 0.
    pub viscous_friction_fixed: bool,
    /// How many times the motor reversed during the record (beyond a dead band of four encoder
    /// counts): where it did, dry friction's equivalent damping is in the fitted `fv`.
    pub reversals: usize,
    /// Whether the fitted `fv` is biased by dry friction: it was fitted (not held) from a record
    /// in which the axis reversed. Its statistical bound then does not hold.
    pub viscous_friction_biased: bool,
    /// The resonances the measured motor response shows: the accelerance's maxima standing at
    /// least [`PROMINENCE_DB`] above the response on either side \[Hz], lowest first. A two-mass
    /// axis shows one; each further mode adds one.
    pub measured_resonances_hz: Vec<f64>,
    /// The anti-resonances it shows, its minima as deep \[Hz].
    pub measured_anti_resonances_hz: Vec<f64>,
    /// What the engineer should know about the record (each a sentence).
    pub warnings: Vec<String>,
    /// The fit with more modes, when the response asked for one (it shows more than one
    /// resonance or anti-resonance, the two-mass model misfits) or one was asked for.
    pub chain: Option<ChainFit>,
    /// The modes of the model the fit gives: 1 (the two-mass model above) or the chain's, the
    /// one of lower Akaike criterion unless an order was asked for.
    pub modes: usize,
    /// The two-mass fit's Akaike criterion, over the same residuals as the chain's.
    pub two_mass_information: f64,
    /// How the order was chosen, a sentence.
    pub order_note: String,
}

/// The damping ratio of the resonance at `resonance_hz` in the motor response `lines`
/// (frequency, position per current): the half-power width of the accelerance `ω²·|H|` about its
/// peak there, `ζ = (f₊ − f₋)/(2·f)`, each side interpolated between lines; `None` when a side does
/// not fall to half power within 30 % of the resonance (a neighbouring mode or the band's edge).
fn half_power_damping(lines: &[(f64, Complex64)], resonance_hz: f64) -> Option<f64> {
    let accelerance = |k: usize| {
        let (f, h) = lines[k];
        (TAU * f).powi(2) * h.norm()
    };
    let peak = (0..lines.len())
        .filter(|&k| (lines[k].0 / resonance_hz - 1.0).abs() < 0.05)
        .max_by(|&a, &b| accelerance(a).total_cmp(&accelerance(b)))?;
    let half = accelerance(peak) / std::f64::consts::SQRT_2;
    let crossing = |step: isize| -> Option<f64> {
        let mut k = peak;
        loop {
            let next = k.checked_add_signed(step).filter(|&n| n < lines.len())?;
            if (lines[next].0 / resonance_hz - 1.0).abs() > 0.3 {
                return None;
            }
            if accelerance(next) <= half {
                let share = (accelerance(k) - half) / (accelerance(k) - accelerance(next));
                return Some(lines[k].0 + share * (lines[next].0 - lines[k].0));
            }
            k = next;
        }
    };
    let (below, above) = (crossing(-1)?, crossing(1)?);
    Some(((above - below) / (2.0 * lines[peak].0)).clamp(1e-3, 0.3))
}

impl FlexibleFit {
    /// The measured motor response as a notch placement judges an axis
    /// ([`crate::engine::linear::place_notches_on`]): the estimate from the current to the motor
    /// position at the lines the fit used, interpolated linearly between neighbouring lines, and
    /// outside them the fitted model's (`plant`, the drive the record was taken on, with the fit
    /// applied, sampled at `sample_time_s`): a loop usually crosses over below the lowest line a
    /// record resolves, where the fitted rigid-body line is what the axis does. With the
    /// resonances the measured response shows, each with the damping ratio of its own half-power
    /// width in the measured accelerance (the fitted resonance's where the width cannot be read).
    /// `None` without a motor response or with fewer than two lines used.
    #[must_use]
    pub fn measured_axis(
        &self,
        plant: &PlantConfig,
        sample_time_s: f64,
    ) -> Option<AxisResponse<'_>> {
        let motor = self
            .responses
            .iter()
            .find(|r| r.output == OutputSignal::MotorPosition)?;
        let lines: Vec<(f64, Complex64)> = motor
            .frf
            .frequency_hz
            .iter()
            .zip(&motor.frf.response)
            .zip(&motor.used)
            .filter(|(_, used)| **used)
            .map(|((f, h), _)| (*f, *h))
            .collect();
        if lines.len() < 2 {
            return None;
        }
        let modes = self
            .measured_resonances_hz
            .iter()
            .map(|&frequency_hz| Mode {
                frequency_hz,
                damping_ratio: half_power_damping(&lines, frequency_hz)
                    .unwrap_or(self.resonance_damping),
            })
            .collect();
        let model = AxisResponse::of_plant(&self.applied_to(plant), sample_time_s).response;
        Some(AxisResponse {
            response: Box::new(move |f| {
                let k = lines.partition_point(|(line, _)| *line < f);
                match (k.checked_sub(1).and_then(|k| lines.get(k)), lines.get(k)) {
                    (Some(lo), Some(hi)) => {
                        let share = (f - lo.0) / (hi.0 - lo.0);
                        Some(lo.1 + (hi.1 - lo.1) * share)
                    }
                    _ => model(f),
                }
            }),
            modes,
        })
    }

    /// The fitted figures as a table lists them: name, and value with unit and 95 % bound
    /// (`fv` held says so); the same rows in the command line, the window and the report.
    #[must_use]
    pub fn rows(&self) -> Vec<(&'static str, String)> {
        let fv = if self.viscous_friction_fixed {
            format!(
                "{:.3} N·s/m (held: not determined by the band)",
                self.viscous_friction_n_s_per_m.value
            )
        } else if self.viscous_friction_biased {
            format!(
                "{:.3} N·s/m (biased high by dry friction: the axis reversed {} times; no bound)",
                self.viscous_friction_n_s_per_m.value, self.reversals
            )
        } else {
            self.viscous_friction_n_s_per_m.text(3, "N·s/m")
        };
        vec![
            ("motor mass m1", self.m1_kg.text(3, "kg")),
            ("load mass m2", self.m2_kg.text(3, "kg")),
            ("total mass m1 + m2", self.total_mass_kg.text(3, "kg")),
            ("stiffness k", self.stiffness_n_per_m.text(0, "N/m")),
            ("damper c", self.damper_n_s_per_m.text(3, "N·s/m")),
            ("viscous friction fv", fv),
            ("resonance", self.resonance_hz.text(4, "Hz")),
            (
                "resonance damping ratio",
                format!("{:.4}", self.resonance_damping),
            ),
            (
                "anti-resonance (load mode)",
                self.anti_resonance_hz.text(4, "Hz"),
            ),
            (
                "load-mode damping ratio ζ",
                self.anti_resonance_damping.text(4, ""),
            ),
            (
                "cancelling jerk time",
                format!("{:.5} s", self.cancelling_jerk_time_s()),
            ),
        ]
    }

    /// The jerk time that cancels the fitted load mode, its period `1/f` of the (first)
    /// anti-resonance \[s] (as [`PlantConfig::figures`] gives the plant's).
    #[must_use]
    pub fn cancelling_jerk_time_s(&self) -> f64 {
        if let Some(first) = self
            .chosen_chain()
            .and_then(|c| c.anti_resonances_hz.first())
        {
            return 1.0 / first.value;
        }
        1.0 / self.anti_resonance_hz.value
    }

    /// The chain fit when it is the model the fit gives ([`Self::modes`] above one).
    #[must_use]
    pub fn chosen_chain(&self) -> Option<&ChainFit> {
        self.chain.as_ref().filter(|c| c.modes() == self.modes)
    }

    /// The moving mass of the model the fit gives: `m1 + m2`, or every mass of the chain \[kg].
    #[must_use]
    pub fn moving_mass_kg(&self) -> f64 {
        self.chosen_chain()
            .map_or(self.total_mass_kg.value, |c| c.model.masses_kg.iter().sum())
    }

    /// `plant` with the mechanics of the model the fit gives: the chain's
    /// ([`chain::Chain::applied_to`]), or the two-mass model's: `m1`, `m2` (less the extra load when it
    /// is on), `k`, `ζ` (of the unloaded `m2`, as the scenario defines it) and `fv`, and no chain.
    #[must_use]
    pub fn applied_to(&self, plant: &PlantConfig) -> PlantConfig {
        if let Some(chain) = self.chosen_chain() {
            return chain.model.applied_to(plant);
        }
        let extra = if plant.extra_load_on {
            plant.extra_load_kg
        } else {
            0.0
        };
        let m2 = (self.model.m2_kg - extra).max(1e-3);
        PlantConfig {
            m1_kg: self.model.m1_kg,
            m2_kg: m2,
            stiffness_n_per_m: self.model.stiffness_n_per_m,
            damping_ratio: self.model.damper_n_s_per_m
                / (2.0 * (self.model.stiffness_n_per_m * m2).sqrt()),
            viscous_friction_n_s_per_m: self.model.viscous_friction_n_s_per_m,
            chain: Vec::new(),
            end_effector_mass: None,
            ..plant.clone()
        }
    }
}

/// Why a record cannot be identified; each says what to change in the experiment.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum FlexibleError {
    /// The response cannot be estimated (too short, malformed).
    #[error(transparent)]
    Frf(#[from] FrfError),
    /// The trace has no current column.
    #[error("the record has no current column: map the drive's current")]
    NoCurrent,
    /// The time steps of a trace are not uniform.
    #[error(
        "the time steps must be uniform for a frequency response: row {row} steps {step_s} s, \
         the mean is {mean_s} s"
    )]
    UnevenSampling {
        /// The CSV row (1-based, the header first).
        row: usize,
        /// Its step \[s].
        step_s: f64,
        /// The mean step \[s].
        mean_s: f64,
    },
    /// A known drive figure out of range.
    #[error("{field} = {value}: {allowed}")]
    DriveSetup {
        /// The field.
        field: &'static str,
        /// Its value.
        value: f64,
        /// What is allowed.
        allowed: &'static str,
    },
    /// The reference signal has no power.
    #[error(
        "the {reference} carries no signal: record the excitation added to the current reference"
    )]
    NotExcited {
        /// Which column was the reference.
        reference: &'static str,
    },
    /// The current was clipped for too much of the record.
    #[error(
        "the current is at its limit ({limit_a} A) in {percent:.1} % of the record \
         ({samples} samples; at most 1 % is allowed): lower the excitation's amplitude or the \
         stabilising loop's gains"
    )]
    Saturated {
        /// The limit \[A].
        limit_a: f64,
        /// Samples at it.
        samples: usize,
        /// Their share [%].
        percent: f64,
    },
    /// The coherence is too low to fit.
    #[error(
        "the coherence over the excited band {from_hz:.2} to {to_hz:.2} Hz averages {mean:.2}, \
         below 0.5: raise the excitation's amplitude, lengthen the record, or lower the \
         measurement noise"
    )]
    LowCoherence {
        /// The band's bottom \[Hz].
        from_hz: f64,
        /// Its top \[Hz].
        to_hz: f64,
        /// The mean coherence [-].
        mean: f64,
    },
    /// The resonance or the anti-resonance is not inside the excited band.
    #[error(
        "the excited band {from_hz:.2} to {to_hz:.2} Hz does not hold the two-mass shape: the \
         motor's accelerance has its {extreme} at {at_hz:.2} Hz, {edge}; excite from a third of \
         the expected anti-resonance to three times the expected resonance"
    )]
    NoMode {
        /// The band's bottom \[Hz].
        from_hz: f64,
        /// Its top \[Hz].
        to_hz: f64,
        /// "maximum (the resonance)" or "minimum (the anti-resonance)".
        extreme: &'static str,
        /// Where it is \[Hz].
        at_hz: f64,
        /// What is wrong with it.
        edge: &'static str,
    },
}

/// Lowest coherence of a line the fit uses [-].
const MIN_LINE_COHERENCE: f64 = 0.2;
/// Lowest mean coherence over the band [-].
const MIN_MEAN_COHERENCE: f64 = 0.5;
/// Largest share of clipped samples [-].
const MAX_SATURATED_SHARE: f64 = 0.01;
/// A line is excited when the reference puts at least this share of its largest line's power
/// on it [-].
const EXCITED_SHARE: f64 = 1e-2;

/// Identifies the two-mass model from `record`, with the drive's `setup`, over the band the
/// record resolves of the one its excitation put power in ([`identify_in`] with no band asked).
///
/// # Errors
/// A record that cannot give a trustworthy fit, with what to change in the experiment.
pub fn identify(record: &Record<'_>, setup: &DriveSetup) -> Result<FlexibleFit, FlexibleError> {
    identify_with(record, setup, FitOptions::default())
}

/// What a flexible fit may be told beyond the record and the drive.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FitOptions {
    /// The band to fit over (lowest, highest) \[Hz], instead of the excited band.
    pub band_hz: Option<(f64, f64)>,
    /// The model's number of modes, 1 (the two-mass model) to [`MAX_MODES`], instead of the one
    /// the response asks for.
    pub modes: Option<usize>,
}

/// As [`identify_with`], over `band_hz` (lowest, highest) when given instead of the excited band,
/// the model's order the one the response asks for.
///
/// # Errors
/// As [`identify_with`].
pub fn identify_in(
    record: &Record<'_>,
    setup: &DriveSetup,
    band_hz: Option<(f64, f64)>,
) -> Result<FlexibleFit, FlexibleError> {
    identify_with(
        record,
        setup,
        FitOptions {
            band_hz,
            modes: None,
        },
    )
}

/// As [`identify`], with `options`: the band (cut to what the record resolves: from
/// [`frf::RESOLVED_LINES`] lines of the estimate's resolution up) and the model's order.
///
/// A record whose resolution keeps the band from reaching a third of the anti-resonance, which
/// the fit needs below the mode, is refused with how long it must be. The order is the number of
/// resonances or anti-resonances the measured response shows (two where the two-mass model
/// misfits), kept when it lowers Akaike's criterion below the two-mass model's; an order asked
/// for is fitted as asked.
///
/// # Errors
/// As [`identify`]; a band whose ends are not positive and ordered; a number of modes out of
/// range.
pub fn identify_with(
    record: &Record<'_>,
    setup: &DriveSetup,
    options: FitOptions,
) -> Result<FlexibleFit, FlexibleError> {
    check_setup(setup)?;
    check_modes(options.modes)?;
    let band_hz = options.band_hz;
    let te = record.sample_time_s;
    let n = record.current_a.len();
    let saturated = setup.current_limit_a.map_or(0, |limit| {
        record
            .current_a
            .iter()
            .filter(|i| i.abs() >= 0.99 * limit)
            .count()
    });
    let saturated_share = saturated as f64 / n.max(1) as f64;
    if saturated_share > MAX_SATURATED_SHARE {
        return Err(FlexibleError::Saturated {
            limit_a: setup.current_limit_a.unwrap_or(f64::INFINITY),
            samples: saturated,
            percent: 100.0 * saturated_share,
        });
    }
    let (reference, reference_name) = match record.excitation_a {
        Some(e) => (e, "excitation column"),
        None => (record.current_a, "current column"),
    };
    let segment = frf::longest_segment(n);
    let estimate = |output: &[f64], kind| {
        frf::closed_loop_with(
            reference,
            record.current_a,
            (output, kind),
            te,
            0.0,
            segment,
        )
    };
    let motor = estimate(record.motor_pos_m, OutputKind::Position)?;
    let excited = excited_band(&motor).ok_or(FlexibleError::NotExcited {
        reference: reference_name,
    })?;
    let chosen = match band_hz {
        Some((lo, hi)) if lo > 0.0 && hi > lo && hi.is_finite() => (lo, hi),
        Some((lo, hi)) => {
            return Err(FlexibleError::DriveSetup {
                field: "band_hz",
                value: if lo > 0.0 { hi } else { lo },
                allowed: "a band LOW..HIGH in Hz, 0 < LOW < HIGH",
            });
        }
        None => excited,
    };
    // What the record resolves: a line a leaking excitation (an untapered chirp) put power on
    // below that is not part of the band.
    let resolved_hz = frf::resolved_from_hz(segment, te);
    let band = (chosen.0.max(resolved_hz), chosen.1);
    let too_short = |f_min_hz: f64| FlexibleError::from(frf::too_short(n, te, f_min_hz));
    if band.1 <= band.0 {
        return Err(too_short(chosen.0));
    }
    let mut responses = vec![measured(OutputSignal::MotorPosition, motor, band)];
    let mean_coherence = mean_coherence(&responses[0].frf, band);
    if mean_coherence < MIN_MEAN_COHERENCE {
        return Err(FlexibleError::LowCoherence {
            from_hz: band.0,
            to_hz: band.1,
            mean: mean_coherence,
        });
    }
    let start = match start_from_peaks(&responses[0], setup, band) {
        Ok(start) => start,
        // The mode's shape lost to a band the record's resolution cut: say so.
        Err(FlexibleError::NoMode { .. }) if resolved_hz > chosen.0 => {
            return Err(too_short(chosen.0.max(resolved_hz / 3.0)));
        }
        Err(e) => return Err(e),
    };
    // The fit needs the band to reach a third of the anti-resonance below it; where only the
    // resolution keeps it from there, the record is too short.
    let anti_resonance_hz = (start.stiffness_n_per_m / start.m2_kg).sqrt() / TAU;
    if band.0 > anti_resonance_hz / 3.0 && resolved_hz > anti_resonance_hz / 3.0 {
        return Err(too_short(anti_resonance_hz / 3.0));
    }
    match record.load {
        Some(LoadSignal::Position(x2)) => responses.push(measured(
            OutputSignal::LoadPosition,
            estimate(x2, OutputKind::Position)?,
            band,
        )),
        Some(LoadSignal::Acceleration(a2)) => responses.push(measured(
            OutputSignal::LoadAcceleration,
            estimate(a2, OutputKind::Direct)?,
            band,
        )),
        None => {}
    }
    Ok(fit(
        responses,
        start,
        setup,
        (te, band),
        saturated_share,
        record,
        options.modes,
    ))
}

fn check_modes(modes: Option<usize>) -> Result<(), FlexibleError> {
    match modes {
        Some(n) if !(1..=MAX_MODES).contains(&n) => Err(FlexibleError::DriveSetup {
            field: "modes",
            value: n as f64,
            allowed: "1 (the two-mass model) to 4 modes",
        }),
        _ => Ok(()),
    }
}

fn check_setup(setup: &DriveSetup) -> Result<(), FlexibleError> {
    let kf = setup.force_constant_n_per_a;
    if !(kf.is_finite() && kf > 0.0) {
        return Err(FlexibleError::DriveSetup {
            field: "force_constant_n_per_a",
            value: kf,
            allowed: "a positive force constant in N/A",
        });
    }
    if let Some(f) = setup.current_loop_bandwidth_hz
        && !(f.is_finite() && f > 0.0)
    {
        return Err(FlexibleError::DriveSetup {
            field: "current_loop_bandwidth_hz",
            value: f,
            allowed: "a positive bandwidth in Hz, or none for an ideal current loop",
        });
    }
    Ok(())
}

/// The band where the reference put its power: from the first to the last line carrying
/// [`EXCITED_SHARE`] of the largest line's.
fn excited_band(frf: &Frf) -> Option<(f64, f64)> {
    let peak = frf.reference_power.iter().copied().fold(0.0, f64::max);
    if !(peak > 0.0 && peak.is_finite()) {
        return None;
    }
    let excited = |k: &usize| frf.reference_power[*k] >= EXCITED_SHARE * peak;
    let first = (0..frf.reference_power.len()).find(excited)?;
    let last = (0..frf.reference_power.len()).rev().find(excited)?;
    (last > first).then(|| (frf.frequency_hz[first], frf.frequency_hz[last]))
}

fn measured(output: OutputSignal, frf: Frf, band: (f64, f64)) -> MeasuredResponse {
    let used = frf
        .frequency_hz
        .iter()
        .zip(&frf.coherence)
        .map(|(f, g)| (band.0..=band.1).contains(f) && *g >= MIN_LINE_COHERENCE)
        .collect();
    MeasuredResponse {
        output,
        model: Vec::new(),
        used,
        frf,
    }
}

/// The mean coherence over the lines of `band`.
fn mean_coherence(frf: &Frf, band: (f64, f64)) -> f64 {
    let (sum, count) = frf
        .coherence
        .iter()
        .zip(&frf.frequency_hz)
        .filter(|(_, f)| (band.0..=band.1).contains(*f))
        .fold((0.0, 0usize), |(s, c), (g, _)| (s + g, c + 1));
    sum / count.max(1) as f64
}

/// The start of the fit from the accelerance's extremes (see the module's notes).
fn start_from_peaks(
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

/// Each used line's weight, `√(2·n·γ²/(1 − γ²))`.
fn weight(coherence: f64, averages: usize) -> f64 {
    let g = coherence.min(0.999);
    (2.0 * averages as f64 * g / (1.0 - g)).sqrt()
}

/// The weighted complex-log residuals of a model, whose sampled response of each output is
/// `sampled(output)`, against every response.
pub(super) fn residuals(
    responses: &[MeasuredResponse],
    sampled: impl Fn(OutputSignal) -> Sampled,
    te: f64,
    out: &mut Vec<f64>,
) {
    out.clear();
    for m in responses {
        let sampled = sampled(m.output);
        for (k, f) in m.frf.frequency_hz.iter().enumerate() {
            if !m.used[k] {
                continue;
            }
            let z = Complex64::from_polar(1.0, TAU * f * te);
            let h = sampled.at(z);
            let ratio = (h / m.frf.response[k]).ln();
            let w = weight(m.frf.coherence[k], m.frf.averages);
            out.push(w * ratio.re);
            out.push(w * ratio.im);
        }
    }
}

/// How many times `position` turns back by more than a dead band of four of its smallest steps
/// (its encoder's count, for a quantised record; at least 1 nm): the reversals of the axis, at
/// each of which dry friction changes sign, not its encoder's flicker.
fn reversals(position: &[f64]) -> usize {
    let step = position
        .windows(2)
        .map(|w| (w[1] - w[0]).abs())
        .filter(|d| *d > 0.0)
        .fold(f64::INFINITY, f64::min);
    let dead_band = if step.is_finite() { 4.0 * step } else { 0.0 }.max(1e-9);
    let Some(&first) = position.first() else {
        return 0;
    };
    // The direction of travel (0 until the axis has left the dead band about its start) and the
    // furthest point reached in it.
    let (mut direction, mut extreme, mut turns) = (0.0_f64, first, 0);
    for &x in position {
        let beyond = (x - extreme) * direction;
        if direction == 0.0 {
            if (x - first).abs() > dead_band {
                direction = (x - first).signum();
                extreme = x;
            }
        } else if beyond > 0.0 {
            extreme = x;
        } else if -beyond > dead_band {
            turns += 1;
            direction = -direction;
            extreme = x;
        }
    }
    turns
}

/// Fills each response's `model` with `model`'s, and returns the RMS over the used lines of
/// `|ln(model/measured)|` [-].
fn modelled(
    responses: &mut [MeasuredResponse],
    model: &TwoMass,
    setup: &DriveSetup,
    te: f64,
) -> f64 {
    let (mut lines, mut squares) = (0usize, 0.0);
    for m in responses {
        m.model = model.response(m.output, setup, te, &m.frf.frequency_hz);
        for (k, _) in m.used.iter().enumerate().filter(|(_, used)| **used) {
            lines += 1;
            squares += (m.model[k] / m.frf.response[k]).ln().norm_sqr();
        }
    }
    (squares / lines.max(1) as f64).sqrt()
}

/// How far a maximum (a minimum) of the measured accelerance must stand above (below) the
/// response on either side to count as a resonance (an anti-resonance) \[dB].
pub const PROMINENCE_DB: f64 = 6.0;

/// The prominent maxima and minima of `response`'s measured accelerance over its used lines
/// (smoothed over five lines): its resonances and anti-resonances \[Hz].
fn measured_extremes(response: &MeasuredResponse) -> (Vec<f64>, Vec<f64>) {
    let frf = &response.frf;
    let lines: Vec<usize> = (0..frf.frequency_hz.len())
        .filter(|&k| response.used[k])
        .collect();
    let per_acceleration = |f: f64| match response.output {
        OutputSignal::LoadAcceleration => 1.0,
        OutputSignal::MotorPosition | OutputSignal::LoadPosition => (TAU * f).powi(2),
    };
    let level: Vec<f64> = lines
        .iter()
        .map(|&k| {
            let f = frf.frequency_hz[k];
            20.0 * (frf.response[k].norm() * per_acceleration(f)).log10()
        })
        .collect();
    let smooth: Vec<f64> = (0..level.len())
        .map(|i| {
            let window = &level[i.saturating_sub(2)..(i + 3).min(level.len())];
            window.iter().sum::<f64>() / window.len() as f64
        })
        .collect();
    let prominent = |curve: &[f64]| -> Vec<f64> {
        (1..curve.len().saturating_sub(1))
            .filter(|&i| curve[i] > curve[i - 1] && curve[i] >= curve[i + 1])
            .filter(|&i| {
                // The lowest point between this maximum and a higher one (or the end), each side.
                let side = |range: &mut dyn Iterator<Item = usize>| {
                    let mut low = curve[i];
                    for j in range {
                        if curve[j] > curve[i] {
                            break;
                        }
                        low = low.min(curve[j]);
                    }
                    low
                };
                let left = side(&mut (0..i).rev());
                let right = side(&mut (i + 1..curve.len()));
                curve[i] - left.max(right) >= PROMINENCE_DB
            })
            .map(|i| frf.frequency_hz[lines[i]])
            .collect()
    };
    let inverted: Vec<f64> = smooth.iter().map(|v| -v).collect();
    (prominent(&smooth), prominent(&inverted))
}

/// The residual beyond which the two-mass model is said not to fit [-]: five times what a
/// two-mass axis leaves under the acceptance's noise (about 0.02).
pub const MISFIT_RESIDUAL: f64 = 0.1;

/// A sentence when the fitted model misses `motor`'s measurement (a residual beyond
/// [`MISFIT_RESIDUAL`]), naming the frequencies where it misses most: each stretch of lines whose
/// own misfit is more than twice the residual, by its worst line (the four worst stretches).
fn misfit_warning(
    motor: &MeasuredResponse,
    residual_rms: f64,
    resonances_hz: &[f64],
) -> Option<String> {
    if residual_rms <= MISFIT_RESIDUAL {
        return None;
    }
    let misfit = |k: usize| (motor.model[k] / motor.frf.response[k]).ln().norm();
    // (the stretch's worst misfit, its frequency)
    let mut stretches: Vec<(f64, f64)> = Vec::new();
    let mut current: Option<(f64, f64)> = None;
    for (k, &f) in motor.frf.frequency_hz.iter().enumerate() {
        let off = if motor.used[k] { misfit(k) } else { 0.0 };
        if off > 2.0 * residual_rms {
            current = Some(match current {
                Some((worst, at)) if worst >= off => (worst, at),
                _ => (off, f),
            });
        } else if let Some(stretch) = current.take() {
            stretches.push(stretch);
        }
    }
    stretches.extend(current);
    stretches.sort_by(|a, b| b.0.total_cmp(&a.0));
    let mut at: Vec<f64> = stretches.iter().take(4).map(|s| s.1).collect();
    at.sort_by(f64::total_cmp);
    let named: Vec<String> = at.iter().map(|f| format!("{f:.1} Hz")).collect();
    Some(
        format!(
            "the two-mass model does not fit this record: its residual is {residual_rms:.2}, beyond \
         the {MISFIT_RESIDUAL} a two-mass axis leaves{}; the axis may have a further mode: cut \
         the band below it (--band) or fit a model with more modes",
            if named.is_empty() {
                String::new()
            } else {
                format!(", and it misses the response most at {}", named.join(", "))
            },
        ) + &if resonances_hz.len() > 1 {
            let at: Vec<String> = resonances_hz.iter().map(|f| format!("{f:.1}")).collect();
            format!(
                " (the response shows {} resonances, at {} Hz; the model has one)",
                resonances_hz.len(),
                at.join(", ")
            )
        } else {
            String::new()
        },
    )
}

/// A sentence when the chain fitted misses the measurement still (a residual beyond
/// [`MISFIT_RESIDUAL`]).
fn chain_misfit_warning(chain: &ChainFit) -> Option<String> {
    (chain.residual_rms > MISFIT_RESIDUAL).then(|| {
        format!(
            "the {}-mode model does not fit this record either: its residual is {:.2}, beyond the \
             {MISFIT_RESIDUAL} a well-fitted axis leaves; cut the band (--band) or ask for another \
             order (--modes)",
            chain.modes(),
            chain.residual_rms
        )
    })
}

/// What the engineer should know about the record and the fit.
fn warnings(
    record: &Record<'_>,
    saturated_share: f64,
    held_fv: Option<f64>,
    biased_by_reversals: Option<usize>,
    minimum: &least_squares::Minimum,
) -> Vec<String> {
    let mut warnings = Vec::new();
    if record.excitation_a.is_none() {
        warnings.push(
            "the record has no excitation column: the response was estimated from the current, \
             which a closed loop biases toward the inverse of its controller"
                .to_owned(),
        );
    }
    if saturated_share > 0.0 {
        warnings.push(format!(
            "the current was at its limit in {:.2} % of the record",
            100.0 * saturated_share
        ));
    }
    if let Some(fixed_fv) = held_fv {
        warnings.push(format!(
            "the band does not determine fv (its pole fv/(m1 + m2) lies far below the lowest \
             frequency): it is held at {fixed_fv} N·s/m; fit it with the rigid model from a move"
        ));
    }
    if let Some(reversals) = biased_by_reversals {
        warnings.push(format!(
            "the axis reversed {reversals} times during the record: dry friction's equivalent \
             damping is in the fitted fv, which comes out high and whose bound does not hold; \
             excite with a speed offset (excite --speed-offset-m-per-s) so that the axis does \
             not reverse, where the stroke allows"
        ));
    }
    if !minimum.converged {
        warnings.push(format!(
            "the fit stopped after {} iterations without converging",
            minimum.iterations
        ));
    }
    warnings
}

/// The warnings about the model the fit gives: the chain's convergence and misfit when it is a
/// chain (the two-mass fit's convergence then not the model's), else the two-mass misfit.
fn model_warnings(
    warnings: &mut Vec<String>,
    order: &Order,
    motor: &MeasuredResponse,
    residual_rms: f64,
    resonances_hz: &[f64],
) {
    match order.chain.as_ref().filter(|c| c.modes() == order.modes) {
        Some(c) => {
            warnings.retain(|w| !w.starts_with("the fit stopped"));
            if !c.converged {
                warnings.push(format!(
                    "the {}-mode fit stopped after {} iterations without converging",
                    c.modes(),
                    c.iterations
                ));
            }
            warnings.extend(chain_misfit_warning(c));
        }
        None => warnings.extend(misfit_warning(motor, residual_rms, resonances_hz)),
    }
}

/// The model order a fit gives, and the chain fitted for it.
struct Order {
    chain: Option<ChainFit>,
    modes: usize,
    note: String,
}

/// Fits the chain the response asks for (its resonances, a load signal's too, or its
/// anti-resonances, counted; two where the two-mass model's residual is beyond
/// [`MISFIT_RESIDUAL`]), or `modes_asked`, beside the two-mass `model` (its residual and
/// criterion `two_mass`), and keeps the one of lower Akaike criterion unless an order was asked
/// for; the responses then show the chain's model.
fn choose_order(
    responses: &mut [MeasuredResponse],
    model: &TwoMass,
    (residual_rms, two_mass_information): (f64, f64),
    (measured_resonances_hz, measured_anti_resonances_hz): (&[f64], &[f64]),
    setup: &DriveSetup,
    te: f64,
    modes_asked: Option<usize>,
) -> Order {
    // A load signal shows every resonance, also a mode that hardly moves the motor.
    let load_resonances_hz = responses
        .get(1)
        .map_or_else(Vec::new, |load| measured_extremes(load).0);
    let resonances_for_order = if load_resonances_hz.len() > measured_resonances_hz.len() {
        &load_resonances_hz[..]
    } else {
        measured_resonances_hz
    };
    let shown = resonances_for_order
        .len()
        .max(measured_anti_resonances_hz.len());
    let wanted = modes_asked.unwrap_or(if shown >= 2 || residual_rms > MISFIT_RESIDUAL {
        shown.clamp(2, MAX_MODES)
    } else {
        1
    });
    let chain = (wanted >= 2).then(|| {
        chain::fit(
            responses,
            wanted,
            model,
            (resonances_for_order, measured_anti_resonances_hz),
            setup,
            te,
        )
    });
    let (modes, note) = match &chain {
        Some(c) if modes_asked.is_some() || c.information < two_mass_information => (
            c.modes(),
            format!(
                "{} modes{}: residual {:.3} against the two-mass model's {residual_rms:.3}, Akaike's criterion {:.0} against {two_mass_information:.0}",
                c.modes(),
                if modes_asked.is_some() {
                    " as asked".to_owned()
                } else {
                    format!(
                        " (the response shows {} resonances and {} anti-resonances)",
                        resonances_for_order.len(),
                        measured_anti_resonances_hz.len()
                    )
                },
                c.residual_rms,
                c.information
            ),
        ),
        Some(c) => (
            1,
            format!(
                "the two-mass model: a {}-mode fit does not lower Akaike's criterion ({:.0} against {two_mass_information:.0})",
                c.modes(),
                c.information
            ),
        ),
        None => (
            1,
            "the two-mass model: the response shows one resonance and one anti-resonance"
                .to_owned(),
        ),
    };
    if let Some(c) = chain.as_ref().filter(|c| c.modes() == modes) {
        // The responses show the model the fit gives.
        for (m, modelled) in responses.iter_mut().zip(&c.model_responses) {
            m.model.clone_from(modelled);
        }
    }
    Order { chain, modes, note }
}

/// The two-mass model's minimum over `responses` from `start`, its parameters' covariance (5×5,
/// `fv`'s row and column zero when held) and whether `fv` was held at `fixed_fv`.
fn fit_two_mass(
    responses: &[MeasuredResponse],
    start: &TwoMass,
    setup: &DriveSetup,
    te: f64,
    fixed_fv: f64,
) -> (least_squares::Minimum, Option<nalgebra::DMatrix<f64>>, bool) {
    let run = |start: &[f64]| {
        least_squares::minimise(
            |theta, out| {
                let model = TwoMass::from_logarithms(theta, fixed_fv);
                residuals(
                    responses,
                    |output| model.sampled(output, setup, te),
                    te,
                    out,
                );
            },
            start,
            Options::default(),
        )
    };
    let mut minimum = run(&start.logarithms());
    let mut covariance = minimum.covariance();
    // fv shows only in the phase below the friction's pole `fv/(m1 + m2)`, often far below
    // the band: undetermined (a bound over 50 %, or driven toward 0), it is held instead.
    let fv_fixed = covariance.as_ref().is_none_or(|c| {
        let bound = 1.96 * c[(4, 4)].sqrt();
        bound.is_nan() || bound >= 0.5
    });
    if fv_fixed {
        minimum = run(&start.logarithms()[..4]);
        covariance = minimum.covariance().map(|c| {
            let mut padded = nalgebra::DMatrix::zeros(5, 5);
            padded.view_mut((0, 0), (4, 4)).copy_from(&c);
            padded
        });
    }
    (minimum, covariance, fv_fixed)
}

fn fit(
    mut responses: Vec<MeasuredResponse>,
    start: TwoMass,
    setup: &DriveSetup,
    (te, band): (f64, (f64, f64)),
    saturated_share: f64,
    record: &Record<'_>,
    modes_asked: Option<usize>,
) -> FlexibleFit {
    let fixed_fv = setup.viscous_friction_n_s_per_m.unwrap_or(0.0).max(0.0);
    let (minimum, covariance, fv_fixed) = fit_two_mass(&responses, &start, setup, te, fixed_fv);
    let model = TwoMass::from_logarithms(&minimum.parameters, fixed_fv);
    // The 95 % bound of a figure whose logarithm has `gradient` in the parameters' logarithms.
    let bound = |gradient: [f64; 5]| {
        covariance.as_ref().map_or(f64::NAN, |cov| {
            let g = nalgebra::DVector::from_column_slice(&gradient);
            1.96 * (g.transpose() * cov * &g)[(0, 0)].max(0.0).sqrt()
        })
    };
    let estimate = |value: f64, gradient| Estimate {
        value,
        relative_95: bound(gradient),
    };
    let unit = |i: usize| {
        let mut g = [0.0; 5];
        g[i] = 1.0;
        g
    };
    let (m1, m2) = (model.m1_kg, model.m2_kg);
    let total = m1 + m2;
    let residual_rms = modelled(&mut responses, &model, setup, te);
    let reversals = reversals(record.motor_pos_m);
    let viscous_friction_biased = reversals > 0 && !fv_fixed;
    let mut warnings = warnings(
        record,
        saturated_share,
        fv_fixed.then_some(fixed_fv),
        viscous_friction_biased.then_some(reversals),
        &minimum,
    );
    let (measured_resonances_hz, measured_anti_resonances_hz) = measured_extremes(&responses[0]);
    let two_mass_information = chain::information(&minimum);
    let order = choose_order(
        &mut responses,
        &model,
        (residual_rms, two_mass_information),
        (&measured_resonances_hz, &measured_anti_resonances_hz),
        setup,
        te,
        modes_asked,
    );
    model_warnings(
        &mut warnings,
        &order,
        &responses[0],
        residual_rms,
        &measured_resonances_hz,
    );
    let mean_coherence = mean_coherence(&responses[0].frf, band);
    FlexibleFit {
        m1_kg: estimate(m1, unit(0)),
        m2_kg: estimate(m2, unit(1)),
        total_mass_kg: estimate(total, [m1 / total, m2 / total, 0.0, 0.0, 0.0]),
        stiffness_n_per_m: estimate(model.stiffness_n_per_m, unit(2)),
        damper_n_s_per_m: estimate(model.damper_n_s_per_m, unit(3)),
        viscous_friction_n_s_per_m: estimate(model.viscous_friction_n_s_per_m, unit(4)),
        resonance_hz: estimate(
            model.resonance_hz(),
            [-0.5 * m2 / total, -0.5 * m1 / total, 0.5, 0.0, 0.0],
        ),
        resonance_damping: model.resonance_damping(),
        anti_resonance_hz: estimate(model.anti_resonance_hz(), [0.0, -0.5, 0.5, 0.0, 0.0]),
        anti_resonance_damping: estimate(
            model.anti_resonance_damping(),
            [0.0, -0.5, -0.5, 1.0, 0.0],
        ),
        residual_rms,
        band_hz: band,
        mean_coherence,
        saturated_share,
        from_excitation: record.excitation_a.is_some(),
        responses,
        iterations: minimum.iterations,
        viscous_friction_fixed: fv_fixed,
        reversals,
        viscous_friction_biased,
        measured_resonances_hz,
        measured_anti_resonances_hz,
        warnings,
        model,
        chain: order.chain,
        modes: order.modes,
        two_mass_information,
        order_note: order.note,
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
    fn the_unwrapped_phase_turns_continuously_through_minus_180_degrees() {
        let degrees = [-170.0_f64, -179.0, 179.0, 170.0, 100.0, 30.0];
        let response: Vec<Complex64> = degrees
            .iter()
            .map(|d| Complex64::from_polar(1.0, d.to_radians()))
            .collect();
        let unwrapped = unwrapped_phase_deg(&response);
        let expected = [-170.0, -179.0, -181.0, -190.0, -260.0, -330.0];
        for (u, e) in unwrapped.iter().zip(expected) {
            assert!((u - e).abs() < 1e-9, "{unwrapped:?}");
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
