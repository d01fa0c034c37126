//! Timed poses of a moving platform, interpolated between samples.

use crate::PipelineError;
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};
use std::io::{BufRead, Write};
use std::path::Path;

/// The most samples a pose file may hold (a 1 kHz stream over 2.7 hours).
pub const MAX_POSES: usize = 10_000_000;

/// The CSV header of a pose file: time, position and unit quaternion of `world_from_base`.
const HEADER: &str = "t_s,x_m,y_m,z_m,qw,qx,qy,qz";

/// Where a time falls among samples at increasing times.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Bracket {
    /// On sample `k` (at its time, or held before the first or after the last).
    At(usize),
    /// Between samples `k` and `k + 1`, at weight `u` in (0, 1) toward `k + 1`.
    Between(usize, f64),
}

/// Where `t` falls among `samples` (times increasing); `None` when there are none.
pub fn bracket<T>(samples: &[(f64, T)], t: f64) -> Option<Bracket> {
    if samples.is_empty() {
        return None;
    }
    let k = samples.partition_point(|(ts, _)| *ts <= t);
    Some(if k == 0 {
        Bracket::At(0)
    } else if k == samples.len() || t == samples[k - 1].0 {
        Bracket::At(k - 1)
    } else {
        Bracket::Between(k - 1, (t - samples[k - 1].0) / (samples[k].0 - samples[k - 1].0))
    })
}

/// `world_from_base` sampled at increasing times, interpolated linearly in position and by
/// spherical linear interpolation in rotation; held constant before the first and after the
/// last sample.
///
/// ```
/// use nalgebra::{Isometry3, Vector3};
/// use pipeline::motion::PoseStream;
/// let poses = PoseStream::new(vec![
///     (0.0, Isometry3::translation(0.0, 0.0, 0.0)),
///     (2.0, Isometry3::new(Vector3::new(1.0, 0.0, 0.0), Vector3::new(0.0, 0.0, 1.0))),
/// ]).unwrap();
/// let mid = poses.at(1.0);
/// assert!((mid.translation.vector.x - 0.5).abs() < 1e-12);
/// assert!((mid.rotation.angle() - 0.5).abs() < 1e-12);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct PoseStream {
    samples: Vec<(f64, Isometry3<f64>)>,
}

impl PoseStream {
    /// A stream from `(time, world_from_base)` samples; times must be finite and strictly
    /// increasing, poses finite.
    pub fn new(samples: Vec<(f64, Isometry3<f64>)>) -> Result<Self, PipelineError> {
        if samples.is_empty() {
            return Err(PipelineError::invalid("poses", 0, "needs at least one pose"));
        }
        for (k, (t, pose)) in samples.iter().enumerate() {
            let finite = pose.translation.vector.iter().all(|v| v.is_finite())
                && pose.rotation.coords.iter().all(|v| v.is_finite());
            if !t.is_finite() || !finite {
                return Err(PipelineError::invalid(
                    &format!("poses[{k}]"),
                    format!("t {t}, {pose:?}"),
                    "time and pose must be finite",
                ));
            }
            if k > 0 && *t <= samples[k - 1].0 {
                return Err(PipelineError::invalid(
                    &format!("poses[{k}].t_s"),
                    t,
                    "times must increase strictly",
                ));
            }
        }
        Ok(Self { samples })
    }

    /// The samples.
    pub fn samples(&self) -> &[(f64, Isometry3<f64>)] {
        &self.samples
    }

    /// The time span covered, s.
    pub fn span(&self) -> (f64, f64) {
        (self.samples[0].0, self.samples[self.samples.len() - 1].0)
    }

    /// `world_from_base` at time `t`: exactly a sample's pose at its time.
    pub fn at(&self, t: f64) -> Isometry3<f64> {
        let s = &self.samples;
        match bracket(s, t) {
            None => Isometry3::identity(),
            Some(Bracket::At(k)) => s[k].1,
            Some(Bracket::Between(k, u)) => {
                let (a, b) = (s[k].1, s[k + 1].1);
                let translation = a.translation.vector.lerp(&b.translation.vector, u);
                let rotation = a.rotation.try_slerp(&b.rotation, u, 1e-12).unwrap_or(a.rotation);
                Isometry3::from_parts(Translation3::from(translation), rotation)
            }
        }
    }

