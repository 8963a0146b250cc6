//! The elements a strategy declares beside its equations: the anti-windup rules of its integrals
//! ([`Windup`], [`Integrator`]) and its drive filters ([`LawFilters`]: on the speed estimate and
//! on the current set-point). A floor of `law`, beside `expr`: it names no other file of it, and
//! it steps nothing (the [`ControlLaw`](super::ControlLaw) does).

use serde::Serialize;

use crate::engine::control::filter::Sections;

/// When an integral holds its value while the drive clips the current (anti-windup).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Windup {
    /// Conditional integration (the P/PI speed loop): it holds while the current is clipped and
    /// its increment has the sign of the unclipped command, i.e. would deepen the saturation.
    SameSignAsCommand,
    /// It holds whenever the current is clipped (the PFC integral actions).
    WhileClipped,
}

/// A state of the law that integrates, and its anti-windup rule.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct Integrator {
    /// The state's index.
    pub state: usize,
    /// When it holds.
    pub rule: Windup,
}

/// A law's drive filters: on the speed estimate its speed loop reads, and on the current
/// set-point it sends (before the clip).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LawFilters {
    /// On the speed estimate `(y(n) − y(n−1))/Te`.
    pub speed: Sections,
    /// On the current command, the drive clipping their output.
    pub current: Sections,
}

impl LawFilters {
    /// Whether there is none.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.speed.is_empty() && self.current.is_empty()
    }
}
