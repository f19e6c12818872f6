//! The one error type of the crate.
//!
//! Every variant names the file or folder involved, so a message printed as is tells the
//! user what to fix.

use std::path::PathBuf;

/// Everything that can go wrong while reading or writing ridechaos files.
#[derive(Debug, thiserror::Error)]
pub enum IoError {
    /// The folder that should hold an output folder does not exist or is not a folder.
    #[error(
        "cannot create output folder {}: its parent {} does not exist or is not a folder",
        .path.display(),
        .parent.display()
    )]
    ParentMissing {
        /// The output folder that was asked for.
        path: PathBuf,
        /// Its parent.
        parent: PathBuf,
    },

    /// A path that should be a folder exists as something else (a file, a link).
    #[error("cannot use {} as an output folder: it exists and is not a folder", .path.display())]
    NotADirectory {
        /// The offending path.
        path: PathBuf,
    },

    /// A folder is locked by another process that is writing it.
    #[error(
        "{} is already being written by {}",
        .path.display(),
        .pid.map_or("another process".to_string(), |p| format!("process {p}"))
    )]
    Locked {
        /// The locked folder.
        path: PathBuf,
        /// The holder's process id, when recorded.
        pid: Option<u32>,
    },

    /// An existing folder that is neither empty nor a ridechaos output folder (one holding a
    /// ridechaos `manifest.json`): replacing it could destroy someone's files.
    #[error(
        "{} exists, is not empty and is not a ridechaos output folder (it holds no ridechaos \
         manifest.json); it is left untouched",
        .path.display()
    )]
    NotAnOutputFolder {
        /// The folder.
        path: PathBuf,
    },

    /// The path has no usable final component (for example `/` or `..`).
    #[error("{} is not a usable folder name", .path.display())]
    InvalidPath {
        /// The offending path.
        path: PathBuf,
    },

    /// A name given for a file inside an output folder would leave the folder
    /// (absolute, or containing `..`), or is empty.
    #[error("{name:?} is not a valid file name inside an output folder")]
    InvalidName {
        /// The offending name.
        name: String,
    },

    /// A folder could not be created.
    #[error("cannot create folder {}: {source}", .path.display())]
    CreateDir {
        /// The folder that could not be created.
        path: PathBuf,
        /// The operating system's reason.
        source: std::io::Error,
    },

    /// A file could not be created, written or flushed.
    #[error("cannot write {}: {source}", .path.display())]
    Write {
        /// The file being written.
        path: PathBuf,
        /// The operating system's reason.
        source: std::io::Error,
    },

    /// A file or folder could not be read.
    #[error("cannot read {}: {source}", .path.display())]
    Read {
        /// The file being read.
        path: PathBuf,
        /// The operating system's reason.
        source: std::io::Error,
    },

    /// A rename (the step that makes output appear atomically) failed.
    #[error("cannot rename {} to {}: {source}", .from.display(), .to.display())]
    Rename {
        /// The source of the rename.
        from: PathBuf,
        /// The destination of the rename.
        to: PathBuf,
        /// The operating system's reason.
        source: std::io::Error,
    },

    /// A file or folder could not be removed.
    #[error("cannot remove {}: {source}", .path.display())]
    Remove {
        /// The path that could not be removed.
        path: PathBuf,
        /// The operating system's reason.
        source: std::io::Error,
    },

    /// A text file (CSV) is malformed, or a cell does not hold what was asked for.
    /// `line` and `column` are 1-based.
    #[error("{}:{line}: column {column}: {message}", .path.display())]
    Parse {
        /// The file being read.
        path: PathBuf,
        /// 1-based line number (where the record starts).
        line: usize,
        /// 1-based column number.
        column: usize,
        /// What is wrong.
        message: String,
    },

    /// A CSV file lacks a column that was asked for.
    #[error("{} has no column {column:?} (columns: {})", .path.display(), .available.join(", "))]
    MissingColumn {
        /// The file being read.
        path: PathBuf,
        /// The column that was asked for.
        column: String,
        /// The columns the file has.
        available: Vec<String>,
    },

    /// A CSV row has a different number of cells than the header.
    #[error(
        "{}: row has {found} cells but the header has {expected} columns",
        .path.display()
    )]
    RowWidth {
        /// The file being written.
        path: PathBuf,
        /// Number of columns in the header.
        expected: usize,
        /// Number of cells in the row.
        found: usize,
    },

    /// An existing CSV file, opened for appending, has a different header.
    #[error(
        "{} already exists with columns [{}], expected [{}]; remove it or choose another folder",
        .path.display(),
        .found.join(", "),
        .expected.join(", ")
    )]
    HeaderMismatch {
        /// The file being appended to.
        path: PathBuf,
        /// The header the writer was asked to use.
        expected: Vec<String>,
        /// The header found in the file.
        found: Vec<String>,
    },

    /// The number of values does not match the array shape.
    #[error(
        "{}: shape ({rows}, {cols}) needs {} values but {len} were given",
        .path.display(),
        .rows * .cols
    )]
    ShapeMismatch {
        /// The file being written.
        path: PathBuf,
        /// Number of rows asked for.
        rows: usize,
        /// Number of columns asked for.
        cols: usize,
        /// Number of values given.
        len: usize,
    },

    /// A `.npy` file is malformed or holds something other than a 2-D `<f8` array.
    #[error("{}: not a readable 2-D float64 .npy file: {message}", .path.display())]
    Npy {
        /// The file being read.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },

    /// A request the caller must change: an unusable output folder, an unfinished run in
    /// the way, a resumed run with other settings. The message says what to do.
    #[error("{message}")]
    Refused {
        /// What is wrong and how to fix it.
        message: String,
    },

    /// A staging folder whose files contradict its journal.
    #[error("{message}")]
    Damaged {
        /// What is wrong.
        message: String,
    },

    /// JSON (de)serialisation failed.
    #[error("{}: {source}", .path.display())]
    Json {
        /// The file being read or written.
        path: PathBuf,
        /// The JSON library's reason.
        source: serde_json::Error,
    },
}

impl IoError {
    /// Whether the caller must change the request (as opposed to a failure of the system).
    pub fn is_refusal(&self) -> bool {
        matches!(
            self,
            IoError::Refused { .. } | IoError::NotAnOutputFolder { .. } | IoError::Locked { .. }
        )
    }
}

/// Shorthand for results of this crate.
pub type Result<T, E = IoError> = std::result::Result<T, E>;
