//! The model order a record asks for: the chain fitted beside the two-mass model when the
//! measured response shows more than one resonance or anti-resonance (or the two-mass model
//! misfits), kept when it lowers the information criterion; and the warnings about the model the fit
//! gives (its convergence, its misfit and where it misses). It stands on both models.

use super::chain::{self, ChainFit, MAX_MODES};
use super::record::DriveSetup;
use super::response::{MeasuredResponse, measured_extremes, misfit_beyond_noise};
use super::two_mass::TwoMass;
use super::watch::{FitStage, FitWatch};
use crate::engine::identification::digits::quantity_text;
use crate::engine::identification::least_squares::{Budget, Stop};

/// The misfit beyond the record's noise at which a model is said not to fit [-]: five times what
/// a two-mass axis leaves under the acceptance's noise (about 0.02). The misfit is the residual
/// line by line beyond what the estimate's noise gives the line (`misfit_beyond_noise`): a
/// correct model on a noisy record leaves about 0.
pub const MISFIT_RESIDUAL: f64 = 0.1;

/// A sentence when the fitted model misses `motor`'s measurement (a residual beyond
/// [`MISFIT_RESIDUAL`]), naming the frequencies where it misses most: each stretch of lines whose
/// own misfit is more than twice the residual, by its worst line (the four worst stretches).
fn misfit_warning(
    motor: &MeasuredResponse,
    (residual_rms, misfit): (f64, f64),
    resonances_hz: &[f64],
) -> Option<String> {
    if misfit <= MISFIT_RESIDUAL {
        return None;
    }
    let off_at = |k: usize| (motor.model[k] / motor.frf.response[k]).ln().norm();
    // (the stretch's worst misfit, its frequency)
    let mut stretches: Vec<(f64, f64)> = Vec::new();
    let mut current: Option<(f64, f64)> = None;
    for (k, &f) in motor.frf.frequency_hz.iter().enumerate() {
        let off = if motor.used[k] { off_at(k) } else { 0.0 };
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
            "the two-mass model does not fit this record: its residual is {residual_rms:.2}, \
         {misfit:.2} beyond the record's noise where a two-mass axis leaves under \
         {MISFIT_RESIDUAL}{}; the axis may have a further mode: cut the band below it (--band) or \
         fit a model with more modes",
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

/// A sentence when the chain fitted misses the measurement still (a `misfit` beyond the
/// record's noise over [`MISFIT_RESIDUAL`]).
fn chain_misfit_warning(chain: &ChainFit, misfit: f64) -> Option<String> {
    (misfit > MISFIT_RESIDUAL).then(|| {
        format!(
            "the {}-mode model does not fit this record either: its residual is {:.2}, {misfit:.2} \
             beyond the record's noise where a well-fitted axis leaves under {MISFIT_RESIDUAL}; cut \
             the band (--band) or ask for another order (--modes)",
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
    responses: &[MeasuredResponse],
    residual_rms: f64,
    resonances_hz: &[f64],
) -> bool {
    let misfit = misfit_beyond_noise(responses);
    let motor = &responses[0];
    warnings.extend(
        order
            .undetermined
            .iter()
            .map(|r| format!("the data do not determine every mode asked for: {r}")),
    );
    let warning = match order.chain.as_ref().filter(|c| c.modes() == order.modes) {
        Some(c) => {
            warnings.retain(|w| !w.starts_with("the fit stopped"));
            if !c.converged {
                warnings.push(format!(
                    "the {}-mode fit stopped after {} iterations without converging",
                    c.modes(),
                    c.iterations
                ));
            }
            chain_misfit_warning(c, misfit)
        }
        None => misfit_warning(motor, (residual_rms, misfit), resonances_hz),
    };
    let misfits = warning.is_some();
    warnings.extend(warning);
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
    /// Why the data do not determine a mode of the chain asked for (each a sentence).
    pub(super) undetermined: Vec<String>,
}

/// Fits the chain the response asks for (its resonances, a load signal's too, or its
/// anti-resonances, counted; two where the two-mass model's residual is beyond
/// [`MISFIT_RESIDUAL`]), or `modes_asked`, beside the two-mass `model` (its residual and
/// criterion `two_mass`), and keeps the one of lower information criterion unless an order was asked
/// for; the responses then show the chain's model.
pub(super) fn choose_order(
    responses: &mut [MeasuredResponse],
    model: &TwoMass,
    (residual_rms, two_mass_information): (f64, f64),
    (measured_resonances_hz, measured_anti_resonances_hz): (&[f64], &[f64]),
    (setup, te): (&DriveSetup, f64),
    (modes_asked, load_mass): (Option<usize>, Option<usize>),
    (budget, watch): (Budget<'_>, &FitWatch<'_>),
) -> Order {
    let resonances_for_order = resonances_for_order(responses, measured_resonances_hz);
    let resonances_for_order = &resonances_for_order[..];
    let shown = resonances_for_order
        .len()
        .max(measured_anti_resonances_hz.len());
    // The fewest modes of a chain the load signal's mass is on.
    let fewest = load_mass.map_or(2, |m| (m - 1).max(2));
    let wanted = modes_asked.unwrap_or(
        if shown >= 2 || misfit_beyond_noise(responses) > MISFIT_RESIDUAL {
            shown.clamp(2, MAX_MODES)
        } else {
            1
        },
    );
    // The chain asked for, or the highest order whose every mode the data determine.
    let band = used_band(responses);
    let (mut chain, mut rejected) = (None, Vec::new());
    let mut modes = wanted;
    while modes >= fewest && budget.spent().is_none() {
        (watch.progress)(FitStage::Chain(modes));
        let fitted = chain::fit(
            responses,
            modes,
            model,
            (resonances_for_order, measured_anti_resonances_hz),
            (setup, te, load_mass),
            budget,
        );
        let reason = undetermined_mode(&fitted, band);
        let keep = reason.is_none() || modes_asked.is_some();
        rejected.extend(reason.map(|r| format!("a {modes}-mode chain {r}")));
        if keep {
            chain = Some(fitted);
            break;
        }
        modes -= 1;
    }
    let mut added = String::new();
    if let Some(fitted) = chain.take_if(|_| modes_asked.is_none()) {
        let (kept, sentence) = more_modes(
            responses,
            fitted,
            (model, resonances_for_order, measured_anti_resonances_hz),
            (setup, te, load_mass),
            (budget, watch),
        );
        added = sentence;
        chain = Some(kept);
    }
    if modes_asked.is_none() && budget.spent() == Some(Stop::OutOfTime) {
        return Order {
            chain: None,
            modes: 1,
            note: format!(
                "the two-mass model: the {wanted}-mode fit did not end within the fit's time limit"
            ),
            undetermined: Vec::new(),
        };
    }
    let dropped = if rejected.is_empty() || modes_asked.is_some() {
        String::new()
    } else {
        format!(" ({})", rejected.join("; "))
    };
    let (modes, mut note) = chosen_note(
        chain.as_ref(),
        (residual_rms, two_mass_information),
        (
            resonances_for_order.len(),
            measured_anti_resonances_hz.len(),
        ),
        modes_asked.is_some(),
        !rejected.is_empty(),
    );
    note.push_str(&dropped);
    note.push_str(&added);
    if let Some(c) = chain.as_ref().filter(|c| c.modes() == modes) {
        // The responses show the model the fit gives.
        for (m, modelled) in responses.iter_mut().zip(&c.model_responses) {
            m.model.clone_from(modelled);
        }
    }
    Order {
        chain,
        modes,
        note,
        undetermined: if modes_asked.is_some() {
            rejected
        } else {
            Vec::new()
        },
    }
}

/// The modes of the model given and the order's note: `chain`'s when it was asked for
/// (`asked`) or lowers the information criterion of the two-mass model (its residual and
/// criterion `two_mass`), else the two-mass model's; `shown` the resonances and
/// anti-resonances the response shows, `rejected` whether chains were rejected.
fn chosen_note(
    chain: Option<&ChainFit>,
    (residual_rms, two_mass_information): (f64, f64),
    shown: (usize, usize),
    asked: bool,
    rejected: bool,
) -> (usize, String) {
    match chain {
        Some(c) if asked || c.information < two_mass_information => (
            c.modes(),
            format!(
                "{} modes{}: residual {:.3} against the two-mass model's {residual_rms:.3}, information criterion {:.0} against {two_mass_information:.0}",
                c.modes(),
                if asked {
                    " as asked".to_owned()
                } else {
                    format!(
                        " (the response shows {} and {})",
                        counted(shown.0, "resonance"),
                        counted(shown.1, "anti-resonance")
                    )
                },
                c.residual_rms,
                c.information
            ),
        ),
        Some(c) => (
            1,
            format!(
                "the two-mass model: a {}-mode fit does not lower the information criterion ({:.0} against {two_mass_information:.0})",
                c.modes(),
                c.information
            ),
        ),
        None if rejected => (1, "the two-mass model".to_owned()),
        None => (
            1,
            "the two-mass model: the response shows one resonance and one anti-resonance"
                .to_owned(),
        ),
    }
}

/// How far `chain` misses `responses` beyond their noise ([`misfit_beyond_noise`] with the
/// chain's model).
fn chain_misfit(responses: &[MeasuredResponse], chain: &ChainFit) -> f64 {
    let shown: Vec<MeasuredResponse> = responses
        .iter()
        .zip(&chain.model_responses)
        .map(|(m, modelled)| MeasuredResponse {
            model: modelled.clone(),
            ..m.clone()
        })
        .collect();
    misfit_beyond_noise(&shown)
}

/// `fitted`, or a chain of more modes (up to [`MAX_MODES`]) when `fitted` misses the record
/// beyond its noise: a mode that hardly stands out of the response (a load signal's mode on its
/// steep roll-off) is not counted among its extremes, yet a model without it misfits. Each order
/// up is fitted while the one below misfits and kept when the data determine its every mode and
/// it lowers the information criterion; with a sentence for the order's note when one is kept.
fn more_modes(
    responses: &[MeasuredResponse],
    fitted: ChainFit,
    (model, resonances_hz, anti_resonances_hz): (&TwoMass, &[f64], &[f64]),
    (setup, te, load_mass): (&DriveSetup, f64, Option<usize>),
    (budget, watch): (Budget<'_>, &FitWatch<'_>),
) -> (ChainFit, String) {
    let band = used_band(responses);
    let first = (fitted.modes(), chain_misfit(responses, &fitted));
    let mut best = (fitted, first.1);
    let mut misfit = first.1;
    for modes in first.0 + 1..=MAX_MODES {
        if misfit <= MISFIT_RESIDUAL || budget.spent().is_some() {
            break;
        }
        (watch.progress)(FitStage::Chain(modes));
        let more = chain::fit(
            responses,
            modes,
            model,
            (resonances_hz, anti_resonances_hz),
            (setup, te, load_mass),
            budget,
        );
        misfit = chain_misfit(responses, &more);
        if undetermined_mode(&more, band).is_none() && more.information < best.0.information {
            best = (more, misfit);
        }
    }
    if best.0.modes() == first.0 {
        return (best.0, String::new());
    }
    let sentence = format!(
        "; the {}-mode chain misses the record beyond its noise ({:.2}), the {}-mode one leaves {:.2}",
        first.0,
        first.1,
        best.0.modes(),
        best.1
    );
    (best.0, sentence)
}

/// The resonances the order counts: the motor response's `measured_resonances_hz`, or a load
/// signal's when it shows more (it sees a mode that hardly moves the motor) \[Hz].
fn resonances_for_order(
    responses: &[MeasuredResponse],
    measured_resonances_hz: &[f64],
) -> Vec<f64> {
    let load_resonances_hz = responses
        .get(1)
        .map_or_else(Vec::new, |load| measured_extremes(load).0);
    if load_resonances_hz.len() > measured_resonances_hz.len() {
        load_resonances_hz
    } else {
        measured_resonances_hz.to_vec()
    }
}

/// The band of `responses`' used lines, lowest and highest \[Hz].
fn used_band(responses: &[MeasuredResponse]) -> (f64, f64) {
    responses
        .iter()
        .flat_map(|m| {
            m.frf
                .frequency_hz
                .iter()
                .zip(&m.used)
                .filter(|(_, used)| **used)
                .map(|(f, _)| *f)
        })
        .fold((f64::INFINITY, 0.0), |(lo, hi), f| (lo.min(f), hi.max(f)))
}

/// Why the data do not determine a mode of `chain` fitted over `band`: a mass or a spring not
/// positive and finite, a mode missing, a resonance or an anti-resonance outside the band (by
/// more than 2 %) or without a bound; `None` when they determine every mode.
fn undetermined_mode(chain: &ChainFit, band: (f64, f64)) -> Option<String> {
    let positive = |v: f64| v.is_finite() && v > 0.0;
    if !(chain.model.masses_kg.iter().all(|m| positive(*m))
        && chain
            .model
            .springs
            .iter()
            .all(|(k, c)| positive(*k) && c.is_finite()))
    {
        return Some("has a mass or a spring that is not positive and finite".to_owned());
    }
    let modes = chain.modes();
    if chain.resonances_hz.len() != modes || chain.anti_resonances_hz.len() != modes {
        return Some("loses a mode (a spring too soft or too stiff to oscillate)".to_owned());
    }
    let (lo, hi) = (band.0 / 1.02, band.1 * 1.02);
    for (kind, estimates) in [
        ("resonance", &chain.resonances_hz),
        ("anti-resonance", &chain.anti_resonances_hz),
    ] {
        for f in estimates {
            if !(lo..=hi).contains(&f.value) {
                return Some(format!(
                    "puts a {kind} at {}, outside the band {:.2} to {:.2} Hz the record holds",
                    quantity_text(f.value, 2, "Hz"),
                    band.0,
                    band.1
                ));
            }
            if f.relative_95.is_none() {
                return Some(format!(
                    "has a {kind} at {} the record does not determine (no bound)",
                    quantity_text(f.value, 2, "Hz")
                ));
            }
        }
    }
    None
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
