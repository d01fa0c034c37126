//! The batch scripts of a sweep: `array.sh` (one shard per array task), `merge.sh` (the
//! dependent merge job) and `submit.sh` (submits both, as `smokebench sweep --slurm` does).
//! Every `#SBATCH` line has a comment line above it saying what it sets.

use super::plan::{SweepPlan, Workload};
use crate::EvalError;
use std::fmt::Write as _;
use std::path::PathBuf;

/// Scheduler settings of a sweep's jobs (`sweep --partition --time --cpus-per-task --mem
/// --account`); unset ones take the cluster's defaults.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SlurmOptions {
    /// The partition (`#SBATCH --partition`).
    pub partition: Option<String>,
    /// Wall-clock limit of each task and of the merge job, `[D-]HH:MM:SS`.
    pub time: Option<String>,
    /// CPUs of each task; the task runs with as many threads.
    pub cpus_per_task: u16,
    /// Memory of each task, e.g. `2G` (`#SBATCH --mem`).
    pub mem: Option<String>,
    /// The account charged (`#SBATCH --account`).
    pub account: Option<String>,
    /// At most this many tasks of the array run at once (`--array=1-N%M`).
    pub max_running: Option<usize>,
}

impl Default for SlurmOptions {
    fn default() -> Self {
        Self {
            partition: None,
            time: None,
            cpus_per_task: 1,
            mem: None,
            account: None,
            max_running: None,
        }
    }
}

impl SlurmOptions {
    /// Checks every value before it goes into a script: names of letters, digits and `_.-`,
    /// times `[D-]HH:MM:SS`, memory `<digits>[K|M|G|T]`, at least one CPU.
    pub fn check(&self) -> Result<(), EvalError> {
        let name_ok = |s: &str| {
            !s.is_empty()
                && s.len() <= 64
                && s.chars().all(|c| c.is_ascii_alphanumeric() || "_.-".contains(c))
        };
        for (flag, value) in [("--partition", &self.partition), ("--account", &self.account)] {
            if let Some(v) = value
                && !name_ok(v)
            {
                return Err(EvalError::Usage(format!(
                    "{flag} '{v}' is not a Slurm name (letters, digits, '_', '.', '-')"
                )));
            }
        }
        if let Some(t) = &self.time
            && !is_time(t)
        {
            return Err(EvalError::Usage(format!(
                "--time '{t}' is not HH:MM:SS or D-HH:MM:SS (minutes and seconds below 60)"
            )));
        }
        if let Some(m) = &self.mem {
            let digits = m.trim_end_matches(['K', 'M', 'G', 'T']);
            if digits.is_empty()
                || digits.len() > 12
                || !digits.chars().all(|c| c.is_ascii_digit())
                || m.len() > digits.len() + 1
            {
                return Err(EvalError::Usage(format!(
                    "--mem '{m}' is not a Slurm memory size (digits, then K, M, G or T, e.g. 2G)"
                )));
            }
        }
        if self.max_running == Some(0) {
            return Err(EvalError::Usage("--max-running must be at least 1".into()));
        }
        if self.cpus_per_task == 0 {
            return Err(EvalError::Usage("--cpus-per-task must be at least 1".into()));
        }
        Ok(())
    }
}

/// Whether `t` is `HH:MM:SS` or `D-HH:MM:SS` (hours any number of digits up to 4).
fn is_time(t: &str) -> bool {
    let (days, hms) = match t.split_once('-') {
        Some((d, rest)) => (Some(d), rest),
        None => (None, t),
    };
    let num = |s: &str, max_len: usize| -> Option<u32> {
        (!s.is_empty() && s.len() <= max_len && s.chars().all(|c| c.is_ascii_digit()))
            .then(|| s.parse().ok())?
    };
    if let Some(d) = days
        && num(d, 4).is_none()
    {
        return false;
    }
    let parts: Vec<&str> = hms.split(':').collect();
    parts.len() == 3
        && num(parts[0], 4).is_some()
        && num(parts[1], 2).is_some_and(|m| m < 60)
        && num(parts[2], 2).is_some_and(|s| s < 60)
}

/// `s` quoted for a POSIX shell (unchanged when it has no special characters).
pub fn shell_quote(s: &str) -> String {
    if !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || "/_.,:=+-@%".contains(c))
    {
        s.to_string()
    } else {
        format!("'{}'", s.replace('\'', "'\\''"))
    }
}

/// The plan's folder as text, for `#SBATCH` lines (which cannot quote).
fn dir_text(plan: &SweepPlan) -> String {
    plan.dir.display().to_string()
}

