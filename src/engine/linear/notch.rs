//! Notches placed from the axis, as a drive's auto-tuning places them: for each resonance well
//! above the loop's crossover that leaves too little margin, a notch on the current set-point
//! whose depth and width are the shallowest that give the margin on every plant of the scenario's
//! uncertainty set, with the least phase lost at the crossover.
//!
//! **Which modes.** The loop's crossover is its lowest gain crossover on the nominal plant (its
//! bandwidth: a resonance's peak may lift `|L|` above 1 again higher up). Modes within
//! [`JUDGED_ABOVE_CROSSOVER`] times it are the loop's own dynamics, phase-stabilised with the
//! motor's encoder (the load's mode of a two-mass axis): they get no notch, and a warning says so.
//!
//! **The margin at a mode** is `−20·log10 max|L(f)|` over the mode's band: how far the loop's
//! gain may rise before `|L|` reaches 1 anywhere around the mode, whatever its phase (the mode
//! gain-stabilised). It is never larger than the gain margin of a phase crossover in the band.
//! The band spans the mode's frequency on every plant judged, widened on each side by three times
//! its damping ratio and 3 % (where a lightly damped mode's peak lies).
//!
//! **The search** (each mode in turn, lowest first, the notches placed before it kept): for each
//! width on a geometric grid from 1 % to twice the mode's frequency, the largest depth (by
//! bisection: the notch's gain rises with its depth at every frequency) that keeps
//! `|L·N| ≤ 10^(−target/20)` over the band on every plant, `N` the discretised notch as the run
//! steps it; of those, the one whose phase lag at the crossover is least, at most the scenario's
//! phase budget (`tuning.filters.phase_budget_deg`, default [`MAX_PHASE_COST_DEG`]). For a PI
//! speed loop a notch on the current set-point multiplies the loop (`L·N` is the loop); a PFC's
//! model reads the filtered current, so its loop is rebuilt with the notches and a mode still
//! short of the target has its notch deepened.
//!
//! **Why no notch.** Each mode gets a [`ModeVerdict`]: gain-stabilised already, notched, or,
//! when the notch it would need is over the budget or out of reach, phase-stabilised if `|L|`
//! crosses 1 around it with at least [`MIN_MODE_PHASE_MARGIN_DEG`] at every crossover on every
//! plant and the closed loop is stable on each (a two-mass axis's resonance seen by the motor's
//! encoder: collocated, its phase leads), else left short (a concern). The crossovers are read over
//! the band widened by half on each side (above 1.2 times the crossover), so that the region
//! where `|L| > 1` is the mode's alone.

use nalgebra::Complex;
use serde::Serialize;

use super::closed_loop::{ClosedLoop, plant_model};
use super::controller::LinearController;
use super::margins::{FrequencyGrid, loop_margins};
use super::notch_search::{ModeBand, geometric, search};
use super::notch_verdict::{MIN_MODE_PHASE_MARGIN_DEG, ModeVerdict, crossovers_phase_margin_deg};
use super::system::{DiscreteSystem, unit_circle_point};
use crate::engine::control::filter::{DriveFilter, FilterConfig, FilterPlace, MAX_SECTIONS};
use crate::engine::control::strategy::{DEFAULT_PHASE_BUDGET_DEG, Strategy};
use crate::engine::error::ScenarioError;
use crate::engine::model::plant::{Mode, PlantConfig};
use crate::engine::scenario::schema::filters_path;
use crate::engine::scenario::{CheckedScenario, Scenario};

/// The margin a placement gives every mode above the crossover by default \[dB].
pub const DEFAULT_TARGET_DB: f64 = 6.0;

/// How far above the crossover a mode must lie to be notched: nearer, it is part of the loop's
/// own dynamics (phase-stabilised with the motor's encoder), and a notch there takes the loop's
/// phase.
pub const JUDGED_ABOVE_CROSSOVER: f64 = 2.0;

