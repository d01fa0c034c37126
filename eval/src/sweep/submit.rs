//! Submitting a sweep through `sbatch`: the array, then the merge job with
//! `--dependency=afterok` on it.

use super::plan::SweepPlan;
use crate::EvalError;
use std::process::Command;

/// The job ids of a submitted sweep.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Submitted {
    /// The array job's id.
    pub array_job: String,
    /// The merge job's id (it waits for every task of the array to succeed).
    pub merge_job: String,
    /// The tasks submitted (all of them, or the ones resubmitted).
    pub tasks: Vec<usize>,
}

/// Runs `sbatch --parsable ARGS` and returns the job id it prints (`id` or `id;cluster`).
fn sbatch(args: &[String]) -> Result<String, EvalError> {
    let out = Command::new("sbatch").arg("--parsable").args(args).output().map_err(|e| {
        EvalError::Usage(format!(
            "sweep --slurm: cannot run sbatch ({e}): is this a Slurm submit host? The scripts are written; submit them with submit.sh where sbatch is"
        ))
    })?;
    let stdout = String::from_utf8_lossy(&out.stdout);
    if !out.status.success() {
        return Err(EvalError::Usage(format!(
            "sweep --slurm: `sbatch --parsable {}` failed ({}): {}",
            args.join(" "),
            out.status,
            String::from_utf8_lossy(&out.stderr).trim()
        )));
    }
    let id = stdout.trim().split(';').next().unwrap_or("").trim().to_string();
    if id.is_empty() || !id.chars().all(|c| c.is_ascii_digit()) {
        return Err(EvalError::Usage(format!(
            "sweep --slurm: sbatch printed '{}', not a job id",
            stdout.trim()
        )));
    }
    Ok(id)
}

/// Submits the plan's `array.sh` (every task, or only the tasks in `only`) and `merge.sh`
/// after it, through `sbatch` on the PATH.
pub fn submit(plan: &SweepPlan, only: Option<&[usize]>) -> Result<Submitted, EvalError> {
    let array_script = plan.dir.join("array.sh").display().to_string();
    let merge_script = plan.dir.join("merge.sh").display().to_string();
    let tasks: Vec<usize> = match only {
        Some(t) => t.to_vec(),
        None => (1..=plan.tasks).collect(),
    };
    if tasks.is_empty() || tasks.iter().any(|&k| k == 0 || k > plan.tasks) {
        return Err(EvalError::Usage(format!(
            "sweep --slurm: tasks {tasks:?} are not among 1..={}",
            plan.tasks
        )));
    }
    let mut args = Vec::new();
    if only.is_some() {
        let list: Vec<String> = tasks.iter().map(|k| k.to_string()).collect();
        let limit = plan
            .slurm
            .max_running
            .map(|m| format!("%{m}"))
            .unwrap_or_default();
        args.push(format!("--array={}{limit}", list.join(",")));
    }
    args.push(array_script);
    let array_job = sbatch(&args)?;
    let merge_job = sbatch(&[format!("--dependency=afterok:{array_job}"), merge_script])?;
    Ok(Submitted {
        array_job,
        merge_job,
        tasks,
    })
}
