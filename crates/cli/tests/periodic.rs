//! `orbit`, `continuation` and the grounded `classify` verdicts from the command line.

use serde_json::Value;

mod common;

use common::{bad_input, json};

#[test]
fn orbit_of_the_forced_linear_oscillator_has_the_analytic_multipliers() {
    // x'' + 0.2 x' + x = cos(0.8 t): eigenvalues -0.1 +- i sqrt(0.99), T = 2 pi / 0.8.
    let v = json(&["orbit", "--system", "forced-linear"]);
    assert_eq!(v["converged"], true);
    assert_eq!(v["period"], 1);
    assert_eq!(v["stable"], true);
    assert!(v["residual"].as_f64().unwrap() <= 1e-9);
    let t = 2.0 * std::f64::consts::PI / 0.8;
    let modulus = (-0.1 * t).exp();
    let angle = 0.99_f64.sqrt() * t;
    let m = v["multipliers"].as_array().unwrap();
    assert_eq!(m.len(), 2);
    for mu in m {
        let (re, im, abs) = (
            mu["re"].as_f64().unwrap(),
            mu["im"].as_f64().unwrap(),
            mu["abs"].as_f64().unwrap(),
        );
        assert!((abs - modulus).abs() < 1e-6, "{mu}");
        assert!((re - modulus * angle.cos()).abs() < 1e-6, "{mu}");
        assert!(
            (im.abs() - modulus * angle.sin().abs()).abs() < 1e-6,
            "{mu}"
        );
    }
    // The state by coordinate name: the steady state X cos(-phi) at t = 0.
    let x = v["state"]["x"].as_f64().unwrap();
    let (k, c) = (1.0 - 0.64, 0.2 * 0.8);
    let exact = (1.0 / f64::hypot(k, c)) * f64::atan2(c, k).cos();
    assert!((x - exact).abs() < 1e-6, "{x} vs {exact}");
}

#[test]
fn orbit_of_the_default_case_is_unstable_with_a_complex_pair_outside() {
    let v = json(&["orbit"]);
    assert_eq!(v["converged"], true);
    assert_eq!(v["stable"], false);
    let m = v["multipliers"].as_array().unwrap();
    assert_eq!(m.len(), 22);
    let abs: Vec<f64> = m.iter().map(|x| x["abs"].as_f64().unwrap()).collect();
    assert!(abs.windows(2).all(|w| w[0] >= w[1]), "sorted by modulus");
    assert!(abs[0] > 1.0 && abs[1] > 1.0 && abs[2] < 1.0);
    assert!(m[0]["im"].as_f64().unwrap().abs() > 1e-3);
    assert!(v["secondary_frequency_hz"].as_f64().unwrap() > 0.0);
}

#[test]
fn orbit_bad_input_and_a_start_that_does_not_converge() {
    bad_input(&["orbit", "--period", "0"], "--period", None);
    bad_input(&["orbit", "--system", "lorenz"], "autonomous", None);
    // One Newton iteration from the settled state does not reach the tolerance: a clear
    // `converged: false` with the residual.
    let v = json(&["orbit", "--max-iterations", "1"]);
    assert_eq!(v["converged"], false);
    assert_eq!(v["stable"], false);
    assert!(v["residual"].as_f64().unwrap() > 1e-9);
    assert!(v["failure"].is_string());
}

#[test]
fn continuation_bad_input_exits_2_without_a_folder() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("c");
    let out_s = out.to_str().unwrap();
    let base = ["continuation", "--out", out_s];
    let with = |extra: &[&'static str]| -> Vec<&str> {
        base.iter().copied().chain(extra.iter().copied()).collect()
    };
    bad_input(
        &with(&["--param", "no_such", "--from", "0", "--to", "1"]),
        "--param no_such",
        Some(&out),
    );
    bad_input(
        &with(&["--param", "phase_fr", "--from", "20", "--to", "20"]),
        "zero length",
        Some(&out),
    );
    bad_input(
        &with(&[
            "--param", "phase_fr", "--from", "0", "--to", "10", "--period", "0",
        ]),
        "--period",
        Some(&out),
    );
    bad_input(
        &with(&[
            "--param",
            "phase_fr",
            "--from",
            "0",
            "--to",
            "10",
            "--step=-1",
        ]),
        "--step",
        Some(&out),
    );
    bad_input(
        &with(&["--param", "m_s", "--from", "-5", "--to", "10"]),
        "m_s",
        Some(&out),
    );
}

