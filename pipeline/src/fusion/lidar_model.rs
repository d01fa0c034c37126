//! The LIDAR sensor model of section 4.2.4.3.1 (figure 53), applied as in Algorithm 1.

use super::level_traversal::{cast_from, covered_until, inside};
use super::{EvidenceMap, FusionSpace, ModelReport};
use nalgebra::Point3;
use rayon::prelude::*;

/// The LIDAR sensor model (section 4.2.4.3.1, figure 53; Algorithm 1 of appendix H).
///
/// For a low-attenuation return at range `r` along its ray, a voxel whose ray interval is
/// `[s0, s1)` receives occupied evidence equal to the probability mass of the return
/// distribution `N(r, sigma_m)` over that interval, capped at `cap`; masses below
/// `min_evidence` count as none ("along the ray before and after the bulk of the distribution
/// [the evidence] has a value of 0"). Voxels before the return without occupied evidence
/// receive free evidence `cap`; the voxel of the return and beyond receive no free evidence.
/// A high-attenuation return gives the same free evidence and no occupied evidence (eq. 15).
/// Over all points a voxel keeps the largest evidence of each kind, and its free evidence is
/// set to 0 wherever any point gave it occupied evidence (Algorithm 1, line 22). The seed's
/// halving before fusion is left to the caller ([`EvidenceMap::scale`]).
///
/// ```
/// use pipeline::Point3;
/// use pipeline::fusion::{FusionSpace, LevelSpec, LidarSensorModel};
/// // A 1D row of 0.1 m voxels along x and a return at 2.002 m (figure 53).
/// let space = FusionSpace::new(&[LevelSpec { voxel_size: 0.1, lo: Point3::origin(), hi: Point3::new(2.4, 0.1, 0.1) }]).unwrap();
/// let (map, _) = LidarSensorModel::default().apply(&space, Point3::new(0.0, 0.05, 0.05), &[Point3::new(2.002, 0.05, 0.05)], &[]);
/// let grid = &space.levels()[0];
/// let voxel = |x: f64| grid.linear(grid.index_of(Point3::new(x, 0.05, 0.05)).unwrap());
/// // The return straddles the face at 2.0 m: the mass splits over two voxels.
/// assert!((map.occupied[0][voxel(2.05)] - 0.590).abs() < 0.005);
/// assert!((map.occupied[0][voxel(1.95)] - 0.410).abs() < 0.005);
/// assert_eq!(map.free[0][voxel(1.95)], 0.0);
/// assert_eq!(map.free[0][voxel(1.55)], 0.99);
/// assert_eq!(map.free[0][voxel(2.25)], 0.0);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LidarSensorModel {
    /// Standard deviation of a return, m (8.8 mm, section 4.2.4.3.1).
    pub sigma_m: f64,
    /// Largest evidence of either kind (0.99).
    pub cap: f32,
    /// Occupied masses below this are no evidence.
    pub min_evidence: f32,
    /// How far past the return the ray is traced, in sigmas.
    pub tail_sigmas: f64,
}

impl Default for LidarSensorModel {
    fn default() -> Self {
        Self {
            sigma_m: 0.0088,
            cap: 0.99,
            min_evidence: 0.005,
            tail_sigmas: 4.0,
        }
    }
}

/// Per-thread accumulation of Algorithm 1.
struct Acc {
    occupied: Vec<Vec<f32>>,
    free: Vec<Vec<bool>>,
    report: ModelReport,
}

impl LidarSensorModel {
    /// Applies the model to one pair of low- and high-attenuation point clouds whose rays start
    /// at `origin` (all in the fusion frame). Points that are not finite or sit on the origin
    /// are skipped and counted; points outside every level still give free evidence along the
    /// part of their ray inside the space, and are counted.
    pub fn apply(
        &self,
        space: &FusionSpace,
        origin: Point3<f64>,
        low: &[Point3<f64>],
        high: &[Point3<f64>],
    ) -> (EvidenceMap, ModelReport) {
        self.apply_from(space, Origins::One(origin), low, high)
    }

