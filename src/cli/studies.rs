//! The studies of one scenario: the jerk-time designer (`jerk`), the robustness envelope
//! (`envelope`) and the auto-tune (`autotune`), with their tables and progress on standard error.

use std::sync::atomic::AtomicBool;
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};

use super::{AutotuneArgs, CliError, EnvelopeArgs, JerkArgs, Outcome, stale_expectations};
use crate::engine::control::strategy::Strategy;
use crate::engine::run::Metric;
use crate::engine::scenario::Scenario;
use crate::engine::studies::{
    AutoTuneConfig, AutoTuneResult, Envelope, FrequencyPoint, JerkDesignConfig, JerkSweep,
    MismatchRanges, MoveSearch, Objective, Sampling, Score, Suppressor, Verification,
    autotune as tune, fastest_moves, frequency_robustness, run_envelope_with_progress,
    second_shaper_note, sweep_jerk_time, write_scenario,
};

/// A progress bar on standard error with `template` (hidden when standard error is not a
/// terminal, as indicatif does).
pub(super) fn progress_bar(template: &str) -> ProgressBar {
    ProgressBar::new(0).with_style(
        ProgressStyle::with_template(template).unwrap_or_else(|_| ProgressStyle::default_bar()),
    )
}

/// The jerk designer: the Tj sweep and the robustness to the mode frequency.
pub(super) fn jerk(args: &JerkArgs) -> Result<Outcome, CliError> {
    let checked = args.scenario.load_for_study()?;
    let defaults = JerkDesignConfig::default();
    let sweep = sweep_jerk_time(
        &checked,
        checked.get().strategy,
        args.periods.unwrap_or(defaults.max_periods),
        args.steps.unwrap_or(defaults.steps),
    )?;
    let robustness =
        frequency_robustness(&checked, defaults.robustness_pct, defaults.robustness_steps);
    Ok(if args.json {
        serde_json::json!({ "tj_sweep": sweep, "frequency_robustness": robustness }).to_string()
    } else {
        jerk_text(&sweep, &robustness)
    }
    .into())
}

/// The robustness envelope of the scenario's strategy, seeded random cases or a grid.
pub(super) fn envelope(args: &EnvelopeArgs) -> Result<Outcome, CliError> {
    let checked = args.scenario.load_for_study()?;
    let sampling = args.grid.map_or(
        Sampling::Random {
            cases: args.cases,
            seed: args.seed,
        },
        |n| Sampling::Grid { per_axis: n },
    );
    let started = Instant::now();
    let bar = progress_bar("{bar:40} {pos}/{len} cases, {elapsed} elapsed, eta {eta}");
    let e = run_envelope_with_progress(
        &checked,
        checked.get().strategy,
        &MismatchRanges::default(),
        sampling,
        &|_, total| {
            bar.set_length(total as u64);
            bar.inc(1);
        },
        &AtomicBool::new(false),
    )?;
    bar.finish_and_clear();
    Ok(envelope_text(&e, started.elapsed().as_secs_f64()).into())
}

