//! What the workbench writes for others: the drive-terms table (`export`), the control law as C
//! (`codegen`), a built-in preset as RON (`preset`) and the headless report (`report`). The formats are the engine's; these
//! handlers only pick one.

use super::identify::flexible::identify_file;
use super::scenario::or_all;
use super::{CliError, CodegenArgs, ExportArgs, Outcome, PresetArgs, ReportArgs};
use crate::engine::data::export::DriveTable;
use crate::engine::data::flexible::Setup;
use crate::engine::error::ScenarioError;
use crate::engine::scenario::caption::caption;
use crate::engine::scenario::{presets, write_atomically};
use crate::report;

/// Prints every strategy's tuning in drive terms, in the format asked for.
pub(super) fn export(args: &ExportArgs) -> Result<Outcome, CliError> {
    let table = DriveTable::new(&args.scenario.load()?)?;
    Ok(table.render(args.format).into())
}

/// Writes the strategy's control law as `pfcwb_<strategy>.h` and `.c` into the folder, the
/// scenario's caption at their top, and lists the files.
pub(super) fn codegen(args: &CodegenArgs) -> Result<Outcome, CliError> {
    let checked = args.scenario.load()?;
    let strategy = args.strategy.unwrap_or(checked.get().strategy);
    let controller = checked.controller(strategy)?;
    let name = format!("pfcwb_{}", strategy.key());
    let comment = format!(
        "{}, from scenario \"{}\"\n{}",
        strategy.label(),
        checked.get().name,
        caption(checked.get(), &[strategy])
    );
    let module = controller.law.c_module(&name, &comment);
    std::fs::create_dir_all(&args.out).map_err(|e| ScenarioError::Io {
        path: args.out.display().to_string(),
        message: e.to_string(),
    })?;
    let mut files = Vec::new();
    for (extension, text) in [("h", &module.header), ("c", &module.source)] {
        let path = args.out.join(format!("{name}.{extension}"));
        write_atomically(&path, text.as_bytes())?;
        files.push(path.display().to_string());
    }
    Ok(format!("wrote {}", files.join(", ")).into())
}

/// Prints a built-in preset as RON.
pub(super) fn preset(args: &PresetArgs) -> Result<Outcome, CliError> {
    Ok(presets::builtin(&args.name)?.get().to_ron().into())
}

/// Writes the report's figures, tables and scenario into a folder and lists the files.
pub(super) fn report(args: &ReportArgs) -> Result<Outcome, CliError> {
    let checked = args.scenario.load()?;
    let identified = args
        .identify
        .as_deref()
        .map(|record| identify_file(record, &Setup::of(&checked.get().plant)))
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
