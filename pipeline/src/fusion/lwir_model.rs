//! The LWIR stereo sensor model of section 4.2.4.3.2 (figures 54-55): Algorithm 2 of
//! appendix H, and our Algorithm 3.

use super::level_traversal::{cast_from, covered_until, inside};
use super::lidar_model::split;
use super::{EvidenceMap, FusionSpace, ModelReport};
use crate::stereo::StereoCloud;
use nalgebra::Point3;
use rayon::prelude::*;

/// The LWIR stereo sensor model.
///
/// **Algorithm 2** (seed, appendix H): each point with whole-number disparity `d` places an
/// object along its ray between the distances of disparities `d + 1/2` and `d - 1/2` (the
/// precision of a whole-number match): with `r` the point's distance from the left camera,
/// `[r d / (d + 1/2), r d / (d - 1/2))`, unbounded for `d <= 1/2`. Every voxel meeting that
/// interval records the point's cost (`Cost_N`, the highest), its disparity (`Disp_N`, the
/// highest) and one more occupied count (`C_O`); every voxel of the ray before it one more free
/// count (`C_F`).
///
/// **Algorithm 3** (missing from the seed; ours, with the properties of figure 54): for a voxel
/// with `C_O > 0`, at distance `r_v` from the camera and of size `s`, a point with disparity
/// `Disp_N` spreads its evidence over `n = max(1, L / s)` voxels, with `L = r_v d / (d^2 - 1/4)`
/// the length of its interval there; the evidence of one point is
/// `p = q(Cost_N) / n` with `q(c) = c / (c + cost_half)`, and of `C_O` points
/// `S_Occ = min(cap, 1 - (1 - p)^C_O)` (each point an independent witness). So the evidence
/// falls with distance (figure 54a), rises with the matching cost (54b) and with the number of
/// points (54c). Free evidence (figure 55) is `S_F = min(cap, 1 - (1 - free_per_point)^C_F)`
/// where `C_O = 0`, and 0 where there is occupied evidence. The seed's halving before fusion is
/// left to the caller.
///
/// ```
/// use pipeline::Point3;
/// use pipeline::fusion::{FusionSpace, LevelSpec, LwirSensorModel};
/// use pipeline::stereo::{StereoCloud, StereoPoint};
/// let space = FusionSpace::new(&[LevelSpec { voxel_size: 0.1, lo: Point3::origin(), hi: Point3::new(8.0, 0.1, 0.1) }]).unwrap();
/// let point = |x: f64, d: f32, cost: f32| StereoPoint { position: Point3::new(x, 0.05, 0.05), disparity: d, cost, row: 0, col: 0 };
/// let model = LwirSensorModel::default();
/// let near = model.apply(&space, &StereoCloud { points: vec![point(1.5, 40.0, 200.0)], origin: Point3::new(0.0, 0.05, 0.05) }).0;
/// let far = model.apply(&space, &StereoCloud { points: vec![point(6.0, 10.0, 200.0)], origin: Point3::new(0.0, 0.05, 0.05) }).0;
/// let peak = |m: &pipeline::fusion::EvidenceMap| m.occupied[0].iter().cloned().fold(0.0_f32, f32::max);
/// assert!(peak(&near) > peak(&far), "farther points spread their evidence thinner");
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LwirSensorModel {
    /// The matching cost at which one point's evidence (before spreading) is half of 1.
    pub cost_half: f32,
    /// Free evidence of one point (combined over `C_F` points).
    pub free_per_point: f32,
    /// Largest evidence of either kind (0.99).
    pub cap: f32,
    /// How far rays of points with `d <= 1/2` (no far bound) are traced, m.
    pub max_range_m: f64,
}

impl Default for LwirSensorModel {
    fn default() -> Self {
        Self {
            cost_half: 100.0,
            free_per_point: 0.5,
            cap: 0.99,
            max_range_m: 30.0,
        }
    }
}

/// Per-thread accumulation of Algorithm 2.
struct Acc {
    cost: Vec<Vec<f32>>,
    disparity: Vec<Vec<f32>>,
    count_occupied: Vec<Vec<u32>>,
    count_free: Vec<Vec<u32>>,
    report: ModelReport,
}

