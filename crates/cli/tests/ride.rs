//! `ridechaos ride` and the road and tyre options of the simulating commands.

use serde_json::Value;

mod common;

use common::{json_of, ridechaos};

#[test]
fn ride_on_a_class_c_road_reports_every_seat_and_corner() {
    let dir = tempfile::tempdir().unwrap();
    let run = |name: &str| {
        let out = dir.path().join(name);
        let summary = json_of(
            ridechaos()
                .args([
                    "ride",
                    "--road",
                    "iso8608:C",
                    "--speed",
                    "20",
                    "--duration",
                    "10",
                ])
                .args(["--json", "--no-figure", "--out"])
                .arg(&out),
        );
        (out, summary)
    };
    let (out, summary) = run("a");
    let seats = summary["seats"].as_array().unwrap();
    assert_eq!(seats.len(), 4);
    for seat in seats {
        for key in ["weighted_rms", "vdv", "mtvv", "crest_factor"] {
            assert!(seat[key].as_f64().unwrap() > 0.0, "{key}: {seat}");
        }
        assert!(seat["comfort"].as_str().unwrap().contains("uncomfortable"));
        // MTVV >= r.m.s. always; the weighting of a road ride removes more than it adds.
        assert!(seat["mtvv"].as_f64() >= seat["weighted_rms"].as_f64());
    }
    let letters: Vec<&str> = seats.iter().map(|s| s["seat"].as_str().unwrap()).collect();
    assert_eq!(letters, ["a", "b", "c", "d"]);
    let corners = summary["corners"].as_array().unwrap();
    let names: Vec<&str> = corners
        .iter()
        .map(|c| c["corner"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["fl", "fr", "rl", "rr"]);
    for c in corners {
        assert!(c["dynamic_load_ratio"].as_f64().unwrap() > 0.0);
        assert!(c["travel_peak"].as_f64() >= c["travel_rms"].as_f64());
        assert!(
            c["airborne_fraction"].as_f64().unwrap().abs() < 1e-300,
            "bilateral"
        );
    }
    assert!((summary["duration_s"].as_f64().unwrap() - 10.0).abs() < 1e-9);
    for file in [
        "ride.json",
        "seats.csv",
        "corners.csv",
        "weighted_acceleration.csv",
        "manifest.json",
    ] {
        assert!(out.join(file).is_file(), "{file}");
    }
    let manifest: Value =
        serde_json::from_slice(&std::fs::read(out.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(manifest["integrator"]["road"]["profile"][0], "iso8608:C");
    // Another seed, another road.
    let other = json_of(
        ridechaos()
            .args([
                "ride",
                "--road",
                "iso8608:C",
                "--speed",
                "20",
                "--duration",
                "10",
            ])
            .args(["--road-seed", "2", "--json", "--no-figure", "--out"])
            .arg(dir.path().join("seed2")),
    );
    assert_ne!(
        other["seats"][1]["weighted_rms"]
            .as_f64()
            .unwrap()
            .to_bits(),
        seats[1]["weighted_rms"].as_f64().unwrap().to_bits()
    );
    // Same command, same bytes.
    let (again, _) = run("b");
    for file in ["ride.json", "weighted_acceleration.csv"] {
        assert_eq!(
            std::fs::read(out.join(file)).unwrap(),
            std::fs::read(again.join(file)).unwrap(),
            "{file}"
        );
    }
}

#[test]
fn ride_on_the_paper_sinusoid_by_default() {
    let dir = tempfile::tempdir().unwrap();
    let summary = json_of(
        ridechaos()
            .args([
                "ride",
                "--transient",
                "20",
                "--periods",
                "40",
                "--json",
                "--out",
            ])
            .arg(dir.path().join("r")),
    );
    assert_eq!(summary["road"]["profile"][0], "sine");
    assert!((summary["duration_s"].as_f64().unwrap() - 40.0 / 3.2).abs() < 1e-9);
    assert!(dir.path().join("r/ride.png").is_file());
}

fn bump_flights(law: &str, height: &str) -> Vec<u64> {
    let dir = tempfile::tempdir().unwrap();
    let summary = json_of(
        ridechaos()
            .args(["simulate", "--road"])
            .arg(format!("bump:height={height},length=0.5,at=5"))
            .args(["--speed", "10", "--duration", "3", "--tyre-contact", law])
            .args(["--json", "--no-figure", "--out"])
            .arg(dir.path().join("s")),
    );
    summary["contact"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["flights"].as_u64().unwrap())
        .collect()
}

#[test]
fn an_8_cm_bump_at_10_m_s_lifts_the_wheels_under_the_unilateral_law_only() {
    let unilateral = bump_flights("unilateral", "0.08");
    assert!(unilateral.iter().all(|&f| f >= 1), "{unilateral:?}");
    assert_eq!(bump_flights("bilateral", "0.08"), [0, 0, 0, 0]);
    assert_eq!(bump_flights("unilateral", "0.01"), [0, 0, 0, 0]);
}

#[test]
fn a_road_table_in_the_configuration_works_like_the_flags() {
    let dir = tempfile::tempdir().unwrap();
    let config = dir.path().join("bump.toml");
    std::fs::write(
        &config,
        "tyre_contact = \"unilateral\"\n[road]\nprofile = [\"bump:height=0.08,length=0.5,at=5\"]\nspeed = 10.0\nduration = 3\n",
    )
    .unwrap();
    let summary = json_of(
        ridechaos()
            .args(["simulate", "--json", "--no-figure", "--config"])
            .arg(&config)
            .arg("--out")
            .arg(dir.path().join("s")),
    );
    assert_eq!(summary["tyre_contact"], "unilateral");
    assert!(summary["contact"][0]["flights"].as_u64().unwrap() >= 1);
}

/// The command fails with exit code 2, a message containing `words`, and no folder.
fn refuses(args: &[&str], words: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("never");
    let assert = ridechaos()
        .args(args)
        .arg("--out")
        .arg(&out)
        .assert()
        .code(2);
    let stderr = String::from_utf8_lossy(&assert.get_output().stderr).to_string();
    for word in words {
        assert!(stderr.contains(word), "{args:?}: {stderr}");
    }
    assert!(!out.exists(), "{args:?} left a folder");
}

#[test]
fn bad_road_input_is_exit_2_naming_the_problem() {
    refuses(&["ride", "--road", "iso8608:Z"], &["class `Z`", "A to H"]);
    refuses(
        &["ride", "--road", "iso8608:C", "--speed", "-5"],
        &["--speed -5", "positive"],
    );
    refuses(
        &[
            "simulate",
            "--road",
            "bump:height=0.08,length=0.5,at=40",
            "--speed",
            "10",
            "--duration",
            "3",
        ],
        &["does not fit", "30 m"],
    );
    refuses(&["ride", "--road", "bump:height=0.08,at=4"], &["length"]);
    refuses(
        &["ride", "--road", "ramp:height=1"],
        &["unknown road `ramp`"],
    );
    refuses(
        &["ride", "--tyre-contact", "sticky"],
        &["sticky", "unilateral"],
    );
    refuses(
        &["ride", "--speed", "20"],
        &["--speed applies to roads along the distance"],
    );
    refuses(
        &[
            "bifurcation",
            "--road",
            "iso8608:C",
            "--param",
            "phase_fr",
            "--from",
            "0",
            "--to",
            "10",
            "--step",
            "5",
            "--coord",
            "z_s",
        ],
        &["periodic road"],
    );
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("profile.csv");
    std::fs::write(&csv, "distance,left,right\n0,0,0\n1,0.01\n").unwrap();
    let path = csv.to_str().unwrap();
    refuses(&["ride", "--road-csv", path], &["line 3", "3 columns"]);
    std::fs::write(&csv, "distance,left,right\n0,0,0\n2,0,0\n1,0,0\n").unwrap();
    refuses(&["ride", "--road-csv", path], &["line 4", "increase"]);
    std::fs::write(&csv, "0,0,0\n1,NaN,0\n").unwrap();
    refuses(&["ride", "--road-csv", path], &["line 2", "left"]);
    let config = dir.path().join("bad.toml");
    std::fs::write(&config, "[road]\nprofil = \"iso8608:C\"\n").unwrap();
    refuses(
        &["ride", "--config", config.to_str().unwrap()],
        &["[road]", "profil"],
    );
}

#[test]
fn a_measured_profile_drives_the_car() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("profile.csv");
    let mut text = String::from("distance,left,right\n");
    for i in 0..=400 {
        let x = 0.5 * i as f64;
        text += &format!(
            "{x},{},{}\n",
            0.01 * (0.7 * x).sin(),
            0.01 * (0.9 * x).cos() - 0.01
        );
    }
    std::fs::write(&csv, text).unwrap();
    let summary = json_of(
        ridechaos()
            .args([
                "ride",
                "--speed",
                "15",
                "--duration",
                "10",
                "--json",
                "--no-figure",
                "--road-csv",
            ])
            .arg(&csv)
            .arg("--out")
            .arg(dir.path().join("r")),
    );
    assert!(summary["seats"][1]["weighted_rms"].as_f64().unwrap() > 0.01);
}

fn metric_sweep(dir: &std::path::Path, name: &str, extra: &[&str]) -> Value {
    json_of(
        ridechaos()
            .args(["bifurcation", "--metric", "b_weighted_rms,fl_travel_rms"])
            .args(["--road", "iso8608:C", "--duration", "5", "--param", "speed"])
            .args([
                "--from",
                "10",
                "--to",
                "30",
                "--step",
                "10",
                "--mode",
                "independent",
            ])
            .args(["--json", "--out"])
            .arg(dir.join(name))
            .args(extra),
    )
}

#[test]
fn ride_metrics_sweep_over_speed_agree_with_single_rides() {
    let dir = tempfile::tempdir().unwrap();
    let summary = metric_sweep(dir.path(), "sweep", &["--threads", "2"]);
    let points = summary["points"].as_array().unwrap();
    let a_w: Vec<f64> = points
        .iter()
        .map(|p| p["b_weighted_rms"].as_f64().unwrap())
        .collect();
    // On a w = 2 road the input acceleration PSD grows with speed: so does a_w.
    assert!(a_w[0] < a_w[1] && a_w[1] < a_w[2], "{a_w:?}");
    // The point at 20 m/s is the ride at 20 m/s.
    let ride = json_of(
        ridechaos()
            .args([
                "ride",
                "--road",
                "iso8608:C",
                "--duration",
                "5",
                "--speed",
                "20",
            ])
            .args(["--json", "--no-figure", "--out"])
            .arg(dir.path().join("ride")),
    );
    let single = ride["seats"][1]["weighted_rms"].as_f64().unwrap();
    assert_eq!(single.to_bits(), a_w[1].to_bits());
    // Thread count and an interrupted run resumed give the same bytes.
    metric_sweep(dir.path(), "one", &["--threads", "1"]);
    let stopped = dir.path().join("resumed");
    ridechaos()
        .args(["bifurcation", "--metric", "b_weighted_rms,fl_travel_rms"])
        .args(["--road", "iso8608:C", "--duration", "5", "--param", "speed"])
        .args([
            "--from",
            "10",
            "--to",
            "30",
            "--step",
            "10",
            "--mode",
            "independent",
            "--max-points",
            "1",
            "--out",
        ])
        .arg(&stopped)
        .assert()
        .success();
    metric_sweep(dir.path(), "resumed", &["--resume"]);
    for name in ["one", "resumed"] {
        for file in ["points.csv", "bifurcation.csv"] {
            assert_eq!(
                std::fs::read(dir.path().join("sweep").join(file)).unwrap(),
                std::fs::read(dir.path().join(name).join(file)).unwrap(),
                "{name}/{file}"
            );
        }
    }
}

#[test]
fn ride_metric_maps_and_their_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let summary = json_of(
        ridechaos()
            .args([
                "map",
                "--metric",
                "b_weighted_rms",
                "--transient",
                "20",
                "--periods",
                "20",
            ])
            .args([
                "--param", "k_b", "--from", "10000", "--to", "20000", "--step", "10000",
            ])
            .args([
                "--param2", "freq", "--from2", "2", "--to2", "3", "--step2", "1",
            ])
            .args(["--json", "--out"])
            .arg(dir.path().join("m")),
    );
    assert_eq!(summary["cells"], 4);
    let csv = std::fs::read_to_string(dir.path().join("m/map.csv")).unwrap();
    assert!(
        csv.starts_with("row,col,param,param2,status,b_weighted_rms\n"),
        "{csv}"
    );
    assert!(dir.path().join("m/map.png").is_file());
    // Shards merge into the unsharded bytes.
    let map = |out: &str, shard: Option<&str>| {
        let mut cmd = ridechaos();
        cmd.args([
            "map",
            "--metric",
            "b_weighted_rms",
            "--transient",
            "20",
            "--periods",
            "20",
        ])
        .args([
            "--param", "k_b", "--from", "10000", "--to", "20000", "--step", "10000",
        ])
        .args([
            "--param2", "freq", "--from2", "2", "--to2", "3", "--step2", "1",
        ])
        .arg("--out")
        .arg(dir.path().join(out));
        if let Some(s) = shard {
            cmd.args(["--shard", s]);
        }
        cmd.assert().success();
    };
    map("s1", Some("1/2"));
    map("s2", Some("2/2"));
    ridechaos()
        .arg("merge")
        .arg("--out")
        .arg(dir.path().join("merged"))
        .arg(dir.path().join("s1"))
        .arg(dir.path().join("s2"))
        .assert()
        .success();
    assert_eq!(
        std::fs::read(dir.path().join("m/map.csv")).unwrap(),
        std::fs::read(dir.path().join("merged/map.csv")).unwrap()
    );
    refuses(
        &[
            "map", "--metric", "x_rms", "--param", "k_b", "--from", "1e4", "--to", "2e4", "--step",
            "1e4", "--param2", "freq", "--from2", "2", "--to2", "3", "--step2", "1",
        ],
        &["--metric x_rms", "b_weighted_rms"],
    );
    refuses(
        &[
            "bifurcation",
            "--metric",
            "b_vdv",
            "--param",
            "speed",
            "--from",
            "1",
            "--to",
            "2",
            "--step",
            "1",
        ],
        &["--param speed"],
    );
    refuses(
        &[
            "bifurcation",
            "--metric",
            "b_vdv",
            "--road",
            "iso8608:B",
            "--param",
            "speed",
            "--from",
            "-10",
            "--to",
            "10",
            "--step",
            "10",
        ],
        &["speed = -10"],
    );
    refuses(
        &[
            "bifurcation",
            "--param",
            "k_b",
            "--from",
            "1e4",
            "--to",
            "2e4",
            "--step",
            "1e4",
        ],
        &["--coord"],
    );
}
