//! `ridechaos`: simulate nonlinear vehicle ride models and classify their vibration.
//!
//! Arguments become a validated setup, the setup a library call, the result files and an
//! exit code: 0 success, 2 bad input (the message names what to fix), 1 anything else.

mod args;
mod commands;
mod limits;
mod output;
mod progress;
mod reproduce;
mod setup;
mod sweeping;
mod system;

use std::process::ExitCode;

use clap::Parser;

/// Input the user must fix: exit code 2.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct BadInput(pub String);

/// Shorthand for a bad-input error.
pub fn bad_input(message: impl Into<String>) -> anyhow::Error {
    BadInput(message.into()).into()
}

/// The command line as given, for manifests: arguments that are not valid UTF-8 (paths on
/// Unix may be any bytes) are recorded lossily, with U+FFFD for the invalid bytes.
pub fn command_line() -> Vec<String> {
    std::env::args_os()
        .map(|a| a.to_string_lossy().into_owned())
        .collect()
}

fn main() -> ExitCode {
    let cli = args::Cli::parse();
    match commands::run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("error: {err:#}");
            if err.chain().any(|e| e.downcast_ref::<BadInput>().is_some()) {
                ExitCode::from(2)
            } else {
                ExitCode::from(1)
            }
        }
    }
}
