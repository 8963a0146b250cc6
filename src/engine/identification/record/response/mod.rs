//! A measured frequency response read from a drive tool's or an analyser's export
//! ([`read_response`]): a line per frequency with real and imaginary parts, or magnitude (dB or
//! absolute) and phase (deg or rad; none is read in degrees, with a note), and optionally the
//! coherence; its columns guessed from the header's usual names or named, its unit
//! ([`ResponseUnit`]) from the header or given (else refused), and put in the axis's linear terms
//! ([`axis_response`]). It reads on the record reader's dialect, header and rows; it fits
//! nothing (that is the flexible fit's `GivenFrf`).

use std::f64::consts::TAU;

use realfft::num_complex::Complex64;
use thiserror::Error;

use super::axis::{AxisError, AxisSetup, AxisUnits, CommandKind, CommandScale, force_per_unit};
use super::error::{RecordError, quoted};
use super::header::{Header, HeaderColumn};
use super::response_unit::{GivenOutput, ResponseUnit};
use super::rows::{RawColumn, RecordFile};
use super::units::Quantity;

/// The usual names of a response's frequency column.
const FREQUENCY: [&str; 5] = ["f", "freq", "frequency", "frequenz", "frequencies"];
/// The usual names of its real part.
const REAL: [&str; 3] = ["re", "real", "realpart"];
/// The usual names of its imaginary part.
const IMAGINARY: [&str; 4] = ["im", "imag", "imaginary", "imaginarypart"];
/// The usual names of its magnitude.
const MAGNITUDE: [&str; 6] = ["mag", "magnitude", "gain", "amplitude", "abs", "betrag"];
/// The usual names of its phase.
const PHASE: [&str; 3] = ["phase", "arg", "phasedeg"];
/// The usual names of its coherence.
const COHERENCE: [&str; 6] = ["coh", "coherence", "gamma2", "γ²", "γ2", "kohärenz"];

/// The role of a column of a frequency-response file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ResponseColumn {
    /// The line's frequency (Hz, kHz or rad/s).
    Frequency,
    /// The response's real part.
    Real,
    /// The response's imaginary part.
    Imaginary,
    /// The response's magnitude (dB or absolute).
    Magnitude,
    /// The response's phase (deg or rad).
    Phase,
    /// The coherence, 0 to 1.
    Coherence,
}

impl ResponseColumn {
    /// Every role, in the order a file usually holds them.
    pub const ALL: [Self; 6] = [
        Self::Frequency,
        Self::Real,
        Self::Imaginary,
        Self::Magnitude,
        Self::Phase,
        Self::Coherence,
    ];

    /// The key `--frf-column KEY=NAME` takes.
    #[must_use]
    pub fn key(self) -> &'static str {
        match self {
            Self::Frequency => "frequency",
            Self::Real => "real",
            Self::Imaginary => "imaginary",
            Self::Magnitude => "magnitude",
            Self::Phase => "phase",
            Self::Coherence => "coherence",
        }
    }

    /// The role whose key is `key`, when one is.
    #[must_use]
    pub fn from_key(key: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|c| c.key() == key.trim())
    }

    /// The usual names a header gives it.
    fn names(self) -> &'static [&'static str] {
        match self {
            Self::Frequency => &FREQUENCY,
            Self::Real => &REAL,
            Self::Imaginary => &IMAGINARY,
            Self::Magnitude => &MAGNITUDE,
            Self::Phase => &PHASE,
            Self::Coherence => &COHERENCE,
        }
    }
}

/// A magnitude column's scale.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Magnitude {
    /// `20·log10(|H|)` of the response's unit.
    Decibel,
    /// `|H|` in the response's unit.
    Absolute,
}

/// A frequency response as read: each line's frequency, the response in its unit's SI terms
/// (m or rad per s⁰, s or s² per A, V or the fraction of the rated current), the coherence
/// when the file holds one, and the notes the user is to read.
#[derive(Clone, Debug, PartialEq)]
pub struct ReadResponse {
    /// Each line's frequency \[Hz], increasing.
    pub frequency_hz: Vec<f64>,
    /// The response at each line, in `unit`'s SI terms.
    pub response: Vec<Complex64>,
    /// Its unit.
    pub unit: ResponseUnit,
    /// The coherence at each line, as written, when a column holds it.
    pub coherence: Option<Vec<f64>>,
    /// What was read in an unusual way (a phase without unit in degrees, a unit given over the
    /// header's, the header's notes).
    pub notes: Vec<String>,
}

