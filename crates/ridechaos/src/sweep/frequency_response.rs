//! The summary of a finished frequency response: jumps, hysteresis bands, the bands that are
//! not period-1 and the figure, read back from the sweep's CSV files.

use std::path::Path;

use anyhow::{anyhow, Result};
use ridechaos_core::sweep::jumps::{find_jumps, hysteresis_bands, Jump, Threshold};
use ridechaos_core::sweep::Direction;
use ridechaos_io::CsvWriter;
use ridechaos_models::vehicle::Coord;
use ridechaos_plot::{Axes, Curve, FigureSpec, FrequencyResponse, Panel};
use serde_json::{json, Value};

use super::{identity_coords, optional_column, read_table};

/// Columns of `jumps.csv`.
pub const JUMPS_HEADER: [&str; 6] = [
    "coord",
    "direction",
    "freq_before_hz",
    "freq_after_hz",
    "amplitude_before",
    "amplitude_after",
];

/// One sweep of one coordinate on the ascending grid.
struct Series {
    direction: Direction,
    freq: Vec<f64>,
    amplitude: Vec<f64>,
}

/// Find jumps and bands in the finished CSV files of `dir`, write `jumps.csv`,
/// `features.json` and `frequency_response.png`; returns the summary.
pub fn write_summary(dir: &Path, identity: &Value) -> Result<Value> {
    let threshold = Threshold {
        relative: identity["jump_threshold"]["relative"]
            .as_f64()
            .unwrap_or(0.1),
        absolute: identity["jump_threshold"]["absolute"]
            .as_f64()
            .unwrap_or(0.0),
    };
    let coords = identity_coords(identity);
    let table = read_table(dir, "frequency_response.csv")?;
    let freq = table.column_f64("freq_hz")?;
    let dirs = table.column_text("direction")?;
    let names = table.column_text("coord")?;
    let amps = optional_column(&table, "amplitude")?;
    let mut per_coord: Vec<Vec<Series>> = Vec::new();
    for coord in &coords {
        let mut list = Vec::new();
        for direction in [Direction::Up, Direction::Down] {
            let mut pairs: Vec<(f64, f64)> = (0..freq.len())
                .filter(|&r| names[r] == coord && dirs[r] == direction.name())
                .map(|r| (freq[r], amps[r].unwrap_or(f64::NAN)))
                .collect();
            if pairs.is_empty() {
                continue;
            }
            pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
            list.push(Series {
                direction,
                freq: pairs.iter().map(|p| p.0).collect(),
                amplitude: pairs.iter().map(|p| p.1).collect(),
            });
        }
        per_coord.push(list);
    }

    let mut jumps_csv = CsvWriter::create(dir.join("jumps.csv"), &JUMPS_HEADER)?;
    let mut all_jumps = Vec::new();
    let mut all_bands = Vec::new();
    let mut features = serde_json::Map::new();
    let mut plot_jumps: Vec<(Vec<ridechaos_plot::Jump>, Vec<ridechaos_plot::Jump>)> = Vec::new();
    for (coord, series) in coords.iter().zip(&per_coord) {
        let mut entry = serde_json::Map::new();
        let mut marks = (Vec::new(), Vec::new());
        for s in series {
            let jumps: Vec<Jump> = find_jumps(&s.freq, &s.amplitude, s.direction, &threshold)
                .map_err(|e| anyhow!("{e}"))?;
            for j in &jumps {
                jumps_csv.write_row(&[
                    coord.as_str().into(),
                    j.direction.name().into(),
                    j.frequency_before.into(),
                    j.frequency_after.into(),
                    j.amplitude_before.into(),
                    j.amplitude_after.into(),
                ])?;
                all_jumps.push(json!({
                    "coord": coord,
                    "direction": j.direction,
                    "freq_before_hz": j.frequency_before,
                    "freq_after_hz": j.frequency_after,
                    "amplitude_before": j.amplitude_before,
                    "amplitude_after": j.amplitude_after,
                }));
                let mark = ridechaos_plot::Jump {
                    x: j.frequency(),
                    from: j.amplitude_before,
                    to: j.amplitude_after,
                };
                match s.direction {
                    Direction::Up => marks.0.push(mark),
                    Direction::Down => marks.1.push(mark),
                }
            }
            entry.insert(format!("jumps_{}", s.direction.name()), json!(jumps));
        }
        if let [up, down] = &series[..] {
            let bands = hysteresis_bands(&up.freq, &up.amplitude, &down.amplitude, &threshold)
                .map_err(|e| anyhow!("{e}"))?;
            for b in &bands {
                all_bands.push(json!({
                    "coord": coord,
                    "freq_low_hz": b.frequency_low,
                    "freq_high_hz": b.frequency_high,
                    "max_difference": b.max_difference,
                }));
            }
            entry.insert("hysteresis_bands".into(), json!(bands));
        }
        features.insert(coord.clone(), Value::Object(entry));
        plot_jumps.push(marks);
    }
    jumps_csv.finish()?;
    let irregular = non_period_one_bands(dir)?;
    let summary = json!({
        "jumps": all_jumps,
        "hysteresis_bands": all_bands,
        "non_period_1_bands": irregular,
    });
    let file = json!({
        "threshold": threshold,
        "coords": features,
        "non_period_1_bands": irregular,
    });
    ridechaos_io::write_atomic(
        dir.join("features.json"),
        format!("{}\n", serde_json::to_string_pretty(&file)?).as_bytes(),
    )?;
    draw(dir, &coords, &per_coord, &plot_jumps)?;
    Ok(summary)
}

