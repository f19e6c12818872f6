//! `ridechaos reproduce`: the paper's figures 2-19, each from its specification in the
//! table of `reproduce::figures`, into `--out` (default `figures/`), one folder per figure;
//! with `--report` also the Markdown report generated from the figures' summaries.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;

use crate::args::SimArgs;
use crate::bad_input;
use ridechaos::reproduce::{self, Request};

/// Options of `reproduce`.
#[derive(Debug, Args)]
pub struct ReproduceArgs {
    #[command(flatten)]
    pub sim: SimArgs,
    /// The figure to reproduce: a number from 2 to 19, a comma-separated list, or `all`.
    #[arg(long, value_name = "N|all")]
    pub figure: String,
    /// A coarse version (fewer periods, coarser grids) that runs in about a minute.
    #[arg(long)]
    pub quick: bool,
    /// Write the Markdown report generated from every figure summary under --out.
    #[arg(long, value_name = "FILE")]
    pub report: Option<PathBuf>,
    /// With --report: copy the figures there as figNN_<name>.png and link the copies.
    #[arg(long, value_name = "DIR", requires = "report")]
    pub docs: Option<PathBuf>,
    /// With --report: compute nothing, only regenerate the report from --out.
    #[arg(long, requires = "report")]
    pub report_only: bool,
}

pub fn run(args: &ReproduceArgs) -> Result<()> {
    if args.sim.seats.is_some() {
        return Err(bad_input(
            "--seats: each figure uses the paper's model for it (7 to 11 DOF); leave --seats out",
        ));
    }
    let studies = reproduce::select(&args.figure)?;
    let setup = args.sim.setup()?;
    let out = args
        .sim
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("figures"));
    reproduce::run(Request {
        setup,
        studies,
        quick: args.quick,
        out,
        report: args.report.clone(),
        docs: args.docs.clone(),
        report_only: args.report_only,
    })
}