/// Why a frequency-response file cannot be read or put in the axis's terms.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum ResponseError {
    /// The file, its header or a cell (naming the line and the column).
    #[error(transparent)]
    Record(#[from] RecordError),
    /// A figure of the axis's set-up missing, out of range or in conflict.
    #[error(transparent)]
    Axis(#[from] AxisError),
    /// No column is the role's.
    #[error(
        "no column is the {what} (names read: {}); the columns seen: {}; name it with \
         --frf-column {key}=NAME",
        names.join(", "),
        quoted(columns)
    )]
    NoColumn {
        /// What is missing.
        what: &'static str,
        /// The key of `--frf-column` that names it.
        key: &'static str,
        /// The names read as it.
        names: Vec<&'static str>,
        /// The header's columns.
        columns: Vec<String>,
    },
    /// More than one column could be the role's.
    #[error(
        "columns {} could each be the {key}: name one with --frf-column {key}=NAME",
        quoted(candidates)
    )]
    Ambiguous {
        /// The role: the key of `--frf-column` that names it.
        key: &'static str,
        /// The columns that match.
        candidates: Vec<String>,
    },
    /// A column's unit is not one the role may have.
    #[error("column `{column}`: {reason}")]
    Unit {
        /// The column.
        column: String,
        /// What is wrong and what is allowed.
        reason: String,
    },
    /// The response's unit is in no column's header and not given.
    #[error(
        "the response's unit is in no column's header (columns {}): give it with --frf-unit \
         UNIT (e.g. mm/A, m/s/A, rad/A)",
        quoted(columns)
    )]
    NoUnit {
        /// The response's columns.
        columns: Vec<String>,
    },
    /// The drive's sample time is not given.
    #[error(
        "a frequency-response file does not hold the drive's sample time: give its sample rate \
         with --sample-rate-hz HZ"
    )]
    NoSampleRate,
    /// The last line is at or above the Nyquist frequency of the sample rate.
    #[error(
        "the last line, {last_hz} Hz, is not below the Nyquist frequency {nyquist_hz} Hz of the \
         sample rate: give the drive's sample rate with --sample-rate-hz HZ"
    )]
    AboveNyquist {
        /// The last line \[Hz].
        last_hz: f64,
        /// Half the sample rate \[Hz].
        nyquist_hz: f64,
    },
    /// A rotary response without a transmission to a linear axis.
    #[error(
        "the response is rotary ({unit}) and the flexible model is a linear axis's: give the \
         transmission (--lead-m-per-rev, or --gear-ratio with --pinion-radius-m) and the torque \
         constant (--torque-constant-nm-per-a)"
    )]
    Rotary {
        /// The response's unit as read.
        unit: String,
    },
}

/// The one column of `role`: the one `stated` names, else the one whose name is the role's.
fn column_of(
    header: &Header,
    role: ResponseColumn,
    stated: &[(ResponseColumn, String)],
) -> Result<Option<usize>, ResponseError> {
    if let Some((_, name)) = stated.iter().find(|(r, _)| *r == role) {
        return Ok(Some(header.named(name)?));
    }
    let found: Vec<usize> = (0..header.columns.len())
        .filter(|&k| header.columns[k].is(role.names()))
        .collect();
    match found.as_slice() {
        [] => Ok(None),
        [one] => Ok(Some(*one)),
        many => Err(ResponseError::Ambiguous {
            key: role.key(),
            candidates: many
                .iter()
                .map(|&k| header.columns[k].name.clone())
                .collect(),
        }),
    }
}

/// The unit a column's header gives (its name's, else the units row's), if any.
fn header_unit(column: &HeaderColumn) -> Option<&str> {
    column
        .named_unit
        .as_deref()
        .or(column.row_unit.as_deref())
        .map(str::trim)
        .filter(|u| !u.is_empty() && *u != "-" && *u != "1")
}

