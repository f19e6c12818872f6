//! `simulate`: time series of every coordinate and velocity, streamed to
//! `timeseries.csv` and `timeseries.npy`, with a figure of one coordinate (time series and
//! phase portrait) and the contact statistics of the kept window.

use std::path::PathBuf;

use anyhow::Result;
use ridechaos_core::observe::Control;
use ridechaos_core::simulation::simulate_streaming;
use ridechaos_core::System;
use ridechaos_io::{CsvWriter, IoError, NpyWriter};
use ridechaos_models::vehicle::{ContactStats, ContactTally};
use ridechaos_plot::{multi_panel, Axes, Curve, FigureSpec, Panel};
use serde_json::{json, Map, Value};

use crate::bad_input;
use crate::limits::check_samples_per_period;
use crate::output::{Figure, Output};
use crate::setup::{Setup, SimOptions};
use crate::sweep::staged::Watch;

/// What `simulate` records besides the setup.
#[derive(Debug, Clone)]
pub struct SimulateRequest {
    /// Samples per forcing period; `None` for the RK4 steps per period.
    pub samples_per_period: Option<u64>,
    /// Also record the accelerations (columns `NAME_ddot`).
    pub accelerations: bool,
    /// Coordinate shown in the figure.
    pub coord: String,
    /// The figure written next to the data.
    pub figure: Figure,
}

/// A finished simulation.
pub struct SimulateRun {
    /// The JSON summary: end time, final state, tyre law and contact statistics.
    pub summary: Value,
    /// End time (s).
    pub t_end: f64,
    /// Degrees of freedom of the model.
    pub dof: usize,
    /// Contact statistics of the kept window.
    pub contact: ContactStats,
    /// The folder written.
    pub out: PathBuf,
    /// Seconds taken.
    pub elapsed_s: f64,
}

/// Most samples kept for the figure: longer series are thinned to the lowest and highest
/// sample of each stretch, which draws the same envelope.
const FIGURE_SAMPLES: u64 = 100_000;

/// Bytes of one number in `timeseries.csv` (shortest round-trip digits and a comma, about
/// 22) and `timeseries.npy` (8), for the estimate.
const BYTES_PER_VALUE: f64 = 30.0;

/// Simulates the setup of `sim` from rest, streaming every sample into its output folder
/// (`out/simulate` by default); the integration's progress in periods goes to `watch`.
pub fn run(sim: &SimOptions, args: &SimulateRequest, watch: &mut dyn Watch) -> Result<SimulateRun> {
    let setup = Setup::from_options(sim)?;
    let vehicle = setup.vehicle_on_road()?;
    let coord = vehicle
        .index_of(&args.coord)
        .filter(|&i| i < vehicle.dof())
        .ok_or_else(|| {
            bad_input(format!(
                "--coord {}: not a coordinate of this model; use one of {}",
                args.coord,
                vehicle.coordinate_names().join(", ")
            ))
        })?;
    let samples = args.samples_per_period.unwrap_or(setup.steps_per_period());
    let names = vehicle.state_names();
    let dim = vehicle.dim();
    let accelerations: Vec<String> = if args.accelerations {
        vehicle
            .coordinate_names()
            .iter()
            .map(|n| format!("{n}_ddot"))
            .collect()
    } else {
        Vec::new()
    };
    let header: Vec<String> = std::iter::once("t".to_string())
        .chain(names.clone())
        .chain(accelerations)
        .collect();
    // The forcing period, or 1 s on a road along the distance.
    let period = ridechaos_core::simulation::time_scale(&vehicle);
    let mut work = setup.work(period, 0, 0);
    work.output_bytes =
        (setup.periods as f64 * samples as f64 + 1.0) * header.len() as f64 * BYTES_PER_VALUE;
    work.check(
        setup.yes,
        &format!(
            "{} and --samples-per-period {samples}",
            setup.describe_work()
        ),
    )?;
    check_samples_per_period(samples, 1)?;
    // Within the limits on periods and samples per period: no overflow.
    let rows = setup.periods * samples + 1;
    let output = Output::begin_for(sim, "simulate")?;

    let mut csv = CsvWriter::create(output.file("timeseries.csv")?, &header)?;
    let mut npy = NpyWriter::create(output.file("timeseries.npy")?, header.len())?;
    let mut figure = Thinned::new(rows, FIGURE_SAMPLES);
    let mut row: Vec<f64> = Vec::with_capacity(header.len());
    let mut failure: Option<IoError> = None;
    let mut contact = ContactTally::new(&vehicle);
    let total_periods = setup.transient + setup.periods;
    watch.start(total_periods as usize, 0);
    let mut steps = 0u64;
    let trajectory = simulate_streaming(
        &vehicle,
        &setup.integrator,
        0.0,
        [0.0; 22],
        &setup.window(samples),
        |t, y| {
            row.clear();
            row.push(t);
            row.extend_from_slice(&y[..dim]);
            if args.accelerations {
                row.extend(vehicle.accelerations(t, y));
            }
            figure.push(t, y[coord], y[coord + dim / 2]);
            match csv.write_numbers(&row).and_then(|()| npy.write_row(&row)) {
                Ok(()) => Control::Continue,
                Err(e) => {
                    failure = Some(e);
                    Control::Stop
                }
            }
        },
        |t| {
            steps += 1;
            if steps.is_multiple_of(1024) {
                watch.reached((t / period) as usize);
            }
        },
        &mut contact,
    );
    watch.finish();
    figure.finish();
    if let Some(e) = failure {
        return Err(e.into());
    }
    let trajectory = trajectory.map_err(anyhow::Error::from)?;
    csv.finish()?;
    npy.finish()?;
    if let Some(path) = args.figure.path(&output, "timeseries")? {
        let name = &names[coord];
        let unit = if matches!(name.as_str(), "phi" | "theta") {
            "rad"
        } else {
            "m"
        };
        let value_label = format!("{name} ({unit})");
        let rate_label = format!("{name}_dot ({unit}/s)");
        let spec = FigureSpec::new(
            path,
            format!("{name}: time series and phase portrait"),
            "t (s)",
            value_label.clone(),
        )
        .with_size(1400, 600);
        let panels = [
            Panel::time_series(
                Axes::new("time series", "t (s)", value_label.clone()),
                &[Curve::new(name, &figure.t, &figure.x)],
            ),
            Panel::phase_portrait(
                Axes::new("phase portrait", value_label, rate_label),
                &figure.x,
                &figure.x_dot,
            ),
        ];
        multi_panel(&spec, 2, &panels)?;
    }
    let contact = contact.stats();
    let final_state: Map<String, Value> = names
        .iter()
        .zip(&trajectory.final_state[..dim])
        .map(|(n, v)| (n.clone(), json!(v)))
        .collect();
    let elapsed = output.elapsed_s();
    let path = output.commit(
        Some(&setup),
        json!({"command": "simulate", "columns": header, "samples_per_period": samples}),
    )?;
    Ok(SimulateRun {
        summary: json!({
            "t_end": trajectory.t_end,
            "final_state": final_state,
            "tyre_contact": setup.road.tyre_contact,
            "contact": contact,
        }),
        t_end: trajectory.t_end,
        dof: vehicle.dof(),
        contact,
        out: path,
        elapsed_s: elapsed,
    })
}

