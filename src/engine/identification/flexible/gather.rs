//! The gathering of a flexible fit: the two-mass model fitted from its start, the order the
//! response asks for ([`super::order`]), and the [`FlexibleFit`] with its figures, bounds and what
//! the engineer should know about the record (its warnings). It does not read a record: the
//! entry points ([`super::identify`]) give it the measured responses and their provenance.

use super::error::FlexibleError;
use super::fit::{FlexibleFit, ResponseSource};
use super::order::{choose_order, model_warnings};
use super::record::{DriveSetup, OutputSignal};
use super::response::{
    DelayFit, Estimate, MeasuredResponse, SampledModel, bias_factor, information,
    measured_extremes, residual_rms,
};
use super::two_mass::{TwoMass, fit_two_mass};
use super::watch::{FitStage, FitWatch};
use crate::engine::identification::digits::figure_text;
use crate::engine::identification::frf::Frf;
use crate::engine::identification::least_squares::{self, Budget, Stop};

/// What the fit knows of where its responses come from, beyond the responses.
pub(super) struct Provenance {
    /// The responses whose sign was reversed because they counted against the current.
    pub(super) reversed: Vec<OutputSignal>,
    /// The response's source.
    pub(super) source: ResponseSource,
    /// Share of the record's samples at the current limit [-].
    pub(super) saturated_share: f64,
    /// The motor's reversals during the record.
    pub(super) reversals: usize,
    /// Whether the response has a coherence (a given one may not).
    pub(super) has_coherence: bool,
}

/// The mean coherence over the lines of `band`.
pub(super) fn mean_coherence(frf: &Frf, band: (f64, f64)) -> f64 {
    let (sum, count) = frf
        .coherence
        .iter()
        .zip(&frf.frequency_hz)
        .filter(|(_, f)| (band.0..=band.1).contains(*f))
        .fold((0.0, 0usize), |(s, c), (g, _)| (s + g, c + 1));
    sum / count.max(1) as f64
}

/// Fills each response's `model` with `model`'s, and returns the RMS over the used lines of
/// `|ln(model/measured)|` [-].
fn modelled(
    responses: &mut [MeasuredResponse],
    model: &TwoMass,
    setup: &DriveSetup,
    (te, delay_s): (f64, f64),
) -> f64 {
    let modelled = model.model_responses(responses, setup, te, delay_s);
    let rms = residual_rms(responses, &modelled);
    for (m, lines) in responses.iter_mut().zip(modelled) {
        m.model = lines;
    }
    rms
}

