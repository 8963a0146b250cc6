//! The rigid model `m·a + fv·v + fc·sgn(v) + f0 = F` fitted to one record by linear least
//! squares, by double integration (one move from rest, exact) or by the inverse-dynamics method
//! (filtered derivatives, any closed-loop record), with 95 % bounds that hold on correlated
//! errors, a reversed position found, and warnings that name the likely cause. It reads no file
//! (that is [`measured`](super::measured)) and converts no command to force beyond `kf·i`.
//!
//! Its files, from the floor up; a file uses only the ones before it here:
//!
//! - `options`: what the fit is asked ([`RigidOptions`]), its levels and its errors.
//! - `filter`: the zero-phase Butterworth, central differences and the cut-off from the record.
//! - `regression`: the least squares and Newey–West's covariance.
//! - `record`: the record checked, its band-limited view, a method's solution.
//! - `fit`: the result ([`RigidFit`]), its bounds, warnings and text.
//! - `integrated`: the double integration.
//! - `inverse`: the inverse-dynamics least squares.
//! - `entry`: the choice of method, the checks, [`fit_rigid_model`].

mod entry;
mod filter;
mod fit;
mod integrated;
mod inverse;
mod options;
mod record;
mod regression;

pub use entry::{fit_rigid_model, force_from_current};
pub use filter::{Cutoff, CutoffReason};
pub use fit::{
    MethodReason, Omitted, RigidBound, RigidBounds, RigidFit, RigidRow, RigidWarning, Sides,
};
pub use options::{
    CONSTANT_FORCE_SHARE, HIGHEST_CUTOFF_SHARE, IdentifyError, MAX_LINEAR_ACCELERATION_M_PER_S2,
    MAX_LINEAR_SPEED_M_PER_S, MAX_ROTARY_ACCELERATION_RAD_PER_S2, MAX_ROTARY_SPEED_RAD_PER_S,
    POOR_MASS_BOUND, RESIDUAL_LIMIT, RigidMethod, RigidOptions, TWO_WAY_SHARE, Undetermined,
    ZERO_SPEED_SHARE,
};
pub use record::Peaks;
