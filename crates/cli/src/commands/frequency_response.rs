//! `ridechaos frequency-response`: the amplitude (max |x| over the kept window) of some
//! coordinates against the forcing frequency, the state continued from step to step, with
//! the jumps of each sweep and the hysteresis bands where an up and a down sweep disagree.
//!
//! Writes `frequency_response.csv` (`freq_hz, direction, coord, amplitude`: the up sweep
//! first, each in visiting order, a point's coordinates in `--coord` order; the amplitude is
//! empty at a diverged point), `points.csv` (`index, freq_hz, direction, verdict, period,
//! mle_per_s`), `jumps.csv`, `features.json`, `frequency_response.png` and `manifest.json`.

use std::path::Path;

use anyhow::{anyhow, Result};
use clap::Args;
use ridechaos_core::sweep::jumps::{find_jumps, hysteresis_bands, Jump, Threshold};
use ridechaos_core::sweep::{
    Direction, GridOptions, Point, Sweep, SweepMode, SweepOutcome, SweepReport,
};
use ridechaos_io::{CsvWriter, IoError};
use ridechaos_models::vehicle::{ParamError, VehicleState, STATE_LEN};
use ridechaos_plot::{Axes, Curve, FigureSpec, FrequencyResponse, Panel};
use serde_json::{json, Value};