/// The factor to Hz of a frequency column's unit (Hz when none, with a note).
fn frequency_factor(column: &HeaderColumn, notes: &mut Vec<String>) -> Result<f64, ResponseError> {
    match header_unit(column).map(str::to_lowercase).as_deref() {
        None => {
            notes.push(format!(
                "`{}` has no unit in the header: read in Hz",
                column.name
            ));
            Ok(1.0)
        }
        Some("hz") => Ok(1.0),
        Some("khz") => Ok(1e3),
        Some("rad/s") => Ok(1.0 / TAU),
        Some(other) => Err(ResponseError::Unit {
            column: column.name.clone(),
            reason: format!("unit `{other}` is no frequency's (allowed: Hz, kHz, rad/s)"),
        }),
    }
}

/// The factor to rad of a phase column's unit (deg when none, with a note).
fn phase_factor(column: &HeaderColumn, notes: &mut Vec<String>) -> Result<f64, ResponseError> {
    match header_unit(column).map(str::to_lowercase).as_deref() {
        None => {
            notes.push(format!(
                "`{}` has no unit in the header: read in degrees, as drive tools write them",
                column.name
            ));
            Ok(TAU / 360.0)
        }
        Some("deg" | "°" | "degree" | "degrees" | "grad") => Ok(TAU / 360.0),
        Some("rad" | "radian" | "radians") => Ok(1.0),
        Some(other) => Err(ResponseError::Unit {
            column: column.name.clone(),
            reason: format!("unit `{other}` is no phase's (allowed: deg, rad)"),
        }),
    }
}

/// A magnitude column's scale and the response unit its header gives (`dB`, `dB re mm/A`,
/// `mm/A`, or none: absolute).
fn magnitude_of(column: &HeaderColumn) -> Result<(Magnitude, Option<ResponseUnit>), ResponseError> {
    let unit = |text: &str| {
        ResponseUnit::parse(text).map_err(|reason| ResponseError::Unit {
            column: column.name.clone(),
            reason,
        })
    };
    match header_unit(column) {
        None => Ok((Magnitude::Absolute, None)),
        Some(text) => match text
            .strip_prefix("dB")
            .or_else(|| text.strip_prefix("db"))
            .or_else(|| text.strip_prefix("DB"))
        {
            Some(rest) => {
                let rest = rest.trim();
                let rest = rest.strip_prefix("re ").unwrap_or(rest).trim();
                let rest = rest
                    .strip_prefix('(')
                    .and_then(|r| r.strip_suffix(')'))
                    .unwrap_or(rest);
                if rest.is_empty() {
                    Ok((Magnitude::Decibel, None))
                } else {
                    Ok((Magnitude::Decibel, Some(unit(rest)?)))
                }
            }
            None => Ok((Magnitude::Absolute, Some(unit(text)?))),
        },
    }
}

/// The columns of the response: the frequency's, and the real and imaginary parts' or the
/// magnitude's and the phase's (with the magnitude's scale and the unit its header gives).
///
/// # Errors
/// [`ResponseError::NoColumn`] listing the columns seen, [`ResponseError::Ambiguous`], a
/// magnitude's unit not allowed.
#[expect(
    clippy::type_complexity,
    reason = "a private helper's tuple of column indices"
)]
fn response_columns(
    header: &Header,
    stated: &[(ResponseColumn, String)],
) -> Result<
    (
        usize,
        (usize, usize, Option<(Magnitude, Option<ResponseUnit>)>),
    ),
    ResponseError,
> {
    let find = |role| column_of(header, role, stated);
    let no_column = |what: &'static str, roles: &[ResponseColumn]| ResponseError::NoColumn {
        what,
        key: roles[0].key(),
        names: roles
            .iter()
            .flat_map(|r| r.names().iter().copied())
            .collect(),
        columns: header.names(),
    };
    let frequency = find(ResponseColumn::Frequency)?
        .ok_or_else(|| no_column("frequency", &[ResponseColumn::Frequency]))?;
    let cartesian = (
        find(ResponseColumn::Real)?,
        find(ResponseColumn::Imaginary)?,
    );
    let polar = (
        find(ResponseColumn::Magnitude)?,
        find(ResponseColumn::Phase)?,
    );
    let pair = match (cartesian, polar) {
        ((Some(re), Some(im)), _) => Ok((re, im, None)),
        (_, (Some(mag), Some(phase))) => {
            Ok((mag, phase, Some(magnitude_of(&header.columns[mag])?)))
        }
        ((Some(_), None), _) => Err(no_column("imaginary part", &[ResponseColumn::Imaginary])),
        ((None, Some(_)), _) => Err(no_column("real part", &[ResponseColumn::Real])),
        (_, (Some(_), None)) => Err(no_column("phase", &[ResponseColumn::Phase])),
        (_, (None, _)) => Err(no_column(
            "response (real and imaginary parts, or magnitude and phase)",
            &[
                ResponseColumn::Magnitude,
                ResponseColumn::Phase,
                ResponseColumn::Real,
                ResponseColumn::Imaginary,
            ],
        )),
    }?;
    Ok((frequency, pair))
}

