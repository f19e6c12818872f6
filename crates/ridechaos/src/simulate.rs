//! `simulate`: time series of every coordinate and velocity, streamed to
//! `timeseries.csv` and `timeseries.npy`, with a figure of one coordinate (time series and
//! phase portrait) and the contact statistics of the kept window.

use std::path::PathBuf;
use std::sync::mpsc::{sync_channel, SyncSender};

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

/// Rows handed to the writer thread at a time, and batches waiting for it at most.
const ROWS_PER_BATCH: usize = 256;
const BATCHES_IN_FLIGHT: usize = 4;

/// The streamed files of `simulate`, rows of `width` numbers.
struct TimeSeriesFiles {
    csv: CsvWriter,
    npy: NpyWriter,
    width: usize,
}

impl TimeSeriesFiles {
    /// Append `rows` (whole rows, one after the other) to both files.
    fn write(&mut self, rows: &[f64]) -> Result<(), IoError> {
        for row in rows.chunks_exact(self.width) {
            self.csv.write_numbers(row)?;
            self.npy.write_row(row)?;
        }
        Ok(())
    }
}

/// Where the rows of the time series go: straight into the files, or in batches to the
/// thread that writes them ([`with_row_sink`]).
struct RowSink<'a> {
    target: RowTarget<'a>,
    /// The row being built, or the batch of rows being filled.
    buffer: Vec<f64>,
    width: usize,
    /// The first error of rows written here.
    error: Option<IoError>,
}

enum RowTarget<'a> {
    Here(&'a mut TimeSeriesFiles),
    /// The NPY file's rows written here (a copy), the CSV's sent in batches of
    /// [`ROWS_PER_BATCH`] rows to the writer thread, which formats them.
    Thread(&'a mut NpyWriter, SyncSender<Vec<f64>>),
}

impl RowSink<'_> {
    /// The buffer the next row is appended to.
    fn buffer(&mut self) -> &mut Vec<f64> {
        &mut self.buffer
    }

    /// Hands on the row just appended to [`Self::buffer`]: written, or sent with its batch
    /// once the batch is full. `false` once the rows can no longer be written (the error
    /// comes from [`with_row_sink`]): the integration should stop.
    fn end_row(&mut self) -> bool {
        match &mut self.target {
            RowTarget::Here(files) => {
                let written = files.write(&self.buffer);
                self.buffer.clear();
                written.map_err(|e| self.error = Some(e)).is_ok()
            }
            RowTarget::Thread(npy, batches) => {
                let row = &self.buffer[self.buffer.len() - self.width..];
                if let Err(e) = npy.write_row(row) {
                    self.error = Some(e);
                    return false;
                }
                let batch_len = ROWS_PER_BATCH * self.width;
                if self.buffer.len() < batch_len {
                    return true;
                }
                let full = std::mem::replace(&mut self.buffer, Vec::with_capacity(batch_len));
                // A writer that stopped has its error to return.
                batches.send(full).is_ok()
            }
        }
    }

    /// Sends the last, partial batch (the writer thread ends once it has written it), and
    /// returns the first error of rows written here.
    fn finish(self) -> Option<IoError> {
        if let RowTarget::Thread(_, batches) = self.target {
            if !self.buffer.is_empty() {
                let _ = batches.send(self.buffer);
            }
        }
        self.error
    }
}

