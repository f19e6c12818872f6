//! `ridechaos map`: two parameters stepped over a grid, the verdicts (or ride metrics) of
//! every cell (see `ridechaos::sweep::map` and `ridechaos::sweep::ride`).

use anyhow::Result;
use clap::Args;
use ridechaos::sweep::{Axis, MapRequest};
use serde_json::json;

use super::print_json;
use crate::args::{DirectionArg, ModeArg, SimArgs, SweepArgs};
use crate::progress::BarWatch;

/// Options of `map`.
#[derive(Debug, Args)]
pub struct MapArgs {
    #[command(flatten)]
    pub sim: SimArgs,
    #[command(flatten)]
    pub sweep: SweepArgs,
    /// Parameter stepped along the rows of the map.
    #[arg(long, value_name = "NAME")]
    pub param: String,
    /// First value of --param.
    #[arg(long, value_name = "X", allow_negative_numbers = true)]
    pub from: f64,
    /// Last value of --param.
    #[arg(long, value_name = "Y", allow_negative_numbers = true)]
    pub to: f64,
    /// Spacing of --param.
    #[arg(long, value_name = "D", allow_negative_numbers = true)]
    pub step: f64,
    /// Parameter stepped along the columns of the map.
    #[arg(long, value_name = "NAME")]
    pub param2: String,
    /// First value of --param2.
    #[arg(long, value_name = "X", allow_negative_numbers = true)]
    pub from2: f64,
    /// Last value of --param2.
    #[arg(long, value_name = "Y", allow_negative_numbers = true)]
    pub to2: f64,
    /// Spacing of --param2.
    #[arg(long, value_name = "D", allow_negative_numbers = true)]
    pub step2: f64,
    /// Every cell from the zero state (parallel), or each row a continuation sweep along
    /// --param2 from the zero state (rows in parallel).
    #[arg(long, value_enum, default_value = "independent")]
    pub mode: ModeArg,
    /// Order of the columns within a row.
    #[arg(long, value_enum, default_value = "up")]
    pub direction: DirectionArg,
    /// Ride metrics to compute per cell instead of the verdict, comma separated (as for
    /// `bifurcation --metric`, e.g. `b_weighted_rms`; the map shows the first). --param and
    /// --param2 may then also be `speed` or `road_gd`.
    #[arg(long, value_name = "NAMES")]
    pub metric: Option<String>,
}

pub fn run(args: &MapArgs) -> Result<()> {
    let sim = args.sim.options();
    let request = MapRequest {
        rows: Axis {
            param: args.param.clone(),
            from: args.from,
            to: args.to,
            step: args.step,
        },
        cols: Axis {
            param: args.param2.clone(),
            from: args.from2,
            to: args.to2,
            step: args.step2,
        },
        mode: args.mode.mode(),
        direction: args.direction.direction(),
        options: args.sweep.options(),
    };
    let mut watch = BarWatch::new(sim.json);
    let (staged, key, name) = match &args.metric {
        Some(metric) => (
            ridechaos::sweep::ride::map(&sim, &request, metric, &mut watch)?,
            "range",
            "metric_range",
        ),
        None => (
            ridechaos::sweep::map::run(&sim, &request, &mut watch)?,
            "verdicts",
            "verdicts",
        ),
    };
    super::print_staged(staged, sim.json, |out, elapsed, total, summary| {
        if sim.json {
            print_json(
                &json!({"cells": total, name: summary[key], "out": out, "elapsed_s": elapsed}),
            );
        } else {
            eprintln!("{total} cells in {elapsed:.1} s; wrote {}", out.display());
        }
    })
}
