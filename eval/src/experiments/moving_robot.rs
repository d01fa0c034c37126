//! `moving-robot`: the hallway head on a wheeled base driving into the chapter 4 fire test, to
//! the closet and back, mapping as it goes (the seed's section 5.2 recommendation).
//!
//! The data flow of one run reads top-down in [`run_moving`]: the drive (rapier3d) gives the
//! true trajectory, wheel odometry the believed one; every frame the moving head's cloud is
//! simulated per beam along the true trajectory and placed in the world four ways (stationary
//! head for comparison, deskewed by true poses, deskewed by odometry, one pose per frame), each
//! separated, fused with its LWIR pair, and accumulated over the traversal; every accumulated
//! map is scored against the exact truth of what its head has had in view so far.

use super::ch4::{find_lidar, find_pair, regions};
use crate::EvalError;
use crate::experiments::{Experiment, RunOptions, Scale};
use crate::figures::{Panel, Series, line_chart};
use crate::fusion_metrics::{Measure, StateScore, truth_states};
use crate::fusion_view::{compose_grid, slice_compare, slice_origin, with_metre_axes, write_rgb};
use crate::harness::{
    LwirFrame, LwirHead, MovingHead, Regions, STATES, Stages, clear_curve_of, fusion_for, lidar_frame,
    score_states,
};
use crate::output::ExperimentOutput;
use crate::recording::{Recorder, RecordingOptions, RigRecorder, beams_per_layer};
use crate::sensors_file::SensorsFile;
use pipeline::fusion::{
    EvidenceMap, Fusion, FusionSpace, LevelSpec, OutlierFilter, StateMap, ThresholdCurve, Variant,
    VoxelState, dempster, separate, transform_stereo,
};
use pipeline::motion::{Deskew, PoseStream, deskew};
use pipeline::{Point3, PointCloud};
use scenarios::experiments::{Ch4, Ch4RobotFile};
use sim::robot::{
    BaseSpec, Controller, DriveResult, DriveSpec, MotionLimits, OdometryModel, Trajectory,
    WaypointController, drive, odometry,
};
use std::time::Instant;

/// The `moving-robot` experiment.
pub struct MovingRobotExperiment;

/// How the head's returns reach the map: the four views compared.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum View {
    /// The head left on its tripod at the start (the chapter 4 rig).
    Stationary,
    /// On the robot, deskewed beam by beam with the true poses.
    TruePose,
    /// On the robot, deskewed beam by beam with the odometry poses.
    Odometry,
    /// On the robot, every return of a frame placed by the true pose at mid-frame.
    NoDeskew,
}

/// The views in table order.
pub const VIEWS: [View; 4] = [View::Stationary, View::TruePose, View::Odometry, View::NoDeskew];

impl View {
    /// Name in results.
    pub fn name(self) -> &'static str {
        match self {
            View::Stationary => "stationary",
            View::TruePose => "true_pose",
            View::Odometry => "odometry",
            View::NoDeskew => "no_deskew",
        }
    }
}

/// The maps made per view: LIDAR only and fused, each accumulated over the frames.
pub const SENSORS: [&str; 2] = ["lidar", "fused"];

/// One frame's scores of one accumulated map.
#[derive(Clone, Debug, PartialEq)]
pub struct TrackScore {
    /// Frame number (0-based from the robot's start).
    pub frame: usize,
    /// Mid-frame time, s.
    pub t_s: f64,
    /// The view.
    pub view: View,
    /// `lidar` or `fused`.
    pub sensor: &'static str,
    /// State and region scored, and the score.
    pub scores: Vec<(VoxelState, String, StateScore)>,
}

