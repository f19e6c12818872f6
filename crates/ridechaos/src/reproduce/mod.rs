//! `ridechaos reproduce`: the paper's figures 2-19 as data ([`figures`]), one driver that
//! runs any of them ([`driver`]) on the sweep engine, machine-readable summaries
//! ([`summary`]) and the report generated from them ([`report`]).
//!
//! Each figure gets its own folder `figNN/` under `--out` (data CSVs, PNG figures,
//! `summary.json`, `manifest.json`), written whole or not at all. Figures run concurrently
//! on the worker threads, the longest first; every figure is deterministic, so the results
//! do not depend on the thread count.

mod autocorr;
mod bifurcation;
pub mod cases;
pub mod driver;
pub mod figures;
mod four_panel;
mod frequency_response;
mod lyapunov;
mod modes;
pub mod report;
mod sections;
pub mod summary;

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

use anyhow::Result;
use serde_json::{json, Value};

use crate::bad_input;
use crate::setup::Setup;
use driver::{run_study, Context};
use figures::{Study, STUDIES};

/// The figures named by `--figure`: `all`, a number, or a comma-separated list.
pub fn select(figure: &str) -> Result<Vec<&'static Study>> {
    let figure = figure.trim();
    if figure.eq_ignore_ascii_case("all") {
        return Ok(STUDIES.iter().collect());
    }
    let mut out: Vec<&'static Study> = Vec::new();
    for part in figure.split(',') {
        let part = part.trim();
        let study = part
            .parse::<u32>()
            .ok()
            .and_then(figures::study)
            .ok_or_else(|| {
                bad_input(format!(
                    "--figure {part}: the paper's figures are 2 to 19; give a number in that \
                     range, a comma-separated list, or `all`"
                ))
            })?;
        if !out.iter().any(|s| s.number == study.number) {
            out.push(study);
        }
    }
    Ok(out)
}

/// Run `studies` into `root`, on `ctx.threads` workers; returns their summaries in figure
/// order. Without `json`, each study says on stderr when it starts (on a terminal) and when
/// it ends.
pub fn run_all(
    studies: &[&'static Study],
    ctx: &Context,
    root: &Path,
    json: bool,
) -> Result<Vec<Value>> {
    let mut order: Vec<&'static Study> = studies.to_vec();
    order.sort_by(|a, b| b.kind.cost(ctx.quick).total_cmp(&a.kind.cost(ctx.quick)));
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<(u32, Result<Value>)>> = Mutex::new(Vec::new());
    let workers = ctx.threads.clamp(1, order.len().max(1));
    std::thread::scope(|scope| {
        for _ in 0..workers {
            scope.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                let Some(study) = order.get(i) else {
                    return;
                };
                if !json && std::io::stderr().is_terminal() {
                    eprintln!(
                        "figure {:2}: started ({} of {})",
                        study.number,
                        i + 1,
                        order.len()
                    );
                }
                let result = run_study(study, ctx, root);
                if !json {
                    match &result {
                        Ok(s) => eprintln!(
                            "figure {:2}: {} in {:.1} s ({})",
                            study.number,
                            s["title"].as_str().unwrap_or(""),
                            s["elapsed_s"].as_f64().unwrap_or(0.0),
                            s["verdict"].as_str().unwrap_or("")
                        ),
                        Err(e) => eprintln!("figure {:2}: failed: {e:#}", study.number),
                    }
                }
                results
                    .lock()
                    .unwrap_or_else(|e| e.into_inner())
                    .push((study.number, result));
            });
        }
    });
    let mut results = results.into_inner().unwrap_or_else(|e| e.into_inner());
    results.sort_by_key(|(n, _)| *n);
    results.into_iter().map(|(_, r)| r).collect()
}

/// Everything `reproduce` was asked to do, validated.
pub struct Request {
    /// The common options.
    pub setup: Setup,
    /// The figures.
    pub studies: Vec<&'static Study>,
    /// The coarse version.
    pub quick: bool,
    /// Output root.
    pub out: PathBuf,
    /// Report to write.
    pub report: Option<PathBuf>,
    /// Folder for copies of the figures.
    pub docs: Option<PathBuf>,
    /// Only regenerate the report from the summaries already in `out`.
    pub report_only: bool,
}

/// Run the request.
pub fn run(request: Request) -> Result<()> {
    let started = Instant::now();
    let json = request.setup.json;
    let root = &request.out;
    std::fs::create_dir_all(root)
        .map_err(|e| bad_input(format!("--out {}: cannot create it: {e}", root.display())))?;
    if !request.report_only {
        let ctx = Context {
            threads: request.setup.threads,
            setup: request.setup.clone(),
            quick: request.quick,
        };
        let summaries = run_all(&request.studies, &ctx, root, json)?;
        let elapsed = started.elapsed().as_secs_f64();
        let run = json!({
            "figures": request.studies.iter().map(|s| s.number).collect::<Vec<_>>(),
            "quick": request.quick,
            "threads": ctx.threads,
            "cores": std::thread::available_parallelism().map_or(1, |n| n.get()),
            "elapsed_s": elapsed,
            "command_line": crate::command_line(),
        });
        ridechaos_io::write_atomic(
            root.join(report::RUN_FILE),
            (serde_json::to_string_pretty(&run)? + "\n").as_bytes(),
        )?;
        if json {
            let list: Vec<Value> = summaries
                .iter()
                .map(|s| {
                    json!({
                        "figure": s["figure"],
                        "verdict": s["verdict"],
                        "elapsed_s": s["elapsed_s"],
                        "out": root.join(driver::folder(s["figure"].as_u64().unwrap_or(0) as u32)),
                    })
                })
                .collect();
            crate::output::print_json(&json!({"figures": list, "out": root, "elapsed_s": elapsed}));
        } else {
            eprintln!(
                "{} figure(s) in {elapsed:.1} s; wrote {}",
                summaries.len(),
                root.display()
            );
        }
    }
    if let Some(path) = &request.report {
        let summaries = report::read_summaries(root)?;
        if summaries.is_empty() {
            return Err(bad_input(format!(
                "--report: no figure summaries under {} (run without --report-only first)",
                root.display()
            )));
        }
        let run: Option<Value> = std::fs::read_to_string(root.join(report::RUN_FILE))
            .ok()
            .and_then(|t| serde_json::from_str(&t).ok());
        let base = match path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let image_dir = match &request.docs {
            Some(docs) => {
                report::copy_figures(root, docs, &summaries)?;
                Some(report::relative_to(docs, &base))
            }
            None => None,
        };
        let out_rel = report::relative_to(root, &base);
        let text = report::render(&summaries, run.as_ref(), image_dir.as_deref(), &out_rel);
        ridechaos_io::write_atomic(path, text.as_bytes())?;
        if !json {
            eprintln!("wrote {}", path.display());
        }
    }
    Ok(())
}
