//! What a law's equations are written in: the variables they read (the controller's states, the
//! measured motor position, the reference signals taken from the planner ([`ReferenceSignal`]),
//! the named intermediate signals, the filtered speed and the applied current) and their linear
//! combinations ([`Expr`]) with their arithmetic. A floor of `law`: it names no other file of
//! it, and it collects nothing (the [`LawBuilder`](super::LawBuilder) does).

use std::ops::{Add, Mul, Sub};

use serde::Serialize;

use crate::engine::model::trajectory::Setpoints;

/// One reference signal a controller reads at sample `n`, taken from the planner.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
pub enum ReferenceSignal {
    /// The set-point `c(n + ahead_samples)` \[m] (held at its last value beyond the end).
    Position {
        /// How many samples ahead of `n` \[samples].
        ahead_samples: usize,
    },
    /// The planner's speed at `n` [m/s].
    Velocity,
    /// The planner's acceleration at `n` [m/s²].
    Acceleration,
    /// The planner's jerk at `n` [m/s³].
    Jerk,
}

impl ReferenceSignal {
    /// The signal's value at sample `n` of the planner's `setpoints`.
    #[must_use]
    pub fn sample<S: Setpoints + ?Sized>(self, setpoints: &S, n: usize) -> f64 {
        match self {
            Self::Position { ahead_samples } => setpoints.position_m(n + ahead_samples),
            Self::Velocity => setpoints.velocity_m_per_s(n),
            Self::Acceleration => setpoints.acceleration_m_per_s2(n),
            Self::Jerk => setpoints.jerk_m_per_s3(n),
        }
    }

    /// Its SI unit: `m`, `m/s`, `m/s²` or `m/s³`.
    #[must_use]
    pub fn unit(self) -> &'static str {
        match self {
            Self::Position { .. } => "m",
            Self::Velocity => "m/s",
            Self::Acceleration => "m/s²",
            Self::Jerk => "m/s³",
        }
    }

    /// A short human name, e.g. `c(n+17)`.
    #[must_use]
    pub fn label(self) -> String {
        match self {
            Self::Position { ahead_samples: 0 } => "c(n)".to_owned(),
            Self::Position { ahead_samples } => format!("c(n+{ahead_samples})"),
            Self::Velocity => "planner speed".to_owned(),
            Self::Acceleration => "planner acceleration".to_owned(),
            Self::Jerk => "planner jerk".to_owned(),
        }
    }
}

/// A variable of the law's equations.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Var {
    /// Controller state `i` now.
    State(usize),
    /// The measured motor position `y(n)`.
    Measured,
    /// Reference signal `k`.
    Reference(usize),
    /// Intermediate signal `k`, computed before the state updates.
    Signal(usize),
    /// The speed estimate through the speed-feedback filters.
    FilteredSpeed,
    /// The current the drive applies: the command clipped to the limit.
    Applied,
}

/// A linear combination of the law's variables.
#[derive(Clone, Debug, Default)]
pub struct Expr(pub(super) Vec<(Var, f64)>);

impl Expr {
    /// Zero.
    #[must_use]
    pub fn zero() -> Self {
        Self(Vec::new())
    }

    /// The measured motor position `y(n)` \[m].
    #[must_use]
    pub fn measured() -> Self {
        Self(vec![(Var::Measured, 1.0)])
    }

    /// The state `index` now.
    #[must_use]
    pub fn state(index: usize) -> Self {
        Self(vec![(Var::State(index), 1.0)])
    }

    /// The current the drive applies (the law's command clipped to the limit; the command
    /// itself in the linear part).
    #[must_use]
    pub fn applied_current() -> Self {
        Self(vec![(Var::Applied, 1.0)])
    }
}

impl Add for Expr {
    type Output = Self;
    fn add(mut self, other: Self) -> Self {
        self.0.extend(other.0);
        self
    }
}

impl Sub for Expr {
    type Output = Self;
    fn sub(self, other: Self) -> Self {
        self + other * -1.0
    }
}

impl Mul<f64> for Expr {
    type Output = Self;
    fn mul(mut self, k: f64) -> Self {
        for term in &mut self.0 {
            term.1 *= k;
        }
        self
    }
}
