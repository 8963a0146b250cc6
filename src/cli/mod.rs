//! The command line: clap commands over the engine, sharing the binary with the GUI.
//!
//! Every command that takes a scenario loads it (a built-in preset name or a RON file) through
//! the same [`ScenarioArgs`], applies its `--set` overrides, calls the engine and prints. This
//! file holds the clap types (`identify`'s in `identify_args`) and [`run`], which hands each
//! command to its handler; the handlers live in one file per concern and only pick engine
//! functions and format their results. A result that meets what was asked ends with exit code 0,
//! one that does not (a search with nothing within the constraints, a check whose metric moved)
//! with 1 ([`Outcome`]), bad input with 2 and one line naming what is wrong ([`CliError`]). It is
//! not the engine: nothing here computes a number.

mod check;
mod compare;
mod error;
mod excite;
mod export;
mod help;
mod identify;
mod identify_args;
mod map;
mod record;
mod scenario;
mod schema;
mod shapers;
mod simulate;
mod stability;
mod studies;
mod sweep;

use std::path::PathBuf;

use clap::builder::PossibleValue;
use clap::{Args, Parser, Subcommand};

use crate::engine::control::law::Precision;
use crate::engine::control::strategy::Strategy;
use crate::engine::export::drive_terms::ExportFormat;
use crate::engine::identification::ExcitationKind;
use crate::engine::scenario::presets;
use crate::engine::studies::{Objective, StaleExpectations, Suppressor};

pub use error::CliError;
pub use identify_args::IdentifyArgs;
pub use record::RecordArgs;
use scenario::parse_strategy;
pub use scenario::{ScenarioArgs, load_with_overrides};
pub use simulate::{figures_text, metrics_text};

/// PFC Workbench: tune and compare PFC strategies on a flexible axis.
#[derive(Debug, Parser)]
#[command(name = "pfc-workbench", version, about)]
pub struct Cli {
    /// What to do; without a command the workbench window opens.
    #[command(subcommand)]
    pub command: Option<Command>,
}

/// The commands.
#[derive(Debug, Subcommand)]
#[expect(
    clippy::large_enum_variant,
    reason = "parsed once per process: a boxed variant would save nothing worth the indirection"
)]
pub enum Command {
    /// Simulate one scenario and print its metrics.
    Simulate(SimulateArgs),
    /// Run the paper's comparison (Tables 1 and 2) on a scenario (default: cascaded_pfc).
    #[command(mut_arg("scenario", |a| a.required(false).default_value(presets::DEFAULT_PRESET)))]
    Compare(CompareArgs),
    /// Write a report without a window: figures (SVG, PNG), scorecard and tables (Markdown,
    /// CSV) and the scenario used.
    Report(ReportArgs),
    /// Run a grid of scenarios in parallel and write one CSV row of metrics per grid point.
    Sweep(SweepArgs),
    /// The jerk-time designer: load ringing and cycle time against Tj, and robustness to the mode frequency.
    Jerk(JerkArgs),
    /// The vibration-suppression designer: the jerk time and each input shaper (ZV, MZV, ZVD,
    /// EI, 2-hump EI) side by side, their price in time and their robustness to the mode frequency.
    Shapers(ShapersArgs),
    /// Move maps: every strategy and profile over a grid of strokes (logarithmic) × payloads on
    /// the load, one CSV row of scores per cell.
    Map(MapArgs),
    /// Robustness envelope: the scenario's strategy on plant mismatches around the nominal plant.
    Envelope(EnvelopeArgs),
    /// Auto-tune a strategy for the shortest cycle within the overshoot spec and a load-ringing
    /// bound; exit code 1 when no result meets them.
    Autotune(AutotuneArgs),
    /// Stability and frequency view: each strategy as a linear loop against the flexible plant
    /// (gain and phase margins, sensitivity peak, closed-loop poles).
    Stability(StabilityArgs),
    /// Re-simulate scenario files that carry expected metrics; exit code 1 when one moved.
    Check(CheckArgs),
    /// Print every strategy's tuning in drive terms (gains per sample, model matrices).
    Export(ExportArgs),
    /// Write the tuned strategy's control law as a C99 module (header and source), the very
    /// equations the simulation steps, for the drive's control period.
    Codegen(CodegenArgs),
    /// Write an excitation for the drive's current reference (a frequency-response experiment),
    /// or with `--simulate` the experiment run on the scenario's plant, as a record to identify.
    Excite(ExciteArgs),
    /// Fit the rigid model (mass, viscous and dry friction) to a recorded move that starts at
    /// rest, or with `--flexible` the two-mass model to a frequency-response experiment.
    Identify(IdentifyArgs),
    /// Print a built-in preset as RON, to start a scenario file from.
    Preset(PresetArgs),
    /// Print every scenario field: path, unit, default, allowed range, what it is.
    Schema(SchemaArgs),
}

