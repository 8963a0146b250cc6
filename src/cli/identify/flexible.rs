//! `identify --flexible` and `identify --frf`: the two-mass model fitted to a frequency-response
//! experiment's record or to a measured response read from a file, printed as a table or JSON,
//! its responses written as CSV, and applied to a scenario's plant.

use std::fmt::Write as _;
use std::path::Path;

use super::super::RecordArgs;
use super::super::record::read;
use super::{CliError, IdentifyArgs, Outcome, read_trace, stale_expectations};
use crate::engine::error::ScenarioError;
use crate::engine::identification::{
    AxisFrf, AxisUnits, ChainFit, CommandKind, DEFAULT_FORCE_CONSTANT_N_PER_A, DriveSetup,
    Estimate, FitOptions, FlexibleFit, GivenFrf, MeasuredTrace, OutputSignal, Record, Signal,
    figure_text, identify_flexible_from_frf, identify_flexible_with, read_response_file,
};
use crate::engine::linear;
use crate::engine::scenario::{Scenario, write_atomically};
use crate::engine::studies::write_scenario;

/// Identifies the record, prints the fit, writes the responses and applies it when asked.
pub(super) fn run(args: &IdentifyArgs) -> Result<Outcome, CliError> {
    let path = args.record_path().display().to_string();
    let (scenario, mut setup) = drive_setup(args)?;
    let kf = args
        .force_constant_n_per_a
        .or(scenario.as_ref().map(|s| s.plant.force_constant_n_per_a));
    let trace = read_trace(args, kf, &[Signal::Command])?;
    if let Some(limit) = args.current_limit_a {
        setup.current_limit_a = Some(limit);
    }
    let notes = drive_of(&trace, &mut setup, args.record_path())?;
    let (fit, record_len, sample_time_s) = identify_trace(&trace, &path, &setup, options(args))?;
    let heading = record_heading(&fit, record_len, sample_time_s, &setup, &trace);
    finish(args, &path, scenario, &fit, &notes, None, &heading)
}

/// Identifies the measured frequency response in the file at `frf` (`--frf`), prints the fit
/// as `run` does, writes the responses and applies it when asked.
pub(super) fn run_frf(args: &IdentifyArgs, frf: &Path) -> Result<Outcome, CliError> {
    let path = frf.display().to_string();
    let (scenario, mut setup) = drive_setup(args)?;
    let kf = args
        .force_constant_n_per_a
        .or(scenario.as_ref().map(|s| s.plant.force_constant_n_per_a));
    let response_error = |reason| CliError::Response {
        path: path.clone(),
        reason,
    };
    let response = read_response_file(
        frf,
        &args.frf_column,
        args.frf_unit,
        args.record.options(),
        &args.record.axis(kf, None),
    )
    .map_err(response_error)?;
    setup.force_constant_n_per_a = response.command.force_per_unit;
    let mut notes = response.notes.clone();
    if response.command.kind == CommandKind::Voltage && setup.current_limit_a.take().is_some() {
        notes.push("the command is a voltage: the current limit is not checked".to_owned());
    }
    let fit = identify_flexible_from_frf(&GivenFrf::of_axis(&response), &setup, options(args))
        .map_err(|reason| CliError::Flexible {
            path: path.clone(),
            reason,
        })?;
    let heading = frf_heading(&fit, &response, &setup);
    finish(args, &path, scenario, &fit, &notes, Some("given"), &heading)
}

/// The `--apply` scenario, when given, and the drive's set-up: the scenario's (or the defaults:
/// the default force constant, an ideal current loop, no current limit), with
/// `--current-loop-bandwidth-hz` over it.
fn drive_setup(args: &IdentifyArgs) -> Result<(Option<Scenario>, DriveSetup), CliError> {
    let scenario = args
        .apply
        .as_deref()
        .map(|p| Scenario::load(p).map(|s| s.get().clone()))
        .transpose()?;
    let mut setup = scenario.as_ref().map_or(
        DriveSetup {
            force_constant_n_per_a: DEFAULT_FORCE_CONSTANT_N_PER_A,
            current_loop_bandwidth_hz: None,
            current_limit_a: None,
            viscous_friction_n_s_per_m: None,
        },
        |s| DriveSetup::of(&s.plant),
    );
    if let Some(bandwidth) = args.current_loop_bandwidth_hz {
        setup.current_loop_bandwidth_hz = Some(bandwidth);
    }
    Ok((scenario, setup))
}

