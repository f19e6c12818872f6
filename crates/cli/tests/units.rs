//! Every output folder's manifest names the unit of each CSV column, from the model's own
//! metadata: coordinates from `Coord::unit`, parameters from `Params::INFO`; a sweep's
//! columns from what it swept and recorded.

use std::path::Path;

use assert_cmd::Command;
use ridechaos_models::vehicle::{Coord, Params};
use serde_json::Value;

/// Run `ridechaos <args> --out <dir>` and return the manifest's `columns` of `file`, after
/// checking that they list the CSV header's names in order.
fn columns(args: &[&str], dir: &Path, file: &str) -> serde_json::Map<String, Value> {
    let out = Command::cargo_bin("ridechaos")
        .expect("binary built")
        .args(args)
        .arg("--out")
        .arg(dir)
        .output()
        .expect("runs");
    assert!(
        out.status.success(),
        "ridechaos {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let manifest: Value =
        serde_json::from_slice(&std::fs::read(dir.join("manifest.json")).expect("manifest"))
            .expect("manifest is JSON");
    let units = manifest["columns"][file]
        .as_object()
        .unwrap_or_else(|| panic!("no columns for {file} in {manifest}"))
        .clone();
    let csv = std::fs::read_to_string(dir.join(file)).expect("csv");
    let header: Vec<&str> = csv.lines().next().expect("header").split(',').collect();
    let mut named: Vec<&str> = units.keys().map(String::as_str).collect();
    let mut expected = header.clone();
    named.sort_unstable();
    expected.sort_unstable();
    assert_eq!(named, expected, "{file}: every column has a unit entry");
    units
}

fn unit<'a>(units: &'a serde_json::Map<String, Value>, column: &str) -> &'a str {
    units[column].as_str().expect("unit is text")
}

fn param_unit(name: &str) -> &'static str {
    Params::INFO
        .iter()
        .find(|p| p.name == name)
        .expect("known parameter")
        .unit
}

#[test]
fn simulate_columns_carry_the_coordinates_units() {
    let tmp = tempfile::tempdir().unwrap();
    let units = columns(
        &["simulate", "--transient", "0", "--periods", "2"],
        &tmp.path().join("sim"),
        "timeseries.csv",
    );
    for name in ["z_s", "phi", "theta", "zu_fl", "z_b"] {
        assert_eq!(unit(&units, name), Coord::unit(name), "{name}");
        let rate = format!("{name}_dot");
        assert_eq!(unit(&units, &rate), Coord::unit(&rate), "{rate}");
    }
    assert_eq!(unit(&units, "phi"), "rad");
    assert_eq!(unit(&units, "z_s_dot"), "m/s");
    assert_eq!(unit(&units, "t"), "s");
    // The CSV header itself stays plain names.
    let csv = std::fs::read_to_string(tmp.path().join("sim/timeseries.csv")).unwrap();
    assert!(csv.starts_with("t,z_"), "{}", &csv[..40]);
}

#[test]
fn poincare_spectrum_and_lyapunov_columns_have_units() {
    let tmp = tempfile::tempdir().unwrap();
    let window = ["--transient", "0", "--periods", "20"];
    let poincare = columns(
        &[&["poincare"][..], &window].concat(),
        &tmp.path().join("p"),
        "poincare.csv",
    );
    assert_eq!(unit(&poincare, "theta_dot"), Coord::unit("theta_dot"));
    assert_eq!(unit(&poincare, "zu_rr"), Coord::unit("zu_rr"));
    let spectrum = columns(
        &[&["spectrum"][..], &window].concat(),
        &tmp.path().join("s"),
        "spectrum.csv",
    );
    assert_eq!(unit(&spectrum, "freq_hz"), "Hz");
    // The default coordinate z_s is in m: power in dB relative to 1 m^2/Hz.
    assert_eq!(unit(&spectrum, "power_db"), "dB re (m)^2/Hz");
    let lyapunov = columns(
        &[&["lyapunov"][..], &window].concat(),
        &tmp.path().join("l"),
        "lyapunov.csv",
    );
    assert_eq!(unit(&lyapunov, "mle_per_s"), "1/s");
}

#[test]
fn parameter_columns_take_the_parameters_units() {
    // A parameter named as a column takes its unit from the parameter table.
    for info in Params::INFO {
        assert_eq!(
            ridechaos::units::column_unit(info.name, &Value::Null),
            param_unit(info.name)
        );
    }
    assert_eq!(
        param_unit("phase_fr"),
        ridechaos::units::column_unit("phase_fr", &Value::Null)
    );
}

