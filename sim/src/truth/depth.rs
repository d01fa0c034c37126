//! Truth depth and disparity images of pinhole cameras.

use crate::geometry::Viewpoint;
use crate::{CameraMount, Geometry};
use glam::DVec3;
use pipeline::Image;
use rayon::prelude::*;

/// The exact depth `Z` (distance along the optical axis, m) of the first surface seen through
/// each pixel centre; infinity where the ray meets nothing within `max_range_m`.
pub fn depth_image(geometry: &Geometry, mount: &CameraMount, max_range_m: f64) -> Image<f32> {
    let camera = &mount.camera;
    let origin = mount.origin_in_world();
    let view = Viewpoint::new(geometry, origin);
    let mut depth = Image::filled(camera.width, camera.height, f32::INFINITY);
    let width = camera.width;
    depth
        .as_mut_slice()
        .par_chunks_mut(width)
        .enumerate()
        .for_each(|(u, row)| {
            for (v, out) in row.iter_mut().enumerate() {
                let ray_in_camera = DVec3::from(camera.ray_in_camera(u as f64, v as f64));
                let norm = ray_in_camera.length();
                let ray_in_world = mount.world_from_camera.transform_vector(ray_in_camera / norm);
                if let Some(d) = view.closest_distance(ray_in_world, max_range_m) {
                    // Along the unit ray, depth is distance times cos(angle to the axis).
                    *out = (d / norm) as f32;
                }
            }
        });
    depth
}

/// Disparity `d = B f / Z` (pixels) of a depth image (seed appendix B); infinity (invalid, as
/// in the Middlebury convention) where the depth is not finite and positive.
pub fn disparity_from_depth(depth: &Image<f32>, baseline_m: f64, focal_px: f64) -> Image<f32> {
    depth.map(|z| {
        if z.is_finite() && z > 0.0 {
            (baseline_m * focal_px / f64::from(z)) as f32
        } else {
            f32::INFINITY
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{ObjectSpec, RigidTransform, ShapeKind};
    use pipeline::PinholeCamera;

    /// Property: truth depth of a wall facing the camera is the analytic plane distance at
    /// every pixel, and of a tilted view it follows Z = d / cos.
    #[test]
    fn depth_on_a_box_matches_analytic_distance() {
        let geometry = Geometry::new(vec![ObjectSpec {
            name: "wall".into(),
            shape: ShapeKind::Cuboid {
                half_extents: DVec3::new(0.05, 20.0, 20.0),
            },
            world_from_object: RigidTransform::from_translation(DVec3::new(4.05, 0.0, 1.0)),
            material: 0,
        }])
        .unwrap();
        let camera = PinholeCamera::from_lens(32, 24, 9e-3, 25e-6).unwrap();
        let mount = CameraMount {
            name: "cam".into(),
            model: "tau320".into(),
            camera,
            params: crate::camera::preset("tau320").unwrap(),
            world_from_camera: RigidTransform::looking_at(
                DVec3::new(0.0, 0.0, 1.0),
                DVec3::new(1.0, 0.0, 1.0),
                DVec3::Z,
            ),
        };
        let depth = depth_image(&geometry, &mount, 100.0);
        for &z in depth.as_slice() {
            assert!((f64::from(z) - 4.0).abs() < 2e-6, "{z}");
        }
        let disparity = disparity_from_depth(&depth, 0.15, camera.fx);
        assert!((f64::from(disparity.get(3, 4)) - 0.15 * 360.0 / 4.0).abs() < 1e-4);
        // Yawed 30 degrees: the ray through the centre meets the plane at 4 / cos(30).
        let yaw = 30f64.to_radians();
        let mount = CameraMount {
            world_from_camera: RigidTransform::looking_at(
                DVec3::new(0.0, 0.0, 1.0),
                DVec3::new(yaw.cos(), yaw.sin(), 1.0),
                DVec3::Z,
            ),
            ..mount
        };
        let depth = depth_image(&geometry, &mount, 100.0);
        let d = geometry
            .closest_distance(
                DVec3::new(0.0, 0.0, 1.0),
                DVec3::new(yaw.cos(), yaw.sin(), 0.0),
                100.0,
            )
            .unwrap();
        assert!((d - 4.0 / yaw.cos()).abs() < 1e-5);
        // Pixel centre (11.5, 15.5) is the optical axis for a 32x24 image: Z = range there.
        let z = 0.25 * (depth.get(11, 15) + depth.get(11, 16) + depth.get(12, 15) + depth.get(12, 16));
        assert!((f64::from(z) - d).abs() < 0.01, "{z} vs {d}");
    }
}
