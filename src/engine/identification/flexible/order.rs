//! The model order a record asks for: the chain fitted beside the two-mass model when the
//! measured response shows more than one resonance or anti-resonance (or the two-mass model
//! misfits), kept when it lowers Akaike's criterion; and the warnings about the model the fit
//! gives (its convergence, its misfit and where it misses). It stands on both models.

use super::chain::{self, ChainFit, MAX_MODES};
use super::record::DriveSetup;
use super::response::{MeasuredResponse, measured_extremes};
use super::two_mass::TwoMass;
use super::watch::{FitStage, FitWatch};
use crate::engine::identification::least_squares::{Budget, Stop};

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

/// The warnings about the model the fit gives: the chain's convergence and misfit when it is a
/// chain (the two-mass fit's convergence then not the model's), else the two-mass misfit; and
/// whether the model misfits.
pub(super) fn model_warnings(
    warnings: &mut Vec<String>,
    order: &Order,
    motor: &MeasuredResponse,
    residual_rms: f64,
    resonances_hz: &[f64],
) -> bool {
    let misfit = match order.chain.as_ref().filter(|c| c.modes() == order.modes) {
        Some(c) => {
            warnings.retain(|w| !w.starts_with("the fit stopped"));
            if !c.converged {
                warnings.push(format!(
                    "the {}-mode fit stopped after {} iterations without converging",
                    c.modes(),
                    c.iterations
                ));
            }
            chain_misfit_warning(c)
        }
        None => misfit_warning(motor, residual_rms, resonances_hz),
    };
    let misfits = misfit.is_some();
    warnings.extend(misfit);
    misfits
}

/// The model order a fit gives, and the chain fitted for it.
pub(super) struct Order {
    /// The chain fitted, when the response asked for one or one was asked for.
    pub(super) chain: Option<ChainFit>,
    /// The modes of the model the fit gives: 1 (the two-mass model) or the chain's.
    pub(super) modes: usize,
    /// How the order was chosen, a sentence.
    pub(super) note: String,
}

/// Fits the chain the response asks for (its resonances, a load signal's too, or its
/// anti-resonances, counted; two where the two-mass model's residual is beyond
/// [`MISFIT_RESIDUAL`]), or `modes_asked`, beside the two-mass `model` (its residual and
/// criterion `two_mass`), and keeps the one of lower Akaike criterion unless an order was asked
/// for; the responses then show the chain's model.
pub(super) fn choose_order(
    responses: &mut [MeasuredResponse],
    model: &TwoMass,
    (residual_rms, two_mass_information): (f64, f64),
    (measured_resonances_hz, measured_anti_resonances_hz): (&[f64], &[f64]),
    (setup, te): (&DriveSetup, f64),
    modes_asked: Option<usize>,
    (budget, watch): (Budget<'_>, &FitWatch<'_>),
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
        (watch.progress)(FitStage::Chain(wanted));
        chain::fit(
            responses,
            wanted,
            model,
            (resonances_for_order, measured_anti_resonances_hz),
            setup,
            te,
            budget,
        )
    });
    if chain.is_some() && modes_asked.is_none() && budget.spent() == Some(Stop::OutOfTime) {
        return Order {
            chain: None,
            modes: 1,
            note: format!(
                "the two-mass model: the {wanted}-mode fit did not end within the fit's time limit"
            ),
        };
    }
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
                        " (the response shows {} and {})",
                        counted(resonances_for_order.len(), "resonance"),
                        counted(measured_anti_resonances_hz.len(), "anti-resonance")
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

/// `n` of `noun`, in the plural unless one: `1 anti-resonance`, `2 resonances`.
fn counted(n: usize, noun: &str) -> String {
    format!("{n} {noun}{}", if n == 1 { "" } else { "s" })
}

#[cfg(test)]
mod tests {
    use super::counted;

    #[test]
    fn a_count_of_one_is_singular_and_any_other_plural() {
        assert_eq!(counted(1, "anti-resonance"), "1 anti-resonance", "one");
        assert_eq!(counted(2, "resonance"), "2 resonances", "two");
        assert_eq!(counted(0, "resonance"), "0 resonances", "none");
    }
}
