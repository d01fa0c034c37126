//! `ch4-hallway`: the hallway latex foam fire test of sections 4.3.2 and 4.4.1, simulated and
//! run through the whole chapter 4 pipeline.
//!
//! The data flow of one run reads top-down in [`run_hallway`]: the clear frames' clouds fit the
//! separation curve and give the seed's baseline; then every frame's cloud is simulated and
//! separated (the smoke percentage of figure 60), and every `fuse_every`-th frame also gets its
//! LWIR pair pre-processed, the sensor models, the fusion variants, and the scores against
//! exact truth and against the baseline.

use super::{REGIONS, STATES, clear_clouds, find_lidar, find_pair, mean, regions, test_frame};
use crate::EvalError;
use crate::experiments::{Experiment, RunOptions, Scale};
use crate::figures::{Panel, Series, line_chart};
use crate::fusion_metrics::{Measure, smoke_percentage};
use crate::fusion_view::{
    VIEW_SHADE_M, compose_grid, occupied_view, side_of_lidar, slice_compare, slice_origin,
    with_distance_scale, with_metre_axes, write_rgb,
};
use crate::harness::{
    Frame, FramePipeline, FrameResult, LidarResult, LwirHead, MapRequest, MapScore, PipelineSpec, Stages,
    clear_curve_of,
};
use crate::output::ExperimentOutput;
use crate::recording::{RigRecorder, beams_per_layer};
use crate::summary::format_decimals;
use pipeline::fusion::{Fusion, StateMap, ThresholdCurve, Variant, VoxelState};
use pipeline::{Point3, PointCloud, ReturnLabel};
use scenarios::experiments::{Ch4, Ch4HallwayFile};
use std::cell::RefCell;
use std::time::Instant;

/// The `ch4-hallway` experiment.
pub struct Ch4HallwayExperiment;

/// The sensors of the hallway experiment and the variant that makes each one's map.
pub const HALLWAY_SENSORS: [(&str, Variant); 3] = [
    ("lidar", Variant::LidarOnly),
    ("lwir", Variant::LwirOnly),
    ("fused", Variant::Ds),
];

/// The seed's figure numbers of the slice frames' views (figures 66-70), in frame order.
const SLICE_FIGURES: [u32; 5] = [66, 67, 68, 69, 70];

/// The seed's figures of the scores over the test: region, measure, figure number (71-76).
const SCORE_FIGURES: [(&str, Measure, u32); 6] = [
    (REGIONS[0], Measure::Accuracy, 71),
    (REGIONS[0], Measure::Inaccuracy, 72),
    (REGIONS[1], Measure::Accuracy, 73),
    (REGIONS[1], Measure::Inaccuracy, 74),
    (REGIONS[2], Measure::Accuracy, 75),
    (REGIONS[2], Measure::Inaccuracy, 76),
];

/// What a hallway run computes.
#[derive(Clone, Debug)]
pub struct HallwayOptions<'a> {
    /// Frames to simulate (1..=frames).
    pub frames: usize,
    /// Experiment seed.
    pub seed: u64,
    /// The maps made at each fused frame: (name in results, variant).
    pub variants: &'a [(&'a str, Variant)],
    /// Keep what the figures need (maps at the view and slice frames, point samples).
    pub keep_figures: bool,
    /// Record every frame (LIDAR cloud with its separation; at fused frames the LWIR pair, its
    /// cloud, the maps; the truth once) into this recording.
    pub recorder: Option<&'a RefCell<RigRecorder>>,
}

/// One LIDAR frame's separation.
#[derive(Clone, Debug, PartialEq)]
pub struct HallwayFrame {
    /// Frame number (1-based; frame k covers [frame_s (k - 1), frame_s k)).
    pub frame: usize,
    /// Start of the frame, s.
    pub t0_s: f64,
    /// Returns in the cloud (furthest per beam).
    pub points: usize,
    /// Smoke returns in the cloud (truth labels).
    pub smoke_returns: usize,
    /// Low-attenuation returns after separation.
    pub low: usize,
    /// Returns removed by the outlier filter.
    pub outliers: usize,
    /// Percentage of smoke returns among the low-attenuation returns (figure 60).
    pub smoke_pct: Option<f64>,
}

/// A fused frame: the maps' scores, and the maps when kept for figures.
#[derive(Clone, Debug)]
pub struct FusedFrame {
    /// Frame number.
    pub frame: usize,
    /// Phase of the test (`clear`, `dense`, `thinning`).
    pub phase: &'static str,
    /// Points of the LWIR cloud (after fill-in).
    pub lwir_points: usize,
    /// Scores of every map, state and region.
    pub scores: Vec<MapScore>,
    /// The maps by name, when kept.
    pub maps: Vec<(String, StateMap)>,
    /// The left LWIR camera's raw counts, kept with the maps (figure 62).
    pub lwir_left: Option<pipeline::Image<f32>>,
}

/// A frame's returns classified for the smoke-removal figure (figure 59).
#[derive(Clone, Debug)]
pub struct RemovalFrame {
    /// Frame number.
    pub frame: usize,
    /// (position, class): 0 kept surface, 1 kept smoke (not removed), 2 removed.
    pub points: Vec<(Point3<f64>, u8)>,
}

/// Sampled returns for the intensity-distance figure (figure 50).
#[derive(Clone, Debug, Default)]
pub struct IntensitySample {
    /// Panel: 0 clear, 1 smoke (all returns), 2 smoke after filtering (low-attenuation).
    pub panel: u8,
    /// Distance from the LIDAR, m.
    pub distance_m: f64,
    /// Intensity.
    pub intensity: f64,
    /// The return is smoke (truth label).
    pub smoke: bool,
}

/// Everything a hallway run computed.
pub struct HallwayRun {
    /// Every simulated frame.
    pub frames: Vec<HallwayFrame>,
    /// Every fused frame.
    pub fused: Vec<FusedFrame>,
    /// The separation curve fitted from the clear frames.
    pub curve: ThresholdCurve,
    /// The fusion space and models.
    pub fusion: Fusion,
    /// Exact truth states.
    pub truth: StateMap,
    /// The seed's baseline: LIDAR-only states of the clear frames together.
    pub baseline: StateMap,
    /// The LIDAR origin (world frame).
    pub lidar_origin: Point3<f64>,
    /// Figure 50 samples (when kept).
    pub intensity: Vec<IntensitySample>,
    /// The frame of figure 50's smoke panels.
    pub intensity_frame: Option<usize>,
    /// Figure 59 frames (when kept).
    pub removal: Vec<RemovalFrame>,
    /// Clear-frame returns near the two slice heights, for figure 59's boundary (when kept).
    pub removal_baseline: Vec<Point3<f64>>,
    /// Wall-clock seconds per stage (for the log, never for results).
    pub timings: Stages,
}

/// The phase of frame `k` given the dense range.
pub fn phase_of(k: usize, dense: [usize; 2]) -> &'static str {
    if k < dense[0] {
        "clear"
    } else if k <= dense[1] {
        "dense"
    } else {
        "thinning"
    }
}

/// Half the thickness of figure 59's slices, m (the seed's 0.1-m voxels).
const REMOVAL_BAND_M: f64 = 0.05;

