//! A record in the axis's terms: the time in s, the motor position in the axis's units (m, or
//! rad for a rotary axis), the drive's command with its factor to the axis's force (or torque),
//! and the notes the user is to read. What the file cannot say comes from [`AxisSetup`]: the
//! sample rate of a sample index, the encoder's scale, the transmission, the motor's constants.
//! It reads no file: that is `rows`.
//!
//! A rotary record (rad, deg, rev, or counts per revolution) is turned into linear terms by a
//! transmission: a lead (ball screw, belt: `lead_m_per_rev`), or a pinion (`pinion_radius_m`)
//! behind a gear (`gear_ratio`, motor revolutions per output revolution, 1 without one). A gear
//! alone keeps the axis rotary at the gear's output. Without a transmission a rotary record
//! stays rotary, and a fit of it is in rotary units ([`AxisUnits::Rotary`]: kg·m², N·m·s/rad,
//! N·m). The transmission is ideal: an axis position `x = s·θ` (`s = lead/2π`, `r/N` or `1/N`)
//! takes a force `F = T/s` for the motor's torque `T`. A load signal is on the load's side of
//! the transmission and is taken as it is, in the axis's units.

use std::f64::consts::TAU;

use thiserror::Error;

use super::rows::{Channel, MeasuredRecord};
use super::units::{Quantity, Unit};

/// The force constant when neither the user nor a scenario gives one \[N/A].
pub const DEFAULT_FORCE_CONSTANT_N_PER_A: f64 = 20.0;

/// What the record cannot say about the axis. Every figure is optional; a given one must be a
/// finite number above 0.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AxisSetup {
    /// The sample rate of a record whose time column is a sample index \[Hz] (no default: such a
    /// record needs it).
    pub sample_rate_hz: Option<f64>,
    /// A rotary encoder's counts per motor revolution, for a position in counts.
    pub counts_per_rev: Option<f64>,
    /// A linear encoder's count \[m], for a position in counts.
    pub count_m: Option<f64>,
    /// The axis's travel per motor revolution \[m/rev] (ball screw, belt): turns a rotary record
    /// into linear terms.
    pub lead_m_per_rev: Option<f64>,
    /// Motor revolutions per revolution of the gear's output \[-] (1 without a gear).
    pub gear_ratio: Option<f64>,
    /// The radius of the pinion on the gear's output \[m]: with it the axis is linear.
    pub pinion_radius_m: Option<f64>,
    /// The axis's force per ampere of current command \[N/A] (default
    /// [`DEFAULT_FORCE_CONSTANT_N_PER_A`] on a linear axis).
    pub force_constant_n_per_a: Option<f64>,
    /// The motor's torque per ampere \[N·m/A], taken to the axis through the transmission
    /// (instead of a force constant).
    pub torque_constant_nm_per_a: Option<f64>,
    /// The axis's force (or, rotary, torque) per volt of a voltage command \[N/V]: needed for a
    /// command in V.
    pub force_per_volt_n_per_v: Option<f64>,
    /// The motor's rated current \[A]: needed for a command in % or ‰ of it.
    pub rated_current_a: Option<f64>,
}

/// The units a record's fit is stated in.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum AxisUnits {
    /// A linear axis: m, kg, N·s/m, N.
    #[default]
    Linear,
    /// A rotary axis (a rotary record without a transmission): rad, kg·m², N·m·s/rad, N·m.
    Rotary,
}

impl AxisUnits {
    /// The position's unit: m or rad.
    #[must_use]
    pub fn position(self) -> &'static str {
        self.pick("m", "rad")
    }

    /// The mass's (inertia's) unit: kg or kg·m².
    #[must_use]
    pub fn mass(self) -> &'static str {
        self.pick("kg", "kg·m²")
    }

    /// The viscous friction's unit: N·s/m or N·m·s/rad.
    #[must_use]
    pub fn viscous(self) -> &'static str {
        self.pick("N·s/m", "N·m·s/rad")
    }

    /// The force's (torque's) unit: N or N·m.
    #[must_use]
    pub fn force(self) -> &'static str {
        self.pick("N", "N·m")
    }

    /// The stiffness's unit: N/m or N·m/rad.
    #[must_use]
    pub fn stiffness(self) -> &'static str {
        self.pick("N/m", "N·m/rad")
    }

    /// The speed's unit: m/s or rad/s.
    #[must_use]
    pub fn speed(self) -> &'static str {
        self.pick("m/s", "rad/s")
    }

    /// The acceleration's unit: m/s² or rad/s².
    #[must_use]
    pub fn acceleration(self) -> &'static str {
        self.pick("m/s²", "rad/s²")
    }

    fn pick(self, linear: &'static str, rotary: &'static str) -> &'static str {
        match self {
            Self::Linear => linear,
            Self::Rotary => rotary,
        }
    }
}

