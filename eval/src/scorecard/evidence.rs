//! The metrics a scorecard reads: every experiment's `summary.csv` of a results folder, and the
//! checks that compare them.

use crate::summary::format_number;
use crate::{EvalError, Summary};
use std::cell::RefCell;
use std::collections::BTreeMap;
use std::path::Path;

/// One metric as a results folder holds it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Reading {
    /// The experiment or the metric is not in the folder (not run, or a scale without it).
    Absent,
    /// The metric is there without a value (e.g. a threshold that was never crossed).
    Empty,
    /// The metric's value.
    Value(f64),
}

/// The summaries of a results folder, read by key `experiment/metric`, remembering which keys
/// a claim read.
#[derive(Debug, Default)]
pub struct Evidence {
    summaries: BTreeMap<String, Summary>,
    read: RefCell<Vec<String>>,
}

impl Evidence {
    /// Reads `out_dir/<id>/summary.csv` of every experiment folder there.
    pub fn load(out_dir: &Path) -> Result<Self, EvalError> {
        let mut summaries = BTreeMap::new();
        for entry in std::fs::read_dir(out_dir)
            .map_err(|e| EvalError::io(out_dir, e))?
            .flatten()
        {
            let name = entry.file_name().to_string_lossy().to_string();
            let path = entry.path().join("summary.csv");
            if !name.starts_with('.') && path.is_file() {
                summaries.insert(name, Summary::read(&path)?);
            }
        }
        Ok(Self::from_summaries(summaries))
    }

    /// Evidence from summaries already in memory, by experiment id.
    pub fn from_summaries(summaries: BTreeMap<String, Summary>) -> Self {
        Self {
            summaries,
            read: RefCell::new(Vec::new()),
        }
    }

    /// The summary of experiment `id`, if the folder has it.
    pub fn summary(&self, id: &str) -> Option<&Summary> {
        self.summaries.get(id)
    }

    /// The metric `key` (`experiment/metric`).
    pub fn reading(&self, key: &str) -> Reading {
        {
            let mut read = self.read.borrow_mut();
            if !read.iter().any(|k| k == key) {
                read.push(key.to_string());
            }
        }
        let Some((id, metric)) = key.split_once('/') else {
            return Reading::Absent;
        };
        match self
            .summaries
            .get(id)
            .and_then(|s| s.rows.iter().find(|r| r.metric == metric))
        {
            None => Reading::Absent,
            Some(row) => row.ours.map_or(Reading::Empty, Reading::Value),
        }
    }

    /// The value of `key`, if it has one.
    pub fn value(&self, key: &str) -> Option<f64> {
        match self.reading(key) {
            Reading::Value(v) => Some(v),
            _ => None,
        }
    }

    /// The note of `key`'s row (empty when absent).
    pub fn note(&self, key: &str) -> String {
        key.split_once('/')
            .and_then(|(id, metric)| {
                self.summaries
                    .get(id)
                    .and_then(|s| s.rows.iter().find(|r| r.metric == metric))
            })
            .map(|r| r.note.clone())
            .unwrap_or_default()
    }

    /// The keys read since the last call, in the order first read.
    pub fn take_read(&self) -> Vec<String> {
        std::mem::take(&mut *self.read.borrow_mut())
    }

    /// Holds when `key` is below `limit`.
    pub fn below(&self, what: &str, key: &str, limit: f64) -> Check {
        let v = self.value(key);
        Check::new(
            format!("{what} under {}", num(limit)),
            fmt(what, v),
            v.map(|v| v < limit),
        )
    }

    /// Holds when `key` is above `limit`.
    pub fn above(&self, what: &str, key: &str, limit: f64) -> Check {
        let v = self.value(key);
        Check::new(
            format!("{what} above {}", num(limit)),
            fmt(what, v),
            v.map(|v| v > limit),
        )
    }

