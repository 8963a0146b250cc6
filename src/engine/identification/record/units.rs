//! The units a record's column may be in: each [`Unit`] knows its [`Quantity`] (so that `mm`
//! cannot be given to a current) and its factor to the quantity's SI unit. The floor of the
//! reader: it knows no file, no column and no axis.
//!
//! Two units have no factor of their own: a sample index (`sample`), which needs the sample rate,
//! and encoder counts (`counts`), which need the encoder's scale; the axis's conversion supplies
//! them ([`super::AxisSetup`]). A share of the rated current (`%`, `‰`) is read as a fraction of
//! it (1 = the rated current).

use std::fmt;

use serde::{Deserialize, Serialize};
use thiserror::Error;

/// What a unit measures.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Quantity {
    /// Time (SI: s), or a sample index.
    Time,
    /// A linear position (SI: m).
    Length,
    /// A rotary position (SI: rad).
    Angle,
    /// Encoder counts: a length or an angle once the encoder's scale is known.
    Counts,
    /// A linear acceleration (SI: m/s²).
    Acceleration,
    /// An angular acceleration (SI: rad/s²).
    AngularAcceleration,
    /// A current command or measurement (SI: A).
    Current,
    /// A voltage command (SI: V).
    Voltage,
    /// A share of the motor's rated current (SI: the fraction, 1 = rated).
    RatedShare,
}

impl Quantity {
    /// Its name in a message: "a time", "a length", …
    #[must_use]
    pub fn noun(self) -> &'static str {
        match self {
            Self::Time => "a time",
            Self::Length => "a length",
            Self::Angle => "an angle",
            Self::Counts => "encoder counts",
            Self::Acceleration => "an acceleration",
            Self::AngularAcceleration => "an angular acceleration",
            Self::Current => "a current",
            Self::Voltage => "a voltage",
            Self::RatedShare => "a share of the rated current",
        }
    }
}

/// A unit of a record's column.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub enum Unit {
    /// Second.
    Second,
    /// Millisecond.
    Millisecond,
    /// Microsecond.
    Microsecond,
    /// A sample index (0, 1, 2, …): time once the sample rate is known.
    Sample,
    /// Metre.
    Metre,
    /// Millimetre.
    Millimetre,
    /// Micrometre.
    Micrometre,
    /// Nanometre.
    Nanometre,
    /// Radian.
    Radian,
    /// Milliradian.
    Milliradian,
    /// Degree.
    Degree,
    /// Revolution (2π rad).
    Revolution,
    /// Encoder counts: a length or an angle once the encoder's scale is known.
    Count,
    /// Metre per second squared.
    MetrePerSecondSquared,
    /// Millimetre per second squared.
    MillimetrePerSecondSquared,
    /// Standard gravity, 9.806 65 m/s² (an accelerometer's unit).
    Gravity,
    /// Radian per second squared.
    RadianPerSecondSquared,
    /// Ampere.
    Ampere,
    /// Milliampere.
    Milliampere,
    /// Microampere.
    Microampere,
    /// Volt.
    Volt,
    /// Millivolt.
    Millivolt,
    /// Per cent of the rated current.
    Percent,
    /// Per mille of the rated current.
    PerMille,
}

/// Every unit name a column may be given in, with the unit it stands for, grouped by quantity
/// (time, length, angle, counts, acceleration, current, voltage, share of the rated current).
/// Names are read without regard to case (`MM` is `mm`); micro is written `u` or `µ`. Besides
/// these, a header may spell a unit out (`sec`, `degrees`, `revs`, `cnt`, `m/s^2`, `pct`,
/// `permille`, …), and `si` names the SI unit of whichever quantity the column holds.
pub const UNIT_NAMES: [(&str, Unit); 33] = [
    ("s", Unit::Second),
    ("ms", Unit::Millisecond),
    ("us", Unit::Microsecond),
    ("µs", Unit::Microsecond),
    ("sample", Unit::Sample),
    ("m", Unit::Metre),
    ("mm", Unit::Millimetre),
    ("um", Unit::Micrometre),
    ("µm", Unit::Micrometre),
    ("nm", Unit::Nanometre),
    ("rad", Unit::Radian),
    ("mrad", Unit::Milliradian),
    ("deg", Unit::Degree),
    ("°", Unit::Degree),
    ("rev", Unit::Revolution),
    ("counts", Unit::Count),
    ("m/s2", Unit::MetrePerSecondSquared),
    ("m/s²", Unit::MetrePerSecondSquared),
    ("mm/s2", Unit::MillimetrePerSecondSquared),
    ("mm/s²", Unit::MillimetrePerSecondSquared),
    ("g", Unit::Gravity),
    ("rad/s2", Unit::RadianPerSecondSquared),
    ("rad/s²", Unit::RadianPerSecondSquared),
    ("A", Unit::Ampere),
    ("mA", Unit::Milliampere),
    ("uA", Unit::Microampere),
    ("µA", Unit::Microampere),
    ("V", Unit::Volt),
    ("mV", Unit::Millivolt),
    ("%", Unit::Percent),
    ("‰", Unit::PerMille),
    ("permille", Unit::PerMille),
    ("pct", Unit::Percent),
];

