//! The paper's Tables 1 and 2, cell by cell, beside the workbench's: the 28 numeric cells (cycle
//! time and load peak oscillation of every strategy, unloaded and loaded, relative to industrial
//! control with bang-bang acceleration under the same load) and the four "NO" cells, where the
//! paper reports no oscillation, checked as ringing below [`NO_OSCILLATION_BELOW_M`].

use std::fmt::Write as _;

use serde::Serialize;

use super::compare::Comparison;
use crate::engine::control::pfc::ModelAlignment;
use crate::engine::control::strategy::{SpeedLoopReading, Strategy};
use crate::engine::error::ScenarioError;
use crate::engine::model::trajectory::Profile;
use crate::engine::scenario::{CheckedScenario, Scenario};

/// The ringing under which a "NO" cell (no oscillation) counts as reproduced \[m]: 0.05 mm, about
/// the industrial baseline's ringing with bang-bang acceleration on the paper's axis.
pub const NO_OSCILLATION_BELOW_M: f64 = 5e-5;

/// The figure a cell compares.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Figure {
    /// Cycle time relative to the baseline [%].
    CycleTime,
    /// Load peak oscillation (the ringing) relative to the baseline [%].
    LoadOscillation,
}

impl Figure {
    /// As the paper's tables name it.
    #[must_use]
    fn label(self) -> &'static str {
        match self {
            Self::CycleTime => "cycle time",
            Self::LoadOscillation => "load peak oscillation",
        }
    }
}

/// What the paper reports in a cell.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub enum PaperValue {
    /// A percentage against the baseline.
    Pct(f64),
    /// "NO": no oscillation.
    No,
}

impl PaperValue {
    /// As the tables show it, e.g. `-34 %` or `NO`.
    #[must_use]
    pub fn text(self) -> String {
        match self {
            Self::Pct(v) => format!("{v:+.0} %"),
            Self::No => "NO".to_owned(),
        }
    }
}

impl PaperCell {
    /// The first columns of a table row: table, figure, strategy, load.
    fn row_head(&self) -> String {
        let table = match self.profile {
            Profile::BangBangAcceleration => "1",
            _ => "2",
        };
        let load = if self.loaded { "loaded" } else { "unloaded" };
        format!(
            "| {table} | {} | {} | {load} |",
            self.figure.label(),
            self.strategy.label()
        )
    }
}

/// The paper's cell of a table column and row, if it has one.
#[must_use]
pub fn paper_cell(
    profile: Profile,
    figure: Figure,
    strategy: Strategy,
    loaded: bool,
) -> Option<&'static PaperCell> {
    PAPER_CELLS.iter().find(|c| {
        c.profile == profile && c.figure == figure && c.strategy == strategy && c.loaded == loaded
    })
}

/// An edit of a scenario.
type Edit = fn(&mut Scenario);

/// The readings of the paper that make its stated assumptions hold, each as an edit of the
/// scenario: the speed loops of cascaded and composite PFC following their reference
/// trajectories (eq. 15's assumption), and global PFC's integrating model re-aligned on the
/// measured speed.
pub const ALTERNATIVE_READINGS: [(&str, Edit); 2] = [
    ("speed loops following their reference", |s| {
        s.tuning.cascaded.speed_loop = SpeedLoopReading::FollowsReference;
        s.tuning.composite.speed_loop = SpeedLoopReading::FollowsReference;
    }),
    ("global PFC's model re-aligned on the measured speed", |s| {
        s.tuning.pfc.model = ModelAlignment::VelocityRealigned;
    }),
];

/// The paper's cells against `scenario` under the literal reading (the scenario as it is, whose
/// `comparison` is given) and under each of [`ALTERNATIVE_READINGS`].
///
/// # Errors
/// A reading whose scenario or tunings do not check or design.
pub fn under_readings(
    scenario: &CheckedScenario,
    comparison: &Comparison,
) -> Result<Vec<Fidelity>, ScenarioError> {
    let mut fidelities = vec![Fidelity::new(comparison, "literal")];
    for (reading, edit) in ALTERNATIVE_READINGS {
        let mut s = scenario.get().clone();
        edit(&mut s);
        fidelities.push(Fidelity::new(&Comparison::run(&s.check()?)?, reading));
    }
    Ok(fidelities)
}

/// One cell of the paper's tables.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PaperCell {
    /// Table 1 (bang-bang acceleration) or 2 (bang-bang jerk).
    pub profile: Profile,
    /// The row.
    pub figure: Figure,
    /// The column's strategy.
    pub strategy: Strategy,
    /// The column's load.
    pub loaded: bool,
    /// The paper's value.
    pub paper: PaperValue,
}