/// The auto-tune of a strategy, optionally writing the tuned scenario; with `--move`, the
/// co-design of the move and the tuning, for one strategy or every one. A move longer than a
/// study can run is refused before the search. The exit code is 1 when no result meets the
/// constraints; the scenario is then written only with `--write-anyway`, named so.
pub(super) fn autotune(args: &AutotuneArgs) -> Result<Outcome, CliError> {
    let checked = args.scenario.load_for_study()?;
    let strategy = args.strategy.unwrap_or(checked.get().strategy);
    let config = AutoTuneConfig {
        tune_jerk_time: args.jerk,
        ringing_bound_m: args.ringing_bound_m,
        nominal: args.nominal,
        objective: args.objective,
        restarts: args.restarts,
        moves: args.search_move.then(|| MoveSearch {
            max_velocity_m_per_s: args.max_velocity_m_per_s,
            max_acceleration_m_per_s2: args.max_acceleration_m_per_s2,
            suppressors: if args.suppressors.is_empty() {
                Suppressor::all()
            } else {
                args.suppressors.clone()
            },
            max_time_at_current_limit_s: args.max_time_at_current_limit_s,
            rms_current_bound_a: args.rms_current_bound_a,
            peak_current_bound_a: args.peak_current_bound_a,
        }),
        ..AutoTuneConfig::default()
    };
    let spinner = ProgressBar::new_spinner();
    let started = Instant::now();
    let progress = |n: usize| spinner.set_message(format!("{n} simulations"));
    let cancel = AtomicBool::new(false);
    let (results, change) = if config.moves.is_some() {
        let strategies = args.strategy.map_or(Strategy::ALL.to_vec(), |s| vec![s]);
        let results = fastest_moves(&checked, &strategies, &config, &progress, &cancel)?;
        (results, "fastest move")
    } else {
        (
            vec![tune(&checked, strategy, &config, &progress, &cancel)?],
            "auto-tuned",
        )
    };
    spinner.finish_and_clear();
    // The one written: the fastest within the constraints, else (with --write-anyway) the one the
    // search scored best, its violations in its cost.
    let feasible = results
        .iter()
        .filter(|r| r.after.feasible)
        .min_by(|a, b| a.after.cost.total_cmp(&b.after.cost));
    let met = feasible.is_some();
    let chosen = feasible.or_else(|| {
        results
            .iter()
            .min_by(|a, b| a.after.cost.total_cmp(&b.after.cost))
    });
    let change = if met {
        change.to_owned()
    } else {
        format!("{change}, outside the constraints")
    };
    let written = match (&args.out, chosen) {
        (Some(path), Some(r)) if met || args.write_anyway => {
            write_scenario(
                path,
                &r.tuned,
                Some(&change),
                stale_expectations(args.drop_expected),
            )?;
            Some(path.as_path())
        }
        _ => None,
    };
    let text = if args.json {
        autotune_json(&results, &config, checked.get(), written, met)
    } else {
        let wall_s = started.elapsed().as_secs_f64();
        let mut text = if config.moves.is_some() {
            fastest_text(&results, &config, checked.get(), wall_s)
        } else {
            results
                .first()
                .map(|r| autotune_text(r, &config, wall_s))
                .unwrap_or_default()
        };
        if let Some(path) = args.out.as_deref().filter(|_| !met) {
            text.push('\n');
            text.push_str(&not_met_text(path, written.is_some(), &change));
        }
        text
    };
    Ok(Outcome::met(text, met))
}

/// The line that says what became of `path` when no result meets the constraints; `change` is
/// what its name says.
fn not_met_text(path: &std::path::Path, written: bool, change: &str) -> String {
    if written {
        format!(
            "wrote {} (--write-anyway), its name saying \"({change})\": no result meets the \
             constraints",
            path.display()
        )
    } else {
        format!(
            "{} not written: no result meets the constraints (--write-anyway writes it, named so)",
            path.display()
        )
    }
}

/// The results of a search as JSON: per strategy, what was tuned, the scores of the start and of
/// the result on the nominal plant and in the worst case over the uncertainty set (`null` for a
/// nominal search), the margins to the constraints, the set searched over, whether a result meets
/// the constraints, and the path of the scenario written, if any.
fn autotune_json(
    results: &[AutoTuneResult],
    config: &AutoTuneConfig,
    scenario: &Scenario,
    written: Option<&std::path::Path>,
    met: bool,
) -> String {
    let cases = results.first().map_or(1, |r| r.cases);
    let scores = |nominal: &Score, worst: &Score| {
        serde_json::json!({
            "nominal": nominal,
            "worst_case": (cases > 1).then_some(worst),
        })
    };
    let strategies: Vec<serde_json::Value> = results
        .iter()
        .map(|r| {
            serde_json::json!({
                "strategy": r.strategy.key(),
                "changes": r.changes.iter().map(|(path, before, after)| serde_json::json!({
                    "path": path,
                    "before": before,
                    "after": after,
                })).collect::<Vec<_>>(),
                "suppressor": r.suppressor.map(Suppressor::key),
                "before": scores(&r.before_nominal, &r.before),
                "after": scores(&r.after_nominal, &r.after),
                "margins": r.margins(config),
                "evaluations": r.evaluations,
                "restarts": r.restarts,
                "restarts_improved": r.restarts_improved,
                "cancelled": r.cancelled,
                "verification": r.verification,
            })
        })
        .collect();
    let out = serde_json::json!({
        "objective": config.objective,
        "uncertainty": (cases > 1).then_some(&scenario.uncertainty),
        "cases": cases,
        "strategies": strategies,
        "meets_constraints": met,
        "written": written.map(|p| p.display().to_string()),
    });
    serde_json::to_string_pretty(&out).unwrap_or_default()
}

