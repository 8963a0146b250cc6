//! A record file opened ([`RecordFile`]: its header read) and its data rows streamed into the
//! mapped columns ([`MeasuredRecord`]), each in its quantity's SI unit. It converts nothing to
//! the axis's terms: that is `axis`.
//!
//! The file is read through a buffered `csv::Reader` from where the data start, a row at a
//! time into one reused record, and only the mapped columns are kept, as `Vec<f64>`: memory
//! grows with the mapped columns times the rows, not with the file. Blank rows and `#` comment
//! rows among the data are skipped. An error names the line of the file and the column.

use std::fs::File;
use std::io::{BufRead, BufReader, Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};

use super::dialect::{Dialect, SNIFF_BYTES, sniff};
use super::error::RecordError;
use super::header::Header;
use super::signal::{ColumnMapping, Signal};
use super::units::Unit;

/// How a record's text is read where the file cannot say.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ReadOptions {
    /// The decimal mark: `Some(true)` for decimal commas (`0,5`, in a `;`- or tab-separated
    /// file), `Some(false)` for points; `None` (the default) reads it from the data.
    pub decimal_comma: Option<bool>,
}

/// One mapped column as read.
#[derive(Clone, Debug, PartialEq)]
pub struct Channel {
    /// Its name in the header.
    pub column: String,
    /// The unit it was written in.
    pub unit: Unit,
    /// Its values in the unit's quantity's SI unit (s, m, rad, m/s², rad/s², A, V, the
    /// fraction of the rated current), or, for a sample index and encoder counts, as written.
    /// A time column starts at 0.
    pub values: Vec<f64>,
}

/// A record as read: its mapped columns, each in its quantity's SI unit, every column as long
/// as the time.
#[derive(Clone, Debug, PartialEq)]
pub struct MeasuredRecord {
    /// Time from the first sample \[s], or the sample index from the first sample.
    pub time: Channel,
    /// The motor position.
    pub motor_position: Channel,
    /// The drive's command, if mapped.
    pub command: Option<Channel>,
    /// The load position, if mapped.
    pub load_position: Option<Channel>,
    /// The load acceleration, if mapped.
    pub load_acceleration: Option<Channel>,
    /// The excitation, if mapped.
    pub excitation: Option<Channel>,
}

/// Where a record's text is.
#[derive(Clone, Debug, PartialEq)]
enum Source {
    File(PathBuf),
    Text(Vec<u8>),
}

/// A record file with its header read, ready to read its data with a mapping.
#[derive(Clone, Debug, PartialEq)]
pub struct RecordFile {
    source: Source,
    /// The file's length \[bytes].
    length: u64,
    header: Header,
}

impl RecordFile {
    /// Opens the record at `path` and reads its header.
    ///
    /// # Errors
    /// [`RecordError::Io`] when it cannot be read, and the header's errors.
    pub fn open(path: &Path, options: ReadOptions) -> Result<Self, RecordError> {
        let io = |e: std::io::Error| RecordError::Io {
            message: e.to_string(),
        };
        let mut file = File::open(path).map_err(io)?;
        let length = file.metadata().map_err(io)?.len();
        let mut prefix = Vec::new();
        (&mut file)
            .take(SNIFF_BYTES as u64)
            .read_to_end(&mut prefix)
            .map_err(io)?;
        let complete = prefix.len() as u64 >= length;
        Ok(Self {
            header: Header::of(sniff(&prefix, complete, options.decimal_comma)?),
            source: Source::File(path.to_owned()),
            length,
        })
    }

    /// A record held in memory.
    ///
    /// # Errors
    /// The header's errors.
    pub fn from_text(text: &str, options: ReadOptions) -> Result<Self, RecordError> {
        let bytes = text.as_bytes();
        let prefix = &bytes[..bytes.len().min(SNIFF_BYTES)];
        Ok(Self {
            header: Header::of(sniff(
                prefix,
                prefix.len() == bytes.len(),
                options.decimal_comma,
            )?),
            source: Source::Text(bytes.to_vec()),
            length: bytes.len() as u64,
        })
    }

    /// Its header.
    #[must_use]
    pub fn header(&self) -> &Header {
        &self.header
    }

