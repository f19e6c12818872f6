//! Units of the columns that the commands write to CSV files, for the manifests' `columns`.
//!
//! One source: coordinates and their rates take their unit from the model's [`Coord`]
//! metadata, parameters from [`Params::INFO`], ride metrics from their names, and the
//! analyses' own columns from the suffix convention of their names (`_s`, `_hz`, `_per_s`,
//! `_m`, `_rad`, `_db`). Columns whose unit depends on what was run (a swept parameter, the
//! recorded coordinates) read it from the output's settings: a sweep's identity, or the
//! `extra` object of a manifest.

use ridechaos_models::vehicle::{Coord, Params};
use serde_json::Value;

use crate::sweep::param_unit;

/// The unit of the periods of a periodic motion (`period` columns).
pub const PERIOD_UNIT: &str = "forcing periods";

/// Seat (`a`-`d`, `body`) and wheel (`fl`, `fr`, `rl`, `rr`) prefixes of ride metrics.
const METRIC_PREFIXES: [&str; 9] = ["a", "b", "c", "d", "body", "fl", "fr", "rl", "rr"];

/// The unit of the ride metric `name` (`weighted_rms`, `vdv`...), unprefixed.
fn metric_unit(name: &str) -> Option<&'static str> {
    Some(match name {
        "weighted_rms" | "unweighted_rms" | "mtvv" => "m/s^2",
        "vdv" => "m/s^1.75",
        "travel_rms" | "travel_peak" => "m",
        "longest_flight_s" => "s",
        "crest_factor" | "dynamic_load_ratio" | "airborne_fraction" => "",
        _ => return None,
    })
}

/// The unit of a prefixed ride metric such as `b_weighted_rms` or `fl_travel_rms`.
fn prefixed_metric_unit(name: &str) -> Option<&'static str> {
    let (prefix, metric) = name.split_once('_')?;
    METRIC_PREFIXES
        .contains(&prefix)
        .then(|| metric_unit(metric))
        .flatten()
}

/// The unit of a recorded quantity: a coordinate (or rate) of the model, or a ride metric.
fn quantity_unit(name: &str) -> Option<String> {
    Coord::column_unit(name).or_else(|| prefixed_metric_unit(name).map(str::to_string))
}

/// The names listed under `key` in `context`.
fn listed(context: &Value, key: &str) -> Vec<String> {
    context[key]
        .as_array()
        .into_iter()
        .flatten()
        .filter_map(|v| v.as_str().map(str::to_string))
        .collect()
}

/// The unit of a long-format `value` or `amplitude` column: that of the recorded
/// coordinates (or metrics) when they share one; otherwise the convention that each row
/// has the unit of its `coord` (or `metric`), with the units listed.
fn recorded_unit(context: &Value) -> String {
    let (column, names) = match listed(context, "metrics") {
        metrics if !metrics.is_empty() => ("metric", metrics),
        _ => ("coord", listed(context, "coords")),
    };
    let units: Option<Vec<String>> = names.iter().map(|n| quantity_unit(n)).collect();
    match units {
        Some(units) if !units.is_empty() => {
            if units.iter().all(|u| *u == units[0]) {
                units[0].clone()
            } else {
                let each: Vec<String> = names
                    .iter()
                    .zip(&units)
                    .map(|(n, u)| format!("{n} {}", if u.is_empty() { "-" } else { u }))
                    .collect();
                format!("unit of the row's {column}: {}", each.join(", "))
            }
        }
        _ => format!("unit of the row's {column}"),
    }
}

/// The unit of a CSV column called `name` of an output run with the settings `context` (a
/// sweep's identity or a manifest's `extra`; `Value::Null` when there are none): `""` for
/// text, indices, counts and dimensionless ratios.
pub fn column_unit(name: &str, context: &Value) -> String {
    match name {
        "param" | "param2" => {
            return match context[name].as_str() {
                Some(param) => param_unit(param).to_string(),
                None => "unit of the swept parameter".to_string(),
            }
        }
        "value" | "amplitude" => return recorded_unit(context),
        "power_db" => {
            let base = context["coord"]
                .as_str()
                .and_then(Coord::column_unit)
                .unwrap_or_else(|| "unit of the coordinate".to_string());
            return format!("dB re ({base})^2/Hz");
        }
        "period" => return PERIOD_UNIT.to_string(),
        _ => {}
    }
    if let Some(unit) = quantity_unit(name) {
        return unit;
    }
    if let Some(coord) = name.strip_prefix("amplitude_") {
        if let Some(unit) = Coord::column_unit(coord) {
            return unit;
        }
    }
    if let Some(info) = Params::INFO.iter().find(|p| p.name == name) {
        return info.unit.to_string();
    }
    if let Some(seat) = name.strip_prefix("a_w_") {
        if seat.len() == 1 {
            return "m/s^2".to_string();
        }
    }
    if let Some(unit) = metric_unit(name) {
        return unit.to_string();
    }
    let unit = match name {
        "t" | "lag_s" => "s",
        "freq_hz" => "Hz",
        _ if name.starts_with("longest_flight_s_") => "s",
        _ if name.ends_with("_per_s") => "1/s",
        _ if name.ends_with("_hz") => "Hz",
        _ if name.ends_with("_db") => "dB",
        _ if name.ends_with("_rad") => "rad",
        _ if name.ends_with("_m") => "m",
        _ if name.ends_with("_s") => "s",
        _ => "",
    };
    unit.to_string()
}
