//! Tyre contact-loss statistics in the analyses' summaries and in the verdict sweeps' tables.

mod common;

use std::path::Path;

use common::{json_of, ridechaos};
use serde_json::Value;

fn text(path: impl AsRef<Path>) -> String {
    std::fs::read_to_string(path).unwrap()
}

/// A short window on the paper's road: 20 periods discarded, 200 kept.
const WINDOW: [&str; 4] = ["--transient", "20", "--periods", "200"];

/// The `--json` summary of `command` (with `args`) over [`WINDOW`], written under `dir`.
fn summary(dir: &Path, command: &[&str], args: &[&str]) -> Value {
    let name = command.join("_").replace(['-', '='], "_");
    json_of(
        ridechaos()
            .args(command)
            .args(WINDOW)
            .args(args)
            .args(["--json", "--no-figure", "--out"])
            .arg(dir.join(name)),
    )
}

/// `classify --json --no-lyapunov` over [`WINDOW`] with `args`.
fn classify(args: &[&str]) -> Value {
    json_of(
        ridechaos()
            .args(["classify", "--no-lyapunov", "--json"])
            .args(WINDOW)
            .args(args),
    )
}

/// The eight contact numbers of a sweep's columns, in their order: the airborne fraction
/// then the longest flight, per wheel fl, fr, rl, rr.
fn contact_columns(contact: &Value) -> Vec<f64> {
    let wheels = contact.as_array().unwrap();
    assert_eq!(wheels.len(), 4);
    ["airborne_fraction", "longest_flight_s"]
        .iter()
        .flat_map(|key| wheels.iter().map(move |w| w[key].as_f64().unwrap()))
        .collect()
}

/// The columns `airborne_fraction_fl .. longest_flight_s_rr` of the first data row of `csv`.
fn first_row_contact(csv: &str) -> Vec<f64> {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let row: Vec<&str> = lines.next().unwrap().split(',').collect();
    ["airborne_fraction", "longest_flight_s"]
        .iter()
        .flat_map(|key| ["fl", "fr", "rl", "rr"].map(|c| format!("{key}_{c}")))
        .map(|name| {
            let k = header.iter().position(|h| *h == name).expect(&name);
            row[k].parse().unwrap()
        })
        .collect()
}

#[test]
fn every_analysis_reports_the_same_contact_over_the_same_window() {
    let dir = tempfile::tempdir().unwrap();
    let unilateral = ["--tyre-contact", "unilateral"];
    let reference = summary(dir.path(), &["simulate"], &unilateral);
    assert_eq!(reference["tyre_contact"], "unilateral");
    let wheels = reference["contact"].as_array().unwrap();
    let corners: Vec<&str> = wheels
        .iter()
        .map(|w| w["corner"].as_str().unwrap())
        .collect();
    assert_eq!(corners, ["fl", "fr", "rl", "rr"]);
    for w in wheels {
        // The paper's road at 11 DOF lifts every wheel off under the unilateral law.
        assert!(w["flights"].as_u64().unwrap() > 1, "{w}");
        assert!(w["longest_flight_s"].as_f64().unwrap() > 0.0, "{w}");
        assert_eq!(w["tension_fraction"], w["airborne_fraction"], "{w}");
    }
    for command in [
        &["classify"][..],
        &["lyapunov"],
        &["poincare"],
        &["poincare", "--plane", "z_s=0"],
        &["spectrum"],
        &["autocorr"],
        &["modes"],
    ] {
        let s = summary(dir.path(), command, &unilateral);
        assert_eq!(s["tyre_contact"], "unilateral", "{command:?}");
        assert_eq!(s["contact"], reference["contact"], "{command:?}");
    }
}

