//! The surfaces of a scene cut into patches, each of which carries its own temperature: boxes
//! into face grids, cylinders and balls into angular grids, meshes into their triangles; and
//! the lookup from a ray hit to its patch.

use crate::geometry::{Geometry, Hit, ObjectId, ShapeKind};
use glam::DVec3;

/// One surface patch.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Patch {
    /// The object it belongs to.
    pub object: ObjectId,
    /// Its material's index.
    pub material: usize,
    /// Centre, world frame.
    pub center: DVec3,
    /// Outward unit normal, world frame.
    pub normal: DVec3,
    /// Area, m^2.
    pub area_m2: f64,
}

/// How an object's surface maps onto its patches.
#[derive(Clone, Debug, PartialEq)]
enum ObjectPatches {
    /// Not patched (its material has no thermal properties).
    None,
    /// A box: per face (axis, sign) the first patch and the grid along the face's two axes.
    Cuboid { half: DVec3, faces: [FaceGrid; 6] },
    /// A cylinder: the side's (angle, height) grid, then the two caps' square grids.
    Cylinder {
        first: usize,
        n_angle: usize,
        n_height: usize,
        half_height: f64,
        radius: f64,
        n_cap: usize,
    },
    /// A ball: a (latitude, longitude) grid.
    Ball {
        first: usize,
        n_lat: usize,
        n_lon: usize,
    },
    /// A mesh: one patch per triangle, in order.
    Mesh { first: usize },
}

#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct FaceGrid {
    first: usize,
    nu: usize,
    nv: usize,
}

/// The patches of a scene.
#[derive(Clone, Debug, PartialEq)]
pub struct SurfacePatches {
    patches: Vec<Patch>,
    objects: Vec<ObjectPatches>,
}

/// Most patches of a scene (bounds memory before allocation).
pub const MAX_PATCHES: usize = 2_000_000;

/// Patch edge along `axis` (world frame): `vertical_m` when the axis is closer to vertical
/// than 45 degrees, `horizontal_m` otherwise (temperature varies fastest with height, under a
/// hot layer).
fn edge_for(axis: DVec3, vertical_m: f64, horizontal_m: f64) -> f64 {
    if axis.z.abs() > std::f64::consts::FRAC_1_SQRT_2 {
        vertical_m
    } else {
        horizontal_m
    }
}

/// Cuts one object's surface into patches of about `vertical_m` high and `horizontal_m` wide,
/// placed in the world by its pose.
struct Cutter<'a> {
    object: ObjectId,
    material: usize,
    pose: &'a crate::RigidTransform,
    name: &'a str,
    vertical_m: f64,
    horizontal_m: f64,
}