    /// Reads the data of the columns `mapping` names.
    ///
    /// # Errors
    /// [`RecordError::MissingColumn`] for a column not in the header, [`RecordError::Cell`]
    /// naming the line and column of a cell that is no finite number, a short row or a time
    /// that does not increase, [`RecordError::TooFewRows`] for fewer than two rows.
    pub fn read(&self, mapping: &ColumnMapping) -> Result<MeasuredRecord, RecordError> {
        let names = self.header.names();
        let mut wanted = Vec::new();
        for signal in Signal::ALL {
            if let Some(column) = mapping.column(signal) {
                let index = names
                    .iter()
                    .position(|n| *n == column.name)
                    .ok_or_else(|| RecordError::MissingColumn {
                        column: column.name.clone(),
                        columns: names.clone(),
                    })?;
                if names.iter().filter(|n| **n == column.name).count() > 1 {
                    return Err(RecordError::DuplicateColumn(column.name.clone()));
                }
                wanted.push((signal, column.clone(), index));
            }
        }
        let raw: Vec<RawColumn> = wanted
            .iter()
            .map(|(signal, column, index)| RawColumn {
                name: column.name.clone(),
                index: *index,
                factor: column.unit.factor().unwrap_or(1.0),
                increasing: (*signal == Signal::Time).then_some("time must increase"),
            })
            .collect();
        let mut columns = self.read_columns(&raw)?;
        if let Some(k) = wanted.iter().position(|(s, _, _)| *s == Signal::Time) {
            let t0 = columns[k][0];
            columns[k].iter_mut().for_each(|t| *t -= t0);
        }
        let mut channels: Vec<(Signal, Option<Channel>)> = wanted
            .into_iter()
            .zip(columns)
            .map(|((signal, column, _), values)| {
                (
                    signal,
                    Some(Channel {
                        column: column.name,
                        unit: column.unit,
                        values,
                    }),
                )
            })
            .collect();
        let mut take = |signal: Signal| {
            channels
                .iter_mut()
                .find(|(s, _)| *s == signal)
                .and_then(|(_, c)| c.take())
        };
        let (Some(time), Some(motor_position)) = (take(Signal::Time), take(Signal::MotorPosition))
        else {
            return Err(self.header.no_column(Signal::MotorPosition));
        };
        Ok(MeasuredRecord {
            time,
            motor_position,
            command: take(Signal::Command),
            load_position: take(Signal::LoadPosition),
            load_acceleration: take(Signal::LoadAcceleration),
            excitation: take(Signal::Excitation),
        })
    }

    /// Streams the columns `raw` names (by index) from the data, each value times its factor:
    /// one vector per column, at least two rows. The raw read under [`RecordFile::read`] and
    /// the frequency-response reader.
    ///
    /// # Errors
    /// [`RecordError::Cell`] naming the line and column of a cell that is no finite number, a
    /// short row or a value that does not increase where it must, [`RecordError::Io`],
    /// [`RecordError::TooFewRows`].
    pub(super) fn read_columns(&self, raw: &[RawColumn]) -> Result<Vec<Vec<f64>>, RecordError> {
        let sniffed = &self.header.sniffed;
        let rows = self.length.saturating_sub(sniffed.data_offset as u64) as f64
            / sniffed.bytes_per_row.max(1.0);
        let capacity = (rows * 1.02) as usize + 16;
        match &self.source {
            Source::File(path) => {
                let io = |e: std::io::Error| RecordError::Io {
                    message: e.to_string(),
                };
                let mut file = File::open(path).map_err(io)?;
                file.seek(SeekFrom::Start(sniffed.data_offset as u64))
                    .map_err(io)?;
                read_rows(
                    BufReader::with_capacity(1 << 20, file),
                    self.header.dialect,
                    raw,
                    capacity,
                )
            }
            Source::Text(bytes) => read_rows(
                &bytes[sniffed.data_offset.min(bytes.len())..],
                self.header.dialect,
                raw,
                capacity,
            ),
        }
        .map_err(|e| e.at(|byte| self.line_at(sniffed.data_offset + byte)))
    }

