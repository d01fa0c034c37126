//! Exact traversal of a segment through a voxel grid (3D DDA, Amanatides and Woo 1987).

use super::{GridSpec, VoxelIndex};
use nalgebra::Point3;

/// Visits, in order, every voxel the segment `from -> to` passes through, with the distances
/// `s_enter < s_exit` (metres from `from`) over which the segment lies in that voxel. The
/// pieces tile the part of the segment inside the grid exactly: no gaps, no overlaps, and no
/// fixed-step sampling. Boundaries are computed from the voxel index at each step, so the
/// error does not accumulate along long segments.
///
/// ```
/// use pipeline::{GridSpec, Point3, traverse_segment};
/// let grid = GridSpec::cubic(Point3::origin(), 1.0, [4, 1, 1]).unwrap();
/// let mut pieces = Vec::new();
/// traverse_segment(&grid, Point3::new(0.5, 0.5, 0.5), Point3::new(2.5, 0.5, 0.5), |index, s0, s1| {
///     pieces.push((index[0], s0, s1))
/// });
/// assert_eq!(pieces, vec![(0, 0.0, 0.5), (1, 0.5, 1.5), (2, 1.5, 2.0)]);
/// ```
pub fn traverse_segment<F: FnMut(VoxelIndex, f64, f64)>(
    grid: &GridSpec,
    from: Point3<f64>,
    to: Point3<f64>,
    mut visit: F,
) {
    let delta: [f64; 3] = std::array::from_fn(|a| to[a] - from[a]);
    let length = (delta[0] * delta[0] + delta[1] * delta[1] + delta[2] * delta[2]).sqrt();
    if !(length > 0.0 && length.is_finite()) {
        return;
    }
    let dir: [f64; 3] = std::array::from_fn(|a| delta[a] / length);
    let hi = grid.max_corner();

    // Clip the segment to the grid's box (slab method).
    let (mut s_in, mut s_out) = (0.0_f64, length);
    for a in 0..3 {
        if dir[a] == 0.0 {
            if from[a] < grid.origin[a] || from[a] >= hi[a] {
                return;
            }
        } else {
            let s_lo = (grid.origin[a] - from[a]) / dir[a];
            let s_hi = (hi[a] - from[a]) / dir[a];
            s_in = s_in.max(s_lo.min(s_hi));
            s_out = s_out.min(s_lo.max(s_hi));
        }
    }
    if s_in >= s_out {
        return;
    }

    // Entry voxel: taken at the midpoint of the first infinitesimal step so that a segment
    // starting on a face is assigned to the voxel it moves into.
    let mut index = [0i64; 3];
    for a in 0..3 {
        let p = from[a] + dir[a] * s_in;
        let mut i = ((p - grid.origin[a]) / grid.voxel_size[a]).floor() as i64;
        let n = grid.dims[a] as i64;
        // On a face, move into the voxel the segment enters.
        let face = grid.origin[a] + i as f64 * grid.voxel_size[a];
        if dir[a] < 0.0 && p == face {
            i -= 1;
        }
        index[a] = i.clamp(0, n - 1);
    }
    let step: [i64; 3] = std::array::from_fn(|a| {
        if dir[a] > 0.0 {
            1
        } else if dir[a] < 0.0 {
            -1
        } else {
            0
        }
    });
    let next_boundary = |a: usize, i: i64| -> f64 {
        if step[a] == 0 {
            f64::INFINITY
        } else {
            let k = if step[a] > 0 { i + 1 } else { i };
            (grid.origin[a] + k as f64 * grid.voxel_size[a] - from[a]) / dir[a]
        }
    };
    let mut s_next = [
        next_boundary(0, index[0]),
        next_boundary(1, index[1]),
        next_boundary(2, index[2]),
    ];

    let mut s = s_in;
    loop {
        let mut axis = 0;
        if s_next[1] < s_next[axis] {
            axis = 1;
        }
        if s_next[2] < s_next[axis] {
            axis = 2;
        }
        let s_end = s_next[axis].min(s_out);
        if s_end > s {
            visit(
                [index[0] as usize, index[1] as usize, index[2] as usize],
                s,
                s_end,
            );
            s = s_end;
        }
        if s_next[axis] >= s_out {
            break;
        }
        index[axis] += step[axis];
        if index[axis] < 0 || index[axis] >= grid.dims[axis] as i64 {
            break;
        }
        s_next[axis] = next_boundary(axis, index[axis]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeMap;

    use crate::test_input::Lcg;

    /// Property: the DDA visits exactly the voxels a fine brute-force sampler finds. The
    /// sampler cannot see pieces shorter than its step, so those may be missing from its set;
    /// every other voxel must agree both ways, and the pieces must tile the clipped segment.
    #[test]
    fn dda_matches_fine_sampler_on_random_segments() {
        let grid = GridSpec::new(
            Point3::new(-1.0, 0.5, -0.3),
            nalgebra::Vector3::new(0.1, 0.2, 0.15),
            [23, 11, 17],
        )
        .unwrap();
        let hi = grid.max_corner();
        let mut rng = Lcg::new(42);
        for _ in 0..300 {
            let pick = |rng: &mut Lcg, a: usize| {
                let span = hi[a] - grid.origin[a];
                grid.origin[a] - 0.3 * span + 1.6 * span * rng.uniform()
            };
            let from = Point3::new(pick(&mut rng, 0), pick(&mut rng, 1), pick(&mut rng, 2));
            let to = Point3::new(pick(&mut rng, 0), pick(&mut rng, 1), pick(&mut rng, 2));
            let mut dda: BTreeMap<VoxelIndex, f64> = BTreeMap::new();
            let mut last_end: Option<f64> = None;
            traverse_segment(&grid, from, to, |index, s0, s1| {
                assert!(s1 > s0);
                if let Some(end) = last_end {
                    assert!((s0 - end).abs() < 1e-12, "gap or overlap at {s0}");
                }
                last_end = Some(s1);
                *dda.entry(index).or_default() += s1 - s0;
            });
            let length = (to - from).norm();
            let step = 1e-4;
            let n = (length / step) as usize;
            let mut sampled: BTreeMap<VoxelIndex, usize> = BTreeMap::new();
            for k in 0..n {
                let s = (k as f64 + 0.5) * length / n as f64;
                let p = std::array::from_fn(|a| from[a] + (to[a] - from[a]) * s / length);
                if let Some(index) = grid.index_of(Point3::from(p)) {
                    *sampled.entry(index).or_default() += 1;
                }
            }
            for index in sampled.keys() {
                assert!(dda.contains_key(index), "sampler found {index:?}, DDA did not");
            }
            for (index, piece) in &dda {
                if *piece > 3.0 * step {
                    assert!(
                        sampled.contains_key(index),
                        "DDA piece {piece} at {index:?} not sampled"
                    );
                }
            }
            // Lengths agree with the sampler's counts.
            for (index, count) in &sampled {
                let sampled_len = *count as f64 * length / n as f64;
                assert!((sampled_len - dda[index]).abs() < 3.0 * length / n as f64);
            }
        }
    }

    /// Property: axis-parallel segments along faces and segments starting on faces are handled.
    #[test]
    fn dda_on_faces_and_axes() {
        let grid = GridSpec::cubic(Point3::origin(), 1.0, [3, 3, 3]).unwrap();
        let mut seen = Vec::new();
        traverse_segment(
            &grid,
            Point3::new(3.0, 1.5, 1.5),
            Point3::new(0.0, 1.5, 1.5),
            |i, s0, s1| seen.push((i, s0, s1)),
        );
        assert_eq!(
            seen,
            vec![
                ([2, 1, 1], 0.0, 1.0),
                ([1, 1, 1], 1.0, 2.0),
                ([0, 1, 1], 2.0, 3.0)
            ]
        );
        let mut total = 0.0;
        traverse_segment(
            &grid,
            Point3::new(-1.0, -1.0, -1.0),
            Point3::new(4.0, 4.0, 4.0),
            |_, s0, s1| total += s1 - s0,
        );
        assert!((total - 27.0_f64.sqrt()).abs() < 1e-12);
        let mut count = 0;
        traverse_segment(
            &grid,
            Point3::new(5.0, 5.0, 5.0),
            Point3::new(6.0, 5.0, 5.0),
            |_, _, _| count += 1,
        );
        assert_eq!(count, 0);
    }
}
