//! The results contract: `summary.csv` with the header `metric,ours,seed,unit,note`.

use crate::EvalError;
use std::path::Path;

/// One metric of an experiment: our value beside the seed's.
#[derive(Clone, Debug, PartialEq)]
pub struct SummaryRow {
    /// Dotted metric name, e.g. `propane.gravimetric.intensity_ratio`.
    pub metric: String,
    /// Our value (`None` where there is none, e.g. a sensor that never fails).
    pub ours: Option<f64>,
    /// The dissertation's value (`None` where it gives no number).
    pub seed: Option<f64>,
    /// Unit (empty for ratios).
    pub unit: String,
    /// A note: how the value was obtained, or why it differs from the seed's.
    pub note: String,
}

/// The metrics of one experiment, in order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Summary {
    /// The rows.
    pub rows: Vec<SummaryRow>,
}

impl Summary {
    /// Adds a row.
    pub fn push(&mut self, metric: &str, ours: Option<f64>, seed: Option<f64>, unit: &str, note: &str) {
        self.rows.push(SummaryRow {
            metric: metric.to_string(),
            ours: ours.filter(|x| !x.is_nan()),
            seed,
            unit: unit.to_string(),
            note: note.to_string(),
        });
    }

    /// Our value of `metric`, if the summary has the metric and a value for it.
    pub fn ours(&self, metric: &str) -> Option<f64> {
        self.rows.iter().find(|r| r.metric == metric).and_then(|r| r.ours)
    }

    /// Writes `summary.csv`; fails on a metric named twice.
    pub fn write(&self, path: &Path) -> Result<(), EvalError> {
        let mut seen = std::collections::HashSet::new();
        for r in &self.rows {
            if !seen.insert(&r.metric) {
                return Err(EvalError::data(
                    path,
                    format!("metric {} is named twice", r.metric),
                ));
            }
        }
        let mut w = csv::Writer::from_path(path).map_err(|e| EvalError::format(path, e))?;
        let io = |e: csv::Error| EvalError::format(path, e);
        w.write_record(["metric", "ours", "seed", "unit", "note"])
            .map_err(io)?;
        for r in &self.rows {
            w.write_record([
                r.metric.as_str(),
                &r.ours.map(format_number).unwrap_or_default(),
                &r.seed.map(format_number).unwrap_or_default(),
                r.unit.as_str(),
                r.note.as_str(),
            ])
            .map_err(io)?;
        }
        w.flush().map_err(|e| EvalError::io(path, e))
    }

    /// Reads a `summary.csv`.
    pub fn read(path: &Path) -> Result<Self, EvalError> {
        let mut r = csv::Reader::from_path(path).map_err(|e| EvalError::format(path, e))?;
        let header = r.headers().map_err(|e| EvalError::format(path, e))?.clone();
        if header.iter().collect::<Vec<_>>() != ["metric", "ours", "seed", "unit", "note"] {
            return Err(EvalError::data(path, "header is not metric,ours,seed,unit,note"));
        }
        let mut rows = Vec::new();
        for (k, rec) in r.records().enumerate() {
            let rec = rec.map_err(|e| EvalError::format(path, e))?;
            let num = |i: usize| -> Result<Option<f64>, EvalError> {
                let s = rec.get(i).unwrap_or("");
                if s.is_empty() {
                    Ok(None)
                } else {
                    s.parse()
                        .map(Some)
                        .map_err(|_| EvalError::data(path, format!("row {}: '{s}' is not a number", k + 2)))
                }
            };
            rows.push(SummaryRow {
                metric: rec.get(0).unwrap_or("").to_string(),
                ours: num(1)?,
                seed: num(2)?,
                unit: rec.get(3).unwrap_or("").to_string(),
                note: rec.get(4).unwrap_or("").to_string(),
            });
        }
        Ok(Self { rows })
    }
}

/// A number as the scorecard and the rankings show it: 3 decimals without trailing zeros, and
/// [`format_number`]'s 6 significant digits below 0.01.
///
/// ```
/// assert_eq!(eval::summary::format_short(0.72345), "0.723");
/// assert_eq!(eval::summary::format_short(-12.5), "-12.5");
/// assert_eq!(eval::summary::format_short(0.00176), "0.00176");
/// assert_eq!(eval::summary::format_short(0.0), "0");
/// ```
pub fn format_short(x: f64) -> String {
    if x.abs() >= 0.01 || x == 0.0 {
        let s = format!("{x:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        format_number(x)
    }
}

/// A value of the notes to `places` decimals, `n/a` where there is none.
///
/// ```
/// assert_eq!(eval::summary::format_decimals(Some(0.72345), 3), "0.723");
/// assert_eq!(eval::summary::format_decimals(Some(12.0), 1), "12.0");
/// assert_eq!(eval::summary::format_decimals(None, 3), "n/a");
/// ```
pub fn format_decimals(v: Option<f64>, places: usize) -> String {
    v.map(|v| format!("{v:.places$}")).unwrap_or_else(|| "n/a".into())
}

/// A number with up to 6 significant digits, without trailing zeros.
///
/// ```
/// assert_eq!(eval::summary::format_number(0.723456789), "0.723457");
/// assert_eq!(eval::summary::format_number(470.0), "470");
/// assert_eq!(eval::summary::format_number(0.00176), "0.00176");
/// assert_eq!(eval::summary::format_number(1.5e-7), "1.5e-7");
/// ```
pub fn format_number(x: f64) -> String {
    if x == 0.0 {
        return "0".into();
    }
    if !x.is_finite() {
        return x.to_string();
    }
    let magnitude = x.abs().log10().floor() as i32;
    if !(-4..=9).contains(&magnitude) {
        let s = format!("{x:.5e}");
        let (mantissa, exp) = s.split_once('e').unwrap_or((&s, "0"));
        let mantissa = mantissa.trim_end_matches('0').trim_end_matches('.');
        return format!("{mantissa}e{exp}");
    }
    let decimals = (5 - magnitude).max(0) as usize;
    let s = format!("{x:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}
