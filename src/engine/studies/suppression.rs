//! The vibration-suppression designer: the jerk time and each input shaper side by side, their
//! robustness to an error in the load mode's frequency and their price in time.
//!
//! Every suppressor is applied to the scenario's move as the scenario designs it: the jerk time
//! `trajectory.jerk_time_s` on the bang-bang-jerk profile, each shaper on the bang-bang-
//! acceleration profile with `trajectory.shaper_frequency_hz`, `_damping_ratio` and
//! `_vibration_tolerance`. The real load mode is then moved by an error `e` (the stiffness scaled
//! by `(1 + e)²`, as an identification that is off by `e` would leave it), and three things are
//! read at each error:
//! - the **relative vibration**: the residual oscillation the suppressor leaves relative to the
//!   move it filters, the figure of merit of the shaper literature: a shaper's `V(ω, ζ)`, a jerk
//!   pulse's `|1 − e^{−λTj}|/(|λ|·Tj)` (`|sinc|` undamped). `tests/input_shapers.rs` proves each
//!   equal, to 1e-6, to the ratio of the residuals of the simulated motions; its tolerance bands
//!   are the error ranges around 0 over which it stays at or below 5 % and 10 %;
//! - the residual oscillation's amplitude after the real move with ideal tracking
//!   ([`crate::engine::model::ideal`]): what the move itself leaves on this axis (the unsuppressed
//!   move's own four acceleration steps can cancel each other at some frequencies, which the
//!   relative figure does not show);
//! - with the scenario's strategy in the loop, the scorecard's load ringing, the end-effector
//!   ready time and the peak current.
//!
//! On an axis with a second mode (a chain's second mode with the motor held) or a move with a
//! second shaper (`trajectory.second_shaper`), every suppressor's move also carries the scenario's
//! second shaper, so each row is a two-mode suppressor (none, the jerk time or a shaper on the
//! first mode, convolved with the second shaper); each row's relative vibration is then the
//! product of the two (convolution multiplies the residuals), and a second robustness curve reads
//! it at the second mode with that mode's frequency off by the same errors ([`SecondMode`]).

use rayon::prelude::*;
use serde::Serialize;

use crate::engine::control::strategy::Strategy;
use crate::engine::error::ScenarioError;
use crate::engine::model::ideal::residual_amplitude_m;
use crate::engine::model::plant::PlantConfig;
use crate::engine::model::shaper::{Shaper, ShaperKind, jerk_pulse_vibration};
use crate::engine::model::trajectory::{ModeShaper, Profile, Trajectory, TrajectoryConfig};
use crate::engine::scenario::caption::mode_shaper_text;
use crate::engine::scenario::{CheckedScenario, Scenario, simulate_strategy};

/// A way to leave the load mode still after the move.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Suppressor {
    /// The bang-bang-acceleration move as planned: the reference the others are measured by.
    None,
    /// The paper's bang-bang-jerk profile with the scenario's jerk time.
    JerkTime,
    /// An input shaper on the bang-bang-acceleration move.
    Shaper(ShaperKind),
}

impl Suppressor {
    /// Every suppressor, the unsuppressed move first, then the jerk time, then the shapers
    /// shortest first.
    #[must_use]
    pub fn all() -> Vec<Self> {
        [Self::None, Self::JerkTime]
            .into_iter()
            .chain(ShaperKind::ALL.into_iter().map(Self::Shaper))
            .collect()
    }

