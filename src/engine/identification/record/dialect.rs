//! The text dialects a record comes in, read from the file's first lines: a UTF-8 byte-order
//! mark, `,` `;` or tab between the cells, decimal commas, quoted cells, comment and metadata
//! lines before the header, a units row under it, blank lines. It finds where the header and
//! the data are; it neither names a signal nor reads a number of the data.
//!
//! The rules, each kept to what is unambiguous:
//!
//! - Lines starting with `#`, `%` or `//`, and blank lines, are skipped.
//! - For each separator, the table is the run of lines at the end of the first 64 KiB (200
//!   lines at most) that have at least two cells. Its first line that looks like data (more than
//!   half of its cells numbers) starts the data; the line before it is the header, or, when that
//!   line holds only unit names (`s;mm;A`), the units row under the header before it. Lines
//!   before the header are metadata (`Sample rate,4000`, `Device: X`) and are skipped with a
//!   note. The separator whose header has the most cells is taken.
//! - Decimal commas: with `;` or tab separators, a file whose numbers hold `,` and no `.` is read
//!   with decimal commas (or as stated).
//! - A file that is not UTF-8 has its header read as Latin-1 (the `µ` and `°` of Windows tools).

use super::error::RecordError;
use super::units::Unit;

/// How much of the file is read to find its dialect \[bytes].
pub(super) const SNIFF_BYTES: usize = 1 << 16;

/// How many lines are read to find its dialect.
const SNIFF_LINES: usize = 200;

/// The separators tried, in order of preference on a tie.
const SEPARATORS: [u8; 3] = [b',', b';', b'\t'];

/// How a record's text is written.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Dialect {
    /// The byte between cells: `,`, `;` or tab.
    pub delimiter: u8,
    /// Whether numbers are written with a decimal comma (`0,5`).
    pub decimal_comma: bool,
}

/// What is read before the data.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Sniffed {
    pub(super) dialect: Dialect,
    /// The header's cells, trimmed.
    pub(super) names: Vec<String>,
    /// The units row's cells, when there is one.
    pub(super) units_row: Option<Vec<String>>,
    /// Where the data start in the file (after a byte-order mark) \[bytes].
    pub(super) data_offset: usize,
    /// The 1-based line on which the data start.
    pub(super) data_line: usize,
    /// The mean length of a data line in the lines read \[bytes], to size the columns.
    pub(super) bytes_per_row: f64,
    /// What was skipped or read in an unusual way, for the user.
    pub(super) notes: Vec<String>,
}

/// One line of the first part of the file.
struct Line {
    /// 1-based.
    number: usize,
    /// Its first byte in the file.
    start: usize,
    /// Its first byte after its newline.
    end: usize,
    text: String,
}

