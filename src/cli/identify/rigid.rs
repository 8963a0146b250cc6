//! `identify` without `--flexible`: the rigid model fitted to a recorded move or a closed-loop
//! record, printed as text or JSON (every figure with its bound, the method, the warnings), and
//! written into a scenario's controller model when asked, unless the fit has warnings that were
//! not accepted. The fit and its figures' text are the engine's.

use std::path::Path;

use super::{CliError, IdentifyArgs, Outcome, read_trace, stale_expectations};
use crate::engine::error::ScenarioError;
use crate::engine::identification::{
    AxisUnits, CutoffReason, RigidBound, RigidFit, RigidMethod, RigidOptions, Signal,
    fit_rigid_model,
};
use crate::engine::scenario::Scenario;
use crate::engine::studies::{StaleExpectations, write_scenario};

/// Fits the rigid model to the trace, prints it, and applies it when asked and allowed.
pub(super) fn run(args: &IdentifyArgs) -> Result<Outcome, CliError> {
    let path = args.record_path().display().to_string();
    let record = read_trace(args, args.force_constant_n_per_a, &[Signal::Command])?;
    let force = record
        .force()
        .ok_or_else(|| CliError::NoCurrent { path: path.clone() })?;
    let identify = |reason| CliError::Identify {
        path: path.clone(),
        reason,
    };
    let options = RigidOptions {
        dry_friction: !args.no_dry_friction,
        constant_force: !args.no_constant_force,
        count: record.count.unwrap_or(args.count_m),
        method: args.method,
        cutoff_hz: args.cutoff_hz,
        units: record.units,
    };
    let fit =
        fit_rigid_model(&record.t_s, &record.motor_pos_m, &force, &options).map_err(identify)?;
    let mut text = if args.json {
        json(&fit, &record.notes)
    } else {
        record
            .notes
            .iter()
            .cloned()
            .chain(fit_lines(&fit))
            .collect::<Vec<_>>()
            .join("\n")
    };
    if let Some(target) = &args.apply {
        if record.units == AxisUnits::Rotary {
            return Err(ScenarioError::Inconsistent {
                field: target.display().to_string(),
                message: "the fit is rotary (kg·m²): a scenario's axis is linear; give the \
                          transmission (--lead-m-per-rev, or --gear-ratio with \
                          --pinion-radius-m)"
                    .to_owned(),
            }
            .into());
        }
        if !fit.applicable() && !args.accept_warnings {
            return Err(CliError::RigidWarnings {
                path,
                warnings: fit
                    .warnings
                    .iter()
                    .map(|w| format!("{} (likely {})", w.text(fit.units), w.cause()))
                    .collect::<Vec<_>>()
                    .join("; "),
            });
        }
        apply(&fit, target, stale_expectations(args.drop_expected))?;
        if !args.json {
            text.push_str(&format!(
                "\napplied to the controller model of {}",
                target.display()
            ));
        }
    }
    Ok(text.into())
}

/// The method, the fitted figures with their bounds, the residual and the warnings, one per
/// line.
fn fit_lines(fit: &RigidFit) -> Vec<String> {
    let mut lines = vec![format!(
        "rigid model by {} ({}), {} samples",
        fit.method.label(),
        fit.method_reason,
        fit.samples_used
    )];
    lines.extend(fit.rows().into_iter().map(|row| {
        if row.bound.is_empty() {
            format!("{:<20}{}", row.name, row.value)
        } else {
            format!("{:<20}{} {}", row.name, row.value, row.bound)
        }
    }));
    lines.push(format!(
        "{:<20}{:.3e} {}, {:.3e} of {} over {} samples",
        "residual (RMS)",
        fit.residual_rms,
        fit.sides_unit(),
        fit.relative_residual,
        fit.measured_side(),
        fit.samples_used
    ));
    if let (RigidMethod::InverseDynamics, Some(cutoff)) = (fit.method, fit.cutoff) {
        lines.push(format!(
            "{:<20}{cutoff}, a row every {} samples",
            "low-pass", fit.decimation
        ));
    }
    lines.extend(
        fit.warnings
            .iter()
            .map(|w| format!("warning: {}: likely {}", w.text(fit.units), w.cause())),
    );
    lines
}

/// A figure and its bound as JSON: `value`, `bound_95` and `relative_95` (null when
/// undetermined), `undetermined` (why, or null).
fn figure(value: f64, bound: &RigidBound) -> serde_json::Value {
    let half = bound.half_width();
    serde_json::json!({
        "value": value,
        "bound_95": half,
        "relative_95": half.filter(|_| value != 0.0).map(|b| b / value.abs()),
        "undetermined": bound.undetermined().map(|u| u.to_string()),
    })
}

/// The fit as JSON: every figure with its 95 % bound, the method, the residual, the warnings.
fn json(fit: &RigidFit, notes: &[String]) -> String {
    let optional = |value: Option<f64>, bound: &Option<RigidBound>| match (value, bound) {
        (Some(v), Some(b)) => figure(v, b),
        _ => serde_json::Value::Null,
    };
    let value = serde_json::json!({
        "method": fit.method.key(),
        "method_reason": fit.method_reason.to_string(),
        "units": match fit.units {
            AxisUnits::Linear => "linear",
            AxisUnits::Rotary => "rotary",
        },
        "mass_kg": figure(fit.mass_kg, &fit.bounds.mass_kg),
        "viscous_friction_n_s_per_m":
            figure(fit.viscous_friction_n_s_per_m, &fit.bounds.viscous_friction_n_s_per_m),
        "dry_friction_n": optional(fit.dry_friction_n, &fit.bounds.dry_friction_n),
        "constant_force_n": optional(fit.constant_force_n, &fit.bounds.constant_force_n),
        "constant_force_omitted": fit.constant_force_omitted.map(|o| o.text(fit.units)),
        "cutoff_hz": fit.cutoff.map(|c| c.hz),
        "cutoff_reason": fit.cutoff.map(|c| match c.reason {
            CutoffReason::Given => "given",
            CutoffReason::NoiseFloor => "noise_floor",
            CutoffReason::Highest => "highest",
        }),
        "decimation": fit.decimation,
        "position_reversed": fit.position_reversed,
        "relative_residual": fit.relative_residual,
        "residual_rms": fit.residual_rms,
        "residual_unit": fit.sides_unit(),
        "samples_used": fit.samples_used,
        "notes": notes,
        "peak_speed": fit.peaks.map(|p| p.speed),
        "peak_acceleration": fit.peaks.map(|p| p.acceleration),
        "peak_force": fit.peaks.map(|p| p.force),
        "warnings": fit.warnings.iter().map(|w| serde_json::json!({
            "kind": w.key(),
            "message": w.text(fit.units),
            "cause": w.cause(),
        })).collect::<Vec<_>>(),
    });
    serde_json::to_string_pretty(&value).unwrap_or_default()
}

/// Writes the fitted mass and viscous friction into the controller model of the scenario file.
fn apply(fit: &RigidFit, path: &Path, stale: StaleExpectations) -> Result<(), ScenarioError> {
    let mut scenario = Scenario::load(path)?.get().clone();
    scenario.model.mass_kg = fit.mass_kg;
    scenario.model.viscous_friction_n_s_per_m = fit.viscous_friction_n_s_per_m.max(0.0);
    write_scenario(path, &scenario, Some("rigid model identified"), stale).map(|_| ())
}
