//! The geometry of a regular axis-aligned voxel grid.

use crate::PipelineError;
use nalgebra::{Point3, Vector3};

/// Integer voxel coordinates (ix, iy, iz).
pub type VoxelIndex = [usize; 3];

/// A regular axis-aligned grid: voxel (ix, iy, iz) spans
/// `origin + index * voxel_size .. origin + (index + 1) * voxel_size` on each axis.
///
/// ```
/// use pipeline::{GridSpec, Point3};
/// let grid = GridSpec::cubic(Point3::new(0.0, -1.0, 0.0), 0.1, [20, 20, 10]).unwrap();
/// assert_eq!(grid.index_of(Point3::new(0.05, -0.95, 0.99)), Some([0, 0, 9]));
/// assert_eq!(grid.index_of(Point3::new(2.01, 0.0, 0.5)), None);
/// let c = grid.center([0, 0, 9]);
/// assert!((c[2] - 0.95).abs() < 1e-12);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GridSpec {
    /// Corner of voxel (0, 0, 0) with the smallest coordinates, metres.
    pub origin: Point3<f64>,
    /// Edge lengths of one voxel along x, y, z, metres.
    pub voxel_size: Vector3<f64>,
    /// Number of voxels along x, y, z.
    pub dims: [usize; 3],
}

impl GridSpec {
    /// A grid with per-axis voxel sizes; fails on non-finite origins, non-positive sizes or
    /// zero dimensions.
    pub fn new(
        origin: Point3<f64>,
        voxel_size: Vector3<f64>,
        dims: [usize; 3],
    ) -> Result<Self, PipelineError> {
        if origin.iter().any(|x| !x.is_finite()) {
            return Err(PipelineError::invalid(
                "origin",
                format!("{origin:?}"),
                "must be finite",
            ));
        }
        if voxel_size.iter().any(|s| !(s.is_finite() && *s > 0.0)) {
            return Err(PipelineError::invalid(
                "voxel_size",
                format!("{:?}", voxel_size.as_slice()),
                "must be positive",
            ));
        }
        if dims.contains(&0) {
            return Err(PipelineError::invalid(
                "dims",
                format!("{dims:?}"),
                "must be positive",
            ));
        }
        Ok(Self {
            origin,
            voxel_size,
            dims,
        })
    }

    /// A grid of cubic voxels.
    pub fn cubic(origin: Point3<f64>, voxel_size: f64, dims: [usize; 3]) -> Result<Self, PipelineError> {
        Self::new(origin, Vector3::repeat(voxel_size), dims)
    }

    /// Total number of voxels.
    pub fn len(&self) -> usize {
        self.dims[0] * self.dims[1] * self.dims[2]
    }

    /// True when the grid has no voxels (never, for a validated grid).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Corner of the grid with the largest coordinates.
    pub fn max_corner(&self) -> Point3<f64> {
        Point3::from(std::array::from_fn(|a| {
            self.origin[a] + self.dims[a] as f64 * self.voxel_size[a]
        }))
    }

    /// The voxel containing `point`, or `None` outside the grid. Points on an inner face belong
    /// to the voxel with the larger index; points on the outer maximum face are outside.
    pub fn index_of(&self, point: Point3<f64>) -> Option<VoxelIndex> {
        let mut index = [0usize; 3];
        for a in 0..3 {
            let f = ((point[a] - self.origin[a]) / self.voxel_size[a]).floor();
            if !(f >= 0.0 && f < self.dims[a] as f64) {
                return None;
            }
            index[a] = f as usize;
        }
        Some(index)
    }

    /// Centre of a voxel.
    pub fn center(&self, index: VoxelIndex) -> Point3<f64> {
        Point3::from(std::array::from_fn(|a| {
            self.origin[a] + (index[a] as f64 + 0.5) * self.voxel_size[a]
        }))
    }

    /// Minimum and maximum corners of a voxel.
    pub fn voxel_bounds(&self, index: VoxelIndex) -> (Point3<f64>, Point3<f64>) {
        let lo: [f64; 3] = std::array::from_fn(|a| self.origin[a] + index[a] as f64 * self.voxel_size[a]);
        let hi: [f64; 3] = std::array::from_fn(|a| lo[a] + self.voxel_size[a]);
        (lo.into(), hi.into())
    }

    /// Row-major linear index, x fastest: `ix + nx * (iy + ny * iz)`.
    #[inline]
    pub fn linear(&self, index: VoxelIndex) -> usize {
        index[0] + self.dims[0] * (index[1] + self.dims[1] * index[2])
    }

    /// Inverse of [`GridSpec::linear`].
    #[inline]
    pub fn unlinear(&self, linear: usize) -> VoxelIndex {
        let ix = linear % self.dims[0];
        let rest = linear / self.dims[0];
        [ix, rest % self.dims[1], rest / self.dims[1]]
    }
}
