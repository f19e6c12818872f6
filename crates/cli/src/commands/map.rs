//! `ridechaos map`: the verdict, period and amplitudes over a grid of two parameters.
//!
//! Rows of the map step `--param`, columns `--param2`. Writes `map.csv` (`row, col, param,
//! param2, verdict, period, amplitude_<coord>..., mle_per_s`: one row per cell, rows
//! ascending and the columns of each row in `--direction`), `map.png` (the verdicts) and
//! `manifest.json`.

use anyhow::{anyhow, Result};
use clap::Args;
use ridechaos_core::sweep::{Cell, Grid2, GridOptions, MapSweep, Parallelism, SweepMode};
use ridechaos_models::vehicle::STATE_LEN;
use serde_json::json;

use super::print_json;
use crate::args::SimArgs;
use crate::args::{DirectionArg, ModeArg, SweepArgs};
use crate::bad_input;
use crate::commands::bifurcation::forcing_periods;
use crate::progress::{report_stopped, Bar};
use ridechaos::limits::check_sweep_work;
use ridechaos::sweep::{
    build_grid, check_param, check_points, parse_coords, period_val, ExtraColumns, MAX_SWEEP_POINTS,
};
use ridechaos_core::sweep::PointOutcome;
use ridechaos_io::{FileSpec, PartSink, Rows, Val};
use ridechaos_models::vehicle::VehicleTask;

/// Options of `map`.
#[derive(Debug, Args)]
pub struct MapArgs {
    #[command(flatten)]
    pub sim: SimArgs,
    #[command(flatten)]
    pub sweep: SweepArgs,
    /// Parameter stepped along the rows of the map.
    #[arg(long, value_name = "NAME")]
    pub param: String,
    /// First value of --param.
    #[arg(long, value_name = "X", allow_negative_numbers = true)]
    pub from: f64,
    /// Last value of --param.
    #[arg(long, value_name = "Y", allow_negative_numbers = true)]
    pub to: f64,
    /// Spacing of --param.
    #[arg(long, value_name = "D", allow_negative_numbers = true)]
    pub step: f64,
    /// Parameter stepped along the columns of the map.
    #[arg(long, value_name = "NAME")]
    pub param2: String,
    /// First value of --param2.
    #[arg(long, value_name = "X", allow_negative_numbers = true)]
    pub from2: f64,
    /// Last value of --param2.
    #[arg(long, value_name = "Y", allow_negative_numbers = true)]
    pub to2: f64,
    /// Spacing of --param2.
    #[arg(long, value_name = "D", allow_negative_numbers = true)]
    pub step2: f64,
    /// Every cell from the zero state (parallel), or each row a continuation sweep along
    /// --param2 from the zero state (rows in parallel).
    #[arg(long, value_enum, default_value = "independent")]
    pub mode: ModeArg,
    /// Order of the columns within a row.
    #[arg(long, value_enum, default_value = "up")]
    pub direction: DirectionArg,
    /// Ride metrics to compute per cell instead of the verdict, comma separated (as for
    /// `bifurcation --metric`, e.g. `b_weighted_rms`; the map shows the first). --param and
    /// --param2 may then also be `speed` or `road_gd`.
    #[arg(long, value_name = "NAMES")]
    pub metric: Option<String>,
}

/// Columns of `map.csv` before the amplitudes.
const LEADING: [&str; 6] = ["row", "col", "param", "param2", "verdict", "period"];

/// The header of `map.csv` for `coords`, then the task's extra columns.
pub fn map_header(coords: &[String], extra: &ExtraColumns) -> Vec<String> {
    let amplitudes: Vec<String> = coords.iter().map(|c| format!("amplitude_{c}")).collect();
    let leading: Vec<&str> = LEADING
        .iter()
        .copied()
        .chain(amplitudes.iter().map(String::as_str))
        .chain(std::iter::once("mle_per_s"))
        .collect();
    extra.header(&leading)
}

