//! `sensitivity`: each uncertain constant of `scenarios/data/constants.toml` at the low and the
//! high end of its range, one at a time, with the scorecard's claims re-scored on every run;
//! the share of runs in which a claim keeps its verdict is its `robust_fraction`.
//!
//! Every job is one setting of the constants (job 0: the table as it is). A job re-runs, at
//! quick scale (default scale when the sweep runs at `--full`), the experiments the claims read
//! that the constant can change, scores the claims on them, and keeps one row per claim. Jobs shard with `--shard K/N` and join with
//! `smokebench merge` like the chapter 3 sweeps.

use super::{Experiment, RunOptions, Scale};
use crate::EvalError;
use crate::figures::{BarPanel, bar_chart};
use crate::output::ExperimentOutput;
use crate::scorecard::{Evidence, Scorecard, Verdict};
use scenarios::constants::{self, Kind};
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// The `sensitivity` experiment.
pub struct SensitivityExperiment;

/// One setting of the constants: the baseline, one constant at one end of its range, or (at
/// `--full`) a Latin-hypercube sample of all of them.
#[derive(Clone, Debug, PartialEq)]
pub struct Job {
    /// Constant varied (empty for the baseline, `all` for a Latin-hypercube sample).
    pub constant: String,
    /// `baseline`, `low`, `high`, or `lhs<k>` for sample `k`.
    pub end: String,
    /// The varied constant's value (NaN for the baseline and the samples).
    pub value: f64,
    /// Every override of the job.
    pub settings: Vec<(String, f64)>,
}

/// Samples of the Latin hypercube at `--full`.
pub const LHS_SAMPLES: usize = 20;

/// One claim scored in one job.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// Job number.
    pub job: usize,
    /// Claim id.
    pub claim: String,
    /// Its verdict in this job.
    pub verdict: String,
    /// Checks that hold.
    pub holding: usize,
    /// Checks of the claim.
    pub checks: usize,
    /// Our values as the checks read them.
    pub ours: String,
}

/// The experiments whose metrics the claims read.
const CLAIM_EXPERIMENTS: [&str; 9] = [
    "appA-smoke",
    "ch2-small-scale",
    "ch2-large-scale",
    "ch3-alignment",
    "ch3-filters-object",
    "ch3-filters-boundary",
    "ch3-feature",
    "ch4-hallway",
    "ch4-saffir",
];

/// The experiments at `--quick` (the fast ones, so CI exercises the sweep in minutes).
const QUICK_EXPERIMENTS: [&str; 4] = ["appA-smoke", "ch2-large-scale", "ch3-alignment", "ch3-feature"];

/// The claim-bearing experiments a constant can change (by the scenes and sensors it enters).
fn affected(constant: &str) -> Vec<&'static str> {
    let all_but = |skip: &[&str]| {
        CLAIM_EXPERIMENTS
            .iter()
            .copied()
            .filter(|e| !skip.contains(e))
            .collect()
    };
    match constant.split('.').next().unwrap_or("") {
        "lidar" => vec!["ch2-small-scale", "ch2-large-scale", "ch4-hallway", "ch4-saffir"],
        // The radars and the visual and night-vision cameras are chapter 2's sensors.
        "radar" | "visual" => vec!["ch2-small-scale", "ch2-large-scale"],
        // Flames burn in the chapter 3 fire scene and the SAFFiR compartment.
        "flame" => vec!["ch3-alignment", "ch4-saffir"],
        // Appendix A's instruments are a laser, filters and a particle analyser.
        "lwir" => all_but(&["appA-smoke"]),
        // The small-scale apparatus's surfaces do not heat (no thermal properties).
        "thermal" => all_but(&["appA-smoke", "ch2-small-scale"]),
        // Smoke and soot enter every scene with smoke.
        _ => CLAIM_EXPERIMENTS.to_vec(),
    }
}