/// The arguments of `simulate`.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    #[command(flatten)]
    /// Scenario and overrides.
    pub scenario: ScenarioArgs,
    /// Write the traces as CSV to this file.
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Print the metrics as JSON.
    #[arg(long)]
    pub json: bool,
    /// Run N times and report the mean wall time per run.
    #[arg(long, value_name = "N", default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..))]
    pub repeat: u32,
}

/// The arguments of `compare`; its scenario is optional (default `cascaded_pfc`).
#[derive(Debug, Args)]
pub struct CompareArgs {
    #[command(flatten)]
    /// Scenario and overrides.
    pub scenario: ScenarioArgs,
    /// Print the paper's Tables 1-2 cell by cell beside ours, with the difference in points.
    #[arg(long)]
    pub paper: bool,
    #[command(flatten)]
    /// The output format.
    pub format: TableFormatArgs,
}

/// How `compare` prints the paper's tables.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum TableFormat {
    /// Markdown tables.
    #[default]
    Markdown,
    /// CSV, one row per run.
    Csv,
    /// JSON.
    Json,
}

/// The output format: `--format`, or one of its shorthands `--markdown`, `--csv`, `--json`
/// (at most one of the four).
#[derive(Debug, Args)]
#[group(multiple = false)]
pub struct TableFormatArgs {
    /// Output format.
    #[arg(long, value_enum, default_value_t = TableFormat::Markdown)]
    pub format: TableFormat,
    /// Print Markdown tables, as `--format markdown` (the default).
    #[arg(long)]
    pub markdown: bool,
    /// Print CSV, as `--format csv`.
    #[arg(long)]
    pub csv: bool,
    /// Print JSON, as `--format json`.
    #[arg(long)]
    pub json: bool,
}

impl TableFormatArgs {
    /// The one format these arguments ask for.
    #[must_use]
    pub fn choice(&self) -> TableFormat {
        if self.csv {
            TableFormat::Csv
        } else if self.json {
            TableFormat::Json
        } else if self.markdown {
            TableFormat::Markdown
        } else {
            self.format
        }
    }
}

/// The arguments of `report`.
#[derive(Debug, Args)]
pub struct ReportArgs {
    #[command(flatten)]
    /// Scenario and overrides.
    pub scenario: ScenarioArgs,
    /// The folder to write into (created if needed).
    #[arg(long)]
    pub out: PathBuf,
    /// Remove the written scenario's expected metrics when it no longer meets them, instead of
    /// re-blessing them from it.
    #[arg(long)]
    pub drop_expected: bool,
    /// Strategies to show, comma separated (default: every strategy); `--help` lists the keys.
    #[arg(
        long,
        value_delimiter = ',',
        value_parser = parse_strategy,
        help = help::strategies("Strategies to show, comma separated", "default: every strategy")
    )]
    pub strategies: Vec<Strategy>,
    /// A frequency-response record (as `excite --simulate` writes it; columns guessed from its
    /// header) whose flexible-model identification the report includes, with the scenario's
    /// drive figures.
    #[arg(long, value_name = "RECORD.csv")]
    pub identify: Option<PathBuf>,
    /// What the `--identify` record's header cannot say.
    #[command(flatten)]
    pub record: RecordArgs,
    /// Add the move map's pages: heat maps of the ready time per strategy on bang-bang jerk and
    /// cascaded PFC − industrial, where each strategy wins, every cell as CSV.
    #[arg(long)]
    pub map: bool,
}

/// The arguments of `sweep`.
#[derive(Debug, Args)]
pub struct SweepArgs {
    #[command(flatten)]
    /// Scenario and overrides.
    pub scenario: ScenarioArgs,
    /// A swept field as PATH=START..END:STEPS (repeatable; the grid is their product).
    #[arg(long = "vary", value_name = "PATH=START..END:STEPS", required = true)]
    pub vary: Vec<String>,
    /// Write the CSV to this file instead of standard output.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Run only shard I of N (0-based), e.g. 2/8, for a batch scheduler.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
}

