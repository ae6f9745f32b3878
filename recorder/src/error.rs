//! The recorder crate's one error type.

use std::path::PathBuf;

/// Everything that can go wrong loading a problem, planning or recording.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// The problem (or one of its meshes) does not load.
    #[error(transparent)]
    Problem(#[from] planscope_problems::Error),
    /// A planner name, parameter or value is not accepted.
    #[error("{0}")]
    Planner(String),
    /// Writing the MCAP log failed.
    #[error("writing {path}: {source}")]
    Log {
        /// The log file.
        path: PathBuf,
        /// What failed (an I/O, MCAP or JSON error, kept as the source).
        source: Box<dyn std::error::Error + Send + Sync>,
    },
}

impl Error {
    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.into(),
            source,
        }
    }
}

/// Result with the recorder's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
