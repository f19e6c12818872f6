//! Command-line arguments (the contract of CLI.md).

use std::path::PathBuf;

use anyhow::Result;
use clap::{ArgMatches, Args, FromArgMatches, Parser, Subcommand};
use ridechaos::output::{Figure, FigureFormat, Output};
pub use ridechaos::setup::Method;
use ridechaos::setup::{Setup, SimOptions};
use ridechaos::sweep::SweepOptions;
use ridechaos::system::SystemName;
use ridechaos_core::sweep::{Direction, Shard, SweepMode};

use crate::commands;

/// Simulate nonlinear vehicle ride models and tell, with evidence, whether their vibration
/// is periodic, quasi-periodic or chaotic.
#[derive(Debug, Parser)]
#[command(
    name = "ridechaos",
    version,
    after_help = "Run `ridechaos <COMMAND> --help` for the options of a command. The model is \
                  described in docs/model.md, the analyses in docs/analyses.md.\n\n\
                  Environment: RIDECHAOS_ISA=auto|avx512|avx2|baseline chooses the widest \
                  vector instructions used (default auto: AVX-512 on AMD processors that have \
                  it, else AVX2); every choice gives the same bytes, only the speed differs."
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// List every parameter with its unit, default and meaning.
    Params(Deferred<ParamsArgs>),
    /// Integrate and record the time series of every coordinate and velocity.
    Simulate(Deferred<commands::simulate::SimulateArgs>),
    /// Stroboscopic Poincare section, one sample per forcing period.
    Poincare(Deferred<commands::poincare::PoincareArgs>),
    /// Power spectrum of one coordinate.
    Spectrum(Deferred<commands::spectrum::SpectrumArgs>),
    /// Autocorrelation of one coordinate.
    Autocorr(Deferred<commands::autocorr::AutocorrArgs>),
    /// Maximal Lyapunov exponent (or the first K) with its running estimate.
    Lyapunov(Deferred<commands::lyapunov::LyapunovArgs>),
    /// The verdict on the motion, with its evidence.
    Classify(Deferred<commands::classify::ClassifyArgs>),
    /// Body heave, pitch and roll time series side by side.
    Modes(Deferred<commands::modes::ModesArgs>),
    /// A periodic orbit by Newton shooting, with its Floquet multipliers.
    Orbit(Deferred<commands::orbit::OrbitArgs>),
    /// Continuation of periodic orbits in a parameter, with their bifurcations.
    Continuation(Deferred<commands::continuation::ContinuationArgs>),
    /// Bifurcation diagram over any parameter.
    Bifurcation(Deferred<commands::bifurcation::BifurcationArgs>),
    /// Frequency response with jumps and hysteresis.
    FrequencyResponse(Deferred<commands::frequency_response::FrequencyResponseArgs>),
    /// Two-parameter map of verdicts.
    Map(Deferred<commands::map::MapArgs>),
    /// Join the folders of a sharded sweep.
    Merge(Deferred<commands::merge::MergeArgs>),
    /// The paper's studies: data, figures and a report per figure.
    Reproduce(Deferred<commands::reproduce::ReproduceArgs>),
    /// Ride comfort (ISO 2631-1) per seat, road holding and suspension travel per corner.
    Ride(Deferred<commands::ride::RideArgs>),
    /// Print a shell completion script: `ridechaos completions bash > ~/.local/share/bash-completion/completions/ridechaos`.
    Completions(Deferred<CompletionsArgs>),
}

/// The arguments `T` of a subcommand, added to it only when that subcommand is parsed or its
/// help printed ([`clap::Command::defer`]), so that one command does not build every other
/// command's arguments first: that took most of the start-up's fresh memory (page faults).
/// The subcommand's own description (the variant's doc comment) is kept.
#[derive(Debug)]
pub struct Deferred<T>(pub T);

impl<T> std::ops::Deref for Deferred<T> {
    type Target = T;
    fn deref(&self) -> &T {
        &self.0
    }
}

impl<T: Args> Args for Deferred<T> {
    fn augment_args(cmd: clap::Command) -> clap::Command {
        cmd.defer(add_args::<T>)
    }
    fn augment_args_for_update(cmd: clap::Command) -> clap::Command {
        cmd.defer(add_args_for_update::<T>)
    }
    fn group_id() -> Option<clap::Id> {
        T::group_id()
    }
}

