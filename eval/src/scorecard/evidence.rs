//! The metrics a scorecard reads: every experiment's `summary.csv` of a results folder, and the
//! checks that compare them.
//!
//! Where the folder holds seed replicates of an experiment (`<id>-seeds/`, see
//! [`crate::replicates`]), its metrics are read from them: the value is the mean over the seeds,
//! and a check holds only when the seeds decide it: a comparison of two metrics when the 95%
//! interval of their paired per-seed difference lies wholly on the claimed side, a metric against
//! a number when the metric's own 95% interval does.

use crate::replicates::{PerSeed, ReplicateStats, paired_stats, read_per_seed, replicate_stats};
use crate::summary::format_short as num;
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
    /// Seed replicates by the experiment they replicate.
    replicates: BTreeMap<String, PerSeed>,
    read: RefCell<Vec<String>>,
}

/// A metric's values: one, or one per seed of its replicates.
enum Sample<'a> {
    Point(Option<f64>),
    Seeds(&'a [u64], &'a [Option<f64>]),
}

impl Evidence {
    /// Reads `out_dir/<id>/summary.csv` of every experiment folder there, and the per-seed
    /// values of every replicates folder.
    pub fn load(out_dir: &Path) -> Result<Self, EvalError> {
        let mut summaries = BTreeMap::new();
        let mut replicates = BTreeMap::new();
        for entry in std::fs::read_dir(out_dir)
            .map_err(|e| EvalError::io(out_dir, e))?
            .flatten()
        {
            let name = entry.file_name().to_string_lossy().to_string();
            let path = entry.path().join("summary.csv");
            if !name.starts_with('.') && path.is_file() {
                summaries.insert(name, Summary::read(&path)?);
                if let Some(per_seed) = read_per_seed(&entry.path())? {
                    replicates.insert(per_seed.of.clone(), per_seed);
                }
            }
        }
        let mut ev = Self::from_summaries(summaries);
        for (_, per_seed) in replicates {
            ev = ev.with_replicates(per_seed);
        }
        Ok(ev)
    }

    /// The same evidence reading experiment `per_seed.of`'s metrics from its seed replicates.
    pub fn with_replicates(mut self, per_seed: PerSeed) -> Self {
        self.replicates.insert(per_seed.of.clone(), per_seed);
        self
    }

    /// Whether experiment `id`'s metrics are read from seed replicates.
    pub fn is_replicated(&self, id: &str) -> bool {
        self.replicates.contains_key(id)
    }

    /// The per-seed values of `key`, when its experiment is replicated and has the metric.
    fn seeds_of(&self, key: &str) -> Option<(&[u64], &[Option<f64>])> {
        let (id, metric) = key.split_once('/')?;
        let per_seed = self.replicates.get(id)?;
        Some((per_seed.seeds.as_slice(), per_seed.values(metric)?))
    }

