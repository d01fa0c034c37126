//! Density suites: one scene, its LIDAR (spinning, or a fixed scanner) and LWIR pair, a list of smoke levels and
//! fusion variants, scored per level against exact truth, with golden checks for regression
//! testing (`smokebench suite SUITE.toml --check GOLDEN.csv`).
//!
//! A suite reads top-down in [`run_suite`]: the clear frame (smoke removed) fits the
//! separation curve and gives the seed's baseline; each level's scene goes through the
//! [`crate::harness::FramePipeline`]; [`check`] compares the scores with a golden file.

mod file;
mod golden;
mod merge;
mod run;

pub use file::{LevelKind, MAX_LEVELS, Suite, SuiteFile, builtin_suites};
pub use golden::{DEFAULT_TOLERANCE, Regression, check, table};
pub use merge::merge;
pub use run::{
    LevelFacts, LevelScore, SCORES_HEADER, SuiteOptions, prepare, read_scores, run_into, run_suite, run_toml,
    shard_levels, slice_name, write_facts, write_outputs,
};

/// A golden check found regressions (the CLI exits with status 3).
#[derive(Debug, thiserror::Error)]
#[error("{count} score(s) regressed against {golden}:\n{table}")]
pub struct CheckFailed {
    /// How many.
    pub count: usize,
    /// The golden file.
    pub golden: String,
    /// The regressions as a table.
    pub table: String,
}
