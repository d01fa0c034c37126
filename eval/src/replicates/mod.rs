//! Seed replicates: an experiment run for several seeds, each metric's mean and 95% interval
//! over them, and rankings that claim an order only where the seeds separate two items (the
//! interval of their paired per-seed difference excludes zero).
//!
//! `reproduce` replicates the experiments of [`REPRODUCE_REPLICATED`] ([`run_replicates`]),
//! `sweep --seeds N` runs the seeds as a cluster's array job; either way [`join_seeds`] writes
//! `<id>-seeds/` (`summary.csv` of means, `replicates.csv`, `per_seed.csv`, `rankings.csv`), and
//! the scorecard reads the replicated values from it.
//!
//! ```
//! use eval::replicates::{replicate_stats, t_975};
//! let s = replicate_stats(&[Some(0.81), Some(0.83), Some(0.79), Some(0.80), Some(0.82)]).unwrap();
//! let (low, high) = s.interval_95();
//! assert!((high - low - 2.0 * t_975(4) * s.sd / 5f64.sqrt()).abs() < 1e-12);
//! ```

mod interval;
mod join;
mod ranking;
mod run;

pub use interval::{ReplicateStats, paired_stats, replicate_stats, t_975};
pub use join::{PerSeed, join_seeds, read_per_seed, replicates_name};
pub use ranking::{Better, RANKINGS_HEADER, RankGroup, RankedItem, Ranking, rank, ranking_groups, separated};
pub use run::{FirstSeed, MAX_LOCAL_SEEDS, REPRODUCE_REPLICATED, default_seeds, run_replicates};
