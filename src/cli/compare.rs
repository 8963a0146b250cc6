//! `compare`: the paper's comparison (Tables 1 and 2) on a scenario, as Markdown, CSV or JSON;
//! with `--paper`, the paper's cells beside ours.

use super::{CliError, CompareArgs, Outcome, TableFormat};
use crate::engine::studies::compare::Comparison;
use crate::engine::studies::fidelity::Fidelity;

/// Runs the comparison and prints it in the one format asked for.
pub(super) fn run(args: &CompareArgs) -> Result<Outcome, CliError> {
    let comparison = Comparison::run(&args.scenario.load()?)?;
    if args.paper {
        let fidelity = Fidelity::new(&comparison, "literal");
        return Ok(match args.format.choice() {
            TableFormat::Json => serde_json::to_string_pretty(&fidelity).unwrap_or_default(),
            TableFormat::Csv => fidelity.to_csv(),
            TableFormat::Markdown => fidelity.to_markdown(),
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
