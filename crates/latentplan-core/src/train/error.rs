//! Why a training run failed ([`TrainError`]), and the helpers that attach a file's path to
//! an I/O or decoding error.

use std::path::{Path, PathBuf};

/// Why a run failed.
#[derive(Debug, thiserror::Error)]
pub enum TrainError {
    /// Reading or writing the output folder failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The error.
        source: std::io::Error,
    },
    /// A checkpoint or configuration could not be decoded.
    #[error("{path}: {message}")]
    Format {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// The request does not make sense (fold out of range, an existing run, …).
    #[error("{0}")]
    Invalid(String),
}

/// Maps an I/O error on `path` to [`TrainError::Io`].
pub(super) fn io(path: &Path) -> impl FnOnce(std::io::Error) -> TrainError + '_ {
    move |source| TrainError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// A [`TrainError::Format`] on `path`.
pub(super) fn format_err(path: &Path, message: impl ToString) -> TrainError {
    TrainError::Format {
        path: path.to_path_buf(),
        message: message.to_string(),
    }
}
