//! `ridechaos simulate`: time series of every coordinate and velocity.

use anyhow::Result;
use ridechaos_core::simulation::simulate;
use ridechaos_core::System;
use serde_json::{json, Map, Value};

use super::print_json;
use clap::Args;

use crate::args::FigureArgs;
use crate::args::SimArgs;
use ridechaos::output::Output;
use ridechaos_plot::{multi_panel, Axes, Curve, FigureSpec, Panel};

/// Options of `simulate`. The summary reports, per wheel, the fraction of the kept samples
/// with the tyre off the road and the longest flight (under `--tyre-contact unilateral`).
#[derive(Debug, Args)]
pub struct SimulateArgs {
    #[command(flatten)]
    pub sim: SimArgs,
    /// Samples per forcing period in the time series [default: the RK4 steps per period].
    #[arg(long, value_name = "N")]
    pub samples_per_period: Option<u64>,
    /// Also record the accelerations (columns NAME_ddot, m/s^2 and rad/s^2).
    #[arg(long)]
    pub accelerations: bool,
    /// Coordinate shown in the figure (time series and phase portrait).
    #[arg(long, value_name = "NAME", default_value = "z_s")]
    pub coord: String,
    #[command(flatten)]
    pub figure: FigureArgs,
}

pub fn run(args: &SimulateArgs) -> Result<()> {
    let setup = args.sim.setup()?;
    let vehicle = setup.vehicle_on_road()?;
    let coord = vehicle
        .index_of(&args.coord)
        .filter(|&i| i < vehicle.dof())
        .ok_or_else(|| {
            crate::bad_input(format!(
                "--coord {}: not a coordinate of this model; use one of {}",
                args.coord,
                vehicle.coordinate_names().join(", ")
            ))
        })?;
    let output = Output::begin(args.sim.out.as_deref(), "simulate")?;
    let samples = args.samples_per_period.unwrap_or(setup.steps_per_period());
    if samples == 0 {
        return Err(crate::bad_input("--samples-per-period must be at least 1"));
    }
    let trajectory = simulate(
        &vehicle,
        &setup.integrator,
        [0.0; 22],
        &setup.window(samples),
    )
    .map_err(anyhow::Error::from)?;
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
    let rows: Vec<Vec<f64>> = trajectory
        .times
        .iter()
        .zip(&trajectory.states)
        .map(|(t, y)| {
            let mut row: Vec<f64> = std::iter::once(*t)
                .chain(y[..dim].iter().copied())
                .collect();
            if args.accelerations {
                row.extend(vehicle.accelerations(*t, y));
            }
            row
        })
        .collect();
    output.write_csv("timeseries.csv", &header, &rows)?;
    output.write_npy("timeseries.npy", &rows)?;
    if let Some(path) = args.figure.path(&output, "timeseries")? {
        let name = &names[coord];
        let unit = if matches!(name.as_str(), "phi" | "theta") {
            "rad"
        } else {
            "m"
        };
        let x: Vec<f64> = trajectory.states.iter().map(|y| y[coord]).collect();
        let x_dot: Vec<f64> = trajectory
            .states
            .iter()
            .map(|y| y[coord + dim / 2])
            .collect();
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
                &[Curve::new(name, &trajectory.times, &x)],
            ),
            Panel::phase_portrait(
                Axes::new("phase portrait", value_label, rate_label),
                &x,
                &x_dot,
            ),
        ];
        multi_panel(&spec, 2, &panels)?;
    }
    let dt = trajectory.period / samples as f64;
    let contact =
        super::ride::contact_summary(&vehicle, trajectory.times[0], dt, &trajectory.states);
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
    if setup.json {
        print_json(&json!({
            "t_end": trajectory.t_end,
            "final_state": final_state,
            "tyre_contact": setup.road.tyre_contact,
            "contact": contact,
            "out": path,
            "elapsed_s": elapsed,
        }));
    } else {
        eprintln!(
            "simulated {} s ({} DOF); wrote {}",
            trajectory.t_end,
            vehicle.dof(),
            path.display()
        );
        super::ride::print_contact(&contact);
    }
    Ok(())
}
