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
    /// A file could not be read or written; the operating system's error is the source.
    #[error("{path}: {source}")]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// What the operating system said.
        #[source]
        source: std::io::Error,
    },
    /// A file's content is not what it should be (a data file's row, a recording's message, a
    /// shard's run.toml).
    #[error("{path}: {message}")]
    Data {
        /// The file.
        path: PathBuf,
        /// What is wrong, and where in the file.
        message: String,
    },
    /// Another crate's encoder or decoder failed on a file (CSV, PNG, MCAP, TOML); its error is
    /// the source.
    #[error("{path}: {source}")]
    Format {
        /// The file.
        path: PathBuf,
        /// The encoder's or decoder's error.
        #[source]
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    /// A command-line value or combination of options is not allowed.
    #[error("{0}")]
    Usage(String),
    /// The scene or configuration an experiment runs on lacks what it needs (a sensor, an
    /// object, a feature in view).
    #[error("{0}")]
    Scene(String),
    /// A built-in scene, suite or configuration lacks what the code expects of it: a defect of
    /// smokebench, not of the user's input.
    #[error("built-in data: {0}")]
    Builtin(String),
    /// An error of one part of a larger run (an experiment of `reproduce`, a suite), named.
    #[error("{what}: {inner}")]
    In {
        /// The part: `experiment ch4-hallway`, `suite hallway-density`.
        what: String,
        /// Its error.
        inner: Box<EvalError>,
    },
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
    /// This error as one of the part `what` of a larger run.
    pub fn within(self, what: impl Into<String>) -> Self {
        Self::In {
            what: what.into(),
            inner: Box::new(self),
        }
    }

    /// A failed read or write of `path`.
    pub fn io(path: &std::path::Path, source: std::io::Error) -> Self {
        Self::Io {
            path: path.to_path_buf(),
            source,
        }
    }

    /// Content of `path` that is not what it should be.
    pub fn data(path: &std::path::Path, message: impl Into<String>) -> Self {
        Self::Data {
            path: path.to_path_buf(),
            message: message.into(),
        }
    }

    /// An encoder's or decoder's error on `path`, kept as the source.
    pub fn format(path: &std::path::Path, source: impl std::error::Error + Send + Sync + 'static) -> Self {
        Self::Format {
            path: path.to_path_buf(),
            source: Box::new(source),
        }
    }
}
