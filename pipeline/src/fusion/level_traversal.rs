//! Ray traversal of one fusion level by 3D DDA, reporting linear voxel indices.

use crate::GridSpec;
use nalgebra::{Point3, Vector3};

/// `floor(x)` as an integer without a library call (x86-64's baseline has no rounding
/// instruction); `x` is a finite voxel coordinate.
#[inline(always)]
pub(crate) fn floor_i64(x: f64) -> i64 {
    let t = x as i64;
    if (t as f64) > x { t - 1 } else { t }
}

/// Whether a point lies in a grid's box (no division, no rounding).
#[inline(always)]
pub(crate) fn inside(grid: &GridSpec, p: Point3<f64>) -> bool {
    (0..3).all(|a| p[a] >= grid.origin[a] && p[a] < grid.origin[a] + grid.voxel_size[a] * grid.dims[a] as f64)
}

/// Where the ray `origin + s dir` leaves the boxes of the levels finer than `level` that
/// contain its origin: before that distance every voxel of `level` it crosses is covered (a
/// box is convex, so a ray from inside leaves it once and for all). 0 when no finer box holds
/// the origin.
#[inline]
pub(crate) fn covered_until(
    levels: &[GridSpec],
    level: usize,
    origin: Point3<f64>,
    inv_dir: Vector3<f64>,
) -> f64 {
    let mut until = 0.0_f64;
    for finer in &levels[..level] {
        if !inside(finer, origin) {
            continue;
        }
        let hi = finer.max_corner();
        let mut exit = f64::INFINITY;
        for a in 0..3 {
            if inv_dir[a].is_finite() {
                let s_lo = (finer.origin[a] - origin[a]) * inv_dir[a];
                let s_hi = (hi[a] - origin[a]) * inv_dir[a];
                exit = exit.min(s_lo.max(s_hi));
            }
        }
        until = until.max(exit);
    }
    until
}

/// Visits, in order, every voxel of `grid` that the ray `origin + s * dir` passes through for
/// `0 <= s < s_max`, with its linear index ([`GridSpec::linear`]) and the ray interval
/// `[s0, s1)` inside it. `dir` must be a unit vector. This is [`crate::traverse_segment`]
/// (Amanatides and Woo's DDA) specialised for the sensor models: linear indices are stepped by
/// strides, and nothing is allocated.
#[inline]
pub(crate) fn cast<F: FnMut(usize, f64, f64)>(
    grid: &GridSpec,
    origin: Point3<f64>,
    dir: Vector3<f64>,
    s_max: f64,
    visit: F,
) {
    cast_from(grid, origin, dir, 0.0, s_max, visit)
}

/// [`cast`] over `s_start <= s < s_max` only.
#[inline]
pub(crate) fn cast_from<F: FnMut(usize, f64, f64)>(
    grid: &GridSpec,
    origin: Point3<f64>,
    dir: Vector3<f64>,
    s_start: f64,
    s_max: f64,
    mut visit: F,
) {
    if !(s_max > 0.0 && s_max.is_finite()) {
        return;
    }
    let inv: [f64; 3] = std::array::from_fn(|a| 1.0 / dir[a]);
    let Some((s_in, s_out)) = clip_to_grid(grid, origin, dir, &inv, s_start.max(0.0), s_max) else {
        return;
    };
    let dims = [grid.dims[0] as i64, grid.dims[1] as i64, grid.dims[2] as i64];
    let stride = [1_i64, dims[0], dims[0] * dims[1]];
    let CastStart {
        index,
        step,
        next,
        delta,
    } = cast_start(grid, origin, dir, &inv, s_in, dims);
    // The stepping loop keeps every per-axis quantity in its own variable (registers, not an
    // array indexed by the axis). Boundaries are accumulated in f64: the error stays below
    // 1e-12 m over the few hundred steps a ray makes in one level.
    let (mut tx, mut ty, mut tz) = (next[0], next[1], next[2]);
    let (dtx, dty, dtz) = (delta[0], delta[1], delta[2]);
    let (sx, sy, sz) = (step[0], step[1], step[2]);
    let (mut ix, mut iy, mut iz) = (index[0], index[1], index[2]);
    let (nx, ny, nz) = (dims[0], dims[1], dims[2]);
    let (lx, ly, lz) = (sx, sy * stride[1], sz * stride[2]);
    let mut linear = ix + iy * stride[1] + iz * stride[2];
    let mut s = s_in;
    loop {
        if tx <= ty && tx <= tz {
            let end = if tx < s_out { tx } else { s_out };
            if end > s {
                visit(linear as usize, s, end);
                s = end;
            }
            if tx >= s_out {
                break;
            }
            ix += sx;
            if ix < 0 || ix >= nx {
                break;
            }
            linear += lx;
            tx += dtx;
        } else if ty <= tz {
            let end = if ty < s_out { ty } else { s_out };
            if end > s {
                visit(linear as usize, s, end);
                s = end;
            }
            if ty >= s_out {
                break;
            }
            iy += sy;
            if iy < 0 || iy >= ny {
                break;
            }
            linear += ly;
            ty += dty;
        } else {
            let end = if tz < s_out { tz } else { s_out };
            if end > s {
                visit(linear as usize, s, end);
                s = end;
            }
            if tz >= s_out {
                break;
            }
            iz += sz;
            if iz < 0 || iz >= nz {
                break;
            }
            linear += lz;
            tz += dtz;
        }
    }
}

