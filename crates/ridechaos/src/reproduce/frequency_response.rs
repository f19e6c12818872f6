//! Frequency responses: up and down sweeps of the forcing frequency with jumps and
//! hysteresis.

use anyhow::{anyhow, Result};
use ridechaos_core::analysis::classify::Verdict;
use ridechaos_core::analysis::period::{detect_period, PeriodParams};
use ridechaos_core::sweep::jumps::find_jumps;
use ridechaos_core::sweep::{
    Collect, Direction, GridOptions, Point, RunControl, Sweep, SweepMode, Threshold,
};
use ridechaos_io::{Cell, CsvWriter};
use ridechaos_models::vehicle::{Seats, Vehicle};
use ridechaos_plot::{Axes, Curve, FigureSpec, FrequencyResponse, Jump as PlotJump, Panel};
use serde_json::{json, Value};

use super::figures::{Claim, Response, Study};
use super::summary::{check_jumps, jump_events, non_period1_bands, JumpEvent, PointVerdict};
use crate::output::Output;
use crate::sweep::frequency_response::{DEFAULT_SETTLE_TOLERANCE, SETTLED_KEPT_PERIODS};
use crate::sweep::{build_grid, parse_coords};
use ridechaos_core::sweep::{PointOutcome, PointSettings};
use ridechaos_models::vehicle::{
    ChainState, Coord, PredictedChain, Settling, VehicleTask, CHAIN_START,
};

use super::bifurcation::period_counts;
use super::driver::{title, Context, Outcome};

/// The jump events of one coordinate, each with its largest jump.
pub(super) type CoordEvents = (String, Vec<(JumpEvent, ridechaos_core::sweep::Jump)>);

pub(super) type Records = Vec<ridechaos_core::sweep::Record<Point, PointOutcome, ChainState>>;

