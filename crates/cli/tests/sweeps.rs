//! The sweep commands end to end: `bifurcation`, `frequency-response`, `map`, `merge`.
//!
//! Grids are small (a few points, short windows) so the whole file runs in seconds. The
//! periodic range is k_b = 24000..26000 N/m with k_sf = 50000 N/m on the 11-DOF model, where
//! the motion settles on a period-1 orbit within 150 periods.

use std::fs;
use std::path::{Path, PathBuf};

use assert_cmd::Command;
use serde_json::Value;
use tempfile::TempDir;

mod common;

use common::{assert_manifest_lists_every_file, json, ridechaos};

/// A periodic(1) bifurcation sweep over k_b, with extra arguments.
fn k_b_sweep(out: &Path, extra: &[&str]) -> Command {
    let mut cmd = ridechaos();
    cmd.args([
        "bifurcation",
        "--param",
        "k_b",
        "--from",
        "24000",
        "--to",
        "26000",
        "--step",
        "250",
        "--set",
        "k_sf=50000",
        "--coord",
        "z_s,z_b",
        "--transient",
        "150",
        "--periods",
        "20",
        "--out",
    ])
    .arg(out)
    .args(extra);
    cmd
}

/// A periodic `map` of `k_b` from 24000 to `k_b_to` (N/m, step 1000) by `c_b` from
/// `c_b_from` to 160 (N s/m, step 10), on the setup of [`k_b_sweep`], written to `out`.
fn k_b_c_b_map(out: &Path, k_b_to: &str, c_b_from: &str) -> Command {
    let mut cmd = ridechaos();
    cmd.args([
        "map",
        "--param",
        "k_b",
        "--from",
        "24000",
        "--to",
        k_b_to,
        "--step",
        "1000",
        "--param2",
        "c_b",
        "--from2",
        c_b_from,
        "--to2",
        "160",
        "--step2",
        "10",
        "--set",
        "k_sf=50000",
        "--coord",
        "z_s",
        "--transient",
        "150",
        "--periods",
        "20",
        "--out",
    ])
    .arg(out);
    cmd
}

fn read(path: impl AsRef<Path>) -> Vec<u8> {
    let path = path.as_ref();
    fs::read(path).unwrap_or_else(|e| panic!("reading {}: {e}", path.display()))
}

fn text(path: impl AsRef<Path>) -> String {
    String::from_utf8(read(path)).expect("UTF-8")
}

/// `(param, coord, value)` rows of a bifurcation.csv.
fn samples(dir: &Path) -> Vec<(f64, String, f64)> {
    let content = text(dir.join("bifurcation.csv"));
    let mut lines = content.lines();
    assert_eq!(lines.next(), Some("param,coord,value"));
    lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (
                f[0].parse().unwrap(),
                f[1].to_string(),
                f[2].parse().unwrap(),
            )
        })
        .collect()
}

/// Run `cmd`, expect exit code 2 and a message containing `needle`.
fn assert_bad_input(cmd: &mut Command, needle: &str) {
    let output = cmd.output().expect("runs");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "stderr: {stderr}");
    assert!(stderr.contains(needle), "expected `{needle}` in: {stderr}");
}

fn tmp() -> TempDir {
    tempfile::tempdir().expect("temporary folder")
}

fn staging(out: &Path) -> PathBuf {
    let name = out.file_name().unwrap().to_string_lossy();
    out.with_file_name(format!(".{name}.partial"))
}