/// The phases of the summary, `all` last.
pub const PHASES: [&str; 4] = ["clear", "dense", "thinning", "all"];

/// Runs the hallway test of `ch4` (sections 4.3.2, 4.4.1).
pub fn run_hallway(ch4: &Ch4, options: &HallwayOptions) -> Result<HallwayRun, EvalError> {
    let h = &ch4.config.hallway;
    let scenario = &ch4.hallway;
    let mut stages = Stages::new();
    let lidar_device = find_lidar(scenario, &h.lidar, "hallway.lidar")?;
    let pair = find_pair(scenario, &h.stereo, "hallway.stereo")?;
    let devices = (lidar_device, pair);
    let (frames, seed) = (options.frames.clamp(1, h.frames), options.seed);

    // 1. The clear frames: the separation curve (section 4.2.4.1), the seed's baseline and
    // exact truth, in the frame pipeline.
    let clear_clouds = stages.time("lidar simulation", || clear_clouds(ch4, frames, seed))?;
    let (union, curve) = stages.time("separation", || {
        clear_curve_of(&clear_clouds, &ch4.config.fusion.separation.curve_fit())
    })?;
    let origin = union.origin;
    let frame_pipeline = hallway_pipeline(ch4, devices, curve, origin, seed, &mut stages)?;
    let union_sep = frame_pipeline.separate(union, &mut stages);
    let frame_pipeline = frame_pipeline
        .with_baseline(&union_sep, &mut stages)?
        .with_masses(options.recorder.is_some());
    let mut samples = FigureSamples::default();
    if options.keep_figures {
        samples.clear_frames(&union_sep, [h.upper_slice_z_m, h.lower_slice_z_m]);
    }

    // 2. Every frame: cloud, separation, smoke percentage; every fuse_every-th: the whole
    // frame pipeline.
    let intensity_frame = intensity_frame_of(h, frames);
    let keep_maps: Vec<usize> = h.view_frames.iter().chain(&h.slice_frames).copied().collect();
    let maps: Vec<MapRequest> = options
        .variants
        .iter()
        .map(|(name, v)| MapRequest::variant(name, *v))
        .collect();
    let mut out_frames = Vec::with_capacity(frames);
    let mut fused_frames = Vec::new();
    let mut accumulated = None;
    let mut clear_cache = clear_clouds;
    let bar = crate::progress::bar(frames as u64, "ch4 hallway frames");
    for k in 1..=frames {
        let frame = test_frame(k, h.frame_s, k % h.fuse_every == 0);
        let lidar = match clear_cache.iter().position(|(f, _)| *f == k) {
            Some(i) => frame_pipeline.separate(clear_cache.swap_remove(i).1, &mut stages),
            None => frame_pipeline.lidar(&frame, &mut stages),
        };
        let cloud = &lidar.cloud;
        // Frames without a stereo pair are recorded here; fused ones after the pipeline.
        if let (Some(rec), None) = (options.recorder, frame.lwir_t_s) {
            rec.borrow_mut().lidar(
                &lidar_device.name,
                cloud,
                frame.lidar_t0_s,
                beams_per_layer(&lidar_device.model),
            )?;
        }
        out_frames.push(HallwayFrame::of(k, frame.lidar_t0_s, &lidar));
        if options.keep_figures {
            let removal = h.removal_frames.contains(&k);
            samples.frame(k, &lidar, Some(k) == intensity_frame, removal);
        }
        if frame.lwir_t_s.is_some() {
            let result = frame_pipeline.complete(lidar, &frame, &maps, &mut accumulated, &mut stages)?;
            if let Some(rec) = options.recorder {
                let (mut rec, first) = (rec.borrow_mut(), fused_frames.is_empty());
                record_fused(&mut rec, first, &frame_pipeline, devices, &frame, &result)?;
            }
            let keep = options.keep_figures && keep_maps.contains(&k);
            fused_frames.push(FusedFrame::of(k, h.dense_frames, result, keep));
        }
        bar.inc(1);
    }
    bar.finish_and_clear();
    let (curve, fusion, truth, baseline) = frame_pipeline.into_parts();
    let baseline = baseline.ok_or_else(|| EvalError::Usage("hallway: the baseline was not made".into()))?;
    Ok(HallwayRun {
        frames: out_frames,
        fused: fused_frames,
        curve,
        fusion,
        truth,
        baseline,
        lidar_origin: origin,
        intensity: samples.intensity,
        intensity_frame,
        removal: samples.removal,
        removal_baseline: samples.removal_baseline,
        timings: stages,
    })
}

/// Records a fused frame (its stereo pair, clouds and maps), after the exact truth map when it
/// is the `first`.
fn record_fused(
    rec: &mut RigRecorder,
    first: bool,
    frame_pipeline: &FramePipeline,
    (lidar_device, pair): (&sim::lidar::Lidar, &sim::StereoRig),
    frame: &Frame,
    result: &FrameResult,
) -> Result<(), EvalError> {
    let space = &frame_pipeline.fusion.space;
    if first {
        rec.truth(space, &frame_pipeline.truth, frame.lidar_t0_s)?;
    }
    rec.pipeline_frame(lidar_device, pair, frame, result, space)
}

/// What the figures keep of the frames: intensities (figure 50) and the removal frames with the
/// clear frames' boundary (figure 59).
#[derive(Default)]
struct FigureSamples {
    intensity: Vec<IntensitySample>,
    removal: Vec<RemovalFrame>,
    removal_baseline: Vec<Point3<f64>>,
}

impl FigureSamples {
    /// The clear frames' union: figure 50's clear panel and figure 59's boundary near each slice.
    fn clear_frames(&mut self, union: &LidarResult, slices_z_m: [f64; 2]) {
        sample_intensity(&union.cloud, None, 0, 3000, &mut self.intensity);
        for z in slices_z_m {
            self.removal_baseline.extend(low_points_near(union, z));
        }
    }

    /// Frame `k`: figure 50's smoke panels (all returns, then the low-attenuation ones) when
    /// `intensities`, and its returns for figure 59 when `removal`.
    fn frame(&mut self, k: usize, lidar: &LidarResult, intensities: bool, removal: bool) {
        if intensities {
            sample_intensity(&lidar.cloud, None, 1, 3000, &mut self.intensity);
            sample_intensity(
                &lidar.cloud,
                Some(&lidar.separation.low),
                2,
                3000,
                &mut self.intensity,
            );
        }
        if removal {
            self.removal.push(RemovalFrame::of(k, lidar));
        }
    }
}

/// The frame whose intensities figure 50 shows beside the clear ones: the second removal frame,
/// else the last dense frame the run reaches (`None` when the run ends before the smoke).
fn intensity_frame_of(h: &Ch4HallwayFile, frames: usize) -> Option<usize> {
    h.removal_frames
        .get(1)
        .copied()
        .filter(|&k| k <= frames)
        .or_else(|| (frames > h.dense_frames[0]).then_some(h.dense_frames[1].min(frames)))
}

impl FusedFrame {
    /// Fused frame `k`'s record from its pipeline result; its maps and left LWIR image only when
    /// `keep` (the figures' frames).
    fn of(k: usize, dense_frames: [usize; 2], result: FrameResult, keep: bool) -> Self {
        let lwir = result.lwir;
        FusedFrame {
            frame: k,
            phase: phase_of(k, dense_frames),
            lwir_points: lwir.as_ref().map_or(0, |l| l.valid),
            scores: result.scores,
            maps: if keep { result.maps } else { Vec::new() },
            lwir_left: if keep { lwir.map(|l| l.raw_left) } else { None },
        }
    }
}

