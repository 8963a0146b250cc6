//! The header of a record read as signals: each column's name split from its unit (`Time [s]`,
//! `Position (rad)`, `pos in mm`, `Strom / A`, `motor_pos_m`, or the units row), the usual names
//! of each signal recognised, and the column of each signal guessed or taken as stated. It reads
//! no number of the data.
//!
//! Names are compared without regard to case, spaces, underscores and punctuation, and words
//! such as `motor`, `actual` or `measured` are left out (`Motor Position`, `actual_position`
//! and `pos` are all the motor position). A reference or set-point column (`reference`, `ref`,
//! `setpoint`, `target`, `demand`) is no position. Where two columns could be a signal and
//! their units do not tell them apart, or a required one has none, the guess is refused with
//! the columns seen and the flag that names it. A column without a unit in its name or the
//! units row is read in SI, and a note says so: no unit is guessed silently.

use super::dialect::{Dialect, Sniffed, unbracketed};
use super::error::RecordError;
use super::signal::{Column, ColumnMapping, Signal, StatedColumn};
use super::units::Unit;

/// Words left out of a name before it is compared: they qualify the signal, not name it.
const FILLER: [&str; 10] = [
    "motor", "actual", "act", "measured", "meas", "feedback", "fb", "value", "val", "ist",
];

/// The usual names of the time, compared as the words of a name without filler, joined.
const TIME: [&str; 6] = ["t", "time", "timestamp", "zeit", "elapsed", "elapsedtime"];

/// The usual names of a sample index: time once the sample rate is known.
const SAMPLE: [&str; 11] = [
    "n",
    "k",
    "sample",
    "samples",
    "index",
    "idx",
    "samplenumber",
    "sampleindex",
    "samplenr",
    "sampleno",
    "nr",
];

/// The usual names of a linear (or unspecified) motor position.
const POSITION: [&str; 8] = [
    "position",
    "pos",
    "x",
    "x1",
    "encoder",
    "encoderposition",
    "encoderpos",
    "linearposition",
];

/// The usual names of a rotary motor position (read in rad when no unit is given).
const ANGLE: [&str; 7] = [
    "theta",
    "angle",
    "phi",
    "angularposition",
    "rotorposition",
    "rotorangle",
    "shaftangle",
];

/// The usual names of a current command or measurement.
const CURRENT: [&str; 17] = [
    "current",
    "i",
    "iq",
    "torquecurrent",
    "command",
    "setcurrent",
    "currentsetpoint",
    "currentreference",
    "currentref",
    "currentcommand",
    "iqref",
    "iqset",
    "iqsetpoint",
    "iqcommand",
    "drivecommand",
    "controlsignal",
    "strom",
];

/// The usual names of a voltage command (read in V when no unit is given).
const VOLTAGE: [&str; 6] = [
    "u",
    "uq",
    "voltage",
    "voltagecommand",
    "voltageref",
    "spannung",
];

/// The usual names of the load's position.
const LOAD: [&str; 10] = [
    "load",
    "loadposition",
    "loadpos",
    "x2",
    "loadx",
    "laser",
    "laserposition",
    "endeffector",
    "endeffectorposition",
    "toolposition",
];

/// The usual names of the load's acceleration.
const ACCELERATION: [&str; 9] = [
    "acc",
    "accel",
    "acceleration",
    "loadacceleration",
    "loadacc",
    "loadaccel",
    "a2",
    "accelerometer",
    "loadaccelerometer",
];

/// The usual names of a frequency-response experiment's excitation.
const EXCITATION: [&str; 7] = [
    "excitation",
    "exc",
    "excitationcurrent",
    "excitationsignal",
    "chirp",
    "multisine",
    "prbs",
];

/// One column of the header.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct HeaderColumn {
    /// The name as the file writes it (`Position [mm]`).
    pub name: String,
    /// The name without its unit (`Position`).
    pub base: String,
    /// The unit its name gives (`mm`), as written.
    pub named_unit: Option<String>,
    /// The unit the units row gives, as written.
    pub row_unit: Option<String>,
    /// The name's words without filler, joined and in lower case (`position`).
    key: String,
}

