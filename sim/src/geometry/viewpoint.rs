//! Many rays from one origin: a light buffer (Haines and Greenberg, 1986) that answers the
//! closest-hit queries of a camera, a LIDAR scan position or any sensor at a fixed point.
//!
//! Directions from the origin are binned on the six faces of a cube. Every surface piece that
//! can be seen from the origin is listed in the cells its angular footprint covers
//! (conservatively), sorted by its distance from the origin; a ray tests its cell's pieces in
//! that order and stops as soon as the next one lies beyond the closest hit found. Back faces
//! of boxes are dropped (box faces are one-sided, so they can never be hit from behind), and
//! large faces are cut into tiles so the distance ordering is tight. Answers equal
//! those of [`Geometry::closest_hit`], with the same leaf tests.

use super::leaf::{EDGE_TOLERANCE_M, Leaf, LeafKind, cuboid_faces};
use super::{Geometry, Hit};
use crate::geometry::ShapeKind;
use glam::{DVec3, Vec3};

/// One piece listed in a cell, with a lower bound of its distance from the origin.
#[derive(Clone, Copy, Debug)]
struct Entry {
    leaf: u32,
    min_distance: f32,
}

/// Cells per cube-face side.
const RESOLUTION: usize = 64;
/// Largest tile side of a box face, m.
const MAX_TILE_M: f32 = 1.0;

/// A face tile prepared for rays from the origin: with `p(t) = origin + t d`, the ray meets
/// the tile's plane at `t = plane / (d . n)` and the tile when its in-plane coordinates
/// `ou + t (d . u)`, `ov + t (d . v)` lie within the half sizes.
#[derive(Clone, Copy, Debug)]
struct PreparedQuad {
    n: Vec3,
    u: Vec3,
    v: Vec3,
    plane: f32,
    ou: f32,
    ov: f32,
    hu: f32,
    hv: f32,
}

impl PreparedQuad {
    #[inline(always)]
    fn distance(&self, d: Vec3, t_max: f32) -> f32 {
        let denom = d.dot(self.n);
        let t = self.plane / denom;
        if !(t >= 0.0 && t < t_max) {
            return f32::INFINITY;
        }
        if (self.ou + t * d.dot(self.u)).abs() > self.hu || (self.ov + t * d.dot(self.v)).abs() > self.hv {
            return f32::INFINITY;
        }
        t
    }
}

#[derive(Clone, Copy, Debug)]
enum Piece {
    Quad(PreparedQuad),
    Other,
}

/// A light buffer of a geometry around one origin.
///
/// ```
/// use glam::DVec3;
/// use sim::{Geometry, ObjectSpec, RigidTransform, ShapeKind};
/// use sim::geometry::Viewpoint;
/// let g = Geometry::new(vec![ObjectSpec {
///     name: "wall".into(),
///     shape: ShapeKind::Cuboid { half_extents: DVec3::new(0.1, 3.0, 3.0) },
///     world_from_object: RigidTransform::from_translation(DVec3::new(4.1, 0.0, 0.0)),
///     material: 0,
/// }]).unwrap();
/// let view = Viewpoint::new(&g, DVec3::ZERO);
/// let dir = DVec3::new(1.0, 0.2, -0.1).normalize();
/// let (a, b) = (view.closest_distance(dir, 50.0).unwrap(), g.closest_distance(DVec3::ZERO, dir, 50.0).unwrap());
/// assert!((a - b).abs() < 1e-5);
/// ```
#[derive(Clone, Debug)]
pub struct Viewpoint<'g> {
    geometry: &'g Geometry,
    origin: DVec3,
    origin_f32: Vec3,
    leaves: Vec<Leaf>,
    pieces: Vec<Piece>,
    cell_start: Vec<u32>,
    entries: Vec<Entry>,
}

