//! The summary of a finished bifurcation sweep: its figure and the verdict per point, read
//! back from the sweep's CSV files one line at a time, so that memory stays bounded
//! whatever the sweep's size.

use std::io::BufRead;
use std::path::Path;

use anyhow::{anyhow, Result};
use ridechaos_models::vehicle::Coord;
use ridechaos_plot::{Colormap, DensityPanel, FigureSpec};
use serde_json::Value;

use super::{identity_coords, param_label};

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

/// Draw `bifurcation.png` from the finished CSV files in `dir`; returns one summary per
/// point. The figure is drawn from at most [`FIGURE_SAMPLES`] samples per coordinate.
pub fn write_summary(dir: &Path, identity: &Value) -> Result<Vec<PointSummary>> {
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
            dir.join("bifurcation.png"),
            format!("Bifurcation diagram against {param}"),
            param_label(param),
            "",
        )
        .with_size(1000 * columns as u32, (320 * rows + 120).max(700));
        ridechaos_plot::bifurcation(&spec, &panels, columns, Colormap::Grey)?;
    }
    Ok(list)
}