/// Everything a moving-robot run computed.
pub struct MovingRun {
    /// The drive.
    pub drive: DriveResult,
    /// The odometry's belief.
    pub odometry: Trajectory,
    /// Every map's scores per frame.
    pub scores: Vec<TrackScore>,
    /// The fusion space.
    pub space: FusionSpace,
    /// Final accumulated maps, by (view, sensor).
    pub maps: Vec<(View, &'static str, StateMap)>,
    /// Final truth of what the moving head had in view, and of the stationary head's.
    pub truth_moving: StateMap,
    /// Final truth of the stationary head's view.
    pub truth_stationary: StateMap,
    /// Per frame: mean distance between a return deskewed and placed with one pose, m.
    pub skew_m: Vec<f64>,
    /// Points of the moving head's clouds, all frames.
    pub points: usize,
    /// Stage timings (log only).
    pub timings: Stages,
}

/// The robot's drive of `r` from the base under the head at `start`.
fn drive_spec(r: &Ch4RobotFile, quick: bool, start: sim::RigidTransform) -> Result<DriveSpec, EvalError> {
    let ways = if quick {
        &r.quick_waypoints_m
    } else {
        &r.waypoints_m
    };
    let waypoints = ways.iter().map(|w| glam::DVec2::new(w[0], w[1])).collect();
    Ok(DriveSpec {
        base: BaseSpec::default(),
        limits: MotionLimits {
            max_speed_m_s: r.max_speed_m_s,
            max_accel_m_s2: r.max_accel_m_s2,
            max_yaw_rate_rad_s: r.max_yaw_rate_deg_s.to_radians(),
            max_yaw_accel_rad_s2: r.max_yaw_accel_deg_s2.to_radians(),
        },
        controller: Controller::Waypoints(WaypointController::new(waypoints, r.waypoint_tolerance_m)?),
        start,
        t_start_s: r.enter_time_s,
        max_duration_s: r.max_duration_s,
        dt_s: r.dt_s,
        sway: (r.gait_sway_m > 0.0).then_some(sim::robot::GaitSway {
            amplitude_m: r.gait_sway_m,
            step_hz: r.gait_sway_hz,
        }),
    })
}

/// The odometry model of `r`.
fn odometry_model(r: &Ch4RobotFile) -> OdometryModel {
    OdometryModel {
        scale_error: r.odometry_scale_error,
        heading_drift_rad_per_m: r.odometry_heading_drift_deg_per_m.to_radians(),
        distance_noise_m_per_sqrt_m: r.odometry_distance_noise_m_per_sqrt_m,
        heading_noise_rad_per_sqrt_m: r.odometry_heading_noise_deg_per_sqrt_m.to_radians(),
    }
}

/// Each voxel's state in either map: occupied where either is, else free where either is.
fn union(a: &mut StateMap, b: &StateMap) {
    for (la, lb) in a.levels.iter_mut().zip(&b.levels) {
        for (x, &y) in la.iter_mut().zip(lb) {
            *x = match (*x, y) {
                (VoxelState::Occupied, _) | (_, VoxelState::Occupied) => VoxelState::Occupied,
                (VoxelState::Free, _) | (_, VoxelState::Free) => VoxelState::Free,
                _ => VoxelState::Unknown,
            };
        }
    }
}

/// One view's cloud in the world with its separation and emitters, and its LWIR cloud.
struct ViewFrame {
    cloud: PointCloud,
    origins: Option<Vec<Point3<f64>>>,
    lwir: Option<pipeline::stereo::StereoCloud>,
}

/// Fuses one view's frame into its two accumulated maps, separating its cloud with `filter`
/// and `curve`.
fn accumulate(
    fusion: &Fusion,
    filter: &OutlierFilter,
    curve: &ThresholdCurve,
    view: ViewFrame,
    acc: &mut [Option<EvidenceMap>; 2],
) -> Result<(), EvalError> {
    let sep = separate(&view.cloud, filter, curve);
    let (low_origins, high_origins) = match &view.origins {
        Some(o) => (sep.low_of(o), sep.high_of(o)),
        None => (Vec::new(), Vec::new()),
    };
    let frame = pipeline::fusion::Frame {
        lidar_origin: view.cloud.origin,
        low: sep.low_points(&view.cloud),
        high: sep.high_points(&view.cloud),
        low_origins,
        high_origins,
        lwir: view.lwir,
    };
    let ff = pipeline::fusion::FrameFusion::new(fusion, &frame);
    let lidar = &ff.lidar().0;
    acc[0] = Some(match acc[0].take() {
        Some(previous) => previous.combine(lidar, dempster)?,
        None => lidar.clone(),
    });
    ff.fuse(Variant::DsAccumulated, &mut acc[1])?;
    Ok(())
}

/// Runs the moving robot through the hallway test of `ch4`.
/// With `record`, the traversal goes into an MCAP recording: `/tf` (the base's true pose at
/// every physics step), `/tf_static` (the head on `base_link`), each frame's cloud as the
/// driver reports it (LIDAR frame, beam times), the LWIR pair and its cloud, the accumulated
/// true-pose maps (LIDAR-only and fused, with their masses) and the truth seen so far.
pub fn run_moving(
    ch4: &Ch4,
    quick: bool,
    seed: u64,
    record: Option<&RecordingOptions>,
) -> Result<MovingRun, EvalError> {
    let mut stages = Stages::new();
    let h = &ch4.config.hallway;
    let Some(r) = &ch4.config.robot else {
        return Err(EvalError::Scene(
            "moving-robot: the configuration has no [robot] table".into(),
        ));
    };
    let scenario = &ch4.hallway;
    let world = &scenario.world;
    let lidar = find_lidar(scenario, &h.lidar, "hallway.lidar")?;
    let pair = find_pair(scenario, &h.stereo, "hallway.stereo")?;
    let cutoff = ch4.config.lwir.match_quality_cutoff;

    // 1. The drive and the odometry's belief.
    let start = MovingHead::base_under(lidar, r.floor_z_m);
    let head = MovingHead::new(world, lidar, pair, &ch4.config.lwir, cutoff, start, seed);
    let spec = drive_spec(r, quick, start)?;
    let drive_result = stages.time("robot drive", || drive(&world.geometry, &spec))?;
    let truth_path = &drive_result.trajectory;
    let believed = odometry(truth_path, &odometry_model(r), seed);
    let true_poses = truth_path.to_pose_stream()?;
    let believed_poses: PoseStream = believed.to_pose_stream()?;
    let mut recorder = record
        .map(|o| recorder_for(o, scenario, lidar, pair, &spec, &start))
        .transpose()?;

    // 2. The separation curve from the hallway's clear frames (the stationary rig), the fixed
    // fusion space, and the stationary head's truth.
    let fixed = fixed_space(ch4, r, lidar, seed, &mut stages)?;
    let stationary_head = LwirHead::new(world, pair, &ch4.config.lwir, cutoff, seed)?;

    // 3. Every frame of the traversal.
    let (t_enter, t_end) = truth_path.span();
    let frames = ((t_end - t_enter) / r.frame_s).ceil().max(1.0) as usize;
    let mut traversal = Traversal::new(&fixed);
    let mut skew_m = Vec::with_capacity(frames);
    let mut points = 0;
    let bar = crate::progress::bar(frames as u64, "moving robot frames");
    for k in 0..frames {
        let t0 = t_enter + k as f64 * r.frame_s;
        let t_mid = t0 + 0.5 * r.frame_s;
        let frame = (t0, r.frame_s, 1000 + k as u64);
        let rec = recorder.as_mut().map(|rec| (rec, lidar, pair));
        let (cloud_in_base, moving_lwir) = moving_frame(&head, truth_path, frame, rec, &mut stages)?;
        let stationary = stationary_frame(world, (lidar, &stationary_head), frame, seed, &mut stages)?;
        points += cloud_in_base.points.len();
        let (inputs, skew) = view_frames(
            stationary,
            &cloud_in_base,
            moving_lwir.cloud,
            [&true_poses, &believed_poses],
            [truth_path, &believed],
            t_mid,
            &mut stages,
        );
        skew_m.push(skew);
        traversal.fuse(inputs, &mut stages)?;
        let emitter = head.emitter_at(truth_path, t_mid);
        traversal.see(world, emitter, r.truth_max_range_m, &mut stages);
        if let Some(rec) = recorder.as_mut() {
            traversal.record(rec, t0 + r.frame_s)?;
        }
        traversal.score(k, t_mid, &mut stages);
        bar.inc(1);
    }
    bar.finish_and_clear();
    crate::experiments::finish_recording(recorder, "moving-robot")?;
    let maps = maps_of(&traversal.acc, &fixed.fusion);
    let (scores, truth_moving) = (traversal.scores, traversal.truth_moving);
    Ok(MovingRun {
        drive: drive_result,
        odometry: believed,
        scores,
        space: fixed.space,
        maps,
        truth_moving,
        truth_stationary: fixed.truth_stationary,
        skew_m,
        points,
        timings: stages,
    })
}

/// What the traversal builds up frame by frame: each view's accumulated masses (LIDAR and
/// LWIR), the truth the moving head has had in view so far, and the scores.
struct Traversal<'a> {
    fixed: &'a FixedSpace,
    acc: Vec<[Option<EvidenceMap>; 2]>,
    truth_moving: StateMap,
    scores: Vec<TrackScore>,
}