    /// Its name in a table.
    #[must_use]
    pub fn label(self) -> &'static str {
        match self {
            Self::None => "none (bang-bang acceleration)",
            Self::JerkTime => "jerk time",
            Self::Shaper(kind) => kind.label(),
        }
    }

    /// Its name on the command line: `none`, `jerk`, `zv`, `mzv`, `zvd`, `ei`, `2hump-ei`.
    #[must_use]
    pub fn key(self) -> &'static str {
        match self {
            Self::None => "none",
            Self::JerkTime => "jerk",
            Self::Shaper(ShaperKind::Zv) => "zv",
            Self::Shaper(ShaperKind::Mzv) => "mzv",
            Self::Shaper(ShaperKind::Zvd) => "zvd",
            Self::Shaper(ShaperKind::Ei) => "ei",
            Self::Shaper(ShaperKind::TwoHumpEi) => "2hump-ei",
        }
    }

    /// The vibration this suppressor, as `trajectory` designs it and with `trajectory`'s second
    /// shaper when there is one, leaves on a mode of `frequency_hz` and `damping_ratio`, relative
    /// to the bang-bang-acceleration move it filters [-] (see the module's notes).
    #[must_use]
    fn relative_vibration(
        self,
        trajectory: &TrajectoryConfig,
        frequency_hz: f64,
        damping_ratio: f64,
    ) -> f64 {
        let second = trajectory.second_shaper.map_or(1.0, |m| {
            Shaper::design(
                m.kind,
                m.frequency_hz,
                m.damping_ratio,
                trajectory.shaper_vibration_tolerance,
            )
            .vibration(frequency_hz, damping_ratio)
        });
        second * self.own_vibration(trajectory, frequency_hz, damping_ratio)
    }

    /// The vibration of this suppressor alone, without the second shaper [-].
    fn own_vibration(
        self,
        trajectory: &TrajectoryConfig,
        frequency_hz: f64,
        damping_ratio: f64,
    ) -> f64 {
        match self {
            Self::None => 1.0,
            Self::JerkTime => {
                jerk_pulse_vibration(trajectory.jerk_time_s, frequency_hz, damping_ratio)
            }
            Self::Shaper(kind) => Shaper::design(
                kind,
                trajectory.shaper_frequency_hz,
                trajectory.shaper_damping_ratio,
                trajectory.shaper_vibration_tolerance,
            )
            .vibration(frequency_hz, damping_ratio),
        }
    }

    /// What this suppressor is tuned by in `trajectory`, for a table: the jerk time (`15.8 ms`)
    /// or the shaper's frequency (`12.76 Hz`); `None` for the unsuppressed move.
    #[must_use]
    pub fn design_text(self, trajectory: &TrajectoryConfig) -> Option<String> {
        match self {
            Self::None => None,
            Self::JerkTime => Some(format!("{:.1} ms", trajectory.jerk_time_s * 1e3)),
            Self::Shaper(_) => Some(format!("{:.2} Hz", trajectory.shaper_frequency_hz)),
        }
    }

    /// The move of `trajectory` with this suppressor on its first mode, and its second shaper
    /// (when it has one) on the second.
    #[must_use]
    pub fn applied_to(self, trajectory: &TrajectoryConfig) -> TrajectoryConfig {
        let (profile, shaper) = match self {
            Self::None => (Profile::BangBangAcceleration, None),
            Self::JerkTime => (Profile::BangBangJerk, None),
            Self::Shaper(kind) => (Profile::BangBangAcceleration, Some(kind)),
        };
        TrajectoryConfig {
            profile,
            shaper,
            ..trajectory.clone()
        }
    }
}

/// The second mode a study reads each suppressor's robustness on.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SecondMode {
    /// Its frequency \[Hz]: the plant's second mode with the motor held (as carried), or where
    /// the plant has one mode, the frequency the second shaper is designed for.
    pub frequency_hz: f64,
    /// Its damping ratio [-], from the same source.
    pub damping_ratio: f64,
    /// The second shaper every move of the study carries (`trajectory.second_shaper`), if any.
    pub shaper: Option<ModeShaper>,
}

impl SecondMode {
    /// The second mode of `scenario`, `None` when its plant has one mode and its move no second
    /// shaper.
    #[must_use]
    fn of(scenario: &Scenario) -> Option<Self> {
        let shaper = scenario.trajectory.second_shaper;
        let held = scenario.plant.clamped_modes(true);
        let (frequency_hz, damping_ratio) = match (held.get(1), shaper) {
            (Some(m), _) => (m.frequency_hz, m.damping_ratio),
            (None, Some(m)) => (m.frequency_hz, m.damping_ratio),
            (None, None) => return None,
        };
        Some(Self {
            frequency_hz,
            damping_ratio,
            shaper,
        })
    }
}

