//! Body heave, pitch and roll of single cases side by side.

use anyhow::Result;
use ridechaos_io::CsvWriter;
use ridechaos_models::vehicle::Seats;
use ridechaos_plot::{Axes, Curve, FigureSpec, Panel};
use serde_json::json;

use super::cases::{run_cases, Case, SAMPLES_PER_PERIOD};
use super::figures::{Overrides, Study};
use super::summary::observable_json;
use crate::output::Output;

use super::driver::{case, case_settings, motion_checks, series, Context, Outcome, SHOWN_PERIODS};

/// The body modes: state name, label, lever arm (m) turning the angle into a vertical
/// displacement, and the mode's name.
pub(super) const MODES: [(&str, &str, &str); 3] = [
    ("z_s", "heave z_s (m)", "heave"),
    ("theta", "pitch θ (rad)", "pitch"),
    ("phi", "roll φ (rad)", "roll"),
];

pub(super) fn modes(
    study: &Study,
    cases: &[(&'static str, Overrides)],
    ctx: &Context,
    output: &Output,
) -> Result<Outcome> {
    let kept = ctx.periods();
    let list: Vec<Case> = cases
        .iter()
        .map(|(_, ov)| case(ctx, ov, Seats::all(), &["z_s"], kept))
        .collect::<Result<_>>()?;
    let outcomes = run_cases(&list, ctx.integrator(), ctx.threads)?;
    let labels: Vec<String> = cases.iter().map(|(l, _)| l.to_string()).collect();
    let mut summaries = Vec::new();
    let mut data: Vec<(Vec<f64>, [Vec<f64>; 3])> = Vec::new();
    for (i, (o, c)) in outcomes.iter().zip(&list).enumerate() {
        let Some(tr) = &o.trajectory else {
            continue;
        };
        let index = |name: &str| o.names.iter().position(|n| n == name).unwrap_or(0);
        let s: [Vec<f64>; 3] = MODES.map(|(name, _, _)| series(o, index(name)));
        let mut csv = CsvWriter::create(
            output.file(&format!("modes_{}.csv", i + 1))?,
            &["t", "z_s", "theta", "phi"],
        )?;
        for (n, t) in tr.times.iter().enumerate() {
            csv.write_numbers(&[*t, s[0][n], s[1][n], s[2][n]])?;
        }
        csv.finish()?;
        let rms = |v: &[f64]| {
            let mean = v.iter().sum::<f64>() / v.len().max(1) as f64;
            (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / v.len().max(1) as f64).sqrt()
        };
        let r = [rms(&s[0]), rms(&s[1]), rms(&s[2])];
        // Angles as vertical displacements at the body's extreme points: pitch at the
        // front axle (a), roll at the wheels (s/2).
        let equivalent = [r[0], r[1] * c.params.a, r[2] * 0.5 * c.params.s];
        let dominant = (0..3)
            .max_by(|&a, &b| equivalent[a].total_cmp(&equivalent[b]))
            .unwrap_or(0);
        summaries.push(json!({
            "label": labels[i],
            "rms": {"z_s_m": r[0], "theta_rad": r[1], "phi_rad": r[2]},
            "equivalent_displacement_m": {
                "heave": equivalent[0],
                "pitch_at_front_axle": equivalent[1],
                "roll_at_wheel": equivalent[2],
            },
            "dominant": MODES[dominant].2,
            "classification": observable_json(&labels[i], &o.observables[0]),
        }));
        let from = tr
            .times
            .len()
            .saturating_sub(SHOWN_PERIODS * SAMPLES_PER_PERIOD as usize + 1);
        data.push((tr.times[from..].to_vec(), s.map(|v| v[from..].to_vec())));
    }
    let mut panels = Vec::new();
    for (m, (_, label, _)) in MODES.iter().enumerate() {
        for (i, (t, s)) in data.iter().enumerate() {
            panels.push(Panel::time_series(
                Axes::new(
                    if m == 0 {
                        labels[i].clone()
                    } else {
                        String::new()
                    },
                    "t (s)",
                    label.to_string(),
                ),
                &[Curve::new("", t, &s[m])],
            ));
        }
    }
    let mut figures = Vec::new();
    if !panels.is_empty() {
        let spec = FigureSpec::new(
            output.file("modes.png")?,
            format!(
                "Figure {}: body heave, pitch and roll (last {SHOWN_PERIODS} periods)",
                study.number
            ),
            "",
            "",
        )
        .with_size(1400, 1000);
        ridechaos_plot::multi_panel(&spec, data.len().max(1), &panels)?;
        figures.push(("modes.png".to_string(), spec.size));
    }
    Ok(Outcome {
        params: ctx.params(&[])?,
        seats: Seats::all(),
        settings: case_settings(ctx, kept),
        result: json!({"cases": summaries}),
        checks: motion_checks(study, &outcomes, &labels),
        figures,
    })
}
