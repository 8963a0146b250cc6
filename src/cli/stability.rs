//! `stability`: each strategy as a linear loop against the flexible plant, its margins and the
//! peaks of its sensitivity functions as a table or JSON, and its Bode data (open loop, S, T, KS,
//! load-force responses) as CSV.

use super::scenario::or_all;
use super::{CliError, Outcome, StabilityArgs, stale_expectations};
use crate::engine::linear::{self, NotchPlacement};
use crate::engine::scenario::write_atomically;
use crate::engine::studies::write_scenario;

/// Analyses the strategies asked for and prints their margins.
pub(super) fn run(args: &StabilityArgs) -> Result<Outcome, CliError> {
    if args.place_notches {
        return place(args);
    }
    let checked = args.scenario.load()?;
    let analyses = or_all(&args.strategies)
        .iter()
        .map(|&s| linear::analyse(&checked, s))
        .collect::<Result<Vec<_>, _>>()?;
    if let Some(path) = &args.bode {
        write_atomically(path, bode_csv(&analyses).as_bytes())?;
    }
    Ok(if args.json {
        let s = checked.get();
        let rows: Vec<serde_json::Value> = analyses
            .iter()
            .map(|a| {
                serde_json::json!({
                    "strategy": a.strategy.key(),
                    "stable": a.stable,
                    "spectral_radius": a.spectral_radius,
                    "margins": a.margins,
                    "sensitivity_peaks": a.sensitivities.peaks,
                    "closed_loop_poles": poles_json(&a.closed_loop_poles),
                    "controller": a.minimal.controller.export(),
                    "states_left_out": a.minimal.hidden,
                })
            })
            .collect();
        let out = serde_json::json!({
            "loop": "u = K·[y; w] (y the measured motor position, w the reference signals); the \
                     loop is broken at the plant input, L = −K_y·P, K_y the controller's first \
                     input column; margins and poles are those of this loop. Each controller is a \
                     minimal realisation (every state reaches its output and is reached by its \
                     inputs, rank decisions at the tolerance below); the states the engine runs \
                     beside it, which have no effect on the loop, are listed as states_left_out: \
                     the loop closed from the plant and the controller below has exactly the \
                     closed_loop_poles as eigenvalues",
            "minimal_tolerance": linear::MINIMAL_TOLERANCE,
            "plant": linear::plant_export(&s.plant, s.simulation.sample_time_s),
            "strategies": rows,
        });
        serde_json::to_string_pretty(&out).unwrap_or_default()
    } else {
        stability_text(&analyses)
    }
    .into())
}

/// The closed-loop poles as `{re, im}` objects, by decreasing modulus (then increasing
/// imaginary part, so that a conjugate pair comes out in one order).
fn poles_json(poles: &[nalgebra::Complex<f64>]) -> serde_json::Value {
    let mut sorted = poles.to_vec();
    sorted.sort_by(|p, q| q.norm().total_cmp(&p.norm()).then(p.im.total_cmp(&q.im)));
    sorted
        .iter()
        .map(|p| serde_json::json!({ "re": p.re, "im": p.im }))
        .collect()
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
    lines.push(String::new());
    lines.push(
        "strategy              Mt               max KS [A/mm]       load compliance [µm/N]  motor compliance [µm/N]"
            .to_owned(),
    );
    for a in analyses {
        let p = &a.sensitivities.peaks;
        let at = |value: f64, hz: f64| format!("{value:.3} @ {hz:.1} Hz");
        lines.push(format!(
            "{:<21} {:<16} {:<19} {:<23} {}",
            a.strategy.label(),
            at(p.complementary.value, p.complementary.frequency_hz),
            at(
                p.control_effort_a_per_m.value * 1e-3,
                p.control_effort_a_per_m.frequency_hz
            ),
            at(
                p.load_compliance_m_per_n.value * 1e6,
                p.load_compliance_m_per_n.frequency_hz
            ),
            at(
                p.motor_compliance_m_per_n.value * 1e6,
                p.motor_compliance_m_per_n.frequency_hz
            ),
        ));
    }
    lines.join("\n")
}