/// The jobs: the baseline, then every constant that is not a calibration at its low and high
/// end; at `--full` also [`LHS_SAMPLES`] Latin-hypercube samples of all those constants together
/// (each constant's range cut into as many equal strata, each stratum's midpoint used once, the
/// strata paired at random from the experiment seed).
pub fn jobs(options: &RunOptions) -> Vec<Job> {
    let mut jobs = vec![Job {
        constant: String::new(),
        end: "baseline".into(),
        value: f64::NAN,
        settings: Vec::new(),
    }];
    let uncertain: Vec<(&String, &constants::Constant)> = constants::table()
        .iter()
        .filter(|(_, c)| c.kind != Kind::Calibration)
        .collect();
    for (name, c) in &uncertain {
        for (end, value) in [("low", c.low), ("high", c.high)] {
            jobs.push(Job {
                constant: (*name).clone(),
                end: end.into(),
                value,
                settings: vec![((*name).clone(), value)],
            });
        }
    }
    if options.scale == Scale::Full {
        let strata: Vec<Vec<usize>> = uncertain
            .iter()
            .map(|(name, _)| {
                use rand::RngExt;
                let mut rng = sim::rng::stream(options.seed, 0, &format!("sensitivity lhs {name}"));
                let mut order: Vec<usize> = (0..LHS_SAMPLES).collect();
                for i in (1..order.len()).rev() {
                    order.swap(i, rng.random_range(0..=i));
                }
                order
            })
            .collect();
        for k in 0..LHS_SAMPLES {
            jobs.push(Job {
                constant: "all".into(),
                end: format!("lhs{k}"),
                value: f64::NAN,
                settings: uncertain
                    .iter()
                    .zip(&strata)
                    .map(|((name, c), order)| {
                        let u = (order[k] as f64 + 0.5) / LHS_SAMPLES as f64;
                        ((*name).clone(), c.low + u * (c.high - c.low))
                    })
                    .collect(),
            });
        }
    }
    jobs
}

/// The experiments each claim reads (from the metric keys its checks ask for).
fn claim_experiments() -> Vec<(&'static str, std::collections::BTreeSet<String>)> {
    let empty = Evidence::default();
    crate::scorecard::all_claims()
        .into_iter()
        .map(|claim| {
            empty.take_read();
            let _ = (claim.checks)(&empty);
            let exps = empty
                .take_read()
                .iter()
                .filter_map(|k| k.split_once('/').map(|(e, _)| e.to_string()))
                .collect();
            (claim.id, exps)
        })
        .collect()
}

/// Resets the constants' overrides when dropped (so a failed job leaves none behind).
struct OverrideGuard;

impl Drop for OverrideGuard {
    fn drop(&mut self) {
        let _ = constants::set_overrides(&BTreeMap::new());
    }
}

/// The scale of a job's experiment runs: quick, or default when the sweep runs at `--full`
/// (the robustness of the default-scale scorecard itself, a cluster's work).
pub fn job_scale(sweep: Scale) -> Scale {
    if sweep == Scale::Full {
        Scale::Default
    } else {
        Scale::Quick
    }
}

/// Runs one job: its experiments at [`job_scale`] into `scratch`, scored, then removed.
fn run_job(k: usize, job: &Job, options: &RunOptions, scratch: &Path) -> Result<Vec<Row>, EvalError> {
    let overrides: BTreeMap<String, f64> = job.settings.iter().cloned().collect();
    let _guard = OverrideGuard;
    constants::set_overrides(&overrides).map_err(EvalError::from)?;
    let pool: &[&str] = if options.scale == Scale::Quick {
        &QUICK_EXPERIMENTS
    } else {
        &CLAIM_EXPERIMENTS
    };
    // The claims the constant can change: those reading an experiment it enters. They are
    // scored on every experiment they read (so a claim reading an affected and an unaffected
    // experiment sees both); the other claims keep the baseline's verdict by definition.
    let reads = claim_experiments();
    let touched: Vec<&str> = reads
        .iter()
        .filter(|(_, exps)| {
            job.constant.is_empty() || exps.iter().any(|e| affected(&job.constant).contains(&e.as_str()))
        })
        .map(|(claim, _)| *claim)
        .collect();
    let ids: Vec<&str> = pool
        .iter()
        .copied()
        .filter(|id| {
            reads
                .iter()
                .any(|(claim, exps)| touched.contains(claim) && exps.iter().any(|e| e == id))
        })
        .collect();
    let sub = RunOptions {
        seed: options.seed,
        scale: job_scale(options.scale),
        shard: None,
        ..Default::default()
    };
    std::fs::create_dir_all(scratch).map_err(|e| EvalError::io(scratch, e))?;
    for id in &ids {
        let experiment =
            super::find(id).ok_or_else(|| EvalError::Usage(format!("sensitivity: no experiment {id}")))?;
        super::run_into(experiment, scratch, &sub)?;
    }
    let card = Scorecard::score(&Evidence::load(scratch)?);
    std::fs::remove_dir_all(scratch).map_err(|e| EvalError::io(scratch, e))?;
    Ok(card
        .rows
        .iter()
        .filter(|r| touched.contains(&r.claim.id))
        .map(|r| Row {
            job: k,
            claim: r.claim.id.to_string(),
            verdict: r.verdict.name().to_string(),
            holding: r.checks.iter().filter(|c| c.holds == Some(true)).count(),
            checks: r.checks.len(),
            ours: r.ours(),
        })
        .collect())
}