const fn cell(
    profile: Profile,
    figure: Figure,
    strategy: Strategy,
    loaded: bool,
    paper: PaperValue,
) -> PaperCell {
    PaperCell {
        profile,
        figure,
        strategy,
        loaded,
        paper,
    }
}

use Figure::{CycleTime, LoadOscillation};
use PaperValue::{No, Pct};
use Profile::{BangBangAcceleration as Acc, BangBangJerk as Jerk};
use Strategy::{CascadedPfc, CompositePfc, Industrial, Pfc};

/// The paper's cells (section 5, Tables 1 and 2), unloaded then loaded; the baseline's own cells
/// are 0 by definition.
pub const PAPER_CELLS: [PaperCell; 32] = [
    cell(Acc, CycleTime, Industrial, false, Pct(0.0)),
    cell(Acc, CycleTime, Industrial, true, Pct(0.0)),
    cell(Acc, CycleTime, Pfc, false, Pct(-34.0)),
    cell(Acc, CycleTime, Pfc, true, Pct(-35.0)),
    cell(Acc, CycleTime, CascadedPfc, false, Pct(-30.0)),
    cell(Acc, CycleTime, CascadedPfc, true, Pct(-36.0)),
    cell(Acc, CycleTime, CompositePfc, false, Pct(3.0)),
    cell(Acc, CycleTime, CompositePfc, true, Pct(35.0)),
    cell(Acc, LoadOscillation, Industrial, false, Pct(0.0)),
    cell(Acc, LoadOscillation, Industrial, true, Pct(0.0)),
    cell(Acc, LoadOscillation, Pfc, false, Pct(12.0)),
    cell(Acc, LoadOscillation, Pfc, true, Pct(0.0)),
    cell(Acc, LoadOscillation, CascadedPfc, false, Pct(-31.0)),
    cell(Acc, LoadOscillation, CascadedPfc, true, Pct(-10.0)),
    cell(Acc, LoadOscillation, CompositePfc, false, No),
    cell(Acc, LoadOscillation, CompositePfc, true, No),
    cell(Jerk, CycleTime, Industrial, false, Pct(2.0)),
    cell(Jerk, CycleTime, Industrial, true, Pct(4.0)),
    cell(Jerk, CycleTime, Pfc, false, Pct(-32.0)),
    cell(Jerk, CycleTime, Pfc, true, Pct(-31.0)),
    cell(Jerk, CycleTime, CascadedPfc, false, Pct(-26.0)),
    cell(Jerk, CycleTime, CascadedPfc, true, Pct(-26.0)),
    cell(Jerk, CycleTime, CompositePfc, false, Pct(8.0)),
    cell(Jerk, CycleTime, CompositePfc, true, Pct(38.0)),
    cell(Jerk, LoadOscillation, Industrial, false, Pct(-72.0)),
    cell(Jerk, LoadOscillation, Industrial, true, Pct(-75.0)),
    cell(Jerk, LoadOscillation, Pfc, false, Pct(-73.0)),
    cell(Jerk, LoadOscillation, Pfc, true, Pct(-70.0)),
    cell(Jerk, LoadOscillation, CascadedPfc, false, Pct(-91.0)),
    cell(Jerk, LoadOscillation, CascadedPfc, true, Pct(-83.0)),
    cell(Jerk, LoadOscillation, CompositePfc, false, No),
    cell(Jerk, LoadOscillation, CompositePfc, true, No),
];

/// What the workbench reads for a cell.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub enum Reading {
    /// A percentage against the baseline; `None` when the run does not settle or rings too
    /// briefly to read.
    Pct(Option<f64>),
    /// The ringing \[m] for a "NO" cell, and whether it is below [`NO_OSCILLATION_BELOW_M`].
    Ringing {
        /// The ringing \[m]; `None` when it cannot be read.
        ringing_m: Option<f64>,
        /// Whether it counts as no oscillation.
        below: bool,
    },
}

/// A cell, the paper's value beside the workbench's.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct FidelityCell {
    /// The paper's cell.
    pub cell: PaperCell,
    /// The workbench's reading.
    pub ours: Reading,
    /// Ours minus the paper's, in percentage points; `None` for a "NO" cell or a missing
    /// reading.
    pub difference_points: Option<f64>,
}