use super::print_json;
use crate::args::SimArgs;
use crate::args::SweepArgs;
use crate::bad_input;
use crate::progress::{report_stopped, Bar};
use ridechaos::limits::check_sweep_work;
use ridechaos::sweep::{
    build_grid, check_points, config_sets, identity_coords, optional_column, parse_coords,
    period_val, read_table,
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
/// Columns of `jumps.csv`.
pub const JUMPS_HEADER: [&str; 6] = [
    "coord",
    "direction",
    "freq_before_hz",
    "freq_after_hz",
    "amplitude_before",
    "amplitude_after",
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
    let identity = json!({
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
    );
    let files = [
        FileSpec {
            name: "frequency_response.csv",
            header: header(&RESPONSE_HEADER),
        },
        FileSpec {
            name: "points.csv",
            header: header(&POINTS_HEADER),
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
        let coords = &coords;
        let format = move |p: &Point, o: &PointOutcome| point_rows(p, o, direction, coords);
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
    let summary = write_summary(staging.path(), &identity)?;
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

/// The rows of one point: one amplitude per coordinate, then its verdict.
fn point_rows(p: &Point, o: &PointOutcome, direction: Direction, coords: &[Coord]) -> Vec<Rows> {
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
    let verdict = vec![vec![
        Val::Num(p.index as f64),
        Val::Num(p.value),
        dir(),
        Val::Text(o.verdict_name().to_string()),
        period_val(o),
        Val::opt(o.mle_per_s),
    ]];
    vec![amplitudes, verdict]
}

/// One sweep of one coordinate on the ascending grid.
struct Series {
    direction: Direction,
    freq: Vec<f64>,
    amplitude: Vec<f64>,
}

/// Find jumps and bands in the finished CSV files of `dir`, write `jumps.csv`,
/// `features.json` and `frequency_response.png`; returns the summary.
pub fn write_summary(dir: &Path, identity: &Value) -> Result<Value> {
    let threshold = Threshold {
        relative: identity["jump_threshold"]["relative"]
            .as_f64()
            .unwrap_or(0.1),
        absolute: identity["jump_threshold"]["absolute"]
            .as_f64()
            .unwrap_or(0.0),
    };
    let coords = identity_coords(identity);
    let table = read_table(dir, "frequency_response.csv")?;
    let freq = table.column_f64("freq_hz")?;
    let dirs = table.column_text("direction")?;
    let names = table.column_text("coord")?;
    let amps = optional_column(&table, "amplitude")?;
    let mut per_coord: Vec<Vec<Series>> = Vec::new();
    for coord in &coords {
        let mut list = Vec::new();
        for direction in [Direction::Up, Direction::Down] {
            let mut pairs: Vec<(f64, f64)> = (0..freq.len())
                .filter(|&r| names[r] == coord && dirs[r] == direction.name())
                .map(|r| (freq[r], amps[r].unwrap_or(f64::NAN)))
                .collect();
            if pairs.is_empty() {
                continue;
            }
            pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
            list.push(Series {
                direction,
                freq: pairs.iter().map(|p| p.0).collect(),
                amplitude: pairs.iter().map(|p| p.1).collect(),
            });
        }
        per_coord.push(list);
    }

    let mut jumps_csv = CsvWriter::create(dir.join("jumps.csv"), &JUMPS_HEADER)?;
    let mut all_jumps = Vec::new();
    let mut all_bands = Vec::new();
    let mut features = serde_json::Map::new();
    let mut plot_jumps: Vec<(Vec<ridechaos_plot::Jump>, Vec<ridechaos_plot::Jump>)> = Vec::new();
    for (coord, series) in coords.iter().zip(&per_coord) {
        let mut entry = serde_json::Map::new();
        let mut marks = (Vec::new(), Vec::new());
        for s in series {
            let jumps: Vec<Jump> = find_jumps(&s.freq, &s.amplitude, s.direction, &threshold)
                .map_err(|e| anyhow!("{e}"))?;
            for j in &jumps {
                jumps_csv.write_row(&[
                    coord.as_str().into(),
                    j.direction.name().into(),
                    j.frequency_before.into(),
                    j.frequency_after.into(),
                    j.amplitude_before.into(),
                    j.amplitude_after.into(),
                ])?;
                all_jumps.push(json!({
                    "coord": coord,
                    "direction": j.direction,
                    "freq_before_hz": j.frequency_before,
                    "freq_after_hz": j.frequency_after,
                    "amplitude_before": j.amplitude_before,
                    "amplitude_after": j.amplitude_after,
                }));
                let mark = ridechaos_plot::Jump {
                    x: j.frequency(),
                    from: j.amplitude_before,
                    to: j.amplitude_after,
                };
                match s.direction {
                    Direction::Up => marks.0.push(mark),
                    Direction::Down => marks.1.push(mark),
                }
            }
            entry.insert(format!("jumps_{}", s.direction.name()), json!(jumps));
        }
        if let [up, down] = &series[..] {
            let bands = hysteresis_bands(&up.freq, &up.amplitude, &down.amplitude, &threshold)
                .map_err(|e| anyhow!("{e}"))?;
            for b in &bands {
                all_bands.push(json!({
                    "coord": coord,
                    "freq_low_hz": b.frequency_low,
                    "freq_high_hz": b.frequency_high,
                    "max_difference": b.max_difference,
                }));
            }
            entry.insert("hysteresis_bands".into(), json!(bands));
        }
        features.insert(coord.clone(), Value::Object(entry));
        plot_jumps.push(marks);
    }
    jumps_csv.finish()?;
    let irregular = non_period_one_bands(dir)?;
    let summary = json!({
        "jumps": all_jumps,
        "hysteresis_bands": all_bands,
        "non_period_1_bands": irregular,
    });
    let file = json!({
        "threshold": threshold,
        "coords": features,
        "non_period_1_bands": irregular,
    });
    ridechaos_io::write_atomic(
        dir.join("features.json"),
        format!("{}\n", serde_json::to_string_pretty(&file)?).as_bytes(),
    )?;
    draw(dir, &coords, &per_coord, &plot_jumps)?;
    Ok(summary)
}

/// Maximal runs of grid points, per direction, where the motion is not period-1.
fn non_period_one_bands(dir: &Path) -> Result<Vec<Value>> {
    let table = read_table(dir, "points.csv")?;
    let freq = table.column_f64("freq_hz")?;
    let dirs = table.column_text("direction")?;
    let verdicts = table.column_text("verdict")?;
    let periods = optional_column(&table, "period")?;
    let mut bands = Vec::new();
    for direction in ["up", "down"] {
        let mut rows: Vec<usize> = (0..freq.len()).filter(|&r| dirs[r] == direction).collect();
        rows.sort_by(|&a, &b| freq[a].total_cmp(&freq[b]));
        let mut start: Option<usize> = None;
        let mut last = 0;
        for &r in &rows {
            let regular = verdicts[r] == "periodic" && periods[r] == Some(1.0)
                || verdicts[r] == "equilibrium";
            if regular {
                if let Some(s) = start.take() {
                    bands.push(band(
                        direction, freq[s], freq[last], &verdicts, &rows, s, last,
                    ));
                }
            } else if start.is_none() {
                start = Some(r);
            }
            last = r;
        }
        if let Some(s) = start {
            bands.push(band(
                direction, freq[s], freq[last], &verdicts, &rows, s, last,
            ));
        }
    }
    Ok(bands)
}

fn band(
    direction: &str,
    low: f64,
    high: f64,
    verdicts: &[&str],
    rows: &[usize],
    first: usize,
    last: usize,
) -> Value {
    let from = rows.iter().position(|&r| r == first).unwrap_or(0);
    let to = rows.iter().position(|&r| r == last).unwrap_or(from);
    let mut kinds: Vec<&str> = rows[from..=to].iter().map(|&r| verdicts[r]).collect();
    kinds.sort_unstable();
    kinds.dedup();
    json!({"direction": direction, "freq_low_hz": low, "freq_high_hz": high, "verdicts": kinds})
}

fn draw(
    dir: &Path,
    coords: &[String],
    per_coord: &[Vec<Series>],
    jumps: &[(Vec<ridechaos_plot::Jump>, Vec<ridechaos_plot::Jump>)],
) -> Result<()> {
    let labels: Vec<String> = coords
        .iter()
        .map(|c| format!("max |{c}| ({})", Coord::unit(c)))
        .collect();
    let mut panels = Vec::new();
    for ((coord, series), (marks, label)) in
        coords.iter().zip(per_coord).zip(jumps.iter().zip(&labels))
    {
        let curve = |d: Direction| {
            series
                .iter()
                .find(|s| s.direction == d && s.amplitude.iter().any(|a| a.is_finite()))
                .map(|s| Curve::new(d.name(), &s.freq, &s.amplitude))
        };
        let response = FrequencyResponse {
            up: curve(Direction::Up),
            down: curve(Direction::Down),
            up_jumps: &marks.0,
            down_jumps: &marks.1,
        };
        if response.up.is_none() && response.down.is_none() {
            continue;
        }
        panels.push(Panel::frequency_response(
            Axes::new(coord.as_str(), "f (Hz)", label.as_str()),
            &response,
        ));
    }
    if panels.is_empty() {
        return Ok(());
    }
    let columns = if panels.len() > 2 { 2 } else { 1 };
    let rows = panels.len().div_ceil(columns) as u32;
    let spec = FigureSpec::new(
        dir.join("frequency_response.png"),
        "Frequency response",
        "f (Hz)",
        "",
    )
    .with_size(1000 * columns as u32, (350 * rows + 100).max(700));
    ridechaos_plot::multi_panel(&spec, columns, &panels)?;
    Ok(())
}