pub fn run(args: &MapArgs) -> Result<()> {
    if let Some(metric) = &args.metric {
        return super::ride_sweep::map(args, metric);
    }
    let setup = args.sim.setup()?;
    check_param(&args.param, "--param")?;
    check_param(&args.param2, "--param2")?;
    if args.param == args.param2 {
        return Err(bad_input(format!(
            "--param2 {}: must differ from --param",
            args.param2
        )));
    }
    let vehicle = setup.sweep_vehicle()?;
    args.sweep.require_coords()?;
    let coords = parse_coords(&args.sweep.coord, &vehicle)?;
    let options2 = GridOptions {
        from: "--from2",
        to: "--to2",
        step: "--step2",
    };
    let rows = build_grid(args.from, args.to, args.step, &GridOptions::DEFAULT)?;
    let cols = build_grid(args.from2, args.to2, args.step2, &options2)?;
    let grid = Grid2::new(rows, cols, &GridOptions::DEFAULT, &options2)
        .map_err(|e| bad_input(e.to_string()))?;
    if grid.len() > MAX_SWEEP_POINTS {
        return Err(bad_input(format!(
            "the map would hold {} x {} cells, more than the limit of {MAX_SWEEP_POINTS}; \
             increase --step or --step2",
            rows.len(),
            cols.len()
        )));
    }
    check_points(
        &setup.params,
        rows.values().flat_map(|r| {
            let (p, p2) = (args.param.as_str(), args.param2.as_str());
            cols.values().map(move |c| vec![(p, r), (p2, c)])
        }),
        "--from/--to/--from2/--to2",
    )?;
    let shard = args.sweep.shard()?;
    let mode = args.mode.mode();
    let direction = args.direction.direction();
    let parallelism = Parallelism::new(setup.threads).map_err(|e| bad_input(e.to_string()))?;
    let sweep = MapSweep::new(grid, direction, mode)
        .with_parallelism(parallelism)
        .with_shard(shard);
    let max_step = args.sweep.max_step(f64::INFINITY)?;
    let settings = setup.point_settings(max_step, args.sweep.lyapunov, 0.0, 0.0);
    let periods_s = forcing_periods(
        &setup.params,
        &[
            (&args.param, rows.from()),
            (&args.param, rows.last()),
            (&args.param2, cols.from()),
            (&args.param2, cols.last()),
        ],
    );
    check_sweep_work(&setup, &settings, &periods_s, grid.len(), 0)?;
    let names: Vec<String> = coords.iter().map(|c| c.name.clone()).collect();
    let mut identity = json!({
        "command": "map",
        "param": args.param,
        "param2": args.param2,
        "grid": {"from": rows.from(), "step": rows.step(), "count": rows.len()},
        "grid2": {"from": cols.from(), "step": cols.step(), "count": cols.len()},
        "mode": mode,
        "direction": direction,
        "coords": names,
        "parameters": setup.params_json(),
        "seats": setup.seat_letters(),
        "point": settings.json(),
        "shard": shard.to_string(),
    });
    setup.note_tyre_contact(&mut identity);
    let Some(staging) = super::open_sweep(&args.sim, args.sweep.resume, "map", &identity)? else {
        return Ok(());
    };
    let task = VehicleTask::new(
        setup.params,
        setup.seats,
        vec![args.param.clone(), args.param2.clone()],
        coords,
        settings.clone(),
        vehicle.dof(),
    )
    .with_tyre_contact(setup.road.tyre_contact);
    let extra = ExtraColumns::of(&task);
    let files = [FileSpec {
        name: "map.csv",
        header: map_header(&names, &extra),
    }];
    let mut part = staging.part("map", &files, mode == SweepMode::Continuation)?;
    let bar = Bar::new(sweep.total(), part.done(), setup.json);
    let format = |c: &Cell, o: &PointOutcome| cell_rows(c, o, &extra);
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
    staging.assemble("map.csv", &files[0].header, &["map"])?;
    let summary = write_summary(staging.path(), &identity)?;
    let elapsed = staging.elapsed_s();
    let out = staging.commit(setup.manifest_info(&settings, &identity))?;
    if setup.json {
        print_json(&json!({
            "cells": report.total,
            "verdicts": summary["verdicts"],
            "out": out,
            "elapsed_s": elapsed,
        }));
    } else {
        eprintln!(
            "{} cells in {elapsed:.1} s; wrote {}",
            report.total,
            out.display()
        );
    }
    Ok(())
}

fn cell_rows(c: &Cell, o: &PointOutcome, extra: &ExtraColumns) -> Vec<Rows> {
    let mut row = vec![
        Val::Num(c.row as f64),
        Val::Num(c.col as f64),
        Val::Num(c.row_value),
        Val::Num(c.col_value),
        Val::Text(o.verdict_name().to_string()),
        period_val(o),
    ];
    row.extend(o.amplitude.iter().map(|&a| Val::finite(a)));
    row.push(Val::opt(o.mle_per_s));
    extra.push_cells(&mut row, o);
    vec![vec![row]]
}

/// The summary of a finished sweep in `dir`: the ride metrics' or the verdicts'.
pub fn write_summary(
    dir: &std::path::Path,
    identity: &serde_json::Value,
) -> Result<serde_json::Value> {
    if super::ride_sweep::is_metric_sweep(identity) {
        return super::ride_sweep::write_map_summary(dir, identity);
    }
    ridechaos::sweep::map::write_summary(dir, identity)
}
