//! The tuned strategies as C for the drive: each strategy's control law
//! ([`ControlLaw::c_module`](crate::engine::control::law::ControlLaw::c_module)), with the
//! scenario's planned move as its planner if asked, the scenario's caption at the top of both
//! files, written atomically into a folder.

use std::path::{Path, PathBuf};

use crate::engine::control::law::{CModule, CodegenOptions, Precision};
use crate::engine::control::strategy::Strategy;
use crate::engine::error::ScenarioError;
use crate::engine::linear::LinearController;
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
    /// With `<name>_bench.c`, a program that times `step` on the machine it is built for.
    pub benchmark: bool,
}

impl Default for CodeOptions {
    fn default() -> Self {
        Self {
            precision: Precision::Double,
            planner: true,
            benchmark: false,
        }
    }
}

/// The C identifier of `strategy`'s module: its descriptor's `codegen_name`, `_f32` after it in
/// single precision (so that both can sit in one folder).
#[must_use]
pub fn module_name(strategy: Strategy, precision: Precision) -> String {
    let name = strategy.descriptor().codegen_name;
    match precision {
        Precision::Double => name.to_owned(),
        Precision::Single => format!("{name}_f32"),
    }
}

/// The list of the modules written in `precision`: `controller.md`, `controller_f32.md` in single
/// precision (so that an export of each into one folder lists both).
#[must_use]
pub fn listing_name(precision: Precision) -> &'static str {
    match precision {
        Precision::Double => "controller.md",
        Precision::Single => "controller_f32.md",
    }
}

/// A strategy's generated code: its module and, if asked for, its benchmark program.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ControllerCode {
    /// The strategy.
    pub strategy: Strategy,
    /// What the module holds besides the law.
    pub options: CodeOptions,
    /// The module.
    pub module: CModule,
    /// `<name>_bench.c`.
    pub benchmark: Option<String>,
    /// The law's states.
    pub states: usize,
    /// The law's reference signals `w[k]`, named (e.g. `c(n+17)`).
    pub references: Vec<String>,
    /// The states the module runs that no output reads or no input drives (each listed in its
    /// header's comment as `x[i]`, or by name for a filter's): their eigenvalues are not poles of
    /// the loop ([`LinearController::minimal_realisation`]).
    pub left_out: Vec<String>,
}

/// The states of `strategy`'s law that have no effect on its input-output map, each as the
/// module names it (`x[i] (its name)` for the law's own `own_states`, the name alone for a
/// filter's) with why: e.g. `x[0] (PFC model state 0) is not read by any output: its eigenvalue 1
/// is not a pole of the loop`.
///
/// # Errors
/// A PFC tuning that cannot be designed; eigenvalues that do not converge.
fn left_out_states(
    checked: &CheckedScenario,
    strategy: Strategy,
    own_states: usize,
) -> Result<Vec<String>, ScenarioError> {
    let minimal = LinearController::new(checked, strategy)?.minimal_realisation()?;
    Ok(minimal
        .hidden
        .iter()
        .map(|h| {
            let which = match h.index {
                Some(i) if i < own_states => format!("x[{i}] ({})", h.state),
                _ => h.state.clone(),
            };
            format!("{which} is {}", h.note)
        })
        .collect())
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
    controller_code(checked, strategy, options).map(|code| code.module)
}

/// `strategy`'s control law on `checked` as a C module, with its benchmark if `options` asks.
///
/// # Errors
/// A PFC tuning that cannot be designed, naming its field.
pub fn controller_code(
    checked: &CheckedScenario,
    strategy: Strategy,
    options: CodeOptions,
) -> Result<ControllerCode, ScenarioError> {
    let controller = checked.controller(strategy)?;
    let trajectory = checked.trajectory();
    let name = module_name(strategy, options.precision);
    let own_states = controller
        .law
        .rest_state(trajectory.start_m())
        .states()
        .len();
    let left_out = left_out_states(checked, strategy, own_states)?;
    let mut comment = format!(
        "{}, from scenario \"{}\"\n{}",
        strategy.label(),
        checked.get().name,
        caption(checked.get(), &[strategy])
    );
    for state in &left_out {
        comment.push('\n');
        comment.push_str(&wrapped(&format!(
            "State {state}. The module runs it as the workbench simulates it; `pfc-workbench \
             stability --json` gives the loop's minimal controller without it."
        )));
    }
    let codegen = CodegenOptions {
        precision: options.precision,
        planner: options.planner.then_some(&trajectory),
    };
    let samples = checked.samples(&trajectory);
    Ok(ControllerCode {
        strategy,
        options,
        states: controller.law.order(),
        references: controller
            .law
            .references
            .iter()
            .map(|r| r.label())
            .collect(),
        left_out,
        module: controller.law.c_module(&name, &comment, &codegen),
        benchmark: options
            .benchmark
            .then(|| controller.law.c_benchmark(&name, samples, &codegen)),
    })
}