/// A bounded copy of the figure's coordinate `x` and its rate `x_dot` against `t`: of every
/// stretch of `stride` samples, the lowest and the highest (in time order), so that at most
/// about `limit` samples are kept whatever the length, and the drawn envelope is unchanged.
struct Thinned {
    stride: u64,
    seen: u64,
    low: Option<(f64, f64, f64)>,
    high: Option<(f64, f64, f64)>,
    t: Vec<f64>,
    x: Vec<f64>,
    x_dot: Vec<f64>,
}

impl Thinned {
    /// For `total` samples, keeping about `limit`.
    fn new(total: u64, limit: u64) -> Thinned {
        let stride = total.div_ceil(limit.max(2) / 2).max(1);
        let kept = (2 * total.div_ceil(stride)).min(total) as usize;
        Thinned {
            stride,
            seen: 0,
            low: None,
            high: None,
            t: Vec::with_capacity(kept),
            x: Vec::with_capacity(kept),
            x_dot: Vec::with_capacity(kept),
        }
    }

    fn push(&mut self, t: f64, x: f64, x_dot: f64) {
        let sample = (t, x, x_dot);
        if self.stride == 1 {
            self.keep(sample);
            return;
        }
        if self.low.is_none_or(|l| x < l.1) {
            self.low = Some(sample);
        }
        if self.high.is_none_or(|h| x > h.1) {
            self.high = Some(sample);
        }
        self.seen += 1;
        if self.seen.is_multiple_of(self.stride) {
            self.flush();
        }
    }

    fn keep(&mut self, (t, x, x_dot): (f64, f64, f64)) {
        self.t.push(t);
        self.x.push(x);
        self.x_dot.push(x_dot);
    }

    /// Keeps what the last, partial stretch holds.
    fn finish(&mut self) {
        self.flush();
    }

    fn flush(&mut self) {
        let (low, high) = (self.low.take(), self.high.take());
        match (low, high) {
            (Some(l), Some(h)) if l.0 < h.0 => {
                self.keep(l);
                self.keep(h);
            }
            (Some(l), Some(h)) if l.0 > h.0 => {
                self.keep(h);
                self.keep(l);
            }
            (Some(l), _) => self.keep(l),
            _ => {}
        }
    }
}
