//! `ridechaos merge --out DIR SHARD_DIR...`: join the folders of a sharded `bifurcation` or
//! `map` (see `ridechaos::sweep::merge`).

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use serde_json::json;

use super::print_json;
use crate::args::FigureArgs;

/// Options of `merge`.
#[derive(Debug, Args)]
pub struct MergeArgs {
    /// Folder for the merged result (created whole or not at all); never one of the shard
    /// folders nor a folder holding one.
    #[arg(long, value_name = "DIR", value_parser = clap::value_parser!(PathBuf))]
    pub out: PathBuf,
    /// Replace --out even when it is a folder of other files (not a ridechaos output).
    #[arg(long)]
    pub force: bool,
    /// Print a JSON summary on stdout (and nothing else there).
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub figure: FigureArgs,
    /// The finished shard folders (`--out` of each `--shard i/n` run), in any order.
    #[arg(
        value_name = "SHARD_DIR",
        required = true,
        value_parser = clap::value_parser!(PathBuf)
    )]
    pub shards: Vec<PathBuf>,
}

pub fn run(args: &MergeArgs) -> Result<()> {
    let merged = ridechaos::sweep::merge::merge_shards(
        &args.out,
        &args.shards,
        args.force,
        args.figure.figure(),
    )?;
    if args.json {
        let mut value = json!({
            "shards": merged.shards,
            "points": merged.points,
            "out": merged.out,
            "elapsed_s": merged.elapsed_s,
        });
        if merged.command == "bifurcation" {
            value["points_list"] = merged.summary["points"].clone();
        } else {
            value["verdicts"] = merged.summary["verdicts"].clone();
        }
        print_json(&value);
    } else {
        eprintln!(
            "merged {} shards ({} points); wrote {}",
            merged.shards,
            merged.points,
            merged.out.display()
        );
    }
    Ok(())
}
