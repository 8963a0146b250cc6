//! The one reader of records from real axes: a drive scope's or a data logger's export, or the
//! workbench's own (`simulate --csv`, `excite --simulate`), read in its dialect, its columns
//! guessed from the header or named, its units read, and turned into the axis's terms for the
//! fits. Every front end that reads a record calls it.
//!
//! Its files, from the floor up; a file uses only the ones before it here:
//!
//! - `units`: the units a column may be in ([`Unit`]), each with its [`Quantity`] and its
//!   factor to SI.
//! - `error`: why a record cannot be read ([`RecordError`]).
//! - `signal`: the signals a record holds ([`Signal`]) and a mapping of columns to them
//!   ([`ColumnMapping`]).
//! - `dialect`: the text's dialect ([`Dialect`]): byte-order mark, separator, decimal comma,
//!   metadata lines, units row.
//! - `header`: the header read as signals ([`Header`]): the usual names, the units in them, the
//!   guess or its refusal.
//! - `rows`: the file opened ([`RecordFile`]) and its rows streamed into the mapped columns
//!   ([`MeasuredRecord`]).
//! - `axis`: the record in the axis's terms ([`axis_trace`], [`MeasuredTrace`]) with what the
//!   file cannot say ([`AxisSetup`]).
//! - `response_unit`: the unit of a measured frequency response ([`ResponseUnit`]) and the
//!   motor signal it ends at ([`GivenOutput`]).
//! - `response/`: a measured frequency response read from a file ([`read_response`]) and put in
//!   the axis's linear terms ([`axis_response`]); its unit tests in `tests.rs`.
//! - `read`: the entries from a file to the axis's terms, a record's ([`read_record`]) and a
//!   measured response's ([`read_response_file`]).

mod axis;
mod dialect;
mod error;
mod header;
mod read;
mod response;
mod response_unit;
mod rows;
mod signal;
mod units;

pub use axis::{
    AxisError, AxisSetup, AxisUnits, CommandKind, CommandScale, DEFAULT_FORCE_CONSTANT_N_PER_A,
    MeasuredTrace, axis_trace,
};
pub use dialect::Dialect;
pub use error::RecordError;
pub use header::{Header, HeaderColumn};
pub use read::{ReadError, read_record, read_response_file};
pub use response::{
    AxisFrf, ReadResponse, ResponseColumn, ResponseError, axis_response, read_response,
};
pub use response_unit::{GivenOutput, ResponseUnit};
pub use rows::{Channel, MeasuredRecord, ReadOptions, RecordFile};
pub use signal::{Column, ColumnMapping, Signal, StatedColumn};
pub use units::{Quantity, UNIT_NAMES, Unit, UnitError};
