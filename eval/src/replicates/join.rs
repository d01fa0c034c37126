//! Joining the seed replicates of an experiment: every metric of the seeds' `summary.csv`
//! with its mean, spread and 95% interval over the seeds, and the experiment's rankings.

use super::interval::replicate_stats;
use super::ranking::{RANKINGS_HEADER, rank, ranking_groups};
use crate::experiments::Scale;
use crate::output::ExperimentOutput;
use crate::summary::format_number;
use crate::{EvalError, Summary};
use std::path::{Path, PathBuf};

/// The name of the joined replicates' result folder of experiment `id`.
pub fn replicates_name(id: &str) -> String {
    format!("{id}-seeds")
}

/// One metric across the seeds.
struct Across {
    metric: String,
    unit: String,
    dissertation: Option<f64>,
    note: String,
    values: Vec<Option<f64>>,
}

/// Joins the result folders `runs` (seed, folder of `run <id> --seed <seed>`), each checked to
/// record experiment `id`, its seed and `scale`, into `out_dir/<id>-seeds/`: `summary.csv` (each
/// metric's mean over the seeds as `ours`, its spread and interval in the note),
/// `replicates.csv` (metric, seeds, mean, sd, min, max, ci95_low, ci95_high, unit),
/// `per_seed.csv` (one column per seed, at full precision) and, for the experiments that rank
/// (see [`ranking_groups`]), `rankings.csv` and the rankings in `notes.md`. `tasks` is how many
/// tasks of an array job ran the seeds (1 when run one after another), for `run.toml`.
pub fn join_seeds(
    id: &str,
    scale: Scale,
    runs: &[(u64, PathBuf)],
    tasks: usize,
    out_dir: &Path,
) -> Result<PathBuf, EvalError> {
    let (Some(first), Some(last)) = (runs.first(), runs.last()) else {
        return Err(EvalError::Usage(format!("replicates of {id}: no seeds to join")));
    };
    let (first, last) = (first.0, last.0);
    let across = read_across(id, scale, runs)?;
    let mut out = ExperimentOutput::begin(out_dir, &replicates_name(id))?;
    write_replicates(&across, runs, (first, last), &mut out)?;
    out.note(&format!(
        "Seed replicates of {id} at {} scale: {} seeds ({first}..={last}). `ours` is the mean over the seeds that give the metric a value; the note gives the sample standard deviation, the range and the 95% confidence interval of the mean (Student's t); `replicates.csv` has them as columns and `per_seed.csv` every seed's value. Wall-clock metrics are averaged like the rest and are still not results.\n",
        scale.name(),
        runs.len(),
    ));
    write_rankings(id, &across, &mut out)?;
    let info = format!(
        "experiment = \"replicates\"\nof = \"{id}\"\nseed = {first}\nseeds = {}\nscale = \"{}\"\nshard = \"\"\nmerged_tasks = {tasks}\nsmokebench = \"{}\"\n",
        runs.len(),
        scale.name(),
        env!("CARGO_PKG_VERSION")
    );
    let p = out.path("run.toml");
    std::fs::write(&p, info).map_err(|e| EvalError::io(&p, e))?;
    out.commit()
}

/// Every metric's value per seed, from each seed's summary (each run checked to be `id` at
/// `scale` with its seed).
fn read_across(id: &str, scale: Scale, runs: &[(u64, PathBuf)]) -> Result<Vec<Across>, EvalError> {
    let mut across: Vec<Across> = Vec::new();
    for (k, (seed, run_dir)) in runs.iter().enumerate() {
        let (exp, s, run_scale) = crate::experiments::run_meta(run_dir)?;
        if exp != id || s != *seed || run_scale != scale {
            return Err(EvalError::data(
                &run_dir.join("run.toml"),
                format!(
                    "records {exp} seed {s} scale {}, not {id} seed {seed} scale {}",
                    run_scale.name(),
                    scale.name()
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
                        values: vec![None; runs.len()],
                    });
                    across.len() - 1
                }
            };
            across[i].values[k] = row.ours;
        }
    }
    Ok(across)
}