    /// Holds when `key` is present without a value: the threshold it reports was never crossed.
    pub fn never(&self, what: &str, key: &str) -> Check {
        let (ours, holds) = match self.reading(key) {
            Reading::Absent => (format!("{what} n/a"), None),
            Reading::Empty => (format!("{what}: never"), Some(true)),
            Reading::Value(v) => (format!("{what} {}", num(v)), Some(false)),
        };
        Check::new(format!("{what} never"), ours, holds)
    }

    /// Holds when `key` is within a factor `factor` of `seed` (either side).
    pub fn near_factor(&self, what: &str, key: &str, seed: f64, factor: f64) -> Check {
        let v = self.value(key);
        Check::new(
            format!("{what} within x{} of {}", num(factor), num(seed)),
            fmt(what, v),
            v.map(|v| v > 0.0 && v <= seed * factor && v >= seed / factor),
        )
    }

    /// Holds when `key` is within `fraction` (relative) of `seed`.
    pub fn near_relative(&self, what: &str, key: &str, seed: f64, fraction: f64) -> Check {
        let v = self.value(key);
        Check::new(
            format!("{what} within {}% of {}", num(100.0 * fraction), num(seed)),
            fmt(what, v),
            v.map(|v| (v - seed).abs() <= fraction * seed.abs()),
        )
    }

    /// Holds when `a` exceeds `b` by more than `margin`.
    pub fn exceeds(&self, what: &str, a: (&str, &str), b: (&str, &str), margin: f64) -> Check {
        let (va, vb) = (self.value(a.1), self.value(b.1));
        let test = if margin == 0.0 {
            format!("{what}: {} above {}", a.0, b.0)
        } else {
            format!("{what}: {} above {} by more than {}", a.0, b.0, num(margin))
        };
        Check::new(
            test,
            pair(what, a.0, va, b.0, vb),
            both(va, vb).map(|(x, y)| x > y + margin),
        )
    }

    /// Holds when `a` is at most `margin` above `b` ("similar, or lower").
    pub fn not_above(&self, what: &str, a: (&str, &str), b: (&str, &str), margin: f64) -> Check {
        let (va, vb) = (self.value(a.1), self.value(b.1));
        Check::new(
            format!("{what}: {} at most {} above {}", a.0, num(margin), b.0),
            pair(what, a.0, va, b.0, vb),
            both(va, vb).map(|(x, y)| x <= y + margin),
        )
    }

    /// Holds when `a >= factor * b` (e.g. a filter's score at least 90% of the top one's).
    pub fn at_least_times(&self, what: &str, a: (&str, &str), b: (&str, &str), factor: f64) -> Check {
        let (va, vb) = (self.value(a.1), self.value(b.1));
        Check::new(
            format!("{what}: {} at least {} x {}", a.0, num(factor), b.0),
            pair(what, a.0, va, b.0, vb),
            both(va, vb).map(|(x, y)| x >= factor * y),
        )
    }

    /// Holds when `a` and `b` differ by at most `margin`.
    pub fn similar(&self, what: &str, a: (&str, &str), b: (&str, &str), margin: f64) -> Check {
        let (va, vb) = (self.value(a.1), self.value(b.1));
        Check::new(
            format!("{what}: {} within {} of {}", a.0, num(margin), b.0),
            pair(what, a.0, va, b.0, vb),
            both(va, vb).map(|(x, y)| (x - y).abs() <= margin),
        )
    }
}

/// One test of a claim against our metrics.
#[derive(Clone, Debug, PartialEq)]
pub struct Check {
    /// What is tested, e.g. `Hokuyo attenuation within x1.25 of 4`.
    pub test: String,
    /// Our values, e.g. `Hokuyo attenuation 1.88`.
    pub ours: String,
    /// Whether it holds (`None`: a metric it needs is absent or has no value).
    pub holds: Option<bool>,
}

impl Check {
    /// A check from its test, our values and its outcome.
    pub fn new(test: impl Into<String>, ours: impl Into<String>, holds: Option<bool>) -> Self {
        Self {
            test: test.into(),
            ours: ours.into(),
            holds,
        }
    }
}