/// The hallway test's frame pipeline: the chapter 4 head (spinning LIDAR, LWIR pair) with the
/// separation curve of the clear frames, over the fusion space about the LIDAR's origin.
fn hallway_pipeline<'a>(
    ch4: &'a Ch4,
    (lidar_device, pair): (&'a sim::lidar::Lidar, &'a sim::StereoRig),
    curve: ThresholdCurve,
    lidar_origin: Point3<f64>,
    seed: u64,
    stages: &mut Stages,
) -> Result<FramePipeline<'a>, EvalError> {
    let h = &ch4.config.hallway;
    let world = &ch4.hallway.world;
    let head = LwirHead::new(
        world,
        pair,
        &ch4.config.lwir,
        ch4.config.lwir.match_quality_cutoff,
        seed,
    )?;
    FramePipeline::new(
        PipelineSpec {
            world,
            lidar: lidar_device,
            head: Some(head),
            curve,
            fusion: &ch4.config.fusion,
            vertical_m: Some(h.vertical_m),
            truth_max_range_m: h.truth_max_range_m,
            regions: regions(h.upper_slice_z_m, h.lower_slice_z_m),
            seed,
            space_origin: None,
        },
        lidar_origin,
        stages,
    )
}

/// About 4000 evenly strided low-attenuation returns within the removal band of height `z`.
fn low_points_near(lidar: &LidarResult, z: f64) -> impl Iterator<Item = Point3<f64>> {
    let near: Vec<Point3<f64>> = lidar
        .cloud
        .points
        .iter()
        .zip(&lidar.separation.low)
        .filter(|(p, low)| **low && (p.position[2] - z).abs() <= REMOVAL_BAND_M)
        .map(|(p, _)| p.position)
        .collect();
    let stride = near.len().div_ceil(4000).max(1);
    near.into_iter().step_by(stride)
}

impl HallwayFrame {
    /// Frame `k`'s counts from its separated cloud.
    fn of(k: usize, t0_s: f64, lidar: &LidarResult) -> Self {
        let (cloud, sep) = (&lidar.cloud, &lidar.separation);
        HallwayFrame {
            frame: k,
            t0_s,
            points: cloud.points.len(),
            smoke_returns: cloud
                .points
                .iter()
                .filter(|p| p.label == ReturnLabel::Smoke)
                .count(),
            low: sep.low.iter().filter(|&&l| l).count(),
            outliers: sep.outlier.iter().filter(|&&o| o).count(),
            smoke_pct: smoke_percentage(cloud, sep),
        }
    }
}

impl RemovalFrame {
    /// Frame `k`'s returns classed for the smoke-removal figure: 0 kept surface, 1 kept smoke,
    /// 2 removed.
    fn of(k: usize, lidar: &LidarResult) -> Self {
        RemovalFrame {
            frame: k,
            points: lidar
                .cloud
                .points
                .iter()
                .zip(&lidar.separation.low)
                .map(|(p, &low)| {
                    let class = match (low, p.label == ReturnLabel::Smoke) {
                        (true, false) => 0,
                        (true, true) => 1,
                        (false, _) => 2,
                    };
                    (p.position, class)
                })
                .collect(),
        }
    }
}

/// Appends about `max` evenly strided returns of `cloud` (only where `keep` is true when given).
fn sample_intensity(
    cloud: &PointCloud,
    keep: Option<&[bool]>,
    panel: u8,
    max: usize,
    out: &mut Vec<IntensitySample>,
) {
    let selected: Vec<&pipeline::LidarPoint> = cloud
        .points
        .iter()
        .enumerate()
        .filter(|(i, _)| keep.is_none_or(|k| k[*i]))
        .map(|(_, p)| p)
        .collect();
    let stride = selected.len().div_ceil(max.max(1)).max(1);
    for p in selected.into_iter().step_by(stride) {
        let d: f64 = (0..3)
            .map(|a| (p.position[a] - cloud.origin[a]).powi(2))
            .sum::<f64>()
            .sqrt();
        out.push(IntensitySample {
            panel,
            distance_m: d,
            intensity: p.intensity as f64,
            smoke: p.label == ReturnLabel::Smoke,
        });
    }
}

/// The mean over the fused frames of `phase` (`all`: every fused frame) of one score.
pub fn phase_mean(
    run: &HallwayRun,
    map: &str,
    state: VoxelState,
    region: &str,
    phase: &str,
    pick: impl Fn(&MapScore) -> f64,
) -> Option<f64> {
    mean(
        run.fused
            .iter()
            .filter(|f| phase == "all" || f.phase == phase)
            .flat_map(|f| f.scores.iter())
            .filter(|s| s.map == map && s.state == state && s.region == region)
            .map(pick),
    )
}

impl Experiment for Ch4HallwayExperiment {
    fn id(&self) -> &'static str {
        "ch4-hallway"
    }

    fn description(&self) -> &'static str {
        "Hallway latex foam fire test: smoke separation, LWIR stereo, Dempster-Shafer fusion, scored per frame (section 4.4.1)"
    }

    fn config_name(&self) -> Option<&'static str> {
        Some("ch4")
    }

    fn scene_keys(&self) -> Option<crate::experiments::SceneKeys> {
        Some(super::HALLWAY_SCENE)
    }

    fn records(&self) -> bool {
        true
    }

    fn run(&self, options: &RunOptions, out: &mut ExperimentOutput) -> Result<(), EvalError> {
        let (text, file) = options.config_text(self)?;
        let mut ch4 = Ch4::from_toml(&text, &file)?;
        ch4.set_seed(options.seed);
        let h = &ch4.config.hallway;
        let frames = match options.scale {
            Scale::Quick => h.quick_frames,
            _ => h.frames,
        };
        let started = Instant::now();
        let recorder =
            crate::experiments::start_recording(options, out, &ch4.hallway, None, 0.0)?.map(RefCell::new);
        let run = run_hallway(
            &ch4,
            &HallwayOptions {
                frames,
                seed: options.seed,
                variants: &HALLWAY_SENSORS,
                keep_figures: true,
                recorder: recorder.as_ref(),
            },
        )?;
        crate::experiments::finish_recording(recorder.map(RefCell::into_inner), self.id())?;
        let t = Instant::now();
        write_hallway(&ch4, &run, options.seed, out)?;
        let mut timings = run.timings.clone();
        timings.add("figures and files", t.elapsed().as_secs_f64());
        timings.log("ch4-hallway", started);
        Ok(())
    }
}

/// Writes the hallway figures, CSVs, summary and notes: one call per figure or table.
fn write_hallway(
    ch4: &Ch4,
    run: &HallwayRun,
    seed: u64,
    out: &mut ExperimentOutput,
) -> Result<(), EvalError> {
    figure61_visual_images(ch4, run, seed, out)?;
    figure62_lwir_images(ch4, run, out)?;
    super::sensor_models::write_sensor_model_figures(&run.fusion.lidar, &run.fusion.lwir, out)?;
    figure50_intensity_distance(run, out)?;
    figure59_smoke_removal(ch4, run, out)?;
    figure60_smoke_percentage(run, out)?;
    figures63_65_occupied_views(ch4, run, out)?;
    figures66_70_slices(ch4, run, out)?;
    figures71_76_scores(run, out)?;
    summary(ch4, run, seed, out)?;
    Ok(())
}

