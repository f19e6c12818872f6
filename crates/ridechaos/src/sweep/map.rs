//! The summary of a finished two-parameter map: its verdict figure and counts, read back
//! from `map.csv`.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::Result;
use ridechaos_plot::{Category, FigureSpec, Heatmap, HeatmapValues, PALETTE};
use serde_json::{json, Value};

use super::{identity_coords, optional_column, param_label, read_table};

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

/// Draw `map.png` from the finished `map.csv` in `dir`; returns the verdict counts.
pub fn write_summary(dir: &Path, identity: &Value) -> Result<Value> {
    let table = read_table(dir, "map.csv")?;
    let row = table.column_f64("row")?;
    let col = table.column_f64("col")?;
    let verdicts = table.column_text("verdict")?;
    let periods = optional_column(&table, "period")?;
    let axis = |key: &str| -> Vec<f64> {
        let g = &identity[key];
        let (from, step) = (
            g["from"].as_f64().unwrap_or(0.0),
            g["step"].as_f64().unwrap_or(1.0),
        );
        let count = g["count"].as_u64().unwrap_or(0) as usize;
        (0..count).map(|i| from + i as f64 * step).collect()
    };
    let y = axis("grid");
    let x = axis("grid2");
    let mut cells = vec![CATEGORIES.len(); x.len() * y.len()];
    let mut counts: BTreeMap<String, usize> = BTreeMap::new();
    for r in 0..table.rows.len() {
        let (i, j) = (row[r] as usize, col[r] as usize);
        if i < y.len() && j < x.len() {
            cells[i * x.len() + j] = category(verdicts[r], periods[r]);
        }
        *counts.entry(verdicts[r].to_string()).or_default() += 1;
    }
    let categories: Vec<Category<'_>> = CATEGORIES
        .iter()
        .zip(PALETTE.iter().cycle())
        .map(|(name, &colour)| Category { name, colour })
        .collect();
    let param = identity["param"].as_str().unwrap_or("param");
    let param2 = identity["param2"].as_str().unwrap_or("param2");
    let coords = identity_coords(identity);
    let spec = FigureSpec::new(
        dir.join("map.png"),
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
    Ok(json!({ "verdicts": counts }))
}
