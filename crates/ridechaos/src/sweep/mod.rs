//! What the sweeps share besides the engine: their limits, the checks of what they will
//! visit, reading back the tables of a finished sweep, and the summary (figure and
//! features) of each kind of sweep.

use std::fs;
use std::path::Path;

use anyhow::Result;
use ridechaos_core::sweep::{
    Direction, Grid, GridOptions, Parallelism, PointOutcome, Shard, ShardError, SweepMode,
    END_POINT_TOLERANCE,
};
use ridechaos_io::{format_f64, read_csv, CsvTable, FileSpec, Val};
use ridechaos_models::vehicle::{Coord, Params, Vehicle, VehicleTask};
use serde_json::Value;

use crate::bad_input;
use crate::output::Figure;

pub mod bifurcation;
pub mod frequency_response;
pub mod map;
pub mod merge;
pub mod ride;
pub mod staged;

/// The options every sweep command takes besides its grid.
#[derive(Debug, Clone, Default)]
pub struct SweepOptions {
    /// Coordinates to record (verdict sweeps).
    pub coord: Vec<String>,
    /// Also compute the maximal Lyapunov exponent at every point (a confirmed periodic
    /// orbit's from its Floquet multipliers).
    pub lyapunov: bool,
    /// Largest integration step (s); `None` for the command's default.
    pub max_step: Option<f64>,
    /// Continue the unfinished run from its staging folder.
    pub resume: bool,
    /// Compute only part `i/n` of the visiting order.
    pub shard: Option<String>,
    /// Stop after computing this many points.
    pub max_points: Option<usize>,
    /// The figure drawn from the finished data (a PNG by default, or none).
    pub figure: Figure,
}

impl SweepOptions {
    /// `coord` must name at least one coordinate (verdict sweeps).
    pub fn require_coords(&self) -> Result<()> {
        if self.coord.is_empty() {
            return Err(bad_input(
                "--coord NAME[,NAME...] is required: the coordinates whose section is recorded (or give --metric for a ride-metric sweep)",
            ));
        }
        Ok(())
    }

    /// The shard, validated.
    pub fn shard(&self) -> Result<Shard> {
        match &self.shard {
            None => Ok(Shard::WHOLE),
            Some(text) => text
                .parse()
                .map_err(|e: ShardError| bad_input(e.to_string())),
        }
    }

    /// The largest step (s), validated; `default` when not given.
    pub fn max_step(&self, default: f64) -> Result<f64> {
        match self.max_step {
            None => Ok(default),
            Some(h) if h.is_finite() && h > 0.0 => Ok(h),
            Some(h) => Err(bad_input(format!(
                "--max-step {h}: must be a positive number of seconds"
            ))),
        }
    }
}

/// One swept parameter: `param` from `from` to `to` by `step`.
#[derive(Debug, Clone)]
pub struct Axis {
    pub param: String,
    pub from: f64,
    pub to: f64,
    pub step: f64,
}

/// A one-parameter sweep (`bifurcation`).
#[derive(Debug, Clone)]
pub struct LineRequest {
    pub axis: Axis,
    pub mode: SweepMode,
    pub direction: Direction,
    pub options: SweepOptions,
}

/// A two-parameter sweep (`map`): rows step `rows`, columns `cols`.
#[derive(Debug, Clone)]
pub struct MapRequest {
    pub rows: Axis,
    pub cols: Axis,
    pub mode: SweepMode,
    /// The order of the columns within a row.
    pub direction: Direction,
    pub options: SweepOptions,
}

/// The options naming the column grid of a map.
pub const COLUMN_GRID: GridOptions = GridOptions {
    from: "--from2",
    to: "--to2",
    step: "--step2",
};