impl Experiment for SensitivityExperiment {
    fn id(&self) -> &'static str {
        "sensitivity"
    }

    fn description(&self) -> &'static str {
        "Each uncertain constant of constants.toml at the low and high end of its range, one at a time: the claims re-scored (quick-scale runs; default scale at --full)"
    }

    fn run(&self, options: &RunOptions, out: &mut ExperimentOutput) -> Result<(), EvalError> {
        let all = jobs(options);
        let mut rows = Vec::new();
        for (k, job) in all.iter().enumerate() {
            if options.shard.is_some_and(|(i, n)| k % n != i - 1) {
                continue;
            }
            let started = std::time::Instant::now();
            rows.extend(run_job(k, job, options, &out.path(".runs"))?);
            eprintln!(
                "sensitivity: job {k} of {} ({} {}) in {:.1} s",
                all.len(),
                if job.constant.is_empty() {
                    "baseline"
                } else {
                    &job.constant
                },
                job.end,
                started.elapsed().as_secs_f64()
            );
        }
        canonical_order(&mut rows);
        write_outputs(&all, &rows, options, out)
    }

    fn shardable(&self) -> bool {
        true
    }
}

/// Rows by job, then claim, each pair once: the order a run and a merge of its shards both
/// write, so the two give the same files.
fn canonical_order(rows: &mut Vec<Row>) {
    rows.sort_by(|a, b| a.job.cmp(&b.job).then(a.claim.cmp(&b.claim)));
    rows.dedup_by(|a, b| a.job == b.job && a.claim == b.claim);
}

/// The share of the varied runs in which each claim keeps its baseline verdict, over the runs
/// whose constant can change the claim (`None` when the baseline or every such run is missing,
/// or the claim is not testable in the baseline).
pub fn robust_fractions(jobs: &[Job], rows: &[Row]) -> BTreeMap<String, f64> {
    let baseline: BTreeMap<&str, &str> = rows
        .iter()
        .filter(|r| r.job == 0)
        .map(|r| (r.claim.as_str(), r.verdict.as_str()))
        .collect();
    let mut counts: BTreeMap<&str, (usize, usize)> = BTreeMap::new();
    for r in rows.iter().filter(|r| r.job > 0 && r.job < jobs.len()) {
        let Some(base) = baseline.get(r.claim.as_str()) else {
            continue;
        };
        // A claim by construction keeps its verdict whatever a constant does: a fraction of 1
        // would say nothing, so it gets none.
        if *base == Verdict::NotTestable.name() || *base == Verdict::ByConstruction.name() {
            continue;
        }
        let c = counts.entry(r.claim.as_str()).or_default();
        c.1 += 1;
        if r.verdict == *base {
            c.0 += 1;
        }
    }
    counts
        .into_iter()
        .filter(|(_, (_, n))| *n > 0)
        .map(|(claim, (same, n))| (claim.to_string(), same as f64 / n as f64))
        .collect()
}

const RUNS_HEADER: [&str; 9] = [
    "job", "constant", "end", "value", "claim", "verdict", "holding", "checks", "ours",
];

/// Writes `runs.csv` (every job's rows, what `merge` joins), `sensitivity.csv`, the summary, the
/// tornado figures and the notes.
fn write_outputs(
    all: &[Job],
    rows: &[Row],
    options: &RunOptions,
    out: &mut ExperimentOutput,
) -> Result<(), EvalError> {
    let present: BTreeSet<usize> = rows.iter().map(|r| r.job).collect();
    let base: BTreeMap<&str, &Row> = rows
        .iter()
        .filter(|r| r.job == 0)
        .map(|r| (r.claim.as_str(), r))
        .collect();
    write_runs(all, rows, out)?;
    write_sensitivity(all, rows, out)?;
    write_lhs(all, &present, out)?;
    push_changed_verdicts(all, rows, &present, &base, out);
    for (claim, fraction) in &robust_fractions(all, rows) {
        out.summary.push(
            &format!("robust_fraction.{claim}"),
            Some(*fraction),
            None,
            "fraction",
            "share of the runs varying a constant that can change the claim that keep the baseline run's verdict",
        );
    }
    if present.contains(&0) {
        write_tornado(all, rows, &base, out)?;
    }
    out.note(&notes(all, options));
    Ok(())
}

