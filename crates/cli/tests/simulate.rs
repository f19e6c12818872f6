//! `ridechaos simulate` and `ridechaos params`: the contract of CLI.md.

use serde_json::Value;

mod common;

use common::ridechaos;

#[test]
fn json_summary_has_the_final_state_of_every_coordinate_and_velocity() {
    let dir = tempfile::tempdir().unwrap();
    for (seats, dof) in [("b,a,c,d", 11), ("b", 8), ("none", 7)] {
        let out = dir.path().join(seats.replace(',', ""));
        let assert = ridechaos()
            .args([
                "simulate",
                "--seats",
                seats,
                "--set",
                "phase_lr=9",
                "--set",
                "phase_fr=35",
            ])
            .args([
                "--transient",
                "0",
                "--periods",
                "20",
                "--steps-per-period",
                "200",
                "--json",
            ])
            .arg("--out")
            .arg(&out)
            .assert()
            .success();
        let summary: Value = serde_json::from_slice(&assert.get_output().stdout).unwrap();
        let t_end = summary["t_end"].as_f64().unwrap();
        assert!((t_end - 20.0 / 3.2).abs() < 1e-12, "{t_end}");
        let state = summary["final_state"].as_object().unwrap();
        assert_eq!(state.len(), 2 * dof, "{seats}");
        assert!(state.contains_key("z_s_dot") && state.contains_key("zu_rr"));
        assert!(summary["elapsed_s"].is_number());
        let csv = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
        let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
        assert_eq!(header.len(), 1 + 2 * dof);
        assert_eq!(header[0], "t");
        // 20 periods at 200 samples per period, both ends included.
        assert_eq!(csv.lines().count(), 1 + 4001);
        let manifest: Value =
            serde_json::from_slice(&std::fs::read(out.join("manifest.json")).unwrap()).unwrap();
        assert!((manifest["parameters"]["phase_fr"].as_f64().unwrap() - 35.0).abs() < 1e-12);
        assert!(manifest["command_line"].as_array().unwrap().len() > 3);
        assert!(out.join("timeseries.npy").is_file() && out.join("timeseries.png").is_file());
    }
}

#[test]
fn the_same_command_gives_the_same_bytes() {
    let dir = tempfile::tempdir().unwrap();
    let run = |name: &str, threads: &str| {
        let out = dir.path().join(name);
        ridechaos()
            .args([
                "simulate",
                "--transient",
                "5",
                "--periods",
                "5",
                "--threads",
                threads,
            ])
            .arg("--out")
            .arg(&out)
            .assert()
            .success();
        // Written as they come with one thread, by a writer thread with two.
        let read = |name: &str| std::fs::read(out.join(name)).unwrap();
        (read("timeseries.csv"), read("timeseries.npy"))
    };
    assert_eq!(run("a", "1"), run("b", "2"));
}

#[test]
fn bad_input_exits_2_names_the_problem_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("never");
    let cases: [(&[&str], &str); 6] = [
        (&["--set", "k_x=1"], "k_x"),
        (&["--set", "m_s=-1500"], "m_s"),
        (&["--set", "k_b=nan"], "k_b"),
        (&["--set", "amp"], "NAME=VALUE"),
        (&["--seats", "b,e"], "--seats"),
        (&["--coord", "zz"], "--coord"),
    ];
    for (extra, needle) in cases {
        let assert = ridechaos()
            .args(["simulate", "--periods", "1", "--transient", "0"])
            .args(extra)
            .arg("--out")
            .arg(&out)
            .assert()
            .code(2);
        let stderr = String::from_utf8_lossy(&assert.get_output().stderr).to_string();
        assert!(stderr.contains(needle), "{extra:?}: {stderr}");
        assert!(!out.exists(), "{extra:?} left a folder");
    }
    let assert = ridechaos()
        .args(["simulate", "--periods", "1", "--out", "/proc/forbidden/out"])
        .assert()
        .code(2);
    assert!(String::from_utf8_lossy(&assert.get_output().stderr).contains("/proc/forbidden"));
    // An unreadable configuration file.
    let assert = ridechaos()
        .args(["simulate", "--config", "/nonexistent/config.toml"])
        .arg("--out")
        .arg(&out)
        .assert()
        .code(2);
    assert!(String::from_utf8_lossy(&assert.get_output().stderr).contains("--config"));
    assert!(!out.exists());
    // Unknown keys in a configuration file.
    let config = dir.path().join("bad.toml");
    std::fs::write(&config, "k_bb = 1.0\n").unwrap();
    let assert = ridechaos()
        .args(["simulate"])
        .arg("--config")
        .arg(&config)
        .arg("--out")
        .arg(&out)
        .assert()
        .code(2);
    assert!(String::from_utf8_lossy(&assert.get_output().stderr).contains("k_bb"));
    assert!(!out.exists());
}

#[test]
fn config_file_sets_parameters_seats_and_integration() {
    let dir = tempfile::tempdir().unwrap();
    let config = dir.path().join("case.toml");
    std::fs::write(
        &config,
        "k_b = 25000.0\nseats = \"b\"\n\n[integration]\nmethod = \"dop853\"\nrtol = 1e-9\ntransient = 0\nperiods = 3\n",
    )
    .unwrap();
    let out = dir.path().join("out");
    let assert = ridechaos()
        .args(["simulate", "--json", "--set", "k_sf=50000"])
        .arg("--config")
        .arg(&config)
        .arg("--out")
        .arg(&out)
        .assert()
        .success();
    let summary: Value = serde_json::from_slice(&assert.get_output().stdout).unwrap();
    assert_eq!(summary["final_state"].as_object().unwrap().len(), 16);
    let manifest: Value =
        serde_json::from_slice(&std::fs::read(out.join("manifest.json")).unwrap()).unwrap();
    assert!((manifest["parameters"]["k_b"].as_f64().unwrap() - 25000.0).abs() < 1e-9);
    assert!((manifest["parameters"]["k_sf"].as_f64().unwrap() - 50000.0).abs() < 1e-9);
    assert_eq!(manifest["integrator"]["integrator"]["method"], "dop853");
}

#[test]
fn params_lists_every_parameter_with_unit_and_default() {
    let assert = ridechaos().args(["params", "--json"]).assert().success();
    let list: Value = serde_json::from_slice(&assert.get_output().stdout).unwrap();
    let list = list.as_array().unwrap();
    assert_eq!(list.len(), 42);
    let k_sf = list.iter().find(|p| p["name"] == "k_sf").unwrap();
    assert_eq!(k_sf["unit"], "N/m");
    assert!((k_sf["default"].as_f64().unwrap() - 35000.0).abs() < 1e-9);
}