/// The cube face and cell of a direction.
#[inline(always)]
fn cell_of(d: Vec3) -> usize {
    let a = d.abs();
    let (face, s, t, m) = if a.x >= a.y && a.x >= a.z {
        (if d.x >= 0.0 { 0 } else { 1 }, d.y, d.z, a.x)
    } else if a.y >= a.z {
        (if d.y >= 0.0 { 2 } else { 3 }, d.z, d.x, a.y)
    } else {
        (if d.z >= 0.0 { 4 } else { 5 }, d.x, d.y, a.z)
    };
    let half_n = 0.5 * RESOLUTION as f32;
    let inv = half_n / m;
    let i = ((s * inv + half_n) as usize).min(RESOLUTION - 1);
    let j = ((t * inv + half_n) as usize).min(RESOLUTION - 1);
    (face * RESOLUTION + i) * RESOLUTION + j
}

/// (major axis, sign, first minor axis, second minor axis) of each cube face, matching
/// [`cell_of`].
const FACES: [(usize, f32, usize, usize); 6] = [
    (0, 1.0, 1, 2),
    (0, -1.0, 1, 2),
    (1, 1.0, 2, 0),
    (1, -1.0, 2, 0),
    (2, 1.0, 0, 1),
    (2, -1.0, 0, 1),
];

/// A convex polygon of at most 8 vertices, relative to the origin.
#[derive(Clone, Copy)]
struct Poly {
    points: [Vec3; 8],
    len: usize,
}

impl Poly {
    fn new(points: &[Vec3]) -> Self {
        let mut p = Poly {
            points: [Vec3::ZERO; 8],
            len: points.len().min(8),
        };
        p.points[..p.len].copy_from_slice(&points[..p.len]);
        p
    }

    /// The part with `sign * p[axis] >= eps` (one Sutherland-Hodgman step).
    fn clip(&self, axis: usize, sign: f32, eps: f32) -> Poly {
        let mut out = Poly {
            points: [Vec3::ZERO; 8],
            len: 0,
        };
        for k in 0..self.len {
            let (p, q) = (self.points[k], self.points[(k + 1) % self.len]);
            let (dp, dq) = (sign * p[axis] - eps, sign * q[axis] - eps);
            if dp >= 0.0 && out.len < 8 {
                out.points[out.len] = p;
                out.len += 1;
            }
            if (dp >= 0.0) != (dq >= 0.0) && out.len < 8 {
                out.points[out.len] = p + (q - p) * (dp / (dp - dq));
                out.len += 1;
            }
        }
        out
    }
}

/// Calls `mark` for every cell a convex polygon (relative to the origin) may cover.
fn cover(poly: &Poly, mut mark: impl FnMut(usize)) {
    let n = RESOLUTION as f32;
    let scale = poly.points[..poly.len]
        .iter()
        .map(|p| p.abs().max_element())
        .fold(0.0_f32, f32::max);
    let eps = 1e-6 * scale.max(1e-3);
    for (face, &(a, sign, b, c)) in FACES.iter().enumerate() {
        let clipped = poly.clip(a, sign, eps);
        if clipped.len == 0 {
            continue;
        }
        let (mut s0, mut s1, mut t0, mut t1) =
            (f32::INFINITY, f32::NEG_INFINITY, f32::INFINITY, f32::NEG_INFINITY);
        for p in &clipped.points[..clipped.len] {
            let m = sign * p[a];
            let (s, t) = (p[b] / m, p[c] / m);
            s0 = s0.min(s);
            s1 = s1.max(s);
            t0 = t0.min(t);
            t1 = t1.max(t);
        }
        let to_cell = |x: f32| (((x.clamp(-1.0, 1.0) + 1.0) * 0.5 * n) as usize).min(RESOLUTION - 1);
        // A small margin in tangent space absorbs rounding at cell borders.
        const MARGIN: f32 = 1e-4;
        let (i0, i1) = (to_cell(s0 - MARGIN), to_cell(s1 + MARGIN));
        let (j0, j1) = (to_cell(t0 - MARGIN), to_cell(t1 + MARGIN));
        for i in i0..=i1 {
            for j in j0..=j1 {
                mark((face * RESOLUTION + i) * RESOLUTION + j);
            }
        }
    }
}

/// Distance from `o` to an axis-aligned box.
fn box_distance(o: Vec3, lo: Vec3, hi: Vec3) -> f32 {
    (lo - o).max(o - hi).max(Vec3::ZERO).length()
}

