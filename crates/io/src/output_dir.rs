//! Output folders that are never half-written, and atomic file writes.
//!
//! See [`OutputDir`] for the two modes and what a killed run leaves behind.

use std::fs;
use std::io::Write;
use std::path::{Component, Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Duration;

use crate::error::{IoError, Result};
use crate::lock::{FolderLock, LockState};
use crate::manifest::{read_manifest, Manifest, MANIFEST_FILE};

/// Name of the program whose manifests mark a folder as replaceable output.
const TOOL: &str = "ridechaos";

/// Age after which a staging folder without a lock file (left by a run killed between
/// creating it and locking it) counts as stale.
const UNLOCKED_STALE_AFTER: Duration = Duration::from_secs(60);

/// What an output folder may replace at its final path.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Replace {
    /// Only an empty folder or a ridechaos output folder (one whose `manifest.json` was
    /// written by ridechaos); anything else is refused with [`IoError::NotAnOutputFolder`].
    #[default]
    OutputOnly,
    /// Any folder, whatever it holds (the user asked for it).
    Anything,
}

/// Checks that the folder at `path`, if any, may be replaced under `replace`: it is missing,
/// empty, or a ridechaos output folder (or `replace` is [`Replace::Anything`]). A file or a
/// link at `path` is always refused.
pub fn check_replaceable(path: &Path, replace: Replace) -> Result<()> {
    if !existing_dir(path)? || replace == Replace::Anything {
        return Ok(());
    }
    let read_err = |source| IoError::Read {
        path: path.to_path_buf(),
        source,
    };
    let empty = fs::read_dir(path).map_err(read_err)?.next().is_none();
    if empty {
        return Ok(());
    }
    match read_manifest(path.join(MANIFEST_FILE)) {
        Ok(m) if m.tool == TOOL => Ok(()),
        _ => Err(IoError::NotAnOutputFolder {
            path: path.to_path_buf(),
        }),
    }
}

/// Removes the hidden staging folders `.<name>.partial-*` beside `final_path` whose writer
/// has ended (its lock is free, or it never took one and is older than a minute). Returns
/// the folders removed; folders still being written are left alone.
pub fn remove_stale_staging(final_path: &Path) -> Result<Vec<PathBuf>> {
    let (parent, name) = parent_and_name(final_path)?;
    let prefix = format!(".{name}.partial-");
    let mut removed = Vec::new();
    let Ok(entries) = fs::read_dir(&parent) else {
        return Ok(removed);
    };
    for entry in entries.flatten() {
        let file_name = entry.file_name();
        let is_staging = file_name.to_string_lossy().starts_with(&prefix)
            && entry.file_type().is_ok_and(|t| t.is_dir());
        if !is_staging {
            continue;
        }
        let path = entry.path();
        let stale = match FolderLock::probe(&path)? {
            LockState::Free => true,
            LockState::Held(_) => false,
            LockState::Missing => entry
                .metadata()
                .and_then(|m| m.modified())
                .ok()
                .and_then(|t| t.elapsed().ok())
                .is_some_and(|age| age > UNLOCKED_STALE_AFTER),
        };
        if stale {
            fs::remove_dir_all(&path).map_err(|source| IoError::Remove {
                path: path.clone(),
                source,
            })?;
            removed.push(path);
        }
    }
    Ok(removed)
}

/// Distinguishes temporary names made by one process.
static COUNTER: AtomicU64 = AtomicU64::new(0);

