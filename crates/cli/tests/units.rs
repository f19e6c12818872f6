//! Every output folder's manifest names the unit of each CSV column, from the model's own
//! metadata: coordinates from `Coord::unit`, parameters from `Params::INFO`.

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
    assert!(unit(&spectrum, "power_db").starts_with("dB"));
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
            ridechaos::units::column_unit(info.name),
            param_unit(info.name)
        );
    }
    assert_eq!(
        param_unit("phase_fr"),
        ridechaos::units::column_unit("phase_fr")
    );
}