/// Reads the dialect, the header and where the data start from the file's first bytes,
/// `prefix`; `complete` when `prefix` is the whole file. `decimal_comma` states the decimal
/// mark (`None`: read from the data).
///
/// # Errors
/// [`RecordError::NoHeader`] when no line names the columns, [`RecordError::TooFewRows`]
/// without data, [`RecordError::DecimalCommaWithCommas`] for decimal commas asked for in a
/// comma-separated file.
pub(super) fn sniff(
    prefix: &[u8],
    complete: bool,
    decimal_comma: Option<bool>,
) -> Result<Sniffed, RecordError> {
    let (lines, latin1) = lines(prefix, complete);
    let mut notes = Vec::new();
    if latin1 {
        notes.push("the file is not UTF-8: its header is read as Latin-1".to_owned());
    }
    let candidates: Vec<&Line> = lines
        .iter()
        .filter(|l| {
            let t = l.text.trim();
            !(t.is_empty() || t.starts_with('#') || t.starts_with('%') || t.starts_with("//"))
        })
        .collect();
    if candidates.is_empty() {
        return Err(RecordError::NoHeader("the file is empty".to_owned()));
    }
    let mut best: Option<(Table, u8)> = None;
    let mut saw_data = false;
    for delimiter in SEPARATORS {
        match table(&candidates, delimiter) {
            TableFound::Table(t) => {
                if best
                    .as_ref()
                    .is_none_or(|(b, _)| t.names.len() > b.names.len())
                {
                    best = Some((t, delimiter));
                }
            }
            TableFound::NoHeader => saw_data = true,
            TableFound::Nothing => {}
        }
    }
    let Some((table, delimiter)) = best else {
        return Err(if saw_data {
            RecordError::NoHeader(
                "no header: the first lines are numbers; a line naming the columns (time, \
                 position, …) must come before the data"
                    .to_owned(),
            )
        } else if candidates.len() < 2 {
            RecordError::TooFewRows(0)
        } else {
            RecordError::NoHeader(
                "no header and data found: a record is a header line naming at least two \
                 columns, separated by `,`, `;` or tab, then one line of numbers per sample"
                    .to_owned(),
            )
        });
    };
    let header = candidates[table.header];
    let skipped = lines
        .iter()
        .filter(|l| l.number < header.number && !l.text.trim().is_empty())
        .count();
    if skipped > 0 {
        notes.push(format!(
            "{skipped} line{} before the header on line {} skipped (comments or metadata)",
            if skipped == 1 { "" } else { "s" },
            header.number
        ));
    }
    let data = &candidates[table.data..];
    let comma = data
        .iter()
        .flat_map(|l| cells(&l.text, delimiter))
        .filter(|c| is_number(c))
        .fold((false, false), |(comma, point), c| {
            (comma || c.contains(','), point || c.contains('.'))
        });
    let decimal_comma = match decimal_comma {
        Some(true) if delimiter == b',' => return Err(RecordError::DecimalCommaWithCommas),
        Some(stated) => stated,
        None => delimiter != b',' && comma.0 && !comma.1,
    };
    if decimal_comma {
        notes.push("the numbers are read with decimal commas".to_owned());
    }
    if let Some(row) = table.units {
        notes.push(format!(
            "the units row on line {} read",
            candidates[row].number
        ));
    }
    let first = data.first().map_or(header, |l| *l);
    let last = data.last().map_or(header, |l| *l);
    let rows = data.len().max(1) as f64;
    Ok(Sniffed {
        dialect: Dialect {
            delimiter,
            decimal_comma,
        },
        names: table.names,
        units_row: table.units.map(|k| cells(&candidates[k].text, delimiter)),
        data_offset: first.start,
        data_line: first.number,
        bytes_per_row: (last.end - first.start) as f64 / rows,
        notes,
    })
}

/// The lines of `prefix` (its byte-order mark skipped), the last left out when it may be cut,
/// and whether one of them is not UTF-8 (and was read as Latin-1).
fn lines(prefix: &[u8], complete: bool) -> (Vec<Line>, bool) {
    let bom = if prefix.starts_with(b"\xEF\xBB\xBF") {
        3
    } else {
        0
    };
    let mut out = Vec::new();
    let mut latin1 = false;
    let mut start = bom;
    while start < prefix.len() && out.len() < SNIFF_LINES {
        let (end, whole) = match prefix[start..].iter().position(|&b| b == b'\n') {
            Some(k) => (start + k + 1, true),
            None => (prefix.len(), complete),
        };
        if !whole {
            break;
        }
        let bytes = prefix[start..end].trim_ascii_end();
        let text = match std::str::from_utf8(bytes) {
            Ok(s) => s.to_owned(),
            // Latin-1: every byte is the code point of its value.
            Err(_) => {
                latin1 = true;
                bytes.iter().map(|&b| char::from(b)).collect()
            }
        };
        out.push(Line {
            number: out.len() + 1,
            start,
            end,
            text,
        });
        start = end;
    }
    (out, latin1)
}

