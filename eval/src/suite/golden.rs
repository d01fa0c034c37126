//! Golden checks: a suite's scores against an earlier `scores.csv`.

use super::run::LevelScore;

/// The default tolerance of a golden check.
pub const DEFAULT_TOLERANCE: f64 = 0.02;

/// One score that regressed against the golden (or went missing).
#[derive(Clone, Debug, PartialEq)]
pub struct Regression {
    /// The golden row.
    pub golden: LevelScore,
    /// What it regressed in: `accuracy`, `inaccuracy`, or `missing`.
    pub metric: &'static str,
    /// The golden value.
    pub golden_value: f64,
    /// Today's value (none: the row is missing).
    pub now: Option<f64>,
}

/// The scores of `now` that regressed against `golden`: an accuracy more than `tolerance`
/// below the golden's, an inaccuracy more than `tolerance` above, or a golden row that is
/// missing. Better scores never fail.
///
/// ```
/// use eval::suite::{LevelScore, check};
/// let row = |a: f64, i: f64| LevelScore {
///     level: "1".into(), variant: "ds".into(), state: "occupied".into(),
///     region: "overall".into(), accuracy: a, inaccuracy: i, truth_voxels: 10,
/// };
/// assert!(check(&[row(0.5, 0.1)], &[row(0.49, 0.11)], 0.02).is_empty());
/// assert_eq!(check(&[row(0.5, 0.1)], &[row(0.4, 0.1)], 0.02).len(), 1);
/// assert_eq!(check(&[row(0.5, 0.1)], &[], 0.02)[0].metric, "missing");
/// ```
pub fn check(golden: &[LevelScore], now: &[LevelScore], tolerance: f64) -> Vec<Regression> {
    let mut out = Vec::new();
    for g in golden {
        let found = now.iter().find(|n| {
            n.level == g.level && n.variant == g.variant && n.state == g.state && n.region == g.region
        });
        match found {
            None => out.push(Regression {
                golden: g.clone(),
                metric: "missing",
                golden_value: g.accuracy,
                now: None,
            }),
            Some(n) => {
                if n.accuracy < g.accuracy - tolerance {
                    out.push(Regression {
                        golden: g.clone(),
                        metric: "accuracy",
                        golden_value: g.accuracy,
                        now: Some(n.accuracy),
                    });
                }
                if n.inaccuracy > g.inaccuracy + tolerance {
                    out.push(Regression {
                        golden: g.clone(),
                        metric: "inaccuracy",
                        golden_value: g.inaccuracy,
                        now: Some(n.inaccuracy),
                    });
                }
            }
        }
    }
    out
}

/// The regressions as an aligned text table.
pub fn table(regressions: &[Regression]) -> String {
    let mut rows = vec![[
        "level".to_string(),
        "variant".into(),
        "state".into(),
        "region".into(),
        "metric".into(),
        "golden".into(),
        "now".into(),
    ]];
    for r in regressions {
        rows.push([
            r.golden.level.clone(),
            r.golden.variant.clone(),
            r.golden.state.clone(),
            r.golden.region.clone(),
            r.metric.to_string(),
            format!("{:.4}", r.golden_value),
            r.now
                .map(|v| format!("{v:.4}"))
                .unwrap_or_else(|| "missing".into()),
        ]);
    }
    let widths: Vec<usize> = (0..7)
        .map(|c| rows.iter().map(|r| r[c].len()).max().unwrap_or(0))
        .collect();
    let mut s = String::new();
    for r in &rows {
        let cells: Vec<String> = r.iter().zip(&widths).map(|(c, w)| format!("{c:<w$}")).collect();
        s.push_str(cells.join("  ").trim_end());
        s.push('\n');
    }
    s
}
