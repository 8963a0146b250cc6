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
//! steps it; of those, the one whose phase lag at the crossover is least, at most
//! [`MAX_PHASE_COST_DEG`] (a mode that needs more keeps its margin, with a warning). For a PI speed loop a
//! notch on the current set-point multiplies the loop (`L·N` is the loop); a PFC's model reads
//! the filtered current, so its loop is rebuilt with the notches and a mode still short of the
//! target has its notch deepened.

use nalgebra::Complex;
use serde::Serialize;

use super::closed_loop::plant_model;
use super::controller::LinearController;
use super::margins::{FrequencyGrid, loop_margins};
use super::system::{DiscreteSystem, unit_circle_point};
use crate::engine::control::filter::{DriveFilter, FilterConfig, FilterPlace, MAX_SECTIONS};
use crate::engine::control::strategy::Strategy;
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

/// The most phase a notch may cost at the crossover \[deg]; a mode that needs more keeps its
/// margin and a warning.
pub const MAX_PHASE_COST_DEG: f64 = 15.0;

/// Points of a mode's band.
const BAND_POINTS: usize = 240;

/// Widths tried per mode.
const WIDTHS: usize = 48;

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
    /// could give it (a warning says why).
    pub notch: Option<FilterConfig>,
}

/// Notches placed for a strategy.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct NotchPlacement {
    /// The strategy.
    pub strategy: Strategy,
    /// The margin asked at every mode \[dB].
    pub target_db: f64,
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
    /// What the placement could not do (no section left, a margin out of reach).
    pub warnings: Vec<String>,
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

    /// What `mode`'s notch is, in a few words: the notch, or `no notch needed` when its margin is
    /// the target's, else `no notch placed` (a warning says why).
    #[must_use]
    pub fn notch_text(&self, mode: &ModeNotch) -> String {
        match &mode.notch {
            Some(notch) => notch.describe(),
            None if mode.margin_without_db >= self.target_db - 1e-9 => "no notch needed".to_owned(),
            None => "no notch placed".to_owned(),
        }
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

/// `n` points from `lo` to `hi`, geometrically spaced.
fn geometric(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    let ratio = (hi / lo).ln();
    (0..n)
        .map(|i| lo * (ratio * i as f64 / (n - 1).max(1) as f64).exp())
        .collect()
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
/// set (see the module's notes). The strategy's filters other than notches are kept; its notches
/// are replaced.
///
/// # Errors
/// A tuning that cannot be designed, naming its field.
pub fn place_notches(
    scenario: &CheckedScenario,
    strategy: Strategy,
    target_db: f64,
) -> Result<NotchPlacement, ScenarioError> {
    let s = scenario.get();
    let te = s.simulation.sample_time_s;
    let axes: Vec<AxisResponse<'_>> = s
        .plants(false)
        .iter()
        .map(|p| AxisResponse::of_plant(p, te))
        .collect();
    place_notches_on(scenario, strategy, target_db, &axes)
}

/// As [`place_notches`], judged on `axes` (the first the nominal one, whose crossover and
/// resonances are the placement's) instead of the scenario's plants: e.g. a measured response.
///
/// # Errors
/// A tuning that cannot be designed, naming its field; no axis.
pub fn place_notches_on(
    scenario: &CheckedScenario,
    strategy: Strategy,
    target_db: f64,
    axes: &[AxisResponse<'_>],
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
        kept: s
            .tuning
            .filters
            .of(strategy)
            .iter()
            .filter(|f| !matches!(f.filter, FilterConfig::Notch { .. }))
            .cloned()
            .collect(),
        target_db,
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
        })
        .collect();
    let mut warnings = judgement.warnings;
    for f in judgement.near_hz {
        warnings.push(format!(
            "the mode at {f:.2} Hz lies within {JUDGED_ABOVE_CROSSOVER} times the crossover \
             ({:.2} Hz): part of the loop's own dynamics, no notch is placed for it",
            crossover_hz.unwrap_or(f)
        ));
    }
    for m in &modes {
        if m.margin_with_db < target_db - 1e-9 && m.notch.is_some() {
            warnings.push(format!(
                "the mode at {:.2} Hz keeps {:.1} dB with its notch",
                m.frequency_hz, m.margin_with_db
            ));
        }
    }
    Ok(NotchPlacement {
        strategy,
        target_db,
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
    })
}

/// What a placement works with: the scenario, the strategy, the axes judged, the strategy's
/// filters it keeps, the margin asked and the sample time.
struct Placer<'a> {
    scenario: &'a Scenario,
    strategy: Strategy,
    axes: &'a [AxisResponse<'a>],
    kept: Vec<DriveFilter>,
    target_db: f64,
    te_s: f64,
}

