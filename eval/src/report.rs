//! `REPORT.md`: per experiment, its summary table (ours beside the seed's), a sentence wherever
//! they differ, its notes and its figures.

use crate::output::atomic_write;
use crate::scorecard::{Evidence, SIMILAR, Scorecard, VISIBILITY_FACTOR, Verdict};
use crate::summary::format_number;
use crate::{EvalError, Summary, SummaryRow};
use std::fmt::Write as _;
use std::path::Path;

/// True when ours and the seed's differ by more than 10% relative and 0.02 absolute. A seed
/// value that is a bound (the note says `seed: under X` or `seed: above X`) is met by any value
/// on its side.
pub fn differs(row: &SummaryRow) -> Option<f64> {
    let (Some(ours), Some(seed)) = (row.ours, row.seed) else {
        return None;
    };
    if (row.note.contains("seed: under") && ours <= seed)
        || (row.note.contains("seed: above") && ours >= seed)
    {
        return None;
    }
    let abs = (ours - seed).abs();
    let rel = if seed != 0.0 {
        abs / seed.abs()
    } else {
        f64::INFINITY
    };
    (abs > 0.02 && rel > 0.10).then_some(rel)
}

/// True when a row's value repeats an input taken from the seed (its note says `by construction`).
pub fn by_construction(row: &SummaryRow) -> bool {
    row.note.contains("by construction")
}

/// True when a row is a wall-clock timing (its note says `wall clock`): reported in the timing
/// table, never compared.
pub fn is_timing(row: &SummaryRow) -> bool {
    row.note.contains("wall clock")
}

/// Counts of the metrics with both values: (agree, differ, by construction).
pub fn agreement_counts<'a>(rows: impl IntoIterator<Item = &'a SummaryRow>) -> (usize, usize, usize) {
    let mut counts = (0, 0, 0);
    for r in rows {
        if r.seed.is_none() || r.ours.is_none() || is_timing(r) {
            continue;
        }
        if by_construction(r) {
            counts.2 += 1;
        } else if differs(r).is_some() {
            counts.1 += 1;
        } else {
            counts.0 += 1;
        }
    }
    counts
}

/// Writes `out_dir/REPORT.md` and `out_dir/scorecard.csv` from every experiment folder found in
/// `out_dir` (registry order first, then any others alphabetically): the scorecard first, then
/// each experiment's metrics, notes and figures, the scorecard's rules, and the wall-clock timings.
pub fn write_report(out_dir: &Path, header_note: &str) -> Result<(), EvalError> {
    let ids = experiment_ids(out_dir)?;
    let card = scorecard_of(out_dir)?;
    card.write_csv(&out_dir.join("scorecard.csv"))?;
    let replicated: Vec<String> = replicates_in(out_dir)?;
    let summaries: Vec<(String, Summary)> = ids
        .iter()
        .map(|id| Summary::read(&out_dir.join(id).join("summary.csv")).map(|s| (id.clone(), s)))
        .collect::<Result<_, _>>()?;

    let mut md = String::new();
    md.push_str("# smokebench results\n\n");
    md.push_str(header_note);
    md.push_str("\n\n## What this reproduction shows\n\n");
    md.push_str(&card.findings());
    md.push_str(&scorecard_section(&card, &replicated));
    md.push_str(&metrics_intro(&summaries));
    for (id, summary) in &summaries {
        md.push_str(&experiment_section(out_dir, id, summary)?);
    }
    md.push_str(&replicates_section(out_dir, &replicated)?);
    md.push_str(&suites_section(out_dir)?);
    md.push_str("## Scorecard rules\n\n");
    md.push_str(&card.markdown_details());
    md.push_str(&timings_section(&summaries));
    let path = out_dir.join("REPORT.md");
    atomic_write(&path, |tmp| {
        std::fs::write(tmp, &md).map_err(|e| EvalError::io(&path, e))
    })
}

/// The experiment folders of `out_dir` (those with a summary.csv): the registry's in its order,
/// then any others alphabetically (suites and replicates have sections of their own).
fn experiment_ids(out_dir: &Path) -> Result<Vec<String>, EvalError> {
    let mut ids: Vec<String> = crate::experiments::all()
        .iter()
        .map(|e| e.id().to_string())
        .filter(|id| out_dir.join(id).join("summary.csv").is_file())
        .collect();
    let mut others: Vec<String> = std::fs::read_dir(out_dir)
        .map_err(|e| EvalError::io(out_dir, e))?
        .flatten()
        .filter(|d| {
            d.path().join("summary.csv").is_file() && !is_suite(&d.path()) && !is_replicates(&d.path())
        })
        .map(|d| d.file_name().to_string_lossy().to_string())
        .filter(|id| !ids.contains(id) && !id.starts_with('.'))
        .collect();
    others.sort();
    ids.extend(others);
    Ok(ids)
}

