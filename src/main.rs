//! The `pfc-workbench` binary: the command line, or the workbench window without a command.
//!
//! It prints what a command returns and nothing else; a reader that goes away early (`| head`)
//! ends the output quietly, with the command's own exit code.

use std::io::{self, Write as _};
use std::process::ExitCode;

use clap::Parser as _;
use pfc_workbench::cli::{Cli, EXIT_BAD_INPUT, run};

/// mimalloc keeps the memory a run frees for the next one, where the system's allocator may give
/// it back to the kernel after every run (see `Cargo.toml`).
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() -> ExitCode {
    let cli = Cli::parse();
    let Some(command) = cli.command else {
        return open_window();
    };
    match run(&command) {
        Ok(outcome) => match print(&outcome.text) {
            Ok(()) => ExitCode::from(outcome.exit_code),
            // The reader closed the pipe: what it did not read is not an error of the command.
            Err(e) if e.kind() == io::ErrorKind::BrokenPipe => ExitCode::from(outcome.exit_code),
            Err(e) => fail(&format!("cannot write to standard output: {e}")),
        },
        Err(e) => fail(&e.to_string()),
    }
}

/// Writes `text` and one newline to standard output.
fn print(text: &str) -> io::Result<()> {
    let mut out = io::stdout().lock();
    writeln!(out, "{}", text.trim_end())?;
    out.flush()
}

/// Reports `message` as one `error:` line on standard error (if anyone still reads it) and
/// returns the exit code of bad input, 2.
fn fail(message: &str) -> ExitCode {
    let _ = writeln!(io::stderr(), "error: {message}");
    ExitCode::from(EXIT_BAD_INPUT)
}

#[cfg(feature = "gui")]
fn open_window() -> ExitCode {
    match pfc_workbench::gui::run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            let _ = writeln!(io::stderr(), "error: {e}");
            ExitCode::FAILURE
        }
    }
}

#[cfg(not(feature = "gui"))]
fn open_window() -> ExitCode {
    fail("this build has no GUI (built without the `gui` feature); see --help for the commands")
}
