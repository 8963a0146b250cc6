//! Why a record cannot be read: the file, its header, a column, a cell. Every reason names the
//! line or the column (and, where the header cannot say, the flag that does). It knows no axis:
//! the conversion to the axis's terms has its own reasons (`axis`).

use thiserror::Error;

use super::units::UnitError;

/// Why a record cannot be read.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum RecordError {
    /// The file cannot be opened or read.
    #[error("{message}")]
    Io {
        /// The system's message.
        message: String,
    },
    /// No header: the file is empty, or no line before the numbers names its columns.
    #[error("{0}")]
    NoHeader(String),
    /// A cell is not a number, a row is short, or time does not increase.
    #[error("line {line}, column `{column}`: {message}")]
    Cell {
        /// 1-based line in the file.
        line: usize,
        /// Column name.
        column: String,
        /// What is wrong.
        message: String,
    },
    /// A named column is not in the header.
    #[error(
        "column `{column}` is not in the header (its columns: {})",
        quoted(columns)
    )]
    MissingColumn {
        /// The name as given.
        column: String,
        /// The header's columns.
        columns: Vec<String>,
    },
    /// A header names a mapped column twice.
    #[error("column `{0}` appears more than once in the header: rename one")]
    DuplicateColumn(String),
    /// No column of the header is a required signal's (or one the command needs).
    #[error(
        "column `{own}` is not in the header, nor another {signal} column among {}: name it with \
         --{flag} NAME[:UNIT]",
        quoted(columns)
    )]
    NoColumn {
        /// The signal, e.g. "motor position".
        signal: &'static str,
        /// The name the workbench's own records give it.
        own: &'static str,
        /// The flag that names it.
        flag: &'static str,
        /// The header's columns.
        columns: Vec<String>,
    },
    /// More than one column could be the signal's.
    #[error(
        "{} columns could be the {signal}: {}; name one with --{flag} NAME[:UNIT]",
        candidates.len(),
        quoted(candidates)
    )]
    Ambiguous {
        /// The signal.
        signal: &'static str,
        /// The flag that names it.
        flag: &'static str,
        /// The columns that match.
        candidates: Vec<String>,
    },
    /// A column's unit (in its name, the units row or as stated) is unknown or of another
    /// quantity.
    #[error("column `{column}`: {reason}")]
    Unit {
        /// The column.
        column: String,
        /// What is wrong with the unit.
        reason: UnitError,
    },
    /// The header's name and the units row give a column two units.
    #[error("column `{column}`: its name says {named}, the units row {row}: correct one")]
    UnitsDisagree {
        /// The column.
        column: String,
        /// The unit in its name.
        named: String,
        /// The unit in the units row.
        row: String,
    },
    /// Decimal commas asked for in a comma-separated file.
    #[error("decimal commas need `;` or tab separators; the file separates its cells with `,`")]
    DecimalCommaWithCommas,
    /// Too few data rows.
    #[error("the record needs at least two data rows (it has {0})")]
    TooFewRows(usize),
}

/// Names in back-quotes, separated by commas.
pub(super) fn quoted(names: &[String]) -> String {
    names
        .iter()
        .map(|n| format!("`{n}`"))
        .collect::<Vec<_>>()
        .join(", ")
}
