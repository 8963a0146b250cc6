//! `compare`: the paper's comparison (Tables 1 and 2) on a scenario, as Markdown, CSV or JSON;
//! with `--paper`, the paper's cells beside ours.

use super::{CliError, CompareArgs, Outcome, TableFormat};
use crate::engine::studies::{Comparison, Fidelity, best_reading_markdown, under_readings};

/// Runs the comparison and prints it in the one format asked for.
pub(super) fn run(args: &CompareArgs) -> Result<Outcome, CliError> {
    let checked = args.scenario.load_for_study()?;
    let comparison = Comparison::run(&checked)?;
    if args.paper {
        let fidelities = under_readings(&checked, &comparison)?;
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