/// What every suppressed move of `trajectory` carries for its second mode, in words, for the
/// studies that apply suppressors to it (the designer, the move maps, the co-design), which keep
/// the second shaper on every suppressor they try: `None` without one.
#[must_use]
pub fn second_shaper_note(trajectory: &TrajectoryConfig) -> Option<String> {
    trajectory.second_shaper.map(|m| {
        format!(
            "every move also carries the {} for the second mode",
            mode_shaper_text(&m)
        )
    })
}

/// How finely the designer computes its curves.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SuppressionConfig {
    /// The mode-frequency error runs from −this to +this [%]. Default 50.
    pub max_error_pct: f64,
    /// Points of the ideal-tracking curves (at least 3). Default 201 (0.5 % apart).
    pub ideal_steps: usize,
    /// Points of the curves with the strategy in the loop (at least 3). Default 21 (5 % apart).
    pub strategy_steps: usize,
}

impl Default for SuppressionConfig {
    fn default() -> Self {
        Self {
            max_error_pct: 50.0,
            ideal_steps: 201,
            strategy_steps: 21,
        }
    }
}

impl SuppressionConfig {
    fn errors_pct(&self, steps: usize) -> Vec<f64> {
        let steps = steps.max(3);
        (0..steps)
            .map(|k| -self.max_error_pct + 2.0 * self.max_error_pct * k as f64 / (steps - 1) as f64)
            .collect()
    }
}

/// The band of mode-frequency errors around 0 over which a relative vibration stays at or below a
/// level, its ends found by linear interpolation between the curve's points [%].
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ToleranceBand {
    /// The lowest error of the band (≤ 0) [%].
    pub below_pct: f64,
    /// The highest error of the band (≥ 0) [%].
    pub above_pct: f64,
    /// Whether the band reaches an end of the curve (so it may be wider than it says).
    pub open: bool,
}

impl ToleranceBand {
    /// The band of `curve` (relative vibration at each of `errors_pct`) at `level`; `None` when
    /// the vibration at 0 error is above the level.
    #[must_use]
    fn of(errors_pct: &[f64], curve: &[f64], level: f64) -> Option<Self> {
        let zero = errors_pct
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))?
            .0;
        if curve.get(zero).is_none_or(|&v| v > level) {
            return None;
        }
        // Walks from the zero point while the curve stays within the level, then interpolates to
        // the crossing.
        let reach = |step: isize| -> (f64, bool) {
            let mut k = zero;
            loop {
                let next = k.checked_add_signed(step).filter(|&n| n < curve.len());
                match next {
                    None => return (errors_pct[k], true),
                    Some(n) if curve[n] > level => {
                        let share = (level - curve[k]) / (curve[n] - curve[k]);
                        return (
                            errors_pct[k] + share * (errors_pct[n] - errors_pct[k]),
                            false,
                        );
                    }
                    Some(n) => k = n,
                }
            }
        };
        let ((below_pct, open_below), (above_pct, open_above)) = (reach(-1), reach(1));
        Some(Self {
            below_pct,
            above_pct,
            open: open_below || open_above,
        })
    }

    /// `-14.4 … +14.4 %`, followed by ` or wider` when an end is the curve's.
    #[must_use]
    pub fn text(&self) -> String {
        let wider = if self.open { " or wider" } else { "" };
        format!("{:+.1} … {:+.1} %{wider}", self.below_pct, self.above_pct)
    }
}

/// Klipper's basis for its shapers' bands: designed for a mode of damping ratio 0.1 (its
/// default) with a 5 % tolerance, the band of frequency errors over which the vibration stays at
/// or below a level for every damping ratio from 0.05 to 0.2 (a printer's modes, which it does
/// not know better than that).
pub const KLIPPER_DESIGN_DAMPING: f64 = 0.1;
/// The damping ratios Klipper's bands hold over (0.05 to 0.2, 16 values).
pub const KLIPPER_DAMPINGS: [f64; 16] = [
    0.05, 0.06, 0.07, 0.08, 0.09, 0.10, 0.11, 0.12, 0.13, 0.14, 0.15, 0.16, 0.17, 0.18, 0.19, 0.20,
];