impl HeaderColumn {
    fn new(name: &str, row: Option<&str>) -> Self {
        let (base, named_unit) = split_unit(name);
        Self {
            name: name.to_owned(),
            key: key(&base),
            base,
            named_unit,
            row_unit: row
                .map(unbracketed)
                .filter(|u| !u.is_empty())
                .map(str::to_owned),
        }
    }

    /// Whether its name is one of `names` (compared as its words without filler, joined).
    pub(super) fn is(&self, names: &[&str]) -> bool {
        names.contains(&self.key.as_str())
    }

    /// The unit the header gives it for `signal`, if any.
    ///
    /// # Errors
    /// [`RecordError::Unit`] when a unit is unknown or of another quantity,
    /// [`RecordError::UnitsDisagree`] when the name and the units row differ.
    fn unit(&self, signal: Signal) -> Result<Option<Unit>, RecordError> {
        let read = |text: &Option<String>| {
            text.as_deref()
                .map(|t| signal.unit_named(t))
                .transpose()
                .map_err(|reason| RecordError::Unit {
                    column: self.name.clone(),
                    reason,
                })
        };
        let (named, row) = (read(&self.named_unit)?, read(&self.row_unit)?);
        match (named, row) {
            (Some(a), Some(b)) if a != b => Err(RecordError::UnitsDisagree {
                column: self.name.clone(),
                named: a.name().to_owned(),
                row: b.name().to_owned(),
            }),
            (a, b) => Ok(a.or(b)),
        }
    }

    /// The unit it is read in when the header gives none: a sample index for a sample name, rad
    /// for an angle's name, V for a voltage's, else the signal's SI unit.
    fn default_unit(&self, signal: Signal) -> Unit {
        match signal {
            Signal::Time if self.is(&SAMPLE) => Unit::Sample,
            Signal::MotorPosition if self.is(&ANGLE) => Unit::Radian,
            Signal::Command | Signal::Excitation if self.is(&VOLTAGE) => Unit::Volt,
            _ => signal.si(),
        }
    }
}

/// The header of a record: its columns and the dialect it was written in.
#[derive(Clone, Debug, PartialEq)]
pub struct Header {
    /// Its columns, in the file's order.
    pub columns: Vec<HeaderColumn>,
    /// The separator and decimal mark.
    pub dialect: Dialect,
    /// What was skipped or read in an unusual way (metadata lines, a units row, decimal
    /// commas).
    pub notes: Vec<String>,
    pub(super) sniffed: Sniffed,
}

impl Header {
    pub(super) fn of(sniffed: Sniffed) -> Self {
        let row = sniffed.units_row.clone().unwrap_or_default();
        Self {
            columns: sniffed
                .names
                .iter()
                .enumerate()
                .map(|(k, n)| HeaderColumn::new(n, row.get(k).map(String::as_str)))
                .collect(),
            dialect: sniffed.dialect,
            notes: sniffed.notes.clone(),
            sniffed,
        }
    }

    /// The columns' names, as the file writes them.
    #[must_use]
    pub fn names(&self) -> Vec<String> {
        self.columns.iter().map(|c| c.name.clone()).collect()
    }