#[test]
fn continuation_and_independent_agree_on_a_periodic_range() {
    let t = tmp();
    let (cont, ind) = (t.path().join("cont"), t.path().join("ind"));
    let output = k_b_sweep(&cont, &["--json"]).output().unwrap();
    assert!(output.status.success());
    let summary: Value = serde_json::from_slice(&output.stdout).expect("JSON on stdout");
    let points = summary["points"].as_array().unwrap();
    assert_eq!(points.len(), 9);
    for p in points {
        assert_eq!(p["verdict"], "periodic", "{p}");
        assert_eq!(p["period"], 1, "{p}");
    }
    assert!(summary["elapsed_s"].as_f64().unwrap() > 0.0);
    k_b_sweep(&ind, &["--mode", "independent"])
        .assert()
        .success();

    let (a, b) = (samples(&cont), samples(&ind));
    // 9 points x 2 coordinates x 20 kept periods.
    assert_eq!(a.len(), 9 * 2 * 20);
    assert_eq!(a.len(), b.len());
    for ((pa, ca, va), (pb, cb, vb)) in a.iter().zip(&b) {
        assert_eq!((pa.to_bits(), ca), (pb.to_bits(), cb));
        assert!(
            (va - vb).abs() <= 1e-6 * (1.0 + va.abs()),
            "{pa} {ca}: {va} vs {vb}"
        );
    }
    for name in ["bifurcation.png", "manifest.json", "points.csv"] {
        assert!(cont.join(name).is_file(), "{name}");
    }
    let header = text(cont.join("points.csv"));
    assert!(header.starts_with(
        "index,param,verdict,period,mle_per_s,zero_one_k,distinct_points\n0,24000,periodic,1,"
    ));
    assert!(!staging(&cont).exists());
}

#[test]
fn resume_after_a_stop_gives_the_same_bytes() {
    let t = tmp();
    let (full, cut) = (t.path().join("full"), t.path().join("cut"));
    k_b_sweep(&full, &[]).assert().success();

    k_b_sweep(&cut, &["--max-points", "4"]).assert().success();
    assert!(
        !cut.exists(),
        "no --out folder before the sweep is complete"
    );
    let partial = staging(&cut);
    assert!(partial.is_dir());
    // Without --resume the unfinished run is not overwritten.
    assert_bad_input(&mut k_b_sweep(&cut, &[]), "--resume");
    // A resume with other settings is refused.
    assert_bad_input(
        &mut k_b_sweep(&cut, &["--resume", "--set", "c_b=160"]),
        "parameters",
    );
    // Emulate a kill in the middle of a point: rows written, journal line missing.
    let part = partial.join(".part-sweep.points.csv");
    let mut rows = read(&part);
    rows.extend_from_slice(b"4,25000,periodic,1,,,1\n5,25");
    fs::write(&part, rows).unwrap();

    k_b_sweep(&cut, &["--resume", "--max-points", "2"])
        .assert()
        .success();
    assert!(!cut.exists());
    k_b_sweep(&cut, &["--resume"]).assert().success();
    assert!(!partial.exists());
    for name in ["bifurcation.csv", "points.csv"] {
        assert_eq!(read(full.join(name)), read(cut.join(name)), "{name}");
    }
    assert_manifest_lists_every_file(&cut);
}

#[test]
fn thread_count_does_not_change_the_bytes() {
    let t = tmp();
    let (one, two) = (t.path().join("one"), t.path().join("two"));
    k_b_sweep(&one, &["--mode", "independent", "--threads", "1"])
        .assert()
        .success();
    k_b_sweep(&two, &["--mode", "independent", "--threads", "2"])
        .assert()
        .success();
    for name in ["bifurcation.csv", "points.csv", "bifurcation.png"] {
        assert_eq!(read(one.join(name)), read(two.join(name)), "{name}");
    }
}

#[test]
fn a_continuation_classified_on_spare_threads_gives_the_bytes_of_one_thread() {
    // Newton and the exponent of each point run beside the chain with two threads.
    let t = tmp();
    let (one, two) = (t.path().join("one"), t.path().join("two"));
    let args = ["--mode", "continuation", "--lyapunov"];
    k_b_sweep(&one, &[&args[..], &["--threads", "1"]].concat())
        .assert()
        .success();
    k_b_sweep(&two, &[&args[..], &["--threads", "2"]].concat())
        .assert()
        .success();
    for name in ["bifurcation.csv", "points.csv"] {
        assert_eq!(read(one.join(name)), read(two.join(name)), "{name}");
    }
    let points = String::from_utf8(read(two.join("points.csv"))).unwrap();
    let header: Vec<&str> = points.lines().next().unwrap().split(',').collect();
    let mle = header.iter().position(|h| *h == "mle_per_s").unwrap();
    let rows: Vec<Vec<&str>> = points
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows.len(), 9);
    assert!(
        rows.iter().all(|r| r[mle].parse::<f64>().is_ok()),
        "{points}"
    );
}