/// The options every task and the merge job give before the subcommand: threads from the
/// allocation, and the plan's constant overrides.
fn global_args(plan: &SweepPlan, slurm: &SlurmOptions) -> String {
    let mut s = format!(
        "{} --threads \"${{SLURM_CPUS_PER_TASK:-{}}}\"",
        shell_quote(&plan.binary.display().to_string()),
        slurm.cpus_per_task
    );
    for (name, v) in &plan.constants {
        let _ = write!(s, " --constant {}", shell_quote(&format!("{name}={v:?}")));
    }
    s
}

/// The scene and configuration changes of `run`: ` --scenario F --config F --set K=V ...`.
fn override_args(plan: &SweepPlan) -> String {
    let o = &plan.overrides;
    let mut s = String::new();
    if let Some(p) = &o.scenario {
        let _ = write!(s, " --scenario {}", shell_quote(&p.display().to_string()));
    }
    if let Some(p) = &o.config {
        let _ = write!(s, " --config {}", shell_quote(&p.display().to_string()));
    }
    for kv in &o.set {
        let _ = write!(s, " --set {}", shell_quote(kv));
    }
    s
}

/// The scale flag of `run`: `--quick`, `--full` or nothing.
fn scale_flag(plan: &SweepPlan) -> &'static str {
    match plan.scale.as_str() {
        "quick" => " --quick",
        "full" => " --full",
        _ => "",
    }
}

/// The `#SBATCH` lines shared by the array and the merge job, each under its comment.
fn common_headers(out: &mut String, slurm: &SlurmOptions) {
    let _ = writeln!(
        out,
        "# CPUs of the job; smokebench runs as many threads (--threads)."
    );
    let _ = writeln!(out, "#SBATCH --cpus-per-task={}", slurm.cpus_per_task);
    if let Some(t) = &slurm.time {
        let _ = writeln!(
            out,
            "# Wall-clock limit; a task killed at it leaves no result, only its staging folder."
        );
        let _ = writeln!(out, "#SBATCH --time={t}");
    }
    if let Some(p) = &slurm.partition {
        let _ = writeln!(out, "# The partition the job waits in.");
        let _ = writeln!(out, "#SBATCH --partition={p}");
    }
    if let Some(m) = &slurm.mem {
        let _ = writeln!(
            out,
            "# Memory of the job (no smokebench experiment needs more than 2 GiB)."
        );
        let _ = writeln!(out, "#SBATCH --mem={m}");
    }
    if let Some(a) = &slurm.account {
        let _ = writeln!(out, "# The account charged.");
        let _ = writeln!(out, "#SBATCH --account={a}");
    }
}

/// `array.sh`: task K of the array runs shard K of N (or its share of the seeds).
pub fn array_script(plan: &SweepPlan) -> String {
    let slurm = &plan.slurm;
    let dir = dir_text(plan);
    let n = plan.tasks;
    let name = plan.workload.result_name();
    let mut s = String::from("#!/bin/bash\n");
    let _ = writeln!(
        s,
        "# smokebench sweep of {name} ({} scale, seed {}): an array of {n} tasks; task K runs\n# shard K of {n} into shards/K/ (replicates: its share of the seeds into seeds/S/).\n# merge.sh joins them once every task has succeeded. Without Slurm, run one task by hand:\n#   SLURM_ARRAY_TASK_ID=3 bash {dir}/array.sh",
        plan.scale, plan.seed
    );
    let _ = writeln!(s, "# The name squeue shows.");
    let _ = writeln!(s, "#SBATCH --job-name=sb-{name}");
    match slurm.max_running {
        Some(m) => {
            let _ = writeln!(
                s,
                "# One task per shard, K = 1..{n}, at most {m} at once (resubmit some with sbatch --array=3,7 array.sh)."
            );
            let _ = writeln!(s, "#SBATCH --array=1-{n}%{m}");
        }
        None => {
            let _ = writeln!(
                s,
                "# One task per shard, K = 1..{n} (resubmit some with sbatch --array=3,7 array.sh)."
            );
            let _ = writeln!(s, "#SBATCH --array=1-{n}");
        }
    }
    let _ = writeln!(s, "# Each task's log (%A: the array's job id, %a: the task).");
    let _ = writeln!(s, "#SBATCH --output={dir}/logs/task-%A_%a.out");
    common_headers(&mut s, slurm);
    s.push_str("set -euo pipefail\n");
    s.push_str(
        "K=\"${SLURM_ARRAY_TASK_ID:?run with sbatch, or set SLURM_ARRAY_TASK_ID to the task (1..N)}\"\n",
    );
    let global = global_args(plan, slurm);
    let q_dir = shell_quote(&dir);
    match &plan.workload {
        Workload::Experiment { id } => {
            let _ = writeln!(
                s,
                "exec {global} run {}{}{} --seed {} --shard \"$K/{n}\" --out {q_dir}/shards/\"$K\"",
                shell_quote(id),
                scale_flag(plan),
                override_args(plan),
                plan.seed
            );
        }
        Workload::Suite { source, .. } => {
            let quick = if plan.scale == "quick" { " --quick" } else { "" };
            let _ = writeln!(
                s,
                "exec {global} suite {}{quick} --seed {} --shard \"$K/{n}\" --out {q_dir}/shards/\"$K\"",
                shell_quote(source),
                plan.seed
            );
        }
        Workload::Replicates { id, seeds } => {
            let _ = writeln!(s, "# Seeds {} + i for every i with i % {n} == K - 1.", plan.seed);
            let _ = writeln!(s, "for ((i = K - 1; i < {seeds}; i += {n})); do");
            let _ = writeln!(s, "  S=$(({} + i))", plan.seed);
            let _ = writeln!(
                s,
                "  {global} run {}{}{} --seed \"$S\" --out {q_dir}/seeds/\"$S\"",
                shell_quote(id),
                scale_flag(plan),
                override_args(plan)
            );
            s.push_str("done\n");
        }
    }
    s
}