/// The Bode data of `stability --bode`: one row per frequency, open loop, S, T, KS and the
/// load-force responses of each strategy in dB of their units (all analyses share the scenario's
/// frequency grid).
fn bode_csv(analyses: &[linear::LoopAnalysis]) -> String {
    let mut header = vec!["frequency_hz".to_owned()];
    for a in analyses {
        let key = a.strategy.key();
        header.extend([
            format!("{key}_open_loop_db"),
            format!("{key}_open_loop_deg"),
            format!("{key}_sensitivity_db"),
            format!("{key}_complementary_db"),
            format!("{key}_control_effort_db_a_per_m"),
            format!("{key}_load_force_to_motor_db_m_per_n"),
            format!("{key}_load_force_to_load_db_m_per_n"),
        ]);
    }
    let mut lines = vec![header.join(",")];
    let rows = analyses.first().map_or(0, |a| a.open_loop.len());
    for i in 0..rows {
        let mut row = vec![format!("{}", analyses[0].open_loop[i].frequency_hz)];
        for a in analyses {
            let (l, s) = (a.open_loop[i], a.sensitivity[i]);
            let sens = &a.sensitivities;
            row.extend([
                format!("{}", l.magnitude_db),
                format!("{}", l.phase_deg),
                format!("{}", s.magnitude_db),
                format!("{}", sens.complementary[i].magnitude_db),
                format!("{}", sens.control_effort[i].magnitude_db),
                format!("{}", sens.load_force_to_motor[i].magnitude_db),
                format!("{}", sens.load_force_to_load[i].magnitude_db),
            ]);
        }
        lines.push(row.join(","));
    }
    lines.push(String::new());
    lines.join("\n")
}

/// `stability --place-notches`: the notches placed for each strategy asked for, as a table or
/// JSON; with `--out`, the scenario with them written (and checked).
fn place(args: &StabilityArgs) -> Result<Outcome, CliError> {
    let checked = args.scenario.load()?;
    let placements = or_all(&args.strategies)
        .iter()
        .map(|&s| linear::place_notches(&checked, s, args.target_db))
        .collect::<Result<Vec<_>, _>>()?;
    let mut text = if args.json {
        serde_json::to_string_pretty(&placements).unwrap_or_default()
    } else {
        placement_text(&placements)
    };
    if let Some(path) = &args.out {
        let mut s = checked.get().clone();
        for p in &placements {
            *s.tuning.filters.of_mut(p.strategy) = p.filters.clone();
        }
        write_scenario(
            path,
            &s,
            Some("notches placed"),
            stale_expectations(args.drop_expected),
        )?;
        if !args.json {
            text.push_str(&format!("\nwrote {}\n", path.display()));
        }
    }
    Ok(text.into())
}

/// The placements as text: for each strategy its crossover, each mode's margin without and with
/// the notches, the notches and what they cost.
pub(super) fn placement_text(placements: &[NotchPlacement]) -> String {
    let mut out = String::new();
    for p in placements {
        let deg = |v: Option<f64>| v.map_or_else(|| "none".to_owned(), |v| format!("{v:.1}°"));
        out.push_str(&format!(
            "{}: crossover {}, phase margin {} → {} ({:.1}° lost at the crossover); margin \
             asked {:.1} dB, phase budget {:.1}° {}\n",
            p.strategy.label(),
            p.crossover_hz
                .map_or_else(|| "none".to_owned(), |f| format!("{f:.2} Hz")),
            deg(p.phase_margin_deg.0),
            deg(p.phase_margin_deg.1),
            p.phase_lost_deg,
            p.target_db,
            p.phase_budget_deg,
            p.judged_on_text(),
        ));
        if p.modes.is_empty() {
            out.push_str("  no resonance above twice the crossover\n");
        }
        for m in &p.modes {
            let notch = p.notch_text(m);
            out.push_str(&format!(
                "  mode {:.2} Hz (band {:.2}-{:.2} Hz): margin {:.1} dB → {:.1} dB; {notch}\n",
                m.frequency_hz, m.band_hz.0, m.band_hz.1, m.margin_without_db, m.margin_with_db,
            ));
        }
        for w in &p.warnings {
            let kind = if p.is_concern(w) { "warning" } else { "note" };
            out.push_str(&format!("  {kind}: {w}\n"));
        }
    }
    out
}
