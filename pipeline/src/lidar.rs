//! LIDAR data: returns with range, intensity and echo index, and point clouds.

use nalgebra::Point3;

/// What a return hit, for evaluation only (the perception pipeline never reads it). Recorded
/// data may carry hand labels; simulated data carries exact truth.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ReturnLabel {
    /// A solid surface, with the scene's object id.
    Surface(u32),
    /// Smoke (volume backscatter).
    Smoke,
    /// Not known.
    Unknown,
}

impl ReturnLabel {
    /// The integer stored in PLY files: the object id, -1 for smoke, -2 for unknown.
    pub fn code(self) -> i32 {
        match self {
            ReturnLabel::Surface(id) => id as i32,
            ReturnLabel::Smoke => -1,
            ReturnLabel::Unknown => -2,
        }
    }

    /// Inverse of [`ReturnLabel::code`].
    pub fn from_code(code: i32) -> Self {
        match code {
            c if c >= 0 => ReturnLabel::Surface(c as u32),
            -1 => ReturnLabel::Smoke,
            _ => ReturnLabel::Unknown,
        }
    }
}

/// One LIDAR return.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LidarPoint {
    /// Position in the cloud's frame, m.
    pub position: Point3<f64>,
    /// Measured range from the emitter, m.
    pub range_m: f64,
    /// Return intensity in sensor units.
    pub intensity: f32,
    /// Echo index along the beam, 0 = nearest.
    pub echo: u8,
    /// Scan number within the cloud.
    pub scan: u32,
    /// Beam number within the scan.
    pub beam: u32,
    /// When the beam was fired, s on the scene clock (0 where the source does not say): the
    /// time a moving sensor's pose is looked up at ([`crate::motion::deskew`]).
    pub time_s: f64,
    /// Evaluation-only label.
    pub label: ReturnLabel,
}

/// A set of LIDAR returns in one frame, with the emitter's position.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PointCloud {
    /// The returns.
    pub points: Vec<LidarPoint>,
    /// The emitter's origin in the cloud's frame (the rays start here), m.
    pub origin: Point3<f64>,
}

impl PointCloud {
    /// The cloud with one return per beam: the furthest (chapter 4 keeps "the furthest
    /// distance return ... when multiple returns were present", section 4.3.1.1). A beam is a
    /// run of consecutive points with the same scan and beam number.
    ///
    /// ```
    /// use pipeline::{LidarPoint, PointCloud, ReturnLabel};
    /// let p = |beam, range_m| LidarPoint { position: [range_m, 0.0, 0.0].into(), range_m, intensity: 1.0, echo: 0, scan: 0, beam, time_s: 0.0, label: ReturnLabel::Unknown };
    /// let cloud = PointCloud { points: vec![p(0, 1.0), p(0, 3.0), p(1, 2.0)], origin: [0.0; 3].into() };
    /// let f = cloud.furthest_per_beam();
    /// assert_eq!(f.points.iter().map(|p| p.range_m).collect::<Vec<_>>(), vec![3.0, 2.0]);
    /// ```
    pub fn furthest_per_beam(&self) -> PointCloud {
        let mut points: Vec<LidarPoint> = Vec::with_capacity(self.points.len());
        for p in &self.points {
            match points.last_mut() {
                Some(last) if last.scan == p.scan && last.beam == p.beam => {
                    if p.range_m > last.range_m {
                        *last = *p;
                    }
                }
                _ => points.push(*p),
            }
        }
        PointCloud {
            points,
            origin: self.origin,
        }
    }
}