/// Maximal runs of grid points, per direction, where the motion is not period-1.
fn non_period_one_bands(dir: &Path) -> Result<Vec<Value>> {
    let table = read_table(dir, "points.csv")?;
    let freq = table.column_f64("freq_hz")?;
    let dirs = table.column_text("direction")?;
    let verdicts = table.column_text("verdict")?;
    let periods = optional_column(&table, "period")?;
    let mut bands = Vec::new();
    for direction in ["up", "down"] {
        let mut rows: Vec<usize> = (0..freq.len()).filter(|&r| dirs[r] == direction).collect();
        rows.sort_by(|&a, &b| freq[a].total_cmp(&freq[b]));
        let mut start: Option<usize> = None;
        let mut last = 0;
        for &r in &rows {
            let regular = verdicts[r] == "periodic" && periods[r] == Some(1.0)
                || verdicts[r] == "equilibrium";
            if regular {
                if let Some(s) = start.take() {
                    bands.push(band(
                        direction, freq[s], freq[last], &verdicts, &rows, s, last,
                    ));
                }
            } else if start.is_none() {
                start = Some(r);
            }
            last = r;
        }
        if let Some(s) = start {
            bands.push(band(
                direction, freq[s], freq[last], &verdicts, &rows, s, last,
            ));
        }
    }
    Ok(bands)
}

fn band(
    direction: &str,
    low: f64,
    high: f64,
    verdicts: &[&str],
    rows: &[usize],
    first: usize,
    last: usize,
) -> Value {
    let from = rows.iter().position(|&r| r == first).unwrap_or(0);
    let to = rows.iter().position(|&r| r == last).unwrap_or(from);
    let mut kinds: Vec<&str> = rows[from..=to].iter().map(|&r| verdicts[r]).collect();
    kinds.sort_unstable();
    kinds.dedup();
    json!({"direction": direction, "freq_low_hz": low, "freq_high_hz": high, "verdicts": kinds})
}

fn draw(
    dir: &Path,
    coords: &[String],
    per_coord: &[Vec<Series>],
    jumps: &[(Vec<ridechaos_plot::Jump>, Vec<ridechaos_plot::Jump>)],
) -> Result<()> {
    let labels: Vec<String> = coords
        .iter()
        .map(|c| format!("max |{c}| ({})", Coord::unit(c)))
        .collect();
    let mut panels = Vec::new();
    for ((coord, series), (marks, label)) in
        coords.iter().zip(per_coord).zip(jumps.iter().zip(&labels))
    {
        let curve = |d: Direction| {
            series
                .iter()
                .find(|s| s.direction == d && s.amplitude.iter().any(|a| a.is_finite()))
                .map(|s| Curve::new(d.name(), &s.freq, &s.amplitude))
        };
        let response = FrequencyResponse {
            up: curve(Direction::Up),
            down: curve(Direction::Down),
            up_jumps: &marks.0,
            down_jumps: &marks.1,
        };
        if response.up.is_none() && response.down.is_none() {
            continue;
        }
        panels.push(Panel::frequency_response(
            Axes::new(coord.as_str(), "f (Hz)", label.as_str()),
            &response,
        ));
    }
    if panels.is_empty() {
        return Ok(());
    }
    let columns = if panels.len() > 2 { 2 } else { 1 };
    let rows = panels.len().div_ceil(columns) as u32;
    let spec = FigureSpec::new(
        dir.join("frequency_response.png"),
        "Frequency response",
        "f (Hz)",
        "",
    )
    .with_size(1000 * columns as u32, (350 * rows + 100).max(700));
    ridechaos_plot::multi_panel(&spec, columns, &panels)?;
    Ok(())
}
