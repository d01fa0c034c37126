//! Piecewise-linear histories of a quantity over time (visibility, mass concentration,
//! temperature), read from two-column CSV files.

use crate::SimError;

/// What the values of a timeline file may be (its times are any finite increasing numbers).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ValueBound {
    /// Any finite value.
    Any,
    /// At least this value (a concentration or scale: 0).
    AtLeast(f64),
    /// Strictly above this value (a visibility: 0; a temperature in C: -273.15).
    Above(f64),
}

impl ValueBound {
    /// Why `v` is outside the bound, if it is.
    pub fn refuses(self, v: f64) -> Option<String> {
        match self {
            Self::Any => None,
            Self::AtLeast(lo) => (v < lo).then(|| format!("must be at least {lo}")),
            Self::Above(lo) => (v <= lo).then(|| format!("must be above {lo}")),
        }
    }
}

/// A quantity known at increasing times and interpolated linearly between them; held
/// constant before the first and after the last point.
///
/// ```
/// use sim::Timeline;
/// let csv = "t_s,visibility_m\n0,30\n60,1\n# a comment\n120,2\n";
/// let (timeline, column) = Timeline::parse_csv(csv, "vis.csv").unwrap();
/// assert_eq!(column, "visibility_m");
/// assert_eq!(timeline.value_at(30.0), 15.5);
/// assert_eq!(timeline.value_at(-5.0), 30.0);
/// assert_eq!(timeline.value_at(500.0), 2.0);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Timeline {
    times: Vec<f64>,
    values: Vec<f64>,
}

impl Timeline {
    /// A quantity that never changes.
    pub fn constant(value: f64) -> Self {
        Self {
            times: vec![0.0],
            values: vec![value],
        }
    }

    /// From (time, value) points; times must be finite and strictly increasing, values finite.
    pub fn from_points(points: &[(f64, f64)]) -> Result<Self, SimError> {
        if points.is_empty() {
            return Err(SimError::invalid("timeline", "[]", "needs at least one point"));
        }
        for (k, &(t, v)) in points.iter().enumerate() {
            if !t.is_finite() || !v.is_finite() {
                return Err(SimError::invalid(
                    format!("timeline point {k}"),
                    format!("({t}, {v})"),
                    "time and value must be finite",
                ));
            }
            if k > 0 && t <= points[k - 1].0 {
                return Err(SimError::invalid(
                    format!("timeline point {k}"),
                    t,
                    "times must increase strictly",
                ));
            }
        }
        Ok(Self {
            times: points.iter().map(|p| p.0).collect(),
            values: points.iter().map(|p| p.1).collect(),
        })
    }

    /// Parses a CSV with a header line `<time column>,<value column>` (time in seconds), then
    /// one `time,value` row per line. Blank lines and lines starting with `#` are skipped.
    /// Returns the timeline and the name of its value column. Errors name the source and line.
    pub fn parse_csv(text: &str, source_name: &str) -> Result<(Self, String), SimError> {
        Self::parse_csv_within(text, source_name, ValueBound::Any)
    }

    /// [`Timeline::parse_csv`], with every value also held to `bound`: a value outside it is
    /// refused naming the source, its line and the column.
    pub fn parse_csv_within(
        text: &str,
        source_name: &str,
        bound: ValueBound,
    ) -> Result<(Self, String), SimError> {
        let err = |line: usize, message: String| SimError::DataFile {
            source_name: source_name.to_string(),
            line,
            message,
        };
        let mut header: Option<String> = None;
        let mut points: Vec<(f64, f64)> = Vec::new();
        for (line_no, fields) in csv_rows(text) {
            if fields.len() != 2 {
                return Err(err(
                    line_no,
                    format!("expected 2 comma-separated fields, found {}", fields.len()),
                ));
            }
            let Some(_) = &header else {
                if fields[0].parse::<f64>().is_ok() {
                    return Err(err(line_no, "missing header line (e.g. 't_s,value')".into()));
                }
                header = Some(fields[1].to_string());
                continue;
            };
            let column = header.as_deref().unwrap_or("value");
            let t: f64 = fields[0]
                .parse()
                .map_err(|_| err(line_no, format!("field t_s: '{}' is not a number", fields[0])))?;
            let v: f64 = fields[1].parse().map_err(|_| {
                err(
                    line_no,
                    format!("field {column}: '{}' is not a number", fields[1]),
                )
            })?;
            if !t.is_finite() || !v.is_finite() {
                return Err(err(
                    line_no,
                    format!("field {column}: values must be finite, got {t},{v}"),
                ));
            }
            if let Some(reason) = bound.refuses(v) {
                return Err(err(line_no, format!("field {column}: {v} {reason}")));
            }
            if let Some(&(prev, _)) = points.last()
                && t <= prev
            {
                return Err(err(
                    line_no,
                    format!("field t_s: {t} does not increase (previous {prev})"),
                ));
            }
            points.push((t, v));
        }
        let Some(column) = header else {
            return Err(err(1, "empty timeline".into()));
        };
        if points.is_empty() {
            return Err(err(1, "timeline has a header but no rows".into()));
        }
        Ok((Self::from_points(&points)?, column))
    }

