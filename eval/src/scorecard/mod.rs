//! The scorecard: each of the seed's claims tested against the metrics of a results folder, with
//! a verdict computed by code (never typed by hand).
//!
//! A [`Claim`] names the seed's statement and its checks; [`Evidence`] reads every experiment's
//! `summary.csv`; [`judge`] turns the checks into a [`Verdict`]. [`Scorecard::write_csv`] writes
//! `scorecard.csv` with the columns `claim,section,seed_statement,metrics,ours,verdict,
//! robust_fraction,note`, and the report puts the same table first.
//!
//! ```
//! use eval::scorecard::{Evidence, Scorecard, Verdict};
//! use eval::Summary;
//! let mut s = Summary::default();
//! s.push("separation.smoke_pct_low_attenuation.max", Some(0.1), Some(0.4), "%", "");
//! let ev = Evidence::from_summaries([("ch4-hallway".to_string(), s)].into_iter().collect());
//! let card = Scorecard::score(&ev);
//! let row = card.rows.iter().find(|r| r.claim.id == "ch4.separation_under_0_4pct").unwrap();
//! assert_eq!(row.verdict, Verdict::Reproduced);
//! // A claim whose experiment is not in the folder cannot be tested.
//! let row = card.rows.iter().find(|r| r.claim.id == "ch2.thermal_no_effect").unwrap();
//! assert_eq!(row.verdict, Verdict::NotTestable);
//! ```

mod claims;
mod evidence;
mod verdict;

pub use claims::{Claim, SIMILAR, VISIBILITY_FACTOR, all as all_claims};
pub use evidence::{Check, Evidence, Reading};
pub use verdict::{Verdict, checks_alone, judge};

use crate::EvalError;
use crate::output::atomic_write;
use std::fmt::Write as _;
use std::path::Path;

/// The header of `scorecard.csv`.
pub const HEADER: [&str; 8] = [
    "claim",
    "section",
    "seed_statement",
    "metrics",
    "ours",
    "verdict",
    "robust_fraction",
    "note",
];

/// One claim, scored.
#[derive(Clone, Debug)]
pub struct ScoredClaim {
    /// The claim.
    pub claim: &'static Claim,
    /// Its checks, evaluated.
    pub checks: Vec<Check>,
    /// The metrics the checks read (`experiment/metric`).
    pub metrics: Vec<String>,
    /// The verdict.
    pub verdict: Verdict,
    /// The share of sensitivity runs in which the verdict holds (`None`: no sensitivity run).
    pub robust_fraction: Option<f64>,
}

impl std::fmt::Debug for Claim {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Claim").field("id", &self.id).finish()
    }
}

impl ScoredClaim {
    /// Our values, as the checks read them.
    pub fn ours(&self) -> String {
        self.checks
            .iter()
            .map(|c| c.ours.as_str())
            .collect::<Vec<_>>()
            .join("; ")
    }

    /// The rule, each check's outcome and, where it applies, why the outcome is by construction.
    pub fn note(&self) -> String {
        let mut s = format!("Rule: {}. Checks: ", self.claim.rule);
        let outcomes: Vec<String> = self
            .checks
            .iter()
            .map(|c| {
                let mark = match c.holds {
                    Some(true) => "holds",
                    Some(false) => "fails",
                    None => "untested",
                };
                format!("{} [{mark}]", c.test)
            })
            .collect();
        s.push_str(&outcomes.join("; "));
        s.push('.');
        if let Some(why) = self.claim.by_construction {
            let _ = write!(
                s,
                " By construction: {why}; the checks alone give '{}'.",
                checks_alone(&self.checks).name()
            );
        }
        s
    }

    /// The checks that fail, as a short phrase.
    pub fn failing(&self) -> String {
        self.checks
            .iter()
            .filter(|c| c.holds == Some(false))
            .map(|c| c.test.as_str())
            .collect::<Vec<_>>()
            .join("; ")
    }
}

/// Every claim, scored against one results folder.
#[derive(Clone, Debug, Default)]
pub struct Scorecard {
    /// The scored claims, in the order of [`all_claims`].
    pub rows: Vec<ScoredClaim>,
}