impl Cutter<'_> {
    /// Adds the patch at `center_local` with outward `normal_local` (object frame).
    fn push(&self, patches: &mut Vec<Patch>, center_local: DVec3, normal_local: DVec3, area: f64) {
        patches.push(Patch {
            object: self.object,
            material: self.material,
            center: self.pose.transform_point(center_local),
            normal: self.pose.transform_vector(normal_local).normalize(),
            area_m2: area,
        });
    }

    /// The patch edge along the object's axis `axis_in_object` ([`edge_for`] in the world).
    fn edge(&self, axis_in_object: DVec3) -> f64 {
        edge_for(
            self.pose.transform_vector(axis_in_object),
            self.vertical_m,
            self.horizontal_m,
        )
    }

    /// Refuses (before allocating) a scene of more than [`MAX_PATCHES`] patches, `n` with
    /// this object's.
    fn check(&self, n: f64) -> Result<(), crate::SimError> {
        if n > MAX_PATCHES as f64 {
            return Err(crate::SimError::invalid(
                "thermal.patch_vertical_m",
                self.vertical_m,
                &format!("cuts object '{}' into more than {MAX_PATCHES} patches", self.name),
            ));
        }
        Ok(())
    }

    /// A box: a grid on each of its six faces.
    fn cuboid(
        &self,
        patches: &mut Vec<Patch>,
        half_extents: DVec3,
    ) -> Result<ObjectPatches, crate::SimError> {
        let h = half_extents.to_array();
        let mut faces = [FaceGrid::default(); 6];
        for a in 0..3 {
            let (b, c) = ((a + 1) % 3, (a + 2) % 3);
            let axis = |k: usize| {
                let mut v = DVec3::ZERO;
                v[k] = 1.0;
                v
            };
            let (eu, ev) = (self.edge(axis(b)), self.edge(axis(c)));
            let (nu, nv) = (
                (2.0 * h[b] / eu).ceil().max(1.0),
                (2.0 * h[c] / ev).ceil().max(1.0),
            );
            self.check(patches.len() as f64 + 6.0 * nu * nv)?;
            let (nu, nv) = (nu as usize, nv as usize);
            let (du, dv) = (2.0 * h[b] / nu as f64, 2.0 * h[c] / nv as f64);
            for (s, sign) in [-1.0, 1.0].into_iter().enumerate() {
                faces[2 * a + s] = FaceGrid {
                    first: patches.len(),
                    nu,
                    nv,
                };
                for i in 0..nu {
                    for j in 0..nv {
                        let mut p = DVec3::ZERO;
                        p[a] = sign * h[a];
                        p[b] = -h[b] + (i as f64 + 0.5) * du;
                        p[c] = -h[c] + (j as f64 + 0.5) * dv;
                        self.push(patches, p, axis(a) * sign, du * dv);
                    }
                }
            }
        }
        Ok(ObjectPatches::Cuboid {
            half: half_extents,
            faces,
        })
    }

    /// A cylinder: an (angle, height) grid on its side, square grids on its caps.
    fn cylinder(
        &self,
        patches: &mut Vec<Patch>,
        half_height: f64,
        radius: f64,
    ) -> Result<ObjectPatches, crate::SimError> {
        let axis_vertical = self.pose.transform_vector(DVec3::Z).z.abs() > std::f64::consts::FRAC_1_SQRT_2;
        let (e_height, e_around) = if axis_vertical {
            (self.vertical_m, self.horizontal_m)
        } else {
            (self.horizontal_m, self.vertical_m.min(self.horizontal_m))
        };
        let n_angle = (std::f64::consts::TAU * radius / e_around).ceil().max(6.0);
        let n_height = (2.0 * half_height / e_height).ceil().max(1.0);
        let n_cap = (2.0 * radius / self.horizontal_m.min(self.vertical_m))
            .ceil()
            .max(1.0);
        self.check(patches.len() as f64 + n_angle * n_height + 2.0 * n_cap * n_cap)?;
        let (n_angle, n_height, n_cap) = (n_angle as usize, n_height as usize, n_cap as usize);
        let first = patches.len();
        let dz = 2.0 * half_height / n_height as f64;
        let arc = std::f64::consts::TAU * radius / n_angle as f64;
        for i in 0..n_angle {
            let phi = (i as f64 + 0.5) * std::f64::consts::TAU / n_angle as f64;
            let n = DVec3::new(phi.cos(), phi.sin(), 0.0);
            for j in 0..n_height {
                let z = -half_height + (j as f64 + 0.5) * dz;
                self.push(patches, n * radius + DVec3::Z * z, n, arc * dz);
            }
        }
        let d = 2.0 * radius / n_cap as f64;
        for sign in [-1.0, 1.0] {
            for i in 0..n_cap {
                for j in 0..n_cap {
                    let (x, y) = (-radius + (i as f64 + 0.5) * d, -radius + (j as f64 + 0.5) * d);
                    self.push(
                        patches,
                        DVec3::new(x, y, sign * half_height),
                        DVec3::Z * sign,
                        d * d,
                    );
                }
            }
        }
        Ok(ObjectPatches::Cylinder {
            first,
            n_angle,
            n_height,
            half_height,
            radius,
            n_cap,
        })
    }

    /// A ball: a (latitude, longitude) grid of equal-angle cells.
    fn ball(&self, patches: &mut Vec<Patch>, radius: f64) -> Result<ObjectPatches, crate::SimError> {
        let e = self.vertical_m.min(self.horizontal_m);
        let n_lat = (std::f64::consts::PI * radius / e).ceil().max(4.0);
        let n_lon = (std::f64::consts::TAU * radius / e).ceil().max(8.0);
        self.check(patches.len() as f64 + n_lat * n_lon)?;
        let (n_lat, n_lon) = (n_lat as usize, n_lon as usize);
        let first = patches.len();
        for i in 0..n_lat {
            let (t0, t1) = (
                std::f64::consts::PI * i as f64 / n_lat as f64,
                std::f64::consts::PI * (i + 1) as f64 / n_lat as f64,
            );
            let theta = 0.5 * (t0 + t1);
            let band = std::f64::consts::TAU * radius * radius * (t0.cos() - t1.cos());
            for j in 0..n_lon {
                let phi = (j as f64 + 0.5) * std::f64::consts::TAU / n_lon as f64;
                let n = DVec3::new(theta.sin() * phi.cos(), theta.sin() * phi.sin(), theta.cos());
                self.push(patches, n * radius, n, band / n_lon as f64);
            }
        }
        Ok(ObjectPatches::Ball { first, n_lat, n_lon })
    }

    /// A mesh: one patch per triangle, at its centroid.
    fn mesh(
        &self,
        patches: &mut Vec<Patch>,
        vertices: &[DVec3],
        indices: &[[u32; 3]],
    ) -> Result<ObjectPatches, crate::SimError> {
        self.check(patches.len() as f64 + indices.len() as f64)?;
        let first = patches.len();
        for t in indices {
            let [a, b, c] = t.map(|i| vertices[i as usize]);
            let cross = (b - a).cross(c - a);
            let area = 0.5 * cross.length();
            let n = if area > 0.0 {
                cross / (2.0 * area)
            } else {
                DVec3::Z
            };
            self.push(patches, (a + b + c) / 3.0, n, area);
        }
        Ok(ObjectPatches::Mesh { first })
    }
}

