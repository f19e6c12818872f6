//! `REPRODUCTION.md`, generated from the summaries of a run so that it cannot drift from
//! the data: for each figure what the paper shows and claims, what ridechaos finds, and the
//! verdict with its evidence.

use std::fmt::Write as _;
use std::path::{Component, Path, PathBuf};

use anyhow::{Context as _, Result};
use serde_json::Value;

use super::driver::{folder, SUMMARY_FILE};
use super::figures::STUDIES;

/// Name of the file describing the whole run, at the top of `--out`.
pub const RUN_FILE: &str = "run.json";

/// The command that regenerates the committed report and figures.
pub const REGENERATE: &str = "cargo run --release -p ridechaos-cli -- reproduce --figure all \
                              --out figures --report REPRODUCTION.md --docs docs/figures";

/// The summaries found under `root`, in figure order.
pub fn read_summaries(root: &Path) -> Result<Vec<Value>> {
    let mut out = Vec::new();
    for s in STUDIES {
        let path = root.join(folder(s.number)).join(SUMMARY_FILE);
        if path.is_file() {
            let text = std::fs::read_to_string(&path)
                .with_context(|| format!("reading {}", path.display()))?;
            out.push(
                serde_json::from_str(&text)
                    .with_context(|| format!("parsing {}", path.display()))?,
            );
        }
    }
    Ok(out)
}

/// Copy the figures of every summary to `docs` as `figNN_<name>.png`; returns the copies'
/// names per figure number.
pub fn copy_figures(root: &Path, docs: &Path, summaries: &[Value]) -> Result<()> {
    std::fs::create_dir_all(docs).with_context(|| format!("creating {}", docs.display()))?;
    for s in summaries {
        let n = s["figure"].as_u64().unwrap_or(0) as u32;
        for name in strings(&s["figures"]) {
            let from = root.join(folder(n)).join(&name);
            let to = docs.join(format!("{}_{name}", folder(n)));
            let bytes =
                std::fs::read(&from).with_context(|| format!("reading {}", from.display()))?;
            ridechaos_io::write_atomic(&to, &bytes)?;
        }
    }
    Ok(())
}

fn strings(v: &Value) -> Vec<String> {
    v.as_array()
        .map(|a| {
            a.iter()
                .filter_map(|x| x.as_str().map(str::to_string))
                .collect()
        })
        .unwrap_or_default()
}

/// `path` relative to the folder `base` (both made absolute first).
pub fn relative_to(path: &Path, base: &Path) -> PathBuf {
    let abs = |p: &Path| -> PathBuf {
        let p = if p.is_absolute() {
            p.to_path_buf()
        } else {
            std::env::current_dir().unwrap_or_default().join(p)
        };
        let mut out = PathBuf::new();
        for c in p.components() {
            match c {
                Component::ParentDir => {
                    out.pop();
                }
                Component::CurDir => {}
                c => out.push(c),
            }
        }
        out
    };
    let (p, b) = (abs(path), abs(base));
    let pc: Vec<Component<'_>> = p.components().collect();
    let bc: Vec<Component<'_>> = b.components().collect();
    let common = pc.iter().zip(&bc).take_while(|(x, y)| x == y).count();
    let mut out = PathBuf::new();
    for _ in common..bc.len() {
        out.push("..");
    }
    for c in &pc[common..] {
        out.push(c);
    }
    out
}

fn num(v: &Value, digits: usize) -> String {
    match v.as_f64() {
        Some(x) => format!("{x:.digits$}"),
        None => "n/a".to_string(),
    }
}

fn text(v: &Value) -> String {
    match v {
        Value::String(s) => s.clone(),
        Value::Null => "n/a".to_string(),
        other => other.to_string(),
    }
}

fn verdict_of(v: &Value) -> String {
    match v["period"].as_u64() {
        Some(k) => format!("{} (period {k})", text(&v["verdict"])),
        None => text(&v["verdict"]),
    }
}

