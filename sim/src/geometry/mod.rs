//! Scene geometry: parry3d primitives with poses, closest-hit ray queries through an obvhs
//! BVH, point containment and voxel-surface tests for ground truth.

mod caster;
mod hit;
mod leaf;
mod scene;
mod shape;
mod viewpoint;

pub use caster::{RayCaster, RaysFrom};
pub use hit::Hit;
pub use scene::{Geometry, ObjectId, ObjectSpec, SceneObject};
pub use shape::ShapeKind;
pub use viewpoint::Viewpoint;