/// The most phase a notch may cost at the crossover by default \[deg]: the default of the
/// scenario's phase budget, `tuning.filters.phase_budget_deg`.
pub const MAX_PHASE_COST_DEG: f64 = DEFAULT_PHASE_BUDGET_DEG;

/// Points of a mode's band.
const BAND_POINTS: usize = 240;

/// Points of a mode's widened band, where its crossovers are read.
const CROSSING_POINTS: usize = 400;

/// One resonance above the loop's crossover and what the placement did for it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ModeNotch {
    /// The mode's frequency on the nominal plant \[Hz].
    pub frequency_hz: f64,
    /// The band its margin is read over \[Hz] (see the module's notes).
    pub band_hz: (f64, f64),
    /// Its margin without notches (the strategy's other filters kept) \[dB].
    pub margin_without_db: f64,
    /// Its margin with the placed notches \[dB].
    pub margin_with_db: f64,
    /// The notch placed for it; `None` when its margin was already the target's, or no notch
    /// could give it (its verdict says why).
    pub notch: Option<FilterConfig>,
    /// Why it has its notch or none.
    pub verdict: ModeVerdict,
}

/// Notches placed for a strategy.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct NotchPlacement {
    /// The strategy.
    pub strategy: Strategy,
    /// The margin asked at every mode \[dB].
    pub target_db: f64,
    /// The most phase a notch could cost at the crossover, the scenario's
    /// `tuning.filters.phase_budget_deg` \[deg].
    pub phase_budget_deg: f64,
    /// Whether the closed loop's stability was computed on every plant (the scenario's plants:
    /// their poles), or the phase-stabilised verdicts rest on the phase margins alone (a
    /// measured response).
    pub stability_known: bool,
    /// How many axes it holds on: the nominal plant and the uncertainty set's cases.
    pub plants: usize,
    /// The loop's crossover on the nominal plant before the placement, its lowest gain
    /// crossover (its bandwidth; a resonance's peak may cross again above it) \[Hz].
    pub crossover_hz: Option<f64>,
    /// The modes above this frequency are judged: [`JUDGED_ABOVE_CROSSOVER`] times the
    /// crossover \[Hz].
    pub judged_above_hz: Option<f64>,
    /// The nominal loop's phase margin before and after \[deg].
    pub phase_margin_deg: (Option<f64>, Option<f64>),
    /// The phase the placed notches cost at the crossover \[deg] (a lag counts positive).
    pub phase_lost_deg: f64,
    /// Every resonance above the bandwidth, lowest first.
    pub modes: Vec<ModeNotch>,
    /// The strategy's filters after the placement: its own other filters, then the notches.
    pub filters: Vec<DriveFilter>,
    /// What the placement could not do, in words: a mode without the notch it would need
    /// within the phase budget, no section left, a mode near the crossover, a notch short of
    /// the margin; whether or not the mode needs one ([`Self::concerns`] are those that do).
    pub warnings: Vec<String>,
    /// The warnings that need attention: a mode left short of the margin that is not
    /// phase-stabilised (the others are said in plain words beside the modes).
    pub concerns: Vec<String>,
}

/// An axis a placement judges: its response from the current command to the motor position
/// (\[m/A], `None` where it is not known, e.g. outside a measured band) and its resonances.
pub struct AxisResponse<'a> {
    /// `P(f)` at a frequency \[Hz].
    pub response: Box<dyn Fn(f64) -> Option<Complex<f64>> + 'a>,
    /// Its resonances, lowest first: the plant's free modes, or those a measured response shows.
    pub modes: Vec<Mode>,
}

impl AxisResponse<'_> {
    /// The plant's own: its sampled model's response and its free modes.
    #[must_use]
    pub fn of_plant(plant: &PlantConfig, sample_time_s: f64) -> AxisResponse<'static> {
        let model = plant_model(plant, sample_time_s);
        AxisResponse {
            response: Box::new(move |f| response_at(&model, f)),
            modes: plant.free_modes(),
        }
    }
}