#[test]
fn shards_merge_into_the_unsharded_bytes() {
    let t = tmp();
    let whole = t.path().join("whole");
    let args = ["--mode", "independent", "--direction", "down"];
    k_b_sweep(&whole, &args).assert().success();
    let shard = |i: usize| t.path().join(format!("shard{i}"));
    for i in 1..=3 {
        let spec = format!("{i}/3");
        let mut extra = args.to_vec();
        extra.extend(["--shard", &spec]);
        k_b_sweep(&shard(i), &extra).assert().success();
    }
    // Shard 1/3 of a down sweep holds the highest values.
    let first = text(shard(1).join("points.csv"));
    assert!(
        first.lines().nth(1).unwrap().starts_with("8,26000,"),
        "{first}"
    );

    let merged = t.path().join("merged");
    ridechaos()
        .args(["merge", "--out"])
        .arg(&merged)
        .args([shard(3), shard(1), shard(2)])
        .assert()
        .success();
    for name in ["bifurcation.csv", "points.csv"] {
        assert_eq!(read(whole.join(name)), read(merged.join(name)), "{name}");
    }

    // Incomplete and overlapping sets are refused, naming the indices.
    let mut missing = ridechaos();
    missing
        .args(["merge", "--out"])
        .arg(t.path().join("m1"))
        .args([shard(1), shard(2)]);
    assert_bad_input(&mut missing, "3 missing (0, 1, 2)");
    let mut twice = ridechaos();
    twice
        .args(["merge", "--out"])
        .arg(t.path().join("m2"))
        .args([shard(1), shard(2), shard(2), shard(3)]);
    assert_bad_input(&mut twice, "duplicated (3, 4, 5)");
    assert!(!t.path().join("m1").exists() && !t.path().join("m2").exists());

    // A shard of another sweep is refused.
    let other = t.path().join("other");
    let mut extra = args.to_vec();
    extra.extend(["--shard", "3/3", "--set", "c_b=160"]);
    k_b_sweep(&other, &extra).assert().success();
    let mut mixed = ridechaos();
    mixed
        .args(["merge", "--out"])
        .arg(t.path().join("m3"))
        .args([shard(1), shard(2), other]);
    assert_bad_input(&mut mixed, "different sweeps");
}

#[test]
fn bad_ranges_and_names_are_refused_naming_the_option() {
    let t = tmp();
    let out = t.path().join("bad");
    let sweep = |param: &str, from: &str, to: &str, step: &str| {
        let mut cmd = ridechaos();
        cmd.args([
            "bifurcation",
            "--param",
            param,
            "--from",
            from,
            "--to",
            to,
            "--step",
            step,
            "--coord",
            "z_s",
            "--out",
        ])
        .arg(&out);
        cmd
    };
    let base = |from: &str, to: &str, step: &str| sweep("k_b", from, to, step);
    assert_bad_input(&mut base("1000", "2000", "0"), "--step");
    assert_bad_input(&mut base("2000", "1000", "100"), "--to");
    assert_bad_input(&mut base("1000", "2000", "1e-5"), "--step");
    // The range crosses k_b = 0.
    assert_bad_input(&mut base("-1000", "1000", "500"), "--from/--to");
    assert_bad_input(
        base("1000", "2000", "500").args(["--shard", "4/3"]),
        "--shard",
    );
    assert_bad_input(
        base("1000", "2000", "500").args(["--mode", "continuation", "--shard", "1/2"]),
        "--shard",
    );
    assert_bad_input(&mut sweep("k_zz", "1000", "2000", "500"), "--param k_zz");
    // z_a is not in the 8-DOF model with the driver alone.
    assert_bad_input(
        base("1000", "2000", "500").args(["--seats", "b", "--coord", "z_a"]),
        "--coord z_a",
    );
    let mut map = ridechaos();
    map.args([
        "map", "--param", "k_b", "--from", "1", "--to", "2", "--step", "1", "--param2", "c_b",
        "--from2", "0", "--to2", "10", "--step2", "0", "--coord", "z_s", "--out",
    ])
    .arg(&out);
    assert_bad_input(&mut map, "--step2");
    assert!(!out.exists() && !staging(&out).exists());
}

