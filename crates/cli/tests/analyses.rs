//! The analysis commands (poincare, spectrum, autocorr, lyapunov, classify, modes) checked
//! against systems with known answers, their output folders and their bad-input errors.

use std::path::Path;

use serde_json::Value;

mod common;

use common::{assert_manifest_lists_every_file, bad_input, json, ridechaos};

fn number(v: &Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("`{key}` is not a number in {v}"))
}

/// The CSV header of `path`, split at commas.
fn header(path: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let first = text.lines().next().expect("a header line");
    first.split(',').map(str::to_string).collect()
}

fn assert_png(path: &Path) {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(
        bytes.starts_with(b"\x89PNG\r\n\x1a\n"),
        "{} is not a PNG",
        path.display()
    );
}

#[test]
fn lorenz_exponents_match_the_published_values() {
    // Sprott (2003): 0.9056, 0, -14.5723 per second.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("l");
    let v = json(&[
        "lyapunov",
        "--system",
        "lorenz",
        "--spectrum",
        "3",
        "--no-figure",
        "--out",
        out.to_str().unwrap(),
    ]);
    let e: Vec<f64> = v["exponents_per_s"]
        .as_array()
        .expect("an array")
        .iter()
        .map(|x| x.as_f64().expect("a number"))
        .collect();
    assert_eq!(e.len(), 3);
    assert!(
        (e[0] - 0.9056).abs() <= 0.02 * 0.9056,
        "lambda_1 = {}",
        e[0]
    );
    assert!(e[1].abs() <= 0.02, "lambda_2 = {}", e[1]);
    assert!(
        (e[2] + 14.5723).abs() <= 0.02 * 14.5723,
        "lambda_3 = {}",
        e[2]
    );
    // The sum is the divergence -(sigma + 1 + beta) exactly, up to the estimate's error.
    let sum: f64 = e.iter().sum();
    assert!((sum + 13.6667).abs() < 0.05, "sum {sum}");
    assert!((number(&v, "mle_per_s") - e[0]).abs() < 1e-12);
    assert!(v["converged"].is_boolean());
    assert!(number(&v, "standard_error_per_s") > 0.0);
}

#[test]
fn forced_linear_oscillator_is_periodic_with_its_damping_exponent() {
    // Defaults zeta = 0.1, omega_n = 1: both exponents are -zeta omega_n = -0.1 1/s.
    let v = json(&["classify", "--system", "forced-linear"]);
    assert_eq!(v["verdict"], "periodic", "{v}");
    assert_eq!(v["period"], 1);
    let mle = number(&v, "mle_per_s");
    assert!((mle + 0.1).abs() < 0.005, "mle {mle}");
    assert!(v["evidence"].is_object());
    assert!(number(&v, "elapsed_s") >= 0.0);
    // A stiffer, more damped oscillator: -zeta omega_n = -0.3 * 2.
    let v = json(&[
        "classify",
        "--system",
        "forced-linear",
        "--set",
        "zeta=0.3",
        "--set",
        "omega_n=2",
    ]);
    assert_eq!(v["verdict"], "periodic", "{v}");
    let mle = number(&v, "mle_per_s");
    assert!((mle + 0.6).abs() < 0.03, "mle {mle}");
}

#[test]
fn two_frequency_forcing_is_undetermined_with_its_reason() {
    // The linear oscillator forced at two incommensurate frequencies: its section is a
    // dense closed curve but its exponent is -zeta omega_n = -0.1 1/s (the second forcing
    // phase is no state), so it is neither a torus with a zero exponent nor a confirmed
    // periodic orbit: no verdict, and the reason says why.
    let v = json(&["classify", "--system", "torus"]);
    assert_eq!(v["verdict"], "undetermined", "{v}");
    assert!(v["period"].is_null());
    let reason = v["reason"].as_str().expect("a reason");
    assert!(reason.contains("SE below zero"), "{reason}");
    assert!(v["advice"].as_str().unwrap().contains("--transient"));
    let mle = number(&v, "mle_per_s");
    assert!((mle + 0.1).abs() < 0.01, "mle {mle}");
}

