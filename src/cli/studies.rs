//! The studies of one scenario: the jerk-time designer (`jerk`), the robustness envelope
//! (`envelope`) and the auto-tune (`autotune`), with their tables and progress on standard error.

use std::sync::atomic::AtomicBool;
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};

use super::{AutotuneArgs, CliError, EnvelopeArgs, JerkArgs, Outcome};
use crate::engine::studies::autotune::{AutoTuneConfig, AutoTuneResult, autotune as tune};
use crate::engine::studies::envelope::{self, MismatchRanges, Sampling};
use crate::engine::studies::jerk::{self as designer, FrequencyPoint, JerkDesignConfig, JerkSweep};

/// A progress bar on standard error with `template` (hidden when standard error is not a
/// terminal, as indicatif does).
pub(super) fn progress_bar(template: &str) -> ProgressBar {
    ProgressBar::new(0).with_style(
        ProgressStyle::with_template(template).unwrap_or_else(|_| ProgressStyle::default_bar()),
    )
}

/// The jerk designer: the Tj sweep and the robustness to the mode frequency.
pub(super) fn jerk(args: &JerkArgs) -> Result<Outcome, CliError> {
    let checked = args.scenario.load()?;
    let defaults = JerkDesignConfig::default();
    let sweep = designer::sweep(
        &checked,
        checked.get().strategy,
        args.periods.unwrap_or(defaults.max_periods),
        args.steps.unwrap_or(defaults.steps),
    )?;
    let robustness = designer::frequency_robustness(
        &checked,
        defaults.robustness_pct,
        defaults.robustness_steps,
    );
    Ok(if args.json {
        serde_json::json!({ "tj_sweep": sweep, "frequency_robustness": robustness }).to_string()
    } else {
        jerk_text(&sweep, &robustness)
    }
    .into())
}

/// The robustness envelope of the scenario's strategy, seeded random cases or a grid.
pub(super) fn envelope(args: &EnvelopeArgs) -> Result<Outcome, CliError> {
    let checked = args.scenario.load()?;
    let sampling = args.grid.map_or(
        Sampling::Random {
            cases: args.cases,
            seed: args.seed,
        },
        |n| Sampling::Grid { per_axis: n },
    );
    let started = Instant::now();
    let bar = progress_bar("{bar:40} {pos}/{len} cases, {elapsed} elapsed, eta {eta}");
    let e = envelope::run_with_progress(
        &checked,
        checked.get().strategy,
        &MismatchRanges::default(),
        sampling,
        &|_, total| {
            bar.set_length(total as u64);
            bar.inc(1);
        },
        &AtomicBool::new(false),
    )?
    .ok_or_else(envelope::cancelled)?;
    bar.finish_and_clear();
    Ok(envelope_text(&e, started.elapsed().as_secs_f64()).into())
}

/// The auto-tune of a strategy, optionally writing the tuned scenario.
pub(super) fn autotune(args: &AutotuneArgs) -> Result<Outcome, CliError> {
    let checked = args.scenario.load()?;
    let strategy = args.strategy.unwrap_or(checked.get().strategy);
    let config = AutoTuneConfig {
        tune_jerk_time: args.jerk,
        vibration_bound_m: args.vibration_bound_m,
        robust: (args.robust_cases > 0).then(|| AutoTuneConfig::robust_set(args.robust_cases)),
        ..AutoTuneConfig::default()
    };
    let spinner = ProgressBar::new_spinner();
    let started = Instant::now();
    let r = tune(
        &checked,
        strategy,
        &config,
        &|n| spinner.set_message(format!("{n} simulations")),
        &AtomicBool::new(false),
    )?;
    spinner.finish_and_clear();
    if let Some(path) = &args.out {
        r.tuned.check()?;
        r.tuned.save(path)?;
    }
    Ok(autotune_text(&r, started.elapsed().as_secs_f64()).into())
}