/// Every cell of the paper's tables against a [`Comparison`] run under one reading.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Fidelity {
    /// What the comparison was run with, e.g. "literal".
    pub reading: String,
    /// The cells, in [`PAPER_CELLS`]' order.
    pub cells: Vec<FidelityCell>,
}

impl Fidelity {
    /// The paper's cells against `comparison`, run under `reading`.
    #[must_use]
    fn new(comparison: &Comparison, reading: &str) -> Self {
        let cells = PAPER_CELLS
            .iter()
            .map(|&cell| {
                let case = comparison.case(cell.strategy, cell.profile, cell.loaded);
                let ours = match (cell.paper, cell.figure) {
                    (PaperValue::No, _) => {
                        let ringing_m = case.and_then(|c| c.metrics.load_ringing_m);
                        Reading::Ringing {
                            ringing_m,
                            below: ringing_m.is_some_and(|r| r < NO_OSCILLATION_BELOW_M),
                        }
                    }
                    (PaperValue::Pct(_), Figure::CycleTime) => {
                        Reading::Pct(case.and_then(|c| c.relative.cycle_time_pct))
                    }
                    (PaperValue::Pct(_), Figure::LoadOscillation) => {
                        Reading::Pct(case.and_then(|c| c.relative.load_ringing_pct))
                    }
                };
                let difference_points = match (cell.paper, ours) {
                    (PaperValue::Pct(paper), Reading::Pct(Some(ours))) => Some(ours - paper),
                    _ => None,
                };
                FidelityCell {
                    cell,
                    ours,
                    difference_points,
                }
            })
            .collect();
        Self {
            reading: reading.to_owned(),
            cells,
        }
    }

    /// The mean |difference| over the numeric cells of `figure` that have a reading, in points,
    /// with their count; the baseline's own cells (0 by definition) left out.
    #[must_use]
    fn mean_abs_difference(&self, figure: Figure) -> (Option<f64>, usize) {
        let differences: Vec<f64> = self
            .cells
            .iter()
            .filter(|c| {
                c.cell.figure == figure
                    && !(c.cell.strategy == Strategy::Industrial
                        && c.cell.profile == Profile::BangBangAcceleration)
            })
            .filter_map(|c| c.difference_points)
            .collect();
        let n = differences.len();
        let mean = (n > 0).then(|| differences.iter().map(|d| d.abs()).sum::<f64>() / n as f64);
        (mean, n)
    }

    /// One row per cell, with a header (percentages in %, the ringing in m).
    #[must_use]
    pub fn to_csv(&self) -> String {
        let opt = |v: Option<f64>| v.map_or_else(String::new, |v| format!("{v}"));
        let mut out = String::from(
            "reading,profile,figure,strategy,loaded,paper_pct,paper_no_oscillation,ours_pct,ours_ringing_m,ours_no_oscillation,difference_points\n",
        );
        for c in &self.cells {
            let (paper_pct, paper_no) = match c.cell.paper {
                PaperValue::Pct(v) => (Some(v), false),
                PaperValue::No => (None, true),
            };
            let (ours_pct, ringing, below) = match c.ours {
                Reading::Pct(v) => (v, None, None),
                Reading::Ringing { ringing_m, below } => (None, ringing_m, Some(below)),
            };
            let _ = writeln!(
                out,
                "{},{:?},{:?},{},{},{},{},{},{},{},{}",
                self.reading,
                c.cell.profile,
                c.cell.figure,
                c.cell.strategy.key(),
                c.cell.loaded,
                opt(paper_pct),
                paper_no,
                opt(ours_pct),
                opt(ringing),
                below.map_or_else(String::new, |b| b.to_string()),
                opt(c.difference_points),
            );
        }
        out
    }

    /// The cells as a Markdown table, with the mean differences below.
    #[must_use]
    pub fn to_markdown(&self) -> String {
        let pct = |v: f64| format!("{v:+.0} %");
        let mut out = format!(
            "### The paper's cells beside ours ({} reading)\n\n| table | figure | strategy | load | paper | ours | ours − paper |\n|---|---|---|---|---:|---:|---:|\n",
            self.reading
        );
        for c in &self.cells {
            let paper = c.cell.paper.text();
            let ours = match c.ours {
                Reading::Pct(Some(v)) => pct(v),
                Reading::Pct(None) => "n/a".to_owned(),
                Reading::Ringing { ringing_m, below } => match ringing_m {
                    Some(r) => format!(
                        "{:.4} mm ({} {:.2} mm)",
                        r * 1e3,
                        if below { "below" } else { "NOT below" },
                        NO_OSCILLATION_BELOW_M * 1e3
                    ),
                    None => "n/a".to_owned(),
                },
            };
            let difference = c
                .difference_points
                .map_or_else(|| "-".to_owned(), |d| format!("{d:+.0}"));
            let _ = writeln!(
                out,
                "{} {paper} | {ours} | {difference} |",
                c.cell.row_head()
            );
        }
        out.push('\n');
        for figure in [Figure::CycleTime, Figure::LoadOscillation] {
            let (mean, n) = self.mean_abs_difference(figure);
            let _ = writeln!(
                out,
                "Mean |ours − paper| over the {n} {} cells with a reading: {}.",
                figure.label(),
                mean.map_or_else(|| "n/a".to_owned(), |m| format!("{m:.0} points"))
            );
        }
        out
    }
}

