//! The unit of a measured frequency response ([`ResponseUnit`]: `mm/A`, `m/s/A`, `rad/s2/A`,
//! `um/V`, `mm/%`, …) and the motor signal it ends at ([`GivenOutput`]: position, speed or
//! acceleration). It reads no file: that is `response`.

use super::units::{Quantity, Unit};

/// The motor signal a given response ends at, per ampere of the current command.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum GivenOutput {
    /// The motor position [m/A] (a compliance).
    #[default]
    Position,
    /// The motor speed [m/s/A] (a mobility): divided by `jω` to the position.
    Speed,
    /// The motor acceleration [m/s²/A] (an accelerance): divided by `−ω²` to the position.
    Acceleration,
}

impl GivenOutput {
    /// Every output, in the order a front end offers them.
    pub const ALL: [Self; 3] = [Self::Position, Self::Speed, Self::Acceleration];

    /// The key the command line takes (`--frf-output KEY`).
    #[must_use]
    pub fn key(self) -> &'static str {
        match self {
            Self::Position => "position",
            Self::Speed => "speed",
            Self::Acceleration => "acceleration",
        }
    }

    /// The unit of the response, in the axis's linear terms.
    #[must_use]
    pub fn unit(self) -> &'static str {
        match self {
            Self::Position => "m/A",
            Self::Speed => "m/s/A",
            Self::Acceleration => "m/s²/A",
        }
    }

    /// The output whose key is `key`, when one is.
    #[must_use]
    pub fn from_key(key: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|o| o.key() == key)
    }
}

/// The unit of a frequency response: the motor signal it ends at (position, speed or
/// acceleration), whether linear or rotary, and the drive command it is per (A, V or a share
/// of the rated current), e.g. `mm/A`, `m/s/A`, `rad/s2/A`, `um/V`, `deg/%`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ResponseUnit {
    /// The motor signal it ends at.
    pub output: GivenOutput,
    /// A rotary response (rad, deg, … per command) rather than a linear one.
    pub rotary: bool,
    /// What the command is: a current, a voltage or a share of the rated current.
    pub command: Quantity,
    /// The factor from the unit to SI: m (or rad) per s⁰, s or s² per A, V or the fraction of
    /// the rated current.
    pub factor: f64,
}

impl ResponseUnit {
    /// The unit named `text` (`mm/A`, `m/s/A`, `m/s2/A`, `m/s²/A`, `rad/A`, `deg/A`, `um/V`,
    /// `mm/%`, …), else why not.
    ///
    /// # Errors
    /// A message naming what is not understood and what is allowed.
    pub fn parse(text: &str) -> Result<Self, String> {
        let normal = text.trim().replace("^2", "2").replace('²', "2");
        let refuse = |why: &str| {
            format!(
                "`{text}` {why} (allowed: a length or an angle (m, mm, um, rad, mrad, deg, rev), \
                 then /s for a speed or /s2 for an acceleration, then /A, /mA, /V, /mV, /% or /‰, \
                 e.g. mm/A, m/s/A, rad/s2/A)"
            )
        };
        let Some((signal, per)) = normal.rsplit_once('/') else {
            return Err(refuse("is no response per command unit"));
        };
        let per = Unit::named(per)
            .filter(|u| {
                matches!(
                    u.quantity(),
                    Quantity::Current | Quantity::Voltage | Quantity::RatedShare
                )
            })
            .ok_or_else(|| refuse("is not per a current, a voltage or a share of rated current"))?;
        let (base, output) = if let Some(base) = signal.strip_suffix("/s2") {
            (base, GivenOutput::Acceleration)
        } else if let Some(base) = signal.strip_suffix("/s") {
            (base, GivenOutput::Speed)
        } else {
            (signal, GivenOutput::Position)
        };
        let unit = Unit::named(base)
            .filter(|u| matches!(u.quantity(), Quantity::Length | Quantity::Angle))
            .ok_or_else(|| refuse("does not start with a length or an angle"))?;
        let (Some(num), Some(den)) = (unit.factor(), per.factor()) else {
            return Err(refuse("has a unit without a scale"));
        };
        Ok(Self {
            output,
            rotary: unit.quantity() == Quantity::Angle,
            command: per.quantity(),
            factor: num / den,
        })
    }
}

#[cfg(test)]
mod tests {
    use std::f64::consts::TAU;

    use super::*;

    #[test]
    fn units_give_the_output_the_command_and_the_scale() {
        for (text, output, rotary, command, factor) in [
            (
                "mm/A",
                GivenOutput::Position,
                false,
                Quantity::Current,
                1e-3,
            ),
            ("m/s/A", GivenOutput::Speed, false, Quantity::Current, 1.0),
            (
                "mm/s2/A",
                GivenOutput::Acceleration,
                false,
                Quantity::Current,
                1e-3,
            ),
            (
                "m/s²/A",
                GivenOutput::Acceleration,
                false,
                Quantity::Current,
                1.0,
            ),
            ("rad/A", GivenOutput::Position, true, Quantity::Current, 1.0),
            (
                "deg/A",
                GivenOutput::Position,
                true,
                Quantity::Current,
                TAU / 360.0,
            ),
            (
                "um/V",
                GivenOutput::Position,
                false,
                Quantity::Voltage,
                1e-6,
            ),
            (
                "mm/%",
                GivenOutput::Position,
                false,
                Quantity::RatedShare,
                1e-1,
            ),
            ("m/mA", GivenOutput::Position, false, Quantity::Current, 1e3),
        ] {
            let u = ResponseUnit::parse(text).expect(text);
            assert_eq!(
                (u.output, u.rotary, u.command),
                (output, rotary, command),
                "`{text}`"
            );
            assert!(
                (u.factor - factor).abs() < 1e-12 * factor,
                "`{text}`: {}",
                u.factor
            );
        }
        for bad in ["mm", "kg/A", "mm/s", "mm/s/kg"] {
            let err = ResponseUnit::parse(bad).expect_err(bad);
            assert!(err.contains("allowed"), "`{bad}`: {err}");
        }
    }
}
