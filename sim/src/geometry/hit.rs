//! The result of a closest-hit ray query.

use super::ObjectId;
use glam::DVec3;

/// Where a ray first meets a surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Distance along the (unit) ray direction, m.
    pub distance: f64,
    /// The hit point in the world frame.
    pub point_in_world: DVec3,
    /// Unit surface normal in the world frame, facing the incoming ray.
    pub normal_in_world: DVec3,
    /// The object hit.
    pub object: ObjectId,
    /// Index of the object's material in the world's material table.
    pub material: usize,
}
