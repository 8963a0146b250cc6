//! `identify --flexible`: the two-mass model fitted to a frequency-response experiment, printed
//! as a table or JSON, its responses written as CSV, and applied to a scenario's plant.

use std::fmt::Write as _;
use std::path::Path;

use super::{CliError, DEFAULT_FORCE_CONSTANT_N_PER_A, IdentifyArgs, Outcome, read_trace};
use crate::engine::data::flexible::{self, FlexibleFit, LoadSignal, Record, Setup};
use crate::engine::data::measured::MeasuredTrace;
use crate::engine::error::ScenarioError;
use crate::engine::scenario::{Scenario, write_atomically};

/// Identifies the record, prints the fit, writes the responses and applies it when asked.
pub(super) fn run(args: &IdentifyArgs) -> Result<Outcome, CliError> {
    let path = args.trace.display().to_string();
    let trace = read_trace(args)?;
    let current = trace
        .current_a
        .as_deref()
        .ok_or_else(|| CliError::NoColumn {
            path: path.clone(),
            signal: "current",
            flag: "current",
        })?;
    let scenario = args
        .apply
        .as_deref()
        .map(|p| Scenario::load(p).map(|s| s.get().clone()))
        .transpose()?;
    let mut setup = scenario.as_ref().map_or(
        Setup {
            force_constant_n_per_a: DEFAULT_FORCE_CONSTANT_N_PER_A,
            current_loop_bandwidth_hz: None,
            current_limit_a: None,
            viscous_friction_n_s_per_m: None,
        },
        |s| Setup::of(&s.plant),
    );
    if let Some(kf) = args.force_constant_n_per_a {
        setup.force_constant_n_per_a = kf;
    }
    if let Some(limit) = args.current_limit_a {
        setup.current_limit_a = Some(limit);
    }
    if let Some(bandwidth) = args.current_loop_bandwidth_hz {
        setup.current_loop_bandwidth_hz = Some(bandwidth);
    }
    let sample_time_s = sample_time(&trace).map_err(|message| {
        CliError::Scenario(ScenarioError::Io {
            path: path.clone(),
            message,
        })
    })?;
    let load = trace
        .load_pos_m
        .as_deref()
        .map(LoadSignal::Position)
        .or_else(|| trace.load_acc_m_s2.as_deref().map(LoadSignal::Acceleration));
    let record = Record {
        sample_time_s,
        excitation_a: trace.excitation_a.as_deref(),
        current_a: current,
        motor_pos_m: &trace.motor_pos_m,
        load,
    };
    let fit = flexible::identify(&record, &setup).map_err(|reason| CliError::Flexible {
        path: path.clone(),
        reason,
    })?;
    if let Some(bode) = &args.bode {
        write_atomically(bode, bode_csv(&fit).as_bytes())?;
    }
    let mut text = if args.json {
        json(&fit)
    } else {
        table(&fit, &record, &setup)
    };
    if let (Some(target), Some(mut scenario)) = (&args.apply, scenario) {
        scenario.plant = fit.applied_to(&scenario.plant);
        apply(scenario, target)?;
        if !args.json {
            let _ = write!(
                text,
                "\napplied m1, m2, k, ζ and fv to the plant of {}",
                target.display()
            );
        }
    }
    Ok(text.into())
}

/// The record's sample time: the mean step, which every step must match to 1 %.
fn sample_time(trace: &MeasuredTrace) -> Result<f64, String> {
    let t = &trace.t_s;
    let n = t.len();
    let mean = (t[n - 1] - t[0]) / (n - 1) as f64;
    match t
        .windows(2)
        .position(|w| ((w[1] - w[0]) - mean).abs() > 0.01 * mean)
    {
        Some(k) => Err(format!(
            "the time steps must be uniform for a frequency response: row {} steps {} s, the \
             mean is {mean} s",
            k + 3,
            t[k + 1] - t[k]
        )),
        None => Ok(mean),
    }
}

