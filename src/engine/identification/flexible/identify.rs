//! The flexible fit's entry points: [`identify_flexible`], [`identify_flexible_in`] and
//! [`identify_flexible_with`] (with its [`FitOptions`]) check the drive and the record, estimate
//! the responses over the band the record resolves, start and fit the two-mass model, let the
//! response choose the order ([`super::order`]) and gather the [`FlexibleFit`] with what the
//! engineer should know about the record. The roof of the flexible models: nothing in them names
//! it.

use std::f64::consts::TAU;
use std::time::{Duration, Instant};

use super::chain::MAX_MODES;
use super::error::FlexibleError;
use super::fit::{FlexibleFit, ResponseSource};
use super::gather::{Provenance, fit, mean_coherence};
use super::given::{GivenFrf, MIN_GIVEN_LINES};
use super::record::{DriveSetup, LoadSignal, OutputSignal, Record};
use super::response::{MeasuredResponse, counts_against, measured_extremes};
use super::two_mass::{TwoMass, start_from_peaks};
use super::watch::{FitStage, FitWatch};
use crate::engine::identification::frf::{self, Frf, OutputKind};
use crate::engine::identification::least_squares::Budget;
use crate::engine::identification::statistics::white_noise_rms;

/// Lowest coherence of a line the fit uses [-].
const MIN_LINE_COHERENCE: f64 = 0.2;
/// Lowest mean coherence over the band [-].
const MIN_MEAN_COHERENCE: f64 = 0.5;
/// Largest share of clipped samples [-].
const MAX_SATURATED_SHARE: f64 = 0.01;
/// Lines the coherence is averaged over when the excited band is narrowed to where it
/// supports the fit ([`supported_band`]).
const SMOOTHED_LINES: usize = 5;
/// Fewest lines of a band narrowed to where the coherence supports the fit.
const MIN_SUPPORTED_LINES: usize = 20;
/// A line is excited when the reference drives at least this share of its largest line's input
/// power into it [-].
const EXCITED_SHARE: f64 = 1e-2;

/// Identifies the two-mass model from `record`, with the drive's `setup`, over the band the record
/// resolves of the one its excitation put power in ([`identify_flexible_in`] with no band asked).
///
/// # Errors
/// A record that cannot give a trustworthy fit, with what to change in the experiment.
pub fn identify_flexible(
    record: &Record<'_>,
    setup: &DriveSetup,
) -> Result<FlexibleFit, FlexibleError> {
    identify_flexible_with(record, setup, FitOptions::default())
}

/// What a flexible fit may be told beyond the record and the drive.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FitOptions {
    /// The band to fit over (lowest, highest) \[Hz], instead of the excited band.
    pub band_hz: Option<(f64, f64)>,
    /// The model's number of modes, 1 (the two-mass model) to [`MAX_MODES`], instead of the one
    /// the response asks for.
    pub modes: Option<usize>,
    /// The mass the load signal measures, 1-based from the motor: 2 (the two-mass model's load)
    /// to the last mass of the model (at most [`MAX_MODES`] + 1, and the modes asked for plus
    /// one); `None`: the model's last mass. A load sensor on a middle mass of a chain (`m2` of
    /// three) reads that mass; a load mass beyond the model's masses is refused
    /// ([`FlexibleError::DriveSetup`], field `load_mass`).
    pub load_mass: Option<usize>,
    /// The longest the fit may take \[s], > 0; `None`: [`TIME_LIMIT_S`]. Beyond it the fit stops
    /// and says so ([`FlexibleError::OutOfTime`]), or keeps the two-mass model when only the
    /// chain's fit ran out, and says so.
    pub time_limit_s: Option<f64>,
}

/// The time limit of a fit when none is asked for \[s]: a guard far above what a fit takes (its
/// iterations are bounded; a 20 s record at 4 kHz is fitted in well under a second, see the
/// speed chapter), so that no record keeps a caller waiting.
pub const TIME_LIMIT_S: f64 = 10.0;