    /// [`LidarSensorModel::apply`] with the rays' emitters given by `origins`: one for the
    /// whole cloud, or one per return (a moving sensor's, [`crate::motion::deskew`]).
    pub fn apply_from(
        &self,
        space: &FusionSpace,
        origins: Origins<'_>,
        low: &[Point3<f64>],
        high: &[Point3<f64>],
    ) -> (EvidenceMap, ModelReport) {
        let levels = space.levels();
        let new_acc = || Acc {
            occupied: levels.iter().map(|g| vec![0.0; g.len()]).collect(),
            free: levels.iter().map(|g| vec![false; g.len()]).collect(),
            report: ModelReport::default(),
        };
        let (low_o, high_o): (&[Point3<f64>], &[Point3<f64>]) = match origins {
            Origins::One(_) => (&[], &[]),
            Origins::PerReturn { low, high } => (low, high),
        };
        // A return without its emitter (a short origins list) is skipped as invalid.
        let fixed = match origins {
            Origins::One(o) => o,
            Origins::PerReturn { .. } => Point3::new(f64::NAN, f64::NAN, f64::NAN),
        };
        // (first index, points, their emitters, low-attenuation)
        type Job<'p> = (usize, &'p [Point3<f64>], &'p [Point3<f64>], bool);
        let jobs: Vec<Job> = split(low, true)
            .map(|(start, c, f)| (start, c, low_o, f))
            .chain(split(high, false).map(|(start, c, f)| (start, c, high_o, f)))
            .collect();
        let accs: Vec<Acc> = jobs
            .into_par_iter()
            .map(|(start, points, origins, is_low)| {
                let mut acc = new_acc();
                for (k, &p) in points.iter().enumerate() {
                    let origin = origins.get(start + k).copied().unwrap_or(fixed);
                    self.trace(space, origin, p, is_low, &mut acc);
                }
                acc
            })
            .collect();
        // Merge (max and or: independent of the order and of the split).
        let mut map = EvidenceMap::vacuous(space);
        let mut report = ModelReport::default();
        let mut any_occupied: Vec<Vec<bool>> = levels.iter().map(|g| vec![false; g.len()]).collect();
        let mut free: Vec<Vec<bool>> = levels.iter().map(|g| vec![false; g.len()]).collect();
        for acc in accs {
            report.merge(&acc.report);
            for k in 0..levels.len() {
                for (li, &o) in acc.occupied[k].iter().enumerate() {
                    if o > 0.0 {
                        any_occupied[k][li] = true;
                        map.occupied[k][li] = map.occupied[k][li].max(o);
                    }
                }
                for (f, &x) in free[k].iter_mut().zip(&acc.free[k]) {
                    *f |= x;
                }
            }
        }
        for k in 0..levels.len() {
            for li in 0..levels[k].len() {
                // Algorithm 1, line 22: no free evidence where there is occupied evidence.
                map.free[k][li] = if free[k][li] && !any_occupied[k][li] {
                    self.cap
                } else {
                    0.0
                };
            }
        }
        (map, report)
    }

    fn trace(&self, space: &FusionSpace, origin: Point3<f64>, p: Point3<f64>, is_low: bool, acc: &mut Acc) {
        let d = p - origin;
        let r = d.norm();
        if !(r.is_finite() && r > 1e-9) {
            acc.report.skipped_invalid += 1;
            return;
        }
        acc.report.used += 1;
        let dir = d.map(|x| x / r);
        let levels = space.levels();
        if !levels.iter().any(|g| inside(g, p)) {
            acc.report.outside += 1;
        }
        let sigma = self.sigma_m;
        let reach = r + self.tail_sigmas * sigma;
        let near = r - self.tail_sigmas * sigma;
        let mut visits = 0u64;
        let inv_dir = dir.map(|x| 1.0 / x);
        for (k, grid) in levels.iter().enumerate() {
            let (occ, free) = (&mut acc.occupied[k], &mut acc.free[k]);
            // Covered voxels (inside a finer level) are never shown or scored: skipped.
            let start = covered_until(levels, k, origin, inv_dir);
            cast_from(grid, origin, dir, start, reach, |li, s0, s1| {
                visits += 1;
                if s1 <= near {
                    // Before the distribution: free (the common case, kept small so it
                    // inlines into the traversal).
                    free[li] = true;
                    return;
                }
                let mass = self.mass(s0, s1, r);
                if mass >= self.min_evidence {
                    if is_low {
                        occ[li] = occ[li].max(mass.min(self.cap));
                    }
                } else if s0 < r {
                    free[li] = true;
                }
            });
        }
        acc.report.voxel_visits += visits;
    }
}