/// A band of frequency errors as `(below, above)` [%].
type Band = (f64, f64);

/// One shaper on Klipper's basis, beside the band its documentation publishes.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct KlipperRow {
    /// The shaper.
    pub kind: ShaperKind,
    /// Its vibration at the design mode, relative to the unshaped move's [-].
    pub at_design: f64,
    /// Its largest vibration at the design frequency over the basis's damping ratios [-]: a
    /// band exists only where this is within the level.
    pub worst_at_design: f64,
    /// The band where the vibration stays at or below 5 % for every damping of the basis.
    pub band_5pct: Option<ToleranceBand>,
    /// The same at 10 %.
    pub band_10pct: Option<ToleranceBand>,
    /// Klipper's published bands (5 %, 10 %) from its "Resonance Compensation" documentation;
    /// `None` where it gives none.
    pub published: (Option<Band>, Option<Band>),
}

/// Every shaper on Klipper's basis: designed at ζ 0.1 with a 5 % EI tolerance, its bands over
/// every ζ from 0.05 to 0.2 ([`KLIPPER_DAMPINGS`]).
#[must_use]
pub fn klipper_basis() -> Vec<KlipperRow> {
    klipper_basis_over(&KLIPPER_DAMPINGS)
}

/// As [`klipper_basis`], the bands held over `dampings` instead, with frequency errors from −60
/// to +60 % in steps of 0.05 %.
#[must_use]
pub fn klipper_basis_over(dampings: &[f64]) -> Vec<KlipperRow> {
    let errors_pct: Vec<f64> = (0..=2400).map(|k| -60.0 + 0.05 * f64::from(k)).collect();
    let published = |kind| match kind {
        ShaperKind::Zv => (None, Some((-5.0, 5.0))),
        ShaperKind::Mzv => (Some((-4.0, 4.0)), Some((-10.0, 15.0))),
        ShaperKind::Zvd => (Some((-15.0, 15.0)), Some((-22.0, 22.0))),
        ShaperKind::Ei => (Some((-20.0, 20.0)), Some((-25.0, 25.0))),
        ShaperKind::TwoHumpEi => (Some((-35.0, 35.0)), Some((-40.0, 40.0))),
    };
    ShaperKind::ALL
        .iter()
        .map(|&kind| {
            let shaper = Shaper::design(kind, 1.0, KLIPPER_DESIGN_DAMPING, 0.05);
            let worst: Vec<f64> = errors_pct
                .iter()
                .map(|e| {
                    dampings
                        .iter()
                        .map(|&z| shaper.vibration(1.0 + e / 100.0, z))
                        .fold(0.0, f64::max)
                })
                .collect();
            KlipperRow {
                kind,
                at_design: shaper.vibration(1.0, KLIPPER_DESIGN_DAMPING),
                worst_at_design: dampings
                    .iter()
                    .map(|&z| shaper.vibration(1.0, z))
                    .fold(0.0, f64::max),
                band_5pct: ToleranceBand::of(&errors_pct, &worst, 0.05),
                band_10pct: ToleranceBand::of(&errors_pct, &worst, 0.10),
                published: published(kind),
            }
        })
        .collect()
}

/// One run of a suppressed move with the strategy in the loop.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct LoopPoint {
    /// The mode-frequency error [%].
    pub error_pct: f64,
    /// The scorecard's load ringing \[m]; `None` when the run ends too early to read it.
    pub load_ringing_m: Option<f64>,
    /// The end-effector ready time \[s]; `None` when motor or load never settles.
    pub end_effector_ready_time_s: Option<f64>,
    /// The peak current \[A].
    pub peak_current_a: f64,
}

