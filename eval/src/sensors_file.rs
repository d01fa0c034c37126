//! `sensors.toml`: every sensor of a rendered scenario with its pose in the world, intrinsics
//! and distortion, so recorded or rendered data can be processed without reading the code
//! (`render` writes it; `stereo --sensors FILE --pair NAME` reads it).
//!
//! Frames: `world` as in the scenario (x down the hallway, y left, z up); a camera's optical
//! frame has z forward, x right, y down (OpenCV/ROS); `world_from_camera` maps a point in that
//! frame to the world (4x4, row-major). LIDAR clouds written by `render` are already in the
//! world frame (`points_in = "world"`).

use crate::EvalError;
use pipeline::PinholeCamera;
use pipeline::calibration::{CameraModel, RadialDistortion};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// One camera.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CameraEntry {
    /// Name (stereo cameras are `<pair>_left` and `<pair>_right`).
    pub name: String,
    /// `lwir`, `visual` or `depth`.
    pub kind: String,
    /// Device model.
    pub model: String,
    /// Image width, px.
    pub width: usize,
    /// Image height, px.
    pub height: usize,
    /// Focal length along columns, px.
    pub fx: f64,
    /// Focal length along rows, px.
    pub fy: f64,
    /// Principal point column, px.
    pub cx: f64,
    /// Principal point row, px.
    pub cy: f64,
    /// Radial distortion coefficient of r^2 (section 3.2.3).
    pub k1: f64,
    /// Radial distortion coefficient of r^4.
    pub k2: f64,
    /// World from the camera's optical frame, row-major 4x4.
    pub world_from_camera: [[f64; 4]; 4],
}

/// One stereo pair (rectified: the right camera is the left one moved by the baseline along
/// its x axis).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct StereoEntry {
    /// Name.
    pub name: String,
    /// Its left camera (an entry of `cameras`).
    pub left: String,
    /// Its right camera.
    pub right: String,
    /// Baseline, m.
    pub baseline_m: f64,
}

/// One LIDAR.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LidarEntry {
    /// Name.
    pub name: String,
    /// Device model.
    pub model: String,
    /// Spin rate of its mount, rev/s (0: fixed).
    pub spin_rev_per_s: f64,
    /// World from the LIDAR frame at spin angle 0, row-major 4x4.
    pub world_from_lidar: [[f64; 4]; 4],
    /// The frame of the points of its rendered clouds.
    pub points_in: String,
}

/// The whole file.
#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SensorsFile {
    /// Scenario name.
    pub scenario: String,
    /// Scene time of the render, s.
    pub time_s: f64,
    /// Cameras.
    #[serde(default)]
    pub cameras: Vec<CameraEntry>,
    /// Stereo pairs.
    #[serde(default)]
    pub stereo: Vec<StereoEntry>,
    /// LIDARs.
    #[serde(default)]
    pub lidars: Vec<LidarEntry>,
}

fn matrix(t: &nalgebra::Isometry3<f64>) -> [[f64; 4]; 4] {
    let m = t.to_homogeneous();
    std::array::from_fn(|r| std::array::from_fn(|c| m[(r, c)]))
}

impl SensorsFile {
    /// The sensors of `scenario` at time `t`.
    pub fn of(scenario: &scenarios::Scenario, t: f64) -> Self {
        let kind = |k: &sim::camera::CameraKind| match k {
            sim::camera::CameraKind::Lwir(_) => "lwir",
            sim::camera::CameraKind::Visual(_) => "visual",
            sim::camera::CameraKind::Depth(_) => "depth",
        };
        Self {
            scenario: scenario.name.clone(),
            time_s: t,
            cameras: scenario
                .rig
                .all_cameras()
                .into_iter()
                .map(|c| CameraEntry {
                    name: c.name.clone(),
                    kind: kind(&c.params.kind).into(),
                    model: c.model.clone(),
                    width: c.camera.width,
                    height: c.camera.height,
                    fx: c.camera.fx,
                    fy: c.camera.fy,
                    cx: c.camera.cx,
                    cy: c.camera.cy,
                    k1: c.params.lens.k1,
                    k2: c.params.lens.k2,
                    world_from_camera: matrix(&c.world_from_camera.to_isometry()),
                })
                .collect(),
            stereo: scenario
                .rig
                .stereo
                .iter()
                .map(|s| StereoEntry {
                    name: s.name.clone(),
                    left: s.left.name.clone(),
                    right: s.right.name.clone(),
                    baseline_m: s.baseline_m,
                })
                .collect(),
            lidars: scenario
                .rig
                .lidars
                .iter()
                .map(|l| LidarEntry {
                    name: l.name.clone(),
                    model: l.model.name.clone(),
                    spin_rev_per_s: l.spin.map_or(0.0, |s| s.rev_per_s),
                    world_from_lidar: matrix(&l.world_from_lidar.to_isometry()),
                    points_in: "world".into(),
                })
                .collect(),
        }
    }