#[test]
fn double_well_duffing_is_chaotic_at_gamma_half_and_period_two_at_0_28() {
    let v = json(&["classify", "--system", "duffing"]);
    assert_eq!(v["verdict"], "chaotic", "{v}");
    assert!(number(&v, "mle_per_s") > 0.0);
    let v = json(&["classify", "--system", "duffing", "--set", "gamma=0.28"]);
    assert_eq!(v["verdict"], "periodic", "{v}");
    assert_eq!(v["period"], 2, "{v}");
    // Two exponents summing to -delta = -0.3, both negative on a stable orbit.
    let mle = number(&v, "mle_per_s");
    assert!(mle < 0.0 && mle > -0.3, "mle {mle}");
}

#[test]
fn stiff_seat_and_soft_front_suspension_give_period_one() {
    // The paper's figure 19 case.
    let v = json(&["classify", "--set", "k_b=25000", "--set", "k_sf=50000"]);
    assert_eq!(v["verdict"], "periodic", "{v}");
    assert_eq!(v["period"], 1, "{v}");
    assert!(number(&v, "mle_per_s") < 0.0);
}

#[test]
fn classify_without_out_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = ridechaos()
        .current_dir(dir.path())
        .args(["classify", "--system", "forced-linear", "--no-lyapunov"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("verdict: periodic (period 1)"), "{stdout}");
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}

#[test]
fn forced_linear_spectrum_peaks_at_the_forcing_frequency() {
    // omega = 0.8 rad/s: f = 0.8 / (2 pi) Hz.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("s");
    let v = json(&[
        "spectrum",
        "--system",
        "forced-linear",
        "--out",
        out.to_str().unwrap(),
    ]);
    let forcing = 0.8 / (2.0 * std::f64::consts::PI);
    let resolution = number(&v, "resolution_hz");
    assert!((number(&v, "forcing_hz") - forcing).abs() < 1e-12);
    assert!((number(&v, "peak_hz") - forcing).abs() < resolution, "{v}");
    assert_eq!(v["significant_lines"], 1, "{v}");
    // Welch over shorter segments: the same peak within its coarser resolution.
    let v = json(&[
        "spectrum",
        "--system",
        "forced-linear",
        "--method",
        "welch",
        "--segment",
        "1024",
        "--no-figure",
        "--out",
        dir.path().join("w").to_str().unwrap(),
    ]);
    assert!(
        (number(&v, "peak_hz") - forcing).abs() < number(&v, "resolution_hz"),
        "{v}"
    );
}

/// Each command's folder: its CSV with the contract columns, its figure and a manifest that
/// lists every file with its size and hash.
#[test]
fn every_command_writes_its_csv_figure_and_manifest() {
    let dir = tempfile::tempdir().unwrap();
    let short = ["--transient", "50", "--periods", "100"];
    let cases: [(&str, &[&str], &str, &[&str]); 6] = [
        (
            "poincare",
            &[],
            "poincare.csv",
            &["n", "t", "z_a", "z_s", "zu_rr_dot"],
        ),
        ("spectrum", &[], "spectrum.csv", &["freq_hz", "power_db"]),
        ("autocorr", &[], "autocorr.csv", &["lag_s", "r"]),
        (
            "lyapunov",
            &["--check"],
            "lyapunov.csv",
            &["t", "mle_per_s", "mle_two_trajectory_per_s"],
        ),
        ("modes", &[], "modes.csv", &["t", "z_s", "theta", "phi"]),
        ("classify", &[], "classification.json", &[]),
    ];
    for (command, extra, data, columns) in cases {
        let out = dir.path().join(command);
        let status = ridechaos()
            .arg(command)
            .args(short)
            .args(extra)
            .args(["--out", out.to_str().unwrap()])
            .output()
            .unwrap();
        assert!(
            status.status.success(),
            "{command}: {}",
            String::from_utf8_lossy(&status.stderr)
        );
        let stem = if command == "classify" {
            "classify"
        } else {
            command
        };
        assert_png(&out.join(format!("{stem}.png")));
        assert_manifest_lists_every_file(&out);
        if columns.is_empty() {
            let c: Value = serde_json::from_slice(&std::fs::read(out.join(data)).unwrap()).unwrap();
            assert!(c["verdict"].is_string(), "{c}");
            continue;
        }
        let found = header(&out.join(data));
        for column in columns {
            assert!(
                found.iter().any(|c| c == column),
                "{command}: {column} not in {found:?}"
            );
        }
        if command == "spectrum" || command == "autocorr" {
            assert_eq!(found.len(), 2, "{command}: {found:?}");
        }
    }
    // The vehicle's poincare.csv: n, t and every coordinate and velocity (11 DOF).
    assert_eq!(
        header(&dir.path().join("poincare/poincare.csv")).len(),
        2 + 22
    );
}