/// One suppressor of the study.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SuppressorRow {
    /// What suppresses the vibration.
    pub suppressor: Suppressor,
    /// The planned move's duration \[s].
    pub move_duration_s: f64,
    /// How much longer the move is than the unsuppressed one \[s].
    pub added_duration_s: f64,
    /// The relative vibration with ideal tracking at each of the study's `ideal_errors_pct` [-].
    pub relative_vibration: Vec<f64>,
    /// The residual oscillation's amplitude with ideal tracking at each error \[m].
    pub ideal_residual_m: Vec<f64>,
    /// The band where the relative vibration stays at or below 5 %.
    pub band_5pct: Option<ToleranceBand>,
    /// The band where it stays at or below 10 %.
    pub band_10pct: Option<ToleranceBand>,
    /// With a [`SecondMode`], the relative vibration at that mode with its frequency off by each
    /// of the study's `ideal_errors_pct` (ideal tracking) [-]; empty without.
    pub second_mode_vibration: Vec<f64>,
    /// The band where the second mode's relative vibration stays at or below 5 %.
    pub second_band_5pct: Option<ToleranceBand>,
    /// The same at 10 %.
    pub second_band_10pct: Option<ToleranceBand>,
    /// The runs with the strategy at each of the study's `loop_errors_pct`.
    pub in_loop: Vec<LoopPoint>,
    /// The run with the strategy on the nominal plant.
    pub nominal: LoopPoint,
}

impl SuppressorRow {
    /// The largest load ringing with the strategy over the errors within ±`pct` \[m]; `None`
    /// when a run there has none.
    #[must_use]
    pub fn worst_ringing_within_m(&self, pct: f64) -> Option<f64> {
        self.in_loop
            .iter()
            .filter(|p| p.error_pct.abs() <= pct + 1e-9)
            .map(|p| p.load_ringing_m)
            .try_fold(0.0_f64, |worst, r| r.map(|r| worst.max(r)))
    }
}

/// The study: every suppressor on the scenario's move.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SuppressionStudy {
    /// The strategy in the loop.
    pub strategy: Strategy,
    /// The nominal plant's load mode `√(k/m2)/2π` \[Hz].
    pub load_mode_hz: f64,
    /// The second mode, when the axis or the move has one; every row's move then carries its
    /// shaper.
    pub second_mode: Option<SecondMode>,
    /// The errors of the ideal-tracking curves [%].
    pub ideal_errors_pct: Vec<f64>,
    /// The errors of the runs with the strategy [%].
    pub loop_errors_pct: Vec<f64>,
    /// One row per suppressor, in [`Suppressor::all`]'s order.
    pub rows: Vec<SuppressorRow>,
}

impl SuppressionStudy {
    /// The curves in long form, one row per suppressor and error: `suppressor, error_pct,
    /// relative_vibration, ideal_residual_m`, and where the strategy ran at that error
    /// `load_ringing_m, end_effector_ready_time_s, peak_current_a` (empty cells elsewhere, and
    /// where a metric has no value); with a second mode, a last column
    /// `second_mode_relative_vibration` (that mode off by the error).
    #[must_use]
    pub fn to_csv(&self) -> String {
        let mut out = String::from(
            "suppressor,error_pct,relative_vibration,ideal_residual_m,load_ringing_m,\
             end_effector_ready_time_s,peak_current_a",
        );
        out.push_str(if self.second_mode.is_some() {
            ",second_mode_relative_vibration\n"
        } else {
            "\n"
        });
        let cell = |v: Option<f64>| v.map_or_else(String::new, |v| format!("{v:e}"));
        for row in &self.rows {
            for (k, &e) in self.ideal_errors_pct.iter().enumerate() {
                let run = row.in_loop.iter().find(|p| (p.error_pct - e).abs() < 1e-9);
                out.push_str(&format!(
                    "{},{e},{:e},{:e},{},{},{}",
                    row.suppressor.label(),
                    row.relative_vibration[k],
                    row.ideal_residual_m[k],
                    cell(run.and_then(|p| p.load_ringing_m)),
                    cell(run.and_then(|p| p.end_effector_ready_time_s)),
                    cell(run.map(|p| p.peak_current_a)),
                ));
                if let Some(v) = row.second_mode_vibration.get(k) {
                    out.push_str(&format!(",{v:e}"));
                }
                out.push('\n');
            }
        }
        out
    }
}

