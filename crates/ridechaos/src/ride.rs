//! `ride`: ISO 2631-1 comfort per seat and for the body, dynamic tyre load, suspension
//! travel and contact loss per corner, over one run. Every RK4 step is a sample.
//!
//! Writes `ride.json` (the summary), `seats.csv`, `corners.csv`,
//! `weighted_acceleration.csv`, the figure and a manifest.

use std::path::PathBuf;

use anyhow::Result;
use ridechaos_core::analysis::comfort::{running_rms, COMFORT_BANDS};
use ridechaos_core::analysis::spectrum::{welch, WelchParams};
use ridechaos_core::simulation::simulate;
use ridechaos_models::vehicle::RideReport;
use ridechaos_plot::{multi_panel, Axes, Curve, FigureSpec, Panel};
use serde_json::{json, Value};

use crate::output::{Figure, Output};
use crate::setup::{Setup, SimOptions};

/// A ride run: its report and where it was written.
pub struct RideRun {
    pub report: RideReport,
    /// The summary written to `ride.json`.
    pub summary: Value,
    /// The folder written.
    pub out: PathBuf,
    /// Seconds taken.
    pub elapsed_s: f64,
}

/// Simulates the setup of `sim` and writes its ride values into its output folder
/// (`out/ride` by default).
pub fn run(sim: &SimOptions, figure: Figure) -> Result<RideRun> {
    let setup = Setup::from_options(sim)?;
    let vehicle = setup.vehicle_on_road()?;
    let output = Output::begin_for(sim, "ride")?;
    let samples = setup.steps_per_period();
    let trajectory = simulate(
        &vehicle,
        &setup.integrator,
        [0.0; 22],
        &setup.window(samples),
    )
    .map_err(anyhow::Error::from)?;
    let dt = trajectory.period / samples as f64;
    let t0 = trajectory.times[0];
    if trajectory
        .states
        .iter()
        .any(|y| y.iter().any(|v| !v.is_finite()))
    {
        anyhow::bail!("the simulation diverged (non-finite state): no ride values");
    }
    let report = RideReport::new(&vehicle, t0, dt, &trajectory.states);

    // Files: the report, a table per seat and per corner, the weighted accelerations.
    let seat_rows: Vec<Vec<f64>> = report
        .seats
        .iter()
        .chain(std::iter::once(&report.body))
        .map(|s| {
            vec![
                s.weighted_rms,
                s.vdv,
                s.mtvv,
                s.crest_factor,
                s.unweighted_rms,
            ]
        })
        .collect();
    let header = |names: &[&str]| names.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    output.write_csv(
        "seats.csv",
        &header(&[
            "weighted_rms",
            "vdv",
            "mtvv",
            "crest_factor",
            "unweighted_rms",
        ]),
        &seat_rows,
    )?;
    let corner_rows: Vec<Vec<f64>> = report
        .corners
        .iter()
        .map(|c| {
            vec![
                c.dynamic_load_ratio,
                c.travel_rms,
                c.travel_peak,
                c.airborne_fraction,
                c.longest_flight_s,
            ]
        })
        .collect();
    output.write_csv(
        "corners.csv",
        &header(&[
            "dynamic_load_ratio",
            "travel_rms",
            "travel_peak",
            "airborne_fraction",
            "longest_flight_s",
        ]),
        &corner_rows,
    )?;
    let weighted_header: Vec<String> = std::iter::once("t".to_string())
        .chain(report.seats.iter().map(|s| format!("a_w_{}", s.seat)))
        .collect();
    let weighted_rows: Vec<Vec<f64>> = (0..trajectory.states.len())
        .map(|i| {
            std::iter::once(t0 + i as f64 * dt)
                .chain(report.weighted.iter().map(|w| w[i]))
                .collect()
        })
        .collect();
    output.write_csv(
        "weighted_acceleration.csv",
        &weighted_header,
        &weighted_rows,
    )?;
    let summary = json!({
        "seats": report.seats,
        "body": report.body,
        "corners": report.corners,
        "road": setup.road.json(),
        "tyre_contact": setup.road.tyre_contact,
        "duration_s": trajectory.t_end - t0,
        "sample_interval_s": dt,
        "weighting": "ISO 2631-1 Wk (vertical); seat = passenger-mass acceleration",
    });
    std::fs::write(
        output.file("ride.json")?,
        serde_json::to_string_pretty(&summary)? + "\n",
    )?;
    if let Some(path) = figure.path(&output, "ride")? {
        draw(&path, &report, t0, dt)?;
    }
    let elapsed = output.elapsed_s();
    let path = output.commit(
        Some(&setup),
        json!({"command": "ride", "samples_per_period": samples, "figure": figure.name("ride")}),
    )?;
    Ok(RideRun {
        report,
        summary,
        out: path,
        elapsed_s: elapsed,
    })
}

