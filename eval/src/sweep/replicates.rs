//! Joining the seed replicates of an experiment: every metric of the seeds' `summary.csv`
//! with its mean, sample standard deviation and range over the seeds.

use super::plan::{SweepPlan, seed_dir};
use crate::output::ExperimentOutput;
use crate::summary::format_number;
use crate::{EvalError, Summary};
use std::path::{Path, PathBuf};

/// Statistics of one metric over the seeds that give it a value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReplicateStats {
    /// Seeds with a value.
    pub n: usize,
    /// Their mean.
    pub mean: f64,
    /// Their sample standard deviation (n - 1 in the denominator; 0 for one seed).
    pub sd: f64,
    /// The smallest value.
    pub min: f64,
    /// The largest value.
    pub max: f64,
}

/// The statistics of the values present (`None` when none is).
///
/// ```
/// let s = eval::sweep::replicate_stats(&[Some(1.0), None, Some(3.0)]).unwrap();
/// assert_eq!((s.n, s.mean, s.min, s.max), (2, 2.0, 1.0, 3.0));
/// assert!((s.sd - 2f64.sqrt()).abs() < 1e-12);
/// ```
pub fn replicate_stats(values: &[Option<f64>]) -> Option<ReplicateStats> {
    let v: Vec<f64> = values
        .iter()
        .flatten()
        .copied()
        .filter(|x| x.is_finite())
        .collect();
    if v.is_empty() {
        return None;
    }
    let n = v.len();
    let mean = v.iter().sum::<f64>() / n as f64;
    let sd = if n > 1 {
        (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt()
    } else {
        0.0
    };
    Some(ReplicateStats {
        n,
        mean,
        sd,
        min: v.iter().copied().fold(f64::INFINITY, f64::min),
        max: v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    })
}

/// One metric across the seeds.
struct Across {
    metric: String,
    unit: String,
    dissertation: Option<f64>,
    note: String,
    values: Vec<Option<f64>>,
}

/// Joins the seeds of the replicate sweep in `dir` into `out_dir/<id>-seeds/`: `summary.csv`
/// (each metric's mean over the seeds as `ours`, with its spread in the note), and
/// `replicates.csv` (metric, seeds, mean, sd, min, max, unit) and `per_seed.csv` (one column
/// per seed). Every seed must have its finished result, of the plan's scale.
pub fn merge_replicates(dir: &Path, plan: &SweepPlan, out_dir: &Path) -> Result<PathBuf, EvalError> {
    let seeds = plan.all_seeds();
    let id = plan.workload.shard_result_name().to_string();
    let mut across: Vec<Across> = Vec::new();
    for (k, seed) in seeds.iter().enumerate() {
        let run_dir = seed_dir(dir, plan, *seed);
        let (exp, s, scale) = crate::experiments::run_meta(&run_dir)?;
        if exp != id || s != *seed || scale.name() != plan.scale {
            return Err(EvalError::data(
                &run_dir.join("run.toml"),
                format!(
                    "records {exp} seed {s} scale {}, not {id} seed {seed} scale {}",
                    scale.name(),
                    plan.scale
                ),
            ));
        }
        let summary = Summary::read(&run_dir.join("summary.csv"))?;
        for row in summary.rows {
            let i = match across.iter().position(|a| a.metric == row.metric) {
                Some(i) => i,
                None => {
                    across.push(Across {
                        metric: row.metric.clone(),
                        unit: row.unit.clone(),
                        dissertation: row.seed,
                        note: row.note.clone(),
                        values: vec![None; seeds.len()],
                    });
                    across.len() - 1
                }
            };
            across[i].values[k] = row.ours;
        }
    }
    let name = plan.workload.result_name();
    let mut out = ExperimentOutput::begin(out_dir, &name)?;
    let (first, last) = (seeds[0], seeds[seeds.len() - 1]);
    let mut table = Vec::new();
    let mut per_seed = Vec::new();
    for a in &across {
        let stats = replicate_stats(&a.values);
        let note = match stats {
            Some(s) => format!(
                "mean of {} seeds ({first}..={last}): sd {}, min {}, max {}; {}",
                s.n,
                format_number(s.sd),
                format_number(s.min),
                format_number(s.max),
                a.note
            ),
            None => format!("no seed gives a value; {}", a.note),
        };
        out.summary
            .push(&a.metric, stats.map(|s| s.mean), a.dissertation, &a.unit, &note);
        let num = |x: Option<f64>| x.map(format_number).unwrap_or_default();
        table.push(vec![
            a.metric.clone(),
            stats.map_or(0, |s| s.n).to_string(),
            num(stats.map(|s| s.mean)),
            num(stats.map(|s| s.sd)),
            num(stats.map(|s| s.min)),
            num(stats.map(|s| s.max)),
            a.unit.clone(),
        ]);
        let mut row = vec![a.metric.clone()];
        row.extend(
            a.values
                .iter()
                .map(|v| v.map(|x| format!("{x}")).unwrap_or_default()),
        );
        per_seed.push(row);
    }
    out.write_text_csv(
        "replicates.csv",
        &["metric", "seeds", "mean", "sd", "min", "max", "unit"],
        &table,
    )?;
    let seed_names: Vec<String> = seeds.iter().map(|s| format!("seed_{s}")).collect();
    let mut header: Vec<&str> = vec!["metric"];
    header.extend(seed_names.iter().map(String::as_str));
    out.write_text_csv("per_seed.csv", &header, &per_seed)?;
    out.note(&format!(
        "Seed replicates of {id} at {} scale: {} seeds ({first}..={last}) in {} tasks. `ours` is the mean over the seeds that give the metric a value; the note gives the sample standard deviation and the range; `replicates.csv` has them as columns and `per_seed.csv` every seed's value. Wall-clock metrics are averaged like the rest and are still not results.\n",
        plan.scale,
        seeds.len(),
        plan.tasks
    ));
    let info = format!(
        "experiment = \"replicates\"\nof = \"{id}\"\nseed = {first}\nseeds = {}\nscale = \"{}\"\nshard = \"\"\nmerged_tasks = {}\nsmokebench = \"{}\"\n",
        seeds.len(),
        plan.scale,
        plan.tasks,
        env!("CARGO_PKG_VERSION")
    );
    let p = out.path("run.toml");
    std::fs::write(&p, info).map_err(|e| EvalError::io(&p, e))?;
    out.commit()
}
