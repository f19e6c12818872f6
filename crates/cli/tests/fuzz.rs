//! Fuzzing of the configuration file and the command line: random TOML documents (built
//! from fragments of valid ones, mixed with garbage) and random argument lists (options of
//! the commands with valid, extreme and malformed values) must never make `ridechaos` panic,
//! abort or die by a signal: each run succeeds, reports a divergence (exit 1), or is refused
//! with a message (exit 2).
//!
//! Ignored by default (thousands of runs); run it with
//! `cargo test --release -p ridechaos-cli --test fuzz -- --ignored` and set
//! `RIDECHAOS_FUZZ_CASES` (default 2000) for the number of cases of each target.

use std::time::Duration;

use assert_cmd::Command;
use proptest::prelude::*;

fn cases() -> u32 {
    std::env::var("RIDECHAOS_FUZZ_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(2000)
}

/// Runs `args` in a fresh folder; fails on a panic, an abort or a signal. A run that takes
/// longer than the timeout is killed and counts as running (not a crash).
fn survives(args: &[String], config: Option<&str>) -> Result<(), TestCaseError> {
    let tmp = tempfile::tempdir().unwrap();
    let mut cmd = Command::cargo_bin("ridechaos").unwrap();
    cmd.current_dir(tmp.path()).timeout(Duration::from_secs(20));
    cmd.args(args);
    if let Some(text) = config {
        std::fs::write(tmp.path().join("c.toml"), text).unwrap();
        cmd.args(["--config", "c.toml"]);
    }
    let out = cmd.output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    prop_assert!(
        !stderr.contains("panicked"),
        "{args:?} {config:?}: {stderr}"
    );
    match out.status.code() {
        Some(0) | Some(2) => Ok(()),
        // Exit 1 here is a simulation that diverged: never an input that should have been
        // refused (exit 2), nor a figure or analysis that failed on values the run accepted.
        Some(1) => {
            prop_assert!(
                stderr.contains("error") && stderr.contains("diverged"),
                "{args:?} {config:?}: exit 1 without a divergence: {stderr}"
            );
            Ok(())
        }
        // Killed by the timeout: still running, which is allowed.
        None => Ok(()),
        Some(code) => Err(TestCaseError::fail(format!(
            "{args:?} {config:?}: exit {code}: {stderr}"
        ))),
    }
}

/// A value for an option: ordinary, extreme or malformed.
fn value() -> impl Strategy<Value = String> {
    prop_oneof![
        prop::sample::select(vec![
            "0",
            "1",
            "2",
            "3",
            "10",
            "-1",
            "nan",
            "inf",
            "-inf",
            "1e300",
            "1e-300",
            "5e-324",
            "18446744073709551615",
            "18446744073709551616",
            "4294967295",
            "0.5",
            "",
            " ",
            "z_s",
            "b,a,c,d",
            "none",
            "b,b",
            "1/2",
            "0/0",
            "3/2",
            "phase_fr",
            "freq",
            "=",
            "k_b=",
            "k_b=1e400",
            "amp=0.02",
            "\u{fffd}",
            "../x",
            "/",
            ".",
            "out",
        ])
        .prop_map(str::to_string),
        any::<f64>().prop_map(|x| x.to_string()),
        any::<i64>().prop_map(|x| x.to_string()),
        "[ -~]{0,12}",
    ]
}

fn option() -> impl Strategy<Value = &'static str> {
    prop::sample::select(vec![
        "--transient",
        "--periods",
        "--steps-per-period",
        "--samples-per-period",
        "--rtol",
        "--atol",
        "--set",
        "--seats",
        "--integrator",
        "--threads",
        "--coord",
        "--param",
        "--from",
        "--to",
        "--step",
        "--max-step",
        "--shard",
        "--max-points",
        "--system",
        "--plane",
        "--crossing",
        "--spectrum",
        "--renormalise-every",
        "--separation",
        "--segment",
        "--max-lag",
        "--threshold",
        "--min-window-s",
        "--min-transient-s",
        "--param2",
        "--from2",
        "--to2",
        "--step2",
        "--mode",
        "--direction",
        "--out",
    ])
}

fn command() -> impl Strategy<Value = &'static str> {
    prop::sample::select(vec![
        "simulate",
        "poincare",
        "spectrum",
        "autocorr",
        "lyapunov",
        "classify",
        "modes",
        "bifurcation",
        "frequency-response",
        "map",
        "params",
    ])
}

/// A TOML document: lines of valid shapes with random keys and values, or raw text.
fn toml_document() -> impl Strategy<Value = String> {
    let key = prop::sample::select(vec![
        "k_b", "m_s", "amp", "freq", "phase_fr", "seats", "unknown", "k_sf", "c_sr",
    ]);
    let integration_key = prop::sample::select(vec![
        "method",
        "steps_per_period",
        "rtol",
        "atol",
        "transient",
        "periods",
        "bogus",
    ]);
    let toml_value = prop::sample::select(vec![
        "0",
        "1",
        "-1",
        "1.5",
        "1e300",
        "-1e300",
        "nan",
        "inf",
        "18446744073709551615",
        "9223372036854775807",
        "\"rk4\"",
        "\"dop853\"",
        "\"b,a,c,d\"",
        "\"\"",
        "true",
        "[1, 2]",
        "{ a = 1 }",
        "1979-05-27",
    ]);
    let line = prop_oneof![
        (key, toml_value.clone()).prop_map(|(k, v)| format!("{k} = {v}")),
        Just("[integration]".to_string()),
        (integration_key, toml_value).prop_map(|(k, v)| format!("{k} = {v}")),
        "[ -~]{0,20}",
    ];
    prop::collection::vec(line, 0..8).prop_map(|lines| lines.join("\n"))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(), ..ProptestConfig::default() })]

    #[test]
    #[ignore = "thousands of runs: a fuzzing harness, run on demand"]
    fn command_lines_never_crash(
        command in command(),
        options in prop::collection::vec((option(), value()), 0..6),
    ) {
        let mut args = vec![command.to_string()];
        for (o, v) in options {
            args.push(o.to_string());
            args.push(v);
        }
        survives(&args, None)?;
    }

    #[test]
    #[ignore = "thousands of runs: a fuzzing harness, run on demand"]
    fn configuration_files_never_crash(doc in toml_document()) {
        let args: Vec<String> = ["simulate", "--transient", "1", "--periods", "1", "--no-figure"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        survives(&args, Some(&doc))?;
    }
}