/// Every method forwards to `T`'s, the `_mut` ones too: their defaults would clone the
/// values that `T`'s derived versions move out of the matches.
impl<T: FromArgMatches> FromArgMatches for Deferred<T> {
    fn from_arg_matches(matches: &ArgMatches) -> Result<Self, clap::Error> {
        T::from_arg_matches(matches).map(Deferred)
    }
    fn from_arg_matches_mut(matches: &mut ArgMatches) -> Result<Self, clap::Error> {
        T::from_arg_matches_mut(matches).map(Deferred)
    }
    fn update_from_arg_matches(&mut self, matches: &ArgMatches) -> Result<(), clap::Error> {
        self.0.update_from_arg_matches(matches)
    }
    fn update_from_arg_matches_mut(&mut self, matches: &mut ArgMatches) -> Result<(), clap::Error> {
        self.0.update_from_arg_matches_mut(matches)
    }
}

/// `T`'s arguments added to `cmd`, whose description (set after the deferral) stays.
fn add_args<T: Args>(cmd: clap::Command) -> clap::Command {
    keep_description(cmd, T::augment_args)
}

/// As [`add_args`], for updates.
fn add_args_for_update<T: Args>(cmd: clap::Command) -> clap::Command {
    keep_description(cmd, T::augment_args_for_update)
}

/// `add(cmd)` with the description `cmd` had.
fn keep_description(cmd: clap::Command, add: fn(clap::Command) -> clap::Command) -> clap::Command {
    use clap::builder::Resettable;
    let kept = |text: Option<&clap::builder::StyledStr>| {
        text.cloned().map_or(Resettable::Reset, Resettable::Value)
    };
    let (about, long_about) = (kept(cmd.get_about()), kept(cmd.get_long_about()));
    add(cmd).about(about).long_about(long_about)
}

#[derive(Debug, Args)]
pub struct CompletionsArgs {
    /// The shell: bash, zsh, fish, elvish or powershell.
    #[arg(value_enum, value_name = "SHELL")]
    pub shell: clap_complete::Shell,
}

#[derive(Debug, Args)]
pub struct ParamsArgs {
    /// Print the list as JSON.
    #[arg(long)]
    pub json: bool,
}

/// Options of every command that simulates.
#[derive(Debug, Clone, Args)]
pub struct SimArgs {
    /// TOML file with parameters (flat names as for --set), `seats`, `tyre_contact`, an
    /// [integration] table (method, steps_per_period, rtol, atol, transient, periods) and a
    /// [road] table (profile = spec or list of specs as for --road, csv, speed, seed,
    /// coherence, duration).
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
    /// Forcing periods recorded [default: 200; 1000 for classify and lyapunov of the
    /// vehicle, unless --config's [integration] table sets periods].
    #[arg(long, value_name = "N")]
    pub periods: Option<u64>,
    /// Output folder (created whole or not at all) [default: out/<command>; classify writes
    /// nothing without --out]. An existing folder is replaced only when it is empty or an
    /// earlier ridechaos output (it holds a ridechaos manifest.json); see --force.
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
    #[command(flatten)]
    pub road: ridechaos::road::RoadOptions,
}

impl SimArgs {
    /// The options as the library takes them.
    pub fn options(&self) -> SimOptions {
        SimOptions {
            config: self.config.clone(),
            set: self.set.clone(),
            seats: self.seats.clone(),
            integrator: self.integrator,
            steps_per_period: self.steps_per_period,
            rtol: self.rtol,
            atol: self.atol,
            transient: self.transient,
            periods: self.periods,
            out: self.out.clone(),
            force: self.force,
            yes: self.yes,
            json: self.json,
            threads: self.threads,
            road: self.road.clone(),
        }
    }

    /// Read `--config`, apply `--set` and the flags, validate.
    pub fn setup(&self) -> Result<Setup> {
        Setup::from_options(&self.options())
    }
}

/// The `--system` option.
#[derive(Debug, Clone, Args)]
pub struct SystemArgs {
    /// System analysed. `vehicle` uses --set/--config/--seats as usual; the validation
    /// systems take their own parameters with --set NAME=VALUE (e.g. --system duffing
    /// --set gamma=0.28) and have their own default window when --transient, --periods or
    /// --steps-per-period are not given. The autonomous systems (lorenz, rossler) have no
    /// forcing period: their time scale T is 1 s, so "periods" are seconds and their
    /// Poincare section is the state sampled every second.
    #[arg(long, value_enum, value_name = "NAME", default_value_t = SystemName::Vehicle)]
    pub system: SystemName,
}