fn num(x: f64) -> String {
    if x.abs() >= 0.01 || x == 0.0 {
        let s = format!("{x:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        format_number(x)
    }
}

fn fmt(what: &str, v: Option<f64>) -> String {
    format!("{what} {}", v.map(num).unwrap_or_else(|| "n/a".into()))
}

fn pair(what: &str, a: &str, va: Option<f64>, b: &str, vb: Option<f64>) -> String {
    let f = |v: Option<f64>| v.map(num).unwrap_or_else(|| "n/a".into());
    if what.is_empty() {
        format!("{a} {} vs {b} {}", f(va), f(vb))
    } else {
        format!("{what}: {a} {} vs {b} {}", f(va), f(vb))
    }
}

fn both(a: Option<f64>, b: Option<f64>) -> Option<(f64, f64)> {
    Some((a?, b?))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn evidence(rows: &[(&str, Option<f64>)]) -> Evidence {
        let mut s = Summary::default();
        for (m, v) in rows {
            s.push(m, *v, None, "", "");
        }
        Evidence::from_summaries([("x".to_string(), s)].into_iter().collect())
    }

    /// Property: a present metric without a value reads as Empty, a missing one as Absent, and
    /// the keys read are remembered once each, in order.
    #[test]
    fn readings_and_keys() {
        let ev = evidence(&[("a", Some(1.0)), ("b", None)]);
        assert_eq!(ev.reading("x/a"), Reading::Value(1.0));
        assert_eq!(ev.reading("x/b"), Reading::Empty);
        assert_eq!(ev.reading("x/c"), Reading::Absent);
        assert_eq!(ev.reading("y/a"), Reading::Absent);
        assert_eq!(ev.reading("x/a"), Reading::Value(1.0));
        assert_eq!(ev.take_read(), ["x/a", "x/b", "x/c", "y/a"]);
        assert!(ev.take_read().is_empty());
    }

    /// Property: each comparison holds exactly on its side of the bound, and is undecided (None)
    /// when a value is missing.
    #[test]
    fn comparisons() {
        let ev = evidence(&[("a", Some(4.9)), ("b", Some(1.0)), ("e", None)]);
        assert_eq!(ev.below("a", "x/a", 5.0).holds, Some(true));
        assert_eq!(ev.below("a", "x/a", 4.9).holds, Some(false));
        assert_eq!(ev.above("a", "x/a", 4.0).holds, Some(true));
        assert_eq!(ev.below("e", "x/e", 5.0).holds, None);
        assert_eq!(ev.never("e", "x/e").holds, Some(true));
        assert_eq!(ev.never("a", "x/a").holds, Some(false));
        assert_eq!(ev.never("z", "x/z").holds, None);
        assert_eq!(ev.near_factor("a", "x/a", 4.0, 1.25).holds, Some(true));
        assert_eq!(ev.near_factor("a", "x/a", 3.0, 1.25).holds, Some(false));
        assert_eq!(ev.near_relative("a", "x/a", 4.9, 0.02).holds, Some(true));
        assert_eq!(ev.near_relative("a", "x/a", 5.2, 0.02).holds, Some(false));
        assert_eq!(ev.exceeds("", ("a", "x/a"), ("b", "x/b"), 3.8).holds, Some(true));
        assert_eq!(
            ev.exceeds("", ("a", "x/a"), ("b", "x/b"), 3.95).holds,
            Some(false)
        );
        assert_eq!(
            ev.not_above("", ("a", "x/a"), ("b", "x/b"), 3.95).holds,
            Some(true)
        );
        assert_eq!(
            ev.not_above("", ("a", "x/a"), ("b", "x/b"), 3.8).holds,
            Some(false)
        );
        assert_eq!(ev.similar("", ("b", "x/b"), ("a", "x/a"), 3.95).holds, Some(true));
        assert_eq!(ev.similar("", ("b", "x/b"), ("e", "x/e"), 3.95).holds, None);
        assert_eq!(
            ev.at_least_times("", ("a", "x/a"), ("b", "x/b"), 4.9).holds,
            Some(true)
        );
        assert_eq!(
            ev.at_least_times("", ("a", "x/a"), ("b", "x/b"), 5.0).holds,
            Some(false)
        );
    }
}
