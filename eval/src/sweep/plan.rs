//! What a sweep runs, how its work splits into the tasks of an array job, and the sweep
//! folder's `sweep.toml` that records it.

use super::script::SlurmOptions;
use crate::EvalError;
use crate::experiments::{RunOptions, Scale};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The most tasks of one sweep (Slurm's own default `MaxArraySize` is 1001: a cluster that
/// allows fewer refuses the array at submission, with its own message).
pub const MAX_TASKS: usize = 10_000;

/// The most seeds of one replicate sweep.
pub const MAX_SEEDS: usize = 10_000;

/// The sharded work of a sweep.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Workload {
    /// An experiment whose jobs shard (`run <id> --shard K/N`): the ch3 filter sweeps and
    /// `sensitivity`.
    Experiment {
        /// The experiment id.
        id: String,
    },
    /// A density suite (`suite <source> --shard K/N`), its levels split over the tasks.
    Suite {
        /// A built-in suite name or the suite file's absolute path.
        source: String,
        /// The suite's `name` (its result folder).
        name: String,
    },
    /// Seed replicates of any experiment: `run <id> --seed S` for `seeds` consecutive seeds
    /// from the sweep's seed, the seeds split over the tasks.
    Replicates {
        /// The experiment id.
        id: String,
        /// How many seeds.
        seeds: usize,
    },
}

impl Workload {
    /// The name of the merged result folder.
    pub fn result_name(&self) -> String {
        match self {
            Workload::Experiment { id } => id.clone(),
            Workload::Suite { name, .. } => name.clone(),
            Workload::Replicates { id, .. } => crate::replicates::replicates_name(id),
        }
    }

    /// The name each shard's (or seed's) own result folder has.
    pub fn shard_result_name(&self) -> &str {
        match self {
            Workload::Experiment { id } | Workload::Replicates { id, .. } => id,
            Workload::Suite { name, .. } => name,
        }
    }
}

/// A sweep: its workload, how many tasks, and everything each task's command line needs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepPlan {
    /// What is run.
    pub workload: Workload,
    /// Tasks of the array job (shards).
    pub tasks: usize,
    /// The experiment seed (replicates: the first seed).
    pub seed: u64,
    /// `quick`, `default` or `full`.
    pub scale: String,
    /// The absolute path of the smokebench binary the tasks run.
    pub binary: PathBuf,
    /// The absolute path of the sweep folder.
    pub dir: PathBuf,
    /// The smokebench version that wrote the plan.
    pub smokebench: String,
    /// Scheduler settings of the jobs (the `#SBATCH` lines).
    #[serde(default)]
    pub slurm: SlurmOptions,
    /// Constant overrides (`--constant NAME=VALUE`) every task passes on.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub constants: BTreeMap<String, f64>,
    /// The user's scene and configuration changes every task passes on to `run` (an
    /// experiment's jobs or seeds, not a suite's: a suite names its own scene).
    #[serde(default, skip_serializing_if = "PlanOverrides::is_empty")]
    pub overrides: PlanOverrides,
}

/// `--scenario`, `--config` and `--set` of a sweep, as its tasks give them to `run`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanOverrides {
    /// The scenario file, an absolute path.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scenario: Option<PathBuf>,
    /// The configuration file, an absolute path.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub config: Option<PathBuf>,
    /// `KEY=VALUE` changes, in order.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub set: Vec<String>,
}

impl PlanOverrides {
    /// No change.
    pub fn is_empty(&self) -> bool {
        self.scenario.is_none() && self.config.is_none() && self.set.is_empty()
    }

    /// As `run` takes them.
    pub fn to_config(&self) -> Result<crate::experiments::ConfigOverrides, EvalError> {
        let set = self
            .set
            .iter()
            .map(|kv| {
                kv.split_once('=')
                    .map(|(k, v)| (k.to_string(), v.to_string()))
                    .ok_or_else(|| EvalError::Usage(format!("sweep: set '{kv}' is not KEY=VALUE")))
            })
            .collect::<Result<_, _>>()?;
        Ok(crate::experiments::ConfigOverrides {
            scenario: self.scenario.clone(),
            config: self.config.clone(),
            set,
        })
    }
}

impl SweepPlan {
    /// A checked plan: `tasks` in 1..=[`MAX_TASKS`] and at most the workload's jobs (levels,
    /// seeds), the experiment or suite known and shardable, `binary` and `dir` absolute.
    pub fn new(
        workload: Workload,
        tasks: usize,
        seed: u64,
        scale: Scale,
        binary: PathBuf,
        dir: PathBuf,
    ) -> Result<Self, EvalError> {
        let plan = Self {
            workload,
            tasks,
            seed,
            scale: scale.name().to_string(),
            binary,
            dir,
            smokebench: env!("CARGO_PKG_VERSION").to_string(),
            slurm: SlurmOptions::default(),
            constants: BTreeMap::new(),
            overrides: PlanOverrides::default(),
        };
        plan.check()?;
        Ok(plan)
    }

