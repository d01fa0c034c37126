//! The registry of experiments and how one is run into a results folder.

mod appa_optics;
mod appa_smoke;
pub mod ch2;
pub mod ch3;
pub mod ch4;
pub mod moving_robot;
pub mod sensitivity;

pub use appa_smoke::AppASmokeExperiment;
pub use ch2::{Ch2LargeScaleExperiment, Ch2SmallScaleExperiment};
pub use ch3::{
    Ch3AlignmentExperiment, Ch3FeatureExperiment, Ch3FiltersBoundaryExperiment, Ch3FiltersObjectExperiment,
};
pub use ch4::{Ch4HallwayExperiment, Ch4SaffirExperiment, FusionVariantsExperiment};
pub use moving_robot::MovingRobotExperiment;
pub use sensitivity::SensitivityExperiment;

use crate::EvalError;
use crate::output::ExperimentOutput;
use scenarios::config_edit::{Edit, edited_config};
use std::path::{Path, PathBuf};

/// How much work a run does.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scale {
    /// Fast enough for CI.
    Quick,
    /// The reproduction in `results/`.
    Default,
    /// Everything the seed did (large sweeps).
    Full,
}

impl Scale {
    /// `quick`, `default` or `full`.
    pub fn name(self) -> &'static str {
        match self {
            Scale::Quick => "quick",
            Scale::Default => "default",
            Scale::Full => "full",
        }
    }
}

/// A user's changes to an experiment's configuration and scene (`run --scenario FILE
/// --config FILE --set KEY=VALUE`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ConfigOverrides {
    /// A scenario file replacing the experiment's scene (its own smoke, its own sensors).
    pub scenario: Option<PathBuf>,
    /// A configuration file replacing `scenarios/data/experiments/<chapter>.toml`.
    pub config: Option<PathBuf>,
    /// `KEY=VALUE` changes to the configuration, in order.
    pub set: Vec<(String, String)>,
}

impl ConfigOverrides {
    /// The `[overrides]` table of a result's `run.toml` (empty without changes): what
    /// [`ConfigOverrides::from_record`] reads back.
    pub fn run_toml_section(&self) -> String {
        if self.is_empty() {
            return String::new();
        }
        let mut info = String::from("\n[overrides]\n");
        if let Some(p) = &self.scenario {
            info.push_str(&format!("scenario = {:?}\n", p.display().to_string()));
        }
        if let Some(p) = &self.config {
            info.push_str(&format!("config = {:?}\n", p.display().to_string()));
        }
        if !self.set.is_empty() {
            let sets: Vec<String> = self
                .set
                .iter()
                .map(|(k, v)| format!("{:?}", format!("{k}={v}")))
                .collect();
            info.push_str(&format!("set = [{}]\n", sets.join(", ")));
        }
        info
    }

    /// The changes a result was run with, from its `run.toml`'s `[overrides]` (none when
    /// absent); a malformed table is an error naming the file.
    pub fn from_record(record: &crate::run_record::RunRecord) -> Result<Self, EvalError> {
        let Some(table) = record.table().get("overrides") else {
            return Ok(Self::default());
        };
        let bad = |what: &str| EvalError::data(record.path(), format!("[overrides]: bad {what}"));
        let Some(table) = table.as_table() else {
            return Err(bad("table"));
        };
        let path = |key: &str| -> Result<Option<PathBuf>, EvalError> {
            match table.get(key) {
                None => Ok(None),
                Some(toml::Value::String(p)) => Ok(Some(PathBuf::from(p))),
                Some(_) => Err(bad(key)),
            }
        };
        let mut set = Vec::new();
        if let Some(v) = table.get("set") {
            let Some(items) = v.as_array() else {
                return Err(bad("set"));
            };
            for item in items {
                let Some((k, v)) = item.as_str().and_then(|t| t.split_once('=')) else {
                    return Err(bad("set"));
                };
                set.push((k.to_string(), v.to_string()));
            }
        }
        Ok(Self {
            scenario: path("scenario")?,
            config: path("config")?,
            set,
        })
    }

    /// No change.
    pub fn is_empty(&self) -> bool {
        self.scenario.is_none() && self.config.is_none() && self.set.is_empty()
    }
}

/// Where an experiment's scene is named in its configuration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SceneKeys {
    /// The key holding the scenario (set to the user's file).
    pub scenario: &'static str,
    /// Tables emptied when the user brings a scene (the configuration's changes to the
    /// built-in scene's smoke).
    pub clear: &'static [&'static str],
}

