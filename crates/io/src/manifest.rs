//! `manifest.json`: what produced an output folder, and what it holds.
//!
//! The manifest records everything needed to regenerate the folder (tool, version, command
//! line, full parameter set, seats, integrator settings, optional seed and git hash) and every
//! file written, with its size and XXH64 hash.
//!
//! See [`Manifest`] for what makes it deterministic.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::Read;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize, Serializer};
use serde_json::Value;

use crate::error::{IoError, Result};

/// The manifest's file name inside an output folder.
pub const MANIFEST_FILE: &str = "manifest.json";

/// XXH64 hash (seed 0) of `bytes`, as `xxhsum -H1` and Python's `xxhash.xxh64` compute it.
/// It detects accidental changes (integrity), it is **not** a cryptographic hash and offers
/// no protection against deliberate tampering.
///
/// ```
/// assert_eq!(ridechaos_io::xxh64(b""), 0xef46_db37_51d8_e999);
/// assert_eq!(ridechaos_io::xxh64(b"abc"), 0x44bc_2cf5_ad77_0999);
/// ```
pub fn xxh64(bytes: &[u8]) -> u64 {
    xxhash_rust::xxh64::xxh64(bytes, 0)
}

/// The command line of this process as given, for manifests: arguments that are not valid
/// UTF-8 (paths on Unix may be any bytes) are recorded lossily, with U+FFFD for the invalid
/// bytes, never a panic.
pub fn command_line() -> Vec<String> {
    std::env::args_os()
        .map(|a| a.to_string_lossy().into_owned())
        .collect()
}

/// One file of an output folder.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FileEntry {
    /// Path relative to the folder, with `/` separators.
    pub name: String,
    /// Size in bytes.
    pub size_bytes: u64,
    /// XXH64 hash (seed 0) of the contents as 16 lowercase hex digits (integrity only, see
    /// [`xxh64`]); empty in a manifest of an earlier version, which recorded `fnv1a64`.
    #[serde(default)]
    pub xxh64: String,
    /// The FNV-1a 64 hash that earlier versions recorded instead: read, never written.
    #[serde(default, skip_serializing)]
    pub fnv1a64: Option<String>,
}

impl FileEntry {
    /// Hashes the file at `path`, recording it under `name`.
    pub fn of_file(path: &Path, name: &str) -> Result<Self> {
        let read_err = |source| IoError::Read {
            path: path.to_path_buf(),
            source,
        };
        let mut file = File::open(path).map_err(read_err)?;
        let mut hash = xxhash_rust::xxh64::Xxh64::new(0);
        let mut size = 0u64;
        let mut buf = vec![0u8; 1 << 16];
        loop {
            let n = file.read(&mut buf).map_err(read_err)?;
            if n == 0 {
                break;
            }
            size += n as u64;
            hash.update(&buf[..n]);
        }
        Ok(Self {
            name: name.to_string(),
            size_bytes: size,
            xxh64: format!("{:016x}", hash.digest()),
            fnv1a64: None,
        })
    }
}

/// Run-to-run varying facts, kept apart so that comparisons can drop them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Timing {
    /// Wall-clock seconds the command took.
    pub elapsed_s: f64,
    /// The widest vector instructions the run used (`avx512`, `avx2` or `baseline`; see
    /// [`ridechaos_core::isa`]): they change the speed, never the results. Empty in
    /// manifests written before it was recorded.
    #[serde(default)]
    pub instructions: String,
}

