//! The identified flexible model ([`FlexibleFit`]): the two-mass fit's figures with their bounds,
//! the chain when the record asks for more modes, the measured responses and what the engineer
//! should know; and what is read from it: its rows, the measured axis a notch placement judges,
//! the plant with its mechanics. It is what the fit gives, not how it is made
//! ([`identify_flexible_with`](super::identify_flexible_with)).

use std::f64::consts::TAU;

use realfft::num_complex::Complex64;

use super::chain::ChainFit;
use super::record::OutputSignal;
use super::response::{Estimate, MeasuredResponse};
use super::two_mass::TwoMass;
use crate::engine::identification::digits::{figure_text, quantity_text};
use crate::engine::linear::AxisResponse;
use crate::engine::model::plant::{Mode, PlantConfig};

/// Where a flexible fit's measured response comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ResponseSource {
    /// Estimated from a record's excitation column (unbiased in closed loop).
    Excitation,
    /// Estimated from a record's current (no excitation column: biased in closed loop toward
    /// the inverse of its controller).
    Current,
    /// Given, measured elsewhere ([`GivenFrf`](super::GivenFrf)).
    Given,
}

impl ResponseSource {
    /// Whether the response was estimated from an excitation column.
    #[must_use]
    pub fn from_excitation(self) -> bool {
        self == Self::Excitation
    }
}

/// The identified flexible model.
#[derive(Clone, Debug, PartialEq)]
pub struct FlexibleFit {
    /// The fitted parameters.
    pub model: TwoMass,
    /// `m1` \[kg].
    pub m1_kg: Estimate,
    /// `m2` \[kg].
    pub m2_kg: Estimate,
    /// `m1 + m2` \[kg].
    pub total_mass_kg: Estimate,
    /// `k` [N/m].
    pub stiffness_n_per_m: Estimate,
    /// `c` [N·s/m].
    pub damper_n_s_per_m: Estimate,
    /// `fv` [N·s/m].
    pub viscous_friction_n_s_per_m: Estimate,
    /// The free resonance `√(k·(1/m1 + 1/m2))` \[Hz].
    pub resonance_hz: Estimate,
    /// The resonance's damping ratio [-].
    pub resonance_damping: f64,
    /// The anti-resonance `√(k/m2)`, the load's mode \[Hz].
    pub anti_resonance_hz: Estimate,
    /// The anti-resonance's damping ratio `c/(2√(k·m2))` [-].
    pub anti_resonance_damping: Estimate,
    /// RMS over the used lines of `|ln(model/measured)|`: the fit's typical relative error [-].
    pub residual_rms: f64,
    /// The excited band the fit used \[Hz].
    pub band_hz: (f64, f64),
    /// Mean coherence over the band [-]; `None` for a measured response given without one.
    pub mean_coherence: Option<f64>,
    /// Share of the samples at which the current was at its limit [-].
    pub saturated_share: f64,
    /// Where the measured response comes from.
    pub source: ResponseSource,
    /// The motor's response, then the load's when recorded.
    pub responses: Vec<MeasuredResponse>,
    /// Iterations of the two-mass fit.
    pub iterations: usize,
    /// Whether the two-mass fit converged.
    pub converged: bool,
    /// Whether the model the fit gives misses the record beyond what its noise explains (said
    /// in [`Self::warnings`]).
    pub misfit: bool,
    /// Whether `fv` was held (at
    /// [`DriveSetup::viscous_friction_n_s_per_m`](super::DriveSetup::viscous_friction_n_s_per_m))
    /// because the band does not determine it; its bound is then 0.
    pub viscous_friction_fixed: bool,
    /// How many times the motor reversed during the record (beyond a dead band of four encoder
    /// counts): where it did, dry friction's equivalent damping is in the fitted `fv`.
    pub reversals: usize,
    /// Whether the fitted `fv` is biased by dry friction: it was fitted (not held) from a record
    /// in which the axis reversed. Its statistical bound then does not hold.
    pub viscous_friction_biased: bool,
    /// The resonances the measured motor response shows: the accelerance's maxima standing at
    /// least [`PROMINENCE_DB`](super::PROMINENCE_DB) above the response on either side \[Hz],
    /// lowest first. A two-mass axis shows one; each further mode adds one.
    pub measured_resonances_hz: Vec<f64>,
    /// The anti-resonances it shows, its minima as deep \[Hz].
    pub measured_anti_resonances_hz: Vec<f64>,
    /// What the engineer should know about the record (each a sentence).
    pub warnings: Vec<String>,
    /// The fit with more modes, when the response asked for one (it shows more than one
    /// resonance or anti-resonance, the two-mass model misfits) or one was asked for.
    pub chain: Option<ChainFit>,
    /// The modes of the model the fit gives: 1 (the two-mass model above) or the chain's, the
    /// one of lower information criterion unless an order was asked for.
    pub modes: usize,
    /// The two-mass fit's information criterion, over the same residuals as the chain's.
    pub two_mass_information: f64,
    /// How the order was chosen, a sentence.
    pub order_note: String,
    /// The drive's pure delay fitted with the two-mass model (its computation, the lag of a
    /// current loop it was not told about) \[s], ≥ 0; `None` where the record shows none (its
    /// 95 % interval holds 0, or it came out negative: left out and the model fitted without
    /// it). The chain's is [`ChainFit::delay_s`]; the model the fit gives,
    /// [`Self::model_delay_s`]. Not part of the plant: an Apply does not write it.
    pub delay_s: Option<Estimate>,
    /// The current loop's bandwidth the drive's set-up gave \[Hz]; `None`: ideal, its lag then
    /// in the fitted delay.
    pub current_loop_bandwidth_hz: Option<f64>,
}

