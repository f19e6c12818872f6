//! `ridechaos`: simulate nonlinear vehicle ride models and classify their vibration.
//!
//! Arguments become a validated setup, the setup a library call, the result files and an
//! exit code: 0 success, 2 bad input (the message names what to fix), 1 anything else.

mod args;
mod commands;
mod progress;

use std::process::ExitCode;

use clap::Parser;

pub use ridechaos::bad_input;

fn main() -> ExitCode {
    let cli = args::Cli::parse();
    match commands::run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("error: {err:#}");
            if ridechaos::is_bad_input(&err) {
                ExitCode::from(2)
            } else {
                ExitCode::from(1)
            }
        }
    }
}
