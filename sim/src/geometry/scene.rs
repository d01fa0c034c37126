//! A scene's objects and the BVH that answers ray and containment queries on them.

use super::Hit;
use super::leaf::{Leaf, LeafKind, ball, cuboid_faces, ray_ball, ray_quad, ray_triangle, triangle};
use super::shape::{ShapeKind, parry_cylinder_rotation};
use crate::{RigidTransform, SimError};
use glam::{DVec3, Vec3, Vec3A};
use obvhs::aabb::Aabb as BvhAabb;
use obvhs::bvh2::Bvh2;
use obvhs::ray::{Ray as BvhRay, RayHit};
use parry3d::math::Pose3;
use parry3d::query::Ray;
use parry3d::shape::{Cuboid, SharedShape};

/// Index of an object in its scene, in the order the scenario lists them.
pub type ObjectId = u32;

/// What a scenario says about one object.
#[derive(Clone, Debug, PartialEq)]
pub struct ObjectSpec {
    /// Unique name.
    pub name: String,
    /// Shape in the object frame.
    pub shape: ShapeKind,
    /// Pose of the object frame in the world.
    pub world_from_object: RigidTransform,
    /// Index of the object's material in the world's material table.
    pub material: usize,
}

/// An object of a built scene.
#[derive(Clone)]
pub struct SceneObject {
    /// The object's id (its index in the scene).
    pub id: ObjectId,
    /// What the scenario said about it.
    pub spec: ObjectSpec,
    parry: SharedShape,
    /// World pose of parry's local frame (includes the cylinder axis rotation).
    world_from_parry: Pose3,
    aabb_min: DVec3,
    aabb_max: DVec3,
}

impl std::fmt::Debug for SceneObject {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SceneObject")
            .field("id", &self.id)
            .field("spec", &self.spec)
            .finish()
    }
}

impl SceneObject {
    /// The parry3d shape and its world pose (one source of geometry for the ray caster and the
    /// robot platform's colliders).
    pub fn parry_shape(&self) -> (&SharedShape, Pose3) {
        (&self.parry, self.world_from_parry)
    }

    /// World-space bounding box (min, max).
    pub fn aabb(&self) -> (DVec3, DVec3) {
        (self.aabb_min, self.aabb_max)
    }
}

/// The geometry of a scene: objects, their BVH, and the queries sensors and ground truth need.
#[derive(Clone)]
pub struct Geometry {
    objects: Vec<SceneObject>,
    leaves: Vec<Leaf>,
    bvh: Option<Bvh2>,
}

impl std::fmt::Debug for Geometry {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Geometry")
            .field("objects", &self.objects)
            .finish()
    }
}

impl Geometry {
    /// Builds the scene; fails on invalid shapes.
    pub fn new(specs: Vec<ObjectSpec>) -> Result<Self, SimError> {
        let mut objects = Vec::with_capacity(specs.len());
        let mut leaves = Vec::with_capacity(specs.len());
        for (k, spec) in specs.into_iter().enumerate() {
            spec.shape
                .validate(&format!("objects[{k}] ({}).shape", spec.name))?;
            let parry = spec.shape.to_parry()?;
            let mut rotation = spec.world_from_object.rotation.as_quat();
            if matches!(spec.shape, ShapeKind::Cylinder { .. }) {
                rotation = (rotation * parry_cylinder_rotation()).normalize();
            }
            let translation = spec.world_from_object.translation.as_vec3();
            let world_from_parry = Pose3::from_parts(translation, rotation);
            let aabb = parry.compute_aabb(&world_from_parry);
            // Pad the box by a relative epsilon so f32 rounding never culls a grazing hit.
            let pad = Vec3::splat(1e-5) + (aabb.maxs - aabb.mins).abs() * 1e-6;
            let (mins, maxs) = (aabb.mins - pad, aabb.maxs + pad);
            let id = k as u32;
            match &spec.shape {
                ShapeKind::Cuboid { half_extents } => leaves.extend(cuboid_faces(
                    id,
                    translation,
                    rotation,
                    half_extents.as_vec3(),
                    f32::INFINITY,
                )),
                ShapeKind::Ball { radius } => leaves.push(ball(id, translation, *radius as f32)),
                ShapeKind::TriMesh { vertices, indices } => {
                    let world: Vec<Vec3> = vertices
                        .iter()
                        .map(|v| spec.world_from_object.transform_point(*v).as_vec3())
                        .collect();
                    for t in indices {
                        leaves.push(triangle(
                            id,
                            world[t[0] as usize],
                            world[t[1] as usize],
                            world[t[2] as usize],
                        ));
                    }
                }
                ShapeKind::Cylinder { .. } => leaves.push(Leaf {
                    kind: LeafKind::Parry,
                    object: id,
                    aabb: BvhAabb::new(Vec3A::from(mins), Vec3A::from(maxs)),
                }),
            }
            objects.push(SceneObject {
                id: k as ObjectId,
                aabb_min: mins.as_dvec3(),
                aabb_max: maxs.as_dvec3(),
                spec,
                parry,
                world_from_parry,
            });
        }
        let mut names = std::collections::HashSet::new();
        for o in &objects {
            if !names.insert(o.spec.name.as_str()) {
                return Err(SimError::invalid(
                    format!("objects ({})", o.spec.name),
                    &o.spec.name,
                    "object names must be unique",
                ));
            }
        }
        let bvh = if leaves.is_empty() {
            None
        } else {
            let mut build_time = std::time::Duration::ZERO;
            let bvh = obvhs::bvh2::builder::build_bvh2(
                &leaves,
                obvhs::BvhBuildParams::medium_build(),
                &mut build_time,
            );
            // Lay the leaves out in BVH order so traversal indexes them directly.
            leaves = bvh
                .primitive_indices
                .iter()
                .map(|&i| leaves[i as usize])
                .collect();
            Some(bvh)
        };
        Ok(Self { objects, leaves, bvh })
    }

