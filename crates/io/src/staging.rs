//! What the sweep commands (`bifurcation`, `frequency-response`, `map`, `merge`) share: the
//! vehicle computed at one grid point, the staging folder with its streamed files and
//! journal, resume, the manifest and the progress bar.
//!
//! # The staging folder
//! A sweep writing `--out DIR` works in the hidden sibling `.DIR.partial` and renames it to
//! `DIR` only once every file is complete, so `DIR` is never half-written. Each run of the
//! engine (a *part*: the whole sweep, or one direction of a frequency response) streams its
//! rows into hidden part files `.part-<part>.<file>` and appends one line per finished point
//! to its journal `.part-<part>.journal`:
//!
//! ```text
//! <points done> <byte length of each part file, comma separated> <end state as f64 bits | ->
//! ```
//!
//! The journal line is written (one `write` call, flushed) after the point's rows, so the
//! last complete line always describes a consistent prefix. `--resume` cuts the part files
//! back to the lengths of the last complete line (dropping rows of a point whose journal line
//! did not make it) and restarts the engine after that point with that end state. An
//! append-only journal costs no `fsync` per point; it is exactly as durable as the streamed
//! rows themselves (both survive a killed process).

use std::fs::{self, File, OpenOptions};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;

use ridechaos_core::sweep::{Resume, RunControl, SweepSink};
use serde_json::{json, Value};

use crate::{Cell, CsvWriter, FolderLock, IoError, Manifest, Replace, Result};

/// Hidden file in the staging folder that records the settings of the run.
const IDENTITY_FILE: &str = ".sweep.json";

/// One cell of an output row.
#[derive(Debug, Clone, PartialEq)]
pub enum Val {
    /// A number (shortest round-trip digits).
    Num(f64),
    /// Text.
    Text(String),
    /// Nothing (not applicable).
    Empty,
}

impl Val {
    /// A number, or empty when absent.
    pub fn opt(x: Option<f64>) -> Val {
        x.map_or(Val::Empty, Val::Num)
    }

    /// A finite number, or empty.
    pub fn finite(x: f64) -> Val {
        if x.is_finite() {
            Val::Num(x)
        } else {
            Val::Empty
        }
    }

    fn cell(&self) -> Cell<'_> {
        match self {
            Val::Num(x) => Cell::Num(*x),
            Val::Text(s) => Cell::Text(s),
            Val::Empty => Cell::Text(""),
        }
    }
}

/// Rows of one file.
pub type Rows = Vec<Vec<Val>>;

/// A file of a part: name and header.
pub struct FileSpec {
    /// Final file name, e.g. `points.csv`.
    pub name: &'static str,
    /// Its columns.
    pub header: Vec<String>,
}

/// The staging folder of a sweep (see the module docs), locked for as long as it is open.
pub struct Staging {
    path: PathBuf,
    final_path: PathBuf,
    replace: Replace,
    started: Instant,
    _lock: FolderLock,
}

fn split_path(path: &Path) -> Result<(PathBuf, String)> {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .filter(|n| n != "." && n != "..")
        .ok_or_else(|| refused(format!("--out {}: not a folder name", path.display())))?;
    let parent = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    Ok((parent, name))
}

/// Every setting (as a dotted path to a leaf of the JSON objects, e.g.
/// `point.kept_periods`) whose value differs between `old` and `new`, with both values.
fn differing_settings(old: &Value, new: &Value) -> Vec<String> {
    fn walk(prefix: &str, old: Option<&Value>, new: Option<&Value>, out: &mut Vec<String>) {
        match (old, new) {
            (Some(Value::Object(a)), Some(Value::Object(b))) => {
                let mut keys: Vec<&String> = a.keys().chain(b.keys()).collect();
                keys.sort();
                keys.dedup();
                for k in keys {
                    let path = if prefix.is_empty() {
                        k.clone()
                    } else {
                        format!("{prefix}.{k}")
                    };
                    walk(&path, a.get(k), b.get(k), out);
                }
            }
            (a, b) if a != b => {
                let show = |v: Option<&Value>| v.map_or("(none)".to_string(), Value::to_string);
                out.push(format!(
                    "{}: {} in the unfinished run, {} now",
                    if prefix.is_empty() {
                        "(settings)"
                    } else {
                        prefix
                    },
                    show(a),
                    show(b)
                ));
            }
            _ => {}
        }
    }
    let mut out = Vec::new();
    walk("", Some(old), Some(new), &mut out);
    out
}

