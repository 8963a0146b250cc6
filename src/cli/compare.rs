//! `compare`: the paper's comparison (Tables 1 and 2) on a scenario, as Markdown, CSV or JSON.

use super::{CliError, CompareArgs, Outcome, TableFormat};
use crate::engine::studies::compare::Comparison;

/// Runs the comparison and prints it in the one format asked for.
pub(super) fn run(args: &CompareArgs) -> Result<Outcome, CliError> {
    let comparison = Comparison::run(&args.scenario.load()?)?;
    Ok(match args.format.choice() {
        TableFormat::Markdown => comparison.to_markdown(),
        TableFormat::Csv => comparison.to_csv(),
        TableFormat::Json => serde_json::to_string_pretty(&comparison).unwrap_or_default(),
    }
    .into())
}