#[test]
fn frequency_response_both_ways_reports_jumps() {
    let t = tmp();
    let out = t.path().join("fr");
    let summary = response(&out, ["1.2", "1.6", "0.05"], "z_b,z_s", &["--seats", "b"]);
    let jumps = summary["jumps"].as_array().unwrap();
    assert!(!jumps.is_empty(), "{summary}");
    assert!(jumps.iter().any(|j| j["direction"] == "up"));
    assert!(jumps.iter().any(|j| j["direction"] == "down"));
    assert_eq!(summary["points"], 18);

    let table = text(out.join("frequency_response.csv"));
    let mut lines = table.lines();
    assert_eq!(lines.next(), Some("freq_hz,direction,coord,amplitude"));
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 2 * 9 * 2);
    // Up sweep first in ascending frequency, then the down sweep from the top.
    assert_eq!(rows[0][..3], ["1.2", "up", "z_b"]);
    assert_eq!(rows[1][..3], ["1.2", "up", "z_s"]);
    assert_eq!(rows[18][..3], ["1.6", "down", "z_b"]);
    assert_eq!(rows[35][..3], ["1.2", "down", "z_s"]);
    for row in &rows {
        let a: f64 = row[3].parse().unwrap();
        assert!(a > 0.0 && a < 1.0, "{row:?}");
    }
    let jumps_csv = text(out.join("jumps.csv"));
    assert!(jumps_csv.starts_with(
        "coord,direction,freq_before_hz,freq_after_hz,amplitude_before,amplitude_after\n"
    ));
    assert_eq!(jumps_csv.lines().count(), jumps.len() + 1);
    let points = text(out.join("points.csv"));
    assert!(points.starts_with(
        "index,freq_hz,direction,verdict,period,mle_per_s,section_period,settled_after\n0,1.2,up,"
    ));
    let features: Value = serde_json::from_slice(&read(out.join("features.json"))).unwrap();
    assert!(features["coords"]["z_b"]["hysteresis_bands"].is_array());
    assert!(out.join("frequency_response.png").is_file());
}

/// `verdict` and `section_period` of each row of a frequency response's `points.csv`.
fn response_points(out: &Path) -> Vec<(String, String, String)> {
    let points = text(out.join("points.csv"));
    let mut lines = points.lines();
    assert_eq!(
        lines.next(),
        Some("index,freq_hz,direction,verdict,period,mle_per_s,section_period,settled_after")
    );
    lines
        .map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            (c[3].to_string(), c[4].to_string(), c[6].to_string())
        })
        .collect()
}