/// A number as the sensitivity tables print it (NaN: empty).
fn cell(v: f64) -> String {
    if v.is_nan() {
        String::new()
    } else {
        crate::summary::format_number(v)
    }
}

/// `runs.csv`: every claim of every job, with its checks.
fn write_runs(all: &[Job], rows: &[Row], out: &mut ExperimentOutput) -> Result<(), EvalError> {
    let (f, job_of) = (cell, |k: usize| &all[k]);
    out.write_text_csv(
        "runs.csv",
        &RUNS_HEADER,
        &rows
            .iter()
            .map(|r| {
                let j = job_of(r.job);
                vec![
                    r.job.to_string(),
                    j.constant.clone(),
                    j.end.to_string(),
                    f(j.value),
                    r.claim.clone(),
                    r.verdict.clone(),
                    r.holding.to_string(),
                    r.checks.to_string(),
                    r.ours.clone(),
                ]
            })
            .collect::<Vec<_>>(),
    )
}

/// `sensitivity.csv`: each constant's value with each claim's value and verdict.
fn write_sensitivity(all: &[Job], rows: &[Row], out: &mut ExperimentOutput) -> Result<(), EvalError> {
    let (f, job_of) = (cell, |k: usize| &all[k]);
    out.write_text_csv(
        "sensitivity.csv",
        &["constant", "value", "claim", "metric", "verdict"],
        &rows
            .iter()
            .map(|r| {
                let j = job_of(r.job);
                vec![
                    if j.constant.is_empty() {
                        "baseline".into()
                    } else {
                        j.constant.clone()
                    },
                    f(j.value),
                    r.claim.clone(),
                    r.ours.clone(),
                    r.verdict.clone(),
                ]
            })
            .collect::<Vec<_>>(),
    )
}

/// `lhs.csv`: the Latin-hypercube samples run here (none below `--full`).
fn write_lhs(all: &[Job], present: &BTreeSet<usize>, out: &mut ExperimentOutput) -> Result<(), EvalError> {
    let f = cell;
    let samples: Vec<Vec<String>> = all
        .iter()
        .enumerate()
        .filter(|(k, j)| j.constant == "all" && present.contains(k))
        .flat_map(|(k, j)| {
            j.settings
                .iter()
                .map(move |(name, v)| vec![k.to_string(), j.end.clone(), name.clone(), f(*v)])
        })
        .collect();
    if !samples.is_empty() {
        out.write_text_csv("lhs.csv", &["job", "sample", "constant", "value"], &samples)?;
    }
    Ok(())
}

/// The summary's job count and, per job, the claims whose verdict differs from the baseline's.
fn push_changed_verdicts(
    all: &[Job],
    rows: &[Row],
    present: &BTreeSet<usize>,
    base: &BTreeMap<&str, &Row>,
    out: &mut ExperimentOutput,
) {
    let f = cell;
    out.summary.push(
        "jobs",
        Some(present.len() as f64),
        None,
        "jobs",
        &format!(
            "settings of the constants run here, of {} (the baseline, each constant at both ends, and at --full the Latin-hypercube samples)",
            all.len()
        ),
    );
    for (k, job) in all.iter().enumerate().skip(1) {
        if !present.contains(&k) {
            continue;
        }
        let changed: Vec<&str> = rows
            .iter()
            .filter(|r| r.job == k)
            .filter(|r| base.get(r.claim.as_str()).is_some_and(|b| b.verdict != r.verdict))
            .map(|r| r.claim.as_str())
            .collect();
        out.summary.push(
            &format!("{}.{}.changed_verdicts", job.constant, job.end),
            Some(changed.len() as f64),
            None,
            "claims",
            &format!(
                "claims whose verdict differs from the baseline's with {}{}",
                if job.constant == "all" {
                    format!("Latin-hypercube sample {} (lhs.csv)", &job.end[3..])
                } else {
                    format!("{} = {}", job.constant, f(job.value))
                },
                if changed.is_empty() {
                    String::new()
                } else {
                    format!(": {}", changed.join(", "))
                }
            ),
        );
    }
}