    /// The plan's scale.
    pub fn scale(&self) -> Result<Scale, EvalError> {
        match self.scale.as_str() {
            "quick" => Ok(Scale::Quick),
            "default" => Ok(Scale::Default),
            "full" => Ok(Scale::Full),
            other => Err(EvalError::Usage(format!(
                "scale '{other}' is not quick, default or full"
            ))),
        }
    }

    /// How many units of work the tasks share: jobs of a sweep, levels of a suite, seeds.
    pub fn units(&self) -> Result<usize, EvalError> {
        let scale = self.scale()?;
        Ok(match &self.workload {
            Workload::Experiment { id } => match id.as_str() {
                "ch3-filters-object" => {
                    crate::experiments::ch3::jobs(crate::experiments::ch3::Sweep::Object, scale)?.len()
                }
                "ch3-filters-boundary" => {
                    crate::experiments::ch3::jobs(crate::experiments::ch3::Sweep::Boundary, scale)?.len()
                }
                "sensitivity" => crate::experiments::sensitivity::jobs(&RunOptions {
                    seed: self.seed,
                    scale,
                    ..Default::default()
                })
                .len(),
                other => {
                    let sharded: Vec<&str> = crate::experiments::all()
                        .iter()
                        .filter(|e| e.shardable())
                        .map(|e| e.id())
                        .collect();
                    return Err(EvalError::Usage(format!(
                        "sweep: {other} has no jobs to shard (sweeps that do: {}; any experiment runs as seed replicates with --seeds N)",
                        sharded.join(", ")
                    )));
                }
            },
            Workload::Suite { source, .. } => crate::suite::Suite::load(source)?.levels.len(),
            Workload::Replicates { seeds, .. } => *seeds,
        })
    }

    /// Checks the plan (see [`SweepPlan::new`]).
    pub fn check(&self) -> Result<(), EvalError> {
        self.slurm.check()?;
        if !self.binary.is_absolute() || !self.dir.is_absolute() {
            return Err(EvalError::Usage(format!(
                "sweep: the binary ({}) and the folder ({}) must be absolute paths",
                self.binary.display(),
                self.dir.display()
            )));
        }
        match &self.workload {
            Workload::Replicates { id, seeds } => {
                if crate::experiments::find(id).is_none() {
                    let known: Vec<&str> = crate::experiments::all().iter().map(|e| e.id()).collect();
                    return Err(EvalError::Usage(format!(
                        "sweep: unknown experiment '{id}' (known: {})",
                        known.join(", ")
                    )));
                }
                if *seeds == 0 || *seeds > MAX_SEEDS {
                    return Err(EvalError::Usage(format!(
                        "sweep: --seeds {seeds} must lie in 1..={MAX_SEEDS}"
                    )));
                }
                if self
                    .seed
                    .checked_add(*seeds as u64)
                    .is_none_or(|end| end > i64::MAX as u64)
                {
                    return Err(EvalError::Usage(format!(
                        "sweep: seeds {} .. {} + {seeds} do not fit in the 63 bits the task scripts count in",
                        self.seed, self.seed
                    )));
                }
            }
            Workload::Suite { .. } if self.scale == "full" => {
                return Err(EvalError::Usage(
                    "sweep: a suite has no --full scale (its levels are its work; --quick shortens the LIDAR clouds)".into(),
                ));
            }
            Workload::Experiment { id } if crate::experiments::find(id).is_none() => {
                let known: Vec<&str> = crate::experiments::all().iter().map(|e| e.id()).collect();
                return Err(EvalError::Usage(format!(
                    "sweep: '{id}' is neither an experiment (known: {}) nor a suite (built-in: {}) nor a suite file",
                    known.join(", "),
                    crate::suite::builtin_suites()
                        .iter()
                        .map(|(n, _)| *n)
                        .collect::<Vec<_>>()
                        .join(", ")
                )));
            }
            _ => {}
        }
        self.check_overrides()?;
        let units = self.units()?;
        if self.tasks == 0 || self.tasks > MAX_TASKS {
            return Err(EvalError::Usage(format!(
                "sweep: --tasks {} must lie in 1..={MAX_TASKS}",
                self.tasks
            )));
        }
        if self.tasks > units {
            return Err(EvalError::Usage(format!(
                "sweep: --tasks {}: {} has {units} {} at {} scale, so at most {units} tasks",
                self.tasks,
                self.workload.result_name(),
                self.unit_name(),
                self.scale
            )));
        }
        Ok(())
    }

