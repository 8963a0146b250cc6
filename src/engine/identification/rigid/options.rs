//! What the rigid fit is asked: its options ([`RigidOptions`]) in the axis's units
//! ([`AxisUnits`], the record's), the two methods ([`RigidMethod`]), the levels its checks use, and why a fit
//! cannot be made ([`IdentifyError`]). Nothing here fits.

use std::fmt;

use thiserror::Error;

use crate::engine::identification::record::AxisUnits;

/// Which regression the rigid fit solves.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum RigidMethod {
    /// Chosen from the record (the rule is [`RigidMethod::DoubleIntegration`]'s and
    /// [`RigidMethod::InverseDynamics`]'s docs and the manual's "The rigid model").
    #[default]
    Auto,
    /// The equation integrated twice from the record's first sample: exact, no signal
    /// differentiated, for a record that starts at rest. Chosen by [`RigidMethod::Auto`] for a
    /// record that starts at rest and moves one way (one move), or that is too short or too
    /// unevenly sampled for the filter.
    DoubleIntegration,
    /// The inverse-dynamics least squares (IDIM-LS): position and force through one zero-phase
    /// Butterworth low-pass, speed and acceleration by central differences of the filtered
    /// position, decimated, samples near zero speed left out. For closed-loop records of any
    /// length, at rest at the start or not; chosen by [`RigidMethod::Auto`] for every record
    /// that reverses or does not start at rest.
    InverseDynamics,
}

impl RigidMethod {
    /// Every method, in the order a front end offers them.
    pub const ALL: [Self; 3] = [Self::Auto, Self::DoubleIntegration, Self::InverseDynamics];

    /// The key the command line takes (`--method KEY`) and the JSON writes.
    #[must_use]
    pub fn key(self) -> &'static str {
        match self {
            Self::Auto => "auto",
            Self::DoubleIntegration => "integrated",
            Self::InverseDynamics => "inverse-dynamics",
        }
    }

    /// A short human name.
    #[must_use]
    pub fn label(self) -> &'static str {
        match self {
            Self::Auto => "chosen from the record",
            Self::DoubleIntegration => "double integration",
            Self::InverseDynamics => "inverse dynamics (filtered derivatives)",
        }
    }
}

/// The highest speed and acceleration a real axis of `units` reaches; a record beyond either
/// has its position in another unit than it says (see [`MAX_LINEAR_SPEED_M_PER_S`]).
#[must_use]
pub(super) fn plausible_limits(units: AxisUnits) -> (f64, f64) {
    match units {
        AxisUnits::Linear => (MAX_LINEAR_SPEED_M_PER_S, MAX_LINEAR_ACCELERATION_M_PER_S2),
        AxisUnits::Rotary => (
            MAX_ROTARY_SPEED_RAD_PER_S,
            MAX_ROTARY_ACCELERATION_RAD_PER_S2,
        ),
    }
}

/// What the rigid fit is asked.
#[derive(Clone, Debug, PartialEq)]
pub struct RigidOptions {
    /// Fit the dry (Coulomb) friction `fc`. Default: true.
    pub dry_friction: bool,
    /// Fit the constant force `f0` (gravity on an inclined axis, an amplifier's offset, a cable
    /// chain's pull). Default: true. On a record that moves one way only it cannot be told from
    /// `fc` and is left out, said in [`RigidFit::constant_force_omitted`].
    ///
    /// [`RigidFit::constant_force_omitted`]: super::RigidFit::constant_force_omitted
    pub constant_force: bool,
    /// The encoder count in the position's unit (m or rad), 0 for exact positions: the dead
    /// band of the direction of motion is 3 counts. Default: 0; 0 or more.
    pub count: f64,
    /// The regression. Default: [`RigidMethod::Auto`].
    pub method: RigidMethod,
    /// The inverse-dynamics method's low-pass cut-off \[Hz], above 0 and at most a tenth of the
    /// sample rate. Default: `None`, chosen from the record (where its position's spectrum
    /// meets its noise floor, at most [`HIGHEST_CUTOFF_SHARE`] of the sample rate).
    pub cutoff_hz: Option<f64>,
    /// The axis's units. Default: [`AxisUnits::Linear`].
    pub units: AxisUnits,
}

impl Default for RigidOptions {
    fn default() -> Self {
        Self {
            dry_friction: true,
            constant_force: true,
            count: 0.0,
            method: RigidMethod::Auto,
            cutoff_hz: None,
            units: AxisUnits::Linear,
        }
    }
}

