//! The signals a record may hold ([`Signal`]: time, motor position, the drive's command, load
//! position, load acceleration, excitation), the units each accepts, and a mapping of header
//! columns to them ([`ColumnMapping`]), as plain data a front end can remember per header. It
//! reads no file and guesses nothing: that is `header`.
//!
//! A mapping stored before units knew their quantity (`unit: Si`, `Milli`, `Micro`, `Gravity`)
//! still loads: each is read as that prefix of its signal's SI unit.

use serde::{Deserialize, Serialize};

use super::units::{Quantity, Unit, UnitError, names_of};

/// A signal of a record.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Signal {
    /// Time, or a sample index with a stated sample rate. Required.
    Time,
    /// The motor's position: linear (m, mm, …), rotary (rad, deg, rev) or encoder counts.
    /// Required.
    MotorPosition,
    /// The drive's command: a current (A, mA), a voltage (V) or a share of the rated current
    /// (%, ‰).
    Command,
    /// The load's position (a laser sensor, a second encoder), on the load's side of the
    /// transmission.
    LoadPosition,
    /// The load's acceleration (an accelerometer).
    LoadAcceleration,
    /// The excitation added to the current reference of a frequency-response experiment.
    Excitation,
}

impl Signal {
    /// Every signal, in a mapping's order.
    pub const ALL: [Self; 6] = [
        Self::Time,
        Self::MotorPosition,
        Self::Command,
        Self::LoadPosition,
        Self::LoadAcceleration,
        Self::Excitation,
    ];

    /// Its name in a message or a window.
    #[must_use]
    pub fn label(self) -> &'static str {
        match self {
            Self::Time => "time",
            Self::MotorPosition => "motor position",
            Self::Command => "command (current or voltage)",
            Self::LoadPosition => "load position",
            Self::LoadAcceleration => "load acceleration",
            Self::Excitation => "excitation",
        }
    }

    /// The command line's flag that names its column (`--position NAME[:UNIT]`).
    #[must_use]
    pub fn flag(self) -> &'static str {
        match self {
            Self::Time => "time",
            Self::MotorPosition => "position",
            Self::Command => "current",
            Self::LoadPosition => "load",
            Self::LoadAcceleration => "load-acceleration",
            Self::Excitation => "excitation",
        }
    }

    /// Its column's name in the workbench's own records (`simulate --csv`, `excite --simulate`).
    #[must_use]
    pub fn own_name(self) -> &'static str {
        match self {
            Self::Time => "t_s",
            Self::MotorPosition => "motor_pos_m",
            Self::Command => "current_a",
            Self::LoadPosition => "load_pos_m",
            Self::LoadAcceleration => "load_acc_m_s2",
            Self::Excitation => "excitation_a",
        }
    }

    /// Whether every record needs it.
    #[must_use]
    pub fn required(self) -> bool {
        matches!(self, Self::Time | Self::MotorPosition)
    }

    /// Whether its column may be in a unit of `quantity`.
    #[must_use]
    pub fn accepts(self, quantity: Quantity) -> bool {
        use Quantity as Q;
        match self {
            Self::Time => quantity == Q::Time,
            Self::MotorPosition | Self::LoadPosition => {
                matches!(quantity, Q::Length | Q::Angle | Q::Counts)
            }
            Self::Command => matches!(quantity, Q::Current | Q::Voltage | Q::RatedShare),
            // Added to the command, or the position set-point a closed loop follows.
            Self::Excitation => matches!(
                quantity,
                Q::Current | Q::Voltage | Q::RatedShare | Q::Length | Q::Angle | Q::Counts
            ),
            Self::LoadAcceleration => {
                matches!(quantity, Q::Acceleration | Q::AngularAcceleration)
            }
        }
    }

    /// Its SI unit when its column names none: s, m, A, m, m/s², A.
    #[must_use]
    pub fn si(self) -> Unit {
        match self {
            Self::Time => Unit::Second,
            Self::MotorPosition | Self::LoadPosition => Unit::Metre,
            Self::Command | Self::Excitation => Unit::Ampere,
            Self::LoadAcceleration => Unit::MetrePerSecondSquared,
        }
    }

    /// Every unit its column may be in, in [`UNIT_NAMES`](super::UNIT_NAMES)'s order.
    #[must_use]
    pub fn units(self) -> Vec<Unit> {
        Unit::all().filter(|u| self.accepts(u.quantity())).collect()
    }

    /// The units its column may be in that need nothing the file cannot say and keep the axis
    /// linear: no sample index, encoder counts, angle, voltage or share of the rated current
    /// (what a window without the axis's set-up reads).
    #[must_use]
    pub fn linear_units(self) -> Vec<Unit> {
        use Quantity as Q;
        self.units()
            .into_iter()
            .filter(|u| {
                u.factor().is_some()
                    && matches!(
                        u.quantity(),
                        Q::Time | Q::Length | Q::Acceleration | Q::Current
                    )
            })
            .collect()
    }

    /// The unit called `name` for this signal's column (`si`: its SI unit).
    ///
    /// # Errors
    /// [`UnitError::Unknown`] for a name no unit has, [`UnitError::WrongQuantity`] for a unit of
    /// another quantity (`mm` for a current); both list the names allowed.
    pub fn unit_named(self, name: &str) -> Result<Unit, UnitError> {
        if name.trim().eq_ignore_ascii_case("si") {
            return Ok(self.si());
        }
        let allowed = || names_of(|u| self.accepts(u.quantity()));
        match Unit::named(name) {
            Some(unit) if self.accepts(unit.quantity()) => Ok(unit),
            Some(unit) => Err(UnitError::WrongQuantity {
                name: name.trim().to_owned(),
                unit,
                what: self.what(),
                allowed: allowed(),
            }),
            None => Err(UnitError::Unknown {
                name: name.trim().to_owned(),
                allowed: allowed(),
            }),
        }
    }

    /// What its column holds, in a message ("the motor position").
    pub(super) fn what(self) -> &'static str {
        match self {
            Self::Time => "the time",
            Self::MotorPosition => "the motor position",
            Self::Command => "the command",
            Self::LoadPosition => "the load position",
            Self::LoadAcceleration => "the load acceleration",
            Self::Excitation => "the excitation",
        }
    }
}