pub(super) fn frequency_response(
    study: &Study,
    r: &Response,
    ctx: &Context,
    output: &Output,
) -> Result<Outcome> {
    let params = ctx.params(&[])?;
    let seats = Seats::all();
    let vehicle = Vehicle::new(&params, seats)?;
    let names: Vec<String> = r.coords.iter().map(|s| s.to_string()).collect();
    let coords = parse_coords(&names, &vehicle)?;
    let step = if ctx.quick { r.quick_step } else { r.step };
    let grid = build_grid(r.from, r.to, step, &GridOptions::DEFAULT)?;
    let (transient, kept) = r.window;
    let settings = PointSettings {
        integrator: ctx.integrator(),
        transient,
        periods: kept,
        min_transient_s: r.min_transient_s,
        min_window_s: 0.0,
        max_step: r.max_step,
        lyapunov: false,
    };
    let task = VehicleTask::new(
        params,
        seats,
        vec!["freq".to_string()],
        coords.clone(),
        settings,
        vehicle.dof(),
    )
    // The response reads amplitudes and its own section-period test: Newton at each of
    // the 2 x 9,991 points would more than double the run.
    .without_orbit_confirmation()
    // A settled frequency keeps what `frequency-response` keeps: its amplitude and the
    // period-1 test over three section points (`section_period`).
    .with_settling(Settling {
        tolerance: DEFAULT_SETTLE_TOLERANCE,
        kept_periods: SETTLED_KEPT_PERIODS,
    });
    let run = |direction: Direction| -> Result<Records> {
        let sweep = Sweep::new(grid, direction, SweepMode::Continuation);
        let mut sink = Collect::new();
        sweep
            .run(
                &PredictedChain(&task),
                &CHAIN_START,
                &RunControl::new(),
                &mut sink,
                &mut (),
            )
            .map_err(|e| anyhow!("{e}"))?;
        Ok(sink.records)
    };
    let (up, down) = if ctx.threads >= 2 {
        std::thread::scope(|s| {
            let handle = s.spawn(|| run(Direction::Down));
            let up = run(Direction::Up);
            let down = handle
                .join()
                .unwrap_or_else(|_| Err(anyhow!("the down-sweep panicked")));
            (up, down)
        })
    } else {
        (run(Direction::Up), run(Direction::Down))
    };
    let (up, down) = (up?, down?);
    let n = grid.len();
    let freqs: Vec<f64> = grid.values().collect();
    // amplitude[direction][coord][grid index], verdicts[direction][grid index]
    let mut amplitude = vec![vec![vec![f64::NAN; n]; coords.len()]; 2];
    let mut verdicts: Vec<Vec<PointVerdict>> = vec![vec![(Verdict::Diverged, None); n]; 2];
    let mut csv = CsvWriter::create(
        output.file("frequency_response.csv")?,
        &["freq_hz", "direction", "coord", "amplitude"],
    )?;
    let mut points = CsvWriter::create(
        output.file("points.csv")?,
        &[
            "freq_hz",
            "direction",
            "section_period",
            "verdict",
            "period",
        ],
    )?;
    for (d, (records, name)) in [(&up, "up"), (&down, "down")].into_iter().enumerate() {
        for rec in records {
            let i = rec.point.index;
            for (k, c) in coords.iter().enumerate() {
                let a = rec.output.amplitude[k];
                amplitude[d][k][i] = a;
                csv.write_row(&[
                    Cell::Num(rec.point.value),
                    Cell::Text(name),
                    Cell::Text(&c.name),
                    Cell::Num(a),
                ])?;
            }
            let period = section_period(&rec.output, r.period_tolerance);
            verdicts[d][i] = match period {
                Some(k) => (Verdict::Periodic, Some(k)),
                None if rec.output.verdict == Verdict::Diverged => (Verdict::Diverged, None),
                None => (Verdict::QuasiPeriodic, None),
            };
            points.write_row(&[
                Cell::Num(rec.point.value),
                Cell::Text(name),
                period.map_or(Cell::Text(""), |k| Cell::Num(k as f64)),
                Cell::Text(rec.output.verdict.name()),
                rec.output
                    .period
                    .map_or(Cell::Text(""), |k| Cell::Num(k as f64)),
            ])?;
        }
    }
    csv.finish()?;
    points.finish()?;

    let threshold = Threshold {
        relative: r.jump_relative,
        absolute: r.jump_absolute,
    };
    let merge_hz = (10.0 * step).max(0.05);
    let mut events: [Vec<CoordEvents>; 2] = [Vec::new(), Vec::new()];
    for (d, direction) in [Direction::Up, Direction::Down].into_iter().enumerate() {
        for (k, c) in coords.iter().enumerate() {
            let jumps = find_jumps(&freqs, &amplitude[d][k], direction, &threshold)?;
            events[d].push((c.name.clone(), jump_events(&jumps, merge_hz)));
        }
    }
    let event_json = |d: usize| -> Value {
        let mut map = serde_json::Map::new();
        for (name, list) in &events[d] {
            let items: Vec<&JumpEvent> = list.iter().map(|(e, _)| e).collect();
            map.insert(name.clone(), json!(items));
        }
        Value::Object(map)
    };

    // The figure: one panel per coordinate, jumps marked.
    let plot_jumps: Vec<Vec<Vec<PlotJump>>> = (0..2)
        .map(|d| {
            events[d]
                .iter()
                .map(|(_, list)| {
                    list.iter()
                        .map(|(_, j)| PlotJump {
                            x: j.frequency(),
                            from: j.amplitude_before,
                            to: j.amplitude_after,
                        })
                        .collect()
                })
                .collect()
        })
        .collect();
    let labels: Vec<String> = coords
        .iter()
        .map(|c| format!("max |{}| ({})", c.name, Coord::unit(&c.name)))
        .collect();
    let panels: Vec<Panel<'_>> = coords
        .iter()
        .enumerate()
        .map(|(k, c)| {
            Panel::frequency_response(
                Axes::new(
                    c.name.clone(),
                    "forcing frequency f (Hz)",
                    labels[k].clone(),
                ),
                &FrequencyResponse {
                    up: Some(Curve::new("up-sweep", &freqs, &amplitude[0][k])),
                    down: Some(Curve::new("down-sweep", &freqs, &amplitude[1][k])),
                    up_jumps: &plot_jumps[0][k],
                    down_jumps: &plot_jumps[1][k],
                },
            )
        })
        .collect();
    let spec = FigureSpec::new(output.file("frequency_response.png")?, title(study), "", "")
        .with_size(1400, 1000);
    ridechaos_plot::multi_panel(&spec, 2, &panels)?;

    let mut checks = Vec::new();
    for claim in study.claims {
        if let Claim::Jumps {
            coords: claimed_coords,
            at_hz,
            tolerance_hz,
            text,
        } = *claim
        {
            let by_coord: Vec<(String, Vec<JumpEvent>)> = events[0]
                .iter()
                .filter(|(name, _)| claimed_coords.contains(&name.as_str()))
                .map(|(name, list)| (name.clone(), list.iter().map(|(e, _)| e.clone()).collect()))
                .collect();
            checks.push(check_jumps(text, at_hz, tolerance_hz, &by_coord));
        }
    }
    let bands_json = |d: usize| json!(non_period1_bands(&freqs, &verdicts[d]));
    Ok(Outcome {
        params,
        seats,
        settings: json!({
            "from": r.from,
            "to": r.to,
            "step": step,
            "count": n,
            "mode": "continuation",
            "directions": ["up", "down"],
            "coords": r.coords,
            "transient_periods": transient,
            "kept_periods": kept,
            "settle_tolerance": DEFAULT_SETTLE_TOLERANCE,
            "settled_kept_periods": SETTLED_KEPT_PERIODS,
            "max_step_s": r.max_step,
            "min_transient_s": r.min_transient_s,
            "period_tolerance_relative_to_amplitude": r.period_tolerance,
            "integrator": ctx.integrator(),
            "jump_threshold": threshold,
            "jump_merge_hz": merge_hz,
        }),
        result: json!({
            "from": r.from,
            "to": r.to,
            "step": step,
            "count": n,
            "jumps": {"up": event_json(0), "down": event_json(1)},
            "non_period1_bands": {"up": bands_json(0), "down": bands_json(1)},
            "section_periods": {"up": period_counts(&verdicts[0]), "down": period_counts(&verdicts[1])},
        }),
        checks,
        figures: vec![("frequency_response.png".to_string(), spec.size)],
    })
}