impl Scorecard {
    /// Scores every claim on `evidence`.
    pub fn score(evidence: &Evidence) -> Self {
        evidence.take_read();
        let rows = all_claims()
            .into_iter()
            .map(|claim| {
                let checks = (claim.checks)(evidence);
                let metrics = evidence.take_read();
                let verdict = judge(&checks, claim.by_construction.is_some());
                ScoredClaim {
                    claim,
                    checks,
                    metrics,
                    verdict,
                    robust_fraction: None,
                }
            })
            .collect();
        Self { rows }
    }

    /// Sets each claim's `robust_fraction` from a sensitivity run's fractions (by claim id).
    pub fn attach_robustness(&mut self, fractions: &std::collections::BTreeMap<String, f64>) {
        for r in &mut self.rows {
            r.robust_fraction = fractions.get(r.claim.id).copied();
        }
    }

    /// How many claims have `verdict`.
    pub fn count(&self, verdict: Verdict) -> usize {
        self.rows.iter().filter(|r| r.verdict == verdict).count()
    }

    /// Writes `scorecard.csv`.
    pub fn write_csv(&self, path: &Path) -> Result<(), EvalError> {
        atomic_write(path, |tmp| {
            let mut w = csv::Writer::from_path(tmp).map_err(|e| EvalError::format(path, e))?;
            let io = |e: csv::Error| EvalError::format(path, e);
            w.write_record(HEADER).map_err(io)?;
            for r in &self.rows {
                w.write_record([
                    r.claim.id,
                    r.claim.section,
                    r.claim.seed_statement,
                    &r.metrics.join("; "),
                    &r.ours(),
                    r.verdict.name(),
                    &r.robust_fraction.map(|f| format!("{f:.2}")).unwrap_or_default(),
                    &r.note(),
                ])
                .map_err(io)?;
            }
            w.flush().map_err(|e| EvalError::io(path, e))
        })
    }

    /// The table for the top of the report.
    pub fn markdown_table(&self) -> String {
        let mut s = String::from(
            "| claim | section | the seed | ours | verdict | robust |\n|---|---|---|---|---|---:|\n",
        );
        for r in &self.rows {
            let _ = writeln!(
                s,
                "| `{}` | {} | {} | {} | **{}** | {} |",
                r.claim.id,
                r.claim.section,
                r.claim.seed_statement.replace('|', "\\|"),
                r.ours().replace('|', "\\|"),
                r.verdict.name(),
                r.robust_fraction.map(|f| format!("{f:.2}")).unwrap_or_default()
            );
        }
        s
    }

