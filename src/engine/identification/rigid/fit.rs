//! A rigid fit as the front ends show it: the parameters ([`RigidFit`]) with their 95 % bounds
//! ([`RigidBound`], or why one cannot be given: [`Undetermined`]), the method and why it was chosen,
//! the warnings that keep it from being applied unconfirmed ([`RigidWarning`]), and the rows
//! of text the command line and the window print alike. It fits nothing.
//!
//! Every figure keeps four significant digits whatever its magnitude (four decimals, more
//! below 1: never `0.000 kg`); a bound keeps two, with its share of the value; a bound that
//! cannot be computed reads "undetermined (why)". No text holds `NaN`.

use std::fmt;

use super::filter::Cutoff;
use super::options::{
    CONSTANT_FORCE_SHARE, POOR_MASS_BOUND, RESIDUAL_LIMIT, RigidMethod, Undetermined,
    plausible_limits,
};
use super::record::Peaks;
use crate::engine::identification::digits::{quantity_text, significant_text as significant};

/// `value unit` with four decimals and four significant digits at least.
fn value_text(value: f64, unit: &str) -> String {
    quantity_text(value, 4, unit)
}
use crate::engine::identification::record::AxisUnits;

/// A parameter's 95 % bound.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RigidBound {
    /// Half the width of the 95 % confidence interval, in the parameter's unit.
    Half95(f64),
    /// No bound, and why.
    Undetermined(Undetermined),
}

impl RigidBound {
    /// The half-width, or `None` with the reason in [`Self::undetermined`].
    #[must_use]
    pub fn half_width(&self) -> Option<f64> {
        match self {
            Self::Half95(b) => Some(*b),
            Self::Undetermined(_) => None,
        }
    }

    /// Why there is no bound, if there is none.
    #[must_use]
    pub fn undetermined(&self) -> Option<Undetermined> {
        match self {
            Self::Half95(_) => None,
            Self::Undetermined(u) => Some(*u),
        }
    }

    /// `± b unit (x %)` of `value`, or `undetermined (why)`.
    #[must_use]
    pub fn text(&self, value: f64, unit: &str) -> String {
        match self {
            Self::Half95(b) => {
                let share = if value == 0.0 {
                    String::new()
                } else {
                    format!(" ({} %)", significant(100.0 * b / value.abs(), 2))
                };
                format!("± {} {unit}{share}", significant(*b, 2))
            }
            Self::Undetermined(u) => format!("undetermined ({u})"),
        }
    }
}

/// The 95 % bound of every fitted parameter.
#[derive(Clone, Debug, PartialEq)]
pub struct RigidBounds {
    /// The mass's (kg or kg·m²).
    pub mass_kg: RigidBound,
    /// The viscous friction's (N·s/m or N·m·s/rad).
    pub viscous_friction_n_s_per_m: RigidBound,
    /// The dry friction's (N or N·m), when it was fitted.
    pub dry_friction_n: Option<RigidBound>,
    /// The constant force's (N or N·m), when it was fitted.
    pub constant_force_n: Option<RigidBound>,
}

/// Why the constant force was asked for but not fitted.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Omitted {
    /// The record moves one way only: a constant force cannot be told from the dry friction.
    OneWay,
    /// Fitted, it was not significant: its 95 % interval held 0. It was left out and the fit
    /// made again without it, so that a term the record does not show takes nothing from the
    /// others.
    NotSignificant {
        /// The constant force fitted \[N or N·m].
        force: f64,
        /// Its 95 % half-width, at least `|force|` \[N or N·m].
        bound: f64,
    },
}

impl Omitted {
    /// Why, in a sentence, with the force in the axis's `units`.
    #[must_use]
    pub fn text(&self, units: AxisUnits) -> String {
        match self {
            Self::OneWay => "not separable from the dry friction: the record moves one way only \
                             (fc holds fc + f0)"
                .to_owned(),
            Self::NotSignificant { force, bound } => format!(
                "not significant: fitted {} ± {} {}, its 95 % interval holds 0; left out and \
                 fitted again without it",
                significant(*force, 2),
                significant(*bound, 2),
                units.force()
            ),
        }
    }
}

