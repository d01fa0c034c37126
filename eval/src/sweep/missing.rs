//! Which shards of a sweep are absent or incomplete (`smokebench merge --missing`), so that
//! only those tasks are resubmitted.

use super::plan::{SweepPlan, Workload, seed_dir, shard_dir};
use crate::EvalError;
use crate::run_record::RunRecord;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The state of one shard's (or seed's) result.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ShardState {
    /// Its result folder is there with a `run.toml` of the expected shard (a result is only
    /// renamed into place once it is whole, so this means finished).
    Complete,
    /// Nothing of it is there: not run yet, or failed before writing.
    Absent,
    /// Something is there that is not its finished result (the reason).
    Incomplete(String),
}

/// One shard (or, for replicates, one seed) of a sweep.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ShardStatus {
    /// The array task that writes it (1-based).
    pub task: usize,
    /// `shard K/N` or `seed S`.
    pub label: String,
    /// Its result folder (empty when unknown: a shard missing from a list of folders).
    pub path: PathBuf,
    /// Its state.
    pub state: ShardState,
}

/// What a sweep has and lacks.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MissingReport {
    /// The workload, scale and seed, in words.
    pub what: String,
    /// The sweep's tasks.
    pub tasks: usize,
    /// Every shard (seed), in order.
    pub statuses: Vec<ShardStatus>,
    /// The sweep folder, when one was given (its array.sh is what a resubmission runs).
    pub sweep_dir: Option<PathBuf>,
    /// Folders given that are not finished shards of the sweep, with the reason.
    pub foreign: Vec<(PathBuf, String)>,
}

impl MissingReport {
    /// Whether every shard is complete and nothing foreign was given.
    pub fn is_complete(&self) -> bool {
        self.foreign.is_empty() && self.statuses.iter().all(|s| s.state == ShardState::Complete)
    }

    /// The tasks to resubmit, in order, once each.
    pub fn missing_tasks(&self) -> Vec<usize> {
        let mut t: Vec<usize> = self
            .statuses
            .iter()
            .filter(|s| s.state != ShardState::Complete)
            .map(|s| s.task)
            .collect();
        t.sort_unstable();
        t.dedup();
        t
    }

    /// One line: how many are missing, and which.
    pub fn headline(&self) -> String {
        let missing = self.missing_tasks();
        let unit = if self.statuses.iter().any(|s| s.label.starts_with("seed")) {
            "tasks"
        } else {
            "shards"
        };
        if missing.is_empty() && self.foreign.is_empty() {
            format!("all {} {unit} of {} are complete", self.tasks, self.what)
        } else if missing.is_empty() {
            format!(
                "{} folder(s) given are not finished shards of {}",
                self.foreign.len(),
                self.what
            )
        } else {
            let list: Vec<String> = missing.iter().map(|k| k.to_string()).collect();
            format!(
                "{} of the {} {unit} of {} are missing or incomplete: {}",
                missing.len(),
                self.tasks,
                self.what,
                list.join(",")
            )
        }
    }

    /// The report as printed by `merge --missing`: one line per shard that is not complete,
    /// the folders that are not shards, the headline, and how to resubmit.
    pub fn render(&self) -> String {
        let mut s = String::new();
        for st in &self.statuses {
            let where_ = if st.path.as_os_str().is_empty() {
                String::new()
            } else {
                format!(" ({})", st.path.display())
            };
            match &st.state {
                ShardState::Complete => {}
                ShardState::Absent => {
                    let _ = writeln!(s, "{} (task {}): absent{where_}", st.label, st.task);
                }
                ShardState::Incomplete(why) => {
                    let _ = writeln!(s, "{} (task {}): incomplete: {why}{where_}", st.label, st.task);
                }
            }
        }
        for (dir, why) in &self.foreign {
            let _ = writeln!(s, "{}: {why}", dir.display());
        }
        let _ = writeln!(s, "{}", self.headline());
        let missing = self.missing_tasks();
        if !missing.is_empty() {
            let list: Vec<String> = missing.iter().map(|k| k.to_string()).collect();
            match &self.sweep_dir {
                Some(dir) => {
                    let _ = writeln!(
                        s,
                        "resubmit: smokebench sweep --resubmit {d} --slurm\n  (or by hand: sbatch --array={l} {d}/array.sh, then sbatch --dependency=afterok:<its job id> {d}/merge.sh)",
                        d = dir.display(),
                        l = list.join(",")
                    );
                }
                None => {
                    let _ = writeln!(
                        s,
                        "resubmit: sbatch --array={} <the sweep's array.sh>",
                        list.join(",")
                    );
                }
            }
        }
        s
    }
}

