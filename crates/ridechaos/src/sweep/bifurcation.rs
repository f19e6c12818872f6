//! The summary of a finished bifurcation sweep: its figure and the verdict per point, read
//! back from the sweep's CSV files.

use std::path::Path;

use anyhow::Result;
use ridechaos_models::vehicle::Coord;
use ridechaos_plot::{Colormap, DensityPanel, FigureSpec};
use serde_json::{json, Value};

use super::{identity_coords, optional_column, param_label, read_table};

/// Draw `bifurcation.png` from the finished CSV files in `dir`; returns the summary
/// (`{"points": [{"param", "verdict", "period"}...]}`).
pub fn write_summary(dir: &Path, identity: &Value) -> Result<Value> {
    let points = read_table(dir, "points.csv")?;
    let params = points.column_f64("param")?;
    let verdicts = points.column_text("verdict")?;
    let periods = optional_column(&points, "period")?;
    let list: Vec<Value> = params
        .iter()
        .zip(&verdicts)
        .zip(&periods)
        .map(|((p, v), k)| json!({"param": p, "verdict": v, "period": k.map(|k| k as u64)}))
        .collect();

    let samples = read_table(dir, "bifurcation.csv")?;
    let x = samples.column_f64("param")?;
    let names = samples.column_text("coord")?;
    let y = samples.column_f64("value")?;
    let coords = identity_coords(identity);
    let param = identity["param"].as_str().unwrap_or("param");
    let mut series: Vec<(Vec<f64>, Vec<f64>)> = vec![(Vec::new(), Vec::new()); coords.len()];
    for ((&xi, name), &yi) in x.iter().zip(&names).zip(&y) {
        if let Some(k) = coords.iter().position(|c| c == name) {
            series[k].0.push(xi);
            series[k].1.push(yi);
        }
    }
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
    Ok(json!({ "points": list }))
}
