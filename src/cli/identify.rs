//! `identify`: fit the rigid model to a recorded move (`rigid`), the flexible model to a
//! frequency-response experiment (`flexible`) or the load mode to the ringing after a move, from
//! a CSV trace whose columns are guessed from the header or named with their units.

pub(super) mod flexible;
mod rigid;

use super::{CliError, IdentifyArgs, Outcome, stale_expectations};
use crate::engine::error::ScenarioError;
use crate::engine::identification::{
    Column, ColumnMapping, MeasuredTrace, Unit, load_mode_from_ringing, measured_header,
    parse_measured,
};

/// Fits the rigid model (or with `--flexible` the two-mass model) to the trace, prints it, and
/// applies it when asked.
pub(super) fn run(args: &IdentifyArgs) -> Result<Outcome, CliError> {
    if args.flexible {
        return flexible::run(args);
    }
    if let Some(from_s) = args.ringing_from_s {
        return ringing(args, from_s);
    }
    rigid::run(args)
}

/// Fits the load mode to the ringing of the trace's load signal from `from_s`, and prints it.
fn ringing(args: &IdentifyArgs, from_s: f64) -> Result<Outcome, CliError> {
    let path = args.trace.display().to_string();
    let trace = read_trace(args)?;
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
    Ok([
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
    ]
    .join("\n")
    .into())
}

/// The force constant when neither the command line nor a scenario gives one [N/A].
const DEFAULT_FORCE_CONSTANT_N_PER_A: f64 = 20.0;

/// The trace in SI units, with the columns named on the command line or guessed.
fn read_trace(args: &IdentifyArgs) -> Result<MeasuredTrace, CliError> {
    let path = args.trace.display().to_string();
    let text = std::fs::read_to_string(&args.trace).map_err(|e| ScenarioError::Io {
        path: path.clone(),
        message: e.to_string(),
    })?;
    let measured = |reason| CliError::Measured {
        path: path.clone(),
        reason,
    };
    let (names, _) = measured_header(&text).map_err(measured)?;
    let mut mapping = ColumnMapping::guess(&names).unwrap_or(ColumnMapping {
        time: Column::si("t_s"),
        motor_position: Column::si("motor_pos_m"),
        current: Some(Column::si("current_a")),
        load_position: None,
        load_acceleration: None,
        excitation: None,
    });
    if let Some(spec) = &args.time {
        mapping.time = column("time", spec)?;
    }
    if let Some(spec) = &args.position {
        mapping.motor_position = column("position", spec)?;
    }
    if let Some(spec) = &args.current {
        mapping.current = Some(column("current", spec)?);
    }
    if let Some(spec) = &args.excitation {
        mapping.excitation = Some(column("excitation", spec)?);
    }
    if let Some(spec) = &args.load {
        mapping.load_position = Some(column("load", spec)?);
    }
    if let Some(spec) = &args.load_acceleration {
        mapping.load_acceleration = Some(column("load-acceleration", spec)?);
    }
    parse_measured(&text, &mapping).map_err(measured)
}

/// Reads the `NAME[:UNIT]` given to `--flag` (SI without a unit).
fn column(flag: &'static str, spec: &str) -> Result<Column, CliError> {
    let (name, unit) = match spec.split_once(':') {
        Some((name, unit)) => (
            name,
            Unit::from_name(unit).map_err(|reason| CliError::ColumnUnit {
                flag,
                spec: spec.to_owned(),
                reason,
            })?,
        ),
        None => (spec, Unit::Si),
    };
    Ok(Column {
        name: name.to_owned(),
        unit,
    })
}