/// The relative residual (RMS of measured − fitted over RMS of measured) beyond which a fit is
/// a warning ([`RigidWarning::LargeResidual`](super::RigidWarning::LargeResidual)) [-].
pub const RESIDUAL_LIMIT: f64 = 0.1;

/// The share of the record's peak force that a constant force the model lacks must exceed (and
/// its 95 % bound) to be a warning ([`RigidWarning::MissingConstantForce`]) [-].
///
/// [`RigidWarning::MissingConstantForce`]: super::RigidWarning::MissingConstantForce
pub const CONSTANT_FORCE_SHARE: f64 = 0.005;

/// The mass's 95 % bound, relative to the mass, beyond which the record does not determine it
/// ([`RigidWarning::PoorlyExcited`](super::RigidWarning::PoorlyExcited)) [-].
pub const POOR_MASS_BOUND: f64 = 0.3;

/// The share of the peak speed below which the inverse-dynamics method leaves a sample out (the
/// direction of motion is ambiguous there) [-].
pub const ZERO_SPEED_SHARE: f64 = 0.02;

/// The share of the moving samples each direction needs for `f0` and `fc` to be told apart
/// [-]: below it in either direction, `f0` is left out.
pub const TWO_WAY_SHARE: f64 = 0.05;

/// The highest low-pass cut-off of the inverse-dynamics method, as a share of the sample rate
/// [-]: below it the central differences err by less than 1.6 % on speed and 0.8 % on
/// acceleration.
pub const HIGHEST_CUTOFF_SHARE: f64 = 0.05;

/// The highest speed of a real linear axis [m/s]: a record beyond it has its position in mm
/// (or another unit) read as m.
pub const MAX_LINEAR_SPEED_M_PER_S: f64 = 20.0;

/// The highest acceleration of a real linear axis [m/s²] (about 50 g).
pub const MAX_LINEAR_ACCELERATION_M_PER_S2: f64 = 500.0;

/// The highest speed of a real rotary axis [rad/s] (about 19 000 rpm).
pub const MAX_ROTARY_SPEED_RAD_PER_S: f64 = 2000.0;

/// The highest acceleration of a real rotary axis [rad/s²].
pub const MAX_ROTARY_ACCELERATION_RAD_PER_S2: f64 = 2e5;

/// Why a bound cannot be given.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Undetermined {
    /// Too few samples for the errors' correlation to be estimated.
    TooFewSamples,
    /// The record's time steps are uneven, so its errors cannot be filtered.
    Uneven,
}

impl fmt::Display for Undetermined {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::TooFewSamples => "too few samples to estimate the errors' correlation",
            Self::Uneven => "the record's time steps are uneven",
        })
    }
}

/// Why a fit could not be made.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum IdentifyError {
    /// The record is too short or its columns differ in length.
    #[error(
        "the record needs at least 10 samples of time, position and force of equal length (got {0})"
    )]
    TooShort(usize),
    /// Time does not increase.
    #[error("time must increase strictly (sample {0})")]
    TimeNotIncreasing(usize),
    /// A sample is not a finite number.
    #[error("{column} at sample {sample} is not a finite number")]
    NotFinite {
        /// `time`, `position` or `force`.
        column: &'static str,
        /// 0-based sample.
        sample: usize,
    },
    /// The force constant is not a positive number [N/A].
    #[error("force constant kf = {0} N/A: it must be positive")]
    ForceConstant(f64),
    /// The encoder count is negative or not a number (in the position's unit).
    #[error("encoder count = {0} (m or rad): it must be 0 (exact) or positive")]
    EncoderCount(f64),
    /// The given cut-off is outside `(0, fs/10]`.
    #[error(
        "cut-off {cutoff_hz} Hz: it must be above 0 and at most {highest_hz} Hz (a tenth of the sample rate)"
    )]
    Cutoff {
        /// The cut-off given \[Hz].
        cutoff_hz: f64,
        /// The highest allowed \[Hz].
        highest_hz: f64,
    },
    /// The inverse-dynamics method was asked for on a record it cannot filter.
    #[error(
        "the inverse-dynamics method needs {0}: use the double integration (--method integrated)"
    )]
    NotFilterable(&'static str),
    /// The motion does not excite the parameters (e.g. the axis did not move).
    #[error("the record does not determine the parameters: the axis must move and accelerate")]
    NotExcited,
}