/// The pieces a viewpoint at `o` can see: box faces tiled and back-face culled (faces are
/// one-sided, as in the BVH), every other leaf as it is in the BVH.
fn visible_leaves(geometry: &Geometry, o: Vec3) -> Vec<Leaf> {
    // Pieces: box faces tiled and back-face culled (faces are one-sided, as in the BVH),
    // every other leaf as it is in the BVH.
    let mut leaves: Vec<Leaf> = Vec::new();
    for object in geometry.objects() {
        if let ShapeKind::Cuboid { half_extents } = object.spec.shape {
            let pose = object.spec.world_from_object;
            for leaf in cuboid_faces(
                object.id,
                pose.translation.as_vec3(),
                pose.rotation.as_quat(),
                half_extents.as_vec3(),
                MAX_TILE_M,
            ) {
                if let LeafKind::Quad { center, normal, .. } = leaf.kind
                    && (o - center).dot(normal) <= 0.0
                {
                    continue;
                }
                leaves.push(leaf);
            }
        }
    }
    leaves.extend(
        geometry
            .leaves()
            .iter()
            .filter(|l| !matches!(l.kind, LeafKind::Quad { .. }))
            .copied(),
    );

    leaves
}

/// One piece as seen from `o`: its least distance, the polygons (relative to `o`) whose cells
/// it may cover, and what the closest-hit test keeps of it.
fn prepare(leaf: &Leaf, o: Vec3) -> (f32, [Option<Poly>; 6], Piece) {
    let piece;
    let min_distance;
    let mut polygons: [Option<Poly>; 6] = [None; 6];
    match leaf.kind {
        LeafKind::Quad {
            center,
            normal,
            axis_u,
            axis_v,
            half_u,
            half_v,
        } => {
            let rel = o - center;
            let along = rel - normal * rel.dot(normal);
            let nearest = axis_u * along.dot(axis_u).clamp(-half_u, half_u)
                + axis_v * along.dot(axis_v).clamp(-half_v, half_v);
            min_distance = (rel - nearest).length();
            let (u, v) = (axis_u * half_u, axis_v * half_v);
            polygons[0] = Some(Poly::new(&[
                center - u - v - o,
                center + u - v - o,
                center + u + v - o,
                center - u + v - o,
            ]));
            piece = Piece::Quad(PreparedQuad {
                n: normal,
                u: axis_u,
                v: axis_v,
                plane: (center - o).dot(normal),
                ou: rel.dot(axis_u),
                ov: rel.dot(axis_v),
                hu: half_u + EDGE_TOLERANCE_M,
                hv: half_v + EDGE_TOLERANCE_M,
            });
        }
        LeafKind::Triangle { v0, e1, e2 } => {
            min_distance = box_distance(o, leaf.aabb.min.into(), leaf.aabb.max.into());
            polygons[0] = Some(Poly::new(&[v0 - o, v0 + e1 - o, v0 + e2 - o]));
            piece = Piece::Other;
        }
        LeafKind::Ball { .. } | LeafKind::Parry => {
            let (lo, hi): (Vec3, Vec3) = (leaf.aabb.min.into(), leaf.aabb.max.into());
            min_distance = box_distance(o, lo, hi);
            let corner = |k: usize| {
                Vec3::new(
                    if k & 1 == 0 { lo.x } else { hi.x },
                    if k & 2 == 0 { lo.y } else { hi.y },
                    if k & 4 == 0 { lo.z } else { hi.z },
                ) - o
            };
            for (slot, (a, b, c, d)) in [
                (0, 1, 3, 2),
                (4, 5, 7, 6),
                (0, 1, 5, 4),
                (2, 3, 7, 6),
                (0, 2, 6, 4),
                (1, 3, 7, 5),
            ]
            .into_iter()
            .enumerate()
            {
                polygons[slot] = Some(Poly::new(&[corner(a), corner(b), corner(c), corner(d)]));
            }
            piece = Piece::Other;
        }
    }
    (min_distance, polygons, piece)
}

