//! `excite`: the excitation of a frequency-response experiment for the scenario's plant, or with
//! `--simulate` that experiment run on the plant, written as CSV.

use super::{CliError, ExciteArgs, Outcome};
use crate::engine::identification::{Excitation, Experiment, simulate_experiment};
use crate::engine::scenario::write_atomically;

/// Builds the excitation from the scenario's defaults and the flags, writes it (or the
/// simulated record) and says what it wrote.
pub(super) fn run(args: &ExciteArgs) -> Result<Outcome, CliError> {
    let checked = args.scenario.load()?;
    let scenario = checked.get();
    let plant = &scenario.plant;
    let mut experiment = Experiment::for_plant(plant, scenario.simulation.sample_time_s);
    let ex = &mut experiment.excitation;
    ex.kind = args.kind;
    ex.f_min_hz = args.f_min_hz.unwrap_or(ex.f_min_hz);
    ex.f_max_hz = args.f_max_hz.unwrap_or(ex.f_max_hz);
    ex.duration_s = args
        .duration_s
        .unwrap_or((10.0_f64).max(10.0 / ex.f_min_hz));
    if let Some(a) = args.amplitude_a {
        ex.amplitude_a = a;
    }
    if let Some(share) = args.amplitude_share {
        ex.amplitude_a = share * plant.current_limit_a;
    }
    ex.speed_offset_m_per_s = args.speed_offset_m_per_s.unwrap_or(0.0);
    ex.seed = args.seed.unwrap_or(ex.seed);
    experiment.loop_bandwidth_hz = args
        .loop_bandwidth_hz
        .unwrap_or(0.1 * experiment.excitation.f_min_hz);
    experiment.current_noise_a_rms = args.noise_a_rms;
    let ex = experiment.excitation;
    ex.check(plant.current_limit_a)?;
    let mut lines = vec![description(&ex, plant.current_limit_a)];
    if args.simulate {
        let record = simulate_experiment(plant, &experiment)?;
        write_atomically(&args.out, record.to_csv().as_bytes())?;
        lines.push(format!(
            "simulated on the plant of {} under a {:.3} Hz PD loop, {} A RMS of current noise; \
             the current was clipped at {} of {} samples",
            scenario.name,
            experiment.loop_bandwidth_hz,
            experiment.current_noise_a_rms,
            record.saturated_samples,
            record.t_s.len()
        ));
        lines.push(format!(
            "wrote {} (t_s, excitation_a, current_a, motor_pos_m, load_pos_m, load_acc_m_s2)",
            absolute(&args.out)
        ));
    } else {
        write_atomically(&args.out, ex.to_csv().as_bytes())?;
        lines.push(format!(
            "wrote {} (t_s, excitation_a): add excitation_a to the drive's current reference \
             and record time, excitation, current and motor position",
            absolute(&args.out)
        ));
    }
    Ok(lines.join("\n").into())
}

/// One line saying what the excitation is.
fn description(ex: &Excitation, current_limit_a: f64) -> String {
    format!(
        "{} from {:.3} to {:.3} Hz, {} s ({} samples at {} s), peak {:.3} A ({:.0} % of the \
         {} A limit), ramp {} m/s",
        ex.kind.key(),
        ex.f_min_hz,
        ex.f_max_hz,
        ex.duration_s,
        ex.samples(),
        ex.sample_time_s,
        ex.amplitude_a,
        100.0 * ex.amplitude_share(current_limit_a),
        current_limit_a,
        ex.speed_offset_m_per_s
    )
}

/// `path` made absolute against the working directory, for messages.
fn absolute(path: &std::path::Path) -> String {
    std::path::absolute(path)
        .unwrap_or_else(|_| path.to_path_buf())
        .display()
        .to_string()
}