/// The worker threads, validated.
pub fn parallelism(threads: usize) -> Result<Parallelism> {
    Parallelism::new(threads).map_err(|e| bad_input(e.to_string()))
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

/// A CSV file's specification from its name and column names.
pub fn file_spec(name: &'static str, columns: impl IntoIterator<Item = String>) -> FileSpec {
    FileSpec {
        name,
        header: columns.into_iter().collect(),
    }
}

/// Column names as owned strings.
pub fn names(columns: &[&str]) -> Vec<String> {
    columns.iter().map(|s| s.to_string()).collect()
}

/// A map's two parameters must differ.
pub fn check_distinct(rows: &Axis, cols: &Axis) -> Result<()> {
    if rows.param == cols.param {
        return Err(bad_input(format!(
            "--param2 {}: must differ from --param",
            cols.param
        )));
    }
    Ok(())
}

/// The grid of a map's rows and columns, within [`MAX_SWEEP_POINTS`] cells.
pub fn map_grid(rows: &Axis, cols: &Axis) -> Result<ridechaos_core::sweep::Grid2> {
    let row_grid = build_grid(rows.from, rows.to, rows.step, &GridOptions::DEFAULT)?;
    let col_grid = build_grid(cols.from, cols.to, cols.step, &COLUMN_GRID)?;
    let grid =
        ridechaos_core::sweep::Grid2::new(row_grid, col_grid, &GridOptions::DEFAULT, &COLUMN_GRID)
            .map_err(|e| bad_input(e.to_string()))?;
    if grid.len() > MAX_SWEEP_POINTS {
        return Err(bad_input(format!(
            "the map would hold {} x {} cells, more than the limit of {MAX_SWEEP_POINTS}; \
             increase --step or --step2",
            row_grid.len(),
            col_grid.len()
        )));
    }
    Ok(grid)
}

/// The most points a 1-D sweep, or cells a map, may hold.
pub const MAX_SWEEP_POINTS: usize = 1_000_000;

/// Whether `key` is set in the `[integration]` table of the `--config` file (so that a
/// command-specific default must not override it).
pub fn config_sets(config: Option<&Path>, key: &str) -> bool {
    let Some(path) = config else { return false };
    let Ok(text) = fs::read_to_string(path) else {
        return false;
    };
    let Ok(doc) = toml::from_str::<toml::Table>(&text) else {
        return false;
    };
    doc.get("integration")
        .and_then(|t| t.as_table())
        .is_some_and(|t| t.contains_key(key))
}

/// The coordinates of `--coord`, checked against the model.
pub fn parse_coords(names: &[String], vehicle: &Vehicle) -> Result<Vec<Coord>> {
    let mut coords: Vec<Coord> = Vec::new();
    for name in names.iter().map(|n| n.trim()) {
        let index = vehicle.index_of(name).ok_or_else(|| {
            bad_input(format!(
                "--coord {name}: not a coordinate of this {}-DOF model (it has {})",
                vehicle.dof(),
                vehicle.state_names().join(", ")
            ))
        })?;
        if coords.iter().any(|c| c.name == name) {
            return Err(bad_input(format!("--coord {name}: given twice")));
        }
        coords.push(Coord {
            name: name.to_string(),
            index,
        });
    }
    if coords.is_empty() {
        return Err(bad_input("--coord: name at least one coordinate, e.g. z_s"));
    }
    Ok(coords)
}

/// The unit of a parameter, from [`Params::INFO`].
pub fn param_unit(name: &str) -> &'static str {
    match name {
        "speed" => "m/s",
        "road_gd" => "m^3",
        _ => Params::INFO
            .iter()
            .find(|i| i.name == name)
            .map_or("-", |i| i.unit),
    }
}

/// `name (unit)` for an axis label.
pub fn param_label(name: &str) -> String {
    format!("{name} ({})", param_unit(name))
}

/// Check that `name` is a parameter; errors name `option`.
pub fn check_param(name: &str, option: &str) -> Result<()> {
    Params::default()
        .get(name)
        .map(|_| ())
        .map_err(|e| bad_input(format!("{option} {name}: {e}")))
}

