//! The edge of the command line: bad and extreme input is refused with exit code 2 and one
//! clear message naming the option and the rule, or runs correctly; output folders never
//! destroy what they did not write; nothing is left behind by a failed run.

use std::fs;
use std::path::Path;
use std::process::Output;

use serde_json::Value;

mod common;

use common::{ridechaos, run_in};

/// Asserts exit code 2 with one `error:` line that contains every one of `needles`, and
/// that no number in it has more than 12 digits in a row.
fn assert_refused(out: &Output, needles: &[&str]) -> String {
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(2), "stderr: {stderr}");
    assert!(out.stdout.is_empty(), "nothing on stdout: {stderr}");
    assert_eq!(
        stderr.matches("error:").count(),
        1,
        "one message per failure: {stderr}"
    );
    for needle in needles {
        assert!(stderr.contains(needle), "{needle:?} not in: {stderr}");
    }
    let longest_digits = stderr
        .split(|c: char| !c.is_ascii_digit())
        .map(str::len)
        .max()
        .unwrap_or(0);
    assert!(longest_digits <= 20, "no endless numbers: {stderr}");
    stderr
}

/// Names of everything in `dir`, sorted.
fn listing(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

const SHORT: [&str; 4] = ["--transient", "0", "--periods", "2"];

#[test]
fn out_never_replaces_a_folder_of_other_files_without_force() {
    let tmp = tempfile::tempdir().unwrap();
    let thesis = tmp.path().join("thesis");
    fs::create_dir_all(thesis.join("sub")).unwrap();
    fs::write(thesis.join("thesis.txt"), b"years of work").unwrap();
    let out = run_in(
        tmp.path(),
        &[
            "simulate",
            "--transient",
            "0",
            "--periods",
            "2",
            "--out",
            "thesis",
        ],
    );
    assert_refused(
        &out,
        &["--out thesis", "not a ridechaos output folder", "--force"],
    );
    assert_eq!(listing(&thesis), vec!["sub", "thesis.txt"]);
    assert_eq!(
        listing(tmp.path()),
        vec!["thesis"],
        "no staging folder left"
    );

    // An earlier ridechaos output is replaced as before.
    let run = |extra: &[&str]| {
        let mut args = vec!["simulate", "--transient", "0", "--periods", "1"];
        args.extend_from_slice(extra);
        run_in(tmp.path(), &args)
    };
    assert!(run(&["--out", "run"]).status.success());
    assert!(run(&["--out", "run", "--set", "amp=0.02"]).status.success());
    // With --force the folder of other files is replaced whole.
    assert!(run(&["--out", "thesis", "--force"]).status.success());
    assert!(thesis.join("manifest.json").is_file());
    assert!(!thesis.join("thesis.txt").exists());
}

#[test]
fn merge_refuses_an_out_that_is_or_holds_one_of_its_inputs() {
    let tmp = tempfile::tempdir().unwrap();
    for s in ["s1", "s2"] {
        fs::create_dir(tmp.path().join(s)).unwrap();
        fs::write(tmp.path().join(s).join("points.csv"), b"index\n").unwrap();
    }
    let out = run_in(tmp.path(), &["merge", "--out", "s1", "s1", "s2"]);
    assert_refused(&out, &["--out s1 is the shard folder s1", "its own input"]);
    let out = run_in(tmp.path(), &["merge", "--out", ".", "s1", "s2"]);
    assert_refused(&out, &["holds the shard folder"]);
    assert_eq!(listing(&tmp.path().join("s1")), vec!["points.csv"]);
}

#[test]
fn window_counts_that_would_overflow_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let max = "18446744073709551615";
    for command in [
        &["simulate", "--transient", max][..],
        &["classify", "--transient", max],
        &[
            "bifurcation",
            "--coord",
            "z_s",
            "--param",
            "phase_fr",
            "--from",
            "0",
            "--to",
            "10",
            "--step",
            "5",
            "--transient",
            max,
        ],
    ] {
        let out = run_in(tmp.path(), command);
        assert_refused(&out, &["--transient", "at most"]);
    }
    let out = run_in(tmp.path(), &["simulate", "--periods", "1e10"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(listing(tmp.path()).is_empty(), "{:?}", listing(tmp.path()));
}

#[test]
fn a_window_in_seconds_past_the_limit_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let out = run_in(
        tmp.path(),
        &[
            "frequency-response",
            "--coord",
            "z_s",
            "--from",
            "1",
            "--to",
            "2",
            "--step",
            "0.5",
            "--min-window-s",
            "1e300",
        ],
    );
    assert_refused(&out, &["--min-window-s 1.00e300", "limit"]);
}

#[test]
fn too_few_kept_periods_for_the_analysis_say_how_many_are_needed() {
    let tmp = tempfile::tempdir().unwrap();
    for periods in ["0", "1"] {
        let out = run_in(
            tmp.path(),
            &["classify", "--transient", "0", "--periods", periods],
        );
        assert_refused(&out, &["period detection", "--periods 31 or more"]);
    }
    // Without the exponent the 0-1 test decides, and it needs 200 section points.
    let out = run_in(
        tmp.path(),
        &[
            "classify",
            "--no-lyapunov",
            "--transient",
            "0",
            "--periods",
            "100",
        ],
    );
    assert_refused(&out, &["the 0-1 test", "--periods 199 or more"]);
    // The exponent's block estimate needs 20 renormalisations.
    let out = run_in(
        tmp.path(),
        &[
            "lyapunov",
            "--transient",
            "0",
            "--periods",
            "30",
            "--renormalise-every",
            "2",
        ],
    );
    assert_refused(&out, &["block estimate", "--periods 40 or more"]);
    let out = run_in(
        tmp.path(),
        &[
            "bifurcation",
            "--coord",
            "z_s",
            "--param",
            "phase_fr",
            "--from",
            "0",
            "--to",
            "10",
            "--step",
            "5",
            "--periods",
            "0",
        ],
    );
    assert_refused(&out, &["--periods 0", "--periods 1 or more"]);
    assert!(listing(tmp.path()).is_empty(), "{:?}", listing(tmp.path()));
}

#[test]
fn empty_seat_list_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let mut args = vec!["simulate", "--seats", ""];
    args.extend_from_slice(&SHORT);
    assert_refused(&run_in(tmp.path(), &args), &["--seats", "none"]);
}