/// The fit's options from the flags: the band and the number of modes asked for.
fn options(args: &IdentifyArgs) -> FitOptions {
    FitOptions {
        band_hz: args.band,
        modes: args.modes,
        load_mass: args.load_mass,
        ..FitOptions::default()
    }
}

/// Writes the responses (`--bode`), prints the fit (its `heading` and figures, or JSON with the
/// `source` key when given), and applies it to the `--apply` scenario, placing notches when
/// asked.
fn finish(
    args: &IdentifyArgs,
    path: &str,
    scenario: Option<Scenario>,
    fit: &FlexibleFit,
    notes: &[String],
    source: Option<&str>,
    heading: &[String; 2],
) -> Result<Outcome, CliError> {
    if let Some(bode) = &args.bode {
        write_atomically(bode, bode_csv(fit).as_bytes())?;
    }
    let mut text = if args.json {
        json(fit, notes, source, args.stages)
    } else {
        notes
            .iter()
            .map(|n| format!("{n}\n"))
            .chain([table(fit, heading)])
            .collect()
    };
    if let (Some(target), Some(mut scenario)) = (&args.apply, scenario) {
        let concerns = fit.apply_concerns(&scenario.plant);
        if !concerns.is_empty() && !args.accept_warnings {
            return Err(CliError::FlexibleConcerns {
                path: path.to_owned(),
                concerns: concerns.join("; "),
            });
        }
        scenario.plant = fit.applied_to(&scenario.plant);
        if args.place_notches {
            let axis = fit
                .measured_axis(&scenario.plant, scenario.simulation.sample_time_s)
                .ok_or_else(|| ScenarioError::Inconsistent {
                    field: path.to_owned(),
                    message: "the record's fit used no motor response to place notches on"
                        .to_owned(),
                })?;
            let placement = linear::place_notches_on(
                &scenario.clone().check()?,
                scenario.strategy,
                linear::DEFAULT_TARGET_DB,
                &[axis],
            )?;
            *scenario.tuning.filters.of_mut(scenario.strategy) = placement.filters.clone();
            if !args.json {
                let _ = write!(
                    text,
                    "\nnotches placed from the measured response:\n{}",
                    super::super::stability::placement_text(&[placement])
                );
            }
        }
        write_scenario(
            target,
            &scenario,
            Some("flexible model identified"),
            stale_expectations(args.drop_expected),
        )?;
        if !args.json {
            let fv = if fit.trusted_viscous_friction().is_some() {
                " and fv"
            } else {
                " (fv kept: the fit does not determine it)"
            };
            let what = if fit.modes > 1 {
                format!(
                    "the {}-mode chain (every mass, spring and damping ratio){fv}",
                    fit.modes
                )
            } else {
                format!("m1, m2, k, ζ{fv}")
            };
            let _ = write!(
                text,
                "\napplied {what} to the plant of {}",
                target.display()
            );
            if let Some(delay) = fit.model_delay_s() {
                let _ = write!(
                    text,
                    " (the fitted delay of {} ms is not written: the plant has no delay)",
                    figure_text(delay.value * 1e3, 4)
                );
            }
        }
    }
    Ok(text.into())
}

/// Takes the record's command into the drive's set-up: its factor to force as the force
/// constant (N/A, or N/V for a voltage, whose current limit is then not checked). Returns the
/// notes to print before the fit: the reader's, and what was not checked.
///
/// # Errors
/// [`CliError::RotaryFlexible`] for a rotary record (`path`): the model is a linear axis's.
fn drive_of(
    trace: &MeasuredTrace,
    setup: &mut DriveSetup,
    path: &Path,
) -> Result<Vec<String>, CliError> {
    if trace.units == AxisUnits::Rotary {
        return Err(CliError::RotaryFlexible {
            path: path.display().to_string(),
        });
    }
    let mut notes = trace.notes.clone();
    if let Some(command) = trace.command {
        setup.force_constant_n_per_a = command.force_per_unit;
        if command.kind == CommandKind::Voltage && setup.current_limit_a.take().is_some() {
            notes.push("the command is a voltage: the current limit is not checked".to_owned());
        }
    }
    Ok(notes)
}