/// The plant of `base` with its load mode off by `error_pct`.
fn mistuned(base: &PlantConfig, error_pct: f64) -> PlantConfig {
    PlantConfig {
        stiffness_n_per_m: base.stiffness_n_per_m * (1.0 + error_pct / 100.0).powi(2),
        ..base.clone()
    }
}

/// The ideal-tracking curves only: for each suppressor, in [`Suppressor::all`]'s order, the
/// relative vibration and the residual amplitude \[m] at each error of `errors_pct` [%].
#[must_use]
pub fn ideal_curves(scenario: &Scenario, errors_pct: &[f64]) -> Vec<(Vec<f64>, Vec<f64>)> {
    let suppressors = Suppressor::all();
    let moves: Vec<Trajectory> = suppressors
        .iter()
        .map(|s| Trajectory::new(&s.applied_to(&scenario.trajectory)))
        .collect();
    // One column per error: every suppressor on that plant.
    let columns: Vec<Vec<(f64, f64)>> = errors_pct
        .par_iter()
        .map(|&e| {
            let plant = mistuned(&scenario.plant, e);
            let (f, zeta) = plant.load_mode();
            suppressors
                .iter()
                .zip(&moves)
                .map(|(s, m)| {
                    (
                        s.relative_vibration(&scenario.trajectory, f, zeta),
                        residual_amplitude_m(&plant, m),
                    )
                })
                .collect()
        })
        .collect();
    (0..suppressors.len())
        .map(|i| columns.iter().map(|c| c[i]).unzip())
        .collect()
}

