//! Sweeps of ride metrics: `bifurcation --metric NAMES` and `map --metric NAMES` step any
//! parameter (or the road's `speed` and `road_gd`) and write the named ride metrics of each
//! point, with the same streaming, resume and shards as the verdict sweeps.
//!
//! Files: bifurcation: `bifurcation.csv` (`param, metric, value`) and `points.csv` (`index,
//! param, <metric>...`); map: `map.csv` (`row, col, param, param2, <metric>...`). A
//! diverged point has empty metric cells and `diverged` in the `status` column.

use std::path::Path;

use anyhow::Result;
use ridechaos_core::simulation::Window;
use ridechaos_core::sweep::{Cell, GridOptions, MapSweep, Point, Sweep, SweepMode};
use ridechaos_io::{Rows, Val};
use ridechaos_models::vehicle::{
    metric_names, AnyRoad, Params, RideOutcome, RideTask, RoadBuilder,
};
use ridechaos_plot::{
    multi_panel, Axes, Colormap, Curve, FigureSpec, Heatmap, HeatmapValues, Panel,
};
use serde_json::{json, Value};

use super::staged::{self, Stage, Staged, Watch};
use super::{
    build_grid, check_distinct, file_spec, grid_axis, map_grid, names, parallelism, param_label,
    read_table, LineRequest, MapRequest,
};
use crate::bad_input;
use crate::output::Figure;
use crate::setup::{Setup, SimOptions};

/// The metric names of `--metric`, checked against the model's seats.
fn check_metrics(text: &str, setup: &Setup) -> Result<Vec<String>> {
    let letters: Vec<char> = setup
        .seat_letters()
        .iter()
        .filter_map(|s| s.chars().next())
        .collect();
    let known = metric_names(&letters);
    let metrics: Vec<String> = text.split(',').map(|s| s.trim().to_string()).collect();
    for m in &metrics {
        if !known.contains(m) {
            return Err(bad_input(format!(
                "--metric {m}: not a ride metric of this model; use one of {}",
                known.join(", ")
            )));
        }
    }
    Ok(metrics)
}

/// A swept name: a parameter, or a road value of [`crate::road::RoadSetup::sweepable`].
fn check_name(name: &str, option: &str, setup: &Setup) -> Result<()> {
    if Params::default().get(name).is_ok() || setup.road.sweepable().contains(&name) {
        return Ok(());
    }
    Err(bad_input(format!(
        "{option} {name}: unknown parameter (run `ridechaos params`){}",
        if setup.road.is_along_distance() {
            "; on this road `speed` (and `road_gd` with an ISO 8608 profile) can be swept too"
        } else {
            ""
        }
    )))
}

/// Every point's parameters must validate and its road build.
fn check_values(
    setup: &Setup,
    points: &[Vec<(String, f64)>],
    seconds: f64,
    option: &str,
) -> Result<()> {
    for assignments in points {
        let mut params = setup.params;
        let mut extra = Vec::new();
        for (name, value) in assignments {
            if params.set(name, *value).is_err() {
                extra.push((name.clone(), *value));
            }
        }
        let at: Vec<String> = assignments
            .iter()
            .map(|(n, v)| format!("{n} = {v}"))
            .collect();
        params.validate().map_err(|e| {
            bad_input(format!(
                "{option}: the range reaches {}, where {e}; narrow the range",
                at.join(", ")
            ))
        })?;
        setup
            .road
            .build_swept(&params, &extra, seconds)
            .map_err(|e| bad_input(format!("{option}: at {}: {e}", at.join(", "))))?;
    }
    Ok(())
}

/// The window: every step a sample.
fn window(setup: &Setup) -> Window {
    Window {
        transient_periods: setup.transient,
        kept_periods: setup.periods,
        samples_per_period: setup.steps_per_period(),
        max_step: f64::INFINITY,
    }
}

fn seconds(setup: &Setup) -> f64 {
    if setup.road.is_along_distance() {
        (setup.transient + setup.periods) as f64
    } else {
        0.0
    }
}