    /// The objects, indexed by [`ObjectId`].
    pub fn objects(&self) -> &[SceneObject] {
        &self.objects
    }

    /// The object with this id.
    pub fn object(&self, id: ObjectId) -> &SceneObject {
        &self.objects[id as usize]
    }

    /// The id of the object with this name.
    pub fn find(&self, name: &str) -> Option<ObjectId> {
        self.objects.iter().find(|o| o.spec.name == name).map(|o| o.id)
    }

    /// Distance along a unit ray to one leaf, or infinity.
    #[inline(always)]
    pub(crate) fn leaf_distance(&self, leaf: &Leaf, o: Vec3, d: Vec3, t_max: f32) -> f32 {
        match leaf.kind {
            LeafKind::Quad {
                center,
                normal,
                axis_u,
                axis_v,
                half_u,
                half_v,
            } => ray_quad(o, d, t_max, center, normal, axis_u, axis_v, half_u, half_v),
            LeafKind::Triangle { v0, e1, e2 } => ray_triangle(o, d, t_max, v0, e1, e2),
            LeafKind::Ball { center, radius } => ray_ball(o, d, t_max, center, radius),
            LeafKind::Parry => {
                let object = &self.objects[leaf.object as usize];
                object
                    .parry
                    .cast_ray(&object.world_from_parry, &Ray::new(o, d), t_max, true)
                    .unwrap_or(f32::INFINITY)
            }
        }
    }

    /// The closest surface hit by the ray `origin + s * dir`, `0 <= s <= max_distance`, with
    /// its normal. `dir` must be a unit vector. Box faces are one-sided: a ray starting inside
    /// a box passes out through it (sensors are required to sit in air).
    pub fn closest_hit(&self, origin: DVec3, dir: DVec3, max_distance: f64) -> Option<Hit> {
        let (leaf_index, t) = self.closest_leaf(origin, dir, max_distance)?;
        Some(self.hit_on_leaf(&self.leaves[leaf_index], origin, dir, t))
    }

    /// The hit record of a ray that meets `leaf` at distance `t`.
    pub(crate) fn hit_on_leaf(&self, leaf: &Leaf, origin: DVec3, dir: DVec3, t: f32) -> Hit {
        let object = &self.objects[leaf.object as usize];
        let distance = f64::from(t);
        let point_in_world = origin + dir * distance;
        // Unit normals: quads store one; the others are normalised here.
        let normal = match leaf.kind {
            LeafKind::Quad { normal, .. } => normal.as_dvec3(),
            LeafKind::Triangle { e1, e2, .. } => e1.cross(e2).as_dvec3().normalize_or(-dir),
            LeafKind::Ball { center, .. } => (point_in_world - center.as_dvec3()).normalize_or(-dir),
            LeafKind::Parry => {
                let ray = Ray::new(origin.as_vec3(), dir.as_vec3());
                object
                    .parry
                    .cast_ray_and_get_normal(&object.world_from_parry, &ray, t * 1.001 + 1e-4, true)
                    .map(|i| i.normal.as_dvec3())
                    .filter(|n| n.is_finite() && n.length_squared() > 0.5)
                    .map_or(-dir, |n| n.normalize())
            }
        };
        let normal = if normal.dot(dir) > 0.0 { -normal } else { normal };
        Hit {
            distance,
            point_in_world,
            normal_in_world: normal,
            object: object.id,
            material: object.spec.material,
        }
    }