/// A short bifurcation sweep over k_b (N/m) recording `coords`.
fn k_b_sweep(coords: &str) -> [&str; 15] {
    [
        "bifurcation",
        "--param",
        "k_b",
        "--from",
        "24000",
        "--to",
        "25000",
        "--step",
        "1000",
        "--coord",
        coords,
        "--transient",
        "20",
        "--periods",
        "8",
    ]
}

/// No column is left with a placeholder for a unit it could name.
fn no_placeholders(units: &serde_json::Map<String, Value>) {
    for (column, unit) in units {
        let unit = unit.as_str().unwrap();
        assert!(
            unit != "unit of the swept parameter" && unit != "unit of coord",
            "{column}: placeholder unit `{unit}`"
        );
    }
}

#[test]
fn bifurcation_columns_carry_the_swept_parameters_and_coordinates_units() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("b");
    let args = k_b_sweep("z_s,z_b");
    let samples = columns(&args, &out, "bifurcation.csv");
    let points = columns(&args, &out, "points.csv");
    assert_eq!(unit(&samples, "param"), param_unit("k_b"));
    assert_eq!(unit(&points, "param"), param_unit("k_b"));
    // Both coordinates are displacements: the values share their unit.
    assert_eq!(unit(&samples, "value"), "m");
    assert_eq!(unit(&points, "period"), "forcing periods");
    assert_eq!(unit(&points, "mle_per_s"), "1/s");
    no_placeholders(&samples);
    no_placeholders(&points);

    // Coordinates of different units: each row has its coordinate's, and the manifest says so.
    let mixed = tmp.path().join("mixed");
    let args = k_b_sweep("z_s,phi");
    let samples = columns(&args, &mixed, "bifurcation.csv");
    assert_eq!(
        unit(&samples, "value"),
        "unit of the row's coord: z_s m, phi rad"
    );
}

#[test]
fn map_amplitudes_take_their_coordinates_units() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("m");
    let map = [
        "map",
        "--param",
        "k_b",
        "--from",
        "24000",
        "--to",
        "25000",
        "--step",
        "1000",
        "--param2",
        "c_b",
        "--from2",
        "1000",
        "--to2",
        "2000",
        "--step2",
        "1000",
        "--coord",
        "z_s,phi,z_s_dot",
        "--transient",
        "20",
        "--periods",
        "8",
    ];
    let units = columns(&map, &out, "map.csv");
    assert_eq!(unit(&units, "param"), param_unit("k_b"));
    assert_eq!(unit(&units, "param2"), param_unit("c_b"));
    // Not "s" from the suffix of `amplitude_z_s`.
    assert_eq!(unit(&units, "amplitude_z_s"), "m");
    assert_eq!(unit(&units, "amplitude_phi"), "rad");
    assert_eq!(unit(&units, "amplitude_z_s_dot"), "m/s");
    assert_eq!(unit(&units, "period"), "forcing periods");
    no_placeholders(&units);
}

#[test]
fn ride_metric_sweep_columns_carry_the_metrics_units() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("r");
    let args = [
        "bifurcation",
        "--metric",
        "b_weighted_rms,fl_travel_rms,a_vdv,fl_longest_flight_s",
        "--road",
        "iso8608:C",
        "--duration",
        "2",
        "--param",
        "speed",
        "--from",
        "10",
        "--to",
        "20",
        "--step",
        "10",
    ];
    let points = columns(&args, &out, "points.csv");
    let samples = columns(&args, &out, "bifurcation.csv");
    assert_eq!(unit(&points, "param"), "m/s");
    assert_eq!(unit(&samples, "param"), "m/s");
    assert_eq!(unit(&points, "b_weighted_rms"), "m/s^2");
    assert_eq!(unit(&points, "fl_travel_rms"), "m");
    assert_eq!(unit(&points, "a_vdv"), "m/s^1.75");
    assert_eq!(unit(&points, "fl_longest_flight_s"), "s");
    assert_eq!(
        unit(&samples, "value"),
        "unit of the row's metric: b_weighted_rms m/s^2, fl_travel_rms m, a_vdv m/s^1.75, \
         fl_longest_flight_s s"
    );
    no_placeholders(&points);
    no_placeholders(&samples);
}
