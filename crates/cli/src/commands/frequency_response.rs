//! `ridechaos frequency-response`: parses the options, runs
//! [`ridechaos::sweep::frequency_response::Response`] into a staging folder with a progress
//! bar, and prints what it wrote (the files are described there; `manifest.json` besides).

use anyhow::Result;
use clap::Args;
use ridechaos::sweep::frequency_response::{
    Response, ResponseRequest, DEFAULT_MAX_STEP, DEFAULT_SETTLE_TOLERANCE,
};
use ridechaos_core::sweep::{Direction, Sweep, SweepReport};
use ridechaos_io::Part;
use serde_json::json;

use super::print_json;
use crate::args::{SimArgs, SweepArgs};
use crate::progress::{report_stopped, Bar};

/// Which sweeps (`--direction`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Sweeps {
    /// Increasing frequency, from the zero state at the lowest.
    Up,
    /// Decreasing frequency, from the zero state at the highest.
    Down,
    /// Both, each from the zero state (they run in parallel with --threads 2 or more).
    Both,
}

/// Options of `frequency-response`.
#[derive(Debug, Args)]
pub struct FrequencyResponseArgs {
    #[command(flatten)]
    pub sim: SimArgs,
    #[command(flatten)]
    pub sweep: SweepArgs,
    /// Lowest forcing frequency (Hz).
    #[arg(
        long,
        value_name = "HZ",
        default_value_t = 0.01,
        allow_negative_numbers = true
    )]
    pub from: f64,
    /// Highest forcing frequency (Hz).
    #[arg(
        long,
        value_name = "HZ",
        default_value_t = 10.0,
        allow_negative_numbers = true
    )]
    pub to: f64,
    /// Frequency step (Hz): f_i = from + i * step.
    #[arg(
        long,
        value_name = "HZ",
        default_value_t = 0.001,
        allow_negative_numbers = true
    )]
    pub step: f64,
    /// Sweep up, down, or both.
    #[arg(long, value_enum, default_value = "up")]
    pub direction: Sweeps,
    /// Relative change of amplitude between neighbouring steps that counts as a jump (and
    /// relative difference between the sweeps that counts as hysteresis).
    #[arg(long, value_name = "X", default_value_t = 0.1)]
    pub jump_threshold: f64,
    /// Absolute floor of that change, in the coordinate's unit (m or rad).
    #[arg(long, value_name = "X", default_value_t = 1e-4)]
    pub jump_floor: f64,
    /// Least transient per point in seconds (more periods are discarded when needed).
    #[arg(long, value_name = "S", default_value_t = 2.0)]
    pub min_transient_s: f64,
    /// Least kept window per point in seconds.
    #[arg(long, value_name = "S", default_value_t = 2.0)]
    pub min_window_s: f64,
    /// End each frequency's transient early, after n >= 2 periods, once the section point
    /// moved from (n-2)T to (n-1)T and from (n-1)T to nT by at most this fraction of the
    /// motion's range over that period (the largest change of any coordinate or rate, of
    /// every coordinate, not only the recorded ones, against the largest range); the transient
    /// never exceeds the fixed one (--transient, --min-transient-s). A settled frequency
    /// keeps 2 periods (amplitude, and the period-1 section test over three section
    /// points); one that does not settle keeps the fixed window. points.csv then gains
    /// the column settled_after (transient periods used). Once three frequencies in a row
    /// ended settled (their transient, or the end of their kept window) along a smooth
    /// branch (the last two steps between end states differ by at most half the last one),
    /// the next starts from the state extrapolated through the last two (a secant
    /// predictor) instead of the last end state. Not under --tyre-contact unilateral, whose
    /// contact tally needs the fixed window.
    #[arg(long, value_name = "X", default_value_t = DEFAULT_SETTLE_TOLERANCE)]
    pub settle_tolerance: f64,
    /// Fixed windows at every frequency (--transient and --periods, stretched by
    /// --min-transient-s and --min-window-s), no settling: the files of earlier versions.
    #[arg(long)]
    pub full_windows: bool,
    /// Confirm each frequency's orbit by Newton shooting from its settled state (on the
    /// 11-DOF model 3-8 ms a point above 0.5 Hz, up to 125 ms at 0.01 Hz; the default grid
    /// up and down takes about 2.4 times as long). Without it no point is `periodic`: a
    /// repeating section is `undetermined`, its period in the `section_period` column.
    #[arg(long)]
    pub confirm_orbits: bool,
}

pub fn run(args: &FrequencyResponseArgs) -> Result<()> {
    let setup = args.sim.setup()?;
    args.sweep.require_coords()?;
    let request = ResponseRequest {
        from: args.from,
        to: args.to,
        step: args.step,
        directions: match args.direction {
            Sweeps::Up => vec![Direction::Up],
            Sweeps::Down => vec![Direction::Down],
            Sweeps::Both => vec![Direction::Up, Direction::Down],
        },
        coords: args.sweep.coord.clone(),
        jump_threshold: args.jump_threshold,
        jump_floor: args.jump_floor,
        min_transient_s: args.min_transient_s,
        min_window_s: args.min_window_s,
        max_step: args.sweep.max_step(DEFAULT_MAX_STEP)?,
        settle_tolerance: (!args.full_windows).then_some(args.settle_tolerance),
        lyapunov: args.sweep.lyapunov,
        confirm_orbits: args.confirm_orbits,
        shard: args.sweep.shard()?,
        figure: args.sweep.figure.figure(),
    };
    let response = Response::plan(setup, &request)?;
    let Some(staging) = super::open_sweep(
        &args.sim,
        args.sweep.resume,
        "frequency_response",
        &response.identity,
    )?
    else {
        return Ok(());
    };
    let mut parts = response.open_parts(&staging)?;
    let total: usize = response.sweeps.iter().map(Sweep::total).sum();
    let done: usize = parts.iter().map(Part::done).sum();
    let json = response.setup.json;
    let bar = Bar::new(total, done, json);
    let reports = response.run(&mut parts, args.sweep.max_points, &|| bar.inc())?;
    bar.finish();
    let completed: usize = reports.iter().map(|r| r.completed).sum();
    if !reports.iter().all(SweepReport::is_finished) {
        report_stopped(&staging, completed, total, json);
        return Ok(());
    }
    drop(parts);
    let summary = response.finish(&staging)?;
    let elapsed = staging.elapsed_s();
    let out = staging.commit(
        response
            .setup
            .manifest_info(&response.settings, &response.identity),
    )?;
    let points = response.grid_points();
    if json {
        let mut value = summary;
        value["points"] = json!(points);
        value["out"] = json!(out);
        value["elapsed_s"] = json!(elapsed);
        print_json(&value);
    } else {
        let jumps = summary["jumps"].as_array().map_or(0, Vec::len);
        eprintln!(
            "{points} points ({} DOF), {jumps} jumps in {elapsed:.1} s; wrote {}",
            response.dof,
            out.display()
        );
    }
    Ok(())
}
