//! Joining the folders of a sharded `bifurcation` or `map` into what one unsharded run
//! would have written (the same CSV bytes; the manifest differs only in its command line and
//! timing).
//!
//! Refused (bad input) when the folders come from different sweeps (their manifests' sweep
//! settings differ), or when they do not cover the grid exactly once (the message lists the
//! missing and duplicated grid indices).

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result};
use ridechaos_core::sweep::{merge, Direction, Indexed};
use ridechaos_io::staging::write_manifest;
use ridechaos_io::{read_manifest, Manifest, ManifestInfo, OutputDir, Replace};
use serde_json::{json, Value};

use crate::bad_input;
use crate::output::{out_error, remove_stale, Figure};

/// One grid point of a shard: its index and its lines of each file.
struct Record {
    index: usize,
    lines: Vec<Vec<String>>,
}

impl Indexed for Record {
    fn index(&self) -> usize {
        self.index
    }
}

/// A shard folder's manifest and sweep settings.
struct ShardDir {
    path: PathBuf,
    manifest: Manifest,
    sweep: Value,
}

fn open_shard(path: &Path) -> Result<ShardDir> {
    let manifest = read_manifest(path.join(ridechaos_io::MANIFEST_FILE)).map_err(|e| {
        bad_input(format!(
            "{}: not a finished sweep folder ({e}); an unfinished shard must be completed \
             with --resume first",
            path.display()
        ))
    })?;
    let sweep = manifest.extra.get("sweep").cloned().ok_or_else(|| {
        bad_input(format!(
            "{}: its manifest records no sweep settings: not a folder of `bifurcation` or `map`",
            path.display()
        ))
    })?;
    Ok(ShardDir {
        path: path.to_path_buf(),
        manifest,
        sweep,
    })
}

/// The sweep settings without the shard.
fn without_shard(sweep: &Value) -> Value {
    let mut v = sweep.clone();
    if let Some(map) = v.as_object_mut() {
        map.remove("shard");
    }
    v
}

/// Data lines of a CSV file (header checked against `header`).
fn data_lines(dir: &Path, name: &str, header: &mut Option<String>) -> Result<Vec<String>> {
    let path = dir.join(name);
    let text =
        std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
    let mut lines = text.lines();
    let head = lines.next().unwrap_or_default().to_string();
    match header {
        Some(h) if *h != head => {
            return Err(bad_input(format!(
                "{}: its columns differ from the other shards'",
                path.display()
            )))
        }
        Some(_) => {}
        None => *header = Some(head),
    }
    Ok(lines.map(str::to_string).collect())
}

fn field(line: &str, i: usize) -> &str {
    line.split(',').nth(i).unwrap_or_default()
}

fn parse_index(line: &str, path: &Path) -> Result<usize> {
    field(line, 0)
        .parse()
        .map_err(|_| anyhow::anyhow!("{}: malformed row `{line}`", path.display()))
}

fn direction_of(sweep: &Value) -> Direction {
    match sweep["direction"].as_str() {
        Some("down") => Direction::Down,
        _ => Direction::Up,
    }
}

fn count_of(sweep: &Value, key: &str) -> usize {
    sweep[key]["count"].as_u64().unwrap_or(0) as usize
}

/// Refuses an `--out` that is one of the shard folders or holds one: replacing it would
/// delete the very data being merged.
fn check_out_is_not_an_input(out: &Path, shards: &[PathBuf]) -> Result<()> {
    let Ok(out_real) = out.canonicalize() else {
        // Nothing there yet, so it holds no shard.
        return Ok(());
    };
    for shard in shards {
        let Ok(shard_real) = shard.canonicalize() else {
            continue;
        };
        if shard_real.starts_with(&out_real) {
            let how = if shard_real == out_real {
                "is the shard folder"
            } else {
                "holds the shard folder"
            };
            return Err(bad_input(format!(
                "--out {} {how} {}: the merge would replace its own input; choose another --out",
                out.display(),
                shard.display()
            )));
        }
    }
    Ok(())
}

/// What a merge wrote.
pub struct Merged {
    /// Shard folders joined.
    pub shards: usize,
    /// Grid points (or map cells) merged.
    pub points: usize,
    /// The folder written.
    pub out: PathBuf,
    /// Seconds taken.
    pub elapsed_s: f64,
    /// The merged sweep's command: `bifurcation` or `map`.
    pub command: String,
    /// The summary of the merged sweep (see [`super::bifurcation::summarise`] and
    /// [`super::map::summarise`]).
    pub summary: Value,
}