/// Why the method was used.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MethodReason {
    /// The caller asked for it.
    Asked,
    /// One move from rest: the double integration is exact there.
    OneMoveFromRest,
    /// The record reverses: the inverse-dynamics method holds on any record.
    Reverses,
    /// The record does not start at rest.
    NotAtRest,
    /// The record's time steps are uneven: it cannot be filtered.
    Uneven,
    /// The record is too short for the low-pass to settle.
    TooShortForFilter,
}

impl fmt::Display for MethodReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Asked => "as asked",
            Self::OneMoveFromRest => {
                "one move from rest, where integrating twice is exact and differentiates nothing"
            }
            Self::Reverses => "the record reverses, and filtered derivatives hold on any record",
            Self::NotAtRest => {
                "the record does not start at rest, and filtered derivatives need no start"
            }
            Self::Uneven => "the record's time steps are uneven, so it cannot be filtered",
            Self::TooShortForFilter => "the record is too short for the low-pass to settle",
        })
    }
}

/// Why a fit should not be applied without being confirmed: each names what it found and its
/// likely cause.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RigidWarning {
    /// The fitted mass came out negative and well determined: the position counts against the
    /// force; the fit is made on the position with its sign reversed.
    ReversedPosition,
    /// A negative mass that flipping the position does not explain.
    NegativeMass {
        /// The mass (kg or kg·m²).
        mass: f64,
    },
    /// A negative viscous friction.
    NegativeViscousFriction {
        /// The viscous friction (N·s/m or N·m·s/rad).
        viscous: f64,
    },
    /// A negative dry friction.
    NegativeDryFriction {
        /// The dry friction (N or N·m).
        dry: f64,
    },
    /// The relative residual exceeds [`RESIDUAL_LIMIT`].
    LargeResidual {
        /// The relative residual [-].
        relative: f64,
    },
    /// Fitted without the constant force, the record holds one: larger than its bound and
    /// [`CONSTANT_FORCE_SHARE`] of the peak force.
    MissingConstantForce {
        /// The constant force fitted with it (N or N·m).
        force: f64,
        /// Its 95 % bound (N or N·m).
        bound: f64,
    },
    /// The motion is faster than any real axis of its kind
    /// (`plausible_limits`).
    ImplausibleMotion {
        /// The peak speed (m/s or rad/s).
        speed: f64,
        /// The peak acceleration (m/s² or rad/s²).
        acceleration: f64,
    },
    /// The mass's bound exceeds [`POOR_MASS_BOUND`] of it.
    PoorlyExcited {
        /// The bound over the mass [-].
        relative_bound: f64,
    },
}

