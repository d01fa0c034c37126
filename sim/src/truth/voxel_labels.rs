//! Truth labels of a voxel grid: occupied, free or unknown, exact from the geometry.

use crate::Geometry;
use crate::geometry::Viewpoint;
use glam::DVec3;
use pipeline::GridSpec;
use rayon::prelude::*;

/// The truth state of a voxel.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum VoxelLabel {
    /// The voxel touches a surface.
    Occupied,
    /// The voxel's centre is in air and in view of the sensor.
    Free,
    /// Neither: inside a solid, hidden, or out of range.
    Unknown,
}

/// Options for [`voxel_labels`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LabelOptions {
    /// Where the sensor sits; free voxels must be visible from here.
    pub sensor_origin: DVec3,
    /// Voxels whose centre is farther than this from the sensor are unknown (unless occupied
    /// and `occupied_requires_view` is false).
    pub max_range_m: f64,
    /// When true, an occupied voxel counts only if the sensor sees a surface inside it: a ray
    /// from the sensor to one of 27 points spread over the voxel first meets a surface within
    /// the voxel (expanded by 1 mm). Otherwise every voxel touching a surface is occupied.
    pub occupied_requires_view: bool,
}

/// Labels every voxel of `grid` (indexed by [`GridSpec::linear`]).
///
/// Occupied: the closed voxel box intersects an object and is not strictly inside a solid
/// (so a surface lying exactly on a face between two voxels makes both occupied). Free: not
/// occupied, its centre lies in no solid, within range, and the straight line from the sensor
/// to the centre meets no surface. Unknown: everything else.
pub fn voxel_labels(geometry: &Geometry, grid: &GridSpec, options: &LabelOptions) -> Vec<VoxelLabel> {
    let view = Viewpoint::new(geometry, options.sensor_origin);
    (0..grid.len())
        .into_par_iter()
        .map(|li| {
            let index = grid.unlinear(li);
            let (lo, hi) = grid.voxel_bounds(index);
            let (lo, hi) = (DVec3::from(lo), DVec3::from(hi));
            let centre = (lo + hi) * 0.5;
            let in_range = centre.distance(options.sensor_origin) <= options.max_range_m;
            if geometry.box_touches_surface(lo, hi) {
                if !options.occupied_requires_view {
                    return VoxelLabel::Occupied;
                }
                if in_range && surface_seen_in_box(&view, lo, hi) {
                    return VoxelLabel::Occupied;
                }
                return VoxelLabel::Unknown;
            }
            if in_range && geometry.solid_containing(centre).is_none() && visible(&view, centre) {
                VoxelLabel::Free
            } else {
                VoxelLabel::Unknown
            }
        })
        .collect()
}

/// True when nothing blocks the line from the viewpoint to `target` (as
/// [`Geometry::is_visible`]).
fn visible(view: &Viewpoint, target: DVec3) -> bool {
    let delta = target - view.origin();
    let distance = delta.length();
    let limit = distance * (1.0 - 1e-6) - 1e-6;
    limit <= 0.0 || view.closest_distance(delta / distance, limit).is_none()
}

fn surface_seen_in_box(view: &Viewpoint, lo: DVec3, hi: DVec3) -> bool {
    let origin = view.origin();
    let pad = DVec3::splat(1e-3);
    let (elo, ehi) = (lo - pad, hi + pad);
    for k in 0..27 {
        let f = DVec3::new((k % 3) as f64, ((k / 3) % 3) as f64, (k / 9) as f64) * 0.45 + DVec3::splat(0.05);
        let target = lo + (hi - lo) * f;
        let delta = target - origin;
        let distance = delta.length();
        if distance < 1e-9 {
            return true;
        }
        let dir = delta / distance;
        let reach = distance + (hi - lo).length();
        if let Some(d) = view.closest_distance(dir, reach) {
            let p = origin + dir * d;
            if p.cmpge(elo).all() && p.cmple(ehi).all() {
                return true;
            }
        }
    }
    false
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{ObjectSpec, RigidTransform, ShapeKind};
    use pipeline::Point3;

    /// Property: in front of a wall, voxels straddling its face are occupied, voxels between
    /// sensor and wall are free, voxels inside or behind it are unknown; with the view
    /// requirement, a surface hidden behind another object is not occupied.
    #[test]
    fn labels_in_front_of_a_wall() {
        let geometry = Geometry::new(vec![
            ObjectSpec {
                name: "wall".into(),
                shape: ShapeKind::Cuboid {
                    half_extents: DVec3::new(0.25, 5.0, 5.0),
                },
                world_from_object: RigidTransform::from_translation(DVec3::new(2.25, 0.0, 0.0)),
                material: 0,
            },
            ObjectSpec {
                name: "hidden".into(),
                shape: ShapeKind::Cuboid {
                    half_extents: DVec3::splat(0.1),
                },
                world_from_object: RigidTransform::from_translation(DVec3::new(3.2, 0.0, 0.05)),
                material: 0,
            },
        ])
        .unwrap();
        // Voxels of 0.1 m from x = 0.05 so no face coincides with the wall at x = 2.0.
        let grid = GridSpec::cubic(Point3::new(0.05, -0.05, -0.05), 0.1, [40, 1, 1]).unwrap();
        let mut options = LabelOptions {
            sensor_origin: DVec3::new(0.0, 0.0, 0.0),
            max_range_m: 100.0,
            occupied_requires_view: false,
        };
        let labels = voxel_labels(&geometry, &grid, &options);
        for (k, label) in labels.iter().enumerate() {
            let (lo, hi) = (0.05 + 0.1 * k as f64, 0.15 + 0.1 * k as f64);
            let expected = if lo <= 2.0 && hi >= 2.0 || lo <= 2.5 && hi >= 2.5 || lo <= 3.3 && hi >= 3.1 {
                VoxelLabel::Occupied
            } else if hi < 2.0 {
                VoxelLabel::Free
            } else {
                VoxelLabel::Unknown
            };
            assert_eq!(*label, expected, "voxel {k} [{lo}, {hi}]");
        }
        options.occupied_requires_view = true;
        let labels = voxel_labels(&geometry, &grid, &options);
        assert_eq!(labels[19], VoxelLabel::Occupied); // the wall's front face at x = 2.0
        assert_eq!(labels[24], VoxelLabel::Unknown); // the wall's back face, unseen
        assert_eq!(labels[30], VoxelLabel::Unknown); // the hidden box
        options.max_range_m = 1.0;
        let labels = voxel_labels(&geometry, &grid, &options);
        assert_eq!(labels[5], VoxelLabel::Free);
        assert_eq!(labels[12], VoxelLabel::Unknown);
    }
}
