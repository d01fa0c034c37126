//! Experiment runners, metrics, figures and reports of smokebench, and the library behind the
//! `smokebench` command line.
//!
//! An [`experiments::Experiment`] writes `DIR/<id>/` through an [`output::ExperimentOutput`]:
//! `summary.csv` (`metric,ours,seed,unit,note`), its other CSV files and PNG figures, and an
//! optional `notes.md`. Everything is staged in a temporary folder and renamed into place only
//! when the experiment succeeds, so a failed run never leaves a partial result.
//! [`report::write_report`] turns a results folder into `REPORT.md`.

pub mod bench;
pub mod error;
pub mod experiments;
pub mod figures;
pub mod fuse_cli;
pub mod fusion_metrics;
pub mod fusion_view;
pub mod harness;
pub mod output;
pub mod pipeline_cli;
pub mod progress;
pub mod recording;
pub mod render;
pub mod replicates;
pub mod report;
pub mod reproduce;
pub mod run_record;
pub mod score_cli;
pub mod scorecard;
pub mod sensors_file;
pub mod suite;
pub mod summary;
pub mod sweep;

pub use error::EvalError;
pub use experiments::{Experiment, RunOptions, Scale};
pub use summary::{Summary, SummaryRow};