/// The arguments of `jerk`.
#[derive(Debug, Args)]
pub struct JerkArgs {
    #[command(flatten)]
    /// Scenario and overrides.
    pub scenario: ScenarioArgs,
    /// Sweep Tj up to this many load-mode periods (default: the engine's, 3).
    #[arg(long)]
    pub periods: Option<f64>,
    /// Points of the Tj sweep (default: the engine's, 31).
    #[arg(long)]
    pub steps: Option<usize>,
    /// Print JSON instead of tables.
    #[arg(long)]
    pub json: bool,
}

/// The arguments of `shapers`.
#[derive(Debug, Args)]
pub struct ShapersArgs {
    #[command(flatten)]
    /// Scenario and overrides.
    pub scenario: ScenarioArgs,
    /// The strategy in the loop (default: the scenario's); `--help` lists the keys.
    #[arg(long, value_parser = parse_strategy, help = help::strategy("The strategy in the loop", "default: the scenario's"))]
    pub strategy: Option<Strategy>,
    /// The mode-frequency error runs from −this to +this, in %, 1 to 90 (default: the engine's,
    /// 50).
    #[arg(long, value_name = "PCT", value_parser = parse_error_pct)]
    pub max_error_pct: Option<f64>,
    /// Write the curves (relative vibration, ideal residual, the strategy's runs) as CSV.
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
    /// Print JSON instead of the table.
    #[arg(long)]
    pub json: bool,
}

/// The arguments of `map`.
#[derive(Debug, Args)]
pub struct MapArgs {
    #[command(flatten)]
    /// Scenario and overrides.
    pub scenario: ScenarioArgs,
    /// Strokes MIN..MAX:N in m, spaced logarithmically (default 1 mm to the scenario's stroke, 40).
    #[arg(long, value_parser = map::parse_range)]
    pub strokes: Option<(f64, f64, usize)>,
    /// Payloads on the load MIN..MAX:N in kg, spaced linearly (default 0 to m2, 20).
    #[arg(long, value_parser = map::parse_range)]
    pub payloads: Option<(f64, f64, usize)>,
    /// The strategies, comma-separated (default: every strategy); `--help` lists the keys.
    #[arg(
        long,
        value_delimiter = ',',
        value_parser = parse_strategy,
        help = help::strategies("The strategies, comma-separated", "default: every strategy")
    )]
    pub strategies: Vec<Strategy>,
    /// The profiles, comma-separated, by their suppressors' keys (default: none,jerk; `--help`
    /// lists them).
    #[arg(long, value_delimiter = ',', value_parser = parse_suppressor, help = help::profiles())]
    pub profiles: Vec<Suppressor>,
    /// Run each cell on its nominal plant alone (default: the worst case over the scenario's
    /// uncertainty set around each cell).
    #[arg(long)]
    pub nominal: bool,
    /// Write the CSV to this file instead of standard output.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// A band `LOW..HIGH` in Hz, `0 < LOW < HIGH`.
fn parse_band(text: &str) -> Result<(f64, f64), String> {
    let bad = || format!("`{text}` is not a band LOW..HIGH in Hz (for example 2..150)");
    let (low, high) = text.split_once("..").ok_or_else(bad)?;
    let number = |t: &str| t.trim().parse::<f64>().map_err(|_| bad());
    let (low, high) = (number(low)?, number(high)?);
    if low > 0.0 && high > low && high.is_finite() {
        Ok((low, high))
    } else {
        Err(format!("`{text}`: the band needs 0 < LOW < HIGH"))
    }
}

/// A suppressor by its command-line name.
fn parse_suppressor(text: &str) -> Result<Suppressor, String> {
    Suppressor::all()
        .into_iter()
        .find(|s| s.key() == text)
        .ok_or_else(|| {
            let keys: Vec<&str> = Suppressor::all().into_iter().map(Suppressor::key).collect();
            format!("`{text}` is none of {}", keys.join(", "))
        })
}

/// A mode-frequency error range in %, 1 to 90.
fn parse_error_pct(text: &str) -> Result<f64, String> {
    let value: f64 = text
        .parse()
        .map_err(|_| format!("`{text}` is not a number"))?;
    if (1.0..=90.0).contains(&value) {
        Ok(value)
    } else {
        Err(format!("{value} is outside 1 to 90 %"))
    }
}

/// The arguments of `envelope`.
#[derive(Debug, Args)]
pub struct EnvelopeArgs {
    #[command(flatten)]
    /// Scenario and overrides.
    pub scenario: ScenarioArgs,
    /// Number of random cases (seeded).
    #[arg(long, default_value_t = 200)]
    pub cases: usize,
    /// Seed of the random sampling.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Use a grid of this many values per mismatch instead (N⁵ cases).
    #[arg(long)]
    pub grid: Option<usize>,
}