/// A header and data found with one separator.
struct Table {
    /// Index into the candidate lines of the header.
    header: usize,
    /// Of the units row, when there is one.
    units: Option<usize>,
    /// Of the first data line.
    data: usize,
    names: Vec<String>,
}

/// What one separator finds.
enum TableFound {
    Table(Table),
    /// Data, but no line before it to name the columns.
    NoHeader,
    Nothing,
}

/// The table the lines make with `delimiter` between cells.
fn table(lines: &[&Line], delimiter: u8) -> TableFound {
    let split: Vec<Vec<String>> = lines.iter().map(|l| cells(&l.text, delimiter)).collect();
    let wide = |c: &Vec<String>| {
        c.iter()
            .rposition(|s| !s.is_empty())
            .is_some_and(|k| k >= 1)
    };
    let Some(last) = split.iter().rposition(wide) else {
        return TableFound::Nothing;
    };
    let block = split[..=last]
        .iter()
        .rposition(|c| !wide(c))
        .map_or(0, |k| k + 1);
    let Some(data) = (block..=last).find(|&k| looks_like_data(&split[k])) else {
        return TableFound::Nothing;
    };
    if data == block {
        return TableFound::NoHeader;
    }
    let above = data - 1;
    let (header, units) = if above > block && is_units_row(&split[above]) {
        (above - 1, Some(above))
    } else {
        (above, None)
    };
    TableFound::Table(Table {
        header,
        units,
        data,
        names: split[header].clone(),
    })
}

/// The cells of one line, unquoted and trimmed (by the `csv` crate).
pub(super) fn cells(line: &str, delimiter: u8) -> Vec<String> {
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .delimiter(delimiter)
        .comment(None)
        .from_reader(line.as_bytes());
    reader
        .records()
        .next()
        .and_then(Result::ok)
        .map(|r| r.iter().map(|c| c.trim().to_owned()).collect())
        .unwrap_or_default()
}

/// Whether a cell is a number, with a decimal point or comma.
fn is_number(cell: &str) -> bool {
    let c = cell.trim();
    !c.is_empty()
        && (c.parse::<f64>().is_ok()
            || (c.contains(',') && c.replace(',', ".").parse::<f64>().is_ok()))
}

/// More than half of the line's non-empty cells are numbers.
fn looks_like_data(cells: &[String]) -> bool {
    let filled = cells.iter().filter(|c| !c.is_empty()).count();
    let numbers = cells.iter().filter(|c| is_number(c)).count();
    filled > 0 && 2 * numbers > filled
}

/// Every non-empty cell (at least one) is a unit name, bracketed or not.
fn is_units_row(cells: &[String]) -> bool {
    let filled: Vec<&String> = cells.iter().filter(|c| !c.is_empty()).collect();
    !filled.is_empty()
        && filled
            .iter()
            .all(|c| Unit::named(unbracketed(c)).is_some() || c.eq_ignore_ascii_case("si"))
}

