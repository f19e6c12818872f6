//! Properties of the command line over the space of windows, grids, counts, tolerances and
//! parameter values: every input either runs (exit 0, output free of NaN, verdicts from a
//! non-empty window), is reported as diverged (exit 1, saying so), or is refused (exit 2 with
//! one message). Never a panic, an abort or a signal.
//!
//! Each case runs the binary; the ranges keep accepted runs to a few milliseconds, and the
//! case count is small so the suite stays fast. `tests/fuzz.rs` explores the same edge with
//! many more cases (ignored by default).

use std::path::Path;
use std::process::Output;

use assert_cmd::Command;
use proptest::prelude::*;
use serde_json::Value;

/// What a run may end as.
fn check_outcome(args: &[String], out: &Output) -> Result<(), TestCaseError> {
    let stderr = String::from_utf8_lossy(&out.stderr);
    match out.status.code() {
        Some(0) => Ok(()),
        Some(1) => {
            prop_assert!(stderr.contains("diverged"), "{args:?}: exit 1: {stderr}");
            Ok(())
        }
        Some(2) => {
            prop_assert_eq!(
                stderr.matches("error").count().min(1),
                1,
                "{:?}: {}",
                args,
                stderr
            );
            prop_assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
            Ok(())
        }
        other => Err(TestCaseError::fail(format!(
            "{args:?}: exit {other:?} (a panic or a signal): {stderr}"
        ))),
    }
}

/// Owned copies of `args`.
fn strings(args: &[&str]) -> Vec<String> {
    args.iter().map(|s| s.to_string()).collect()
}

/// After a failed run in `dir`: nothing is left there, neither the output folder nor a
/// staging folder.
fn nothing_left(dir: &Path, args: &[String]) -> Result<(), TestCaseError> {
    let left: Vec<_> = std::fs::read_dir(dir).unwrap().collect();
    prop_assert!(left.is_empty(), "{:?}: a failed run left {:?}", args, left);
    Ok(())
}

/// A count: small ones that run, and extremes that must be refused.
fn count(small: std::ops::Range<u64>) -> impl Strategy<Value = String> {
    prop_oneof![
        4 => small.prop_map(|n| n.to_string()),
        1 => Just(u64::MAX.to_string()),
        1 => Just("1000000001".to_string()),
        1 => any::<u64>().prop_map(|n| n.to_string()),
        1 => Just("-1".to_string()),
    ]
}

/// A float option's text: ordinary values, and NaN, infinities, zero, negatives, extremes.
fn real(ordinary: std::ops::Range<f64>) -> impl Strategy<Value = String> {
    prop_oneof![
        4 => ordinary.prop_map(|x| x.to_string()),
        1 => prop::sample::select(vec![
            "nan", "inf", "-inf", "0", "-0", "-1", "1e300", "1e-300", "5e-324", "1e308",
        ])
        .prop_map(str::to_string),
    ]
}

/// Steps per period: small ones that run, and extremes.
fn steps(small: std::ops::Range<u64>) -> impl Strategy<Value = String> {
    prop_oneof![
        4 => small.prop_map(|n| n.to_string()),
        1 => prop::sample::select(vec!["0", "4294967295", "4294967296", "-1"])
            .prop_map(str::to_string),
    ]
}

