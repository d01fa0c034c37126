//! BVH primitives: the pieces objects are split into for ray casting. A cuboid becomes its six
//! faces (exact rectangles), a mesh its triangles, a ball stays analytic, a cylinder is cast by
//! parry. Small flat primitives keep the BVH tight around the surfaces of a room-like scene,
//! where whole-object boxes would all contain the viewer.

use glam::{Quat, Vec3, Vec3A};
use obvhs::Boundable;
use obvhs::aabb::Aabb;

/// Tolerance of the in-face tests, m (absolute, so a face and its tiles accept the same
/// points): edges shared by two faces never let a ray slip between them.
pub(crate) const EDGE_TOLERANCE_M: f32 = 2e-5;
/// Tolerance of the barycentric test of triangles.
const EDGE_EPS: f32 = 1e-5;

#[derive(Clone, Copy, Debug)]
pub(crate) enum LeafKind {
    /// A rectangle: centre, unit normal, unit in-plane axes and half-lengths.
    Quad {
        center: Vec3,
        normal: Vec3,
        axis_u: Vec3,
        axis_v: Vec3,
        half_u: f32,
        half_v: f32,
    },
    /// A triangle: a vertex and the two edges from it.
    Triangle { v0: Vec3, e1: Vec3, e2: Vec3 },
    /// A sphere.
    Ball { center: Vec3, radius: f32 },
    /// Anything else: parry casts the object's shape.
    Parry,
}

/// One BVH primitive and the object it belongs to.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Leaf {
    pub kind: LeafKind,
    pub object: u32,
    pub aabb: Aabb,
}

impl Boundable for Leaf {
    fn aabb(&self) -> Aabb {
        self.aabb
    }
}

/// A leaf's box, padded beyond the edge tolerance so the BVH never culls a point the leaf
/// test accepts.
fn padded(lo: Vec3, hi: Vec3) -> Aabb {
    let pad = Vec3::splat(2.0 * EDGE_TOLERANCE_M) + (hi - lo).abs() * 1e-6;
    Aabb::new(Vec3A::from(lo - pad), Vec3A::from(hi + pad))
}

/// The six faces of a cuboid of half extents `half` at `center` rotated by `rotation`, each
/// cut into tiles no longer than `max_tile` on a side (small flat leaves give tight BVH nodes).
pub(crate) fn cuboid_faces(
    object: u32,
    center: Vec3,
    rotation: Quat,
    half: Vec3,
    max_tile: f32,
) -> Vec<Leaf> {
    let axes = [rotation * Vec3::X, rotation * Vec3::Y, rotation * Vec3::Z];
    let h = [half.x, half.y, half.z];
    let mut leaves = Vec::new();
    for a in 0..3 {
        let (b, c) = ((a + 1) % 3, (a + 2) % 3);
        let (nb, nc) = (
            ((2.0 * h[b] / max_tile).ceil().max(1.0)) as usize,
            ((2.0 * h[c] / max_tile).ceil().max(1.0)) as usize,
        );
        let (tb, tc) = (h[b] / nb as f32, h[c] / nc as f32);
        for sign in [-1.0_f32, 1.0] {
            let normal = axes[a] * sign;
            let face_center = center + normal * h[a];
            let (u, v) = (axes[b], axes[c]);
            for i in 0..nb {
                for j in 0..nc {
                    let offset_u = -h[b] + (2 * i + 1) as f32 * tb;
                    let offset_v = -h[c] + (2 * j + 1) as f32 * tc;
                    let tile_center = face_center + u * offset_u + v * offset_v;
                    let corner_offsets = [u * tb + v * tc, u * tb - v * tc];
                    let extent = corner_offsets[0].abs().max(corner_offsets[1].abs());
                    leaves.push(Leaf {
                        kind: LeafKind::Quad {
                            center: tile_center,
                            normal,
                            axis_u: u,
                            axis_v: v,
                            half_u: tb,
                            half_v: tc,
                        },
                        object,
                        aabb: padded(tile_center - extent, tile_center + extent),
                    });
                }
            }
        }
    }
    leaves
}

/// A triangle leaf from world-space vertices.
pub(crate) fn triangle(object: u32, a: Vec3, b: Vec3, c: Vec3) -> Leaf {
    Leaf {
        kind: LeafKind::Triangle {
            v0: a,
            e1: b - a,
            e2: c - a,
        },
        object,
        aabb: padded(a.min(b).min(c), a.max(b).max(c)),
    }
}

/// A ball leaf.
pub(crate) fn ball(object: u32, center: Vec3, radius: f32) -> Leaf {
    Leaf {
        kind: LeafKind::Ball { center, radius },
        object,
        aabb: padded(center - radius, center + radius),
    }
}

/// Ray against the outward side of a box face; the distance or infinity.
#[inline(always)]
pub(crate) fn ray_quad(
    origin: Vec3,
    dir: Vec3,
    t_max: f32,
    center: Vec3,
    normal: Vec3,
    axis_u: Vec3,
    axis_v: Vec3,
    half_u: f32,
    half_v: f32,
) -> f32 {
    // Box faces are one-sided: a ray counts a face only when it enters the box through it.
    let denom = dir.dot(normal);
    if denom >= 0.0 {
        return f32::INFINITY;
    }
    let t = (center - origin).dot(normal) / denom;
    if !(t >= 0.0 && t < t_max) {
        return f32::INFINITY;
    }
    let p = origin + dir * t - center;
    if p.dot(axis_u).abs() <= half_u + EDGE_TOLERANCE_M && p.dot(axis_v).abs() <= half_v + EDGE_TOLERANCE_M {
        t
    } else {
        f32::INFINITY
    }
}

/// Ray against a triangle (either side, Moller-Trumbore with edge tolerance).
#[inline(always)]
pub(crate) fn ray_triangle(origin: Vec3, dir: Vec3, t_max: f32, v0: Vec3, e1: Vec3, e2: Vec3) -> f32 {
    let p = dir.cross(e2);
    let det = e1.dot(p);
    if det.abs() < 1e-12 {
        return f32::INFINITY;
    }
    let inv = 1.0 / det;
    let s = origin - v0;
    let u = s.dot(p) * inv;
    if !(-EDGE_EPS..=1.0 + EDGE_EPS).contains(&u) {
        return f32::INFINITY;
    }
    let q = s.cross(e1);
    let v = dir.dot(q) * inv;
    if v < -EDGE_EPS || u + v > 1.0 + EDGE_EPS {
        return f32::INFINITY;
    }
    let t = e2.dot(q) * inv;
    if t >= 0.0 && t < t_max { t } else { f32::INFINITY }
}

/// Ray against a sphere; solid semantics (a ray starting inside hits at 0).
#[inline(always)]
pub(crate) fn ray_ball(origin: Vec3, dir: Vec3, t_max: f32, center: Vec3, radius: f32) -> f32 {
    let o = origin - center;
    let b = o.dot(dir);
    let c = o.length_squared() - radius * radius;
    if c <= 0.0 {
        return 0.0;
    }
    let disc = b * b - c;
    if disc < 0.0 || b > 0.0 {
        return f32::INFINITY;
    }
    let t = -b - disc.sqrt();
    if t < t_max { t.max(0.0) } else { f32::INFINITY }
}
