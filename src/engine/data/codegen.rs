//! The tuned strategies as C for the drive: each strategy's control law
//! ([`ControlLaw::c_module`](crate::engine::control::law::ControlLaw::c_module)), with the
//! scenario's planned move as its planner if asked, the scenario's caption at the top of both
//! files, written atomically into a folder.

use std::path::{Path, PathBuf};

use crate::engine::control::law::{CModule, CodegenOptions, Precision};
use crate::engine::control::strategy::Strategy;
use crate::engine::error::ScenarioError;
use crate::engine::scenario::CheckedScenario;
use crate::engine::scenario::caption::caption;
use crate::engine::scenario::write_atomically;

/// What a generated module holds besides its law.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CodeOptions {
    /// Its arithmetic.
    pub precision: Precision,
    /// With the planner of the scenario's move (`<name>_references`).
    pub planner: bool,
}

impl Default for CodeOptions {
    fn default() -> Self {
        Self {
            precision: Precision::Double,
            planner: true,
        }
    }
}

/// The C identifier of `strategy`'s module: `pfcwb_<strategy>`, `_f32` after it in single
/// precision (so that both can sit in one folder).
#[must_use]
pub fn module_name(strategy: Strategy, precision: Precision) -> String {
    match precision {
        Precision::Double => format!("pfcwb_{}", strategy.key()),
        Precision::Single => format!("pfcwb_{}_f32", strategy.key()),
    }
}

/// `strategy`'s control law on `checked` as a C module.
///
/// # Errors
/// A PFC tuning that cannot be designed, naming its field.
pub fn controller_module(
    checked: &CheckedScenario,
    strategy: Strategy,
    options: CodeOptions,
) -> Result<CModule, ScenarioError> {
    let controller = checked.controller(strategy)?;
    let trajectory = checked.trajectory();
    let name = module_name(strategy, options.precision);
    let comment = format!(
        "{}, from scenario \"{}\"\n{}",
        strategy.label(),
        checked.get().name,
        caption(checked.get(), &[strategy])
    );
    Ok(controller.law.c_module(
        &name,
        &comment,
        &CodegenOptions {
            precision: options.precision,
            planner: options.planner.then_some(&trajectory),
        },
    ))
}

/// Writes `module` as `<name>.h` and `<name>.c` into `dir` (created if needed), each atomically;
/// the paths written.
///
/// # Errors
/// The folder or a file cannot be written, naming it.
pub fn write_module(module: &CModule, dir: &Path) -> Result<Vec<PathBuf>, ScenarioError> {
    std::fs::create_dir_all(dir).map_err(|e| ScenarioError::Io {
        path: dir.display().to_string(),
        message: e.to_string(),
    })?;
    let mut files = Vec::new();
    for (extension, text) in [("h", &module.header), ("c", &module.source)] {
        let path = dir.join(format!("{}.{extension}", module.name));
        write_atomically(&path, text.as_bytes())?;
        files.push(path);
    }
    Ok(files)
}