/// A single-input, single-output system's response at `frequency_hz`.
fn response_at(system: &DiscreteSystem, frequency_hz: f64) -> Option<Complex<f64>> {
    system
        .response_at(unit_circle_point(frequency_hz, system.sample_time_s))
        .and_then(|m| m.get((0, 0)).copied())
}

impl NotchPlacement {
    /// What the placement was judged on, in words: `on 17 plants`, or `on one axis` (the
    /// nominal plant alone, or a record's measured response).
    #[must_use]
    pub fn judged_on_text(&self) -> String {
        match self.plants {
            1 => "on one axis".to_owned(),
            n => format!("on {n} plants"),
        }
    }

    /// What `mode`'s notch is: the notch, or why it has none in plain words (its
    /// [`ModeVerdict::text`]: `no notch needed: phase-stabilised, …`).
    #[must_use]
    pub fn notch_text(&self, mode: &ModeNotch) -> String {
        match &mode.notch {
            Some(notch) => notch.describe(),
            None => {
                let on = match self.plants {
                    1 => "on the axis".to_owned(),
                    n => format!("on all {n} plants"),
                };
                mode.verdict.text(
                    self.target_db,
                    self.phase_budget_deg,
                    &on,
                    self.stability_known,
                )
            }
        }
    }

    /// Whether `warning` (one of [`Self::warnings`]) needs attention (is among
    /// [`Self::concerns`]).
    #[must_use]
    pub fn is_concern(&self, warning: &str) -> bool {
        self.concerns.iter().any(|c| c == warning)
    }
}

/// The open loop `L = −K·P` of a controller on each axis, sampled on frequencies.
struct Loops<'a> {
    feedback: DiscreteSystem,
    axes: &'a [AxisResponse<'a>],
}

impl Loops<'_> {
    /// `L` on `axis` at `frequency_hz`; NaN where it is not known.
    fn at(&self, axis: &AxisResponse<'_>, frequency_hz: f64) -> Complex<f64> {
        let nan = Complex::new(f64::NAN, f64::NAN);
        let k = response_at(&self.feedback, frequency_hz).unwrap_or(nan);
        -(k * (axis.response)(frequency_hz).unwrap_or(nan))
    }

    /// `L` on every axis at each of `frequencies_hz`: `[axis][frequency]`, the controller's
    /// response computed once per frequency.
    fn sampled(&self, frequencies_hz: &[f64]) -> Vec<Vec<Complex<f64>>> {
        let nan = Complex::new(f64::NAN, f64::NAN);
        let k: Vec<Complex<f64>> = frequencies_hz
            .iter()
            .map(|&f| response_at(&self.feedback, f).unwrap_or(nan))
            .collect();
        self.axes
            .iter()
            .map(|a| {
                frequencies_hz
                    .iter()
                    .zip(&k)
                    .map(|(&f, k)| -(k * (a.response)(f).unwrap_or(nan)))
                    .collect()
            })
            .collect()
    }
}

/// The band of `mode` \[Hz]: from the lowest to the highest of its frequency and those `across`
/// the other axes, widened by three times its damping ratio and 3 % on each side, at most
/// `top_hz`.
fn band_of(mode: &Mode, across: impl Iterator<Item = f64>, top_hz: f64) -> (f64, f64) {
    let spread = 3.0 * mode.damping_ratio + 0.03;
    let (lo, hi) = across.fold((mode.frequency_hz, mode.frequency_hz), |(lo, hi), f| {
        (lo.min(f), hi.max(f))
    });
    (lo * (1.0 - spread), (hi * (1.0 + spread)).min(top_hz))
}

/// The margin \[dB] of the loops `values[axis][frequency]` times `gain[frequency]` (where they
/// are known).
fn margin_db(values: &[Vec<Complex<f64>>], gain: &[f64]) -> f64 {
    let peak = values
        .iter()
        .flat_map(|row| row.iter().zip(gain).map(|(l, g)| l.norm() * g))
        .filter(|v| v.is_finite())
        .fold(0.0, f64::max);
    -20.0 * peak.log10()
}

