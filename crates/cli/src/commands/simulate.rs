//! `ridechaos simulate`: time series of every coordinate and velocity.

use anyhow::Result;
use clap::Args;
use ridechaos::simulate::SimulateRequest;
use serde_json::json;

use super::print_json;
use crate::args::{FigureArgs, SimArgs};
use crate::progress::PeriodsWatch;

/// Options of `simulate`. The summary reports, per wheel, the share of the kept window with
/// the tyre off the road (`airborne_fraction`, under `--tyre-contact unilateral`), the
/// number of flights and the longest (s), and the share with the tyre law pulling the wheel
/// down (`tension_fraction`: the airborne time under the unilateral law, the time with a
/// negative tyre load under the bilateral one); every integration step counts with its
/// duration.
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
    let request = SimulateRequest {
        samples_per_period: args.samples_per_period,
        accelerations: args.accelerations,
        coord: args.coord.clone(),
        figure: args.figure.figure(),
    };
    let mut watch = PeriodsWatch::new(args.sim.json);
    let run = ridechaos::simulate::run(&args.sim.options(), &request, &mut watch)?;
    if args.sim.json {
        let mut summary = run.summary;
        summary["out"] = json!(run.out);
        summary["elapsed_s"] = json!(run.elapsed_s);
        print_json(&summary);
    } else {
        eprintln!(
            "simulated {} s ({} DOF); wrote {}",
            ridechaos::limits::num(run.t_end),
            run.dof,
            run.out.display()
        );
        super::ride::print_contact(&run.contact);
    }
    Ok(())
}
