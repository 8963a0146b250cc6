//! Measured traces from a drive scope: a CSV file, a column mapping with units, and the trace in
//! SI units, to overlay on a simulation (as the paper's Fig. 7 compares simulation and
//! experiment) or to identify the rigid model from.
//!
//! Parsing uses the `csv` crate (delimiter `,`, `;` or tab, detected from the header line). Every
//! error names the line and the column. A mapping is plain data, so a front end can remember it
//! per file header.

use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Units a scope column may be in, with their factor to SI.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Unit {
    /// Already SI (s, m, A, m/s²).
    #[default]
    Si,
    /// Milli (ms, mm, mA, mm/s²).
    Milli,
    /// Micro (µs, µm, µA).
    Micro,
    /// Standard gravity, for an accelerometer column (9.806 65 m/s²).
    Gravity,
}

/// Every unit name a column may be given in, with the unit it stands for, grouped by quantity
/// (time, length, current, acceleration); micro is written `u` or `µ`, and `si` means SI for any
/// quantity.
pub const UNIT_NAMES: [(&str, Unit); 16] = [
    ("s", Unit::Si),
    ("ms", Unit::Milli),
    ("us", Unit::Micro),
    ("µs", Unit::Micro),
    ("m", Unit::Si),
    ("mm", Unit::Milli),
    ("um", Unit::Micro),
    ("µm", Unit::Micro),
    ("A", Unit::Si),
    ("mA", Unit::Milli),
    ("uA", Unit::Micro),
    ("µA", Unit::Micro),
    ("m/s2", Unit::Si),
    ("mm/s2", Unit::Milli),
    ("g", Unit::Gravity),
    ("si", Unit::Si),
];

/// A unit name that is not one of [`UNIT_NAMES`].
#[derive(Clone, Debug, Error, PartialEq, Eq)]
#[error("unit `{name}` is not known (allowed: {})", Unit::names().collect::<Vec<_>>().join(", "))]
pub struct UnknownUnit {
    /// The name as given.
    pub name: String,
}

impl Unit {
    /// The unit called `name` (case-sensitive: `mA` is milli, `MA` is nothing).
    ///
    /// # Errors
    /// [`UnknownUnit`] when `name` is not one of [`UNIT_NAMES`].
    pub fn from_name(name: &str) -> Result<Self, UnknownUnit> {
        UNIT_NAMES
            .iter()
            .find(|(n, _)| *n == name)
            .map(|&(_, unit)| unit)
            .ok_or_else(|| UnknownUnit {
                name: name.to_owned(),
            })
    }

    /// Every accepted unit name, in [`UNIT_NAMES`]'s order.
    fn names() -> impl Iterator<Item = &'static str> {
        UNIT_NAMES.iter().map(|(n, _)| *n)
    }

    /// The factor that turns a value in this unit into SI.
    #[must_use]
    fn to_si(self) -> f64 {
        match self {
            Self::Si => 1.0,
            Self::Milli => 1e-3,
            Self::Micro => 1e-6,
            Self::Gravity => 9.806_65,
        }
    }
}

/// One mapped column: its name in the header and its unit.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Column {
    /// The header name of the column.
    pub name: String,
    /// The unit the values are in.
    pub unit: Unit,
}

impl Column {
    /// A column in SI units.
    #[must_use]
    pub fn si(name: &str) -> Self {
        Self {
            name: name.to_owned(),
            unit: Unit::Si,
        }
    }
}

/// Which columns hold which signal. Time and motor position are required.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ColumnMapping {
    /// Time.
    pub time: Column,
    /// Motor position.
    pub motor_position: Column,
    /// Motor current, if recorded.
    pub current: Option<Column>,
    /// Load position (e.g. a laser sensor), if recorded.
    pub load_position: Option<Column>,
    /// Load acceleration (an accelerometer), if recorded.
    pub load_acceleration: Option<Column>,
    /// The excitation added to the current reference of a frequency-response experiment, if
    /// recorded.
    #[serde(default)]
    pub excitation: Option<Column>,
}

impl ColumnMapping {
    /// A mapping guessed from header names: the simulator's own CSV names, or common scope names
    /// (`time`, `pos`, `current`, `load`, `acc`).
    #[must_use]
    pub fn guess(header: &[String]) -> Option<Self> {
        let find = |candidates: &[&str]| {
            header
                .iter()
                .find(|h| candidates.iter().any(|c| h.to_lowercase() == *c))
                .or_else(|| {
                    header
                        .iter()
                        .find(|h| candidates.iter().any(|c| h.to_lowercase().starts_with(c)))
                })
                .map(|h| Column::si(h))
        };
        Some(Self {
            time: find(&["t_s", "time", "t"])?,
            motor_position: find(&["motor_pos_m", "motor_position", "pos", "x1", "position"])?,
            current: find(&["current_a", "current", "iq", "i"]),
            load_position: find(&["load_pos_m", "load_position", "load", "x2"]),
            load_acceleration: find(&["load_acc_m_s2", "load_acceleration", "acc", "a2"]),
            excitation: find(&["excitation_a", "excitation", "exc"]),
        })
    }
}

