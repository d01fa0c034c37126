//! A rig's recording: the sensors' transforms on `/tf_static`, the moving base on `/tf`, and
//! each sensor's data and the pipeline's products on topics named after them.
//!
//! Frames: `world` (the scenario's), `base_link` (a moving base), a LIDAR's frame named after
//! it (its frame at spin angle 0), a camera's optical frame `<camera>_optical` (z forward, x
//! right, y down). Topics: `/<lidar>/points`, `/<camera>/image_raw` and `/<camera>/camera_info`,
//! `/<camera>/truth_depth`, `/<pair>/points` (the stereo cloud), `/map/<name>` (a fused map),
//! `/truth/map` (exact truth of the fusion space).

use super::convert;
use super::ros2::TfMessage;
use super::writer::{Recorder, RecordingSummary};
use crate::EvalError;
use crate::sensors_file::SensorsFile;
use nalgebra::Isometry3;
use pipeline::PointCloud;
use pipeline::fusion::{EvidenceMap, FusionSpace, StateMap};
use pipeline::stereo::StereoCloud;

/// The world frame.
pub const WORLD: &str = "world";
/// A moving platform's base frame.
pub const BASE_LINK: &str = "base_link";

/// A camera's optical frame id.
pub fn camera_frame(camera: &str) -> String {
    format!("{camera}_optical")
}

/// A LIDAR's points topic.
pub fn lidar_topic(lidar: &str) -> String {
    format!("/{lidar}/points")
}

/// A camera's image topic.
pub fn image_topic(camera: &str) -> String {
    format!("/{camera}/image_raw")
}

/// A stereo pair's cloud topic.
pub fn stereo_topic(pair: &str) -> String {
    format!("/{pair}/points")
}

/// A fused map's topic.
pub fn map_topic(map: &str) -> String {
    format!("/map/{map}")
}

/// Beams per layer of a LIDAR with several layers (its points carry a `ring`), none for a
/// single-layer device.
pub fn beams_per_layer(model: &sim::lidar::LidarModel) -> Option<usize> {
    (model.layers_deg.len() > 1).then(|| model.azimuths().len())
}

/// The exact truth map's topic.
pub const TRUTH_TOPIC: &str = "/truth/map";

/// A recording of a rig's sensors (their poses from a [`SensorsFile`]), mounted in the world or
/// on a moving base.
pub struct RigRecorder {
    recorder: Recorder,
    sensors: SensorsFile,
    /// The sensors' parent frame (`world` or `base_link`) from the world, at mounting.
    parent_from_world: Isometry3<f64>,
    moving: bool,
}

impl std::fmt::Debug for RigRecorder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RigRecorder")
            .field("path", &self.recorder.path())
            .finish_non_exhaustive()
    }
}

impl RigRecorder {
    /// Starts recording `sensors`; with `base_from_world`, the rig rides a moving base
    /// (`base_link`) whose pose at mounting that is; otherwise the sensors are fixed in the world.
    /// Writes `/tf_static` (parent from every LIDAR and camera frame) at `t_s`.
    pub fn new(
        recorder: Recorder,
        sensors: SensorsFile,
        base_from_world: Option<Isometry3<f64>>,
        t_s: f64,
    ) -> Result<Self, EvalError> {
        let (parent, parent_from_world) = match base_from_world {
            Some(b) => (BASE_LINK, b),
            None => (WORLD, Isometry3::identity()),
        };
        let mut rig = Self {
            recorder,
            sensors,
            parent_from_world,
            moving: base_from_world.is_some(),
        };
        let mut transforms = Vec::new();
        for l in &rig.sensors.lidars {
            let world_from_lidar = pipeline::fusion::isometry_from_matrix(l.world_from_lidar)?;
            transforms.push(convert::transform(
                parent,
                &l.name,
                &(parent_from_world * world_from_lidar),
                t_s,
            ));
        }
        for c in &rig.sensors.cameras {
            let world_from_camera = c.world_from_camera()?;
            transforms.push(convert::transform(
                parent,
                &camera_frame(&c.name),
                &(parent_from_world * world_from_camera),
                t_s,
            ));
        }
        rig.recorder.write("/tf_static", t_s, &TfMessage { transforms })?;
        Ok(rig)
    }

    /// `parent_from_lidar` of LIDAR `name`.
    fn parent_from_lidar(&self, name: &str) -> Result<Isometry3<f64>, EvalError> {
        let l = self
            .sensors
            .lidars
            .iter()
            .find(|l| l.name == name)
            .ok_or_else(|| EvalError::Usage(format!("recording: no LIDAR '{name}' in the rig")))?;
        Ok(self.parent_from_world * pipeline::fusion::isometry_from_matrix(l.world_from_lidar)?)
    }

