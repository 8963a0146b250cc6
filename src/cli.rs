//! The command line: clap commands over the engine, sharing the binary with the GUI.
//!
//! Every command loads a scenario (a built-in preset name or a RON file), applies `--set`
//! overrides, calls the engine and prints. Bad input ends with exit code 2 and one line naming
//! what is wrong.

use std::path::PathBuf;
use std::time::Instant;

use clap::{Args, Parser, Subcommand};

use crate::engine::compare::Comparison;
use crate::engine::control::strategy::Designs;
use crate::engine::error::ScenarioError;
use crate::engine::metrics::Metrics;
use crate::engine::presets;
use crate::engine::scenario::{CheckedScenario, Scenario, write_atomically};
use crate::engine::sim::simulate;

/// PFC Workbench: tune and compare PFC strategies on a flexible axis.
#[derive(Debug, Parser)]
#[command(name = "pfc-workbench", version, about)]
pub struct Cli {
    /// What to do; without a command the workbench window opens.
    #[command(subcommand)]
    pub command: Option<Command>,
}

/// The scenario to start from and the overrides to apply to it.
#[derive(Debug, Args)]
pub struct ScenarioArgs {
    /// A scenario file (.ron) or a built-in preset: industrial, pfc, cascaded_pfc, composite_pfc.
    pub scenario: String,
    /// Override a field by its path, e.g. `--set plant.m2_kg=32` (repeatable).
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub overrides: Vec<String>,
}

/// The commands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Simulate one scenario and print its metrics.
    Simulate {
        #[command(flatten)]
        /// Scenario and overrides.
        scenario: ScenarioArgs,
        /// Write the traces as CSV to this file.
        #[arg(long)]
        csv: Option<PathBuf>,
        /// Print the metrics as JSON.
        #[arg(long)]
        json: bool,
        /// Run N times and report the mean wall time per run.
        #[arg(long, value_name = "N", default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..))]
        repeat: u32,
    },
    /// Run the paper's comparison (Tables 1 and 2) on a scenario (default: cascaded_pfc).
    Compare {
        /// A scenario file or built-in preset.
        #[arg(default_value = "cascaded_pfc")]
        scenario: String,
        /// Override a field by its path (repeatable).
        #[arg(long = "set", value_name = "PATH=VALUE")]
        overrides: Vec<String>,
        /// Print Markdown tables (the default).
        #[arg(long, conflicts_with_all = ["csv", "json"])]
        markdown: bool,
        /// Print CSV.
        #[arg(long, conflicts_with = "json")]
        csv: bool,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// Print a built-in preset as RON, to start a scenario file from.
    Preset {
        /// industrial, pfc, cascaded_pfc or composite_pfc.
        name: String,
    },
}

/// Loads `name_or_path` and applies the overrides in order.
///
/// # Errors
/// The first load, override or check error.
pub fn load_with_overrides(
    name_or_path: &str,
    overrides: &[String],
) -> Result<CheckedScenario, ScenarioError> {
    let mut scenario = presets::resolve(name_or_path)?.get().clone();
    for assignment in overrides {
        scenario.set(assignment)?;
    }
    scenario.check()
}

