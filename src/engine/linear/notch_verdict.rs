//! Why a notch placement did what it did at one resonance, in named cases and plain words: the
//! mode gain-stabilised already, notched, phase-stabilised (its loop gain crosses 1 around it, each
//! crossover far enough in phase from −1), or left without the notch it would need (over the phase
//! budget, out of reach, no section left). And the reading of a mode's crossovers from the sampled
//! loop that the phase-stabilised case rests on.
//!
//! This module judges sampled loops; it places nothing (that is `notch`'s search) and runs no
//! loop (the closed-loop poles that say "stable" are computed by its caller).

use nalgebra::Complex;
use serde::Serialize;

/// The phase margin every crossover of a mode's loop gain must keep, on every plant, for the mode
/// to count as phase-stabilised \[deg]: the angular distance of `L` from −1 there,
/// `|180° + arg L|` wrapped to at most 180°. The usual least phase margin of a loop.
pub const MIN_MODE_PHASE_MARGIN_DEG: f64 = 30.0;

/// What a placement found at one resonance, and why it placed a notch there or not.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub enum ModeVerdict {
    /// `|L|` stays the margin asked below 1 over its band without a notch of its own (the
    /// notches placed for other modes kept): gain-stabilised, no notch needed.
    GainStabilised,
    /// A notch was placed for it (within the phase budget).
    Notched,
    /// `|L|` crosses 1 around it, but on every plant judged each crossover keeps at least
    /// [`MIN_MODE_PHASE_MARGIN_DEG`] and the closed loop is stable (where the plant's model is
    /// known): phase-stabilised, no notch needed. The notch that would gain-stabilise it was
    /// over the phase budget or out of reach.
    PhaseStabilised {
        /// The least phase margin of its crossovers over the plants \[deg].
        phase_margin_deg: f64,
        /// What the least costly notch giving it the margin would cost at the crossover, if one
        /// does \[deg].
        notch_cost_deg: Option<f64>,
    },
    /// Short of the margin and not phase-stabilised: the notch that gives it the margin costs
    /// more phase at the crossover than the phase budget allows.
    OverBudget {
        /// What the least costly such notch costs \[deg].
        notch_cost_deg: f64,
    },
    /// Short of the margin and not phase-stabilised: no notch on the search's grid (width 1 %
    /// to twice the mode's frequency, any depth) gives it the margin on every plant.
    OutOfReach,
    /// Short of the margin and not phase-stabilised: every section is taken.
    NoSection,
}

impl ModeVerdict {
    /// Whether the mode needs attention: short of the margin and not phase-stabilised, notched
    /// or not (`short_with_notch`: its notch placed but its margin with it still short).
    #[must_use]
    pub fn is_concern(&self, short_with_notch: bool) -> bool {
        match self {
            Self::GainStabilised | Self::PhaseStabilised { .. } => false,
            Self::Notched => short_with_notch,
            Self::OverBudget { .. } | Self::OutOfReach | Self::NoSection => true,
        }
    }

    /// The verdict in plain words, e.g. `no notch needed: phase-stabilised, |L| crosses 1 around
    /// it with at least 147.2° of phase margin on all 17 plants (the rule asks 30°) and the loop is
    /// stable on each`; `target_db` the margin asked \[dB], `budget_deg` the phase budget \[deg],
    /// `on` where it was judged (`on all 17 plants`, `on the axis`), `stability_known` whether the
    /// closed loop's stability was computed (a model's plants, not a measured response).
    #[must_use]
    pub fn text(&self, target_db: f64, budget_deg: f64, on: &str, stability_known: bool) -> String {
        let stable = if stability_known {
            " and the loop is stable on each"
        } else {
            " (judged on the phase margins alone: a measured response's poles are not known)"
        };
        match *self {
            Self::GainStabilised => format!(
                "no notch needed: gain-stabilised, |L| stays at least {target_db:.1} dB below 1 \
                 around it {on}"
            ),
            Self::Notched => "notched".to_owned(),
            Self::PhaseStabilised {
                phase_margin_deg,
                notch_cost_deg,
            } => {
                let notch = notch_cost_deg.map_or_else(
                    || format!("; no notch could give it {target_db:.1} dB"),
                    |c| {
                        format!(
                            "; a notch giving it {target_db:.1} dB would cost {c:.1}° at the \
                             crossover, over the {budget_deg:.1}° phase budget"
                        )
                    },
                );
                format!(
                    "no notch needed: phase-stabilised, |L| crosses 1 around it with at least \
                     {phase_margin_deg:.1}° of phase margin {on} (the rule asks \
                     {MIN_MODE_PHASE_MARGIN_DEG}°){stable}{notch}"
                )
            }
            Self::OverBudget { notch_cost_deg } => format!(
                "no notch placed: the notch giving it {target_db:.1} dB would cost \
                 {notch_cost_deg:.1}° at the crossover, over the {budget_deg:.1}° phase budget \
                 (tuning.filters.phase_budget_deg), and it is not phase-stabilised"
            ),
            Self::OutOfReach => format!(
                "no notch placed: no notch gives it {target_db:.1} dB {on}, and it is not \
                 phase-stabilised"
            ),
            Self::NoSection => {
                "no notch placed: no section is left, and it is not phase-stabilised".to_owned()
            }
        }
    }
}

