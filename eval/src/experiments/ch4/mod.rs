//! The chapter 4 experiments: the hallway fire test, the SAFFiR compartment, and the fusion
//! variant comparison, each configuration plus figures over the frame pipeline of
//! [`crate::harness`]. This module holds what they share: finding the rig's sensors, the test's
//! frames and clear clouds, and the chapter's regions.

mod hallway;
mod saffir;
mod sensor_models;
mod variants;

pub use hallway::{
    Ch4HallwayExperiment, FusedFrame, HALLWAY_SENSORS, HallwayFrame, HallwayOptions, HallwayRun, PHASES,
    phase_mean, phase_of, run_hallway,
};
pub use saffir::{Ch4SaffirExperiment, clear_curve};
pub use variants::FusionVariantsExperiment;

use crate::EvalError;
use crate::harness::{Frame, Regions, lidar_frame};
use pipeline::PointCloud;
use sim::StereoRig;
use sim::lidar::Lidar;

pub use crate::harness::STATES;

/// Where the hallway scene is named in `ch4.toml`, for the experiments on it (`--scenario`
/// replaces it, and the test's smoke changes are dropped for the user's own).
pub const HALLWAY_SCENE: crate::experiments::SceneKeys = crate::experiments::SceneKeys {
    scenario: "hallway.scenario",
    clear: &["hallway.smoke"],
};

/// The regions scored.
pub const REGIONS: [&str; 3] = ["overall", "upper", "lower"];

/// The chapter 4 regions, named as [`REGIONS`]: `overall`, the `upper` slice at `upper_z` and
/// the `lower` one.
pub fn regions(upper_z: f64, lower_z: f64) -> Regions {
    Regions::overall_and(&[(REGIONS[1], upper_z), (REGIONS[2], lower_z)])
}

/// Frame `k` (1-based) of a test with `frame_s`-s clouds: its cloud covers
/// [frame_s (k - 1), frame_s k), its stereo pair (when `lwir`) is exposed at mid-frame.
pub fn test_frame(k: usize, frame_s: f64, lwir: bool) -> Frame {
    let t0 = frame_s * (k - 1) as f64;
    Frame {
        number: k as u64,
        lidar_t0_s: t0,
        lidar_duration_s: frame_s,
        lwir_t_s: lwir.then_some(t0 + 0.5 * frame_s),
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
        .ok_or_else(|| EvalError::Scene(format!("{field}: no LIDAR '{name}'")))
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
        .ok_or_else(|| EvalError::Scene(format!("{field}: no stereo pair '{name}'")))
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
            let f = test_frame(k, h.frame_s, false);
            let cloud = lidar_frame(
                &ch4.hallway.world,
                lidar,
                f.lidar_t0_s,
                f.lidar_duration_s,
                f.number,
                seed,
            );
            (k, cloud)
        })
        .collect())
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