/// The budget of a fit started now with `options` and `watch`, checked.
fn budget<'a>(
    options: &FitOptions,
    watch: &FitWatch<'a>,
) -> Result<(Budget<'a>, f64), FlexibleError> {
    let limit_s = options.time_limit_s.unwrap_or(TIME_LIMIT_S);
    if !(limit_s > 0.0 && limit_s.is_finite()) {
        return Err(FlexibleError::DriveSetup {
            field: "time_limit_s",
            value: limit_s,
            allowed: "a positive time in s",
        });
    }
    let budget = Budget {
        deadline: Some(Instant::now() + Duration::from_secs_f64(limit_s)),
        cancel: Some(watch.cancel),
    };
    Ok((budget, limit_s))
}

/// As [`identify_flexible_with`], over `band_hz` (lowest, highest) when given instead of the
/// excited band, the model's order the one the response asks for.
///
/// # Errors
/// As [`identify_flexible_with`].
pub fn identify_flexible_in(
    record: &Record<'_>,
    setup: &DriveSetup,
    band_hz: Option<(f64, f64)>,
) -> Result<FlexibleFit, FlexibleError> {
    identify_flexible_with(
        record,
        setup,
        FitOptions {
            band_hz,
            ..FitOptions::default()
        },
    )
}

/// As [`identify_flexible`], with `options`: the band (cut to what the record resolves: from
/// [`RESOLVED_LINES`](crate::engine::identification::RESOLVED_LINES) lines of the estimate's
/// resolution up) and the model's order.
///
/// A record whose resolution keeps the band from reaching a third of the anti-resonance, which
/// the fit needs below the mode, is refused with how long it must be. The order is the number of
/// resonances or anti-resonances the measured response shows (two where the two-mass model
/// misfits), kept when it lowers the information criterion below the two-mass model's; an order asked
/// for is fitted as asked.
///
/// # Errors
/// As [`identify_flexible`]; a band whose ends are not positive and ordered; a number of modes out
/// of range.
pub fn identify_flexible_with(
    record: &Record<'_>,
    setup: &DriveSetup,
    options: FitOptions,
) -> Result<FlexibleFit, FlexibleError> {
    identify_flexible_watched(record, setup, options, &FitWatch::none())
}

