//! Output folders: staged, then committed whole with a manifest.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Result;
use ridechaos_io::{CsvWriter, Manifest, OutputDir};
use serde_json::Value;

use crate::bad_input;
use crate::setup::Setup;

/// An output folder being written.
pub struct Output {
    dir: OutputDir,
    started: Instant,
}

impl Output {
    /// Stage the folder `out` (or `out/<command>`); fails early, before any computation, when
    /// it cannot be written.
    pub fn begin(out: Option<&Path>, command: &str) -> Result<Output> {
        let path = out.map_or_else(|| PathBuf::from("out").join(command), Path::to_path_buf);
        if out.is_none() {
            std::fs::create_dir_all("out").map_err(|e| {
                bad_input(format!(
                    "cannot create the default folder `out`: {e} (use --out DIR)"
                ))
            })?;
        }
        let dir = OutputDir::create(&path)
            .map_err(|e| bad_input(format!("--out {}: {e}", path.display())))?;
        Ok(Output {
            dir,
            started: Instant::now(),
        })
    }

    /// Path of a file inside the staged folder.
    pub fn file(&self, name: &str) -> Result<PathBuf> {
        Ok(self.dir.file_path(name)?)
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

    /// Write a 2-D `.npy` array.
    pub fn write_npy(&self, name: &str, rows: &[Vec<f64>]) -> Result<()> {
        let cols = rows.first().map_or(0, Vec::len);
        let flat: Vec<f64> = rows.iter().flatten().copied().collect();
        ridechaos_io::write_npy(self.file(name)?, rows.len(), cols, &flat)?;
        Ok(())
    }

    /// Seconds since the folder was staged.
    pub fn elapsed_s(&self) -> f64 {
        self.started.elapsed().as_secs_f64()
    }

    /// Write the manifest and make the folder appear at its final path.
    pub fn commit(self, setup: Option<&Setup>, extra: Value) -> Result<PathBuf> {
        let (params, seats, integration) = match setup {
            Some(s) => (s.params_json(), s.seat_letters(), s.integration_json()),
            None => (Value::Null, Vec::new(), Value::Null),
        };
        let mut manifest = Manifest::new(
            "ridechaos",
            env!("CARGO_PKG_VERSION"),
            std::env::args().collect(),
            params,
            seats,
            integration,
        );
        manifest.extra = extra;
        manifest.timing.elapsed_s = self.elapsed_s();
        self.dir.write_manifest(&mut manifest)?;
        Ok(self.dir.commit()?)
    }
}

/// Print a JSON value on stdout (a closed pipe is not an error).
pub fn print_json(value: &Value) {
    use std::io::Write;
    let text = serde_json::to_string_pretty(value).expect("JSON serialises");
    let _ = writeln!(std::io::stdout(), "{text}");
}