impl LidarSensorModel {
    /// The probability mass over `[s0, s1)` of `N(r, sigma)` truncated to `r +/- tail_sigmas`
    /// sigma (the mass beyond, 6e-5 for 4 sigma, is left out): the distribution function is
    /// evaluated only at boundaries inside the tails, and is 0 or 1 outside them.
    #[inline(never)]
    fn mass(&self, s0: f64, s1: f64, r: f64) -> f32 {
        let t = self.tail_sigmas;
        let cdf = |s: f64| {
            let z = (s - r) / self.sigma_m;
            // (The traced ray ends at exactly r + t sigma, up to rounding.)
            if z >= t - 1e-9 {
                1.0
            } else if z <= -t {
                0.0
            } else {
                normal_cdf(z)
            }
        };
        (cdf(s1) - cdf(s0)) as f32
    }
}

/// Slices of a cloud for the worker threads, with their first index (a fixed split: the
/// result does not depend on it).
pub(crate) fn split<T>(points: &[T], flag: bool) -> impl Iterator<Item = (usize, &[T], bool)> {
    let size = points.len().div_ceil(8).max(1024);
    points
        .chunks(size)
        .enumerate()
        .map(move |(k, c)| (k * size, c, flag))
}

/// Where a cloud's rays start.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Origins<'a> {
    /// Every ray at one emitter (a stationary sensor).
    One(Point3<f64>),
    /// One emitter per return, in the order of the low and high clouds (a moving sensor).
    PerReturn {
        /// Emitters of the low-attenuation returns.
        low: &'a [Point3<f64>],
        /// Emitters of the high-attenuation returns.
        high: &'a [Point3<f64>],
    },
}