impl SurfacePatches {
    /// Cuts the surfaces of the objects whose material satisfies `patched` into patches of
    /// about `vertical_m` high and `horizontal_m` wide. Fails (before allocating) beyond
    /// [`MAX_PATCHES`].
    pub fn new(
        geometry: &Geometry,
        patched: impl Fn(usize) -> bool,
        vertical_m: f64,
        horizontal_m: f64,
    ) -> Result<Self, crate::SimError> {
        let mut patches = Vec::new();
        let mut objects = Vec::new();
        for object in geometry.objects() {
            let spec = &object.spec;
            if !patched(spec.material) {
                objects.push(ObjectPatches::None);
                continue;
            }
            let cutter = Cutter {
                object: object.id,
                material: spec.material,
                pose: &spec.world_from_object,
                name: &spec.name,
                vertical_m,
                horizontal_m,
            };
            objects.push(match &spec.shape {
                ShapeKind::Cuboid { half_extents } => cutter.cuboid(&mut patches, *half_extents)?,
                ShapeKind::Cylinder { half_height, radius } => {
                    cutter.cylinder(&mut patches, *half_height, *radius)?
                }
                ShapeKind::Ball { radius } => cutter.ball(&mut patches, *radius)?,
                ShapeKind::TriMesh { vertices, indices } => cutter.mesh(&mut patches, vertices, indices)?,
            });
        }
        Ok(Self { patches, objects })
    }

    /// Every patch.
    pub fn patches(&self) -> &[Patch] {
        &self.patches
    }

    /// Number of patches.
    pub fn len(&self) -> usize {
        self.patches.len()
    }

    /// True when no surface is patched.
    pub fn is_empty(&self) -> bool {
        self.patches.is_empty()
    }

    /// The patch a ray hit landed on, if its object is patched. `triangle` is the mesh
    /// triangle's index for meshes (ignored otherwise).
    pub fn patch_of(&self, geometry: &Geometry, hit: &Hit) -> Option<usize> {
        let kind = self.objects.get(hit.object as usize)?;
        if matches!(kind, ObjectPatches::None) {
            return None;
        }
        let pose = &geometry.object(hit.object).spec.world_from_object;
        let local = pose.inverse().transform_point(hit.point_in_world);
        let normal = pose.inverse().transform_vector(hit.normal_in_world);
        let cell = |x: f64, lo: f64, size: f64, n: usize| -> usize {
            (((x - lo) / size * n as f64).floor().max(0.0) as usize).min(n - 1)
        };
        Some(match kind {
            ObjectPatches::None => return None,
            ObjectPatches::Cuboid { half, faces } => {
                let n = normal.to_array();
                let a = (0..3)
                    .max_by(|&i, &j| n[i].abs().total_cmp(&n[j].abs()))
                    .unwrap_or(0);
                let s = usize::from(n[a] > 0.0);
                let g = faces[2 * a + s];
                let (b, c) = ((a + 1) % 3, (a + 2) % 3);
                let h = half.to_array();
                let p = local.to_array();
                g.first + cell(p[b], -h[b], 2.0 * h[b], g.nu) * g.nv + cell(p[c], -h[c], 2.0 * h[c], g.nv)
            }
            ObjectPatches::Cylinder {
                first,
                n_angle,
                n_height,
                half_height,
                radius,
                n_cap,
            } => {
                if normal.z.abs() > 0.9 && (local.z.abs() - half_height).abs() < 1e-3 * half_height.max(1e-3)
                {
                    let side = usize::from(local.z > 0.0);
                    first
                        + n_angle * n_height
                        + side * n_cap * n_cap
                        + cell(local.x, -radius, 2.0 * radius, *n_cap) * n_cap
                        + cell(local.y, -radius, 2.0 * radius, *n_cap)
                } else {
                    let phi = local.y.atan2(local.x).rem_euclid(std::f64::consts::TAU);
                    first
                        + cell(phi, 0.0, std::f64::consts::TAU, *n_angle) * n_height
                        + cell(local.z, -half_height, 2.0 * half_height, *n_height)
                }
            }
            ObjectPatches::Ball { first, n_lat, n_lon } => {
                let r = local.length().max(1e-12);
                let theta = (local.z / r).clamp(-1.0, 1.0).acos();
                let phi = local.y.atan2(local.x).rem_euclid(std::f64::consts::TAU);
                first
                    + cell(theta, 0.0, std::f64::consts::PI, *n_lat) * n_lon
                    + cell(phi, 0.0, std::f64::consts::TAU, *n_lon)
            }
            ObjectPatches::Mesh { first } => {
                // The nearest triangle centre of the object (meshes are small here).
                let range = *first..self.objects_end(hit.object as usize, *first);
                range.min_by(|&i, &j| {
                    self.patches[i]
                        .center
                        .distance_squared(hit.point_in_world)
                        .total_cmp(&self.patches[j].center.distance_squared(hit.point_in_world))
                })?
            }
        })
    }

