//! Poincare sections of single cases.

use anyhow::Result;
use ridechaos_models::vehicle::Seats;
use ridechaos_plot::{Axes, FigureSpec, Panel};
use serde_json::{json, Value};

use super::cases::{run_cases, Case};
use super::figures::{Overrides, Study};
use super::summary::{observable_json, verdict_text};
use crate::output::Output;

use super::driver::{
    case, case_settings, motion_checks, section, title, unit_label, write_section_csv, Context,
    Outcome,
};

pub(super) fn sections(
    study: &Study,
    coords: &[&str],
    models: &[usize],
    overrides: Overrides,
    periods: (u64, u64),
    ctx: &Context,
    output: &Output,
) -> Result<Outcome> {
    let kept = ctx.periods_of(periods);
    let cases: Vec<Case> = models
        .iter()
        .map(|&m| case(ctx, overrides, Seats::paper_order(m), coords, kept))
        .collect::<Result<_>>()?;
    let outcomes = run_cases(&cases, ctx.integrator(), ctx.threads)?;
    let labels: Vec<String> = outcomes.iter().map(|o| format!("{} DOF", o.dof)).collect();
    for o in &outcomes {
        write_section_csv(output, &format!("poincare_{}dof.csv", o.dof), o)?;
    }
    let data: Vec<Vec<(Vec<f64>, Vec<f64>)>> = coords
        .iter()
        .enumerate()
        .map(|(k, _)| {
            outcomes
                .iter()
                .map(|o| {
                    let obs = &o.observables[k];
                    (section(o, obs.index), section(o, obs.rate))
                })
                .collect()
        })
        .collect();
    let mut panels = Vec::new();
    for (k, name) in coords.iter().enumerate() {
        for (m, o) in outcomes.iter().enumerate() {
            let c = &o.observables[k].classification;
            let caption = format!(
                "{}, {}: {}",
                labels[m],
                name,
                verdict_text(c.verdict, c.period)
            );
            let (x, y) = &data[k][m];
            if x.is_empty() {
                continue;
            }
            panels.push(Panel::poincare(
                Axes::new(caption, unit_label(name), format!("d{name}/dt (m/s)")),
                x,
                y,
            ));
        }
    }
    let columns = if outcomes.len() > 1 {
        outcomes.len()
    } else {
        coords.len()
    };
    let rows = panels.len().div_ceil(columns.max(1)) as u32;
    let width = if columns > 2 {
        360 * columns as u32
    } else {
        1200
    };
    let spec = FigureSpec::new(output.file("poincare.png")?, title(study), "", "")
        .with_size(width, 380 * rows + 120);
    let mut figures = Vec::new();
    if !panels.is_empty() {
        ridechaos_plot::multi_panel(&spec, columns, &panels)?;
        figures.push(("poincare.png".to_string(), spec.size));
    }
    let models_json: Vec<Value> = outcomes
        .iter()
        .zip(models)
        .map(|(o, &m)| {
            json!({
                "dof": o.dof,
                "seats": Seats::paper_order(m).to_string(),
                "verdict": o.observables[0].classification.verdict.name(),
                "period": o.observables[0].classification.period,
                "observables": o.observables.iter().map(|obs| observable_json(&format!("{} DOF", o.dof), obs)).collect::<Vec<_>>(),
            })
        })
        .collect();
    let by_dof: serde_json::Map<String, Value> = outcomes
        .iter()
        .map(|o| {
            let c = &o.observables[0].classification;
            (o.dof.to_string(), json!(verdict_text(c.verdict, c.period)))
        })
        .collect();
    Ok(Outcome {
        params: ctx.params(overrides)?,
        seats: Seats::paper_order(*models.last().unwrap_or(&4)),
        settings: case_settings(ctx, kept),
        result: json!({"models": models_json, "verdict_by_dof": by_dof}),
        checks: motion_checks(study, &outcomes, &labels),
        figures,
    })
}