impl LwirSensorModel {
    /// Applies Algorithms 2 and 3 to one stereo cloud (in the fusion frame, rays from its
    /// `origin`). Points that are not finite, sit on the origin, or have no positive finite
    /// disparity are skipped and counted; points outside every level are counted.
    pub fn apply(&self, space: &FusionSpace, cloud: &StereoCloud) -> (EvidenceMap, ModelReport) {
        let levels = space.levels();
        let zeros_f = || levels.iter().map(|g| vec![0.0_f32; g.len()]).collect::<Vec<_>>();
        let zeros_u = || levels.iter().map(|g| vec![0_u32; g.len()]).collect::<Vec<_>>();
        let accs: Vec<Acc> = split(&cloud.points, true)
            .collect::<Vec<_>>()
            .into_par_iter()
            .map(|(_, points, _)| {
                let mut acc = Acc {
                    cost: zeros_f(),
                    disparity: zeros_f(),
                    count_occupied: zeros_u(),
                    count_free: zeros_u(),
                    report: ModelReport::default(),
                };
                for p in points {
                    self.trace(space, cloud.origin, p.position, p.disparity, p.cost, &mut acc);
                }
                acc
            })
            .collect();
        let (mut cost, mut disparity, mut c_o, mut c_f) = (zeros_f(), zeros_f(), zeros_u(), zeros_u());
        let mut report = ModelReport::default();
        for acc in accs {
            report.merge(&acc.report);
            for k in 0..levels.len() {
                for li in 0..levels[k].len() {
                    cost[k][li] = cost[k][li].max(acc.cost[k][li]);
                    disparity[k][li] = disparity[k][li].max(acc.disparity[k][li]);
                    c_o[k][li] += acc.count_occupied[k][li];
                    c_f[k][li] += acc.count_free[k][li];
                }
            }
        }
        // Algorithm 3.
        let mut map = EvidenceMap::vacuous(space);
        for (k, grid) in levels.iter().enumerate() {
            let size = grid.voxel_size[0];
            for li in 0..grid.len() {
                if c_o[k][li] > 0 {
                    let c = grid.center(grid.unlinear(li));
                    let r_v = (c - cloud.origin).norm();
                    let d = f64::from(disparity[k][li]);
                    let span = if d > 0.5 {
                        r_v * d / (d * d - 0.25)
                    } else {
                        f64::INFINITY
                    };
                    let n = (span / size).max(1.0);
                    let q = f64::from(cost[k][li]) / (f64::from(cost[k][li]) + f64::from(self.cost_half));
                    let p = q / n;
                    let s = 1.0 - (1.0 - p).powi(c_o[k][li] as i32);
                    map.occupied[k][li] = (s as f32).min(self.cap);
                } else if c_f[k][li] > 0 {
                    let s = 1.0
                        - (1.0 - f64::from(self.free_per_point)).powi(c_f[k][li].min(i32::MAX as u32) as i32);
                    map.free[k][li] = (s as f32).min(self.cap);
                }
            }
        }
        (map, report)
    }