/// Tornado figures: per claim, the change in the share of its checks that hold, constant by
/// constant, at the low and the high end; one figure per chapter.
fn write_tornado(
    all: &[Job],
    rows: &[Row],
    base: &BTreeMap<&str, &Row>,
    out: &mut ExperimentOutput,
) -> Result<(), EvalError> {
    let constants: Vec<String> = all
        .iter()
        .skip(1)
        .filter(|j| j.constant != "all")
        .map(|j| j.constant.clone())
        .fold(Vec::new(), |mut v, c| {
            if !v.contains(&c) {
                v.push(c);
            }
            v
        });
    let share = |r: &Row| {
        if r.checks == 0 {
            f64::NAN
        } else {
            r.holding as f64 / r.checks as f64
        }
    };
    let mut chapters: BTreeMap<String, Vec<BarPanel>> = BTreeMap::new();
    for (claim, b) in base {
        let mut series = Vec::new();
        for end in ["low", "high"] {
            let values = constants
                .iter()
                .map(|c| {
                    let k = all.iter().position(|j| j.constant == *c && j.end == end)?;
                    rows.iter()
                        .find(|r| r.job == k && r.claim == *claim)
                        .map(|r| share(r) - share(b))
                        .filter(|v| v.is_finite())
                })
                .collect::<Vec<_>>();
            series.push((format!("{end} end"), values));
        }
        let chapter = claim.split('.').next().unwrap_or("other").to_string();
        chapters.entry(chapter).or_default().push(BarPanel {
            title: format!("{claim} ({})", b.verdict),
            y_label: "change in checks holding".into(),
            categories: constants
                .iter()
                .map(|c| {
                    constants::table()
                        .get(c)
                        .map(|k| k.label.clone())
                        .unwrap_or_else(|| c.clone())
                })
                .collect(),
            series,
            y_range: Some((-1.0, 1.0)),
        });
    }
    for (chapter, panels) in &chapters {
        let cols = 2;
        let rows_n = panels.len().div_ceil(cols);
        bar_chart(
            &out.path(&format!("tornado_{chapter}.png")),
            panels,
            rows_n,
            cols,
            (1400, 330 * rows_n as u32),
        )?;
    }
    Ok(())
}

/// The note: what the runs are, the constants table, and the shard.
fn notes(all: &[Job], options: &RunOptions) -> String {
    let f = cell;
    let mut notes = format!(
        "Each uncertain constant of `scenarios/data/constants.toml` (kinds literature, datasheet, assumed; \
         calibrations are the seed's own measurements and are not varied) at the low and the high end of its \
         range, one at a time, {} jobs. Every job re-runs at {} scale the experiments the constant can change \
         ({}), and the claims that read them are re-scored; `robust_fraction` is the share of the runs varying a \
         constant that can change a claim in which the claim keeps the verdict of the baseline run (same \
         scale, table values); a claim by construction has none (its verdict is fixed by a seed input). {} {}\n\n",
        all.len(),
        job_scale(options.scale).name(),
        if options.scale == Scale::Quick {
            format!("at --quick only {}", QUICK_EXPERIMENTS.join(", "))
        } else {
            "of those the claims read".to_string()
        },
        if options.scale == Scale::Full {
            "The runs are at default scale, as the scorecard's own, so the baseline is the scorecard's values."
        } else {
            "The quick-scale baseline can differ from the default-scale scorecard (both are shown in the report's \
             scorecard); `--full` re-runs at default scale."
        },
        if options.scale == Scale::Full {
            format!(
                "At --full, {LHS_SAMPLES} more jobs set all constants together, a Latin-hypercube sample (each \
                 constant's range cut into {LHS_SAMPLES} strata, each stratum's midpoint used once, `lhs.csv`); they \
                 count towards `robust_fraction` like the others."
            )
        } else {
            format!("A Latin-hypercube sample of all constants together ({LHS_SAMPLES} jobs) runs at --full.")
        }
    );
    notes.push_str("| constant | label | low | value | high | kind |\n|---|---|---:|---:|---:|---|\n");
    for (name, c) in constants::table() {
        notes.push_str(&format!(
            "| `{name}` | {} | {} | {} | {} | {:?} |\n",
            c.label,
            f(c.low),
            f(c.value),
            f(c.high),
            c.kind
        ));
    }
    if let Some((i, n)) = options.shard {
        notes.push_str(&format!(
            "\nShard {i}/{n}: join the shards with `smokebench merge`.\n"
        ));
    }
    notes
}

