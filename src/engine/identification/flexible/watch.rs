//! What a caller watches a flexible fit by and stops it with: the stage it is in ([`FitStage`])
//! and a cancel flag ([`FitWatch`]), for the window's progress line and its Cancel button. It
//! knows nothing of how a fit is made.

use std::sync::atomic::AtomicBool;

/// The stage a fit is in, as [`FitWatch::progress`] reports it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FitStage {
    /// Estimating the responses from the record.
    Estimating,
    /// Fitting the two-mass model.
    TwoMass,
    /// Fitting a chain of this many modes.
    Chain(usize),
}

impl FitStage {
    /// The stage in words, for a progress line.
    #[must_use]
    pub fn text(self) -> String {
        match self {
            Self::Estimating => "estimating the response".to_owned(),
            Self::TwoMass => "fitting the two-mass model".to_owned(),
            Self::Chain(modes) => format!("fitting a {modes}-mode chain"),
        }
    }
}

/// What a caller watches a fit by and stops it with (the window's progress and Cancel).
#[derive(Clone, Copy)]
pub struct FitWatch<'a> {
    /// Called as each stage starts.
    pub progress: &'a (dyn Fn(FitStage) + Sync),
    /// Set to stop the fit: it ends with [`FlexibleError::Cancelled`](super::FlexibleError::Cancelled).
    pub cancel: &'a AtomicBool,
}

impl std::fmt::Debug for FitWatch<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FitWatch")
            .field("cancel", &self.cancel)
            .finish_non_exhaustive()
    }
}

/// Never set: the cancel flag of a fit nobody watches.
static NEVER: AtomicBool = AtomicBool::new(false);

impl FitWatch<'static> {
    /// Nobody watches: no progress, never cancelled.
    #[must_use]
    pub fn none() -> Self {
        Self {
            progress: &|_| {},
            cancel: &NEVER,
        }
    }
}