/// Spelled-out names a header may use, read like [`UNIT_NAMES`] but not listed in messages.
const SPELLED: [(&str, Unit); 24] = [
    ("sec", Unit::Second),
    ("second", Unit::Second),
    ("seconds", Unit::Second),
    ("msec", Unit::Millisecond),
    ("samples", Unit::Sample),
    ("meter", Unit::Metre),
    ("metre", Unit::Metre),
    ("meters", Unit::Metre),
    ("metres", Unit::Metre),
    ("radian", Unit::Radian),
    ("radians", Unit::Radian),
    ("degree", Unit::Degree),
    ("degrees", Unit::Degree),
    ("revs", Unit::Revolution),
    ("revolution", Unit::Revolution),
    ("revolutions", Unit::Revolution),
    ("turns", Unit::Revolution),
    ("count", Unit::Count),
    ("cnt", Unit::Count),
    ("cts", Unit::Count),
    ("inc", Unit::Count),
    ("increments", Unit::Count),
    ("amp", Unit::Ampere),
    ("volt", Unit::Volt),
];

/// A unit name that is not known, or that is not a unit of what the column holds.
#[derive(Clone, Debug, Error, PartialEq, Eq)]
pub enum UnitError {
    /// No unit has this name.
    #[error("unit `{name}` is not known (allowed: {})", allowed.join(", "))]
    Unknown {
        /// The name as given.
        name: String,
        /// The names the column may be given in.
        allowed: Vec<&'static str>,
    },
    /// The unit measures another quantity than the column holds.
    #[error(
        "unit `{name}` is {}, not a unit of {what} (allowed: {})",
        unit.quantity().noun(),
        allowed.join(", ")
    )]
    WrongQuantity {
        /// The name as given.
        name: String,
        /// The unit it names.
        unit: Unit,
        /// What the column holds, e.g. "the current command".
        what: &'static str,
        /// The names the column may be given in.
        allowed: Vec<&'static str>,
    },
}

impl Unit {
    /// The unit called `name`, of any quantity, read without regard to case; `None` when no unit
    /// has that name (`si` is none: it depends on the column).
    #[must_use]
    pub fn named(name: &str) -> Option<Self> {
        let wanted = normalised(name);
        UNIT_NAMES
            .iter()
            .chain(&SPELLED)
            .find(|(n, _)| normalised(n) == wanted)
            .map(|&(_, unit)| unit)
    }

    /// Its usual name (the first of [`UNIT_NAMES`] that names it).
    #[must_use]
    pub fn name(self) -> &'static str {
        UNIT_NAMES
            .iter()
            .find(|(_, u)| *u == self)
            .map_or("?", |(n, _)| n)
    }

    /// What it measures.
    #[must_use]
    pub fn quantity(self) -> Quantity {
        match self {
            Self::Second | Self::Millisecond | Self::Microsecond | Self::Sample => Quantity::Time,
            Self::Metre | Self::Millimetre | Self::Micrometre | Self::Nanometre => Quantity::Length,
            Self::Radian | Self::Milliradian | Self::Degree | Self::Revolution => Quantity::Angle,
            Self::Count => Quantity::Counts,
            Self::MetrePerSecondSquared | Self::MillimetrePerSecondSquared | Self::Gravity => {
                Quantity::Acceleration
            }
            Self::RadianPerSecondSquared => Quantity::AngularAcceleration,
            Self::Ampere | Self::Milliampere | Self::Microampere => Quantity::Current,
            Self::Volt | Self::Millivolt => Quantity::Voltage,
            Self::Percent | Self::PerMille => Quantity::RatedShare,
        }
    }

    /// The factor that turns a value in this unit into its quantity's SI unit (s, m, rad, m/s²,
    /// rad/s², A, V, the fraction of the rated current); `None` for a sample index and for
    /// encoder counts, whose scale the axis's set-up gives.
    #[must_use]
    pub fn factor(self) -> Option<f64> {
        Some(match self {
            Self::Sample | Self::Count => return None,
            Self::Second
            | Self::Metre
            | Self::Radian
            | Self::MetrePerSecondSquared
            | Self::RadianPerSecondSquared
            | Self::Ampere
            | Self::Volt => 1.0,
            Self::Millisecond
            | Self::Millimetre
            | Self::Milliradian
            | Self::MillimetrePerSecondSquared
            | Self::Milliampere
            | Self::Millivolt
            | Self::PerMille => 1e-3,
            Self::Microsecond | Self::Micrometre | Self::Microampere => 1e-6,
            Self::Nanometre => 1e-9,
            Self::Degree => std::f64::consts::PI / 180.0,
            Self::Revolution => std::f64::consts::TAU,
            Self::Gravity => 9.806_65,
            Self::Percent => 1e-2,
        })
    }

    /// Every unit, in [`UNIT_NAMES`]'s order, each once.
    pub fn all() -> impl Iterator<Item = Self> {
        UNIT_NAMES
            .iter()
            .enumerate()
            .filter(|(k, (_, u))| UNIT_NAMES[..*k].iter().all(|(_, v)| v != u))
            .map(|(_, (_, u))| *u)
    }
}

