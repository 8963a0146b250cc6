//! `identify`: fit the rigid model to a recorded move (`rigid`), the flexible model to a
//! frequency-response experiment (`flexible`) or the load mode to the ringing after a move, from
//! a record whose columns are guessed from the header or named with their units (the engine's
//! one reader, in the axis's terms).

pub(super) mod flexible;
mod rigid;

use super::record::{read, stated};
use super::{CliError, IdentifyArgs, Outcome, stale_expectations};
use crate::engine::identification::{MeasuredTrace, Signal, load_mode_from_ringing};

/// Fits the rigid model (or with `--flexible` the two-mass model) to the trace, prints it, and
/// applies it when asked.
pub(super) fn run(args: &IdentifyArgs) -> Result<Outcome, CliError> {
    if let Some(path) = &args.frf {
        return flexible::run_frf(args, path);
    }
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
    let path = args.record_path().display().to_string();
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
        args.record_path(),
        &columns,
        needed,
        args.record.options(),
        &args.record.axis(kf, count_m),
    )
}
