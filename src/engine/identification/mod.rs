//! Identification: what the axis is, read from records of it. It writes nothing for a drive:
//! that is [`export`](super::export).
//!
//! Its files, from the floor up; a file uses only the ones before it here:
//!
//! - `least_squares`: the Levenberg–Marquardt solver the fits share.
//! - `digits`: the figures as text, with four significant digits at least
//!   ([`figure_text`]).
//! - `record/`: the one reader of records: a drive scope's export (or the workbench's own) in
//!   its dialect, its columns guessed or named ([`ColumnMapping`]) with their units ([`Unit`]),
//!   and turned into the axis's terms ([`MeasuredTrace`], [`read_record`]).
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

mod digits;
mod excitation;
mod flexible;
mod frf;
mod least_squares;
mod record;
mod rigid;
mod ringing;
mod statistics;

pub use digits::{SIGNIFICANT_DIGITS, figure_text, percent_text, quantity_text, significant_text};
pub use excitation::{
    DEFAULT_AMPLITUDE_SHARE, Excitation, ExcitationError, ExcitationKind, Experiment,
    ExperimentRecord, FADE_SHARE, simulate_experiment,
};
pub use flexible::{
    CURRENT_LOOP_ROW, Chain, ChainFit, DELAY_ROW, DETERMINED_BOUND, DriveSetup, Estimate,
    FitOptions, FitStage, FitWatch, FlexibleError, FlexibleFit, GivenFrf, LoadSignal, MAX_MODES,
    MIN_GIVEN_LINES, MISFIT_RESIDUAL, MeasuredResponse, OutputSignal, PROMINENCE_DB, Record,
    ResponseSource, TIME_LIMIT_S, TwoMass, identify_flexible, identify_flexible_from_frf,
    identify_flexible_from_frf_watched, identify_flexible_in, identify_flexible_watched,
    identify_flexible_with, unwrapped_phase_deg,
};
pub use frf::{Frf, FrfError, RESOLVED_LINES, closed_loop_frf};
pub use record::{
    AxisError, AxisFrf, AxisSetup, AxisUnits, Channel, Column, ColumnMapping, CommandKind,
    CommandScale, DEFAULT_FORCE_CONSTANT_N_PER_A, Dialect, GivenOutput, Header, HeaderColumn,
    MeasuredRecord, MeasuredTrace, Quantity, ReadError, ReadOptions, ReadResponse, RecordError,
    RecordFile, ResponseColumn, ResponseError, ResponseUnit, Signal, StatedColumn, UNIT_NAMES,
    Unit, UnitError, axis_response, axis_trace, read_record, read_response, read_response_file,
};
pub use rigid::{
    CONSTANT_FORCE_SHARE, Cutoff, CutoffReason, HIGHEST_CUTOFF_SHARE, IdentifyError,
    MAX_LINEAR_ACCELERATION_M_PER_S2, MAX_LINEAR_SPEED_M_PER_S, MAX_ROTARY_ACCELERATION_RAD_PER_S2,
    MAX_ROTARY_SPEED_RAD_PER_S, MethodReason, Omitted, POOR_MASS_BOUND, Peaks, RESIDUAL_LIMIT,
    RigidBound, RigidBounds, RigidFit, RigidMethod, RigidOptions, RigidRow, RigidWarning, Sides,
    TWO_WAY_SHARE, Undetermined, ZERO_SPEED_SHARE, fit_rigid_model, force_from_current,
};
pub use ringing::{Decrement, RingingError, RingingFit, load_mode_from_ringing};