/// Identifies `trace` (read from `path`) with `setup` and `options` (by default over the excited
/// band, the order the response asks for): the fit, the record's samples and its sample time [s].
fn identify_trace(
    trace: &MeasuredTrace,
    path: &str,
    setup: &DriveSetup,
    options: FitOptions,
) -> Result<(FlexibleFit, usize, f64), CliError> {
    let flexible = |reason| CliError::Flexible {
        path: path.to_owned(),
        reason,
    };
    let record = Record::of_trace(trace).map_err(flexible)?;
    let fit = identify_flexible_with(&record, setup, options).map_err(flexible)?;
    Ok((fit, record.current_a.len(), record.sample_time_s))
}

/// Reads the record at `path`, its columns guessed from its header and what it cannot say from
/// `record`, and identifies it with `setup` (the report's `--identify`).
pub(in crate::cli) fn identify_file(
    path: &Path,
    record: &RecordArgs,
    setup: &DriveSetup,
) -> Result<FlexibleFit, CliError> {
    let axis = record.axis(Some(setup.force_constant_n_per_a), None);
    let trace = read(path, &[], &[Signal::Command], record.options(), &axis)?;
    let mut setup = *setup;
    drive_of(&trace, &mut setup, path)?;
    identify_trace(
        &trace,
        &path.display().to_string(),
        &setup,
        FitOptions::default(),
    )
    .map(|(fit, _, _)| fit)
}

/// The table's first two lines for a time record: its samples and sample time, the source of
/// the reference, the band, the averages and lines, the coherence and the force constant.
fn record_heading(
    fit: &FlexibleFit,
    samples: usize,
    sample_time_s: f64,
    setup: &DriveSetup,
    trace: &MeasuredTrace,
) -> [String; 2] {
    let motor = &fit.responses[0].frf;
    [
        format!(
            "flexible {} from {} samples at {} s, {}",
            fit.model_name(),
            samples,
            sample_time_s,
            if fit.source.from_excitation() {
                "estimated from the excitation column"
            } else {
                "estimated from the current (no excitation column)"
            }
        ),
        format!(
            "band {:.3} to {:.3} Hz, {} averages of {} samples (lines every {:.4} Hz), {}, kf \
             {} {}/{}",
            fit.band_hz.0,
            fit.band_hz.1,
            motor.averages,
            motor.segment_samples,
            1.0 / (motor.segment_samples as f64 * sample_time_s),
            fit.coherence_text(),
            setup.force_constant_n_per_a,
            trace.units.force(),
            trace.command.map_or("A", |c| c.kind.unit())
        ),
    ]
}

/// The table's first two lines for a measured response: its lines and the drive's sample time,
/// the band, the coherence (when the file holds one) and the force constant.
fn frf_heading(fit: &FlexibleFit, response: &AxisFrf, setup: &DriveSetup) -> [String; 2] {
    let coherence = fit.coherence_text();
    [
        format!(
            "flexible {} from {}",
            fit.model_name(),
            response.description()
        ),
        format!(
            "band {:.3} to {:.3} Hz, {coherence}, kf {} N/{}",
            fit.band_hz.0,
            fit.band_hz.1,
            setup.force_constant_n_per_a,
            response.command.kind.unit()
        ),
    ]
}

/// The fit as a table under its `heading`, one figure per line.
fn table(fit: &FlexibleFit, heading: &[String; 2]) -> String {
    let mut lines = vec![
        heading[0].clone(),
        heading[1].clone(),
        String::new(),
        format!("{:<28}value ± 95 % bound", "figure"),
    ];
    let rows = fit.model_rows();
    let (residual_rms, iterations) = (fit.model_residual_rms(), fit.model_iterations());
    lines.extend(
        rows.iter()
            .map(|(name, value)| format!("{name:<28}{value}")),
    );
    let responses = match fit.responses.len() {
        1 => "1 response".to_owned(),
        n => format!("{n} responses"),
    };
    lines.push(format!(
        "{:<28}{residual_rms:.4} (log of model over measurement), {responses}, {iterations} iterations",
        "fit residual (RMS)",
    ));
    lines.push(format!("{:<28}{}", "model order", fit.order_note));
    let hz = |f: &[f64]| {
        if f.is_empty() {
            "none".to_owned()
        } else {
            f.iter()
                .map(|f| format!("{f:.2}"))
                .collect::<Vec<_>>()
                .join(", ")
                + " Hz"
        }
    };
    lines.push(format!(
        "{:<28}resonances {}; anti-resonances {}",
        "measured response shows",
        hz(&fit.measured_resonances_hz),
        hz(&fit.measured_anti_resonances_hz)
    ));
    lines.extend(
        fit.undetermined_note()
            .iter()
            .map(|n| format!("not determined: {n}")),
    );
    lines.extend(fit.warnings.iter().map(|w| format!("warning: {w}")));
    lines.join("\n")
}

