//! What the sweeps share besides the engine: their limits, the checks of what they will
//! visit, reading back the tables of a finished sweep, and the summary (figure and
//! features) of each kind of sweep.

use std::fs;
use std::path::Path;

use anyhow::Result;
use ridechaos_core::sweep::{Grid, GridOptions, PointOutcome};
use ridechaos_io::{format_f64, read_csv, CsvTable, Val};
use ridechaos_models::vehicle::{Coord, Params, Vehicle, VehicleTask};
use serde_json::Value;

use crate::bad_input;

pub mod bifurcation;
pub mod frequency_response;
pub mod map;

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