#[test]
fn lyapunov_spectrum_columns_and_svg_figures() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("l");
    let v = json(&[
        "lyapunov",
        "--system",
        "duffing",
        "--spectrum",
        "2",
        "--periods",
        "100",
        "--figure-format",
        "svg",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(
        header(&out.join("lyapunov.csv")),
        ["t", "mle_per_s", "lambda_1", "lambda_2"]
    );
    // The divergence of the Duffing flow is -delta = -0.3.
    let e = v["exponents_per_s"].as_array().unwrap();
    let sum = e[0].as_f64().unwrap() + e[1].as_f64().unwrap();
    assert!((sum + 0.3).abs() < 0.01, "sum {sum}");
    let svg = std::fs::read_to_string(out.join("lyapunov.svg")).unwrap();
    assert!(svg.contains("<svg"));
    assert!(!out.join("lyapunov.png").exists());
}

#[test]
fn poincare_counts_the_points_of_a_period_two_orbit() {
    let dir = tempfile::tempdir().unwrap();
    let v = json(&[
        "poincare",
        "--system",
        "duffing",
        "--set",
        "gamma=0.28",
        "--no-figure",
        "--out",
        dir.path().join("p").to_str().unwrap(),
    ]);
    assert_eq!(v["period"], 2, "{v}");
    assert_eq!(v["distinct_points"], 2, "{v}");
    assert_eq!(v["points"], 501);
    assert!(!dir.path().join("p/poincare.png").exists());
}

#[test]
fn autocorr_of_a_sine_never_decorrelates() {
    let dir = tempfile::tempdir().unwrap();
    let v = json(&[
        "autocorr",
        "--system",
        "forced-linear",
        "--no-figure",
        "--out",
        dir.path().join("a").to_str().unwrap(),
    ]);
    // A steady sine: R = (1 - k/N) cos(omega lag), first zero at a quarter period.
    assert!(v["decorrelation_time_s"].is_null(), "{v}");
    let quarter = 0.25 * 2.0 * std::f64::consts::PI / 0.8;
    let zero = number(&v, "first_zero_crossing_s");
    assert!(
        (zero - quarter).abs() < 0.15,
        "zero {zero}, expected {quarter}"
    );
}

#[test]
fn bad_inputs_exit_2_and_leave_no_folder() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x");
    let o = out.to_str().unwrap();
    bad_input(
        &["poincare", "--coord", "nope", "--out", o],
        "--coord",
        Some(&out),
    );
    bad_input(
        &[
            "spectrum", "--system", "lorenz", "--coord", "z_s", "--out", o,
        ],
        "--coord",
        Some(&out),
    );
    bad_input(
        &["classify", "--system", "nope", "--out", o],
        "--system",
        Some(&out),
    );
    bad_input(
        &["autocorr", "--set", "nope=1", "--out", o],
        "--set",
        Some(&out),
    );
    bad_input(
        &[
            "lyapunov", "--system", "duffing", "--set", "nope=1", "--out", o,
        ],
        "nope",
        Some(&out),
    );
    bad_input(
        &[
            "lyapunov",
            "--system",
            "lorenz",
            "--spectrum",
            "4",
            "--out",
            o,
        ],
        "--spectrum",
        Some(&out),
    );
    bad_input(
        &["modes", "--system", "torus", "--out", o],
        "--system",
        Some(&out),
    );
    bad_input(
        &["autocorr", "--max-lag", "1e9", "--out", o],
        "--max-lag",
        Some(&out),
    );
    bad_input(&["spectrum", "--out", "/proc/x"], "--out", None);
    assert!(!Path::new("/proc/x").exists());
    // The message lists the valid coordinates.
    let output = ridechaos()
        .args([
            "poincare", "--system", "duffing", "--coord", "y", "--out", o,
        ])
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&output.stderr).contains("x, v"));
}