/// The scorecard of the results in `out_dir`, with each claim's robustness when a
/// `sensitivity` run is there.
fn scorecard_of(out_dir: &Path) -> Result<Scorecard, EvalError> {
    let evidence = Evidence::load(out_dir)?;
    let mut card = Scorecard::score(&evidence);
    let sensitivity = out_dir.join("sensitivity");
    if sensitivity.join("runs.csv").is_file() {
        let (jobs, rows) = crate::experiments::sensitivity::read_runs(&sensitivity)?;
        card.attach_robustness(&crate::experiments::sensitivity::robust_fractions(&jobs, &rows));
    }
    Ok(card)
}

/// The scorecard's section: how verdicts are reached, how replicated claims are read, the table.
fn scorecard_section(card: &Scorecard, replicated: &[String]) -> String {
    let mut md = String::from("\n\n## Scorecard\n\n");
    let _ = writeln!(
        md,
        "Each claim of the seed is tested by checks on our metrics; the verdict is computed from them ({}). \
         Fractions are \"similar\" within {} (the seed's \"within 5%\"), visibility thresholds agree within a \
         factor {} (the seed calls its 4 m and 5 m LIDAR onsets similar). The rule and each check of every \
         claim are listed under [Scorecard rules](#scorecard-rules); the same table is `scorecard.csv`. \
         `robust` is the claim's `robust_fraction`: the share of the `sensitivity` runs (each uncertain \
         constant at the low and the high end of its range, quick scale) keeping the verdict of that \
         experiment's baseline run; empty for a claim by construction (a seed input fixes its verdict, so no \
         constant can change it and a fraction would say nothing), when no sensitivity run is in the folder, or \
         when the claim cannot be tested at quick scale.\n",
        Verdict::RULE,
        SIMILAR,
        VISIBILITY_FACTOR
    );
    if !replicated.is_empty() {
        let _ = writeln!(
            md,
            "The claims on {} read the seed replicates of [Seed replicates](#seed-replicates): a value is the mean \
             over the seeds, and a check holds only when the seeds decide it (a comparison of two metrics when the \
             95% interval of their paired per-seed difference lies wholly on the claimed side, a metric against a \
             number when its own 95% interval does); `ours` gives the means with their intervals.\n",
            replicated
                .iter()
                .map(|d| format!("`{}`", d.trim_end_matches("-seeds")))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    md.push_str(&card.markdown_table());
    md
}

/// The heading of the experiments' sections: how many metrics with a seed value agree.
fn metrics_intro(summaries: &[(String, Summary)]) -> String {
    let mut md = String::new();
    let (agree, differ, built) = agreement_counts(summaries.iter().flat_map(|(_, s)| s.rows.iter()));
    let _ = writeln!(
        md,
        "\n## Metrics beside the seed's numbers\n\n\
         Of the {} metrics with a seed value, {agree} agree within 10% (or 0.02) and {differ} differ; {built} more \
         repeat an input taken from the seed (their notes say `by construction`) and are left out of both counts.\n",
        agree + differ + built
    );
    md.push_str(
        "Each section below gives an experiment's metrics with our value beside the dissertation's \
         (the `seed` column, empty where the dissertation gives no number), a list of the metrics where \
         the two differ by more than 10% (and 0.02 absolute) with the reason noted, the experiment's notes, \
         and its figures. Every number and figure here is computed by the run; wall-clock timings are in \
         their own table at the end.\n\n",
    );
    md
}

/// The wall-clock timings of every experiment, in a table of their own (empty when none).
fn timings_section(summaries: &[(String, Summary)]) -> String {
    let mut md = String::new();
    let timings: Vec<(&str, &SummaryRow)> = summaries
        .iter()
        .flat_map(|(id, s)| {
            s.rows
                .iter()
                .filter(|r| is_timing(r))
                .map(move |r| (id.as_str(), r))
        })
        .collect();
    if !timings.is_empty() {
        md.push_str(
            "\n## Wall-clock timings\n\nMeasured on the machine of the run; not results, never compared.\n\n",
        );
        md.push_str("| experiment | metric | ours | unit |\n|---|---|---:|---|\n");
        for (id, r) in timings {
            let _ = writeln!(
                md,
                "| {id} | `{}` | {} | {} |",
                r.metric,
                r.ours.map(format_number).unwrap_or_default(),
                r.unit
            );
        }
    }
    md
}

/// The PNG figures of a result folder, by name.
fn figures_in(dir: &Path) -> Result<Vec<String>, EvalError> {
    let mut figures: Vec<String> = std::fs::read_dir(dir)
        .map_err(|e| EvalError::io(dir, e))?
        .flatten()
        .map(|e| e.file_name().to_string_lossy().to_string())
        .filter(|n| n.ends_with(".png") && !n.starts_with('.'))
        .collect();
    figures.sort();
    Ok(figures)
}

/// Whether a result folder holds the joined seed replicates of an experiment.
fn is_replicates(dir: &Path) -> bool {
    matches!(crate::replicates::read_per_seed(dir), Ok(Some(_)))
}

/// The replicates folders of `out_dir`, in the registry order of the experiments they replicate.
fn replicates_in(out_dir: &Path) -> Result<Vec<String>, EvalError> {
    let mut found = Vec::new();
    for e in crate::experiments::all() {
        let name = crate::replicates::replicates_name(e.id());
        let dir = out_dir.join(&name);
        if dir.join("summary.csv").is_file() && is_replicates(&dir) {
            found.push(name);
        }
    }
    Ok(found)
}

/// The seed replicates: per replicated experiment, its notes (the spread and the rankings).
fn replicates_section(out_dir: &Path, names: &[String]) -> Result<String, EvalError> {
    if names.is_empty() {
        return Ok(String::new());
    }
    let mut s = String::from(
        "## Seed replicates\n\nThe experiments whose conclusions are rankings, run for several seeds (the noise of \
         every sensor, the smoke's turbulence and every other random draw change with the seed). Each folder's \
         `summary.csv` holds the means over the seeds, `replicates.csv` the spread and the 95% interval of every \
         metric, `per_seed.csv` every seed's value and `rankings.csv` every pairwise order the seeds support.\n\n",
    );
    for name in names {
        let dir = out_dir.join(name);
        let _ = writeln!(s, "### {name}\n");
        if let Ok(info) = std::fs::read_to_string(dir.join("run.toml")) {
            let line: Vec<&str> = info.lines().filter(|l| !l.starts_with("experiment")).collect();
            let _ = writeln!(s, "Run: `{}`\n", line.join("`, `"));
        }
        let notes = dir.join("notes.md");
        let text = std::fs::read_to_string(&notes).map_err(|e| EvalError::io(&notes, e))?;
        s.push_str(text.trim_end());
        s.push_str("\n\n");
    }
    Ok(s)
}

/// Whether a result folder is a density suite's (it holds the suite it ran).
fn is_suite(dir: &Path) -> bool {
    dir.join("suite.toml").is_file() && dir.join("scores.csv").is_file()
}

/// The density suites in `DIR/<name>/` (`reproduce` runs the built-in ones): per suite, the
/// whole-space scores of every variant at every level, and its figures. Empty without suites.
fn suites_section(out_dir: &Path) -> Result<String, EvalError> {
    let Ok(entries) = std::fs::read_dir(out_dir) else {
        return Ok(String::new());
    };
    let mut names: Vec<String> = entries
        .flatten()
        .filter(|e| is_suite(&e.path()))
        .map(|e| e.file_name().to_string_lossy().to_string())
        .filter(|n| !n.starts_with('.'))
        .collect();
    if names.is_empty() {
        return Ok(String::new());
    }
    names.sort();
    let mut s = String::from(
        "## Density suites\n\nThe built-in regression suites (`smokebench suite NAME`): one frame of the scene per smoke \
         level through the frame pipeline, every variant scored over the whole fusion space against exact truth \
         (accuracy / inaccuracy; the slices are in each suite's `scores.csv`). The separation curve and the seed's \
         baseline come from a clear frame of the same scene.\n\n",
    );
    for name in names {
        let d = out_dir.join(&name);
        let scores = crate::suite::read_scores(&d.join("scores.csv"))?;
        let description = std::fs::read_to_string(d.join("suite.toml"))
            .ok()
            .and_then(|t| toml::from_str::<toml::Table>(&t).ok())
            .and_then(|t| t.get("description").and_then(|v| v.as_str()).map(str::to_string))
            .unwrap_or_default();
        let _ = writeln!(s, "### suite {name}\n\n{description}\n");
        s.push_str("| level | variant | occupied accuracy | occupied inaccuracy | free accuracy | free inaccuracy |\n");
        s.push_str("|---|---|---:|---:|---:|---:|\n");
        let mut keys: Vec<(String, String)> = Vec::new();
        for r in scores.iter().filter(|r| r.region == "overall") {
            let k = (r.level.clone(), r.variant.clone());
            if !keys.contains(&k) {
                keys.push(k);
            }
        }
        for (level, variant) in keys {
            let get = |state: &str| {
                scores
                    .iter()
                    .find(|r| {
                        r.level == level && r.variant == variant && r.state == state && r.region == "overall"
                    })
                    .map(|r| (format!("{:.3}", r.accuracy), format!("{:.3}", r.inaccuracy)))
                    .unwrap_or_default()
            };
            let (oa, oi) = get("occupied");
            let (fa, fi) = get("free");
            let _ = writeln!(s, "| {level} | {variant} | {oa} | {oi} | {fa} | {fi} |");
        }
        s.push('\n');
        for f in figures_in(&d)? {
            let _ = writeln!(s, "![{name}/{f}]({name}/{f})\n");
        }
    }
    Ok(s)
}

fn experiment_section(out_dir: &Path, id: &str, summary: &Summary) -> Result<String, EvalError> {
    let dir = out_dir.join(id);
    let description = crate::experiments::find(id)
        .map(|e| e.description())
        .unwrap_or("");
    let mut s = String::new();
    let _ = writeln!(s, "## {id}\n");
    if !description.is_empty() {
        let _ = writeln!(s, "{description}.\n");
    }
    if let Ok(info) = std::fs::read_to_string(dir.join("run.toml")) {
        let line: Vec<&str> = info.lines().filter(|l| !l.starts_with("experiment")).collect();
        let _ = writeln!(s, "Run: `{}`\n", line.join("`, `"));
    }
    s.push_str("| metric | ours | seed | unit | note |\n|---|---:|---:|---|---|\n");
    for r in summary.rows.iter().filter(|r| !is_timing(r)) {
        let _ = writeln!(
            s,
            "| `{}` | {} | {} | {} | {} |",
            r.metric,
            r.ours.map(format_number).unwrap_or_default(),
            r.seed.map(format_number).unwrap_or_default(),
            r.unit,
            r.note.replace('|', "\\|")
        );
    }
    let differing: Vec<(&SummaryRow, f64)> = summary
        .rows
        .iter()
        .filter(|r| !by_construction(r) && !is_timing(r))
        .filter_map(|r| differs(r).map(|d| (r, d)))
        .collect();
    let (agree, differ, built) = agreement_counts(&summary.rows);
    let with_seed = agree + differ + built;
    if with_seed == 0 {
        s.push_str("\nThe seed gives no number for these metrics; its claims are set beside ours in the notes below.\n");
    } else if differing.is_empty() {
        let _ = writeln!(
            s,
            "\nEvery metric with a seed value is within 10% (or 0.02) of it{}.",
            if built > 0 {
                format!(" ({built} of them by construction)")
            } else {
                String::new()
            }
        );
    } else {
        let _ = writeln!(
            s,
            "\n**Where ours differs from the seed** ({differ} of the {} metrics with a seed value that are not by \
             construction; {built} by construction):\n",
            agree + differ
        );
        for (r, rel) in differing {
            let change = if rel.is_finite() {
                format!(
                    " ({:+.0}%)",
                    100.0 * rel * if r.ours < r.seed { -1.0 } else { 1.0 }
                )
            } else {
                String::new()
            };
            let reason = if r.note.is_empty() {
                "No reason recorded."
            } else {
                r.note.as_str()
            };
            let _ = writeln!(
                s,
                "- `{}`: ours {} vs the seed's {}{change}. {reason}",
                r.metric,
                r.ours.map(format_number).unwrap_or_default(),
                r.seed.map(format_number).unwrap_or_default(),
            );
        }
    }
    if let Ok(notes) = std::fs::read_to_string(dir.join("notes.md")) {
        let _ = writeln!(s, "\n{}", notes.trim_end());
    }
    let figures = figures_in(&dir)?;
    if !figures.is_empty() {
        s.push_str("\n### Figures\n\n");
        for f in figures {
            let _ = writeln!(s, "![{id}/{f}]({id}/{f})\n");
        }
    }
    s.push('\n');
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(ours: f64, seed: f64, note: &str) -> SummaryRow {
        SummaryRow {
            metric: "m".into(),
            ours: Some(ours),
            seed: Some(seed),
            unit: String::new(),
            note: note.into(),
        }
    }

    /// Property: agreement counts leave out rows without both values, timings, and rows by
    /// construction, which are counted apart.
    #[test]
    fn counts_exclude_construction_and_timings() {
        let rows = [
            row(1.0, 1.05, ""),
            row(1.0, 2.0, ""),
            row(1.0, 2.0, "built from the seed's readings, so by construction"),
            row(3.0, 9.0, "filter time (wall clock; not a result to compare)"),
        ];
        assert_eq!(agreement_counts(&rows), (1, 1, 1));
    }

    /// Property: values differ beyond 10% and 0.02; a bound is met on its side only.
    #[test]
    fn differs_by_value_and_by_bound() {
        assert!(differs(&row(1.0, 1.05, "")).is_none());
        assert!(differs(&row(1.0, 1.5, "")).is_some());
        assert!(differs(&row(0.05, 0.4, "seed: under 0.4%")).is_none());
        assert!(differs(&row(0.9, 0.4, "seed: under 0.4%")).is_some());
        assert!(differs(&row(0.5, 0.4, "seed: above 0.4")).is_none());
        assert!(differs(&row(0.1, 0.4, "seed: above 0.4")).is_some());
    }
}
