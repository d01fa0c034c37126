//! The fusion variants compared by the harness, selectable by name.

use super::level_traversal::cast;
use super::log_odds::logit;
use super::{
    EvidenceMap, FusionSpace, LidarSensorModel, LogOdds, LwirSensorModel, ModelReport, Origins, StateMap,
    Thresholds, VoxelState, dempster, yager,
};
use crate::PipelineError;
use crate::stereo::StereoCloud;
use nalgebra::Point3;
use std::cell::OnceCell;

/// How one frame's LIDAR and LWIR data become a map.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Variant {
    /// The LIDAR's own thresholded evidence (with separation).
    LidarOnly,
    /// The LWIR stereo system's own thresholded evidence.
    LwirOnly,
    /// The seed: Dempster's rule on the halved LIDAR (with separation) and LWIR masses.
    Ds,
    /// As `Ds`, with every LIDAR return treated as low-attenuation (figure 78b).
    DsNoSeparation,
    /// Bayesian log-odds with OctoMap's defaults: each low-attenuation LIDAR return and each
    /// stereo point is a hit in its voxel and a miss in the voxels before it; high-attenuation
    /// returns give misses only; each voxel is updated at most once per sensor and frame
    /// (hits take precedence, as in OctoMap's scan insertion).
    Bayes,
    /// Yager's rule instead of Dempster's (conflict to ignorance).
    Yager,
    /// Dempster fusion of each frame into one persistent map (the future work of section 5.2).
    DsAccumulated,
}

impl Variant {
    /// Every variant, in the order of the comparison tables.
    pub const ALL: [Variant; 7] = [
        Variant::LidarOnly,
        Variant::LwirOnly,
        Variant::Ds,
        Variant::DsNoSeparation,
        Variant::Bayes,
        Variant::Yager,
        Variant::DsAccumulated,
    ];

    /// The name used on the command line and in result files.
    pub fn name(self) -> &'static str {
        match self {
            Variant::LidarOnly => "lidar-only",
            Variant::LwirOnly => "lwir-only",
            Variant::Ds => "ds",
            Variant::DsNoSeparation => "ds-no-separation",
            Variant::Bayes => "bayes",
            Variant::Yager => "yager",
            Variant::DsAccumulated => "ds-accumulated",
        }
    }

    /// The variant of a name.
    pub fn from_name(name: &str) -> Result<Self, PipelineError> {
        Variant::ALL
            .iter()
            .copied()
            .find(|v| v.name() == name)
            .ok_or_else(|| {
                let names: Vec<&str> = Variant::ALL.iter().map(|v| v.name()).collect();
                PipelineError::invalid("variant", name, &format!("unknown; one of {}", names.join(", ")))
            })
    }
}

/// The models and thresholds of the fusion process (figure 49).
#[derive(Clone, Debug)]
pub struct Fusion {
    /// The multi-resolution space.
    pub space: FusionSpace,
    /// LIDAR sensor model.
    pub lidar: LidarSensorModel,
    /// LWIR sensor model.
    pub lwir: LwirSensorModel,
    /// Mass thresholds.
    pub thresholds: Thresholds,
    /// Parameters of the `bayes` variant.
    pub log_odds: LogOdds,
    /// Factor applied to each sensor's masses before fusion (the seed's halving, 0.5).
    pub pre_fusion_scale: f32,
}

impl Fusion {
    /// The factor each sensor's masses are scaled by before fusion: the seed halves them "to
    /// ensure the summation of the occupied and free values would not exceed 1" (section
    /// 4.2.4.3).
    pub const PRE_FUSION_SCALE: f32 = 0.5;

    /// The seed's models on a space.
    pub fn new(space: FusionSpace) -> Self {
        Self {
            space,
            lidar: LidarSensorModel::default(),
            lwir: LwirSensorModel::default(),
            thresholds: Thresholds::default(),
            log_odds: LogOdds::default(),
            pre_fusion_scale: Self::PRE_FUSION_SCALE,
        }
    }
}

/// One frame's data in the fusion frame: the separated LIDAR clouds and an optional stereo
/// cloud.
#[derive(Clone, Debug, Default)]
pub struct Frame {
    /// The LIDAR emitter.
    pub lidar_origin: Point3<f64>,
    /// Low-attenuation returns.
    pub low: Vec<Point3<f64>>,
    /// High-attenuation returns (not outliers).
    pub high: Vec<Point3<f64>>,
    /// A moving LIDAR's emitter per low-attenuation return (empty: all at `lidar_origin`).
    pub low_origins: Vec<Point3<f64>>,
    /// A moving LIDAR's emitter per high-attenuation return (empty: all at `lidar_origin`).
    pub high_origins: Vec<Point3<f64>>,
    /// The stereo cloud, if any.
    pub lwir: Option<StereoCloud>,
}

impl Frame {
    /// Whether the LIDAR returns carry their own emitters (a moving sensor).
    pub fn is_moving(&self) -> bool {
        !self.low_origins.is_empty() || !self.high_origins.is_empty()
    }

