//! Scores of fused maps against truth (section 4.4.1.2.2), and the smoke left in the
//! low-attenuation cloud (figure 60).

use pipeline::fusion::{FusionSpace, Separation, StateMap, VoxelState};
use pipeline::{Point3, PointCloud, ReturnLabel};

/// Which voxels a score counts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Region {
    /// Every voxel.
    Overall,
    /// The horizontal slice through height `z` (m): voxels whose vertical extent contains it.
    Slice(f64),
}

/// The two measures of a map's [`StateScore`] (section 4.4.1.2.2), named as the results name
/// them.
///
/// ```
/// use eval::fusion_metrics::{Measure, StateScore};
/// let s = StateScore { accuracy: 0.9, inaccuracy: 0.2, ..Default::default() };
/// assert_eq!(Measure::ALL.map(|m| m.of(&s)), [0.9, 0.2]);
/// assert_eq!(format!("{}.{}", Measure::Accuracy, Measure::Inaccuracy), "accuracy.inaccuracy");
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Measure {
    /// Matching indicated voxels over truth voxels.
    Accuracy,
    /// Mismatching indicated voxels over truth voxels.
    Inaccuracy,
}

impl Measure {
    /// Both, in table order.
    pub const ALL: [Measure; 2] = [Measure::Accuracy, Measure::Inaccuracy];

    /// `accuracy` or `inaccuracy`.
    pub fn name(self) -> &'static str {
        match self {
            Measure::Accuracy => "accuracy",
            Measure::Inaccuracy => "inaccuracy",
        }
    }

    /// This measure of `score`.
    pub fn of(self, score: &StateScore) -> f64 {
        match self {
            Measure::Accuracy => score.accuracy,
            Measure::Inaccuracy => score.inaccuracy,
        }
    }
}

impl std::fmt::Display for Measure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Accuracy and inaccuracy of one state (section 4.4.1.2.2): accuracy = voxels indicated as
/// the state whose truth is that state / truth voxels of the state; inaccuracy = voxels
/// indicated as the state whose truth is anything else (the other state or unknown) / truth
/// voxels of the state. Each place counts once: coarse voxels covered by a finer level are
/// left out, and every voxel counts the same whatever its size (as the seed counts them).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StateScore {
    /// Matching indicated voxels / truth voxels (0 when there are no truth voxels).
    pub accuracy: f64,
    /// Mismatching indicated voxels / truth voxels.
    pub inaccuracy: f64,
    /// Truth voxels of the state.
    pub truth: usize,
    /// Indicated voxels that match.
    pub matched: usize,
    /// Indicated voxels that do not.
    pub mismatched: usize,
}

/// Scores `indicated` against `truth` for `state` over `region`.
pub fn score(
    space: &FusionSpace,
    indicated: &StateMap,
    truth: &StateMap,
    state: VoxelState,
    region: Region,
) -> StateScore {
    let mut s = StateScore::default();
    for (k, grid) in space.levels().iter().enumerate() {
        let z_range = match region {
            Region::Overall => None,
            Region::Slice(z) => {
                // Voxel layers whose extent [lo, hi) contains z.
                let iz = ((z - grid.origin[2]) / grid.voxel_size[2]).floor();
                if iz < 0.0 || iz >= grid.dims[2] as f64 {
                    continue;
                }
                Some(iz as usize)
            }
        };
        for li in 0..grid.len() {
            if space.is_covered(k, li) {
                continue;
            }
            if let Some(iz) = z_range
                && grid.unlinear(li)[2] != iz
            {
                continue;
            }
            let (t, i) = (truth.levels[k][li], indicated.levels[k][li]);
            if t == state {
                s.truth += 1;
            }
            if i == state {
                if t == state {
                    s.matched += 1;
                } else {
                    s.mismatched += 1;
                }
            }
        }
    }
    if s.truth > 0 {
        s.accuracy = s.matched as f64 / s.truth as f64;
        s.inaccuracy = s.mismatched as f64 / s.truth as f64;
    }
    s
}