    /// The overrides are taken by the workload and leave a valid configuration (checked as
    /// `run` checks them, before any task runs).
    fn check_overrides(&self) -> Result<(), EvalError> {
        if self.overrides.is_empty() {
            return Ok(());
        }
        let id = match &self.workload {
            Workload::Experiment { id } | Workload::Replicates { id, .. } => id,
            Workload::Suite { .. } => {
                return Err(EvalError::Usage(
                    "sweep: --scenario, --config and --set are not taken by a suite (its file names its scene and settings)".into(),
                ));
            }
        };
        let Some(experiment) = crate::experiments::find(id) else {
            return Ok(());
        };
        if experiment.config_name().is_none() {
            return Err(EvalError::Usage(format!(
                "sweep: {id}: --config, --set and --scenario are not taken"
            )));
        }
        let options = RunOptions {
            overrides: self.overrides.to_config()?,
            ..Default::default()
        };
        options.config_text(experiment)?;
        Ok(())
    }

    /// What the units are called: jobs, levels or seeds.
    pub fn unit_name(&self) -> &'static str {
        match self.workload {
            Workload::Experiment { .. } => "jobs",
            Workload::Suite { .. } => "levels",
            Workload::Replicates { .. } => "seeds",
        }
    }

    /// The seeds task `k` (1-based) runs, for replicates: seed `seed + i` for every `i` with
    /// `i % tasks == k - 1` (empty for other workloads).
    pub fn seeds_of_task(&self, k: usize) -> Vec<u64> {
        match self.workload {
            Workload::Replicates { seeds, .. } => (0..seeds)
                .filter(|i| i % self.tasks == k.wrapping_sub(1))
                .map(|i| self.seed + i as u64)
                .collect(),
            _ => Vec::new(),
        }
    }

    /// Every seed of a replicate sweep (the experiment seed alone otherwise).
    pub fn all_seeds(&self) -> Vec<u64> {
        match self.workload {
            Workload::Replicates { seeds, .. } => (0..seeds as u64).map(|i| self.seed + i).collect(),
            _ => vec![self.seed],
        }
    }

    /// Writes `dir/sweep.toml`.
    pub fn write(&self) -> Result<PathBuf, EvalError> {
        let path = self.dir.join("sweep.toml");
        let text = toml::to_string(self).map_err(|e| EvalError::format(&path, e))?;
        let text = format!(
            "# A smokebench sweep (`smokebench sweep`): what array.sh runs; read by\n# `smokebench merge` and `smokebench merge --missing`.\n{text}"
        );
        crate::output::atomic_write(&path, |p| {
            std::fs::write(p, &text).map_err(|e| EvalError::io(p, e))
        })?;
        Ok(path)
    }

    /// Reads and checks `dir/sweep.toml`.
    pub fn read(dir: &Path) -> Result<Self, EvalError> {
        let path = dir.join("sweep.toml");
        let text = std::fs::read_to_string(&path).map_err(|e| EvalError::io(&path, e))?;
        if text.len() > 1 << 20 {
            return Err(EvalError::data(&path, "larger than 1 MiB: not a sweep.toml"));
        }
        scenarios::toml_text::check_finite(&text, &path.display().to_string())?;
        let plan: Self = toml::from_str(&text).map_err(|e| {
            let line = e
                .span()
                .map(|s| text[..s.start.min(text.len())].lines().count().max(1));
            let at = line.map(|l| format!(":{l}")).unwrap_or_default();
            EvalError::Usage(format!("{}{at}: {}", path.display(), e.message()))
        })?;
        plan.check().map_err(|e| EvalError::format(&path, e))?;
        Ok(plan)
    }
}

/// The result folder of shard `k` of a sharded sweep: `dir/shards/<k>/<name>/`.
pub fn shard_dir(dir: &Path, plan: &SweepPlan, k: usize) -> PathBuf {
    dir.join("shards")
        .join(k.to_string())
        .join(plan.workload.shard_result_name())
}