/// The header of the "fastest move" table: the ready time on the nominal plant and in the worst
/// case, and the start's worst case, for a robust search; one ready time for a nominal one.
fn header(robust: bool) -> String {
    let times = if robust {
        format!(
            "{:>11} {:>11} {:>11}",
            "ready nom.", "ready worst", "start worst"
        )
    } else {
        format!("{:>11} {:>11}", "ready", "start")
    };
    format!(
        "{:<16} {:<14} {:>8} {:>10} {:>10} {times} {:>7} {:>9} {:>9} {:>9} {:>8}",
        "strategy",
        "suppressor",
        "vmax",
        "amax",
        "Tj / f",
        "gain",
        "overshoot",
        "ringing",
        "peak I",
        "RMS I"
    )
}

/// The "fastest move" table: per strategy, the move and tuning found, its ready time against the
/// start's and its margins to each constraint.
fn fastest_text(
    results: &[AutoTuneResult],
    config: &AutoTuneConfig,
    scenario: &Scenario,
    wall_s: f64,
) -> String {
    let moves = config.moves.clone().unwrap_or_default();
    let ready = |s: &Score| {
        Metric::EndEffectorReadyTime
            .descriptor()
            .format(s.end_effector_ready_time_s)
    };
    let robust = results.first().is_some_and(|r| r.cases > 1);
    let evaluations: usize = results.iter().map(|r| r.evaluations).sum();
    let restarts: usize = results.iter().map(|r| r.restarts).sum();
    let improved: usize = results.iter().map(|r| r.restarts_improved).sum();
    let mut lines = vec![format!(
        "Fastest move of {:.0} mm: speed ≤ {} m/s, acceleration ≤ {:.2} m/s²{}, {} at the current \
             limit; overshoot ≤ {:.3} mm, load ringing ≤ {:.3} mm{}",
        scenario.trajectory.stroke_m * 1e3,
        moves.max_velocity_m_per_s,
        moves.acceleration_bound(&scenario.plant),
        if moves.max_acceleration_m_per_s2.is_none() {
            " (kf·Imax/(m1 + m2))"
        } else {
            ""
        },
        if moves.max_time_at_current_limit_s > 0.0 {
            format!("at most {} s", moves.max_time_at_current_limit_s)
        } else {
            "no time".to_owned()
        },
        scenario.spec.overshoot_limit_m * 1e3,
        config.ringing_bound(scenario) * 1e3,
        format!(
            "{}{}",
            moves
                .rms_current_bound_a
                .map_or_else(String::new, |b| format!(", RMS current ≤ {b} A")),
            config
                .peak_current_bound(scenario)
                .map_or_else(String::new, |b| format!(", peak current ≤ {b} A"))
        )
    )];
    if let Some(note) = second_shaper_note(&scenario.trajectory) {
        lines.push(format!("({note})"));
    }
    lines.push(header(robust));
    for r in results {
        let t = &r.tuned.trajectory;
        let m = r.margins(config);
        let design = r
            .suppressor
            .and_then(|s| s.design_text(t))
            .unwrap_or_else(|| "-".to_owned());
        // On the nominal plant alone the worst case is the nominal one: one column.
        let times = if robust {
            format!(
                "{:>11} {:>11} {:>11}",
                ready(&r.after_nominal),
                ready(&r.after),
                ready(&r.before)
            )
        } else {
            format!("{:>11} {:>11}", ready(&r.after), ready(&r.before))
        };
        lines.push(format!(
            "{:<16} {:<14} {:>4.2} m/s {:>5.2} m/s² {:>10} {times} {:>6} {:>8.0} % {:>7.0} % {:>7.0} % {:>6.1} A{}",
            r.strategy.label(),
            r.suppressor.map_or("(start kept)", Suppressor::label),
            t.max_velocity_m_per_s,
            t.max_acceleration_m_per_s2,
            design,
            r.gain(Objective::ReadyTime)
                .map_or_else(|| "-".to_owned(), |g| format!("{:.1} %", g * 100.0)),
            m.overshoot_of_spec * 100.0,
            m.ringing_of_bound * 100.0,
            m.peak_current_of_limit * 100.0,
            r.after.rms_current_a,
            if r.after.feasible { "" } else { "  violates a constraint" }
        ));
    }
    lines.push(if robust {
        format!(
            "ready time on the nominal plant and in the worst case over the uncertainty set ({}), \
             which the gain, the margins and the constraints are read on",
            scenario.uncertainty.describe()
        )
    } else {
        "on the nominal plant alone (no uncertainty covered)".to_owned()
    });
    lines.extend(
        results
            .iter()
            .filter_map(|r| verification_text(r).map(|v| format!("{}: {v}", r.strategy.label()))),
    );
    lines.push(format!(
        "overshoot, ringing and peak current as shares of their limits; {evaluations} simulations \
         in {wall_s:.2} s; {restarts} restarts, {improved} of which found a better point"
    ));
    lines.join("\n")
}

