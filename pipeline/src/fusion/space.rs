//! The multi-resolution fusion space of section 4.2.1.

use crate::{GridSpec, PipelineError};
use nalgebra::Point3;

/// One resolution level: a voxel size and the box it covers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LevelSpec {
    /// Voxel edge length, m.
    pub voxel_size: f64,
    /// Minimum corner of the covered box, m.
    pub lo: Point3<f64>,
    /// Maximum corner of the covered box, m.
    pub hi: Point3<f64>,
}

/// A set of nested voxel arrays, finest first (section 4.2.1: 0.1 m voxels to 2 m, 0.2 m to
/// 4 m, 0.4 m to 8 m). Every level holds its own evidence; a coarser voxel whose centre lies in
/// a finer level's box is *covered*: it is still updated and fused, but displays and metrics
/// use the finer voxels there ("the lower resolution data is not used in assessment ... in
/// overlapping regions where higher resolution data exists").
///
/// Level boxes are snapped outward to whole multiples of the coarsest voxel size from a common
/// anchor, so with voxel sizes that divide each other every voxel boundary of a coarser level
/// is one of the finer level's: coverage is then exact.
///
/// ```
/// use pipeline::Point3;
/// use pipeline::fusion::FusionSpace;
/// let space = FusionSpace::seed_levels(Point3::new(0.0, 0.0, 0.48), Some((0.0, 2.4))).unwrap();
/// assert_eq!(space.levels().len(), 3);
/// assert!((space.levels()[0].voxel_size[0] - 0.1).abs() < 1e-12);
/// // A coarse voxel right in front of the sensor is covered by the 0.1 m level.
/// let coarse = &space.levels()[2];
/// let i = coarse.index_of(Point3::new(0.5, 0.0, 0.5)).unwrap();
/// assert!(space.is_covered(2, coarse.linear(i)));
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct FusionSpace {
    levels: Vec<GridSpec>,
    /// Per level, per voxel: covered by a finer level.
    covered: Vec<Vec<bool>>,
}

impl FusionSpace {
    /// The space of `specs`, finest first: voxel sizes must increase and every box must be
    /// non-empty and finite.
    pub fn new(specs: &[LevelSpec]) -> Result<Self, PipelineError> {
        if specs.is_empty() {
            return Err(PipelineError::invalid(
                "levels",
                0,
                "at least one level is needed",
            ));
        }
        for (k, s) in specs.iter().enumerate() {
            if !(s.voxel_size.is_finite() && s.voxel_size > 0.0) {
                return Err(PipelineError::invalid(
                    &format!("levels[{k}].voxel_size"),
                    s.voxel_size,
                    "must be > 0",
                ));
            }
            if k > 0 && s.voxel_size <= specs[k - 1].voxel_size {
                return Err(PipelineError::invalid(
                    &format!("levels[{k}].voxel_size"),
                    s.voxel_size,
                    "must be larger than the previous (finer) level's",
                ));
            }
            for a in 0..3 {
                if !(s.lo[a].is_finite() && s.hi[a].is_finite() && s.hi[a] > s.lo[a]) {
                    return Err(PipelineError::invalid(
                        &format!("levels[{k}] box"),
                        format!("{:?}..{:?}", s.lo, s.hi),
                        "needs finite corners with hi > lo on every axis",
                    ));
                }
            }
        }
        let coarsest = specs[specs.len() - 1].voxel_size;
        let snap_lo = |x: f64| (x / coarsest).floor() * coarsest;
        let snap_hi = |x: f64| (x / coarsest - 1e-9).ceil() * coarsest;
        let mut levels = Vec::with_capacity(specs.len());
        for (k, s) in specs.iter().enumerate() {
            let lo: [f64; 3] = std::array::from_fn(|a| snap_lo(s.lo[a]));
            let hi: [f64; 3] = std::array::from_fn(|a| snap_hi(s.hi[a]).max(lo[a] + coarsest));
            let dims: [usize; 3] =
                std::array::from_fn(|a| ((hi[a] - lo[a]) / s.voxel_size).round().max(1.0) as usize);
            let voxels = dims[0] as u128 * dims[1] as u128 * dims[2] as u128;
            if voxels > 64_000_000 {
                return Err(PipelineError::invalid(
                    &format!("levels[{k}]"),
                    format!("{dims:?} voxels"),
                    "more than 64 million voxels in one level",
                ));
            }
            levels.push(GridSpec::cubic(Point3::from(lo), s.voxel_size, dims)?);
        }
        let covered = levels
            .iter()
            .enumerate()
            .map(|(k, grid)| {
                (0..grid.len())
                    .map(|li| {
                        let c = grid.center(grid.unlinear(li));
                        levels[..k].iter().any(|finer| finer.index_of(c).is_some())
                    })
                    .collect()
            })
            .collect();
        Ok(Self { levels, covered })
    }

