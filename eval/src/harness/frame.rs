//! The frame pipeline shared by every experiment, suite and (to come) the moving robot: one
//! frame of a scene goes LIDAR cloud -> separation -> LWIR stereo -> fusion -> scores against
//! exact truth (and against the seed's baseline when one was made).

use super::{LwirFrame, LwirHead, Stages, lidar_frame};
use crate::EvalError;
use crate::fusion_metrics::{Region, StateScore, restrict_to_scan, score, truth_states};
use pipeline::fusion::{
    FrameFusion, Fusion, FusionSpace, LidarSensorModel, LogOdds, LwirSensorModel, OutlierFilter, Separation,
    StateMap, ThresholdCurve, Thresholds, Variant, VoxelState, separate,
};
use pipeline::{Point3, PointCloud, Vector3};
use scenarios::experiments::Ch4FusionFile;
use sim::World;
use sim::lidar::Lidar;

/// The states scored.
pub const STATES: [VoxelState; 2] = [VoxelState::Occupied, VoxelState::Free];

/// The fusion models and thresholds of the configuration on a space (section 4.2.4.3).
pub fn fusion_for(space: FusionSpace, f: &Ch4FusionFile) -> Fusion {
    Fusion {
        space,
        lidar: LidarSensorModel {
            sigma_m: f.lidar_sigma_m,
            cap: f.cap as f32,
            ..Default::default()
        },
        lwir: LwirSensorModel {
            cost_half: f.lwir_cost_half as f32,
            free_per_point: f.lwir_free_per_point as f32,
            cap: f.cap as f32,
            ..Default::default()
        },
        thresholds: Thresholds {
            occupied: f.occupied_threshold as f32,
            free: f.free_threshold as f32,
        },
        log_odds: LogOdds::default(),
        pre_fusion_scale: Fusion::PRE_FUSION_SCALE,
    }
}

/// A map a frame makes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MapKind {
    /// A fusion variant's map.
    Variant(Variant),
    /// The LIDAR's own map with every return treated as low-attenuation (figure 78b).
    LidarWithoutSeparation,
}

/// A map asked of each frame: its name in results and what makes it.
#[derive(Clone, Debug, PartialEq)]
pub struct MapRequest {
    /// Name in results (`lidar`, `fused`, a variant name...).
    pub name: String,
    /// What makes it.
    pub kind: MapKind,
}

impl MapRequest {
    /// The map of `variant`, named `name`.
    pub fn variant(name: &str, variant: Variant) -> Self {
        Self {
            name: name.to_string(),
            kind: MapKind::Variant(variant),
        }
    }
}

/// One frame to run: when its LIDAR cloud is swept, when its stereo pair is exposed, and the
/// number its noise streams are drawn from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    /// Noise stream number (the frame number of the experiment).
    pub number: u64,
    /// Start of the LIDAR cloud, s (scene time).
    pub lidar_t0_s: f64,
    /// Length of the LIDAR cloud, s.
    pub lidar_duration_s: f64,
    /// Exposure time of the stereo pair, s (none: no LWIR this frame).
    pub lwir_t_s: Option<f64>,
}

/// One map's scores at a frame.
#[derive(Clone, Debug, PartialEq)]
pub struct MapScore {
    /// Map name.
    pub map: String,
    /// State scored.
    pub state: VoxelState,
    /// Region name (`overall` or a slice's name).
    pub region: String,
    /// Against exact truth.
    pub truth: StateScore,
    /// Against the seed's baseline (thresholded clear-frame LIDAR), when the pipeline has one.
    pub baseline: Option<StateScore>,
}

/// A frame's LIDAR cloud and its separation into low- and high-attenuation returns.
#[derive(Clone, Debug)]
pub struct LidarResult {
    /// The cloud (furthest return per beam).
    pub cloud: PointCloud,
    /// Its separation (section 4.2.4.1).
    pub separation: Separation,
}

/// What one frame produced.
#[derive(Clone, Debug)]
pub struct FrameResult {
    /// The LIDAR cloud and its separation.
    pub lidar: LidarResult,
    /// The pre-processed LWIR pair and its cloud, when the frame had one.
    pub lwir: Option<LwirFrame>,
    /// The maps asked for, by name.
    pub maps: Vec<(String, StateMap)>,
    /// Each map's masses (none for `bayes`), when the pipeline keeps them
    /// ([`FramePipeline::with_masses`]); empty otherwise.
    pub masses: Vec<Option<pipeline::fusion::EvidenceMap>>,
    /// Every map's scores per state and region.
    pub scores: Vec<MapScore>,
}

/// The regions scored: every voxel, and named horizontal slices.
#[derive(Clone, Debug, PartialEq)]
pub struct Regions(pub Vec<(String, Region)>);

impl Regions {
    /// `overall` followed by one slice per `(name, height)`.
    pub fn overall_and(slices: &[(&str, f64)]) -> Self {
        let mut r = vec![("overall".to_string(), Region::Overall)];
        r.extend(slices.iter().map(|(n, z)| (n.to_string(), Region::Slice(*z))));
        Self(r)
    }
}