/// Figure 61: the visual pair's left images at the slice frames (the times of figure 62),
/// exposed at mid-frame with the camera's own exposure and noise. Left out, with a note, when
/// the configuration names no visual pair or the scene has none by that name.
fn figure61_visual_images(
    ch4: &Ch4,
    run: &HallwayRun,
    seed: u64,
    out: &mut ExperimentOutput,
) -> Result<(), EvalError> {
    let h = &ch4.config.hallway;
    let Some(name) = &h.visual_pair else {
        return Ok(());
    };
    let pair = ch4.hallway.rig.stereo.iter().find(|p| &p.name == name);
    let visual = pair.and_then(|p| match p.left.params.kind {
        sim::camera::CameraKind::Visual(params) => Some((&p.left, params)),
        _ => None,
    });
    let Some((camera, params)) = visual else {
        out.note(&format!(
            "Figure 61 (visual images) is not drawn: the scene has no visual stereo pair '{name}' (hallway.visual_pair).\n"
        ));
        return Ok(());
    };
    let frames: Vec<&FusedFrame> = h
        .slice_frames
        .iter()
        .filter_map(|&k| run.fused.iter().find(|f| f.frame == k))
        .collect();
    if frames.is_empty() {
        return Ok(());
    }
    // The left camera alone, with the noise stream the pair's renderer gives it.
    let renderer = sim::camera::CameraRenderer::new(&ch4.hallway.world.geometry, camera);
    let sensor = sim::camera::VisualSensor::new(params, &camera.name, seed);
    let mut cells = Vec::with_capacity(frames.len());
    for f in frames {
        let frame = test_frame(f.frame, h.frame_s, true);
        let t = frame.lwir_t_s.unwrap_or(frame.lidar_t0_s);
        let Some(radiance) = renderer.visual_radiance(&ch4.hallway.world.at(t)) else {
            continue;
        };
        let left = sensor.expose(&radiance, frame.number, true);
        // Shown at half resolution (2 x 2 pixel means), which keeps the figure's file small.
        let (w, h) = (left.width() / 2, left.height() / 2);
        let rgb = image::RgbImage::from_fn(w as u32, h as u32, |col, row| {
            let (u, v) = (2 * row as usize, 2 * col as usize);
            let sum = [(0, 0), (0, 1), (1, 0), (1, 1)]
                .iter()
                .map(|(du, dv)| u32::from(left.get(u + du, v + dv)))
                .sum::<u32>();
            let mean = ((sum + 2) / 4) as u8;
            image::Rgb([mean, mean, mean])
        });
        cells.push((format!("frame {} ({}), t = {t:.0} s", f.frame, f.phase), rgb));
    }
    if cells.is_empty() {
        return Ok(());
    }
    write_rgb(
        &out.path("figure61_visual_images.png"),
        &compose_grid(
            &format!(
                "Visual images ({name} left camera, its own exposure; half resolution) during the latex foam test"
            ),
            &cells,
            cells.len().min(5),
        )?,
    )
}

/// Figure 62: the left LWIR camera's raw images at the slice frames, scaled together.
fn figure62_lwir_images(ch4: &Ch4, run: &HallwayRun, out: &mut ExperimentOutput) -> Result<(), EvalError> {
    let h = &ch4.config.hallway;
    let kept: Vec<(&FusedFrame, &pipeline::Image<f32>)> = h
        .slice_frames
        .iter()
        .filter_map(|&k| run.fused.iter().find(|f| f.frame == k))
        .filter_map(|f| f.lwir_left.as_ref().map(|i| (f, i)))
        .collect();
    if !kept.is_empty() {
        let images: Vec<&pipeline::Image<f32>> = kept.iter().map(|(_, i)| *i).collect();
        let cells: Vec<(String, image::RgbImage)> = kept
            .iter()
            .zip(crate::figures::linear_8bit(&images))
            .map(|((f, _), img)| (format!("frame {} ({})", f.frame, f.phase), img))
            .collect();
        write_rgb(
            &out.path("figure62_lwir_images.png"),
            &compose_grid(
                "Raw left LWIR images during the latex foam test, scaled linearly together to 8 bits",
                &cells,
                cells.len().min(5),
            )?,
        )?;
    }
    Ok(())
}

/// Figure 50: intensity against distance with the threshold curve.
fn figure50_intensity_distance(run: &HallwayRun, out: &mut ExperimentOutput) -> Result<(), EvalError> {
    let rows: Vec<Vec<Option<f64>>> = run
        .intensity
        .iter()
        .map(|s| {
            vec![
                Some(s.panel as f64),
                Some(s.distance_m),
                Some(s.intensity),
                Some(s.smoke as u8 as f64),
            ]
        })
        .collect();
    out.write_csv(
        "figure50_intensity_distance.csv",
        &[
            "panel (0 clear, 1 smoke, 2 smoke filtered)",
            "distance_m",
            "intensity",
            "smoke_return",
        ],
        &rows,
    )?;
    let max_d = run.intensity.iter().map(|s| s.distance_m).fold(1.0, f64::max);
    let curve: Vec<(f64, f64)> = (0..=200)
        .map(|i| {
            let d = max_d * i as f64 / 200.0;
            (d, run.curve.threshold(d))
        })
        .collect();
    out.write_csv(
        "figure50_threshold_curve.csv",
        &["distance_m", "threshold_intensity"],
        &curve
            .iter()
            .map(|&(d, t)| vec![Some(d), Some(t)])
            .collect::<Vec<_>>(),
    )?;
    let titles = [
        "(a) clear frames".to_string(),
        format!("(b) frame {}, smoke", run.intensity_frame.unwrap_or(0)),
        format!("(c) frame {}, filtered", run.intensity_frame.unwrap_or(0)),
    ];
    let panels: Vec<Panel> = (0..3u8)
        .filter(|&p| p == 0 || run.intensity_frame.is_some())
        .map(|p| {
            let pts = |smoke: bool| -> Vec<(f64, f64)> {
                run.intensity
                    .iter()
                    .filter(|s| s.panel == p && s.smoke == smoke)
                    .map(|s| (s.distance_m, s.intensity))
                    .collect()
            };
            Panel {
                x_log: false,
                y_log: false,
                title: titles[p as usize].clone(),
                x_label: "distance (m)".into(),
                y_label: "intensity".into(),
                series: vec![
                    Series {
                        name: "surface returns".into(),
                        points: pts(false),
                        color: 0,
                        markers: true,
                        thin: true,
                    },
                    Series {
                        name: "smoke returns".into(),
                        points: pts(true),
                        color: 1,
                        markers: true,
                        thin: true,
                    },
                    Series {
                        name: "threshold curve".into(),
                        points: curve.clone(),
                        color: 6,
                        markers: false,
                        thin: false,
                    },
                ],
                x_range: Some((0.0, max_d)),
                y_range: None,
            }
        })
        .collect();
    let n = panels.len();
    line_chart(
        &out.path("figure50_intensity_distance.png"),
        &panels,
        1,
        n,
        (520 * n as u32, 420),
    )?;
    Ok(())
}

