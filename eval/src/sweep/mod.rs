//! Sweeps that outgrow one machine: a sharded workload (a ch3 filter sweep, `sensitivity`, a
//! density suite, or seed replicates of any experiment) written as a Slurm array job of N
//! tasks and a merge job that waits for all of them (`smokebench sweep`), submitted through
//! `sbatch` or left as scripts to read and adapt; [`check`] lists the shards a sweep still
//! lacks (`smokebench merge --missing`), and [`merge`] joins a complete sweep.
//!
//! A sweep folder holds `sweep.toml` (the [`SweepPlan`]), `array.sh`, `merge.sh`, `submit.sh`,
//! `logs/`, one result folder per shard under `shards/K/` (or per seed under `seeds/S/`), and,
//! once merged, the joined result.
//!
//! ```
//! use eval::sweep::{SweepPlan, Workload};
//! let mut plan = SweepPlan::new(
//!     Workload::Experiment { id: "ch3-filters-boundary".into() },
//!     4,
//!     1,
//!     eval::Scale::Quick,
//!     "/opt/smokebench/bin/smokebench".into(),
//!     "/scratch/sweeps/boundary".into(),
//! )
//! .unwrap();
//! plan.slurm.time = Some("00:30:00".into());
//! let script = eval::sweep::array_script(&plan);
//! assert!(script.contains("#SBATCH --time=00:30:00"));
//! assert!(script.contains("#SBATCH --array=1-4"));
//! assert!(script.contains("--shard \"$K/4\""));
//! ```

mod missing;
mod plan;
mod replicates;
mod script;
mod submit;

pub use crate::replicates::{ReplicateStats, replicate_stats};
pub use missing::{Incomplete, MissingReport, ShardState, ShardStatus, check, check_shards, check_sweep};
pub use plan::{MAX_SEEDS, MAX_TASKS, PlanOverrides, SweepPlan, Workload, seed_dir, shard_dir};
pub use replicates::merge_replicates;
pub use script::{SlurmOptions, array_script, merge_script, shell_quote, submit_script, write_scripts};
pub use submit::{Submitted, submit};

use crate::EvalError;
use std::path::{Path, PathBuf};

/// Joins the shards of the sweep in `dir` (a folder with `sweep.toml`) into `out_dir`
/// (default: `dir`): refused, naming the missing shards, unless every shard is complete.
pub fn merge(dir: &Path, out_dir: Option<&Path>) -> Result<PathBuf, EvalError> {
    let plan = SweepPlan::read(dir)?;
    let report = check_sweep(dir)?;
    if !report.is_complete() {
        return Err(EvalError::Usage(format!(
            "merge: {}\n(`smokebench merge --missing {}` lists them; resubmit those tasks, then merge again)",
            report.headline(),
            dir.display()
        )));
    }
    let out = out_dir.unwrap_or(dir);
    let shards: Vec<PathBuf> = (1..=plan.tasks).map(|k| shard_dir(dir, &plan, k)).collect();
    match &plan.workload {
        Workload::Experiment { id } if id == "sensitivity" => {
            crate::experiments::sensitivity::merge(&shards, out)
        }
        Workload::Experiment { .. } => crate::experiments::ch3::merge_sweeps(&shards, out),
        Workload::Suite { .. } => crate::suite::merge(&shards, out),
        Workload::Replicates { .. } => merge_replicates(dir, &plan, out),
    }
}