/// A cell without the brackets around it: `[mm]` → `mm`.
pub(super) fn unbracketed(cell: &str) -> &str {
    let c = cell.trim();
    for (open, close) in [('[', ']'), ('(', ')'), ('{', '}')] {
        if let Some(inner) = c.strip_prefix(open).and_then(|c| c.strip_suffix(close)) {
            return inner.trim();
        }
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sniffed(text: &str) -> Sniffed {
        sniff(text.as_bytes(), true, None).expect("sniffs")
    }

    #[test]
    fn a_byte_order_mark_is_skipped() {
        let s = sniffed("\u{feff}t_s,motor_pos_m\n0,0\n1,1\n");
        assert_eq!(s.names, ["t_s", "motor_pos_m"], "the first name is clean");
        assert_eq!((s.data_offset, s.data_line), (3 + 16, 2), "data on line 2");
    }

    #[test]
    fn the_separator_is_the_one_that_makes_the_widest_header() {
        for (text, delimiter) in [
            ("a,b,c\n1,2,3\n", b','),
            ("a;b;c\n1;2;3\n", b';'),
            ("a\tb\tc\n1\t2\t3\n", b'\t'),
            ("\"a, quoted\",b\n1,2\n", b','),
        ] {
            let s = sniffed(text);
            assert_eq!(s.dialect.delimiter, delimiter, "{text:?}");
            assert!(!s.dialect.decimal_comma, "{text:?}");
        }
        assert_eq!(
            sniffed("\"a, quoted\",b\n1,2\n").names[0],
            "a, quoted",
            "quotes"
        );
    }

    #[test]
    fn decimal_commas_are_read_from_the_data_or_as_stated() {
        let s = sniffed("t;x\n0,5;1,25\n1,0;2\n");
        assert_eq!(
            s.dialect,
            Dialect {
                delimiter: b';',
                decimal_comma: true
            },
            "detected"
        );
        let s = sniffed("t\tx\n0.5\t1\n");
        assert!(!s.dialect.decimal_comma, "points");
        let s = sniff(b"t;x\n1;2\n", true, Some(true)).expect("stated");
        assert!(s.dialect.decimal_comma, "stated");
        assert_eq!(
            sniff(b"t,x\n1,2\n", true, Some(true)),
            Err(RecordError::DecimalCommaWithCommas),
            "refused with commas between cells"
        );
    }

    #[test]
    fn comments_and_metadata_before_the_header_are_skipped_with_a_note() {
        let s = sniffed(
            "# scope export\n% channel list\nDevice: drive 3\nSample rate,4000\n\nTime [s],Pos [mm],I [A]\n0,0,0\n0.1,1,2\n",
        );
        assert_eq!(s.names, ["Time [s]", "Pos [mm]", "I [A]"], "the header");
        assert_eq!(s.data_line, 7, "data after it");
        assert!(
            s.notes
                .iter()
                .any(|n| n == "4 lines before the header on line 6 skipped (comments or metadata)"),
            "{:?}",
            s.notes
        );
    }

    #[test]
    fn a_units_row_under_the_header_is_read() {
        let s = sniffed("t;x;i\ns;[mm];A\n0;0;0\n1;1;1\n");
        assert_eq!(
            s.units_row,
            Some(vec!["s".to_owned(), "[mm]".to_owned(), "A".to_owned()]),
            "the units"
        );
        assert_eq!((s.names.len(), s.data_line), (3, 3), "header and data");
    }

    #[test]
    fn a_file_without_header_or_data_is_refused_saying_so() {
        let no_header = sniff(b"0,1\n1,2\n", true, None).expect_err("numbers only");
        assert!(
            no_header.to_string().starts_with("no header"),
            "{no_header}"
        );
        assert_eq!(
            sniff(b"", true, None),
            Err(RecordError::NoHeader("the file is empty".to_owned())),
            "empty"
        );
        assert!(sniff(b"t,x\n", true, None).is_err(), "a header alone");
    }

    #[test]
    fn a_header_that_is_not_utf8_is_read_as_latin1_with_a_note() {
        let s = sniff(
            b"t [s];Pos [\xB5m];Winkel [\xB0]\n0;1;2\n1;2;3\n",
            true,
            None,
        )
        .expect("sniffs");
        assert_eq!(s.names, ["t [s]", "Pos [µm]", "Winkel [°]"], "µ and ° read");
        assert_eq!(
            s.notes,
            ["the file is not UTF-8: its header is read as Latin-1"],
            "said"
        );
    }

    #[test]
    fn a_cut_last_line_is_left_out_of_the_sniff() {
        let s = sniff(b"t,x\n0,0\n1,1\n2,", false, None).expect("sniffs");
        assert_eq!(s.names, ["t", "x"], "header");
        assert!(
            (s.bytes_per_row - 4.0).abs() < 1e-12,
            "two whole rows of 4 bytes: {}",
            s.bytes_per_row
        );
    }
}