/// One mapped column: its name in the header and its unit.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Column {
    /// The header name of the column, as the file writes it.
    pub name: String,
    /// The unit its values are in.
    pub unit: Unit,
}

/// A column named by the user (`--position NAME[:UNIT]`, a window's choice): its name, and its
/// unit when stated (else the header's, or SI with a note).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct StatedColumn {
    /// The header name.
    pub name: String,
    /// The unit, when stated.
    pub unit: Option<Unit>,
}

impl StatedColumn {
    /// Reads `NAME` or `NAME:UNIT` (the unit after the last `:`) for `signal`'s column.
    ///
    /// # Errors
    /// [`UnitError`] when the unit is unknown or not one of the signal's.
    pub fn parse(signal: Signal, spec: &str) -> Result<Self, UnitError> {
        Ok(match spec.rsplit_once(':') {
            Some((name, unit)) => Self {
                name: name.to_owned(),
                unit: Some(signal.unit_named(unit)?),
            },
            None => Self {
                name: spec.to_owned(),
                unit: None,
            },
        })
    }
}

/// Which columns hold which signal. Time and motor position are required.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(from = "StoredMapping")]
pub struct ColumnMapping {
    /// Time (or a sample index).
    pub time: Column,
    /// Motor position.
    pub motor_position: Column,
    /// The drive's command (a current, a voltage or a share of the rated current), if recorded.
    pub current: Option<Column>,
    /// Load position (e.g. a laser sensor), if recorded.
    pub load_position: Option<Column>,
    /// Load acceleration (an accelerometer), if recorded.
    pub load_acceleration: Option<Column>,
    /// The excitation added to the current reference of a frequency-response experiment, if
    /// recorded.
    pub excitation: Option<Column>,
}

impl ColumnMapping {
    /// The column mapped to `signal`, if any.
    #[must_use]
    pub fn column(&self, signal: Signal) -> Option<&Column> {
        match signal {
            Signal::Time => Some(&self.time),
            Signal::MotorPosition => Some(&self.motor_position),
            Signal::Command => self.current.as_ref(),
            Signal::LoadPosition => self.load_position.as_ref(),
            Signal::LoadAcceleration => self.load_acceleration.as_ref(),
            Signal::Excitation => self.excitation.as_ref(),
        }
    }
}

/// A mapping as stored, in today's units or the prefixes of before.
#[derive(Deserialize)]
struct StoredMapping {
    time: StoredColumn,
    motor_position: StoredColumn,
    current: Option<StoredColumn>,
    load_position: Option<StoredColumn>,
    load_acceleration: Option<StoredColumn>,
    #[serde(default)]
    excitation: Option<StoredColumn>,
}

/// A column as stored.
#[derive(Deserialize)]
struct StoredColumn {
    name: String,
    unit: StoredUnit,
}