/// Joins the finished shard folders `shards` (any order) into `out`, with the sweep's
/// `figure` drawn from the joined data; `force` replaces `out` even when it is not a
/// ridechaos output.
pub fn merge_shards(out: &Path, shards: &[PathBuf], force: bool, figure: Figure) -> Result<Merged> {
    let started = Instant::now();
    check_out_is_not_an_input(out, shards)?;
    let shard_dirs = shards
        .iter()
        .map(|p| open_shard(p))
        .collect::<Result<Vec<_>>>()?;
    let first = &shard_dirs[0];
    let command = first.sweep["command"]
        .as_str()
        .unwrap_or_default()
        .to_string();
    if command != "bifurcation" && command != "map" {
        return Err(bad_input(format!(
            "{}: a `{command}` folder cannot be merged (only sharded `bifurcation` and `map` \
             runs can)",
            first.path.display()
        )));
    }
    let base = without_shard(&first.sweep);
    for s in &shard_dirs[1..] {
        let other = without_shard(&s.sweep);
        if other != base {
            let keys: Vec<&String> = base
                .as_object()
                .into_iter()
                .flat_map(|m| m.keys())
                .filter(|k| base.get(k.as_str()) != other.get(k.as_str()))
                .collect();
            return Err(bad_input(format!(
                "{} and {} are shards of different sweeps (differing: {})",
                first.path.display(),
                s.path.display(),
                if keys.is_empty() {
                    "command".to_string()
                } else {
                    keys.iter()
                        .map(|k| k.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                }
            )));
        }
    }

    let direction = direction_of(&base);
    let files: &[&str] = if command == "bifurcation" {
        &["bifurcation.csv", "points.csv"]
    } else {
        &["map.csv"]
    };
    let mut headers: Vec<Option<String>> = vec![None; files.len()];
    let mut parts: Vec<Vec<Record>> = Vec::new();
    let (count, order): (usize, Vec<usize>) = if command == "bifurcation" {
        let n = count_of(&base, "grid");
        (n, (0..n).map(|p| direction.index_at(p, n)).collect())
    } else {
        let (rows, cols) = (count_of(&base, "grid"), count_of(&base, "grid2"));
        let order = (0..rows * cols)
            .map(|p| (p / cols.max(1)) * cols + direction.index_at(p % cols.max(1), cols))
            .collect();
        (rows * cols, order)
    };
    for s in &shard_dirs {
        let records = if command == "bifurcation" {
            let samples = data_lines(&s.path, files[0], &mut headers[0])?;
            let points = data_lines(&s.path, files[1], &mut headers[1])?;
            let mut samples = samples.into_iter().peekable();
            let mut records = Vec::new();
            for line in points {
                let index = parse_index(&line, &s.path.join(files[1]))?;
                let param = field(&line, 1).to_string();
                let mut own = Vec::new();
                while let Some(row) = samples.next_if(|r| field(r, 0) == param) {
                    own.push(row);
                }
                records.push(Record {
                    index,
                    lines: vec![own, vec![line]],
                });
            }
            if let Some(extra) = samples.next() {
                anyhow::bail!(
                    "{}: the row `{extra}` belongs to no point of points.csv",
                    s.path.join(files[0]).display()
                );
            }
            records
        } else {
            let lines = data_lines(&s.path, files[0], &mut headers[0])?;
            let cols = count_of(&base, "grid2");
            lines
                .into_iter()
                .map(|line| {
                    let path = s.path.join(files[0]);
                    let row = parse_index(&line, &path)?;
                    let col: usize = field(&line, 1)
                        .parse()
                        .map_err(|_| anyhow::anyhow!("{}: malformed row", path.display()))?;
                    Ok(Record {
                        index: row * cols + col,
                        lines: vec![vec![line]],
                    })
                })
                .collect::<Result<Vec<_>>>()?
        };
        parts.push(records);
    }
    let merged = merge(count, order, parts).map_err(|e| {
        bad_input(format!(
            "{e}; merge every shard i/n of the sweep, each exactly once"
        ))
    })?;

    let replace = if force {
        Replace::Anything
    } else {
        Replace::OutputOnly
    };
    remove_stale(out);
    let dir = OutputDir::create_with(out, replace).map_err(|e| out_error(out, &e))?;
    for (k, name) in files.iter().enumerate() {
        let mut text = headers[k].clone().unwrap_or_default();
        text.push('\n');
        for record in &merged {
            for line in &record.lines[k] {
                text.push_str(line);
                text.push('\n');
            }
        }
        dir.write_file(name, text.as_bytes())?;
    }
    let mut sweep = first.sweep.clone();
    sweep["shard"] = json!("1/1");
    let summary = if command == "bifurcation" {
        super::bifurcation::summarise(dir.path(), &sweep, figure)?
    } else {
        super::map::summarise(dir.path(), &sweep, figure)?
    };
    let info = ManifestInfo {
        parameters: first.manifest.parameters.clone(),
        seats: first.manifest.seats.clone(),
        integrator: first.manifest.integrator.clone(),
        sweep,
        column_unit: crate::units::column_unit,
    };
    let elapsed = started.elapsed().as_secs_f64();
    write_manifest(dir.path(), info, elapsed)?;
    let written = dir.commit().map_err(|e| out_error(out, &e))?;
    Ok(Merged {
        shards: shard_dirs.len(),
        points: merged.len(),
        out: written,
        elapsed_s: elapsed,
        command,
        summary,
    })
}