/// Exact truth states of every voxel of a fusion space, from the scene geometry
/// ([`sim::truth::voxel_labels`]): occupied where a surface seen from `sensor` lies in the
/// voxel (when `requires_view`; every surface voxel otherwise), free where the voxel's centre
/// is in view of `sensor` within `max_range_m`, unknown elsewhere.
pub fn truth_states(
    geometry: &sim::Geometry,
    space: &FusionSpace,
    sensor: Point3<f64>,
    max_range_m: f64,
    requires_view: bool,
) -> StateMap {
    let options = sim::truth::LabelOptions {
        sensor_origin: glam::DVec3::from(sensor),
        max_range_m,
        occupied_requires_view: requires_view,
    };
    StateMap {
        levels: space
            .levels()
            .iter()
            .map(|g| {
                sim::truth::voxel_labels(geometry, g, &options)
                    .into_iter()
                    .map(|l| match l {
                        sim::truth::VoxelLabel::Occupied => VoxelState::Occupied,
                        sim::truth::VoxelLabel::Free => VoxelState::Free,
                        sim::truth::VoxelLabel::Unknown => VoxelState::Unknown,
                    })
                    .collect()
            })
            .collect(),
    }
}

/// The percentage of smoke returns among the low-attenuation points (figure 60); `None` when
/// the low-attenuation cloud is empty.
pub fn smoke_percentage(cloud: &PointCloud, separation: &Separation) -> Option<f64> {
    let (mut low, mut smoke) = (0usize, 0usize);
    for (p, &l) in cloud.points.iter().zip(&separation.low) {
        if l {
            low += 1;
            smoke += (p.label == ReturnLabel::Smoke) as usize;
        }
    }
    (low > 0).then(|| 100.0 * smoke as f64 / low as f64)
}

#[cfg(test)]
mod tests {
    use super::*;
    use pipeline::fusion::LevelSpec;

    /// Property: accuracy and inaccuracy count as defined, covered coarse voxels are not
    /// counted, and slices pick one voxel layer per level.
    #[test]
    fn counts() {
        let space = FusionSpace::new(&[
            LevelSpec {
                voxel_size: 0.5,
                lo: Point3::origin(),
                hi: Point3::from([1.0; 3]),
            },
            LevelSpec {
                voxel_size: 1.0,
                lo: Point3::origin(),
                hi: Point3::new(2.0, 1.0, 1.0),
            },
        ])
        .unwrap();
        // Level 0: 8 voxels; level 1: 2 voxels, the first covered.
        let mut truth = StateMap::filled(&space, VoxelState::Free);
        let mut ind = StateMap::filled(&space, VoxelState::Unknown);
        truth.levels[0][0] = VoxelState::Occupied;
        truth.levels[0][1] = VoxelState::Occupied;
        ind.levels[0][0] = VoxelState::Occupied;
        ind.levels[0][2] = VoxelState::Occupied;
        ind.levels[0][3] = VoxelState::Occupied;
        ind.levels[1][0] = VoxelState::Occupied; // covered: ignored
        let s = score(&space, &ind, &truth, VoxelState::Occupied, Region::Overall);
        assert_eq!((s.truth, s.matched, s.mismatched), (2, 1, 2));
        assert!((s.accuracy - 0.5).abs() < 1e-12 && (s.inaccuracy - 1.0).abs() < 1e-12);
        let f = score(&space, &ind, &truth, VoxelState::Free, Region::Overall);
        assert_eq!((f.truth, f.matched, f.mismatched), (7, 0, 0));
        // Slice z = 0.75: the upper layer of level 0 (voxels 4-7) and level 1's only layer.
        let up = score(&space, &ind, &truth, VoxelState::Occupied, Region::Slice(0.75));
        assert_eq!((up.truth, up.matched, up.mismatched), (0, 0, 0));
        let low = score(&space, &ind, &truth, VoxelState::Occupied, Region::Slice(0.25));
        assert_eq!((low.truth, low.matched), (2, 1));
    }
}
