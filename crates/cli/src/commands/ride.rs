//! `ridechaos ride`: ISO 2631-1 comfort per seat and for the body, dynamic tyre load,
//! suspension travel and contact loss per corner, over one run.

use anyhow::Result;
use clap::Args;
use ridechaos_models::vehicle::{contact_lines, ContactStats};
use serde_json::json;

use super::print_json;
use crate::args::{FigureArgs, SimArgs};

/// Options of `ride`. Every RK4 step is a sample. On the paper's sinusoid the window is
/// --transient and --periods forcing periods; on a road along the distance (--road
/// iso8608:C, bump:..., --road-csv) it is --transient and --duration seconds at --speed.
#[derive(Debug, Args)]
pub struct RideArgs {
    #[command(flatten)]
    pub sim: SimArgs,
    #[command(flatten)]
    pub figure: FigureArgs,
}

/// One line per wheel that flew or was held down by the road, on standard error.
pub fn print_contact(stats: &ContactStats) {
    for line in contact_lines(stats) {
        eprintln!("{line}");
    }
}

pub fn run(args: &RideArgs) -> Result<()> {
    let run = ridechaos::ride::run(&args.sim.options(), args.figure.figure())?;
    let (report, path) = (&run.report, &run.out);
    if args.sim.json {
        let mut out = run.summary;
        out["out"] = json!(path);
        out["elapsed_s"] = json!(run.elapsed_s);
        print_json(&out);
    } else {
        for s in report.seats.iter().chain(std::iter::once(&report.body)) {
            eprintln!(
                "{:>4}: a_w {:.3} m/s^2 ({}), VDV {:.3} m/s^1.75, MTVV {:.3} m/s^2, crest {:.1}",
                s.seat, s.weighted_rms, s.comfort, s.vdv, s.mtvv, s.crest_factor
            );
        }
        for c in &report.corners {
            eprintln!(
                "  {}: dynamic load {:.3}, travel r.m.s. {:.4} m, peak {:.4} m, airborne {:.2} %, longest flight {:.3} s",
                c.corner,
                c.dynamic_load_ratio,
                c.travel_rms,
                c.travel_peak,
                100.0 * c.airborne_fraction,
                c.longest_flight_s
            );
        }
        eprintln!("wrote {}", path.display());
    }
    Ok(())
}
