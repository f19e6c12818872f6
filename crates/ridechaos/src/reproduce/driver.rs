//! The one driver: runs any [`Study`] of the table into its own output folder (data CSVs,
//! figures, `summary.json`, `manifest.json`) and returns its summary.

use std::path::Path;
use std::time::Instant;

use anyhow::{Context as _, Result};
use ridechaos_core::integrate::Integrator;
use ridechaos_core::simulation::Window;
use ridechaos_io::CsvWriter;
use ridechaos_models::vehicle::{Params, Seats};
use serde_json::{json, Value};

use super::cases::{Case, CaseOutcome, SAMPLES_PER_PERIOD};
use super::figures::{Claim, Kind, Overrides, Study};
use super::summary::{check_motion, Agreement, ClaimCheck};
use crate::output::Output;
use crate::setup::Setup;
use crate::system::VEHICLE_EXPONENT_PERIODS;
use ridechaos_models::vehicle::Coord;

/// Name of the summary file in every figure folder.
pub const SUMMARY_FILE: &str = "summary.json";

/// Periods of the time-series and phase-portrait panels.
pub(super) const SHOWN_PERIODS: usize = 20;

/// Threshold of the decorrelation time: `|R|` stays below it.
pub const DECORRELATION_THRESHOLD: f64 = 0.1;

/// Periods discarded in `--quick`: a stable period-1 orbit must settle to the period
/// detection's absolute tolerance (1e-9) within them.
pub const QUICK_TRANSIENT: u64 = 150;

/// Periods kept in `--quick`: the 0-1 test needs at least 200 section points.
pub const QUICK_PERIODS: u64 = 200;

/// Settings shared by every study of a run.
#[derive(Debug, Clone)]
pub struct Context {
    /// The validated common options (`--set`, `--config`, integrator, window).
    pub setup: Setup,
    /// The coarse version for CI.
    pub quick: bool,
    /// Worker threads.
    pub threads: usize,
}

impl Context {
    /// Periods discarded before recording.
    pub fn transient(&self) -> u64 {
        match (self.setup.given.transient, self.quick) {
            (true, _) => self.setup.transient,
            (false, true) => QUICK_TRANSIENT,
            (false, false) => 300,
        }
    }

    /// Periods recorded.
    pub fn periods(&self) -> u64 {
        match (self.setup.given.periods, self.quick) {
            (true, _) => self.setup.periods,
            (false, true) => QUICK_PERIODS,
            (false, false) => 200,
        }
    }

    /// Least number of periods over which a single case's classification measures the
    /// maximal exponent: `classify`'s default window for the vehicle
    /// ([`VEHICLE_EXPONENT_PERIODS`]) at the paper's resolution, so that every figure of a
    /// case and `classify` give the same exponent and verdict; the kept periods with
    /// `--periods` or `--quick`.
    pub fn exponent_periods(&self) -> u64 {
        if self.setup.given.periods || self.quick {
            self.periods()
        } else {
            VEHICLE_EXPONENT_PERIODS
        }
    }

    /// `(paper, quick)` periods of a study, unless `--periods` was given.
    pub(super) fn periods_of(&self, pair: (u64, u64)) -> u64 {
        match (self.setup.given.periods, self.quick) {
            (true, _) => self.setup.periods,
            (false, true) => pair.1,
            (false, false) => pair.0,
        }
    }

    /// Table 1 with `--set` / `--config`, then the study's overrides.
    pub fn params(&self, overrides: Overrides) -> Result<Params> {
        let mut p = self.setup.params;
        for &(name, value) in overrides {
            p.set(name, value)?;
        }
        p.validate()?;
        Ok(p)
    }

    pub(super) fn window(&self, kept: u64) -> Window {
        Window {
            transient_periods: self.transient(),
            kept_periods: kept,
            samples_per_period: SAMPLES_PER_PERIOD,
            max_step: f64::INFINITY,
        }
    }

    pub(super) fn integrator(&self) -> Integrator {
        self.setup.integrator
    }
}

/// What a study produced besides its files.
pub(super) struct Outcome {
    pub(super) params: Params,
    pub(super) seats: Seats,
    pub(super) settings: Value,
    pub(super) result: Value,
    pub(super) checks: Vec<ClaimCheck>,
    /// Figure files with the size (pixels) they were drawn at.
    pub(super) figures: Vec<(String, (u32, u32))>,
}

/// The folder name of figure `number`.
pub fn folder(number: u32) -> String {
    format!("fig{number:02}")
}

