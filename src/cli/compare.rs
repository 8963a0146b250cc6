//! `compare`: the paper's comparison (Tables 1 and 2) on a scenario, as Markdown, CSV or JSON;
//! with `--paper`, the paper's cells beside ours.

use super::{CliError, CompareArgs, Outcome, TableFormat};
use crate::engine::control::strategy::SpeedLoopReading;
use crate::engine::scenario::CheckedScenario;
use crate::engine::studies::compare::Comparison;
use crate::engine::studies::fidelity::Fidelity;

/// Runs the comparison and prints it in the one format asked for.
pub(super) fn run(args: &CompareArgs) -> Result<Outcome, CliError> {
    let checked = args.scenario.load()?;
    let comparison = Comparison::run(&checked)?;
    if args.paper {
        let fidelities = [
            Fidelity::new(&comparison, "literal"),
            Fidelity::new(
                &Comparison::run(&following_speed_loops(&checked)?)?,
                "speed loops following their reference",
            ),
        ];
        return Ok(match args.format.choice() {
            TableFormat::Json => serde_json::to_string_pretty(&fidelities).unwrap_or_default(),
            TableFormat::Csv => {
                let mut csv = fidelities[0].to_csv();
                csv.extend(
                    fidelities[1]
                        .to_csv()
                        .lines()
                        .skip(1)
                        .map(|l| format!("{l}\n")),
                );
                csv
            }
            TableFormat::Markdown => fidelities
                .iter()
                .map(Fidelity::to_markdown)
                .collect::<Vec<_>>()
                .join("\n"),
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

/// The scenario with the speed PFCs of cascaded and composite PFC following their reference
/// trajectories (the reading that makes eq. 15's assumption hold).
fn following_speed_loops(checked: &CheckedScenario) -> Result<CheckedScenario, CliError> {
    let mut s = checked.get().clone();
    s.tuning.cascaded.speed_loop = SpeedLoopReading::FollowsReference;
    s.tuning.composite.speed_loop = SpeedLoopReading::FollowsReference;
    Ok(s.check()?)
}