/// The per-cell runs of the `(cell, min distance, piece)` triples, by a counting sort on the
/// cell, each run sorted by distance (then piece) and without repeats: each cell's first entry
/// and the entries.
fn cell_runs(cells: usize, triples: &[(u32, f32, u32)]) -> (Vec<u32>, Vec<Entry>) {
    // Counting sort by cell, then each cell's short run by distance.
    let mut cell_start = vec![0u32; cells + 1];
    for &(cell, _, _) in triples {
        cell_start[cell as usize + 1] += 1;
    }
    for k in 0..cells {
        cell_start[k + 1] += cell_start[k];
    }
    let mut fill = cell_start.clone();
    let mut entries = vec![
        Entry {
            leaf: 0,
            min_distance: 0.0
        };
        triples.len()
    ];
    for &(cell, min_distance, leaf) in triples {
        let slot = &mut fill[cell as usize];
        entries[*slot as usize] = Entry { leaf, min_distance };
        *slot += 1;
    }
    // Sort and deduplicate each run in place, compacting the array.
    let mut write = 0usize;
    let mut new_start = vec![0u32; cells + 1];
    for k in 0..cells {
        let (a, b) = (cell_start[k] as usize, cell_start[k + 1] as usize);
        let run = &mut entries[a..b];
        run.sort_unstable_by(|x, y| {
            x.min_distance
                .total_cmp(&y.min_distance)
                .then(x.leaf.cmp(&y.leaf))
        });
        new_start[k] = write as u32;
        for i in a..b {
            let e = entries[i];
            if !entries[new_start[k] as usize..write]
                .iter()
                .any(|w| w.leaf == e.leaf)
            {
                entries[write] = e;
                write += 1;
            }
        }
    }
    new_start[cells] = write as u32;
    entries.truncate(write);
    (new_start, entries)
}

impl<'g> Viewpoint<'g> {
    /// Builds the light buffer of `geometry` around `origin`.
    pub fn new(geometry: &'g Geometry, origin: DVec3) -> Self {
        let o = origin.as_vec3();
        let leaves = visible_leaves(geometry, o);
        let cells = 6 * RESOLUTION * RESOLUTION;
        // (cell, min distance, piece) triples, then sorted into per-cell runs.
        let mut triples: Vec<(u32, f32, u32)> = Vec::new();
        let mut pieces = Vec::with_capacity(leaves.len());
        for (index, leaf) in leaves.iter().enumerate() {
            let (min_distance, polygons, piece) = prepare(leaf, o);
            pieces.push(piece);
            let bound = (min_distance * (1.0 - 1e-6) - 1e-6).max(0.0);
            if min_distance <= 0.0 {
                // The origin touches the piece's bounds: every direction may meet it.
                triples.extend((0..cells as u32).map(|c| (c, bound, index as u32)));
                continue;
            }
            for poly in polygons.iter().flatten() {
                cover(poly, |cell| triples.push((cell as u32, bound, index as u32)));
            }
        }
        let (cell_start, entries) = cell_runs(cells, &triples);
        Self {
            geometry,
            origin,
            origin_f32: o,
            leaves,
            pieces,
            cell_start,
            entries,
        }
    }

    /// The origin of every ray.
    pub fn origin(&self) -> DVec3 {
        self.origin
    }

    #[inline]
    fn closest_leaf(&self, dir: DVec3, max_distance: f64) -> Option<(usize, f32)> {
        let d = dir.as_vec3();
        let cell = cell_of(d);
        let (a, b) = (self.cell_start[cell] as usize, self.cell_start[cell + 1] as usize);
        let mut best = max_distance as f32;
        let mut found = None;
        for e in &self.entries[a..b] {
            if e.min_distance >= best {
                break;
            }
            let i = e.leaf as usize;
            let t = match &self.pieces[i] {
                Piece::Quad(q) => q.distance(d, best),
                Piece::Other => self
                    .geometry
                    .leaf_distance(&self.leaves[i], self.origin_f32, d, best),
            };
            if t < best {
                best = t;
                found = Some(i);
            }
        }
        found.map(|i| (i, best))
    }

    /// The closest surface along the unit direction `dir` from the origin, with its normal.
    pub fn closest_hit(&self, dir: DVec3, max_distance: f64) -> Option<Hit> {
        let (i, t) = self.closest_leaf(dir, max_distance)?;
        Some(self.geometry.hit_on_leaf(&self.leaves[i], self.origin, dir, t))
    }