/// The contents of `manifest.json`.
///
/// The JSON is pretty-printed with struct fields in declaration order and the keys of every
/// JSON object inside `parameters`, `integrator` and `extra` sorted, so the same run gives the
/// same bytes. The one exception is the `timing` object (`elapsed_s`, and the instructions
/// used), which differs from run to run and must be left out of byte comparisons;
/// [`Manifest::to_comparable_json_bytes`] gives the manifest without it. The manifest holds
/// no timestamps.
///
/// ```
/// use ridechaos_io::{Manifest, OutputDir};
/// use serde_json::json;
/// # let tmp = tempfile::tempdir().unwrap();
/// let dir = OutputDir::create(tmp.path().join("run"))?;
/// dir.write_file("poincare.csv", b"t,z_s\n0,0\n")?;
/// let mut m = Manifest::new(
///     "ridechaos",
///     "0.1.0",
///     vec!["ridechaos".into(), "poincare".into()],
///     json!({"amp": 0.05, "freq": 1.2}),
///     vec!["b".into()],
///     json!({"method": "rk4", "steps_per_period": 200}),
/// );
/// m.timing.elapsed_s = 1.25;
/// dir.write_manifest(&mut m)?;
/// let out = dir.commit()?;
/// let back = ridechaos_io::read_manifest(out.join("manifest.json"))?;
/// assert_eq!(back.files[0].name, "poincare.csv");
/// # Ok::<(), ridechaos_io::IoError>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// Program name, e.g. `ridechaos`.
    pub tool: String,
    /// Program version.
    pub version: String,
    /// Git commit of the program, when known.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub git_hash: Option<String>,
    /// The command line, program name first.
    pub command_line: Vec<String>,
    /// The full parameter set used (defaults included).
    #[serde(serialize_with = "sorted_value")]
    pub parameters: Value,
    /// Passengers present, e.g. `["b", "a", "c", "d"]`; empty for none.
    pub seats: Vec<String>,
    /// Integrator settings (method, step or tolerances, transient, periods...).
    #[serde(serialize_with = "sorted_value")]
    pub integrator: Value,
    /// Random seed, for commands that use one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
    /// Anything else a command wants to record (null when unused).
    #[serde(
        default,
        skip_serializing_if = "Value::is_null",
        serialize_with = "sorted_value"
    )]
    pub extra: Value,
    /// Files of the folder, sorted by name, the manifest itself excluded.
    pub files: Vec<FileEntry>,
    /// The unit of every column of every CSV file, by file name then column name (the CSV
    /// headers are plain names); an empty unit marks text, an index or a count. Left out when
    /// there are no CSV files.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub columns: BTreeMap<String, BTreeMap<String, String>>,
    /// Varies between runs: exclude from byte comparisons.
    pub timing: Timing,
}

/// Serialises a JSON value with the keys of every object sorted, whatever map type
/// `serde_json` was built with.
fn sorted_value<S: Serializer>(value: &Value, s: S) -> std::result::Result<S::Ok, S::Error> {
    Sorted(value).serialize(s)
}

struct Sorted<'a>(&'a Value);

impl Serialize for Sorted<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        match self.0 {
            Value::Object(map) => {
                let sorted: BTreeMap<&String, Sorted<'_>> =
                    map.iter().map(|(k, v)| (k, Sorted(v))).collect();
                sorted.serialize(s)
            }
            Value::Array(items) => {
                let items: Vec<Sorted<'_>> = items.iter().map(Sorted).collect();
                items.serialize(s)
            }
            other => other.serialize(s),
        }
    }
}

impl Manifest {
    /// A manifest with no files yet, no seed, no git hash and zero elapsed time.
    pub fn new(
        tool: impl Into<String>,
        version: impl Into<String>,
        command_line: Vec<String>,
        parameters: Value,
        seats: Vec<String>,
        integrator: Value,
    ) -> Self {
        Self {
            tool: tool.into(),
            version: version.into(),
            git_hash: None,
            command_line,
            parameters,
            seats,
            integrator,
            seed: None,
            extra: Value::Null,
            files: Vec::new(),
            columns: BTreeMap::new(),
            timing: Timing {
                elapsed_s: 0.0,
                instructions: ridechaos_core::isa::in_use().name().to_string(),
            },
        }
    }

    /// Sets the git hash.
    pub fn with_git_hash(mut self, hash: impl Into<String>) -> Self {
        self.git_hash = Some(hash.into());
        self
    }

    /// Replaces [`files`](Self::files) with every regular file under `dir` (recursively),
    /// sorted by relative path, leaving out `manifest.json` at the top and hidden entries (names
    /// starting with `.`, such as temporary files of [`crate::write_atomic`]).
    pub fn record_files(&mut self, dir: &Path) -> Result<()> {
        let mut found = Vec::new();
        collect_files(dir, "", &mut found)?;
        found.retain(|(name, _)| name != MANIFEST_FILE);
        found.sort();
        self.files = found
            .iter()
            .map(|(name, path)| FileEntry::of_file(path, name))
            .collect::<Result<_>>()?;
        Ok(())
    }