impl<'a> Traversal<'a> {
    /// Nothing fused or seen yet over `fixed`'s space.
    fn new(fixed: &'a FixedSpace) -> Self {
        Traversal {
            fixed,
            acc: VIEWS.iter().map(|_| [None, None]).collect(),
            truth_moving: StateMap::filled(&fixed.space, VoxelState::Unknown),
            scores: Vec::new(),
        }
    }

    /// Separates and fuses each view's input of a frame into that view's masses.
    fn fuse(&mut self, inputs: [ViewFrame; 4], stages: &mut Stages) -> Result<(), EvalError> {
        let f = self.fixed;
        stages.time("fusion", || -> Result<(), EvalError> {
            for (view, a) in inputs.into_iter().zip(self.acc.iter_mut()) {
                accumulate(&f.fusion, &f.filter, &f.curve, view, a)?;
            }
            Ok(())
        })
    }

    /// Adds to the truth seen so far what the moving head sees from `emitter` (within
    /// `max_range_m`).
    fn see(&mut self, world: &sim::World, emitter: Point3<f64>, max_range_m: f64, stages: &mut Stages) {
        let seen = stages.time("truth", || {
            truth_states(&world.geometry, &self.fixed.space, emitter, max_range_m, true)
        });
        union(&mut self.truth_moving, &seen);
    }

    /// Records the true-pose view's maps and the truth seen so far at time `t`.
    fn record(&self, rec: &mut RigRecorder, t: f64) -> Result<(), EvalError> {
        let f = self.fixed;
        record_maps(rec, &f.space, &f.fusion, &self.acc[1], &self.truth_moving, t)
    }

    /// Scores every view of frame `k` (middle `t_mid`) against its truth.
    fn score(&mut self, k: usize, t_mid: f64, stages: &mut Stages) {
        let f = self.fixed;
        let truths = [&f.truth_stationary, &self.truth_moving];
        let scores = stages.time("scoring", || {
            score_views(k, t_mid, &self.acc, truths, &f.space, &f.fusion, &f.regions)
        });
        self.scores.extend(scores);
    }
}

/// The moving head's frame `number` of `frame_s` from `t0` on `truth_path`: its cloud in the
/// base frame and its LWIR frame at the frame's middle, recorded when a recorder is given.
fn moving_frame(
    head: &MovingHead,
    truth_path: &Trajectory,
    (t0, frame_s, number): (f64, f64, u64),
    recorder: Option<(&mut RigRecorder, &sim::lidar::Lidar, &sim::StereoRig)>,
    stages: &mut Stages,
) -> Result<(PointCloud, LwirFrame), EvalError> {
    let cloud_in_base = stages.time("lidar simulation", || head.cloud(truth_path, t0, frame_s, number));
    let lwir = stages.time("lwir simulation + preprocessing", || {
        head.lwir(truth_path, t0 + 0.5 * frame_s, number)
    })?;
    if let Some((rec, lidar, pair)) = recorder {
        let frame = RecordedFrame {
            truth_path,
            t0,
            frame_s,
            cloud_in_base: &cloud_in_base,
            lwir: &lwir,
        };
        frame.record(rec, lidar, pair)?;
    }
    Ok((cloud_in_base, lwir))
}

