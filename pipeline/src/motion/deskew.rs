//! Motion correction of a spinning LIDAR's cloud.

use super::PoseStream;
use crate::{LidarPoint, PointCloud};
use nalgebra::{Isometry3, Point3};

/// How the returns of a moving sensor are placed in the world.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Deskew {
    /// Each return by the pose at its own beam time (motion corrected).
    PerBeam,
    /// Every return by the one pose at this time, s (no correction: the cloud is
    /// motion-distorted as a driver that stamps a whole sweep with one pose leaves it).
    Single(f64),
}

/// A moving sensor's cloud in the world, with each return's emitter position (the free-space
/// ray of a return starts at its own emitter, not at one origin).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MovingCloud {
    /// The returns in the world frame; `origin` is the emitter at the cloud's middle time.
    pub cloud: PointCloud,
    /// Per return: the emitter in the world frame.
    pub origins: Vec<Point3<f64>>,
}

/// Places a cloud recorded in the platform's base frame (`cloud_in_base`: positions and
/// emitter origin in the base frame, beam times in `time_s`) in the world by `poses`
/// (`world_from_base`), per beam or with one pose (section 5.2's motion effects).
///
/// ```
/// use nalgebra::{Isometry3, Point3, Vector3};
/// use pipeline::motion::{Deskew, PoseStream, deskew};
/// use pipeline::{LidarPoint, PointCloud, ReturnLabel};
/// // A platform driving along +x at 1 m/s sees a wall point 2 m ahead at t = 0 and, 1 m
/// // closer, the same wall point at t = 1.
/// let poses = PoseStream::new(vec![
///     (0.0, Isometry3::identity()),
///     (1.0, Isometry3::translation(1.0, 0.0, 0.0)),
/// ]).unwrap();
/// let p = |x: f64, t: f64| LidarPoint { position: [x, 0.0, 0.0].into(), range_m: x, intensity: 1.0,
///     echo: 0, scan: 0, beam: 0, time_s: t, label: ReturnLabel::Unknown };
/// let cloud = PointCloud { points: vec![p(2.0, 0.0), p(1.0, 1.0)], origin: Point3::origin() };
/// let fixed = deskew(&cloud, &poses, Deskew::PerBeam);
/// assert_eq!(fixed.cloud.points[0].position, fixed.cloud.points[1].position);
/// assert_eq!(fixed.origins[1], Point3::new(1.0, 0.0, 0.0));
/// let smeared = deskew(&cloud, &poses, Deskew::Single(0.0));
/// assert_eq!(smeared.cloud.points[1].position, Point3::new(1.0, 0.0, 0.0));
/// ```
pub fn deskew(cloud_in_base: &PointCloud, poses: &PoseStream, mode: Deskew) -> MovingCloud {
    let o = cloud_in_base.origin;
    let place = |world_from_base: &Isometry3<f64>, p: &LidarPoint| -> (LidarPoint, Point3<f64>) {
        (
            LidarPoint {
                position: world_from_base * p.position,
                ..*p
            },
            world_from_base * o,
        )
    };
    let (points, origins): (Vec<LidarPoint>, Vec<Point3<f64>>) = match mode {
        Deskew::PerBeam => cloud_in_base
            .points
            .iter()
            .map(|p| place(&poses.at(p.time_s), p))
            .unzip(),
        Deskew::Single(t) => {
            let pose = poses.at(t);
            cloud_in_base.points.iter().map(|p| place(&pose, p)).unzip()
        }
    };
    let t_mid = match mode {
        Deskew::Single(t) => t,
        Deskew::PerBeam => {
            let (lo, hi) = cloud_in_base
                .points
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                    (a.min(p.time_s), b.max(p.time_s))
                });
            if lo.is_finite() {
                0.5 * (lo + hi)
            } else {
                poses.span().0
            }
        }
    };
    MovingCloud {
        cloud: PointCloud {
            points,
            origin: poses.at(t_mid) * o,
        },
        origins,
    }
}