/// One observable's evidence in words.
fn observable_text(v: &Value) -> String {
    let mut s = format!("{}: **{}**", text(&v["coord"]), verdict_of(v));
    if v["mle_block_per_s"].is_number() {
        let _ = write!(
            s,
            "; maximal exponent {} 1/s (running estimate), block estimate {} +- {} 1/s",
            num(&v["mle_per_s"], 4),
            num(&v["mle_block_per_s"], 4),
            num(&v["mle_standard_error_per_s"], 4)
        );
    }
    if v["zero_one_k"].is_number() {
        let _ = write!(s, "; 0-1 K = {}", num(&v["zero_one_k"], 3));
    }
    if v["rotation_number"].is_number() {
        let _ = write!(s, "; rotation number {}", num(&v["rotation_number"], 4));
    }
    if let Some(n) = v["spectral_lines"].as_u64() {
        let freqs: Vec<String> = v["line_frequencies_hz"]
            .as_array()
            .map(|a| a.iter().map(|f| num(f, 3)).collect())
            .unwrap_or_default();
        let _ = write!(
            s,
            "; {n} spectral lines within 60 dB of the total power (strongest at {} Hz), \
             broadband fraction {}",
            if freqs.is_empty() {
                "-".to_string()
            } else {
                freqs.join(", ")
            },
            num(&v["broadband_fraction"], 4)
        );
    }
    s
}

/// The located bifurcations of the period-1 orbit (and its doubled branches).
fn bifurcation_list(r: &Value) -> String {
    if let Some(note) = r["continuation_note"].as_str() {
        return format!("Continuation of the period-1 orbit: {note}.");
    }
    let Some(list) = r["bifurcations"].as_array() else {
        return "Continuation of the period-1 orbit: n/a.".into();
    };
    if list.is_empty() {
        return "Continuation of the period-1 orbit: no bifurcation over the range.".into();
    }
    let items: Vec<String> = list
        .iter()
        .map(|b| {
            let f = b["secondary_frequency_hz"]
                .as_f64()
                .map_or(String::new(), |f| {
                    format!(", secondary frequency {f:.3} Hz")
                });
            let k = b["period"].as_u64().unwrap_or(1);
            let branch = if k > 1 {
                format!(" (period-{k} branch)")
            } else {
                String::new()
            };
            format!(
                "{} at {:.2}{branch}{f}",
                b["kind"].as_str().unwrap_or("?"),
                b["param"].as_f64().unwrap_or(f64::NAN)
            )
        })
        .collect();
    format!(
        "Bifurcations of the period-1 orbit located by continuation: {}.",
        items.join("; ")
    )
}

/// Each band that is not period-1 with what bounds its ends (see `band_bounds` in
/// `bifurcation.rs` for the rule: a bifurcation within one grid step of the end).
fn band_bounds_list(r: &Value) -> String {
    let Some(list) = r["non_period1_band_bounds"].as_array() else {
        return String::new();
    };
    if list.is_empty() {
        return "Every point is period-1.".into();
    }
    let named = |b: &Value| {
        format!(
            "{} at {:.2}",
            b["kind"].as_str().unwrap_or("?"),
            b["param"].as_f64().unwrap_or(f64::NAN)
        )
    };
    let end = |v: &Value| -> String {
        if v["bifurcation"].is_object() {
            return named(&v["bifurcation"]);
        }
        if v["range_end"].as_bool() == Some(true) {
            return "the end of the range".into();
        }
        let inside = &v["inside"];
        if inside.is_object() {
            return format!(
                "no bifurcation within one step (the nearest, {}, lies {} steps inside the \
                 band: there the irregular motion coexists with the stable period-1 orbit)",
                named(inside),
                num(&inside["steps"], 1)
            );
        }
        "no bifurcation of the period-1 orbit within one step (a jump between coexisting \
         attractors or a bifurcation of another orbit)"
            .into()
    };
    let items: Vec<String> = list
        .iter()
        .map(|b| {
            format!(
                "{}-{}: from {} to {}",
                trim(&b["from"]),
                trim(&b["to"]),
                end(&b["lower"]),
                end(&b["upper"])
            )
        })
        .collect();
    format!(
        "Bands that are not period-1 and what bounds them (a bifurcation bounds a band's end \
         when it lies within one grid step of it): {}.",
        items.join("; ")
    )
}

fn band_list(v: &Value, max: usize) -> String {
    let Some(list) = v.as_array() else {
        return "n/a".into();
    };
    if list.is_empty() {
        return "none".into();
    }
    let items: Vec<String> = list
        .iter()
        .take(max)
        .map(|b| {
            let range = if b["from"] == b["to"] {
                trim(&b["from"])
            } else {
                format!("{}-{}", trim(&b["from"]), trim(&b["to"]))
            };
            match (b["verdict"].as_str(), b["period"].as_u64()) {
                (Some("irregular"), _) | (Some("not period-1"), _) => range,
                (Some(v), Some(k)) => format!("{range} {v} ({k})"),
                (Some(v), None) => format!("{range} {v}"),
                _ => range,
            }
        })
        .collect();
    let mut s = items.join(", ");
    if list.len() > max {
        let _ = write!(s, " and {} more", list.len() - max);
    }
    s
}