/// Runs `args` in `dir`, killed after a minute (an accepted run here takes milliseconds).
fn ridechaos(dir: &Path, args: &[String]) -> Output {
    Command::cargo_bin("ridechaos")
        .unwrap()
        .current_dir(dir)
        .args(args)
        .timeout(std::time::Duration::from_secs(60))
        .output()
        .unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn simulate_runs_or_refuses(
        transient in count(0..3),
        periods in count(0..3),
        steps in steps(1..40),
        samples in count(0..8),
        set in prop::sample::select(vec!["amp", "k_b", "m_s", "freq", "c_sf", "phase_fr"]),
        value in real(0.0..2000.0),
        seats in prop::sample::select(vec!["b,a,c,d", "none", "b", "", "b,b", "e", "all"]),
    ) {
        let tmp = tempfile::tempdir().unwrap();
        let args: Vec<String> = strings(&[
            "simulate", "--transient", &transient, "--periods", &periods,
            "--steps-per-period", &steps, "--samples-per-period", &samples,
            "--set", &format!("{set}={value}"), "--seats", seats, "--no-figure",
            "--out", "run",
        ]);
        let out = ridechaos(tmp.path(), &args);
        check_outcome(&args, &out)?;
        let run = tmp.path().join("run");
        if out.status.success() {
            let csv = std::fs::read_to_string(run.join("timeseries.csv")).unwrap();
            prop_assert!(!csv.contains("nan") && !csv.contains("inf"), "{args:?}: NaN in output");
            let npy = ridechaos_io::read_npy(run.join("timeseries.npy")).unwrap();
            prop_assert_eq!(npy.rows, csv.lines().count() - 1);
        } else {
            nothing_left(tmp.path(), &args)?;
        }
    }

    /// The analyses and their figures over extreme parameter values: a value accepted is
    /// analysed and drawn, or the run is reported as diverged; never a failure of the
    /// figure or the analysis on what was accepted, nor a partial output.
    #[test]
    fn analyses_and_figures_run_or_refuse(
        command in prop::sample::select(vec!["spectrum", "poincare", "autocorr", "modes"]),
        set in prop::sample::select(vec![
            "amp", "freq", "phase_fr", "phase_lr", "k_usf", "n_sf", "c_a", "m_uf",
        ]),
        value in real(0.0..2000.0),
    ) {
        let tmp = tempfile::tempdir().unwrap();
        let args: Vec<String> = strings(&[
            command, "--transient", "1", "--periods", "24", "--steps-per-period", "20",
            "--set", &format!("{set}={value}"), "--out", "run",
        ]);
        let out = ridechaos(tmp.path(), &args);
        check_outcome(&args, &out)?;
        let run = tmp.path().join("run");
        if out.status.success() {
            let figures = std::fs::read_dir(&run)
                .unwrap()
                .filter(|e| e.as_ref().unwrap().path().extension().is_some_and(|x| x == "png"))
                .count();
            prop_assert!(figures >= 1, "{args:?}: no figure");
        } else {
            nothing_left(tmp.path(), &args)?;
        }
    }

    #[test]
    fn classify_never_gives_a_verdict_from_an_empty_window(
        transient in count(0..3),
        periods in count(0..40),
        steps in steps(4..30),
        no_lyapunov in any::<bool>(),
        system in prop::sample::select(vec!["vehicle", "duffing", "forced-linear", "lorenz"]),
    ) {
        let tmp = tempfile::tempdir().unwrap();
        let mut args: Vec<String> = strings(&[
            "classify", "--system", system, "--transient", &transient, "--periods", &periods,
            "--steps-per-period", &steps, "--json",
        ]);
        if no_lyapunov {
            args.push("--no-lyapunov".into());
        }
        let out = ridechaos(tmp.path(), &args);
        check_outcome(&args, &out)?;
        if out.status.success() {
            let summary: Value = serde_json::from_slice(&out.stdout).unwrap();
            let points = summary["evidence"]["section_points"].as_u64().unwrap_or(0);
            if summary["verdict"] != "diverged" {
                prop_assert!(points >= 2, "{args:?}: verdict from {points} section points");
            }
            if let Some(x) = summary["evidence"]["exponent"]["block_mean"].as_f64() {
                prop_assert!(x.is_finite(), "{args:?}: block mean {x}");
            }
            prop_assert!(summary["evidence"]["exponent"]["block_mean"].is_number()
                || summary["evidence"]["exponent"].is_null(), "{args:?}: {summary}");
        }
    }

    #[test]
    fn sweep_grids_run_or_refuse(
        from in real(-20.0..40.0),
        to in real(-20.0..40.0),
        step in real(-5.0..30.0),
        periods in count(0..3),
        max_step in prop::option::of(real(0.0..0.01)),
    ) {
        let tmp = tempfile::tempdir().unwrap();
        let mut args: Vec<String> = strings(&[
            "bifurcation", "--coord", "z_s", "--param", "phase_fr", "--from", &from, "--to", &to,
            "--step", &step, "--transient", "1", "--periods", &periods, "--steps-per-period",
            "20", "--out", "run", "--json",
        ]);
        if let Some(h) = &max_step {
            args.extend(["--max-step".to_string(), h.clone()]);
        }
        let out = ridechaos(tmp.path(), &args);
        check_outcome(&args, &out)?;
        if out.status.success() {
            let points = std::fs::read_to_string(tmp.path().join("run/points.csv")).unwrap();
            prop_assert!(points.lines().count() >= 2, "{args:?}: no points");
            prop_assert!(!points.contains("nan"), "{args:?}: NaN in points.csv");
        }
    }
}