/// Reads the frequency response in `file`: the columns `stated` names (`(role, name)`), the
/// others guessed from their usual names; its unit `unit` when given (over the header's, with
/// a note where they differ), else the header's.
///
/// # Errors
/// [`ResponseError::NoColumn`] listing the columns seen, [`ResponseError::Ambiguous`], a unit
/// not allowed ([`ResponseError::Unit`]) or given nowhere ([`ResponseError::NoUnit`]), and the
/// rows' errors naming the line and column (a frequency that does not increase, a cell that is
/// no number).
pub fn read_response(
    file: &RecordFile,
    stated: &[(ResponseColumn, String)],
    unit: Option<ResponseUnit>,
) -> Result<ReadResponse, ResponseError> {
    let header = file.header();
    let mut notes = header.notes.clone();
    let (frequency, pair) = response_columns(header, stated)?;
    let (first, second, polar) = pair;
    let coherence = column_of(header, ResponseColumn::Coherence, stated)?;
    let header_response_unit = match polar {
        Some((_, unit)) => unit,
        None => {
            let read = |k: usize| {
                header_unit(&header.columns[k])
                    .map(|t| {
                        ResponseUnit::parse(t).map_err(|reason| ResponseError::Unit {
                            column: header.columns[k].name.clone(),
                            reason,
                        })
                    })
                    .transpose()
            };
            match (read(first)?, read(second)?) {
                (Some(a), Some(b)) if a != b => {
                    return Err(ResponseError::Unit {
                        column: header.columns[second].name.clone(),
                        reason: format!(
                            "its unit differs from `{}`'s: correct one",
                            header.columns[first].name
                        ),
                    });
                }
                (a, b) => a.or(b),
            }
        }
    };
    let unit = match (unit, header_response_unit) {
        (Some(given), Some(read)) if given != read => {
            notes.push(format!(
                "the response is read in the unit given, not in the header's ({})",
                header.columns[first].name
            ));
            given
        }
        (Some(given), _) => given,
        (None, Some(read)) => read,
        (None, None) => {
            return Err(ResponseError::NoUnit {
                columns: vec![
                    header.columns[first].name.clone(),
                    header.columns[second].name.clone(),
                ],
            });
        }
    };
    let f_factor = frequency_factor(&header.columns[frequency], &mut notes)?;
    let second_factor = match polar {
        Some(_) => phase_factor(&header.columns[second], &mut notes)?,
        None => 1.0,
    };
    let raw = |k: usize, factor: f64, increasing: Option<&'static str>| RawColumn {
        name: header.columns[k].name.clone(),
        index: k,
        factor,
        increasing,
    };
    let mut wanted = vec![
        raw(frequency, f_factor, Some("the frequency must increase")),
        raw(first, 1.0, None),
        raw(second, second_factor, None),
    ];
    wanted.extend(coherence.map(|k| raw(k, 1.0, None)));
    for w in &wanted {
        if header.columns.iter().filter(|c| c.name == w.name).count() > 1 {
            return Err(RecordError::DuplicateColumn(w.name.clone()).into());
        }
    }
    let mut columns = file.read_columns(&wanted)?.into_iter();
    let (Some(frequency_hz), Some(a), Some(b)) = (columns.next(), columns.next(), columns.next())
    else {
        return Err(RecordError::TooFewRows(0).into());
    };
    let response = a
        .iter()
        .zip(&b)
        .map(|(&a, &b)| {
            let h = match polar {
                None => Complex64::new(a, b),
                Some((Magnitude::Decibel, _)) => Complex64::from_polar(10f64.powf(a / 20.0), b),
                Some((Magnitude::Absolute, _)) => Complex64::from_polar(a, b),
            };
            h * unit.factor
        })
        .collect();
    Ok(ReadResponse {
        frequency_hz,
        response,
        unit,
        coherence: columns.next(),
        notes,
    })
}

