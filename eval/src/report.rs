//! `REPORT.md`: per experiment, its summary table (ours beside the seed's), a sentence wherever
//! they differ, its notes and its figures.

use crate::output::atomic_write;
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

/// Writes `out_dir/REPORT.md` from every experiment folder found in `out_dir` (registry order
/// first, then any others alphabetically).
pub fn write_report(out_dir: &Path, header_note: &str) -> Result<(), EvalError> {
    let mut ids: Vec<String> = crate::experiments::all()
        .iter()
        .map(|e| e.id().to_string())
        .filter(|id| out_dir.join(id).join("summary.csv").is_file())
        .collect();
    let mut others: Vec<String> = std::fs::read_dir(out_dir)
        .map_err(|e| EvalError::io(out_dir, e))?
        .flatten()
        .filter(|d| d.path().join("summary.csv").is_file())
        .map(|d| d.file_name().to_string_lossy().to_string())
        .filter(|id| !ids.contains(id) && !id.starts_with('.'))
        .collect();
    others.sort();
    ids.extend(others);

    let mut md = String::new();
    md.push_str("# smokebench results\n\n");
    md.push_str(header_note);
    md.push_str("\n\nEach section gives an experiment's metrics with our value beside the dissertation's \
                 (the `seed` column, empty where the dissertation gives no number), a list of the metrics where \
                 the two differ by more than 10% (and 0.02 absolute) with the reason noted, the experiment's notes, \
                 and its figures. Every number and figure here is computed by the run.\n\n");
    for id in &ids {
        md.push_str(&experiment_section(out_dir, id)?);
    }
    let path = out_dir.join("REPORT.md");
    atomic_write(&path, |tmp| {
        std::fs::write(tmp, &md).map_err(|e| EvalError::io(&path, e))
    })
}

fn experiment_section(out_dir: &Path, id: &str) -> Result<String, EvalError> {
    let dir = out_dir.join(id);
    let summary = Summary::read(&dir.join("summary.csv"))?;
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
    for r in &summary.rows {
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
        .filter_map(|r| differs(r).map(|d| (r, d)))
        .collect();
    let with_seed = summary
        .rows
        .iter()
        .filter(|r| r.seed.is_some() && r.ours.is_some())
        .count();
    if with_seed == 0 {
        s.push_str("\nThe seed gives no number for these metrics; its claims are set beside ours in the notes below.\n");
    } else if differing.is_empty() {
        s.push_str("\nEvery metric with a seed value is within 10% (or 0.02) of it.\n");
    } else {
        let _ = writeln!(
            s,
            "\n**Where ours differs from the seed** ({} of {} metrics with a seed value):\n",
            differing.len(),
            summary
                .rows
                .iter()
                .filter(|r| r.seed.is_some() && r.ours.is_some())
                .count()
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
    let mut figures: Vec<String> = std::fs::read_dir(&dir)
        .map_err(|e| EvalError::io(&dir, e))?
        .flatten()
        .map(|e| e.file_name().to_string_lossy().to_string())
        .filter(|n| n.ends_with(".png") && !n.starts_with('.'))
        .collect();
    figures.sort();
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