/// Weighted acceleration spectra per seat, and the running r.m.s. against the comfort bands.
fn draw(path: &std::path::Path, report: &RideReport, t0: f64, dt: f64) -> Result<()> {
    let n = report.weighted.first().map_or(0, Vec::len);
    let segment = (((20.0 / dt) as usize).min(n / 2).max(16)).next_power_of_two() / 2;
    let mut spectra = Vec::new();
    let mut running = Vec::new();
    for (seat, w) in report.seats.iter().zip(&report.weighted) {
        let psd = welch(w, dt, &WelchParams::new(segment.max(8)))?;
        let keep: Vec<usize> = (0..psd.freq_hz.len())
            .filter(|&k| psd.freq_hz[k] <= 20.0)
            .collect();
        let f: Vec<f64> = keep.iter().map(|&k| psd.freq_hz[k]).collect();
        let p: Vec<f64> = keep.iter().map(|&k| psd.psd[k]).collect();
        spectra.push((format!("seat {}", seat.seat), f, p));
        let r = running_rms(w, dt);
        let start = n - r.len();
        let t: Vec<f64> = (0..r.len()).map(|i| t0 + (start + i) as f64 * dt).collect();
        running.push((
            format!("seat {} (a_w {:.3})", seat.seat, seat.weighted_rms),
            t,
            r,
        ));
    }
    let t_span = running
        .first()
        .and_then(|(_, t, _)| Some((*t.first()?, *t.last()?)))
        .unwrap_or((t0, t0 + 1.0));
    let highest = running
        .iter()
        .flat_map(|(_, _, r)| r.iter().copied())
        .fold(0.0, f64::max);
    let bounds: Vec<(String, [f64; 2], [f64; 2])> = COMFORT_BANDS
        .iter()
        .skip(1)
        .filter(|(lo, _, _)| *lo <= 1.5 * highest.max(0.315))
        .map(|(lo, _, name)| {
            (
                format!("{lo} m/s^2: {name} from here"),
                [t_span.0, t_span.1],
                [*lo, *lo],
            )
        })
        .collect();
    let spectrum_curves: Vec<Curve> = spectra
        .iter()
        .map(|(name, f, p)| Curve::new(name, f, p))
        .collect();
    let mut comfort_curves: Vec<Curve> = running
        .iter()
        .map(|(name, t, r)| Curve::new(name, t, r))
        .collect();
    comfort_curves.extend(bounds.iter().map(|(name, t, y)| Curve::new(name, t, y)));
    let spec = FigureSpec::new(
        path.to_path_buf(),
        "Ride comfort (ISO 2631-1, Wk-weighted seat acceleration)",
        "f (Hz)",
        "PSD",
    )
    .with_size(1400, 600);
    let panels = [
        Panel::spectrum(
            Axes::new(
                "weighted acceleration spectra per seat",
                "f (Hz)",
                "PSD of a_w ((m/s^2)^2/Hz)",
            ),
            &spectrum_curves,
            &[],
        ),
        Panel::time_series(
            Axes::new(
                "running r.m.s. (tau = 1 s) and the comfort bands of Annex C",
                "t (s)",
                "a_w (m/s^2)",
            ),
            &comfort_curves,
        ),
    ];
    multi_panel(&spec, 2, &panels)?;
    Ok(())
}
