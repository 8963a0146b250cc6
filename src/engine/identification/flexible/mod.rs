//! The flexible models identified from a frequency-response experiment: the two-mass model of
//! eq. 1-2, the chain of masses with more modes, and the order the record asks for.
//!
//! The response from the current to the motor position (and to the load, when a load position
//! or acceleration is recorded) is estimated from the record ([`super::frf`]: from the
//! excitation when the record has it, so that a closed-loop record is not biased by its loop).
//! Then `m1, m2, k, c, fv` are fitted to it by Levenberg–Marquardt ([`super::least_squares`]),
//! on the logarithms of the parameters (all positive), with the force constant, the sample time
//! and the current loop known from the drive; each model's response is the exact sampled one,
//! and the residual of a line the complex logarithm of model over measurement. Where the
//! response shows more modes than one, a chain is fitted beside it and kept when Akaike's
//! criterion says so.
//!
//! Its files, from the floor up; a file uses only the ones before it here:
//!
//! - `error`: why a record cannot be identified ([`FlexibleError`]).
//! - `watch`: what a caller watches a fit by and stops it with ([`FitWatch`], [`FitStage`]).
//! - `record`: what the fit is given: the drive's set-up, the record, its load and output
//!   signals.
//! - `given`: a frequency response measured elsewhere ([`GivenFrf`]), checked and turned into
//!   the motor position's.
//! - `sampled`: the exact sampled response of a model written as modes.
//! - `response`: the measured response, a figure with its bound, and a model with a sampled
//!   response: its residuals, its fit, its RMS and the information criterion.
//! - `two_mass`: the two-mass model ([`TwoMass`]), its start from the accelerance's peaks, its
//!   fit.
//! - `chain`: the chain of masses ([`Chain`]), its start from the measured spectra, its fit.
//! - `fit`: the identified model ([`FlexibleFit`]) and what is read from it.
//! - `order`: the order the response asks for, and the warnings about the model the fit gives.
//! - `gather`: the two-mass fit from its start, the order, and the [`FlexibleFit`] gathered with
//!   its warnings.
//! - `identify`: the entry points ([`identify_flexible`], [`identify_flexible_in`],
//!   [`identify_flexible_with`], and from a given response [`identify_flexible_from_frf`]; each
//!   watched and cancellable, [`identify_flexible_watched`],
//!   [`identify_flexible_from_frf_watched`]), bounded by a time limit ([`TIME_LIMIT_S`]).

mod chain;
mod chain_start;
mod error;
mod fit;
mod gather;
mod given;
mod identify;
mod order;
mod record;
mod response;
mod sampled;
mod two_mass;
mod watch;

pub use chain::{Chain, ChainFit, MAX_MODES};
pub use error::FlexibleError;
pub use fit::{CURRENT_LOOP_ROW, DELAY_ROW, FlexibleFit, ResponseSource};
pub use given::{GivenFrf, MIN_GIVEN_LINES};
pub use identify::{
    FitOptions, TIME_LIMIT_S, identify_flexible, identify_flexible_from_frf,
    identify_flexible_from_frf_watched, identify_flexible_in, identify_flexible_watched,
    identify_flexible_with,
};
pub use order::MISFIT_RESIDUAL;
pub use record::{DriveSetup, LoadSignal, OutputSignal, Record};
pub use response::{
    DETERMINED_BOUND, Estimate, MeasuredResponse, PROMINENCE_DB, unwrapped_phase_deg,
};
pub use two_mass::TwoMass;
pub use watch::{FitStage, FitWatch};