    /// The moving base's pose (`world_from_base`) at `t_s` on `/tf`.
    pub fn base_pose(&mut self, t_s: f64, world_from_base: &Isometry3<f64>) -> Result<(), EvalError> {
        let transforms = vec![convert::transform(WORLD, BASE_LINK, world_from_base, t_s)];
        self.recorder.write("/tf", t_s, &TfMessage { transforms })
    }

    /// LIDAR `name`'s cloud of points in the rig's parent frame (the world, or the base as a
    /// moving driver reports it), stamped at its start `t0_s`, in the LIDAR's own frame; on a
    /// moving base each point carries its beam time.
    pub fn lidar(
        &mut self,
        name: &str,
        cloud_in_parent: &PointCloud,
        t0_s: f64,
        beams_per_layer: Option<usize>,
    ) -> Result<(), EvalError> {
        let lidar_from_parent = self.parent_from_lidar(name)?.inverse();
        let moving = self.moving;
        let msg = convert::lidar_cloud(
            cloud_in_parent,
            &lidar_from_parent,
            t0_s,
            name,
            beams_per_layer,
            moving,
        );
        self.recorder.write(&lidar_topic(name), t0_s, &msg)
    }

    /// Camera `name`'s raw counts at `t_s` (`mono16`) with its `CameraInfo`.
    pub fn camera_counts(
        &mut self,
        name: &str,
        counts: &pipeline::Image<f32>,
        t_s: f64,
    ) -> Result<(), EvalError> {
        let frame = camera_frame(name);
        self.recorder.write(
            &image_topic(name),
            t_s,
            &convert::counts_mono16(counts, t_s, &frame),
        )?;
        self.camera_info(name, t_s)
    }

    /// Camera `name`'s `CameraInfo` at `t_s`.
    pub fn camera_info(&mut self, name: &str, t_s: f64) -> Result<(), EvalError> {
        let c = self
            .sensors
            .cameras
            .iter()
            .find(|c| c.name == name)
            .ok_or_else(|| EvalError::Usage(format!("recording: no camera '{name}' in the rig")))?;
        let info = convert::camera_info(c, t_s, &camera_frame(name));
        self.recorder.write(&format!("/{name}/camera_info"), t_s, &info)
    }

    /// Any message on any topic (images of other kinds, truth depth).
    pub fn recorder(&mut self) -> &mut Recorder {
        &mut self.recorder
    }

    /// Stereo pair `pair`'s cloud, its points in the world frame, at `t_s`.
    pub fn stereo(&mut self, pair: &str, cloud_in_world: &StereoCloud, t_s: f64) -> Result<(), EvalError> {
        let msg = convert::stereo_cloud(cloud_in_world, t_s, WORLD);
        self.recorder.write(&stereo_topic(pair), t_s, &msg)
    }

    /// A map (fusion space in the world frame) at `t_s`, with its masses when given.
    pub fn map(
        &mut self,
        name: &str,
        space: &FusionSpace,
        states: &StateMap,
        evidence: Option<&EvidenceMap>,
        t_s: f64,
    ) -> Result<(), EvalError> {
        let msg = convert::voxel_map(space, states, evidence, t_s, WORLD);
        self.recorder.write(&map_topic(name), t_s, &msg)
    }

    /// Exact truth of the fusion space at `t_s`.
    pub fn truth(&mut self, space: &FusionSpace, truth: &StateMap, t_s: f64) -> Result<(), EvalError> {
        let msg = convert::voxel_map(space, truth, None, t_s, WORLD);
        self.recorder.write(TRUTH_TOPIC, t_s, &msg)
    }

    /// One frame of the frame pipeline: the LIDAR cloud at its start, the LWIR pair's raw
    /// counts and its cloud at exposure (when the frame had one), and every map at the frame's
    /// end (with its masses when the pipeline kept them).
    pub fn pipeline_frame(
        &mut self,
        lidar: &sim::lidar::Lidar,
        pair: &sim::StereoRig,
        frame: &crate::harness::Frame,
        result: &crate::harness::FrameResult,
        space: &FusionSpace,
    ) -> Result<(), EvalError> {
        self.lidar(
            &lidar.name,
            &result.lidar.cloud,
            frame.lidar_t0_s,
            beams_per_layer(&lidar.model),
        )?;
        if let (Some(l), Some(t)) = (&result.lwir, frame.lwir_t_s) {
            self.camera_counts(&pair.left.name, &l.raw_left, t)?;
            self.camera_counts(&pair.right.name, &l.raw_right, t)?;
            self.stereo(&pair.name, &l.cloud, t)?;
        }
        let t_map = frame.lidar_t0_s + frame.lidar_duration_s;
        for (k, (name, map)) in result.maps.iter().enumerate() {
            let masses = result.masses.get(k).and_then(Option::as_ref);
            self.map(name, space, map, masses, t_map)?;
        }
        Ok(())
    }

    /// Finishes the file.
    pub fn finish(self) -> Result<RecordingSummary, EvalError> {
        self.recorder.finish()
    }
}
