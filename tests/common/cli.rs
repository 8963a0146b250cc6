//! The command line under test, shared by the `cli_*` test files (included by path): the
//! workbench's binary run with arguments as a user would run it, and its output as text.

use std::process::{Command, Output};

/// Runs the workbench with `args` and waits for it to end.
pub(crate) fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pfc-workbench"))
        .args(args)
        .output()
        .expect("binary runs")
}

/// What `o` wrote on standard output.
pub(crate) fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// What `o` wrote on standard error.
pub(crate) fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}
