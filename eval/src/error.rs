//! Errors of experiment runs and reports.

use std::path::PathBuf;

/// Everything that can stop an experiment, a render or a report.
#[derive(Debug, thiserror::Error)]
pub enum EvalError {
    /// A scenario or experiment configuration is invalid.
    #[error(transparent)]
    Scenario(#[from] scenarios::ScenarioError),
    /// The simulator rejected something.
    #[error(transparent)]
    Sim(#[from] sim::SimError),
    /// The pipeline rejected something.
    #[error(transparent)]
    Pipeline(#[from] pipeline::PipelineError),
    /// A file could not be written or read.
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What happened.
        message: String,
    },
    /// A command-line value is not allowed.
    #[error("{0}")]
    Usage(String),
    /// A figure could not be drawn.
    #[error("figure {path}: {message}")]
    Figure {
        /// The figure's file.
        path: PathBuf,
        /// What happened.
        message: String,
    },
}

impl EvalError {
    /// An I/O error about `path`.
    pub fn io(path: &std::path::Path, e: impl std::fmt::Display) -> Self {
        Self::Io {
            path: path.to_path_buf(),
            message: e.to_string(),
        }
    }
}