/// The arguments of `autotune`.
#[derive(Debug, Args)]
pub struct AutotuneArgs {
    #[command(flatten)]
    /// Scenario and overrides.
    pub scenario: ScenarioArgs,
    /// The strategy to tune (default: the scenario's); `--help` lists the keys.
    #[arg(long, value_parser = parse_strategy, help = help::strategy("The strategy to tune", "default: the scenario's"))]
    pub strategy: Option<Strategy>,
    /// Also tune the jerk time.
    #[arg(long)]
    pub jerk: bool,
    /// Largest load ringing allowed in m (default: the scenario's `spec.ringing_bound_m`; the
    /// former `--vibration-bound-m` is accepted too).
    #[arg(long, alias = "vibration-bound-m")]
    pub ringing_bound_m: Option<f64>,
    /// Search on the nominal plant alone (default: the worst case over the scenario's
    /// uncertainty set, every case meeting the spec).
    #[arg(long)]
    pub nominal: bool,
    /// What the search minimises: ready-time (the end effector in position, default) or
    /// cycle-time (the paper's, the motor alone).
    #[arg(long, value_enum, default_value_t = Objective::ReadyTime)]
    pub objective: Objective,
    /// Write the tuned scenario to this file (with `--move` and several strategies: the fastest).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Remove the written scenario's expected metrics when it no longer meets them, instead of
    /// re-blessing them from it.
    #[arg(long)]
    pub drop_expected: bool,
    /// Write the `--out` scenario even when no tuning meets the constraints, named so
    /// ("(auto-tuned, outside the constraints)"); the exit code is 1 all the same.
    #[arg(long, requires = "out")]
    pub write_anyway: bool,

    /// Search the move too (co-design): its speed and acceleration limits and the jerk time or
    /// a shaper's frequency, with the tuning, for the shortest end-effector ready time within the
    /// current limit. Without `--strategy`, every strategy: the "fastest move" table.
    #[arg(long = "move")]
    pub search_move: bool,
    /// Print the result as JSON: per strategy, the tuned quantities before and after and the
    /// scores of the start and the result, on the nominal plant and in the worst case, and the
    /// path of the scenario written.
    #[arg(long)]
    pub json: bool,
    /// With `--move`: the highest speed limit [m/s].
    #[arg(long, default_value_t = 2.0)]
    pub max_velocity_m_per_s: f64,
    /// With `--move`: the highest acceleration limit [m/s²] (default: what the current limit
    /// allows the whole mass, kf·Imax/(m1 + m2)).
    #[arg(long)]
    pub max_acceleration_m_per_s2: Option<f64>,
    /// With `--move`: the time the current may spend at its limit in s.
    #[arg(long, default_value_t = 0.0)]
    pub max_time_at_current_limit_s: f64,
    /// With `--move`: the largest RMS current over the run in A (motor heating).
    #[arg(long)]
    pub rms_current_bound_a: Option<f64>,
    /// With `--move`: the largest peak current in A, below the drive's limit for headroom
    /// (default: what the scenario's `spec.peak_current_headroom` leaves, when it is on).
    #[arg(long)]
    pub peak_current_bound_a: Option<f64>,
    /// With `--move`: the suppressors to try, comma-separated, by their keys (default: all;
    /// `--help` lists them).
    #[arg(long, value_delimiter = ',', value_parser = parse_suppressor, help = help::suppressors())]
    pub suppressors: Vec<Suppressor>,
    /// Searches restarted from the best point after the first.
    #[arg(long, default_value_t = 2)]
    pub restarts: usize,
}

/// The arguments of `stability`.
#[derive(Debug, Args)]
pub struct StabilityArgs {
    #[command(flatten)]
    /// Scenario and overrides.
    pub scenario: ScenarioArgs,
    /// Strategies to analyse, comma separated (default: every strategy); `--help` lists the keys.
    #[arg(
        long,
        value_delimiter = ',',
        value_parser = parse_strategy,
        help = help::strategies("Strategies to analyse, comma separated", "default: every strategy")
    )]
    pub strategies: Vec<Strategy>,
    /// Write the open-loop and sensitivity Bode data as CSV to this file.
    #[arg(long)]
    pub bode: Option<PathBuf>,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Place notches on each strategy's current set-point: every resonance above twice its loop's
    /// crossover kept at least `--target-db` below |L| = 1 on every plant of the uncertainty set.
    #[arg(long)]
    pub place_notches: bool,
    /// The margin the placed notches give every mode, in dB.
    #[arg(long, default_value_t = crate::engine::linear::DEFAULT_TARGET_DB, requires = "place_notches")]
    pub target_db: f64,
    /// Write the scenario with the placed notches to this file.
    #[arg(long, requires = "place_notches")]
    pub out: Option<PathBuf>,
    /// Remove the written scenario's expected metrics when it no longer meets them, instead of
    /// re-blessing them from it.
    #[arg(long, requires = "out")]
    pub drop_expected: bool,
}