/// The result folder of seed `seed` of a replicate sweep: `dir/seeds/<seed>/<id>/`.
pub fn seed_dir(dir: &Path, plan: &SweepPlan, seed: u64) -> PathBuf {
    dir.join("seeds")
        .join(seed.to_string())
        .join(plan.workload.shard_result_name())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plan(workload: Workload, tasks: usize, scale: Scale) -> Result<SweepPlan, EvalError> {
        SweepPlan::new(
            workload,
            tasks,
            1,
            scale,
            "/bin/smokebench".into(),
            "/tmp/sweep".into(),
        )
    }

    /// Property: the seeds of a replicate sweep are split over the tasks without overlap or
    /// gap, round robin.
    #[test]
    fn replicate_seeds_partition() {
        let p = plan(
            Workload::Replicates {
                id: "ch2-small-scale".into(),
                seeds: 7,
            },
            3,
            Scale::Quick,
        )
        .unwrap();
        assert_eq!(p.seeds_of_task(1), vec![1, 4, 7]);
        assert_eq!(p.seeds_of_task(2), vec![2, 5]);
        assert_eq!(p.seeds_of_task(3), vec![3, 6]);
        let mut all: Vec<u64> = (1..=3).flat_map(|k| p.seeds_of_task(k)).collect();
        all.sort();
        assert_eq!(all, p.all_seeds());
    }

    /// Property: a plan round-trips through sweep.toml, and a bad one is refused on reading
    /// with the file's name.
    #[test]
    fn sweep_toml_round_trip_and_refusals() {
        let dir = std::env::temp_dir().join(format!("sb-plan-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut p = SweepPlan::new(
            Workload::Experiment {
                id: "ch3-filters-boundary".into(),
            },
            4,
            7,
            Scale::Quick,
            "/bin/smokebench".into(),
            dir.clone(),
        )
        .unwrap();
        p.constants.insert("smoke.angstrom_exponent".into(), 1.1);
        p.write().unwrap();
        assert_eq!(SweepPlan::read(&dir).unwrap(), p);
        let path = dir.join("sweep.toml");
        let text = std::fs::read_to_string(&path).unwrap();
        std::fs::write(&path, text.replace("tasks = 4", "tasks = 400")).unwrap();
        let e = SweepPlan::read(&dir).unwrap_err().to_string();
        assert!(e.contains("sweep.toml") && e.contains("at most 14 tasks"), "{e}");
        std::fs::write(&path, text.replace("tasks = 4", "taskz = 4")).unwrap();
        let e = SweepPlan::read(&dir).unwrap_err().to_string();
        assert!(e.contains("sweep.toml:") && e.contains("taskz"), "{e}");
        std::fs::remove_dir_all(&dir).ok();
    }

    /// Property: workloads without jobs, unknown experiments, more tasks than jobs, zero
    /// tasks and suites at full scale are refused with the reason.
    #[test]
    fn bad_plans_are_refused() {
        let exp = |id: &str| Workload::Experiment { id: id.into() };
        let e = plan(exp("ch4-hallway"), 2, Scale::Quick).unwrap_err().to_string();
        assert!(e.contains("no jobs to shard") && e.contains("--seeds"), "{e}");
        let e = plan(exp("nope"), 2, Scale::Quick).unwrap_err().to_string();
        assert!(e.contains("neither an experiment"), "{e}");
        let e = plan(exp("ch3-filters-boundary"), 0, Scale::Quick)
            .unwrap_err()
            .to_string();
        assert!(e.contains("--tasks 0"), "{e}");
        let e = plan(exp("ch3-filters-boundary"), 15, Scale::Quick)
            .unwrap_err()
            .to_string();
        assert!(e.contains("14 jobs"), "{e}");
        let suite = Workload::Suite {
            source: "hallway-density".into(),
            name: "hallway-density".into(),
        };
        let e = plan(suite, 1, Scale::Full).unwrap_err().to_string();
        assert!(e.contains("no --full"), "{e}");
        let reps = Workload::Replicates {
            id: "ch2-small-scale".into(),
            seeds: 0,
        };
        let e = plan(reps, 1, Scale::Quick).unwrap_err().to_string();
        assert!(e.contains("--seeds 0"), "{e}");
    }

    /// Property: a sweep's scene and configuration changes are checked as `run` checks them
    /// (an unknown key, a suite, an experiment without a configuration are refused) and a
    /// valid one reaches every task's command line.
    #[test]
    fn overrides_are_checked_and_passed_on() {
        let with = |workload: Workload, set: &[&str]| {
            let mut p = plan(exp_of("ch3-filters-boundary"), 2, Scale::Quick).unwrap();
            p.workload = workload;
            p.overrides.set = set.iter().map(|s| s.to_string()).collect();
            p.check().map(|_| p)
        };
        let e = with(exp_of("ch3-filters-boundary"), &["sweep_scene.stereoo=a"])
            .unwrap_err()
            .to_string();
        assert!(e.contains("sweep_scene.stereoo"), "{e}");
        let suite = Workload::Suite {
            source: "hallway-density".into(),
            name: "hallway-density".into(),
        };
        let e = with(suite, &["a.b=1"]).unwrap_err().to_string();
        assert!(e.contains("not taken by a suite"), "{e}");
        let e = with(exp_of("sensitivity"), &["a.b=1"]).unwrap_err().to_string();
        assert!(e.contains("not taken"), "{e}");
        let p = with(
            exp_of("ch3-filters-object"),
            &["sweep_scene.targets=[\"bucket\"]"],
        )
        .unwrap();
        let script = super::super::script::array_script(&p);
        assert!(
            script.contains("--set 'sweep_scene.targets=[\"bucket\"]'"),
            "{script}"
        );
    }

    fn exp_of(id: &str) -> Workload {
        Workload::Experiment { id: id.into() }
    }
}
