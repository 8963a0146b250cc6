//! `stability`: each strategy as a linear loop against the flexible plant, its margins as a table
//! or JSON and its Bode data as CSV.

use super::scenario::or_all;
use super::{CliError, Outcome, StabilityArgs};
use crate::engine::linear;
use crate::engine::scenario::write_atomically;

/// Analyses the strategies asked for and prints their margins.
pub(super) fn run(args: &StabilityArgs) -> Result<Outcome, CliError> {
    let checked = args.scenario.load()?;
    let analyses = or_all(&args.strategies)
        .iter()
        .map(|&s| linear::analyse(&checked, s))
        .collect::<Result<Vec<_>, _>>()?;
    if let Some(path) = &args.bode {
        write_atomically(path, bode_csv(&analyses).as_bytes())?;
    }
    Ok(if args.json {
        let rows: Vec<serde_json::Value> = analyses
            .iter()
            .map(|a| {
                serde_json::json!({
                    "strategy": a.strategy.key(),
                    "stable": a.stable,
                    "spectral_radius": a.spectral_radius,
                    "margins": a.margins,
                })
            })
            .collect();
        serde_json::to_string_pretty(&rows).unwrap_or_default()
    } else {
        stability_text(&analyses)
    }
    .into())
}

/// The margins table of `stability`: one row per strategy.
fn stability_text(analyses: &[linear::LoopAnalysis]) -> String {
    let mut lines = vec![
        "strategy              stable  radius    gain margin (up, down)                 phase margin          Ms"
            .to_owned(),
    ];
    for a in analyses {
        let gm = a.margins.gain_margin_summary();
        let pm = a.margins.phase_margin_summary();
        lines.push(format!(
            "{:<21} {:<7} {:<9.6} {gm:<38} {pm:<21} {:.2} @ {:.1} Hz",
            a.strategy.label(),
            if a.stable { "yes" } else { "NO" },
            a.spectral_radius,
            a.margins.sensitivity_peak,
            a.margins.sensitivity_peak_hz
        ));
    }
    lines.join("\n")
}

/// The Bode data of `stability --bode`: one row per frequency, open loop and sensitivity of each
/// strategy (all analyses share the scenario's frequency grid).
fn bode_csv(analyses: &[linear::LoopAnalysis]) -> String {
    let mut header = vec!["frequency_hz".to_owned()];
    for a in analyses {
        let key = a.strategy.key();
        header.extend([
            format!("{key}_open_loop_db"),
            format!("{key}_open_loop_deg"),
            format!("{key}_sensitivity_db"),
        ]);
    }
    let mut lines = vec![header.join(",")];
    let rows = analyses.first().map_or(0, |a| a.open_loop.len());
    for i in 0..rows {
        let mut row = vec![format!("{}", analyses[0].open_loop[i].frequency_hz)];
        for a in analyses {
            let (l, s) = (a.open_loop[i], a.sensitivity[i]);
            row.extend([
                format!("{}", l.magnitude_db),
                format!("{}", l.phase_deg),
                format!("{}", s.magnitude_db),
            ]);
        }
        lines.push(row.join(","));
    }
    lines.push(String::new());
    lines.join("\n")
}
