//! A law's planner part computed before the run: every equation's terms over the reference
//! signals summed for every sample at once ([`Feedforward`], from [`ControlLaw::feedforward`]),
//! since they depend on the planned move only, and the step that adds them to the feedback
//! part, compiled for the law's number of states ([`Planned`], handed to a [`WithPlanned`]
//! visitor by [`ControlLaw::with_planned`]): the same current as [`ControlLaw::step`], bit for
//! bit.

use std::borrow::Cow;

use super::compiled::{ControlLaw, EQUATIONS, LawState};
use super::expr::ReferenceSignal;
use crate::engine::model::trajectory::SampledReference;

/// Adds the `(coefficient, signal)` terms to every sample of `row`, in their order:
/// `((row + a·x) + b·y) + …`, one pass for each four of them.
fn add_terms(row: &mut [f64], terms: &[(f64, Cow<'_, [f64]>)]) {
    for chunk in terms.chunks(4) {
        match chunk {
            [(a, x)] => {
                for (s, x) in row.iter_mut().zip(x.iter()) {
                    *s += a * x;
                }
            }
            [(a, x), (b, y)] => {
                for ((s, x), y) in row.iter_mut().zip(x.iter()).zip(y.iter()) {
                    *s = *s + a * x + b * y;
                }
            }
            [(a, x), (b, y), (c, z)] => {
                let signals = x.iter().zip(y.iter()).zip(z.iter());
                for (s, ((x, y), z)) in row.iter_mut().zip(signals) {
                    *s = *s + a * x + b * y + c * z;
                }
            }
            [(a, x), (b, y), (c, z), (d, w), ..] => {
                let signals = x.iter().zip(y.iter()).zip(z.iter()).zip(w.iter());
                for (s, (((x, y), z), w)) in row.iter_mut().zip(signals) {
                    *s = *s + a * x + b * y + c * z + d * w;
                }
            }
            // A chunk is never empty.
            [] => {}
        }
    }
}

/// The planner's part of every equation of a law over a whole run, evaluated at once before
/// the feedback loop: it depends on the planned move only.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Feedforward {
    /// Each equation's planner part (0: the command, `1 + i`: state `i`) at every sample;
    /// empty for an equation without one, whose part is 0.
    parts: [Vec<f64>; EQUATIONS],
}

impl Feedforward {
    /// The planner parts of the first `equations` equations at sample `n`, the others 0 (0
    /// where an equation has none, or beyond the run).
    #[inline(always)]
    fn plan(&self, n: usize, equations: usize) -> [f64; EQUATIONS] {
        let mut plan = [0.0; EQUATIONS];
        for (slot, part) in plan.iter_mut().zip(&self.parts).take(equations) {
            *slot = part.get(n).copied().unwrap_or(0.0);
        }
        plan
    }
}

impl ControlLaw {
    /// The planner's part of every equation over the first `samples` samples of `reference`
    /// (which must hold the law's horizon beyond them), for [`Self::step_with`].
    #[must_use]
    pub(crate) fn feedforward(&self, reference: &SampledReference, samples: usize) -> Feedforward {
        let p = &self.program;
        let mut start = 0;
        let mut parts: [Vec<f64>; EQUATIONS] = Default::default();
        for (part, &count) in parts.iter_mut().zip(&p.planner_counts) {
            let terms = &p.planner[start..start + count];
            start += count;
            // Each term's signal over the samples: the sampled move where it reaches, the
            // set-points' own reading beyond (borrowed when the move holds them all).
            let signals: Vec<(f64, Cow<'_, [f64]>)> = terms
                .iter()
                .map(|t| {
                    let signal = self.references[t.value];
                    let (series, offset) = match signal {
                        ReferenceSignal::Position { ahead_samples } => {
                            (&reference.position_m, ahead_samples)
                        }
                        ReferenceSignal::Velocity => (&reference.velocity_m_per_s, 0),
                        ReferenceSignal::Acceleration => (&reference.acceleration_m_per_s2, 0),
                        ReferenceSignal::Jerk => (&reference.jerk_m_per_s3, 0),
                    };
                    let available = series.get(offset..).unwrap_or_default();
                    let available = available.get(..samples).unwrap_or(available);
                    let values = if available.len() == samples {
                        Cow::Borrowed(available)
                    } else {
                        let beyond =
                            (available.len()..samples).map(|n| signal.sample(reference, n));
                        Cow::Owned(available.iter().copied().chain(beyond).collect())
                    };
                    (t.coef, values)
                })
                .collect();
            // The terms are summed from 0.0 in their order, as the per-sample `step` sums them:
            // the first one writes the row, the others are added up to four a pass.
            let Some(((a, x), others)) = signals.split_first() else {
                continue;
            };
            let mut row: Vec<f64> = x.iter().map(|x| 0.0 + a * x).collect();
            add_terms(&mut row, others);
            *part = row;
        }
        Feedforward { parts }
    }

    /// As [`Self::step`], with the planner's part computed before the loop
    /// ([`Self::feedforward`]): the same current, at a fraction of the cost.
    #[cfg(test)]
    pub(crate) fn step_with(
        &self,
        state: &mut LawState,
        measured_m: f64,
        feedforward: &Feedforward,
        n: usize,
    ) -> f64 {
        self.feedback_step(state, measured_m, &feedforward.plan(n, EQUATIONS))
    }

    /// Runs `visitor` with [`Self::step_with`] compiled for the law's number of states
    /// ([`Planned`]), for a loop that steps it to be compiled for it too; gives the visitor back
    /// for a law wider than [`MAX_LAW_STATES`](super::MAX_LAW_STATES) (which
    /// [`LawBuilder::finish`](super::LawBuilder::finish) refuses).
    pub(crate) fn with_planned<'a, V: WithPlanned>(
        &'a self,
        feedforward: &'a Feedforward,
        visitor: V,
    ) -> Result<V::Output, V> {
        let law = self;
        Ok(match self.program.states {
            0 => visitor.run(Planned::<0> { law, feedforward }),
            1 => visitor.run(Planned::<1> { law, feedforward }),
            2 => visitor.run(Planned::<2> { law, feedforward }),
            3 => visitor.run(Planned::<3> { law, feedforward }),
            4 => visitor.run(Planned::<4> { law, feedforward }),
            5 => visitor.run(Planned::<5> { law, feedforward }),
            6 => visitor.run(Planned::<6> { law, feedforward }),
            _ => return Err(visitor),
        })
    }
}

/// [`ControlLaw::step_with`] of a law with `N` states, compiled for them
/// ([`ControlLaw::with_planned`]).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Planned<'a, const N: usize> {
    pub(super) law: &'a ControlLaw,
    feedforward: &'a Feedforward,
}

impl<const N: usize> Planned<'_, N> {
    /// [`ControlLaw::step_with`] at sample `n`: the same current, bit for bit.
    #[inline(always)]
    pub(crate) fn step(&self, state: &mut LawState, measured_m: f64, n: usize) -> f64 {
        // Only the equations the law has: the others' parts are empty.
        let plan = self.feedforward.plan(n, N + 1);
        self.law.feedback::<N>(state, measured_m, &plan)
    }
}

/// What runs with a law's [`Planned`] step, whatever its number of states
/// ([`ControlLaw::with_planned`]).
pub(crate) trait WithPlanned {
    /// What the run gives.
    type Output;

    /// Runs with `step`.
    fn run<const N: usize>(self, step: Planned<'_, N>) -> Self::Output;
}