/// The traversal's fixed fusion space with its separation (outlier filter and curve), its
/// scored regions, and the stationary head's truth.
struct FixedSpace {
    curve: ThresholdCurve,
    filter: OutlierFilter,
    space: FusionSpace,
    fusion: Fusion,
    regions: Regions,
    truth_stationary: StateMap,
}

/// The separation curve from the hallway's clear frames (the stationary rig), the fixed fusion
/// space of `[robot]`, and the exact truth seen from the stationary LIDAR.
fn fixed_space(
    ch4: &Ch4,
    r: &Ch4RobotFile,
    lidar: &sim::lidar::Lidar,
    seed: u64,
    stages: &mut Stages,
) -> Result<FixedSpace, EvalError> {
    let clear = stages.time("lidar simulation", || {
        super::ch4::clear_clouds(ch4, ch4.config.hallway.frames, seed)
    })?;
    let (_, curve) = stages.time("separation", || {
        clear_curve_of(&clear, &ch4.config.fusion.separation.curve_fit())
    })?;
    let space = FusionSpace::new(&[LevelSpec {
        voxel_size: r.voxel_m,
        lo: Point3::from(r.space_lo_m),
        hi: Point3::from(r.space_hi_m),
    }])?;
    let fusion = fusion_for(space.clone(), &ch4.config.fusion);
    let fixed_origin = Point3::from(lidar.origin_in_world());
    let world = &ch4.hallway.world;
    let truth_stationary = stages.time("truth", || {
        truth_states(&world.geometry, &space, fixed_origin, r.truth_max_range_m, true)
    });
    let h = &ch4.config.hallway;
    Ok(FixedSpace {
        curve,
        filter: ch4.config.fusion.separation.outlier_filter(),
        space,
        fusion,
        regions: regions(h.upper_slice_z_m, h.lower_slice_z_m),
        truth_stationary,
    })
}

/// The stationary head's frame `number` of `frame_s` from `t0`: the LIDAR's cloud and the LWIR
/// stereo cloud at the frame's middle.
fn stationary_frame(
    world: &sim::World,
    (lidar, head): (&sim::lidar::Lidar, &LwirHead),
    (t0, frame_s, number): (f64, f64, u64),
    seed: u64,
    stages: &mut Stages,
) -> Result<(PointCloud, pipeline::stereo::StereoCloud), EvalError> {
    let cloud = stages.time("lidar simulation", || {
        lidar_frame(world, lidar, t0, frame_s, number, seed)
    });
    let lwir = stages.time("lwir simulation + preprocessing", || {
        head.frame(world, t0 + 0.5 * frame_s, number)
    })?;
    Ok((cloud, lwir.cloud))
}

/// A frame's input to each view (`VIEWS`): the stationary head's cloud and LWIR cloud; the
/// moving head's cloud deskewed beam by beam by the true poses (`poses[0]`), by the
/// odometry's (`poses[1]`, with the LWIR cloud moved to where the believed pose puts the
/// camera), and placed at the frame's middle only; with the mean distance between the true
/// deskew and the mid-frame placement, m.
fn view_frames(
    stationary: (PointCloud, pipeline::stereo::StereoCloud),
    cloud_in_base: &PointCloud,
    moving_lwir: pipeline::stereo::StereoCloud,
    poses: [&PoseStream; 2],
    paths: [&Trajectory; 2],
    t_mid: f64,
    stages: &mut Stages,
) -> ([ViewFrame; 4], f64) {
    let (deskewed, believed_cloud, skewed) = stages.time("deskew", || {
        (
            deskew(cloud_in_base, poses[0], Deskew::PerBeam),
            deskew(cloud_in_base, poses[1], Deskew::PerBeam),
            deskew(cloud_in_base, poses[0], Deskew::Single(t_mid)),
        )
    });
    let skew = mean_distance(&deskewed.cloud, &skewed.cloud);
    // The odometry view sees its LWIR cloud where the believed pose puts the camera.
    let believed_from_true = paths[1].world_from_base(t_mid) * paths[0].world_from_base(t_mid).inverse();
    let lwir_believed = transform_stereo(&moving_lwir, &believed_from_true.to_isometry());
    let inputs = [
        ViewFrame {
            cloud: stationary.0,
            origins: None,
            lwir: Some(stationary.1),
        },
        ViewFrame {
            cloud: deskewed.cloud,
            origins: Some(deskewed.origins),
            lwir: Some(moving_lwir.clone()),
        },
        ViewFrame {
            cloud: believed_cloud.cloud,
            origins: Some(believed_cloud.origins),
            lwir: Some(lwir_believed),
        },
        ViewFrame {
            cloud: skewed.cloud,
            origins: Some(skewed.origins),
            lwir: Some(moving_lwir),
        },
    ];
    (inputs, skew)
}

