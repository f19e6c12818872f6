//! `ridechaos bifurcation`: the stroboscopic samples of some coordinates against one
//! parameter stepped over a grid, with a verdict per parameter value.
//!
//! Writes `bifurcation.csv` (`param, coord, value`: one row per Poincare sample, points in
//! visiting order, a point's coordinates in `--coord` order), `points.csv` (one row per
//! parameter value, in visiting order), `bifurcation.png` and `manifest.json`.

use anyhow::{anyhow, Result};
use clap::Args;
use ridechaos_core::sweep::{GridOptions, Parallelism, Point, Sweep, SweepMode};
use ridechaos_models::vehicle::{Params, STATE_LEN};
use serde_json::json;

use crate::args::SimArgs;
use crate::args::{DirectionArg, ModeArg, SweepArgs};
use crate::bad_input;
use crate::progress::{report_stopped, Bar};
use ridechaos::limits::check_sweep_work;
use ridechaos::sweep::{
    build_grid, check_param, check_points, parse_coords, period_val, ExtraColumns,
};
use ridechaos_core::sweep::PointOutcome;
use ridechaos_io::{FileSpec, PartSink, Rows, Val};
use ridechaos_models::vehicle::{Coord, VehicleTask};

/// Options of `bifurcation`.
#[derive(Debug, Args)]
pub struct BifurcationArgs {
    #[command(flatten)]
    pub sim: SimArgs,
    #[command(flatten)]
    pub sweep: SweepArgs,
    /// The parameter stepped (any name of `ridechaos params`, e.g. phase_fr, k_b, freq).
    #[arg(long, value_name = "NAME")]
    pub param: String,
    /// First value of the parameter.
    #[arg(long, value_name = "X", allow_negative_numbers = true)]
    pub from: f64,
    /// Last value (included when the step divides the range).
    #[arg(long, value_name = "Y", allow_negative_numbers = true)]
    pub to: f64,
    /// Spacing of the values: p_i = from + i * step.
    #[arg(long, value_name = "D", allow_negative_numbers = true)]
    pub step: f64,
    /// Continue the state from point to point (the paper's method, from the zero state),
    /// or start every point from the zero state (in parallel).
    #[arg(long, value_enum, default_value = "continuation")]
    pub mode: ModeArg,
    /// Order in which the values are visited.
    #[arg(long, value_enum, default_value = "up")]
    pub direction: DirectionArg,
    /// Ride metrics to compute per point instead of the verdict, comma separated:
    /// `<seat>_<value>` (seat a-d or body; weighted_rms, vdv, mtvv, crest_factor) or
    /// `<corner>_<value>` (fl, fr, rl, rr; dynamic_load_ratio, travel_rms, travel_peak,
    /// airborne_fraction, longest_flight_s), e.g. `b_weighted_rms`. --param may then also be
    /// `speed` (roads along the distance) or `road_gd` (an ISO 8608 profile's Gd(n0), m^3).
    #[arg(long, value_name = "NAMES")]
    pub metric: Option<String>,
}

/// Columns of `bifurcation.csv`.
pub const SAMPLES_HEADER: [&str; 3] = ["param", "coord", "value"];
/// Columns of `points.csv`.
pub const POINTS_HEADER: [&str; 7] = [
    "index",
    "param",
    "verdict",
    "period",
    "mle_per_s",
    "zero_one_k",
    "distinct_points",
];

fn header(names: &[&str]) -> Vec<String> {
    names.iter().map(|s| s.to_string()).collect()
}