/// The grid of `from..=to` by `step`, within [`MAX_SWEEP_POINTS`], with distinct values.
pub fn build_grid(from: f64, to: f64, step: f64, options: &GridOptions) -> Result<Grid> {
    let grid = Grid::with_options(from, to, step, options).map_err(|e| bad_input(e.to_string()))?;
    if grid.len() > MAX_SWEEP_POINTS {
        return Err(bad_input(format!(
            "the range would hold {} points, more than the limit of {MAX_SWEEP_POINTS}; \
             increase {} or narrow the range",
            grid.len(),
            options.step
        )));
    }
    let n = grid.len();
    // Neighbouring values must be distinct floats (rows are grouped by value in `merge`).
    if n > 1 && (grid.value(1) <= grid.value(0) || grid.value(n - 1) <= grid.value(n - 2)) {
        return Err(bad_input(format!(
            "{} {step} is too small for the values near {} to differ",
            options.step,
            grid.last()
        )));
    }
    Ok(grid)
}

/// The grid options naming an array of values (the Python bindings' `values`).
const VALUES_GRID: GridOptions = GridOptions {
    from: "values[0]",
    to: "values[-1]",
    step: "the spacing of values",
};

/// The grid whose points are `values`: finite, ascending and evenly spaced, that is
/// `values[i] = values[0] + i * step` with `step = (values[n-1] - values[0]) / (n - 1)`,
/// each within [`END_POINT_TOLERANCE`] of a step (plus the rounding of the values
/// themselves). The grid's points are `values[0] + i * step`. Errors name the rule broken.
pub fn grid_of_values(values: &[f64]) -> Result<Grid> {
    let Some((&first, &last)) = values.first().zip(values.last()) else {
        return Err(bad_input("values: give at least one value"));
    };
    for (i, &v) in values.iter().enumerate() {
        if !v.is_finite() {
            return Err(bad_input(format!(
                "values[{i}] = {v}: the values must be finite"
            )));
        }
        if i > 0 && v <= values[i - 1] {
            return Err(bad_input(format!(
                "values[{i}] = {} is not above values[{}] = {}: the values must be \
                 ascending",
                format_f64(v),
                i - 1,
                format_f64(values[i - 1])
            )));
        }
    }
    let intervals = values.len().saturating_sub(1);
    let step = if intervals == 0 {
        1.0
    } else {
        (last - first) / intervals as f64
    };
    for (i, &v) in values.iter().enumerate() {
        let expected = first + i as f64 * step;
        let slack = END_POINT_TOLERANCE * step + 4.0 * f64::EPSILON * v.abs().max(expected.abs());
        if (v - expected).abs() > slack {
            return Err(bad_input(format!(
                "values[{i}] = {} is not values[0] + {i} * {}: the values must be evenly \
                 spaced",
                format_f64(v),
                format_f64(step)
            )));
        }
    }
    let grid = build_grid(first, last, step, &VALUES_GRID)?;
    debug_assert_eq!(grid.len(), values.len());
    Ok(grid)
}

/// Check every parameter set a sweep will visit; `values` yields `(name, value)` lists.
pub fn check_points<'a>(
    base: &Params,
    points: impl Iterator<Item = Vec<(&'a str, f64)>>,
    options: &str,
) -> Result<()> {
    for assignments in points {
        let mut p = *base;
        for &(name, value) in &assignments {
            p.set(name, value)
                .map_err(|e| bad_input(format!("{options}: {e}")))?;
        }
        if let Err(e) = p.validate() {
            let at: Vec<String> = assignments
                .iter()
                .map(|(n, v)| format!("{n} = {}", format_f64(*v)))
                .collect();
            return Err(bad_input(format!(
                "{options}: the range reaches {}, where {e}; narrow the range",
                at.join(", ")
            )));
        }
    }
    Ok(())
}

/// The columns a verdict sweep's task adds to its per-point table (`points.csv`,
/// `map.csv`) after the standard ones: [`VehicleTask::extra_columns`], e.g. the contact
/// statistics under the unilateral tyre law; none under the bilateral law, whose tables keep
/// their bytes. Every writer assembles its header and cells here.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ExtraColumns(Vec<String>);