fn trim(v: &Value) -> String {
    match v.as_f64() {
        Some(x) if (x - x.round()).abs() < 1e-9 => format!("{}", x.round() as i64),
        Some(x) => {
            let s = format!("{x:.3}");
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        }
        None => "?".into(),
    }
}

/// What ridechaos finds, in words, from a summary's result.
fn findings(s: &Value) -> Vec<String> {
    let r = &s["result"];
    let mut out = Vec::new();
    match s["kind"].as_str().unwrap_or("") {
        "bifurcation" => {
            out.push(format!(
                "{} values of {} from {} to {} (step {}); verdicts: {}.",
                text(&r["count"]),
                text(&r["param"]),
                trim(&r["from"]),
                trim(&r["to"]),
                trim(&r["step"]),
                counts(&r["verdict_counts"])
            ));
            out.push(format!(
                "Irregular (quasi-periodic or chaotic) bands: {}.",
                band_list(&r["irregular_bands"], 20)
            ));
            out.push(format!(
                "Bands of equal verdict (period in brackets): {}.",
                band_list(&r["bands"], 24)
            ));
            out.push(bifurcation_list(r));
            out.push(band_bounds_list(r));
        }
        "frequency-response" => {
            out.push(format!(
                "{} frequencies from {} to {} Hz (step {} Hz), swept up and down with the state \
                 continued. Section periods (points within 0.1 % of the amplitude) up: {}; \
                 down: {}.",
                text(&r["count"]),
                trim(&r["from"]),
                trim(&r["to"]),
                trim(&r["step"]),
                counts(&r["section_periods"]["up"]),
                counts(&r["section_periods"]["down"])
            ));
            for dir in ["up", "down"] {
                if let Some(map) = r["jumps"][dir].as_object() {
                    for (coord, events) in map {
                        let list: Vec<String> = events
                            .as_array()
                            .map(|a| {
                                a.iter()
                                    .map(|e| {
                                        format!(
                                            "{} Hz ({:+.0} %)",
                                            num(&e["frequency_hz"], 3),
                                            100.0
                                                * (e["amplitude_after"].as_f64().unwrap_or(0.0)
                                                    - e["amplitude_before"]
                                                        .as_f64()
                                                        .unwrap_or(0.0))
                                                / e["amplitude_before"]
                                                    .as_f64()
                                                    .unwrap_or(1.0)
                                                    .abs()
                                                    .max(1e-12)
                                        )
                                    })
                                    .collect()
                            })
                            .unwrap_or_default();
                        out.push(format!(
                            "{dir}-sweep jumps of {coord}: {}.",
                            if list.is_empty() {
                                "none".to_string()
                            } else {
                                summarise(&list, 12)
                            }
                        ));
                    }
                }
            }
            for dir in ["up", "down"] {
                out.push(format!(
                    "{dir}-sweep bands that are not period-1 (Hz): {}.",
                    band_list(&r["non_period1_bands"][dir], 20)
                ));
            }
        }
        "sections" => {
            if let Some(models) = r["models"].as_array() {
                for m in models {
                    let obs: Vec<String> = m["observables"]
                        .as_array()
                        .map(|a| a.iter().map(observable_text).collect())
                        .unwrap_or_default();
                    out.push(format!(
                        "{} DOF (seats {}): {}.",
                        text(&m["dof"]),
                        text(&m["seats"]),
                        obs.join("; ")
                    ));
                }
            }
        }
        "four-panel" => {
            if let Some(cases) = r["cases"].as_array() {
                for c in cases {
                    out.push(format!("{}.", observable_text(c)));
                }
            }
            let o = &r["period_one_orbit"];
            if o["converged"].as_bool() == Some(true) {
                let f2 = o["secondary_frequency_hz"].as_f64();
                let f = o["forcing_hz"].as_f64().unwrap_or(f64::NAN);
                out.push(match (o["stable"].as_bool(), f2) {
                    (Some(false), Some(f2)) => format!(
                        "Period-1 orbit (Newton, residual {}): unstable, its leading complex \
                         pair of multipliers has modulus {} at {} turn per period, the \
                         Neimark-Sacker torus's secondary frequency f2 = {:.3} Hz (and \
                         f - f2 = {:.3} Hz), to compare with the spectrum's second line above.",
                        num(&o["residual"], 2),
                        num(&o["complex_pair_abs"], 4),
                        num(&o["complex_pair_angle_turns"], 4),
                        f2,
                        f - f2
                    ),
                    (Some(stable), _) => format!(
                        "Period-1 orbit (Newton): {}, largest multiplier modulus {}.",
                        if stable { "stable" } else { "unstable" },
                        num(&o["max_abs_multiplier"], 4)
                    ),
                    _ => String::new(),
                });
            }
        }
        "lyapunov" => {
            if let Some(cases) = r["cases"].as_array() {
                for c in cases {
                    out.push(format!("Classification: {}.", observable_text(c)));
                }
            }
            let l = &r["long_run"];
            if l.is_object() {
                out.push(format!(
                    "Long run over {} periods ({} s): running estimate {} 1/s at the end, block \
                     estimate over the second half {} +- {} 1/s, drift {} 1/s, {}.",
                    text(&l["periods"]),
                    num(&l["seconds"], 0),
                    num(&l["final_running_estimate_per_s"], 4),
                    num(&l["block_mean_per_s"], 4),
                    num(&l["standard_error_per_s"], 4),
                    num(&l["drift_per_s"], 4),
                    if l["converged"].as_bool() == Some(true) {
                        "converged"
                    } else {
                        "not converged"
                    }
                ));
            }
        }
        "autocorrelation" => {
            if let Some(list) = r["coords"].as_array() {
                for c in list {
                    out.push(format!(
                        "{}: decorrelation time (|R| < {} up to {} s): {}; first zero crossing {} s; \
                         max |R| over the last quarter of the lags {}.",
                        text(&c["coord"]),
                        text(&c["decorrelation_threshold"]),
                        num(&c["max_lag_s"], 1),
                        match c["decorrelation_time_s"].as_f64() {
                            Some(t) => format!("{t:.2} s"),
                            None => "none (R keeps returning)".into(),
                        },
                        num(&c["first_zero_crossing_s"], 3),
                        num(&c["max_abs_r_last_quarter"], 2)
                    ));
                    out.push(format!(
                        "Motion: {}.",
                        observable_text(&c["classification"])
                    ));
                }
            }
        }
        "modes" => {
            if let Some(cases) = r["cases"].as_array() {
                for c in cases {
                    let e = &c["equivalent_displacement_m"];
                    out.push(format!(
                        "{}: RMS heave {} m, pitch {} rad, roll {} rad; as vertical displacements \
                         heave {} m, pitch at the front axle {} m, roll at the wheels {} m: \
                         **{}** dominates. Motion: {}.",
                        text(&c["label"]),
                        num(&c["rms"]["z_s_m"], 4),
                        num(&c["rms"]["theta_rad"], 4),
                        num(&c["rms"]["phi_rad"], 4),
                        num(&e["heave"], 4),
                        num(&e["pitch_at_front_axle"], 4),
                        num(&e["roll_at_wheel"], 4),
                        text(&c["dominant"]),
                        observable_text(&c["classification"])
                    ));
                }
            }
        }
        _ => {}
    }
    out
}