    /// Replaces [`columns`](Self::columns) with the unit of each column of every CSV file in
    /// [`files`](Self::files) (call [`record_files`](Self::record_files) first), read from the
    /// file's header line under `dir` and named by `unit`.
    pub fn record_columns(&mut self, dir: &Path, unit: impl Fn(&str) -> String) -> Result<()> {
        self.columns.clear();
        for file in self.files.iter().filter(|f| f.name.ends_with(".csv")) {
            let path = dir.join(&file.name);
            let header = read_header(&path)?;
            let units = header
                .split(',')
                .filter(|c| !c.is_empty())
                .map(|c| (c.to_string(), unit(c)))
                .collect();
            self.columns.insert(file.name.clone(), units);
        }
        Ok(())
    }

    /// Pretty JSON followed by a newline.
    pub fn to_json_bytes(&self) -> Result<Vec<u8>> {
        let mut bytes = serde_json::to_vec_pretty(self).map_err(|source| IoError::Json {
            path: PathBuf::from(MANIFEST_FILE),
            source,
        })?;
        bytes.push(b'\n');
        Ok(bytes)
    }

    /// The manifest without the `timing` object, as pretty JSON with every key sorted: equal
    /// bytes for runs that should give equal output.
    pub fn to_comparable_json_bytes(&self) -> Result<Vec<u8>> {
        let json_err = |source| IoError::Json {
            path: PathBuf::from(MANIFEST_FILE),
            source,
        };
        let mut value = serde_json::to_value(self).map_err(json_err)?;
        if let Value::Object(map) = &mut value {
            map.remove("timing");
        }
        let mut bytes = serde_json::to_vec_pretty(&Sorted(&value)).map_err(json_err)?;
        bytes.push(b'\n');
        Ok(bytes)
    }

    /// Writes the manifest to `path` atomically (see [`crate::write_atomic`]).
    pub fn write(&self, path: impl AsRef<Path>) -> Result<()> {
        let path = path.as_ref();
        let bytes = self.to_json_bytes().map_err(|e| match e {
            IoError::Json { source, .. } => IoError::Json {
                path: path.to_path_buf(),
                source,
            },
            other => other,
        })?;
        crate::write_atomic(path, &bytes)
    }
}

/// Reads a `manifest.json`.
pub fn read_manifest(path: impl AsRef<Path>) -> Result<Manifest> {
    let path = path.as_ref();
    let bytes = std::fs::read(path).map_err(|source| IoError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    serde_json::from_slice(&bytes).map_err(|source| IoError::Json {
        path: path.to_path_buf(),
        source,
    })
}

/// The first line of the text file at `path`, without its line end.
fn read_header(path: &Path) -> Result<String> {
    use std::io::BufRead;
    let read_err = |source| IoError::Read {
        path: path.to_path_buf(),
        source,
    };
    let mut line = String::new();
    std::io::BufReader::new(File::open(path).map_err(read_err)?)
        .read_line(&mut line)
        .map_err(read_err)?;
    Ok(line.trim_end_matches(['\n', '\r']).to_string())
}

/// Collects `(relative name, path)` of regular files under `dir`, skipping hidden entries.
fn collect_files(dir: &Path, prefix: &str, out: &mut Vec<(String, PathBuf)>) -> Result<()> {
    let read_err = |source| IoError::Read {
        path: dir.to_path_buf(),
        source,
    };
    for entry in std::fs::read_dir(dir).map_err(read_err)? {
        let entry = entry.map_err(read_err)?;
        let file_name = entry.file_name().to_string_lossy().into_owned();
        if file_name.starts_with('.') {
            continue;
        }
        let name = format!("{prefix}{file_name}");
        let kind = entry.file_type().map_err(read_err)?;
        if kind.is_dir() {
            collect_files(&entry.path(), &format!("{name}/"), out)?;
        } else if kind.is_file() {
            out.push((name, entry.path()));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn xxh64_reference_values() {
        // Published XXH64 test vectors (seed 0).
        assert_eq!(xxh64(b""), 0xef46_db37_51d8_e999);
        assert_eq!(xxh64(b"abc"), 0x44bc_2cf5_ad77_0999);
        assert_eq!(
            xxh64(b"The quick brown fox jumps over the lazy dog"),
            0x0b24_2d36_1fda_71bc
        );
    }
}
