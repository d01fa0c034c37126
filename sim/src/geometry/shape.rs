//! The primitive shapes of a scene and their fast ray tests.

use crate::SimError;
use glam::{DVec3, Vec3};
use parry3d::shape::SharedShape;

/// A primitive shape in its own (object) frame.
#[derive(Clone, Debug, PartialEq)]
pub enum ShapeKind {
    /// A box centred on the origin.
    Cuboid {
        /// Half of the edge lengths along x, y, z, m.
        half_extents: DVec3,
    },
    /// A cylinder centred on the origin with its axis along the object's z.
    Cylinder {
        /// Half of the height, m.
        half_height: f64,
        /// Radius, m.
        radius: f64,
    },
    /// A sphere centred on the origin.
    Ball {
        /// Radius, m.
        radius: f64,
    },
    /// A triangle mesh (a surface; closed meshes are not treated as solids).
    TriMesh {
        /// Vertex positions in the object frame, m.
        vertices: Vec<DVec3>,
        /// Vertex indices of each triangle.
        indices: Vec<[u32; 3]>,
    },
}

/// The rotation that turns parry's cylinder axis (y) into ours (z): +90 deg about x.
pub(crate) fn parry_cylinder_rotation() -> glam::Quat {
    glam::Quat::from_rotation_x(std::f32::consts::FRAC_PI_2)
}

impl ShapeKind {
    /// Checks the dimensions; `field` names the shape in error messages.
    pub fn validate(&self, field: &str) -> Result<(), SimError> {
        let positive = |name: &str, v: f64| -> Result<(), SimError> {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(SimError::invalid(
                    format!("{field}.{name}"),
                    v,
                    "must be a finite size > 0",
                ))
            }
        };
        match self {
            ShapeKind::Cuboid { half_extents } => {
                for (name, v) in [
                    ("x", half_extents.x),
                    ("y", half_extents.y),
                    ("z", half_extents.z),
                ] {
                    positive(&format!("half_extent_{name}"), v)?;
                }
            }
            ShapeKind::Cylinder { half_height, radius } => {
                positive("half_height", *half_height)?;
                positive("radius", *radius)?;
            }
            ShapeKind::Ball { radius } => positive("radius", *radius)?,
            ShapeKind::TriMesh { vertices, indices } => {
                if indices.is_empty() {
                    return Err(SimError::invalid(
                        format!("{field}.indices"),
                        "[]",
                        "needs at least one triangle",
                    ));
                }
                if vertices.iter().any(|v| !v.is_finite()) {
                    return Err(SimError::invalid(
                        format!("{field}.vertices"),
                        "NaN",
                        "must be finite",
                    ));
                }
                for (k, tri) in indices.iter().enumerate() {
                    if tri.iter().any(|&i| i as usize >= vertices.len()) {
                        return Err(SimError::invalid(
                            format!("{field}.indices[{k}]"),
                            format!("{tri:?}"),
                            "refers to a vertex that does not exist",
                        ));
                    }
                }
            }
        }
        Ok(())
    }

    /// The parry3d shape (in parry's own local frame; cylinders need
    /// [`parry_cylinder_rotation`]).
    pub(crate) fn to_parry(&self) -> Result<SharedShape, SimError> {
        Ok(match self {
            ShapeKind::Cuboid { half_extents } => SharedShape::cuboid(
                half_extents.x as f32,
                half_extents.y as f32,
                half_extents.z as f32,
            ),
            ShapeKind::Cylinder { half_height, radius } => {
                SharedShape::cylinder(*half_height as f32, *radius as f32)
            }
            ShapeKind::Ball { radius } => SharedShape::ball(*radius as f32),
            ShapeKind::TriMesh { vertices, indices } => {
                let v: Vec<Vec3> = vertices.iter().map(|p| p.as_vec3()).collect();
                SharedShape::trimesh(v, indices.clone())
                    .map_err(|e| SimError::Geometry(format!("triangle mesh: {e:?}")))?
            }
        })
    }

    /// Whether the shape is a convex solid (a mesh is a surface).
    pub fn is_solid(&self) -> bool {
        !matches!(self, ShapeKind::TriMesh { .. })
    }
}