/// The standard normal distribution function, from the complementary error function of
/// Numerical Recipes (`erfcc`, fractional error below 1.2e-7).
pub(crate) fn normal_cdf(x: f64) -> f64 {
    let z = x.abs() / std::f64::consts::SQRT_2;
    let t = 1.0 / (1.0 + 0.5 * z);
    let poly = -z * z - 1.26551223
        + t * (1.00002368
            + t * (0.37409196
                + t * (0.09678418
                    + t * (-0.18628806
                        + t * (0.27886807
                            + t * (-1.13520398 + t * (1.48851587 + t * (-0.82215223 + t * 0.17087277))))))));
    let erfc = t * poly.exp();
    if x >= 0.0 { 1.0 - 0.5 * erfc } else { 0.5 * erfc }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Property: with one emitter per return, each return's free space starts at its own
    /// emitter (a moving sensor), and per-return emitters that are all the same give the map of
    /// the one emitter.
    #[test]
    fn per_return_origins() {
        let space = FusionSpace::new(&[super::super::LevelSpec {
            voxel_size: 0.1,
            lo: Point3::new(0.0, 0.0, 0.0),
            hi: Point3::new(2.4, 0.1, 0.1),
        }])
        .unwrap();
        let grid = &space.levels()[0];
        let voxel = |x: f64| grid.linear(grid.index_of(Point3::new(x, 0.05, 0.05)).unwrap());
        let model = LidarSensorModel::default();
        let p = [Point3::new(2.002, 0.05, 0.05)];
        let (one, _) = model.apply(&space, Point3::new(0.0, 0.05, 0.05), &p, &[]);
        let same = [Point3::new(0.0, 0.05, 0.05)];
        let (per, _) = model.apply_from(
            &space,
            Origins::PerReturn {
                low: &same,
                high: &[],
            },
            &p,
            &[],
        );
        assert_eq!(one.occupied, per.occupied);
        assert_eq!(one.free, per.free);
        let moved = [Point3::new(1.0, 0.05, 0.05)];
        let (m, rep) = model.apply_from(
            &space,
            Origins::PerReturn {
                low: &moved,
                high: &[],
            },
            &p,
            &[],
        );
        assert_eq!(rep.skipped_invalid, 0);
        assert_eq!(one.free[0][voxel(0.55)], 0.99, "free from the origin at 0");
        assert_eq!(m.free[0][voxel(0.55)], 0.0, "nothing before the emitter at 1 m");
        assert_eq!(m.free[0][voxel(1.55)], 0.99);
        // A return without its emitter is skipped, not cast from the origin.
        let (_, rep) = model.apply_from(&space, Origins::PerReturn { low: &[], high: &[] }, &p, &[]);
        assert_eq!(rep.skipped_invalid, 1);
    }
    use crate::fusion::LevelSpec;

    fn row() -> FusionSpace {
        FusionSpace::new(&[LevelSpec {
            voxel_size: 0.1,
            lo: Point3::new(0.0, 0.0, 0.0),
            hi: Point3::new(3.2, 0.1, 0.1),
        }])
        .unwrap()
    }

    /// Property: the normal distribution function is accurate.
    #[test]
    fn normal_cdf_values() {
        for (x, p) in [
            (0.0, 0.5),
            (1.0, 0.841344746),
            (-1.96, 0.024997895),
            (3.0, 0.998650102),
        ] {
            assert!((normal_cdf(x) - p).abs() < 2e-7, "{x}");
        }
    }

    /// Property: the profile of figure 53 for a return at 2.002 m (sensor at 0): occupied
    /// evidence only in the two voxels around the return, summing to the whole mass; free
    /// evidence 0.99 up to them and none from the return on; a high-attenuation return gives
    /// the same free profile and no occupied evidence.
    #[test]
    fn figure_53_profile() {
        let space = row();
        let grid = &space.levels()[0];
        let model = LidarSensorModel::default();
        let (low, rep) = model.apply(
            &space,
            Point3::new(0.0, 0.05, 0.05),
            &[Point3::new(2.002, 0.05, 0.05)],
            &[],
        );
        assert_eq!(rep.used, 1);
        let (high, _) = model.apply(
            &space,
            Point3::new(0.0, 0.05, 0.05),
            &[],
            &[Point3::new(2.002, 0.05, 0.05)],
        );
        for ix in 0..grid.dims[0] {
            let li = grid.linear([ix, 0, 0]);
            // The distribution is truncated at 4 sigma: the face at 2.0 m splits it.
            let below = normal_cdf((2.0 - 2.002) / 0.0088) as f32;
            let expect_occ = match ix {
                19 => below,
                20 => 1.0 - below,
                _ => 0.0,
            };
            assert!(
                (low.occupied[0][li] - expect_occ).abs() < 1e-6,
                "occupied at {ix}: {} vs {expect_occ}",
                low.occupied[0][li]
            );
            let expect_free = if ix < 19 { 0.99 } else { 0.0 };
            assert_eq!(low.free[0][li], expect_free, "free at {ix}");
            assert_eq!(high.free[0][li], expect_free, "high free at {ix}");
            assert_eq!(high.occupied[0][li], 0.0);
        }
        let total = low.occupied[0][grid.linear([19, 0, 0])] + low.occupied[0][grid.linear([20, 0, 0])];
        assert!((total - 1.0).abs() < 1e-6);
    }

    /// Property: over several points a voxel keeps the largest evidence, and a voxel with
    /// occupied evidence from one point loses the free evidence another gives it.
    #[test]
    fn maximum_and_occupied_precedence() {
        let space = row();
        let grid = &space.levels()[0];
        let model = LidarSensorModel::default();
        let (map, _) = model.apply(
            &space,
            Point3::new(0.0, 0.05, 0.05),
            &[Point3::new(1.05, 0.05, 0.05), Point3::new(2.55, 0.05, 0.05)],
            &[],
        );
        let at = |x: f64| grid.linear(grid.index_of(Point3::new(x, 0.05, 0.05)).unwrap());
        assert_eq!(map.occupied[0][at(1.05)], 0.99);
        assert_eq!(map.free[0][at(1.05)], 0.0, "free removed where occupied");
        assert_eq!(map.free[0][at(1.55)], 0.99);
        assert_eq!(map.occupied[0][at(2.55)], 0.99);
    }

    /// Property: invalid points are skipped and counted, points outside the space counted, and
    /// the result does not depend on how the cloud is split among threads.
    #[test]
    fn invalid_and_outside_points() {
        let space = row();
        let model = LidarSensorModel::default();
        let pts = [
            [f64::NAN, 0.05, 0.05],
            [0.0, 0.05, 0.05],
            [5.0, 0.05, 0.05],
            [1.0, 0.05, 0.05],
        ]
        .map(Point3::from);
        let (map, rep) = model.apply(&space, Point3::new(0.0, 0.05, 0.05), &pts, &[]);
        assert_eq!((rep.used, rep.skipped_invalid, rep.outside), (2, 2, 1));
        // The outside point still clears the row up to the end of the space.
        let grid = &space.levels()[0];
        assert_eq!(map.free[0][grid.linear([30, 0, 0])], 0.99);
        let many: Vec<Point3<f64>> = (0..5000)
            .map(|k| Point3::new(0.5 + (k % 250) as f64 * 0.01, 0.05, 0.05))
            .collect();
        let (a, _) = model.apply(&space, Point3::new(0.0, 0.05, 0.05), &many, &[]);
        let mut rev = many.clone();
        rev.reverse();
        let (b, _) = model.apply(&space, Point3::new(0.0, 0.05, 0.05), &rev, &[]);
        assert_eq!(a, b);
    }

    /// Property: skipping the covered part of a coarse level changes no uncovered voxel: the
    /// coarse level of a two-level space equals that level alone wherever it is not covered.
    #[test]
    fn covered_skip_changes_nothing_visible() {
        let fine = LevelSpec {
            voxel_size: 0.1,
            lo: Point3::new(0.0, -0.8, -0.8),
            hi: Point3::new(1.6, 0.8, 0.8),
        };
        let coarse = LevelSpec {
            voxel_size: 0.4,
            lo: Point3::new(0.0, -3.2, -3.2),
            hi: Point3::new(6.4, 3.2, 3.2),
        };
        let both = FusionSpace::new(&[fine, coarse]).unwrap();
        let alone = FusionSpace::new(&[coarse]).unwrap();
        let mut lcg = crate::test_input::Lcg::new(3);
        let mut next = move || lcg.uniform();
        let pts: Vec<Point3<f64>> = (0..3000)
            .map(|_| Point3::new(0.5 + 5.5 * next(), 6.0 * next() - 3.0, 6.0 * next() - 3.0))
            .collect();
        let origin = Point3::new(0.05, 0.01, 0.02);
        let model = LidarSensorModel::default();
        let (a, _) = model.apply(&both, origin, &pts[..2000], &pts[2000..]);
        let (b, _) = model.apply(&alone, origin, &pts[..2000], &pts[2000..]);
        let mut compared = 0;
        for li in 0..both.levels()[1].len() {
            if !both.is_covered(1, li) {
                assert_eq!(a.occupied[1][li], b.occupied[0][li], "occupied {li}");
                assert_eq!(a.free[1][li], b.free[0][li], "free {li}");
                compared += (b.free[0][li] > 0.0) as usize;
            }
        }
        assert!(compared > 100, "{compared}");
    }
}
