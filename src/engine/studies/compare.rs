//! The paper's experiment (section 5, Tables 1 and 2): every strategy with both profiles, with
//! and without the extra load, scored relative to the industrial controller with the
//! bang-bang-acceleration profile under the same load.

use std::fmt::Write as _;

use serde::Serialize;

use crate::engine::control::strategy::Strategy;
use crate::engine::error::ScenarioError;
use crate::engine::model::trajectory::Profile;
use crate::engine::run::{DISTURBANCE_METRICS, METRICS, Metric, Metrics, SimResult};
use crate::engine::scenario::CheckedScenario;
use crate::engine::scenario::simulate_strategy;

/// One run of the experiment.
#[derive(Clone, Debug, Serialize)]
pub struct Case {
    /// The strategy.
    pub strategy: Strategy,
    /// The profile (bang-bang acceleration or jerk).
    pub profile: Profile,
    /// Whether the extra load is on.
    pub loaded: bool,
    /// The run's scores.
    pub metrics: Metrics,
    /// The run against the industrial bang-bang-acceleration run under the same load.
    pub relative: Relative,
}

/// A run's cycle time, end-effector ready time and load ringing relative to a reference run [%]
/// (`None` when either has no value, or the reference's is 0).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Relative {
    /// Motor cycle time (in the band for good) [%].
    pub cycle_time_pct: Option<f64>,
    /// End-effector ready time [%].
    pub end_effector_ready_time_pct: Option<f64>,
    /// Load ringing [%].
    pub load_ringing_pct: Option<f64>,
}

impl Relative {
    /// `metrics` against `reference`.
    #[must_use]
    fn between(metrics: &Metrics, reference: &Metrics) -> Self {
        let pct = |m: Metric| relative_pct(m.value(metrics), m.value(reference));
        Self {
            cycle_time_pct: pct(Metric::CycleTime),
            end_effector_ready_time_pct: pct(Metric::EndEffectorReadyTime),
            load_ringing_pct: pct(Metric::LoadRinging),
        }
    }
}

/// The whole experiment: 4 strategies × 2 profiles × 2 loads.
#[derive(Clone, Debug, Serialize)]
pub struct Comparison {
    /// Every run, in the order strategy, profile, load.
    pub cases: Vec<Case>,
}

/// `100·(value − reference)/reference`, `None` when either is missing or the reference is 0.
#[must_use]
fn relative_pct(value: Option<f64>, reference: Option<f64>) -> Option<f64> {
    match (value, reference) {
        (Some(v), Some(r)) if r.abs() > 0.0 => Some(100.0 * (v - r) / r),
        _ => None,
    }
}

impl Comparison {
    /// Runs the experiment on `base`: its plant, model, move and tunings; the profile and the
    /// extra load are varied (the jerk time stays the scenario's).
    ///
    /// # Errors
    /// A tuning that cannot be designed.
    pub fn run(base: &CheckedScenario) -> Result<Self, ScenarioError> {
        let mut cases = Vec::with_capacity(16);
        for loaded in [false, true] {
            for profile in [Profile::BangBangAcceleration, Profile::BangBangJerk] {
                let mut s = base.get().clone();
                s.plant.extra_load_on = loaded;
                s.trajectory.profile = profile;
                let checked = s.check()?;
                for &strategy in Strategy::ALL {
                    let metrics = simulate_strategy(&checked, strategy)?.metrics;
                    cases.push(Case {
                        strategy,
                        profile,
                        loaded,
                        metrics,
                        relative: Relative::default(),
                    });
                }
            }
        }
        let reference: Vec<(bool, Metrics)> = cases
            .iter()
            .filter(|c| {
                c.strategy == Strategy::Industrial && c.profile == Profile::BangBangAcceleration
            })
            .map(|c| (c.loaded, c.metrics.clone()))
            .collect();
        for case in &mut cases {
            if let Some((_, r)) = reference.iter().find(|r| r.0 == case.loaded) {
                case.relative = Relative::between(&case.metrics, r);
            }
        }
        Ok(Self { cases })
    }

