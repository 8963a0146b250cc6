//! The command line: clap commands over the engine, sharing the binary with the GUI.
//!
//! Every command loads a scenario (a built-in preset name or a RON file), applies `--set`
//! overrides, calls the engine and prints. Bad input ends with exit code 2 and one line naming
//! what is wrong.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use clap::{Args, Parser, Subcommand};

use crate::engine::control::strategy::{Designs, Strategy};
use crate::engine::data::export::DriveTable;
use crate::engine::data::identify::fit_rigid_model;
use crate::engine::data::measured::{self, Column, ColumnMapping, Unit};
use crate::engine::error::ScenarioError;
use crate::engine::linear;
use crate::engine::run::metrics::Metrics;
use crate::engine::scenario::presets;
use crate::engine::scenario::simulate;
use crate::engine::scenario::{CheckedScenario, Scenario, write_atomically};
use crate::engine::studies::autotune::{AutoTuneConfig, AutoTuneResult, autotune};
use crate::engine::studies::compare::Comparison;
use crate::engine::studies::envelope::{self, MismatchRanges, Sampling};
use crate::engine::studies::jerk;
use crate::engine::studies::regression;
use crate::engine::studies::sweep::{self, Axis, Shard};
use crate::report;
use indicatif::{ProgressBar, ProgressStyle};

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
    /// Write a report without a window: figures (SVG, PNG), scorecard and tables (Markdown,
    /// CSV) and the scenario used.
    Report {
        #[command(flatten)]
        /// Scenario and overrides.
        scenario: ScenarioArgs,
        /// The folder to write into (created if needed).
        #[arg(long)]
        out: PathBuf,
        /// Strategies to show, comma separated (default: all four).
        #[arg(long, value_delimiter = ',', value_parser = parse_strategy)]
        strategies: Vec<Strategy>,
    },
    /// Run a grid of scenarios in parallel and write one CSV row of metrics per grid point.
    Sweep {
        #[command(flatten)]
        /// Scenario and overrides.
        scenario: ScenarioArgs,
        /// A swept field as PATH=START..END:STEPS (repeatable; the grid is their product).
        #[arg(long = "vary", value_name = "PATH=START..END:STEPS", required = true)]
        vary: Vec<String>,
        /// Write the CSV to this file instead of standard output.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Run only shard I of N (0-based), e.g. 2/8, for a batch scheduler.
        #[arg(long, value_name = "I/N")]
        shard: Option<String>,
    },
    /// The jerk-time designer: vibration and cycle time against Tj, and robustness to the mode frequency.
    Jerk {
        #[command(flatten)]
        /// Scenario and overrides.
        scenario: ScenarioArgs,
        /// Sweep Tj up to this many load-mode periods.
        #[arg(long, default_value_t = 3.0)]
        periods: f64,
        /// Points of the Tj sweep.
        #[arg(long, default_value_t = 31)]
        steps: usize,
        /// Print JSON instead of tables.
        #[arg(long)]
        json: bool,
    },
    /// Robustness envelope: the scenario's strategy on plant mismatches around the nominal plant.
    Envelope {
        #[command(flatten)]
        /// Scenario and overrides.
        scenario: ScenarioArgs,
        /// Number of random cases (seeded).
        #[arg(long, default_value_t = 200)]
        cases: usize,
        /// Seed of the random sampling.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Use a grid of this many values per mismatch instead (N⁵ cases).
        #[arg(long)]
        grid: Option<usize>,
    },
    /// Auto-tune a strategy for the shortest cycle within the overshoot spec and a vibration bound.
    Autotune {
        #[command(flatten)]
        /// Scenario and overrides.
        scenario: ScenarioArgs,
        /// The strategy to tune (default: the scenario's).
        #[arg(long, value_parser = parse_strategy)]
        strategy: Option<Strategy>,
        /// Also tune the jerk time.
        #[arg(long)]
        jerk: bool,
        /// Largest load residual vibration allowed [m].
        #[arg(long, default_value_t = 1e-4)]
        vibration_bound_m: f64,
        /// Tune for the worst case over this many seeded random plant mismatches (0: nominal only).
        #[arg(long, default_value_t = 0)]
        robust_cases: usize,
        /// Write the tuned scenario to this file.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Stability and frequency view: each strategy as a linear loop against the flexible plant
    /// (gain and phase margins, sensitivity peak, closed-loop poles).
    Stability {
        #[command(flatten)]
        /// Scenario and overrides.
        scenario: ScenarioArgs,
        /// Strategies to analyse, comma separated (default: all four).
        #[arg(long, value_delimiter = ',', value_parser = parse_strategy)]
        strategies: Vec<Strategy>,
        /// Write the open-loop and sensitivity Bode data as CSV to this file.
        #[arg(long)]
        bode: Option<PathBuf>,
        /// Print JSON instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// Re-simulate scenario files that carry expected metrics; exit code 1 when one moved.
    Check {
        /// A scenario file, or a folder whose `.ron` files are all checked.
        path: PathBuf,
        /// Rewrite each file's expected values from this run (tolerances kept).
        #[arg(long)]
        bless: bool,
    },
    /// Print every strategy's tuning in drive terms (gains per sample, model matrices).
    Export {
        #[command(flatten)]
        /// Scenario and overrides.
        scenario: ScenarioArgs,
        /// Output format.
        #[arg(long, value_enum, default_value_t = ExportFormat::Markdown)]
        format: ExportFormat,
    },
    /// Fit the rigid model (mass, viscous and dry friction) to a recorded move that starts at rest.
    Identify {
        /// A CSV file with a header: time, motor position and current (a scope export, or
        /// `simulate --csv`).
        trace: PathBuf,
        /// The motor's force constant [N/A].
        #[arg(long, default_value_t = 20.0)]
        force_constant_n_per_a: f64,
        /// The encoder count [m] (0 for exact positions), for the direction's dead band.
        #[arg(long, default_value_t = 0.0)]
        count_m: f64,
        /// Do not fit dry friction.
        #[arg(long)]
        no_dry_friction: bool,
        /// Time column as NAME[:UNIT] (UNIT: s, ms, us); guessed from the header by default.
        #[arg(long)]
        time: Option<String>,
        /// Motor position column as NAME[:UNIT] (m, mm, um).
        #[arg(long)]
        position: Option<String>,
        /// Current column as NAME[:UNIT] (A, mA).
        #[arg(long)]
        current: Option<String>,
        /// Write the fitted mass and viscous friction into this scenario file's controller model.
        #[arg(long)]
        apply: Option<PathBuf>,
    },
    /// Print a built-in preset as RON, to start a scenario file from.
    Preset {
        /// industrial, pfc, cascaded_pfc or composite_pfc.
        name: String,
    },
}

/// A strategy by its key (`industrial`, `pfc`, `cascaded_pfc`, `composite_pfc`).
fn parse_strategy(key: &str) -> Result<Strategy, String> {
    Strategy::ALL
        .into_iter()
        .find(|s| s.key() == key)
        .ok_or_else(|| {
            format!(
                "unknown strategy `{key}` (known: {})",
                Strategy::ALL.map(Strategy::key).join(", ")
            )
        })
}

/// Formats of `export`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ExportFormat {
    /// A Markdown table.
    Markdown,
    /// CSV with a header.
    Csv,
    /// A C header of `static const double` constants.
    C,
}