/// The least phase margin \[deg] of the crossovers of `|L| = 1` among the samples `loops[plant]`
/// (increasing frequencies, the same on every plant): at each sign change of `|L| − 1` between
/// neighbours, the smaller of the two neighbours' `|180° + arg L|` (wrapped to at most 180°).
/// `None` when `|L|` stays below 1 on every plant (nothing crosses), or when a plant's loop is
/// above 1 at either end of the samples (the crossing region is not enclosed: the mode merges
/// with the loop's own bandwidth or another mode's).
#[must_use]
pub(super) fn crossovers_phase_margin_deg(loops: &[Vec<Complex<f64>>]) -> Option<f64> {
    let distance = |l: &Complex<f64>| (180.0 + l.arg().to_degrees()).rem_euclid(360.0);
    let margin = |l: &Complex<f64>| {
        let d = distance(l);
        d.min(360.0 - d)
    };
    let mut least: Option<f64> = None;
    for row in loops {
        let known: Vec<&Complex<f64>> = row.iter().filter(|l| l.is_finite()).collect();
        let above = |l: &Complex<f64>| l.norm() >= 1.0;
        if known.first().is_none_or(|l| above(l)) || known.last().is_none_or(|l| above(l)) {
            return None;
        }
        for pair in known.windows(2) {
            if above(pair[0]) != above(pair[1]) {
                let m = margin(pair[0]).min(margin(pair[1]));
                least = Some(least.map_or(m, |l| l.min(m)));
            }
        }
    }
    least
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// `L = g·e^{jφ}` at each of `points` (gain, phase in degrees).
    fn sampled(points: &[(f64, f64)]) -> Vec<Complex<f64>> {
        points
            .iter()
            .map(|&(g, deg)| Complex::from_polar(g, deg.to_radians()))
            .collect()
    }

    #[test]
    fn a_crossing_pair_keeps_the_smaller_neighbours_angular_distance_from_minus_one() {
        // Up through 1 at +20° (160° from −1) and down at −100° (80° from −1).
        let one = sampled(&[
            (0.5, 10.0),
            (1.2, 20.0),
            (2.0, 0.0),
            (1.1, -90.0),
            (0.8, -100.0),
        ]);
        assert_relative_eq!(
            crossovers_phase_margin_deg(std::slice::from_ref(&one)).expect("crosses"),
            80.0,
            epsilon = 1e-9
        );
        // A second plant that crosses nearer −1 (at 170°: 10° from it) sets the least.
        let near = sampled(&[(0.5, 160.0), (1.5, 170.0), (0.5, 160.0)]);
        assert_relative_eq!(
            crossovers_phase_margin_deg(&[one, near]).expect("crosses"),
            10.0,
            epsilon = 1e-9
        );
    }

    #[test]
    fn no_crossing_or_an_open_region_is_no_phase_stabilisation() {
        let below = sampled(&[(0.5, 10.0), (0.9, 20.0), (0.5, 0.0)]);
        assert!(
            crossovers_phase_margin_deg(&[below]).is_none(),
            "|L| < 1: nothing crosses"
        );
        let open = sampled(&[(1.5, 10.0), (0.9, 20.0), (0.5, 0.0)]);
        assert!(
            crossovers_phase_margin_deg(&[open]).is_none(),
            "above 1 at the lower end: the region is not the mode's alone"
        );
    }

    #[test]
    fn only_a_mode_short_of_margin_and_not_phase_stabilised_is_a_concern() {
        let phase = ModeVerdict::PhaseStabilised {
            phase_margin_deg: 150.0,
            notch_cost_deg: Some(37.0),
        };
        assert!(!phase.is_concern(false), "phase-stabilised");
        assert!(
            !ModeVerdict::GainStabilised.is_concern(false),
            "gain-stabilised"
        );
        assert!(
            !ModeVerdict::Notched.is_concern(false),
            "notched to the margin"
        );
        assert!(
            ModeVerdict::Notched.is_concern(true),
            "notched, still short"
        );
        assert!(
            ModeVerdict::OverBudget {
                notch_cost_deg: 37.0
            }
            .is_concern(false),
            "over budget"
        );
        let text = phase.text(6.0, 15.0, "on all 17 plants", true);
        assert!(
            text.contains("phase-stabilised")
                && text.contains("150.0°")
                && text.contains("37.0°")
                && text.contains("15.0° phase budget"),
            "{text}"
        );
    }
}