/// Options common to every experiment.
#[derive(Clone, Debug, PartialEq)]
pub struct RunOptions {
    /// Experiment seed: every random draw is seeded from (seed, frame, sensor).
    pub seed: u64,
    /// Scale of the run.
    pub scale: Scale,
    /// Run only slice `k` of `n` of a sweep's jobs (1-based), for job arrays.
    pub shard: Option<(usize, usize)>,
    /// The user's changes to the configuration and scene.
    pub overrides: ConfigOverrides,
    /// Write the run's frames as an MCAP recording (`<id>/recording.mcap`) with this
    /// compression (experiments that have frames: [`Experiment::records`]).
    pub record: Option<crate::recording::Compression>,
}

impl Default for RunOptions {
    fn default() -> Self {
        Self {
            seed: 1,
            scale: Scale::Default,
            shard: None,
            overrides: ConfigOverrides::default(),
            record: None,
        }
    }
}

impl RunOptions {
    /// The text and file name of `experiment`'s configuration with the user's changes.
    pub fn config_text(&self, experiment: &dyn Experiment) -> Result<(String, String), EvalError> {
        let Some(name) = experiment.config_name() else {
            return Err(EvalError::Usage(format!(
                "{} has no configuration file",
                experiment.id()
            )));
        };
        let o = &self.overrides;
        let mut edits = Vec::new();
        if let Some(path) = &o.scenario {
            let Some(keys) = experiment.scene_keys() else {
                return Err(EvalError::Usage(format!(
                    "{}: --scenario is not taken (experiments that take a scene: {})",
                    experiment.id(),
                    with_scene().join(", ")
                )));
            };
            let absolute = std::fs::canonicalize(path).map_err(|e| EvalError::io(path, e))?;
            edits.push(Edit::SetPath(
                keys.scenario.into(),
                absolute.display().to_string(),
            ));
            edits.extend(keys.clear.iter().map(|k| Edit::Clear(k.to_string())));
        }
        edits.extend(o.set.iter().map(|(k, v)| Edit::Set(k.clone(), v.clone())));
        Ok(edited_config(name, o.config.as_deref(), &edits)?)
    }
}

/// The experiments that take `--scenario`.
pub fn with_scene() -> Vec<&'static str> {
    all()
        .into_iter()
        .filter(|e| e.scene_keys().is_some())
        .map(|e| e.id())
        .collect()
}

/// An experiment of the seed, reproduced.
pub trait Experiment: Sync {
    /// Its id on the command line, e.g. `appA-smoke`.
    fn id(&self) -> &'static str;
    /// A one-line description.
    fn description(&self) -> &'static str;
    /// Runs it, writing every result through `out`.
    fn run(&self, options: &RunOptions, out: &mut ExperimentOutput) -> Result<(), EvalError>;
    /// Whether it is a sweep of jobs that `--shard K/N` can split (default: no).
    fn shardable(&self) -> bool {
        false
    }
    /// Its configuration file, `scenarios/data/experiments/<name>.toml` (none: it has none,
    /// and refuses `--config` and `--set`).
    fn config_name(&self) -> Option<&'static str> {
        None
    }
    /// Where its scene is named in the configuration (none: it refuses `--scenario`).
    fn scene_keys(&self) -> Option<SceneKeys> {
        None
    }
    /// Whether it has frames to record with `--mcap` (default: no, and `--mcap` is refused).
    fn records(&self) -> bool {
        false
    }
}

/// The run's recording (`<id>/recording.mcap` in its staged output), when `--mcap` asked for
/// one: the scenario's sensors mounted in the world or, with `base_from_world`, on a base.
pub fn start_recording(
    options: &RunOptions,
    out: &ExperimentOutput,
    scenario: &scenarios::Scenario,
    base_from_world: Option<nalgebra::Isometry3<f64>>,
    t_s: f64,
) -> Result<Option<crate::recording::RigRecorder>, EvalError> {
    let Some(compression) = options.record else {
        return Ok(None);
    };
    let recorder = crate::recording::Recorder::create(&crate::recording::RecordingOptions {
        path: out.path("recording.mcap"),
        compression,
    })?;
    let sensors = crate::sensors_file::SensorsFile::of(scenario, t_s);
    Ok(Some(crate::recording::RigRecorder::new(
        recorder,
        sensors,
        base_from_world,
        t_s,
    )?))
}

/// Finishes a run's recording, saying what it holds.
pub fn finish_recording(recorder: Option<crate::recording::RigRecorder>, id: &str) -> Result<(), EvalError> {
    if let Some(rec) = recorder {
        let summary = rec.finish()?;
        let messages: u64 = summary.messages.values().sum();
        eprintln!(
            "{id}: recording.mcap: {messages} messages on {} topics, {:.1} MB",
            summary.messages.len(),
            summary.bytes as f64 / 1e6
        );
    }
    Ok(())
}

