//! Scores of fused maps against truth (section 4.4.1.2.2), and the smoke left in the
//! low-attenuation cloud (figure 60).

use pipeline::fusion::{FusionSpace, Separation, StateMap, VoxelState};
use pipeline::{Point3, PointCloud, ReturnLabel, Vector3};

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

/// `truth` restricted to a fixed scanner's field of regard: only the voxels one of its beams
/// (unit `directions` from `sensor`, the scanner's every azimuth and layer) reaches keep their
/// state, every other voxel is unknown. A beam reaches the voxels it crosses up to its first
/// surface (and just past it, so both voxels sharing a face the surface lies on), within
/// `max_range_m`.
pub fn restrict_to_scan(
    truth: StateMap,
    geometry: &sim::Geometry,
    space: &FusionSpace,
    sensor: Point3<f64>,
    directions: &[Vector3<f64>],
    max_range_m: f64,
) -> StateMap {
    let origin = glam::DVec3::from(sensor);
    // Each beam's reach: its first surface (a hair beyond) or the range.
    let reaches: Vec<(Vector3<f64>, f64)> = directions
        .iter()
        .filter_map(|d| {
            let dir = d.try_normalize(1e-12)?;
            let reach = geometry
                .closest_distance(origin, glam::DVec3::from(dir), max_range_m)
                .map_or(max_range_m, |h| h + 1e-6);
            Some((dir, reach))
        })
        .collect();
    let levels = space
        .levels()
        .iter()
        .zip(truth.levels)
        .map(|(grid, states)| {
            let mut reached = vec![false; grid.len()];
            for &(dir, reach) in &reaches {
                pipeline::traverse_segment(grid, sensor, sensor + dir * reach, |i, _, _| {
                    reached[grid.linear(i)] = true;
                });
            }
            states
                .into_iter()
                .zip(reached)
                .map(|(s, r)| if r { s } else { VoxelState::Unknown })
                .collect()
        })
        .collect();
    StateMap { levels }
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

    /// Property: restricted to a fixed scanner's scan, truth keeps its state only in voxels
    /// the scan plane passes through (the small-scale apparatus' UTM-30LX scans the plane
    /// x = 0.3 m), keeps both free and occupied voxels there, and leaves the voxels off the
    /// plane unknown, though many of them are free in the unrestricted truth.
    #[test]
    fn restricted_truth_lies_in_the_scan() {
        let scene = scenarios::load("small-scale-apparatus").unwrap();
        let lidar = scene
            .rig
            .lidars
            .iter()
            .find(|l| l.name == "hokuyo_utm30lx")
            .unwrap();
        assert!(lidar.spin.is_none());
        let origin = Point3::from(lidar.origin_in_world());
        let space = FusionSpace::seed_levels(Point3::new(-0.05, 0.0, 0.93), Some((0.0, 1.93))).unwrap();
        let full = truth_states(&scene.world.geometry, &space, origin, 12.0, true);
        let directions: Vec<Vector3<f64>> = lidar
            .scan_directions(0.0)
            .into_iter()
            .map(Vector3::from)
            .collect();
        let scan = restrict_to_scan(
            full.clone(),
            &scene.world.geometry,
            &space,
            origin,
            &directions,
            12.0,
        );
        let grid = &space.levels()[0];
        let (mut kept, mut off_plane_free) = ([0usize; 2], 0usize);
        for li in 0..grid.len() {
            let (lo, hi) = grid.voxel_bounds(grid.unlinear(li));
            let on_plane = lo.x <= 0.3 + 1e-6 && hi.x >= 0.3 - 1e-6;
            match scan.levels[0][li] {
                VoxelState::Unknown => {
                    off_plane_free += (!on_plane && full.levels[0][li] == VoxelState::Free) as usize;
                }
                state => {
                    assert!(
                        on_plane,
                        "voxel {lo:?}..{hi:?} is off the scan plane but {state:?}"
                    );
                    assert_eq!(state, full.levels[0][li], "a kept voxel keeps its state");
                    kept[(state == VoxelState::Free) as usize] += 1;
                }
            }
        }
        assert!(kept[0] > 10 && kept[1] > 50, "occupied, free kept: {kept:?}");
        assert!(
            off_plane_free > 500,
            "{off_plane_free} free voxels off the plane left unknown"
        );
    }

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