/// Figure 59: smoke removal in the upper and lower slices.
fn figure59_smoke_removal(ch4: &Ch4, run: &HallwayRun, out: &mut ExperimentOutput) -> Result<(), EvalError> {
    let h = &ch4.config.hallway;
    let band = REMOVAL_BAND_M;
    let mut rows = Vec::new();
    let mut panels = Vec::new();
    let (x_range, y_range) = removal_extent(run, [h.upper_slice_z_m, h.lower_slice_z_m]);
    for (slice, z) in [("top", h.upper_slice_z_m), ("bottom", h.lower_slice_z_m)] {
        for r in &run.removal {
            let mut series: Vec<Series> = [
                "kept surface return",
                "smoke return not removed",
                "removed return",
                "clear-frame boundary",
            ]
            .iter()
            .enumerate()
            .map(|(i, name)| Series {
                name: (*name).into(),
                points: Vec::new(),
                color: [2, 6, 0, 3][i],
                markers: true,
                thin: true,
            })
            .collect();
            series[3].points = run
                .removal_baseline
                .iter()
                .filter(|p| (p[2] - z).abs() <= band)
                .map(|p| (p[0], p[1]))
                .collect();
            series.rotate_right(1);
            for &(p, class) in &r.points {
                if (p[2] - z).abs() <= band {
                    series[class as usize + 1].points.push((p[0], p[1]));
                    rows.push(vec![
                        Some(r.frame as f64),
                        Some(z),
                        Some(p[0]),
                        Some(p[1]),
                        Some(p[2]),
                        Some(class as f64),
                    ]);
                }
            }
            panels.push(Panel {
                x_log: false,
                y_log: false,
                title: format!("frame {}, {slice} (z = {z:.2} m)", r.frame),
                x_label: "x (m)".into(),
                y_label: "y (m)".into(),
                series,
                x_range,
                y_range,
            });
        }
    }
    out.write_csv(
        "figure59_smoke_removal.csv",
        &[
            "frame",
            "slice_z_m",
            "x_m",
            "y_m",
            "z_m",
            "class (0 kept surface, 1 kept smoke, 2 removed)",
        ],
        &rows,
    )?;
    if !run.removal.is_empty() {
        let cols = run.removal.len();
        line_chart(
            &out.path("figure59_smoke_removal.png"),
            &panels,
            2,
            cols,
            (480 * cols as u32, 760),
        )?;
    }
    Ok(())
}

/// A figure axis's fixed range, `None` for the default.
type AxisRange = Option<(f64, f64)>;

/// The x and y ranges of figure 59's panels: every return of the removal frames and the clear
/// boundary within the band of either slice height, padded by 0.1 m (`None` when there is none).
fn removal_extent(run: &HallwayRun, slices_z_m: [f64; 2]) -> (AxisRange, AxisRange) {
    let in_any_slice = |p: &Point3<f64>| slices_z_m.iter().any(|z| (p[2] - z).abs() <= REMOVAL_BAND_M);
    let extent = run
        .removal
        .iter()
        .flat_map(|r| r.points.iter().map(|(p, _)| p))
        .chain(&run.removal_baseline)
        .filter(|p| in_any_slice(p))
        .fold(
            [f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY],
            |e, p| [e[0].min(p[0]), e[1].max(p[0]), e[2].min(p[1]), e[3].max(p[1])],
        );
    if extent[0].is_finite() {
        (
            Some((extent[0] - 0.1, extent[1] + 0.1)),
            Some((extent[2] - 0.1, extent[3] + 0.1)),
        )
    } else {
        (None, None)
    }
}

/// Figure 60: the smoke percentage per frame.
fn figure60_smoke_percentage(run: &HallwayRun, out: &mut ExperimentOutput) -> Result<(), EvalError> {
    let rows: Vec<Vec<Option<f64>>> = run
        .frames
        .iter()
        .map(|f| {
            vec![
                Some(f.frame as f64),
                Some(f.t0_s),
                Some(f.points as f64),
                Some(f.smoke_returns as f64),
                Some(f.low as f64),
                Some(f.outliers as f64),
                f.smoke_pct,
            ]
        })
        .collect();
    out.write_csv(
        "figure60_smoke_percentage.csv",
        &[
            "frame",
            "t0_s",
            "returns",
            "smoke_returns",
            "low_attenuation",
            "outliers_removed",
            "smoke_pct_of_low",
        ],
        &rows,
    )?;
    line_chart(
        &out.path("figure60_smoke_percentage.png"),
        &[Panel {
            x_log: false,
            y_log: false,
            title: "Smoke returns left in the low-attenuation cloud".into(),
            x_label: "frame".into(),
            y_label: "smoke returns (% of low-attenuation cloud)".into(),
            series: vec![Series {
                name: "ours".into(),
                points: run
                    .frames
                    .iter()
                    .map(|f| (f.frame as f64, f.smoke_pct.unwrap_or(f64::NAN)))
                    .collect(),
                color: 0,
                markers: false,
                thin: false,
            }],
            x_range: Some((1.0, run.frames.len().max(2) as f64)),
            y_range: None,
        }],
        1,
        1,
        (800, 450),
    )?;
    Ok(())
}

/// Figures 63-65: occupied views.
fn figures63_65_occupied_views(
    ch4: &Ch4,
    run: &HallwayRun,
    out: &mut ExperimentOutput,
) -> Result<(), EvalError> {
    let h = &ch4.config.hallway;
    let space = &run.fusion.space;
    let v = &h.view;
    let eye = Point3::new(
        run.lidar_origin.x + v.eye_offset_m[0],
        run.lidar_origin.y + v.eye_offset_m[1],
        v.eye_height_m,
    );
    let view = |m: &StateMap| -> Result<image::RgbImage, EvalError> {
        let [width, height] = v.size_px;
        with_distance_scale(
            &occupied_view(space, m, eye, width, height, v.hfov_deg),
            VIEW_SHADE_M,
        )
    };
    write_rgb(
        &out.path("figure63_baseline_occupied_view.png"),
        &compose_grid(
            "Baseline occupied state (clear-frame LIDAR)",
            &[
                ("baseline".to_string(), view(&run.baseline)?),
                ("exact truth".to_string(), view(&run.truth)?),
            ],
            2,
        )?,
    )?;
    let side = side_of_lidar(v.eye_offset_m[0]);
    let mut view_rows = Vec::new();
    for (fig, title, frames) in [
        (
            "figure64_occupied_views",
            format!("Occupied voxels seen from {side}, up to the dense phase's end (lighter = closer)"),
            h.view_frames
                .iter()
                .filter(|&&k| k <= h.dense_frames[1])
                .collect::<Vec<_>>(),
        ),
        (
            "figure65_occupied_views",
            format!("Occupied voxels seen from {side}, as the smoke thins (lighter = closer)"),
            h.view_frames.iter().filter(|&&k| k > h.dense_frames[1]).collect(),
        ),
    ] {
        let mut cells = Vec::new();
        for &&k in &frames {
            let Some(f) = run.fused.iter().find(|f| f.frame == k && !f.maps.is_empty()) else {
                continue;
            };
            for (name, map) in &f.maps {
                cells.push((format!("frame {k}: {name}"), view(map)?));
                let s = f
                    .scores
                    .iter()
                    .find(|s| &s.map == name && s.state == VoxelState::Occupied && s.region == "overall");
                view_rows.push(vec![
                    k.to_string(),
                    name.clone(),
                    map.count(space, VoxelState::Occupied).to_string(),
                    s.map(|s| s.truth.matched.to_string()).unwrap_or_default(),
                    s.map(|s| s.truth.mismatched.to_string()).unwrap_or_default(),
                ]);
            }
        }
        if !cells.is_empty() {
            let cols = run.fused.iter().map(|f| f.maps.len()).max().unwrap_or(1).max(1);
            write_rgb(
                &out.path(&format!("{fig}.png")),
                &compose_grid(&title, &cells, cols)?,
            )?;
        }
    }
    out.write_text_csv(
        "figure64_65_occupied_views.csv",
        &[
            "frame",
            "map",
            "occupied_voxels",
            "occupied_matching_truth",
            "occupied_not_in_truth",
        ],
        &view_rows,
    )?;
    Ok(())
}

