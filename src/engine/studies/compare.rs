//! The paper's experiment (section 5, Tables 1 and 2): every strategy with both profiles, with
//! and without the extra load, scored relative to the industrial controller with the
//! bang-bang-acceleration profile under the same load.

use std::fmt::Write as _;

use serde::Serialize;

use crate::engine::control::strategy::Strategy;
use crate::engine::error::ScenarioError;
use crate::engine::model::trajectory::Profile;
use crate::engine::run::metrics::{Metric, Metrics};
use crate::engine::run::sim::SimResult;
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
    /// Cycle time relative to the industrial bang-bang-acceleration run under the same load [%].
    pub cycle_time_pct: Option<f64>,
    /// Load residual vibration relative to the same reference [%].
    pub load_vibration_pct: Option<f64>,
}

/// The whole experiment: 4 strategies × 2 profiles × 2 loads.
#[derive(Clone, Debug, Serialize)]
pub struct Comparison {
    /// Every run, in the order strategy, profile, load.
    pub cases: Vec<Case>,
}

/// `100·(value − reference)/reference`, `None` when either is missing or the reference is 0.
#[must_use]
pub fn relative_pct(value: Option<f64>, reference: Option<f64>) -> Option<f64> {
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
                for strategy in Strategy::ALL {
                    let metrics = simulate_strategy(&checked, strategy)?.metrics;
                    cases.push(Case {
                        strategy,
                        profile,
                        loaded,
                        metrics,
                        cycle_time_pct: None,
                        load_vibration_pct: None,
                    });
                }
            }
        }
        let reference: Vec<(bool, Option<f64>, f64)> = cases
            .iter()
            .filter(|c| {
                c.strategy == Strategy::Industrial && c.profile == Profile::BangBangAcceleration
            })
            .map(|c| {
                (
                    c.loaded,
                    c.metrics.cycle_time_s,
                    c.metrics.load_residual_vibration_m,
                )
            })
            .collect();
        for case in &mut cases {
            if let Some(&(_, ct, vib)) = reference.iter().find(|r| r.0 == case.loaded) {
                case.cycle_time_pct = relative_pct(case.metrics.cycle_time_s, ct);
                case.load_vibration_pct =
                    relative_pct(Some(case.metrics.load_residual_vibration_m), Some(vib));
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
            for strategy in Strategy::ALL {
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
            for strategy in Strategy::ALL {
                for loaded in [false, true] {
                    let case = self.case(strategy, profile, loaded);
                    let _ = write!(ct, " {} |", pct(case.and_then(|c| c.cycle_time_pct)));
                    let _ = write!(vib, " {} |", pct(case.and_then(|c| c.load_vibration_pct)));
                }
            }
            let _ = writeln!(out, "{ct}\n{vib}\n");
        }
        out.push_str("### Absolute figures\n\n");
        let columns = [
            Metric::CycleTime,
            Metric::MotorOvershoot,
            Metric::StaticError,
            Metric::LoadResidualVibration,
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

    /// One row per run, with a header.
    #[must_use]
    pub fn to_csv(&self) -> String {
        let mut out = String::from(
            "strategy,profile,loaded,cycle_time_s,cycle_time_pct,motor_overshoot_m,static_error_m,load_residual_vibration_m,load_vibration_pct,peak_current_a\n",
        );
        let opt = |v: Option<f64>| v.map_or_else(String::new, |v| format!("{v}"));
        for c in &self.cases {
            let m = &c.metrics;
            let _ = writeln!(
                out,
                "{},{:?},{},{},{},{},{},{},{},{}",
                c.strategy.key(),
                c.profile,
                c.loaded,
                opt(m.cycle_time_s),
                opt(c.cycle_time_pct),
                m.motor_overshoot_m,
                m.static_error_m,
                m.load_residual_vibration_m,
                opt(c.load_vibration_pct),
                m.peak_current_a,
            );
        }
        out
    }
}

/// One row of a scorecard: a run's metrics, relative to the industrial run of the same scenario.
#[derive(Clone, Debug, Serialize)]
pub struct ScoreRow {
    /// The strategy.
    pub strategy: Strategy,
    /// Its metrics.
    pub metrics: Metrics,
    /// Cycle time against the industrial run among the same results [%].
    pub cycle_time_pct: Option<f64>,
    /// Load residual vibration against the same [%].
    pub load_vibration_pct: Option<f64>,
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
            cycle_time_pct: baseline
                .and_then(|b| relative_pct(r.metrics.cycle_time_s, b.cycle_time_s)),
            load_vibration_pct: baseline.and_then(|b| {
                relative_pct(
                    Some(r.metrics.load_residual_vibration_m),
                    Some(b.load_residual_vibration_m),
                )
            }),
        })
        .collect()
}

/// A scorecard as Markdown, with the overshoot specification [m] for pass/fail.
#[must_use]
pub fn scorecard_markdown(rows: &[ScoreRow], overshoot_spec_m: f64) -> String {
    let pct = |v: Option<f64>| v.map_or_else(|| "-".to_owned(), |v| format!("{v:+.0} %"));
    let title = |m: Metric| m.descriptor().title();
    let mut out = format!(
        "| Strategy | {} | vs industrial | {}, spec {:.2} | {} | {} | vs industrial | {} |\n|---|---:|---:|---:|---:|---:|---:|---:|\n",
        title(Metric::CycleTime),
        title(Metric::MotorOvershoot),
        overshoot_spec_m * 1e3,
        title(Metric::StaticError),
        title(Metric::LoadResidualVibration),
        title(Metric::PeakCurrent),
    );
    for r in rows {
        let m = &r.metrics;
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} ({}) | {} | {} | {} | {} |",
            r.strategy.label(),
            Metric::CycleTime.cell(m),
            pct(r.cycle_time_pct),
            Metric::MotorOvershoot.cell(m),
            if m.overshoot_within_spec {
                "pass"
            } else {
                "FAIL"
            },
            Metric::StaticError.cell(m),
            Metric::LoadResidualVibration.cell(m),
            pct(r.load_vibration_pct),
            Metric::PeakCurrent.cell(m),
        );
    }
    out
}

/// A scorecard as CSV with a header (SI units).
#[must_use]
pub fn scorecard_csv(rows: &[ScoreRow]) -> String {
    let opt = |v: Option<f64>| v.map_or_else(String::new, |v| format!("{v}"));
    let mut out = String::from(
        "strategy,cycle_time_s,cycle_time_pct,motor_overshoot_m,overshoot_within_spec,static_error_m,max_tracking_error_m,load_residual_vibration_m,load_vibration_pct,peak_current_a,rms_current_a\n",
    );
    for r in rows {
        let m = &r.metrics;
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{},{},{},{},{}",
            r.strategy.key(),
            opt(m.cycle_time_s),
            opt(r.cycle_time_pct),
            m.motor_overshoot_m,
            m.overshoot_within_spec,
            m.static_error_m,
            m.max_tracking_error_m,
            m.load_residual_vibration_m,
            opt(r.load_vibration_pct),
            m.peak_current_a,
            m.rms_current_a,
        );
    }
    out
}