/// What the drive's command is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CommandKind {
    /// A current \[A] (a share of the rated current is turned into one).
    Current,
    /// A voltage \[V].
    Voltage,
}

impl CommandKind {
    /// Its unit: A or V.
    #[must_use]
    pub fn unit(self) -> &'static str {
        match self {
            Self::Current => "A",
            Self::Voltage => "V",
        }
    }
}

/// The drive's command and its factor to the axis's force.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CommandScale {
    /// A current or a voltage.
    pub kind: CommandKind,
    /// The axis's force (torque) per unit of command: N/A, N/V (or N·m/A, N·m/V), > 0.
    pub force_per_unit: f64,
}

/// A record in the axis's terms, every column as long as the time.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MeasuredTrace {
    /// Time, from the file's first sample \[s].
    pub t_s: Vec<f64>,
    /// Motor position in the axis's units: \[m], or \[rad] for a rotary axis (see `units`).
    pub motor_pos_m: Vec<f64>,
    /// The drive's command, if mapped: a current \[A], or a voltage \[V] (see `command`).
    pub current_a: Option<Vec<f64>>,
    /// Load position in the axis's units \[m or rad], if mapped.
    pub load_pos_m: Option<Vec<f64>>,
    /// Load acceleration in the axis's units [m/s² or rad/s²], if mapped.
    pub load_acc_m_s2: Option<Vec<f64>>,
    /// The experiment's excitation, if mapped: in its command's unit \[A or V], or a position
    /// set-point in the position's \[m or rad].
    pub excitation_a: Option<Vec<f64>>,
    /// The units the axis is in.
    pub units: AxisUnits,
    /// The command's kind and factor to force, when a command is mapped.
    pub command: Option<CommandScale>,
    /// One encoder count in the axis's units, when the position was in counts.
    pub count: Option<f64>,
    /// What the reader and the conversion did that the user is to know, in order.
    pub notes: Vec<String>,
}

impl MeasuredTrace {
    /// The axis's force (torque) at each sample \[N or N·m]: the command times its factor.
    #[must_use]
    pub fn force(&self) -> Option<Vec<f64>> {
        let (command, scale) = (self.current_a.as_ref()?, self.command?);
        Some(command.iter().map(|u| u * scale.force_per_unit).collect())
    }
}

/// Why a record cannot be put in the axis's terms; each names the field (its flag spelled with
/// dashes: `sample_rate_hz` is `--sample-rate-hz`).
#[derive(Clone, Debug, Error, PartialEq)]
pub enum AxisError {
    /// A figure of the set-up is not a finite number above 0.
    #[error("{field} = {value}: it must be a finite number above 0")]
    Field {
        /// The field.
        field: &'static str,
        /// Its value.
        value: f64,
    },
    /// The record needs a figure the set-up does not give.
    #[error("column `{column}` {why}: give {field} (--{})", field.replace('_', "-"))]
    Missing {
        /// The column that needs it.
        column: String,
        /// Why.
        why: &'static str,
        /// The field (or fields) to give.
        field: &'static str,
    },
    /// Two figures that exclude each other, or a figure the record cannot use.
    #[error("{message}")]
    Conflict {
        /// What is wrong, naming the fields.
        message: String,
    },
    /// A load signal in other units than the axis.
    #[error(
        "column `{column}` is {}, and the axis is {}: a load signal is read in the axis's terms \
         (on the load's side of the transmission)",
        quantity.noun(),
        match axis { AxisUnits::Linear => "linear", AxisUnits::Rotary => "rotary" }
    )]
    Mixed {
        /// The load column.
        column: String,
        /// What it measures.
        quantity: Quantity,
        /// The axis's units.
        axis: AxisUnits,
    },
}