    /// Only the LIDARs and cameras named (and the stereo pairs of two named cameras): the
    /// sensors a moving head carries.
    pub fn restricted_to(mut self, lidars: &[&str], cameras: &[&str]) -> Self {
        self.lidars.retain(|l| lidars.contains(&l.name.as_str()));
        self.cameras.retain(|c| cameras.contains(&c.name.as_str()));
        self.stereo
            .retain(|s| cameras.contains(&s.left.as_str()) && cameras.contains(&s.right.as_str()));
        self
    }

    /// The file's text.
    pub fn to_toml(&self) -> Result<String, EvalError> {
        let body = toml::to_string(self).map_err(|e| EvalError::Usage(format!("sensors.toml: {e}")))?;
        Ok(format!(
            "# Sensors of scenario {} at t = {} s, written by smokebench render.\n# world_from_* map a \
             point in the sensor's frame to the world (row-major 4x4); camera frames are optical\n# (z \
             forward, x right, y down); k1, k2 are the radial distortion of normalised coordinates.\n{body}",
            self.scenario, self.time_s
        ))
    }

    /// Reads and checks a `sensors.toml`.
    pub fn read(path: &Path) -> Result<Self, EvalError> {
        let text = std::fs::read_to_string(path).map_err(|e| EvalError::io(path, e))?;
        let file: Self = scenarios::toml_text::parse(&text, &path.display().to_string())?;
        for c in &file.cameras {
            let ok = c.width > 0
                && c.height > 0
                && c.width.saturating_mul(c.height) <= pipeline::MAX_IMAGE_PIXELS
                && [c.fx, c.fy].iter().all(|f| f.is_finite() && *f > 0.0)
                && [c.cx, c.cy, c.k1, c.k2].iter().all(|v| v.is_finite())
                && c.world_from_camera.iter().flatten().all(|v| v.is_finite());
            if !ok {
                return Err(EvalError::data(
                    path,
                    format!(
                        "camera {}: needs a positive size within the pixel limit and finite intrinsics, distortion and pose",
                        c.name
                    ),
                ));
            }
        }
        for s in &file.stereo {
            if !(s.baseline_m.is_finite() && s.baseline_m > 0.0) {
                return Err(EvalError::data(
                    path,
                    format!("stereo {}: baseline_m must be positive", s.name),
                ));
            }
            for c in [&s.left, &s.right] {
                if !file.cameras.iter().any(|e| &e.name == c) {
                    return Err(EvalError::data(
                        path,
                        format!("stereo {}: no camera '{c}'", s.name),
                    ));
                }
            }
        }
        Ok(file)
    }

    /// The pair `name` with its two cameras.
    pub fn pair(&self, name: &str) -> Result<(&StereoEntry, &CameraEntry, &CameraEntry), EvalError> {
        let names: Vec<&str> = self.stereo.iter().map(|s| s.name.as_str()).collect();
        let s = self.stereo.iter().find(|s| s.name == name).ok_or_else(|| {
            EvalError::Usage(format!(
                "--pair {name}: no such pair (pairs: {})",
                names.join(", ")
            ))
        })?;
        let cam = |n: &str| self.cameras.iter().find(|c| c.name == n);
        match (cam(&s.left), cam(&s.right)) {
            (Some(l), Some(r)) => Ok((s, l, r)),
            _ => Err(EvalError::Usage(format!(
                "--pair {name}: its cameras are missing"
            ))),
        }
    }
}

impl CameraEntry {
    /// The camera's pinhole model with its distortion.
    pub fn model(&self) -> Result<CameraModel, EvalError> {
        let mut camera = PinholeCamera::new(self.width, self.height, self.fx, self.fy)?;
        camera.cx = self.cx;
        camera.cy = self.cy;
        Ok(CameraModel {
            camera,
            distortion: RadialDistortion {
                k1: self.k1,
                k2: self.k2,
            },
        })
    }

    /// World from the camera's optical frame as an isometry.
    pub fn world_from_camera(&self) -> Result<nalgebra::Isometry3<f64>, EvalError> {
        Ok(pipeline::fusion::isometry_from_matrix(self.world_from_camera)?)
    }
}
