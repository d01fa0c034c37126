//! The chapter 4 experiments: the hallway fire test, the SAFFiR compartment, and the fusion
//! variant comparison. This module holds what they share: the simulated robot head (spinning
//! LIDAR and LWIR pair), the LWIR pre-processing of section 4.2.4.2, the fusion models built
//! from the configuration, truth, and scoring.

mod hallway;
mod saffir;
mod sensor_models;
mod variants;

pub use hallway::{
    Ch4HallwayExperiment, FusedFrame, HALLWAY_SENSORS, HallwayFrame, HallwayOptions, HallwayRun, MapScore,
    PHASES, phase_mean, phase_of, run_hallway,
};
pub use saffir::{Ch4SaffirExperiment, clear_curve};
pub use variants::FusionVariantsExperiment;

use crate::EvalError;
use crate::fusion_metrics::{Region, StateScore, score, truth_states};
use pipeline::PointCloud;
use pipeline::alignment::{AlignMethod, AlignOptions, align};
use pipeline::calibration::{CameraModel, RadialDistortion, Remap, undistort_map};
use pipeline::fusion::{
    CurveFit, FusionSpace, LidarSensorModel, LogOdds, LwirSensorModel, StateMap, ThresholdCurve, Thresholds,
    VoxelState,
};
use pipeline::stereo::{BiSad, StereoCloud, disparity_to_cloud, fill_in_diamond, sobel_magnitude};
use scenarios::experiments::{Ch4FusionFile, Ch4LwirFile};
use sim::camera::{CameraKind, CameraRenderer, Microbolometer};
use sim::lidar::Lidar;
use sim::{StereoRig, World};

/// The sensors scored per frame, in table order.
pub const SENSORS: [&str; 3] = ["lidar", "lwir", "fused"];
/// The states scored.
pub const STATES: [VoxelState; 2] = [VoxelState::Occupied, VoxelState::Free];
/// The regions scored.
pub const REGIONS: [&str; 3] = ["overall", "upper", "lower"];

/// The fusion models and thresholds of the configuration on a space.
pub fn fusion_for(space: FusionSpace, f: &Ch4FusionFile) -> pipeline::fusion::Fusion {
    pipeline::fusion::Fusion {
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
        pre_fusion_scale: 0.5,
    }
}

/// The simulated robot head's LWIR pair with the pre-processing of section 4.2.4.2: rendered
/// radiance, microbolometer exposure, intensity alignment, undistortion, filtering, Sobel,
/// bi-directional SAD, fill-in, and the cloud in the world frame.
pub struct LwirHead<'a> {
    pair: &'a StereoRig,
    left: CameraRenderer<'a>,
    right: CameraRenderer<'a>,
    bolometers: (Microbolometer, Microbolometer),
    undistort: (Remap, Remap),
    align: AlignMethod,
    filter: Box<dyn pipeline::StereoFilter>,
    sad: BiSad,
    fill: (usize, f64),
}

/// One pre-processed LWIR frame.
pub struct LwirFrame {
    /// The cloud in the world frame (left camera origin).
    pub cloud: StereoCloud,
    /// Valid disparities after fill-in.
    pub valid: usize,
    /// The left camera's raw counts (figure 62).
    pub raw_left: pipeline::Image<f32>,
    /// The left image after undistortion and filtering (figure 77).
    pub filtered_left: pipeline::Image<f32>,
}