    /// The seed's three levels for a sensor at `sensor` looking along +x: 0.1 m voxels in a
    /// box 2 m deep and 2 m wide and high, 0.2 m in 4 m, 0.4 m in 8 m, each starting at the
    /// sensor and centred on it across and vertically; `vertical` clips every box to a height
    /// range (floor to ceiling, say).
    pub fn seed_levels(sensor: Point3<f64>, vertical: Option<(f64, f64)>) -> Result<Self, PipelineError> {
        let specs: Vec<LevelSpec> = [(0.1, 2.0), (0.2, 4.0), (0.4, 8.0)]
            .iter()
            .map(|&(voxel_size, extent)| {
                let (mut zlo, mut zhi) = (sensor[2] - extent / 2.0, sensor[2] + extent / 2.0);
                if let Some((a, b)) = vertical {
                    zlo = zlo.max(a);
                    zhi = zhi.min(b);
                }
                LevelSpec {
                    voxel_size,
                    lo: Point3::new(sensor[0], sensor[1] - extent / 2.0, zlo),
                    hi: Point3::new(
                        sensor[0] + extent,
                        sensor[1] + extent / 2.0,
                        zhi.max(zlo + voxel_size),
                    ),
                }
            })
            .collect();
        Self::new(&specs)
    }

    /// The grids, finest first.
    pub fn levels(&self) -> &[GridSpec] {
        &self.levels
    }

    /// Whether voxel `linear` of `level` is covered by a finer level.
    #[inline]
    pub fn is_covered(&self, level: usize, linear: usize) -> bool {
        self.covered[level][linear]
    }

    /// Total voxels over all levels.
    pub fn voxel_count(&self) -> usize {
        self.levels.iter().map(GridSpec::len).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Property: with voxel sizes that divide each other, every coarse voxel is either wholly
    /// inside a finer level's box (covered) or wholly outside it: the voxels counted once
    /// tile the union of the boxes with no overlap.
    #[test]
    fn coverage_is_exact_for_nested_levels() {
        let space = FusionSpace::seed_levels(Point3::new(0.03, 0.11, 0.48), Some((0.0, 2.44))).unwrap();
        let levels = space.levels();
        let mut counted_volume = 0.0;
        for (k, grid) in levels.iter().enumerate() {
            for li in 0..grid.len() {
                let (lo, hi) = grid.voxel_bounds(grid.unlinear(li));
                let corners_in_finer = levels[..k].iter().any(|f| {
                    let fhi = f.max_corner();
                    (0..3).all(|a| lo[a] >= f.origin[a] - 1e-9 && hi[a] <= fhi[a] + 1e-9)
                });
                assert_eq!(space.is_covered(k, li), corners_in_finer, "level {k} voxel {li}");
                if !space.is_covered(k, li) {
                    counted_volume += grid.voxel_size[0].powi(3);
                }
            }
        }
        let outer = &levels[2];
        let hi = outer.max_corner();
        let union: f64 = (hi - outer.origin).product();
        assert!(
            (counted_volume - union).abs() < 1e-6 * union,
            "{counted_volume} vs {union}"
        );
    }

    /// Property: bad levels are refused with the field named.
    #[test]
    fn bad_levels() {
        let ok = LevelSpec {
            voxel_size: 0.1,
            lo: Point3::origin(),
            hi: Point3::from([1.0; 3]),
        };
        let e = FusionSpace::new(&[
            ok,
            LevelSpec {
                voxel_size: 0.05,
                ..ok
            },
        ])
        .unwrap_err();
        assert!(e.to_string().contains("levels[1].voxel_size"), "{e}");
        let e = FusionSpace::new(&[LevelSpec {
            hi: Point3::new(1.0, f64::NAN, 1.0),
            ..ok
        }])
        .unwrap_err();
        assert!(e.to_string().contains("levels[0] box"), "{e}");
        assert!(FusionSpace::new(&[]).is_err());
    }
}