#[test]
fn bilateral_tyres_never_fly_but_are_held_down_and_say_so_on_the_terminal() {
    let s = classify(&[]);
    assert_eq!(s["tyre_contact"], "bilateral");
    for w in s["contact"].as_array().unwrap() {
        assert_eq!(w["flights"], 0, "{w}");
        assert_eq!(w["airborne_fraction"], 0.0, "{w}");
        let tension = w["tension_fraction"].as_f64().unwrap();
        assert!(tension > 0.0 && tension < 1.0, "{w}");
    }
    let out = ridechaos()
        .args(["classify", "--no-lyapunov"])
        .args(WINDOW)
        .assert()
        .success();
    let stderr = String::from_utf8_lossy(&out.get_output().stderr).to_string();
    for corner in ["fl", "fr", "rl", "rr"] {
        assert!(
            stderr.contains(&format!("wheel {corner}: tyre in tension")),
            "{stderr}"
        );
    }
}

#[test]
fn validation_systems_have_no_contact() {
    // (`modes` is the vehicle's only.)
    let dir = tempfile::tempdir().unwrap();
    for command in [
        &["classify"][..],
        &["lyapunov"],
        &["poincare"],
        &["spectrum"],
        &["autocorr"],
    ] {
        let s = summary(dir.path(), command, &["--system", "forced-linear"]);
        assert!(s.get("contact").is_none(), "{command:?}: {s}");
        assert!(s.get("tyre_contact").is_none(), "{command:?}: {s}");
    }
}

#[test]
fn a_sweep_point_has_the_contact_that_classify_gives_at_its_value() {
    let dir = tempfile::tempdir().unwrap();
    let out = |name: &str| dir.path().join(name);
    let unilateral = ["--tyre-contact", "unilateral"];
    let sweep = |args: &[&str], name: &str| {
        ridechaos()
            .args(args)
            .args(["--coord", "z_s"])
            .args(WINDOW)
            .args(unilateral)
            .args(["--json", "--out"])
            .arg(out(name))
            .assert()
            .success();
    };
    let fr10 = contact_columns(
        &classify(&["--tyre-contact", "unilateral", "--set", "phase_fr=10"])["contact"],
    );
    assert!(fr10.iter().all(|&v| v > 0.0), "{fr10:?}");

    sweep(
        &[
            "bifurcation",
            "--param",
            "phase_fr",
            "--from",
            "10",
            "--to",
            "20",
            "--step",
            "10",
        ],
        "b",
    );
    assert_eq!(first_row_contact(&text(out("b/points.csv"))), fr10);

    sweep(
        &[
            "map", "--param", "phase_fr", "--from", "10", "--to", "20", "--step", "10", "--param2",
            "phase_lr", "--from2", "0", "--to2", "10", "--step2", "10",
        ],
        "m",
    );
    let at_lr0 = classify(&[
        "--tyre-contact",
        "unilateral",
        "--set",
        "phase_fr=10",
        "--set",
        "phase_lr=0",
    ]);
    assert_eq!(
        first_row_contact(&text(out("m/map.csv"))),
        contact_columns(&at_lr0["contact"])
    );

    sweep(
        &[
            "frequency-response",
            "--from",
            "2.1",
            "--to",
            "2.2",
            "--step",
            "0.1",
            "--min-transient-s",
            "0",
            "--min-window-s",
            "0",
        ],
        "f",
    );
    let at_2_1 = contact_columns(
        &classify(&["--tyre-contact", "unilateral", "--set", "freq=2.1"])["contact"],
    );
    assert!(at_2_1.iter().any(|&v| v > 0.0), "{at_2_1:?}");
    assert_eq!(first_row_contact(&text(out("f/points.csv"))), at_2_1);

    // The manifest gives the new columns their units.
    for (folder, file) in [("b", "points.csv"), ("m", "map.csv"), ("f", "points.csv")] {
        let manifest: Value =
            serde_json::from_str(&text(out(folder).join("manifest.json"))).unwrap();
        let columns = &manifest["columns"][file];
        for corner in ["fl", "fr", "rl", "rr"] {
            assert_eq!(
                columns[format!("airborne_fraction_{corner}")],
                "",
                "{folder}"
            );
            assert_eq!(
                columns[format!("longest_flight_s_{corner}")],
                "s",
                "{folder}"
            );
        }
    }
}

