//! Bifurcation diagrams: a sweep of one parameter, section samples and verdicts per point.

use anyhow::{anyhow, Result};
use ridechaos_core::sweep::{Collect, Direction, GridOptions, RunControl, Sweep, SweepMode};
use ridechaos_io::{Cell, CsvWriter};
use ridechaos_models::vehicle::{Seats, Vehicle, STATE_LEN};
use ridechaos_plot::{Colormap, DensityPanel, FigureSpec};
use serde_json::{json, Value};

use super::figures::{Bifurcation, Claim, Study};
use super::summary::{
    bands, check_bands, check_motion, irregular_bands, non_period1_bands, short, verdict_counts,
    PointVerdict,
};
use crate::continuation::{vehicle_branches, Family};
use crate::output::Output;
use crate::sweep::{build_grid, param_label, parse_coords};
use ridechaos_core::simulation::Window;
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
        &crate::sweep::bifurcation::POINTS_HEADER,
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
    let irregular = irregular_bands(&values, &verdicts);
    let (bifurcations, continuation_note) = period_one_bifurcations(b, ctx, params, seats, step);
    let bounds = band_bounds(
        &non_period1_bands(&values, &verdicts),
        &bifurcations,
        step,
        (grid.from(), grid.last()),
    );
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
            "irregular_bands": irregular,
            "verdict_counts": verdict_counts(&verdicts),
            "bifurcations": bifurcations,
            "non_period1_band_bounds": bounds,
            "continuation_note": continuation_note,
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
        reason: None,
        advice: None,
        evidence: Evidence {
            zero_one_k: o.zero_one_k,
            distinct_section_points: o.distinct_points,
            ..Evidence::default()
        },
    }
}

/// The bifurcations of the period-1 orbit over the study's range, by continuation from
/// the orbit settled at its start (and the doubled branches at period doublings), as
/// `{kind, param, period, secondary_frequency_hz}`; a note when the continuation failed.
fn period_one_bifurcations(
    b: &Bifurcation,
    ctx: &Context,
    params: ridechaos_models::vehicle::Params,
    seats: Seats,
    step: f64,
) -> (Vec<Value>, Option<String>) {
    let family = Family {
        base: params,
        seats,
        name: b.param.to_string(),
        lo: b.from.min(b.to),
        hi: b.from.max(b.to),
    };
    let window = Window {
        transient_periods: ctx.transient(),
        kept_periods: 1,
        samples_per_period: 0,
        max_step: f64::INFINITY,
    };
    match vehicle_branches(
        &family,
        b.from,
        b.to,
        step,
        1,
        ctx.integrator(),
        &window,
        true,
    ) {
        Ok((branches, _)) => {
            let mut list: Vec<Value> = branches
                .iter()
                .flat_map(|br| br.bifurcations.iter())
                .map(|x| {
                    json!({
                        "kind": x.kind.name(),
                        "param": x.param,
                        "period": x.period,
                        "secondary_frequency_hz": x.secondary_frequency_hz,
                    })
                })
                .collect();
            list.sort_by(|a, b| {
                a["param"]
                    .as_f64()
                    .unwrap_or(0.0)
                    .total_cmp(&b["param"].as_f64().unwrap_or(0.0))
            });
            (list, None)
        }
        Err(e) => (Vec::new(), Some(format!("continuation failed: {e}"))),
    }
}