    /// `key`'s values, remembering the key (as `<id>-seeds/<metric>` when replicated).
    fn sample(&self, key: &str) -> Sample<'_> {
        match self.seeds_of(key) {
            Some((seeds, values)) => {
                self.remember(&replicated_key(key));
                Sample::Seeds(seeds, values)
            }
            None => Sample::Point(self.value(key)),
        }
    }

    fn remember(&self, key: &str) {
        let mut read = self.read.borrow_mut();
        if !read.iter().any(|k| k == key) {
            read.push(key.to_string());
        }
    }

    /// Evidence from summaries already in memory, by experiment id.
    pub fn from_summaries(summaries: BTreeMap<String, Summary>) -> Self {
        Self {
            summaries,
            replicates: BTreeMap::new(),
            read: RefCell::new(Vec::new()),
        }
    }

    /// The summary of experiment `id`, if the folder has it.
    pub fn summary(&self, id: &str) -> Option<&Summary> {
        self.summaries.get(id)
    }

    /// The metric `key` (`experiment/metric`); for a replicated experiment, the mean over the
    /// seeds that give it a value (empty when none does).
    pub fn reading(&self, key: &str) -> Reading {
        if let Some((_, values)) = self.seeds_of(key) {
            self.remember(&replicated_key(key));
            return replicate_stats(values).map_or(Reading::Empty, |s| Reading::Value(s.mean));
        }
        self.remember(key);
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

    /// Holds when `key` is below `limit` (replicated: its whole 95% interval).
    pub fn below(&self, what: &str, key: &str, limit: f64) -> Check {
        self.one(
            format!("{what} under {}", num(limit)),
            what,
            key,
            |v| v < limit,
            |_, hi| hi < limit,
        )
    }

    /// Holds when `key` is above `limit` (replicated: its whole 95% interval).
    pub fn above(&self, what: &str, key: &str, limit: f64) -> Check {
        self.one(
            format!("{what} above {}", num(limit)),
            what,
            key,
            |v| v > limit,
            |lo, _| lo > limit,
        )
    }

    /// Holds when `key` is present without a value: the threshold it reports was never crossed
    /// (replicated: in no seed).
    pub fn never(&self, what: &str, key: &str) -> Check {
        let test = format!("{what} never");
        if let Sample::Seeds(seeds, values) = self.sample(key) {
            let crossed = values.iter().filter(|v| v.is_some()).count();
            let ours = if crossed == 0 {
                format!("{what}: never, in {} seeds", seeds.len())
            } else {
                let mean = replicate_stats(values).map(|s| num(s.mean)).unwrap_or_default();
                format!(
                    "{what} {mean} (mean of the {crossed} of {} seeds that cross)",
                    seeds.len()
                )
            };
            return Check::new(test, ours, Some(crossed == 0));
        }
        let (ours, holds) = match self.reading(key) {
            Reading::Absent => (format!("{what} n/a"), None),
            Reading::Empty => (format!("{what}: never"), Some(true)),
            Reading::Value(v) => (format!("{what} {}", num(v)), Some(false)),
        };
        Check::new(test, ours, holds)
    }

    /// `check` of a metric that reports where a threshold was crossed (e.g. the visibility at
    /// which a signal first attenuated by 10%), failing where the threshold was never crossed:
    /// `key` present without a value, or, replicated, without one in any seed. A claim that a
    /// device fails at some visibility is then not reproduced, not untested. An absent `key`
    /// stays untested (`check` decides).
    pub fn crossed(&self, what: &str, key: &str, check: impl FnOnce(&Self) -> Check) -> Check {
        let inner = check(self);
        let never = match self.seeds_of(key) {
            Some((seeds, values)) => {
                let missing = values.iter().filter(|v| v.is_none()).count();
                (missing > 0).then(|| format!("{what}: never, in {missing} of {} seeds", seeds.len()))
            }
            None => matches!(self.reading(key), Reading::Empty).then(|| format!("{what}: never")),
        };
        match never {
            Some(ours) => Check {
                ours,
                holds: Some(false),
                ..inner
            },
            None => inner,
        }
    }

    /// Holds when `key` is within a factor `factor` of `seed` (either side; replicated: its
    /// whole 95% interval).
    pub fn near_factor(&self, what: &str, key: &str, seed: f64, factor: f64) -> Check {
        let (lo_bound, hi_bound) = (seed / factor, seed * factor);
        self.one(
            format!("{what} within x{} of {}", num(factor), num(seed)),
            what,
            key,
            |v| v > 0.0 && v <= hi_bound && v >= lo_bound,
            |lo, hi| lo > 0.0 && hi <= hi_bound && lo >= lo_bound,
        )
    }

    /// Holds when `key` is within `fraction` (relative) of `seed` (replicated: its whole 95%
    /// interval).
    pub fn near_relative(&self, what: &str, key: &str, seed: f64, fraction: f64) -> Check {
        let band = fraction * seed.abs();
        self.one(
            format!("{what} within {}% of {}", num(100.0 * fraction), num(seed)),
            what,
            key,
            |v| (v - seed).abs() <= band,
            |lo, hi| lo >= seed - band && hi <= seed + band,
        )
    }

    /// Holds when `a` exceeds `b` by more than `margin` (replicated: the whole 95% interval of
    /// the paired difference `a - b`).
    pub fn exceeds(&self, what: &str, a: (&str, &str), b: (&str, &str), margin: f64) -> Check {
        let test = if margin == 0.0 {
            format!("{what}: {} above {}", a.0, b.0)
        } else {
            format!("{what}: {} above {} by more than {}", a.0, b.0, num(margin))
        };
        self.two(
            test,
            what,
            a,
            b,
            ("difference", |x, y| x - y),
            |x, y| x > y + margin,
            |lo, _| lo > margin,
        )
    }

    /// Holds when `a` is at most `margin` above `b` ("similar, or lower"; replicated: the whole
    /// 95% interval of the paired difference `a - b`).
    pub fn not_above(&self, what: &str, a: (&str, &str), b: (&str, &str), margin: f64) -> Check {
        self.two(
            format!("{what}: {} at most {} above {}", a.0, num(margin), b.0),
            what,
            a,
            b,
            ("difference", |x, y| x - y),
            |x, y| x <= y + margin,
            |_, hi| hi <= margin,
        )
    }

    /// Holds when `a >= factor * b` (e.g. a filter's score at least 90% of the top one's;
    /// replicated: the whole 95% interval of the paired `a - factor b`).
    pub fn at_least_times(&self, what: &str, a: (&str, &str), b: (&str, &str), factor: f64) -> Check {
        let label = format!("{} - {} x {}", a.0, num(factor), b.0);
        self.two(
            format!("{what}: {} at least {} x {}", a.0, num(factor), b.0),
            what,
            a,
            b,
            (&label, move |x, y| x - factor * y),
            move |x, y| x >= factor * y,
            |lo, _| lo >= 0.0,
        )
    }

    /// Holds when `a` and `b` differ by at most `margin` (replicated: the whole 95% interval of
    /// the paired difference within `margin` of zero).
    pub fn similar(&self, what: &str, a: (&str, &str), b: (&str, &str), margin: f64) -> Check {
        self.two(
            format!("{what}: {} within {} of {}", a.0, num(margin), b.0),
            what,
            a,
            b,
            ("difference", |x, y| x - y),
            |x, y| (x - y).abs() <= margin,
            |lo, hi| lo >= -margin && hi <= margin,
        )
    }

    /// A check of one metric: `point` on its value, or, replicated, `interval` on the 95%
    /// interval of its mean (untested with fewer than two seeds giving a value).
    fn one(
        &self,
        test: String,
        what: &str,
        key: &str,
        point: impl Fn(f64) -> bool,
        interval: impl Fn(f64, f64) -> bool,
    ) -> Check {
        match self.sample(key) {
            Sample::Point(v) => Check::new(test, fmt(what, v), v.map(point)),
            Sample::Seeds(_, values) => {
                let stats = replicate_stats(values).filter(|s| s.n >= 2);
                let holds = stats.map(|s| {
                    let (lo, hi) = s.interval_95();
                    interval(lo, hi)
                });
                let n = stats.map(|s| format!(" over {} seeds", s.n)).unwrap_or_default();
                Check::new(test, format!("{what} {}{n}", stats_text(stats)), holds)
            }
        }
    }

    /// A check of two metrics: `point` on their values, or, when either is replicated,
    /// `interval` on the 95% interval of `difference.1(a_s, b_s)` over the seeds `s` that give
    /// both (a metric that is not replicated counts as the same in every seed).
    fn two(
        &self,
        test: String,
        what: &str,
        a: (&str, &str),
        b: (&str, &str),
        difference: (&str, impl Fn(f64, f64) -> f64),
        point: impl Fn(f64, f64) -> bool,
        interval: impl Fn(f64, f64) -> bool,
    ) -> Check {
        let (sa, sb) = (self.sample(a.1), self.sample(b.1));
        let Some((xa, xb)) = pair_seeds(&sa, &sb) else {
            let (va, vb) = (point_of(&sa), point_of(&sb));
            return Check::new(
                test,
                pair(what, a.0, va, b.0, vb),
                both(va, vb).map(|(x, y)| point(x, y)),
            );
        };
        let d = paired_stats(&xa, &xb, &difference.1).filter(|d| d.n >= 2);
        let prefix = if what.is_empty() {
            String::new()
        } else {
            format!("{what}: ")
        };
        let ours = format!(
            "{prefix}{} {} vs {} {}; paired {} {}{}",
            a.0,
            stats_text(replicate_stats(&xa)),
            b.0,
            stats_text(replicate_stats(&xb)),
            difference.0,
            stats_text(d),
            d.map(|d| format!(" over {} seeds", d.n)).unwrap_or_default()
        );
        let holds = d.map(|d| {
            let (lo, hi) = d.interval_95();
            interval(lo, hi)
        });
        Check::new(test, ours, holds)
    }
}