fn unique_suffix() -> String {
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    format!("{}-{n}", std::process::id())
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Mode {
    Staged,
    Resumable,
}

/// An output folder that either appears complete or not at all (staged mode), or that is
/// written in place and can be resumed (resumable mode).
///
/// It has two modes:
///
/// - **staged** ([`OutputDir::create`]): files are written into a hidden sibling folder
///   `.<name>.partial-<pid>-<n>`; [`OutputDir::commit`] renames it into place in one step.
///   Dropping the value without committing removes the hidden folder, so a command that fails
///   leaves no output folder behind.
/// - **resumable** ([`OutputDir::open_resumable`]): the folder itself is written in place, for
///   long sweeps whose finished work must survive a killed run. Rows are appended and flushed as
///   they complete (see [`crate::CsvWriter::append`]); the files that summarise the run are
///   written at the end with [`write_atomic`], so each of them is either absent or complete.
///
/// A process killed outright (`SIGKILL`, Ctrl-C without a handler, power loss) cannot run its
/// clean-up, so a staged run killed that way may leave a hidden `.<name>.partial-*` folder
/// beside the output; it is never mistaken for output, and [`remove_stale_staging`] removes
/// it once its lock shows that its writer has ended.
///
/// An existing folder at the final path is replaced only if it is empty or a ridechaos output
/// folder, unless [`Replace::Anything`] is asked for ([`OutputDir::create_with`]).
///
/// ```
/// use ridechaos_io::OutputDir;
/// # let tmp = tempfile::tempdir().unwrap();
/// let out = tmp.path().join("run");
/// let dir = OutputDir::create(&out)?;
/// dir.write_file("notes.txt", b"hello\n")?;
/// assert!(!out.exists()); // nothing visible before commit
/// dir.commit()?;
/// assert_eq!(std::fs::read(out.join("notes.txt")).unwrap(), b"hello\n");
/// # Ok::<(), ridechaos_io::IoError>(())
/// ```
#[derive(Debug)]
pub struct OutputDir {
    final_path: PathBuf,
    work_path: PathBuf,
    mode: Mode,
    replace: Replace,
    committed: bool,
    lock: Option<FolderLock>,
}

/// Splits `path` into (parent, file name), treating a bare name as living in `.`.
fn parent_and_name(path: &Path) -> Result<(PathBuf, String)> {
    let name = match path.components().next_back() {
        Some(Component::Normal(name)) => name.to_string_lossy().into_owned(),
        _ => {
            return Err(IoError::InvalidPath {
                path: path.to_path_buf(),
            })
        }
    };
    let parent = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    Ok((parent, name))
}

/// Checks that `parent` is an existing folder.
fn check_parent(path: &Path, parent: &Path) -> Result<()> {
    match fs::metadata(parent) {
        Ok(meta) if meta.is_dir() => Ok(()),
        _ => Err(IoError::ParentMissing {
            path: path.to_path_buf(),
            parent: parent.to_path_buf(),
        }),
    }
}

/// Whether `path` exists as a real folder (`Ok(true)`), does not exist (`Ok(false)`), or exists
/// as something else, symbolic links included (error).
fn existing_dir(path: &Path) -> Result<bool> {
    match fs::symlink_metadata(path) {
        Ok(meta) if meta.is_dir() => Ok(true),
        Ok(_) => Err(IoError::NotADirectory {
            path: path.to_path_buf(),
        }),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(false),
        Err(source) => Err(IoError::Read {
            path: path.to_path_buf(),
            source,
        }),
    }
}

/// Checks that `name` is a relative path made only of normal components.
fn check_name(name: &str) -> Result<()> {
    let p = Path::new(name);
    let ok = !name.is_empty() && p.components().all(|c| matches!(c, Component::Normal(_)));
    if ok {
        Ok(())
    } else {
        Err(IoError::InvalidName {
            name: name.to_string(),
        })
    }
}

impl OutputDir {
    /// Starts a staged output folder that will appear at `final_path` on [`commit`](Self::commit).
    ///
    /// Checks that the parent of `final_path` exists and is a folder, that `final_path` is not
    /// an existing file or link, and creates the hidden working folder beside it (which proves
    /// the parent writable). On error nothing has been created.
    ///
    /// If `final_path` is already a folder, it must be empty or a ridechaos output folder
    /// (see [`Replace::OutputOnly`]); it is left untouched until `commit`, which replaces it.
    /// The working folder is locked ([`FolderLock`]) until the commit.
    pub fn create(final_path: impl AsRef<Path>) -> Result<Self> {
        Self::create_with(final_path, Replace::OutputOnly)
    }

    /// As [`create`](Self::create), with the rule for what may be replaced.
    pub fn create_with(final_path: impl AsRef<Path>, replace: Replace) -> Result<Self> {
        let final_path = final_path.as_ref().to_path_buf();
        let (parent, name) = parent_and_name(&final_path)?;
        check_parent(&final_path, &parent)?;
        check_replaceable(&final_path, replace)?;
        let work_path = parent.join(format!(".{name}.partial-{}", unique_suffix()));
        fs::create_dir(&work_path).map_err(|source| IoError::CreateDir {
            path: work_path.clone(),
            source,
        })?;
        let mut dir = Self {
            final_path,
            work_path,
            mode: Mode::Staged,
            replace,
            committed: false,
            lock: None,
        };
        dir.lock = Some(FolderLock::acquire(&dir.work_path)?);
        Ok(dir)
    }

    /// Opens `path` for writing in place, creating it if missing (its parent must exist).
    /// Files already there are kept, so a sweep can skip the work they record. The caller
    /// locks it with [`FolderLock`] for as long as it writes.
    pub fn open_resumable(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref().to_path_buf();
        let (parent, _) = parent_and_name(&path)?;
        check_parent(&path, &parent)?;
        if !existing_dir(&path)? {
            fs::create_dir(&path).map_err(|source| IoError::CreateDir {
                path: path.clone(),
                source,
            })?;
        }
        Ok(Self {
            final_path: path.clone(),
            work_path: path,
            mode: Mode::Resumable,
            replace: Replace::OutputOnly,
            committed: false,
            lock: None,
        })
    }

    /// The folder files must be written into now: the hidden working folder in staged mode,
    /// the folder itself in resumable mode.
    pub fn path(&self) -> &Path {
        &self.work_path
    }

    /// Where the folder will be (staged) or is (resumable).
    pub fn final_path(&self) -> &Path {
        &self.final_path
    }

    /// Whether this folder was opened with [`open_resumable`](Self::open_resumable).
    pub fn is_resumable(&self) -> bool {
        self.mode == Mode::Resumable
    }

    /// The path of `name` inside [`path`](Self::path), creating intermediate folders.
    /// `name` is a relative path such as `"timeseries.csv"` or `"fig3/points.csv"`; absolute
    /// names and `..` are refused.
    pub fn file_path(&self, name: &str) -> Result<PathBuf> {
        check_name(name)?;
        let path = self.work_path.join(name);
        if let Some(parent) = path.parent() {
            fs::create_dir_all(parent).map_err(|source| IoError::CreateDir {
                path: parent.to_path_buf(),
                source,
            })?;
        }
        Ok(path)
    }

    /// Writes a whole file. In resumable mode it goes through [`write_atomic`], so the file is
    /// either the old one or the new one, never a mix.
    pub fn write_file(&self, name: &str, bytes: &[u8]) -> Result<PathBuf> {
        let path = self.file_path(name)?;
        match self.mode {
            Mode::Staged => fs::write(&path, bytes).map_err(|source| IoError::Write {
                path: path.clone(),
                source,
            })?,
            Mode::Resumable => write_atomic(&path, bytes)?,
        }
        Ok(path)
    }

    /// Records every file now in the folder into `manifest` (see
    /// [`Manifest::record_files`]) and writes it as `manifest.json`.
    pub fn write_manifest(&self, manifest: &mut Manifest) -> Result<PathBuf> {
        manifest.record_files(&self.work_path)?;
        let bytes = manifest.to_json_bytes()?;
        self.write_file(MANIFEST_FILE, &bytes)
    }

    /// Makes the folder appear at [`final_path`](Self::final_path) and returns that path.
    ///
    /// Staged mode: the final path is checked again as in [`create`](Self::create). If nothing
    /// is at the final path, the working folder is renamed there (one
    /// atomic step). If a folder is there already, it is renamed aside to a hidden
    /// `.<name>.old-<pid>-<n>`, the new one is renamed in, and the old one is deleted; if the
    /// second rename fails the old folder is put back. Readers therefore see either the complete
    /// old folder or the complete new one (with an instant in between where neither is present).
    /// If only the final deletion fails, the new folder is in place and the error names the
    /// old folder left behind.
    ///
    /// Resumable mode: nothing to move; returns the path.
    pub fn commit(mut self) -> Result<PathBuf> {
        self.committed = true;
        if self.mode == Mode::Resumable {
            return Ok(self.final_path.clone());
        }
        let result = self.commit_staged();
        if result.is_err() {
            // Let `Drop` remove the working folder, if it is still ours.
            self.committed = false;
        }
        result
    }

    fn commit_staged(&self) -> Result<PathBuf> {
        let rename = |from: &Path, to: &Path| {
            fs::rename(from, to).map_err(|source| IoError::Rename {
                from: from.to_path_buf(),
                to: to.to_path_buf(),
                source,
            })
        };
        // The final path may have changed since `create`: check it again.
        check_replaceable(&self.final_path, self.replace)?;
        if let Some(lock) = &self.lock {
            lock.remove_file()?;
        }
        if !existing_dir(&self.final_path)? {
            rename(&self.work_path, &self.final_path)?;
            return Ok(self.final_path.clone());
        }
        let (parent, name) = parent_and_name(&self.final_path)?;
        let old = parent.join(format!(".{name}.old-{}", unique_suffix()));
        rename(&self.final_path, &old)?;
        if let Err(e) = rename(&self.work_path, &self.final_path) {
            // Best effort to restore the previous state; the original error is what matters.
            let _ = fs::rename(&old, &self.final_path);
            return Err(e);
        }
        fs::remove_dir_all(&old).map_err(|source| IoError::Remove { path: old, source })?;
        Ok(self.final_path.clone())
    }
}

impl Drop for OutputDir {
    fn drop(&mut self) {
        if self.mode == Mode::Staged && !self.committed {
            // Nothing sensible to do with an error during clean-up.
            let _ = fs::remove_dir_all(&self.work_path);
        }
    }
}

/// Writes `bytes` to `path` so that `path` is at every instant either absent, the old file, or
/// the complete new file: writes a hidden temporary file `.<name>.tmp-<pid>-<n>` in the same
/// folder, syncs it to disk, and renames it over `path`. The temporary file is removed on error.
pub fn write_atomic(path: impl AsRef<Path>, bytes: &[u8]) -> Result<()> {
    let path = path.as_ref();
    let (parent, name) = parent_and_name(path)?;
    let tmp = parent.join(format!(".{name}.tmp-{}", unique_suffix()));
    let write = || -> std::io::Result<()> {
        let mut file = fs::File::create(&tmp)?;
        file.write_all(bytes)?;
        file.sync_all()
    };
    if let Err(source) = write() {
        let _ = fs::remove_file(&tmp);
        return Err(IoError::Write {
            path: path.to_path_buf(),
            source,
        });
    }
    fs::rename(&tmp, path).map_err(|source| {
        let _ = fs::remove_file(&tmp);
        IoError::Rename {
            from: tmp.clone(),
            to: path.to_path_buf(),
            source,
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bare_name_has_dot_parent() {
        let (parent, name) = parent_and_name(Path::new("out")).unwrap();
        assert_eq!(parent, PathBuf::from("."));
        assert_eq!(name, "out");
    }

    #[test]
    fn names_may_not_escape() {
        assert!(check_name("a.csv").is_ok());
        assert!(check_name("fig3/a.csv").is_ok());
        assert!(check_name("../a.csv").is_err());
        assert!(check_name("/etc/a.csv").is_err());
        assert!(check_name("").is_err());
    }

    #[test]
    fn root_is_not_a_folder_name() {
        assert!(matches!(
            parent_and_name(Path::new("/")),
            Err(IoError::InvalidPath { .. })
        ));
        assert!(matches!(
            parent_and_name(Path::new("a/..")),
            Err(IoError::InvalidPath { .. })
        ));
    }
}