    /// One past the last patch of object `k` (whose first patch is `first`).
    fn objects_end(&self, k: usize, first: usize) -> usize {
        self.patches[first..]
            .iter()
            .position(|p| p.object as usize != k)
            .map_or(self.patches.len(), |n| first + n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{ObjectSpec, RigidTransform};
    use glam::DQuat;

    fn scene() -> Geometry {
        Geometry::new(vec![
            ObjectSpec {
                name: "wall".into(),
                shape: ShapeKind::Cuboid {
                    half_extents: DVec3::new(2.0, 0.05, 1.2),
                },
                world_from_object: RigidTransform::new(
                    DQuat::from_rotation_z(0.3),
                    DVec3::new(0.0, 2.0, 1.2),
                ),
                material: 0,
            },
            ObjectSpec {
                name: "pipe".into(),
                shape: ShapeKind::Cylinder {
                    half_height: 0.5,
                    radius: 0.05,
                },
                world_from_object: RigidTransform::from_translation(DVec3::new(1.0, 0.0, 1.0)),
                material: 1,
            },
            ObjectSpec {
                name: "bulb".into(),
                shape: ShapeKind::Ball { radius: 0.1 },
                world_from_object: RigidTransform::from_translation(DVec3::new(-1.0, 0.0, 1.0)),
                material: 0,
            },
        ])
        .unwrap()
    }

    /// Property: the patches of each object tile its surface (their areas add up to it), and a
    /// ray hit lands on the patch whose centre is nearest the hit point among the object's
    /// patches on that side.
    #[test]
    fn patches_tile_and_hits_find_them() {
        let g = scene();
        let p = SurfacePatches::new(&g, |_| true, 0.05, 0.2).unwrap();
        let area = |o: u32| -> f64 {
            p.patches()
                .iter()
                .filter(|q| q.object == o)
                .map(|q| q.area_m2)
                .sum()
        };
        let wall = 2.0 * (4.0 * 0.1 + 4.0 * 2.4 + 0.1 * 2.4);
        assert!((area(0) / wall - 1.0).abs() < 1e-12);
        let pipe = std::f64::consts::TAU * 0.05 * 1.0;
        let caps = 2.0 * (0.1f64 * 0.1); // square cap grids over the disks' bounding squares
        assert!(((area(1) - caps) / pipe - 1.0).abs() < 0.02, "{}", area(1));
        let ball = 4.0 * std::f64::consts::PI * 0.01;
        assert!((area(2) / ball - 1.0).abs() < 1e-9);
        let origin = DVec3::new(0.3, 0.0, 1.1);
        for dir in [
            DVec3::new(0.1, 1.0, 0.3),
            DVec3::new(-0.5, 1.0, -0.4),
            DVec3::new(1.0, 0.0, -0.1),
            DVec3::new(-1.0, 0.01, -0.07),
        ] {
            let hit = g.closest_hit(origin, dir.normalize(), 50.0).unwrap();
            let k = p.patch_of(&g, &hit).unwrap();
            let patch = p.patches()[k];
            assert_eq!(patch.object, hit.object);
            // (A 6-sector pipe's patch normals are within 30 degrees of the surface's.)
            assert!(
                patch.normal.dot(hit.normal_in_world) > 0.85,
                "same side: object {} patch {patch:?} hit {hit:?}",
                hit.object
            );
            let nearest = p
                .patches()
                .iter()
                .filter(|q| q.object == hit.object && q.normal.dot(hit.normal_in_world) > 0.5)
                .map(|q| q.center.distance(hit.point_in_world))
                .fold(f64::INFINITY, f64::min);
            assert!(
                patch.center.distance(hit.point_in_world) <= nearest + 0.08,
                "object {}: {} vs {nearest}",
                hit.object,
                patch.center.distance(hit.point_in_world)
            );
        }
        // Patches follow world height: a vertical wall's patches are 5 cm high.
        let wall_patch = p
            .patches()
            .iter()
            .find(|q| q.object == 0 && q.normal.y.abs() > 0.9)
            .unwrap();
        assert!((wall_patch.area_m2 - 0.05 * 4.0 / 20.0).abs() < 1e-12);
        assert!(SurfacePatches::new(&g, |_| true, 1e-5, 1e-5).is_err());
    }
}