/// The recording of the moving head: its two sensors, in the base's frame at the start.
fn recorder_for(
    options: &RecordingOptions,
    scenario: &scenarios::Scenario,
    lidar: &sim::lidar::Lidar,
    pair: &sim::StereoRig,
    spec: &DriveSpec,
    start: &sim::RigidTransform,
) -> Result<RigRecorder, EvalError> {
    let sensors = SensorsFile::of(scenario, spec.t_start_s)
        .restricted_to(&[&lidar.name], &[&pair.left.name, &pair.right.name]);
    let base_from_world = start.to_isometry().inverse();
    RigRecorder::new(
        Recorder::create(options)?,
        sensors,
        Some(base_from_world),
        spec.t_start_s,
    )
}

/// What one frame of the moving head sensed, for the recording.
struct RecordedFrame<'a> {
    truth_path: &'a Trajectory,
    t0: f64,
    frame_s: f64,
    cloud_in_base: &'a PointCloud,
    lwir: &'a LwirFrame,
}

impl RecordedFrame<'_> {
    /// Records the base's poses during the frame, the LIDAR's cloud, both cameras' counts and
    /// the stereo cloud.
    fn record(
        &self,
        rec: &mut RigRecorder,
        lidar: &sim::lidar::Lidar,
        pair: &sim::StereoRig,
    ) -> Result<(), EvalError> {
        let t_mid = self.t0 + 0.5 * self.frame_s;
        for (t, world_from_base) in self
            .truth_path
            .samples
            .iter()
            .filter(|(t, _)| *t >= self.t0 && *t < self.t0 + self.frame_s)
        {
            rec.base_pose(*t, &world_from_base.to_isometry())?;
        }
        rec.lidar(
            &lidar.name,
            self.cloud_in_base,
            self.t0,
            beams_per_layer(&lidar.model),
        )?;
        rec.camera_counts(&pair.left.name, &self.lwir.raw_left, t_mid)?;
        rec.camera_counts(&pair.right.name, &self.lwir.raw_right, t_mid)?;
        rec.stereo(&pair.name, &self.lwir.cloud, t_mid)
    }
}

/// Records the true-pose view's accumulated maps and the truth seen so far at `t`.
fn record_maps(
    rec: &mut RigRecorder,
    space: &FusionSpace,
    fusion: &Fusion,
    acc: &[Option<EvidenceMap>; 2],
    truth_moving: &StateMap,
    t: f64,
) -> Result<(), EvalError> {
    for (sensor, e) in SENSORS.iter().zip(acc) {
        if let Some(e) = e {
            rec.map(sensor, space, &e.states(&fusion.thresholds), Some(e), t)?;
        }
    }
    rec.truth(space, truth_moving, t)
}

/// Every view's and sensor's accumulated map of frame `k` scored: the stationary view against
/// the fixed head's truth (`truths[0]`), the moving views against what the moving head has had
/// in view so far (`truths[1]`).
fn score_views(
    k: usize,
    t_mid: f64,
    acc: &[[Option<EvidenceMap>; 2]],
    truths: [&StateMap; 2],
    space: &FusionSpace,
    fusion: &Fusion,
    regions: &Regions,
) -> Vec<TrackScore> {
    let mut scores = Vec::new();
    for (v, view) in VIEWS.iter().enumerate() {
        let truth = if *view == View::Stationary {
            truths[0]
        } else {
            truths[1]
        };
        for (s, sensor) in SENSORS.iter().enumerate() {
            if let Some(e) = &acc[v][s] {
                scores.push(TrackScore {
                    frame: k,
                    t_s: t_mid,
                    view: *view,
                    sensor,
                    scores: score_states(space, &e.states(&fusion.thresholds), truth, regions),
                });
            }
        }
    }
    scores
}

/// The final map of every view and sensor.
fn maps_of(acc: &[[Option<EvidenceMap>; 2]], fusion: &Fusion) -> Vec<(View, &'static str, StateMap)> {
    VIEWS
        .iter()
        .zip(acc)
        .flat_map(|(view, a)| {
            SENSORS
                .iter()
                .zip(a)
                .filter_map(|(sensor, e)| e.as_ref().map(|e| (*view, *sensor, e.states(&fusion.thresholds))))
        })
        .collect()
}

/// Mean distance between the same returns placed two ways, m.
fn mean_distance(a: &PointCloud, b: &PointCloud) -> f64 {
    let n = a.points.len().min(b.points.len());
    if n == 0 {
        return f64::NAN;
    }
    a.points
        .iter()
        .zip(&b.points)
        .map(|(p, q)| {
            (0..3)
                .map(|i| (p.position[i] - q.position[i]).powi(2))
                .sum::<f64>()
                .sqrt()
        })
        .sum::<f64>()
        / n as f64
}

