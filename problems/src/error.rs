//! The problems crate's one error type.

use std::path::PathBuf;

/// Everything that can go wrong loading a problem or a mesh.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A file could not be read.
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
}

impl Error {
    #[cfg_attr(not(feature = "geometry"), allow(dead_code))]
    pub(crate) fn problem(path: impl Into<PathBuf>, message: impl Into<String>) -> Self {
        Error::Problem {
            path: path.into(),
            message: message.into(),
        }
    }

    #[cfg_attr(not(feature = "geometry"), allow(dead_code))]
    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.into(),
            source,
        }
    }
}

/// Result with the problems crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