/// A figure and its bound as JSON: `value` and `relative_95`, or the reason it has none.
fn estimate_json(e: &Estimate) -> serde_json::Value {
    match e.relative_95 {
        Some(bound) => serde_json::json!({
            "value": e.value,
            "relative_95": bound,
            "determined": e.determined(),
        }),
        None => serde_json::json!({
            "value": e.value,
            "relative_95": null,
            "determined": false,
            "bound_undetermined": Estimate::UNDETERMINED,
        }),
    }
}

fn estimates_json(v: &[Estimate]) -> Vec<serde_json::Value> {
    v.iter().map(estimate_json).collect()
}

/// The figures of a model as JSON, under the keys of every order: its masses from the motor on,
/// its total mass, its springs and dampers between them, its resonances and anti-resonances.
fn figures_json(
    (masses, total): (&[Estimate], &Estimate),
    (stiffness, dampers): (&[Estimate], &[Estimate]),
    (resonances, anti_resonances, anti_damping): (&[Estimate], &[Estimate], &[f64]),
) -> serde_json::Map<String, serde_json::Value> {
    [
        ("masses_kg", estimates_json(masses).into()),
        ("total_mass_kg", estimate_json(total)),
        ("stiffness_n_per_m", estimates_json(stiffness).into()),
        ("dampers_n_s_per_m", estimates_json(dampers).into()),
        ("resonances_hz", estimates_json(resonances).into()),
        ("anti_resonances_hz", estimates_json(anti_resonances).into()),
        ("anti_resonance_damping", anti_damping.into()),
    ]
    .into_iter()
    .map(|(key, value)| (key.to_owned(), value))
    .collect()
}

/// A chain's figures ([`figures_json`]).
fn chain_json(c: &ChainFit) -> serde_json::Map<String, serde_json::Value> {
    figures_json(
        (&c.masses_kg, &c.total_mass_kg),
        (&c.stiffness_n_per_m, &c.dampers_n_s_per_m),
        (
            &c.resonances_hz,
            &c.anti_resonances_hz,
            &c.anti_resonance_damping,
        ),
    )
}

/// `map` with the entries of the JSON object `more`.
fn with(
    mut map: serde_json::Map<String, serde_json::Value>,
    more: serde_json::Value,
) -> serde_json::Value {
    if let serde_json::Value::Object(more) = more {
        map.extend(more);
    }
    serde_json::Value::Object(map)
}

/// The model the fit gives as JSON, the same keys for any order ([`figures_json`]), with its
/// friction, delay, residual and what the record does not determine.
fn model_json(fit: &FlexibleFit) -> serde_json::Value {
    let figures = match fit.chosen_chain() {
        Some(c) => chain_json(c),
        None => figures_json(
            (&[fit.m1_kg, fit.m2_kg], &fit.total_mass_kg),
            (&[fit.stiffness_n_per_m], &[fit.damper_n_s_per_m]),
            (
                &[fit.resonance_hz],
                &[fit.anti_resonance_hz],
                &[fit.anti_resonance_damping.value],
            ),
        ),
    };
    with(
        figures,
        serde_json::json!({
            "model": fit.model_name(),
            "modes": fit.modes,
            "viscous_friction_n_s_per_m": estimate_json(&fit.viscous_friction_n_s_per_m),
            "delay_s": fit.model_delay_s().as_ref().map(estimate_json),
            "current_loop_bandwidth_hz": fit.current_loop_bandwidth_hz,
            "residual_rms": fit.model_residual_rms(),
            "iterations": fit.model_iterations(),
            "converged": fit.model_converged(),
            "misfit": fit.misfit,
            "undetermined": fit.undetermined(),
            "undetermined_note": fit.undetermined_note(),
        }),
    )
}

