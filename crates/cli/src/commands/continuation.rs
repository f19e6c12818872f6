//! `ridechaos continuation`: a branch of periodic orbits followed in one parameter, with
//! its folds, period doublings and Neimark-Sacker bifurcations.

use anyhow::Result;
use clap::Args;
use ridechaos::continuation::ContinuationRequest;
use ridechaos_core::error::short;
use ridechaos_core::periodic::Branch;

use super::print_json_run;
use crate::args::{FigureArgs, SimArgs, SystemArgs};
use crate::progress::Progress;

/// Options of `continuation`.
///
/// Pseudo-arclength continuation of the period-K orbits of the vehicle in --param from
/// --from to --to (either direction), following unstable orbits and turning round folds.
/// The start is Newton on the orbit nearest the state reached after --transient periods
/// from rest at --from. Bifurcations are located by bisection to 0.001 of --step: `fold`
/// (a real multiplier crosses +1), `period-doubling` (-1) and `neimark-sacker` (a complex
/// pair crosses the unit circle; the torus's secondary frequency is angle / (2 pi K T)).
/// At each period doubling the doubled branch is followed too (one level). With --out the
/// folder holds `branch.csv` (branch, period, param, the section coordinates, the
/// multipliers' moduli `mu_abs_1..`, stable), `manifest.json` and a figure of --coord on
/// the branches (stable solid, unstable dashed; with --with-sweep over a brute-force
/// diagram of the same range, state continued from point to point).
#[derive(Debug, Args)]
pub struct ContinuationArgs {
    #[command(flatten)]
    pub sim: SimArgs,
    #[command(flatten)]
    pub system: SystemArgs,
    /// Parameter continued (any name of `ridechaos params`).
    #[arg(long, value_name = "NAME")]
    pub param: String,
    /// First parameter value.
    #[arg(long, value_name = "A", allow_hyphen_values = true)]
    pub from: f64,
    /// Last parameter value.
    #[arg(long, value_name = "B", allow_hyphen_values = true)]
    pub to: f64,
    /// Largest parameter step [default: |B - A| / 360].
    #[arg(long, value_name = "S")]
    pub step: Option<f64>,
    /// Period K of the orbits, in forcing periods.
    #[arg(long, value_name = "K", default_value_t = ridechaos::defaults::ORBIT_PERIOD)]
    pub period: u64,
    /// Coordinate drawn in the figure [default: z_s].
    #[arg(long, value_name = "NAME")]
    pub coord: Option<String>,
    /// Draw a brute-force bifurcation diagram of the same range under the branches.
    #[arg(long)]
    pub with_sweep: bool,
    /// Do not follow the doubled branches at period doublings.
    #[arg(long)]
    pub no_switch: bool,
    #[command(flatten)]
    pub figure: FigureArgs,
}

pub fn run(args: &ContinuationArgs) -> Result<()> {
    let sim = args.sim.options();
    let request = ContinuationRequest {
        param: args.param.clone(),
        from: args.from,
        to: args.to,
        step: args.step,
        period: args.period,
        coord: args.coord.clone(),
        with_sweep: args.with_sweep,
        switch: !args.no_switch,
        figure: args.figure.figure(),
    };
    // Its length depends on the branch (its steps adapt): a spinner, not a bar.
    let progress = Progress::spinner(
        &format!(
            "following the period-{} orbits in {} from {} to {}{}",
            args.period,
            args.param,
            short(args.from),
            short(args.to),
            if args.no_switch {
                ""
            } else {
                " and their doublings"
            }
        ),
        sim.json,
    );
    let run = ridechaos::continuation::run(&sim, args.system.system, &request);
    progress.finish();
    let run = run?;
    if sim.json {
        print_json_run(run.summary, run.elapsed_s, run.out.as_deref());
    } else {
        print_summary(&run.branches, &args.param);
        if let Some(p) = &run.out {
            eprintln!("wrote {}", p.display());
        }
    }
    Ok(())
}

fn print_summary(all: &[Branch], param: &str) {
    for b in all {
        println!(
            "period-{} branch: {} points, {} stable, stop {:?}",
            b.period,
            b.points.len(),
            b.points.iter().filter(|p| p.stable).count(),
            b.stop
        );
        for x in &b.bifurcations {
            let freq = x.secondary_frequency_hz.map_or(String::new(), |f| {
                format!(", secondary frequency {f:.4} Hz")
            });
            println!("  {} at {param} = {:.4}{freq}", x.kind.name(), x.param);
        }
    }
}
