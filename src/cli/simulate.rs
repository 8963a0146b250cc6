//! `simulate`: one run of a scenario, its metrics as text or JSON, and the traces as CSV.

use std::time::Instant;

use super::{CliError, Outcome, SimulateArgs};
use crate::engine::control::strategy::{Designs, Strategy};
use crate::engine::model::plant::Mode;
use crate::engine::run::{METRICS, Metric, Metrics};
use crate::engine::scenario::simulate::{MAX_TRACED_SAMPLES, score_strategy};
use crate::engine::scenario::{Scenario, simulate, write_atomically};

/// Simulates the scenario `repeat` times and prints the metrics of the last run. A run too long
/// to keep whose traces are not asked for is scored as it goes, without keeping them.
pub(super) fn run(args: &SimulateArgs) -> Result<Outcome, CliError> {
    let checked = args.scenario.load()?;
    let strategy = checked.get().strategy;
    let long = checked
        .run_length(&checked.trajectory(), MAX_TRACED_SAMPLES)
        .is_err();
    let started = Instant::now();
    let (metrics, designs) = if long && args.csv.is_none() {
        let mut scored = score_strategy(&checked, strategy)?;
        for _ in 1..args.repeat {
            scored = score_strategy(&checked, strategy)?;
        }
        (scored.metrics, scored.designs)
    } else {
        let mut result = simulate(&checked)?;
        for _ in 1..args.repeat {
            result = simulate(&checked)?;
        }
        if let Some(path) = &args.csv {
            write_atomically(path, result.traces.to_csv().as_bytes())?;
        }
        (result.metrics, result.designs)
    };
    let wall_per_run_s = started.elapsed().as_secs_f64() / f64::from(args.repeat);
    let timing = (args.repeat > 1).then_some(wall_per_run_s);
    let text = if args.json {
        json(&metrics, strategy, timing, args.repeat)
    } else {
        let mut text = format!(
            "{} ({})\n{}\n{}",
            checked.get().name,
            strategy.label(),
            figures_text(checked.get(), &designs),
            metrics_text(&metrics)
        );
        if let Some(t) = timing {
            text.push_str(&format!(
                "\nwall time per run        {:.1} µs ({} runs)",
                t * 1e6,
                args.repeat
            ));
        }
        text
    };
    Ok(text.into())
}

/// The metrics as JSON, with the strategy and, for repeated runs, the wall time per run.
fn json(
    metrics: &Metrics,
    strategy: Strategy,
    wall_time_per_run_s: Option<f64>,
    runs: u32,
) -> String {
    let mut value = serde_json::to_value(metrics).unwrap_or_default();
    if let Some(map) = value.as_object_mut() {
        map.insert("strategy".to_owned(), strategy.key().into());
        if let Some(t) = wall_time_per_run_s {
            map.insert("wall_time_per_run_s".to_owned(), t.into());
            map.insert("runs".to_owned(), runs.into());
        }
    }
    serde_json::to_string_pretty(&value).unwrap_or_default()
}

/// The derived figures of the plant and the PFC gains, as text.
#[must_use]
pub fn figures_text(scenario: &Scenario, designs: &Designs) -> String {
    let f = scenario.plant.figures();
    let hz = |w: f64| w / std::f64::consts::TAU;
    let plant = if scenario.plant.chain.is_empty() {
        format!(
            "plant: total mass {:.1} kg, two-mass resonance {:.2} Hz, load mode (motor held) {:.2} Hz",
            f.total_mass_kg,
            hz(f.resonance_rad_per_s),
            hz(f.load_mode_rad_per_s)
        )
    } else {
        let list = |modes: Vec<Mode>| {
            let hz: Vec<String> = modes
                .iter()
                .map(|m| format!("{:.2}", m.frequency_hz))
                .collect();
            hz.join(", ")
        };
        format!(
            "plant: {} masses, total mass {:.1} kg, end effector m{}, resonances {} Hz, modes with the motor held {} Hz",
            scenario.plant.masses(),
            f.total_mass_kg,
            scenario.plant.end_effector() + 1,
            list(scenario.plant.free_modes()),
            list(scenario.plant.clamped_modes(true))
        )
    };
    let mut lines = vec![
        plant,
        format!(
            "jerk time {:.2} ms; the load mode's period (cancelling Tj) is {:.2} ms, ratio {:.3}",
            scenario.trajectory.jerk_time_s * 1e3,
            f.cancelling_jerk_time_s * 1e3,
            scenario.jerk_time_ratio()
        ),
    ];
    for (name, design) in [
        ("position PFC", &designs.outer),
        ("current-output PFC", &designs.inner),
    ] {
        if let Some(d) = design {
            lines.push(format!(
                "{name}: alpha {:.5}, points {:?}, k0 {:.4e}, km {:.4e} {:.4e} {:.4e}, vx {:.4e} {:.4e}",
                d.alpha, d.points, d.k0, d.km[0], d.km[1], d.km[2], d.vx[0], d.vx[1]
            ));
        }
    }
    lines.push(String::new());
    lines.join("\n")
}

/// Metrics as text, one per line with units, as the metric descriptors show them.
#[must_use]
pub fn metrics_text(m: &Metrics) -> String {
    let width = METRICS
        .iter()
        .map(|d| d.label.chars().count())
        .max()
        .unwrap_or(0)
        + 2;
    let mut lines: Vec<String> = METRICS
        .iter()
        .map(|d| {
            let mut line = format!("{:<width$}{}", d.label, d.metric.format(m));
            if d.metric == Metric::MotorOvershoot {
                line.push_str(if m.overshoot_within_spec {
                    " (within spec)"
                } else {
                    " (OUT OF SPEC)"
                });
            }
            line
        })
        .collect();
    if let Some(t) = m.diverged_at_s {
        lines.push(format!("{:<width$}{t:.4} s", "DIVERGED at"));
    }
    lines.join("\n")
}