/// The stages behind the model (`--stages`): the two-mass fit, and the chain fitted beside it.
fn stages_json(fit: &FlexibleFit) -> serde_json::Value {
    serde_json::json!({
        "two_mass": {
            "m1_kg": estimate_json(&fit.m1_kg),
            "m2_kg": estimate_json(&fit.m2_kg),
            "total_mass_kg": estimate_json(&fit.total_mass_kg),
            "stiffness_n_per_m": estimate_json(&fit.stiffness_n_per_m),
            "damper_n_s_per_m": estimate_json(&fit.damper_n_s_per_m),
            "viscous_friction_n_s_per_m": estimate_json(&fit.viscous_friction_n_s_per_m),
            "resonance_hz": estimate_json(&fit.resonance_hz),
            "resonance_damping": fit.resonance_damping,
            "anti_resonance_hz": estimate_json(&fit.anti_resonance_hz),
            "anti_resonance_damping": estimate_json(&fit.anti_resonance_damping),
            "residual_rms": fit.residual_rms,
            "iterations": fit.iterations,
            "converged": fit.converged,
            "information": fit.two_mass_information,
        },
        "chain": fit.chain.as_ref().map(|c| with(chain_json(c), serde_json::json!({
            "modes": c.modes(),
            "residual_rms": c.residual_rms,
            "information": c.information,
            "iterations": c.iterations,
            "converged": c.converged,
        }))),
    })
}

/// The fit as JSON: the model it gives (every figure with its 95 % bound), the band, the
/// record's quality and the reader's notes; with `source` (`"given"` for a measured response)
/// its key; with `stages` the fits behind the model.
fn json(fit: &FlexibleFit, notes: &[String], source: Option<&str>, stages: bool) -> String {
    let mut value = model_json(fit);
    if let Some(map) = value.as_object_mut() {
        let record = serde_json::json!({
            "viscous_friction_fixed": fit.viscous_friction_fixed,
            "viscous_friction_biased": fit.viscous_friction_biased,
            "band_hz": [fit.band_hz.0, fit.band_hz.1],
            "mean_coherence": fit.mean_coherence,
            "saturated_share": fit.saturated_share,
            "from_excitation": fit.source.from_excitation(),
            "reversals": fit.reversals,
            "measured_resonances_hz": fit.measured_resonances_hz,
            "measured_anti_resonances_hz": fit.measured_anti_resonances_hz,
            "warnings": fit.warnings,
            "notes": notes,
            "order_note": fit.order_note,
        });
        if let Some(record) = record.as_object() {
            map.extend(record.clone());
        }
        if let Some(source) = source {
            map.insert("source".to_owned(), source.into());
        }
        if stages {
            map.insert("stages".to_owned(), stages_json(fit));
        }
    }
    serde_json::to_string_pretty(&value).unwrap_or_default()
}

/// Every response's lines: measured and fitted magnitude and phase, coherence, and whether the
/// fit used the line.
fn bode_csv(fit: &FlexibleFit) -> String {
    let mut out = String::from(
        "response,frequency_hz,measured_magnitude,measured_phase_deg,coherence,model_magnitude,model_phase_deg,used\n",
    );
    for m in &fit.responses {
        let name = match m.output {
            OutputSignal::MotorPosition => "motor_position_m_per_a",
            OutputSignal::LoadPosition => "load_position_m_per_a",
            OutputSignal::LoadAcceleration => "load_acceleration_m_s2_per_a",
        };
        for (k, f) in m.frf.frequency_hz.iter().enumerate() {
            let (h, model) = (m.frf.response[k], m.model[k]);
            let _ = writeln!(
                out,
                "{name},{f:.6},{:.9e},{:.4},{:.6},{:.9e},{:.4},{}",
                h.norm(),
                h.arg().to_degrees(),
                m.frf.coherence[k],
                model.norm(),
                model.arg().to_degrees(),
                u8::from(m.used[k])
            );
        }
    }
    out
}