    /// The column of `signal`: the one `stated` names (in its unit, else the header's, else
    /// SI), or the one the header's names give; with a note when its unit is SI for want of
    /// one, or the stated unit overrides the header's. `None` when an optional signal has no
    /// column.
    ///
    /// # Errors
    /// [`RecordError::MissingColumn`] for a stated name not in the header,
    /// [`RecordError::Ambiguous`] when two columns could be it, [`RecordError::NoColumn`] when
    /// a required signal has none, [`RecordError::DuplicateColumn`], and a unit's errors.
    pub fn column(
        &self,
        signal: Signal,
        stated: Option<&StatedColumn>,
    ) -> Result<Option<(Column, Option<String>)>, RecordError> {
        let index = match stated {
            Some(s) => self.named(&s.name)?,
            None => match self.guessed(signal)? {
                Some(k) => k,
                None if signal.required() => return Err(self.no_column(signal)),
                None => return Ok(None),
            },
        };
        let column = &self.columns[index];
        if self
            .columns
            .iter()
            .filter(|c| c.name == column.name)
            .count()
            > 1
        {
            return Err(RecordError::DuplicateColumn(column.name.clone()));
        }
        let from_header = column.unit(signal);
        let (unit, note) = match (stated.and_then(|s| s.unit), from_header) {
            (Some(unit), Ok(Some(header))) if header != unit => (
                unit,
                Some(format!(
                    "`{}` is read in {unit} as stated, not in the header's {header}",
                    column.name
                )),
            ),
            (Some(unit), _) => (unit, None),
            (None, Ok(Some(header))) => (header, None),
            (None, Ok(None)) => {
                let unit = column.default_unit(signal);
                let note = (unit != Unit::Sample).then(|| {
                    format!(
                        "`{}` has no unit in the header: read as {unit}",
                        column.name
                    )
                });
                (unit, note)
            }
            (None, Err(e)) => return Err(e),
        };
        Ok(Some((
            Column {
                name: column.name.clone(),
                unit,
            },
            note,
        )))
    }

    /// The mapping of every signal: `stated` columns as named, the others guessed; the ones in
    /// `needed` (besides time and motor position) required. Returns it with the notes the user
    /// is to read (the header's and each column's).
    ///
    /// # Errors
    /// As [`Header::column`], and [`RecordError::NoColumn`] for a needed signal without column.
    pub fn mapping(
        &self,
        stated: &[(Signal, StatedColumn)],
        needed: &[Signal],
    ) -> Result<(ColumnMapping, Vec<String>), RecordError> {
        let mut notes = self.notes.clone();
        let mut columns = Vec::with_capacity(Signal::ALL.len());
        for signal in Signal::ALL {
            let given = stated.iter().find(|(s, _)| *s == signal).map(|(_, c)| c);
            let column = match self.column(signal, given)? {
                Some((column, note)) => {
                    notes.extend(note);
                    Some(column)
                }
                None if needed.contains(&signal) => return Err(self.no_column(signal)),
                None => None,
            };
            columns.push(column);
        }
        let mut columns = columns.into_iter();
        let mut next = || columns.next().flatten();
        let (Some(time), Some(motor_position)) = (next(), next()) else {
            return Err(self.no_column(Signal::MotorPosition));
        };
        Ok((
            ColumnMapping {
                time,
                motor_position,
                current: next(),
                load_position: next(),
                load_acceleration: next(),
                excitation: next(),
            },
            notes,
        ))
    }

    /// The refusal for `signal` without a column, with the columns seen.
    #[must_use]
    pub fn no_column(&self, signal: Signal) -> RecordError {
        RecordError::NoColumn {
            signal: signal.label(),
            own: signal.own_name(),
            flag: signal.flag(),
            columns: self.names(),
        }
    }

    /// The column named `name`: exactly, else the one whose name without its unit is `name`.
    pub(super) fn named(&self, name: &str) -> Result<usize, RecordError> {
        self.columns
            .iter()
            .position(|c| c.name == name)
            .or_else(|| {
                let mut bases = (0..self.columns.len())
                    .filter(|&k| self.columns[k].base.eq_ignore_ascii_case(name.trim()));
                bases.next().filter(|_| bases.next().is_none())
            })
            .ok_or_else(|| RecordError::MissingColumn {
                column: name.to_owned(),
                columns: self.names(),
            })
    }

