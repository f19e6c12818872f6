//! Units of the columns that the commands write to CSV files, for the manifests' `columns`.
//!
//! One source: coordinates and their rates take their unit from the model's [`Coord`]
//! metadata, parameters from [`Params::INFO`], and the analyses' own columns from the suffix
//! convention of their names (`_s`, `_hz`, `_per_s`, `_m`, `_rad`, `_db`).

use ridechaos_models::vehicle::{Coord, Params};

/// The unit of a CSV column called `name`: `""` for text, indices, counts and dimensionless
/// ratios; `"unit of coord"` where each row's value has the unit of its `coord` column.
pub fn column_unit(name: &str) -> String {
    if let Some(unit) = Coord::column_unit(name) {
        return unit;
    }
    if let Some(info) = Params::INFO.iter().find(|p| p.name == name) {
        return info.unit.to_string();
    }
    if let Some(seat) = name.strip_prefix("a_w_") {
        if seat.len() == 1 {
            return "m/s^2".to_string();
        }
    }
    let unit = match name {
        "t" | "lag_s" => "s",
        "freq_hz" => "Hz",
        "power_db" => "dB re (unit of the coordinate)^2/Hz",
        "param" | "param2" => "unit of the swept parameter",
        "value" | "amplitude" => "unit of coord",
        "weighted_rms" | "unweighted_rms" | "mtvv" => "m/s^2",
        "vdv" => "m/s^1.75",
        "travel_rms" | "travel_peak" => "m",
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
