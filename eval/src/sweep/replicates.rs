//! Joining the seeds of a replicate sweep (`sweep <id> --seeds N`): the seed folders its tasks
//! wrote, joined by [`crate::replicates::join_seeds`].

use super::plan::{SweepPlan, seed_dir};
use crate::EvalError;
use crate::replicates::join_seeds;
use std::path::{Path, PathBuf};

/// Joins the seeds of the replicate sweep in `dir` into `out_dir/<id>-seeds/` (see
/// [`join_seeds`]). Every seed must have its finished result, of the plan's scale.
pub fn merge_replicates(dir: &Path, plan: &SweepPlan, out_dir: &Path) -> Result<PathBuf, EvalError> {
    let id = plan.workload.shard_result_name().to_string();
    let runs: Vec<(u64, PathBuf)> = plan
        .all_seeds()
        .into_iter()
        .map(|seed| (seed, seed_dir(dir, plan, seed)))
        .collect();
    join_seeds(&id, plan.scale()?, &runs, plan.tasks, out_dir)
}