/// The strategy's controller on `scenario` with `filters` in place of its own.
fn controller_with(
    scenario: &Scenario,
    strategy: Strategy,
    filters: &[DriveFilter],
) -> Result<(CheckedScenario, DiscreteSystem), ScenarioError> {
    let mut s = scenario.clone();
    *s.tuning.filters.of_mut(strategy) = filters.to_vec();
    let checked = s.check()?;
    let feedback = LinearController::new(&checked, strategy)?
        .minimal()
        .feedback();
    Ok((checked, feedback))
}

/// Places notches on `strategy`'s current set-point so that every resonance above its loop's
/// crossover keeps at least `target_db` of margin on every plant of the scenario's uncertainty
/// set (see the module's notes), within the scenario's phase budget
/// (`tuning.filters.phase_budget_deg`); each mode's [`ModeVerdict`] says why it has its notch or
/// none, the closed loop's stability on every plant read from its poles. The strategy's filters
/// other than notches are kept; its notches are replaced.
///
/// # Errors
/// A tuning that cannot be designed, naming its field; an eigenvalue computation that does not
/// converge.
pub fn place_notches(
    scenario: &CheckedScenario,
    strategy: Strategy,
    target_db: f64,
) -> Result<NotchPlacement, ScenarioError> {
    let s = scenario.get();
    let te = s.simulation.sample_time_s;
    let plants = s.plants(false);
    let axes: Vec<AxisResponse<'_>> = plants
        .iter()
        .map(|p| AxisResponse::of_plant(p, te))
        .collect();
    let (checked, _) = controller_with(s, strategy, &kept_filters(s, strategy))?;
    let controller = LinearController::new(&checked, strategy)?.minimal();
    let mut stable = true;
    for p in &plants {
        let poles = ClosedLoop::new(&plant_model(p, te), &controller).poles()?;
        stable &= poles.iter().all(|z| z.norm() < 1.0);
    }
    place(scenario, strategy, target_db, &axes, Some(stable))
}

/// `strategy`'s filters on `scenario` other than notches: those a placement keeps.
fn kept_filters(scenario: &Scenario, strategy: Strategy) -> Vec<DriveFilter> {
    scenario
        .tuning
        .filters
        .of(strategy)
        .iter()
        .filter(|f| !matches!(f.filter, FilterConfig::Notch { .. }))
        .cloned()
        .collect()
}

/// A resonance's margin on a strategy's loop as it is: `−20·log10 max|L|` over its band on the
/// nominal plant, the strategy's filters all in place.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ModeMargin {
    /// The mode's frequency \[Hz].
    pub frequency_hz: f64,
    /// Its margin \[dB] (negative: `|L|` rises above 1 around it).
    pub margin_db: f64,
}

/// The resonance of the nominal plant above `strategy`'s loop crossover (its lowest gain
/// crossover) whose margin is least, on the loop with the strategy's filters as they are: the
/// mode a notch added by hand should go to. `None` when no resonance lies between the crossover
/// and 0.45/Te.
///
/// # Errors
/// A tuning that cannot be designed, naming its field.
pub fn worst_mode_margin(
    scenario: &CheckedScenario,
    strategy: Strategy,
) -> Result<Option<ModeMargin>, ScenarioError> {
    let s = scenario.get();
    let te = s.simulation.sample_time_s;
    let axes = [AxisResponse::of_plant(&s.plant, te)];
    let (_, feedback) = controller_with(s, strategy, s.tuning.filters.of(strategy))?;
    let loops = Loops {
        feedback,
        axes: &axes,
    };
    let grid = FrequencyGrid::default().frequencies_hz(te, &[])?;
    let crossover_hz = loop_margins(&|f| loops.at(&axes[0], f), &grid)
        .phase_margins
        .iter()
        .map(|c| c.frequency_hz)
        .fold(0.0, |a: f64, f| if a == 0.0 { f } else { a.min(f) });
    let worst = axes[0]
        .modes
        .iter()
        .filter(|m| m.frequency_hz > crossover_hz && m.frequency_hz < 0.45 / te)
        .map(|m| {
            let (lo, hi) = band_of(m, std::iter::empty(), 0.45 / te);
            let band = geometric(lo, hi, BAND_POINTS);
            ModeMargin {
                frequency_hz: m.frequency_hz,
                margin_db: margin_db(&loops.sampled(&band), &vec![1.0; band.len()]),
            }
        })
        .min_by(|a, b| a.margin_db.total_cmp(&b.margin_db));
    Ok(worst)
}