    /// Writes the stream as CSV (`t_s,x_m,y_m,z_m,qw,qx,qy,qz`).
    pub fn save(&self, path: &Path) -> Result<(), PipelineError> {
        let mut out = String::with_capacity(64 * self.samples.len() + 32);
        out.push_str(HEADER);
        out.push('\n');
        for (t, p) in &self.samples {
            let (v, q) = (p.translation.vector, p.rotation.quaternion());
            out.push_str(&format!(
                "{t},{},{},{},{},{},{},{}\n",
                v.x, v.y, v.z, q.w, q.i, q.j, q.k
            ));
        }
        let mut f = std::fs::File::create(path).map_err(|e| PipelineError::file(path, e))?;
        f.write_all(out.as_bytes())
            .map_err(|e| PipelineError::file(path, e))
    }

    /// Reads a pose CSV written by [`PoseStream::save`] (header `t_s,x_m,y_m,z_m,qw,qx,qy,qz`;
    /// the quaternion is normalised). Errors name the file, line and field.
    pub fn load(path: &Path) -> Result<Self, PipelineError> {
        let file = std::fs::File::open(path).map_err(|e| PipelineError::file(path, e))?;
        let mut lines = std::io::BufReader::new(file).lines();
        let bad = |line: usize, what: String| PipelineError::file(path, format!("line {line}: {what}"));
        let header = lines
            .next()
            .transpose()
            .map_err(|e| PipelineError::file(path, e))?
            .unwrap_or_default();
        if header.trim() != HEADER {
            return Err(bad(1, format!("header '{}' is not '{HEADER}'", header.trim())));
        }
        let mut samples = Vec::new();
        for (k, line) in lines.enumerate() {
            let n = k + 2;
            let line = line.map_err(|e| PipelineError::file(path, e))?;
            if line.trim().is_empty() {
                continue;
            }
            if samples.len() == MAX_POSES {
                return Err(bad(n, format!("more than {MAX_POSES} poses")));
            }
            let names = HEADER.split(',').collect::<Vec<_>>();
            let mut v = [0.0; 8];
            let fields: Vec<&str> = line.split(',').collect();
            if fields.len() != 8 {
                return Err(bad(n, format!("{} fields, expected 8", fields.len())));
            }
            for (a, f) in fields.iter().enumerate() {
                v[a] = f
                    .trim()
                    .parse::<f64>()
                    .ok()
                    .filter(|x| x.is_finite())
                    .ok_or_else(|| bad(n, format!("{} '{}' is not a finite number", names[a], f.trim())))?;
            }
            let q = Quaternion::new(v[4], v[5], v[6], v[7]);
            if q.norm() < 1e-9 {
                return Err(bad(n, "the quaternion is zero".to_string()));
            }
            let pose = Isometry3::from_parts(
                Translation3::new(v[1], v[2], v[3]),
                UnitQuaternion::from_quaternion(q),
            );
            samples.push((v[0], pose));
        }
        Self::new(samples).map_err(|e| PipelineError::file(path, e))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    fn stream() -> PoseStream {
        PoseStream::new(
            (0..5)
                .map(|k| {
                    let t = k as f64 * 0.25;
                    (
                        t,
                        Isometry3::new(Vector3::new(t, 0.1 * t * t, 0.0), Vector3::new(0.0, 0.0, 0.3 * t)),
                    )
                })
                .collect(),
        )
        .unwrap()
    }

    /// Interpolation is exact at the sample times and holds the ends outside the span.
    #[test]
    fn exact_at_samples() {
        let s = stream();
        for (t, p) in s.samples() {
            assert_eq!(s.at(*t), *p);
        }
        assert_eq!(s.at(-1.0), s.samples()[0].1);
        assert_eq!(s.at(9.0), s.samples()[4].1);
    }

    /// A stream saved and loaded is the same stream; bad files are named with line and field.
    #[test]
    fn round_trip_and_errors() {
        let dir = std::env::temp_dir().join(format!("smokebench-poses-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("poses.csv");
        let s = stream();
        s.save(&p).unwrap();
        let back = PoseStream::load(&p).unwrap();
        for ((ta, a), (tb, b)) in s.samples().iter().zip(back.samples()) {
            assert_eq!(ta, tb);
            assert!((a.translation.vector - b.translation.vector).norm() < 1e-12);
            assert!(a.rotation.angle_to(&b.rotation) < 1e-9);
        }
        std::fs::write(&p, format!("{HEADER}\n0,0,0,0,1,0,0,0\n1,0,NaN,0,1,0,0,0\n")).unwrap();
        let e = PoseStream::load(&p).unwrap_err().to_string();
        assert!(e.contains("poses.csv: line 3") && e.contains("y_m"), "{e}");
        std::fs::write(&p, format!("{HEADER}\n1,0,0,0,1,0,0,0\n0,0,0,0,1,0,0,0\n")).unwrap();
        let e = PoseStream::load(&p).unwrap_err().to_string();
        assert!(e.contains("increase"), "{e}");
        std::fs::remove_dir_all(&dir).ok();
    }
}