/// The period of the recorded coordinates' section at one frequency, with points agreeing
/// within `relative` times the largest amplitude (the section's own spread would make a
/// still-settling period-1 orbit count as aperiodic until it is within 1e-9 of its limit).
/// A section of `n` points tests the periods up to `n / 2` (at most the default 16): the
/// three section points of a settled frequency test period 1 alone.
pub(super) fn section_period(o: &PointOutcome, relative: f64) -> Option<usize> {
    let scale = o.amplitude.iter().copied().fold(0.0_f64, f64::max);
    let len = o.section.first().map_or(0, Vec::len);
    if !(scale.is_finite() && scale > 0.0) || len < 2 {
        return None;
    }
    let points: Vec<Vec<f64>> = (0..len)
        .map(|j| o.section.iter().map(|s| s[j]).collect())
        .collect();
    let default = PeriodParams::default();
    let params = PeriodParams {
        abs_floor: relative * scale,
        k_max: default.k_max.min(len / 2),
        ..default
    };
    detect_period(&points, &params).ok().and_then(|p| p.period)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An outcome of two coordinates whose section is `points` (one pair per period).
    fn outcome(points: &[[f64; 2]]) -> PointOutcome {
        PointOutcome {
            verdict: Verdict::Undetermined,
            section: (0..2)
                .map(|c| points.iter().map(|p| p[c]).collect())
                .collect(),
            amplitude: vec![0.1, 0.05],
            ..PointOutcome::diverged(2)
        }
    }

    #[test]
    fn three_section_points_of_a_settled_frequency_test_period_one_alone() {
        // Within 0.1 % of the amplitude 0.1 (1e-4) the three points are one.
        assert_eq!(section_period(&outcome(&[[0.02, 0.01]; 3]), 1e-3), Some(1));
        let moving = [[0.02, 0.01], [0.02 + 5e-5, 0.01], [0.02 + 2e-4, 0.01]];
        assert_eq!(section_period(&outcome(&moving), 1e-3), None);
        // Alternating points: period 2 needs four points; three test period 1 alone.
        let alternating = [[0.02, 0.01], [0.03, 0.01], [0.02, 0.01]];
        assert_eq!(section_period(&outcome(&alternating), 1e-3), None);
        assert_eq!(section_period(&outcome(&alternating[..1]), 1e-3), None);
    }

    #[test]
    fn forty_section_points_find_periods_up_to_sixteen() {
        let cycle = |k: usize| -> Vec<[f64; 2]> {
            (0..40)
                .map(|i| [0.01 * (i % k) as f64, 0.002 * ((i % k) as f64).sqrt()])
                .collect()
        };
        for k in [1, 2, 5, 12, 16] {
            assert_eq!(
                section_period(&outcome(&cycle(k)), 1e-3),
                Some(k),
                "k = {k}"
            );
        }
        assert_eq!(section_period(&outcome(&cycle(17)), 1e-3), None);
    }
}