impl AxisSetup {
    /// Refuses a figure that is not a finite number above 0.
    ///
    /// # Errors
    /// [`AxisError::Field`] naming the first such field.
    pub fn check(&self) -> Result<(), AxisError> {
        for (field, value) in [
            ("sample_rate_hz", self.sample_rate_hz),
            ("counts_per_rev", self.counts_per_rev),
            ("count_m", self.count_m),
            ("lead_m_per_rev", self.lead_m_per_rev),
            ("gear_ratio", self.gear_ratio),
            ("pinion_radius_m", self.pinion_radius_m),
            ("force_constant_n_per_a", self.force_constant_n_per_a),
            ("torque_constant_nm_per_a", self.torque_constant_nm_per_a),
            ("force_per_volt_n_per_v", self.force_per_volt_n_per_v),
            ("rated_current_a", self.rated_current_a),
        ] {
            if let Some(value) = value
                && !(value.is_finite() && value > 0.0)
            {
                return Err(AxisError::Field { field, value });
            }
        }
        Ok(())
    }

    /// The transmission's scale `s` (axis units per motor radian) and the axis it leads to, for
    /// a rotary motor position; `None` without a transmission.
    pub(super) fn transmission(&self) -> Result<Option<(f64, AxisUnits, String)>, AxisError> {
        match (self.lead_m_per_rev, self.gear_ratio, self.pinion_radius_m) {
            (Some(_), Some(_), _) | (Some(_), _, Some(_)) => Err(AxisError::Conflict {
                message: "lead_m_per_rev and gear_ratio or pinion_radius_m are two \
                          transmissions: give one"
                    .to_owned(),
            }),
            (Some(lead), None, None) => Ok(Some((
                lead / TAU,
                AxisUnits::Linear,
                format!("the lead of {lead} m/rev"),
            ))),
            (None, gear, Some(radius)) => {
                let ratio = gear.unwrap_or(1.0);
                Ok(Some((
                    radius / ratio,
                    AxisUnits::Linear,
                    format!("a pinion of {radius} m behind a gear of {ratio}"),
                )))
            }
            (None, Some(ratio), None) => Ok(Some((
                1.0 / ratio,
                AxisUnits::Rotary,
                format!("a gear of {ratio} (the axis is its output shaft)"),
            ))),
            (None, None, None) => Ok(None),
        }
    }

    /// A position channel's values in m or rad, its kind, and one count in those units when in
    /// counts.
    fn position(&self, channel: Channel) -> Result<(Vec<f64>, AxisUnits, Option<f64>), AxisError> {
        let kind = match channel.unit.quantity() {
            Quantity::Angle => AxisUnits::Rotary,
            _ => AxisUnits::Linear,
        };
        if channel.unit != Unit::Count {
            return Ok((channel.values, kind, None));
        }
        let (count, kind) = match (self.counts_per_rev, self.count_m) {
            (Some(_), Some(_)) => {
                return Err(AxisError::Conflict {
                    message: format!(
                        "column `{}` is in counts, and both counts_per_rev and count_m are \
                         given: a rotary encoder takes counts_per_rev, a linear one count_m",
                        channel.column
                    ),
                });
            }
            (Some(cpr), None) => (TAU / cpr, AxisUnits::Rotary),
            (None, Some(m)) => (m, AxisUnits::Linear),
            (None, None) => {
                return Err(AxisError::Missing {
                    column: channel.column,
                    why: "is in encoder counts, whose scale the record does not give",
                    field: "counts_per_rev or count_m",
                });
            }
        };
        let mut values = channel.values;
        values.iter_mut().for_each(|v| *v *= count);
        Ok((values, kind, Some(count)))
    }

