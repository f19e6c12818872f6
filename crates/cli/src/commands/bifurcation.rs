//! `ridechaos bifurcation`: one parameter stepped over a grid, the verdicts (or ride
//! metrics) of every value (see `ridechaos::sweep::bifurcation` and `ridechaos::sweep::ride`).

use anyhow::Result;
use clap::Args;
use ridechaos::sweep::bifurcation::PointSummary;
use ridechaos::sweep::{Axis, LineRequest};
use serde_json::json;

use super::print_json;
use crate::args::{DirectionArg, ModeArg, SimArgs, SweepArgs};
use crate::progress::BarWatch;

/// Options of `bifurcation`.
#[derive(Debug, Args)]
pub struct BifurcationArgs {
    #[command(flatten)]
    pub sim: SimArgs,
    #[command(flatten)]
    pub sweep: SweepArgs,
    /// The parameter stepped (any name of `ridechaos params`, e.g. phase_fr, k_b, freq).
    #[arg(long, value_name = "NAME")]
    pub param: String,
    /// First value of the parameter.
    #[arg(long, value_name = "X", allow_negative_numbers = true)]
    pub from: f64,
    /// Last value (included when the step divides the range).
    #[arg(long, value_name = "Y", allow_negative_numbers = true)]
    pub to: f64,
    /// Spacing of the values: p_i = from + i * step.
    #[arg(long, value_name = "D", allow_negative_numbers = true)]
    pub step: f64,
    /// Continue the state from point to point (the paper's method, from the zero state),
    /// or start every point from the zero state (in parallel).
    #[arg(long, value_enum, default_value = "continuation")]
    pub mode: ModeArg,
    /// Order in which the values are visited.
    #[arg(long, value_enum, default_value = "up")]
    pub direction: DirectionArg,
    /// Ride metrics to compute per point instead of the verdict, comma separated:
    /// `<seat>_<value>` (seat a-d or body; weighted_rms, vdv, mtvv, crest_factor) or
    /// `<corner>_<value>` (fl, fr, rl, rr; dynamic_load_ratio, travel_rms, travel_peak,
    /// airborne_fraction, longest_flight_s), e.g. `b_weighted_rms`. --param may then also be
    /// `speed` (roads along the distance) or `road_gd` (an ISO 8608 profile's Gd(n0), m^3).
    #[arg(long, value_name = "NAMES")]
    pub metric: Option<String>,
}

pub fn run(args: &BifurcationArgs) -> Result<()> {
    let sim = args.sim.options();
    let request = LineRequest {
        axis: Axis {
            param: args.param.clone(),
            from: args.from,
            to: args.to,
            step: args.step,
        },
        mode: args.mode.mode(),
        direction: args.direction.direction(),
        options: args.sweep.options(),
    };
    let mut watch = BarWatch::new(sim.json);
    if let Some(metric) = &args.metric {
        let staged = ridechaos::sweep::ride::bifurcation(&sim, &request, metric, &mut watch)?;
        return super::print_staged(staged, sim.json, |out, elapsed, total, summary| {
            if sim.json {
                print_json(&json!({"points": summary["points"], "out": out, "elapsed_s": elapsed}));
            } else {
                eprintln!(
                    "{total} points of {} in {elapsed:.1} s; wrote {}",
                    args.param,
                    out.display()
                );
            }
        });
    }
    let staged = ridechaos::sweep::bifurcation::run(&sim, &request, &mut watch)?;
    super::print_staged(staged, sim.json, |out, elapsed, total, summary| {
        if sim.json {
            // Written straight from the compact list, not through a JSON tree per point.
            #[derive(serde::Serialize)]
            struct Printed<'a> {
                elapsed_s: f64,
                out: &'a std::path::Path,
                points: &'a [PointSummary],
            }
            print_json(&Printed {
                elapsed_s: elapsed,
                out,
                points: &summary.points,
            });
        } else {
            eprintln!(
                "{total} points of {} ({} DOF) in {elapsed:.1} s; wrote {}",
                args.param,
                summary.dof,
                out.display()
            );
        }
    })
}