    /// The BVH primitives (in BVH order).
    pub(crate) fn leaves(&self) -> &[Leaf] {
        &self.leaves
    }

    /// Distance to the closest surface along a unit ray, without the normal; `None` on a miss.
    pub fn closest_distance(&self, origin: DVec3, dir: DVec3, max_distance: f64) -> Option<f64> {
        self.closest_leaf(origin, dir, max_distance)
            .map(|(_, t)| f64::from(t))
    }

    #[inline]
    fn closest_leaf(&self, origin: DVec3, dir: DVec3, max_distance: f64) -> Option<(usize, f32)> {
        let bvh = self.bvh.as_ref()?;
        let ray = BvhRay::new(origin.as_vec3a(), dir.as_vec3a(), 0.0, max_distance as f32);
        let mut hit = RayHit::none();
        if bvh.ray_traverse(ray, &mut hit, |r, id| {
            self.leaf_distance(
                &self.leaves[id],
                Vec3::from(r.origin),
                Vec3::from(r.direction),
                r.tmax,
            )
        }) {
            Some((hit.primitive_id as usize, hit.t))
        } else {
            None
        }
    }

    /// True when nothing blocks the straight line from `from` to `to` (surfaces within a
    /// relative 1e-6 of `to` do not count, so a point on a surface is visible).
    pub fn is_visible(&self, from: DVec3, to: DVec3) -> bool {
        let delta = to - from;
        let distance = delta.length();
        if distance < 1e-9 {
            return true;
        }
        let limit = distance * (1.0 - 1e-6) - 1e-6;
        if limit <= 0.0 {
            return true;
        }
        self.closest_distance(from, delta / distance, limit).is_none()
    }

    /// The first solid object containing `point` (boundaries count as inside), if any.
    pub fn solid_containing(&self, point: DVec3) -> Option<ObjectId> {
        let p = point.as_vec3();
        self.objects
            .iter()
            .filter(|o| o.spec.shape.is_solid())
            .filter(|o| point.cmpge(o.aabb_min).all() && point.cmple(o.aabb_max).all())
            .find(|o| o.parry.contains_point(&o.world_from_parry, p))
            .map(|o| o.id)
    }

