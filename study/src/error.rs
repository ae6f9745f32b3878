//! The study crate's one error type.

use std::path::PathBuf;

/// Everything that can go wrong planning a sweep, comparing runs or drawing figures.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A file or folder could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// A sweep manifest has errors; all of them are listed.
    #[error("{}: {} error{}:\n  {}", .0.display(), .1.len(), if .1.len() == 1 { "" } else { "s" }, .1.join("\n  "))]
    Manifest(PathBuf, Vec<String>),
    /// A command-line value (`--shard`, `--dofs`, ...) is not accepted.
    #[error("{0}")]
    Usage(String),
    /// Writing a table or a figure failed.
    #[error("writing {path}: {message}")]
    Report {
        /// The output file.
        path: PathBuf,
        /// What failed.
        message: String,
    },
    /// A run was interrupted; its partial log is kept under this name.
    #[error("interrupted; {} kept", .0.display())]
    Interrupted(PathBuf),
    /// Reading or analysing a log failed.
    #[error(transparent)]
    Analysis(#[from] planscope_analyzer::Error),
    /// Loading a problem or resolving a planner failed.
    #[error(transparent)]
    Recording(#[from] planscope_recorder::Error),
}

impl Error {
    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.into(),
            source,
        }
    }
}

/// Result with the study crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
