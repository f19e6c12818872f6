//! One module per subcommand.

pub mod autocorr;
pub mod bifurcation;
pub mod classify;
pub mod frequency_response;
pub mod lyapunov;
pub mod map;
pub mod merge;
pub mod modes;
mod params;
pub mod poincare;
pub mod reproduce;
pub mod simulate;
pub mod spectrum;

use anyhow::Result;

use crate::args::{Cli, Command};

/// Run the chosen subcommand.
pub fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Params(args) => params::run(&args),
        Command::Simulate(args) => simulate::run(&args),
        Command::Poincare(args) => poincare::run(&args),
        Command::Spectrum(args) => spectrum::run(&args),
        Command::Autocorr(args) => autocorr::run(&args),
        Command::Lyapunov(args) => lyapunov::run(&args),
        Command::Classify(args) => classify::run(&args),
        Command::Modes(args) => modes::run(&args),
        Command::Bifurcation(args) => bifurcation::run(&args),
        Command::FrequencyResponse(args) => frequency_response::run(&args),
        Command::Map(args) => map::run(&args),
        Command::Merge(args) => merge::run(&args),
        Command::Reproduce(args) => reproduce::run(&args),
    }
}

pub use ridechaos::output::print_json;
