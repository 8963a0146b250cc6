//! What the workbench writes for others: the drive-terms table (`export`), the control law as C
//! (`codegen`), a built-in preset as RON (`preset`) and the headless report (`report`). The formats are the engine's; these
//! handlers only pick one.

use super::identify::flexible::identify_file;
use super::scenario::or_all;
use super::{
    CliError, CodegenArgs, ExportArgs, Outcome, PresetArgs, ReportArgs, stale_expectations,
};
use crate::engine::export::codegen::{CodeOptions, controller_code, write_code};
use crate::engine::export::drive_terms::DriveTable;
use crate::engine::identification::DriveSetup;
use crate::engine::scenario::presets;
use crate::engine::studies::scenario_to_write;
use crate::report;

/// Prints every strategy's tuning in drive terms, in the format asked for.
pub(super) fn export(args: &ExportArgs) -> Result<Outcome, CliError> {
    let table = DriveTable::new(&args.scenario.load()?)?;
    Ok(table.render(args.format).into())
}

/// Writes the strategy's control law (and the move's planner unless `--no-planner`) as
/// `pfcwb_<strategy>.h` and `.c` into the folder (and with `--benchmark` its timing program), the scenario's caption at their top, and lists
/// the files.
pub(super) fn codegen(args: &CodegenArgs) -> Result<Outcome, CliError> {
    let checked = args.scenario.load()?;
    let strategy = args.strategy.unwrap_or(checked.get().strategy);
    let options = CodeOptions {
        precision: args.precision,
        planner: !args.no_planner,
        benchmark: args.benchmark,
    };
    let code = controller_code(&checked, strategy, options)?;
    let files: Vec<String> = write_code(&code, &args.out)?
        .iter()
        .map(|p| p.display().to_string())
        .collect();
    Ok(format!("wrote {}", files.join(", ")).into())
}

/// Prints a built-in preset as RON.
pub(super) fn preset(args: &PresetArgs) -> Result<Outcome, CliError> {
    Ok(presets::builtin(&args.name)?.get().to_ron().into())
}

/// Writes the report's figures, tables and scenario into a folder and lists the files.
pub(super) fn report(args: &ReportArgs) -> Result<Outcome, CliError> {
    let loaded = args.scenario.load()?;
    // The report's scenario.ron is what was simulated: named for the overrides, with its
    // expected metrics settled, so that `check` passes on it.
    let change = (!args.scenario.overrides.is_empty())
        .then(|| format!("set {}", args.scenario.overrides.join(", ")));
    let checked = scenario_to_write(
        loaded.get(),
        change.as_deref(),
        stale_expectations(args.drop_expected),
    )?
    .check()?;
    let identified = args
        .identify
        .as_deref()
        .map(|record| identify_file(record, &args.record, &DriveSetup::of(&checked.get().plant)))
        .transpose()?;
    let files = report::write(
        &checked,
        &or_all(&args.strategies),
        identified.as_ref(),
        args.map,
        &args.out,
    )?;
    let names: Vec<String> = files.iter().map(|f| f.display().to_string()).collect();
    Ok(format!("wrote {}", names.join(", ")).into())
}
