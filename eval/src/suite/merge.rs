//! Joining the shards of a suite (`smokebench suite ... --shard K/N`) into one result.

use super::file::Suite;
use super::run::{LevelFacts, LevelScore, SuiteOptions, read_scores, run_toml, write_facts, write_outputs};
use crate::EvalError;
use crate::output::ExperimentOutput;
use std::path::{Path, PathBuf};

/// Merges the suite shards in `shards` (each a `DIR/<name>/` of one `--shard K/N` run) into
/// `out_dir/<name>/`: every shard must come from the same suite file, seed and scale, every
/// shard of the N must be there once, and together they must hold every level once.
pub fn merge(shards: &[PathBuf], out_dir: &Path) -> Result<PathBuf, EvalError> {
    let mut first: Option<(String, toml::Table)> = None;
    let mut seen = Vec::new();
    let mut scores: Vec<LevelScore> = Vec::new();
    let mut facts: Vec<LevelFacts> = Vec::new();
    let mut total = None;
    for dir in shards {
        let record = crate::run_record::RunRecord::read(dir)?;
        let run_path = record.path().to_path_buf();
        let run = record.table();
        let suite_path = dir.join("suite.toml");
        let suite_text = std::fs::read_to_string(&suite_path).map_err(|e| EvalError::io(&suite_path, e))?;
        let Some((k, n)) = record.shard() else {
            return Err(EvalError::data(
                &run_path,
                format!("shard '{}' is not K/N: not a shard", record.text("shard")),
            ));
        };
        if *total.get_or_insert(n) != n {
            return Err(EvalError::data(
                &run_path,
                format!("shard {k}/{n} is not of the same {} shards", total.unwrap_or(n)),
            ));
        }
        if seen.contains(&k) {
            return Err(EvalError::data(
                &run_path,
                format!("shard {k}/{n} is given twice"),
            ));
        }
        seen.push(k);
        let mut key = run.clone();
        key.remove("shard");
        match &first {
            None => first = Some((suite_text.clone(), key)),
            Some((t, r)) => {
                if *t != suite_text || *r != key {
                    return Err(EvalError::data(
                        &run_path,
                        "not a shard of the same suite file, seed and scale as the first",
                    ));
                }
            }
        }
        scores.extend(read_scores(&dir.join("scores.csv"))?);
        facts.extend(read_facts(&dir.join("levels.csv"))?);
    }
    let (Some((suite_text, run)), Some(n)) = (first, total) else {
        return Err(EvalError::Usage("merge: no shard folders given".into()));
    };
    if seen.len() != n {
        let missing: Vec<String> = (1..=n)
            .filter(|k| !seen.contains(k))
            .map(|k| format!("{k}/{n}"))
            .collect();
        return Err(EvalError::Usage(format!(
            "merge: shards {} are missing",
            missing.join(", ")
        )));
    }
    // Named by the file the shards ran (their run.toml's `source`).
    let source = run.get("source").and_then(|v| v.as_str()).unwrap_or("suite.toml");
    let suite = Suite::parse(&suite_text, source, None)?;
    let labels: Vec<String> = suite.levels.iter().map(|&l| Suite::level_label(l)).collect();
    for l in &labels {
        if facts.iter().filter(|f| &f.level == l).count() != 1 {
            return Err(EvalError::Usage(format!(
                "merge: level {l} is not in exactly one shard"
            )));
        }
    }
    // File order of the levels, as an unsharded run writes them.
    let order = |level: &str| labels.iter().position(|l| l == level).unwrap_or(usize::MAX);
    scores.sort_by_key(|s| order(&s.level));
    facts.sort_by_key(|f| order(&f.level));
    let options = SuiteOptions {
        quick: run.get("scale").and_then(|v| v.as_str()) == Some("quick"),
        seed: run.get("seed").and_then(|v| v.as_integer()).unwrap_or(1).max(0) as u64,
        shard: None,
    };
    let mut out = ExperimentOutput::begin(out_dir, &suite.file.name)?;
    let p = out.path("suite.toml");
    std::fs::write(&p, &suite_text).map_err(|e| EvalError::io(&p, e))?;
    write_facts(&out, &facts)?;
    write_outputs(&suite, &scores, &mut out)?;
    let p = out.path("run.toml");
    std::fs::write(&p, run_toml(&suite, &options)).map_err(|e| EvalError::io(&p, e))?;
    out.commit()
}

fn read_facts(path: &Path) -> Result<Vec<LevelFacts>, EvalError> {
    let text = std::fs::read_to_string(path).map_err(|e| EvalError::io(path, e))?;
    let mut out = Vec::new();
    for (n, line) in text
        .lines()
        .enumerate()
        .skip(1)
        .filter(|(_, l)| !l.trim().is_empty())
    {
        let f: Vec<&str> = line.split(',').collect();
        if f.len() != 4 {
            return Err(EvalError::data(
                path,
                format!("line {}: expected 4 fields", n + 1),
            ));
        }
        out.push(LevelFacts {
            level: f[0].to_string(),
            concentration_mg_m3: f[1]
                .parse()
                .map_err(|_| EvalError::data(path, format!("line {}: bad concentration", n + 1)))?,
            smoke_pct: f[2].parse().ok(),
            lwir_points: f[3].parse().ok(),
        });
    }
    Ok(out)
}