impl fmt::Display for Unit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A unit name as compared: lower case, micro written `µ`, squares written `2`, no spaces.
fn normalised(name: &str) -> String {
    // Lower case first: a capital micro (`ΜS`) lowers to the Greek `μ`, which is then `µ`.
    name.trim()
        .to_lowercase()
        .replace('μ', "µ")
        .replace(['²'], "2")
        .replace("^2", "2")
        .replace(' ', "")
}

/// The names, in [`UNIT_NAMES`]'s order, of the units `accepted` keeps.
pub(super) fn names_of(accepted: impl Fn(Unit) -> bool) -> Vec<&'static str> {
    UNIT_NAMES
        .iter()
        .filter(|(_, u)| accepted(*u))
        .map(|(n, _)| *n)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_listed_name_reads_as_its_unit_whatever_its_case() {
        for (name, unit) in UNIT_NAMES {
            assert_eq!(Unit::named(name), Some(unit), "`{name}`");
            assert_eq!(
                Unit::named(&name.to_uppercase()),
                Some(unit),
                "`{name}` in capitals"
            );
        }
        for (name, unit) in [
            ("μm", Unit::Micrometre),
            ("m/s^2", Unit::MetrePerSecondSquared),
            ("Degrees", Unit::Degree),
            ("cnt", Unit::Count),
            (" ms ", Unit::Millisecond),
        ] {
            assert_eq!(Unit::named(name), Some(unit), "`{name}`");
        }
        assert_eq!(Unit::named("lightyears"), None, "unknown");
        assert_eq!(Unit::named("si"), None, "si depends on the column");
    }

    #[test]
    fn each_unit_knows_its_quantity_and_its_factor_to_si() {
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-15 * b.abs();
        for (unit, quantity, factor) in [
            (Unit::Millisecond, Quantity::Time, 1e-3),
            (Unit::Millimetre, Quantity::Length, 1e-3),
            (Unit::Nanometre, Quantity::Length, 1e-9),
            (Unit::Degree, Quantity::Angle, std::f64::consts::PI / 180.0),
            (
                Unit::Revolution,
                Quantity::Angle,
                2.0 * std::f64::consts::PI,
            ),
            (Unit::Gravity, Quantity::Acceleration, 9.806_65),
            (Unit::Milliampere, Quantity::Current, 1e-3),
            (Unit::Volt, Quantity::Voltage, 1.0),
            (Unit::PerMille, Quantity::RatedShare, 1e-3),
            (Unit::Percent, Quantity::RatedShare, 1e-2),
        ] {
            assert_eq!(unit.quantity(), quantity, "{unit}");
            assert!(
                unit.factor().is_some_and(|f| close(f, factor)),
                "{unit}: {:?}",
                unit.factor()
            );
        }
        assert_eq!(Unit::Sample.factor(), None, "a sample needs the rate");
        assert_eq!(Unit::Count.factor(), None, "a count needs the scale");
        assert_eq!(Unit::all().count(), 24, "every unit once");
        assert!(
            Unit::all().all(|u| Unit::named(u.name()) == Some(u)),
            "every unit's name reads back"
        );
    }
}
