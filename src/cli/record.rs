//! What a record's header cannot say, on the command line ([`RecordArgs`]: the sample rate, the
//! encoder's scale, the transmission, the motor's constants, the decimal mark), and the one read
//! of a record file that `identify` and `report --identify` share. The reading is the engine's
//! ([`read_record`]); this only turns flags into its set-up.

use std::path::Path;

use clap::Args;

use super::CliError;
use crate::engine::identification::{
    AxisSetup, MeasuredTrace, ReadOptions, Signal, StatedColumn, read_record,
};

/// What the record's header cannot say (every figure optional).
#[derive(Debug, Default, Args)]
pub struct RecordArgs {
    /// The sample rate in Hz of a record whose time column is a sample index (`n`, `sample`,
    /// `index`).
    #[arg(long, value_name = "HZ")]
    pub sample_rate_hz: Option<f64>,
    /// A rotary encoder's counts per motor revolution, for a position in counts.
    #[arg(long, value_name = "COUNTS")]
    pub counts_per_rev: Option<f64>,
    /// The axis's travel per motor revolution in m (ball screw, belt): a rotary record's
    /// position and torque in linear terms.
    #[arg(long, value_name = "M")]
    pub lead_m_per_rev: Option<f64>,
    /// Motor revolutions per revolution of the gear's output (with `--pinion-radius-m` the axis
    /// is linear; alone it is the output shaft).
    #[arg(long, value_name = "RATIO")]
    pub gear_ratio: Option<f64>,
    /// The radius in m of the pinion on the gear's output (or on the motor without
    /// `--gear-ratio`).
    #[arg(long, value_name = "M")]
    pub pinion_radius_m: Option<f64>,
    /// The motor's rated current in A, for a command in % or ‰ of it.
    #[arg(long, value_name = "A")]
    pub rated_current_a: Option<f64>,
    /// The axis's force per volt in N/V (N·m/V on a rotary axis), for a command in V.
    #[arg(long, value_name = "N_PER_V")]
    pub force_per_volt_n_per_v: Option<f64>,
    /// The motor's torque constant in N·m/A, taken to the axis through the transmission
    /// (instead of a force constant).
    #[arg(long, value_name = "NM_PER_A")]
    pub torque_constant_nm_per_a: Option<f64>,
    /// Read the numbers with decimal commas (`0,5`) in a `;`- or tab-separated file (by default
    /// read from the data).
    #[arg(long)]
    pub decimal_comma: bool,
}

impl RecordArgs {
    /// The axis's set-up, with the force constant \[N/A] and a linear encoder's count \[m] given
    /// elsewhere (`identify --force-constant-n-per-a`, `--count-m`, or a scenario).
    #[must_use]
    pub fn axis(&self, force_constant_n_per_a: Option<f64>, count_m: Option<f64>) -> AxisSetup {
        AxisSetup {
            sample_rate_hz: self.sample_rate_hz,
            counts_per_rev: self.counts_per_rev,
            count_m,
            lead_m_per_rev: self.lead_m_per_rev,
            gear_ratio: self.gear_ratio,
            pinion_radius_m: self.pinion_radius_m,
            force_constant_n_per_a,
            torque_constant_nm_per_a: self.torque_constant_nm_per_a,
            force_per_volt_n_per_v: self.force_per_volt_n_per_v,
            rated_current_a: self.rated_current_a,
        }
    }

    /// How the text is read.
    #[must_use]
    pub fn options(&self) -> ReadOptions {
        ReadOptions {
            decimal_comma: self.decimal_comma.then_some(true),
        }
    }
}

/// Reads the `NAME[:UNIT]` given to `--flag` for `signal`.
pub(super) fn stated(signal: Signal, spec: &str) -> Result<(Signal, StatedColumn), CliError> {
    StatedColumn::parse(signal, spec)
        .map(|column| (signal, column))
        .map_err(|reason| CliError::ColumnUnit {
            flag: signal.flag(),
            spec: spec.to_owned(),
            reason,
        })
}

/// The record at `path` in the axis's terms: the `stated` columns, the others guessed, the
/// signals in `needed` required.
pub(super) fn read(
    path: &Path,
    stated: &[(Signal, StatedColumn)],
    needed: &[Signal],
    options: ReadOptions,
    axis: &AxisSetup,
) -> Result<MeasuredTrace, CliError> {
    read_record(path, stated, needed, options, axis).map_err(|reason| CliError::Measured {
        path: path.display().to_string(),
        reason,
    })
}
