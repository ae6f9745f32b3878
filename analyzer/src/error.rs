//! The analyzer crate's one error type.

use std::path::PathBuf;

/// Everything that can go wrong reading or analysing a log.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The file could not be opened or read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// The file is not a readable planscope log.
    #[error("{path}: {message}")]
    Log {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// The analysis configuration is invalid.
    #[error("analysis config: {0}")]
    Config(String),
    /// Re-checking motions with the embedded problem failed.
    #[error("{path}: {message}")]
    Problem {
        /// The log.
        path: PathBuf,
        /// What failed.
        message: String,
    },
    /// Writing a report failed.
    #[error("writing {path}: {source}")]
    Report {
        /// The output file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
}

/// Result with the analyzer's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