    /// The 1-based line of the file on which the row that the reader places at byte `offset`
    /// is: the line of that byte, past the blank and `#` comment lines the reader skipped
    /// before the row (its position is where it started looking).
    fn line_at(&self, offset: usize) -> usize {
        let count = |bytes: &[u8]| bytes.iter().filter(|&&b| b == b'\n').count();
        let skipped = |rest: &mut dyn BufRead| {
            rest.split(b'\n')
                .map_while(Result::ok)
                .take_while(|l| {
                    let l = l.trim_ascii();
                    l.is_empty() || l.starts_with(b"#")
                })
                .count()
        };
        match &self.source {
            Source::Text(bytes) => {
                let offset = offset.min(bytes.len());
                count(&bytes[..offset]) + 1 + skipped(&mut &bytes[offset..])
            }
            Source::File(path) => File::open(path).ok().map_or(0, |mut f| {
                let mut head = Vec::new();
                let _ = (&mut f).take(offset as u64).read_to_end(&mut head);
                count(&head) + 1 + skipped(&mut BufReader::new(f))
            }),
        }
    }
}

/// A column the raw read streams: its name (for errors), its index in the row, the factor each
/// value is multiplied by, and, when its values must increase, the message if one does not.
pub(super) struct RawColumn {
    pub(super) name: String,
    pub(super) index: usize,
    pub(super) factor: f64,
    pub(super) increasing: Option<&'static str>,
}

/// A cell's problem, at a byte of the data, before its line is known.
struct CellError {
    byte: usize,
    column: String,
    message: String,
}

/// What reading the rows found wrong.
enum RowsError {
    Cell(CellError),
    Io(String),
    TooFew(usize),
}

impl RowsError {
    /// The record error, its line found by `line_of` the byte.
    fn at(self, line_of: impl Fn(usize) -> usize) -> RecordError {
        match self {
            Self::Cell(c) => RecordError::Cell {
                line: line_of(c.byte),
                column: c.column,
                message: c.message,
            },
            Self::Io(message) => RecordError::Io { message },
            Self::TooFew(n) => RecordError::TooFewRows(n),
        }
    }
}

/// Streams the rows of `input` (the data, from its first row) into one vector per wanted
/// column, each value times its factor.
fn read_rows<R: Read>(
    input: R,
    dialect: Dialect,
    wanted: &[RawColumn],
    capacity: usize,
) -> Result<Vec<Vec<f64>>, RowsError> {
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .delimiter(dialect.delimiter)
        .comment(Some(b'#'))
        .from_reader(input);
    let mut columns: Vec<Vec<f64>> = wanted
        .iter()
        .map(|_| Vec::with_capacity(capacity))
        .collect();
    let mut row = csv::ByteRecord::new();
    let mut scratch = Vec::new();
    loop {
        match reader.read_byte_record(&mut row) {
            Ok(true) => {}
            Ok(false) => break,
            Err(e) => {
                let byte = e.position().map_or(0, |p| p.byte() as usize);
                return Err(match e.into_kind() {
                    csv::ErrorKind::Io(e) => RowsError::Io(e.to_string()),
                    _ => RowsError::Cell(CellError {
                        byte,
                        column: wanted.first().map_or_else(String::new, |w| w.name.clone()),
                        message: "the row cannot be read as CSV".to_owned(),
                    }),
                });
            }
        }
        if row.iter().all(|c| c.trim_ascii().is_empty()) {
            continue;
        }
        let byte = row.position().map_or(0, |p| p.byte() as usize);
        let fail = |column: &RawColumn, message: String| {
            RowsError::Cell(CellError {
                byte,
                column: column.name.clone(),
                message,
            })
        };
        for (k, column) in wanted.iter().enumerate() {
            let Some(raw) = row.get(column.index) else {
                return Err(fail(column, "the row is too short".to_owned()));
            };
            let value = number(raw, dialect.decimal_comma, &mut scratch)
                .map_err(|message| fail(column, message))?
                * column.factor;
            if let Some(message) = column.increasing
                && let Some(&previous) = columns[k].last()
                && value <= previous
            {
                return Err(fail(column, message.to_owned()));
            }
            columns[k].push(value);
        }
    }
    let rows = columns.first().map_or(0, Vec::len);
    if rows < 2 {
        return Err(RowsError::TooFew(rows));
    }
    Ok(columns)
}