/// The name of the fitted delay's row in [`FlexibleFit::model_rows`].
pub const DELAY_ROW: &str = "drive delay";
/// The name of the current loop's row in [`FlexibleFit::model_rows`].
pub const CURRENT_LOOP_ROW: &str = "current loop";

/// A fitted delay as its row shows it: `0.7512 ms ± 2.1 %`, or that the record shows none.
fn delay_text(delay_s: Option<Estimate>) -> String {
    delay_s.map_or_else(
        || "none (the record shows none beyond its noise: left out)".to_owned(),
        |d| {
            Estimate {
                value: d.value * 1e3,
                ..d
            }
            .text(4, "ms")
        },
    )
}

/// The damping ratio of the resonance at `resonance_hz` in the motor response `lines`
/// (frequency, position per current): the half-power width of the accelerance `ω²·|H|` about its
/// peak there, `ζ = (f₊ − f₋)/(2·f)`, each side interpolated between lines; `None` when a side does
/// not fall to half power within 30 % of the resonance (a neighbouring mode or the band's edge).
fn half_power_damping(lines: &[(f64, Complex64)], resonance_hz: f64) -> Option<f64> {
    let accelerance = |k: usize| {
        let (f, h) = lines[k];
        (TAU * f).powi(2) * h.norm()
    };
    let peak = (0..lines.len())
        .filter(|&k| (lines[k].0 / resonance_hz - 1.0).abs() < 0.05)
        .max_by(|&a, &b| accelerance(a).total_cmp(&accelerance(b)))?;
    let half = accelerance(peak) / std::f64::consts::SQRT_2;
    let crossing = |step: isize| -> Option<f64> {
        let mut k = peak;
        loop {
            let next = k.checked_add_signed(step).filter(|&n| n < lines.len())?;
            if (lines[next].0 / resonance_hz - 1.0).abs() > 0.3 {
                return None;
            }
            if accelerance(next) <= half {
                let share = (accelerance(k) - half) / (accelerance(k) - accelerance(next));
                return Some(lines[k].0 + share * (lines[next].0 - lines[k].0));
            }
            k = next;
        }
    };
    let (below, above) = (crossing(-1)?, crossing(1)?);
    Some(((above - below) / (2.0 * lines[peak].0)).clamp(1e-3, 0.3))
}