/// For every numeric cell, the reading among `fidelities` (all over the same cells) that comes
/// closest to the paper, as a Markdown table: the paper's value, ours under that reading, the
/// reading and the difference in points; a "NO" cell shows whether every reading rings below
/// [`NO_OSCILLATION_BELOW_M`].
#[must_use]
pub fn best_reading_markdown(fidelities: &[Fidelity]) -> String {
    let mut out = String::from(
        "### Each cell under the reading that comes closest\n\n| table | figure | strategy | load | paper | ours | reading | ours − paper |\n|---|---|---|---|---:|---:|---|---:|\n",
    );
    let Some(first) = fidelities.first() else {
        return out;
    };
    for (i, c) in first.cells.iter().enumerate() {
        let head = c.cell.row_head();
        let row = match c.cell.paper {
            PaperValue::Pct(paper) => {
                let best = fidelities
                    .iter()
                    .filter_map(|f| {
                        let cell = f.cells.get(i)?;
                        Some((cell.difference_points?, f.reading.as_str()))
                    })
                    .min_by(|a, b| a.0.abs().total_cmp(&b.0.abs()));
                match best {
                    Some((d, reading)) => format!(
                        " {paper:+.0} % | {:+.0} % | {reading} | {d:+.0} |",
                        paper + d
                    ),
                    None => format!(" {paper:+.0} % | n/a | every reading | - |"),
                }
            }
            PaperValue::No => {
                let below = fidelities.iter().all(|f| {
                    f.cells
                        .get(i)
                        .is_some_and(|c| matches!(c.ours, Reading::Ringing { below: true, .. }))
                });
                format!(
                    " NO | {} {:.2} mm | every reading | - |",
                    if below { "below" } else { "not always below" },
                    NO_OSCILLATION_BELOW_M * 1e3
                )
            }
        };
        let _ = writeln!(out, "{head}{row}");
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::scenario::presets;

    #[test]
    fn the_paper_has_28_numeric_cells_and_4_no_cells_each_read_once() {
        let numeric = PAPER_CELLS
            .iter()
            .filter(|c| matches!(c.paper, PaperValue::Pct(_)))
            .count();
        assert_eq!(numeric, 28, "the paper's numeric cells");
        for (i, a) in PAPER_CELLS.iter().enumerate() {
            for b in &PAPER_CELLS[i + 1..] {
                assert!(
                    (a.profile, a.figure, a.strategy, a.loaded)
                        != (b.profile, b.figure, b.strategy, b.loaded),
                    "{a:?} listed twice"
                );
            }
        }
    }

    #[test]
    fn the_fidelity_table_reads_every_cell_of_the_comparison() {
        let checked = presets::default_scenario().check().expect("checks");
        let comparison = Comparison::run(&checked).expect("runs");
        let f = Fidelity::new(&comparison, "literal");
        let pfc_jerk = f
            .cells
            .iter()
            .find(|c| {
                c.cell.strategy == Strategy::Pfc
                    && c.cell.profile == Profile::BangBangJerk
                    && c.cell.figure == Figure::CycleTime
                    && !c.cell.loaded
            })
            .expect("cell");
        let ours = comparison
            .case(Strategy::Pfc, Profile::BangBangJerk, false)
            .and_then(|c| c.relative.cycle_time_pct)
            .expect("settles");
        assert_eq!(
            pfc_jerk.difference_points,
            Some(ours - -32.0),
            "ours − paper"
        );
        let (mean, n) = f.mean_abs_difference(Figure::CycleTime);
        assert!(n >= 10 && mean.is_some(), "{n} cycle-time cells read");
        assert!(
            f.to_markdown()
                .contains("| 2 | cycle time | PFC | unloaded | -32 % |")
        );
    }
}