/// What a command printed and how the process should exit.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Outcome {
    /// Standard output.
    pub text: String,
    /// 0 for success, 1 for a failed check.
    pub exit_code: u8,
}

impl From<String> for Outcome {
    fn from(text: String) -> Self {
        Self { text, exit_code: 0 }
    }
}

/// The `.ron` files a `check` path names, sorted.
fn scenario_files(path: &Path) -> Result<Vec<PathBuf>, ScenarioError> {
    if !path.is_dir() {
        return Ok(vec![path.to_path_buf()]);
    }
    let io = |e: std::io::Error| ScenarioError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    };
    let mut files: Vec<PathBuf> = std::fs::read_dir(path)
        .map_err(io)?
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "ron"))
        .collect();
    files.sort();
    Ok(files)
}

fn check(path: &Path, bless: bool) -> Result<Outcome, ScenarioError> {
    let mut lines = Vec::new();
    let mut failed = false;
    for file in scenario_files(path)? {
        let scenario = Scenario::load(&file)?;
        if bless {
            let mut blessed = scenario.get().clone();
            blessed.expected = regression::bless(&scenario)?;
            blessed.save(&file)?;
            lines.push(format!(
                "{}: blessed {} metrics",
                file.display(),
                blessed.expected.len()
            ));
            continue;
        }
        let deviations = regression::verify(&scenario)?;
        let count = scenario.get().expected.len();
        if count == 0 {
            lines.push(format!("{}: no expected metrics", file.display()));
        } else if deviations.is_empty() {
            lines.push(format!("{}: ok ({count} metrics)", file.display()));
        } else {
            failed = true;
            lines.push(format!(
                "{}: FAILED ({} of {count} metrics moved)",
                file.display(),
                deviations.len()
            ));
            lines.extend(deviations.iter().map(|d| format!("  {d}")));
        }
    }
    Ok(Outcome {
        text: lines.join("\n"),
        exit_code: u8::from(failed),
    })
}