/// Whether `final_path` holds a finished sweep of exactly these settings: its manifest
/// records `identity` as its sweep settings.
pub fn is_finished(final_path: &Path, identity: &Value) -> bool {
    crate::read_manifest(final_path.join(crate::MANIFEST_FILE))
        .is_ok_and(|m| m.extra.get("sweep") == Some(identity))
}

impl Staging {
    /// Open the staging folder of `out` (default `out/<command>`). `identity` holds every
    /// setting that shapes the results; a resumed run must match it.
    ///
    /// The staging folder is locked ([`FolderLock`]): while another process writes it, the
    /// run is refused with that process's id. An existing `--out` is replaced at the end only
    /// if `replace` allows it (see [`Replace`]); that is checked here, before any work, and
    /// again at the commit.
    pub fn open(
        out: Option<&Path>,
        command: &str,
        identity: &Value,
        resume: bool,
        replace: Replace,
    ) -> Result<Staging> {
        let final_path = out.map_or_else(|| PathBuf::from("out").join(command), Path::to_path_buf);
        if out.is_none() {
            fs::create_dir_all("out").map_err(|e| {
                refused(format!(
                    "cannot create the default folder `out`: {e} (use --out DIR)"
                ))
            })?;
        }
        let (parent, name) = split_path(&final_path)?;
        if final_path.exists() && !final_path.is_dir() {
            return Err(refused(format!(
                "--out {}: exists and is not a folder",
                final_path.display()
            )));
        }
        if !parent.is_dir() {
            return Err(refused(format!(
                "--out {}: the folder {} does not exist",
                final_path.display(),
                parent.display()
            )));
        }
        crate::check_replaceable(&final_path, replace)?;
        let path = parent.join(format!(".{name}.partial"));
        let text = format!(
            "{}\n",
            serde_json::to_string_pretty(identity).map_err(|source| IoError::Json {
                path: path.join(IDENTITY_FILE),
                source,
            })?
        );
        let existed = path.is_dir();
        // Taken before anything is read, so that a run still writing is never disturbed.
        let mut early_lock = if existed {
            Some(FolderLock::acquire(&path)?)
        } else {
            None
        };
        if existed && !resume {
            return Err(refused(format!(
                "{} holds an unfinished run for --out {}: pass --resume to continue it, or \
                 delete that folder to start over",
                path.display(),
                final_path.display()
            )));
        }
        let mut resumed = false;
        if existed {
            match fs::read_to_string(path.join(IDENTITY_FILE)) {
                Ok(old) if old == text => resumed = true,
                Ok(old) => {
                    let old: Value = serde_json::from_str(&old).unwrap_or(Value::Null);
                    return Err(refused(format!(
                        "--resume: the unfinished run in {} was started with other settings \
                         ({}); rerun with the same arguments, or delete that folder to start \
                         over",
                        path.display(),
                        differing_settings(&old, identity).join("; ")
                    )));
                }
                // No record of its settings: nothing in it can be trusted.
                Err(_) => {
                    early_lock = None;
                    fs::remove_dir_all(&path).map_err(|source| IoError::Remove {
                        path: path.clone(),
                        source,
                    })?
                }
            }
        }
        crate::OutputDir::open_resumable(&path)
            .map_err(|e| refused(format!("--out {}: {e}", final_path.display())))?;
        let lock = match early_lock {
            Some(lock) if resumed => lock,
            _ => FolderLock::acquire(&path)?,
        };
        if !resumed {
            crate::write_atomic(path.join(IDENTITY_FILE), text.as_bytes())?;
        }
        Ok(Staging {
            path,
            final_path,
            replace,
            started: Instant::now(),
            _lock: lock,
        })
    }

