//! Wall-clock time per stage of a run, for the log (never for results: it varies between
//! runs and machines).

use std::time::Instant;

/// Seconds spent per named stage, in the order the stages first ran.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Stages(Vec<(&'static str, f64)>);

impl Stages {
    /// No stage timed yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// Runs `f`, adding its wall-clock time to `stage`.
    ///
    /// ```
    /// let mut stages = eval::harness::Stages::new();
    /// let x = stages.time("sum", || (1..=10).sum::<u32>());
    /// assert_eq!(x, 55);
    /// assert_eq!(stages.entries()[0].0, "sum");
    /// ```
    pub fn time<T>(&mut self, stage: &'static str, f: impl FnOnce() -> T) -> T {
        let started = Instant::now();
        let value = f();
        self.add(stage, started.elapsed().as_secs_f64());
        value
    }

    /// Adds `seconds` to `stage`.
    pub fn add(&mut self, stage: &'static str, seconds: f64) {
        match self.0.iter_mut().find(|(n, _)| *n == stage) {
            Some(e) => e.1 += seconds,
            None => self.0.push((stage, seconds)),
        }
    }

    /// Every stage with its seconds.
    pub fn entries(&self) -> &[(&'static str, f64)] {
        &self.0
    }

    /// Prints the stages to stderr as one line, `id: total s in all: stage s, ...`.
    pub fn log(&self, id: &str, started: Instant) {
        let parts: Vec<String> = self.0.iter().map(|(n, s)| format!("{n} {s:.1} s")).collect();
        eprintln!(
            "{id}: {:.1} s in all: {}",
            started.elapsed().as_secs_f64(),
            parts.join(", ")
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Property: time adds up per stage and keeps the order in which stages first ran.
    #[test]
    fn stages_accumulate_in_order() {
        let mut s = Stages::new();
        s.add("b", 1.0);
        s.add("a", 2.0);
        s.add("b", 0.5);
        assert_eq!(s.entries(), &[("b", 1.5), ("a", 2.0)]);
    }
}