impl FlexibleFit {
    /// The measured motor response as a notch placement judges an axis
    /// ([`crate::engine::linear::place_notches_on`]): the estimate from the current to the motor
    /// position at the lines the fit used, interpolated linearly between neighbouring lines, and
    /// outside them the fitted model's (`plant`, the drive the record was taken on, with the fit
    /// applied, sampled at `sample_time_s`): a loop usually crosses over below the lowest line a
    /// record resolves, where the fitted rigid-body line is what the axis does. With the
    /// resonances the measured response shows, each with the damping ratio of its own half-power
    /// width in the measured accelerance (the fitted resonance's where the width cannot be read).
    /// `None` without a motor response or with fewer than two lines used.
    #[must_use]
    pub fn measured_axis(
        &self,
        plant: &PlantConfig,
        sample_time_s: f64,
    ) -> Option<AxisResponse<'_>> {
        let motor = self
            .responses
            .iter()
            .find(|r| r.output == OutputSignal::MotorPosition)?;
        let lines: Vec<(f64, Complex64)> = motor
            .frf
            .frequency_hz
            .iter()
            .zip(&motor.frf.response)
            .zip(&motor.used)
            .filter(|(_, used)| **used)
            .map(|((f, h), _)| (*f, *h))
            .collect();
        if lines.len() < 2 {
            return None;
        }
        let modes = self
            .measured_resonances_hz
            .iter()
            .map(|&frequency_hz| Mode {
                frequency_hz,
                damping_ratio: half_power_damping(&lines, frequency_hz)
                    .unwrap_or(self.resonance_damping),
            })
            .collect();
        let model = AxisResponse::of_plant(&self.applied_to(plant), sample_time_s).response;
        Some(AxisResponse {
            response: Box::new(move |f| {
                let k = lines.partition_point(|(line, _)| *line < f);
                match (k.checked_sub(1).and_then(|k| lines.get(k)), lines.get(k)) {
                    (Some(lo), Some(hi)) => {
                        let share = (f - lo.0) / (hi.0 - lo.0);
                        Some(lo.1 + (hi.1 - lo.1) * share)
                    }
                    _ => model(f),
                }
            }),
            modes,
        })
    }

    /// The model the fit gives, in words: `two-mass model` or `3-mode chain`.
    #[must_use]
    pub fn model_name(&self) -> String {
        if self.modes > 1 {
            format!("{}-mode chain", self.modes)
        } else {
            "two-mass model".to_owned()
        }
    }

    /// The coherence in words: `mean coherence 0.997`, or that the measured response holds
    /// none; the same in the command line, the window and the report.
    #[must_use]
    pub fn coherence_text(&self) -> String {
        self.mean_coherence.map_or_else(
            || "no coherence in the measured response".to_owned(),
            |c| format!("mean coherence {c:.3}"),
        )
    }

    /// The fitted figures as a table lists them: name, and value with unit and 95 % bound
    /// (`fv` held says so); the same rows in the command line, the window and the report.
    #[must_use]
    pub fn rows(&self) -> Vec<(&'static str, String)> {
        let fv = if self.viscous_friction_fixed {
            format!(
                "{} N·s/m (held: not determined by the band)",
                figure_text(self.viscous_friction_n_s_per_m.value, 3)
            )
        } else if self.viscous_friction_biased {
            format!(
                "{} N·s/m (biased high by dry friction: the axis reversed {} times; no bound)",
                figure_text(self.viscous_friction_n_s_per_m.value, 3),
                self.reversals
            )
        } else {
            self.viscous_friction_n_s_per_m.text(3, "N·s/m")
        };
        vec![
            ("motor mass m1", self.m1_kg.text(3, "kg")),
            ("load mass m2", self.m2_kg.text(3, "kg")),
            ("total mass m1 + m2", self.total_mass_kg.text(3, "kg")),
            ("stiffness k", self.stiffness_n_per_m.text(0, "N/m")),
            ("damper c", self.damper_n_s_per_m.text(3, "N·s/m")),
            ("viscous friction fv", fv),
            ("resonance", self.resonance_hz.text(4, "Hz")),
            (
                "resonance damping ratio",
                format!("{:.4}", self.resonance_damping),
            ),
            (
                "anti-resonance (load mode)",
                self.anti_resonance_hz.text(4, "Hz"),
            ),
            (
                "load-mode damping ratio ζ",
                self.anti_resonance_damping.text(4, ""),
            ),
            (
                "cancelling jerk time",
                format!("{:.5} s", self.cancelling_jerk_time_s()),
            ),
            (DELAY_ROW, delay_text(self.delay_s)),
            (CURRENT_LOOP_ROW, self.current_loop_text()),
        ]
    }

    /// The current loop in words: the bandwidth the drive's set-up gave, or ideal with its lag
    /// in the fitted delay.
    #[must_use]
    pub fn current_loop_text(&self) -> String {
        self.current_loop_bandwidth_hz.map_or_else(
            || "ideal (none given): its lag is in the fitted delay".to_owned(),
            |hz| format!("{} (given)", quantity_text(hz, 1, "Hz")),
        )
    }

    /// The drive's delay of the model the fit gives \[s]: the chain's when it is the model, else
    /// the two-mass fit's ([`Self::delay_s`]); `None` where the record shows none.
    #[must_use]
    pub fn model_delay_s(&self) -> Option<Estimate> {
        self.chosen_chain().map_or(self.delay_s, |c| c.delay_s)
    }

    /// The jerk time that cancels the fitted load mode, its period `1/f` of the (first)
    /// anti-resonance \[s] (as [`PlantConfig::figures`] gives the plant's).
    #[must_use]
    pub fn cancelling_jerk_time_s(&self) -> f64 {
        if let Some(first) = self
            .chosen_chain()
            .and_then(|c| c.anti_resonances_hz.first())
        {
            return 1.0 / first.value;
        }
        1.0 / self.anti_resonance_hz.value
    }

    /// The chain fit when it is the model the fit gives ([`Self::modes`] above one).
    #[must_use]
    pub fn chosen_chain(&self) -> Option<&ChainFit> {
        self.chain.as_ref().filter(|c| c.modes() == self.modes)
    }

    /// The moving mass of the model the fit gives: `m1 + m2`, or every mass of the chain \[kg].
    #[must_use]
    pub fn moving_mass_kg(&self) -> f64 {
        self.chosen_chain()
            .map_or(self.total_mass_kg.value, |c| c.model.masses_kg.iter().sum())
    }

    /// The fitted `fv` when the fit determines it: not held, not biased by dry friction.
    #[must_use]
    pub fn trusted_viscous_friction(&self) -> Option<f64> {
        (!self.viscous_friction_fixed && !self.viscous_friction_biased)
            .then_some(self.viscous_friction_n_s_per_m.value)
    }

    /// `plant` with the mechanics of the model the fit gives: the chain's
    /// ([`Chain::applied_to`](super::Chain::applied_to)), or the two-mass model's: `m1`, `m2`
    /// (less the extra load when it is on), `k`, `ζ` (of the unloaded `m2`, as the scenario
    /// defines it), and no chain; `fv` where the fit determines it
    /// ([`Self::trusted_viscous_friction`]), else the plant's kept.
    #[must_use]
    pub fn applied_to(&self, plant: &PlantConfig) -> PlantConfig {
        let applied = self.mechanics_applied_to(plant);
        PlantConfig {
            viscous_friction_n_s_per_m: self
                .trusted_viscous_friction()
                .unwrap_or(plant.viscous_friction_n_s_per_m),
            ..applied
        }
    }

    fn mechanics_applied_to(&self, plant: &PlantConfig) -> PlantConfig {
        if let Some(chain) = self.chosen_chain() {
            return chain.model.applied_to(plant);
        }
        let extra = if plant.extra_load_on {
            plant.extra_load_kg
        } else {
            0.0
        };
        let m2 = (self.model.m2_kg - extra).max(1e-3);
        PlantConfig {
            m1_kg: self.model.m1_kg,
            m2_kg: m2,
            stiffness_n_per_m: self.model.stiffness_n_per_m,
            damping_ratio: self.model.damper_n_s_per_m
                / (2.0 * (self.model.stiffness_n_per_m * m2).sqrt()),
            viscous_friction_n_s_per_m: self.model.viscous_friction_n_s_per_m,
            chain: Vec::new(),
            end_effector_mass: None,
            ..plant.clone()
        }
    }
    /// The figures of the model the fit gives, as a table lists them: the chain's rows and `fv`,
    /// or the two-mass rows ([`Self::rows`]); the same in the command line, the window and the
    /// report.
    #[must_use]
    pub fn model_rows(&self) -> Vec<(String, String)> {
        match self.chosen_chain() {
            Some(chain) => chain
                .rows()
                .into_iter()
                .chain(
                    self.rows()
                        .into_iter()
                        .filter(|(name, _)| {
                            name.starts_with("viscous") || *name == CURRENT_LOOP_ROW
                        })
                        .map(|(name, value)| (name.to_owned(), value)),
                )
                .chain([(DELAY_ROW.to_owned(), delay_text(chain.delay_s))])
                .collect(),
            None => self
                .rows()
                .into_iter()
                .map(|(name, value)| (name.to_owned(), value))
                .collect(),
        }
    }

    /// The residual of the model the fit gives [-].
    #[must_use]
    pub fn model_residual_rms(&self) -> f64 {
        self.chosen_chain()
            .map_or(self.residual_rms, |c| c.residual_rms)
    }

    /// The iterations of the model the fit gives.
    #[must_use]
    pub fn model_iterations(&self) -> usize {
        self.chosen_chain()
            .map_or(self.iterations, |c| c.iterations)
    }

    /// Whether the fit of the model it gives converged.
    #[must_use]
    pub fn model_converged(&self) -> bool {
        self.chosen_chain().map_or(self.converged, |c| c.converged)
    }

    /// The parameters of the model the fit gives that the record does not determine (their bound
    /// missing or beyond [`DETERMINED_BOUND`](super::DETERMINED_BOUND)), by name: `m2`, `k2`,
    /// `c1`. The dampers' bounds are wide on a lightly damped axis and are not counted.
    #[must_use]
    pub fn undetermined(&self) -> Vec<String> {
        let named = |prefix: &str, estimates: &[Estimate]| -> Vec<String> {
            estimates
                .iter()
                .enumerate()
                .filter(|(_, e)| !e.determined())
                .map(|(j, _)| format!("{prefix}{}", j + 1))
                .collect()
        };
        match self.chosen_chain() {
            Some(chain) => {
                let mut names = named("m", &chain.masses_kg);
                names.extend(named("k", &chain.stiffness_n_per_m));
                names
            }
            None => {
                let mut names = named("m", &[self.m1_kg, self.m2_kg]);
                if !self.stiffness_n_per_m.determined() {
                    names.push("k".to_owned());
                }
                names
            }
        }
    }

    /// A sentence on what the record does not determine and what it does (the total mass and the
    /// modes' frequencies); `None` when it determines every parameter.
    #[must_use]
    pub fn undetermined_note(&self) -> Option<String> {
        let names = self.undetermined();
        if names.is_empty() {
            return None;
        }
        let (total, resonances, anti) = match self.chosen_chain() {
            Some(c) => (
                c.total_mass_kg,
                c.resonances_hz.clone(),
                c.anti_resonances_hz.clone(),
            ),
            None => (
                self.total_mass_kg,
                vec![self.resonance_hz],
                vec![self.anti_resonance_hz],
            ),
        };
        let listed = |e: &[Estimate]| {
            e.iter()
                .map(|f| f.text(2, "Hz"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        Some(format!(
            "the record does not determine {} (the response hardly changes between very \
             different values of {}): what it determines is the total mass {}, the resonances \
             {} and the anti-resonances {}; apply only with confirmation, or record the mass \
             that moves (a load sensor on it) to tell them apart",
            names.join(", "),
            if names.len() > 1 { "them" } else { "it" },
            total.text(3, "kg"),
            listed(&resonances),
            listed(&anti)
        ))
    }

    /// What applying the fit to `plant` would do that the engineer must confirm, each a sentence
    /// (none: it may be applied as is): a fit that did not converge, a model that misfits the
    /// record, parameters the record does not determine, masses the plant has and the model
    /// does not (which an Apply removes).
    #[must_use]
    pub fn apply_concerns(&self, plant: &PlantConfig) -> Vec<String> {
        let mut concerns = Vec::new();
        if !self.model_converged() {
            concerns.push(format!(
                "the {} fit did not converge (it stopped after {} iterations): its figures are \
                 where it stopped",
                self.model_name(),
                self.model_iterations()
            ));
        }
        if self.misfit {
            concerns.push(format!(
                "the {} does not fit the record (residual {:.3})",
                self.model_name(),
                self.model_residual_rms()
            ));
        }
        let names = self.undetermined();
        if !names.is_empty() {
            concerns.push(format!(
                "the record does not determine {}: applying writes the fitted values",
                names.join(", ")
            ));
        }
        let masses = self.chosen_chain().map_or(2, |c| c.model.masses_kg.len());
        if plant.masses() > masses {
            let removed: Vec<String> = (masses + 1..=plant.masses())
                .map(|j| format!("m{j}"))
                .collect();
            concerns.push(format!(
                "applying removes {} from the plant (the fitted model has {masses} masses, the \
                 plant {}): the moving mass goes from {} to {}",
                removed.join(", "),
                plant.masses(),
                quantity_text(plant.rigid_mass_kg(), 3, "kg"),
                quantity_text(self.applied_to(plant).rigid_mass_kg(), 3, "kg"),
            ));
        }
        concerns
    }
}