    fn trace(
        &self,
        space: &FusionSpace,
        origin: Point3<f64>,
        p: Point3<f64>,
        disparity: f32,
        cost: f32,
        acc: &mut Acc,
    ) {
        let delta = p - origin;
        let r = delta.norm();
        let d = f64::from(disparity);
        if !(r.is_finite() && r > 1e-9 && d.is_finite() && d > 0.0 && cost.is_finite()) {
            acc.report.skipped_invalid += 1;
            return;
        }
        acc.report.used += 1;
        let levels = space.levels();
        if !levels.iter().any(|g| inside(g, p)) {
            acc.report.outside += 1;
        }
        let dir = delta.map(|x| x / r);
        let near = r * d / (d + 0.5);
        let far = if d > 0.5 {
            (r * d / (d - 0.5)).min(self.max_range_m)
        } else {
            self.max_range_m
        };
        let cost = cost.max(0.0);
        let mut visits = 0u64;
        let inv_dir = dir.map(|x| 1.0 / x);
        for (k, grid) in levels.iter().enumerate() {
            let (c, dn, co, cf) = (
                &mut acc.cost[k],
                &mut acc.disparity[k],
                &mut acc.count_occupied[k],
                &mut acc.count_free[k],
            );
            let start = covered_until(levels, k, origin, inv_dir);
            cast_from(grid, origin, dir, start, far.max(near), |li, _s0, s1| {
                visits += 1;
                if s1 > near {
                    c[li] = c[li].max(cost);
                    dn[li] = dn[li].max(disparity);
                    co[li] += 1;
                } else {
                    cf[li] += 1;
                }
            });
        }
        acc.report.voxel_visits += visits;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fusion::LevelSpec;
    use crate::stereo::StereoPoint;

    fn row() -> FusionSpace {
        FusionSpace::new(&[LevelSpec {
            voxel_size: 0.1,
            lo: Point3::new(0.0, 0.0, 0.0),
            hi: Point3::new(8.0, 0.1, 0.1),
        }])
        .unwrap()
    }

    fn cloud(points: &[(f64, f32, f32)]) -> StereoCloud {
        StereoCloud {
            points: points
                .iter()
                .map(|&(x, d, cost)| StereoPoint {
                    position: Point3::new(x, 0.05, 0.05),
                    disparity: d,
                    cost,
                    row: 0,
                    col: 0,
                })
                .collect(),
            origin: Point3::new(0.0, 0.05, 0.05),
        }
    }

    fn peak(m: &EvidenceMap) -> f32 {
        m.occupied[0].iter().cloned().fold(0.0, f32::max)
    }

    /// Property (figure 54): evidence is spread over more voxels at further distances, is
    /// higher for higher costs and for more points; capped at 0.99.
    #[test]
    fn figure_54_properties() {
        let space = row();
        let model = LwirSensorModel::default();
        let spread = |m: &EvidenceMap| m.occupied[0].iter().filter(|&&x| x > 0.0).count();
        let near = model.apply(&space, &cloud(&[(1.5, 40.0, 200.0)])).0;
        let far = model.apply(&space, &cloud(&[(6.0, 10.0, 200.0)])).0;
        assert!(spread(&far) > spread(&near), "{} {}", spread(&far), spread(&near));
        assert!(peak(&far) < peak(&near));
        let weak = model.apply(&space, &cloud(&[(3.0, 20.0, 30.0)])).0;
        let strong = model.apply(&space, &cloud(&[(3.0, 20.0, 300.0)])).0;
        assert!(peak(&strong) > peak(&weak));
        let one = model.apply(&space, &cloud(&[(3.0, 20.0, 100.0)])).0;
        let five = model.apply(&space, &cloud(&[(3.0, 20.0, 100.0); 5])).0;
        assert!(peak(&five) > peak(&one));
        let many = model.apply(&space, &cloud(&vec![(1.0, 60.0, 1e6); 500])).0;
        assert!(peak(&many) <= 0.99 && peak(&many) > 0.98);
    }

    /// Property (figure 55): free evidence up to the first voxel of the occupied interval, 0
    /// from there on; the occupied interval is [r d/(d+1/2), r d/(d-1/2)).
    #[test]
    fn figure_55_free_profile() {
        let space = row();
        let grid = &space.levels()[0];
        let (map, rep) = LwirSensorModel::default().apply(&space, &cloud(&[(3.0, 20.0, 100.0)]));
        assert_eq!(rep.used, 1);
        let (near, far) = (3.0 * 20.0 / 20.5, 3.0 * 20.0 / 19.5);
        for ix in 0..grid.dims[0] {
            let li = grid.linear([ix, 0, 0]);
            let (s0, s1) = (ix as f64 * 0.1, (ix + 1) as f64 * 0.1);
            let occupied = s1 > near && s0 < far;
            assert_eq!(map.occupied[0][li] > 0.0, occupied, "occupied at {ix}");
            assert_eq!(map.free[0][li] > 0.0, s1 <= near, "free at {ix}");
            if s1 <= near {
                assert_eq!(map.free[0][li], 0.5);
            }
        }
    }

    /// Property: points without a usable disparity or position are skipped and counted.
    #[test]
    fn invalid_points_are_counted() {
        let space = row();
        let (_, rep) = LwirSensorModel::default().apply(
            &space,
            &cloud(&[
                (f64::NAN, 10.0, 1.0),
                (2.0, 0.0, 5.0),
                (2.0, f32::INFINITY, 5.0),
                (2.0, 10.0, 5.0),
                (20.0, 3.0, 5.0),
            ]),
        );
        assert_eq!((rep.used, rep.skipped_invalid, rep.outside), (2, 3, 1));
    }
}