/// The sweep's shards have gaps: `merge --missing` exits with status 3 after printing them.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct Incomplete(pub String);

/// Checks a sweep folder (with `sweep.toml`), or a list of shard result folders (as `merge`
/// takes them): see [`check_sweep`] and [`check_shards`].
pub fn check(dirs: &[PathBuf]) -> Result<MissingReport, EvalError> {
    match dirs {
        [one] if one.join("sweep.toml").is_file() => check_sweep(one),
        _ => check_shards(dirs),
    }
}

/// The fields of a result's `run.toml` that identify a shard: (name, seed, scale, shard).
fn run_identity(dir: &Path) -> Result<(String, String, String, String), String> {
    if !dir.join("run.toml").exists() {
        return Err("no run.toml: not a finished result".into());
    }
    let run = RunRecord::read(dir).map_err(|e| match e {
        EvalError::Io { source, .. } => format!("cannot read run.toml: {source}"),
        EvalError::Data { message, .. } => format!("run.toml: {message}"),
        other => other.to_string(),
    })?;
    let name = match run.text("experiment").as_str() {
        "suite" => run.text("suite"),
        other => other.to_string(),
    };
    Ok((name, run.text("seed"), run.text("scale"), run.text("shard")))
}

/// The staging folders an unfinished run left in `parent` for a result named `name`.
fn leftovers(parent: &Path, name: &str) -> Vec<String> {
    let prefix = format!(".{name}.partial-");
    let Ok(entries) = std::fs::read_dir(parent) else {
        return Vec::new();
    };
    let mut found: Vec<String> = entries
        .filter_map(|e| e.ok().map(|e| e.file_name().to_string_lossy().to_string()))
        .filter(|n| n.starts_with(&prefix))
        .collect();
    found.sort();
    found
}

/// The state of the result folder `path` expected to hold `name` with this seed, scale and
/// shard (`K/N`, or empty for a seed of a replicate sweep).
fn state_of(path: &Path, name: &str, seed: u64, scale: &str, shard: &str) -> ShardState {
    match run_identity(path) {
        Ok((n, s, sc, sh)) => {
            if n == name && s == seed.to_string() && sc == scale && sh == shard {
                ShardState::Complete
            } else {
                ShardState::Incomplete(format!(
                    "its run.toml records {n} seed {s} scale {sc} shard '{sh}', not {name} seed {seed} scale {scale} shard '{shard}' (a result of another run)"
                ))
            }
        }
        Err(_) if !path.exists() => {
            let parent = path.parent().unwrap_or(path);
            match leftovers(parent, name).first() {
                Some(l) => ShardState::Incomplete(format!(
                    "no result, only the staging folder {l} of a run that did not finish (killed, timed out, or still running)"
                )),
                None => ShardState::Absent,
            }
        }
        Err(why) => ShardState::Incomplete(why),
    }
}

/// Checks every shard (or seed) of the sweep in `dir`.
pub fn check_sweep(dir: &Path) -> Result<MissingReport, EvalError> {
    let plan = SweepPlan::read(dir)?;
    let name = plan.workload.shard_result_name().to_string();
    let mut statuses = Vec::new();
    match &plan.workload {
        Workload::Replicates { .. } => {
            // Seed i of the sweep is run by task i % tasks + 1 (SweepPlan::seeds_of_task).
            for (i, seed) in plan.all_seeds().into_iter().enumerate() {
                let path = seed_dir(dir, &plan, seed);
                statuses.push(ShardStatus {
                    task: i % plan.tasks + 1,
                    label: format!("seed {seed}"),
                    state: state_of(&path, &name, seed, &plan.scale, ""),
                    path,
                });
            }
        }
        _ => {
            for k in 1..=plan.tasks {
                let path = shard_dir(dir, &plan, k);
                statuses.push(ShardStatus {
                    task: k,
                    label: format!("shard {k}/{}", plan.tasks),
                    state: state_of(
                        &path,
                        &name,
                        plan.seed,
                        &plan.scale,
                        &format!("{k}/{}", plan.tasks),
                    ),
                    path,
                });
            }
        }
    }
    Ok(MissingReport {
        what: describe(&plan),
        tasks: plan.tasks,
        statuses,
        sweep_dir: Some(dir.to_path_buf()),
        foreign: Vec::new(),
    })
}

