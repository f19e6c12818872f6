//! `ridechaos frequency-response`: the amplitude (max |x| over the kept window) of some
//! coordinates against the forcing frequency, the state continued from step to step, with
//! the jumps of each sweep and the hysteresis bands where an up and a down sweep disagree.
//!
//! Writes `frequency_response.csv` (`freq_hz, direction, coord, amplitude`: the up sweep
//! first, each in visiting order, a point's coordinates in `--coord` order; the amplitude is
//! empty at a diverged point), `points.csv` (`index, freq_hz, direction, verdict, period,
//! mle_per_s`), `jumps.csv`, `features.json`, `frequency_response.png` and `manifest.json`.

use anyhow::{anyhow, Result};
use clap::Args;
use ridechaos_core::sweep::{
    Direction, GridOptions, Point, Sweep, SweepMode, SweepOutcome, SweepReport,
};
use ridechaos_io::IoError;
use ridechaos_models::vehicle::{ParamError, VehicleState, STATE_LEN};
use serde_json::json;

use super::print_json;
use crate::args::SimArgs;
use crate::args::SweepArgs;
use crate::bad_input;
use crate::progress::{report_stopped, Bar};
use ridechaos::limits::check_sweep_work;
use ridechaos::sweep::{
    build_grid, check_points, config_sets, parse_coords, period_val, ExtraColumns,
};
use ridechaos_core::sweep::PointOutcome;
use ridechaos_io::{FileSpec, Part, PartSink, Rows, Val};
use ridechaos_models::vehicle::{Coord, VehicleTask};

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
}

/// Default forcing periods discarded per point.
pub const DEFAULT_TRANSIENT: u64 = 20;
/// Default forcing periods kept per point.
pub const DEFAULT_PERIODS: u64 = 10;
/// Default largest step: 20 steps per period of the tyre modes near 14 Hz.
pub const DEFAULT_MAX_STEP: f64 = 1.0 / (20.0 * 14.0);

/// Columns of `frequency_response.csv`.
pub const RESPONSE_HEADER: [&str; 4] = ["freq_hz", "direction", "coord", "amplitude"];
/// Columns of `points.csv`.
pub const POINTS_HEADER: [&str; 6] = [
    "index",
    "freq_hz",
    "direction",
    "verdict",
    "period",
    "mle_per_s",
];

fn header(names: &[&str]) -> Vec<String> {
    names.iter().map(|s| s.to_string()).collect()
}

type Outcome = SweepOutcome<VehicleState, ParamError, IoError>;

