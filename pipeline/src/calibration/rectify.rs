//! Removing radial distortion and rectifying a stereo pair to the epipolar constraint
//! (section 3.2.3).

use super::{RadialDistortion, Remap};
use crate::{Image, PinholeCamera, PipelineError};
use nalgebra::{Isometry3, Matrix3, Rotation3, Vector3};

/// A camera's intrinsics and radial distortion.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraModel {
    /// Pinhole intrinsics.
    pub camera: PinholeCamera,
    /// Radial distortion of normalised coordinates.
    pub distortion: RadialDistortion,
}

impl CameraModel {
    /// The distorted pixel (row, column) of a direction in the camera frame.
    pub fn project(&self, ray: &Vector3<f64>) -> Option<(f64, f64)> {
        if ray.z <= 0.0 {
            return None;
        }
        let (xd, yd) = self.distortion.distort(ray.x / ray.z, ray.y / ray.z);
        Some((
            self.camera.cy + self.camera.fy * yd,
            self.camera.cx + self.camera.fx * xd,
        ))
    }
}

/// The undistortion map of one camera: the output is the ideal pinhole image with the same
/// intrinsics.
pub fn undistort_map(model: &CameraModel) -> Remap {
    let c = model.camera;
    Remap::from_fn(c.width, c.height, |u, v| {
        let ray = Vector3::new((v - c.cx) / c.fx, (u - c.cy) / c.fy, 1.0);
        model.project(&ray)
    })
}

/// Removes the radial distortion of an image (bilinear; pixels from outside are `fill`).
pub fn undistort(image: &Image<f32>, model: &CameraModel, fill: f32) -> Image<f32> {
    undistort_map(model).apply(image, fill)
}

/// A stereo pair's calibration: both cameras and the pose of the right camera relative to the
/// left (`point_in_right = right_from_left * point_in_left`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StereoCalibration {
    /// Left camera.
    pub left: CameraModel,
    /// Right camera.
    pub right: CameraModel,
    /// Right camera frame from left camera frame.
    pub right_from_left: Isometry3<f64>,
}

/// Maps that undistort and rectify both images: after them, rows are epipolar lines and a
/// point at depth Z appears `B f / Z` columns further left in the right image.
#[derive(Clone, Debug)]
pub struct Rectification {
    /// Map of the left image.
    pub left_map: Remap,
    /// Map of the right image.
    pub right_map: Remap,
    /// The common pinhole camera of both rectified images.
    pub camera: PinholeCamera,
    /// Distance between the optical centres, m.
    pub baseline_m: f64,
    /// Left camera frame from the rectified (left) frame.
    pub left_from_rectified: Rotation3<f64>,
}

impl Rectification {
    /// Rectifies to a common orientation whose x axis runs along the baseline (the rotation
    /// that keeps the left optical axis as close as possible), with the smaller focal length of
    /// the two and the principal point at the image centre.
    pub fn new(calibration: &StereoCalibration) -> Result<Self, PipelineError> {
        let (l, r) = (calibration.left.camera, calibration.right.camera);
        if (l.width, l.height) != (r.width, r.height) {
            return Err(PipelineError::SizeMismatch(
                "left and right cameras differ in size".into(),
            ));
        }
        let right_in_left = calibration.right_from_left.inverse().translation.vector;
        let baseline = right_in_left.norm();
        if !(baseline > 0.0) {
            return Err(PipelineError::invalid(
                "baseline",
                baseline,
                "the cameras must not coincide",
            ));
        }
        let e1 = right_in_left / baseline;
        let mut e2 = Vector3::new(-e1.y, e1.x, 0.0);
        if e2.norm() < 1e-9 {
            return Err(PipelineError::invalid(
                "baseline",
                "along the optical axis",
                "cannot rectify",
            ));
        }
        e2 /= e2.norm();
        let e3 = e1.cross(&e2);
        let rectified_from_left = Rotation3::from_matrix_unchecked(Matrix3::from_rows(&[
            e1.transpose(),
            e2.transpose(),
            e3.transpose(),
        ]));
        let left_from_rectified = rectified_from_left.inverse();
        let right_from_rectified =
            calibration.right_from_left.rotation.to_rotation_matrix() * left_from_rectified;
        let f = l.fx.min(r.fx).min(l.fy).min(r.fy);
        let camera = PinholeCamera::new(l.width, l.height, f, f)?;
        let map = |model: CameraModel, from_rect: Rotation3<f64>| {
            Remap::from_fn(camera.width, camera.height, |u, v| {
                let ray = Vector3::new((v - camera.cx) / camera.fx, (u - camera.cy) / camera.fy, 1.0);
                model.project(&(from_rect * ray))
            })
        };
        Ok(Self {
            left_map: map(calibration.left, left_from_rectified),
            right_map: map(calibration.right, right_from_rectified),
            camera,
            baseline_m: baseline,
            left_from_rectified,
        })
    }

