//! The arguments of `identify` ([`IdentifyArgs`]): the record or the measured response, its
//! columns and units, the rigid and flexible fits' options, and what to write. Only the clap
//! types and their parsers; the command is `identify`'s.

use std::path::{Path, PathBuf};

use clap::Args;

use super::RecordArgs;
use super::parse_band;
use crate::engine::identification::{ResponseColumn, ResponseUnit, RigidMethod};

/// A rigid fit's method by its command-line key.
fn parse_rigid_method(text: &str) -> Result<RigidMethod, String> {
    RigidMethod::ALL
        .into_iter()
        .find(|m| m.key() == text)
        .ok_or_else(|| {
            let keys: Vec<&str> = RigidMethod::ALL.into_iter().map(RigidMethod::key).collect();
            format!("`{text}` is none of {}", keys.join(", "))
        })
}

/// The arguments of `identify`.
#[derive(Debug, Args)]
#[command(group = clap::ArgGroup::new("flexible_fit").args(["flexible", "frf"]))]
pub struct IdentifyArgs {
    /// A CSV file with a header: time, motor position and current (a scope export, or
    /// `simulate --csv`); none with `--frf`.
    #[arg(required_unless_present = "frf")]
    pub trace: Option<PathBuf>,
    /// The motor's force constant [N/A] (default 20, or with `--flexible --apply` the
    /// scenario's).
    #[arg(long)]
    pub force_constant_n_per_a: Option<f64>,
    /// What the record's header cannot say: sample rate, encoder scale, transmission, the
    /// motor's constants, the decimal mark.
    #[command(flatten)]
    pub record: RecordArgs,
    /// With `--flexible`: the drive's current limit in A, to find clipped samples (default: the
    /// `--apply` scenario's, else unchecked).
    #[arg(long, requires = "flexible")]
    pub current_limit_a: Option<f64>,
    /// With `--flexible`: the current loop's bandwidth in Hz (default: the `--apply` scenario's,
    /// else an ideal current loop).
    #[arg(long, requires = "flexible_fit")]
    pub current_loop_bandwidth_hz: Option<f64>,
    /// A linear encoder's count in m (0 for exact positions): the scale of a position in
    /// counts, and the direction's dead band.
    #[arg(long, default_value_t = 0.0)]
    pub count_m: f64,
    /// Do not fit dry friction.
    #[arg(long)]
    pub no_dry_friction: bool,
    /// Do not fit the constant force f0 (a record that holds one then warns).
    #[arg(long, conflicts_with = "flexible")]
    pub no_constant_force: bool,
    /// The rigid fit's method: auto (chosen from the record), integrated (double integration
    /// of a move from rest) or inverse-dynamics (filtered derivatives, any record).
    #[arg(long, value_parser = parse_rigid_method, default_value = "auto", value_name = "METHOD", conflicts_with = "flexible")]
    pub method: RigidMethod,
    /// The inverse-dynamics method's low-pass cut-off in Hz (default: chosen from the record).
    #[arg(long, value_name = "HZ", conflicts_with = "flexible")]
    pub cutoff_hz: Option<f64>,
    /// Apply a fit that needs confirmation: a rigid fit with warnings; a flexible fit that did
    /// not converge, misfits, leaves parameters undetermined or would remove masses from the
    /// plant (without it `--apply` refuses one).
    #[arg(long, requires = "apply")]
    pub accept_warnings: bool,
    /// Time column as `NAME[:UNIT]` (UNIT: s, ms, us, or sample for an index); guessed from
    /// the header by default.
    #[arg(long)]
    pub time: Option<String>,
    /// Motor position column as `NAME[:UNIT]` (m, mm, um, nm, rad, mrad, deg, rev, counts).
    #[arg(long)]
    pub position: Option<String>,
    /// The drive's command column as `NAME[:UNIT]` (A, mA, V, %, ‰ of the rated current).
    #[arg(long)]
    pub current: Option<String>,
    /// Write the fitted mass and viscous friction into this scenario file's controller model;
    /// with `--flexible`, the fitted m1, m2, k, ζ and fv into its plant. The drive's force
    /// constant, current limit and current loop are then read from it.
    #[arg(long)]
    pub apply: Option<PathBuf>,
    /// Remove the written scenario's expected metrics when it no longer meets them, instead of
    /// re-blessing them from it.
    #[arg(long)]
    pub drop_expected: bool,

