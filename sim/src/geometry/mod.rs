//! Scene geometry: parry3d primitives with poses, closest-hit ray queries through an obvhs
//! BVH, point containment and voxel-surface tests for ground truth.

mod hit;
mod scene;
mod shape;

pub use hit::Hit;
pub use scene::{Geometry, ObjectId, ObjectSpec, SceneObject};
pub use shape::ShapeKind;