    /// Where the LIDAR rays start.
    pub fn origins(&self) -> Origins<'_> {
        if self.is_moving() {
            Origins::PerReturn {
                low: &self.low_origins,
                high: &self.high_origins,
            }
        } else {
            Origins::One(self.lidar_origin)
        }
    }
}

/// One frame through the fusion process, each sensor's evidence computed once and shared by
/// the variants asked for.
pub struct FrameFusion<'a> {
    fusion: &'a Fusion,
    frame: &'a Frame,
    lidar: OnceCell<(EvidenceMap, ModelReport)>,
    lidar_all: OnceCell<(EvidenceMap, ModelReport)>,
    lwir: OnceCell<(EvidenceMap, ModelReport)>,
}

/// A variant's result for one frame.
#[derive(Clone, Debug)]
pub struct Fused {
    /// The masses (none for `bayes`).
    pub evidence: Option<EvidenceMap>,
    /// The thresholded map.
    pub states: StateMap,
}

impl<'a> FrameFusion<'a> {
    /// A frame ready to be fused.
    pub fn new(fusion: &'a Fusion, frame: &'a Frame) -> Self {
        Self {
            fusion,
            frame,
            lidar: OnceCell::new(),
            lidar_all: OnceCell::new(),
            lwir: OnceCell::new(),
        }
    }

    /// The LIDAR's halved masses (with separation) and its report.
    pub fn lidar(&self) -> &(EvidenceMap, ModelReport) {
        self.lidar.get_or_init(|| {
            let f = self.fusion;
            let (mut map, rep) =
                f.lidar
                    .apply_from(&f.space, self.frame.origins(), &self.frame.low, &self.frame.high);
            map.scale(f.pre_fusion_scale);
            (map, rep)
        })
    }

    /// The LIDAR's halved masses with every return treated as low-attenuation.
    pub fn lidar_without_separation(&self) -> &(EvidenceMap, ModelReport) {
        self.lidar_all.get_or_init(|| {
            let f = self.fusion;
            let fr = self.frame;
            let all: Vec<Point3<f64>> = fr.low.iter().chain(&fr.high).copied().collect();
            let (mut map, rep) = if fr.is_moving() {
                let origins: Vec<Point3<f64>> =
                    fr.low_origins.iter().chain(&fr.high_origins).copied().collect();
                let o = Origins::PerReturn {
                    low: &origins,
                    high: &[],
                };
                f.lidar.apply_from(&f.space, o, &all, &[])
            } else {
                f.lidar.apply(&f.space, fr.lidar_origin, &all, &[])
            };
            map.scale(f.pre_fusion_scale);
            (map, rep)
        })
    }

    /// The LWIR system's halved masses (vacuous without a stereo cloud).
    pub fn lwir(&self) -> &(EvidenceMap, ModelReport) {
        self.lwir.get_or_init(|| {
            let f = self.fusion;
            match &self.frame.lwir {
                Some(cloud) => {
                    let (mut map, rep) = f.lwir.apply(&f.space, cloud);
                    map.scale(f.pre_fusion_scale);
                    (map, rep)
                }
                None => (EvidenceMap::vacuous(&f.space), ModelReport::default()),
            }
        })
    }

    /// The map of `variant`. `accumulated` is the persistent map of `ds-accumulated` (start
    /// with `None`); other variants leave it alone.
    pub fn fuse(
        &self,
        variant: Variant,
        accumulated: &mut Option<EvidenceMap>,
    ) -> Result<Fused, PipelineError> {
        let t = &self.fusion.thresholds;
        let evidence = match variant {
            Variant::LidarOnly => self.lidar().0.clone(),
            Variant::LwirOnly => self.lwir().0.clone(),
            Variant::Ds => self.lidar().0.combine(&self.lwir().0, dempster)?,
            Variant::DsNoSeparation => self
                .lidar_without_separation()
                .0
                .combine(&self.lwir().0, dempster)?,
            Variant::Yager => self.lidar().0.combine(&self.lwir().0, yager)?,
            Variant::DsAccumulated => {
                let frame = self.lidar().0.combine(&self.lwir().0, dempster)?;
                let map = match accumulated.take() {
                    Some(previous) => previous.combine(&frame, dempster)?,
                    None => frame,
                };
                *accumulated = Some(map.clone());
                map
            }
            Variant::Bayes => {
                return Ok(Fused {
                    evidence: None,
                    states: self.bayes(),
                });
            }
        };
        let states = evidence.states(t);
        Ok(Fused {
            evidence: Some(evidence),
            states,
        })
    }

