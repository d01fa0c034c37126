//! Sensor rigs: where each camera sits and looks, and stereo pairs.

use crate::camera::CameraParams;
use crate::{RigidTransform, SimError};
use glam::DVec3;
use pipeline::PinholeCamera;

/// A camera placed in the world.
#[derive(Clone, Debug, PartialEq)]
pub struct CameraMount {
    /// Unique name (stereo cameras are `<rig>_left` and `<rig>_right`).
    pub name: String,
    /// Device model (for example `tau324`, `a35`, `sc655`), used by sensor models.
    pub model: String,
    /// Pinhole intrinsics.
    pub camera: PinholeCamera,
    /// Pose of the camera's optical frame (z forward, x right, y down) in the world.
    pub world_from_camera: RigidTransform,
    /// Sensor and lens.
    pub params: CameraParams,
}

impl CameraMount {
    /// The optical centre in the world frame.
    pub fn origin_in_world(&self) -> DVec3 {
        self.world_from_camera.translation
    }

    /// The camera's pinhole intrinsics with its lens's radial distortion (section 3.2.3), as
    /// the pipeline's calibration takes them.
    pub fn camera_model(&self) -> pipeline::calibration::CameraModel {
        pipeline::calibration::CameraModel {
            camera: self.camera,
            distortion: pipeline::calibration::RadialDistortion {
                k1: self.params.lens.k1,
                k2: self.params.lens.k2,
            },
        }
    }
}

/// A rectified stereo pair: the right camera is the left one moved by the baseline along the
/// left camera's +x (right) axis, with the same orientation and intrinsics.
#[derive(Clone, Debug, PartialEq)]
pub struct StereoRig {
    /// Name of the rig.
    pub name: String,
    /// The left camera (the reference image of disparity).
    pub left: CameraMount,
    /// The right camera.
    pub right: CameraMount,
    /// Distance between the optical centres, m.
    pub baseline_m: f64,
}

impl StereoRig {
    /// A pair from the left camera and the baseline.
    pub fn new(name: &str, mut left: CameraMount, baseline_m: f64) -> Result<Self, SimError> {
        crate::error::check_positive(&format!("stereo.{name}.baseline_m"), baseline_m)?;
        left.name = format!("{name}_left");
        let mut right = left.clone();
        right.name = format!("{name}_right");
        right.world_from_camera.translation = left
            .world_from_camera
            .transform_point(DVec3::new(baseline_m, 0.0, 0.0));
        Ok(Self {
            name: name.to_string(),
            left,
            right,
            baseline_m,
        })
    }
}

/// Every sensor of a scenario.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Rig {
    /// Single cameras (LWIR, visual, night vision, structured-light depth).
    pub cameras: Vec<CameraMount>,
    /// LIDARs.
    pub lidars: Vec<crate::lidar::Lidar>,
    /// Radars.
    pub radars: Vec<crate::rangefinder::Radar>,
    /// Sonars.
    pub sonars: Vec<crate::rangefinder::Sonar>,
    /// Stereo pairs.
    pub stereo: Vec<StereoRig>,
    /// Name of the camera whose truth depth `render` writes first (a single camera or a
    /// stereo camera such as `ir_left`).
    pub main_camera: Option<String>,
}

impl Rig {
    /// Every camera: single ones, then both cameras of every stereo pair.
    pub fn all_cameras(&self) -> Vec<&CameraMount> {
        let mut all: Vec<&CameraMount> = self.cameras.iter().collect();
        for s in &self.stereo {
            all.push(&s.left);
            all.push(&s.right);
        }
        all
    }

    /// The camera with this name.
    pub fn camera(&self, name: &str) -> Option<&CameraMount> {
        self.all_cameras().into_iter().find(|c| c.name == name)
    }

    /// The main camera: the named one, else the first camera.
    pub fn main(&self) -> Option<&CameraMount> {
        match &self.main_camera {
            Some(name) => self.camera(name),
            None => self.all_cameras().into_iter().next(),
        }
    }
}