pub fn run(args: &FrequencyResponseArgs) -> Result<()> {
    let mut setup = args.sim.setup()?;
    let config = args.sim.config.as_deref();
    if args.sim.transient.is_none() && !config_sets(config, "transient") {
        setup.transient = DEFAULT_TRANSIENT;
    }
    if args.sim.periods.is_none() && !config_sets(config, "periods") {
        setup.periods = DEFAULT_PERIODS;
    }
    for (value, option) in [
        (args.min_transient_s, "--min-transient-s"),
        (args.min_window_s, "--min-window-s"),
    ] {
        if !(value.is_finite() && value >= 0.0) {
            return Err(bad_input(format!(
                "{option} {value}: must be a number of seconds >= 0"
            )));
        }
    }
    for (value, option) in [
        (args.jump_threshold, "--jump-threshold"),
        (args.jump_floor, "--jump-floor"),
    ] {
        if !(value.is_finite() && value >= 0.0) {
            return Err(bad_input(format!("{option} {value}: must be >= 0")));
        }
    }
    let vehicle = setup.sweep_vehicle()?;
    args.sweep.require_coords()?;
    let coords = parse_coords(&args.sweep.coord, &vehicle)?;
    let grid = build_grid(args.from, args.to, args.step, &GridOptions::DEFAULT)?;
    check_points(
        &setup.params,
        grid.values().map(|v| vec![("freq", v)]),
        "--from/--to",
    )?;
    let shard = args.sweep.shard()?;
    let directions: Vec<Direction> = match args.direction {
        Sweeps::Up => vec![Direction::Up],
        Sweeps::Down => vec![Direction::Down],
        Sweeps::Both => vec![Direction::Up, Direction::Down],
    };
    let total_points = grid.len() * directions.len();
    let sweeps = directions
        .iter()
        .map(|&d| {
            Sweep::new(grid, d, SweepMode::Continuation)
                .with_shard(shard)
                .map_err(|e| bad_input(e.to_string()))
        })
        .collect::<Result<Vec<_>>>()?;
    let max_step = args.sweep.max_step(DEFAULT_MAX_STEP)?;
    let settings = setup.point_settings(
        max_step,
        args.sweep.lyapunov,
        args.min_transient_s,
        args.min_window_s,
    );
    check_sweep_work(
        &setup,
        &settings,
        &[1.0 / grid.from(), 1.0 / grid.last()],
        total_points,
        0,
    )?;
    let mut identity = json!({
        "command": "frequency-response",
        "param": "freq",
        "grid": {"from": grid.from(), "step": grid.step(), "count": grid.len()},
        "mode": SweepMode::Continuation,
        "directions": directions,
        "coords": coords.iter().map(|c| c.name.clone()).collect::<Vec<_>>(),
        "jump_threshold": {"relative": args.jump_threshold, "absolute": args.jump_floor},
        "parameters": setup.params_json(),
        "seats": setup.seat_letters(),
        "point": settings.json(),
        "shard": shard.to_string(),
    });
    setup.note_tyre_contact(&mut identity);
    let Some(staging) = super::open_sweep(
        &args.sim,
        args.sweep.resume,
        "frequency_response",
        &identity,
    )?
    else {
        return Ok(());
    };
    let task = VehicleTask::new(
        setup.params,
        setup.seats,
        vec!["freq".into()],
        coords.clone(),
        settings.clone(),
        vehicle.dof(),
    )
    .with_tyre_contact(setup.road.tyre_contact);
    let extra = ExtraColumns::of(&task);
    let files = [
        FileSpec {
            name: "frequency_response.csv",
            header: header(&RESPONSE_HEADER),
        },
        FileSpec {
            name: "points.csv",
            header: extra.header(&POINTS_HEADER),
        },
    ];
    let mut parts = directions
        .iter()
        .map(|d| staging.part(d.name(), &files, true))
        .collect::<Result<Vec<Part<STATE_LEN>>, _>>()?;
    let total: usize = sweeps.iter().map(Sweep::total).sum();
    let done: usize = parts.iter().map(Part::done).sum();
    let bar = Bar::new(total, done, setup.json);
    // `--max-points` counts over both sweeps, the up sweep first.
    let mut budget = args.sweep.max_points;
    let limits: Vec<Option<usize>> = sweeps
        .iter()
        .zip(&parts)
        .map(|(s, p)| {
            budget.map(|b| {
                let take = b.min(s.total() - p.done());
                budget = Some(b - take);
                take
            })
        })
        .collect();
    let run_one = |sweep: &Sweep, part: &mut Part<STATE_LEN>, limit: Option<usize>| -> Outcome {
        let direction = sweep.direction();
        let (coords, extra) = (&coords, &extra);
        let format = move |p: &Point, o: &PointOutcome| point_rows(p, o, direction, coords, extra);
        let control = part.control(limit);
        let mut sink = PartSink::new(part, &format);
        sweep.run(
            &task,
            &[0.0; STATE_LEN],
            &control,
            &mut sink,
            &mut |_, _| bar.inc(),
        )
    };
    let reports: Vec<SweepReport<VehicleState>> = if parts.len() == 2 && setup.threads >= 2 {
        let (first, second) = parts.split_at_mut(1);
        let (up, down) = std::thread::scope(|scope| {
            let down = scope.spawn(|| run_one(&sweeps[1], &mut second[0], limits[1]));
            let up = run_one(&sweeps[0], &mut first[0], limits[0]);
            (up, down.join())
        });
        let down = down.map_err(|_| anyhow!("the down sweep panicked"))?;
        vec![
            up.map_err(|e| anyhow!("{e}"))?,
            down.map_err(|e| anyhow!("{e}"))?,
        ]
    } else {
        sweeps
            .iter()
            .zip(parts.iter_mut())
            .zip(&limits)
            .map(|((s, p), &l)| run_one(s, p, l).map_err(|e| anyhow!("{e}")))
            .collect::<Result<_>>()?
    };
    bar.finish();
    let completed: usize = reports.iter().map(|r| r.completed).sum();
    if !reports.iter().all(SweepReport::is_finished) {
        report_stopped(&staging, completed, total, setup.json);
        return Ok(());
    }
    drop(parts);
    let names: Vec<&str> = directions.iter().map(|d| d.name()).collect();
    for file in &files {
        staging.assemble(file.name, &file.header, &names)?;
    }
    let summary = ridechaos::sweep::frequency_response::write_summary(staging.path(), &identity)?;
    let elapsed = staging.elapsed_s();
    let out = staging.commit(setup.manifest_info(&settings, &identity))?;
    if setup.json {
        let mut value = summary;
        value["points"] = json!(total);
        value["out"] = json!(out);
        value["elapsed_s"] = json!(elapsed);
        print_json(&value);
    } else {
        let jumps = summary["jumps"].as_array().map_or(0, Vec::len);
        eprintln!(
            "{total} points ({} DOF), {jumps} jumps in {elapsed:.1} s; wrote {}",
            vehicle.dof(),
            out.display()
        );
    }
    Ok(())
}

/// The rows of one point: one amplitude per coordinate, then its verdict (with the task's
/// extra columns).
fn point_rows(
    p: &Point,
    o: &PointOutcome,
    direction: Direction,
    coords: &[Coord],
    extra: &ExtraColumns,
) -> Vec<Rows> {
    let dir = || Val::Text(direction.name().to_string());
    let amplitudes = coords
        .iter()
        .zip(&o.amplitude)
        .map(|(c, &a)| {
            let a = if a.is_finite() {
                Val::Num(a)
            } else {
                Val::Empty
            };
            vec![Val::Num(p.value), dir(), Val::Text(c.name.clone()), a]
        })
        .collect();
    let mut verdict = vec![
        Val::Num(p.index as f64),
        Val::Num(p.value),
        dir(),
        Val::Text(o.verdict_name().to_string()),
        period_val(o),
        Val::opt(o.mle_per_s),
    ];
    extra.push_cells(&mut verdict, o);
    vec![amplitudes, vec![verdict]]
}
