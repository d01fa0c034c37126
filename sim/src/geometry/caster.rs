//! Closest-hit queries from an emitter: a fixed one's light buffer or any point's BVH walk.

use super::{Geometry, Hit, Viewpoint};
use glam::DVec3;

/// Answers closest-hit queries for rays leaving one emitter (a sensor's beams).
pub trait RayCaster {
    /// The emitter's position in the world.
    fn origin(&self) -> DVec3;
    /// The closest surface hit by the unit ray `origin + s dir`, `0 <= s <= max_distance`.
    fn closest_hit(&self, dir: DVec3, max_distance: f64) -> Option<Hit>;
}

impl RayCaster for Viewpoint<'_> {
    #[inline]
    fn origin(&self) -> DVec3 {
        Viewpoint::origin(self)
    }
    #[inline]
    fn closest_hit(&self, dir: DVec3, max_distance: f64) -> Option<Hit> {
        Viewpoint::closest_hit(self, dir, max_distance)
    }
}

/// Rays from any point through the scene's BVH: what a moving sensor's beams need, each from
/// its own emitter position (no light buffer to reuse).
///
/// ```
/// use glam::DVec3;
/// use sim::{Geometry, ObjectSpec, RigidTransform, ShapeKind};
/// use sim::geometry::{RayCaster, RaysFrom};
/// let g = Geometry::new(vec![ObjectSpec {
///     name: "wall".into(),
///     shape: ShapeKind::Cuboid { half_extents: DVec3::new(0.1, 3.0, 3.0) },
///     world_from_object: RigidTransform::from_translation(DVec3::new(4.1, 0.0, 0.0)),
///     material: 0,
/// }]).unwrap();
/// let rays = RaysFrom { geometry: &g, origin: DVec3::new(1.0, 0.0, 0.0) };
/// assert!((rays.closest_hit(DVec3::X, 50.0).unwrap().distance - 3.0).abs() < 1e-5);
/// ```
#[derive(Clone, Copy, Debug)]
pub struct RaysFrom<'g> {
    /// The scene.
    pub geometry: &'g Geometry,
    /// The emitter.
    pub origin: DVec3,
}

impl RayCaster for RaysFrom<'_> {
    #[inline]
    fn origin(&self) -> DVec3 {
        self.origin
    }
    #[inline]
    fn closest_hit(&self, dir: DVec3, max_distance: f64) -> Option<Hit> {
        self.geometry.closest_hit(self.origin, dir, max_distance)
    }
}

impl<T: RayCaster + ?Sized> RayCaster for &T {
    #[inline]
    fn origin(&self) -> DVec3 {
        (**self).origin()
    }
    #[inline]
    fn closest_hit(&self, dir: DVec3, max_distance: f64) -> Option<Hit> {
        (**self).closest_hit(dir, max_distance)
    }
}