pub fn run(args: &BifurcationArgs) -> Result<()> {
    if let Some(metric) = &args.metric {
        return super::ride_sweep::bifurcation(args, metric);
    }
    let setup = args.sim.setup()?;
    check_param(&args.param, "--param")?;
    let vehicle = setup.sweep_vehicle()?;
    args.sweep.require_coords()?;
    let coords = parse_coords(&args.sweep.coord, &vehicle)?;
    let grid = build_grid(args.from, args.to, args.step, &GridOptions::DEFAULT)?;
    check_points(
        &setup.params,
        grid.values().map(|v| vec![(args.param.as_str(), v)]),
        "--from/--to",
    )?;
    let shard = args.sweep.shard()?;
    let mode = args.mode.mode();
    let direction = args.direction.direction();
    let parallelism = Parallelism::new(setup.threads).map_err(|e| bad_input(e.to_string()))?;
    let sweep = Sweep::new(grid, direction, mode)
        .with_parallelism(parallelism)
        .with_shard(shard)
        .map_err(|e| bad_input(e.to_string()))?;
    let max_step = args.sweep.max_step(f64::INFINITY)?;
    let settings = setup.point_settings(max_step, args.sweep.lyapunov, 0.0, 0.0);
    let periods_s = forcing_periods(
        &setup.params,
        &[(&args.param, grid.from()), (&args.param, grid.last())],
    );
    check_sweep_work(&setup, &settings, &periods_s, sweep.total(), coords.len())?;
    let mut identity = json!({
        "command": "bifurcation",
        "param": args.param,
        "grid": {"from": grid.from(), "step": grid.step(), "count": grid.len()},
        "mode": mode,
        "direction": direction,
        "coords": coords.iter().map(|c| c.name.clone()).collect::<Vec<_>>(),
        "parameters": setup.params_json(),
        "seats": setup.seat_letters(),
        "point": settings.json(),
        "shard": shard.to_string(),
    });
    setup.note_tyre_contact(&mut identity);
    let Some(staging) = super::open_sweep(&args.sim, args.sweep.resume, "bifurcation", &identity)?
    else {
        return Ok(());
    };
    let task = VehicleTask::new(
        setup.params,
        setup.seats,
        vec![args.param.clone()],
        coords.clone(),
        settings.clone(),
        vehicle.dof(),
    )
    .with_tyre_contact(setup.road.tyre_contact);
    let extra = ExtraColumns::of(&task);
    let files = [
        FileSpec {
            name: "bifurcation.csv",
            header: header(&SAMPLES_HEADER),
        },
        FileSpec {
            name: "points.csv",
            header: extra.header(&POINTS_HEADER),
        },
    ];
    let mut part = staging.part("sweep", &files, mode == SweepMode::Continuation)?;
    let bar = Bar::new(sweep.total(), part.done(), setup.json);
    let format = |p: &Point, o: &PointOutcome| point_rows(p, o, &coords, &extra);
    let control = part.control(args.sweep.max_points);
    let report = {
        let mut sink = PartSink::new(&mut part, &format);
        sweep.run(
            &task,
            &[0.0; STATE_LEN],
            &control,
            &mut sink,
            &mut |_, _| bar.inc(),
        )
    }
    .map_err(|e| anyhow!("{e}"))?;
    bar.finish();
    if !report.is_finished() {
        report_stopped(&staging, report.completed, report.total, setup.json);
        return Ok(());
    }
    drop(part);
    for file in &files {
        staging.assemble(file.name, &file.header, &["sweep"])?;
    }
    let summary = ridechaos::sweep::bifurcation::write_summary(staging.path(), &identity)?;
    let elapsed = staging.elapsed_s();
    let out = staging.commit(setup.manifest_info(&settings, &identity))?;
    if setup.json {
        // Written straight from the compact list, not through a JSON tree per point.
        #[derive(serde::Serialize)]
        struct Printed<'a> {
            elapsed_s: f64,
            out: &'a std::path::Path,
            points: &'a [ridechaos::sweep::bifurcation::PointSummary],
        }
        ridechaos::output::print_json(&Printed {
            elapsed_s: elapsed,
            out: &out,
            points: &summary,
        });
    } else {
        eprintln!(
            "{} points of {} ({} DOF) in {elapsed:.1} s; wrote {}",
            report.total,
            args.param,
            vehicle.dof(),
            out.display()
        );
    }
    Ok(())
}

/// The forcing period (s) with each assignment of `values` set on `base` (for estimates: the
/// extremes of a grid).
pub fn forcing_periods(base: &Params, values: &[(&str, f64)]) -> Vec<f64> {
    values
        .iter()
        .map(|&(name, value)| {
            let mut p = *base;
            match p.set(name, value) {
                Ok(()) => 1.0 / p.freq,
                Err(_) => 1.0 / base.freq,
            }
        })
        .collect()
}

/// The rows of one point: its samples, then its verdict (with the task's extra columns).
fn point_rows(p: &Point, o: &PointOutcome, coords: &[Coord], extra: &ExtraColumns) -> Vec<Rows> {
    let samples = coords
        .iter()
        .zip(&o.section)
        .flat_map(|(c, values)| {
            values
                .iter()
                .map(|&v| vec![Val::Num(p.value), Val::Text(c.name.clone()), Val::Num(v)])
        })
        .collect();
    let mut verdict = vec![
        Val::Num(p.index as f64),
        Val::Num(p.value),
        Val::Text(o.verdict_name().to_string()),
        period_val(o),
        Val::opt(o.mle_per_s),
        Val::opt(o.zero_one_k),
        Val::opt(o.distinct_points.map(|n| n as f64)),
    ];
    extra.push_cells(&mut verdict, o);
    vec![samples, vec![verdict]]
}

/// The summary of a finished sweep in `dir`: the ride metrics' or the verdicts'.
pub fn write_summary(
    dir: &std::path::Path,
    identity: &serde_json::Value,
) -> Result<serde_json::Value> {
    if super::ride_sweep::is_metric_sweep(identity) {
        return super::ride_sweep::write_bifurcation_summary(dir, identity);
    }
    let points = ridechaos::sweep::bifurcation::write_summary(dir, identity)?;
    Ok(json!({ "points": points }))
}
