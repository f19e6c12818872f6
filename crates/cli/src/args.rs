//! Command-line arguments (the contract of CLI.md).

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand, ValueEnum};

use crate::commands;

/// Simulate nonlinear vehicle ride models and tell, with evidence, whether their vibration
/// is periodic, quasi-periodic or chaotic.
#[derive(Debug, Parser)]
#[command(name = "ridechaos", version, about)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// List every parameter with its unit, default and meaning.
    Params(ParamsArgs),
    /// Integrate and record the time series of every coordinate and velocity.
    Simulate(commands::simulate::SimulateArgs),
    /// Stroboscopic Poincare section, one sample per forcing period.
    Poincare(commands::poincare::PoincareArgs),
    /// Power spectrum of one coordinate.
    Spectrum(commands::spectrum::SpectrumArgs),
    /// Autocorrelation of one coordinate.
    Autocorr(commands::autocorr::AutocorrArgs),
    /// Maximal Lyapunov exponent (or the first K) with its running estimate.
    Lyapunov(commands::lyapunov::LyapunovArgs),
    /// The verdict on the motion, with its evidence.
    Classify(commands::classify::ClassifyArgs),
    /// Body heave, pitch and roll time series side by side.
    Modes(commands::modes::ModesArgs),
    /// Bifurcation diagram over any parameter.
    Bifurcation(commands::bifurcation::BifurcationArgs),
    /// Frequency response with jumps and hysteresis.
    FrequencyResponse(commands::frequency_response::FrequencyResponseArgs),
    /// Two-parameter map of verdicts.
    Map(commands::map::MapArgs),
    /// Join the folders of a sharded sweep.
    Merge(commands::merge::MergeArgs),
    /// The paper's studies: data, figures and a report per figure.
    Reproduce(commands::reproduce::ReproduceArgs),
}

#[derive(Debug, Args)]
pub struct ParamsArgs {
    /// Print the list as JSON.
    #[arg(long)]
    pub json: bool,
}

/// Integration method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Method {
    /// Fixed-step classical Runge-Kutta.
    Rk4,
    /// Adaptive Dormand-Prince 8(5,3).
    Dop853,
}

/// Options of every command that simulates.
#[derive(Debug, Clone, Args)]
pub struct SimArgs {
    /// TOML file with parameters (flat names as for --set), `seats`, and an [integration]
    /// table (method, steps_per_period, rtol, atol, transient, periods).
    #[arg(long, value_name = "FILE", value_parser = clap::value_parser!(PathBuf))]
    pub config: Option<PathBuf>,
    /// Override one parameter, e.g. --set phase_fr=66 (repeatable; after --config).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub set: Vec<String>,
    /// Passengers present: `b,a,c,d` (11 DOF), `b` (8 DOF), `none` (7 DOF)...
    #[arg(long, value_name = "LIST")]
    pub seats: Option<String>,
    /// Integrator [default: rk4].
    #[arg(long, value_enum)]
    pub integrator: Option<Method>,
    /// RK4 steps per forcing period [default: 200].
    #[arg(long, value_name = "N")]
    pub steps_per_period: Option<u32>,
    /// DOP853 relative tolerance [default: 1e-10].
    #[arg(long, value_name = "X")]
    pub rtol: Option<f64>,
    /// DOP853 absolute tolerance [default: 1e-12].
    #[arg(long, value_name = "X")]
    pub atol: Option<f64>,
    /// Forcing periods integrated and discarded [default: 300].
    #[arg(long, value_name = "N")]
    pub transient: Option<u64>,
    /// Forcing periods recorded [default: 200].
    #[arg(long, value_name = "N")]
    pub periods: Option<u64>,
    /// Output folder (created whole or not at all) [default: out/<command>]. An existing
    /// folder is replaced only when it is empty or an earlier ridechaos output (it holds a
    /// ridechaos manifest.json); see --force.
    #[arg(long, value_name = "DIR", value_parser = clap::value_parser!(PathBuf))]
    pub out: Option<PathBuf>,
    /// Replace --out even when it is a folder of other files: everything in it is deleted
    /// once the new output is complete.
    #[arg(long)]
    pub force: bool,
    /// Start even when the work estimated beforehand (integration steps, bytes written or
    /// held in memory) is past the limits that otherwise refuse it.
    #[arg(long)]
    pub yes: bool,
    /// Print a JSON summary on stdout (and nothing else there).
    #[arg(long)]
    pub json: bool,
    /// Worker threads [default: all cores]; results do not depend on it.
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,
}
