//! Occupied and free evidence over every level of a fusion space, and thresholded states.

use super::{FusionSpace, Mass, Thresholds, VoxelState};
use crate::PipelineError;

/// `m(Occ)` and `m(F)` of every voxel of every level (ignorance implied, eq. 12), indexed by
/// [`crate::GridSpec::linear`] within each level.
#[derive(Clone, Debug, PartialEq)]
pub struct EvidenceMap {
    /// Per level: occupied evidence per voxel.
    pub occupied: Vec<Vec<f32>>,
    /// Per level: free evidence per voxel.
    pub free: Vec<Vec<f32>>,
}

impl EvidenceMap {
    /// Total ignorance everywhere (the initial state of section 4.2.2.1).
    pub fn vacuous(space: &FusionSpace) -> Self {
        let sizes: Vec<usize> = space.levels().iter().map(|g| g.len()).collect();
        Self {
            occupied: sizes.iter().map(|&n| vec![0.0; n]).collect(),
            free: sizes.iter().map(|&n| vec![0.0; n]).collect(),
        }
    }

    /// The mass of one voxel.
    #[inline]
    pub fn mass(&self, level: usize, linear: usize) -> Mass {
        Mass {
            occupied: self.occupied[level][linear],
            free: self.free[level][linear],
        }
    }

    /// Multiplies every mass by `factor` (the seed halves each sensor's arrays before fusion,
    /// section 4.2.4.3.1, so occupied plus free can never exceed 1).
    pub fn scale(&mut self, factor: f32) {
        for v in self.occupied.iter_mut().chain(self.free.iter_mut()) {
            for x in v.iter_mut() {
                *x *= factor;
            }
        }
    }

    /// Combines two maps of the same space voxel by voxel with `rule` (for instance
    /// [`super::dempster`]), level by level.
    pub fn combine(
        &self,
        other: &EvidenceMap,
        rule: impl Fn(Mass, Mass) -> Mass + Sync,
    ) -> Result<Self, PipelineError> {
        if self.occupied.len() != other.occupied.len()
            || self
                .occupied
                .iter()
                .zip(&other.occupied)
                .any(|(a, b)| a.len() != b.len())
        {
            return Err(PipelineError::SizeMismatch(
                "evidence maps of different fusion spaces".into(),
            ));
        }
        let mut out = self.clone();
        for level in 0..self.occupied.len() {
            for li in 0..self.occupied[level].len() {
                let m = rule(self.mass(level, li), other.mass(level, li));
                out.occupied[level][li] = m.occupied;
                out.free[level][li] = m.free;
            }
        }
        Ok(out)
    }

    /// The thresholded state of every voxel (figure 48b).
    pub fn states(&self, thresholds: &Thresholds) -> StateMap {
        StateMap {
            levels: (0..self.occupied.len())
                .map(|level| {
                    (0..self.occupied[level].len())
                        .map(|li| thresholds.state(self.mass(level, li)))
                        .collect()
                })
                .collect(),
        }
    }
}

/// A state per voxel per level: a thresholded map, or ground truth.
#[derive(Clone, Debug, PartialEq)]
pub struct StateMap {
    /// Per level, per voxel (by [`crate::GridSpec::linear`]).
    pub levels: Vec<Vec<VoxelState>>,
}

impl StateMap {
    /// Every voxel in `state`.
    pub fn filled(space: &FusionSpace, state: VoxelState) -> Self {
        Self {
            levels: space.levels().iter().map(|g| vec![state; g.len()]).collect(),
        }
    }

    /// Voxels in `state`, counting each place once: covered coarse voxels are left out.
    pub fn count(&self, space: &FusionSpace, state: VoxelState) -> usize {
        self.levels
            .iter()
            .enumerate()
            .map(|(k, v)| {
                v.iter()
                    .enumerate()
                    .filter(|&(li, &s)| s == state && !space.is_covered(k, li))
                    .count()
            })
            .sum()
    }
}