    /// The value at time `t` (linear interpolation, clamped at both ends).
    pub fn value_at(&self, t: f64) -> f64 {
        let n = self.times.len();
        if n == 1 || t <= self.times[0] {
            return self.values[0];
        }
        if t >= self.times[n - 1] {
            return self.values[n - 1];
        }
        let i = self.times.partition_point(|&x| x <= t);
        let (t0, t1) = (self.times[i - 1], self.times[i]);
        let (v0, v1) = (self.values[i - 1], self.values[i]);
        v0 + (v1 - v0) * (t - t0) / (t1 - t0)
    }

    /// A new timeline with `f` applied to every value (same times).
    pub fn map(&self, f: impl Fn(f64) -> f64) -> Self {
        Self {
            times: self.times.clone(),
            values: self.values.iter().map(|&v| f(v)).collect(),
        }
    }

    /// The largest value.
    pub fn max_value(&self) -> f64 {
        self.values.iter().copied().fold(f64::NEG_INFINITY, f64::max)
    }

    /// The times of the points.
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// The values of the points.
    pub fn values(&self) -> &[f64] {
        &self.values
    }
}

/// The data rows of a small CSV text (a timeline or a voxel grid file): each line's 1-based
/// number and its comma-separated fields, trimmed; blank lines and `#` comments skipped.
pub(crate) fn csv_rows(text: &str) -> impl Iterator<Item = (usize, Vec<&str>)> {
    text.lines().enumerate().filter_map(|(k, raw)| {
        let line = raw.trim();
        (!line.is_empty() && !line.starts_with('#'))
            .then(|| (k + 1, line.split(',').map(str::trim).collect()))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Property: a value outside the file's bound is refused with its line and column; values
    /// at an inclusive bound pass, at an exclusive one they do not.
    #[test]
    fn values_outside_the_bound_name_their_line() {
        let text = "t_s,visibility_m\n0,1000\n60,-5\n";
        let e = Timeline::parse_csv_within(text, "v.csv", ValueBound::Above(0.0)).unwrap_err();
        assert_eq!(e.to_string(), "v.csv:3: field visibility_m: -5 must be above 0");
        assert!(Timeline::parse_csv_within(text, "v.csv", ValueBound::Any).is_ok());
        let zero = "t_s,scale\n0,0\n";
        assert!(Timeline::parse_csv_within(zero, "s.csv", ValueBound::AtLeast(0.0)).is_ok());
        assert!(Timeline::parse_csv_within(zero, "s.csv", ValueBound::Above(0.0)).is_err());
    }

    /// Property: malformed files are rejected with their line number.
    #[test]
    fn malformed_csv_names_the_line() {
        let e = Timeline::parse_csv("t_s,v\n0,1\n1,abc\n", "x.csv").unwrap_err();
        assert_eq!(e.to_string(), "x.csv:3: field v: 'abc' is not a number");
        let e = Timeline::parse_csv("t_s,v\n0,1\n0,2\n", "x.csv").unwrap_err();
        assert!(e.to_string().starts_with("x.csv:3: field t_s"), "{e}");
        let e = Timeline::parse_csv("0,1\n", "x.csv").unwrap_err();
        assert!(e.to_string().contains("missing header"), "{e}");
        let e = Timeline::parse_csv("t_s,v\n0,nan\n", "x.csv").unwrap_err();
        assert!(e.to_string().contains("finite"), "{e}");
    }
}