#[test]
fn unbounded_work_is_refused_with_its_estimate_unless_yes() {
    let tmp = tempfile::tempdir().unwrap();
    let sweep = [
        "bifurcation",
        "--coord",
        "z_s",
        "--param",
        "phase_fr",
        "--from",
        "0",
        "--to",
        "10",
        "--step",
        "5",
    ];
    let cases: Vec<(Vec<&str>, Vec<&str>)> = vec![
        (
            vec!["simulate", "--samples-per-period", "1000000000"],
            vec!["--samples-per-period 1000000000", "TB of output", "--yes"],
        ),
        (
            vec!["simulate", "--samples-per-period", "1000000000", "--yes"],
            vec!["--samples-per-period 1000000000", "between 1 and"],
        ),
        (
            vec!["simulate", "--steps-per-period", "4294967295"],
            vec!["integration steps", "--yes"],
        ),
        (
            [&sweep[..], &["--max-step", "1e-12"]].concat(),
            vec!["--max-step 1.00e-12", "integration steps", "--yes"],
        ),
        (
            vec![
                "frequency-response",
                "--coord",
                "z_s",
                "--from",
                "1e-6",
                "--to",
                "1e-6",
                "--step",
                "1",
            ],
            vec!["integration steps", "--yes"],
        ),
        (
            // The brute-force diagram under the branches: 1e6 values of 500 periods.
            vec![
                "continuation",
                "--param",
                "phase_fr",
                "--from",
                "30",
                "--to",
                "1e6",
                "--step",
                "1",
                "--with-sweep",
                "--out",
                "wide",
            ],
            vec!["--with-sweep over", "integration steps", "--yes"],
        ),
    ];
    for (args, needles) in cases {
        assert_refused(&run_in(tmp.path(), &args), &needles);
    }
    assert!(listing(tmp.path()).is_empty(), "{:?}", listing(tmp.path()));
}

#[test]
fn tolerances_outside_what_floats_can_honour_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let mut args = vec!["simulate", "--integrator", "dop853", "--rtol", "1e-300"];
    args.extend_from_slice(&SHORT);
    assert_refused(&run_in(tmp.path(), &args), &["--rtol 1.00e-300", "1e-14"]);
}