impl RigidWarning {
    /// A key for JSON.
    #[must_use]
    pub fn key(&self) -> &'static str {
        match self {
            Self::ReversedPosition => "reversed_position",
            Self::NegativeMass { .. } => "negative_mass",
            Self::NegativeViscousFriction { .. } => "negative_viscous_friction",
            Self::NegativeDryFriction { .. } => "negative_dry_friction",
            Self::LargeResidual { .. } => "large_residual",
            Self::MissingConstantForce { .. } => "missing_constant_force",
            Self::ImplausibleMotion { .. } => "implausible_motion",
            Self::PoorlyExcited { .. } => "poorly_excited",
        }
    }

    /// Its likely cause and what to do.
    #[must_use]
    pub fn cause(&self) -> &'static str {
        match self {
            Self::ReversedPosition => {
                "the encoder counts against the command (or the force constant's sign is reversed): \
                 check the drive's direction before closing a loop on it"
            }
            Self::NegativeMass { .. } => {
                "a record that does not move enough, or a force column that is not the force on the \
                 axis (a unit, a reversed sign)"
            }
            Self::NegativeViscousFriction { .. } => {
                "a constant force the model lacks, a delay between command and position, or a \
                 record that does not move enough"
            }
            Self::NegativeDryFriction { .. } => {
                "a constant force the model lacks (fit it: leave --no-constant-force out), or a \
                 reversed sign"
            }
            Self::LargeResidual { .. } => {
                "a model that does not hold: a constant force it lacks, a resonance in the band, a \
                 saturated command, a unit"
            }
            Self::MissingConstantForce { .. } => {
                "an offset the model lacks (gravity on an inclined axis, an amplifier's offset, a \
                 cable chain): fit the constant force"
            }
            Self::ImplausibleMotion { .. } => {
                "a unit: a position in mm (or counts) read as m (or rad)"
            }
            Self::PoorlyExcited { .. } => {
                "a record that does not move enough: a longer or faster move, or one that reverses"
            }
        }
    }

    /// What was found, in `units`.
    #[must_use]
    pub fn text(&self, units: AxisUnits) -> String {
        match self {
            Self::ReversedPosition => {
                "the position counts against the command: fitted with its sign reversed".to_owned()
            }
            Self::NegativeMass { mass } => {
                format!("a negative mass, {}", value_text(*mass, units.mass()))
            }
            Self::NegativeViscousFriction { viscous } => format!(
                "a negative viscous friction, {}",
                value_text(*viscous, units.viscous())
            ),
            Self::NegativeDryFriction { dry } => {
                format!(
                    "a negative dry friction, {}",
                    value_text(*dry, units.force())
                )
            }
            Self::LargeResidual { relative } => format!(
                "the residual is {} of the measured side, beyond {}",
                significant(*relative, 2),
                significant(RESIDUAL_LIMIT, 2)
            ),
            Self::MissingConstantForce { force, bound } => format!(
                "the record holds a constant force the fit lacks: f0 = {} ± {} {}, beyond {} % of \
                 the peak force",
                value_text(*force, ""),
                significant(*bound, 2),
                units.force(),
                significant(100.0 * CONSTANT_FORCE_SHARE, 2)
            ),
            Self::ImplausibleMotion {
                speed,
                acceleration,
            } => {
                let (s, a) = plausible_limits(units);
                format!(
                    "the motion reaches {} {} and {} {}, beyond any real axis ({} {}, {} {})",
                    significant(*speed, 3),
                    units.speed(),
                    significant(*acceleration, 3),
                    units.acceleration(),
                    significant(s, 3),
                    units.speed(),
                    significant(a, 3),
                    units.acceleration()
                )
            }
            Self::PoorlyExcited { relative_bound } => format!(
                "the mass's bound is {} % of it, beyond {} %",
                significant(100.0 * relative_bound, 2),
                significant(100.0 * POOR_MASS_BOUND, 2)
            ),
        }
    }
}

/// The two sides of the fitted equation at the samples used: `∫∫F` and its fit \[N·s²] for the
/// double integration, the filtered force and its fit \[N] for the inverse-dynamics method
/// (N·m·s² and N·m for a rotary axis).
#[derive(Clone, Debug, PartialEq)]
pub struct Sides {
    /// The samples' time \[s].
    pub time_s: Vec<f64>,
    /// The measured side.
    pub measured: Vec<f64>,
    /// The fitted side.
    pub fitted: Vec<f64>,
}

/// A fitted rigid model `m·a + fv·v + fc·sgn(v) + f0 = F`, in the record's units: kg, N·s/m and
/// N for a linear axis; kg·m², N·m·s/rad and N·m for a rotary one ([`Self::units`]).
#[derive(Clone, Debug, PartialEq)]
pub struct RigidFit {
    /// Total moving mass `m` (kg, or kg·m²).
    pub mass_kg: f64,
    /// Viscous friction `fv` (N·s/m, or N·m·s/rad).
    pub viscous_friction_n_s_per_m: f64,
    /// Dry friction `fc` (N, or N·m), when it was fitted.
    pub dry_friction_n: Option<f64>,
    /// Constant force `f0` (N, or N·m), when it was fitted: the force the drive gives at every
    /// sample beside the motion's (gravity on an inclined axis `m·g·sin α`, an offset).
    pub constant_force_n: Option<f64>,
    /// Why the constant force was asked for and not fitted.
    pub constant_force_omitted: Option<Omitted>,
    /// Each parameter's 95 % bound.
    pub bounds: RigidBounds,
    /// The method used (never [`RigidMethod::Auto`]).
    pub method: RigidMethod,
    /// Why it was used.
    pub method_reason: MethodReason,
    /// The low-pass the inverse-dynamics method used (or the double integration's bound), when
    /// the record could be filtered.
    pub cutoff: Option<Cutoff>,
    /// Every how many samples the inverse-dynamics method kept a row (1 for the double
    /// integration).
    pub decimation: usize,
    /// Whether the position was found counting against the force and the fit made with its
    /// sign reversed ([`RigidWarning::ReversedPosition`]).
    pub position_reversed: bool,
    /// Why the fit should not be applied unconfirmed; empty for a fit that can be.
    pub warnings: Vec<RigidWarning>,
    /// The two sides of the fitted equation.
    pub sides: Sides,
    /// RMS of measured − fitted side relative to the RMS of the measured side [-].
    pub relative_residual: f64,
    /// RMS of measured − fitted side (in the sides' unit, [`Self::sides_unit`]).
    pub residual_rms: f64,
    /// How many samples (rows) the fit used.
    pub samples_used: usize,
    /// The record's peak speed, acceleration and force in its band-limited view (`None` for an
    /// uneven record).
    pub peaks: Option<Peaks>,
    /// The units of the record and of the parameters.
    pub units: AxisUnits,
}

