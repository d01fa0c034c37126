//! LIDAR data: returns with range, intensity and echo index, and point clouds.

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
    pub position: [f64; 3],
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
    /// Evaluation-only label.
    pub label: ReturnLabel,
}

/// A set of LIDAR returns in one frame, with the emitter's position.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PointCloud {
    /// The returns.
    pub points: Vec<LidarPoint>,
    /// The emitter's origin in the cloud's frame (the rays start here), m.
    pub origin: [f64; 3],
}