/// What the engineer should know about the record and the fit.
fn warnings(
    provenance: &Provenance,
    held_fv: Option<f64>,
    biased_by_reversals: Option<usize>,
    minimum: &least_squares::Minimum,
) -> Vec<String> {
    let mut warnings = Vec::new();
    for output in &provenance.reversed {
        warnings.push(format!(
            "the {} counts against the current (below the first anti-resonance its response \
             points the other way from a mass's): the sensor or the force constant's sign is \
             reversed; fitted with its sign reversed: check the drive's direction before closing \
             a loop on it",
            output.name()
        ));
    }
    let saturated_share = provenance.saturated_share;
    if provenance.source == ResponseSource::Current {
        warnings.push(
            "the record has no excitation column: the response was estimated from the current, \
             which a closed loop biases toward the inverse of its controller"
                .to_owned(),
        );
    }
    if provenance.source == ResponseSource::Given && held_fv.is_none() {
        warnings.push(
            "a measured response cannot say whether the axis reversed while it was measured: if \
             it did, dry friction's equivalent damping is in the fitted fv, which then comes out \
             high; measure with a speed offset, or fit fv with the rigid model from a move"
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

/// A delay the fit found negative beyond its noise: the response leads the model, which no drive
/// does (a current column recorded late, a wrong sample time); left out and said.
fn negative_delay_warning(delay: &DelayFit) -> Option<String> {
    match delay {
        DelayFit::Negative(lead_s) => Some(format!(
            "the response leads the model by {} ms, a negative delay no drive has: left out of \
             the fit; check that the current column is not recorded later than the positions and \
             the sample time",
            figure_text(lead_s * 1e3, 3)
        )),
        DelayFit::Kept { .. } | DelayFit::NotSignificant => None,
    }
}

/// A record too short to reach below the mode is refused before the fit; a given response is
/// what it is, and said when it starts above a third of the anti-resonance.
fn given_band_warning(
    provenance: &Provenance,
    band: (f64, f64),
    model: &TwoMass,
) -> Option<String> {
    let anti_resonance_hz = model.anti_resonance_hz();
    (provenance.source == ResponseSource::Given && band.0 > anti_resonance_hz / 3.0).then(|| {
        format!(
            "the response starts at {:.4} Hz, above a third of the anti-resonance ({:.4} Hz): \
             the total mass, hence the split between m1 and m2, rests on the few lines below \
             the mode; measure from {:.4} Hz",
            band.0,
            anti_resonance_hz,
            anti_resonance_hz / 3.0
        )
    })
}

/// Why `budget` ended the work in `stage`, as the fit's error: cancelled, or out of time.
fn spent(stop: Stop, (limit_s, stage): (f64, &'static str)) -> Option<FlexibleError> {
    match stop {
        Stop::Cancelled => Some(FlexibleError::Cancelled),
        Stop::OutOfTime => Some(FlexibleError::OutOfTime { limit_s, stage }),
        Stop::Converged | Stop::Iterations | Stop::NotFinite => None,
    }
}

/// Whether `budget` ended the chain's fit: cancelled, or out of time for a chain asked for (one
/// the response asked for is dropped, the two-mass model kept and said).
fn chain_spent(
    budget: Budget<'_>,
    limit_s: f64,
    modes_asked: Option<usize>,
) -> Result<(), FlexibleError> {
    match budget
        .spent()
        .and_then(|stop| spent(stop, (limit_s, "fitting the chain")))
    {
        Some(FlexibleError::Cancelled) => Err(FlexibleError::Cancelled),
        Some(error) if modes_asked.is_some_and(|m| m > 1) => Err(error),
        _ => Ok(()),
    }
}

/// Fits the two-mass model to `responses` from `start`, lets the response choose the order, and
/// gathers the [`FlexibleFit`] with what the engineer should know.
pub(super) fn fit(
    mut responses: Vec<MeasuredResponse>,
    start: TwoMass,
    setup: &DriveSetup,
    (te, band): (f64, (f64, f64)),
    provenance: Provenance,
    (modes_asked, load_mass): (Option<usize>, Option<usize>),
    ((budget, limit_s), watch): ((Budget<'_>, f64), &FitWatch<'_>),
) -> Result<FlexibleFit, FlexibleError> {
    let fixed_fv = setup.viscous_friction_n_s_per_m.unwrap_or(0.0).max(0.0);
    (watch.progress)(FitStage::TwoMass);
    let fitted = fit_two_mass(&responses, &start, setup, te, fixed_fv, budget);
    let (minimum, fv_fixed) = (&fitted.minimum, fitted.fv_fixed);
    if let Some(error) = spent(minimum.stop, (limit_s, "fitting the two-mass model")) {
        return Err(error);
    }
    let model = TwoMass::from_logarithms(&fitted.parameters, fixed_fv);
    // A figure whose logarithm has `gradient` in the parameters' logarithms, with its bound.
    let widening = bias_factor(&minimum.residuals);
    let estimate = |value: f64, gradient: [f64; 5]| {
        Estimate::from_covariance(
            value,
            fitted.covariance.as_ref(),
            &fitted.gradient(gradient),
        )
        .widened(widening)
    };
    let unit = |i: usize| {
        let mut g = [0.0; 5];
        g[i] = 1.0;
        g
    };
    let (m1, m2) = (model.m1_kg, model.m2_kg);
    let total = m1 + m2;
    let residual_rms = modelled(&mut responses, &model, setup, (te, fitted.delay.seconds()));
    let reversals = provenance.reversals;
    let viscous_friction_biased = reversals > 0 && !fv_fixed;
    let mut warnings = warnings(
        &provenance,
        fv_fixed.then_some(fixed_fv),
        viscous_friction_biased.then_some(reversals),
        minimum,
    );
    warnings.extend(negative_delay_warning(&fitted.delay));
    warnings.extend(given_band_warning(&provenance, band, &model));
    let (measured_resonances_hz, measured_anti_resonances_hz) = measured_extremes(&responses[0]);
    let two_mass_information = information(minimum);
    let order = choose_order(
        &mut responses,
        &model,
        (residual_rms, two_mass_information),
        (&measured_resonances_hz, &measured_anti_resonances_hz),
        (setup, te),
        (modes_asked, load_mass),
        (budget, watch),
    );
    chain_spent(budget, limit_s, modes_asked)?;
    let misfit = model_warnings(
        &mut warnings,
        &order,
        &responses,
        residual_rms,
        &measured_resonances_hz,
    );
    let mean_coherence = provenance
        .has_coherence
        .then(|| mean_coherence(&responses[0].frf, band));
    Ok(FlexibleFit {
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
        saturated_share: provenance.saturated_share,
        source: provenance.source,
        responses,
        iterations: minimum.iterations,
        converged: minimum.converged,
        misfit,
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
        delay_s: fitted.delay.estimate(),
        current_loop_bandwidth_hz: setup.current_loop_bandwidth_hz,
    })
}
