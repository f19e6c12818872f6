//! `bifurcation`: the stroboscopic samples of some coordinates against one parameter
//! stepped over a grid, with a verdict per parameter value; and the summary of a finished
//! sweep (its figure and the verdict per point), read back from the sweep's CSV files one
//! line at a time, so that memory stays bounded whatever the sweep's size.
//!
//! Writes `bifurcation.csv` (`param, coord, value`: one row per Poincare sample, points in
//! visiting order, a point's coordinates in `--coord` order), `points.csv` (one row per
//! parameter value, in visiting order), `bifurcation.png` and `manifest.json`.

use std::io::BufRead;
use std::path::Path;

use anyhow::{anyhow, Result};
use ridechaos_core::sweep::{GridOptions, Point, PointOutcome, Sweep, SweepMode};
use ridechaos_io::{Rows, Val};
use ridechaos_models::vehicle::{Coord, VehicleTask};
use ridechaos_plot::{Colormap, DensityPanel, FigureSpec};
use serde_json::{json, Value};

use super::staged::{self, Stage, Staged, Watch};
use super::{
    build_grid, check_param, check_points, file_spec, forcing_periods, identity_coords, names,
    parallelism, param_label, parse_coords, period_val, ExtraColumns, LineRequest,
};
use crate::limits::check_sweep_work;
use crate::output::Figure;
use crate::setup::{Setup, SimOptions};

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

/// What a finished verdict sweep reports: the verdict per point and the model's degrees of
/// freedom.
pub struct Summary {
    pub points: Vec<PointSummary>,
    pub dof: usize,
}