    /// The staging folder.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Seconds since the folder was opened.
    pub fn elapsed_s(&self) -> f64 {
        self.started.elapsed().as_secs_f64()
    }

    fn part_file(&self, part: &str, file: &str) -> PathBuf {
        self.path.join(format!(".part-{part}.{file}"))
    }

    /// Open the files and journal of part `name`, cut back to its last complete point.
    pub fn part<const N: usize>(
        &self,
        name: &str,
        files: &[FileSpec],
        keep_state: bool,
    ) -> Result<Part<N>> {
        let journal_path = self.part_file(name, "journal");
        let paths: Vec<PathBuf> = files.iter().map(|f| self.part_file(name, f.name)).collect();
        let mut existing = Vec::new();
        if let Ok(mut f) = File::open(&journal_path) {
            f.read_to_end(&mut existing)
                .map_err(|source| IoError::Read {
                    path: journal_path.clone(),
                    source,
                })?;
        }
        let (entry, keep) = last_entry(&existing, files.len());
        match &entry {
            Some(e) => {
                for (path, &len) in paths.iter().zip(&e.lengths) {
                    let write_error = |source| IoError::Write {
                        path: path.clone(),
                        source,
                    };
                    let file = OpenOptions::new()
                        .write(true)
                        .open(path)
                        .map_err(write_error)?;
                    let have = file.metadata().map_err(write_error)?.len();
                    if have < len {
                        return Err(IoError::Damaged {
                            message: format!(
                                "{} is shorter than its journal says ({have} < {len} bytes): the \
                                 staging folder {} is damaged; delete it to start over",
                                path.display(),
                                self.path.display()
                            ),
                        });
                    }
                    file.set_len(len).map_err(write_error)?;
                }
            }
            None => {
                for path in &paths {
                    if path.exists() {
                        fs::remove_file(path).map_err(|source| IoError::Remove {
                            path: path.clone(),
                            source,
                        })?;
                    }
                }
            }
        }
        let journal_error = |source| IoError::Write {
            path: journal_path.clone(),
            source,
        };
        let journal_file = OpenOptions::new()
            .create(true)
            .truncate(false)
            .write(true)
            .open(&journal_path)
            .map_err(journal_error)?;
        journal_file.set_len(keep as u64).map_err(journal_error)?;
        drop(journal_file);
        let journal = OpenOptions::new()
            .append(true)
            .open(&journal_path)
            .map_err(journal_error)?;
        let writers = files
            .iter()
            .zip(&paths)
            .map(|(f, p)| CsvWriter::append(p, &f.header))
            .collect::<Result<Vec<_>, IoError>>()?;
        let (done, state) = entry.map_or((0, None), |e| (e.done, e.state));
        Ok(Part {
            paths,
            writers,
            journal,
            done,
            state,
            keep_state,
        })
    }

    /// Write `name` as the header and the rows of every part's file `name`, in the order
    /// of `parts`.
    pub fn assemble(&self, name: &str, header: &[String], parts: &[&str]) -> Result<()> {
        use std::io::{BufRead, BufReader, BufWriter};
        // Streamed part by part into a hidden file renamed into place at the end, so the
        // file is absent or complete and memory does not grow with the sweep.
        let target = self.path.join(name);
        let tmp = self.path.join(format!(".{name}.assembling"));
        let write_err = |source| IoError::Write {
            path: target.clone(),
            source,
        };
        let mut out = BufWriter::new(File::create(&tmp).map_err(write_err)?);
        out.write_all(format!("{}\n", header.join(",")).as_bytes())
            .map_err(write_err)?;
        for part in parts {
            let path = self.part_file(part, name);
            let read_err = |source| IoError::Read {
                path: path.clone(),
                source,
            };
            let mut reader = BufReader::new(File::open(&path).map_err(read_err)?);
            let mut first = Vec::new();
            reader.read_until(b'\n', &mut first).map_err(read_err)?;
            if first.last() == Some(&b'\n') {
                std::io::copy(&mut reader, &mut out).map_err(write_err)?;
            }
        }
        let file = out.into_inner().map_err(|e| write_err(e.into_error()))?;
        file.sync_all().map_err(write_err)?;
        fs::rename(&tmp, &target).map_err(|source| IoError::Rename {
            from: tmp.clone(),
            to: target.clone(),
            source,
        })?;
        Ok(())
    }