    /// The one column whose name is the signal's (for time, a sample index when no column is
    /// time); where several are, the one whose unit fits the signal.
    fn guessed(&self, signal: Signal) -> Result<Option<usize>, RecordError> {
        let names: &[&[&str]] = match signal {
            Signal::Time => &[&TIME],
            Signal::MotorPosition => &[&POSITION, &ANGLE],
            Signal::Command => &[&CURRENT, &VOLTAGE],
            Signal::LoadPosition => &[&LOAD],
            Signal::LoadAcceleration => &[&ACCELERATION],
            Signal::Excitation => &[&EXCITATION],
        };
        let matching = |names: &[&[&str]]| -> Vec<usize> {
            (0..self.columns.len())
                .filter(|&k| names.iter().any(|n| self.columns[k].is(n)))
                .collect()
        };
        let mut found = matching(names);
        if found.is_empty() && signal == Signal::Time {
            found = matching(&[&SAMPLE]);
        }
        if found.len() > 1 {
            let fitting: Vec<usize> = found
                .iter()
                .copied()
                .filter(|&k| self.columns[k].unit(signal).is_ok())
                .collect();
            if fitting.len() == 1 {
                found = fitting;
            }
        }
        match found.as_slice() {
            [] => Ok(None),
            [one] => Ok(Some(*one)),
            many => Err(RecordError::Ambiguous {
                signal: signal.label(),
                flag: signal.flag(),
                candidates: many.iter().map(|&k| self.columns[k].name.clone()).collect(),
            }),
        }
    }
}

/// A column's name split into its base and the unit it gives: `Time [s]`, `Position (rad)`,
/// `pos in mm`, `Strom / A`, or a suffix `_mm`, `_rad`, `_m_s2` (`m/s2`). Brackets give a unit
/// whatever they hold (an unknown one is refused when the column is used); the other forms
/// only a known unit.
fn split_unit(name: &str) -> (String, Option<String>) {
    let trimmed = name.trim();
    for (open, close) in [('[', ']'), ('(', ')'), ('{', '}')] {
        if let Some(inner) = trimmed.strip_suffix(close)
            && let Some(k) = inner.rfind(open)
            && !inner[..k].trim().is_empty()
        {
            return (
                inner[..k].trim().to_owned(),
                Some(inner[k + open.len_utf8()..].trim().to_owned()),
            );
        }
    }
    for separator in [" in ", " / "] {
        if let Some((base, unit)) = trimmed.rsplit_once(separator)
            && !base.trim().is_empty()
            && Unit::named(unit).is_some()
        {
            return (base.trim().to_owned(), Some(unit.trim().to_owned()));
        }
    }
    let parts: Vec<&str> = trimmed.split('_').collect();
    for take in (1..parts.len().min(4)).rev() {
        let unit = parts[parts.len() - take..].join("/");
        if Unit::named(&unit).is_some() {
            return (parts[..parts.len() - take].join("_"), Some(unit));
        }
    }
    (trimmed.to_owned(), None)
}

