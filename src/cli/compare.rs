//! `compare`: the paper's comparison (Tables 1 and 2) on a scenario, as Markdown, CSV or JSON;
//! with `--paper`, the paper's cells beside ours.

use super::{CliError, CompareArgs, Outcome, TableFormat};
use crate::engine::control::pfc::ModelAlignment;
use crate::engine::control::strategy::SpeedLoopReading;
use crate::engine::scenario::Scenario;
use crate::engine::studies::compare::Comparison;
use crate::engine::studies::fidelity::{Fidelity, best_reading_markdown};

/// Runs the comparison and prints it in the one format asked for.
pub(super) fn run(args: &CompareArgs) -> Result<Outcome, CliError> {
    let checked = args.scenario.load()?;
    let comparison = Comparison::run(&checked)?;
    if args.paper {
        let mut fidelities = vec![Fidelity::new(&comparison, "literal")];
        for (reading, edit) in alternative_readings() {
            let mut s = checked.get().clone();
            edit(&mut s);
            fidelities.push(Fidelity::new(&Comparison::run(&s.check()?)?, reading));
        }
        return Ok(match args.format.choice() {
            TableFormat::Json => serde_json::to_string_pretty(&fidelities).unwrap_or_default(),
            TableFormat::Csv => {
                let mut csv = String::new();
                for (i, f) in fidelities.iter().enumerate() {
                    let rows = f.to_csv();
                    let skip = usize::from(i > 0);
                    csv.extend(rows.lines().skip(skip).map(|l| format!("{l}\n")));
                }
                csv
            }
            TableFormat::Markdown => {
                let mut text: Vec<String> = fidelities.iter().map(Fidelity::to_markdown).collect();
                text.push(best_reading_markdown(&fidelities));
                text.join("\n")
            }
        }
        .into());
    }
    Ok(match args.format.choice() {
        TableFormat::Markdown => comparison.to_markdown(),
        TableFormat::Csv => comparison.to_csv(),
        TableFormat::Json => serde_json::to_string_pretty(&comparison).unwrap_or_default(),
    }
    .into())
}

/// An edit of a scenario.
type Edit = fn(&mut Scenario);

/// The readings of the paper that make its stated assumptions hold, each as an edit of the
/// scenario: the speed loops of cascaded and composite PFC following their reference
/// trajectories (eq. 15's assumption), and global PFC's integrating model re-aligned on the
/// measured speed.
fn alternative_readings() -> [(&'static str, Edit); 2] {
    [
        ("speed loops following their reference", |s| {
            s.tuning.cascaded.speed_loop = SpeedLoopReading::FollowsReference;
            s.tuning.composite.speed_loop = SpeedLoopReading::FollowsReference;
        }),
        ("global PFC's model re-aligned on the measured speed", |s| {
            s.tuning.pfc.model = ModelAlignment::VelocityRealigned;
        }),
    ]
}