    /// "What this reproduction shows": a paragraph computed from the verdicts.
    pub fn findings(&self) -> String {
        let n = self.rows.len();
        let ids = |v: Verdict| -> Vec<&str> {
            self.rows
                .iter()
                .filter(|r| r.verdict == v)
                .map(|r| r.claim.id)
                .collect()
        };
        let code = |list: &[&str]| {
            list.iter()
                .map(|id| format!("`{id}`"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let untestable = match self.count(Verdict::NotTestable) {
            0 => String::new(),
            k => format!(" and {k} cannot be tested with the experiments in this folder"),
        };
        let mut s = format!(
            "Of the {n} claims of the seed tested here, {} are reproduced, {} partly, {} not reproduced; {} hold or fail \
             by construction (their outcome follows from an input taken from the seed, so they are no evidence \
             either way){untestable}.",
            self.count(Verdict::Reproduced),
            self.count(Verdict::Partly),
            self.count(Verdict::NotReproduced),
            self.count(Verdict::ByConstruction),
        );
        let reproduced = ids(Verdict::Reproduced);
        if !reproduced.is_empty() {
            let _ = write!(s, " Reproduced: {}.", code(&reproduced));
        }
        let not: Vec<&ScoredClaim> = self
            .rows
            .iter()
            .filter(|r| r.verdict == Verdict::NotReproduced)
            .collect();
        if !not.is_empty() {
            s.push_str(" Not reproduced: ");
            let parts: Vec<String> = not
                .iter()
                .map(|r| format!("`{}` (fails: {})", r.claim.id, r.failing()))
                .collect();
            s.push_str(&parts.join("; "));
            s.push('.');
        }
        let fusion: Vec<&ScoredClaim> = self
            .rows
            .iter()
            .filter(|r| r.claim.id.starts_with("ch4.") && r.verdict != Verdict::NotTestable)
            .collect();
        let inaccuracy_fails = fusion
            .iter()
            .filter(|r| {
                r.checks
                    .iter()
                    .any(|c| c.test.contains("inaccuracy") && c.holds == Some(false))
            })
            .count();
        if !fusion.is_empty() {
            let _ = write!(
                s,
                " Of the {} chapter-4 claims, {} fail a check on inaccuracy: where the fused map gains accuracy, \
                 it does so with more false voxels than the seed's \"similar but higher\" allows.",
                fusion.len(),
                inaccuracy_fails
            );
        }
        s
    }

    /// Each claim's rule and checks, for the end of the report.
    pub fn markdown_details(&self) -> String {
        let mut s = String::new();
        for r in &self.rows {
            let _ = writeln!(
                s,
                "- `{}` ({}, **{}**): {}",
                r.claim.id,
                r.claim.section,
                r.verdict.name(),
                r.note().replace('|', "\\|")
            );
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Summary;

    fn hallway(fused_acc: f64, fused_inacc: f64) -> Evidence {
        let mut s = Summary::default();
        for (m, v) in [
            ("occupied.overall.fused.accuracy.dense", fused_acc),
            ("occupied.overall.lidar.accuracy.dense", 0.64),
            ("occupied.overall.lwir.accuracy.dense", 0.21),
            ("occupied.overall.fused.inaccuracy.dense", fused_inacc),
            ("occupied.overall.lidar.inaccuracy.dense", 0.015),
        ] {
            s.push(m, Some(v), None, "fraction", "");
        }
        Evidence::from_summaries([("ch4-hallway".to_string(), s)].into_iter().collect())
    }

    fn verdict(card: &Scorecard, id: &str) -> Verdict {
        card.rows
            .iter()
            .find(|r| r.claim.id == id)
            .map(|r| r.verdict)
            .unwrap_or(Verdict::NotTestable)
    }

    /// Property: a fusion claim weighs inaccuracy beside accuracy: a fused map that gains accuracy
    /// with many false voxels is only partly the seed's result; without the gain it is not.
    #[test]
    fn fusion_claims_weigh_inaccuracy() {
        let id = "ch4.dense_fused_better_occupied";
        assert_eq!(
            verdict(&Scorecard::score(&hallway(0.72, 0.03)), id),
            Verdict::Reproduced
        );
        assert_eq!(
            verdict(&Scorecard::score(&hallway(0.72, 0.56)), id),
            Verdict::Partly
        );
        assert_eq!(
            verdict(&Scorecard::score(&hallway(0.10, 0.56)), id),
            Verdict::NotReproduced
        );
    }

    /// Property: a by-construction claim is reported as such whatever its checks give, and its
    /// note says what the checks alone give; the CSV has the contract's header.
    #[test]
    fn by_construction_and_csv() {
        let mut s = Summary::default();
        s.push("latex.max_optical_thickness", Some(14.0), None, "", "");
        s.push("latex.min_visibility_m", Some(0.8), None, "m", "");
        let ev = Evidence::from_summaries([("appA-smoke".to_string(), s)].into_iter().collect());
        let card = Scorecard::score(&ev);
        let row = card
            .rows
            .iter()
            .find(|r| r.claim.id == "appA.latex_optically_thick")
            .expect("claim");
        assert_eq!(row.verdict, Verdict::ByConstruction);
        assert!(
            row.note().contains("the checks alone give 'reproduced'"),
            "{}",
            row.note()
        );
        assert_eq!(
            row.metrics,
            [
                "appA-smoke/latex.max_optical_thickness",
                "appA-smoke/latex.min_visibility_m"
            ]
        );
        let dir = std::env::temp_dir().join(format!("smokebench-scorecard-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("temp dir");
        let path = dir.join("scorecard.csv");
        card.write_csv(&path).expect("write");
        let text = std::fs::read_to_string(&path).expect("read");
        std::fs::remove_dir_all(&dir).ok();
        assert!(text.starts_with("claim,section,seed_statement,metrics,ours,verdict,robust_fraction,note\n"));
        assert_eq!(
            csv::Reader::from_reader(text.as_bytes()).records().count(),
            card.rows.len()
        );
    }
}