/// Figures 66-70: slice views against truth.
fn figures66_70_slices(ch4: &Ch4, run: &HallwayRun, out: &mut ExperimentOutput) -> Result<(), EvalError> {
    let h = &ch4.config.hallway;
    let space = &run.fusion.space;
    let mut slice_rows = Vec::new();
    for (n, &k) in h.slice_frames.iter().enumerate() {
        let Some(f) = run.fused.iter().find(|f| f.frame == k && !f.maps.is_empty()) else {
            continue;
        };
        let mut cells = Vec::new();
        for (slice, z) in [("upper", h.upper_slice_z_m), ("lower", h.lower_slice_z_m)] {
            for state in STATES {
                for (name, map) in &f.maps {
                    cells.push((
                        format!("{slice} {}: {name}", state.name()),
                        with_metre_axes(
                            &slice_compare(space, map, &run.truth, state, z, 24.0),
                            slice_origin(space),
                            24.0,
                        )?,
                    ));
                    if let Some(s) = f
                        .scores
                        .iter()
                        .find(|s| &s.map == name && s.state == state && s.region == slice)
                    {
                        slice_rows.push(vec![
                            k.to_string(),
                            slice.to_string(),
                            state.name().to_string(),
                            name.clone(),
                            s.truth.truth.to_string(),
                            s.truth.matched.to_string(),
                            s.truth.mismatched.to_string(),
                        ]);
                    }
                }
            }
        }
        // The seed's figures 66-70 are its five slice frames; further frames a user asks for
        // are drawn without a seed figure number.
        let fig = match SLICE_FIGURES.get(n) {
            Some(number) => format!("figure{number}_slices_frame{k}.png"),
            None => format!("slices_frame{k}.png"),
        };
        let cols = f.maps.len() * STATES.len();
        write_rgb(
            &out.path(&fig),
            &compose_grid(
                &format!(
                    "Frame {k} ({}): strong = indicated and true, pale = missed, black = false",
                    f.phase
                ),
                &cells,
                cols,
            )?,
        )?;
    }
    out.write_text_csv(
        "figure66_70_slices.csv",
        &[
            "frame",
            "slice",
            "state",
            "map",
            "truth_voxels",
            "indicated_true",
            "indicated_false",
        ],
        &slice_rows,
    )?;
    Ok(())
}

/// Figures 71-76 (scores per frame) and the per-frame table.
fn figures71_76_scores(run: &HallwayRun, out: &mut ExperimentOutput) -> Result<(), EvalError> {
    let mut rows = Vec::new();
    for f in &run.fused {
        for s in &f.scores {
            rows.push(vec![
                f.frame.to_string(),
                f.phase.to_string(),
                s.map.clone(),
                s.state.name().to_string(),
                s.region.to_string(),
                format!("{:.5}", s.truth.accuracy),
                format!("{:.5}", s.truth.inaccuracy),
                s.truth.truth.to_string(),
                s.truth.matched.to_string(),
                s.truth.mismatched.to_string(),
                s.baseline
                    .map(|b| format!("{:.5}", b.accuracy))
                    .unwrap_or_default(),
                s.baseline
                    .map(|b| format!("{:.5}", b.inaccuracy))
                    .unwrap_or_default(),
                s.baseline.map(|b| b.truth.to_string()).unwrap_or_default(),
            ]);
        }
    }
    out.write_text_csv(
        "frame_scores.csv",
        &[
            "frame",
            "phase",
            "map",
            "state",
            "region",
            "accuracy",
            "inaccuracy",
            "truth_voxels",
            "indicated_true",
            "indicated_false",
            "seed_protocol_accuracy",
            "seed_protocol_inaccuracy",
            "baseline_voxels",
        ],
        &rows,
    )?;
    for (region, metric, fig) in SCORE_FIGURES {
        let mut header = vec!["frame".to_string()];
        let mut csv_rows: Vec<Vec<Option<f64>>> =
            run.fused.iter().map(|f| vec![Some(f.frame as f64)]).collect();
        let mut panels = Vec::new();
        for state in STATES {
            let mut series = Vec::new();
            for (c, (sensor, _)) in HALLWAY_SENSORS.iter().enumerate() {
                header.push(format!("{}_{sensor}", state.name()));
                let mut points = Vec::new();
                for (row, f) in csv_rows.iter_mut().zip(&run.fused) {
                    let v = f
                        .scores
                        .iter()
                        .find(|s| s.map == *sensor && s.state == state && s.region == region)
                        .map(|s| metric.of(&s.truth));
                    row.push(v);
                    points.push((f.frame as f64, v.unwrap_or(f64::NAN)));
                }
                series.push(Series {
                    name: (*sensor).into(),
                    points,
                    color: c,
                    markers: false,
                    thin: false,
                });
            }
            panels.push(Panel {
                x_log: false,
                y_log: false,
                title: format!("{} {metric}, {region}", state.name()),
                x_label: "frame".into(),
                y_label: metric.name().into(),
                series,
                x_range: None,
                y_range: Some((0.0, 1.0)),
            });
        }
        let name = format!("figure{fig}_{metric}_{region}");
        let header_refs: Vec<&str> = header.iter().map(|s| s.as_str()).collect();
        out.write_csv(&format!("{name}.csv"), &header_refs, &csv_rows)?;
        line_chart(&out.path(&format!("{name}.png")), &panels, 1, 2, (1100, 420))?;
    }
    Ok(())
}