/// The fixed parts of a frame pipeline: the scene, its sensors, the separation curve, the
/// fusion space with its models, exact truth, and the seed's baseline.
pub struct FramePipeline<'a> {
    world: &'a World,
    lidar: &'a Lidar,
    head: Option<LwirHead<'a>>,
    curve: ThresholdCurve,
    filter: OutlierFilter,
    /// The fusion space and models.
    pub fusion: Fusion,
    /// Exact truth states of the space seen from the LIDAR.
    pub truth: StateMap,
    /// The seed's baseline, when made: the LIDAR-only states of a clear cloud.
    pub baseline: Option<StateMap>,
    regions: Regions,
    seed: u64,
    keep_masses: bool,
}

/// How a frame pipeline is built.
pub struct PipelineSpec<'a> {
    /// The scene.
    pub world: &'a World,
    /// Its LIDAR: spinning, or a fixed scanner (truth is then scored only where its scan
    /// reaches, [`restrict_to_scan`]).
    pub lidar: &'a Lidar,
    /// Its LWIR pair with the pre-processing (none: LIDAR only).
    pub head: Option<LwirHead<'a>>,
    /// The separation curve.
    pub curve: ThresholdCurve,
    /// The fusion models.
    pub fusion: &'a Ch4FusionFile,
    /// Height range of the fusion space (floor to ceiling), m.
    pub vertical_m: Option<[f64; 2]>,
    /// Truth free voxels lie within this distance of the LIDAR, m.
    pub truth_max_range_m: f64,
    /// The regions scored.
    pub regions: Regions,
    /// Experiment seed.
    pub seed: u64,
    /// Where the fusion space's levels are laid out from (none: the LIDAR's emitter).
    pub space_origin: Option<Point3<f64>>,
}

impl<'a> FramePipeline<'a> {
    /// Builds the fusion space at `origin` (the LIDAR's emitter; or the spec's
    /// `space_origin`) and exact truth seen from `origin`; no baseline yet
    /// ([`FramePipeline::with_baseline`]).
    pub fn new(spec: PipelineSpec<'a>, origin: Point3<f64>, stages: &mut Stages) -> Result<Self, EvalError> {
        let space = FusionSpace::seed_levels(
            spec.space_origin.unwrap_or(origin),
            spec.vertical_m.map(|v| (v[0], v[1])),
        )?;
        let fusion = fusion_for(space, spec.fusion);
        let truth = stages.time("truth", || {
            let truth = truth_states(
                &spec.world.geometry,
                &fusion.space,
                origin,
                spec.truth_max_range_m,
                true,
            );
            if spec.lidar.spin.is_some() {
                return truth;
            }
            // A fixed scanner sees its scan only.
            let directions: Vec<Vector3<f64>> = spec
                .lidar
                .scan_directions(0.0)
                .into_iter()
                .map(Vector3::from)
                .collect();
            restrict_to_scan(
                truth,
                &spec.world.geometry,
                &fusion.space,
                origin,
                &directions,
                spec.truth_max_range_m,
            )
        });
        Ok(Self {
            world: spec.world,
            lidar: spec.lidar,
            head: spec.head,
            curve: spec.curve,
            filter: spec.fusion.separation.outlier_filter(),
            fusion,
            truth,
            baseline: None,
            regions: spec.regions,
            seed: spec.seed,
            keep_masses: false,
        })
    }

    /// The pipeline keeping each map's masses in [`FrameResult::masses`] (for recordings).
    pub fn with_masses(mut self, keep: bool) -> Self {
        self.keep_masses = keep;
        self
    }

    /// The pipeline with the seed's baseline: the LIDAR-only states of `clear`, a clear cloud
    /// separated by [`FramePipeline::separate`].
    pub fn with_baseline(mut self, clear: &LidarResult, stages: &mut Stages) -> Result<Self, EvalError> {
        let baseline = stages.time("fusion", || -> Result<StateMap, EvalError> {
            let frame = pipeline::fusion::Frame {
                lidar_origin: clear.cloud.origin,
                low: clear.separation.low_points(&clear.cloud),
                high: clear.separation.high_points(&clear.cloud),
                lwir: None,
                ..Default::default()
            };
            Ok(FrameFusion::new(&self.fusion, &frame)
                .fuse(Variant::LidarOnly, &mut None)?
                .states)
        })?;
        self.baseline = Some(baseline);
        Ok(self)
    }

    /// The pipeline with a baseline made before (by another pipeline on the same space).
    pub fn with_baseline_map(mut self, baseline: StateMap) -> Self {
        self.baseline = Some(baseline);
        self
    }

    /// The separation curve, fusion, truth and baseline, the pipeline done with.
    pub fn into_parts(self) -> (ThresholdCurve, Fusion, StateMap, Option<StateMap>) {
        (self.curve, self.fusion, self.truth, self.baseline)
    }