/// The jobs of a sensitivity folder (from its run.toml's seed and scale) and the rows of its
/// `runs.csv`, checked against them.
pub fn read_runs(dir: &Path) -> Result<(Vec<Job>, Vec<Row>), EvalError> {
    let (_, seed, scale) = super::run_meta(dir)?;
    let all = jobs(&RunOptions {
        seed,
        scale,
        shard: None,
        ..Default::default()
    });
    let mut rows = Vec::new();
    let path = dir.join("runs.csv");
    let mut reader = csv::Reader::from_path(&path).map_err(|e| EvalError::format(&path, e))?;
    for (line, rec) in reader.records().enumerate() {
        let rec = rec.map_err(|e| EvalError::format(&path, e))?;
        let bad = |what: &str| EvalError::Usage(format!("{}:{}: bad {what}", path.display(), line + 2));
        let get = |i: usize| rec.get(i).ok_or_else(|| bad("row"));
        let job: usize = get(0)?.parse().map_err(|_| bad("job"))?;
        let Some(j) = all.get(job) else {
            return Err(bad("job number"));
        };
        if get(1)? != j.constant || get(2)? != j.end {
            return Err(EvalError::Usage(format!(
                "{}:{}: job {job} is {} {} in the file but {} {} in this smokebench",
                path.display(),
                line + 2,
                get(1)?,
                get(2)?,
                j.constant,
                j.end
            )));
        }
        rows.push(Row {
            job,
            claim: get(4)?.to_string(),
            verdict: get(5)?.to_string(),
            holding: get(6)?.parse().map_err(|_| bad("holding"))?,
            checks: get(7)?.parse().map_err(|_| bad("checks"))?,
            ours: get(8)?.to_string(),
        });
    }
    Ok((all, rows))
}