/// The summary: separation, mixed edge returns, phase means against truth and the seed's baseline, the dense frames, the notes.
fn summary(ch4: &Ch4, run: &HallwayRun, seed: u64, out: &mut ExperimentOutput) -> Result<(), EvalError> {
    let max_pct = run
        .frames
        .iter()
        .filter_map(|f| f.smoke_pct)
        .fold(None, |m: Option<f64>, v| Some(m.map_or(v, |m| m.max(v))));
    out.summary.push(
        "separation.smoke_pct_low_attenuation.max",
        max_pct,
        Some(0.4),
        "%",
        "largest share of smoke returns in a frame's low-attenuation cloud; seed: under 0.4% over the test (figure 60)",
    );
    push_mixed_edge_returns(ch4, seed, out)?;
    out.summary.push(
        "separation.smoke_pct_low_attenuation.mean",
        mean(run.frames.iter().filter_map(|f| f.smoke_pct)),
        None,
        "%",
        "mean over the frames",
    );
    push_wall_heating(ch4, run, out);
    push_map_scores(run, out);
    push_dense_frame_metrics(run, &mut out.summary);
    out.summary.push(
        "lwir.points.mean",
        mean(run.fused.iter().map(|f| f.lwir_points as f64)),
        None,
        "points",
        "LWIR cloud size per fused frame after fill-in",
    );
    out.note(&hallway_notes(ch4, run));
    Ok(())
}

/// Mixed edge returns (the beam's footprint across an edge): beams of a clear frame with
/// two or more hard-target echoes, before the furthest-return selection.
fn push_mixed_edge_returns(ch4: &Ch4, seed: u64, out: &mut ExperimentOutput) -> Result<(), EvalError> {
    let h = &ch4.config.hallway;
    let lidar = find_lidar(&ch4.hallway, &h.lidar, "hallway.lidar")?;
    let frame = 1u64;
    let first_scan = 0;
    let raw = lidar.cloud(
        &ch4.hallway.world,
        0.0,
        h.frame_s,
        first_scan,
        sim::rng::stream_seed(seed, frame, &lidar.name),
    );
    let mut per_beam: std::collections::BTreeMap<(u32, u32), usize> = Default::default();
    for p in &raw.points {
        let n = per_beam.entry((p.scan, p.beam)).or_default();
        if matches!(p.label, ReturnLabel::Surface(_)) {
            *n += 1;
        }
    }
    let beams = per_beam.len().max(1);
    let mixed = per_beam.values().filter(|&&n| n >= 2).count();
    out.summary.push(
        "separation.mixed_edge_returns_pct",
        Some(100.0 * mixed as f64 / beams as f64),
        None,
        "%",
        &format!(
            "share of the beams with a return in the first (clear) frame that return two or more hard-target echoes \
             (a footprint across an edge; {} sub-rays per beam), before the furthest return is kept",
            lidar.model.sub_rays
        ),
    );
    Ok(())
}

/// How far the surfaces warmed over the test (1-D conduction, sim::thermal): the LWIR
/// cameras see this as the walls' contrast. The largest rise over the frames' ends.
fn push_wall_heating(ch4: &Ch4, run: &HallwayRun, out: &mut ExperimentOutput) {
    let h = &ch4.config.hallway;
    let axis = glam::DVec3::new(2.0, 0.0, 1.3);
    for (metric, to, what) in [
        (
            "hallway.upper_wall.temperature_rise_k.max",
            glam::DVec3::new(2.0, -0.75, 2.2),
            "the right wall 2.2 m up",
        ),
        (
            "hallway.lower_wall.temperature_rise_k.max",
            glam::DVec3::new(2.0, -0.75, 0.8),
            "the right wall 0.8 m up",
        ),
    ] {
        let rise = (1..=run.frames.len())
            .filter_map(|k| {
                crate::experiments::ch2::wall_heating::temperature_rise(
                    &ch4.hallway,
                    axis,
                    to,
                    0.0,
                    k as f64 * h.frame_s,
                )
            })
            .fold(None, |m: Option<f64>, v| Some(m.map_or(v, |m| m.max(v))));
        out.summary.push(
            metric,
            rise,
            None,
            "K",
            &format!(
                "largest surface temperature rise of {what}, 2 m into the hallway, over the frames' ends (0 to {:.0} s)",
                run.frames.len() as f64 * h.frame_s
            ),
        );
    }
}

/// Every map's mean score per state, region, measure and phase against exact truth, and the
/// overall ones against the seed's baseline.
fn push_map_scores(run: &HallwayRun, out: &mut ExperimentOutput) {
    for state in STATES {
        for region in REGIONS {
            for (sensor, _) in HALLWAY_SENSORS {
                for metric in Measure::ALL {
                    for phase in PHASES {
                        let name = format!("{}.{region}.{sensor}.{metric}.{phase}", state.name());
                        let ours = phase_mean(run, sensor, state, region, phase, |s| metric.of(&s.truth));
                        let (seed, note) = seed_claim(&name);
                        out.summary.push(&name, ours, seed, "fraction", note);
                    }
                }
            }
        }
    }
    for state in STATES {
        for (sensor, _) in HALLWAY_SENSORS {
            for metric in Measure::ALL {
                for phase in PHASES {
                    let name = format!("seed_protocol.{}.overall.{sensor}.{metric}.{phase}", state.name());
                    let ours = phase_mean(run, sensor, state, "overall", phase, |s| {
                        s.baseline.map_or(f64::NAN, |b| metric.of(&b))
                    });
                    out.summary.push(
                        &name,
                        ours,
                        None,
                        "fraction",
                        "scored against the thresholded clear-frame LIDAR, as the seed did",
                    );
                }
            }
        }
    }
}

/// A fused frame's accuracy of one map, state and region against exact truth.
fn frame_accuracy(f: &FusedFrame, map: &str, state: VoxelState, region: &str) -> Option<f64> {
    f.scores
        .iter()
        .find(|s| s.map == map && s.state == state && s.region == region)
        .map(|s| s.truth.accuracy)
}

/// Per-frame metrics of the dense phase that phase means hide: the LIDAR's worst occupied frame,
/// and the fused upper free accuracy in the frames where the LIDAR sees no upper free space
/// (accuracy under the scorecard's similarity margin, [`crate::scorecard::SIMILAR`]).
fn push_dense_frame_metrics(run: &HallwayRun, summary: &mut crate::Summary) {
    let dense: Vec<&FusedFrame> = run.fused.iter().filter(|f| f.phase == "dense").collect();
    let worst = dense
        .iter()
        .filter_map(|f| frame_accuracy(f, "lidar", VoxelState::Occupied, "overall"))
        .fold(None, |m: Option<f64>, v| Some(m.map_or(v, |m| m.min(v))));
    summary.push(
        "occupied.overall.lidar.accuracy.dense_min",
        worst,
        None,
        "fraction",
        "the LIDAR's lowest occupied accuracy over the dense phase's fused frames (seed: no occupied state information for some dense scenes, section 4.5)",
    );
    let blind: Vec<&&FusedFrame> = dense
        .iter()
        .filter(|f| {
            frame_accuracy(f, "lidar", VoxelState::Free, "upper")
                .is_some_and(|a| a < crate::scorecard::SIMILAR)
        })
        .collect();
    summary.push(
        "free.upper.lidar_blind_frames.dense",
        Some(blind.len() as f64),
        None,
        "frames",
        &format!(
            "dense fused frames in which the LIDAR's upper free accuracy is under {} (the seed's 'LIDAR accuracy was 0%')",
            crate::scorecard::SIMILAR
        ),
    );
    summary.push(
        "free.upper.fused.accuracy.dense_lidar_blind",
        mean(
            blind
                .iter()
                .filter_map(|f| frame_accuracy(f, "fused", VoxelState::Free, "upper")),
        ),
        None,
        "fraction",
        "mean fused upper free accuracy over those frames (seed: more than 0.4 when the LIDAR's was 0, section 4.5)",
    );
}