impl Experiment for MovingRobotExperiment {
    fn id(&self) -> &'static str {
        "moving-robot"
    }

    fn description(&self) -> &'static str {
        "A wheeled robot carries the chapter 4 head into the hallway fire test and back: motion-distorted clouds, deskewing, odometry, maps accumulated over time (section 5.2)"
    }

    fn config_name(&self) -> Option<&'static str> {
        Some("ch4")
    }

    fn scene_keys(&self) -> Option<crate::experiments::SceneKeys> {
        Some(super::ch4::HALLWAY_SCENE)
    }

    fn records(&self) -> bool {
        true
    }

    fn run(&self, options: &RunOptions, out: &mut ExperimentOutput) -> Result<(), EvalError> {
        let started = Instant::now();
        let (text, file) = options.config_text(self)?;
        let mut ch4 = Ch4::from_toml(&text, &file)?;
        ch4.set_seed(options.seed);
        let record = options.record.map(|compression| RecordingOptions {
            path: out.path("recording.mcap"),
            compression,
        });
        let run = run_moving(&ch4, options.scale == Scale::Quick, options.seed, record.as_ref())?;
        let t = Instant::now();
        write_trajectory(&run, &ch4, out)?;
        write_scores_over_time(&run, out)?;
        write_final_slices(&run, &ch4, out)?;
        write_summary(&run, out);
        out.note(&notes(&run));
        let mut timings = run.timings;
        timings.add("figures and files", t.elapsed().as_secs_f64());
        timings.log("moving-robot", started);
        Ok(())
    }
}

/// The final score of a map (`view`, `sensor`) for `state` overall.
fn final_score(
    run: &MovingRun,
    view: View,
    sensor: &str,
    state: VoxelState,
    region: &str,
) -> Option<StateScore> {
    run.scores
        .iter()
        .rev()
        .find(|s| s.view == view && s.sensor == sensor)
        .and_then(|s| s.scores.iter().find(|(st, r, _)| *st == state && r == region))
        .map(|(_, _, s)| *s)
}

/// Yaw of a pose, deg.
fn yaw_deg(p: &sim::RigidTransform) -> f64 {
    sim::robot::yaw_of(p.rotation).to_degrees()
}

/// `trajectory.csv` and `trajectory.png`: the true path and the odometry's, every 0.1 s.
fn write_trajectory(run: &MovingRun, ch4: &Ch4, out: &mut ExperimentOutput) -> Result<(), EvalError> {
    let truth = &run.drive.trajectory;
    let (t0, t1) = truth.span();
    let n = ((t1 - t0) / 0.1).floor() as usize;
    let mut rows = Vec::with_capacity(n + 1);
    let (mut true_xy, mut odo_xy) = (Vec::new(), Vec::new());
    for k in 0..=n {
        let t = t0 + 0.1 * k as f64;
        let (a, b) = (truth.world_from_base(t), run.odometry.world_from_base(t));
        rows.push(vec![
            Some(t),
            Some(a.translation.x),
            Some(a.translation.y),
            Some(yaw_deg(&a)),
            Some(b.translation.x),
            Some(b.translation.y),
            Some(yaw_deg(&b)),
            Some((a.translation - b.translation).truncate().length()),
        ]);
        true_xy.push((a.translation.x, a.translation.y));
        odo_xy.push((b.translation.x, b.translation.y));
    }
    out.write_csv(
        "trajectory.csv",
        &[
            "t_s",
            "true_x_m",
            "true_y_m",
            "true_yaw_deg",
            "odometry_x_m",
            "odometry_y_m",
            "odometry_yaw_deg",
            "odometry_error_m",
        ],
        &rows,
    )?;
    let ways: Vec<(f64, f64)> = ch4
        .config
        .robot
        .as_ref()
        .map(|r| r.waypoints_m.iter().map(|w| (w[0], w[1])).collect())
        .unwrap_or_default();
    let error: Vec<(f64, f64)> = rows.iter().filter_map(|r| Some((r[0]?, r[7]?))).collect();
    line_chart(
        &out.path("trajectory.png"),
        &[
            Panel {
                title: "Robot path in the hallway (floor plan)".into(),
                x_label: "x (m)".into(),
                y_label: "y (m)".into(),
                series: vec![
                    Series {
                        name: "true (rapier3d)".into(),
                        points: true_xy,
                        color: 0,
                        ..Default::default()
                    },
                    Series {
                        name: "odometry".into(),
                        points: odo_xy,
                        color: 1,
                        ..Default::default()
                    },
                    Series {
                        name: "waypoints".into(),
                        points: ways,
                        color: 6,
                        markers: true,
                        thin: false,
                    },
                ],
                x_range: Some((-1.0, 5.0)),
                y_range: Some((-0.8, 0.8)),
                ..Default::default()
            },
            Panel {
                title: "Odometry position error".into(),
                x_label: "time (s)".into(),
                y_label: "error (m)".into(),
                series: vec![Series {
                    name: "|odometry - true|".into(),
                    points: error,
                    color: 1,
                    ..Default::default()
                }],
                ..Default::default()
            },
        ],
        1,
        2,
        (1400, 500),
    )
}

