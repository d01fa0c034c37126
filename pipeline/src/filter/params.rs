//! Parsing and validating filter parameters given as `key=value` text.

use super::StereoFilter;
use crate::PipelineError;

/// Largest count a filter parameter takes (iterations, passes, frames, frequencies): 5 times
/// the largest of table 6 (200 iterations), so that no parameter makes the work unbounded. It
/// was 50 times until fuzzing measured StereoAniDif at 6,200 iterations taking 1.6-1.8 s on a
/// 24 x 16 image (instrumented build; about 0.3 s of CPU in release): at 10,000 a VGA frame
/// took minutes.
pub const MAX_COUNT: usize = 1_000;

/// Largest window a filter parameter takes, px (table 6's largest is an 80 px search area).
pub const MAX_WINDOW: usize = 255;

/// The range `[lo, hi]` in words, without printing the extremes of `f64` digit by digit
/// (`f64::MAX` as an upper end means none, `f64::MIN_POSITIVE` as a lower end means > 0).
fn range_text(lo: f64, hi: f64) -> String {
    match (lo == f64::MIN_POSITIVE, hi == f64::MAX) {
        (true, true) => "must be > 0".into(),
        (true, false) => format!("must be > 0 and at most {hi}"),
        (false, true) => format!("must be at least {lo}"),
        (false, false) => format!("must lie in [{lo}, {hi}]"),
    }
}

/// A parameter of a filter, as `smokebench filter --list` shows it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParamInfo {
    /// Key: the snake_case of the seed's table 6 name.
    pub key: &'static str,
    /// The values of table 6 (text).
    pub table6: &'static str,
    /// The default (the seed's top overall setting, table 17 or 19, where it gives one).
    pub default: &'static str,
}

/// A filter's name, description and parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FilterInfo {
    /// The seed's function name, e.g. `StereoWienF`.
    pub name: &'static str,
    /// One line.
    pub description: &'static str,
    /// Parameters.
    pub params: &'static [ParamInfo],
    /// Frames of history used (1 for spatial filters).
    pub temporal: bool,
}

/// `key=value` parameters being read by a filter's constructor; keys not read are reported
/// as unknown by [`Params::finish`].
#[derive(Clone, Debug)]
pub struct Params {
    filter: &'static str,
    entries: Vec<(String, String, bool)>,
    known: Vec<&'static str>,
}

impl Params {
    /// The parameters of `filter`.
    pub fn new(filter: &'static str, pairs: &[(String, String)]) -> Self {
        Self {
            filter,
            entries: pairs
                .iter()
                .map(|(k, v)| (k.trim().to_string(), v.trim().to_string(), false))
                .collect(),
            known: Vec::new(),
        }
    }

    fn raw(&mut self, key: &'static str) -> Option<String> {
        self.known.push(key);
        let mut found = None;
        for e in self.entries.iter_mut().filter(|e| e.0 == key) {
            e.2 = true;
            found = Some(e.1.clone());
        }
        found
    }

    fn invalid(&self, key: &str, value: &str, reason: &str) -> PipelineError {
        PipelineError::invalid(&format!("{}.{key}", self.filter), value, reason)
    }

