//! Autocorrelations of single cases and their decorrelation times.

use anyhow::{anyhow, Result};
use ridechaos_core::analysis::autocorr::autocorrelation as autocorrelation_of;
use ridechaos_io::CsvWriter;
use ridechaos_models::vehicle::Seats;
use ridechaos_plot::{Curve, FigureSpec};
use serde_json::{json, Value};

use super::cases::{run_cases, SAMPLES_PER_PERIOD};
use super::figures::{Claim, Overrides, Study};
use super::summary::{observable_json, Agreement, ClaimCheck};
use crate::output::Output;

use super::driver::{case, case_settings, series, Context, Outcome, DECORRELATION_THRESHOLD};
use super::four_panel::overrides_text;

pub(super) fn autocorr(
    study: &Study,
    coords: &[&str],
    overrides: Overrides,
    max_lag_periods: u64,
    ctx: &Context,
    output: &Output,
) -> Result<Outcome> {
    let kept = ctx.periods();
    let c = case(ctx, overrides, Seats::all(), coords, kept)?;
    let outcomes = run_cases(std::slice::from_ref(&c), ctx.integrator(), ctx.threads)?;
    let o = &outcomes[0];
    let dt = o.period / SAMPLES_PER_PERIOD as f64;
    let lag_periods = max_lag_periods.min(kept.saturating_sub(1)).max(1);
    let max_lag = (lag_periods * SAMPLES_PER_PERIOD) as usize;
    let mut acfs = Vec::new();
    for obs in &o.observables {
        let x = series(o, obs.index);
        let acf = autocorrelation_of(&x, dt, max_lag.min(x.len().saturating_sub(1)))
            .map_err(|e| anyhow!("autocorrelation of {}: {e}", obs.name))?;
        acfs.push(acf);
    }
    let mut head = vec!["lag_s".to_string()];
    head.extend(o.observables.iter().map(|obs| format!("r_{}", obs.name)));
    let mut csv = CsvWriter::create(output.file("autocorr.csv")?, &head)?;
    if let Some(first) = acfs.first() {
        for (i, lag) in first.lag_s.iter().enumerate() {
            let mut row = vec![*lag];
            row.extend(acfs.iter().map(|a| a.r.get(i).copied().unwrap_or(f64::NAN)));
            csv.write_numbers(&row)?;
        }
    }
    csv.finish()?;
    let names: Vec<String> = o.observables.iter().map(|obs| obs.name.clone()).collect();
    let curves: Vec<Curve<'_>> = acfs
        .iter()
        .zip(&names)
        .map(|(a, n)| Curve::new(n, &a.lag_s, &a.r))
        .collect();
    let label = overrides_text(overrides);
    let spec = FigureSpec::new(
        output.file("autocorr.png")?,
        format!("Figure {}: autocorrelation ({label})", study.number),
        "lag (s)",
        "R (normalised)",
    );
    ridechaos_plot::autocorrelation(&spec, &curves)?;
    let per_coord: Vec<Value> = acfs
        .iter()
        .zip(&o.observables)
        .map(|(a, obs)| {
            let tail_from = a.r.len() * 3 / 4;
            let tail = a.r[tail_from..].iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            json!({
                "coord": obs.name,
                "decorrelation_time_s": a.decorrelation_time(DECORRELATION_THRESHOLD),
                "decorrelation_threshold": DECORRELATION_THRESHOLD,
                "first_zero_crossing_s": a.first_zero_crossing(),
                "max_lag_s": a.lag_s.last(),
                "max_abs_r_last_quarter": tail,
                "classification": observable_json(&label, obs),
            })
        })
        .collect();
    let mut checks = Vec::new();
    for claim in study.claims {
        if let Claim::Decays { text } = *claim {
            let decayed: Vec<bool> = acfs
                .iter()
                .map(|a| a.decorrelation_time(DECORRELATION_THRESHOLD).is_some())
                .collect();
            let parts: Vec<String> = per_coord
                .iter()
                .map(|v| {
                    format!(
                        "{}: {}; max |R| over the last quarter of the lags (up to {:.1} s) {:.2}",
                        v["coord"].as_str().unwrap_or("?"),
                        match v["decorrelation_time_s"].as_f64() {
                            Some(t) =>
                                format!("|R| stays below {DECORRELATION_THRESHOLD} from {t:.2} s"),
                            None => format!("|R| does not stay below {DECORRELATION_THRESHOLD}"),
                        },
                        v["max_lag_s"].as_f64().unwrap_or(f64::NAN),
                        v["max_abs_r_last_quarter"].as_f64().unwrap_or(f64::NAN)
                    )
                })
                .collect();
            checks.push(ClaimCheck {
                claim: text.to_string(),
                finding: parts.join("; "),
                agreement: if decayed.iter().all(|d| *d) {
                    Agreement::Agrees
                } else if decayed.iter().any(|d| *d) {
                    Agreement::PartlyAgrees
                } else {
                    Agreement::Disagrees
                },
            });
        }
    }
    Ok(Outcome {
        params: c.params,
        seats: c.seats,
        settings: json!({"window": case_settings(ctx, kept), "max_lag_periods": lag_periods}),
        result: json!({"coords": per_coord}),
        checks,
        figures: vec![("autocorr.png".to_string(), spec.size)],
    })
}