/// The jerk designer's tables.
fn jerk_text(sweep: &JerkSweep, robustness: &[FrequencyPoint]) -> String {
    let mut lines = vec![
        format!(
            "{}: load-mode period {:.2} ms (cancelling Tj and its multiples marked *)",
            sweep.strategy.label(),
            sweep.period_s * 1e3
        ),
        "Tj [ms]  Tj/period  move [s]  cycle [s]    load vib. [mm]  ideal tracking [mm]".to_owned(),
    ];
    for p in &sweep.points {
        let mark = if (p.period_ratio - p.period_ratio.round()).abs() < 0.02 && p.period_ratio > 0.5
        {
            "*"
        } else {
            " "
        };
        lines.push(format!(
            "{:7.2}{mark} {:9.3}  {:8.4}  {:>9}  {:14.4}  {:19.5}",
            p.jerk_time_s * 1e3,
            p.period_ratio,
            p.trajectory_duration_s,
            p.cycle_time_s
                .map_or_else(|| "-".to_owned(), |t| format!("{t:.4}")),
            p.load_residual_vibration_m * 1e3,
            p.ideal_residual_m * 1e3
        ));
    }
    lines.push(String::new());
    lines.push(
        "mode frequency error [%]  jerk residual [mm]  bang-bang accel. residual [mm]  ratio [%]"
            .to_owned(),
    );
    for p in robustness {
        lines.push(format!(
            "{:+24.1}  {:18.5}  {:30.5}  {:9.1}",
            p.frequency_error_pct,
            p.jerk_residual_m * 1e3,
            p.acceleration_residual_m * 1e3,
            100.0 * p.jerk_residual_m / p.acceleration_residual_m.max(f64::MIN_POSITIVE)
        ));
    }
    lines.join("\n")
}

/// Before and after of an auto-tune.
fn autotune_text(r: &AutoTuneResult, wall_s: f64) -> String {
    let opt = |v: Option<f64>| v.map_or_else(|| "not settled".to_owned(), |v| format!("{v:.4} s"));
    let mut lines = vec![format!(
        "{}: {} simulations in {:.2} s (Nelder-Mead on log-parameters)",
        r.strategy.label(),
        r.evaluations,
        wall_s
    )];
    for (path, before, after) in &r.changes {
        lines.push(format!("  {path:<36} {before:>12.6} -> {after:.6}"));
    }
    for (name, s) in [("before", &r.before), ("after ", &r.after)] {
        lines.push(format!(
            "{name}: cycle {}, overshoot {:.4} mm, load vibration {:.4} mm, {}",
            opt(s.cycle_time_s),
            s.motor_overshoot_m * 1e3,
            s.load_residual_vibration_m * 1e3,
            if s.feasible {
                "meets the constraints"
            } else {
                "violates a constraint"
            }
        ));
    }
    lines.join("\n")
}

/// The envelope's worst case against the nominal run.
fn envelope_text(e: &envelope::Envelope, wall_s: f64) -> String {
    let n = &e.nominal.metrics;
    let w = &e.worst;
    let opt = |v: Option<f64>| v.map_or_else(|| "not settled".to_owned(), |v| format!("{v:.4} s"));
    [
        format!(
            "{} cases around the nominal plant, {:.1} ms",
            e.cases,
            wall_s * 1e3
        ),
        "metric                    nominal        worst".to_owned(),
        format!(
            "cycle time                {:<14} {}",
            opt(n.cycle_time_s),
            opt(w.cycle_time_s)
        ),
        format!(
            "motor overshoot [mm]      {:<14.4} {:.4}",
            n.motor_overshoot_m * 1e3,
            w.motor_overshoot_m * 1e3
        ),
        format!(
            "|static error| [mm]       {:<14.4} {:.4}",
            n.static_error_m.abs() * 1e3,
            w.static_error_m * 1e3
        ),
        format!(
            "load vibration [mm]       {:<14.4} {:.4}",
            n.load_residual_vibration_m * 1e3,
            w.load_residual_vibration_m * 1e3
        ),
        format!(
            "peak current [A]          {:<14.2} {:.2}",
            n.peak_current_a, w.peak_current_a
        ),
        format!("cases not settled         {}", w.unsettled_cases),
    ]
    .join("\n")
}