/// `merge.sh`: joins the shards into the sweep folder (`smokebench merge DIR`).
pub fn merge_script(plan: &SweepPlan) -> String {
    let slurm = &plan.slurm;
    let dir = dir_text(plan);
    let name = plan.workload.result_name();
    let mut s = String::from("#!/bin/bash\n");
    let _ = writeln!(
        s,
        "# Joins the {} shards of the sweep of {name} into {dir}/{name}/; submitted with\n# --dependency=afterok on the array, so it runs once every task has succeeded.",
        plan.tasks
    );
    let _ = writeln!(s, "# The name squeue shows.");
    let _ = writeln!(s, "#SBATCH --job-name=sb-{name}-merge");
    let _ = writeln!(s, "# The merge job's log (%j: its job id).");
    let _ = writeln!(s, "#SBATCH --output={dir}/logs/merge-%j.out");
    common_headers(&mut s, slurm);
    s.push_str("set -euo pipefail\n");
    let _ = writeln!(s, "exec {} merge {}", global_args(plan, slurm), shell_quote(&dir));
    s
}

/// `submit.sh`: the array, then the merge job after it; prints both job ids.
pub fn submit_script(plan: &SweepPlan) -> String {
    let dir = shell_quote(&dir_text(plan));
    format!(
        "#!/bin/bash\n# Submits array.sh, then merge.sh to run once every task of the array has succeeded\n# (afterok), and prints both job ids; `smokebench sweep --slurm` does the same.\nset -euo pipefail\ndir={dir}\narray=$(sbatch --parsable \"$dir/array.sh\")\narray=${{array%%;*}}\nmerge=$(sbatch --parsable --dependency=afterok:\"$array\" \"$dir/merge.sh\")\nmerge=${{merge%%;*}}\necho \"array_job=$array\"\necho \"merge_job=$merge\"\n"
    )
}

/// Writes `sweep.toml`, `array.sh`, `merge.sh` and `submit.sh` (executable) into the plan's
/// folder and creates `logs/`; the paths written. The folder's path may not hold whitespace
/// or quotes (`#SBATCH` lines cannot quote them).
pub fn write_scripts(plan: &SweepPlan) -> Result<Vec<PathBuf>, EvalError> {
    plan.check()?;
    let dir_s = dir_text(plan);
    if dir_s.chars().any(|c| c.is_whitespace() || "'\"\\$`%".contains(c)) {
        return Err(EvalError::Usage(format!(
            "sweep: the folder '{dir_s}' has whitespace, quotes, '$', '%' or '\\' in its path, which #SBATCH lines cannot carry: choose another --out"
        )));
    }
    std::fs::create_dir_all(plan.dir.join("logs")).map_err(|e| EvalError::io(&plan.dir.join("logs"), e))?;
    let mut written = vec![plan.write()?];
    for (name, text) in [
        ("array.sh", array_script(plan)),
        ("merge.sh", merge_script(plan)),
        ("submit.sh", submit_script(plan)),
    ] {
        let path = plan.dir.join(name);
        crate::output::atomic_write(&path, |p| {
            std::fs::write(p, &text).map_err(|e| EvalError::io(p, e))?;
            set_executable(p)
        })?;
        written.push(path);
    }
    Ok(written)
}

#[cfg(unix)]
fn set_executable(p: &std::path::Path) -> Result<(), EvalError> {
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(p, std::fs::Permissions::from_mode(0o755)).map_err(|e| EvalError::io(p, e))
}

