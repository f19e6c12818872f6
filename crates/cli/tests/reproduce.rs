//! `ridechaos reproduce`: the quick version of every figure runs, writes complete folders
//! with summaries of the expected shape and valid figures, and simple facts hold.

use std::path::Path;
use std::sync::OnceLock;

use serde_json::Value;

mod common;

use common::ridechaos;

/// The output of `reproduce --quick --figure all`, computed once for every test.
fn quick_run() -> &'static Path {
    static DIR: OnceLock<tempfile::TempDir> = OnceLock::new();
    DIR.get_or_init(|| {
        let tmp = tempfile::tempdir().expect("temporary folder");
        let out = tmp.path().join("figures");
        let report = tmp.path().join("REPRODUCTION.md");
        let docs = tmp.path().join("docs");
        let output = ridechaos()
            .args(["reproduce", "--quick", "--figure", "all", "--out"])
            .arg(&out)
            .arg("--report")
            .arg(&report)
            .arg("--docs")
            .arg(&docs)
            .output()
            .expect("runs");
        assert!(
            output.status.success(),
            "reproduce --quick failed: {}",
            String::from_utf8_lossy(&output.stderr)
        );
        tmp
    })
    .path()
}

fn summary(n: u32) -> Value {
    let path = quick_run()
        .join("figures")
        .join(format!("fig{n:02}"))
        .join("summary.json");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn has(v: &Value, keys: &[&str], what: &str) {
    for k in keys {
        assert!(v.get(k).is_some(), "{what}: no `{k}` in {v}");
    }
}

/// Width and height from the IHDR chunk, after checking the PNG signature.
fn png_size(path: &Path) -> (u32, u32) {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(
        bytes.starts_with(b"\x89PNG\r\n\x1a\n"),
        "{} has no PNG signature",
        path.display()
    );
    assert_eq!(&bytes[12..16], b"IHDR", "{}: first chunk", path.display());
    let be = |i: usize| u32::from_be_bytes([bytes[i], bytes[i + 1], bytes[i + 2], bytes[i + 3]]);
    (be(16), be(20))
}

#[test]
fn every_figure_has_a_complete_folder() {
    let root = quick_run().join("figures");
    for n in 2..=19 {
        let dir = root.join(format!("fig{n:02}"));
        assert!(dir.join("manifest.json").is_file(), "{}", dir.display());
        assert!(dir.join("summary.json").is_file(), "{}", dir.display());
        let csvs = std::fs::read_dir(&dir)
            .unwrap()
            .filter(|e| {
                e.as_ref()
                    .is_ok_and(|e| e.path().extension().is_some_and(|x| x == "csv"))
            })
            .count();
        assert!(csvs >= 1, "{} holds no data CSV", dir.display());
        let s = summary(n);
        assert_eq!(s["figure"].as_u64(), Some(n as u64));
        assert_eq!(s["quick"].as_bool(), Some(true));
        has(
            &s,
            &[
                "title",
                "kind",
                "paper",
                "result",
                "claims",
                "verdict",
                "figures",
                "elapsed_s",
            ],
            &format!("figure {n}"),
        );
        let verdict = s["verdict"].as_str().unwrap();
        assert!(
            ["agrees", "partly agrees", "disagrees", "no claim"].contains(&verdict),
            "figure {n}: verdict {verdict}"
        );
        for c in s["claims"].as_array().unwrap() {
            has(
                c,
                &["claim", "finding", "agreement"],
                &format!("figure {n} claim"),
            );
        }
    }
    assert!(root.join("run.json").is_file());
}

#[test]
fn summaries_have_the_fields_of_their_kind() {
    for n in 2..=19 {
        let s = summary(n);
        let r = &s["result"];
        let what = format!("figure {n}");
        match s["kind"].as_str().unwrap() {
            "bifurcation" => {
                has(
                    r,
                    &[
                        "param",
                        "from",
                        "to",
                        "step",
                        "count",
                        "bands",
                        "irregular_bands",
                    ],
                    &what,
                );
                for b in r["bands"].as_array().unwrap() {
                    has(
                        b,
                        &[
                            "from",
                            "to",
                            "index_from",
                            "index_to",
                            "points",
                            "verdict",
                            "period",
                        ],
                        &what,
                    );
                }
            }
            "frequency-response" => {
                has(r, &["jumps", "non_period1_bands", "count"], &what);
                for dir in ["up", "down"] {
                    let jumps = r["jumps"][dir].as_object().unwrap();
                    assert_eq!(jumps.len(), 4, "{what}: jumps of 4 coordinates");
                    assert!(r["non_period1_bands"][dir].is_array(), "{what}");
                }
            }
            "four-panel" | "lyapunov" => {
                for c in r["cases"].as_array().unwrap() {
                    has(
                        c,
                        &[
                            "verdict",
                            "period",
                            "mle_per_s",
                            "mle_block_per_s",
                            "mle_standard_error_per_s",
                            "zero_one_k",
                            "spectral_lines",
                            "line_frequencies_hz",
                        ],
                        &what,
                    );
                }
                if s["kind"] == "lyapunov" {
                    has(
                        &r["long_run"],
                        &[
                            "block_mean_per_s",
                            "standard_error_per_s",
                            "converged",
                            "periods",
                        ],
                        &what,
                    );
                }
            }
            "sections" => {
                has(r, &["models", "verdict_by_dof"], &what);
            }
            "autocorrelation" => {
                for c in r["coords"].as_array().unwrap() {
                    has(
                        c,
                        &["coord", "decorrelation_time_s", "first_zero_crossing_s"],
                        &what,
                    );
                }
            }
            "modes" => {
                for c in r["cases"].as_array().unwrap() {
                    has(c, &["rms", "dominant"], &what);
                    let d = c["dominant"].as_str().unwrap();
                    assert!(["heave", "pitch", "roll"].contains(&d), "{what}: {d}");
                }
            }
            other => panic!("{what}: unknown kind {other}"),
        }
    }
}

#[test]
fn model_size_comparison_has_a_verdict_per_dof() {
    let s = summary(4);
    let by_dof = s["result"]["verdict_by_dof"].as_object().unwrap();
    let mut dofs: Vec<u64> = by_dof.keys().map(|k| k.parse().unwrap()).collect();
    dofs.sort_unstable();
    assert_eq!(dofs, [7, 8, 9, 10, 11]);
    assert_eq!(summary(2)["parameters"]["dof"].as_u64(), Some(7));
}

#[test]
fn stiff_seat_and_suspension_give_period_1() {
    let s = summary(19);
    let cases = s["result"]["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 2);
    for c in cases {
        assert_eq!(c["verdict"], "periodic", "{c}");
        assert_eq!(c["period"].as_u64(), Some(1), "{c}");
        assert!(c["mle_block_per_s"].as_f64().unwrap() < 0.0, "{c}");
    }
    assert_eq!(s["parameters"]["overrides"]["k_b"].as_f64(), Some(25000.0));
    assert_eq!(s["parameters"]["overrides"]["k_sf"].as_f64(), Some(50000.0));
}

#[test]
fn bifurcation_bands_cover_the_range_without_gaps() {
    for n in [2, 6, 7, 8, 16, 17, 18] {
        let r = summary(n)["result"].clone();
        let bands = r["bands"].as_array().unwrap();
        let count = r["count"].as_u64().unwrap();
        assert!(!bands.is_empty());
        let from = r["from"].as_f64().unwrap();
        let to = r["to"].as_f64().unwrap();
        let first = bands[0]["from"].as_f64().unwrap();
        let last = bands[bands.len() - 1]["to"].as_f64().unwrap();
        assert!(
            (first - from).abs() < 1e-9,
            "figure {n}: first band starts at {first}"
        );
        assert!(
            (last - to).abs() < 1e-9,
            "figure {n}: last band ends at {last}"
        );
        let mut next = 0;
        for b in bands {
            assert_eq!(
                b["index_from"].as_u64(),
                Some(next),
                "figure {n}: gap before {b}"
            );
            let end = b["index_to"].as_u64().unwrap();
            assert_eq!(
                b["points"].as_u64(),
                Some(end - next + 1),
                "figure {n}: {b}"
            );
            next = end + 1;
        }
        assert_eq!(
            next, count,
            "figure {n}: bands cover {next} of {count} points"
        );
        for pair in bands.windows(2) {
            assert!(
                pair[0]["verdict"] != pair[1]["verdict"] || pair[0]["period"] != pair[1]["period"],
                "figure {n}: neighbouring bands {} and {} are the same",
                pair[0],
                pair[1]
            );
        }
    }
}

#[test]
fn every_figure_is_a_png_of_the_stated_size() {
    let root = quick_run().join("figures");
    let mut seen = 0;
    for n in 2..=19 {
        let s = summary(n);
        let figures = s["figures"].as_array().unwrap();
        assert!(!figures.is_empty(), "figure {n} has no figure file");
        let manifest: Value = serde_json::from_str(
            &std::fs::read_to_string(root.join(format!("fig{n:02}/manifest.json"))).unwrap(),
        )
        .unwrap();
        let listed: Vec<&str> = manifest["files"]
            .as_array()
            .unwrap()
            .iter()
            .map(|f| f["name"].as_str().unwrap())
            .collect();
        for name in figures {
            let name = name.as_str().unwrap();
            assert!(listed.contains(&name), "figure {n}: manifest lacks {name}");
            let path = root.join(format!("fig{n:02}")).join(name);
            let (w, h) = png_size(&path);
            let stated = &s["figure_sizes"][name];
            assert_eq!(
                (stated[0].as_u64(), stated[1].as_u64()),
                (Some(u64::from(w)), Some(u64::from(h))),
                "{}: drawn at {w} x {h}, stated {stated}",
                path.display()
            );
            let copy = quick_run().join("docs").join(format!("fig{n:02}_{name}"));
            assert_eq!(png_size(&copy), (w, h), "{}", copy.display());
            assert!(
                std::fs::metadata(&path).unwrap().len() < 1_000_000,
                "{}",
                path.display()
            );
            seen += 1;
        }
    }
    assert!(seen >= 18);
}

#[test]
fn the_report_covers_every_figure_and_links_the_copies() {
    let report = std::fs::read_to_string(quick_run().join("REPRODUCTION.md")).unwrap();
    for n in 2..=19 {
        assert!(
            report.contains(&format!("## Figure {n}\n")),
            "no section for figure {n}"
        );
        assert!(
            report.contains(&format!("](docs/fig{n:02}_")),
            "no image link for figure {n}"
        );
    }
    assert!(
        report.contains("--quick"),
        "the report must say it comes from --quick"
    );
    assert!(report.contains("reproduce --figure all"));
}

#[test]
fn unknown_figure_is_bad_input_naming_the_option() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("f");
    for figure in ["99", "1", "x"] {
        let output = ridechaos()
            .args(["reproduce", "--figure", figure, "--out"])
            .arg(&out)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(2), "--figure {figure}: {stderr}");
        assert!(stderr.contains("--figure"), "{stderr}");
        assert!(!out.exists(), "--figure {figure} created {}", out.display());
    }
}