    /// The time column in s from its first sample: as read, or a sample index over the rate.
    fn time_s(&self, time: Channel, notes: &mut Vec<String>) -> Result<Vec<f64>, AxisError> {
        match (time.unit, self.sample_rate_hz) {
            (Unit::Sample, Some(rate)) => Ok(time.values.iter().map(|n| n / rate).collect()),
            (Unit::Sample, None) => Err(AxisError::Missing {
                column: time.column,
                why: "is a sample index: its time needs the sample rate",
                field: "sample_rate_hz",
            }),
            (_, rate) => {
                if rate.is_some() {
                    notes.push(format!(
                        "sample_rate_hz is not used: the record's time is `{}`",
                        time.column
                    ));
                }
                Ok(time.values)
            }
        }
    }

    /// A load signal (a position when `linear` is a length, else an acceleration) in the
    /// axis's `units`; refused when it is on the other side (linear on a rotary axis, or
    /// rotary on a linear one).
    fn load(
        &self,
        channel: Channel,
        linear: Quantity,
        units: AxisUnits,
    ) -> Result<Vec<f64>, AxisError> {
        let quantity = channel.unit.quantity();
        let (column, counts) = (channel.column.clone(), channel.unit == Unit::Count);
        let (values, side) = if linear == Quantity::Length {
            let (v, side, _) = self.position(channel)?;
            (v, side)
        } else {
            let side = if quantity == linear {
                AxisUnits::Linear
            } else {
                AxisUnits::Rotary
            };
            (channel.values, side)
        };
        if side == units {
            Ok(values)
        } else {
            Err(AxisError::Mixed {
                column,
                quantity: if counts { Quantity::Counts } else { quantity },
                axis: units,
            })
        }
    }

    /// An excitation channel: added to the drive's command, in its drive unit (A or V); or the
    /// position set-point a closed loop follows, in m or rad. Either is only the reference of the
    /// response's estimate (`S_ry/S_ru`), in which its unit cancels.
    fn excitation(&self, channel: Channel) -> Result<Vec<f64>, AxisError> {
        if matches!(
            channel.unit.quantity(),
            Quantity::Length | Quantity::Angle | Quantity::Counts
        ) {
            Ok(self.position(channel)?.0)
        } else {
            Ok(self.drive_unit(channel)?.0)
        }
    }

    /// A command or excitation channel in its drive unit (A or V), and its kind.
    fn drive_unit(&self, channel: Channel) -> Result<(Vec<f64>, CommandKind), AxisError> {
        match channel.unit.quantity() {
            Quantity::Voltage => Ok((channel.values, CommandKind::Voltage)),
            Quantity::RatedShare => {
                let rated = self.rated_current_a.ok_or(AxisError::Missing {
                    column: channel.column.clone(),
                    why: "is a share of the rated current",
                    field: "rated_current_a",
                })?;
                let mut values = channel.values;
                values.iter_mut().for_each(|v| *v *= rated);
                Ok((values, CommandKind::Current))
            }
            _ => Ok((channel.values, CommandKind::Current)),
        }
    }
}