/// Reads `NAME[:UNIT]`.
fn column(spec: &str) -> Result<Column, ScenarioError> {
    let (name, unit) = spec.split_once(':').unwrap_or((spec, "si"));
    let unit = match unit {
        "si" | "s" | "m" | "A" | "m/s2" => Unit::Si,
        "ms" | "mm" | "mA" | "mm/s2" => Unit::Milli,
        "us" | "um" | "uA" | "µs" | "µm" | "µA" => Unit::Micro,
        "g" => Unit::Gravity,
        other => {
            return Err(ScenarioError::Parse {
                message: format!(
                    "unit `{other}` of column `{name}`: use s, ms, us, m, mm, um, A, mA or g"
                ),
            });
        }
    };
    Ok(Column {
        name: name.to_owned(),
        unit,
    })
}

/// Fits the rigid model to a CSV trace and optionally writes it into a scenario.
fn identify(
    trace: &Path,
    options: (f64, f64, bool),
    columns: [&Option<String>; 3],
    apply: Option<&Path>,
) -> Result<Outcome, ScenarioError> {
    let (kf, count, dry) = options;
    let io = |e: std::io::Error| ScenarioError::Io {
        path: trace.display().to_string(),
        message: e.to_string(),
    };
    let text = std::fs::read_to_string(trace).map_err(io)?;
    let parse_err = |message: String| ScenarioError::Parse {
        message: format!("{}: {message}", trace.display()),
    };
    let (names, _) = measured::header(&text).map_err(|e| parse_err(e.to_string()))?;
    let mut mapping = ColumnMapping::guess(&names).unwrap_or(ColumnMapping {
        time: Column::si("t_s"),
        motor_position: Column::si("motor_pos_m"),
        current: Some(Column::si("current_a")),
        load_position: None,
        load_acceleration: None,
    });
    if let Some(spec) = columns[0] {
        mapping.time = column(spec)?;
    }
    if let Some(spec) = columns[1] {
        mapping.motor_position = column(spec)?;
    }
    if let Some(spec) = columns[2] {
        mapping.current = Some(column(spec)?);
    }
    let record = measured::parse(&text, &mapping).map_err(|e| parse_err(e.to_string()))?;
    let current = record
        .current_a
        .as_ref()
        .ok_or_else(|| parse_err("no current column: name it with --current".to_owned()))?;
    let fit = fit_rigid_model(&record.t_s, &record.motor_pos_m, current, kf, count, dry)
        .map_err(|e| parse_err(e.to_string()))?;
    let mut lines = vec![
        format!("mass                {:.4} kg", fit.mass_kg),
        format!(
            "viscous friction    {:.4} N·s/m",
            fit.viscous_friction_n_s_per_m
        ),
    ];
    if let Some(fc) = fit.dry_friction_n {
        lines.push(format!("dry friction        {fc:.4} N"));
    }
    lines.push(format!(
        "residual (RMS)      {:.3e} N·s², {:.3e} of kf·∬i over {} samples",
        fit.residual_rms_n_s2, fit.relative_residual, fit.samples_used
    ));
    if let Some(path) = apply {
        let mut scenario = Scenario::load(path)?.get().clone();
        scenario.model.mass_kg = fit.mass_kg;
        scenario.model.viscous_friction_n_s_per_m = fit.viscous_friction_n_s_per_m.max(0.0);
        scenario.check()?;
        scenario.save(path)?;
        lines.push(format!(
            "applied to the controller model of {}",
            path.display()
        ));
    }
    Ok(lines.join("\n").into())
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

/// The jerk designer's tables.
fn jerk_text(sweep: &jerk::JerkSweep, robustness: &[jerk::FrequencyPoint]) -> String {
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

/// The strategies asked for, or all four when none were.
fn or_all(strategies: &[Strategy]) -> Vec<Strategy> {
    if strategies.is_empty() {
        Strategy::ALL.to_vec()
    } else {
        strategies.to_vec()
    }
}

/// A progress bar on standard error with `template` (hidden when standard error is not a
/// terminal, as indicatif does).
fn progress_bar(template: &str) -> ProgressBar {
    ProgressBar::new(0).with_style(
        ProgressStyle::with_template(template).unwrap_or_else(|_| ProgressStyle::default_bar()),
    )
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

/// Runs a command and returns what to print on standard output.
///
/// # Errors
/// Bad input (file, override, value, tuning), as one message.
pub fn run(command: &Command) -> Result<Outcome, ScenarioError> {
    Ok(match command {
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
                serde_json::to_string_pretty(&value)
                    .unwrap_or_default()
                    .into()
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
                text.into()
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
            if *json {
                serde_json::to_string_pretty(&comparison).unwrap_or_default()
            } else if *csv {
                comparison.to_csv()
            } else {
                comparison.to_markdown()
            }
            .into()
        }
        Command::Report {
            scenario,
            out,
            strategies,
        } => {
            let checked = load_with_overrides(&scenario.scenario, &scenario.overrides)?;
            let strategies = or_all(strategies);
            let files = report::write(&checked, &strategies, out)?;
            let names: Vec<String> = files.iter().map(|f| f.display().to_string()).collect();
            format!("wrote {}", names.join(", ")).into()
        }
        Command::Sweep {
            scenario,
            vary,
            out,
            shard,
        } => {
            let base = load_with_overrides(&scenario.scenario, &scenario.overrides)?
                .get()
                .clone();
            let axes: Vec<Axis> = vary.iter().map(|v| v.parse()).collect::<Result<_, _>>()?;
            sweep::validate_axes(&base, &axes)?;
            let shard: Shard = shard
                .as_deref()
                .map(str::parse)
                .transpose()?
                .unwrap_or_default();
            let total = sweep::shard_range(sweep::grid_len(&axes), shard).len();
            let bar = progress_bar("{bar:40} {pos}/{len} points, {elapsed} elapsed, eta {eta}");
            bar.set_length(total as u64);
            let rows = sweep::run(&base, &axes, shard, &|done| bar.set_position(done as u64));
            bar.finish_and_clear();
            let csv = sweep::to_csv(&axes, &rows);
            let failed = rows.iter().filter(|r| r.outcome.is_err()).count();
            match out {
                Some(path) => {
                    write_atomically(path, csv.as_bytes())?;
                    format!(
                        "wrote {} rows to {} ({failed} points refused)",
                        rows.len(),
                        path.display()
                    )
                    .into()
                }
                None => csv.into(),
            }
        }
        Command::Stability {
            scenario,
            strategies,
            bode,
            json,
        } => {
            let checked = load_with_overrides(&scenario.scenario, &scenario.overrides)?;
            let strategies = or_all(strategies);
            let analyses = strategies
                .iter()
                .map(|&s| linear::analyse(&checked, s))
                .collect::<Result<Vec<_>, _>>()?;
            if let Some(path) = bode {
                write_atomically(path, bode_csv(&analyses).as_bytes())?;
            }
            if *json {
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
                serde_json::to_string_pretty(&rows)
                    .unwrap_or_default()
                    .into()
            } else {
                stability_text(&analyses).into()
            }
        }
        Command::Jerk {
            scenario,
            periods,
            steps,
            json,
        } => {
            let checked = load_with_overrides(&scenario.scenario, &scenario.overrides)?;
            let sweep = jerk::sweep(&checked, checked.get().strategy, *periods, *steps)?;
            let robustness = jerk::frequency_robustness(&checked, 30.0, 13);
            if *json {
                serde_json::json!({ "tj_sweep": sweep, "frequency_robustness": robustness })
                    .to_string()
                    .into()
            } else {
                jerk_text(&sweep, &robustness).into()
            }
        }
        Command::Envelope {
            scenario,
            cases,
            seed,
            grid,
        } => {
            let checked = load_with_overrides(&scenario.scenario, &scenario.overrides)?;
            let sampling = grid.map_or(
                Sampling::Random {
                    cases: *cases,
                    seed: *seed,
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
            envelope_text(&e, started.elapsed().as_secs_f64()).into()
        }
        Command::Autotune {
            scenario,
            strategy,
            jerk,
            vibration_bound_m,
            robust_cases,
            out,
        } => {
            let checked = load_with_overrides(&scenario.scenario, &scenario.overrides)?;
            let strategy = strategy.unwrap_or(checked.get().strategy);
            let config = AutoTuneConfig {
                tune_jerk_time: *jerk,
                vibration_bound_m: *vibration_bound_m,
                robust: (*robust_cases > 0).then(|| {
                    (
                        MismatchRanges::default(),
                        Sampling::Random {
                            cases: *robust_cases,
                            seed: 1,
                        },
                    )
                }),
                ..AutoTuneConfig::default()
            };
            let spinner = ProgressBar::new_spinner();
            let started = Instant::now();
            let r = autotune(
                &checked,
                strategy,
                &config,
                &|n| spinner.set_message(format!("{n} simulations")),
                &AtomicBool::new(false),
            )?;
            spinner.finish_and_clear();
            if let Some(path) = out {
                r.tuned.check()?;
                r.tuned.save(path)?;
            }
            autotune_text(&r, started.elapsed().as_secs_f64()).into()
        }
        Command::Check { path, bless } => check(path, *bless)?,
        Command::Export { scenario, format } => {
            let table = DriveTable::new(&load_with_overrides(
                &scenario.scenario,
                &scenario.overrides,
            )?)?;
            match format {
                ExportFormat::Markdown => table.to_markdown(),
                ExportFormat::Csv => table.to_csv(),
                ExportFormat::C => table.to_c_header(),
            }
            .into()
        }
        Command::Identify {
            trace,
            force_constant_n_per_a,
            count_m,
            no_dry_friction,
            time,
            position,
            current,
            apply,
        } => identify(
            trace,
            (*force_constant_n_per_a, *count_m, !*no_dry_friction),
            [time, position, current],
            apply.as_deref(),
        )?,
        Command::Preset { name } => presets::builtin(name)?.get().to_ron().into(),
    })
}