    /// The `bayes` variant: OctoMap-style log-odds over both sensors.
    fn bayes(&self) -> StateMap {
        let f = self.fusion;
        let b = &f.log_odds;
        let levels = f.space.levels();
        let mut l: Vec<Vec<f32>> = levels.iter().map(|g| vec![0.0; g.len()]).collect();
        let mut touched: Vec<Vec<bool>> = levels.iter().map(|g| vec![false; g.len()]).collect();
        // One sensor's scan: per voxel, hit (2) beats miss (1) beats nothing (0).
        let mut scan = |hits: &mut dyn Iterator<Item = (Point3<f64>, Point3<f64>, bool)>| {
            let mut mark: Vec<Vec<u8>> = levels.iter().map(|g| vec![0; g.len()]).collect();
            for (origin, p, is_hit) in hits {
                let d = p - origin;
                let r = d.norm();
                if !(r.is_finite() && r > 1e-9) {
                    continue;
                }
                let dir = d.map(|x| x / r);
                for (k, grid) in levels.iter().enumerate() {
                    let end = grid.index_of(p).map(|i| grid.linear(i));
                    let m = &mut mark[k];
                    cast(grid, origin, dir, r, |li, _, _| {
                        if Some(li) != end {
                            m[li] = m[li].max(1);
                        }
                    });
                    if let Some(e) = end {
                        m[e] = m[e].max(if is_hit { 2 } else { 1 });
                    }
                }
            }
            for k in 0..levels.len() {
                for li in 0..levels[k].len() {
                    if mark[k][li] > 0 {
                        l[k][li] = b.update(l[k][li], mark[k][li] == 2);
                        touched[k][li] = true;
                    }
                }
            }
        };
        let fr = self.frame;
        let o = fr.lidar_origin;
        let origin_of = |origins: &[Point3<f64>], k: usize| origins.get(k).copied().unwrap_or(o);
        scan(
            &mut fr
                .low
                .iter()
                .enumerate()
                .map(|(k, &p)| (origin_of(&fr.low_origins, k), p, true))
                .chain(
                    fr.high
                        .iter()
                        .enumerate()
                        .map(|(k, &p)| (origin_of(&fr.high_origins, k), p, false)),
                ),
        );
        if let Some(cloud) = &fr.lwir {
            scan(
                &mut cloud
                    .points
                    .iter()
                    .filter(|p| p.disparity > 0.0)
                    .map(|p| (cloud.origin, p.position, true)),
            );
        }
        let threshold = logit(b.threshold);
        StateMap {
            levels: l
                .iter()
                .zip(&touched)
                .map(|(lv, tv)| {
                    lv.iter()
                        .zip(tv)
                        .map(|(&x, &t)| {
                            if !t {
                                VoxelState::Unknown
                            } else if x > threshold {
                                VoxelState::Occupied
                            } else if x < threshold {
                                VoxelState::Free
                            } else {
                                VoxelState::Unknown
                            }
                        })
                        .collect()
                })
                .collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fusion::LevelSpec;

    /// Property: every variant name round-trips, and an unknown name lists the valid ones.
    #[test]
    fn names() {
        for v in Variant::ALL {
            assert_eq!(Variant::from_name(v.name()).unwrap(), v);
        }
        let e = Variant::from_name("dempster").unwrap_err().to_string();
        assert!(e.contains("ds-accumulated") && e.contains("dempster"), "{e}");
    }

    /// Property: on a wall seen by the LIDAR in clear air, every variant finds the wall
    /// occupied and the space before it free; without separation, high-attenuation smoke
    /// returns become false occupied voxels that the separated variants do not have.
    #[test]
    fn variants_on_a_wall_with_smoke() {
        let space = FusionSpace::new(&[LevelSpec {
            voxel_size: 0.1,
            lo: Point3::new(0.0, -0.5, -0.5),
            hi: Point3::new(4.0, 0.5, 0.5),
        }])
        .unwrap();
        let fusion = Fusion::new(space);
        let wall: Vec<Point3<f64>> = (0..41)
            .flat_map(|i| {
                (0..41).map(move |j| Point3::new(3.05, -0.2 + 0.01 * i as f64, -0.2 + 0.01 * j as f64))
            })
            .collect();
        let smoke = vec![Point3::new(1.25, 0.05, 0.05), Point3::new(1.55, -0.05, 0.05)];
        let frame = Frame {
            lidar_origin: Point3::origin(),
            low: wall.clone(),
            high: smoke.clone(),
            lwir: None,
            ..Default::default()
        };
        let ff = FrameFusion::new(&fusion, &frame);
        let grid = &fusion.space.levels()[0];
        let at = |x: f64, y: f64| grid.linear(grid.index_of(Point3::new(x, y, 0.05)).unwrap());
        let mut acc = None;
        for v in Variant::ALL {
            if v == Variant::LwirOnly {
                continue;
            }
            let fused = ff.fuse(v, &mut acc).unwrap();
            assert_eq!(
                fused.states.levels[0][at(3.05, 0.05)],
                VoxelState::Occupied,
                "{v:?} wall"
            );
            assert_eq!(
                fused.states.levels[0][at(0.55, 0.05)],
                VoxelState::Free,
                "{v:?} free"
            );
            let smoke_state = fused.states.levels[0][at(1.25, 0.05)];
            if v == Variant::DsNoSeparation {
                assert_eq!(
                    smoke_state,
                    VoxelState::Occupied,
                    "no separation: smoke is occupied"
                );
            } else {
                assert_ne!(smoke_state, VoxelState::Occupied, "{v:?} smoke");
            }
        }
        let lwir_only = ff.fuse(Variant::LwirOnly, &mut acc).unwrap();
        assert!(
            lwir_only.states.levels[0]
                .iter()
                .all(|&s| s == VoxelState::Unknown)
        );
    }
}