/// Runs the study for `strategy` on `scenario`.
///
/// # Errors
/// A tuning that cannot be designed, or a suppressed move that the scenario's checks refuse.
pub fn suppression_study(
    scenario: &CheckedScenario,
    strategy: Strategy,
    config: &SuppressionConfig,
) -> Result<SuppressionStudy, ScenarioError> {
    let base = scenario.get();
    let ideal_errors_pct = config.errors_pct(config.ideal_steps);
    let loop_errors_pct = config.errors_pct(config.strategy_steps);
    let curves = ideal_curves(base, &ideal_errors_pct);
    let suppressors = Suppressor::all();
    let run = |suppressor: Suppressor, error_pct: f64| -> Result<LoopPoint, ScenarioError> {
        let mut s = base.with_plant(mistuned(&base.plant, error_pct));
        s.trajectory = suppressor.applied_to(&s.trajectory);
        let m = simulate_strategy(&s.check()?, strategy)?.metrics;
        Ok(LoopPoint {
            error_pct,
            load_ringing_m: m.load_ringing_m,
            end_effector_ready_time_s: m.end_effector_ready_time_s,
            peak_current_a: m.peak_current_a,
        })
    };
    let jobs: Vec<(usize, f64)> = (0..suppressors.len())
        .flat_map(|i| {
            std::iter::once(0.0)
                .chain(loop_errors_pct.iter().copied())
                .map(move |e| (i, e))
        })
        .collect();
    let points = jobs
        .par_iter()
        .map(|&(i, e)| run(suppressors[i], e))
        .collect::<Result<Vec<_>, _>>()?;
    let per_row = loop_errors_pct.len() + 1;
    let second_mode = SecondMode::of(base);
    let second_curve = |suppressor: Suppressor| -> Vec<f64> {
        second_mode.map_or_else(Vec::new, |m| {
            ideal_errors_pct
                .iter()
                .map(|e| {
                    suppressor.relative_vibration(
                        &base.trajectory,
                        m.frequency_hz * (1.0 + e / 100.0),
                        m.damping_ratio,
                    )
                })
                .collect()
        })
    };
    let durations: Vec<f64> = suppressors
        .iter()
        .map(|s| Trajectory::new(&s.applied_to(&base.trajectory)).duration_s())
        .collect();
    let rows = suppressors
        .iter()
        .zip(curves)
        .zip(points.chunks(per_row))
        .zip(&durations)
        .map(
            |(((&suppressor, (relative_vibration, ideal_residual_m)), runs), &duration)| {
                let second_mode_vibration = second_curve(suppressor);
                SuppressorRow {
                    suppressor,
                    move_duration_s: duration,
                    added_duration_s: duration - durations[0],
                    band_5pct: ToleranceBand::of(&ideal_errors_pct, &relative_vibration, 0.05),
                    band_10pct: ToleranceBand::of(&ideal_errors_pct, &relative_vibration, 0.10),
                    relative_vibration,
                    ideal_residual_m,
                    second_band_5pct: ToleranceBand::of(
                        &ideal_errors_pct,
                        &second_mode_vibration,
                        0.05,
                    ),
                    second_band_10pct: ToleranceBand::of(
                        &ideal_errors_pct,
                        &second_mode_vibration,
                        0.10,
                    ),
                    second_mode_vibration,
                    nominal: runs[0],
                    in_loop: runs[1..].to_vec(),
                }
            },
        )
        .collect();
    Ok(SuppressionStudy {
        strategy,
        load_mode_hz: base.plant.load_mode().0,
        second_mode,
        ideal_errors_pct,
        loop_errors_pct,
        rows,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::scenario::presets;

    #[test]
    fn a_band_is_read_around_zero_and_interpolated() {
        let errors = [-20.0, -10.0, 0.0, 10.0, 20.0];
        let curve = [0.3, 0.04, 0.0, 0.02, 0.06];
        let band = ToleranceBand::of(&errors, &curve, 0.05).expect("within at 0");
        assert!((band.below_pct + 10.0 + 10.0 * 0.01 / 0.26).abs() < 1e-12);
        assert!((band.above_pct - (10.0 + 10.0 * 0.03 / 0.04)).abs() < 1e-12);
        assert!(!band.open);
        assert!(
            ToleranceBand::of(&errors, &curve, 0.5)
                .expect("all within")
                .open
        );
        assert!(ToleranceBand::of(&errors, &[1.0; 5], 0.05).is_none());
    }

    #[test]
    fn a_shapers_relative_vibration_is_the_ratio_of_its_residual_to_the_unshaped_moves() {
        let mut s = presets::default_scenario();
        s.trajectory.stroke_m = 3.0;
        let errors = [-40.0, -12.5, 0.0, 7.5, 33.0];
        let curves = ideal_curves(&s, &errors);
        let unshaped = &curves[0].1;
        for (suppressor, (relative, residual)) in Suppressor::all().into_iter().zip(&curves) {
            if !matches!(suppressor, Suppressor::Shaper(_)) {
                continue;
            }
            for k in 0..errors.len() {
                let ratio = residual[k] / unshaped[k];
                assert!(
                    (ratio - relative[k]).abs() < 1e-6,
                    "{suppressor:?} at {} %: {ratio} against {}",
                    errors[k],
                    relative[k]
                );
            }
        }
    }

    #[test]
    fn the_study_prices_each_suppressor_and_finds_the_textbook_bands() {
        let checked = presets::default_scenario().check().expect("checks");
        let study = suppression_study(
            &checked,
            Strategy::CascadedPfc,
            &SuppressionConfig {
                strategy_steps: 3,
                ..SuppressionConfig::default()
            },
        )
        .expect("runs");
        let row = |s| {
            study
                .rows
                .iter()
                .find(|r| r.suppressor == s)
                .expect("every suppressor")
        };
        let zvd = row(Suppressor::Shaper(ShaperKind::Zvd));
        let period = 1.0 / checked.get().trajectory.shaper_frequency_hz;
        // ZVD lasts one damped period longer than the move it shapes.
        assert!((zvd.added_duration_s - period / (1.0 - 0.03_f64.powi(2)).sqrt()).abs() < 1e-9);
        let band = zvd.band_5pct.expect("ZVD cancels its design mode");
        assert!(band.below_pct < -14.0 && band.above_pct > 14.0, "{band:?}");
        let ei = row(Suppressor::Shaper(ShaperKind::Ei))
            .band_5pct
            .expect("EI");
        assert!(
            ei.above_pct > band.above_pct,
            "EI is wider than ZVD: {ei:?}"
        );
        assert!(row(Suppressor::None).band_5pct.is_none());
        assert_eq!(zvd.in_loop.len(), 3);
        assert!(zvd.nominal.end_effector_ready_time_s.is_some());
    }
}