/// `smokebench merge` of sensitivity shards: joins their `runs.csv` into one complete result in
/// `out_dir/sensitivity/`; fails, writing nothing, when a job is missing.
pub fn merge(dirs: &[std::path::PathBuf], out_dir: &Path) -> Result<std::path::PathBuf, EvalError> {
    let mut rows: Vec<Row> = Vec::new();
    let mut meta: Option<(String, u64, Scale)> = None;
    for dir in dirs {
        let m = super::run_meta(dir)?;
        if m.0 != "sensitivity" {
            return Err(EvalError::Usage(format!(
                "{}: experiment {} is not sensitivity",
                dir.join("run.toml").display(),
                m.0
            )));
        }
        if let Some(first) = &meta
            && *first != m
        {
            return Err(EvalError::Usage(format!(
                "{}: seed {} scale {} differs from the first shard's seed {} scale {}",
                dir.join("run.toml").display(),
                m.1,
                m.2.name(),
                first.1,
                first.2.name()
            )));
        }
        meta = Some(m);
        rows.extend(read_runs(dir)?.1);
    }
    let Some((_, seed, scale)) = meta else {
        return Err(EvalError::Usage("merge: give the shards' result folders".into()));
    };
    let options = &RunOptions {
        seed,
        scale,
        shard: None,
        ..Default::default()
    };
    let all = jobs(options);
    let present: std::collections::BTreeSet<usize> = rows.iter().map(|r| r.job).collect();
    if let Some(missing) = (0..all.len()).find(|k| !present.contains(k)) {
        return Err(EvalError::Usage(format!(
            "merge: {} of the {} jobs of sensitivity are missing, e.g. job {missing}: give every shard",
            all.len() - present.len(),
            all.len()
        )));
    }
    canonical_order(&mut rows);
    let mut out = ExperimentOutput::begin(out_dir, "sensitivity")?;
    write_outputs(&all, &rows, options, &mut out)?;
    out.note(&format!("\nMerged from {} shard folders.\n", dirs.len()));
    let info = format!(
        "experiment = \"sensitivity\"\nseed = {}\nscale = \"{}\"\nshard = \"\"\nmerged_shards = {}\nsmokebench = \"{}\"\n",
        options.seed,
        options.scale.name(),
        dirs.len(),
        env!("CARGO_PKG_VERSION")
    );
    let p = out.path("run.toml");
    std::fs::write(&p, info).map_err(|e| EvalError::io(&p, e))?;
    out.commit()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(job: usize, claim: &str, verdict: &str) -> Row {
        Row {
            job,
            claim: claim.into(),
            verdict: verdict.into(),
            holding: 1,
            checks: 2,
            ours: String::new(),
        }
    }

    /// Property: the baseline comes first, every non-calibration constant appears at both ends
    /// with its table range.
    #[test]
    fn jobs_cover_every_uncertain_constant() {
        let jobs = jobs(&RunOptions::default());
        assert_eq!(jobs[0].end, "baseline");
        for (name, c) in constants::table() {
            let ends: Vec<(&str, f64)> = jobs
                .iter()
                .filter(|j| j.constant == *name)
                .map(|j| (j.end.as_str(), j.value))
                .collect();
            if c.kind == Kind::Calibration {
                assert!(ends.is_empty());
            } else {
                assert_eq!(ends, [("low", c.low), ("high", c.high)], "{name}");
            }
        }
    }

    /// Property: every constant of the table can change some claim-bearing experiment (a new
    /// family of constants must be mapped to the experiments it enters), and the jobs re-run
    /// at quick scale unless the sweep runs at --full, where they re-run at default scale.
    #[test]
    fn constants_reach_experiments_at_the_sweeps_scale() {
        for name in constants::table().keys() {
            let exps = affected(name);
            assert!(!exps.is_empty(), "{name}");
            assert!(exps.iter().all(|e| CLAIM_EXPERIMENTS.contains(e)), "{name}");
        }
        assert_eq!(
            affected("radar.fmcw_24ghz.range_noise_m"),
            ["ch2-small-scale", "ch2-large-scale"]
        );
        assert_eq!(
            affected("flame.heptane.absorption_per_m"),
            ["ch3-alignment", "ch4-saffir"]
        );
        assert_eq!(job_scale(Scale::Quick), Scale::Quick);
        assert_eq!(job_scale(Scale::Default), Scale::Quick);
        assert_eq!(job_scale(Scale::Full), Scale::Default);
    }

    /// Property: at --full, the Latin-hypercube samples use each stratum of each constant's range
    /// exactly once, the same for the same seed and different for another.
    #[test]
    fn latin_hypercube_uses_every_stratum_once() {
        let full = |seed| {
            jobs(&RunOptions {
                seed,
                scale: Scale::Full,
                shard: None,
                ..Default::default()
            })
        };
        let a = full(1);
        let samples: Vec<&Job> = a.iter().filter(|j| j.constant == "all").collect();
        assert_eq!(samples.len(), LHS_SAMPLES);
        for (name, c) in constants::table()
            .iter()
            .filter(|(_, c)| c.kind != Kind::Calibration)
        {
            let mut strata: Vec<usize> = samples
                .iter()
                .map(|j| {
                    let v = j
                        .settings
                        .iter()
                        .find(|(n, _)| n == name)
                        .map(|(_, v)| *v)
                        .unwrap_or(f64::NAN);
                    ((v - c.low) / (c.high - c.low) * LHS_SAMPLES as f64).floor() as usize
                })
                .collect();
            strata.sort_unstable();
            assert_eq!(strata, (0..LHS_SAMPLES).collect::<Vec<_>>(), "{name}");
        }
        // (Compared by their settings: the samples' `value` is NaN.)
        let key = |js: &[Job]| {
            js.iter()
                .map(|j| (j.end.clone(), j.settings.clone()))
                .collect::<Vec<_>>()
        };
        assert_eq!(key(&a), key(&full(1)));
        assert_ne!(key(&a), key(&full(2)));
        assert!(jobs(&RunOptions::default()).iter().all(|j| j.constant != "all"));
    }

    /// Property: robust_fraction is the share of varied runs with the baseline's verdict; claims
    /// not testable or by construction in the baseline get none.
    #[test]
    fn robust_fraction_counts_kept_verdicts() {
        let jobs = jobs(&RunOptions::default());
        let rows = vec![
            row(0, "a", "reproduced"),
            row(1, "a", "reproduced"),
            row(2, "a", "partly"),
            row(3, "a", "reproduced"),
            row(4, "a", "reproduced"),
            row(0, "b", "not testable"),
            row(1, "b", "partly"),
            row(0, "c", "by construction"),
            row(1, "c", "by construction"),
        ];
        let r = robust_fractions(&jobs, &rows);
        assert_eq!(r.get("a"), Some(&0.75));
        assert_eq!(r.get("b"), None);
        assert_eq!(r.get("c"), None);
    }
}