#[cfg(not(unix))]
fn set_executable(_: &std::path::Path) -> Result<(), EvalError> {
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiments::Scale;

    fn plan(workload: Workload, tasks: usize) -> SweepPlan {
        SweepPlan::new(
            workload,
            tasks,
            3,
            Scale::Quick,
            "/opt/sb/smokebench".into(),
            "/scratch/sw".into(),
        )
        .unwrap()
    }

    /// Property: every `#SBATCH` line comes before the first command and has a comment
    /// line above it; the task command runs its shard with the allocation's threads.
    #[test]
    fn scripts_are_documented_and_run_the_shard() {
        let slurm = SlurmOptions {
            partition: Some("debug".into()),
            time: Some("01:30:00".into()),
            cpus_per_task: 2,
            mem: Some("2G".into()),
            account: None,
            max_running: Some(3),
        };
        let mut p = plan(
            Workload::Experiment {
                id: "ch3-filters-boundary".into(),
            },
            4,
        );
        p.slurm = slurm;
        for script in [array_script(&p), merge_script(&p)] {
            let lines: Vec<&str> = script.lines().collect();
            let first_command = lines
                .iter()
                .position(|l| !l.starts_with('#') && !l.trim().is_empty())
                .unwrap();
            for (i, l) in lines.iter().enumerate() {
                if l.starts_with("#SBATCH") {
                    assert!(i < first_command, "{l} after a command");
                    assert!(lines[i - 1].starts_with("# "), "{l} has no comment above it");
                }
            }
            assert!(script.contains("#SBATCH --partition=debug"));
            assert!(script.contains("#SBATCH --time=01:30:00"));
            assert!(script.contains("#SBATCH --mem=2G"));
            assert!(script.contains("--threads \"${SLURM_CPUS_PER_TASK:-2}\""));
        }
        let a = array_script(&p);
        assert!(a.contains(
            "run ch3-filters-boundary --quick --seed 3 --shard \"$K/4\" --out /scratch/sw/shards/\"$K\""
        ));
        assert!(merge_script(&p).contains("merge /scratch/sw"));
        assert!(a.contains("#SBATCH --array=1-4%3\n"), "{a}");
    }

    /// Property: the replicate script runs, over the tasks, every seed once (checked by
    /// running its loop in bash with a stub binary).
    #[test]
    fn replicate_script_covers_every_seed_once() {
        let p = plan(
            Workload::Replicates {
                id: "ch2-small-scale".into(),
                seeds: 5,
            },
            2,
        );
        let script = array_script(&p);
        let script = script.replace("/opt/sb/smokebench", "echo");
        let mut seen = Vec::new();
        for k in 1..=2 {
            let out = std::process::Command::new("bash")
                .arg("-c")
                .arg(&script)
                .env("SLURM_ARRAY_TASK_ID", k.to_string())
                .output();
            let Ok(out) = out else {
                return; // no bash here: nothing to check
            };
            assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
            for line in String::from_utf8_lossy(&out.stdout).lines() {
                let seed = line.split("--seed ").nth(1).unwrap().split(' ').next().unwrap();
                seen.push(seed.parse::<u64>().unwrap());
            }
        }
        seen.sort();
        assert_eq!(seen, vec![3, 4, 5, 6, 7]);
    }

    /// Property: values that would break a script are refused, naming the option.
    #[test]
    fn bad_slurm_values_are_refused() {
        let bad = |o: SlurmOptions, flag: &str| {
            let e = o.check().unwrap_err().to_string();
            assert!(e.contains(flag), "{e}");
        };
        let d = SlurmOptions::default;
        bad(
            SlurmOptions {
                partition: Some("a b".into()),
                ..d()
            },
            "--partition",
        );
        bad(
            SlurmOptions {
                partition: Some("x;rm".into()),
                ..d()
            },
            "--partition",
        );
        bad(
            SlurmOptions {
                time: Some("1:99:00".into()),
                ..d()
            },
            "--time",
        );
        bad(
            SlurmOptions {
                time: Some("90".into()),
                ..d()
            },
            "--time",
        );
        bad(
            SlurmOptions {
                mem: Some("2GB".into()),
                ..d()
            },
            "--mem",
        );
        bad(
            SlurmOptions {
                cpus_per_task: 0,
                ..d()
            },
            "--cpus-per-task",
        );
        bad(
            SlurmOptions {
                max_running: Some(0),
                ..d()
            },
            "--max-running",
        );
        assert!(
            SlurmOptions {
                time: Some("2-03:04:05".into()),
                ..d()
            }
            .check()
            .is_ok()
        );
        assert_eq!(shell_quote("it's"), "'it'\\''s'");
        assert_eq!(shell_quote("/a/b-c"), "/a/b-c");
    }
}