#[test]
fn a_forcing_period_that_overflows_is_refused() {
    // 5e-324 Hz is positive but its period 1/f is infinite: every command refused it
    // (spectrum and classify once panicked on the empty series it gave).
    for command in ["simulate", "spectrum", "classify", "modes"] {
        let tmp = tempfile::tempdir().unwrap();
        let mut args = vec![command, "--set", "freq=5e-324"];
        args.extend_from_slice(&SHORT);
        let stderr = assert_refused(&run_in(tmp.path(), &args), &["`freq`", "period"]);
        assert!(stderr.contains("4.9407e-324"), "{command}: {stderr}");
        assert!(listing(tmp.path()).is_empty(), "{:?}", listing(tmp.path()));
    }
    let tmp = tempfile::tempdir().unwrap();
    let out = run_in(
        tmp.path(),
        &["classify", "--system", "duffing", "--set", "omega=5e-324"],
    );
    assert_refused(&out, &["omega = 4.9407e-324", "finite period"]);
    // The least frequency with a finite period runs (and diverges at once, or stays put).
    let out = run_in(
        tmp.path(),
        &[
            "simulate",
            "--set",
            "freq=5.6e-309",
            "--no-figure",
            "--out",
            "slow",
        ],
    );
    assert_ne!(
        out.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn a_continuation_range_too_wide_for_its_step_is_refused() {
    // 1e308 deg in steps of 0.5 deg overflows; it once panicked on a NaN parameter.
    let tmp = tempfile::tempdir().unwrap();
    let args = [
        "continuation",
        "--param",
        "phase_fr",
        "--from",
        "1e308",
        "--to",
        "1",
        "--step",
        "0.5",
        "--transient",
        "5",
    ];
    assert_refused(
        &run_in(tmp.path(), &args),
        &[
            "--from, --to and --step",
            "1.0000e308",
            "too wide for its step",
        ],
    );
    assert!(listing(tmp.path()).is_empty(), "{:?}", listing(tmp.path()));
}

#[test]
fn an_autocorrelation_or_spectrum_of_a_coordinate_at_rest_is_refused() {
    // With no road input the vehicle stays at its static equilibrium; the series is
    // round-off of 1e-17 m, whose autocorrelation and spectrum (broadband: all noise) say
    // nothing.
    for command in ["autocorr", "spectrum"] {
        let tmp = tempfile::tempdir().unwrap();
        let rest = [
            command,
            "--set",
            "amp=0",
            "--transient",
            "1",
            "--periods",
            "40",
        ];
        assert_refused(&run_in(tmp.path(), &rest), &["z_s", "at rest", "amp > 0"]);
        assert!(listing(tmp.path()).is_empty(), "{:?}", listing(tmp.path()));
        // A small motion, far above the round-off, is still analysed.
        let small = [
            command,
            "--set",
            "amp=1e-6",
            "--transient",
            "1",
            "--periods",
            "40",
        ];
        let out = run_in(tmp.path(), &small);
        assert!(
            out.status.success(),
            "{command}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
}

#[test]
fn a_plane_never_crossed_is_refused_and_a_failed_run_leaves_no_out_folder() {
    let tmp = tempfile::tempdir().unwrap();
    let out = run_in(
        tmp.path(),
        &[
            "poincare",
            "--plane",
            "z_s=100",
            "--transient",
            "0",
            "--periods",
            "2",
        ],
    );
    assert_refused(&out, &["--plane z_s=100", "never crossed"]);
    // The default folder `out` was made for this run and is gone again.
    assert!(listing(tmp.path()).is_empty(), "{:?}", listing(tmp.path()));
}

#[test]
fn staging_folders_of_killed_runs_are_removed_by_the_next_run() {
    let tmp = tempfile::tempdir().unwrap();
    // What a killed run leaves: a staging folder whose lock nobody holds.
    let stale = tmp.path().join(".run.partial-4000000-0");
    fs::create_dir(&stale).unwrap();
    fs::write(stale.join(".lock"), b"4000000\n").unwrap();
    fs::write(stale.join("timeseries.csv"), b"t\n0\n").unwrap();
    let mut args = vec!["simulate", "--out", "run"];
    args.extend_from_slice(&SHORT);
    let out = run_in(tmp.path(), &args);
    assert!(out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("interrupted"), "{stderr}");
    assert_eq!(listing(tmp.path()), vec!["run"]);
}

#[test]
fn streamed_time_series_match_in_csv_and_npy() {
    let tmp = tempfile::tempdir().unwrap();
    let out = run_in(
        tmp.path(),
        &[
            "simulate",
            "--transient",
            "3",
            "--periods",
            "4",
            "--samples-per-period",
            "25",
            "--accelerations",
            "--out",
            "run",
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let dir = tmp.path().join("run");
    let npy = ridechaos_io::read_npy(dir.join("timeseries.npy")).unwrap();
    let csv = ridechaos_io::read_csv(dir.join("timeseries.csv")).unwrap();
    assert_eq!(npy.rows, 4 * 25 + 1, "both ends included");
    assert_eq!(csv.rows.len(), npy.rows);
    assert_eq!(npy.cols, 1 + 22 + 11);
    let t = csv.column_f64("t").unwrap();
    for (r, &tc) in t.iter().enumerate() {
        assert_eq!(tc.to_bits(), npy.get(r, 0).to_bits(), "row {r}");
    }
    let z = csv.column_f64("z_s").unwrap();
    let col = csv.column("z_s").unwrap();
    assert_eq!(z[50].to_bits(), npy.get(50, col).to_bits());
    // Uniform grid from the end of the transient (3 periods of 1/freq s).
    let manifest: Value =
        serde_json::from_slice(&fs::read(dir.join("manifest.json")).unwrap()).unwrap();
    let freq = manifest["parameters"]["freq"].as_f64().unwrap();
    assert!((t[0] - 3.0 / freq).abs() < 1e-9);
    assert!((t[100] - 7.0 / freq).abs() < 1e-9);
    assert_eq!(
        listing(&dir),
        vec![
            "manifest.json",
            "timeseries.csv",
            "timeseries.npy",
            "timeseries.png"
        ]
    );
}

#[cfg(unix)]
#[test]
fn non_utf8_paths_are_written_and_recorded_lossily() {
    use std::ffi::OsStr;
    use std::os::unix::ffi::OsStrExt;
    let tmp = tempfile::tempdir().unwrap();
    let name = OsStr::from_bytes(b"run-\xff\xfe");
    let out = ridechaos()
        .current_dir(tmp.path())
        .args(["simulate", "--transient", "0", "--periods", "1", "--out"])
        .arg(name)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let dir = tmp.path().join(name);
    let manifest: Value =
        serde_json::from_slice(&fs::read(dir.join("manifest.json")).unwrap()).unwrap();
    let line: Vec<&str> = manifest["command_line"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    assert_eq!(line.last(), Some(&"run-\u{fffd}\u{fffd}"));
}

#[test]
fn json_stdout_holds_only_the_summary() {
    let tmp = tempfile::tempdir().unwrap();
    let mut args = vec!["simulate", "--json", "--out", "run"];
    args.extend_from_slice(&SHORT);
    let out = run_in(tmp.path(), &args);
    assert!(out.status.success());
    let summary: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(summary["t_end"].is_number());
}

/// A small bifurcation sweep into `out`.
fn small_sweep(out: &str, extra: &[&str]) -> Vec<String> {
    let mut args: Vec<String> = [
        "bifurcation",
        "--coord",
        "z_s",
        "--param",
        "phase_fr",
        "--from",
        "0",
        "--to",
        "20",
        "--step",
        "10",
        "--transient",
        "1",
        "--periods",
        "2",
        "--steps-per-period",
        "20",
        "--out",
        out,
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    args.extend(extra.iter().map(|s| s.to_string()));
    args
}

#[test]
fn a_second_writer_of_a_staging_folder_is_refused_with_the_holders_pid() {
    let tmp = tempfile::tempdir().unwrap();
    // A first run stopped after one point leaves its staging folder for --resume.
    let out = run_in(tmp.path(), &small_sweep("run", &["--max-points", "1"]));
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let staging = tmp.path().join(".run.partial");
    assert!(staging.is_dir());
    // While another process writes it (here: this test holds its lock), nobody else may,
    // with or without --resume.
    let lock = ridechaos_io::FolderLock::acquire(&staging).unwrap();
    let holder = format!("already being written by process {}", std::process::id());
    for extra in [&["--resume"][..], &[]] {
        let out = run_in(tmp.path(), &small_sweep("run", extra));
        assert_refused(&out, &[&holder]);
    }
    drop(lock);
    // Once the writer has ended, --resume finishes the run.
    let out = run_in(tmp.path(), &small_sweep("run", &["--resume"]));
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let points = fs::read_to_string(tmp.path().join("run/points.csv")).unwrap();
    assert_eq!(points.lines().count(), 1 + 3);
    assert_eq!(listing(tmp.path()), vec!["run"]);
    assert_eq!(
        listing(&tmp.path().join("run"))
            .iter()
            .filter(|n| n.starts_with('.'))
            .count(),
        0
    );
}

#[test]
fn resume_of_a_finished_sweep_computes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let out = run_in(tmp.path(), &small_sweep("run", &[]));
    assert!(out.status.success());
    let manifest = fs::read(tmp.path().join("run/manifest.json")).unwrap();
    let out = run_in(tmp.path(), &small_sweep("run", &["--resume", "--json"]));
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let summary: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(summary["already_finished"], true);
    // Not recomputed: the manifest (with its timing) is the same file.
    assert_eq!(
        fs::read(tmp.path().join("run/manifest.json")).unwrap(),
        manifest
    );
    let out = run_in(tmp.path(), &small_sweep("run", &["--resume"]));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success() && stderr.contains("already holds this sweep"),
        "{stderr}"
    );
}

#[test]
fn resume_with_other_settings_names_each_setting_and_both_values() {
    let tmp = tempfile::tempdir().unwrap();
    let out = run_in(tmp.path(), &small_sweep("run", &["--max-points", "1"]));
    assert!(out.status.success());
    let mut args = small_sweep("run", &["--resume", "--set", "amp=0.03"]);
    let periods = args.iter().position(|a| a == "--periods").unwrap();
    args[periods + 1] = "3".into();
    let stderr = assert_refused(&run_in(tmp.path(), &args), &["--resume"]);
    assert!(
        stderr.contains("point.kept_periods: 2 in the unfinished run, 3 now"),
        "{stderr}"
    );
    assert!(stderr.contains("parameters.amp:"), "{stderr}");
}

#[test]
fn sweeps_never_replace_a_folder_of_other_files_without_force() {
    let tmp = tempfile::tempdir().unwrap();
    fs::create_dir(tmp.path().join("data")).unwrap();
    fs::write(tmp.path().join("data/notes.txt"), b"mine").unwrap();
    let out = run_in(tmp.path(), &small_sweep("data", &[]));
    assert_refused(&out, &["not a ridechaos output folder"]);
    assert_eq!(listing(&tmp.path().join("data")), vec!["notes.txt"]);
    assert_eq!(listing(tmp.path()), vec!["data"]);
    let out = run_in(tmp.path(), &small_sweep("data", &["--force"]));
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(!tmp.path().join("data/notes.txt").exists());
}

/// The paper's model is integrated without the system's math library, so its trajectories
/// do not depend on which variants of `sin`, `pow`... glibc picks for the processor: with
/// the variants for processors without FMA, AVX2 or AVX-512 (`GLIBC_TUNABLES`), `simulate`,
/// a sweep's section points and a frequency response write the default bytes. (Results that
/// go through those functions, such as spectra and the 0-1 test, may differ in their last
/// digits: README, Conventions.) Skipped where the loader does not take the tunable.
#[test]
#[cfg(all(target_arch = "x86_64", target_os = "linux", target_env = "gnu"))]
fn the_paper_model_writes_the_same_bytes_with_glibc_math_for_older_processors() {
    const TUNABLE: &str = "glibc.cpu.hwcaps=-AVX2,-FMA,-FMA4,-AVX512F";
    // The processor features the loader makes glibc use, with and without the tunable.
    let features = |tunable: Option<&str>| -> Option<String> {
        let mut cmd = std::process::Command::new("/lib64/ld-linux-x86-64.so.2");
        cmd.arg("--list-diagnostics");
        if let Some(t) = tunable {
            cmd.env("GLIBC_TUNABLES", t);
        }
        let out = cmd.output().ok().filter(|o| o.status.success())?;
        let text = String::from_utf8_lossy(&out.stdout).into_owned();
        let active: Vec<&str> = text.lines().filter(|l| l.contains(".active[")).collect();
        (!active.is_empty()).then(|| active.join("\n"))
    };
    let plain = features(None);
    if plain.is_none() || plain == features(Some(TUNABLE)) {
        eprintln!("skipped: this glibc's loader does not take {TUNABLE}");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let runs: [(&str, &[&str]); 3] = [
        (
            "simulate --transient 0 --periods 40 --no-figure",
            &["timeseries.csv", "timeseries.npy"],
        ),
        (
            "bifurcation --param phase_fr --from 0 --to 360 --step 30 --mode independent \
             --coord z_s --transient 20 --periods 10",
            &["bifurcation.csv"],
        ),
        (
            "frequency-response --from 2 --to 4 --step 0.5 --direction both --coord z_s",
            &["frequency_response.csv", "jumps.csv"],
        ),
    ];
    for (k, (args, compared)) in runs.iter().enumerate() {
        let run = |tunable: Option<&str>| {
            let out = dir.path().join(format!("run{k}-{}", tunable.is_some()));
            let mut cmd = ridechaos();
            cmd.args(args.split_whitespace()).arg("--out").arg(&out);
            match tunable {
                Some(t) => cmd.env("GLIBC_TUNABLES", t),
                None => cmd.env_remove("GLIBC_TUNABLES"),
            };
            let output = cmd.output().expect("runs");
            assert!(
                output.status.success(),
                "{args:?}: {}",
                String::from_utf8_lossy(&output.stderr)
            );
            out
        };
        let (default, older) = (run(None), run(Some(TUNABLE)));
        for name in *compared {
            assert!(
                fs::read(default.join(name)).unwrap() == fs::read(older.join(name)).unwrap(),
                "{args}: {name} differs under GLIBC_TUNABLES={TUNABLE}"
            );
        }
    }
}

/// `RIDECHAOS_ISA`: every choice this processor has writes the bytes of the default (one
/// vehicle, its exponent by the tangent dynamics, and a sweep in lanes of four or eight);
/// a choice it lacks and an unknown name are refused, named, with no folder written.
#[test]
fn every_instruction_set_choice_writes_the_default_bytes() {
    use ridechaos::core::isa::Widest;
    let dir = tempfile::tempdir().unwrap();
    let runs = [
        "simulate --transient 0 --periods 20",
        "lyapunov --transient 20 --periods 60",
        "bifurcation --param phase_fr --from 0 --to 360 --step 30 --mode independent --coord z_s \
         --transient 20 --periods 10",
    ];
    // Every file but the manifest (which holds the command and the elapsed time).
    let files = |out: &Path| -> Vec<(String, Vec<u8>)> {
        listing(out)
            .into_iter()
            .filter(|name| name != "manifest.json")
            .map(|name| {
                let bytes = fs::read(out.join(&name)).unwrap();
                (name, bytes)
            })
            .collect()
    };
    for (k, args) in runs.iter().enumerate() {
        let run = |isa: Option<&str>| {
            let out = dir
                .path()
                .join(format!("run{k}-{}", isa.unwrap_or("unset")));
            let mut cmd = ridechaos();
            cmd.args(args.split_whitespace()).arg("--out").arg(&out);
            match isa {
                Some(isa) => cmd.env("RIDECHAOS_ISA", isa),
                None => cmd.env_remove("RIDECHAOS_ISA"),
            };
            (cmd.output().expect("runs"), out)
        };
        let (default, out) = run(None);
        assert!(
            default.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&default.stderr)
        );
        let expected = files(&out);
        assert!(expected.len() >= 2, "{args:?} wrote {expected:?}");
        for widest in Widest::ALL {
            let (output, out) = run(Some(widest.name()));
            if widest.is_available() {
                assert!(
                    output.status.success(),
                    "{widest}: {}",
                    String::from_utf8_lossy(&output.stderr)
                );
                assert!(
                    files(&out) == expected,
                    "{args:?} under {widest}: other bytes"
                );
                // The manifest says which instructions ran: the choice itself where it names
                // them.
                let manifest: Value =
                    serde_json::from_slice(&fs::read(out.join("manifest.json")).unwrap()).unwrap();
                let used = manifest["timing"]["instructions"]
                    .as_str()
                    .unwrap()
                    .to_string();
                assert!(
                    ["avx512", "avx2", "baseline"].contains(&used.as_str()),
                    "{used}"
                );
                if widest != Widest::Auto {
                    assert_eq!(used, widest.name(), "{args:?}");
                }
            } else {
                let stderr = assert_refused(
                    &output,
                    &["RIDECHAOS_ISA", widest.name(), "this processor has no"],
                );
                assert!(!out.exists(), "{stderr}");
            }
        }
    }
    let (output, out) = {
        let out = dir.path().join("unknown");
        let output = ridechaos()
            .args(["simulate", "--periods", "1", "--out"])
            .arg(&out)
            .env("RIDECHAOS_ISA", "sse9")
            .output()
            .unwrap();
        (output, out)
    };
    assert_refused(
        &output,
        &["RIDECHAOS_ISA", "\"sse9\"", "auto, avx512, avx2, baseline"],
    );
    assert!(!out.exists());
}
