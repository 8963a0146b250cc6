//! Why a record cannot be identified as a flexible model, each reason with what to change in the
//! experiment. The floor of the flexible models: it names no model.

use thiserror::Error;

use crate::engine::identification::frf::FrfError;

/// Why a record cannot be identified; each says what to change in the experiment.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum FlexibleError {
    /// The response cannot be estimated (too short, malformed).
    #[error(transparent)]
    Frf(#[from] FrfError),
    /// The trace has no current column.
    #[error("the record has no current column: map the drive's current")]
    NoCurrent,
    /// The time steps of a trace are not uniform.
    #[error(
        "the time steps must be uniform for a frequency response: row {row} steps {step_s} s, \
         the mean is {mean_s} s"
    )]
    UnevenSampling {
        /// The CSV row (1-based, the header first).
        row: usize,
        /// Its step \[s].
        step_s: f64,
        /// The mean step \[s].
        mean_s: f64,
    },
    /// A known drive figure out of range.
    #[error("{field} = {value}: {allowed}")]
    DriveSetup {
        /// The field.
        field: &'static str,
        /// Its value.
        value: f64,
        /// What is allowed.
        allowed: &'static str,
    },
    /// A line of a given frequency response out of range.
    #[error("line {line} of the measured response: {field} = {value}; {allowed}")]
    GivenLine {
        /// The line, 1-based in the response's order.
        line: usize,
        /// The field: `frequency_hz`, `response` or `coherence`.
        field: &'static str,
        /// Its value (for a count mismatch, the count).
        value: f64,
        /// What is allowed.
        allowed: &'static str,
    },
    /// A given frequency response with too few lines to fit.
    #[error(
        "the measured response holds {lines} lines; the fit needs at least {needed}: measure \
         more lines over the band"
    )]
    TooFewLines {
        /// Its lines.
        lines: usize,
        /// The fewest the fit takes.
        needed: usize,
    },
    /// The reference signal has no power.
    #[error(
        "the {reference} carries no signal: record the excitation added to the current reference"
    )]
    NotExcited {
        /// Which column was the reference.
        reference: &'static str,
    },
    /// The current was clipped for too much of the record.
    #[error(
        "the current is at its limit ({limit_a} A) in {percent:.1} % of the record \
         ({samples} samples; at most 1 % is allowed): lower the excitation's amplitude or the \
         stabilising loop's gains"
    )]
    Saturated {
        /// The limit \[A].
        limit_a: f64,
        /// Samples at it.
        samples: usize,
        /// Their share [%].
        percent: f64,
    },
    /// The coherence is too low to fit.
    #[error(
        "the coherence over the excited band {from_hz:.2} to {to_hz:.2} Hz averages {mean:.2}, \
         below 0.5: raise the excitation's amplitude, lengthen the record, or lower the \
         measurement noise"
    )]
    LowCoherence {
        /// The band's bottom \[Hz].
        from_hz: f64,
        /// Its top \[Hz].
        to_hz: f64,
        /// The mean coherence [-].
        mean: f64,
    },
    /// The resonance or the anti-resonance is not inside the excited band.
    #[error(
        "the excited band {from_hz:.2} to {to_hz:.2} Hz does not hold the two-mass shape: the \
         motor's accelerance has its {extreme} at {at_hz:.2} Hz, {edge}; excite from a third of \
         the expected anti-resonance to three times the expected resonance"
    )]
    NoMode {
        /// The band's bottom \[Hz].
        from_hz: f64,
        /// Its top \[Hz].
        to_hz: f64,
        /// "maximum (the resonance)" or "minimum (the anti-resonance)".
        extreme: &'static str,
        /// Where it is \[Hz].
        at_hz: f64,
        /// What is wrong with it.
        edge: &'static str,
    },
    /// The fit did not end within its time limit.
    #[error(
        "the fit did not end within its time limit of {limit_s} s ({stage}); the record may be \
         longer than it needs, or the response not what a flexible axis gives: cut the band \
         (--band) or ask for fewer modes (--modes)"
    )]
    OutOfTime {
        /// The limit \[s].
        limit_s: f64,
        /// The stage it was in.
        stage: &'static str,
    },
    /// The fit was cancelled.
    #[error("the fit was cancelled")]
    Cancelled,
}