    /// The frame's LIDAR cloud, simulated and separated.
    pub fn lidar(&self, frame: &Frame, stages: &mut Stages) -> LidarResult {
        let cloud = stages.time("lidar simulation", || {
            lidar_frame(
                self.world,
                self.lidar,
                frame.lidar_t0_s,
                frame.lidar_duration_s,
                frame.number,
                self.seed,
            )
        });
        self.separate(cloud, stages)
    }

    /// Separates a cloud already simulated (a clear frame's, say).
    pub fn separate(&self, cloud: PointCloud, stages: &mut Stages) -> LidarResult {
        let separation = stages.time("separation", || separate(&cloud, &self.filter, &self.curve));
        LidarResult { cloud, separation }
    }

    /// The whole frame: LIDAR, LWIR, the maps of `maps`, and their scores. `accumulated` is
    /// the persistent map of `ds-accumulated` (start with `None`).
    pub fn run(
        &self,
        frame: &Frame,
        maps: &[MapRequest],
        accumulated: &mut Option<pipeline::fusion::EvidenceMap>,
        stages: &mut Stages,
    ) -> Result<FrameResult, EvalError> {
        let lidar = self.lidar(frame, stages);
        self.complete(lidar, frame, maps, accumulated, stages)
    }

    /// The rest of a frame whose LIDAR cloud is separated: its LWIR pair, the maps and the
    /// scores.
    pub fn complete(
        &self,
        lidar: LidarResult,
        frame: &Frame,
        maps: &[MapRequest],
        accumulated: &mut Option<pipeline::fusion::EvidenceMap>,
        stages: &mut Stages,
    ) -> Result<FrameResult, EvalError> {
        let lwir = match (&self.head, frame.lwir_t_s) {
            (Some(head), Some(t)) => Some(stages.time("lwir simulation + preprocessing", || {
                head.frame(self.world, t, frame.number)
            })?),
            _ => None,
        };
        let mut lwir = lwir;
        type Made = (
            Vec<(String, StateMap)>,
            Vec<Option<pipeline::fusion::EvidenceMap>>,
        );
        let (made, masses) = stages.time("fusion", || -> Result<Made, EvalError> {
            let cloud = &lidar.cloud;
            // The LWIR cloud moves into the fusion's frame and back out of it (no copy).
            let mut input = pipeline::fusion::Frame {
                lidar_origin: cloud.origin,
                low: lidar.separation.low_points(cloud),
                high: lidar.separation.high_points(cloud),
                lwir: lwir.as_mut().map(|l| std::mem::take(&mut l.cloud)),
                ..Default::default()
            };
            let ff = FrameFusion::new(&self.fusion, &input);
            let mut out = Vec::with_capacity(maps.len());
            let mut masses = Vec::new();
            for m in maps {
                let (states, evidence) = match m.kind {
                    MapKind::Variant(v) => {
                        let fused = ff.fuse(v, accumulated)?;
                        (fused.states, fused.evidence.filter(|_| self.keep_masses))
                    }
                    MapKind::LidarWithoutSeparation => {
                        let e = &ff.lidar_without_separation().0;
                        (
                            e.states(&self.fusion.thresholds),
                            self.keep_masses.then(|| e.clone()),
                        )
                    }
                };
                out.push((m.name.clone(), states));
                if self.keep_masses {
                    masses.push(evidence);
                }
            }
            drop(ff);
            if let (Some(l), Some(c)) = (lwir.as_mut(), input.lwir.take()) {
                l.cloud = c;
            }
            Ok((out, masses))
        })?;
        let scores = stages.time("scoring", || self.score_maps(&made));
        Ok(FrameResult {
            lidar,
            lwir,
            maps: made,
            masses,
            scores,
        })
    }

    /// Scores maps against truth (and the baseline) per state and region.
    pub fn score_maps(&self, maps: &[(String, StateMap)]) -> Vec<MapScore> {
        let space = &self.fusion.space;
        let mut out = Vec::new();
        for (name, map) in maps {
            let baseline = self
                .baseline
                .as_ref()
                .map(|b| score_states(space, map, b, &self.regions));
            for (k, (state, region, truth)) in score_states(space, map, &self.truth, &self.regions)
                .into_iter()
                .enumerate()
            {
                out.push(MapScore {
                    map: name.clone(),
                    state,
                    region,
                    truth,
                    baseline: baseline.as_ref().map(|b| b[k].2),
                });
            }
        }
        out
    }
}

/// The scores of `map` against `reference` for every state of [`STATES`] and region, in that
/// order (state outer).
pub fn score_states(
    space: &FusionSpace,
    map: &StateMap,
    reference: &StateMap,
    regions: &Regions,
) -> Vec<(VoxelState, String, StateScore)> {
    let mut out = Vec::with_capacity(STATES.len() * regions.0.len());
    for state in STATES {
        for (region, r) in &regions.0 {
            out.push((state, region.clone(), score(space, map, reference, state, *r)));
        }
    }
    out
}