/// The modes judged, the notches placed for them, and what could not be done.
struct Judgement {
    modes: Vec<Judged>,
    placed: Vec<FilterConfig>,
    warnings: Vec<String>,
    /// Resonances above the crossover but within [`JUDGED_ABOVE_CROSSOVER`] times it \[Hz].
    near_hz: Vec<f64>,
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
    /// margin on `loops`, and the notch searched for it when it is short of the target.
    fn judge(
        &self,
        loops: &Loops<'_>,
        crossover_hz: Option<f64>,
        judged_above_hz: Option<f64>,
    ) -> Judgement {
        let te = self.te_s;
        let target = 10f64.powf(-self.target_db / 20.0);
        let top_hz = 0.45 / te;
        let mut out = Judgement {
            modes: Vec::new(),
            placed: Vec::new(),
            warnings: Vec::new(),
            near_hz: Vec::new(),
        };
        let nominal_modes = self.axes.first().map_or(&[][..], |a| &a.modes);
        for (j, mode) in nominal_modes.iter().enumerate() {
            if mode.frequency_hz >= top_hz {
                continue;
            }
            if judged_above_hz.is_some_and(|c| mode.frequency_hz <= c) {
                if crossover_hz.is_some_and(|c| mode.frequency_hz > c) {
                    out.near_hz.push(mode.frequency_hz);
                }
                continue;
            }
            let spread = 3.0 * mode.damping_ratio + 0.03;
            let across = self
                .axes
                .iter()
                .filter_map(|a| a.modes.get(j).map(|m| m.frequency_hz));
            let (lo, hi) = across.fold((mode.frequency_hz, mode.frequency_hz), |(lo, hi), f| {
                (lo.min(f), hi.max(f))
            });
            let band_hz = (lo * (1.0 - spread), (hi * (1.0 + spread)).min(top_hz));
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
            if short_db < self.target_db {
                if self.kept.len() + out.placed.len() >= MAX_SECTIONS {
                    out.warnings.push(format!(
                        "the mode at {:.2} Hz keeps {short_db:.1} dB: no section is left (at \
                         most {MAX_SECTIONS})",
                        mode.frequency_hz,
                    ));
                } else if let Some(n) = search(
                    mode.frequency_hz,
                    &ModeBand {
                        frequencies_hz: &band,
                        loops: &values,
                        placed_gain: &with_placed,
                    },
                    target,
                    crossover_hz,
                    te,
                ) {
                    notch = Some(out.placed.len());
                    out.placed.push(n);
                } else {
                    out.warnings.push(format!(
                        "no notch gives the mode at {:.2} Hz {} dB on every plant for at most \
                         {MAX_PHASE_COST_DEG}° of phase at the crossover: it keeps {short_db:.1} dB",
                        mode.frequency_hz, self.target_db
                    ));
                }
            }
            out.modes.push(Judged {
                frequency_hz: mode.frequency_hz,
                band_hz,
                band,
                margin_without_db,
                notch,
            });
        }
        out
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

/// A mode being judged: its band and the notch placed for it (its index among the placed).
struct Judged {
    frequency_hz: f64,
    band_hz: (f64, f64),
    band: Vec<f64>,
    margin_without_db: f64,
    notch: Option<usize>,
}

/// A mode's band as a search reads it: its frequencies, the loop on every plant there
/// (`loops[plant][frequency]`) and the gain of the notches placed before.
struct ModeBand<'a> {
    frequencies_hz: &'a [f64],
    loops: &'a [Vec<Complex<f64>>],
    placed_gain: &'a [f64],
}

/// The notch at `frequency_hz` with the least phase lag at `crossover_hz` that keeps
/// `|L·G·N| ≤ target` over the `band` (`G` the notches placed before); `None` when no width on
/// the grid reaches it.
fn search(
    frequency_hz: f64,
    band: &ModeBand<'_>,
    target: f64,
    crossover_hz: Option<f64>,
    te: f64,
) -> Option<FilterConfig> {
    let notch = |width_hz: f64, depth: f64| FilterConfig::Notch {
        frequency_hz,
        depth,
        width_hz,
    };
    let fits = |n: &FilterConfig| {
        let biquad = n.discretise(te);
        band.loops.iter().all(|row| {
            row.iter()
                .zip(band.frequencies_hz)
                .zip(band.placed_gain)
                .all(|((l, &f), g)| l.norm() * g * biquad.response(f, te).norm() <= target)
        })
    };
    let lag = |n: &FilterConfig| {
        crossover_hz.map_or(0.0, |fc| {
            -n.discretise(te).response(fc, te).arg().to_degrees()
        })
    };
    let mut best: Option<(f64, FilterConfig)> = None;
    for width_hz in geometric(0.01 * frequency_hz, 2.0 * frequency_hz, WIDTHS) {
        if !fits(&notch(width_hz, 0.0)) {
            continue;
        }
        // The largest depth that fits: the shallowest notch of this width.
        let (mut lo, mut hi) = (0.0, 1.0);
        if fits(&notch(width_hz, 1.0)) {
            lo = 1.0;
        } else {
            for _ in 0..40 {
                let mid = 0.5 * (lo + hi);
                if fits(&notch(width_hz, mid)) {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
        }
        let candidate = notch(width_hz, lo);
        let cost = lag(&candidate);
        if cost <= MAX_PHASE_COST_DEG && best.as_ref().is_none_or(|(c, _)| cost < *c) {
            best = Some((cost, candidate));
        }
    }
    best.map(|(_, n)| n)
}