    /// True when the closed axis-aligned box `[lo, hi]` touches the surface of some object:
    /// it intersects the object and is not strictly inside a solid one.
    pub fn box_touches_surface(&self, lo: DVec3, hi: DVec3) -> bool {
        let half = ((hi - lo) * 0.5).as_vec3();
        let centre = ((lo + hi) * 0.5).as_vec3();
        // Grown by a few f32 ulps at metre scale so that a surface lying exactly on the box's
        // face counts as touching it despite rounding.
        let cuboid = Cuboid::new(half + Vec3::splat(1e-5));
        let box_pose = Pose3::from_translation(centre);
        let corners: [Vec3; 8] = std::array::from_fn(|k| {
            centre
                + Vec3::new(
                    if k & 1 == 0 { -half.x } else { half.x },
                    if k & 2 == 0 { -half.y } else { half.y },
                    if k & 4 == 0 { -half.z } else { half.z },
                )
        });
        // Strictly inside means farther than this from the solid's boundary.
        let eps = 1e-5_f32;
        for o in &self.objects {
            if hi.cmplt(o.aabb_min).any() || lo.cmpgt(o.aabb_max).any() {
                continue;
            }
            let touching =
                parry3d::query::intersection_test(&box_pose, &cuboid, &o.world_from_parry, o.parry.as_ref())
                    .map(|r| r.intersecting)
                    .unwrap_or(false);
            if !touching {
                continue;
            }
            if !o.spec.shape.is_solid() {
                return true;
            }
            let all_inside = corners.iter().all(|&c| {
                let proj = o.parry.project_point(&o.world_from_parry, c, false);
                proj.is_inside && (proj.point - c).length() > eps
            });
            if !all_inside {
                return true;
            }
        }
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cuboid(name: &str, centre: DVec3, half: DVec3) -> ObjectSpec {
        ObjectSpec {
            name: name.into(),
            shape: ShapeKind::Cuboid { half_extents: half },
            world_from_object: RigidTransform::from_translation(centre),
            material: 0,
        }
    }

    /// Property: closest hits on boxes, balls and cylinders match analytic distances and
    /// normals, including rotated boxes.
    #[test]
    fn closest_hits_match_analytic_geometry() {
        let rotated = ObjectSpec {
            name: "rotated".into(),
            shape: ShapeKind::Cuboid {
                half_extents: DVec3::splat(0.5),
            },
            world_from_object: RigidTransform::from_euler(
                0.0,
                0.0,
                std::f64::consts::FRAC_PI_4,
                DVec3::new(0.0, 10.0, 0.0),
            ),
            material: 1,
        };
        let g = Geometry::new(vec![
            cuboid("wall", DVec3::new(5.0, 0.0, 0.0), DVec3::new(0.5, 2.0, 2.0)),
            ObjectSpec {
                name: "ball".into(),
                shape: ShapeKind::Ball { radius: 1.0 },
                world_from_object: RigidTransform::from_translation(DVec3::new(0.0, -5.0, 0.0)),
                material: 2,
            },
            ObjectSpec {
                name: "post".into(),
                shape: ShapeKind::Cylinder {
                    half_height: 1.0,
                    radius: 0.25,
                },
                world_from_object: RigidTransform::from_translation(DVec3::new(0.0, 0.0, 5.0)),
                material: 3,
            },
            rotated,
        ])
        .unwrap();
        let h = g.closest_hit(DVec3::ZERO, DVec3::X, 100.0).unwrap();
        assert!((h.distance - 4.5).abs() < 1e-5);
        assert!((h.normal_in_world + DVec3::X).length() < 1e-5);
        assert_eq!(h.object, 0);
        let h = g.closest_hit(DVec3::ZERO, -DVec3::Y, 100.0).unwrap();
        assert!((h.distance - 4.0).abs() < 1e-5);
        assert_eq!(h.material, 2);
        // The cylinder's axis is world z: from below, the ray meets its bottom cap at z = 4.
        let h = g.closest_hit(DVec3::ZERO, DVec3::Z, 100.0).unwrap();
        assert!((h.distance - 4.0).abs() < 1e-5, "{}", h.distance);
        // From the side at z = 5 it meets the curved surface at radius 0.25.
        let h = g
            .closest_hit(DVec3::new(-3.0, 0.0, 5.0), DVec3::X, 100.0)
            .unwrap();
        assert!((h.distance - 2.75).abs() < 1e-5);
        // A box rotated 45 degrees presents its edge: distance 10 - 0.5 * sqrt(2).
        let h = g.closest_hit(DVec3::ZERO, DVec3::Y, 100.0).unwrap();
        assert!(
            (h.distance - (10.0 - 0.5 * 2f64.sqrt())).abs() < 1e-4,
            "{}",
            h.distance
        );
        assert!(
            g.closest_hit(DVec3::ZERO, DVec3::new(-1.0, 1.0, 0.0).normalize(), 100.0)
                .is_none()
        );
        assert!(g.closest_hit(DVec3::ZERO, DVec3::X, 4.0).is_none());
        assert!(g.is_visible(DVec3::ZERO, DVec3::new(4.5, 0.0, 0.0)));
        assert!(!g.is_visible(DVec3::ZERO, DVec3::new(4.6, 0.0, 0.0)));
        assert_eq!(g.solid_containing(DVec3::new(5.0, 0.0, 0.0)), Some(0));
        assert_eq!(g.solid_containing(DVec3::new(3.0, 0.0, 0.0)), None);
    }

    /// Property: a box touches a surface when it straddles it, not when strictly inside or
    /// outside the solid.
    #[test]
    fn box_surface_contact() {
        let g = Geometry::new(vec![cuboid(
            "wall",
            DVec3::new(5.0, 0.0, 0.0),
            DVec3::new(0.5, 2.0, 2.0),
        )])
        .unwrap();
        let t = |lo: [f64; 3], hi: [f64; 3]| g.box_touches_surface(DVec3::from(lo), DVec3::from(hi));
        assert!(t([4.45, 0.0, 0.0], [4.55, 0.1, 0.1]));
        assert!(!t([4.8, 0.0, 0.0], [4.9, 0.1, 0.1]));
        assert!(!t([4.3, 0.0, 0.0], [4.4, 0.1, 0.1]));
        assert!(t([4.4, 0.0, 0.0], [4.5, 0.1, 0.1]));
    }

    /// Property: duplicate names and bad sizes are rejected with the field named.
    #[test]
    fn invalid_objects_are_rejected() {
        let e = Geometry::new(vec![cuboid("a", DVec3::ZERO, DVec3::new(1.0, -1.0, 1.0))]).unwrap_err();
        assert!(e.to_string().contains("half_extent_y"), "{e}");
        let e = Geometry::new(vec![
            cuboid("a", DVec3::ZERO, DVec3::ONE),
            cuboid("a", DVec3::X * 5.0, DVec3::ONE),
        ])
        .unwrap_err();
        assert!(e.to_string().contains("unique"), "{e}");
    }
}