fn metric_cells(o: &RideOutcome, count: usize) -> Vec<Val> {
    match o {
        Some(values) => values.iter().map(|&v| Val::finite(v)).collect(),
        None => vec![Val::opt(None); count],
    }
}

fn status(o: &RideOutcome) -> Val {
    Val::Text(if o.is_some() { "ok" } else { "diverged" }.to_string())
}

/// Runs the ride-metric sweep `request` of the comma-separated `metrics` into its output
/// folder (`out/bifurcation` by default); the summary holds the points.
pub fn bifurcation(
    sim: &SimOptions,
    request: &LineRequest,
    metrics: &str,
    watch: &mut dyn Watch,
) -> Result<Staged<Value>> {
    let setup = Setup::from_options(sim)?;
    let metrics = check_metrics(metrics, &setup)?;
    let (axis, options) = (&request.axis, &request.options);
    check_name(&axis.param, "--param", &setup)?;
    let grid = build_grid(axis.from, axis.to, axis.step, &GridOptions::DEFAULT)?;
    let seconds = seconds(&setup);
    let points: Vec<Vec<(String, f64)>> = grid
        .values()
        .map(|v| vec![(axis.param.clone(), v)])
        .collect();
    check_values(&setup, &points, seconds, "--from/--to")?;
    let shard = options.shard()?;
    let (mode, direction) = (request.mode, request.direction);
    let sweep = Sweep::new(grid, direction, mode)
        .with_parallelism(parallelism(setup.threads)?)
        .with_shard(shard)
        .map_err(|e| bad_input(e.to_string()))?;
    let settings = setup.point_settings(f64::INFINITY, false, 0.0, 0.0);
    let identity = json!({
        "command": "bifurcation",
        "param": axis.param,
        "grid": {"from": grid.from(), "step": grid.step(), "count": grid.len()},
        "mode": mode,
        "direction": direction,
        "metrics": metrics,
        "coords": [],
        "parameters": setup.params_json(),
        "seats": setup.seat_letters(),
        "road": setup.road.json(),
        "point": settings.json(),
        "window": window(&setup),
        "shard": shard.to_string(),
    });
    let staging = match staged::open(
        sim.out.as_deref(),
        "bifurcation",
        &identity,
        options.resume,
        sim.force,
    )? {
        staged::Opened::Staging(staging) => staging,
        staged::Opened::AlreadyFinished(out) => return Ok(Staged::AlreadyFinished(out)),
    };
    let build = |p: &Params, extra: &[(String, f64)]| -> Result<AnyRoad, String> {
        setup.road.build_swept(p, extra, seconds)
    };
    let task = ride_task(&setup, vec![axis.param.clone()], &metrics, &build);
    let files = [
        file_spec("bifurcation.csv", names(&["param", "metric", "value"])),
        file_spec(
            "points.csv",
            names(&["index", "param", "status"])
                .into_iter()
                .chain(metrics.iter().cloned()),
        ),
    ];
    let stage = Stage {
        part: "sweep",
        files: &files,
        keep_state: mode == SweepMode::Continuation,
        max_points: options.max_points,
    };
    let format = |p: &Point, o: &RideOutcome| -> Vec<Rows> {
        let samples = match o {
            Some(values) => metrics
                .iter()
                .zip(values)
                .map(|(m, &v)| vec![Val::Num(p.value), Val::Text(m.clone()), Val::finite(v)])
                .collect(),
            None => Vec::new(),
        };
        let mut row = vec![Val::Num(p.index as f64), Val::Num(p.value), status(o)];
        row.extend(metric_cells(o, metrics.len()));
        vec![samples, vec![row]]
    };
    staged::run(
        staging,
        &sweep,
        &task,
        &stage,
        &format,
        watch,
        |dir| write_bifurcation_summary(dir, &identity, options.figure),
        setup.manifest_info(&settings, &identity),
    )
}