    /// Fit the flexible two-mass model to a frequency-response experiment (time, excitation,
    /// current, motor position, optionally load position or acceleration), as `excite
    /// --simulate` writes it.
    #[arg(long)]
    pub flexible: bool,
    /// Load position column as `NAME[:UNIT]` (m, mm, um, or rad on a rotary axis); guessed
    /// from the header by default.
    #[arg(long)]
    pub load: Option<String>,
    /// Load acceleration column as `NAME[:UNIT]` (m/s2, mm/s2, g, or rad/s2); guessed by
    /// default.
    #[arg(long)]
    pub load_acceleration: Option<String>,
    /// Fit the load mode (frequency, damping) to the ringing of the load signal from this time
    /// in s to the record's end: the load acceleration when recorded, else the deflection
    /// load − motor position.
    #[arg(long, value_name = "T_S", conflicts_with = "flexible")]
    pub ringing_from_s: Option<f64>,
    /// With `--flexible`: the estimate's reference column as `NAME[:UNIT]`: an excitation added
    /// to the current (A, mA, V, %, ‰), or the position set-point a closed loop follows (a
    /// length, an angle or counts; its unit cancels).
    #[arg(long, requires = "flexible")]
    pub excitation: Option<String>,
    /// With `--flexible`: fit over the band LOW..HIGH in Hz instead of the one the excitation
    /// put its power in (either is cut to what the record resolves).
    #[arg(long, requires = "flexible_fit", value_parser = parse_band, value_name = "LOW..HIGH")]
    pub band: Option<(f64, f64)>,
    /// With `--flexible`: the model's number of modes, 1 (the two-mass model) to 4, instead of
    /// the one the measured response asks for (its resonances and anti-resonances, kept when it
    /// lowers the information criterion).
    #[arg(long, requires = "flexible_fit", value_name = "N")]
    pub modes: Option<usize>,
    /// With `--flexible`: the mass the load column measures, 2 to the model's last (numbered from
    /// the motor, 1), instead of the last (a load sensor on a middle mass of a chain).
    #[arg(long, requires = "flexible", value_name = "N")]
    pub load_mass: Option<usize>,
    /// With `--flexible --json`: also the stages behind the model (the two-mass fit, and the
    /// chain fitted beside it).
    #[arg(long, requires_all = ["flexible_fit", "json"])]
    pub stages: bool,
    /// With `--flexible`: write the measured responses, their coherence and the fitted model
    /// per frequency line to this CSV file.
    #[arg(long, requires = "flexible_fit")]
    pub bode: Option<PathBuf>,
    /// With `--flexible --apply`: also place notches on the scenario's tuned strategy from the
    /// measured motor response (6 dB at every resonance above twice its loop's crossover) and
    /// write them with the plant.
    #[arg(long, requires_all = ["flexible_fit", "apply"])]
    pub place_notches: bool,
    /// Fit the flexible model to a measured frequency response in this CSV file instead of a
    /// record: a line per frequency (Hz, kHz or rad/s) with real and imaginary parts, or
    /// magnitude (dB or absolute) and phase (deg or rad), and optionally the coherence.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["trace", "ringing_from_s", "no_constant_force", "cutoff_hz", "time", "position", "current", "load", "load_acceleration", "excitation", "current_limit_a"])]
    pub frf: Option<PathBuf>,
    /// With `--frf`: the response's unit, over the header's (m, mm, um, rad, deg, …, then /s
    /// for a speed or /s2 for an acceleration, per A, mA, V, % or ‰: `mm/A`, `m/s/A`, `rad/A`).
    #[arg(long, requires = "frf", value_parser = parse_frf_unit, value_name = "UNIT")]
    pub frf_unit: Option<ResponseUnit>,
    /// With `--frf`: a column named instead of guessed, as `ROLE=NAME` (ROLE: frequency, real,
    /// imaginary, magnitude, phase, coherence); repeatable.
    #[arg(long, requires = "frf", value_parser = parse_frf_column, value_name = "ROLE=NAME")]
    pub frf_column: Vec<(ResponseColumn, String)>,
    /// Print the fit as JSON.
    #[arg(long, conflicts_with = "ringing_from_s")]
    pub json: bool,
}

impl IdentifyArgs {
    /// The record's path (empty with `--frf`, which reads no record).
    #[must_use]
    pub fn record_path(&self) -> &Path {
        self.trace.as_deref().unwrap_or_else(|| Path::new(""))
    }
}

/// Reads `--frf-unit UNIT`.
fn parse_frf_unit(text: &str) -> Result<ResponseUnit, String> {
    ResponseUnit::parse(text)
}

/// Reads `--frf-column ROLE=NAME`.
fn parse_frf_column(text: &str) -> Result<(ResponseColumn, String), String> {
    let roles = || {
        ResponseColumn::ALL
            .iter()
            .map(|r| r.key())
            .collect::<Vec<_>>()
            .join(", ")
    };
    let (role, name) = text
        .split_once('=')
        .ok_or_else(|| format!("`{text}` is not ROLE=NAME (ROLE: {})", roles()))?;
    let role = ResponseColumn::from_key(role)
        .ok_or_else(|| format!("`{role}` is no role (allowed: {})", roles()))?;
    Ok((role, name.to_owned()))
}
