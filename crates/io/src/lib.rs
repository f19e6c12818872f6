//! File formats of ridechaos: atomic output folders, CSV, NumPy `.npy` and the JSON manifest.
//!
//! This crate only reads and writes; it never computes. Everything it writes is
//! deterministic: the same values give the same bytes (the one documented exception is the
//! `timing` object of `manifest.json`).
//!
//! # Writing an output folder
//!
//! A command creates an [`OutputDir`], writes its files into [`OutputDir::path`], writes the
//! manifest, and commits. Until the commit nothing is visible at the final path; if the
//! command fails first, dropping the `OutputDir` removes everything it wrote.
//!
//! ```
//! use ridechaos_io::{CsvWriter, Manifest, OutputDir};
//! use serde_json::json;
//! # let tmp = tempfile::tempdir().unwrap();
//! # let out_path = tmp.path().join("out");
//! let dir = OutputDir::create(&out_path)?;
//! let mut csv = CsvWriter::create(dir.file_path("spectrum.csv")?, &["freq_hz", "power_db"])?;
//! csv.write_numbers(&[0.5, -12.25])?;
//! csv.finish()?;
//! ridechaos_io::write_npy(dir.file_path("state.npy")?, 1, 2, &[0.0, 1.0])?;
//! let mut manifest = Manifest::new(
//!     "ridechaos",
//!     env!("CARGO_PKG_VERSION"),
//!     ridechaos_io::command_line(),
//!     json!({"freq": 1.2}),
//!     vec!["b".into(), "a".into(), "c".into(), "d".into()],
//!     json!({"method": "rk4"}),
//! );
//! dir.write_manifest(&mut manifest)?;
//! let out = dir.commit()?;
//! assert!(out.join("manifest.json").is_file());
//! # Ok::<(), ridechaos_io::IoError>(())
//! ```
//!
//! Long sweeps use [`OutputDir::open_resumable`] instead, append rows with
//! [`CsvWriter::append`] (flushed after every call) and read back what is already there with
//! [`read_csv`] to skip finished work; the final summary files go through [`write_atomic`].
//!
//! Resumable sweeps stream into a [`Staging`] folder with an append-only journal (see
//! [`staging`]).
//!
//! # Conventions
//!
//! - Numbers in CSV: shortest round-trip digits (Ryu, [`format_f64`]); NaN is `nan`, infinities
//!   `inf` and `-inf`; lines end with `\n`; text cells quoted per RFC 4180 when needed.
//! - `.npy`: version 1.0, `<f8`, C order, header byte-identical to `numpy.save`'s.
//! - File hashes in the manifest: XXH64 ([`xxh64`], as `xxhsum` computes it), for
//!   integrity, not security.
//! - Errors ([`IoError`]) always name the file or folder concerned.

mod csv;
mod error;
mod lock;
mod manifest;
mod npy;
mod output_dir;
pub mod staging;

pub use crate::csv::{format_f64, parse_csv, parse_f64, read_csv, Cell, CsvTable, CsvWriter};
pub use crate::error::{IoError, Result};
pub use crate::lock::{FolderLock, LockState, LOCK_FILE};
pub use crate::manifest::{
    command_line, read_manifest, xxh64, FileEntry, Manifest, Timing, MANIFEST_FILE,
};
pub use crate::npy::{npy_bytes, npy_header, read_npy, write_npy, NpyArray, NpyWriter};
pub use crate::output_dir::{
    check_replaceable, remove_stale_staging, write_atomic, OutputDir, Replace,
};
pub use crate::staging::{FileSpec, ManifestInfo, Part, PartSink, Rows, Staging, Val};

/// Bytes the streaming writers ([`CsvWriter`], [`NpyWriter`]) gather before each write to
/// their file: eight times the standard 8 KiB, so that a 25 MB time series takes about 400
/// system calls instead of 3,000.
const WRITE_BUFFER_BYTES: usize = 64 * 1024;