/// A frequency response in the axis's linear terms: per ampere (or per volt) of the command, in
/// m, m/s or m/s², with the drive's sample time and the command's factor to force.
#[derive(Clone, Debug, PartialEq)]
pub struct AxisFrf {
    /// Each line's frequency \[Hz], increasing, below the Nyquist frequency.
    pub frequency_hz: Vec<f64>,
    /// The response at each line in m, m/s or m/s² per A (per V for a voltage command).
    pub response: Vec<Complex64>,
    /// The motor signal it ends at.
    pub output: GivenOutput,
    /// The coherence at each line, when the file holds one.
    pub coherence: Option<Vec<f64>>,
    /// The drive's sample time \[s].
    pub sample_time_s: f64,
    /// The command's kind and its factor to the axis's force (N/A or N/V).
    pub command: CommandScale,
    /// The reader's notes and the conversion's.
    pub notes: Vec<String>,
}

impl AxisFrf {
    /// What it is, in words: `a measured response of 241 lines to the motor's position (the
    /// drive sampled at 0.0005 s)`; the command line's and the window's heading.
    #[must_use]
    pub fn description(&self) -> String {
        format!(
            "a measured response of {} lines to the motor's {} (the drive sampled at {} s)",
            self.frequency_hz.len(),
            self.output.key(),
            self.sample_time_s
        )
    }
}

/// The response `read` in the axis's linear terms with `setup`: the sample time from its sample
/// rate (required, its Nyquist frequency above the last line), a share of the rated current
/// per ampere through the rated current, a rotary response through the transmission to a linear
/// axis (`s` m per motor rad: `H·s`, with the torque constant's force `kt/s`).
///
/// # Errors
/// [`ResponseError::NoSampleRate`], [`ResponseError::AboveNyquist`], [`ResponseError::Rotary`]
/// without a transmission to a linear axis, and the set-up's errors naming the field.
pub fn axis_response(read: ReadResponse, setup: &AxisSetup) -> Result<AxisFrf, ResponseError> {
    setup.check()?;
    let rate = setup.sample_rate_hz.ok_or(ResponseError::NoSampleRate)?;
    let last_hz = read.frequency_hz.last().copied().unwrap_or(0.0);
    if last_hz >= 0.5 * rate {
        return Err(ResponseError::AboveNyquist {
            last_hz,
            nyquist_hz: 0.5 * rate,
        });
    }
    let mut notes = read.notes;
    let column = "the response".to_owned();
    let (kind, per_unit) = match read.unit.command {
        Quantity::Voltage => (CommandKind::Voltage, 1.0),
        Quantity::RatedShare => {
            let rated = setup.rated_current_a.ok_or(AxisError::Missing {
                column: column.clone(),
                why: "is per share of the rated current",
                field: "rated_current_a",
            })?;
            (CommandKind::Current, 1.0 / rated)
        }
        _ => (CommandKind::Current, 1.0),
    };
    let (scale, per_radian) = if read.unit.rotary {
        match setup.transmission()? {
            Some((scale, AxisUnits::Linear, what)) => {
                notes.push(format!("the rotary response is read in m through {what}"));
                (scale, Some(scale))
            }
            _ => {
                return Err(ResponseError::Rotary {
                    unit: "per motor radian".to_owned(),
                });
            }
        }
    } else {
        match setup.transmission()? {
            Some((scale, AxisUnits::Linear, _)) if setup.torque_constant_nm_per_a.is_some() => {
                (1.0, Some(scale))
            }
            Some(_) => {
                return Err(AxisError::Conflict {
                    message: "the response is linear: a transmission (lead_m_per_rev, \
                              gear_ratio, pinion_radius_m) turns a rotary one into the axis's \
                              terms, or takes a torque constant to the axis"
                        .to_owned(),
                }
                .into());
            }
            None => (1.0, None),
        }
    };
    let force_per_unit = force_per_unit(setup, kind, AxisUnits::Linear, per_radian, &column)?;
    Ok(AxisFrf {
        frequency_hz: read.frequency_hz,
        response: read
            .response
            .iter()
            .map(|h| h * (scale * per_unit))
            .collect(),
        output: read.unit.output,
        coherence: read.coherence,
        sample_time_s: 1.0 / rate,
        command: CommandScale {
            kind,
            force_per_unit,
        },
        notes,
    })
}

#[cfg(test)]
mod tests;