static APPA_SMOKE: AppASmokeExperiment = AppASmokeExperiment;
static SENSITIVITY: SensitivityExperiment = SensitivityExperiment;
static CH2_SMALL: Ch2SmallScaleExperiment = Ch2SmallScaleExperiment;
static CH2_LARGE: Ch2LargeScaleExperiment = Ch2LargeScaleExperiment;
static CH3_ALIGNMENT: Ch3AlignmentExperiment = Ch3AlignmentExperiment;
static CH3_FEATURE: Ch3FeatureExperiment = Ch3FeatureExperiment;
static CH3_OBJECT: Ch3FiltersObjectExperiment = Ch3FiltersObjectExperiment;
static CH3_BOUNDARY: Ch3FiltersBoundaryExperiment = Ch3FiltersBoundaryExperiment;
static CH4_HALLWAY: Ch4HallwayExperiment = Ch4HallwayExperiment;
static CH4_SAFFIR: Ch4SaffirExperiment = Ch4SaffirExperiment;
static FUSION_VARIANTS: FusionVariantsExperiment = FusionVariantsExperiment;
static MOVING_ROBOT: MovingRobotExperiment = MovingRobotExperiment;

/// Every experiment, in report order.
pub fn all() -> Vec<&'static dyn Experiment> {
    vec![
        &APPA_SMOKE,
        &CH2_SMALL,
        &CH2_LARGE,
        &CH3_ALIGNMENT,
        &CH3_OBJECT,
        &CH3_BOUNDARY,
        &CH3_FEATURE,
        &CH4_HALLWAY,
        &CH4_SAFFIR,
        &FUSION_VARIANTS,
        &MOVING_ROBOT,
        &SENSITIVITY,
    ]
}

/// The experiment, seed and scale a result folder's `run.toml` records.
pub fn run_meta(dir: &Path) -> Result<(String, u64, Scale), EvalError> {
    let run = crate::run_record::RunRecord::read(dir)?;
    Ok((run.experiment()?.to_string(), run.seed()?, run.scale()?))
}

/// The experiment with this id.
pub fn find(id: &str) -> Option<&'static dyn Experiment> {
    all().into_iter().find(|e| e.id() == id)
}

/// Runs `experiment` into `out_dir/<id>/`, atomically: on failure nothing is left behind and an
/// older result stays in place.
pub fn run_into(
    experiment: &dyn Experiment,
    out_dir: &Path,
    options: &RunOptions,
) -> Result<PathBuf, EvalError> {
    if let Some((k, n)) = options.shard
        && !experiment.shardable()
    {
        let sweeps: Vec<&str> = all().iter().filter(|e| e.shardable()).map(|e| e.id()).collect();
        return Err(EvalError::Usage(format!(
            "--shard {k}/{n}: {} has no jobs to shard (sweeps that do: {})",
            experiment.id(),
            sweeps.join(", ")
        )));
    }
    if options.record.is_some() && !experiment.records() {
        let recording: Vec<&str> = all().iter().filter(|e| e.records()).map(|e| e.id()).collect();
        return Err(EvalError::Usage(format!(
            "--mcap: {} has no frames to record (experiments that do: {})",
            experiment.id(),
            recording.join(", ")
        )));
    }
    let o = &options.overrides;
    if !o.is_empty() {
        if experiment.config_name().is_none() {
            let configurable: Vec<&str> = all()
                .iter()
                .filter(|e| e.config_name().is_some())
                .map(|e| e.id())
                .collect();
            return Err(EvalError::Usage(format!(
                "{}: --config, --set and --scenario are not taken (experiments that take them: {})",
                experiment.id(),
                configurable.join(", ")
            )));
        }
        // Checked before any work: a bad key or file fails fast.
        options.config_text(experiment)?;
    }
    let mut out = ExperimentOutput::begin(out_dir, experiment.id())?;
    experiment.run(options, &mut out)?;
    let info = format!(
        "experiment = \"{}\"\nseed = {}\nscale = \"{}\"\nshard = \"{}\"\nsmokebench = \"{}\"\n",
        experiment.id(),
        options.seed,
        options.scale.name(),
        options.shard.map(|(k, n)| format!("{k}/{n}")).unwrap_or_default(),
        env!("CARGO_PKG_VERSION"),
    );
    let overrides = scenarios::constants::current_overrides();
    let info = if overrides.is_empty() {
        info
    } else {
        let mut info = info;
        info.push_str("\n[constants]\n");
        for (name, v) in overrides {
            info.push_str(&format!("\"{name}\" = {v:?}\n"));
        }
        info
    };
    let info = info + &o.run_toml_section();
    let p = out.path("run.toml");
    std::fs::write(&p, info).map_err(|e| EvalError::io(&p, e))?;
    out.commit()
}
