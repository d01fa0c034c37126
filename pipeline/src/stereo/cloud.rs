//! From disparities to distances and point clouds.

use crate::{Image, PinholeCamera};
use nalgebra::{Isometry3, Point3};

/// Distance `Z = B f / d` (appendix B) for every valid disparity; infinity elsewhere.
pub fn disparity_to_depth(disparity: &Image<f32>, baseline_m: f64, focal_px: f64) -> Image<f32> {
    disparity.map(|d| {
        if d.is_finite() && d > 0.0 {
            (baseline_m * focal_px / f64::from(d)) as f32
        } else {
            f32::INFINITY
        }
    })
}

/// One point of a stereo cloud.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StereoPoint {
    /// Position in the cloud's frame, m.
    pub position: Point3<f64>,
    /// Its disparity, px.
    pub disparity: f32,
    /// Its matching cost (how far the best match stood out).
    pub cost: f32,
    /// Pixel row in the left image.
    pub row: u32,
    /// Pixel column in the left image.
    pub col: u32,
}

/// A stereo point cloud with the left camera's optical centre.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StereoCloud {
    /// The points.
    pub points: Vec<StereoPoint>,
    /// The left camera's optical centre in the cloud's frame.
    pub origin: Point3<f64>,
}

/// The points of every valid disparity of the (rectified) left image: in the camera frame
/// (z forward, x right, y down) `Z = B f / d`, `X = (v - cx) Z / fx`, `Y = (u - cy) Z / fy`,
/// then mapped by `frame_from_camera` (the identity gives the camera frame). Each point keeps
/// its disparity and cost.
pub fn disparity_to_cloud(
    disparity: &Image<f32>,
    cost: &Image<f32>,
    camera: &PinholeCamera,
    baseline_m: f64,
    frame_from_camera: &Isometry3<f64>,
) -> StereoCloud {
    let mut points = Vec::new();
    for u in 0..disparity.height() {
        for v in 0..disparity.width() {
            let d = disparity.get(u, v);
            if !(d.is_finite() && d > 0.0) {
                continue;
            }
            let z = baseline_m * camera.fx / f64::from(d);
            let p = Point3::new(
                (v as f64 - camera.cx) * z / camera.fx,
                (u as f64 - camera.cy) * z / camera.fy,
                z,
            );
            let q = frame_from_camera.transform_point(&p);
            points.push(StereoPoint {
                position: q,
                disparity: d,
                cost: cost.get(u, v),
                row: u as u32,
                col: v as u32,
            });
        }
    }
    StereoCloud {
        points,
        origin: frame_from_camera.translation.vector.into(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Property: a constant disparity maps to points at Z = B f / d whose pixel rays
    /// reproject to their pixels; a transform moves them rigidly.
    #[test]
    fn cloud_geometry() {
        let camera = PinholeCamera::from_lens(8, 6, 9e-3, 25e-6).unwrap();
        let mut d = Image::filled(8, 6, f32::INFINITY);
        d.set(1, 2, 18.0);
        let cost = Image::filled(8, 6, 5.0_f32);
        let c = disparity_to_cloud(&d, &cost, &camera, 0.15, &Isometry3::identity());
        assert_eq!(c.points.len(), 1);
        let p = c.points[0];
        assert!((p.position[2] - 0.15 * 360.0 / 18.0).abs() < 1e-12);
        let (u, v) = camera.project(p.position).unwrap();
        assert!((u - 1.0).abs() < 1e-9 && (v - 2.0).abs() < 1e-9);
        let moved = disparity_to_cloud(&d, &cost, &camera, 0.15, &Isometry3::translation(1.0, 2.0, 3.0));
        assert!((moved.points[0].position[0] - p.position[0] - 1.0).abs() < 1e-12);
        assert_eq!(moved.origin, Point3::new(1.0, 2.0, 3.0));
        assert!(disparity_to_depth(&d, 0.15, 360.0).get(0, 0).is_infinite());
    }
}
