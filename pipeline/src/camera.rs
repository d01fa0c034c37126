//! Pinhole camera intrinsics in the optical frame of OpenCV/ROS (z forward, x right, y down).

use crate::PipelineError;
use nalgebra::{Point3, Vector3};

/// Intrinsics of an ideal pinhole camera. Pixel (u, v) = (row, column) has its centre at
/// column coordinate `v` and row coordinate `u`; the ray through it in the camera frame is
/// `((v - cx) / fx, (u - cy) / fy, 1)`.
///
/// ```
/// use pipeline::PinholeCamera;
/// // The chapter 2 Tau 324: 9 mm lens, 25 um pitch, 320x256 -> 360 px focal length.
/// let camera = PinholeCamera::from_lens(320, 256, 9.0e-3, 25.0e-6).unwrap();
/// assert!((camera.fx - 360.0).abs() < 1e-9);
/// let ray = camera.ray_in_camera(127.5, 159.5);
/// assert_eq!(ray, nalgebra::Vector3::new(0.0, 0.0, 1.0));
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PinholeCamera {
    /// Image width in pixels (columns).
    pub width: usize,
    /// Image height in pixels (rows).
    pub height: usize,
    /// Focal length along x (columns), pixels.
    pub fx: f64,
    /// Focal length along y (rows), pixels.
    pub fy: f64,
    /// Principal point column, pixels.
    pub cx: f64,
    /// Principal point row, pixels.
    pub cy: f64,
}

impl PinholeCamera {
    /// A camera with square pixels and the principal point at the image centre, from the lens
    /// focal length and pixel pitch (both in metres).
    pub fn from_lens(
        width: usize,
        height: usize,
        focal_length_m: f64,
        pixel_pitch_m: f64,
    ) -> Result<Self, PipelineError> {
        if !(focal_length_m.is_finite() && focal_length_m > 0.0) {
            return Err(PipelineError::invalid(
                "focal_length",
                focal_length_m,
                "must be positive",
            ));
        }
        if !(pixel_pitch_m.is_finite() && pixel_pitch_m > 0.0) {
            return Err(PipelineError::invalid(
                "pixel_pitch",
                pixel_pitch_m,
                "must be positive",
            ));
        }
        let f = focal_length_m / pixel_pitch_m;
        Self::new(width, height, f, f)
    }

    /// A camera with the principal point at the image centre.
    pub fn new(width: usize, height: usize, fx: f64, fy: f64) -> Result<Self, PipelineError> {
        if width == 0 || height == 0 {
            return Err(PipelineError::invalid(
                "width x height",
                format!("{width}x{height}"),
                "must be positive",
            ));
        }
        for (name, f) in [("fx", fx), ("fy", fy)] {
            if !(f.is_finite() && f > 0.0) {
                return Err(PipelineError::invalid(name, f, "must be positive"));
            }
        }
        Ok(Self {
            width,
            height,
            fx,
            fy,
            cx: (width as f64 - 1.0) / 2.0,
            cy: (height as f64 - 1.0) / 2.0,
        })
    }

    /// The (unnormalised) direction through image point (row `u`, column `v`) in the camera
    /// frame, with unit z.
    #[inline]
    pub fn ray_in_camera(&self, u: f64, v: f64) -> Vector3<f64> {
        Vector3::new((v - self.cx) / self.fx, (u - self.cy) / self.fy, 1.0)
    }

    /// Projects a point in the camera frame to (row, column); `None` behind the camera.
    #[inline]
    pub fn project(&self, point_in_camera: Point3<f64>) -> Option<(f64, f64)> {
        let (x, y, z) = (point_in_camera.x, point_in_camera.y, point_in_camera.z);
        if z <= 0.0 {
            return None;
        }
        Some((self.cy + self.fy * y / z, self.cx + self.fx * x / z))
    }

    /// Horizontal field of view, radians.
    pub fn horizontal_fov(&self) -> f64 {
        2.0 * (self.width as f64 / (2.0 * self.fx)).atan()
    }
}
