//! The exact sampled response of a model written as modes: what both flexible models (the
//! two-mass model and the chain) compute their responses with. It names neither model.
//!
//! A continuous response written as a sum of modes `Rᵢ/(s − λᵢ)` is held over a sample as the
//! drive holds the current, each mode `Rᵢ·(e^{λᵢTe} − 1)/λᵢ / (z − e^{λᵢTe})`: the response of the
//! simulation's zero-order-hold plant to the last bit, with the half-sample delay of the hold
//! and its magnitude droop, where `G(jω)·e^{−jωTe/2}` would be off by `(ωTe)²/12` at the top
//! of the band. For a position, the integrator and the friction's slow pole `a ≈ −fv/(m1 + m2)`
//! are held together as one rigid body `(α + β·s)/(s·(s − a))`: apart, their residues `±kf/fv`
//! would cancel to a part in `kf/(fv·|X1/I|)` and the friction's effect drown in rounding.

use std::f64::consts::TAU;

use realfft::num_complex::Complex64;

use super::record::{DriveSetup, OutputSignal};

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
pub(super) fn multiply(a: &[f64], b: &[f64]) -> Vec<f64> {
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