/// The finite number a cell holds, with a decimal comma when `comma`; else what is wrong.
fn number(raw: &[u8], comma: bool, scratch: &mut Vec<u8>) -> Result<f64, String> {
    let cell = raw.trim_ascii();
    let text = if comma && cell.contains(&b',') {
        scratch.clear();
        scratch.extend(cell.iter().map(|&b| if b == b',' { b'.' } else { b }));
        std::str::from_utf8(scratch)
    } else {
        std::str::from_utf8(cell)
    };
    let shown = || String::from_utf8_lossy(cell).into_owned();
    if cell.is_empty() {
        return Err("the cell is empty".to_owned());
    }
    match text.ok().and_then(|t| t.parse::<f64>().ok()) {
        Some(v) if v.is_finite() => Ok(v),
        Some(_) => Err(format!("`{}` is not finite", shown())),
        None => Err(format!("`{}` is not a number", shown())),
    }
}

#[cfg(test)]
mod tests {
    use super::super::signal::Column;
    use super::*;

    fn mapping() -> ColumnMapping {
        ColumnMapping {
            time: Column {
                name: "time".into(),
                unit: Unit::Millisecond,
            },
            motor_position: Column {
                name: "pos".into(),
                unit: Unit::Millimetre,
            },
            current: Some(Column {
                name: "iq".into(),
                unit: Unit::Ampere,
            }),
            load_position: None,
            load_acceleration: Some(Column {
                name: "acc".into(),
                unit: Unit::Gravity,
            }),
            excitation: None,
        }
    }

    fn read(text: &str) -> Result<MeasuredRecord, RecordError> {
        RecordFile::from_text(text, ReadOptions::default())?.read(&mapping())
    }

    #[test]
    fn reads_semicolon_csv_with_units() {
        let r = read("time;pos;iq;acc\n10;0.0;1.5;0\n10.5;0.25;1.4;0.1\n").expect("reads");
        assert!(
            r.time.values[0] == 0.0 && (r.time.values[1] - 0.0005).abs() < 1e-15,
            "ms to s, from 0: {:?}",
            r.time.values
        );
        assert!(
            (r.motor_position.values[1] - 0.00025).abs() < 1e-15,
            "mm to m: {:?}",
            r.motor_position.values
        );
        assert_eq!(
            r.command.map(|c| c.values),
            Some(vec![1.5, 1.4]),
            "A as written"
        );
        assert!(
            (r.load_acceleration.expect("mapped").values[1] - 0.980_665).abs() < 1e-12,
            "g to m/s²"
        );
    }

    #[test]
    fn bad_cell_names_line_and_column() {
        let err = read("time,pos,iq,acc\n0,0,0,0\n1,abc,0,0\n").expect_err("bad cell");
        assert_eq!(
            err.to_string(),
            "line 3, column `pos`: `abc` is not a number",
            "line and column"
        );
        let err = read("time,pos,acc\n0,0,0\n1,1,1\n").expect_err("no iq");
        assert_eq!(
            err.to_string(),
            "column `iq` is not in the header (its columns: `time`, `pos`, `acc`)",
            "missing column named"
        );
        let err =
            read("time,pos,iq,acc\n0,0,0,0\n\n# a comment\n0,0,0,0\n").expect_err("stands still");
        assert!(
            err.to_string()
                .starts_with("line 5, column `time`: time must increase"),
            "the line counts the blank and the comment: {err}"
        );
        let err = read("time,pos,iq,acc\n0,0,0,0\n1,1,inf,0\n").expect_err("infinite");
        assert!(err.to_string().ends_with("`inf` is not finite"), "{err}");
        let err = read("time,pos,iq,acc\n0,0,0,0\n1,1\n").expect_err("short");
        assert_eq!(
            err.to_string(),
            "line 3, column `iq`: the row is too short",
            "short row"
        );
        let err = read("time,pos,iq,acc\n0,0,0,0\n").expect_err("one row");
        assert_eq!(err, RecordError::TooFewRows(1), "too few");
    }

    #[test]
    fn decimal_commas_quotes_and_blank_trailing_lines_are_read() {
        let r = read("time\tpos\tiq\tacc\n0\t\"0,5\"\t1,25\t0\n1\t1,5\t-2,5e-1\t0\n\n\n  \n")
            .expect("reads");
        assert_eq!(
            r.motor_position.values,
            [0.5e-3, 1.5e-3],
            "decimal commas, quoted"
        );
        assert_eq!(
            r.command.expect("mapped").values,
            [1.25, -0.25],
            "with an exponent"
        );
        assert_eq!(r.time.values.len(), 2, "the blank lines are no rows");
    }
}