/// `map_scores.csv` and `accuracy_over_time.png`: every accumulated map's scores per frame.
fn write_scores_over_time(run: &MovingRun, out: &mut ExperimentOutput) -> Result<(), EvalError> {
    let mut rows = Vec::new();
    for s in &run.scores {
        for (state, region, sc) in &s.scores {
            rows.push(vec![
                s.frame.to_string(),
                format!("{:.3}", s.t_s),
                format!("{}.{}", s.view.name(), s.sensor),
                state.name().to_string(),
                region.clone(),
                format!("{:.5}", sc.accuracy),
                format!("{:.5}", sc.inaccuracy),
                sc.truth.to_string(),
            ]);
        }
    }
    out.write_text_csv(
        "map_scores.csv",
        &[
            "frame",
            "t_s",
            "map",
            "state",
            "region",
            "accuracy",
            "inaccuracy",
            "truth_voxels",
        ],
        &rows,
    )?;
    let mut panels = Vec::new();
    for state in STATES {
        for metric in Measure::ALL {
            let mut series = Vec::new();
            for (v, view) in VIEWS.iter().enumerate() {
                for (s, sensor) in SENSORS.iter().enumerate() {
                    let points = run
                        .scores
                        .iter()
                        .filter(|x| x.view == *view && x.sensor == *sensor)
                        .filter_map(|x| {
                            x.scores
                                .iter()
                                .find(|(st, r, _)| *st == state && r == "overall")
                                .map(|(_, _, sc)| (x.t_s, metric.of(sc)))
                        })
                        .collect();
                    series.push(Series {
                        name: format!("{} {}", view.name(), sensor),
                        points,
                        color: 2 * v + s,
                        markers: false,
                        thin: s == 0,
                    });
                }
            }
            panels.push(Panel {
                title: format!("{} {metric}, accumulated map (overall)", state.name()),
                x_label: "time (s)".into(),
                y_label: metric.name().into(),
                series,
                y_range: Some((0.0, 1.0)),
                ..Default::default()
            });
        }
    }
    line_chart(&out.path("accuracy_over_time.png"), &panels, 2, 2, (1500, 1000))
}

/// `final_slices.png`: the final fused maps of every view at the lower slice and at the LIDAR's
/// height, against the truth of their head's view.
fn write_final_slices(run: &MovingRun, ch4: &Ch4, out: &mut ExperimentOutput) -> Result<(), EvalError> {
    let h = &ch4.config.hallway;
    let mut cells = Vec::new();
    for (z, label) in [(h.lower_slice_z_m, "lower"), (h.upper_slice_z_m, "upper")] {
        for state in STATES {
            for (view, sensor, map) in run.maps.iter().filter(|(_, s, _)| *s == "fused") {
                let truth = if *view == View::Stationary {
                    &run.truth_stationary
                } else {
                    &run.truth_moving
                };
                cells.push((
                    format!("{} {sensor}, {label} {}", view.name(), state.name()),
                    with_metre_axes(
                        &slice_compare(&run.space, map, truth, state, z, 30.0),
                        slice_origin(&run.space),
                        30.0,
                    )?,
                ));
            }
        }
    }
    write_rgb(
        &out.path("final_slices.png"),
        &compose_grid(
            "Final accumulated fused maps: strong = indicated and true, pale = missed, black = false",
            &cells,
            4,
        )?,
    )
}

/// The odometry's position error in the floor plane at the end of the drive, m.
fn odometry_end_error(run: &MovingRun) -> Option<f64> {
    let (a, b) = (run.drive.trajectory.samples.last()?, run.odometry.samples.last()?);
    Some((a.1.translation - b.1.translation).truncate().length())
}

/// `summary.csv`.
fn write_summary(run: &MovingRun, out: &mut ExperimentOutput) {
    let d = &run.drive;
    let path = &d.trajectory;
    let (t0, t1) = path.span();
    let end_error = odometry_end_error(run);
    let s = &mut out.summary;
    s.push(
        "robot.path_length_m",
        Some(path.path_length_m()),
        None,
        "m",
        "true path in the floor plane",
    );
    s.push(
        "robot.collisions",
        Some(d.collisions as f64),
        None,
        "contacts",
        "starts of contact with the scene",
    );
    s.push(
        "robot.max_penetration_m",
        Some(d.max_penetration_m),
        None,
        "m",
        "deepest overlap with the scene while in contact",
    );
    s.push(
        "robot.drive_s",
        Some(t1 - t0),
        None,
        "s",
        "from entering to the stop at the last waypoint",
    );
    s.push(
        "robot.finished",
        Some(d.finished as u8 as f64),
        None,
        "flag",
        "1: the last waypoint was reached",
    );
    s.push(
        "robot.odometry_final_error_m",
        end_error,
        None,
        "m",
        "odometry position error at the end of the drive",
    );
    s.push(
        "deskew.mean_shift_m",
        crate::experiments::ch4::mean(run.skew_m.iter().copied()),
        None,
        "m",
        "mean distance between a return deskewed per beam and placed by the mid-frame pose",
    );
    s.push(
        "lidar.points",
        Some(run.points as f64),
        None,
        "returns",
        "moving head's returns, all frames",
    );
    for view in VIEWS {
        for sensor in SENSORS {
            for state in STATES {
                for metric in Measure::ALL {
                    let v = final_score(run, view, sensor, state, "overall").map(|x| metric.of(&x));
                    let prefix = if sensor == "fused" { "map" } else { "lidar" };
                    s.push(
                        &format!("{prefix}.{}.{metric}.final.{}", state.name(), view.name()),
                        v,
                        None,
                        "fraction",
                        &format!(
                            "accumulated {} map at the last frame, overall, against the truth of its head's view",
                            if sensor == "fused" { "fused (ds-accumulated)" } else { "LIDAR-only" }
                        ),
                    );
                }
            }
        }
    }
    for (tag, view) in [("on", View::TruePose), ("off", View::NoDeskew)] {
        for metric in Measure::ALL {
            let v = final_score(run, view, "fused", VoxelState::Occupied, "overall").map(|x| metric.of(&x));
            s.push(
                &format!("deskew.occupied.{metric}.{tag}"),
                v,
                None,
                "fraction",
                "final fused map, true poses, deskewed per beam (on) or one pose per frame (off)",
            );
        }
    }
}

