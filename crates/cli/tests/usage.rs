//! What a new user meets first: the command list, shell completions, the example
//! configurations, and what `classify` says about the case it ran.

use std::path::{Path, PathBuf};

use serde_json::Value;

mod common;

use common::ridechaos;

fn stdout(args: &[&str]) -> String {
    let out = ridechaos().args(args).output().expect("runs");
    assert!(
        out.status.success(),
        "ridechaos {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).expect("UTF-8")
}

fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples")
}

#[test]
fn top_level_help_lists_every_command_with_a_line() {
    let help = stdout(&["--help"]);
    for command in [
        "params",
        "simulate",
        "poincare",
        "classify",
        "bifurcation",
        "frequency-response",
        "reproduce",
        "completions",
    ] {
        let line = help
            .lines()
            .find(|l| l.trim_start().starts_with(&format!("{command} ")))
            .unwrap_or_else(|| panic!("no line for {command} in:\n{help}"));
        assert!(line.split_whitespace().count() > 2, "{line}");
    }
}

#[test]
fn completions_name_the_commands_for_each_shell() {
    let bash = stdout(&["completions", "bash"]);
    assert!(bash.contains("_ridechaos()") && bash.contains("frequency-response"));
    let fish = stdout(&["completions", "fish"]);
    assert!(fish.contains("complete -c ridechaos") && fish.contains("bifurcation"));
    let zsh = stdout(&["completions", "zsh"]);
    assert!(zsh.starts_with("#compdef ridechaos"));
    let out = ridechaos().args(["completions", "cmd"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    // Each command's arguments are added only when it runs (deferred): the scripts still
    // complete them.
    for option in ["--samples-per-period", "--param", "--direction", "--figure"] {
        assert!(bash.contains(option) && zsh.contains(option), "{option}");
    }
}

#[test]
fn a_command_keeps_its_description_and_arguments_when_they_are_added_late() {
    let help = stdout(&["simulate", "--help"]);
    assert_eq!(
        help.lines().next(),
        Some("Integrate and record the time series of every coordinate and velocity")
    );
    assert!(help.contains("--samples-per-period") && help.contains("--accelerations"));
    // A misspelt option of a command is still named with its suggestion.
    let out = ridechaos()
        .args(["simulate", "--samples-per-perod", "2"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let message = String::from_utf8_lossy(&out.stderr);
    assert!(message.contains("--samples-per-period"), "{message}");
}

#[test]
fn every_example_configuration_is_valid() {
    let mut found = 0;
    for entry in std::fs::read_dir(examples()).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            found += 1;
            let config = path.to_str().unwrap();
            let text = stdout(&[
                "classify",
                "--config",
                config,
                "--transient",
                "5",
                "--periods",
                "200",
                "--no-lyapunov",
            ]);
            assert!(text.contains("verdict:"), "{config}: {text}");
        }
    }
    assert!(found >= 3, "{found} example configurations");
}

#[test]
fn classify_says_which_model_parameters_and_window_it_used() {
    let config = examples().join("stiff-seat-and-suspension.toml");
    let text = stdout(&[
        "classify",
        "--config",
        config.to_str().unwrap(),
        "--seats",
        "b",
        "--transient",
        "20",
        "--periods",
        "200",
        "--no-lyapunov",
    ]);
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("model: vehicle, 8 DOF (seats b), Table 1 parameters with k_sf = 50000 N/m, k_b = 25000 N/m")
    );
    assert_eq!(
        lines.next(),
        Some(
            "window: 20 periods discarded, 200 kept (T = 0.3125 s), RK4 with 200 steps per period"
        )
    );
}

#[test]
fn a_config_without_periods_keeps_the_long_default_window() {
    // The example sets parameters only: classify keeps its 1000 periods (1001 section points).
    let config = examples().join("stiff-seat-and-suspension.toml");
    let out = ridechaos()
        .args(["classify", "--config", config.to_str().unwrap()])
        .args(["--transient", "10", "--no-lyapunov", "--json"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["evidence"]["section_points"], 1001);
}

/// The help of `command`, its whitespace collapsed (clap wraps long lines).
fn help_of(command: &str) -> String {
    stdout(&[command, "--help"])
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ")
}

#[test]
fn help_states_the_library_defaults() {
    use ridechaos::defaults::*;
    let simulate = help_of("simulate");
    for stated in [
        format!("RK4 steps per forcing period [default: {STEPS_PER_PERIOD}]"),
        format!("DOP853 relative tolerance [default: {RTOL:e}]"),
        format!("DOP853 absolute tolerance [default: {ATOL:e}]"),
        format!("Forcing periods integrated and discarded [default: {TRANSIENT_PERIODS}]"),
        format!(
            "Forcing periods recorded [default: {KEPT_PERIODS}; {EXPONENT_PERIODS} for \
             classify and lyapunov"
        ),
        format!("along the distance (m/s) [default: {ROAD_SPEED}]"),
        format!("phases and frequencies [default: {ROAD_SEED}]"),
        format!("count seconds too) [default: {ROAD_DURATION_S}]"),
    ] {
        assert!(
            simulate.contains(&stated),
            "simulate --help: no `{stated}` in {simulate}"
        );
    }
    let orbit = help_of("orbit");
    for stated in [
        format!("in forcing periods [default: {ORBIT_PERIOD}]"),
        format!("Newton has converged [default: {NEWTON_TOLERANCE}]"),
        format!("Newton iterations allowed [default: {NEWTON_MAX_ITERATIONS}]"),
    ] {
        assert!(
            orbit.contains(&stated),
            "orbit --help: no `{stated}` in {orbit}"
        );
    }
    let continuation = help_of("continuation");
    let step = format!("[default: |B - A| / {CONTINUATION_STEPS_PER_RANGE}]");
    assert!(
        continuation.contains(&step),
        "continuation --help: no `{step}`"
    );
    let lyapunov = help_of("lyapunov");
    for stated in [
        format!("Periods between renormalisations [default: {LYAPUNOV_RENORMALISE_EVERY}]"),
        format!("initial tangent directions [default: {LYAPUNOV_SEED}]"),
    ] {
        assert!(
            lyapunov.contains(&stated),
            "lyapunov --help: no `{stated}` in {lyapunov}"
        );
    }
}

/// A bar of the known work (`simulate`'s periods, a sweep's points) or a spinner (`classify`)
/// on a terminal; nothing when stderr is not one.
#[cfg(target_os = "linux")]
#[test]
fn progress_shows_on_a_terminal_only() {
    let tmp = tempfile::tempdir().unwrap();
    let out = |name: &str| tmp.path().join(name).display().to_string();
    let (simulated, swept) = (out("s"), out("b"));
    let cases: [(Vec<&str>, &str); 3] = [
        (
            vec![
                "simulate",
                "--transient",
                "10",
                "--periods",
                "300",
                "--no-figure",
                "--out",
                &simulated,
            ],
            "/310 periods",
        ),
        (
            vec![
                "bifurcation",
                "--param",
                "phase_fr",
                "--from",
                "0",
                "--to",
                "30",
                "--step",
                "10",
                "--coord",
                "z_s",
                "--no-figure",
                "--out",
                &swept,
            ],
            "/4 points",
        ),
        (
            vec![
                "classify",
                "--transient",
                "10",
                "--periods",
                "300",
                "--no-lyapunov",
            ],
            "classifying: 10 + 300 periods",
        ),
    ];
    for (args, shown) in &cases {
        let terminal = common::on_a_terminal(args);
        assert!(terminal.contains(shown), "{args:?}: {terminal}");
        assert!(terminal.contains("elapsed"), "{args:?}: {terminal}");
        for folder in [&simulated, &swept] {
            let _ = std::fs::remove_dir_all(folder);
        }
        let piped = ridechaos().args(args).output().expect("runs");
        assert!(piped.status.success(), "{args:?}: {piped:?}");
        let stderr = String::from_utf8_lossy(&piped.stderr);
        assert!(
            !stderr.contains(shown) && !stderr.contains("elapsed"),
            "{args:?}: {stderr}"
        );
    }
}