/// As [`place_notches`], judged on `axes` (the first the nominal one, whose crossover and
/// resonances are the placement's) instead of the scenario's plants: e.g. a measured response,
/// whose poles are not known (a phase-stabilised verdict rests on the phase margins alone).
///
/// # Errors
/// A tuning that cannot be designed, naming its field; no axis.
pub fn place_notches_on(
    scenario: &CheckedScenario,
    strategy: Strategy,
    target_db: f64,
    axes: &[AxisResponse<'_>],
) -> Result<NotchPlacement, ScenarioError> {
    place(scenario, strategy, target_db, axes, None)
}

/// The placement on `axes`, `stable` whether the loop without notches is stable on each (`None`
/// where it is not known).
fn place(
    scenario: &CheckedScenario,
    strategy: Strategy,
    target_db: f64,
    axes: &[AxisResponse<'_>],
    stable: Option<bool>,
) -> Result<NotchPlacement, ScenarioError> {
    let s = scenario.get();
    let te = s.simulation.sample_time_s;
    let Some(nominal_axis) = axes.first() else {
        return Err(ScenarioError::Inconsistent {
            field: filters_path(strategy),
            message: "a placement needs the response of at least one axis".to_owned(),
        });
    };
    let placer = Placer {
        scenario: s,
        strategy,
        axes,
        kept: kept_filters(s, strategy),
        target_db,
        budget_deg: s.tuning.filters.phase_budget_deg,
        stable,
        te_s: te,
    };
    let loops = placer.loops(&[])?;
    let grid = FrequencyGrid::default().frequencies_hz(te, &[])?;
    let nominal = |loops: &Loops<'_>| loop_margins(&|f| loops.at(nominal_axis, f), &grid);
    let before = nominal(&loops);
    let crossover_hz = before
        .phase_margins
        .iter()
        .map(|c| c.frequency_hz)
        .fold(None, |a: Option<f64>, f| Some(a.map_or(f, |a| a.min(f))));
    let judged_above_hz = crossover_hz.map(|c| JUDGED_ABOVE_CROSSOVER * c);
    let mut judgement = placer.judge(&loops, crossover_hz, judged_above_hz);
    let (after_loops, margins_with) = placer.verified(&judgement.modes, &mut judgement.placed)?;
    let placed = &judgement.placed;
    let after = nominal(&after_loops);
    let phase_lost_deg = crossover_hz.map_or(0.0, |fc| {
        -placed
            .iter()
            .map(|n| n.discretise(te).response(fc, te).arg().to_degrees())
            .sum::<f64>()
    });
    let modes: Vec<ModeNotch> = judgement
        .modes
        .iter()
        .zip(margins_with)
        .map(|(m, with)| ModeNotch {
            frequency_hz: m.frequency_hz,
            band_hz: m.band_hz,
            margin_without_db: m.margin_without_db,
            margin_with_db: with,
            notch: m.notch.map(|k| placed[k].clone()),
            verdict: m.verdict,
        })
        .collect();
    let Judgement {
        mut warnings,
        mut concerns,
        ..
    } = judgement;
    for m in &modes {
        if m.margin_with_db < target_db - 1e-9 && m.notch.is_some() {
            let w = format!(
                "the mode at {:.2} Hz keeps {:.1} dB with its notch",
                m.frequency_hz, m.margin_with_db
            );
            concerns.push(w.clone());
            warnings.push(w);
        }
    }
    Ok(NotchPlacement {
        strategy,
        target_db,
        phase_budget_deg: placer.budget_deg,
        stability_known: stable.is_some(),
        plants: axes.len(),
        crossover_hz,
        judged_above_hz,
        phase_margin_deg: (
            before.phase_margin.map(|p| p.margin_deg),
            after.phase_margin.map(|p| p.margin_deg),
        ),
        phase_lost_deg,
        modes,
        filters: placer.filters(placed),
        warnings,
        concerns,
    })
}

/// What a placement works with: the scenario, the strategy, the axes judged, the strategy's
/// filters it keeps, the margin asked, the phase budget \[deg], whether the loop is stable on
/// every axis (if known) and the sample time.
struct Placer<'a> {
    scenario: &'a Scenario,
    strategy: Strategy,
    axes: &'a [AxisResponse<'a>],
    kept: Vec<DriveFilter>,
    target_db: f64,
    budget_deg: f64,
    stable: Option<bool>,
    te_s: f64,
}