/// A name's words (split at anything not a letter or digit and where a lower-case letter meets
/// a capital), in lower case, without filler words (unless nothing else is left), joined.
fn key(base: &str) -> String {
    let mut words: Vec<String> = Vec::new();
    let mut word = String::new();
    let mut previous_lower = false;
    for c in base.chars() {
        if !c.is_alphanumeric() {
            if !word.is_empty() {
                words.push(std::mem::take(&mut word));
            }
            previous_lower = false;
            continue;
        }
        if c.is_uppercase() && previous_lower && !word.is_empty() {
            words.push(std::mem::take(&mut word));
        }
        previous_lower = c.is_lowercase();
        word.extend(c.to_lowercase());
    }
    if !word.is_empty() {
        words.push(word);
    }
    let kept: Vec<&String> = words
        .iter()
        .filter(|w| !FILLER.contains(&w.as_str()))
        .collect();
    if kept.is_empty() {
        words.concat()
    } else {
        kept.into_iter().map(String::as_str).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::super::dialect::sniff;
    use super::super::units::UnitError;
    use super::*;

    /// The allowed names of a signal's units, as a message lists them.
    fn allowed(signal: Signal) -> Vec<&'static str> {
        match signal.unit_named("?") {
            Err(UnitError::Unknown { allowed, .. }) => allowed,
            _ => Vec::new(),
        }
    }

    fn header(text: &str) -> Header {
        Header::of(sniff(text.as_bytes(), true, None).expect("sniffs"))
    }

    #[test]
    fn names_split_from_their_units_in_every_usual_form() {
        for (name, base, unit) in [
            ("Time [s]", "Time", Some("s")),
            ("Position (rad)", "Position", Some("rad")),
            ("pos in mm", "pos", Some("mm")),
            ("Strom / A", "Strom", Some("A")),
            ("motor_pos_m", "motor_pos", Some("m")),
            ("load_acc_m_s2", "load_acc", Some("m/s2")),
            ("theta_deg", "theta", Some("deg")),
            ("i_q", "i_q", None),
            ("Current (filtered)", "Current", Some("filtered")),
            ("Time in motion", "Time in motion", None),
            ("x1", "x1", None),
        ] {
            let (b, u) = split_unit(name);
            assert_eq!(
                (b.as_str(), u.as_deref()),
                (base, unit),
                "`{name}` splits into its base and unit"
            );
        }
        for (base, k) in [
            ("Motor Position", "position"),
            ("actual_position", "position"),
            ("MotorPos", "pos"),
            ("i_q", "iq"),
            ("Load position", "loadposition"),
            ("Motor", "motor"),
        ] {
            assert_eq!(key(base), k, "`{base}`");
        }
    }

    #[test]
    fn the_usual_names_are_guessed_and_a_reference_is_not_a_position() {
        let h = header(
            "Time [s],Reference [mm],Position [mm],Load position [mm],Current [A],Excitation [A]\n\
             0,0,0,0,0,0\n",
        );
        let (mapping, notes) = h.mapping(&[], &[]).expect("guessed");
        assert_eq!(mapping.time.unit, Unit::Second, "s");
        assert_eq!(
            (
                mapping.motor_position.name.as_str(),
                mapping.motor_position.unit
            ),
            ("Position [mm]", Unit::Millimetre),
            "the position in mm, not the reference"
        );
        assert_eq!(
            mapping.load_position.map(|c| c.unit),
            Some(Unit::Millimetre),
            "load in mm"
        );
        assert_eq!(
            mapping.current.map(|c| c.name),
            Some("Current [A]".to_owned()),
            "current"
        );
        assert_eq!(
            mapping.excitation.map(|c| c.name),
            Some("Excitation [A]".to_owned()),
            "excitation"
        );
        assert!(notes.is_empty(), "every unit given: {notes:?}");
    }

    #[test]
    fn the_workbenchs_own_records_are_guessed_without_a_note() {
        for text in [
            "t_s,ref_pos_m,ref_vel_m_s,motor_pos_m,motor_vel_m_s,load_pos_m,load_vel_m_s,current_a\n0,0,0,0,0,0,0,0\n",
            "t_s,excitation_a,current_a,motor_pos_m,load_pos_m,load_acc_m_s2\n0,0,0,0,0,0\n",
        ] {
            let (m, notes) = header(text).mapping(&[], &[]).expect("guessed");
            assert_eq!(
                (m.time.name.as_str(), m.motor_position.name.as_str()),
                ("t_s", "motor_pos_m"),
                "{text}"
            );
            assert_eq!(
                m.current.map(|c| c.name),
                Some("current_a".to_owned()),
                "{text}"
            );
            assert_eq!(
                m.load_position.map(|c| c.name),
                Some("load_pos_m".to_owned()),
                "{text}"
            );
            assert!(notes.is_empty(), "{notes:?}");
        }
    }

    #[test]
    fn a_column_without_unit_is_si_and_a_note_says_so() {
        let h = header("time,pos,u\n0,0,0\n");
        let (m, notes) = h.mapping(&[], &[]).expect("guessed");
        assert_eq!(m.time.unit, Unit::Second, "time alone is time in s");
        assert_eq!(
            m.current.map(|c| c.unit),
            Some(Unit::Volt),
            "u is a voltage"
        );
        assert_eq!(
            notes,
            [
                "`time` has no unit in the header: read as s",
                "`pos` has no unit in the header: read as m",
                "`u` has no unit in the header: read as V"
            ],
            "each said"
        );
    }

    #[test]
    fn two_candidates_or_none_are_refused_listing_the_columns_and_the_flag() {
        let h = header("t,pos,theta,i\n0,0,0,0\n");
        let err = h.mapping(&[], &[]).expect_err("two positions");
        assert_eq!(
            err.to_string(),
            "2 columns could be the motor position: `pos`, `theta`; name one with --position \
             NAME[:UNIT]",
            "lists them"
        );
        let h = header("Time [s],Reference [mm],Foo [A]\n0,0,0\n");
        let err = h.mapping(&[], &[]).expect_err("no position");
        assert_eq!(
            err.to_string(),
            "column `motor_pos_m` is not in the header, nor another motor position column among \
             `Time [s]`, `Reference [mm]`, `Foo [A]`: name it with --position NAME[:UNIT]",
            "lists the columns"
        );
        let stated = StatedColumn::parse(Signal::MotorPosition, "Reference:mm").expect("reads");
        let (m, _) = h
            .mapping(&[(Signal::MotorPosition, stated)], &[])
            .expect("named by its base name");
        assert_eq!(m.motor_position.name, "Reference [mm]", "the stated column");
        let h = header("Time [s],x [mm],Foo [A]\n0,0,0\n");
        let err = h
            .mapping(&[], &[Signal::Command])
            .expect_err("Foo is no command");
        assert!(
            err.to_string().ends_with(
                "nor another command (current or voltage) column among `Time [s]`, `x [mm]`, \
                 `Foo [A]`: name it with --current NAME[:UNIT]"
            ),
            "{err}"
        );
    }

    #[test]
    fn the_units_row_gives_the_units_and_must_agree_with_the_names() {
        let h = header("t;x;i\nms;mm;mA\n0;0;0\n1;1;1\n");
        let (m, notes) = h.mapping(&[], &[]).expect("guessed");
        assert_eq!(
            (
                m.time.unit,
                m.motor_position.unit,
                m.current.map(|c| c.unit)
            ),
            (Unit::Millisecond, Unit::Millimetre, Some(Unit::Milliampere)),
            "from the units row"
        );
        assert_eq!(notes, ["the units row on line 2 read"], "said");
        let h = header("t [s];x [mm];i\nms;mm;A\n0;0;0\n1;1;1\n");
        assert_eq!(
            h.mapping(&[], &[]).expect_err("s against ms").to_string(),
            "column `t [s]`: its name says s, the units row ms: correct one",
            "names the column"
        );
    }

    #[test]
    fn a_unit_of_another_quantity_in_the_header_is_refused() {
        let h = header("t [s],Position [A]\n0,0\n");
        let err = h
            .mapping(&[], &[])
            .expect_err("a current unit on a position");
        assert_eq!(
            err,
            RecordError::Unit {
                column: "Position [A]".to_owned(),
                reason: UnitError::WrongQuantity {
                    name: "A".to_owned(),
                    unit: Unit::Ampere,
                    what: "the motor position",
                    allowed: allowed(Signal::MotorPosition),
                },
            },
            "names the column and the quantity"
        );
        // Of two names, the one whose unit fits is taken.
        let h = header("Time [s],T [°C],x [mm]\n0,0,0\n");
        let (m, _) = h.mapping(&[], &[]).expect("the unit tells them apart");
        assert_eq!(m.time.name, "Time [s]", "the time, not the temperature");
    }

    #[test]
    fn a_sample_index_is_time_in_samples() {
        let h = header("n,pos [mm]\n0,0\n1,1\n");
        let (m, notes) = h.mapping(&[], &[]).expect("guessed");
        assert_eq!(
            (m.time.name.as_str(), m.time.unit),
            ("n", Unit::Sample),
            "an index"
        );
        assert!(notes.is_empty(), "{notes:?}");
        let h = header("Time [s],n,pos [mm]\n0,0,0\n");
        assert_eq!(
            h.mapping(&[], &[]).expect("time").0.time.name,
            "Time [s]",
            "time before an index"
        );
    }
}
