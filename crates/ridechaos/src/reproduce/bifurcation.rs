//! Bifurcation diagrams: a sweep of one parameter, section samples and verdicts per point.

use anyhow::{anyhow, Result};
use ridechaos_core::sweep::{Collect, Direction, GridOptions, RunControl, Sweep, SweepMode};
use ridechaos_io::{Cell, CsvWriter};
use ridechaos_models::vehicle::{Seats, Vehicle, STATE_LEN};
use ridechaos_plot::{Colormap, DensityPanel, FigureSpec};
use serde_json::{json, Value};

use super::figures::{Bifurcation, Claim, Study};
use super::summary::{
    bands, check_bands, check_motion, irregular_bands, short, verdict_counts, PointVerdict,
};
use crate::output::Output;
use crate::sweep::{build_grid, param_label, parse_coords};
use ridechaos_core::sweep::{PointOutcome, PointSettings};
use ridechaos_models::vehicle::VehicleTask;

use super::driver::{title, unit_label, Context, Outcome};

pub(super) fn bifurcation(
    study: &Study,
    b: &Bifurcation,
    ctx: &Context,
    output: &Output,
) -> Result<Outcome> {
    let params = ctx.params(b.overrides)?;
    let seats = Seats::paper_order(b.seats);
    let vehicle = Vehicle::new(&params, seats)?;
    let names: Vec<String> = b.coords.iter().map(|s| s.to_string()).collect();
    let coords = parse_coords(&names, &vehicle)?;
    let step = if ctx.quick { b.quick_step } else { b.step };
    let grid = build_grid(b.from, b.to, step, &GridOptions::DEFAULT)?;
    let settings = PointSettings {
        integrator: ctx.integrator(),
        transient: ctx.transient(),
        periods: ctx.periods(),
        min_transient_s: 0.0,
        min_window_s: 0.0,
        max_step: f64::INFINITY,
        lyapunov: !ctx.quick,
    };
    let task = VehicleTask::new(
        params,
        seats,
        vec![b.param.to_string()],
        coords.clone(),
        settings.clone(),
        vehicle.dof(),
    );
    let sweep = Sweep::new(grid, Direction::Up, SweepMode::Continuation);
    let mut sink = Collect::new();
    sweep
        .run(
            &task,
            &[0.0; STATE_LEN],
            &RunControl::new(),
            &mut sink,
            &mut (),
        )
        .map_err(|e| anyhow!("{e}"))?;
    let records = sink.records;

    let mut samples = CsvWriter::create(
        output.file("bifurcation.csv")?,
        &["param", "coord", "value"],
    )?;
    let mut points = CsvWriter::create(
        output.file("points.csv")?,
        &[
            "index",
            "param",
            "verdict",
            "period",
            "mle_per_s",
            "zero_one_k",
            "distinct_points",
        ],
    )?;
    let mut series: Vec<(Vec<f64>, Vec<f64>)> = vec![(Vec::new(), Vec::new()); coords.len()];
    let mut values = Vec::new();
    let mut verdicts: Vec<PointVerdict> = Vec::new();
    for r in &records {
        let (p, o) = (&r.point, &r.output);
        for ((c, section), s) in coords.iter().zip(&o.section).zip(series.iter_mut()) {
            for &v in section {
                samples.write_row(&[Cell::Num(p.value), Cell::Text(&c.name), Cell::Num(v)])?;
                s.0.push(p.value);
                s.1.push(v);
            }
        }
        let opt = |x: Option<f64>| x.map_or(Cell::Text(""), Cell::Num);
        points.write_row(&[
            Cell::Num(p.index as f64),
            Cell::Num(p.value),
            Cell::Text(o.verdict.name()),
            opt(o.period.map(|k| k as f64)),
            opt(o.mle_per_s),
            opt(o.zero_one_k),
            opt(o.distinct_points.map(|k| k as f64)),
        ])?;
        values.push(p.value);
        verdicts.push((o.verdict, o.period));
    }
    samples.finish()?;
    points.finish()?;

    let labels: Vec<String> = coords.iter().map(|c| unit_label(&c.name)).collect();
    let panels: Vec<DensityPanel<'_>> = series
        .iter()
        .zip(&labels)
        .filter(|((xs, _), _)| !xs.is_empty())
        .map(|((xs, ys), label)| DensityPanel {
            y_label: label,
            x: xs,
            y: ys,
        })
        .collect();
    let mut figures = Vec::new();
    if !panels.is_empty() {
        let columns = if panels.len() > 2 { 2 } else { 1 };
        let rows = panels.len().div_ceil(columns) as u32;
        let spec = FigureSpec::new(
            output.file("bifurcation.png")?,
            title(study),
            param_label(b.param),
            "",
        )
        .with_size(if columns == 2 { 1200 } else { 1000 }, 280 * rows + 140);
        ridechaos_plot::bifurcation(&spec, &panels, columns, Colormap::Grey)?;
        figures.push(("bifurcation.png".to_string(), spec.size));
    }

    let mut checks = Vec::new();
    for claim in study.claims {
        match *claim {
            Claim::IrregularBands {
                bands: claimed,
                text,
            } => {
                checks.push(check_bands(text, &values, &verdicts, claimed));
            }
            Claim::MotionAt {
                value,
                expect,
                text,
            } => {
                let i = nearest(&values, value);
                let r = &records[i];
                let c = point_classification(&r.output);
                checks.push(check_motion(
                    text,
                    expect,
                    &format!("{} = {}", b.param, short(r.point.value)),
                    &c,
                ));
            }
            _ => {}
        }
    }
    let all = bands(&values, &verdicts);
    Ok(Outcome {
        params,
        seats,
        settings: json!({
            "param": b.param,
            "from": b.from,
            "to": b.to,
            "step": step,
            "count": grid.len(),
            "mode": "continuation",
            "direction": "up",
            "initial_state": "zero",
            "coords": b.coords,
            "transient_periods": ctx.transient(),
            "kept_periods": ctx.periods(),
            "integrator": ctx.integrator(),
            "lyapunov": settings.lyapunov,
        }),
        result: json!({
            "param": b.param,
            "from": b.from,
            "to": b.to,
            "step": step,
            "count": grid.len(),
            "bands": all,
            "irregular_bands": irregular_bands(&values, &verdicts),
            "verdict_counts": verdict_counts(&verdicts),
        }),
        checks,
        figures,
    })
}

/// How many points have each section period (`none`: no period up to 16).
pub(super) fn period_counts(points: &[PointVerdict]) -> Value {
    let mut map = serde_json::Map::new();
    for (_, k) in points {
        let key = k.map_or("none".to_string(), |k| format!("period {k}"));
        let entry = map.entry(key).or_insert(json!(0));
        *entry = json!(entry.as_u64().unwrap_or(0) + 1);
    }
    Value::Object(map)
}

pub(super) fn nearest(values: &[f64], x: f64) -> usize {
    values
        .iter()
        .enumerate()
        .min_by(|a, b| (a.1 - x).abs().total_cmp(&(b.1 - x).abs()))
        .map_or(0, |(i, _)| i)
}

/// A classification rebuilt from a sweep point, for the claim checks.
pub(super) fn point_classification(
    o: &PointOutcome,
) -> ridechaos_core::analysis::classify::Classification {
    use ridechaos_core::analysis::classify::{Classification, Evidence};
    Classification {
        verdict: o.verdict,
        period: o.period,
        mle_per_s: o.mle_per_s,
        evidence: Evidence {
            zero_one_k: o.zero_one_k,
            distinct_section_points: o.distinct_points,
            ..Evidence::default()
        },
    }
}