#[test]
fn bilateral_sweep_tables_keep_their_columns() {
    let dir = tempfile::tempdir().unwrap();
    let out = |name: &str| dir.path().join(name);
    let short = ["--transient", "5", "--periods", "5", "--coord", "z_s"];
    for (args, name, file, header) in [
        (
            &[
                "bifurcation",
                "--param",
                "phase_fr",
                "--from",
                "0",
                "--to",
                "10",
                "--step",
                "10",
            ][..],
            "b",
            "points.csv",
            "index,param,verdict,period,mle_per_s,zero_one_k,distinct_points",
        ),
        (
            &[
                "map", "--param", "phase_fr", "--from", "0", "--to", "10", "--step", "10",
                "--param2", "phase_lr", "--from2", "0", "--to2", "10", "--step2", "10",
            ],
            "m",
            "map.csv",
            "row,col,param,param2,verdict,period,amplitude_z_s,mle_per_s",
        ),
        (
            &[
                "frequency-response",
                "--from",
                "2",
                "--to",
                "2.1",
                "--step",
                "0.1",
            ],
            "f",
            "points.csv",
            "index,freq_hz,direction,verdict,period,mle_per_s,section_period,settled_after",
        ),
    ] {
        ridechaos()
            .args(args)
            .args(short)
            .arg("--out")
            .arg(out(name))
            .assert()
            .success();
        let csv = text(out(name).join(file));
        assert_eq!(csv.lines().next().unwrap(), header, "{name}");
    }
}

#[test]
fn unilateral_sweeps_resume_and_merge_with_their_contact_columns() {
    let dir = tempfile::tempdir().unwrap();
    let out = |name: &str| dir.path().join(name);
    let sweep = |name: &str, extra: &[&str]| {
        let mut cmd = ridechaos();
        cmd.args([
            "bifurcation",
            "--param",
            "phase_fr",
            "--from",
            "0",
            "--to",
            "30",
        ])
        .args(["--step", "10", "--coord", "z_s", "--mode", "independent"])
        .args([
            "--transient",
            "5",
            "--periods",
            "10",
            "--tyre-contact",
            "unilateral",
        ])
        .arg("--out")
        .arg(out(name))
        .args(extra);
        cmd
    };
    sweep("whole", &[]).assert().success();
    let whole = text(out("whole/points.csv"));
    assert!(whole
        .lines()
        .next()
        .unwrap()
        .ends_with(",longest_flight_s_rr"));
    // Stopped after one point, then resumed.
    sweep("cut", &["--max-points", "1"]).assert().success();
    assert!(!out("cut").exists());
    sweep("cut", &["--resume"]).assert().success();
    assert_eq!(text(out("cut/points.csv")), whole);
    assert_eq!(
        text(out("cut/bifurcation.csv")),
        text(out("whole/bifurcation.csv"))
    );
    // In two shards, merged.
    for i in 1..=2 {
        sweep(&format!("shard{i}"), &["--shard", &format!("{i}/2")])
            .assert()
            .success();
    }
    ridechaos()
        .args(["merge", "--out"])
        .arg(out("merged"))
        .args([out("shard2"), out("shard1")])
        .assert()
        .success();
    assert_eq!(text(out("merged/points.csv")), whole);
}

#[test]
fn lyapunov_gives_the_same_exponent_and_contact_on_one_thread_as_on_two() {
    let dir = tempfile::tempdir().unwrap();
    let run = |threads: &str| {
        let out = dir.path().join(format!("lyapunov_{threads}"));
        let summary = json_of(
            ridechaos()
                .args([
                    "lyapunov",
                    "--tyre-contact",
                    "unilateral",
                    "--json",
                    "--no-figure",
                ])
                .args(WINDOW)
                .args(["--threads", threads, "--out"])
                .arg(&out),
        );
        (summary, text(out.join("lyapunov.csv")))
    };
    let (one, one_csv) = run("1");
    let (two, two_csv) = run("2");
    assert!(one["contact"][0]["flights"].as_u64().unwrap() > 0);
    assert_eq!(one["contact"], two["contact"]);
    assert_eq!(one["mle_per_s"], two["mle_per_s"]);
    assert_eq!(one_csv, two_csv);
}