fn counts(v: &Value) -> String {
    v.as_object()
        .map(|m| {
            m.iter()
                .map(|(k, n)| format!("{k} {n}"))
                .collect::<Vec<_>>()
                .join(", ")
        })
        .unwrap_or_else(|| "n/a".into())
}

fn summarise(items: &[String], max: usize) -> String {
    if items.len() <= max {
        items.join(", ")
    } else {
        format!("{} and {} more", items[..max].join(", "), items.len() - max)
    }
}

fn settings_text(s: &Value) -> String {
    let st = &s["settings"];
    let w = if st["window"].is_object() {
        &st["window"]
    } else {
        st
    };
    let mut parts = Vec::new();
    if let Some(o) = s["parameters"]["overrides"].as_object() {
        if !o.is_empty() {
            parts.push(format!(
                "parameters changed from Table 1: {}",
                o.iter()
                    .map(|(k, v)| format!("{k} = {v}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
        }
    }
    parts.push(format!(
        "{} DOF (seats {})",
        text(&s["parameters"]["dof"]),
        text(&s["parameters"]["seats"])
    ));
    parts.push(format!(
        "{} transient + {} kept periods",
        text(&w["transient_periods"]),
        text(&w["kept_periods"])
    ));
    if let Some(tolerance) = st["settle_tolerance"].as_f64() {
        let kept = st["settled_kept_periods"]
            .as_u64()
            .map_or(String::new(), |k| format!(", keeping {k} periods then"));
        parts.push(format!(
            "the transient ends once the section settles to {tolerance:e} of the motion's \
             range{kept}"
        ));
    }
    if let Some(m) = st["mode"].as_str() {
        parts.push(format!("{m} from the zero state"));
    }
    if st["lyapunov"].as_bool() == Some(true) {
        parts.push(
            "maximal exponent at every point (a periodic orbit's from its Floquet multipliers)"
                .into(),
        );
    }
    if w["exponent_periods"].is_number() {
        parts.push(format!(
            "the classification's exponent over {} periods from the end of the transient",
            text(&w["exponent_periods"])
        ));
    }
    if st["lyapunov_periods"].is_number() {
        parts.push(format!(
            "exponent measured over {} periods",
            text(&st["lyapunov_periods"])
        ));
    }
    if st["max_step_s"].is_number() {
        parts.push(format!("largest step {} s", num(&st["max_step_s"], 5)));
    }
    parts.push(format!("computed in {} s", num(&s["elapsed_s"], 1)));
    parts.join("; ")
}

/// The report as Markdown. `image_dir` is where the figure PNGs are, relative to the
/// report (`docs/figures` with the copies, else the figure folders).
pub fn render(
    summaries: &[Value],
    run: Option<&Value>,
    image_dir: Option<&Path>,
    out_rel: &Path,
) -> String {
    let mut md = String::new();
    let quick = summaries.iter().any(|s| s["quick"].as_bool() == Some(true));
    md.push_str("# Reproduction of the paper's figures 2-19\n\n");
    md.push_str(
        "J. Fakhraei et al., a study of the chaotic vibration of a nonlinear full-vehicle model \
         with passengers, Scientia Iranica B 24 (2017) 1051-1068, reproduced with ridechaos.\n\n",
    );
    md.push_str(
        "This file is generated by `ridechaos reproduce` from the `summary.json` of each figure \
         folder; do not edit it by hand. Regenerate the data, the figures under `docs/figures/` \
         and this report with:\n\n",
    );
    let _ = writeln!(md, "```sh\n{REGENERATE}\n```\n");
    if quick {
        md.push_str(
            "**These results come from `--quick`, the coarse version for CI; they are not the \
             paper's resolution.**\n\n",
        );
    }
    if let Some(run) = run {
        let _ =
            writeln!(
            md,
            "Last run: figures {} in **{} s ({} min)** of wall time with {} worker threads on a \
             machine with {} cores ({}).\n",
            strings_or_numbers(&run["figures"]),
            num(&run["elapsed_s"], 0),
            num(&(run["elapsed_s"].as_f64().map_or(Value::Null, |t| (t / 60.0).into())), 1),
            text(&run["threads"]),
            text(&run["cores"]),
            if run["quick"].as_bool() == Some(true) {
                "`--quick`"
            } else {
                "the paper's resolution, release build"
            }
        );
    }
    md.push_str("## Summary\n\n| fig | study | ridechaos finds | verdict |\n|---|---|---|---|\n");
    for s in summaries {
        let _ = writeln!(
            md,
            "| [{}](#figure-{}) | {} | {} | {} |",
            text(&s["figure"]),
            text(&s["figure"]),
            text(&s["title"]),
            headline(s),
            text(&s["verdict"])
        );
    }
    md.push_str(METHOD);
    for s in summaries {
        let n = s["figure"].as_u64().unwrap_or(0);
        let _ = writeln!(md, "\n## Figure {n}\n\n**{}**\n", text(&s["title"]));
        let _ = writeln!(md, "**The paper:** {}\n", text(&s["paper"]));
        let claims = s["claims"].as_array().cloned().unwrap_or_default();
        if claims.is_empty() {
            md.push_str(
                "**The paper's claims:** docs/analyses.md lists no claim for this figure and none \
                 follows from the listed ones; ridechaos's result is reported for reference.\n\n",
            );
        } else {
            md.push_str("**The paper's claims:**\n\n");
            for c in &claims {
                let _ = writeln!(md, "- {}", text(&c["claim"]));
            }
            md.push('\n');
        }
        md.push_str("**ridechaos finds:**\n\n");
        for f in findings(s) {
            let _ = writeln!(md, "- {f}");
        }
        md.push('\n');
        let _ = writeln!(md, "**Verdict: {}.**\n", text(&s["verdict"]));
        for c in &claims {
            let _ = writeln!(
                md,
                "- *{}* — {}: {}",
                text(&c["agreement"]),
                text(&c["claim"]),
                text(&c["finding"])
            );
        }
        if !claims.is_empty() {
            md.push('\n');
        }
        for name in strings(&s["figures"]) {
            let folder_name = folder(n as u32);
            let link = match image_dir {
                Some(dir) => dir.join(format!("{folder_name}_{name}")),
                None => out_rel.join(&folder_name).join(&name),
            };
            let _ = writeln!(
                md,
                "![Figure {n}: {name}]({})\n",
                link.to_string_lossy().replace('\\', "/")
            );
        }
        let _ = writeln!(
            md,
            "Settings: {}. Data: `{}/`.\n",
            settings_text(s),
            out_rel.join(folder(n as u32)).to_string_lossy()
        );
    }
    md
}

fn strings_or_numbers(v: &Value) -> String {
    v.as_array()
        .map(|a| a.iter().map(text).collect::<Vec<_>>().join(", "))
        .unwrap_or_else(|| "n/a".into())
}

/// One line of the summary table.
fn headline(s: &Value) -> String {
    let r = &s["result"];
    match s["kind"].as_str().unwrap_or("") {
        "bifurcation" => format!("irregular bands: {}", band_list(&r["irregular_bands"], 6)),
        "frequency-response" => {
            let mut parts = Vec::new();
            if let Some(map) = r["jumps"]["up"].as_object() {
                for (coord, events) in map {
                    let list: Vec<String> = events
                        .as_array()
                        .map(|a| a.iter().map(|e| num(&e["frequency_hz"], 2)).collect())
                        .unwrap_or_default();
                    parts.push(format!(
                        "{coord}: {}",
                        if list.is_empty() {
                            "none".to_string()
                        } else {
                            summarise(&list, 5)
                        }
                    ));
                }
            }
            format!("up-sweep jumps (Hz) {}", parts.join("; "))
        }
        "sections" => r["verdict_by_dof"]
            .as_object()
            .map(|m| {
                m.iter()
                    .map(|(k, v)| format!("{k} DOF {}", text(v)))
                    .collect::<Vec<_>>()
                    .join(", ")
            })
            .unwrap_or_default(),
        "four-panel" => r["cases"]
            .as_array()
            .map(|a| {
                a.iter()
                    .map(|c| {
                        format!(
                            "{} {}, K = {}",
                            text(&c["coord"]),
                            verdict_of(c),
                            num(&c["zero_one_k"], 2)
                        )
                    })
                    .collect::<Vec<_>>()
                    .join("; ")
            })
            .unwrap_or_default(),
        "lyapunov" => format!(
            "block estimate {} +- {} 1/s",
            num(&r["long_run"]["block_mean_per_s"], 4),
            num(&r["long_run"]["standard_error_per_s"], 4)
        ),
        "autocorrelation" => r["coords"]
            .as_array()
            .map(|a| {
                a.iter()
                    .map(|c| {
                        format!(
                            "{}: {}",
                            text(&c["coord"]),
                            match c["decorrelation_time_s"].as_f64() {
                                Some(t) => format!("decorrelates after {t:.2} s"),
                                None => "does not decorrelate".into(),
                            }
                        )
                    })
                    .collect::<Vec<_>>()
                    .join("; ")
            })
            .unwrap_or_default(),
        "modes" => r["cases"]
            .as_array()
            .map(|a| {
                a.iter()
                    .map(|c| {
                        format!(
                            "{}: {} dominates, {}",
                            text(&c["label"]),
                            text(&c["dominant"]),
                            verdict_of(&c["classification"])
                        )
                    })
                    .collect::<Vec<_>>()
                    .join("; ")
            })
            .unwrap_or_default(),
        _ => String::new(),
    }
}

const METHOD: &str = "
## How the studies are run

- One table of figure specifications (`crates/ridechaos/src/reproduce/figures.rs`) run by
  one driver (one file per kind of study); every figure folder holds its data CSVs, its PNG
  figure(s), `summary.json` and `manifest.json`.
- Model and parameters: [docs/model.md](docs/model.md) and Table 1 (A = 0.06 m, f = 3.2 Hz, phase_lr = 9 deg,
  phase_fr = 35 deg unless a study changes them), zero initial state, fixed-step RK4 with 200
  steps per forcing period.
- Bifurcation diagrams (figures 2, 6, 7, 8, 16, 17, 18) continue the state from one parameter
  value to the next, starting from zero, as the paper does; at the paper's resolution each
  value gets 300 transient and 200 kept periods and is classified as below, its maximal
  Lyapunov exponent measured over 1000 periods from the end of the transient. The ranges
  chosen for the paper's unstated ranges are k_b 5000-30000 N/m (step 100), c_b 0-600 N s/m
  (step 2) and k_sf 20000-60000 N/m (step 200), each around its Table-1 value.
- Continuation of the period-1 orbit (Newton shooting with its Floquet multipliers, pseudo-
  arclength in the parameter) locates its folds, period doublings and Neimark-Sacker
  points over each diagram's range. A bifurcation bounds a band's end when it lies within
  one grid step of it; one farther inside the band means that between the band's edge and
  it the sweep found irregular motion where the period-1 orbit is still stable (coexisting
  attractors); an end with no bifurcation within a step is a jump between coexisting
  attractors or a bifurcation of another orbit.
- The frequency response (figure 5) runs the paper's grid, 0.01-10 Hz in steps of 0.001
  Hz, up and down with the state continued. Each frequency starts from the state left by
  the previous one (once three frequencies in a row have ended settled along a smooth
  branch, from the state extrapolated along it through the last two: a secant predictor) and
  integrates its transient a period at a time until the section has
  moved by at most 1e-6 of the motion's range over each of the last two periods (at least
  2 periods, at most the fixed window: 20 periods, or 5 s where that is longer); a settled
  frequency keeps 2 periods (its amplitude, and the period-1 test over its three section
  points), one that does not settle keeps 40 (periods up to 16); steps are at most 1/280
  s. Its orbits are not confirmed by Newton shooting (Newton at each of the 2 x 9,991
  points would more than double the run): a frequency counts as period-k when its section
  repeats with period k within 0.1 % of the largest amplitude, which says the section
  repeats, not that a stable orbit is confirmed. At most 20 transient periods do not let
  every orbit settle to the classifier's own, tighter tolerance (1e-3 of the section's
  spread, at least 1e-5 of the motion's range), and at most 41 section points are too few
  for the 0-1 test. A jump is a
  change of max |z| by more than 5 % (and 1 mm) between neighbouring frequencies; jumps
  closer than 0.05 Hz are grouped into one event, listed at its largest jump.
- Single cases (figures 3, 4, 9-15, 19) are computed in parallel by the sweep engine in
  independent mode: 300 transient and 200 kept periods (1000 kept for the Poincare maps,
  2000 measured periods for the running Lyapunov estimate); each classification measures
  the exponent over 1000 periods from the end of the transient, the window of `ridechaos
  classify`, so that every figure of a case and `classify` give the same exponent and
  verdict.
- The verdict on a motion (`ridechaos classify`) needs its own evidence each time:
  **periodic (k)** only when the stroboscopic section repeats with a period k up to 64 and
  Newton shooting from its last point converges to an orbit of minimal period k, every
  Floquet multiplier inside the unit circle, lying on the trajectory (within 5 % of the
  motion's range); **chaotic** only when the maximal exponent's block estimate (over the
  last 90 % of its run) exceeds three standard errors and 0.01 per forcing period;
  **quasi-periodic** only when no orbit is confirmed and that estimate +- 3 standard errors
  lies within +- 0.01 per forcing period; otherwise **undetermined**, with the reason. The
  0-1 test of Gottwald and Melbourne and the spectral lines are further evidence, never
  the decision.
- Claims marked *derived* follow from a claim listed in [docs/analyses.md](docs/analyses.md) (for instance, a case
  whose phase_fr lies in one of the paper's irregular bands should be irregular). A band
  claim agrees when at least 90 % of the grid points have the claimed status, disagrees below
  60 %. A chaos claim is met only by a chaotic verdict; quasi-periodic motion, irregular but
  with a zero exponent, partly agrees.
";