    /// A number.
    pub fn f64(&mut self, key: &'static str, default: f64) -> Result<f64, PipelineError> {
        match self.raw(key) {
            None => Ok(default),
            Some(v) => v
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| self.invalid(key, &v, "is not a finite number")),
        }
    }

    /// A number in `[lo, hi]`.
    pub fn f64_in(
        &mut self,
        key: &'static str,
        default: f64,
        lo: f64,
        hi: f64,
    ) -> Result<f64, PipelineError> {
        let x = self.f64(key, default)?;
        if x < lo || x > hi {
            return Err(self.invalid(key, &x.to_string(), &range_text(lo, hi)));
        }
        Ok(x)
    }

    /// A whole number `>= min` and at most [`MAX_COUNT`] (a count of iterations, passes,
    /// frames or frequencies: the bound keeps the work finite).
    pub fn usize_min(
        &mut self,
        key: &'static str,
        default: usize,
        min: usize,
    ) -> Result<usize, PipelineError> {
        self.usize_in(key, default, min, MAX_COUNT, "table 6's largest count is 200")
    }

    /// A whole number in `[min, max]`.
    fn usize_in(
        &mut self,
        key: &'static str,
        default: usize,
        min: usize,
        max: usize,
        why: &str,
    ) -> Result<usize, PipelineError> {
        let x = match self.raw(key) {
            None => default,
            Some(v) => v
                .parse::<usize>()
                .map_err(|_| self.invalid(key, &v, "is not a whole number"))?,
        };
        if x < min {
            return Err(self.invalid(key, &x.to_string(), &format!("must be at least {min}")));
        }
        if x > max {
            return Err(self.invalid(
                key,
                &x.to_string(),
                &format!("must be at most {max} (a bound on the work; {why})"),
            ));
        }
        Ok(x)
    }

    /// A window size in pixels, `>= min` and at most [`MAX_WINDOW`].
    pub fn window(&mut self, key: &'static str, default: usize, min: usize) -> Result<usize, PipelineError> {
        self.usize_in(key, default, min, MAX_WINDOW, "table 6's largest window is 80 px")
    }

    /// An odd whole number `>= min` and at most [`MAX_WINDOW`] (a symmetric window).
    pub fn odd(&mut self, key: &'static str, default: usize, min: usize) -> Result<usize, PipelineError> {
        let x = self.window(key, default, min)?;
        if x % 2 == 0 {
            return Err(self.invalid(key, &x.to_string(), "must be odd (a symmetric window)"));
        }
        Ok(x)
    }

    /// One of `options` (case-insensitive); returns the option as spelled in `options`.
    pub fn choice(
        &mut self,
        key: &'static str,
        default: &'static str,
        options: &[&'static str],
    ) -> Result<&'static str, PipelineError> {
        match self.raw(key) {
            None => Ok(default),
            Some(v) => options
                .iter()
                .find(|o| o.eq_ignore_ascii_case(&v))
                .copied()
                .ok_or_else(|| self.invalid(key, &v, &format!("must be one of {}", options.join(", ")))),
        }
    }

    /// A flag: 0/1, false/true, off/on.
    pub fn flag(&mut self, key: &'static str, default: bool) -> Result<bool, PipelineError> {
        match self.raw(key) {
            None => Ok(default),
            Some(v) => match v.to_ascii_lowercase().as_str() {
                "1" | "true" | "on" => Ok(true),
                "0" | "false" | "off" => Ok(false),
                _ => Err(self.invalid(key, &v, "must be 0 or 1")),
            },
        }
    }

    /// Fails on any key the filter did not read.
    pub fn finish(self) -> Result<(), PipelineError> {
        if let Some(e) = self.entries.iter().find(|e| !e.2) {
            return Err(PipelineError::invalid(
                &format!("{}.{}", self.filter, e.0),
                &e.1,
                &format!("unknown parameter (known: {})", self.known.join(", ")),
            ));
        }
        Ok(())
    }

    /// The filter `name` of a family listed by `infos`, if it is one of them: `read` makes it
    /// from its parameters `pairs` (given the filter's name), then a key it did not read is
    /// refused ([`Params::finish`]). Every family's `build` is this with its own `read`.
    pub fn build_in(
        infos: &[FilterInfo],
        name: &str,
        pairs: &[(String, String)],
        read: impl FnOnce(&'static str, &mut Params) -> Result<Box<dyn StereoFilter>, PipelineError>,
    ) -> Option<Result<Box<dyn StereoFilter>, PipelineError>> {
        let info = infos.iter().find(|i| i.name == name)?;
        let mut p = Params::new(info.name, pairs);
        Some(read(info.name, &mut p).and_then(|f| p.finish().map(|_| f)))
    }
}

/// The averaging statistic of the seed's mean/median/mode filters.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// Arithmetic mean.
    Mean,
    /// Median (the lower middle value for an even count).
    Median,
    /// Most frequent value (the smallest of the most frequent, as MATLAB's `mode`).
    Mode,
}

impl Method {
    /// Reads parameter `method` (mean, median, mode).
    pub fn read(p: &mut Params, default: &'static str) -> Result<Self, PipelineError> {
        Ok(match p.choice("method", default, &["mean", "median", "mode"])? {
            "mean" => Method::Mean,
            "median" => Method::Median,
            _ => Method::Mode,
        })
    }

    /// The statistic of `values` (reordered in place; not empty).
    pub fn of(self, values: &mut [f32]) -> f32 {
        match self {
            Method::Mean => (values.iter().map(|&x| f64::from(x)).sum::<f64>() / values.len() as f64) as f32,
            Method::Median => {
                let mid = (values.len() - 1) / 2;
                let odd = values.len() % 2 == 1;
                let (_, m, above) = values.select_nth_unstable_by(mid, f32::total_cmp);
                if odd {
                    *m
                } else {
                    // MATLAB's median averages the two middle values.
                    let upper = above.iter().copied().fold(f32::INFINITY, f32::min);
                    0.5 * (*m + upper)
                }
            }
            Method::Mode => {
                values.sort_unstable_by(f32::total_cmp);
                let (mut best, mut best_n, mut k) = (values[0], 0usize, 0usize);
                while k < values.len() {
                    let mut j = k;
                    while j < values.len() && values[j] == values[k] {
                        j += 1;
                    }
                    if j - k > best_n {
                        best_n = j - k;
                        best = values[k];
                    }
                    k = j;
                }
                best
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Property: a range without an upper end is said in words, never as the 309 digits of
    /// `f64::MAX`; NaN and inf are refused as not finite.
    #[test]
    fn ranges_are_said_in_words() {
        let pairs = [("k".to_string(), "-1".to_string())];
        let mut p = Params::new("StereoAniDif", &pairs);
        let e = p
            .f64_in("k", 1.0, f64::MIN_POSITIVE, f64::MAX)
            .unwrap_err()
            .to_string();
        assert!(e.contains("must be > 0") && e.len() < 80, "{e}");
        let mut p = Params::new("F", &pairs);
        let e = p.f64_in("k", 1.0, 0.0, f64::MAX).unwrap_err().to_string();
        assert!(e.contains("must be at least 0") && e.len() < 80, "{e}");
        for bad in ["nan", "inf", "-inf"] {
            let pairs = [("k".to_string(), bad.to_string())];
            let mut p = Params::new("F", &pairs);
            let e = p.f64_in("k", 1.0, 0.0, 1.0).unwrap_err().to_string();
            assert!(e.contains("is not a finite number"), "{e}");
        }
    }
}
