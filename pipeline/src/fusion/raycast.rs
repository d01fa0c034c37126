//! Ray traversal of one fusion level by 3D DDA, reporting linear voxel indices.

use crate::GridSpec;

/// Visits, in order, every voxel of `grid` that the ray `origin + s * dir` passes through for
/// `0 <= s < s_max`, with its linear index ([`GridSpec::linear`]) and the ray interval
/// `[s0, s1)` inside it. `dir` must be a unit vector. This is [`crate::traverse_segment`]
/// (Amanatides and Woo's DDA) specialised for the sensor models: linear indices are stepped by
/// strides, and nothing is allocated.
#[inline]
pub(crate) fn cast<F: FnMut(usize, f64, f64)>(
    grid: &GridSpec,
    origin: [f64; 3],
    dir: [f64; 3],
    s_max: f64,
    mut visit: F,
) {
    if !(s_max > 0.0 && s_max.is_finite()) {
        return;
    }
    let hi = grid.max_corner();
    // Clip to the grid's box (slab method).
    let (mut s_in, mut s_out) = (0.0_f64, s_max);
    for a in 0..3 {
        if dir[a] == 0.0 {
            if origin[a] < grid.origin[a] || origin[a] >= hi[a] {
                return;
            }
        } else {
            let inv = 1.0 / dir[a];
            let s_lo = (grid.origin[a] - origin[a]) * inv;
            let s_hi = (hi[a] - origin[a]) * inv;
            s_in = s_in.max(s_lo.min(s_hi));
            s_out = s_out.min(s_lo.max(s_hi));
        }
    }
    if s_in >= s_out {
        return;
    }
    let dims = [grid.dims[0] as i64, grid.dims[1] as i64, grid.dims[2] as i64];
    let stride = [1_i64, dims[0], dims[0] * dims[1]];
    let mut index = [0_i64; 3];
    let mut step = [0_i64; 3];
    let mut s_next = [f64::INFINITY; 3];
    for a in 0..3 {
        let size = grid.voxel_size[a];
        let p = origin[a] + dir[a] * s_in;
        let mut i = ((p - grid.origin[a]) / size).floor() as i64;
        // On a face, move into the voxel the ray enters.
        if dir[a] < 0.0 && p == grid.origin[a] + i as f64 * size {
            i -= 1;
        }
        index[a] = i.clamp(0, dims[a] - 1);
        if dir[a] > 0.0 {
            step[a] = 1;
            s_next[a] = (grid.origin[a] + (index[a] + 1) as f64 * size - origin[a]) / dir[a];
        } else if dir[a] < 0.0 {
            step[a] = -1;
            s_next[a] = (grid.origin[a] + index[a] as f64 * size - origin[a]) / dir[a];
        }
    }
    let mut linear = index[0] + index[1] * stride[1] + index[2] * stride[2];
    let mut s = s_in;
    loop {
        let axis = if s_next[0] <= s_next[1] {
            if s_next[0] <= s_next[2] { 0 } else { 2 }
        } else if s_next[1] <= s_next[2] {
            1
        } else {
            2
        };
        let s_end = s_next[axis].min(s_out);
        if s_end > s {
            visit(linear as usize, s, s_end);
            s = s_end;
        }
        if s_next[axis] >= s_out {
            break;
        }
        index[axis] += step[axis];
        if index[axis] < 0 || index[axis] >= dims[axis] {
            break;
        }
        linear += step[axis] * stride[axis];
        // Boundaries from the index, not by accumulation: no drift along long rays.
        let size = grid.voxel_size[axis];
        let k = if step[axis] > 0 {
            index[axis] + 1
        } else {
            index[axis]
        };
        s_next[axis] = (grid.origin[axis] + k as f64 * size - origin[axis]) / dir[axis];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::traverse_segment;

    /// Property: the fusion ray caster visits exactly the voxels and intervals of the exact
    /// segment traversal (itself tested against a fine sampler), on random rays.
    #[test]
    fn equals_segment_traversal() {
        let grid = GridSpec::new([-1.0, 0.5, -0.3], [0.1, 0.1, 0.1], [23, 11, 17]).unwrap();
        let mut state = 7u64;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..500 {
            let from = [next() * 4.0 - 2.0, next() * 3.0, next() * 3.0 - 1.0];
            let to = [next() * 4.0 - 2.0, next() * 3.0, next() * 3.0 - 1.0];
            let d: [f64; 3] = std::array::from_fn(|a| to[a] - from[a]);
            let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            let dir = d.map(|x| x / len);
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