    /// Remove the hidden part files, journals and the settings record.
    fn remove_hidden(&self) -> Result<()> {
        let read_error = |source| IoError::Read {
            path: self.path.clone(),
            source,
        };
        for entry in fs::read_dir(&self.path).map_err(read_error)? {
            let entry = entry.map_err(read_error)?;
            if entry.file_name().to_string_lossy().starts_with('.') {
                fs::remove_file(entry.path()).map_err(|source| IoError::Remove {
                    path: entry.path(),
                    source,
                })?;
            }
        }
        Ok(())
    }

    /// Write the manifest and make the folder appear at `--out`.
    pub fn commit(self, manifest: ManifestInfo) -> Result<PathBuf> {
        crate::check_replaceable(&self.final_path, self.replace)?;
        self.remove_hidden()?;
        write_manifest(&self.path, manifest, self.elapsed_s())?;
        replace_dir(&self.path, &self.final_path)?;
        Ok(self.final_path)
    }
}

/// What a sweep's manifest records.
pub struct ManifestInfo {
    /// The base parameter set.
    pub parameters: Value,
    /// Seat letters.
    pub seats: Vec<String>,
    /// Integration and window.
    pub integrator: Value,
    /// The sweep's settings (its identity), stored under `extra.sweep`.
    pub sweep: Value,
    /// The unit of a CSV column, by its name and the sweep's settings (see
    /// [`Manifest::columns`]).
    pub column_unit: fn(&str, &Value) -> String,
}

/// Write `manifest.json` into `dir`, listing every file there.
pub fn write_manifest(dir: &Path, info: ManifestInfo, elapsed_s: f64) -> Result<()> {
    let command = info.sweep.get("command").cloned().unwrap_or(Value::Null);
    let mut manifest = Manifest::new(
        "ridechaos",
        env!("CARGO_PKG_VERSION"),
        crate::command_line(),
        info.parameters,
        info.seats,
        info.integrator,
    );
    let unit = |column: &str| (info.column_unit)(column, &info.sweep);
    manifest.record_files(dir)?;
    manifest.record_columns(dir, unit)?;
    manifest.extra = json!({"command": command, "sweep": info.sweep});
    manifest.timing.elapsed_s = elapsed_s;
    crate::write_atomic(dir.join(crate::MANIFEST_FILE), &manifest.to_json_bytes()?)?;
    Ok(())
}

/// Rename `from` to `to`, replacing a folder already at `to` (set aside, then deleted).
pub fn replace_dir(from: &Path, to: &Path) -> Result<()> {
    let rename = |a: &Path, b: &Path| {
        fs::rename(a, b).map_err(|source| IoError::Rename {
            from: a.to_path_buf(),
            to: b.to_path_buf(),
            source,
        })
    };
    if !to.exists() {
        return rename(from, to);
    }
    let (parent, name) = split_path(to)?;
    let old = parent.join(format!(".{name}.old-{}", std::process::id()));
    rename(to, &old)?;
    if let Err(e) = rename(from, to) {
        let _ = fs::rename(&old, to);
        return Err(e);
    }
    fs::remove_dir_all(&old).map_err(|source| IoError::Remove { path: old, source })?;
    Ok(())
}

/// The last complete journal line.
struct Entry<const N: usize> {
    done: usize,
    lengths: Vec<u64>,
    state: Option<[f64; N]>,
}

/// The last valid entry of a journal and the byte length up to its end.
fn last_entry<const N: usize>(bytes: &[u8], files: usize) -> (Option<Entry<N>>, usize) {
    let text = String::from_utf8_lossy(bytes);
    let mut best = (None, 0);
    let mut offset = 0;
    for line in text.split_inclusive('\n') {
        offset += line.len();
        if !line.ends_with('\n') {
            break;
        }
        match parse_entry(line.trim_end(), files) {
            Some(e) => best = (Some(e), offset),
            None => break,
        }
    }
    best
}