/// Figure options of commands that write data.
#[derive(Debug, Clone, Args)]
pub struct FigureArgs {
    /// File format of the figure written next to the data.
    #[arg(long, value_enum, value_name = "FORMAT", default_value_t = FigureFormat::Png)]
    pub figure_format: FigureFormat,
    /// Write no figure.
    #[arg(long)]
    pub no_figure: bool,
}

impl FigureArgs {
    /// The figure chosen.
    pub fn figure(&self) -> Figure {
        Figure((!self.no_figure).then_some(self.figure_format))
    }

    /// Path of the figure `stem.png` (or `.svg`) in the staged folder, `None` with
    /// `--no-figure`.
    pub fn path(&self, output: &Output, stem: &str) -> Result<Option<PathBuf>> {
        self.figure().path(output, stem)
    }

    /// The figure's file name for manifests, `None` with `--no-figure`.
    pub fn name(&self, stem: &str) -> Option<String> {
        self.figure().name(stem)
    }
}

/// Options of every sweep command.
#[derive(Debug, Clone, Args)]
pub struct SweepArgs {
    /// Coordinates to record, comma separated: `z_s,zu_fl` (a velocity such as `z_s_dot`
    /// works too); required except for ride-metric sweeps (`--metric`).
    #[arg(long, value_name = "NAME[,NAME...]", value_delimiter = ',')]
    pub coord: Vec<String>,
    /// Also compute the maximal Lyapunov exponent at every point (tangent method over at
    /// least 1000 periods; at a periodic point confirmed by Newton, its orbit's Floquet
    /// exponent ln max|mu| / (k T) instead); it alone can make a point chaotic or
    /// quasi-periodic, so without it a point whose periodic orbit Newton does not confirm is
    /// undetermined (about six times the work on an irregular sweep).
    #[arg(long)]
    pub lyapunov: bool,
    /// Largest integration step in seconds (RK4 takes more steps per period if needed)
    /// [default: none; frequency-response: 1/280 = 1/(20 x 14 Hz)].
    #[arg(long, value_name = "S")]
    pub max_step: Option<f64>,
    /// Continue the unfinished run of the same command and --out from its staging folder
    /// `.<out>.partial` (starts afresh when there is none).
    #[arg(long)]
    pub resume: bool,
    /// Compute only part i of n (a deterministic block of the visiting order) into --out;
    /// join the parts with `ridechaos merge`.
    #[arg(long, value_name = "i/n")]
    pub shard: Option<String>,
    /// Stop after computing N points, leaving the staging folder for --resume (for testing
    /// and for splitting a run into time-limited jobs).
    #[arg(long, value_name = "N")]
    pub max_points: Option<usize>,
    #[command(flatten)]
    pub figure: FigureArgs,
}

impl SweepArgs {
    /// The options as the library takes them.
    pub fn options(&self) -> SweepOptions {
        SweepOptions {
            coord: self.coord.clone(),
            lyapunov: self.lyapunov,
            max_step: self.max_step,
            resume: self.resume,
            shard: self.shard.clone(),
            max_points: self.max_points,
            figure: self.figure.figure(),
        }
    }

    /// `--coord` must name at least one coordinate (verdict sweeps).
    pub fn require_coords(&self) -> Result<()> {
        self.options().require_coords()
    }

    /// The shard, validated.
    pub fn shard(&self) -> Result<Shard> {
        self.options().shard()
    }

    /// The largest step, validated; `default` when not given.
    pub fn max_step(&self, default: f64) -> Result<f64> {
        self.options().max_step(default)
    }
}

/// How the state passes from point to point (`--mode`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ModeArg {
    /// Each point starts from the end state of the point visited before it.
    Continuation,
    /// Every point starts from the zero state; points run in parallel.
    Independent,
}

impl ModeArg {
    /// The engine's mode.
    pub fn mode(self) -> SweepMode {
        match self {
            ModeArg::Continuation => SweepMode::Continuation,
            ModeArg::Independent => SweepMode::Independent,
        }
    }
}

/// The order of a sweep (`--direction`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum DirectionArg {
    /// Increasing parameter.
    Up,
    /// Decreasing parameter.
    Down,
}

impl DirectionArg {
    /// The engine's direction.
    pub fn direction(self) -> Direction {
        match self {
            DirectionArg::Up => Direction::Up,
            DirectionArg::Down => Direction::Down,
        }
    }
}

#[cfg(test)]
mod tests {
    use clap::CommandFactory;

    /// clap's own checks of every command, their deferred arguments included.
    #[test]
    fn the_command_line_is_consistent() {
        super::Cli::command().debug_assert();
    }
}
