//! Identification: what the axis is, read from records of it. It writes nothing for a drive:
//! that is [`export`](super::export).
//!
//! Its files, from the floor up; a file uses only the ones before it here:
//!
//! - `least_squares`: the Levenberg–Marquardt solver the fits share.
//! - `measured`: measured drive-scope traces ([`MeasuredTrace`]), their columns mapped
//!   ([`ColumnMapping`]) and their units.
//! - `rigid/`: the rigid model fitted to one record by least squares, by double integration or
//!   by the inverse-dynamics method, with its bounds and warnings ([`fit_rigid_model`]).
//! - `excitation`: the frequency-response experiment's excitation (chirp, multisine, PRBS:
//!   [`Excitation`]) and its simulation on the workbench's plant under a stabilising loop
//!   ([`simulate_experiment`]).
//! - `frf`: the frequency response and its coherence estimated from the experiment's record
//!   ([`closed_loop_frf`]).
//! - `flexible/`: the flexible models fitted to that estimate (the two-mass model [`TwoMass`] and
//!   the chain of masses with more modes, [`Chain`]) and the order the record asks for
//!   ([`identify_flexible`]).
//! - `ringing/`: the load mode's frequency and damping read from the ringing of a load signal
//!   after a move ([`load_mode_from_ringing`]).

mod excitation;
mod flexible;
mod frf;
mod least_squares;
mod measured;
mod rigid;
mod ringing;

pub use excitation::{
    DEFAULT_AMPLITUDE_SHARE, Excitation, ExcitationError, ExcitationKind, Experiment,
    ExperimentRecord, FADE_SHARE, simulate_experiment,
};
pub use flexible::{
    Chain, ChainFit, DriveSetup, Estimate, FitOptions, FlexibleError, FlexibleFit, LoadSignal,
    MAX_MODES, MISFIT_RESIDUAL, MeasuredResponse, OutputSignal, PROMINENCE_DB, Record, TwoMass,
    identify_flexible, identify_flexible_in, identify_flexible_with, unwrapped_phase_deg,
};
pub use frf::{Frf, FrfError, RESOLVED_LINES, closed_loop_frf};
pub use measured::{
    Column, ColumnMapping, MeasuredError, MeasuredTrace, UNIT_NAMES, Unit, UnknownUnit,
    measured_header, parse_measured,
};
pub use rigid::{
    CONSTANT_FORCE_SHARE, Cutoff, CutoffReason, HIGHEST_CUTOFF_SHARE, IdentifyError,
    MAX_LINEAR_ACCELERATION_M_PER_S2, MAX_LINEAR_SPEED_M_PER_S, MAX_ROTARY_ACCELERATION_RAD_PER_S2,
    MAX_ROTARY_SPEED_RAD_PER_S, MethodReason, Omitted, POOR_MASS_BOUND, Peaks, RESIDUAL_LIMIT,
    RigidBound, RigidBounds, RigidFit, RigidMethod, RigidOptions, RigidRow, RigidUnits,
    RigidWarning, Sides, TWO_WAY_SHARE, Undetermined, ZERO_SPEED_SHARE, fit_rigid_model,
    force_from_current,
};
pub use ringing::{Decrement, RingingError, RingingFit, load_mode_from_ringing};