/// As [`identify_flexible_with`], reporting each stage to `watch` and stopping when its cancel
/// flag is set.
///
/// # Errors
/// As [`identify_flexible_with`]; [`FlexibleError::Cancelled`] once cancelled,
/// [`FlexibleError::OutOfTime`] beyond the time limit.
pub fn identify_flexible_watched(
    record: &Record<'_>,
    setup: &DriveSetup,
    options: FitOptions,
    watch: &FitWatch<'_>,
) -> Result<FlexibleFit, FlexibleError> {
    check_setup(setup)?;
    check_modes(options.modes, options.load_mass)?;
    let budget = budget(&options, watch)?;
    (watch.progress)(FitStage::Estimating);
    let band_hz = options.band_hz;
    let te = record.sample_time_s;
    let n = record.current_a.len();
    let saturated_share = saturated_share(record, setup)?;
    let (reference, reference_name) = match record.excitation_a {
        Some(e) => (e, "excitation column"),
        None => (record.current_a, "current column"),
    };
    let segment = frf::longest_segment(n);
    let estimate = |output: &[f64], kind| {
        frf::closed_loop_frf_with(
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
    let chosen = asked_band(band_hz)?.unwrap_or(excited);
    // What the record resolves: a line a leaking excitation (an untapered chirp) put power on
    // below that is not part of the band.
    let resolved_hz = frf::resolved_from_hz(segment, te);
    let band = (chosen.0.max(resolved_hz), chosen.1);
    let too_short = |f_min_hz: f64| FlexibleError::from(frf::too_short(n, te, f_min_hz));
    if band.1 <= band.0 {
        return Err(too_short(chosen.0));
    }
    let (band, narrowed) = coherent_band(&motor, band, band_hz.is_some())?;
    let mut responses = vec![measured(OutputSignal::MotorPosition, motor, band)];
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
    let reversed = reverse_counting_against(&mut responses, setup, te, &start);
    // The start's fv reads the motor response's phase: taken again on the corrected sign.
    let start = if reversed.contains(&OutputSignal::MotorPosition) {
        start_from_peaks(&responses[0], setup, band)?
    } else {
        start
    };
    let provenance = Provenance {
        reversed,
        source: if record.excitation_a.is_some() {
            ResponseSource::Excitation
        } else {
            ResponseSource::Current
        },
        saturated_share,
        reversals: reversals(record.motor_pos_m),
        has_coherence: true,
    };
    let mut fitted = fit(
        responses,
        start,
        setup,
        (te, band),
        provenance,
        (options.modes, options.load_mass),
        (budget, watch),
    )?;
    fitted.warnings.splice(0..0, narrowed);
    Ok(fitted)
}

/// Identifies the flexible model from a frequency response measured elsewhere (`given`: a
/// drive tool's or an analyser's export), with the drive's `setup` and `options` as
/// [`identify_flexible_with`]: over the band asked for or the response's lines, the order the
/// response asks for unless one is asked. The same models and the same fit as from a time
/// record; no record, hence no saturation or reversal known, and `fv` held where the band
/// does not determine it.
///
/// # Errors
/// A line out of range ([`FlexibleError::GivenLine`]), too few lines, a drive figure or an
/// option out of range, a coherence too low, a band that does not hold the two-mass shape.
pub fn identify_flexible_from_frf(
    given: &GivenFrf,
    setup: &DriveSetup,
    options: FitOptions,
) -> Result<FlexibleFit, FlexibleError> {
    identify_flexible_from_frf_watched(given, setup, options, &FitWatch::none())
}

/// As [`identify_flexible_from_frf`], reporting each stage to `watch` and stopping when its
/// cancel flag is set.
///
/// # Errors
/// As [`identify_flexible_from_frf`]; [`FlexibleError::Cancelled`] once cancelled,
/// [`FlexibleError::OutOfTime`] beyond the time limit.
pub fn identify_flexible_from_frf_watched(
    given: &GivenFrf,
    setup: &DriveSetup,
    options: FitOptions,
    watch: &FitWatch<'_>,
) -> Result<FlexibleFit, FlexibleError> {
    check_setup(setup)?;
    check_modes(options.modes, options.load_mass)?;
    let budget = budget(&options, watch)?;
    let frf = given.position_frf()?;
    let lines = (
        frf.frequency_hz[0],
        frf.frequency_hz[frf.frequency_hz.len() - 1],
    );
    let band =
        asked_band(options.band_hz)?.map_or(lines, |(lo, hi)| (lo.max(lines.0), hi.min(lines.1)));
    let responses = vec![measured(OutputSignal::MotorPosition, frf, band)];
    if responses[0].used.iter().filter(|u| **u).count() < MIN_GIVEN_LINES {
        return Err(FlexibleError::TooFewLines {
            lines: responses[0].used.iter().filter(|u| **u).count(),
            needed: MIN_GIVEN_LINES,
        });
    }
    if given.coherence.is_some() {
        let mean = mean_coherence(&responses[0].frf, band);
        if mean < MIN_MEAN_COHERENCE {
            return Err(FlexibleError::LowCoherence {
                from_hz: band.0,
                to_hz: band.1,
                mean,
            });
        }
    }
    let start = start_from_peaks(&responses[0], setup, band)?;
    let mut responses = responses;
    let reversed = reverse_counting_against(&mut responses, setup, given.sample_time_s, &start);
    let start = if reversed.contains(&OutputSignal::MotorPosition) {
        start_from_peaks(&responses[0], setup, band)?
    } else {
        start
    };
    let provenance = Provenance {
        reversed,
        source: ResponseSource::Given,
        saturated_share: 0.0,
        reversals: 0,
        has_coherence: given.coherence.is_some(),
    };
    fit(
        responses,
        start,
        setup,
        (given.sample_time_s, band),
        provenance,
        (options.modes, options.load_mass),
        (budget, watch),
    )
}

/// Reverses each of `responses` that counts against the current below the lowest
/// anti-resonance (the measured one or `start`'s; see [`counts_against`]), and names them.
fn reverse_counting_against(
    responses: &mut [MeasuredResponse],
    setup: &DriveSetup,
    te: f64,
    start: &TwoMass,
) -> Vec<OutputSignal> {
    let lowest = measured_extremes(&responses[0])
        .1
        .first()
        .copied()
        .unwrap_or(f64::INFINITY)
        .min(start.anti_resonance_hz());
    let mut reversed = Vec::new();
    for response in responses.iter_mut() {
        if counts_against(response, setup, te, 0.7 * lowest) {
            for h in &mut response.frf.response {
                *h = -*h;
            }
            reversed.push(response.output);
        }
    }
    reversed
}

/// The band to fit of `motor` over `band`: `band` where its mean coherence reaches
/// [`MIN_MEAN_COHERENCE`]; else, unless it was `asked` for, the stretch the coherence supports
/// ([`supported_band`]) and the sentence that says so.
///
/// # Errors
/// [`FlexibleError::LowCoherence`] for a band asked for, or one without such a stretch.
fn coherent_band(
    motor: &Frf,
    band: (f64, f64),
    asked: bool,
) -> Result<((f64, f64), Option<String>), FlexibleError> {
    let mean_coherence = mean_coherence(motor, band);
    // A band asked for is fitted as asked; the excited band is narrowed to where the coherence
    // supports the fit, and the narrowing said.
    if mean_coherence >= MIN_MEAN_COHERENCE {
        return Ok((band, None));
    }
    match supported_band(motor, band).filter(|_| !asked) {
        Some(supported) => {
            let warning = format!(
                "band narrowed to {:.4}–{:.4} Hz where the coherence supports it; over the \
                 excited band {:.4}–{:.4} Hz it is {mean_coherence:.2}",
                supported.0, supported.1, band.0, band.1
            );
            Ok((supported, Some(warning)))
        }
        None => Err(FlexibleError::LowCoherence {
            from_hz: band.0,
            to_hz: band.1,
            mean: mean_coherence,
        }),
    }
}

/// The share of `record`'s samples at the drive's current limit [-], refused beyond
/// [`MAX_SATURATED_SHARE`].
fn saturated_share(record: &Record<'_>, setup: &DriveSetup) -> Result<f64, FlexibleError> {
    let saturated = setup.current_limit_a.map_or(0, |limit| {
        record
            .current_a
            .iter()
            .filter(|i| i.abs() >= 0.99 * limit)
            .count()
    });
    let share = saturated as f64 / record.current_a.len().max(1) as f64;
    if share > MAX_SATURATED_SHARE {
        return Err(FlexibleError::Saturated {
            limit_a: setup.current_limit_a.unwrap_or(f64::INFINITY),
            samples: saturated,
            percent: 100.0 * share,
        });
    }
    Ok(share)
}

/// The band asked for, checked.
fn asked_band(band_hz: Option<(f64, f64)>) -> Result<Option<(f64, f64)>, FlexibleError> {
    match band_hz {
        Some((lo, hi)) if !(lo > 0.0 && hi > lo && hi.is_finite()) => {
            Err(FlexibleError::DriveSetup {
                field: "band_hz",
                value: if lo > 0.0 { hi } else { lo },
                allowed: "a band LOW..HIGH in Hz, 0 < LOW < HIGH",
            })
        }
        asked => Ok(asked),
    }
}

fn check_modes(modes: Option<usize>, load_mass: Option<usize>) -> Result<(), FlexibleError> {
    match modes {
        Some(n) if !(1..=MAX_MODES).contains(&n) => {
            return Err(FlexibleError::DriveSetup {
                field: "modes",
                value: n as f64,
                allowed: "1 (the two-mass model) to 4 modes",
            });
        }
        _ => {}
    }
    // The load sensor's mass: 2 to the model's last (the modes asked for, plus one).
    let last = modes.map_or(MAX_MODES + 1, |n| n + 1);
    match load_mass {
        Some(m) if !(2..=last).contains(&m) => Err(FlexibleError::DriveSetup {
            field: "load_mass",
            value: m as f64,
            allowed: if modes.is_some() {
                "a mass of the model asked for: 2 to its last (the modes asked for plus one)"
            } else {
                "a mass of a chain: 2 to 5"
            },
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

/// The band where the reference drove the input (the drive's command): from the first to the
/// last line carrying [`EXCITED_SHARE`] of the largest line's input power.
fn excited_band(frf: &Frf) -> Option<(f64, f64)> {
    let peak = frf.input_power.iter().copied().fold(0.0, f64::max);
    if !(peak > 0.0 && peak.is_finite()) {
        return None;
    }
    let excited = |k: &usize| frf.input_power[*k] >= EXCITED_SHARE * peak;
    let first = (0..frf.input_power.len()).find(excited)?;
    let last = (0..frf.input_power.len()).rev().find(excited)?;
    (last > first).then(|| (frf.frequency_hz[first], frf.frequency_hz[last]))
}

/// The stretch of `band` where the coherence supports a fit: the lines whose coherence,
/// averaged over [`SMOOTHED_LINES`] about each, is at least [`MIN_MEAN_COHERENCE`], contiguous
/// and at least [`MIN_SUPPORTED_LINES`] long; of several, the one holding the accelerance's
/// largest line (the resonance). `None` when no stretch is that long.
fn supported_band(frf: &Frf, band: (f64, f64)) -> Option<(f64, f64)> {
    let lines: Vec<usize> = (0..frf.frequency_hz.len())
        .filter(|k| (band.0..=band.1).contains(&frf.frequency_hz[*k]))
        .collect();
    let half = SMOOTHED_LINES / 2;
    let supported: Vec<bool> = (0..lines.len())
        .map(|i| {
            let near = &lines[i.saturating_sub(half)..(i + half + 1).min(lines.len())];
            let mean = near.iter().map(|k| frf.coherence[*k]).sum::<f64>() / near.len() as f64;
            mean >= MIN_MEAN_COHERENCE
        })
        .collect();
    // The stretches (first, last index into `lines`), long enough.
    let mut stretches = Vec::new();
    let mut start = None;
    for (i, s) in supported.iter().chain([&false]).enumerate() {
        match (*s, start) {
            (true, None) => start = Some(i),
            (false, Some(first)) => {
                if i - first >= MIN_SUPPORTED_LINES {
                    stretches.push((first, i - 1));
                }
                start = None;
            }
            _ => {}
        }
    }
    let accelerance = |i: usize| {
        let k = lines[i];
        frf.frequency_hz[k].powi(2) * frf.response[k].norm()
    };
    let peak = stretches
        .iter()
        .flat_map(|(a, b)| *a..=*b)
        .max_by(|i, j| accelerance(*i).total_cmp(&accelerance(*j)))?;
    let (first, last) = stretches
        .into_iter()
        .find(|(a, b)| (*a..=*b).contains(&peak))?;
    Some((
        frf.frequency_hz[lines[first]],
        frf.frequency_hz[lines[last]],
    ))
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

/// How many times `position` turns back by more than a dead band of four of its smallest steps
/// (its encoder's count, for a quantised record), ten times its noise's RMS
/// ([`white_noise_rms`]) and 1 nm, whichever is largest: the reversals of the axis, at each of
/// which dry friction changes sign, not its encoder's flicker or its noise.
fn reversals(position: &[f64]) -> usize {
    let step = position
        .windows(2)
        .map(|w| (w[1] - w[0]).abs())
        .filter(|d| *d > 0.0)
        .fold(f64::INFINITY, f64::min);
    let dead_band = if step.is_finite() { 4.0 * step } else { 0.0 }
        .max(10.0 * white_noise_rms(position))
        .max(1e-9);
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