    /// Rectifies a pair (outside pixels become `fill`).
    pub fn apply(&self, left: &Image<f32>, right: &Image<f32>, fill: f32) -> (Image<f32>, Image<f32>) {
        rayon::join(
            || self.left_map.apply(left, fill),
            || self.right_map.apply(right, fill),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Property: undistorting an image rendered through a distorting lens restores the pinhole
    /// image (a distorted pixel's content lands where the pinhole camera sees it).
    #[test]
    fn undistortion_inverts_the_lens() {
        let camera = PinholeCamera::from_lens(64, 48, 9e-3, 25e-6).unwrap();
        let model = CameraModel {
            camera,
            distortion: RadialDistortion { k1: -0.2, k2: 0.05 },
        };
        // A scene: intensity = a smooth function of the ray direction.
        let scene = |x: f64, y: f64| (100.0 * x + 40.0 * y * y) as f32;
        let mut distorted = Image::filled(64, 48, 0.0_f32);
        for u in 0..48 {
            for v in 0..64 {
                let (xd, yd) = (
                    (v as f64 - camera.cx) / camera.fx,
                    (u as f64 - camera.cy) / camera.fy,
                );
                let (x, y) = model.distortion.undistort(xd, yd);
                distorted.set(u, v, scene(x, y));
            }
        }
        let restored = undistort(&distorted, &model, f32::NAN);
        for u in 5..43 {
            for v in 5..59 {
                let expected = scene(
                    (v as f64 - camera.cx) / camera.fx,
                    (u as f64 - camera.cy) / camera.fy,
                );
                assert!(
                    (restored.get(u, v) - expected).abs() < 0.05,
                    "({u}, {v}): {} vs {expected}",
                    restored.get(u, v)
                );
            }
        }
    }

    /// Property: an already parallel pair (right camera along +x) rectifies to the identity,
    /// and a toed-in pair rectifies so that a point's two images share a row.
    #[test]
    fn rectification_aligns_rows() {
        let camera = PinholeCamera::from_lens(64, 48, 9e-3, 25e-6).unwrap();
        let model = CameraModel {
            camera,
            distortion: RadialDistortion { k1: 0.0, k2: 0.0 },
        };
        let parallel = StereoCalibration {
            left: model,
            right: model,
            right_from_left: Isometry3::translation(-0.15, 0.0, 0.0),
        };
        let rect = Rectification::new(&parallel).unwrap();
        let (su, sv) = rect.left_map.source(10, 20);
        assert!((f64::from(su) - 10.0).abs() < 1e-4 && (f64::from(sv) - 20.0).abs() < 1e-4);
        assert!((rect.baseline_m - 0.15).abs() < 1e-12);
        // Toe the right camera in by 2 degrees about its y axis.
        let rot = nalgebra::UnitQuaternion::from_axis_angle(&Vector3::y_axis(), 2f64.to_radians());
        let right_from_left = Isometry3::from_parts(nalgebra::Translation3::new(0.0, 0.0, 0.0), rot)
            * Isometry3::translation(-0.15, 0.0, 0.0);
        let toed = StereoCalibration {
            right_from_left,
            ..parallel
        };
        let rect = Rectification::new(&toed).unwrap();
        // A world point 3 m ahead: where does each rectified image see it?
        let p_left = Vector3::new(0.2, -0.1, 3.0);
        let p_rect = rect.left_from_rectified.inverse() * p_left;
        let row_left = rect.camera.cy + rect.camera.fy * p_rect.y / p_rect.z;
        let right_center = -(toed.right_from_left.inverse().translation.vector);
        let p_rect_right = rect.left_from_rectified.inverse() * (p_left + right_center);
        let row_right = rect.camera.cy + rect.camera.fy * p_rect_right.y / p_rect_right.z;
        assert!((row_left - row_right).abs() < 1e-9);
    }
}