#[test]
fn frequency_response_confirms_orbits_only_when_asked() {
    // 1.0-1.2 Hz up on the 11-DOF model: the section settles to period 1 at every step and
    // the orbit there is stable.
    let t = tmp();
    let run = |name: &str, extra: &[&str]| -> (Vec<(String, String, String)>, Value) {
        let out = t.path().join(name);
        let output = ridechaos()
            .args([
                "frequency-response",
                "--from",
                "1",
                "--to",
                "1.2",
                "--step",
                "0.1",
                "--coord",
                "z_s",
                "--json",
                "--out",
            ])
            .arg(&out)
            .args(extra)
            .output()
            .unwrap();
        assert!(
            output.status.success(),
            "{}",
            String::from_utf8_lossy(&output.stderr)
        );
        let summary: Value = serde_json::from_slice(&output.stdout).unwrap();
        let features: Value = serde_json::from_slice(&read(out.join("features.json"))).unwrap();
        assert_eq!(features["period_1_evidence"], summary["period_1_evidence"]);
        (response_points(&out), summary)
    };
    // Default: no Newton, so no point is periodic; the repeating section is undetermined
    // with its period in `section_period`, and the bands are read from it.
    let (rows, summary) = run("section", &[]);
    assert_eq!(rows.len(), 3);
    for (verdict, period, section_period) in &rows {
        assert_eq!(verdict, "undetermined");
        assert_eq!(period, "");
        assert_eq!(section_period, "1");
    }
    assert_eq!(summary["period_1_evidence"], "section");
    assert_eq!(summary["non_period_1_bands"], serde_json::json!([]));
    // --confirm-orbits: Newton confirms the stable period-1 orbit at every step.
    let (rows, summary) = run("newton", &["--confirm-orbits"]);
    for (verdict, period, section_period) in &rows {
        assert_eq!((verdict.as_str(), period.as_str()), ("periodic", "1"));
        assert_eq!(section_period, "1");
    }
    assert_eq!(summary["period_1_evidence"], "newton");
    assert_eq!(summary["non_period_1_bands"], serde_json::json!([]));
}

/// A frequency response over `from..=to` by `step`, both ways, into `out`.
fn response(out: &Path, range: [&str; 3], coords: &str, extra: &[&str]) -> Value {
    let output = ridechaos()
        .args([
            "frequency-response",
            "--from",
            range[0],
            "--to",
            range[1],
            "--step",
            range[2],
            "--direction",
            "both",
            "--coord",
            coords,
            "--json",
            "--out",
        ])
        .arg(out)
        .args(extra)
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    serde_json::from_slice(&output.stdout).unwrap()
}

/// The grid frequencies of a response's jumps, hysteresis bands and non-period-1 bands.
fn response_features(out: &Path) -> Vec<Value> {
    let features: Value = serde_json::from_slice(&read(out.join("features.json"))).unwrap();
    let mut found = Vec::new();
    for entry in features["coords"].as_object().unwrap().values() {
        for key in ["jumps_up", "jumps_down"] {
            for j in entry[key].as_array().unwrap() {
                found.push(serde_json::json!([
                    key,
                    j["frequency_before"],
                    j["frequency_after"]
                ]));
            }
        }
        for b in entry["hysteresis_bands"].as_array().unwrap() {
            found.push(serde_json::json!([
                "band",
                b["frequency_low"],
                b["frequency_high"]
            ]));
        }
    }
    found.push(features["non_period_1_bands"].clone());
    found
}

/// `settled_after` of every row of a settled response's `points.csv`.
fn settled_after(out: &Path) -> Vec<u64> {
    let points = text(out.join("points.csv"));
    let mut lines = points.lines();
    assert!(lines.next().unwrap().ends_with(",settled_after"));
    lines
        .map(|l| l.rsplit(',').next().unwrap().parse().unwrap())
        .collect()
}

/// `freq_hz`, `direction` and `section_period` of each row of a response's `points.csv`.
fn section_periods(out: &Path) -> Vec<[String; 3]> {
    let points = text(out.join("points.csv"));
    points
        .lines()
        .skip(1)
        .map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            [c[1].to_string(), c[2].to_string(), c[6].to_string()]
        })
        .collect()
}

/// The files of the frequency responses in `a` and `b` are the same bytes.
fn assert_same_response_files(a: &Path, b: &Path) {
    for file in [
        "frequency_response.csv",
        "points.csv",
        "jumps.csv",
        "features.json",
    ] {
        assert_eq!(read(a.join(file)), read(b.join(file)), "{file}");
    }
}

