//! Errors of the perception pipeline and its data readers.

use std::path::PathBuf;

/// Everything that can go wrong in `pipeline`: bad parameters, mismatched data, unreadable files.
#[derive(Debug, thiserror::Error)]
pub enum PipelineError {
    /// A parameter has a value outside its allowed range.
    #[error("parameter {name} = {value}: {reason}")]
    InvalidParameter {
        /// The parameter's name, as the seed spells it where it has one.
        name: String,
        /// The offending value, as text.
        value: String,
        /// Why it is not allowed.
        reason: String,
    },
    /// Two inputs that must agree in size do not.
    #[error("size mismatch: {0}")]
    SizeMismatch(String),
    /// A file could not be read or written.
    #[error("{path}: {message}")]
    File {
        /// The file concerned.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
}

impl PipelineError {
    /// Shorthand for an [`PipelineError::InvalidParameter`].
    pub fn invalid(name: &str, value: impl std::fmt::Display, reason: &str) -> Self {
        Self::InvalidParameter {
            name: name.to_string(),
            value: value.to_string(),
            reason: reason.to_string(),
        }
    }

    /// Shorthand for a [`PipelineError::File`].
    pub fn file(path: &std::path::Path, message: impl std::fmt::Display) -> Self {
        Self::File {
            path: path.to_path_buf(),
            message: message.to_string(),
        }
    }
}