/// The record in the axis's terms, with `setup` for what the file cannot say.
///
/// # Errors
/// [`AxisError`] naming the field that is out of range, missing (a sample index without its
/// rate, counts without their scale, a voltage without its force per volt, a share without the
/// rated current, a rotary axis's current without a torque constant), or in conflict, and a
/// load signal in other units than the axis.
pub fn axis_trace(record: MeasuredRecord, setup: &AxisSetup) -> Result<MeasuredTrace, AxisError> {
    setup.check()?;
    let mut notes = Vec::new();
    let t_s = setup.time_s(record.time, &mut notes)?;
    let motor_column = record.motor_position.column.clone();
    let (mut position, kind, mut count) = setup.position(record.motor_position)?;
    let transmission = setup.transmission()?;
    let rotary_position = kind == AxisUnits::Rotary;
    // The axis's units per motor radian, for the motor's torque.
    let (units, per_radian) = match (&transmission, rotary_position) {
        (Some((scale, units, what)), true) => {
            position.iter_mut().for_each(|x| *x *= scale);
            count = count.map(|c| c * scale);
            notes.push(format!(
                "the motor position `{motor_column}` is read in the axis's {} through {what}",
                units.position()
            ));
            (*units, Some(*scale))
        }
        (Some((scale, AxisUnits::Linear, _)), false)
            if setup.torque_constant_nm_per_a.is_some() =>
        {
            (AxisUnits::Linear, Some(*scale))
        }
        (Some(_), false) => {
            return Err(AxisError::Conflict {
                message: format!(
                    "the motor position `{motor_column}` is linear: a transmission (lead_m_per_rev, \
                     gear_ratio, pinion_radius_m) turns a rotary one into the axis's terms, or \
                     takes a torque constant to the axis"
                ),
            });
        }
        (None, true) => {
            notes.push(format!(
                "the motor position `{motor_column}` is rotary and no transmission is given \
                 (lead_m_per_rev, or gear_ratio with pinion_radius_m): the fit is in rotary \
                 units (kg·m², N·m·s/rad, N·m)"
            ));
            (AxisUnits::Rotary, Some(1.0))
        }
        (None, false) => (AxisUnits::Linear, None),
    };
    let load_pos_m = record
        .load_position
        .map(|c| setup.load(c, Quantity::Length, units))
        .transpose()?;
    let load_acc_m_s2 = record
        .load_acceleration
        .map(|c| setup.load(c, Quantity::Acceleration, units))
        .transpose()?;
    let excitation_a = record.excitation.map(|c| setup.excitation(c)).transpose()?;
    let (current_a, command) = match record.command {
        Some(channel) => {
            let column = channel.column.clone();
            let (values, kind) = setup.drive_unit(channel)?;
            let force_per_unit = force_per_unit(setup, kind, units, per_radian, &column)?;
            if kind == CommandKind::Voltage {
                notes.push(format!(
                    "the command `{column}` is a voltage: a voltage-driven motor's back-EMF acts \
                     as a viscous friction kf·ke/R, which the fitted viscous friction includes"
                ));
            }
            (
                Some(values),
                Some(CommandScale {
                    kind,
                    force_per_unit,
                }),
            )
        }
        None => (None, None),
    };
    Ok(MeasuredTrace {
        t_s,
        motor_pos_m: position,
        current_a,
        load_pos_m,
        load_acc_m_s2,
        excitation_a,
        units,
        command,
        count,
        notes,
    })
}

/// The axis's force (torque) per unit of command: N/V as given for a voltage; for a current
/// the force constant on a linear axis, or the torque constant through the transmission
/// (`per_radian`: axis units per motor radian).
pub(super) fn force_per_unit(
    setup: &AxisSetup,
    kind: CommandKind,
    units: AxisUnits,
    per_radian: Option<f64>,
    column: &str,
) -> Result<f64, AxisError> {
    if kind == CommandKind::Voltage {
        return setup.force_per_volt_n_per_v.ok_or(AxisError::Missing {
            column: column.to_owned(),
            why: "is a voltage: its force needs the axis's force per volt",
            field: "force_per_volt_n_per_v",
        });
    }
    match (
        setup.force_constant_n_per_a,
        setup.torque_constant_nm_per_a,
        per_radian,
    ) {
        (Some(_), Some(_), _) => Err(AxisError::Conflict {
            message: "force_constant_n_per_a and torque_constant_nm_per_a are both given: a \
                      linear motor takes the first, a rotary one the second"
                .to_owned(),
        }),
        (None, Some(kt), Some(scale)) => Ok(kt / scale),
        (None, Some(_), None) => Err(AxisError::Conflict {
            message: "torque_constant_nm_per_a needs a transmission (lead_m_per_rev, or \
                      gear_ratio with pinion_radius_m) to a linear axis, or a rotary motor \
                      position"
                .to_owned(),
        }),
        (kf, None, _) if units == AxisUnits::Linear => {
            Ok(kf.unwrap_or(DEFAULT_FORCE_CONSTANT_N_PER_A))
        }
        (Some(_), None, _) => Err(AxisError::Conflict {
            message: "force_constant_n_per_a is a linear axis's, and the axis is rotary: give \
                      torque_constant_nm_per_a, or a transmission to a linear axis"
                .to_owned(),
        }),
        (None, None, _) => Err(AxisError::Missing {
            column: column.to_owned(),
            why: "drives a rotary axis: its torque needs the motor's torque constant",
            field: "torque_constant_nm_per_a",
        }),
    }
}
