//! The `pfc-workbench` binary: the command line, or the workbench window without a command.

use std::process::ExitCode;

use clap::Parser as _;
use pfc_workbench::cli::{Cli, run};

fn main() -> ExitCode {
    let cli = Cli::parse();
    let Some(command) = cli.command else {
        return open_window();
    };
    match run(&command) {
        Ok(outcome) => {
            println!("{}", outcome.text.trim_end());
            ExitCode::from(outcome.exit_code)
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}

#[cfg(feature = "gui")]
fn open_window() -> ExitCode {
    match pfc_workbench::gui::run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

#[cfg(not(feature = "gui"))]
fn open_window() -> ExitCode {
    eprintln!(
        "error: this build has no GUI (built without the `gui` feature); see --help for the commands"
    );
    ExitCode::from(2)
}