impl ExtraColumns {
    /// The extra columns of `task`.
    pub fn of(task: &VehicleTask) -> ExtraColumns {
        ExtraColumns(task.extra_columns())
    }

    /// The header `leading`, then the extra columns.
    pub fn header(&self, leading: &[&str]) -> Vec<String> {
        leading
            .iter()
            .map(|s| s.to_string())
            .chain(self.0.iter().cloned())
            .collect()
    }

    /// Appends the outcome's extra values to `row`, empty cells where it has none (a
    /// diverged point) or a value is not finite.
    pub fn push_cells(&self, row: &mut Vec<Val>, outcome: &PointOutcome) {
        row.extend(
            (0..self.0.len()).map(|k| Val::finite(outcome.extra.get(k).map_or(f64::NAN, |v| *v))),
        );
    }
}

/// The values of a grid recorded in a sweep identity under `key` (`{from, step, count}`),
/// in grid order.
pub fn grid_axis(identity: &Value, key: &str) -> Vec<f64> {
    let g = &identity[key];
    let (from, step) = (
        g["from"].as_f64().unwrap_or(0.0),
        g["step"].as_f64().unwrap_or(1.0),
    );
    let count = g["count"].as_u64().unwrap_or(0) as usize;
    (0..count).map(|i| from + i as f64 * step).collect()
}

/// The period column of a verdict: the period, empty when not periodic.
pub fn period_val(outcome: &PointOutcome) -> Val {
    Val::opt(outcome.period.map(|k| k as f64))
}

/// Read a CSV file of a finished sweep.
pub fn read_table(dir: &Path, name: &str) -> Result<CsvTable> {
    Ok(read_csv(dir.join(name))?)
}

/// A column of numbers where empty cells are `None`.
pub fn optional_column(table: &CsvTable, name: &str) -> Result<Vec<Option<f64>>> {
    let col = table.column(name)?;
    (0..table.rows.len())
        .map(|r| {
            let text = table.text(r, col);
            if text.is_empty() {
                Ok(None)
            } else {
                Ok(Some(table.f64_at(r, col)?))
            }
        })
        .collect()
}

/// The coordinate names of a sweep identity.
pub fn identity_coords(identity: &Value) -> Vec<String> {
    identity["coords"]
        .as_array()
        .map(|a| {
            a.iter()
                .filter_map(|v| v.as_str().map(str::to_string))
                .collect()
        })
        .unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn refusal(values: &[f64]) -> String {
        format!("{:#}", grid_of_values(values).expect_err("refused"))
    }

    #[test]
    fn evenly_spaced_ascending_values_give_their_grid() {
        // numpy.linspace(0, 1, 11): steps of 0.1 up to rounding.
        let values: Vec<f64> = (0..=10).map(|i| i as f64 / 10.0).collect();
        let grid = grid_of_values(&values).unwrap();
        assert_eq!(grid.len(), 11);
        for (i, &v) in values.iter().enumerate() {
            assert!((grid.value(i) - v).abs() <= 1e-15, "{i}");
        }
        let one = grid_of_values(&[66.0]).unwrap();
        assert_eq!((one.len(), one.value(0).to_bits()), (1, 66.0_f64.to_bits()));
    }

    #[test]
    fn other_arrays_are_refused_naming_the_rule() {
        assert!(refusal(&[]).contains("at least one value"));
        assert!(refusal(&[0.0, f64::NAN]).contains("must be finite"));
        assert!(refusal(&[0.0, 2.0, 1.0]).contains("must be ascending"));
        assert!(refusal(&[0.0, 0.0]).contains("must be ascending"));
        assert!(refusal(&[0.0, 1.0, 3.0]).contains("must be evenly spaced"));
        // A step off by 1e-6 of itself is not rounding.
        assert!(refusal(&[0.0, 1.0, 2.000_001]).contains("must be evenly spaced"));
    }
}