/// Runs the verdict sweep `request` into its output folder (`out/bifurcation` by default).
pub fn run(
    sim: &SimOptions,
    request: &LineRequest,
    watch: &mut dyn Watch,
) -> Result<Staged<Summary>> {
    let setup = Setup::from_options(sim)?;
    let axis = &request.axis;
    let options = &request.options;
    check_param(&axis.param, "--param")?;
    let vehicle = setup.sweep_vehicle()?;
    options.require_coords()?;
    let coords = parse_coords(&options.coord, &vehicle)?;
    let grid = build_grid(axis.from, axis.to, axis.step, &GridOptions::DEFAULT)?;
    check_points(
        &setup.params,
        grid.values().map(|v| vec![(axis.param.as_str(), v)]),
        "--from/--to",
    )?;
    let shard = options.shard()?;
    let (mode, direction) = (request.mode, request.direction);
    let sweep = Sweep::new(grid, direction, mode)
        .with_parallelism(parallelism(setup.threads)?)
        .with_shard(shard)
        .map_err(|e| crate::bad_input(e.to_string()))?;
    let max_step = options.max_step(f64::INFINITY)?;
    let settings = setup.point_settings(max_step, options.lyapunov, 0.0, 0.0);
    let periods_s = forcing_periods(
        &setup.params,
        &[(&axis.param, grid.from()), (&axis.param, grid.last())],
    );
    check_sweep_work(&setup, &settings, &periods_s, sweep.total(), coords.len())?;
    let mut identity = json!({
        "command": "bifurcation",
        "param": axis.param,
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
    let task = VehicleTask::new(
        setup.params,
        setup.seats,
        vec![axis.param.clone()],
        coords.clone(),
        settings.clone(),
        vehicle.dof(),
    )
    .with_tyre_contact(setup.road.tyre_contact);
    let extra = ExtraColumns::of(&task);
    let files = [
        file_spec("bifurcation.csv", names(&SAMPLES_HEADER)),
        file_spec("points.csv", extra.header(&POINTS_HEADER)),
    ];
    let stage = Stage {
        part: "sweep",
        files: &files,
        keep_state: mode == SweepMode::Continuation,
        max_points: options.max_points,
    };
    let format = |p: &Point, o: &PointOutcome| point_rows(p, o, &coords, &extra);
    let dof = vehicle.dof();
    staged::run(
        staging,
        &sweep,
        &task,
        &stage,
        &format,
        watch,
        |dir| {
            Ok(Summary {
                points: write_summary(dir, &identity, options.figure)?,
                dof,
            })
        },
        setup.manifest_info(&settings, &identity),
    )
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

/// The summary of a finished sweep in `dir` (figure drawn): the ride metrics' or the
/// verdicts'.
pub fn summarise(dir: &Path, identity: &Value, figure: Figure) -> Result<Value> {
    if super::ride::is_metric_sweep(identity) {
        return super::ride::write_bifurcation_summary(dir, identity, figure);
    }
    let points = write_summary(dir, identity, figure)?;
    Ok(json!({ "points": points }))
}

/// Most samples per coordinate the figure is drawn from; a longer sweep is thinned to
/// every k-th sample (in file order).
const FIGURE_SAMPLES: usize = 2_000_000;

/// Calls `each` with the cells of the `columns` (found by name in the header) of every data
/// line of the CSV file `dir/name`, read one line at a time.
fn for_each_row(
    dir: &Path,
    name: &str,
    columns: &[&str],
    mut each: impl FnMut(&[&str]) -> Result<()>,
) -> Result<()> {
    let path = dir.join(name);
    let file =
        std::fs::File::open(&path).map_err(|e| anyhow!("cannot read {}: {e}", path.display()))?;
    let mut lines = std::io::BufReader::new(file).lines();
    let head = lines.next().transpose()?.unwrap_or_default();
    let header: Vec<&str> = head.split(',').collect();
    let index: Vec<usize> = columns
        .iter()
        .map(|c| {
            header
                .iter()
                .position(|h| h == c)
                .ok_or_else(|| anyhow!("{}: no column `{c}` in {head}", path.display()))
        })
        .collect::<Result<_>>()?;
    for (n, line) in lines.enumerate() {
        let line = line?;
        let cells: Vec<&str> = line.split(',').collect();
        if cells.len() != header.len() {
            return Err(anyhow!(
                "{} line {}: {} cells, expected {}",
                path.display(),
                n + 2,
                cells.len(),
                header.len()
            ));
        }
        let picked: Vec<&str> = index.iter().map(|&i| cells[i]).collect();
        each(&picked)?;
    }
    Ok(())
}

/// A number cell of a row read by [`for_each_row`].
fn number(cell: &str) -> Result<f64> {
    ridechaos_io::parse_f64(cell).ok_or_else(|| anyhow!("`{cell}` is not a number"))
}

/// One point of the summary: a compact record rather than a JSON tree (a JSON object per
/// point would cost about a kilobyte), with its fields in the order of a sorted JSON object.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PointSummary {
    /// The parameter value.
    pub param: f64,
    /// Its period in forcing periods, when periodic.
    pub period: Option<u64>,
    /// Its verdict.
    pub verdict: String,
}

/// Draw `bifurcation.png` or `.svg` from the finished CSV files in `dir` unless `figure` is
/// none; returns one summary per point. The figure is drawn from at most 2,000,000 samples
/// per coordinate (`FIGURE_SAMPLES`).
pub fn write_summary(dir: &Path, identity: &Value, figure: Figure) -> Result<Vec<PointSummary>> {
    let mut list: Vec<PointSummary> = Vec::new();
    for_each_row(
        dir,
        "points.csv",
        &["param", "verdict", "period"],
        |cells| {
            let period = match cells[2] {
                "" => None,
                k => Some(number(k)? as u64),
            };
            list.push(PointSummary {
                param: number(cells[0])?,
                period,
                verdict: cells[1].to_string(),
            });
            Ok(())
        },
    )?;
    let Some(figure_path) = figure.in_folder(dir, "bifurcation") else {
        return Ok(list);
    };

    let coords = identity_coords(identity);
    let param = identity["param"].as_str().unwrap_or("param");
    // Samples per coordinate, known from the settings: one per kept period and point.
    let points = identity["grid"]["count"].as_u64().unwrap_or(0) as usize;
    let kept = identity["point"]["kept_periods"]
        .as_u64()
        .unwrap_or(1)
        .max(1) as usize;
    let stride = points.saturating_mul(kept).div_ceil(FIGURE_SAMPLES).max(1);
    let mut seen = vec![0usize; coords.len()];
    let mut series: Vec<(Vec<f64>, Vec<f64>)> = vec![(Vec::new(), Vec::new()); coords.len()];
    for_each_row(
        dir,
        "bifurcation.csv",
        &["param", "coord", "value"],
        |cells| {
            if let Some(k) = coords.iter().position(|c| c == cells[1]) {
                if seen[k].is_multiple_of(stride) {
                    series[k].0.push(number(cells[0])?);
                    series[k].1.push(number(cells[2])?);
                }
                seen[k] += 1;
            }
            Ok(())
        },
    )?;
    let labels: Vec<String> = coords
        .iter()
        .map(|c| format!("{c} ({})", Coord::unit(c)))
        .collect();
    let panels: Vec<DensityPanel<'_>> = series
        .iter()
        .zip(&labels)
        .filter(|((xs, _), _)| !xs.is_empty())
        .map(|((xs, ys), label)| DensityPanel {
            y_label: label,
            x: xs,
            y: ys,
        })
        .collect();
    if !panels.is_empty() {
        let columns = if panels.len() > 2 { 2 } else { 1 };
        let rows = panels.len().div_ceil(columns) as u32;
        let spec = FigureSpec::new(
            figure_path,
            format!("Bifurcation diagram against {param}"),
            param_label(param),
            "",
        )
        .with_size(1000 * columns as u32, (320 * rows + 120).max(700));
        ridechaos_plot::bifurcation(&spec, &panels, columns, Colormap::Grey)?;
    }
    Ok(list)
}