#[test]
fn one_figure_alone_and_seats_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("f");
    ridechaos()
        .args(["reproduce", "--quick", "--figure", "19", "--json", "--out"])
        .arg(&out)
        .assert()
        .success();
    assert!(out.join("fig19/summary.json").is_file());
    assert!(!out.join("fig18").exists());
    let output = ridechaos()
        .args([
            "reproduce",
            "--quick",
            "--figure",
            "19",
            "--seats",
            "b",
            "--out",
        ])
        .arg(tmp.path().join("g"))
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&output.stderr).contains("--seats"));
}

#[test]
fn the_default_case_has_one_verdict_and_exponent() {
    // Figures 9, 10 and 13 classify the default case; they measure the exponent over
    // `classify`'s window (1000 periods after the same 300-period transient), so all four
    // must report the same verdict and the same exponent.
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("f");
    ridechaos()
        .args(["reproduce", "--figure", "9,10,13", "--json", "--out"])
        .arg(&out)
        .assert()
        .success();
    let classify = ridechaos().args(["classify", "--json"]).output().unwrap();
    assert!(classify.status.success());
    let classify: Value = serde_json::from_slice(&classify.stdout).unwrap();
    assert_eq!(classify["verdict"], "quasi-periodic");
    let mle = classify["mle_per_s"].as_f64().unwrap();
    for n in [9, 10, 13] {
        let path = out.join(format!("fig{n:02}/summary.json"));
        let s: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
        let case = &s["result"]["cases"][0];
        assert_eq!(case["verdict"], classify["verdict"], "figure {n}");
        let m = case["mle_per_s"].as_f64().unwrap();
        // The same run of the exponent, equal to rounding (far below its standard error,
        // about 0.007 1/s, and the four digits of the report).
        assert!(
            (m - mle).abs() <= 1e-9 * mle.abs(),
            "figure {n}: exponent {m} 1/s, classify {mle} 1/s"
        );
    }
}