/// The key of a replicated metric as the scorecard lists it: `<id>-seeds/<metric>`.
fn replicated_key(key: &str) -> String {
    match key.split_once('/') {
        Some((id, metric)) => format!("{}/{metric}", crate::replicates::replicates_name(id)),
        None => key.to_string(),
    }
}

fn point_of(s: &Sample) -> Option<f64> {
    match s {
        Sample::Point(v) => *v,
        Sample::Seeds(_, values) => replicate_stats(values).map(|s| s.mean),
    }
}

/// Values per seed (`None` where a seed gives none).
type SeedValues = Vec<Option<f64>>;

/// Two metrics' values paired by seed, when either is replicated.
fn pair_seeds(a: &Sample, b: &Sample) -> Option<(SeedValues, SeedValues)> {
    match (a, b) {
        (Sample::Point(_), Sample::Point(_)) => None,
        (Sample::Seeds(_, va), Sample::Point(p)) => Some((va.to_vec(), vec![*p; va.len()])),
        (Sample::Point(p), Sample::Seeds(_, vb)) => Some((vec![*p; vb.len()], vb.to_vec())),
        (Sample::Seeds(sa, va), Sample::Seeds(sb, vb)) => {
            let mut xa = Vec::new();
            let mut xb = Vec::new();
            for (k, seed) in sa.iter().enumerate() {
                if let Some(j) = sb.iter().position(|s| s == seed) {
                    xa.push(va[k]);
                    xb.push(vb[j]);
                }
            }
            Some((xa, xb))
        }
    }
}

