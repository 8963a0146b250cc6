//! The planner's set-points by sample index, as the controllers read them ([`Setpoints`]): a
//! move sampled every `Te` and kept ([`SampledReference`], with the [`Series`] asked for), and
//! the sample times themselves ([`sample_times`]). The floor of `trajectory`: it names no other
//! file of it; how a move is planned, and read sample by sample without keeping it
//! ([`OnDemand`](super::OnDemand)), is [`super::Trajectory`]'s.

/// A trajectory sampled every `Te`: index `n` is time `n·Te`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SampledReference {
    /// Position \[m].
    pub position_m: Vec<f64>,
    /// Speed [m/s].
    pub velocity_m_per_s: Vec<f64>,
    /// Acceleration [m/s²].
    pub acceleration_m_per_s2: Vec<f64>,
    /// Jerk [m/s³].
    pub jerk_m_per_s3: Vec<f64>,
}

/// The planner's set-point by sample index `n` (time `n·Te`), as the controllers read it: from
/// a [`SampledReference`] kept in memory, or computed on demand
/// ([`OnDemand`](super::OnDemand)) for runs too long to keep.
pub trait Setpoints {
    /// Position at sample `n` \[m].
    fn position_m(&self, n: usize) -> f64;
    /// Speed at sample `n` [m/s].
    fn velocity_m_per_s(&self, n: usize) -> f64;
    /// Acceleration at sample `n` [m/s²].
    fn acceleration_m_per_s2(&self, n: usize) -> f64;
    /// Jerk at sample `n` [m/s³].
    fn jerk_m_per_s3(&self, n: usize) -> f64;

    /// The positions of samples `0..samples` \[m].
    fn positions_m(&self, samples: usize) -> Vec<f64> {
        (0..samples).map(|n| self.position_m(n)).collect()
    }

    /// The speeds of samples `0..samples` [m/s].
    fn velocities_m_per_s(&self, samples: usize) -> Vec<f64> {
        (0..samples).map(|n| self.velocity_m_per_s(n)).collect()
    }
}

impl Setpoints for SampledReference {
    /// Held at its last value beyond the samples (0 when there are none).
    fn position_m(&self, n: usize) -> f64 {
        self.position_m
            .get(n)
            .or(self.position_m.last())
            .copied()
            .unwrap_or(0.0)
    }

    /// 0 beyond the samples.
    fn velocity_m_per_s(&self, n: usize) -> f64 {
        self.velocity_m_per_s.get(n).copied().unwrap_or(0.0)
    }

    /// 0 beyond the samples.
    fn acceleration_m_per_s2(&self, n: usize) -> f64 {
        self.acceleration_m_per_s2.get(n).copied().unwrap_or(0.0)
    }

    /// 0 beyond the samples.
    fn jerk_m_per_s3(&self, n: usize) -> f64 {
        self.jerk_m_per_s3.get(n).copied().unwrap_or(0.0)
    }

    fn positions_m(&self, samples: usize) -> Vec<f64> {
        match self.position_m.get(..samples) {
            Some(kept) => kept.to_vec(),
            None => (0..samples).map(|n| self.position_m(n)).collect(),
        }
    }

    fn velocities_m_per_s(&self, samples: usize) -> Vec<f64> {
        match self.velocity_m_per_s.get(..samples) {
            Some(kept) => kept.to_vec(),
            None => (0..samples).map(|n| self.velocity_m_per_s(n)).collect(),
        }
    }
}

/// The times `n·te_s` \[s] of the samples `n` in `0..samples` (the index converted exactly below
/// 2^53 samples). Each time on its own, so that a loop that only collects them is not held up
/// by a running count.
pub fn sample_times(samples: usize, te_s: f64) -> impl ExactSizeIterator<Item = f64> {
    (0..samples).map(move |n| n as f64 * te_s)
}

/// Which series of a move to sample besides its position and speed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Series {
    /// The acceleration.
    pub acceleration: bool,
    /// The jerk.
    pub jerk: bool,
}

impl Series {
    /// Every series.
    pub const ALL: Self = Self {
        acceleration: true,
        jerk: true,
    };
}
