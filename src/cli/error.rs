//! Why a command failed: the engine's refusal of a scenario, or an argument of the command line
//! that does not parse. Each failure has its own variant, with the flag and the text given, so
//! that the one line the binary prints says which argument is wrong and what is allowed.

use thiserror::Error;

use crate::engine::error::ScenarioError;
use crate::engine::identification::{
    ExcitationError, FlexibleError, IdentifyError, ReadError, ResponseError, RingingError,
    UnitError,
};
use crate::engine::studies::{ShardError, SweepAxisError};

/// Why a command failed.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum CliError {
    /// The engine refused the scenario, an override, a file or a tuning.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// A `--vary` axis does not parse or names no numeric field.
    #[error("--vary {spec}: {reason}")]
    Vary {
        /// The axis as given.
        spec: String,
        /// What is wrong with it.
        reason: SweepAxisError,
    },
    /// `--shard` is not `I/N` with `0 ≤ I < N`.
    #[error("--shard {spec}: {reason}")]
    Shard {
        /// The shard as given.
        spec: String,
        /// What is wrong with it.
        reason: ShardError,
    },
    /// A column's `NAME:UNIT` names an unknown unit, or one of another quantity.
    #[error("--{flag} {spec}: {reason}")]
    ColumnUnit {
        /// The flag, e.g. `time`.
        flag: &'static str,
        /// The column as given.
        spec: String,
        /// What is wrong with the unit.
        reason: UnitError,
    },
    /// A record cannot be read (header, a column, a cell) or put in the axis's terms.
    #[error("{path}: {reason}")]
    Measured {
        /// The record file.
        path: String,
        /// The reader's message, with line, column or field.
        reason: ReadError,
    },
    /// The trace has no current column to identify from.
    #[error("{path}: no current column: name it with --current")]
    NoCurrent {
        /// The trace file.
        path: String,
    },
    /// The rigid-model fit failed on the trace.
    #[error("{path}: {reason}")]
    Identify {
        /// The trace file.
        path: String,
        /// Why the fit failed.
        reason: IdentifyError,
    },
    /// `identify --apply` refused a rigid fit with warnings (`--accept-warnings` applies it).
    #[error(
        "{path}: the fit has warnings, so it is not applied (--accept-warnings applies it anyway): {warnings}"
    )]
    RigidWarnings {
        /// The trace file.
        path: String,
        /// The warnings, each with its likely cause, separated by `; `.
        warnings: String,
    },
    /// A flexible fit whose Apply needs confirmation, applied without `--accept-warnings`.
    #[error(
        "{path}: the fit is not applied without confirmation (--accept-warnings applies it anyway): {concerns}"
    )]
    FlexibleConcerns {
        /// The record or response file.
        path: String,
        /// What the Apply would do that needs confirmation, separated by `; `.
        concerns: String,
    },
    /// An excitation or experiment field out of its range.
    #[error("excitation: {0}")]
    Excitation(#[from] ExcitationError),
    /// The flexible-model identification refused the record.
    #[error("{path}: {reason}")]
    Flexible {
        /// The record file.
        path: String,
        /// Why, with what to change in the experiment.
        reason: FlexibleError,
    },
    /// No load mode can be read from the ringing.
    #[error("{path}: {reason}")]
    Ringing {
        /// The trace file.
        path: String,
        /// Why, with what to change.
        reason: RingingError,
    },
    /// A frequency-response file that cannot be read or put in the axis's terms.
    #[error("{path}: {reason}")]
    Response {
        /// The file.
        path: String,
        /// Why, naming the line, the column or the flag.
        reason: ResponseError,
    },
    /// A rotary record (no transmission to a linear axis) given to the flexible model, whose
    /// masses, stiffness and damper are a linear axis's.
    #[error(
        "{path}: the record's motor position is rotary and the flexible model is a linear axis's: \
         give the transmission (--lead-m-per-rev, or --gear-ratio with --pinion-radius-m)"
    )]
    RotaryFlexible {
        /// The record file.
        path: String,
    },
    /// A record has no column for a signal the command needs.
    #[error("{path}: no {signal} column: name it with --{flag}")]
    NoColumn {
        /// The record file.
        path: String,
        /// The signal.
        signal: &'static str,
        /// The flag that names it.
        flag: &'static str,
    },
}
