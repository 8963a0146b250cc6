//! The one entry that reads a record file in the axis's terms ([`read_record`]): the header,
//! the columns stated or guessed, the rows, the conversion, and every note in the order the
//! user is to read them. It adds nothing to the steps it calls.

use std::path::Path;

use thiserror::Error;

use super::axis::{AxisError, AxisSetup, MeasuredTrace, axis_trace};
use super::error::RecordError;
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