/// Runs the ride-metric map `request` of the comma-separated `metrics` into its output
/// folder (`out/map` by default); the summary holds the first metric's range.
pub fn map(
    sim: &SimOptions,
    request: &MapRequest,
    metrics: &str,
    watch: &mut dyn Watch,
) -> Result<Staged<Value>> {
    let setup = Setup::from_options(sim)?;
    let metrics = check_metrics(metrics, &setup)?;
    let (row_axis, col_axis, options) = (&request.rows, &request.cols, &request.options);
    check_name(&row_axis.param, "--param", &setup)?;
    check_name(&col_axis.param, "--param2", &setup)?;
    check_distinct(row_axis, col_axis)?;
    let grid = map_grid(row_axis, col_axis)?;
    let (rows, cols) = (*grid.rows(), *grid.cols());
    let seconds = seconds(&setup);
    let points: Vec<Vec<(String, f64)>> = rows
        .values()
        .flat_map(|r| cols.values().map(move |c| (r, c)))
        .map(|(r, c)| vec![(row_axis.param.clone(), r), (col_axis.param.clone(), c)])
        .collect();
    check_values(&setup, &points, seconds, "--from/--to/--from2/--to2")?;
    let shard = options.shard()?;
    let (mode, direction) = (request.mode, request.direction);
    let sweep = MapSweep::new(grid, direction, mode)
        .with_parallelism(parallelism(setup.threads)?)
        .with_shard(shard);
    let settings = setup.point_settings(f64::INFINITY, false, 0.0, 0.0);
    let identity = json!({
        "command": "map",
        "param": row_axis.param,
        "param2": col_axis.param,
        "grid": {"from": rows.from(), "step": rows.step(), "count": rows.len()},
        "grid2": {"from": cols.from(), "step": cols.step(), "count": cols.len()},
        "mode": mode,
        "direction": direction,
        "metrics": metrics,
        "coords": [],
        "parameters": setup.params_json(),
        "seats": setup.seat_letters(),
        "road": setup.road.json(),
        "point": settings.json(),
        "window": window(&setup),
        "shard": shard.to_string(),
    });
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
    let build = |p: &Params, extra: &[(String, f64)]| -> Result<AnyRoad, String> {
        setup.road.build_swept(p, extra, seconds)
    };
    let task = ride_task(
        &setup,
        vec![row_axis.param.clone(), col_axis.param.clone()],
        &metrics,
        &build,
    );
    let files = [file_spec(
        "map.csv",
        names(&["row", "col", "param", "param2", "status"])
            .into_iter()
            .chain(metrics.iter().cloned()),
    )];
    let stage = Stage {
        part: "map",
        files: &files,
        keep_state: mode == SweepMode::Continuation,
        max_points: options.max_points,
    };
    let format = |c: &Cell, o: &RideOutcome| -> Vec<Rows> {
        let mut row = vec![
            Val::Num(c.row as f64),
            Val::Num(c.col as f64),
            Val::Num(c.row_value),
            Val::Num(c.col_value),
            status(o),
        ];
        row.extend(metric_cells(o, metrics.len()));
        vec![vec![row]]
    };
    staged::run(
        staging,
        &sweep,
        &task,
        &stage,
        &format,
        watch,
        |dir| write_map_summary(dir, &identity, options.figure),
        setup.manifest_info(&settings, &identity),
    )
}

/// The task computing `metrics` at every point, with `names` swept and roads from `build`.
fn ride_task<'a>(
    setup: &Setup,
    names: Vec<String>,
    metrics: &[String],
    build: &'a RoadBuilder<'a>,
) -> RideTask<'a> {
    RideTask {
        base: setup.params,
        seats: setup.seats,
        names,
        metrics: metrics.to_vec(),
        road: build,
        tyre_contact: setup.road.tyre_contact,
        integrator: setup.integrator,
        window: window(setup),
    }
}