/// `notes.md`: what the run shows, computed from its numbers.
fn notes(run: &MovingRun) -> String {
    let get = |view: View, sensor: &str, state: VoxelState| {
        final_score(run, view, sensor, state, "overall").unwrap_or_default()
    };
    let d = &run.drive;
    let mut s = format!(
        "The hallway head (spinning UTM-30LX-EW and A35 pair) rides a Pioneer 3-DX-sized base (rapier3d \
         rigid body among the scene's own parry3d shapes) from the rig into the dense phase of the chapter 4 \
         fire test: {:.2} m in {:.1} s, {} collision(s), deepest contact overlap {:.4} m. Every 1-s frame \
         (half a revolution of the mount) is simulated beam by beam along the true trajectory, then placed in \
         the world four ways and accumulated over the traversal with Dempster's rule. Each map is scored \
         against the exact truth of what its head has had in view so far (the stationary head: its one view).\n\n",
        d.trajectory.path_length_m(),
        d.trajectory.span().1 - d.trajectory.span().0,
        d.collisions,
        d.max_penetration_m,
    );
    s.push_str("| view | LIDAR occ. acc / inacc | fused occ. acc / inacc | LIDAR free acc / inacc | fused free acc / inacc |\n|---|---|---|---|---|\n");
    for view in VIEWS {
        let (lo, fo, lf, ff) = (
            get(view, "lidar", VoxelState::Occupied),
            get(view, "fused", VoxelState::Occupied),
            get(view, "lidar", VoxelState::Free),
            get(view, "fused", VoxelState::Free),
        );
        s.push_str(&format!(
            "| {} | {:.3} / {:.3} | {:.3} / {:.3} | {:.3} / {:.3} | {:.3} / {:.3} |\n",
            view.name(),
            lo.accuracy,
            lo.inaccuracy,
            fo.accuracy,
            fo.inaccuracy,
            lf.accuracy,
            lf.inaccuracy,
            ff.accuracy,
            ff.inaccuracy
        ));
    }
    let (on, off) = (
        get(View::TruePose, "fused", VoxelState::Occupied),
        get(View::NoDeskew, "fused", VoxelState::Occupied),
    );
    let shift = crate::experiments::ch4::mean(run.skew_m.iter().copied()).unwrap_or(f64::NAN);
    s.push_str(&format!(
        "\n- Deskewing: a return placed by the mid-frame pose lies {shift:.3} m on average from where its own beam \
         time puts it; the final fused occupied inaccuracy is {:.3} with deskewing and {:.3} without ({}).\n",
        on.inaccuracy,
        off.inaccuracy,
        if off.inaccuracy > on.inaccuracy {
            "deskewing removes false occupied voxels"
        } else {
            "deskewing does not lower it here"
        }
    ));
    let (t, o) = (
        get(View::TruePose, "fused", VoxelState::Occupied),
        get(View::Odometry, "fused", VoxelState::Occupied),
    );
    let err = odometry_end_error(run).unwrap_or(f64::NAN);
    s.push_str(&format!(
        "- Odometry: its position error reaches {err:.3} m at the end of the drive; the fused occupied accuracy is \
         {:.3} with true poses and {:.3} with odometry poses (inaccuracy {:.3} and {:.3}).\n",
        t.accuracy, o.accuracy, t.inaccuracy, o.inaccuracy
    ));
    let (l, f) = (
        get(View::TruePose, "lidar", VoxelState::Occupied),
        get(View::TruePose, "fused", VoxelState::Occupied),
    );
    s.push_str(&format!(
        "- LIDAR-only vs fused (true poses), occupied accuracy / inaccuracy: {:.3} / {:.3} against {:.3} / {:.3}.\n",
        l.accuracy, l.inaccuracy, f.accuracy, f.inaccuracy
    ));
    let (st, mv) = (
        get(View::Stationary, "fused", VoxelState::Free),
        get(View::TruePose, "fused", VoxelState::Free),
    );
    s.push_str(&format!(
        "- Stationary vs moving head, fused free accuracy: {:.3} (its own view) against {:.3} (the larger volume \
         the moving head saw); truth voxels scored: {} occupied / {} free (stationary), {} / {} (moving).\n\n\
         Not modelled: wheel slip on the floor, the legged gait of SAFFiR, localisation other than odometry \
         (no SLAM), motion blur of the microbolometer during its exposure (the pair takes the pose at mid-exposure).\n",
        st.accuracy,
        mv.accuracy,
        get(View::Stationary, "fused", VoxelState::Occupied).truth,
        st.truth,
        get(View::TruePose, "fused", VoxelState::Occupied).truth,
        mv.truth,
    ));
    s
}