/// A unit as stored: today's, or a prefix of the signal's SI unit as stored before.
#[derive(Deserialize)]
#[serde(untagged)]
enum StoredUnit {
    Unit(Unit),
    Prefix(Prefix),
}

/// The units a mapping was stored in before units knew their quantity.
#[derive(Deserialize)]
enum Prefix {
    Si,
    Milli,
    Micro,
}

impl StoredColumn {
    fn of(self, signal: Signal) -> Column {
        let unit = match self.unit {
            StoredUnit::Unit(unit) => unit,
            StoredUnit::Prefix(prefix) => {
                let scaled = match prefix {
                    Prefix::Si => 1.0,
                    Prefix::Milli => 1e-3,
                    Prefix::Micro => 1e-6,
                };
                let si = signal.si();
                signal
                    .units()
                    .into_iter()
                    .find(|u| {
                        u.quantity() == si.quantity()
                            && u.factor().is_some_and(|f| (f - scaled).abs() < 1e-18)
                    })
                    .unwrap_or(si)
            }
        };
        Column {
            name: self.name,
            unit,
        }
    }
}

impl From<StoredMapping> for ColumnMapping {
    fn from(stored: StoredMapping) -> Self {
        let optional = |c: Option<StoredColumn>, s| c.map(|c| c.of(s));
        Self {
            time: stored.time.of(Signal::Time),
            motor_position: stored.motor_position.of(Signal::MotorPosition),
            current: optional(stored.current, Signal::Command),
            load_position: optional(stored.load_position, Signal::LoadPosition),
            load_acceleration: optional(stored.load_acceleration, Signal::LoadAcceleration),
            excitation: optional(stored.excitation, Signal::Excitation),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_unit_of_another_quantity_is_refused_naming_what_the_column_holds() {
        let err = Signal::Command.unit_named("mm").expect_err("a length");
        assert_eq!(
            err.to_string(),
            "unit `mm` is a length, not a unit of the command (allowed: A, mA, uA, µA, V, mV, \
             %, ‰, permille, pct)",
            "names the quantities"
        );
        let err = Signal::Time.unit_named("lightyears").expect_err("unknown");
        assert!(
            err.to_string()
                .starts_with("unit `lightyears` is not known (allowed: s, ms, us, µs, sample)"),
            "{err}"
        );
        assert_eq!(
            Signal::MotorPosition.unit_named("si"),
            Ok(Unit::Metre),
            "si"
        );
        assert_eq!(
            Signal::MotorPosition.unit_named("deg"),
            Ok(Unit::Degree),
            "a rotary position"
        );
        let stated = StatedColumn::parse(Signal::Command, "iq:mA").expect("reads");
        assert_eq!(
            stated,
            StatedColumn {
                name: "iq".to_owned(),
                unit: Some(Unit::Milliampere)
            },
            "NAME:UNIT"
        );
        assert!(
            StatedColumn::parse(Signal::MotorPosition, "pos:A").is_err(),
            "a current for a position"
        );
    }

    #[test]
    fn a_mapping_stored_with_the_former_prefixes_loads_in_each_signals_units() {
        let stored = "(time: (name: \"time\", unit: Milli), motor_position: (name: \"pos\", \
                      unit: Micro), current: Some((name: \"iq\", unit: Si)), load_position: \
                      None, load_acceleration: Some((name: \"acc\", unit: Gravity)))";
        let mapping: ColumnMapping = ron::from_str(stored).expect("the former state loads");
        assert_eq!(mapping.time.unit, Unit::Millisecond, "ms");
        assert_eq!(mapping.motor_position.unit, Unit::Micrometre, "µm");
        assert_eq!(mapping.current.map(|c| c.unit), Some(Unit::Ampere), "A");
        assert_eq!(
            mapping.load_acceleration.map(|c| c.unit),
            Some(Unit::Gravity),
            "g"
        );
        assert_eq!(mapping.excitation, None, "absent then");
        let written = ColumnMapping {
            time: Column {
                name: "n".to_owned(),
                unit: Unit::Sample,
            },
            motor_position: Column {
                name: "theta".to_owned(),
                unit: Unit::Degree,
            },
            current: Some(Column {
                name: "u".to_owned(),
                unit: Unit::Volt,
            }),
            load_position: None,
            load_acceleration: None,
            excitation: None,
        };
        let text = ron::to_string(&written).expect("writes");
        assert_eq!(
            ron::from_str::<ColumnMapping>(&text).expect("reads back"),
            written,
            "round trip: {text}"
        );
    }
}