/// `text` broken into lines of at most 90 characters at spaces.
fn wrapped(text: &str) -> String {
    let mut lines: Vec<String> = vec![String::new()];
    for word in text.split(' ') {
        let Some(line) = lines.last_mut() else {
            break;
        };
        if line.is_empty() {
            line.push_str(word);
        } else if line.chars().count() + 1 + word.chars().count() <= 90 {
            line.push(' ');
            line.push_str(word);
        } else {
            lines.push(word.to_owned());
        }
    }
    lines.join("\n")
}

/// Writes `code` as `<name>.h`, `<name>.c` and its benchmark `<name>_bench.c` into `dir`
/// (created if needed), each atomically; the paths written.
///
/// # Errors
/// The folder or a file cannot be written, naming it.
pub fn write_code(code: &ControllerCode, dir: &Path) -> Result<Vec<PathBuf>, ScenarioError> {
    let mut files = write_module(&code.module, dir)?;
    if let Some(benchmark) = &code.benchmark {
        let path = dir.join(format!("{}_bench.c", code.module.name));
        write_atomically(&path, benchmark.as_bytes())?;
        files.push(path);
    }
    Ok(files)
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

/// The code of every one of `strategies` on `checked`, written into `dir` with
/// [`listing_name`] (`controller.md` in double precision), the list of what was generated (files, states, reference signals, how to
/// build the benchmark); the paths written, the list last.
///
/// # Errors
/// A PFC tuning that cannot be designed, naming its field; a file that cannot be written.
pub fn write_controllers(
    checked: &CheckedScenario,
    strategies: &[Strategy],
    options: CodeOptions,
    dir: &Path,
) -> Result<Vec<PathBuf>, ScenarioError> {
    let codes: Vec<ControllerCode> = strategies
        .iter()
        .map(|&s| controller_code(checked, s, options))
        .collect::<Result<_, _>>()?;
    let mut files = Vec::new();
    let mut written = Vec::new();
    for code in &codes {
        let paths = write_code(code, dir)?;
        written.push(paths.clone());
        files.extend(paths);
    }
    let path = dir.join(listing_name(options.precision));
    write_atomically(&path, listing(checked, &codes, &written).as_bytes())?;
    files.push(path);
    Ok(files)
}

/// The list of what was generated for which strategy, in Markdown.
fn listing(checked: &CheckedScenario, codes: &[ControllerCode], files: &[Vec<PathBuf>]) -> String {
    let s = checked.get();
    let mut md = format!(
        "# Controller code\n\nGenerated by PFC Workbench from scenario \"{}\" (Te = {} s, \
         current clipped to ±{} A). Each module is C99 with no allocation; call `<name>_init` \
         once at rest, then `<name>_step(&state, y, w)` every Te with the measured motor \
         position `y` [m] and the reference signals `w[]`",
        s.name, s.simulation.sample_time_s, s.plant.current_limit_a
    );
    md.push_str(if codes.iter().any(|c| c.options.planner) {
        ", which `<name>_references(n, w)` fills for sample `n` of the planned move.\n\n"
    } else {
        ".\n\n"
    });
    md.push_str(
        "| strategy | module | arithmetic | states | reference signals `w[k]` | states with no \
         effect on the loop | files |\n",
    );
    md.push_str("|---|---|---|---|---|---|---|\n");
    for (code, paths) in codes.iter().zip(files) {
        let names: Vec<String> = paths
            .iter()
            .filter_map(|p| p.file_name())
            .map(|n| format!("`{}`", n.to_string_lossy()))
            .collect();
        md.push_str(&format!(
            "| {} | `{}` | {} | {} | {} | {} | {} |\n",
            code.strategy.label(),
            code.module.name,
            code.options.precision.c_type(),
            code.states,
            code.references.join(", "),
            if code.left_out.is_empty() {
                "none".to_owned()
            } else {
                code.left_out.join("; ")
            },
            names.join(", ")
        ));
    }
    if codes.iter().any(|c| c.benchmark.is_some()) {
        md.push_str(
            "\nEach `<name>_bench.c` times `step` on the machine it is built for: \
             `cc -std=c99 -O2 -o bench <name>_bench.c <name>.c && ./bench`.\n",
        );
    }
    md
}