/// One fitted figure as text: its name, symbol, value and bound.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RigidRow {
    /// `mass`, `viscous friction`, `dry friction`, `constant force`.
    pub name: &'static str,
    /// `m`, `fv`, `fc`, `f0`.
    pub symbol: &'static str,
    /// The value with its unit, or why there is none.
    pub value: String,
    /// `± b unit (x %)`, `undetermined (why)`, or empty without a value.
    pub bound: String,
}

impl RigidFit {
    /// The unit of [`Self::sides`] and [`Self::residual_rms`].
    #[must_use]
    pub fn sides_unit(&self) -> String {
        let force = self.units.force();
        match self.method {
            RigidMethod::DoubleIntegration | RigidMethod::Auto => format!("{force}·s²"),
            RigidMethod::InverseDynamics => force.to_owned(),
        }
    }

    /// What the measured side is: `∫∫F` or the filtered force.
    #[must_use]
    pub fn measured_side(&self) -> &'static str {
        match self.method {
            RigidMethod::DoubleIntegration | RigidMethod::Auto => "∫∫F",
            RigidMethod::InverseDynamics => "the filtered force",
        }
    }

    /// Whether it can be applied without confirmation: it has no warning.
    #[must_use]
    pub fn applicable(&self) -> bool {
        self.warnings.is_empty()
    }

    /// The four figures as text (see the module's notes on their digits).
    #[must_use]
    pub fn rows(&self) -> Vec<RigidRow> {
        let u = self.units;
        let row = |name, symbol, value: f64, bound: &RigidBound, unit: &str| RigidRow {
            name,
            symbol,
            value: value_text(value, unit),
            bound: bound.text(value, unit),
        };
        let absent = |name, symbol, why: String| RigidRow {
            name,
            symbol,
            value: why,
            bound: String::new(),
        };
        let b = &self.bounds;
        vec![
            row("mass", "m", self.mass_kg, &b.mass_kg, u.mass()),
            row(
                "viscous friction",
                "fv",
                self.viscous_friction_n_s_per_m,
                &b.viscous_friction_n_s_per_m,
                u.viscous(),
            ),
            match (self.dry_friction_n, &b.dry_friction_n) {
                (Some(fc), Some(bound)) => row("dry friction", "fc", fc, bound, u.force()),
                _ => absent("dry friction", "fc", "not fitted".to_owned()),
            },
            match (self.constant_force_n, &b.constant_force_n) {
                (Some(f0), Some(bound)) => row("constant force", "f0", f0, bound, u.force()),
                _ => absent(
                    "constant force",
                    "f0",
                    self.constant_force_omitted
                        .map_or_else(|| "not fitted".to_owned(), |o| o.text(self.units)),
                ),
            },
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_bound_keeps_two_significant_digits_and_its_share_or_says_why_it_is_missing() {
        assert_eq!(
            RigidBound::Half95(0.4237).text(95.1, "kg"),
            "± 0.42 kg (0.45 %)"
        );
        assert_eq!(RigidBound::Half95(12.3).text(0.0, "N"), "± 12 N");
        assert_eq!(
            RigidBound::Undetermined(Undetermined::Uneven).text(1.0, "N"),
            "undetermined (the record's time steps are uneven)"
        );
    }
}