/// Run `study` into `root/figNN` and return its summary.
pub fn run_study(study: &Study, ctx: &Context, root: &Path) -> Result<Value> {
    let started = Instant::now();
    let output = Output::begin(Some(&root.join(folder(study.number))), "reproduce")?;
    let outcome = match &study.kind {
        Kind::Bifurcation(b) => super::bifurcation::bifurcation(study, b, ctx, &output),
        Kind::FrequencyResponse(r) => {
            super::frequency_response::frequency_response(study, r, ctx, &output)
        }
        Kind::Sections {
            coords,
            models,
            overrides,
            periods,
        } => super::sections::sections(study, coords, models, overrides, *periods, ctx, &output),
        Kind::FourPanel { coords, overrides } => {
            super::four_panel::four_panel(study, coords, overrides, ctx, &output)
        }
        Kind::Lyapunov {
            coord,
            overrides,
            periods,
        } => super::lyapunov::lyapunov(study, coord, overrides, *periods, ctx, &output),
        Kind::Autocorrelation {
            coords,
            overrides,
            max_lag_periods,
        } => super::autocorr::autocorr(study, coords, overrides, *max_lag_periods, ctx, &output),
        Kind::Modes { cases } => super::modes::modes(study, cases, ctx, &output),
    }
    .with_context(|| format!("figure {}", study.number))?;
    let verdict = Agreement::overall(&outcome.checks);
    let elapsed = started.elapsed().as_secs_f64();
    let summary = json!({
        "figure": study.number,
        "title": study.title,
        "kind": study.kind.name(),
        "paper": study.paper,
        "quick": ctx.quick,
        "elapsed_s": elapsed,
        "parameters": {
            "overrides": overrides_json(&outcome.params),
            "seats": outcome.seats.to_string(),
            "dof": outcome.seats.dof(),
        },
        "settings": outcome.settings,
        "result": outcome.result,
        "claims": outcome.checks,
        "verdict": verdict.map_or("no claim", Agreement::name),
        "figures": outcome.figures.iter().map(|(name, _)| name).collect::<Vec<_>>(),
        "figure_sizes": outcome
            .figures
            .iter()
            .map(|(name, (w, h))| (name.clone(), json!([w, h])))
            .collect::<serde_json::Map<String, Value>>(),
    });
    std::fs::write(
        output.file(SUMMARY_FILE)?,
        serde_json::to_string_pretty(&summary)? + "\n",
    )?;
    let mut setup = ctx.setup.clone();
    setup.params = outcome.params;
    setup.seats = outcome.seats;
    setup.transient = ctx.transient();
    setup.periods = ctx.periods();
    output.commit(
        Some(&setup),
        json!({"command": "reproduce", "figure": study.number, "quick": ctx.quick}),
    )?;
    Ok(summary)
}

/// The parameters that differ from Table 1.
pub(super) fn overrides_json(params: &Params) -> Value {
    let table = Params::default();
    let mut map = serde_json::Map::new();
    for info in Params::INFO {
        let (a, b) = (params.get(info.name), table.get(info.name));
        if let (Ok(a), Ok(b)) = (a, b) {
            if (a - b).abs() > 1e-12 * b.abs().max(1.0) {
                map.insert(info.name.to_string(), json!(a));
            }
        }
    }
    Value::Object(map)
}

pub(super) fn title(study: &Study) -> String {
    format!("Figure {}: {}", study.number, study.title)
}

pub(super) fn unit_label(name: &str) -> String {
    format!("{name} ({})", Coord::unit(name))
}

// ---------------------------------------------------------------- single cases

pub(super) fn case(
    ctx: &Context,
    overrides: Overrides,
    seats: Seats,
    coords: &[&str],
    kept: u64,
) -> Result<Case> {
    Ok(Case {
        params: ctx.params(overrides)?,
        seats,
        coords: coords.iter().map(|s| s.to_string()).collect(),
        window: ctx.window(kept),
        exponent_periods: ctx.exponent_periods(),
        lyapunov_periods: None,
    })
}

pub(super) fn series(o: &CaseOutcome, index: usize) -> Vec<f64> {
    o.trajectory
        .as_ref()
        .map(|tr| tr.states.iter().map(|y| y[index]).collect())
        .unwrap_or_default()
}

pub(super) fn section(o: &CaseOutcome, index: usize) -> Vec<f64> {
    o.trajectory
        .as_ref()
        .map(|tr| tr.section.iter().map(|y| y[index]).collect())
        .unwrap_or_default()
}

pub(super) fn case_settings(ctx: &Context, kept: u64) -> Value {
    json!({
        "transient_periods": ctx.transient(),
        "kept_periods": kept,
        "exponent_periods": ctx.exponent_periods(),
        "samples_per_period": SAMPLES_PER_PERIOD,
        "integrator": ctx.integrator(),
        "initial_state": "zero",
    })
}

pub(super) fn motion_checks(
    study: &Study,
    outcomes: &[CaseOutcome],
    labels: &[String],
) -> Vec<ClaimCheck> {
    let mut checks = Vec::new();
    for claim in study.claims {
        if let Claim::Motion { case, expect, text } = *claim {
            if let Some(o) = outcomes.get(case).and_then(|o| o.observables.first()) {
                checks.push(check_motion(text, expect, &labels[case], &o.classification));
            }
        }
    }
    checks
}

pub(super) fn write_section_csv(output: &Output, name: &str, o: &CaseOutcome) -> Result<()> {
    let mut head = vec!["t".to_string()];
    for obs in &o.observables {
        head.push(obs.name.clone());
        head.push(format!("{}_dot", obs.name));
    }
    let mut csv = CsvWriter::create(output.file(name)?, &head)?;
    if let Some(tr) = &o.trajectory {
        for (t, y) in tr.section_times.iter().zip(&tr.section) {
            let mut row = vec![*t];
            for obs in &o.observables {
                row.push(y[obs.index]);
                row.push(y[obs.rate]);
            }
            csv.write_numbers(&row)?;
        }
    }
    csv.finish()?;
    Ok(())
}
