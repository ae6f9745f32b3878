//! The recorder crate's one error type.

use std::path::PathBuf;

/// Everything that can go wrong loading a problem, planning or recording.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// A problem file is malformed or describes an impossible problem.
    #[error("{path}: {message}")]
    Problem {
        /// The problem file (or mesh file).
        path: PathBuf,
        /// What is wrong and where (key or line).
        message: String,
    },
    /// A planner name, parameter or value is not accepted.
    #[error("{0}")]
    Planner(String),
    /// A sweep manifest has errors; all of them are listed.
    #[error("{}: {} error{}:\n  {}", .0.display(), .1.len(), if .1.len() == 1 { "" } else { "s" }, .1.join("\n  "))]
    Manifest(PathBuf, Vec<String>),
    /// Writing the MCAP log failed.
    #[error("writing {path}: {message}")]
    Log {
        /// The log file.
        path: PathBuf,
        /// What failed.
        message: String,
    },
}

impl Error {
    pub(crate) fn problem(path: impl Into<PathBuf>, message: impl Into<String>) -> Self {
        Error::Problem {
            path: path.into(),
            message: message.into(),
        }
    }

    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.into(),
            source,
        }
    }
}

/// Result with the recorder's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