/// A replicated value as `mean [low, high]` (its 95% interval).
fn stats_text(s: Option<ReplicateStats>) -> String {
    match s {
        None => "n/a".into(),
        Some(s) if s.n < 2 => format!("{} (1 seed)", num(s.mean)),
        Some(s) => {
            let (lo, hi) = s.interval_95();
            format!("{} [{}, {}]", num(s.mean), num(lo), num(hi))
        }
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

    fn replicated(metrics: &[(&str, [Option<f64>; 4])]) -> Evidence {
        let mut s = Summary::default();
        for (m, _) in metrics {
            s.push(
                m,
                Some(0.0),
                None,
                "",
                "a single seed's value, which replicates replace",
            );
        }
        Evidence::from_summaries([("x".to_string(), s)].into_iter().collect()).with_replicates(PerSeed {
            of: "x".into(),
            seeds: vec![1, 2, 3, 4],
            metrics: metrics.iter().map(|(m, v)| (m.to_string(), v.to_vec())).collect(),
        })
    }

    /// Property: with replicates, a comparison holds only where the seeds decide it: a higher
    /// mean is not enough when the seeds swap the order (the paired interval holds zero), a
    /// constant shift is enough however noisy the seeds; a metric against a number needs its
    /// whole interval on the claimed side; the keys read name the replicates folder.
    #[test]
    fn replicated_checks_need_the_seeds_to_decide() {
        let ev = replicated(&[
            ("a", [Some(0.9), Some(0.2), Some(0.8), Some(0.3)]),
            ("b", [Some(0.1), Some(0.6), Some(0.2), Some(0.5)]),
            ("c", [Some(0.91), Some(0.21), Some(0.81), Some(0.31)]),
            ("e", [None, None, None, None]),
            ("f", [None, Some(2.0), None, None]),
        ]);
        // a's mean (0.55) is above b's (0.35), but the seeds swap them.
        assert_eq!(ev.exceeds("", ("a", "x/a"), ("b", "x/b"), 0.0).holds, Some(false));
        assert_eq!(
            ev.not_above("", ("b", "x/b"), ("a", "x/a"), 0.0).holds,
            Some(false)
        );
        // c is a plus 0.01 in every seed.
        assert_eq!(ev.exceeds("", ("c", "x/c"), ("a", "x/a"), 0.0).holds, Some(true));
        assert_eq!(
            ev.exceeds("", ("c", "x/c"), ("a", "x/a"), 0.02).holds,
            Some(false)
        );
        assert_eq!(ev.similar("", ("c", "x/c"), ("a", "x/a"), 0.02).holds, Some(true));
        assert_eq!(
            ev.at_least_times("", ("c", "x/c"), ("a", "x/a"), 1.0).holds,
            Some(true)
        );
        // a's 95% interval is 0.55 +- 0.56.
        assert_eq!(ev.below("a", "x/a", 1.5).holds, Some(true));
        assert_eq!(ev.below("a", "x/a", 0.6).holds, Some(false));
        assert_eq!(ev.above("a", "x/a", 0.5).holds, Some(false));
        assert!((ev.value("x/a").unwrap_or(0.0) - 0.55).abs() < 1e-12);
        // Never crossed in any seed, crossed in one, and a metric no seed has.
        assert_eq!(ev.never("e", "x/e").holds, Some(true));
        assert_eq!(ev.never("f", "x/f").holds, Some(false));
        assert_eq!(ev.below("e", "x/e", 1.0).holds, None);
        assert_eq!(ev.below("f", "x/f", 3.0).holds, None, "one seed bounds nothing");
        let read = ev.take_read();
        assert!(read.iter().all(|k| k.starts_with("x-seeds/")), "{read:?}");
    }

    /// Property: a threshold that was never crossed fails a claim that it was crossed near some
    /// visibility (a single run, or any seed of replicates), while a missing metric stays
    /// untested and a crossing passes through to the inner check.
    #[test]
    fn a_crossing_that_never_happened_fails() {
        let ev = evidence(&[("a", Some(4.2)), ("e", None)]);
        let near = |key: &'static str| move |ev: &Evidence| ev.near_factor("v", key, 4.0, 1.25);
        assert_eq!(ev.crossed("v", "x/a", near("x/a")).holds, Some(true));
        let never = ev.crossed("v", "x/e", near("x/e"));
        assert_eq!(never.holds, Some(false));
        assert_eq!(never.ours, "v: never");
        assert_eq!(never.test, ev.near_factor("v", "x/e", 4.0, 1.25).test);
        assert_eq!(ev.crossed("v", "x/z", near("x/z")).holds, None);
        let ev = replicated(&[
            ("a", [Some(4.0), Some(4.1), Some(3.9), Some(4.0)]),
            ("f", [Some(4.0), None, Some(4.1), Some(3.9)]),
        ]);
        assert_eq!(ev.crossed("v", "x/a", near("x/a")).holds, Some(true));
        let some_never = ev.crossed("v", "x/f", near("x/f"));
        assert_eq!(some_never.holds, Some(false));
        assert_eq!(some_never.ours, "v: never, in 1 of 4 seeds");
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
