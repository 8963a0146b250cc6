//! The entries that read a file in the axis's terms: a record ([`read_record`]: the header,
//! the columns stated or guessed, the rows, the conversion, and every note in the order the
//! user is to read them) and a measured frequency response ([`read_response_file`]). They add
//! nothing to the steps they call.

use std::path::Path;

use thiserror::Error;

use super::axis::{AxisError, AxisSetup, MeasuredTrace, axis_trace};
use super::error::RecordError;
use super::response::{AxisFrf, ResponseColumn, ResponseError, axis_response, read_response};
use super::response_unit::ResponseUnit;
use super::rows::{ReadOptions, RecordFile};
use super::signal::{Signal, StatedColumn};

/// Why a record cannot be read in the axis's terms.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum ReadError {
    /// The file, its header, a column or a cell.
    #[error(transparent)]
    Record(#[from] RecordError),
    /// The conversion to the axis's terms.
    #[error(transparent)]
    Axis(#[from] AxisError),
}

/// Reads the record at `path` in the axis's terms: the columns `stated` as named, the others
/// guessed from the header (time and motor position always needed, and the signals in
/// `needed`), the text as `options` say, the axis as `axis` says. The trace's notes are the
/// header's, the columns' and the conversion's, in that order.
///
/// # Errors
/// [`ReadError`]: the reader's or the conversion's, each naming the line, column or field.
pub fn read_record(
    path: &Path,
    stated: &[(Signal, StatedColumn)],
    needed: &[Signal],
    options: ReadOptions,
    axis: &AxisSetup,
) -> Result<MeasuredTrace, ReadError> {
    let file = RecordFile::open(path, options)?;
    let (mapping, mut notes) = file.header().mapping(stated, needed)?;
    let mut trace = axis_trace(file.read(&mapping)?, axis)?;
    notes.append(&mut trace.notes);
    trace.notes = notes;
    Ok(trace)
}

/// Reads the measured frequency response at `path` in the axis's linear terms: the columns
/// `named` by role, the others guessed; its unit `unit` when given, else the header's; the text
/// as `options` say, the axis as `axis` says (its sample rate required).
///
/// # Errors
/// [`ResponseError`]: the file's, the columns', the unit's or the conversion's.
pub fn read_response_file(
    path: &Path,
    named: &[(ResponseColumn, String)],
    unit: Option<ResponseUnit>,
    options: ReadOptions,
    axis: &AxisSetup,
) -> Result<AxisFrf, ResponseError> {
    let file = RecordFile::open(path, options)?;
    axis_response(read_response(&file, named, unit)?, axis)
}
