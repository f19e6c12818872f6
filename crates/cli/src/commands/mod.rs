//! One module per subcommand.

pub mod autocorr;
pub mod bifurcation;
pub mod classify;
pub mod continuation;
pub mod frequency_response;
pub mod lyapunov;
pub mod map;
pub mod merge;
pub mod modes;
pub mod orbit;
mod params;
pub mod poincare;
pub mod reproduce;
pub mod ride;
pub mod simulate;
pub mod spectrum;

use anyhow::Result;
use ridechaos::sweep::staged::{self, Staged};

use crate::args::{Cli, Command};

/// The environment variable that restricts (or widens) the vector instructions used.
pub const ISA_VARIABLE: &str = "RIDECHAOS_ISA";

/// Run the chosen subcommand.
pub fn run(cli: Cli) -> Result<()> {
    choose_instruction_sets()?;
    match cli.command {
        Command::Params(args) => params::run(&args),
        Command::Simulate(args) => simulate::run(&args),
        Command::Poincare(args) => poincare::run(&args),
        Command::Spectrum(args) => spectrum::run(&args),
        Command::Autocorr(args) => autocorr::run(&args),
        Command::Lyapunov(args) => lyapunov::run(&args),
        Command::Classify(args) => classify::run(&args),
        Command::Modes(args) => modes::run(&args),
        Command::Orbit(args) => orbit::run(&args),
        Command::Continuation(args) => continuation::run(&args),
        Command::Bifurcation(args) => bifurcation::run(&args),
        Command::FrequencyResponse(args) => frequency_response::run(&args),
        Command::Map(args) => map::run(&args),
        Command::Merge(args) => merge::run(&args),
        Command::Reproduce(args) => reproduce::run(&args),
        Command::Completions(args) => {
            use clap::CommandFactory;
            let mut command = Cli::command();
            clap_complete::generate(
                args.shell,
                &mut command,
                "ridechaos",
                &mut std::io::stdout(),
            );
            Ok(())
        }
        Command::Ride(args) => ride::run(&args),
    }
}

pub use ridechaos::output::print_json;

/// Prints a command's JSON summary with `elapsed_s` and, when it wrote one, its output
/// folder (`out`) added.
pub fn print_json_run(
    mut summary: serde_json::Value,
    elapsed_s: f64,
    out: Option<&std::path::Path>,
) {
    if let serde_json::Value::Object(map) = &mut summary {
        map.insert("elapsed_s".into(), serde_json::json!(elapsed_s));
        if let Some(p) = out {
            map.insert("out".into(), serde_json::json!(p));
        }
    }
    print_json(&summary);
}

/// Prints an analysis summary as JSON, with the vehicle's tyre law and contact statistics
/// (`tyre_contact`, `contact`) added; a validation system's summary as it is.
pub fn print_json_with_contact<S: ridechaos_core::Linearized<N>, const N: usize>(
    model: &ridechaos::system::Model<S, N>,
    mut summary: serde_json::Value,
    contact: Option<&ridechaos_models::vehicle::ContactStats>,
) {
    model.note_contact(&mut summary, contact);
    print_json(&summary);
}

/// One line per wheel that flew or was held down by the road (standard error), if counted.
pub fn print_contact(contact: Option<&ridechaos_models::vehicle::ContactStats>) {
    if let Some(stats) = contact {
        ride::print_contact(stats);
    }
}

/// Opens the staging folder of a sweep writing `--out` (default `out/<folder>`), honouring
/// `--force`; with `--resume` of a sweep that `--out` already holds finished, with exactly
/// these settings, says so and returns `None`: nothing is recomputed.
pub fn open_sweep(
    sim: &crate::args::SimArgs,
    resume: bool,
    folder: &str,
    identity: &serde_json::Value,
) -> Result<Option<ridechaos_io::Staging>> {
    match staged::open(sim.out.as_deref(), folder, identity, resume, sim.force)? {
        staged::Opened::Staging(staging) => Ok(Some(staging)),
        staged::Opened::AlreadyFinished(out) => {
            print_already_finished(&out, sim.json);
            Ok(None)
        }
    }
}

/// Refuses the `analysis` of coordinate `coord` (named `name`) of `trajectory` when its range
/// over the kept window (at every integration step: `max_state - min_state`, as classify
/// measures it) is within classify's equilibrium tolerance (at rest, as at a road amplitude
/// of 0): its autocorrelation or spectrum would be that of round-off (a broadband spectrum,
/// an autocorrelation of noise) or undefined. The input is what to change, so it is bad input.
pub fn refuse_at_rest<const N: usize>(
    analysis: &str,
    name: &str,
    trajectory: &ridechaos_core::simulation::Trajectory<[f64; N]>,
    coord: usize,
) -> Result<()> {
    let range = trajectory.max_state[coord] - trajectory.min_state[coord];
    let rest = ridechaos_core::analysis::classify::ClassifySettings::default().equilibrium_tol;
    if range <= rest {
        return Err(ridechaos::bad_input(format!(
            "{analysis} of {name}: {name} stays within {} of one value over the kept window (at rest, as classify counts it), so its {analysis} would be that of round-off; choose a --coord that moves, or a forcing that moves it (such as amp > 0)",
            ridechaos_core::error::short(rest)
        )));
    }
    Ok(())
}

fn print_already_finished(out: &std::path::Path, json: bool) {
    if json {
        print_json(&serde_json::json!({
            "finished": true,
            "already_finished": true,
            "out": out,
        }));
    } else {
        eprintln!(
            "--resume: {} already holds this sweep, finished, with the same settings; \
             nothing to compute (run without --resume to compute it again)",
            out.display()
        );
    }
}

/// Tells how a staged sweep ended: `committed(out, elapsed_s, points, summary)` prints a
/// finished one.
pub fn print_staged<S>(
    staged: Staged<S>,
    json: bool,
    committed: impl FnOnce(&std::path::Path, f64, usize, S),
) -> Result<()> {
    match staged {
        Staged::AlreadyFinished(out) => print_already_finished(&out, json),
        Staged::Stopped {
            staging,
            completed,
            total,
        } => crate::progress::report_stopped(&staging, completed, total, json),
        Staged::Committed {
            out,
            elapsed_s,
            total,
            summary,
        } => committed(&out, elapsed_s, total, summary),
    }
    Ok(())
}

/// Applies [`ISA_VARIABLE`] (`auto`, `avx512`, `avx2` or `baseline`; unset or empty:
/// `auto`) before anything is computed. Every choice gives the same bytes; a choice this
/// processor lacks, or an unknown name, is bad input.
fn choose_instruction_sets() -> Result<()> {
    let Some(value) = std::env::var_os(ISA_VARIABLE) else {
        return Ok(());
    };
    let value = value.to_string_lossy();
    if value.trim().is_empty() {
        return Ok(());
    }
    ridechaos::core::isa::choose(&value)
        .map_err(|e| ridechaos::bad_input(format!("{ISA_VARIABLE}={value}: {e}")))?;
    Ok(())
}