impl<'a> LwirHead<'a> {
    /// The head for `pair` in `world`, with the configuration's pre-processing and SAD cutoff.
    pub fn new(
        world: &'a World,
        pair: &'a StereoRig,
        lwir: &Ch4LwirFile,
        cutoff: f64,
        seed: u64,
    ) -> Result<Self, EvalError> {
        let bolometer = |m: &sim::CameraMount| match m.params.kind {
            CameraKind::Lwir(p) => Ok(Microbolometer::new(
                p,
                &m.name,
                m.camera.width,
                m.camera.height,
                sim::rng::stream_seed(seed, 0, &m.name),
            )),
            _ => Err(EvalError::Usage(format!("stereo pair {} is not LWIR", pair.name))),
        };
        let model = |m: &sim::CameraMount| CameraModel {
            camera: m.camera,
            distortion: RadialDistortion {
                k1: m.params.lens.k1,
                k2: m.params.lens.k2,
            },
        };
        let params: Vec<(String, String)> = lwir
            .filter_params
            .iter()
            .map(|(k, v)| (k.clone(), v.clone()))
            .collect();
        Ok(Self {
            pair,
            left: CameraRenderer::new(&world.geometry, &pair.left),
            right: CameraRenderer::new(&world.geometry, &pair.right),
            bolometers: (bolometer(&pair.left)?, bolometer(&pair.right)?),
            undistort: (
                undistort_map(&model(&pair.left)),
                undistort_map(&model(&pair.right)),
            ),
            align: AlignMethod::parse(&lwir.align)?,
            filter: pipeline::filter::build(&lwir.filter, &params)?,
            sad: BiSad {
                box_size: lwir.box_size,
                min_disparity: lwir.min_disparity,
                max_disparity: lwir.max_disparity,
                match_quality_cutoff: cutoff as f32,
                lr_tolerance: lwir.lr_tolerance,
            },
            fill: (lwir.fill_in_radius, lwir.fill_in_threshold),
        })
    }

    /// Renders and pre-processes the pair at time `t` (noise of frame `frame`).
    pub fn frame(&self, world: &World, t: f64, frame: u64) -> Result<LwirFrame, EvalError> {
        let at = world.at(t);
        let (l, r) = rayon::join(|| self.left.lwir_radiance(&at), || self.right.lwir_radiance(&at));
        let (Some(l), Some(r)) = (l, r) else {
            return Err(EvalError::Usage(format!(
                "stereo pair {} is not LWIR",
                self.pair.name
            )));
        };
        let raw_l = self.bolometers.0.expose(&l, t, frame, true).values();
        let raw_r = self.bolometers.1.expose(&r, t, frame, true).values();
        let aligned = align(&raw_l, &raw_r, self.align, &AlignOptions::default())?;
        let (ul, ur) = rayon::join(
            || self.undistort.0.apply(&raw_l, 0.0),
            || self.undistort.1.apply(&aligned.right, 0.0),
        );
        let (fl, fr, _) = pipeline::filter::apply_to_pair(self.filter.as_ref(), &[&ul], &[&ur])?;
        let (sl, sr) = rayon::join(|| sobel_magnitude(&fl), || sobel_magnitude(&fr));
        let d = self.sad.compute(&sl, &sr)?;
        let filled = fill_in_diamond(&d.disparity, self.fill.0, self.fill.1)?;
        // Filled-in pixels have no matching cost of their own: 0 (they give free space, and
        // occupied evidence only through their neighbours' costs).
        let cost = d.cost.map(|c| if c.is_finite() { c } else { 0.0 });
        let cloud = disparity_to_cloud(
            &filled,
            &cost,
            &self.pair.left.camera,
            self.pair.baseline_m,
            &self.pair.left.world_from_camera.to_isometry(),
        );
        let valid = cloud.points.len();
        Ok(LwirFrame {
            cloud,
            valid,
            raw_left: raw_l,
            filtered_left: fl,
        })
    }
}

/// The scenario's LIDAR `name`; `field` names the configuration field in the error.
pub fn find_lidar<'a>(
    scenario: &'a scenarios::Scenario,
    name: &str,
    field: &str,
) -> Result<&'a Lidar, EvalError> {
    scenario
        .rig
        .lidars
        .iter()
        .find(|l| l.name == name)
        .ok_or_else(|| EvalError::Usage(format!("{field}: no LIDAR '{name}'")))
}