/// The part `[s_in, s_out)` of `[s_start, s_max)` of the ray `origin + s * dir` inside the
/// grid's box (slab method; `inv` holds `1 / dir` per axis), none where the ray misses it.
#[inline(always)]
fn clip_to_grid(
    grid: &GridSpec,
    origin: Point3<f64>,
    dir: Vector3<f64>,
    inv: &[f64; 3],
    s_start: f64,
    s_max: f64,
) -> Option<(f64, f64)> {
    let hi = grid.max_corner();
    let (mut s_in, mut s_out) = (s_start, s_max);
    for a in 0..3 {
        if dir[a] == 0.0 {
            if origin[a] < grid.origin[a] || origin[a] >= hi[a] {
                return None;
            }
        } else {
            let s_lo = (grid.origin[a] - origin[a]) * inv[a];
            let s_hi = (hi[a] - origin[a]) * inv[a];
            s_in = s_in.max(s_lo.min(s_hi));
            s_out = s_out.min(s_lo.max(s_hi));
        }
    }
    (s_in < s_out).then_some((s_in, s_out))
}

/// Where [`cast_from`] starts stepping, per axis: the voxel index at `s_in`, the step (-1, 0
/// or 1), the ray length to the next boundary and between two boundaries.
struct CastStart {
    index: [i64; 3],
    step: [i64; 3],
    next: [f64; 3],
    delta: [f64; 3],
}

/// The [`CastStart`] of the ray `origin + s * dir` entering the grid (of `dims` voxels) at
/// `s_in`; `inv` holds `1 / dir` per axis.
#[inline(always)]
fn cast_start(
    grid: &GridSpec,
    origin: Point3<f64>,
    dir: Vector3<f64>,
    inv: &[f64; 3],
    s_in: f64,
    dims: [i64; 3],
) -> CastStart {
    let mut start = CastStart {
        index: [0; 3],
        step: [0; 3],
        next: [f64::INFINITY; 3],
        delta: [f64::INFINITY; 3],
    };
    for a in 0..3 {
        let size = grid.voxel_size[a];
        let p = origin[a] + dir[a] * s_in;
        let mut i = floor_i64((p - grid.origin[a]) / size);
        // On a face, move into the voxel the ray enters.
        if dir[a] < 0.0 && p == grid.origin[a] + i as f64 * size {
            i -= 1;
        }
        let index = i.clamp(0, dims[a] - 1);
        start.index[a] = index;
        if dir[a] > 0.0 {
            start.step[a] = 1;
            start.next[a] = (grid.origin[a] + (index + 1) as f64 * size - origin[a]) * inv[a];
            start.delta[a] = size * inv[a];
        } else if dir[a] < 0.0 {
            start.step[a] = -1;
            start.next[a] = (grid.origin[a] + index as f64 * size - origin[a]) * inv[a];
            start.delta[a] = -size * inv[a];
        }
    }
    start
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::traverse_segment;

    /// Property: the fusion ray caster visits exactly the voxels and intervals of the exact
    /// segment traversal (itself tested against a fine sampler), on random rays.
    #[test]
    fn equals_segment_traversal() {
        let grid = GridSpec::new(
            Point3::new(-1.0, 0.5, -0.3),
            Vector3::new(0.1, 0.1, 0.1),
            [23, 11, 17],
        )
        .unwrap();
        let mut lcg = crate::test_input::Lcg::new(7);
        let mut next = || lcg.uniform();
        for _ in 0..500 {
            let from = Point3::new(next() * 4.0 - 2.0, next() * 3.0, next() * 3.0 - 1.0);
            let to = Point3::new(next() * 4.0 - 2.0, next() * 3.0, next() * 3.0 - 1.0);
            let len = (to - from).norm();
            let dir = (to - from) / len;
            let mut a = Vec::new();
            traverse_segment(&grid, from, to, |i, s0, s1| a.push((grid.linear(i), s0, s1)));
            let mut b = Vec::new();
            cast(&grid, from, dir, len, |li, s0, s1| b.push((li, s0, s1)));
            assert_eq!(a.len(), b.len(), "{from:?} -> {to:?}");
            for (x, y) in a.iter().zip(&b) {
                assert_eq!(x.0, y.0);
                assert!((x.1 - y.1).abs() < 1e-9 && (x.2 - y.2).abs() < 1e-9);
            }
        }
    }
}