#[test]
fn continuation_writes_its_branch_manifest_and_figure() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("c");
    let v = json(&[
        "continuation",
        "--seats",
        "none",
        "--param",
        "phase_fr",
        "--from",
        "270",
        "--to",
        "300",
        "--step",
        "1",
        "--with-sweep",
        "--transient",
        "100",
        "--periods",
        "20",
        "--out",
        out.to_str().unwrap(),
    ]);
    let points = v["points"].as_array().unwrap();
    assert!(points.len() >= 30);
    for p in points {
        assert!(p["param"].is_f64() && p["stable"].is_boolean());
        assert!(p["max_abs_multiplier"].is_f64());
    }
    // The 7-DOF period-1 orbit at 285 deg is the stable focus the classifier confirms.
    let near = points
        .iter()
        .min_by(|a, b| {
            let d = |p: &Value| (p["param"].as_f64().unwrap() - 285.0).abs();
            d(a).total_cmp(&d(b))
        })
        .unwrap();
    assert_eq!(near["stable"], true);
    let mu = near["max_abs_multiplier"].as_f64().unwrap();
    assert!((mu - 0.97).abs() < 0.01, "{mu}");
    let text = std::fs::read_to_string(out.join("branch.csv")).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    assert_eq!(&header[..4], &["branch", "period", "param", "z_s"]);
    assert!(header.contains(&"mu_abs_14") && header.last() == Some(&"stable"));
    assert_eq!(text.lines().count(), points.len() + 1);
    let manifest: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("manifest.json")).unwrap()).unwrap();
    assert!(manifest.to_string().contains("continuation"));
    let png = std::fs::read(out.join("continuation.png")).unwrap();
    assert!(png.starts_with(b"\x89PNG\r\n\x1a\n"));
}

#[test]
fn classify_calls_the_7_dof_case_at_phase_fr_51_chaotic() {
    let v = json(&["classify", "--seats", "none", "--set", "phase_fr=51"]);
    assert_eq!(v["verdict"], "chaotic");
    let e = &v["evidence"]["exponent"];
    assert_eq!(e["positive"], true);
}

#[test]
fn classify_and_lyapunov_report_the_same_exponent() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("lyapunov");
    let c = json(&["classify", "--periods", "300"]);
    let l = json(&[
        "lyapunov",
        "--periods",
        "300",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(
        c["mle_per_s"].as_f64().unwrap().to_bits(),
        l["mle_per_s"].as_f64().unwrap().to_bits()
    );
}

#[cfg(target_os = "linux")]
#[test]
fn continuation_shows_a_spinner_on_a_terminal_only() {
    let args = [
        "continuation",
        "--param",
        "phase_fr",
        "--from",
        "30",
        "--to",
        "34",
        "--step",
        "2",
        "--no-figure",
    ];
    let message = "following the period-1 orbits in phase_fr from 30 to 34 and their doublings";
    let shown = common::on_a_terminal(&args);
    assert!(shown.contains(message), "{shown}");
    assert!(shown.contains("elapsed"), "{shown}");
    assert!(shown.contains("period-1 branch"), "{shown}");
    // Neither with --json on a terminal, nor when stderr is not a terminal.
    let with_json = common::on_a_terminal(&[&args[..], &["--json"]].concat());
    assert!(!with_json.contains("following"), "{with_json}");
    let piped = common::ridechaos().args(args).output().expect("runs");
    assert!(piped.status.success());
    let stderr = String::from_utf8_lossy(&piped.stderr);
    assert!(
        !stderr.contains("following") && !stderr.contains("elapsed"),
        "{stderr}"
    );
}
