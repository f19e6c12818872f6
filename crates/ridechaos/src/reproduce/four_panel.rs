//! Four-panel figures of single cases: time series, phase portrait, section and spectrum.

use anyhow::Result;
use ridechaos_io::CsvWriter;
use ridechaos_models::vehicle::Seats;
use ridechaos_plot::{FigureSpec, FourPanel, VLine};
use serde_json::{json, Value};

use super::cases::{run_cases, SAMPLES_PER_PERIOD};
use super::figures::{Overrides, Study};
use super::summary::{observable_json, short, verdict_text};
use crate::output::Output;

use super::driver::{
    case, case_settings, motion_checks, section, series, write_section_csv, Context, Outcome,
    SHOWN_PERIODS,
};

/// The spectrum panel's frequency range: up to 4.5 times the forcing frequency.
pub(super) fn shown_bins(freq_hz: &[f64], forcing: f64) -> usize {
    freq_hz.partition_point(|&f| f <= 4.5 * forcing).max(2)
}

pub(super) fn four_panel(
    study: &Study,
    coords: &[&str],
    overrides: Overrides,
    ctx: &Context,
    output: &Output,
) -> Result<Outcome> {
    let kept = ctx.periods();
    let c = case(ctx, overrides, Seats::all(), coords, kept)?;
    let outcomes = run_cases(std::slice::from_ref(&c), ctx.integrator(), ctx.threads)?;
    let o = &outcomes[0];
    let forcing = 1.0 / o.period;
    let mut figures = Vec::new();
    write_section_csv(output, "poincare.csv", o)?;
    if let Some(tr) = &o.trajectory {
        let mut head = vec!["t".to_string()];
        for obs in &o.observables {
            head.push(obs.name.clone());
            head.push(format!("{}_dot", obs.name));
        }
        let mut csv = CsvWriter::create(output.file("timeseries.csv")?, &head)?;
        for (t, y) in tr.times.iter().zip(&tr.states) {
            let mut row = vec![*t];
            for obs in &o.observables {
                row.push(y[obs.index]);
                row.push(y[obs.rate]);
            }
            csv.write_numbers(&row)?;
        }
        csv.finish()?;
        let mut head = vec!["freq_hz".to_string()];
        head.extend(
            o.observables
                .iter()
                .map(|obs| format!("power_db_{}", obs.name)),
        );
        let mut csv = CsvWriter::create(output.file("spectrum.csv")?, &head)?;
        let dbs: Vec<Vec<f64>> = o
            .observables
            .iter()
            .map(|obs| {
                obs.spectrum
                    .as_ref()
                    .map(|s| s.psd_db())
                    .unwrap_or_default()
            })
            .collect();
        if let Some(s) = o.observables.first().and_then(|obs| obs.spectrum.as_ref()) {
            for (i, f) in s.freq_hz.iter().enumerate() {
                let mut row = vec![*f];
                row.extend(dbs.iter().map(|d| d.get(i).copied().unwrap_or(f64::NAN)));
                csv.write_numbers(&row)?;
            }
        }
        csv.finish()?;
        let markers = [
            VLine::new(forcing, "f"),
            VLine::new(2.0 * forcing, "2f"),
            VLine::new(3.0 * forcing, "3f"),
        ];
        for (obs, db) in o.observables.iter().zip(&dbs) {
            let Some(spectrum) = &obs.spectrum else {
                continue;
            };
            let x = series(o, obs.index);
            let x_dot = series(o, obs.rate);
            let from = x
                .len()
                .saturating_sub(SHOWN_PERIODS * SAMPLES_PER_PERIOD as usize + 1);
            let sx = section(o, obs.index);
            let sy = section(o, obs.rate);
            let shown = shown_bins(&spectrum.freq_hz, forcing);
            let name = format!("fourpanel_{}.png", obs.name);
            let cl = &obs.classification;
            let spec = FigureSpec::new(
                output.file(&name)?,
                format!(
                    "Figure {}: {} ({}; ridechaos: {})",
                    study.number,
                    obs.name,
                    overrides_text(overrides),
                    verdict_text(cl.verdict, cl.period)
                ),
                "",
                "",
            )
            .with_size(1200, 900);
            ridechaos_plot::four_panel(
                &spec,
                &FourPanel {
                    name: &obs.name,
                    unit: "m",
                    t: &tr.times[from..],
                    x: &x[from..],
                    x_dot: &x_dot[from..],
                    freq: &spectrum.freq_hz[..shown],
                    power_db: &db[..shown],
                    spectrum_markers: &markers,
                    section_x: &sx,
                    section_x_dot: &sy,
                },
            )?;
            figures.push((name, spec.size));
        }
    }
    let label = overrides_text(overrides);
    let cases: Vec<Value> = o
        .observables
        .iter()
        .map(|obs| observable_json(&label, obs))
        .collect();
    Ok(Outcome {
        params: c.params,
        seats: c.seats,
        settings: case_settings(ctx, kept),
        result: json!({"cases": cases}),
        checks: motion_checks(study, &outcomes, &[label]),
        figures,
    })
}

/// The case in words: its overrides, or the default case.
pub(super) fn overrides_text(overrides: Overrides) -> String {
    if overrides.is_empty() {
        "default case, phase_fr = 35 deg".to_string()
    } else {
        overrides
            .iter()
            .map(|(n, v)| format!("{n} = {}", short(*v)))
            .collect::<Vec<_>>()
            .join(", ")
    }
}