    /// The run of one combination.
    #[must_use]
    pub fn case(&self, strategy: Strategy, profile: Profile, loaded: bool) -> Option<&Case> {
        self.cases
            .iter()
            .find(|c| c.strategy == strategy && c.profile == profile && c.loaded == loaded)
    }

    /// Tables 1 and 2 of the paper, and the absolute figures, as Markdown.
    #[must_use]
    pub fn to_markdown(&self) -> String {
        let pct = |v: Option<f64>| v.map_or_else(|| "n/a".to_owned(), |v| format!("{v:+.0}"));
        let mut out = String::new();
        for (title, profile) in [
            (
                "Table 1: bang-bang acceleration",
                Profile::BangBangAcceleration,
            ),
            ("Table 2: bang-bang jerk", Profile::BangBangJerk),
        ] {
            let _ = writeln!(
                out,
                "### {title} (relative to industrial control with bang-bang acceleration)\n"
            );
            let mut header = String::from("| |");
            let mut rule = String::from("|---|");
            for &strategy in Strategy::ALL {
                let _ = write!(
                    header,
                    " {} Unl. | {} Ld |",
                    strategy.label(),
                    strategy.label()
                );
                rule.push_str("---:|---:|");
            }
            let _ = writeln!(out, "{header}\n{rule}");
            let mut ct = String::from("| Cycle time (%) |");
            let mut vib = String::from("| Load peak oscill. (%) |");
            for &strategy in Strategy::ALL {
                for loaded in [false, true] {
                    let case = self.case(strategy, profile, loaded);
                    let relative = case.map(|c| c.relative).unwrap_or_default();
                    let _ = write!(ct, " {} |", pct(relative.cycle_time_pct));
                    let _ = write!(vib, " {} |", pct(relative.load_ringing_pct));
                }
            }
            let _ = writeln!(out, "{ct}\n{vib}\n");
        }
        out.push_str("### Absolute figures\n\n");
        let columns = [
            Metric::CycleTime,
            Metric::CycleTimeFirstEntry,
            Metric::EndEffectorReadyTime,
            Metric::MotorOvershoot,
            Metric::StaticError,
            Metric::LoadRinging,
            Metric::LoadPeakDeflectionAfterMove,
            Metric::PeakCurrent,
        ];
        out.push_str("| Strategy | Profile | Load |");
        for m in columns {
            let _ = write!(out, " {} |", m.descriptor().title());
        }
        out.push_str("\n|---|---|---|");
        out.push_str(&"---:|".repeat(columns.len()));
        out.push('\n');
        for c in &self.cases {
            let _ = write!(
                out,
                "| {} | {} | {} |",
                c.strategy.label(),
                c.profile.label(),
                if c.loaded { "loaded" } else { "unloaded" },
            );
            for m in columns {
                let _ = write!(out, " {} |", m.cell(&c.metrics));
            }
            out.push('\n');
        }
        out
    }

    /// One row per run, with a header: every metric by its key (SI), then the relative figures.
    #[must_use]
    pub fn to_csv(&self) -> String {
        let mut out = String::from("strategy,profile,loaded,");
        out.push_str(&csv_header());
        for c in &self.cases {
            let _ = writeln!(
                out,
                "{},{:?},{},{}",
                c.strategy.key(),
                c.profile,
                c.loaded,
                csv_values(&c.metrics, &c.relative)
            );
        }
        out
    }
}

/// The metric keys, the overshoot's pass flag and the relative figures, as CSV columns.
fn csv_header() -> String {
    let mut keys: Vec<&str> = METRICS.iter().map(|d| d.key).collect();
    keys.extend([
        "overshoot_within_spec",
        "cycle_time_pct",
        "end_effector_ready_time_pct",
        "load_ringing_pct",
    ]);
    keys.join(",") + "\n"
}

/// The values of [`csv_header`]'s columns.
fn csv_values(metrics: &Metrics, relative: &Relative) -> String {
    let opt = |v: Option<f64>| v.map_or_else(String::new, |v| format!("{v}"));
    let mut cells: Vec<String> = METRICS
        .iter()
        .map(|d| opt(d.metric.value(metrics)))
        .collect();
    cells.push(metrics.overshoot_within_spec.to_string());
    cells.extend(
        [
            relative.cycle_time_pct,
            relative.end_effector_ready_time_pct,
            relative.load_ringing_pct,
        ]
        .map(opt),
    );
    cells.join(",")
}

