//! Advisory locks on folders being written, so that two processes never write one folder.
//!
//! A [`FolderLock`] holds an exclusive advisory lock (`flock` on Unix, `LockFileEx` on
//! Windows) on the file [`LOCK_FILE`] inside the folder and writes the holder's process id
//! into it. The operating system releases the lock when the process ends, however it ends, so
//! a folder whose lock can be taken is not being written by anyone: a killed run's folder is
//! recognisable as stale. Another process that asks for the lock is refused with the
//! holder's process id ([`IoError::Locked`]).

use std::fs::{self, File, OpenOptions, TryLockError};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

use crate::error::{IoError, Result};

/// Name of the lock file inside a locked folder (hidden, so never listed in a manifest).
pub const LOCK_FILE: &str = ".lock";

/// An exclusive advisory lock on a folder, released when dropped (or when the process ends).
///
/// ```
/// use ridechaos_io::{FolderLock, IoError};
/// # let tmp = tempfile::tempdir().unwrap();
/// let lock = FolderLock::acquire(tmp.path())?;
/// // A second writer is refused, with the holder's process id.
/// match FolderLock::acquire(tmp.path()) {
///     Err(IoError::Locked { pid, .. }) => assert_eq!(pid, Some(std::process::id())),
///     other => panic!("{other:?}"),
/// }
/// drop(lock);
/// assert!(FolderLock::acquire(tmp.path()).is_ok());
/// # Ok::<(), IoError>(())
/// ```
#[derive(Debug)]
pub struct FolderLock {
    _file: File,
    path: PathBuf,
}

/// Who holds the lock of a folder, as seen by [`FolderLock::probe`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LockState {
    /// The folder has no lock file.
    Missing,
    /// The lock file exists and nobody holds it: whoever wrote the folder has ended.
    Free,
    /// A live process holds it (its id, when it could be read).
    Held(Option<u32>),
}

impl FolderLock {
    /// Takes the lock of `dir` (which must exist), creating its lock file, and records this
    /// process's id in it. Refused with [`IoError::Locked`] while another holder has it.
    pub fn acquire(dir: &Path) -> Result<FolderLock> {
        let path = dir.join(LOCK_FILE);
        let write_err = |source| IoError::Write {
            path: path.clone(),
            source,
        };
        let mut file = OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&path)
            .map_err(write_err)?;
        match file.try_lock() {
            Ok(()) => {}
            Err(TryLockError::WouldBlock) => {
                return Err(IoError::Locked {
                    path: dir.to_path_buf(),
                    pid: read_pid(&mut file),
                })
            }
            Err(TryLockError::Error(source)) => return Err(write_err(source)),
        }
        // A fresh lock file is left as it is before the id is written: truncating it, even
        // empty, makes ext4 flush it when it is closed (0.2 ms of every command here).
        file.metadata()
            .and_then(|m| if m.len() > 0 { file.set_len(0) } else { Ok(()) })
            .and_then(|()| file.write_all(format!("{}\n", std::process::id()).as_bytes()))
            .and_then(|()| file.flush())
            .map_err(write_err)?;
        Ok(FolderLock { _file: file, path })
    }

    /// Whether `dir` is locked now, without keeping the lock.
    pub fn probe(dir: &Path) -> Result<LockState> {
        let path = dir.join(LOCK_FILE);
        let mut file = match OpenOptions::new().read(true).write(true).open(&path) {
            Ok(f) => f,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(LockState::Missing),
            Err(source) => return Err(IoError::Read { path, source }),
        };
        match file.try_lock() {
            Ok(()) => Ok(LockState::Free),
            Err(TryLockError::WouldBlock) => Ok(LockState::Held(read_pid(&mut file))),
            Err(TryLockError::Error(source)) => Err(IoError::Read { path, source }),
        }
    }

    /// Removes the lock file while keeping the lock, just before the folder is published, so
    /// that the published folder holds no lock file.
    pub fn remove_file(&self) -> Result<()> {
        fs::remove_file(&self.path).map_err(|source| IoError::Remove {
            path: self.path.clone(),
            source,
        })
    }
}

/// The process id recorded in a lock file, if readable.
fn read_pid(file: &mut File) -> Option<u32> {
    let mut text = String::new();
    file.read_to_string(&mut text).ok()?;
    text.trim().parse().ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn probe_tells_missing_free_and_held() {
        let tmp = tempfile::tempdir().unwrap();
        assert_eq!(FolderLock::probe(tmp.path()).unwrap(), LockState::Missing);
        let lock = FolderLock::acquire(tmp.path()).unwrap();
        assert_eq!(
            FolderLock::probe(tmp.path()).unwrap(),
            LockState::Held(Some(std::process::id()))
        );
        drop(lock);
        assert_eq!(FolderLock::probe(tmp.path()).unwrap(), LockState::Free);
    }

    #[test]
    fn a_stale_lock_file_is_rewritten_whole() {
        let tmp = tempfile::tempdir().unwrap();
        // A longer id and more, left by a run that ended.
        fs::write(tmp.path().join(LOCK_FILE), "123456789012\nleftover\n").unwrap();
        let _lock = FolderLock::acquire(tmp.path()).unwrap();
        let text = fs::read_to_string(tmp.path().join(LOCK_FILE)).unwrap();
        assert_eq!(text, format!("{}\n", std::process::id()));
    }

    #[test]
    fn lock_names_the_folder_and_holder() {
        let tmp = tempfile::tempdir().unwrap();
        let _lock = FolderLock::acquire(tmp.path()).unwrap();
        let err = FolderLock::acquire(tmp.path()).unwrap_err();
        let text = err.to_string();
        assert!(
            text.contains(&format!(
                "already being written by process {}",
                std::process::id()
            )),
            "{text}"
        );
    }
}
