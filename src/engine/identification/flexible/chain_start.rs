//! The spectra a chain's fit starts from ([`super::chain`]): the masses and springs of the chain
//! the measured resonances and anti-resonances give (Gladwell's inverse problem, see the chain's
//! notes), and the spectra of a chain of more modes than the response shows, its missing modes
//! put beside the ones it shows. It knows the chain's figures as numbers, not the chain.

use std::f64::consts::TAU;

use nalgebra::DVector;

/// The chain whose free modes are `resonances_hz` and whose modes with the motor held are
/// `anti_resonances_hz` (as many, interlaced: `a₁ < r₁ < a₂ < r₂ < …`), of `total_mass_kg`:
/// its masses and stiffnesses (see the module's notes). `None` when the spectra do not interlace.
#[must_use]
pub(super) fn from_spectra(
    total_mass_kg: f64,
    resonances_hz: &[f64],
    anti_resonances_hz: &[f64],
) -> Option<(Vec<f64>, Vec<f64>)> {
    let square = |f: &f64| (TAU * f).powi(2);
    let lambda: Vec<f64> = std::iter::once(0.0)
        .chain(resonances_hz.iter().map(square))
        .collect();
    let mu: Vec<f64> = anti_resonances_hz.iter().map(square).collect();
    let n = lambda.len();
    if mu.len() + 1 != n || (0..mu.len()).any(|j| !(lambda[j] < mu[j] && mu[j] < lambda[j + 1])) {
        return None;
    }
    // The squared first components of the free modes' unit shapes.
    let first: Vec<f64> = (0..n)
        .map(|i| {
            let up: f64 = mu.iter().map(|m| m - lambda[i]).product();
            let down: f64 = (0..n)
                .filter(|&k| k != i)
                .map(|k| lambda[k] - lambda[i])
                .product();
            up / down
        })
        .collect();
    if first.iter().any(|u| !u.is_finite() || *u <= 0.0) {
        return None;
    }
    let norm: f64 = first.iter().sum();
    // Lanczos on diag(λ) from u₀: the Jacobi matrix's off-diagonal β (its diagonal α, the
    // springs' sums over the masses, follows).
    let mut q = DVector::from_iterator(n, first.iter().map(|u| (u / norm).sqrt()));
    let mut previous = DVector::zeros(n);
    let mut beta = Vec::new();
    let mut basis = Vec::new();
    for j in 0..n {
        let lq = DVector::from_iterator(n, q.iter().zip(&lambda).map(|(x, l)| x * l));
        let a = q.dot(&lq);
        basis.push(q.clone());
        if j + 1 == n {
            break;
        }
        let b_previous = beta.last().copied().unwrap_or(0.0);
        let r = lq - &q * a - &previous * b_previous;
        let b = r.norm();
        if !b.is_finite() || b <= 0.0 {
            return None;
        }
        beta.push(b);
        previous = q;
        q = r / b;
    }
    // The rigid mode (λ = 0, the first) in the Lanczos basis: its components are the basis
    // vectors' first entries, proportional to √m.
    let root: Vec<f64> = basis.iter().map(|v| v[0].abs()).collect();
    let sum: f64 = root.iter().map(|r| r * r).sum();
    let masses: Vec<f64> = root.iter().map(|r| total_mass_kg * r * r / sum).collect();
    let stiffness: Vec<f64> = beta
        .iter()
        .enumerate()
        .map(|(j, b)| b * (masses[j] * masses[j + 1]).sqrt())
        .collect();
    masses
        .iter()
        .chain(&stiffness)
        .all(|v| v.is_finite() && *v > 0.0)
        .then_some((masses, stiffness))
}

/// The interlaced spectra of a chain of `modes` modes from the measured `resonances_hz` and
/// `anti_resonances_hz` (each sorted): `a₁ < r₁ < a₂ < r₂ < …`, an event of the kind expected
/// next taken. One the response does not show is a mode that hardly moves the motor, whose
/// anti-resonance and resonance nearly cancel: a missing anti-resonance is put half a per cent
/// below the resonance that follows it, a missing resonance half a per cent above the
/// anti-resonance before it; beyond the measurement an anti-resonance a third above the last
/// resonance.
pub(super) fn interlaced(
    modes: usize,
    resonances_hz: &[f64],
    anti_resonances_hz: &[f64],
) -> (Vec<f64>, Vec<f64>) {
    let mut events: Vec<(f64, bool)> = resonances_hz
        .iter()
        .map(|&f| (f, true))
        .chain(anti_resonances_hz.iter().map(|&f| (f, false)))
        .collect();
    events.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (mut resonances, mut anti) = (Vec::new(), Vec::new());
    let mut last = None;
    let mut events = events.into_iter().peekable();
    while resonances.len() < modes {
        let want_resonance = anti.len() > resonances.len();
        let f = match (events.peek(), want_resonance) {
            (Some(&(f, is_resonance)), _) if is_resonance == want_resonance => {
                events.next();
                f
            }
            (_, true) => last.map_or(10.0, |l: f64| 1.005 * l),
            (Some(&(f, _)), false) => 0.995 * f,
            (None, false) => last.map_or(10.0, |l| 1.33 * l),
        };
        if want_resonance {
            resonances.push(f);
        } else {
            anti.push(f);
        }
        last = Some(f);
    }
    (resonances, anti)
}