/// A measured trace in SI units.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MeasuredTrace {
    /// Time, from the file's first sample \[s].
    pub t_s: Vec<f64>,
    /// Motor position \[m].
    pub motor_pos_m: Vec<f64>,
    /// Current \[A], if mapped.
    pub current_a: Option<Vec<f64>>,
    /// Load position \[m], if mapped.
    pub load_pos_m: Option<Vec<f64>>,
    /// Load acceleration [m/s²], if mapped.
    pub load_acc_m_s2: Option<Vec<f64>>,
    /// The experiment's excitation \[A], if mapped.
    pub excitation_a: Option<Vec<f64>>,
}

/// Why a measured file could not be read.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum MeasuredError {
    /// A cell is not a number, or a row is short.
    #[error("line {line}, column `{column}`: {message}")]
    Cell {
        /// 1-based line in the file.
        line: usize,
        /// Column name.
        column: String,
        /// What is wrong.
        message: String,
    },
    /// A mapped column is not in the header.
    #[error("column `{0}` is not in the header")]
    MissingColumn(String),
    /// The file is not CSV or has no rows.
    #[error("{0}")]
    Format(String),
}

/// The header of a CSV text and its delimiter.
///
/// # Errors
/// [`MeasuredError::Format`] for an empty file.
pub fn measured_header(text: &str) -> Result<(Vec<String>, u8), MeasuredError> {
    let first = text
        .lines()
        .next()
        .ok_or_else(|| MeasuredError::Format("the file is empty".to_owned()))?;
    let delimiter = [b',', b';', b'\t']
        .into_iter()
        .max_by_key(|d| first.bytes().filter(|b| b == d).count())
        .unwrap_or(b',');
    let names = first
        .split(char::from(delimiter))
        .map(|s| s.trim().trim_matches('"').to_owned())
        .collect();
    Ok((names, delimiter))
}