/// Runs `produce` with a sink for the rows of `files`: the CSV's formatted and written by a
/// second thread while `produce` goes on when `threaded`, else as they come (the same bytes:
/// one writer per file, rows in order). Returns what `produce` returned and the first write
/// error.
fn with_row_sink<T>(
    files: &mut TimeSeriesFiles,
    threaded: bool,
    produce: impl FnOnce(&mut RowSink<'_>) -> T,
) -> (T, Result<(), IoError>) {
    let width = files.width;
    std::thread::scope(|scope| {
        let (target, writer, buffer) = if threaded {
            let (batches, received) = sync_channel::<Vec<f64>>(BATCHES_IN_FLIGHT);
            let (csv, npy) = (&mut files.csv, &mut files.npy);
            let writer = scope.spawn(move || -> Result<(), IoError> {
                for batch in received {
                    for row in batch.chunks_exact(width) {
                        csv.write_numbers(row)?;
                    }
                }
                Ok(())
            });
            let buffer = Vec::with_capacity(ROWS_PER_BATCH * width);
            (RowTarget::Thread(npy, batches), Some(writer), buffer)
        } else {
            (RowTarget::Here(files), None, Vec::with_capacity(width))
        };
        let mut sink = RowSink {
            target,
            buffer,
            width,
            error: None,
        };
        let value = produce(&mut sink);
        let error = sink.finish();
        let written = match writer {
            Some(writer) => writer.join().expect("the time-series writer panicked"),
            None => Ok(()),
        };
        (value, written.and(error.map_or(Ok(()), Err)))
    })
}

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

    let files_width = header.len();
    let mut files = TimeSeriesFiles {
        csv: CsvWriter::create(output.file("timeseries.csv")?, &header)?,
        npy: NpyWriter::create(output.file("timeseries.npy")?, files_width)?,
        width: files_width,
    };
    let mut figure = Thinned::new(rows, FIGURE_SAMPLES);
    let mut contact = ContactTally::new(&vehicle);
    let total_periods = setup.transient + setup.periods;
    watch.start(total_periods as usize, 0);
    let mut steps = 0u64;
    // With a second thread allowed, it writes the rows while the integration goes on.
    let (trajectory, written) = with_row_sink(&mut files, setup.threads > 1, |sink| {
        simulate_streaming(
            &vehicle,
            &setup.integrator,
            0.0,
            [0.0; 22],
            &setup.window(samples),
            |t, y| {
                let row = sink.buffer();
                row.push(t);
                row.extend_from_slice(&y[..dim]);
                if args.accelerations {
                    row.extend(vehicle.accelerations(t, y));
                }
                figure.push(t, y[coord], y[coord + dim / 2]);
                if sink.end_row() {
                    Control::Continue
                } else {
                    Control::Stop
                }
            },
            |t| {
                steps += 1;
                if steps.is_multiple_of(1024) {
                    watch.reached((t / period) as usize);
                }
            },
            &mut contact,
        )
    });
    watch.finish();
    figure.finish();
    written?;
    let trajectory = trajectory.map_err(anyhow::Error::from)?;
    files.csv.finish()?;
    files.npy.finish()?;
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Files of two columns in `dir`, or on the full device `/dev/full` for the CSV
    /// (`full == "csv"`) or the NPY (`full == "npy"`).
    fn two_columns(dir: &std::path::Path, full: &str) -> TimeSeriesFiles {
        let full_device = std::path::Path::new("/dev/full");
        let path = |name: &str| {
            if name.ends_with(full) {
                full_device.to_path_buf()
            } else {
                dir.join(name)
            }
        };
        TimeSeriesFiles {
            csv: CsvWriter::create(path("rows.csv"), &["a", "b"]).unwrap(),
            npy: NpyWriter::create(path("rows.npy"), 2).unwrap(),
            width: 2,
        }
    }

    /// Feeds `rows` rows (or until the sink refuses one) and returns how many it took.
    fn feed(sink: &mut RowSink<'_>, rows: usize) -> usize {
        for i in 0..rows {
            sink.buffer().extend([i as f64, 0.1 * i as f64]);
            if !sink.end_row() {
                return i;
            }
        }
        rows
    }

    #[test]
    fn rows_written_by_the_writer_thread_have_the_bytes_of_rows_written_here() {
        // Around one batch, and several batches with a partial last one.
        for rows in [
            0,
            1,
            ROWS_PER_BATCH - 1,
            ROWS_PER_BATCH,
            ROWS_PER_BATCH + 1,
            1001,
        ] {
            let bytes = |threaded: bool| {
                let dir = tempfile::tempdir().unwrap();
                let mut files = two_columns(dir.path(), "none");
                let (taken, written) = with_row_sink(&mut files, threaded, |sink| feed(sink, rows));
                assert_eq!(taken, rows);
                written.unwrap();
                files.csv.finish().unwrap();
                files.npy.finish().unwrap();
                let read = |name: &str| std::fs::read(dir.path().join(name)).unwrap();
                (read("rows.csv"), read("rows.npy"))
            };
            let (here, thread) = (bytes(false), bytes(true));
            assert_eq!(here, thread, "{rows} rows");
            assert_eq!(here.0.iter().filter(|&&b| b == b'\n').count(), rows + 1);
        }
    }

    #[test]
    fn a_write_error_stops_the_rows_and_is_returned() {
        // Writes to /dev/full fail once a file's buffer is flushed (no space on the device):
        // the CSV's (on the writer thread when threaded) or the NPY's (here).
        for full in ["csv", "npy"] {
            for threaded in [false, true] {
                let dir = tempfile::tempdir().unwrap();
                let mut files = two_columns(dir.path(), full);
                let cap = 10_000_000;
                let (taken, written) = with_row_sink(&mut files, threaded, |sink| feed(sink, cap));
                assert!(
                    taken < cap,
                    "{full}, threaded {threaded}: the rows did not stop"
                );
                let error = written.expect_err("a write to a full device");
                assert!(error.to_string().contains("/dev/full"), "{error}");
            }
        }
    }
}