/// The modes judged, the notches placed for them, and what could not be done (the concerns
/// among it).
struct Judgement {
    modes: Vec<Judged>,
    placed: Vec<FilterConfig>,
    warnings: Vec<String>,
    concerns: Vec<String>,
}

impl Placer<'_> {
    /// The strategy's filters: those kept, then the `placed` notches on the current set-point.
    fn filters(&self, placed: &[FilterConfig]) -> Vec<DriveFilter> {
        self.kept
            .iter()
            .cloned()
            .chain(placed.iter().map(|n| DriveFilter {
                place: FilterPlace::CurrentSetpoint,
                filter: n.clone(),
            }))
            .collect()
    }

    /// The loops with the kept filters and the `placed` notches.
    fn loops(&self, placed: &[FilterConfig]) -> Result<Loops<'_>, ScenarioError> {
        let (_, feedback) = controller_with(self.scenario, self.strategy, &self.filters(placed))?;
        Ok(Loops {
            feedback,
            axes: self.axes,
        })
    }

    /// Each resonance of the nominal axis above `judged_above_hz`, lowest first: its band, its
    /// margin on `loops`, the notch searched for it when it is short of the target, and its
    /// verdict; the resonances above the crossover but within [`JUDGED_ABOVE_CROSSOVER`] times
    /// it get a warning (a concern unless they are phase-stabilised).
    fn judge(
        &self,
        loops: &Loops<'_>,
        crossover_hz: Option<f64>,
        judged_above_hz: Option<f64>,
    ) -> Judgement {
        let te = self.te_s;
        let target = 10f64.powf(-self.target_db / 20.0);
        let mut out = Judgement {
            modes: Vec::new(),
            placed: Vec::new(),
            warnings: Vec::new(),
            concerns: Vec::new(),
        };
        let nominal_modes = self.axes.first().map_or(&[][..], |a| &a.modes);
        for (j, mode) in nominal_modes.iter().enumerate() {
            if mode.frequency_hz >= 0.45 / te {
                continue;
            }
            let band_hz = self.band_hz(j, mode);
            if judged_above_hz.is_some_and(|c| mode.frequency_hz <= c) {
                if let Some(fc) = crossover_hz.filter(|&c| mode.frequency_hz > c) {
                    self.near(&mut out, loops, mode.frequency_hz, band_hz, fc);
                }
                continue;
            }
            let band = geometric(band_hz.0, band_hz.1, BAND_POINTS);
            let values = loops.sampled(&band);
            let margin_without_db = margin_db(&values, &vec![1.0; band.len()]);
            let with_placed: Vec<f64> = band
                .iter()
                .map(|&f| {
                    out.placed
                        .iter()
                        .map(|n| n.discretise(te).response(f, te).norm())
                        .product()
                })
                .collect();
            let short_db = margin_db(&values, &with_placed);
            let mut notch = None;
            let mut verdict = ModeVerdict::GainStabilised;
            if short_db < self.target_db {
                let sections_left = self.kept.len() + out.placed.len() < MAX_SECTIONS;
                let found = sections_left
                    .then(|| {
                        search(
                            mode.frequency_hz,
                            &ModeBand {
                                frequencies_hz: &band,
                                loops: &values,
                                placed_gain: &with_placed,
                            },
                            target,
                            crossover_hz,
                            te,
                        )
                    })
                    .flatten();
                match found {
                    Some((cost, n)) if cost <= self.budget_deg => {
                        notch = Some(out.placed.len());
                        out.placed.push(n);
                        verdict = ModeVerdict::Notched;
                    }
                    _ => {
                        let phase = self.phase_stabilised(loops, band_hz, crossover_hz);
                        let short = Short {
                            frequency_hz: mode.frequency_hz,
                            short_db,
                            cost_deg: found.map(|(c, _)| c),
                            sections_left,
                        };
                        verdict = self.unnotched(&mut out, &short, phase);
                    }
                }
            }
            out.modes.push(Judged {
                frequency_hz: mode.frequency_hz,
                band_hz,
                band,
                margin_without_db,
                notch,
                verdict,
            });
        }
        out
    }

    /// The verdict of a mode left without a notch (`short`), `phase` its crossovers' least
    /// phase margin when it is phase-stabilised; its warning pushed on `out` (and among the
    /// concerns unless it is phase-stabilised).
    fn unnotched(&self, out: &mut Judgement, short: &Short, phase: Option<f64>) -> ModeVerdict {
        let Short {
            frequency_hz: f,
            short_db,
            cost_deg,
            sections_left,
        } = *short;
        let (budget, target_db) = (self.budget_deg, self.target_db);
        let warning = match cost_deg {
            Some(cost) => format!(
                "no notch gives the mode at {f:.2} Hz {target_db} dB on every plant for at most \
                 {budget}° of phase at the crossover (the phase budget, \
                 tuning.filters.phase_budget_deg): the least it would cost is {cost:.1}°; it \
                 keeps {short_db:.1} dB"
            ),
            None if !sections_left => format!(
                "the mode at {f:.2} Hz keeps {short_db:.1} dB: no section is left (at most \
                 {MAX_SECTIONS})"
            ),
            None => format!(
                "no notch gives the mode at {f:.2} Hz {target_db} dB on every plant, whatever its \
                 phase cost (the phase budget allows at most {budget}° at the crossover): it \
                 keeps {short_db:.1} dB"
            ),
        };
        let verdict = match (phase, cost_deg) {
            (Some(phase_margin_deg), notch_cost_deg) => ModeVerdict::PhaseStabilised {
                phase_margin_deg,
                notch_cost_deg,
            },
            (None, Some(notch_cost_deg)) => ModeVerdict::OverBudget { notch_cost_deg },
            (None, None) if !sections_left => ModeVerdict::NoSection,
            (None, None) => ModeVerdict::OutOfReach,
        };
        if verdict.is_concern(false) {
            out.concerns.push(warning.clone());
        }
        out.warnings.push(warning);
        verdict
    }

    /// The band of the nominal axis's `j`-th mode `mode` \[Hz]: its frequency on every axis,
    /// widened by three times its damping ratio and 3 % on each side, at most 0.45/Te.
    fn band_hz(&self, j: usize, mode: &Mode) -> (f64, f64) {
        let across = self
            .axes
            .iter()
            .filter_map(|a| a.modes.get(j).map(|m| m.frequency_hz));
        band_of(mode, across, 0.45 / self.te_s)
    }

    /// The least phase margin \[deg] of the crossovers of `|L| = 1` around the mode of
    /// `band_hz` on every axis when it is phase-stabilised: the loop stable (where known) and
    /// every crossover over the band widened by half on each side (above 1.2 times the
    /// `crossover_hz`) at least [`MIN_MODE_PHASE_MARGIN_DEG`] from −1; `None` otherwise.
    fn phase_stabilised(
        &self,
        loops: &Loops<'_>,
        band_hz: (f64, f64),
        crossover_hz: Option<f64>,
    ) -> Option<f64> {
        if self.stable == Some(false) {
            return None;
        }
        let lo = (band_hz.0 / 1.5).max(1.2 * crossover_hz.unwrap_or(0.0));
        let hi = (band_hz.1 * 1.5).min(0.45 / self.te_s);
        if lo >= hi {
            return None;
        }
        crossovers_phase_margin_deg(&loops.sampled(&geometric(lo, hi, CROSSING_POINTS)))
            .filter(|&pm| pm >= MIN_MODE_PHASE_MARGIN_DEG)
    }

    /// The warning of a mode at `frequency_hz` within [`JUDGED_ABOVE_CROSSOVER`] times the
    /// crossover `crossover_hz`: no notch, part of the loop's own dynamics; a concern unless it is
    /// phase-stabilised.
    fn near(
        &self,
        out: &mut Judgement,
        loops: &Loops<'_>,
        frequency_hz: f64,
        band_hz: (f64, f64),
        crossover_hz: f64,
    ) {
        let phase = self.phase_stabilised(loops, band_hz, Some(crossover_hz));
        let stabilised = phase.map_or_else(
            || "; it is not phase-stabilised".to_owned(),
            |pm| {
                format!(
                    "; phase-stabilised, |L| crosses 1 around it with at least {pm:.1}° of phase \
                     margin (the rule asks {MIN_MODE_PHASE_MARGIN_DEG}°)"
                )
            },
        );
        let w = format!(
            "the mode at {frequency_hz:.2} Hz lies within {JUDGED_ABOVE_CROSSOVER} times the \
             crossover ({crossover_hz:.2} Hz): part of the loop's own dynamics, no notch is \
             placed for it{stabilised}"
        );
        if phase.is_none() {
            out.concerns.push(w.clone());
        }
        out.warnings.push(w);
    }

    /// The loops rebuilt with the `placed` notches (a PFC's model reads the filtered current)
    /// and each mode's margin on them; a mode still short of the target has its notch deepened,
    /// at most a few times.
    fn verified(
        &self,
        modes: &[Judged],
        placed: &mut [FilterConfig],
    ) -> Result<(Loops<'_>, Vec<f64>), ScenarioError> {
        let mut deepened = 0;
        loop {
            let after = self.loops(placed)?;
            let with: Vec<f64> = modes
                .iter()
                .map(|m| margin_db(&after.sampled(&m.band), &vec![1.0; m.band.len()]))
                .collect();
            let short = modes
                .iter()
                .zip(&with)
                .find_map(|(m, &w)| m.notch.filter(|_| w < self.target_db - 1e-9));
            match short {
                Some(k) if deepened < 8 => {
                    deepened += 1;
                    if let Some(FilterConfig::Notch { depth, .. }) = placed.get_mut(k) {
                        *depth *= 0.5;
                    }
                }
                _ => return Ok((after, with)),
            }
        }
    }
}

/// A mode left without a notch: its frequency \[Hz], the margin it keeps \[dB], what the least
/// costly notch giving it the target would cost \[deg] (if one does), whether a section was left.
struct Short {
    frequency_hz: f64,
    short_db: f64,
    cost_deg: Option<f64>,
    sections_left: bool,
}

/// A mode being judged: its band and the notch placed for it (its index among the placed).
struct Judged {
    frequency_hz: f64,
    band_hz: (f64, f64),
    band: Vec<f64>,
    margin_without_db: f64,
    notch: Option<usize>,
    verdict: ModeVerdict,
}
