//! `check`: re-simulate scenario files that carry expected metrics, or bless them.

use std::path::{Path, PathBuf};

use super::{CheckArgs, CliError, Outcome};
use crate::engine::error::ScenarioError;
use crate::engine::scenario::Scenario;
use crate::engine::studies::{bless_expected, verify_expected};

/// Checks (or blesses) each file; the exit code is 1 when a metric moved.
pub(super) fn run(args: &CheckArgs) -> Result<Outcome, CliError> {
    let mut lines = Vec::new();
    let mut failed = false;
    for file in scenario_files(&args.path)? {
        let scenario = Scenario::load(&file)?;
        if args.bless {
            let mut blessed = scenario.get().clone();
            blessed.expected = bless_expected(&scenario)?;
            blessed.save(&file)?;
            lines.push(format!(
                "{}: blessed {} metrics",
                file.display(),
                blessed.expected.len()
            ));
            continue;
        }
        let deviations = verify_expected(&scenario)?;
        let count = scenario.get().expected.len();
        if count == 0 {
            lines.push(format!("{}: no expected metrics", file.display()));
        } else if deviations.is_empty() {
            lines.push(format!("{}: ok ({count} metrics)", file.display()));
        } else {
            failed = true;
            lines.push(format!(
                "{}: FAILED ({} of {count} metrics moved)",
                file.display(),
                deviations.len()
            ));
            lines.extend(deviations.iter().map(|d| format!("  {d}")));
        }
    }
    Ok(Outcome::met(lines.join("\n"), !failed))
}

/// The `.ron` files a `check` path names, sorted.
fn scenario_files(path: &Path) -> Result<Vec<PathBuf>, ScenarioError> {
    if !path.is_dir() {
        return Ok(vec![path.to_path_buf()]);
    }
    let io = |e: std::io::Error| ScenarioError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    };
    let mut files: Vec<PathBuf> = std::fs::read_dir(path)
        .map_err(io)?
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "ron"))
        .collect();
    files.sort();
    Ok(files)
}