/// One row of a scorecard: a run's metrics, relative to the industrial run of the same scenario.
#[derive(Clone, Debug, Serialize)]
pub struct ScoreRow {
    /// The strategy.
    pub strategy: Strategy,
    /// Its metrics.
    pub metrics: Metrics,
    /// Against the industrial run among the same results.
    pub relative: Relative,
}

/// The scorecard of runs of one scenario; the baseline is the industrial run among them, if any.
#[must_use]
pub fn scorecard(results: &[SimResult]) -> Vec<ScoreRow> {
    let baseline = results
        .iter()
        .find(|r| r.strategy == Strategy::Industrial)
        .map(|r| &r.metrics);
    results
        .iter()
        .map(|r| ScoreRow {
            strategy: r.strategy,
            metrics: r.metrics.clone(),
            relative: baseline.map_or_else(Relative::default, |b| Relative::between(&r.metrics, b)),
        })
        .collect()
}

/// A scorecard as Markdown, with the overshoot specification \[m] for pass/fail.
#[must_use]
pub fn scorecard_markdown(rows: &[ScoreRow], overshoot_spec_m: f64) -> String {
    let pct = |v: Option<f64>| v.map_or_else(|| "-".to_owned(), |v| format!("{v:+.0} %"));
    let title = |m: Metric| m.descriptor().title();
    let mut out = format!(
        "| Strategy | {} | vs industrial | {} | vs industrial | {}, spec {:.2} | {} | {} | vs industrial | {} | {} |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n",
        title(Metric::CycleTime),
        title(Metric::EndEffectorReadyTime),
        title(Metric::MotorOvershoot),
        overshoot_spec_m * 1e3,
        title(Metric::StaticError),
        title(Metric::LoadRinging),
        title(Metric::LoadPeakDeflectionAfterMove),
        title(Metric::PeakCurrent),
    );
    for r in rows {
        let m = &r.metrics;
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} | {} | {} ({}) | {} | {} | {} | {} | {} |",
            r.strategy.label(),
            Metric::CycleTime.cell(m),
            pct(r.relative.cycle_time_pct),
            Metric::EndEffectorReadyTime.cell(m),
            pct(r.relative.end_effector_ready_time_pct),
            Metric::MotorOvershoot.cell(m),
            if m.overshoot_within_spec {
                "pass"
            } else {
                "FAIL"
            },
            Metric::StaticError.cell(m),
            Metric::LoadRinging.cell(m),
            pct(r.relative.load_ringing_pct),
            Metric::LoadPeakDeflectionAfterMove.cell(m),
            Metric::PeakCurrent.cell(m),
        );
    }
    if rows
        .iter()
        .any(|r| r.metrics.disturbance_motor_deviation_m.is_some())
    {
        out.push_str("\nUnder the disturbance (deviations from the same run without it):\n\n");
        out.push_str("| Strategy |");
        for m in DISTURBANCE_METRICS {
            let _ = write!(out, " {} |", m.descriptor().title());
        }
        out.push_str("\n|---|");
        out.push_str(&"---:|".repeat(DISTURBANCE_METRICS.len()));
        out.push('\n');
        for r in rows {
            let _ = write!(out, "| {} |", r.strategy.label());
            for m in DISTURBANCE_METRICS {
                let _ = write!(out, " {} |", m.cell(&r.metrics));
            }
            out.push('\n');
        }
    }
    out
}

/// A scorecard as CSV with a header: every metric by its key (SI), then the relative figures.
#[must_use]
pub fn scorecard_csv(rows: &[ScoreRow]) -> String {
    let mut out = String::from("strategy,");
    out.push_str(&csv_header());
    for r in rows {
        let _ = writeln!(
            out,
            "{},{}",
            r.strategy.key(),
            csv_values(&r.metrics, &r.relative)
        );
    }
    out
}