/// The arguments of `check`.
#[derive(Debug, Args)]
pub struct CheckArgs {
    /// A scenario file, or a folder whose `.ron` files are all checked.
    pub path: PathBuf,
    /// Rewrite each file's expected values from this run (tolerances kept).
    #[arg(long)]
    pub bless: bool,
}

/// The arguments of `codegen`.
#[derive(Debug, Args)]
pub struct CodegenArgs {
    #[command(flatten)]
    /// Scenario and overrides.
    pub scenario: ScenarioArgs,
    /// The strategy (default: the scenario's); `--help` lists the keys.
    #[arg(long, value_parser = parse_strategy, help = help::strategy("The strategy", "default: the scenario's"))]
    pub strategy: Option<Strategy>,
    /// The folder to write `pfcwb_<strategy>.h` and `.c` into (created if needed).
    #[arg(long)]
    pub out: PathBuf,
    /// The module's arithmetic (single: `pfcwb_<strategy>_f32`).
    #[arg(long, value_enum, default_value_t = Precision::Double)]
    pub precision: Precision,
    /// Leave out the planner (`<name>_references`): the drive computes the reference signals.
    #[arg(long)]
    pub no_planner: bool,
    /// Also write `<name>_bench.c`, a program that times `step` on the machine it is built for.
    #[arg(long)]
    pub benchmark: bool,
}

impl clap::ValueEnum for Objective {
    fn value_variants<'a>() -> &'a [Self] {
        &Self::ALL
    }

    fn to_possible_value(&self) -> Option<PossibleValue> {
        Some(PossibleValue::new(self.key()).help(self.label()))
    }
}

impl clap::ValueEnum for Precision {
    fn value_variants<'a>() -> &'a [Self] {
        &Self::ALL
    }

    fn to_possible_value(&self) -> Option<PossibleValue> {
        Some(PossibleValue::new(self.key()).help(self.description()))
    }
}

/// The arguments of `export`.
#[derive(Debug, Args)]
pub struct ExportArgs {
    #[command(flatten)]
    /// Scenario and overrides.
    pub scenario: ScenarioArgs,
    /// Output format.
    #[arg(long, value_enum, default_value_t = ExportFormat::Markdown)]
    pub format: ExportFormat,
}

/// The engine's export formats, offered by their keys and descriptions.
impl clap::ValueEnum for ExportFormat {
    fn value_variants<'a>() -> &'a [Self] {
        &Self::ALL
    }

    fn to_possible_value(&self) -> Option<PossibleValue> {
        Some(PossibleValue::new(self.key()).help(self.description()))
    }
}

/// The arguments of `excite`. Every excitation field defaults to what suits the scenario's
/// plant: a chirp over 0.2× to 5× its resonance, 10 s, at a fifth of the current limit.
#[derive(Debug, Args)]
pub struct ExciteArgs {
    #[command(flatten)]
    /// Scenario and overrides.
    pub scenario: ScenarioArgs,
    /// The CSV file to write.
    #[arg(long)]
    pub out: PathBuf,
    /// The excitation's shape.
    #[arg(long, default_value = "chirp")]
    pub kind: ExcitationKind,
    /// Lowest frequency excited in Hz.
    #[arg(long)]
    pub f_min_hz: Option<f64>,
    /// Highest frequency excited in Hz.
    #[arg(long)]
    pub f_max_hz: Option<f64>,
    /// Length of the record in s.
    #[arg(long)]
    pub duration_s: Option<f64>,
    /// Peak amplitude in A.
    #[arg(long, conflicts_with = "amplitude_share")]
    pub amplitude_a: Option<f64>,
    /// Peak amplitude as a share of the current limit [-].
    #[arg(long)]
    pub amplitude_share: Option<f64>,
    /// Speed of the stabilising loop's ramp [m/s], so that the axis never reverses.
    #[arg(long)]
    pub speed_offset_m_per_s: Option<f64>,
    /// Seed of the PRBS and of the simulated noise.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Run the experiment on the scenario's plant (encoder, dry friction, current limit) under
    /// a low-gain stabilising loop and write its record, not the excitation alone.
    #[arg(long)]
    pub simulate: bool,
    /// With `--simulate`: RMS of white noise on the applied current in A.
    #[arg(long, default_value_t = 0.0, requires = "simulate")]
    pub noise_a_rms: f64,
    /// With `--simulate`: bandwidth of the stabilising PD loop in Hz (default: a tenth of the
    /// lowest frequency).
    #[arg(long, requires = "simulate")]
    pub loop_bandwidth_hz: Option<f64>,
}