/// The workload, scale and seed in words.
fn describe(plan: &SweepPlan) -> String {
    match &plan.workload {
        Workload::Replicates { id, seeds } => format!(
            "{id} ({} scale, seeds {}..={})",
            plan.scale,
            plan.seed,
            plan.seed + *seeds as u64 - 1
        ),
        w => format!("{} ({} scale, seed {})", w.result_name(), plan.scale, plan.seed),
    }
}

/// Checks a list of shard result folders (`DIR/<id>/` of `run --shard K/N`, or of `suite
/// --shard K/N`): the shard count comes from their `run.toml`s, the first finished one sets
/// the sweep, and every K of 1..=N not among them is absent. Fails when none is a finished
/// shard (nothing tells how many there should be).
pub fn check_shards(dirs: &[PathBuf]) -> Result<MissingReport, EvalError> {
    let mut first: Option<(String, String, String, usize)> = None;
    let mut present: Vec<(usize, PathBuf)> = Vec::new();
    let mut foreign = Vec::new();
    for dir in dirs {
        let (name, seed, scale, shard) = match run_identity(dir) {
            Ok(id) => id,
            Err(why) => {
                let why = if dir.exists() {
                    why
                } else {
                    "no such folder".into()
                };
                foreign.push((dir.clone(), why));
                continue;
            }
        };
        let Some((k, n)) = shard
            .split_once('/')
            .and_then(|(k, n)| Some((k.parse::<usize>().ok()?, n.parse::<usize>().ok()?)))
            .filter(|&(k, n)| k >= 1 && k <= n)
        else {
            foreign.push((
                dir.clone(),
                format!("run.toml records shard '{shard}': not a shard of a sweep"),
            ));
            continue;
        };
        match &first {
            Some((fname, fseed, fscale, fnum))
                if (fname, fseed, fscale, *fnum) != (&name, &seed, &scale, n) =>
            {
                foreign.push((
                    dir.clone(),
                    format!(
                        "shard {k}/{n} of {name} seed {seed} scale {scale}, not of the first folder's {fname} seed {fseed} scale {fscale} ({fnum} shards)"
                    ),
                ));
                continue;
            }
            Some(_) => {}
            None => first = Some((name, seed, scale, n)),
        }
        if present.iter().any(|(pk, _)| *pk == k) {
            foreign.push((dir.clone(), format!("shard {k}/{n} is given twice")));
            continue;
        }
        present.push((k, dir.clone()));
    }
    let Some((name, seed, scale, n)) = first else {
        return Err(EvalError::Usage(format!(
            "merge --missing: none of the {} folder(s) is a finished shard, so the number of shards is unknown; give the sweep folder (with its sweep.toml) instead{}",
            dirs.len(),
            foreign
                .first()
                .map(|(d, why)| format!(" ({}: {why})", d.display()))
                .unwrap_or_default()
        )));
    };
    let statuses = (1..=n)
        .map(|k| {
            let found = present.iter().find(|(pk, _)| *pk == k);
            ShardStatus {
                task: k,
                label: format!("shard {k}/{n}"),
                path: found.map(|(_, p)| p.clone()).unwrap_or_default(),
                state: if found.is_some() {
                    ShardState::Complete
                } else {
                    ShardState::Absent
                },
            }
        })
        .collect();
    Ok(MissingReport {
        what: format!("{name} ({scale} scale, seed {seed})"),
        tasks: n,
        statuses,
        sweep_dir: None,
        foreign,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiments::Scale;

    fn write_run(dir: &Path, shard: &str) {
        std::fs::create_dir_all(dir).unwrap();
        std::fs::write(
            dir.join("run.toml"),
            format!(
                "experiment = \"ch3-filters-boundary\"\nseed = 1\nscale = \"quick\"\nshard = \"{shard}\"\n"
            ),
        )
        .unwrap();
    }

    /// Property: in a sweep folder, finished shards are complete, a shard with only a
    /// staging folder is incomplete, a shard with nothing is absent, and a result of another
    /// seed is incomplete; the resubmission lists exactly those tasks.
    #[test]
    fn a_sweep_folder_names_absent_and_incomplete_shards() {
        let dir = std::env::temp_dir().join(format!("sb-missing-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let plan = SweepPlan::new(
            Workload::Experiment {
                id: "ch3-filters-boundary".into(),
            },
            4,
            1,
            Scale::Quick,
            "/bin/smokebench".into(),
            dir.clone(),
        )
        .unwrap();
        plan.write().unwrap();
        write_run(&shard_dir(&dir, &plan, 1), "1/4");
        std::fs::create_dir_all(dir.join("shards/2/.ch3-filters-boundary.partial-99999999-0")).unwrap();
        write_run(&shard_dir(&dir, &plan, 4), "4/4");
        let r = check(std::slice::from_ref(&dir)).unwrap();
        assert_eq!(r.missing_tasks(), vec![2, 3]);
        assert!(matches!(r.statuses[1].state, ShardState::Incomplete(_)));
        assert_eq!(r.statuses[2].state, ShardState::Absent);
        let text = r.render();
        assert!(text.contains("sbatch --array=2,3"), "{text}");
        assert!(text.contains("shard 2/4 (task 2): incomplete"), "{text}");
        // A result of another seed in shard 3's place is not taken for shard 3.
        let three = shard_dir(&dir, &plan, 3);
        write_run(&three, "3/4");
        let other = std::fs::read_to_string(three.join("run.toml"))
            .unwrap()
            .replace("seed = 1", "seed = 2");
        std::fs::write(three.join("run.toml"), other).unwrap();
        let r = check_sweep(&dir).unwrap();
        assert_eq!(r.missing_tasks(), vec![2, 3]);
        // Merging refuses the partial set and names the shards.
        let e = super::super::merge(&dir, None).unwrap_err().to_string();
        assert!(e.contains("missing or incomplete: 2,3"), "{e}");
        std::fs::remove_dir_all(&dir).ok();
    }

    /// Property: in a replicate sweep every seed is listed once, in seed order, under the
    /// task that runs it (seed i under task i % tasks + 1), and only the tasks of absent
    /// seeds are to be resubmitted.
    #[test]
    fn a_replicate_sweep_lists_its_seeds_under_their_tasks() {
        let dir = std::env::temp_dir().join(format!("sb-missing-seeds-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let plan = SweepPlan::new(
            Workload::Replicates {
                id: "ch3-alignment".into(),
                seeds: 5,
            },
            2,
            1,
            Scale::Quick,
            "/bin/smokebench".into(),
            dir.clone(),
        )
        .unwrap();
        plan.write().unwrap();
        for seed in [1, 2, 4] {
            let d = seed_dir(&dir, &plan, seed);
            std::fs::create_dir_all(&d).unwrap();
            std::fs::write(
                d.join("run.toml"),
                format!("experiment = \"ch3-alignment\"\nseed = {seed}\nscale = \"quick\"\nshard = \"\"\n"),
            )
            .unwrap();
        }
        let r = check_sweep(&dir).unwrap();
        let labels: Vec<(&str, usize)> = r.statuses.iter().map(|s| (s.label.as_str(), s.task)).collect();
        assert_eq!(
            labels,
            vec![
                ("seed 1", 1),
                ("seed 2", 2),
                ("seed 3", 1),
                ("seed 4", 2),
                ("seed 5", 1)
            ]
        );
        assert_eq!(r.missing_tasks(), vec![1]);
        std::fs::remove_dir_all(&dir).ok();
    }

    /// Property: from a list of shard folders, the absent shards are those of 1..=N not
    /// given; folders of another sweep and unfinished folders are named, not counted.
    #[test]
    fn a_list_of_shard_folders_names_the_absent_ones() {
        let dir = std::env::temp_dir().join(format!("sb-missing-list-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        write_run(&dir.join("a"), "1/3");
        write_run(&dir.join("b"), "3/3");
        std::fs::create_dir_all(dir.join("c")).unwrap();
        let r = check(&[dir.join("a"), dir.join("b"), dir.join("c")]).unwrap();
        assert_eq!(r.missing_tasks(), vec![2]);
        assert_eq!(r.foreign.len(), 1);
        assert!(!r.is_complete());
        let e = check(&[dir.join("c")]).unwrap_err().to_string();
        assert!(e.contains("number of shards is unknown"), "{e}");
        std::fs::remove_dir_all(&dir).ok();
    }
}
