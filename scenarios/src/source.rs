//! Where the data files a scenario names (timelines, grids) are read from.

use crate::ScenarioError;
use std::path::PathBuf;

/// A place relative data paths resolve in.
pub trait DataSource {
    /// The text of the file at `relative`, and the name to show in errors.
    fn read(&self, relative: &str, referenced_from: &str) -> Result<(String, String), ScenarioError>;
}

/// Files beside a scenario file on disk.
#[derive(Clone, Debug)]
pub struct DirSource {
    /// The directory relative paths start from.
    pub dir: PathBuf,
}

impl DataSource for DirSource {
    fn read(&self, relative: &str, referenced_from: &str) -> Result<(String, String), ScenarioError> {
        let path = self.dir.join(relative);
        let shown = path.display().to_string();
        std::fs::read_to_string(&path)
            .map(|t| (t, shown.clone()))
            .map_err(|e| {
                ScenarioError::new(
                    referenced_from,
                    None,
                    None,
                    format!("cannot read data file {shown}: {e}"),
                )
            })
    }
}

/// The data files compiled into smokebench (beside the built-in scenarios).
#[derive(Clone, Copy, Debug)]
pub struct EmbeddedSource;

impl DataSource for EmbeddedSource {
    fn read(&self, relative: &str, referenced_from: &str) -> Result<(String, String), ScenarioError> {
        crate::builtin_data(relative)
            .map(|t| (t.to_string(), format!("scenarios/data/{relative}")))
            .ok_or_else(|| {
                ScenarioError::new(
                    referenced_from,
                    None,
                    None,
                    format!("no built-in data file '{relative}'"),
                )
            })
    }
}