/// Reads a CSV text with `mapping`; time is shifted to start at 0.
///
/// # Errors
/// [`MeasuredError`] naming the line and column of the first bad cell, or the missing column.
pub fn parse_measured(text: &str, mapping: &ColumnMapping) -> Result<MeasuredTrace, MeasuredError> {
    let (names, delimiter) = measured_header(text)?;
    let index = |c: &Column| {
        names
            .iter()
            .position(|n| *n == c.name)
            .ok_or_else(|| MeasuredError::MissingColumn(c.name.clone()))
    };
    let optional = |c: &Option<Column>| {
        c.as_ref()
            .map(|c| index(c).map(|i| (i, c.clone())))
            .transpose()
    };
    let time = (index(&mapping.time)?, mapping.time.clone());
    let motor = (
        index(&mapping.motor_position)?,
        mapping.motor_position.clone(),
    );
    let current = optional(&mapping.current)?;
    let load = optional(&mapping.load_position)?;
    let acc = optional(&mapping.load_acceleration)?;
    let excitation = optional(&mapping.excitation)?;
    let mut reader = csv::ReaderBuilder::new()
        .delimiter(delimiter)
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let mut trace = MeasuredTrace {
        current_a: current.as_ref().map(|_| Vec::new()),
        load_pos_m: load.as_ref().map(|_| Vec::new()),
        load_acc_m_s2: acc.as_ref().map(|_| Vec::new()),
        excitation_a: excitation.as_ref().map(|_| Vec::new()),
        ..MeasuredTrace::default()
    };
    for (row, record) in reader.records().enumerate() {
        let line = row + 2;
        let record = record.map_err(|e| MeasuredError::Format(format!("line {line}: {e}")))?;
        let cell = |(i, c): &(usize, Column)| -> Result<f64, MeasuredError> {
            let raw = record.get(*i).ok_or_else(|| MeasuredError::Cell {
                line,
                column: c.name.clone(),
                message: "the row is too short".to_owned(),
            })?;
            let value: f64 = raw.parse().map_err(|_| MeasuredError::Cell {
                line,
                column: c.name.clone(),
                message: format!("`{raw}` is not a number"),
            })?;
            if value.is_finite() {
                Ok(value * c.unit.to_si())
            } else {
                Err(MeasuredError::Cell {
                    line,
                    column: c.name.clone(),
                    message: format!("`{raw}` is not finite"),
                })
            }
        };
        trace.t_s.push(cell(&time)?);
        trace.motor_pos_m.push(cell(&motor)?);
        for (column, values) in [
            (&current, &mut trace.current_a),
            (&load, &mut trace.load_pos_m),
            (&acc, &mut trace.load_acc_m_s2),
            (&excitation, &mut trace.excitation_a),
        ] {
            if let (Some(c), Some(v)) = (column, values.as_mut()) {
                v.push(cell(c)?);
            }
        }
    }
    if trace.t_s.len() < 2 {
        return Err(MeasuredError::Format(
            "the file needs at least two data rows".to_owned(),
        ));
    }
    if let Some(k) = trace.t_s.windows(2).position(|w| w[1] <= w[0]) {
        return Err(MeasuredError::Cell {
            line: k + 3,
            column: mapping.time.name.clone(),
            message: "time must increase".to_owned(),
        });
    }
    let t0 = trace.t_s[0];
    trace.t_s.iter_mut().for_each(|t| *t -= t0);
    Ok(trace)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mapping() -> ColumnMapping {
        ColumnMapping {
            time: Column {
                name: "time".into(),
                unit: Unit::Milli,
            },
            motor_position: Column {
                name: "pos".into(),
                unit: Unit::Milli,
            },
            current: Some(Column::si("iq")),
            load_position: None,
            load_acceleration: Some(Column {
                name: "acc".into(),
                unit: Unit::Gravity,
            }),
            excitation: None,
        }
    }

    #[test]
    fn reads_semicolon_csv_with_units() {
        let text = "time;pos;iq;acc\n10;0.0;1.5;0\n10.5;0.25;1.4;0.1\n";
        let t = parse_measured(text, &mapping()).expect("parses");
        assert!(
            t.t_s[0] == 0.0 && (t.t_s[1] - 0.0005).abs() < 1e-15,
            "ms to s, from 0: {:?}",
            t.t_s
        );
        assert!(
            (t.motor_pos_m[1] - 0.00025).abs() < 1e-15,
            "mm to m: {:?}",
            t.motor_pos_m
        );
        assert_eq!(t.current_a, Some(vec![1.5, 1.4]), "A");
        assert!(
            (t.load_acc_m_s2.expect("mapped")[1] - 0.980_665).abs() < 1e-12,
            "g to m/s²"
        );
    }

    #[test]
    fn bad_cell_names_line_and_column() {
        let err = parse_measured("time,pos,iq,acc\n0,0,0,0\n1,abc,0,0\n", &mapping())
            .expect_err("bad cell");
        assert_eq!(
            err.to_string(),
            "line 3, column `pos`: `abc` is not a number",
            "line and column"
        );
        let err = parse_measured("time,pos,acc\n0,0,0\n", &mapping()).expect_err("no iq");
        assert_eq!(
            err,
            MeasuredError::MissingColumn("iq".into()),
            "missing column named"
        );
        let err = parse_measured("time,pos,iq,acc\n0,0,0,0\n0,0,0,0\n", &mapping())
            .expect_err("time stands still");
        assert!(
            err.to_string().starts_with("line 3, column `time`"),
            "{err}"
        );
    }

    #[test]
    fn unit_names_read_as_their_factor_and_unknown_names_are_refused() {
        for (name, unit) in [
            ("s", Unit::Si),
            ("ms", Unit::Milli),
            ("um", Unit::Micro),
            ("µA", Unit::Micro),
            ("g", Unit::Gravity),
        ] {
            assert_eq!(Unit::from_name(name), Ok(unit), "`{name}`");
        }
        let err = Unit::from_name("lightyears").expect_err("unknown");
        assert_eq!(
            err,
            UnknownUnit {
                name: "lightyears".to_owned()
            },
            "names the unit"
        );
        assert!(
            err.to_string().contains("allowed: s, ms, us, µs, m, mm"),
            "lists the names: {err}"
        );
        assert!(
            Unit::names().all(|n| Unit::from_name(n).is_ok()),
            "every listed name reads"
        );
    }

    #[test]
    fn guesses_the_simulators_own_columns() {
        let names: Vec<String> = "t_s,ref_pos_m,motor_pos_m,load_pos_m,current_a"
            .split(',')
            .map(String::from)
            .collect();
        let m = ColumnMapping::guess(&names).expect("guessed");
        assert_eq!(m.motor_position.name, "motor_pos_m", "motor column");
        assert_eq!(
            m.current.map(|c| c.name),
            Some("current_a".to_owned()),
            "current column"
        );
    }
}