/// The seed's number for a metric where the seed states one, with its source.
fn seed_claim(metric: &str) -> (Option<f64>, &'static str) {
    match metric {
        "free.upper.fused.accuracy.dense" => (
            Some(0.4),
            "seed: above 0.4 in the upper slice once the smoke is in view (figure 73b)",
        ),
        "free.upper.lidar.accuracy.dense" => (Some(0.0), "seed: 0 once the smoke is in view (figure 73b)"),
        _ => (None, "mean over the phase's fused frames, against exact truth"),
    }
}

/// The generated comparison of the run with the seed's claims (section 4.4.1).
fn hallway_notes(ch4: &Ch4, run: &HallwayRun) -> String {
    let mut s = notes_protocol(ch4, run);
    let max_pct = run.frames.iter().filter_map(|f| f.smoke_pct).fold(0.0, f64::max);
    s.push_str(&format!(
        "The verdicts on these numbers are the scorecard's (REPORT.md, `scorecard.csv`), which weighs accuracy \
         and inaccuracy both; each line names its claim. Values are accuracy / inaccuracy.\n\n\
         - Separation: at most {max_pct:.3}% of a frame's low-attenuation returns were smoke (seed: under 0.4%; \
         `ch4.separation_under_0_4pct`).\n"
    ));
    let occ = VoxelState::Occupied;
    let free = VoxelState::Free;
    let both = |sensor: &str, state: VoxelState, region: &str, phase: &str| {
        accuracy_and_inaccuracy(run, sensor, state, region, phase)
    };
    s.push_str(&format!(
        "- Clear air, occupied (overall): LIDAR {}, LWIR {}, fused {}. Seed: LIDAR best, fused within 5% below it, \
         LWIR far lower (`ch4.clear_lidar_best_occupied_fused_within_5pct`).\n",
        both("lidar", occ, "overall", "clear"),
        both("lwir", occ, "overall", "clear"),
        both("fused", occ, "overall", "clear"),
    ));
    for (state, label, claim) in [
        (occ, "occupied", "ch4.dense_fused_better_occupied"),
        (free, "free", "ch4.free_fused_better_in_smoke"),
    ] {
        s.push_str(&format!(
            "- Dense smoke, {label} (overall): LIDAR {}, LWIR {}, fused {}. Seed: fused better than either sensor, \
             inaccuracy similar (`{claim}`).\n",
            both("lidar", state, "overall", "dense"),
            both("lwir", state, "overall", "dense"),
            both("fused", state, "overall", "dense"),
        ));
    }
    s.push_str(&format!(
        "- Dense smoke, free space in the upper slice: LIDAR {}, fused {} (seed: LIDAR 0, fused above 0.4; \
         `ch4.upper_free_over_0_4_when_lidar_0`).\n",
        both("lidar", free, "upper", "dense"),
        both("fused", free, "upper", "dense"),
    ));
    s.push_str(&notes_upper_free_per_frame(run));
    s.push_str(&format!(
        "- Thinning smoke, occupied (overall): LIDAR {}, fused {}; upper slice: LIDAR {}, fused {}; lower slice: \
         LIDAR {}, fused {} (seed: fused above the LIDAR overall and upstairs, below it downstairs; \
         `ch4.thinning_fused_better_overall_and_upper`).\n",
        both("lidar", occ, "overall", "thinning"),
        both("fused", occ, "overall", "thinning"),
        both("lidar", occ, "upper", "thinning"),
        both("fused", occ, "upper", "thinning"),
        both("lidar", occ, "lower", "thinning"),
        both("fused", occ, "lower", "thinning"),
    ));
    s.push_str(
        "\nWhere ours differs, the likely reasons: the smoke histories of this test are assumed (the seed gives \
         no visibility data for it; see `timelines/ch4_hallway_*.csv`), our truth is exact geometry where the \
         seed's baseline is the clear-frame LIDAR (compare the `seed_protocol.*` rows), and the LWIR sensor \
         model's constants are ours (algorithm 3 leaves them open).\n",
    );
    s
}

/// `accuracy / inaccuracy` of one map, state and region, averaged over a phase's fused frames.
fn accuracy_and_inaccuracy(
    run: &HallwayRun,
    sensor: &str,
    state: VoxelState,
    region: &str,
    phase: &str,
) -> String {
    let accuracy = phase_mean(run, sensor, state, region, phase, |s| s.truth.accuracy);
    let inaccuracy = phase_mean(run, sensor, state, region, phase, |s| s.truth.inaccuracy);
    format!(
        "{} / {}",
        format_decimals(accuracy, 3),
        format_decimals(inaccuracy, 3)
    )
}

/// The notes' first paragraph: frames, phases and how the maps are scored.
fn notes_protocol(ch4: &Ch4, run: &HallwayRun) -> String {
    let h = &ch4.config.hallway;
    format!(
        "Simulated {} frames of {} s ({} s of sensor time); fusion on every {}th frame ({} fused frames). \
         Phases: clear = fused frames before {}, dense = {}-{}, thinning = after. Accuracy and inaccuracy \
         are fractions of the truth voxels of the state (exact truth from the scene geometry, seen from \
         the LIDAR); `seed_protocol.*` scores the same maps against the thresholded clear-frame LIDAR \
         as the seed did. The LWIR pair is rendered and pre-processed at the fused frames only.\n\n",
        run.frames.len(),
        h.frame_s,
        run.frames.len() as f64 * h.frame_s,
        h.fuse_every,
        run.fused.len(),
        h.dense_frames[0],
        h.dense_frames[0],
        h.dense_frames[1],
    )
}

/// The upper slice's free accuracy frame by frame in dense smoke, and why the fused map gains.
fn notes_upper_free_per_frame(run: &HallwayRun) -> String {
    let free = VoxelState::Free;
    let per_frame = |sensor: &str| -> String {
        run.fused
            .iter()
            .filter(|f| f.phase == "dense")
            .filter_map(|f| {
                f.scores
                    .iter()
                    .find(|s| s.map == sensor && s.state == free && s.region == "upper")
                    .map(|s| format!("{}: {:.3}", f.frame, s.truth.accuracy))
            })
            .collect::<Vec<_>>()
            .join(", ")
    };
    let seed_protocol = phase_mean(run, "fused", free, "upper", "dense", |s| {
        s.baseline.map_or(f64::NAN, |b| b.accuracy)
    });
    format!(
        "  Per dense frame (frame: accuracy), LIDAR {}; LWIR {}; fused {}. The LIDAR's phase mean comes from the \
         frames before the layer has come down past it (its returns still clear the upper voxels); it has no \
         upper free space once the layer is down, as in the seed. The fused gain over the LIDAR is the LWIR's, whose free evidence lies \
         along the rays from the cameras (0.57 m high) to its points, so it reaches the upper slice only \
         near points on the ceiling and the tops of the walls. Against the seed's own baseline (the clear-frame \
         LIDAR map, which itself holds only the upper free space the LIDAR saw) the fused upper free accuracy \
         in dense smoke is {}.\n",
        per_frame("lidar"),
        per_frame("lwir"),
        per_frame("fused"),
        format_decimals(seed_protocol, 3),
    )
}
