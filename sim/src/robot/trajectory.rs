//! A platform's pose over time.

use crate::RigidTransform;

/// `world_from_base` sampled at increasing times (every physics step), interpolated linearly
/// in position and by spherical interpolation in rotation between samples, held before the
/// first and after the last.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Trajectory {
    /// The samples: (time s, `world_from_base`).
    pub samples: Vec<(f64, RigidTransform)>,
}

impl Trajectory {
    /// The pose at time `t`: exactly the sample's pose at a sample time.
    ///
    /// ```
    /// use glam::DVec3;
    /// use sim::RigidTransform;
    /// use sim::robot::Trajectory;
    /// let path = Trajectory { samples: vec![
    ///     (0.0, RigidTransform::IDENTITY),
    ///     (1.0, RigidTransform::from_translation(DVec3::new(0.5, 0.0, 0.0))),
    /// ] };
    /// assert!((path.world_from_base(0.5).translation.x - 0.25).abs() < 1e-12);
    /// assert_eq!(path.world_from_base(1.0), path.samples[1].1);
    /// ```
    pub fn world_from_base(&self, t: f64) -> RigidTransform {
        use pipeline::motion::{Bracket, bracket};
        let s = &self.samples;
        match bracket(s, t) {
            None => RigidTransform::IDENTITY,
            Some(Bracket::At(k)) => s[k].1,
            Some(Bracket::Between(k, u)) => {
                let (a, b) = (s[k].1, s[k + 1].1);
                RigidTransform::new(
                    a.rotation.slerp(b.rotation, u).normalize(),
                    a.translation.lerp(b.translation, u),
                )
            }
        }
    }

    /// Length of the path in the floor plane, m.
    pub fn path_length_m(&self) -> f64 {
        self.samples
            .windows(2)
            .map(|w| (w[1].1.translation - w[0].1.translation).truncate().length())
            .sum()
    }

    /// The time span, s (`(0, 0)` when empty).
    pub fn span(&self) -> (f64, f64) {
        match (self.samples.first(), self.samples.last()) {
            (Some(a), Some(b)) => (a.0, b.0),
            _ => (0.0, 0.0),
        }
    }

    /// The same poses as the pipeline's pose stream (what a robot's localisation hands the
    /// perception system).
    pub fn to_pose_stream(&self) -> Result<pipeline::motion::PoseStream, pipeline::PipelineError> {
        pipeline::motion::PoseStream::new(self.samples.iter().map(|(t, p)| (*t, p.to_isometry())).collect())
    }
}
