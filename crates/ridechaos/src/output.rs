//! Output folders: staged, then committed whole with a manifest.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Result;
use ridechaos_io::{
    remove_stale_staging, CsvWriter, IoError, Manifest, OutputDir, Replace, MANIFEST_FILE,
};
use serde_json::Value;

use crate::bad_input;
use crate::setup::{Setup, SimOptions};

/// An output folder being written.
pub struct Output {
    /// The staged folder (taken by the commit).
    dir: Option<OutputDir>,
    started: Instant,
    /// The default parent `out` when this run created it (removed again if left empty).
    created_parent: Option<PathBuf>,
}

/// The folder of `--out`, or `out/<command>`.
pub fn out_path(out: Option<&Path>, command: &str) -> PathBuf {
    out.map_or_else(|| PathBuf::from("out").join(command), Path::to_path_buf)
}

/// Creates the default parent folder `out` when `--out` is not given; returns it when this
/// call created it, so that a failed run can remove it again.
pub fn default_parent(out: Option<&Path>) -> Result<Option<PathBuf>> {
    let parent = PathBuf::from("out");
    if out.is_some() || parent.is_dir() {
        return Ok(None);
    }
    std::fs::create_dir_all(&parent).map_err(|e| {
        bad_input(format!(
            "cannot create the default folder `out`: {e} (use --out DIR)"
        ))
    })?;
    Ok(Some(parent))
}

/// Removes the default parent `out` if this run created it and it is still empty.
pub fn remove_empty_parent(created: Option<&Path>) {
    if let Some(parent) = created {
        // Fails, harmlessly, when something is in it.
        let _ = std::fs::remove_dir(parent);
    }
}

/// The message for an output folder that cannot be used, with what to do about it.
pub fn out_error(path: &Path, e: &IoError) -> anyhow::Error {
    let hint = match e {
        IoError::NotAnOutputFolder { .. } => {
            "; choose another --out, or pass --force to replace it and everything in it"
        }
        _ => "",
    };
    bad_input(format!("--out {}: {e}{hint}", path.display()))
}

/// Removes the staging folders that runs which have ended left beside `path`, saying so.
pub fn remove_stale(path: &Path) {
    match remove_stale_staging(path) {
        Ok(removed) => {
            for p in removed {
                eprintln!(
                    "removed {}, left by an earlier run of --out {} that was interrupted",
                    p.display(),
                    path.display()
                );
            }
        }
        Err(e) => eprintln!(
            "note: stale staging folders beside {} remain: {e}",
            path.display()
        ),
    }
}

impl Output {
    /// Stage the folder `--out` (or `out/<command>`) of a simulating command, honouring
    /// `--force`; fails early, before any computation, when it cannot be written.
    pub fn begin_for(sim: &SimOptions, command: &str) -> Result<Output> {
        let replace = if sim.force {
            Replace::Anything
        } else {
            Replace::OutputOnly
        };
        Output::begin_with(sim.out.as_deref(), command, replace)
    }

    /// Stage the folder `out` (or `out/<command>`), replacing only an empty or ridechaos
    /// folder there.
    pub fn begin(out: Option<&Path>, command: &str) -> Result<Output> {
        Output::begin_with(out, command, Replace::OutputOnly)
    }

    /// Stage the folder `out` (or `out/<command>`) with the rule for what it may replace.
    pub fn begin_with(out: Option<&Path>, command: &str, replace: Replace) -> Result<Output> {
        let path = out_path(out, command);
        let created_parent = default_parent(out)?;
        remove_stale(&path);
        let dir = match OutputDir::create_with(&path, replace) {
            Ok(dir) => dir,
            Err(e) => {
                remove_empty_parent(created_parent.as_deref());
                return Err(out_error(&path, &e));
            }
        };
        Ok(Output {
            dir: Some(dir),
            started: Instant::now(),
            created_parent,
        })
    }

    fn dir(&self) -> &OutputDir {
        self.dir
            .as_ref()
            .expect("the output folder is not committed yet")
    }

    /// Path of a file inside the staged folder.
    pub fn file(&self, name: &str) -> Result<PathBuf> {
        Ok(self.dir().file_path(name)?)
    }

    /// Write a CSV file of numeric rows.
    pub fn write_csv(&self, name: &str, header: &[String], rows: &[Vec<f64>]) -> Result<()> {
        let mut csv = CsvWriter::create(self.file(name)?, header)?;
        for row in rows {
            csv.write_numbers(row)?;
        }
        csv.finish()?;
        Ok(())
    }

    /// Seconds since the folder was staged.
    pub fn elapsed_s(&self) -> f64 {
        self.started.elapsed().as_secs_f64()
    }

    /// Write the manifest and make the folder appear at its final path.
    pub fn commit(mut self, setup: Option<&Setup>, extra: Value) -> Result<PathBuf> {
        let (params, seats, integration) = match setup {
            Some(s) => (s.params_json(), s.seat_letters(), s.integration_json()),
            None => (Value::Null, Vec::new(), Value::Null),
        };
        let mut manifest = Manifest::new(
            "ridechaos",
            env!("CARGO_PKG_VERSION"),
            crate::command_line(),
            params,
            seats,
            integration,
        );
        manifest.extra = extra;
        manifest.timing.elapsed_s = self.elapsed_s();
        let dir = self.dir.take().expect("an output folder is committed once");
        // Files, then their columns, then the manifest itself (`write_manifest` would hash
        // every file a second time).
        manifest.record_files(dir.path())?;
        let context = manifest.extra.clone();
        manifest.record_columns(dir.path(), |c| crate::units::column_unit(c, &context))?;
        dir.write_file(MANIFEST_FILE, &manifest.to_json_bytes()?)?;
        let path = dir.final_path().to_path_buf();
        let committed = dir.commit().map_err(|e| out_error(&path, &e))?;
        self.created_parent = None;
        Ok(committed)
    }
}

impl Drop for Output {
    fn drop(&mut self) {
        // An uncommitted folder removes its staging folder first, then the parent it made.
        drop(self.dir.take());
        remove_empty_parent(self.created_parent.as_deref());
    }
}

/// Print a JSON value on stdout (a closed pipe is not an error).
pub fn print_json(value: &impl serde::Serialize) {
    use std::io::Write;
    let text = serde_json::to_string_pretty(value).expect("JSON serialises");
    let _ = writeln!(std::io::stdout(), "{text}");
}

/// Figure file format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum FigureFormat {
    Png,
    Svg,
}

/// The figure a command writes next to its data: its format, or none.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Figure(pub Option<FigureFormat>);

/// A PNG figure, as every command writes by default.
impl Default for Figure {
    fn default() -> Self {
        Figure(Some(FigureFormat::Png))
    }
}

impl Figure {
    fn file_name(&self, stem: &str) -> Option<String> {
        self.0.map(|format| match format {
            FigureFormat::Png => format!("{stem}.png"),
            FigureFormat::Svg => format!("{stem}.svg"),
        })
    }

    /// Path of the figure `stem.png` (or `.svg`) in the staged folder, `None` without one.
    pub fn path(&self, output: &Output, stem: &str) -> Result<Option<PathBuf>> {
        self.file_name(stem)
            .map(|name| output.file(&name))
            .transpose()
    }

    /// The figure's file name for manifests, `None` without one.
    pub fn name(&self, stem: &str) -> Option<String> {
        self.file_name(stem)
    }

    /// Path of the figure `stem.png` (or `.svg`) in the folder `dir`, `None` without one.
    pub fn in_folder(&self, dir: &Path, stem: &str) -> Option<PathBuf> {
        self.file_name(stem).map(|name| dir.join(name))
    }
}