fn parse_entry<const N: usize>(line: &str, files: usize) -> Option<Entry<N>> {
    let mut fields = line.split(' ');
    let done = fields.next()?.parse().ok()?;
    let lengths: Vec<u64> = fields
        .next()?
        .split(',')
        .map(|s| s.parse().ok())
        .collect::<Option<_>>()?;
    let state = match fields.next()? {
        "-" => None,
        s => {
            let v: Vec<f64> = s
                .split(',')
                .map(|h| u64::from_str_radix(h, 16).ok().map(f64::from_bits))
                .collect::<Option<_>>()?;
            Some(v.try_into().ok()?)
        }
    };
    (lengths.len() == files && fields.next().is_none()).then_some(Entry {
        done,
        lengths,
        state,
    })
}

/// The streamed files and journal of one engine run.
pub struct Part<const N: usize> {
    paths: Vec<PathBuf>,
    writers: Vec<CsvWriter>,
    journal: File,
    done: usize,
    state: Option<[f64; N]>,
    keep_state: bool,
}

impl<const N: usize> Part<N> {
    /// Points already recorded.
    pub fn done(&self) -> usize {
        self.done
    }

    /// The run control: resume after the recorded points, stop after `max_points` more.
    pub fn control(&self, max_points: Option<usize>) -> RunControl<'static, [f64; N]> {
        RunControl {
            resume: (self.done > 0).then_some(Resume {
                done: self.done,
                state: self.state,
            }),
            cancel: None,
            max_points,
        }
    }

    fn record_rows(&mut self, rows: Vec<Rows>, end_state: &[f64; N]) -> Result<(), IoError> {
        for (writer, rows) in self.writers.iter_mut().zip(&rows) {
            if rows.is_empty() {
                continue;
            }
            let cells: Vec<Vec<Cell<'_>>> = rows
                .iter()
                .map(|r| r.iter().map(Val::cell).collect())
                .collect();
            writer.write_rows(&cells)?;
        }
        self.done += 1;
        let mut line = self.done.to_string();
        line.push(' ');
        for (i, path) in self.paths.iter().enumerate() {
            let len = fs::metadata(path)
                .map_err(|source| IoError::Read {
                    path: path.clone(),
                    source,
                })?
                .len();
            if i > 0 {
                line.push(',');
            }
            line.push_str(&len.to_string());
        }
        line.push(' ');
        if self.keep_state {
            let hex: Vec<String> = end_state
                .iter()
                .map(|x| format!("{:x}", x.to_bits()))
                .collect();
            line.push_str(&hex.join(","));
        } else {
            line.push('-');
        }
        line.push('\n');
        self.journal
            .write_all(line.as_bytes())
            .and_then(|()| self.journal.flush())
            .map_err(|source| IoError::Write {
                path: self.paths[0].with_extension("journal"),
                source,
            })
    }
}

/// The sink of a part: formats each point's rows (one [`Rows`] per file) and records them.
/// `O` is the sweep's per-point result, `[f64; N]` its state.
pub struct PartSink<'a, P, O, const N: usize> {
    part: &'a mut Part<N>,
    format: &'a dyn Fn(&P, &O) -> Vec<Rows>,
}

impl<'a, P, O, const N: usize> PartSink<'a, P, O, N> {
    /// A sink writing into `part`.
    pub fn new(part: &'a mut Part<N>, format: &'a dyn Fn(&P, &O) -> Vec<Rows>) -> Self {
        PartSink { part, format }
    }
}

impl<P, O, const N: usize> SweepSink<P, O, [f64; N]> for PartSink<'_, P, O, N> {
    type Error = IoError;

    fn record(&mut self, point: &P, output: &O, end_state: &[f64; N]) -> Result<(), IoError> {
        let rows = (self.format)(point, output);
        self.part.record_rows(rows, end_state)
    }
}

/// A request the caller must change (an unusable `--out`, an unfinished run).
fn refused(message: impl Into<String>) -> IoError {
    IoError::Refused {
        message: message.into(),
    }
}