/// The excitation shapes, offered by their keys.
impl clap::ValueEnum for ExcitationKind {
    fn value_variants<'a>() -> &'a [Self] {
        &Self::ALL
    }

    fn to_possible_value(&self) -> Option<PossibleValue> {
        Some(PossibleValue::new(self.key()))
    }
}

/// The arguments of `schema`.
#[derive(Debug, Args)]
pub struct SchemaArgs {
    /// Output format: the Markdown table of the manual's scenario-format chapter, or JSON.
    #[arg(long, value_enum, default_value_t = SchemaFormat::Markdown)]
    pub format: SchemaFormat,
}

/// Formats of `schema`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum SchemaFormat {
    /// A Markdown table (the one in docs/scenario-format.md).
    Markdown,
    /// A JSON list of fields.
    Json,
}

/// The arguments of `preset`.
#[derive(Debug, Args)]
pub struct PresetArgs {
    /// A built-in preset (`--help` lists them).
    #[arg(help = help::preset())]
    pub name: String,
}

/// What becomes of a written scenario's expected metrics that it no longer meets: re-blessed
/// from it, or dropped with `--drop-expected`.
fn stale_expectations(drop_expected: bool) -> StaleExpectations {
    if drop_expected {
        StaleExpectations::Drop
    } else {
        StaleExpectations::Rebless
    }
}

/// What a command printed and how the process should exit.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Outcome {
    /// Standard output.
    pub text: String,
    /// [`EXIT_MET`] when the result meets what was asked, [`EXIT_NOT_MET`] when the command ran
    /// but its result does not (a search that found nothing within the constraints, a check whose
    /// metric moved). Bad input is an error ([`CliError`], [`EXIT_BAD_INPUT`]), not an outcome.
    pub exit_code: u8,
}

/// The exit code of a command whose result meets what was asked.
pub const EXIT_MET: u8 = 0;
/// The exit code of a command that ran but whose result does not meet what was asked: a search
/// with nothing within the constraints (nothing written without `--write-anyway`), a `check`
/// whose metric left its band.
pub const EXIT_NOT_MET: u8 = 1;
/// The exit code of bad input ([`CliError`]): a file, a value, a flag, a record or a move the
/// command cannot take, named on one line of standard error.
pub const EXIT_BAD_INPUT: u8 = 2;

impl Outcome {
    /// `text` with [`EXIT_MET`] when `met`, [`EXIT_NOT_MET`] otherwise.
    #[must_use]
    pub fn met(text: String, met: bool) -> Self {
        Self {
            text,
            exit_code: if met { EXIT_MET } else { EXIT_NOT_MET },
        }
    }
}

impl From<String> for Outcome {
    fn from(text: String) -> Self {
        Self::met(text, true)
    }
}

/// Runs a command and returns what to print on standard output.
///
/// # Errors
/// Bad input (file, override, value, tuning, argument), as one message.
pub fn run(command: &Command) -> Result<Outcome, CliError> {
    match command {
        Command::Simulate(args) => simulate::run(args),
        Command::Compare(args) => compare::run(args),
        Command::Report(args) => export::report(args),
        Command::Sweep(args) => sweep::run(args),
        Command::Jerk(args) => studies::jerk(args),
        Command::Shapers(args) => shapers::run(args),
        Command::Map(args) => map::run(args),
        Command::Envelope(args) => studies::envelope(args),
        Command::Autotune(args) => studies::autotune(args),
        Command::Stability(args) => stability::run(args),
        Command::Check(args) => check::run(args),
        Command::Export(args) => export::export(args),
        Command::Codegen(args) => export::codegen(args),
        Command::Excite(args) => excite::run(args),
        Command::Identify(args) => identify::run(args),
        Command::Preset(args) => export::preset(args),
        Command::Schema(args) => schema::run(args),
    }
}
