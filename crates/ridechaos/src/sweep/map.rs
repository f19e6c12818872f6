//! `map`: the verdict, period and amplitudes over a grid of two parameters; and the
//! summary of a finished map (its verdict figure and counts), read back from `map.csv`.
//!
//! Rows of the map step `--param`, columns `--param2`. Writes `map.csv` (`row, col, param,
//! param2, verdict, period, amplitude_<coord>..., mle_per_s`: one row per cell, rows
//! ascending and the columns of each row in `--direction`), `map.png` (the verdicts) and
//! `manifest.json`.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::Result;
use ridechaos_core::sweep::{Cell, MapSweep, PointOutcome, SweepMode};
use ridechaos_io::{Rows, Val};
use ridechaos_models::vehicle::VehicleTask;
use ridechaos_plot::{Category, FigureSpec, Heatmap, HeatmapValues, PALETTE};
use serde_json::{json, Value};

use super::staged::{self, Stage, Staged, Watch};
use super::{
    check_distinct, check_param, check_points, file_spec, forcing_periods, grid_axis,
    identity_coords, map_grid, optional_column, parallelism, param_label, parse_coords, period_val,
    read_table, ExtraColumns, MapRequest,
};
use crate::limits::check_sweep_work;
use crate::output::Figure;
use crate::setup::{Setup, SimOptions};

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

/// Runs the verdict map `request` into its output folder (`out/map` by default); the
/// summary holds the verdict counts.
pub fn run(sim: &SimOptions, request: &MapRequest, watch: &mut dyn Watch) -> Result<Staged<Value>> {
    let setup = Setup::from_options(sim)?;
    let (row_axis, col_axis) = (&request.rows, &request.cols);
    let options = &request.options;
    check_param(&row_axis.param, "--param")?;
    check_param(&col_axis.param, "--param2")?;
    check_distinct(row_axis, col_axis)?;
    let vehicle = setup.sweep_vehicle()?;
    options.require_coords()?;
    let coords = parse_coords(&options.coord, &vehicle)?;
    let grid = map_grid(row_axis, col_axis)?;
    let (rows, cols) = (*grid.rows(), *grid.cols());
    check_points(
        &setup.params,
        rows.values().flat_map(|r| {
            let (p, p2) = (row_axis.param.as_str(), col_axis.param.as_str());
            cols.values().map(move |c| vec![(p, r), (p2, c)])
        }),
        "--from/--to/--from2/--to2",
    )?;
    let shard = options.shard()?;
    let (mode, direction) = (request.mode, request.direction);
    let sweep = MapSweep::new(grid, direction, mode)
        .with_parallelism(parallelism(setup.threads)?)
        .with_shard(shard);
    let max_step = options.max_step(f64::INFINITY)?;
    let settings = setup.point_settings(max_step, options.lyapunov, 0.0, 0.0);
    let periods_s = forcing_periods(
        &setup.params,
        &[
            (&row_axis.param, rows.from()),
            (&row_axis.param, rows.last()),
            (&col_axis.param, cols.from()),
            (&col_axis.param, cols.last()),
        ],
    );
    check_sweep_work(&setup, &settings, &periods_s, grid.len(), 0)?;
    let names: Vec<String> = coords.iter().map(|c| c.name.clone()).collect();
    let mut identity = json!({
        "command": "map",
        "param": row_axis.param,
        "param2": col_axis.param,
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
    let staging = match staged::open(
        sim.out.as_deref(),
        "map",
        &identity,
        options.resume,
        sim.force,
    )? {
        staged::Opened::Staging(staging) => staging,
        staged::Opened::AlreadyFinished(out) => return Ok(Staged::AlreadyFinished(out)),
    };
    let task = VehicleTask::new(
        setup.params,
        setup.seats,
        vec![row_axis.param.clone(), col_axis.param.clone()],
        coords,
        settings.clone(),
        vehicle.dof(),
    )
    .with_tyre_contact(setup.road.tyre_contact);
    let extra = ExtraColumns::of(&task);
    let files = [file_spec("map.csv", map_header(&names, &extra))];
    let stage = Stage {
        part: "map",
        files: &files,
        keep_state: mode == SweepMode::Continuation,
        max_points: options.max_points,
    };
    staged::run(
        staging,
        &sweep,
        &task,
        &stage,
        &|c: &Cell, o: &PointOutcome| cell_rows(c, o, &extra),
        watch,
        |dir| write_summary(dir, &identity, options.figure),
        setup.manifest_info(&settings, &identity),
    )
}

/// The row of one cell (with the task's extra columns).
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

/// The summary of a finished map in `dir` (figure drawn): the ride metrics' or the
/// verdicts'.
pub fn summarise(dir: &Path, identity: &Value, figure: Figure) -> Result<Value> {
    if super::ride::is_metric_sweep(identity) {
        return super::ride::write_map_summary(dir, identity, figure);
    }
    write_summary(dir, identity, figure)
}

/// Categories of the verdict map.
const CATEGORIES: [&str; 8] = [
    "equilibrium",
    "period 1",
    "period 2",
    "period 3 or more",
    "quasi-periodic",
    "chaotic",
    "diverged",
    "undetermined",
];

fn category(verdict: &str, period: Option<f64>) -> usize {
    match (verdict, period) {
        ("equilibrium", _) => 0,
        ("periodic", Some(k)) if k <= 1.0 => 1,
        ("periodic", Some(k)) if k <= 2.0 => 2,
        ("periodic", _) => 3,
        ("quasi-periodic", _) => 4,
        ("chaotic", _) => 5,
        ("diverged", _) => 6,
        ("undetermined", _) => 7,
        _ => CATEGORIES.len(),
    }
}

/// Draw `map.png` or `.svg` from the finished `map.csv` in `dir` unless `figure` is none;
/// returns the verdict counts.
pub fn write_summary(dir: &Path, identity: &Value, figure: Figure) -> Result<Value> {
    let table = read_table(dir, "map.csv")?;
    let row = table.column_f64("row")?;
    let col = table.column_f64("col")?;
    let verdicts = table.column_text("verdict")?;
    let periods = optional_column(&table, "period")?;
    let y = grid_axis(identity, "grid");
    let x = grid_axis(identity, "grid2");
    let mut cells = vec![CATEGORIES.len(); x.len() * y.len()];
    let mut counts: BTreeMap<String, usize> = BTreeMap::new();
    for r in 0..table.rows.len() {
        let (i, j) = (row[r] as usize, col[r] as usize);
        if i < y.len() && j < x.len() {
            cells[i * x.len() + j] = category(verdicts[r], periods[r]);
        }
        *counts.entry(verdicts[r].to_string()).or_default() += 1;
    }
    if let Some(path) = figure.in_folder(dir, "map") {
        let categories: Vec<Category<'_>> = CATEGORIES
            .iter()
            .zip(PALETTE.iter().cycle())
            .map(|(name, &colour)| Category { name, colour })
            .collect();
        let param = identity["param"].as_str().unwrap_or("param");
        let param2 = identity["param2"].as_str().unwrap_or("param2");
        let coords = identity_coords(identity);
        let spec = FigureSpec::new(
            path,
            format!("Verdicts ({})", coords.join(", ")),
            param_label(param2),
            param_label(param),
        );
        let map = Heatmap {
            x: &x,
            y: &y,
            values: HeatmapValues::Categorical {
                cells: &cells,
                categories: &categories,
            },
        };
        ridechaos_plot::heatmap(&spec, &map)?;
    }
    Ok(json!({ "verdicts": counts }))
}