/// The scenario's stereo pair `name`; `field` names the configuration field in the error.
pub fn find_pair<'a>(
    scenario: &'a scenarios::Scenario,
    name: &str,
    field: &str,
) -> Result<&'a StereoRig, EvalError> {
    scenario
        .rig
        .stereo
        .iter()
        .find(|p| p.name == name)
        .ok_or_else(|| EvalError::Usage(format!("{field}: no stereo pair '{name}'")))
}

/// The clouds of the hallway's clear frames among the first `frames` (section 4.4.1), in the
/// configuration's order.
pub fn clear_clouds(
    ch4: &scenarios::experiments::Ch4,
    frames: usize,
    seed: u64,
) -> Result<Vec<(usize, PointCloud)>, EvalError> {
    let h = &ch4.config.hallway;
    let lidar = find_lidar(&ch4.hallway, &h.lidar, "hallway.lidar")?;
    let clear: Vec<usize> = h.clear_frames.iter().copied().filter(|&k| k <= frames).collect();
    if clear.is_empty() {
        return Err(EvalError::Usage(format!(
            "hallway: no clear frame ({:?}) within the {frames} frames run",
            h.clear_frames
        )));
    }
    Ok(clear
        .iter()
        .map(|&k| {
            (
                k,
                lidar_frame(
                    &ch4.hallway.world,
                    lidar,
                    h.frame_s * (k - 1) as f64,
                    h.frame_s,
                    k as u64,
                    seed,
                ),
            )
        })
        .collect())
}

/// The clear clouds together, and the separation curve fitted from them (section 4.2.4.1).
pub fn clear_curve_of(clouds: &[(usize, PointCloud)]) -> Result<(PointCloud, ThresholdCurve), EvalError> {
    let union = PointCloud {
        points: clouds
            .iter()
            .flat_map(|(_, c)| c.points.iter().copied())
            .collect(),
        origin: clouds.first().map(|(_, c)| c.origin).unwrap_or_default(),
    };
    let frames: Vec<usize> = clouds.iter().map(|(k, _)| *k).collect();
    let curve = ThresholdCurve::fit(&union, &CurveFit::default())
        .map_err(|e| EvalError::Usage(format!("hallway clear frames {frames:?}: {e}")))?;
    Ok((union, curve))
}

/// One 5-s (or `duration`-s) cloud of `lidar` from `t0`, the furthest return per beam
/// (section 4.3.1.1), noise seeded from (seed, frame).
pub fn lidar_frame(
    world: &World,
    lidar: &Lidar,
    t0: f64,
    duration: f64,
    frame: u64,
    seed: u64,
) -> PointCloud {
    let first_scan = (t0 * lidar.model.scan_hz).round().max(0.0) as u32;
    lidar
        .cloud(
            world,
            t0,
            duration,
            first_scan,
            sim::rng::stream_seed(seed, frame, &lidar.name),
        )
        .furthest_per_beam()
}

/// Exact truth of the space seen from the LIDAR.
pub fn truth_for(world: &World, space: &FusionSpace, lidar_origin: [f64; 3], max_range_m: f64) -> StateMap {
    truth_states(&world.geometry, space, lidar_origin, max_range_m, true)
}

/// The scores of one map: per state and region (`overall`, `upper`, `lower` slices).
pub fn scores(
    space: &FusionSpace,
    map: &StateMap,
    truth: &StateMap,
    upper_z: f64,
    lower_z: f64,
) -> Vec<(VoxelState, &'static str, StateScore)> {
    let mut out = Vec::new();
    for state in STATES {
        for region in REGIONS {
            let r = match region {
                "upper" => Region::Slice(upper_z),
                "lower" => Region::Slice(lower_z),
                _ => Region::Overall,
            };
            out.push((state, region, score(space, map, truth, state, r)));
        }
    }
    out
}

/// The mean of the finite values, `None` when there are none.
pub fn mean(values: impl Iterator<Item = f64>) -> Option<f64> {
    let (mut s, mut n) = (0.0, 0usize);
    for v in values.filter(|v| v.is_finite()) {
        s += v;
        n += 1;
    }
    (n > 0).then(|| s / n as f64)
}
