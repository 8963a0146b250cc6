//! `identify`: fit the rigid model to a recorded move, from a record whose columns are guessed
//! from the header or named with their units (the engine's one reader, in the axis's terms),
//! and optionally write it into a scenario file.

use std::path::Path;

pub(super) mod flexible;

use super::record::{read, stated};
use super::{CliError, IdentifyArgs, Outcome, stale_expectations};
use crate::engine::error::ScenarioError;
use crate::engine::identification::{
    AxisUnits, MeasuredTrace, RigidFit, Signal, fit_rigid_model, load_mode_from_ringing,
};
use crate::engine::scenario::Scenario;
use crate::engine::studies::{StaleExpectations, write_scenario};

/// Fits the rigid model (or with `--flexible` the two-mass model) to the trace, prints it, and
/// applies it when asked.
pub(super) fn run(args: &IdentifyArgs) -> Result<Outcome, CliError> {
    if args.flexible {
        return flexible::run(args);
    }
    if let Some(from_s) = args.ringing_from_s {
        return ringing(args, from_s);
    }
    let path = args.trace.display().to_string();
    let record = read_trace(args, args.force_constant_n_per_a, &[Signal::Command])?;
    let force = record
        .force()
        .ok_or_else(|| CliError::NoCurrent { path: path.clone() })?;
    // A bridge until the rigid fit takes the force: the axis's force [N or N·m] as its
    // "current" with kf = 1, so that an ampere record's numbers are those of kf·i.
    let fit = fit_rigid_model(
        &record.t_s,
        &record.motor_pos_m,
        &force,
        1.0,
        record.count.unwrap_or(args.count_m),
        !args.no_dry_friction,
    )
    .map_err(|reason| CliError::Identify { path, reason })?;
    let mut lines = record.notes.clone();
    lines.extend(fit_lines(&fit, record.units));
    if let Some(path) = &args.apply {
        if record.units == AxisUnits::Rotary {
            return Err(ScenarioError::Inconsistent {
                field: path.display().to_string(),
                message: "the fit is rotary (kg·m²): a scenario's axis is linear; give the \
                          transmission (--lead-m-per-rev, or --gear-ratio with \
                          --pinion-radius-m)"
                    .to_owned(),
            }
            .into());
        }
        apply(&fit, path, stale_expectations(args.drop_expected))?;
        lines.push(format!(
            "applied to the controller model of {}",
            path.display()
        ));
    }
    Ok(lines.join("\n").into())
}

/// Fits the load mode to the ringing of the trace's load signal from `from_s`, and prints it.
fn ringing(args: &IdentifyArgs, from_s: f64) -> Result<Outcome, CliError> {
    let path = args.trace.display().to_string();
    let trace = read_trace(args, args.force_constant_n_per_a, &[])?;
    let (signal, name): (Vec<f64>, &str) = if let Some(a) = &trace.load_acc_m_s2 {
        (a.clone(), "load acceleration")
    } else if let Some(x2) = &trace.load_pos_m {
        (
            x2.iter()
                .zip(&trace.motor_pos_m)
                .map(|(l, m)| l - m)
                .collect(),
            "deflection load − motor position",
        )
    } else {
        return Err(CliError::NoColumn {
            path,
            signal: "load position or acceleration",
            flag: "load",
        });
    };
    let fit = load_mode_from_ringing(&trace.t_s, &signal, from_s)
        .map_err(|reason| CliError::Ringing { path, reason })?;
    Ok(trace
        .notes
        .iter()
        .cloned()
        .chain([
        format!(
            "load mode from the ringing of the {name} from {from_s} s ({:.1} periods, {} samples)",
            fit.periods, fit.samples
        ),
        format!("natural frequency       {}", fit.frequency_hz.text(4, "Hz")),
        format!(
            "damped frequency        {}",
            fit.damped_frequency_hz.text(4, "Hz")
        ),
        format!("damping ratio           {}", fit.damping_ratio.text(5, "")),
        format!(
            "logarithmic decrement   {:.5} (ζ {:.5}, from {} peaks: the fit's start)",
            fit.decrement.logarithmic_decrement, fit.decrement.damping_ratio, fit.decrement.peaks
        ),
        format!(
            "cancelling jerk time    {:.5} s (1/natural frequency)",
            1.0 / fit.frequency_hz.value
        ),
        format!(
            "residual (RMS)          {:.3e} of the amplitude",
            fit.relative_residual_rms
        ),
    ])
    .collect::<Vec<_>>()
    .join("\n")
    .into())
}

/// The record in the axis's terms, with the columns named on the command line or guessed,
/// the force constant `kf` [N/A] when given (by the command line or a scenario), and the
/// signals in `needed` required.
fn read_trace(
    args: &IdentifyArgs,
    kf: Option<f64>,
    needed: &[Signal],
) -> Result<MeasuredTrace, CliError> {
    let mut columns = Vec::new();
    for (signal, spec) in [
        (Signal::Time, &args.time),
        (Signal::MotorPosition, &args.position),
        (Signal::Command, &args.current),
        (Signal::LoadPosition, &args.load),
        (Signal::LoadAcceleration, &args.load_acceleration),
        (Signal::Excitation, &args.excitation),
    ] {
        if let Some(spec) = spec {
            columns.push(stated(signal, spec)?);
        }
    }
    let count_m = (args.count_m > 0.0).then_some(args.count_m);
    read(
        &args.trace,
        &columns,
        needed,
        args.record.options(),
        &args.record.axis(kf, count_m),
    )
}

/// The fitted parameters and the fit's residual, one per line, in the axis's `units`.
fn fit_lines(fit: &RigidFit, units: AxisUnits) -> Vec<String> {
    let mut lines = vec![
        format!("mass                {:.4} {}", fit.mass_kg, units.mass()),
        format!(
            "viscous friction    {:.4} {}",
            fit.viscous_friction_n_s_per_m,
            units.viscous()
        ),
    ];
    if let Some(fc) = fit.dry_friction_n {
        lines.push(format!("dry friction        {fc:.4} {}", units.force()));
    }
    lines.push(format!(
        "residual (RMS)      {:.3e} {}·s², {:.3e} of kf·∬i over {} samples",
        fit.residual_rms_n_s2,
        units.force(),
        fit.relative_residual,
        fit.samples_used
    ));
    lines
}

/// Writes the fitted mass and viscous friction into the controller model of the scenario file.
fn apply(fit: &RigidFit, path: &Path, stale: StaleExpectations) -> Result<(), ScenarioError> {
    let mut scenario = Scenario::load(path)?.get().clone();
    scenario.model.mass_kg = fit.mass_kg;
    scenario.model.viscous_friction_n_s_per_m = fit.viscous_friction_n_s_per_m.max(0.0);
    write_scenario(path, &scenario, Some("rigid model identified"), stale).map(|_| ())
}