/// The summary (means, with the spread in the note), `replicates.csv` and `per_seed.csv`.
fn write_replicates(
    across: &[Across],
    runs: &[(u64, PathBuf)],
    (first, last): (u64, u64),
    out: &mut ExperimentOutput,
) -> Result<(), EvalError> {
    let num = |x: Option<f64>| x.map(format_number).unwrap_or_default();
    let mut table = Vec::new();
    let mut per_seed = Vec::new();
    for a in across {
        let stats = replicate_stats(&a.values);
        let note = match stats {
            Some(s) if s.n > 1 => {
                let (low, high) = s.interval_95();
                format!(
                    "mean of {} seeds ({first}..={last}): sd {}, min {}, max {}, 95% interval of the mean [{}, {}]; {}",
                    s.n,
                    format_number(s.sd),
                    format_number(s.min),
                    format_number(s.max),
                    format_number(low),
                    format_number(high),
                    a.note
                )
            }
            Some(_) => format!("one seed gives a value; {}", a.note),
            None => format!("no seed gives a value; {}", a.note),
        };
        out.summary
            .push(&a.metric, stats.map(|s| s.mean), a.dissertation, &a.unit, &note);
        let interval = stats.filter(|s| s.n > 1).map(|s| s.interval_95());
        table.push(vec![
            a.metric.clone(),
            stats.map_or(0, |s| s.n).to_string(),
            num(stats.map(|s| s.mean)),
            num(stats.map(|s| s.sd)),
            num(stats.map(|s| s.min)),
            num(stats.map(|s| s.max)),
            num(interval.map(|i| i.0)),
            num(interval.map(|i| i.1)),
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
        &[
            "metric",
            "seeds",
            "mean",
            "sd",
            "min",
            "max",
            "ci95_low",
            "ci95_high",
            "unit",
        ],
        &table,
    )?;
    let seed_names: Vec<String> = runs.iter().map(|(s, _)| format!("seed_{s}")).collect();
    let mut header: Vec<&str> = vec!["metric"];
    header.extend(seed_names.iter().map(String::as_str));
    out.write_text_csv("per_seed.csv", &header, &per_seed)?;
    Ok(())
}

/// `rankings.csv` and the rankings' lines of the note, for an experiment with ranking groups.
fn write_rankings(id: &str, across: &[Across], out: &mut ExperimentOutput) -> Result<(), EvalError> {
    let metrics: Vec<&str> = across.iter().map(|a| a.metric.as_str()).collect();
    let groups = ranking_groups(id, &metrics);
    if !groups.is_empty() {
        let values = |m: &str| across.iter().find(|a| a.metric == m).map(|a| a.values.as_slice());
        let rankings: Vec<_> = groups
            .iter()
            .map(|g| rank(g, values))
            .filter(|r| r.items.len() >= 2)
            .collect();
        out.write_text_csv(
            "rankings.csv",
            &RANKINGS_HEADER,
            &rankings.iter().flat_map(|r| r.rows()).collect::<Vec<_>>(),
        )?;
        out.note(
            "\nRankings, best mean first, each item with its mean and 95% interval over the seeds. `>` marks where \
             the seeds separate an item from the next (the 95% interval of their paired per-seed difference excludes \
             zero), `~` where they do not: no order is claimed there. `rankings.csv` has every pair.\n",
        );
        for r in &rankings {
            out.note(&format!(
                "- `{}` ({} is better): {}",
                r.group,
                r.better.name(),
                r.line()
            ));
        }
    }
    Ok(())
}

/// The per-seed values of a joined replicates folder (`per_seed.csv`): the seeds, and every
/// metric's value per seed. `None` when `dir` is not a replicates folder.
pub fn read_per_seed(dir: &Path) -> Result<Option<PerSeed>, EvalError> {
    let path = dir.join("per_seed.csv");
    let run = dir.join("run.toml");
    if !path.is_file() || !run.is_file() {
        return Ok(None);
    }
    let info = crate::run_record::RunRecord::read(dir)?;
    let (Some("replicates"), Some(of)) = (info.str("experiment"), info.str("of")) else {
        return Ok(None);
    };
    let mut reader = csv::Reader::from_path(&path).map_err(|e| EvalError::format(&path, e))?;
    let header = reader.headers().map_err(|e| EvalError::format(&path, e))?.clone();
    let mut seeds = Vec::new();
    for (k, h) in header.iter().enumerate().skip(1) {
        let seed = h
            .strip_prefix("seed_")
            .and_then(|s| s.parse::<u64>().ok())
            .ok_or_else(|| EvalError::data(&path, format!("column {} is '{h}', not seed_<N>", k + 1)))?;
        seeds.push(seed);
    }
    let mut metrics = Vec::new();
    for (line, record) in reader.records().enumerate() {
        let record = record.map_err(|e| EvalError::format(&path, e))?;
        let metric = record.get(0).unwrap_or_default().to_string();
        let mut values = Vec::with_capacity(seeds.len());
        for k in 0..seeds.len() {
            let cell = record.get(k + 1).unwrap_or_default().trim();
            values.push(if cell.is_empty() {
                None
            } else {
                Some(cell.parse::<f64>().map_err(|_| {
                    EvalError::data(&path, format!("line {}: '{cell}' is not a number", line + 2))
                })?)
            });
        }
        metrics.push((metric, values));
    }
    Ok(Some(PerSeed {
        of: of.to_string(),
        seeds,
        metrics,
    }))
}

/// Every metric's value per seed, as a replicates folder holds them.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PerSeed {
    /// The experiment replicated.
    pub of: String,
    /// The seeds, in column order.
    pub seeds: Vec<u64>,
    /// `(metric, value per seed)`.
    pub metrics: Vec<(String, Vec<Option<f64>>)>,
}

impl PerSeed {
    /// The values of `metric` per seed.
    pub fn values(&self, metric: &str) -> Option<&[Option<f64>]> {
        self.metrics
            .iter()
            .find(|(m, _)| m == metric)
            .map(|(_, v)| v.as_slice())
    }
}