/// The jerk designer's tables.
fn jerk_text(sweep: &JerkSweep, robustness: &[FrequencyPoint]) -> String {
    let mut lines = vec![
        format!(
            "{}: load-mode period {:.2} ms (cancelling Tj and its multiples marked *)",
            sweep.strategy.label(),
            sweep.period_s * 1e3
        ),
        "Tj [ms]  Tj/period  move [s]  cycle [s]  load ringing [mm]  ideal tracking [mm]"
            .to_owned(),
    ];
    for p in &sweep.points {
        let mark = if (p.period_ratio - p.period_ratio.round()).abs() < 0.02 && p.period_ratio > 0.5
        {
            "*"
        } else {
            " "
        };
        lines.push(format!(
            "{:7.2}{mark} {:9.3}  {:8.4}  {:>9}  {:>17}  {:19.5}",
            p.jerk_time_s * 1e3,
            p.period_ratio,
            p.trajectory_duration_s,
            p.cycle_time_s
                .map_or_else(|| "-".to_owned(), |t| format!("{t:.4}")),
            Metric::LoadRinging.descriptor().cell(p.load_ringing_m),
            p.ideal_ringing_m * 1e3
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
fn autotune_text(r: &AutoTuneResult, config: &AutoTuneConfig, wall_s: f64) -> String {
    let mut lines = vec![
        format!(
            "{}: {} simulations in {:.2} s (Nelder-Mead on log-parameters, {} restarts, {} of \
             which found a better point)",
            r.strategy.label(),
            r.evaluations,
            wall_s,
            r.restarts,
            r.restarts_improved
        ),
        plants_text(r, config),
    ];
    lines.extend(verification_text(r));
    for (path, before, after) in &r.changes {
        lines.push(format!("  {path:<36} {before:>12.6} -> {after:.6}"));
    }
    let robust = r.cases > 1;
    type Read = fn(&Score) -> Option<f64>;
    let columns: [(&str, Metric, Read); 4] = [
        ("ready time", Metric::EndEffectorReadyTime, |s| {
            s.end_effector_ready_time_s
        }),
        ("cycle time", Metric::CycleTime, |s| s.cycle_time_s),
        ("overshoot", Metric::MotorOvershoot, |s| {
            Some(s.motor_overshoot_m)
        }),
        ("load ringing", Metric::LoadRinging, |s| {
            Some(s.load_ringing_m)
        }),
    ];
    // Wide enough for "not in position".
    let cell = 16;
    let width = if robust { 2 * cell } else { cell };
    let mut header = format!("{:<8}", "");
    let mut sub = format!("{:<8}", "");
    for (label, _, _) in columns {
        header.push_str(&format!("{label:>width$}"));
        if robust {
            sub.push_str(&format!("{:>cell$}{:>cell$}", "nominal", "worst"));
        }
    }
    lines.push(header);
    if robust {
        lines.push(sub);
    }
    for (name, nominal, worst) in [
        ("before", &r.before_nominal, &r.before),
        ("after", &r.after_nominal, &r.after),
    ] {
        let mut row = format!("{name:<8}");
        for (_, m, read) in columns {
            let d = m.descriptor();
            if robust {
                row.push_str(&format!(
                    "{:>cell$}{:>cell$}",
                    d.format(read(nominal)),
                    d.format(read(worst))
                ));
            } else {
                row.push_str(&format!("{:>cell$}", d.format(read(worst))));
            }
        }
        lines.push(row);
    }
    lines.push(if r.after.feasible {
        format!(
            "the result meets the constraints{}",
            if robust { " in every case" } else { "" }
        )
    } else {
        format!(
            "the result violates a constraint{}",
            if robust { " in the worst case" } else { "" }
        )
    });
    lines.join("\n")
}

/// The plants a search was scored on, in one line.
fn plants_text(r: &AutoTuneResult, config: &AutoTuneConfig) -> String {
    let objective = config.objective.label();
    if r.cases > 1 {
        format!(
            "{objective}, worst case over the uncertainty set: {}",
            r.tuned.uncertainty.describe()
        )
    } else if config.nominal {
        format!("{objective} on the nominal plant (--nominal: no uncertainty)")
    } else {
        format!("{objective} on the nominal plant (the uncertainty set is a point)")
    }
}

/// What the verification of a robust result did and found, a line (none for a nominal search).
fn verification_text(r: &AutoTuneResult) -> Option<String> {
    r.verification.as_ref().map(Verification::summary)
}

/// The envelope's worst case against the nominal run, as the metric descriptors show them.
fn envelope_text(e: &Envelope, wall_s: f64) -> String {
    let n = &e.nominal.metrics;
    let w = &e.worst;
    let rows = [
        (
            "cycle time",
            Metric::CycleTime,
            n.cycle_time_s,
            w.cycle_time_s,
        ),
        (
            "motor overshoot",
            Metric::MotorOvershoot,
            Some(n.motor_overshoot_m),
            Some(w.motor_overshoot_m),
        ),
        (
            "|static error|",
            Metric::StaticError,
            Some(n.static_error_m.abs()),
            Some(w.static_error_m),
        ),
        (
            "load ringing",
            Metric::LoadRinging,
            n.load_ringing_m,
            w.load_ringing_m,
        ),
        (
            "peak current",
            Metric::PeakCurrent,
            Some(n.peak_current_a),
            Some(w.peak_current_a),
        ),
    ];
    let mut lines = vec![
        format!(
            "{} cases around the nominal plant, {:.1} ms",
            e.cases,
            wall_s * 1e3
        ),
        "metric                    nominal        worst".to_owned(),
    ];
    for (label, metric, nominal, worst) in rows {
        let d = metric.descriptor();
        lines.push(format!(
            "{label:<26}{:<15}{}",
            d.format(nominal),
            d.format(worst)
        ));
    }
    lines.push(format!("cases not settled         {}", w.unsettled_cases));
    lines.join("\n")
}