#[test]
fn frequency_response_settling_finds_the_jumps_and_bands_of_the_full_windows() {
    // Below 1.65 Hz by 0.1 Hz (z_b, z_s): jumps in both sweeps and a non-period-1 band from
    // 1.25 Hz, where most low frequencies settle early; 2.9-3.4 Hz by 0.02 Hz (z_s): the
    // hysteresis bands near 3.1 and 3.25 Hz, where nothing settles within the cap.
    let t = tmp();
    for (name, range, coords) in [
        ("low", ["0.05", "1.65", "0.1"], "z_b,z_s"),
        ("bands", ["2.9", "3.4", "0.02"], "z_s"),
    ] {
        let settled = t.path().join(format!("{name}_settled"));
        let full = t.path().join(format!("{name}_full"));
        response(&settled, range, coords, &[]);
        response(&full, range, coords, &["--full-windows"]);
        // The same jumps and hysteresis bands (all but the last entry, the non-period-1
        // bands).
        let (mut features, mut full_features) =
            (response_features(&settled), response_features(&full));
        let (bands, full_bands) = (features.pop(), full_features.pop());
        assert_eq!(features, full_features, "{name}");
        assert!(features.len() > 1, "{name}: {features:?}");
        if name == "bands" {
            assert_eq!(bands, full_bands, "{name}");
        }
        // The settled run's points start from predicted states once the branch is smooth,
        // so on a coarse grid a point may land on another of coexisting attractors than the
        // fixed windows' plain continuation. Wherever the two differ in section period, the
        // settled one must be period 1 on an orbit Newton confirms stable from rest.
        for (a, b) in section_periods(&settled).iter().zip(section_periods(&full)) {
            assert_eq!(a[..2], b[..2]);
            if a[2] == b[2] {
                continue;
            }
            assert_eq!(a[2], "1", "{name}: {a:?} against {b:?}");
            let v = json(&["classify", "--set", &format!("freq={}", a[0])]);
            assert_eq!(v["verdict"], "periodic", "{name}: {a:?}");
            assert_eq!(v["evidence"]["orbit"]["period"], 1, "{name}: {a:?}");
        }
        // Never past the fixed transient of 20 periods (2 s at most at these frequencies).
        let used = settled_after(&settled);
        assert!(used.iter().all(|&n| (2..=20).contains(&n)), "{used:?}");
        if name == "low" {
            assert!(used.iter().filter(|&&n| n < 10).count() >= 5, "{used:?}");
        }
        assert!(!text(full.join("points.csv")).contains("settled_after"));
    }
}

#[test]
fn a_resumed_frequency_response_starts_its_points_where_the_whole_run_does() {
    // The chain state kept for --resume holds what the secant predictor needs (two end
    // states, the earlier step and the settled count): the cut falls after three settled
    // points in a row, so that the resumed points start from extrapolated states.
    let t = tmp();
    let (whole, cut) = (t.path().join("whole"), t.path().join("cut"));
    let range = ["0.05", "1.65", "0.1"];
    response(&whole, range, "z_s", &[]);
    let used = settled_after(&whole);
    assert!(used[..6].iter().all(|&n| n < 20), "{used:?}");
    for (extra, completed) in [
        (&["--max-points", "6"][..], 6),
        (&["--resume", "--max-points", "15"], 21),
    ] {
        let summary = response(&cut, range, "z_s", extra);
        assert_eq!(summary["finished"], false, "{extra:?}: {summary}");
        assert_eq!(summary["completed"], completed, "{extra:?}: {summary}");
    }
    response(&cut, range, "z_s", &["--resume"]);
    assert_same_response_files(&whole, &cut);
}