/// The fit as a table, one figure per line.
fn table(fit: &FlexibleFit, record: &Record<'_>, setup: &Setup) -> String {
    let motor = &fit.responses[0].frf;
    let mut lines = vec![
        format!(
            "flexible two-mass model from {} samples at {} s, {}",
            record.current_a.len(),
            record.sample_time_s,
            if fit.from_excitation {
                "estimated from the excitation column"
            } else {
                "estimated from the current (no excitation column)"
            }
        ),
        format!(
            "band {:.3} to {:.3} Hz, {} averages of {} samples (lines every {:.4} Hz), mean \
             coherence {:.3}, kf {} N/A",
            fit.band_hz.0,
            fit.band_hz.1,
            motor.averages,
            motor.segment_samples,
            1.0 / (motor.segment_samples as f64 * record.sample_time_s),
            fit.mean_coherence,
            setup.force_constant_n_per_a
        ),
        String::new(),
        "figure                 value ± 95 % bound".to_owned(),
        format!("m1                     {}", fit.m1_kg.text(3, "kg")),
        format!("m2                     {}", fit.m2_kg.text(3, "kg")),
        format!("m1 + m2                {}", fit.total_mass_kg.text(3, "kg")),
        format!(
            "k                      {}",
            fit.stiffness_n_per_m.text(0, "N/m")
        ),
        format!(
            "c                      {}",
            fit.damper_n_s_per_m.text(3, "N·s/m")
        ),
        if fit.viscous_friction_fixed {
            format!(
                "fv                     {:.3} N·s/m (held: see the warning)",
                fit.viscous_friction_n_s_per_m.value
            )
        } else {
            format!(
                "fv                     {}",
                fit.viscous_friction_n_s_per_m.text(3, "N·s/m")
            )
        },
        format!(
            "resonance              {}, damping ratio {:.4}",
            fit.resonance_hz.text(4, "Hz"),
            fit.resonance_damping
        ),
        format!(
            "anti-resonance (load)  {}, damping ratio {}",
            fit.anti_resonance_hz.text(4, "Hz"),
            fit.anti_resonance_damping.text(4, "")
        ),
        format!(
            "cancelling jerk time   {:.5} s",
            1.0 / fit.anti_resonance_hz.value
        ),
        format!(
            "fit residual (RMS)     {:.4} (log of model over measurement), {} responses, {} iterations",
            fit.residual_rms,
            fit.responses.len(),
            fit.iterations
        ),
    ];
    lines.extend(fit.warnings.iter().map(|w| format!("warning: {w}")));
    lines.join("\n")
}

/// The fit as JSON: every figure with its 95 % bound, the band and the record's quality.
fn json(fit: &FlexibleFit) -> String {
    let estimate = |e: &flexible::Estimate| serde_json::json!({ "value": e.value, "relative_95": e.relative_95 });
    let value = serde_json::json!({
        "m1_kg": estimate(&fit.m1_kg),
        "m2_kg": estimate(&fit.m2_kg),
        "total_mass_kg": estimate(&fit.total_mass_kg),
        "stiffness_n_per_m": estimate(&fit.stiffness_n_per_m),
        "damper_n_s_per_m": estimate(&fit.damper_n_s_per_m),
        "viscous_friction_n_s_per_m": estimate(&fit.viscous_friction_n_s_per_m),
        "resonance_hz": estimate(&fit.resonance_hz),
        "resonance_damping": fit.resonance_damping,
        "anti_resonance_hz": estimate(&fit.anti_resonance_hz),
        "anti_resonance_damping": estimate(&fit.anti_resonance_damping),
        "residual_rms": fit.residual_rms,
        "band_hz": [fit.band_hz.0, fit.band_hz.1],
        "mean_coherence": fit.mean_coherence,
        "saturated_share": fit.saturated_share,
        "from_excitation": fit.from_excitation,
        "viscous_friction_fixed": fit.viscous_friction_fixed,
        "iterations": fit.iterations,
        "warnings": fit.warnings,
    });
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
            flexible::Output::MotorPosition => "motor_position_m_per_a",
            flexible::Output::LoadPosition => "load_position_m_per_a",
            flexible::Output::LoadAcceleration => "load_acceleration_m_s2_per_a",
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

/// Writes `scenario`, with the fitted plant, to `path`.
fn apply(scenario: Scenario, path: &Path) -> Result<(), ScenarioError> {
    scenario.check()?;
    scenario.save(path)
}