/// What bounds each end of each band that is not period-1, as `{from, to, lower, upper}`.
///
/// The rule: a bifurcation of the period-1 orbit bounds a band's end when it lies within one
/// grid `step` of it (the crossing lies between the band's edge and its regular neighbour,
/// and the continuation's own step places it to within a step). Each end is
/// `{value, range_end, bifurcation, inside}`: `range_end` when the end is the first or last
/// grid value `first`/`last`; `bifurcation` the nearest within one step (or null); without
/// one, `inside` the nearest bifurcation farther inside the band, in the half next to that
/// end, with its distance in grid steps (`steps`): between the edge and it, the period-1
/// orbit of the regular neighbour stays stable, so the band's irregular motion coexists
/// with it there.
fn band_bounds(
    bands: &[super::summary::Band],
    bifurcations: &[Value],
    step: f64,
    (first, last): (f64, f64),
) -> Vec<Value> {
    let param = |b: &Value| b["param"].as_f64().unwrap_or(f64::NAN);
    let nearest = |x: f64, keep: &dyn Fn(f64) -> bool| -> Option<&Value> {
        bifurcations
            .iter()
            .filter(|b| keep(param(b)))
            .min_by(|a, b| (param(a) - x).abs().total_cmp(&(param(b) - x).abs()))
    };
    let tol = 1e-9 * step.abs().max(1.0);
    let end = |x: f64, mid: f64| -> Value {
        let range_end = (x - first).abs() <= tol || (x - last).abs() <= tol;
        let bounding = nearest(x, &|p| (p - x).abs() <= step + tol);
        let inside = match bounding {
            Some(_) => None,
            None => nearest(x, &|p| {
                (p - x) * (mid - x) > 0.0 && (p - x).abs() <= (mid - x).abs()
            }),
        };
        json!({
            "value": x,
            "range_end": range_end,
            "bifurcation": bounding,
            "inside": inside.map(|b| {
                let mut b = b.clone();
                b["steps"] = json!((param(&b) - x).abs() / step);
                b
            }),
        })
    };
    bands
        .iter()
        .map(|band| {
            let mid = 0.5 * (band.from + band.to);
            json!({
                "from": band.from,
                "to": band.to,
                "lower": end(band.from, mid),
                "upper": end(band.to, mid),
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reproduce::summary::Band;

    fn band(from: f64, to: f64) -> Band {
        Band {
            from,
            to,
            index_from: 0,
            index_to: 0,
            points: 0,
            verdict: "not period-1".into(),
            period: None,
        }
    }

    fn bif(kind: &str, param: f64) -> Value {
        json!({"kind": kind, "param": param, "period": 1})
    }

    #[test]
    fn a_bifurcation_bounds_a_band_end_only_within_one_step() {
        // Grid 0, 1, ..., 360 (step 1). Bands 0-20 and 309-360 as in the 11-DOF sweep
        // against phase_fr, plus 33-86.
        let bands = [band(0.0, 20.0), band(33.0, 86.0), band(309.0, 360.0)];
        let list = [
            bif("neimark-sacker", 19.56), // inside 0-20, 0.44 step from its upper end
            bif("neimark-sacker", 32.48), // outside 33-86, 0.52 step below it
            bif("fold", 88.5),            // 2.5 steps above 86: does not bound it
            bif("neimark-sacker", 311.39), // 2.39 steps inside 309-360
        ];
        let out = band_bounds(&bands, &list, 1.0, (0.0, 360.0));
        let at = |i: usize, side: &str, key: &str| out[i][side][key].clone();
        // 0-20: the range's start; NS 19.56 bounds its upper end.
        assert_eq!(at(0, "lower", "range_end"), json!(true));
        assert_eq!(at(0, "lower", "bifurcation"), Value::Null);
        assert_eq!(at(0, "upper", "bifurcation")["param"], json!(19.56));
        assert_eq!(at(0, "upper", "range_end"), json!(false));
        // 33-86: NS 32.48 bounds its lower end; the fold 2.5 steps out bounds nothing and
        // is not inside.
        assert_eq!(at(1, "lower", "bifurcation")["param"], json!(32.48));
        assert_eq!(at(1, "upper", "bifurcation"), Value::Null);
        assert_eq!(at(1, "upper", "inside"), Value::Null);
        // 309-360: NS 311.39 is farther than one step, inside the band.
        assert_eq!(at(2, "lower", "bifurcation"), Value::Null);
        let inside = at(2, "lower", "inside");
        assert_eq!(inside["param"], json!(311.39));
        assert!((inside["steps"].as_f64().unwrap() - 2.39).abs() < 1e-9);
        assert_eq!(at(2, "upper", "range_end"), json!(true));
        // Exactly one step away still bounds; a step and a half does not.
        let edge = band_bounds(&[band(10.0, 20.0)], &[bif("fold", 9.0)], 1.0, (0.0, 30.0));
        assert_eq!(edge[0]["lower"]["bifurcation"]["param"], json!(9.0));
        let far = band_bounds(&[band(10.0, 20.0)], &[bif("fold", 8.5)], 1.0, (0.0, 30.0));
        assert_eq!(far[0]["lower"]["bifurcation"], Value::Null);
    }
}