/// The derived figures of the plant and the PFC gains, as text.
#[must_use]
pub fn figures_text(scenario: &Scenario, designs: &Designs) -> String {
    let f = scenario.plant.figures();
    let hz = |w: f64| w / std::f64::consts::TAU;
    let mut lines = vec![
        format!(
            "plant: total mass {:.1} kg, two-mass resonance {:.2} Hz, load mode (motor held) {:.2} Hz",
            f.total_mass_kg,
            hz(f.resonance_rad_per_s),
            hz(f.load_mode_rad_per_s)
        ),
        format!(
            "jerk time {:.2} ms; the load mode's period (cancelling Tj) is {:.2} ms, ratio {:.3}",
            scenario.trajectory.jerk_time_s * 1e3,
            f.cancelling_jerk_time_s * 1e3,
            scenario.trajectory.jerk_time_s / f.cancelling_jerk_time_s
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

/// Metrics as text, one per line with units.
#[must_use]
pub fn metrics_text(m: &Metrics) -> String {
    let opt_s =
        |v: Option<f64>| v.map_or_else(|| "not settled".to_owned(), |v| format!("{v:.4} s"));
    let mut lines = vec![
        format!("trajectory duration      {:.4} s", m.trajectory_duration_s),
        format!("cycle time               {}", opt_s(m.cycle_time_s)),
        format!(
            "motor overshoot          {:.4} mm ({})",
            m.motor_overshoot_m * 1e3,
            if m.overshoot_within_spec {
                "within spec"
            } else {
                "OUT OF SPEC"
            }
        ),
        format!("static error             {:.4} mm", m.static_error_m * 1e3),
        format!(
            "largest tracking error   {:.3} mm",
            m.max_tracking_error_m * 1e3
        ),
        format!(
            "load overshoot           {:.4} mm",
            m.load_overshoot_m * 1e3
        ),
        format!(
            "load residual vibration  {:.4} mm",
            m.load_residual_vibration_m * 1e3
        ),
        format!("load settling time       {}", opt_s(m.load_settling_time_s)),
        format!("peak current             {:.2} A", m.peak_current_a),
        format!("rms current              {:.2} A", m.rms_current_a),
        format!(
            "time at current limit    {:.4} s",
            m.time_at_current_limit_s
        ),
    ];
    if let Some(t) = m.diverged_at_s {
        lines.push(format!("DIVERGED at              {t:.4} s"));
    }
    lines.join("\n")
}

/// Runs a command and returns what to print on standard output.
///
/// # Errors
/// Bad input (file, override, value, tuning), as one message.
pub fn run(command: &Command) -> Result<String, ScenarioError> {
    match command {
        Command::Simulate {
            scenario,
            csv,
            json,
            repeat,
        } => {
            let checked = load_with_overrides(&scenario.scenario, &scenario.overrides)?;
            let started = Instant::now();
            let mut result = simulate(&checked)?;
            for _ in 1..*repeat {
                result = simulate(&checked)?;
            }
            let wall_per_run_s = started.elapsed().as_secs_f64() / f64::from(*repeat);
            if let Some(path) = csv {
                write_atomically(path, result.traces.to_csv().as_bytes())?;
            }
            let timing = (*repeat > 1).then_some(wall_per_run_s);
            if *json {
                let mut value = serde_json::to_value(&result.metrics).unwrap_or_default();
                if let Some(map) = value.as_object_mut() {
                    map.insert("strategy".to_owned(), result.strategy.key().into());
                    if let Some(t) = timing {
                        map.insert("wall_time_per_run_s".to_owned(), t.into());
                        map.insert("runs".to_owned(), (*repeat).into());
                    }
                }
                Ok(serde_json::to_string_pretty(&value).unwrap_or_default())
            } else {
                let mut text = format!(
                    "{} ({})\n{}\n{}",
                    checked.get().name,
                    result.strategy.label(),
                    figures_text(checked.get(), &result.designs),
                    metrics_text(&result.metrics)
                );
                if let Some(t) = timing {
                    text.push_str(&format!(
                        "\nwall time per run        {:.1} µs ({repeat} runs)",
                        t * 1e6
                    ));
                }
                Ok(text)
            }
        }
        Command::Compare {
            scenario,
            overrides,
            markdown: _,
            csv,
            json,
        } => {
            let checked = load_with_overrides(scenario, overrides)?;
            let comparison = Comparison::run(&checked)?;
            Ok(if *json {
                serde_json::to_string_pretty(&comparison).unwrap_or_default()
            } else if *csv {
                comparison.to_csv()
            } else {
                comparison.to_markdown()
            })
        }
        Command::Preset { name } => Ok(presets::builtin(name)?.get().to_ron()),
    }
}