#[test]
fn frequency_response_settled_bytes_do_not_depend_on_the_threads() {
    let t = tmp();
    let dirs: Vec<PathBuf> = ["1", "2"]
        .iter()
        .map(|threads| {
            let out = t.path().join(format!("threads_{threads}"));
            response(
                &out,
                ["0.05", "1.65", "0.1"],
                "z_s",
                &["--threads", threads],
            );
            out
        })
        .collect();
    assert_same_response_files(&dirs[0], &dirs[1]);
}

#[test]
fn frequency_response_full_windows_gives_the_fixed_window_bytes() {
    // tests/data/frequency_response_full_windows: this command's files as written before
    // transients could settle (every frequency 20 + 10 periods, 2 s floors).
    let t = tmp();
    let out = t.path().join("full");
    response(
        &out,
        ["1.2", "1.6", "0.05"],
        "z_b,z_s",
        &["--seats", "b", "--full-windows"],
    );
    let expected =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/frequency_response_full_windows");
    assert_same_response_files(&out, &expected);
}

#[test]
fn frequency_response_keeps_the_fixed_windows_under_unilateral_contact() {
    // The contact tally is stated over the fixed window: no settling, the same files as
    // with --full-windows.
    let t = tmp();
    let range = ["0.05", "0.45", "0.2"];
    let unilateral = t.path().join("unilateral");
    let full = t.path().join("full");
    response(&unilateral, range, "z_s", &["--tyre-contact", "unilateral"]);
    response(
        &full,
        range,
        "z_s",
        &["--tyre-contact", "unilateral", "--full-windows"],
    );
    assert_same_response_files(&unilateral, &full);
    assert!(!text(unilateral.join("points.csv")).contains("settled_after"));
}

#[test]
fn frequency_response_estimate_sums_each_frequency_window() {
    // The 0.01-10 Hz grid both ways: summed over the frequencies, the fixed windows (the
    // cap of the settled ones) come to about 2e8 RK4 steps, under the 2.5e9 limit; a
    // per-point worst case (30 periods at 0.01 Hz, 28,000 steps each) times 19,982 points
    // would be 1.7e10 and refused.
    let t = tmp();
    let out = t.path().join("fr");
    let output = ridechaos()
        .args([
            "frequency-response",
            "--direction",
            "both",
            "--coord",
            "z_s",
            "--max-points",
            "1",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{stderr}");
    assert!(
        stderr.contains("stopped after 1 of 19982 points"),
        "{stderr}"
    );
    assert!(staging(&out).is_dir());
}

#[test]
fn frequency_response_rejects_a_bad_settle_tolerance() {
    let t = tmp();
    let out = t.path().join("fr");
    let mut cmd = ridechaos();
    cmd.args([
        "frequency-response",
        "--from",
        "1",
        "--to",
        "1.2",
        "--step",
        "0.1",
        "--coord",
        "z_s",
        "--settle-tolerance",
        "0",
        "--out",
    ])
    .arg(&out);
    assert_bad_input(&mut cmd, "--settle-tolerance");
    assert!(!out.exists() && !staging(&out).exists());
}

#[test]
fn map_rows_in_continuation_shard_and_merge() {
    let t = tmp();
    let map = |out: &Path, extra: &[&str]| {
        let mut cmd = k_b_c_b_map(out, "26000", "140");
        cmd.args(["--mode", "continuation"]).args(extra);
        cmd
    };
    let whole = t.path().join("whole");
    map(&whole, &[]).assert().success();
    let csv = text(whole.join("map.csv"));
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some("row,col,param,param2,verdict,period,amplitude_z_s,mle_per_s")
    );
    assert_eq!(lines.clone().count(), 9);
    assert!(lines.all(|l| l.contains(",periodic,1,")), "{csv}");
    assert!(whole.join("map.png").is_file());
    let (a, b) = (t.path().join("a"), t.path().join("b"));
    map(&a, &["--shard", "1/2"]).assert().success();
    map(&b, &["--shard", "2/2"]).assert().success();
    let merged = t.path().join("merged");
    ridechaos()
        .args(["merge", "--out"])
        .arg(&merged)
        .args([&b, &a])
        .assert()
        .success();
    assert_eq!(read(whole.join("map.csv")), read(merged.join("map.csv")));
}

/// Every file of `dir` but the manifest and the figures, with its bytes.
fn data_files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut files: Vec<(String, Vec<u8>)> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n != "manifest.json" && !n.ends_with(".png") && !n.ends_with(".svg"))
        .map(|n| (n.clone(), read(dir.join(&n))))
        .collect();
    files.sort();
    files
}