    /// Distance to the closest surface along the unit direction `dir`; `None` on a miss.
    pub fn closest_distance(&self, dir: DVec3, max_distance: f64) -> Option<f64> {
        self.closest_leaf(dir, max_distance).map(|(_, t)| f64::from(t))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{ObjectSpec, RigidTransform};

    use pipeline::test_input::Lcg;

    /// Property: from several origins, in every direction, the light buffer finds exactly the
    /// BVH's closest hit (same distance, same object).
    #[test]
    fn light_buffer_equals_bvh() {
        let mut specs = Vec::new();
        let mut rng = Lcg::new(7);
        for k in 0..25 {
            let c = DVec3::new(
                rng.uniform() * 10.0 - 5.0,
                rng.uniform() * 10.0 - 5.0,
                rng.uniform() * 4.0,
            );
            let shape = match k % 4 {
                0 | 1 => ShapeKind::Cuboid {
                    half_extents: DVec3::new(
                        0.1 + rng.uniform() * 2.0,
                        0.1 + rng.uniform(),
                        0.05 + rng.uniform(),
                    ),
                },
                2 => ShapeKind::Ball {
                    radius: 0.2 + rng.uniform() * 0.5,
                },
                _ => ShapeKind::Cylinder {
                    half_height: 0.3 + rng.uniform(),
                    radius: 0.1 + rng.uniform() * 0.3,
                },
            };
            specs.push(ObjectSpec {
                name: format!("o{k}"),
                shape,
                world_from_object: RigidTransform::from_euler(
                    rng.uniform(),
                    rng.uniform(),
                    rng.uniform() * 3.0,
                    c,
                ),
                material: 0,
            });
        }
        specs.push(ObjectSpec {
            name: "mesh".into(),
            shape: ShapeKind::TriMesh {
                vertices: vec![
                    DVec3::new(-1.0, -1.0, 0.0),
                    DVec3::new(1.0, -1.0, 0.0),
                    DVec3::new(0.0, 1.0, 0.5),
                ],
                indices: vec![[0, 1, 2]],
            },
            world_from_object: RigidTransform::from_translation(DVec3::new(0.0, 0.0, 6.0)),
            material: 0,
        });
        // An enclosing room so that most rays hit something.
        for (k, (c, h)) in [
            (DVec3::new(0.0, 0.0, -1.5), DVec3::new(9.0, 9.0, 0.5)),
            (DVec3::new(0.0, 0.0, 8.5), DVec3::new(9.0, 9.0, 0.5)),
            (DVec3::new(-8.5, 0.0, 3.5), DVec3::new(0.5, 9.0, 5.0)),
            (DVec3::new(8.5, 0.0, 3.5), DVec3::new(0.5, 9.0, 5.0)),
            (DVec3::new(0.0, -8.5, 3.5), DVec3::new(9.0, 0.5, 5.0)),
        ]
        .into_iter()
        .enumerate()
        {
            specs.push(ObjectSpec {
                name: format!("room{k}"),
                shape: ShapeKind::Cuboid { half_extents: h },
                world_from_object: RigidTransform::from_translation(c),
                material: 0,
            });
        }
        let g = Geometry::new(specs).unwrap();
        let mut checked = 0;
        for _ in 0..6 {
            let origin = DVec3::new(
                rng.uniform() * 12.0 - 6.0,
                rng.uniform() * 12.0 - 6.0,
                rng.uniform() * 5.0,
            );
            if g.solid_containing(origin).is_some() {
                continue;
            }
            let view = Viewpoint::new(&g, origin);
            for _ in 0..20000 {
                let d = DVec3::new(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5).normalize();
                let a = g.closest_hit(origin, d, 100.0);
                let b = view.closest_hit(d, 100.0);
                match (a, b) {
                    (None, None) => {}
                    (Some(a), Some(b)) => {
                        assert!(
                            (a.distance - b.distance).abs() < 1e-5 * (1.0 + a.distance),
                            "{a:?} vs {b:?}"
                        );
                        checked += 1;
                    }
                    _ => panic!("origin {origin} dir {d}: bvh {a:?}, light buffer {b:?}"),
                }
            }
        }
        assert!(checked > 50000, "{checked}");
    }
}