fn identity_metrics(identity: &Value) -> Vec<String> {
    identity["metrics"]
        .as_array()
        .into_iter()
        .flatten()
        .filter_map(|m| m.as_str().map(str::to_string))
        .collect()
}

/// Whether a sweep folder's identity is a ride-metric sweep.
pub fn is_metric_sweep(identity: &Value) -> bool {
    !identity_metrics(identity).is_empty()
}

/// Draw `bifurcation.png` or `.svg` (each metric against the parameter) unless `figure` is
/// none; returns the points.
pub fn write_bifurcation_summary(dir: &Path, identity: &Value, figure: Figure) -> Result<Value> {
    let metrics = identity_metrics(identity);
    let table = read_table(dir, "points.csv")?;
    let x = table.column_f64("param")?;
    let status = table.column_text("status")?;
    let mut columns = Vec::new();
    for m in &metrics {
        let text = table.column_text(m)?;
        columns.push(
            text.iter()
                .map(|v| v.parse::<f64>().unwrap_or(f64::NAN))
                .collect::<Vec<f64>>(),
        );
    }
    let list: Vec<Value> = (0..x.len())
        .map(|i| {
            let mut point = json!({"param": x[i], "status": status[i]});
            for (m, column) in metrics.iter().zip(&columns) {
                point[m] = if column[i].is_finite() {
                    json!(column[i])
                } else {
                    Value::Null
                };
            }
            point
        })
        .collect();
    if let Some(path) = figure.in_folder(dir, "bifurcation") {
        let param = identity["param"].as_str().unwrap_or("param");
        let panels: Vec<Panel> = metrics
            .iter()
            .zip(&columns)
            .map(|(m, y)| {
                Panel::time_series(
                    Axes::new(m.as_str(), param_label(param), m.as_str()),
                    &[Curve::new(m, &x, y)],
                )
            })
            .collect();
        let spec = FigureSpec::new(
            path,
            format!("Ride metrics against {param}"),
            param_label(param),
            "",
        )
        .with_size(1000, (320 * metrics.len() as u32 + 120).max(600));
        multi_panel(&spec, 1, &panels)?;
    }
    Ok(json!({ "points": list }))
}

/// Draw `map.png` or `.svg` (the first metric over the grid) unless `figure` is none;
/// returns its range.
pub fn write_map_summary(dir: &Path, identity: &Value, figure: Figure) -> Result<Value> {
    let metrics = identity_metrics(identity);
    let table = read_table(dir, "map.csv")?;
    let row = table.column_f64("row")?;
    let col = table.column_f64("col")?;
    let first = table.column_text(&metrics[0])?;
    let (y, x) = (grid_axis(identity, "grid"), grid_axis(identity, "grid2"));
    let mut cells = vec![f64::NAN; x.len() * y.len()];
    for r in 0..table.rows.len() {
        let (i, j) = (row[r] as usize, col[r] as usize);
        if i < y.len() && j < x.len() {
            cells[i * x.len() + j] = first[r].parse().unwrap_or(f64::NAN);
        }
    }
    let finite: Vec<f64> = cells.iter().copied().filter(|v| v.is_finite()).collect();
    let range = (
        finite.iter().copied().fold(f64::INFINITY, f64::min),
        finite.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    );
    if let Some(path) = figure.in_folder(dir, "map") {
        let param = identity["param"].as_str().unwrap_or("param");
        let param2 = identity["param2"].as_str().unwrap_or("param2");
        let spec = FigureSpec::new(
            path,
            format!("{} over {param} and {param2}", metrics[0]),
            param_label(param2),
            param_label(param),
        );
        let map = Heatmap {
            x: &x,
            y: &y,
            values: HeatmapValues::Continuous {
                cells: &cells,
                label: &metrics[0],
                colormap: Colormap::Viridis,
            },
        };
        ridechaos_plot::heatmap(&spec, &map)?;
    }
    Ok(json!({ "range": if finite.is_empty() { Value::Null } else { json!([range.0, range.1]) } }))
}