/// `--no-figure` and `--figure-format svg` on the sweeps and on `merge`: the same data bytes
/// as the default run, the figure left out or written as SVG (and listed in the manifest).
#[test]
fn sweep_figures_can_be_left_out_or_written_as_svg() {
    let t = tmp();
    let figures = |dir: &Path| -> Vec<String> {
        let mut names: Vec<String> = fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.ends_with(".png") || n.ends_with(".svg"))
            .collect();
        names.sort();
        names
    };
    let assert_svg = |path: &Path| {
        assert!(
            text(path).starts_with("<svg"),
            "{} is not an SVG",
            path.display()
        );
    };
    let map = |out: &Path, extra: &[&str]| {
        let mut cmd = k_b_c_b_map(out, "25000", "150");
        cmd.args(extra);
        cmd
    };
    let fr_args = ["--transient", "20", "--periods", "10", "--full-windows"];
    for (stem, run) in [
        (
            "bifurcation",
            &(|out: &Path, extra: &[&str]| k_b_sweep(out, extra))
                as &dyn Fn(&Path, &[&str]) -> Command,
        ),
        ("map", &map),
    ] {
        let (png, none, svg) = (
            t.path().join(format!("{stem}-png")),
            t.path().join(format!("{stem}-none")),
            t.path().join(format!("{stem}-svg")),
        );
        run(&png, &[]).assert().success();
        run(&none, &["--no-figure"]).assert().success();
        run(&svg, &["--figure-format", "svg"]).assert().success();
        assert_eq!(figures(&png), [format!("{stem}.png")]);
        assert!(figures(&none).is_empty(), "{:?}", figures(&none));
        assert_eq!(figures(&svg), [format!("{stem}.svg")]);
        assert_svg(&svg.join(format!("{stem}.svg")));
        for dir in [&none, &svg] {
            assert_eq!(data_files(&png), data_files(dir), "{}", dir.display());
            assert_manifest_lists_every_file(dir);
        }
    }
    let (png, none) = (t.path().join("fr-png"), t.path().join("fr-none"));
    response(&png, ["2", "3", "0.5"], "z_s", &fr_args);
    let mut extra = fr_args.to_vec();
    extra.push("--no-figure");
    response(&none, ["2", "3", "0.5"], "z_s", &extra);
    assert_eq!(figures(&png), ["frequency_response.png"]);
    assert!(figures(&none).is_empty(), "{:?}", figures(&none));
    assert_eq!(data_files(&png), data_files(&none));

    // merge draws the joined sweep's figure as asked.
    let shard = |i: usize| t.path().join(format!("shard{i}"));
    for i in 1..=2 {
        let spec = format!("{i}/2");
        k_b_sweep(&shard(i), &["--mode", "independent", "--shard", &spec])
            .assert()
            .success();
    }
    for (name, extra, expected) in [
        (
            "merged-svg",
            &["--figure-format", "svg"][..],
            vec!["bifurcation.svg"],
        ),
        ("merged-none", &["--no-figure"][..], vec![]),
    ] {
        let merged = t.path().join(name);
        ridechaos()
            .args(["merge", "--out"])
            .arg(&merged)
            .args(extra)
            .args([shard(1), shard(2)])
            .assert()
            .success();
        assert_eq!(figures(&merged), expected, "{name}");
        assert_manifest_lists_every_file(&merged);
    }
    assert_svg(&t.path().join("merged-svg/bifurcation.svg"));
}
