//! `smokebench render --mcap`: a scenario's sensors over a time range as one recording.

use super::rig::{RigRecorder, camera_frame};
use super::writer::{Recorder, RecordingOptions, RecordingSummary};
use super::{convert, ros2};
use crate::EvalError;
use crate::sensors_file::SensorsFile;
use sim::camera::{CameraKind, CameraRenderer, Microbolometer, VisualSensor};

/// Most frames one recording takes.
pub const MAX_FRAMES: usize = 100_000;

/// Farthest range of truth rays, m (as `render`).
const MAX_RANGE_M: f64 = 200.0;

/// The time range of a recording: frames at `from_s`, `from_s + step_s`, ... up to `to_s`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TimeRange {
    /// First frame, s.
    pub from_s: f64,
    /// Last frame at most, s.
    pub to_s: f64,
    /// Between frames, s (each LIDAR's cloud covers one step).
    pub step_s: f64,
}

impl TimeRange {
    /// The frame times, checked: finite, `0 <= from <= to`, `step > 0`, at most
    /// [`MAX_FRAMES`].
    pub fn times(&self) -> Result<Vec<f64>, EvalError> {
        let TimeRange { from_s, to_s, step_s } = *self;
        if !(from_s.is_finite() && to_s.is_finite() && from_s >= 0.0 && to_s >= from_s) {
            return Err(EvalError::Usage(format!(
                "--from {from_s} --to {to_s}: needs finite times with 0 <= from <= to"
            )));
        }
        if !(step_s.is_finite() && step_s > 0.0) {
            return Err(EvalError::Usage(format!(
                "--step {step_s}: must be a positive number of seconds"
            )));
        }
        let n = ((to_s - from_s) / step_s + 1e-9).floor() + 1.0;
        if n > MAX_FRAMES as f64 {
            return Err(EvalError::Usage(format!(
                "--from {from_s} --to {to_s} --step {step_s}: {n} frames exceed the limit of {MAX_FRAMES}"
            )));
        }
        Ok((0..n as usize).map(|k| from_s + k as f64 * step_s).collect())
    }
}

/// Renders `scenario` (a built-in name or a file) at every time of `range` into one MCAP
/// recording: `/tf_static` (every sensor in the world), each camera's sensor output on
/// `/<camera>/image_raw` (LWIR raw counts `mono16`, visual `mono8`, depth camera `16UC1` in mm)
/// with its `/<camera>/camera_info`, its exact truth depth on `/<camera>/truth_depth`
/// (`32FC1`, m, +inf where nothing is hit), and each LIDAR's cloud over each step on
/// `/<lidar>/points`. Noise of frame k is drawn from `seed` and k. Nothing is left at the path
/// when it fails.
pub fn render_recording(
    scenario: &str,
    range: TimeRange,
    seed: u64,
    options: &RecordingOptions,
) -> Result<RecordingSummary, EvalError> {
    let times = range.times()?;
    let mut scenario = scenarios::load(scenario)?;
    let last = times.last().copied().unwrap_or(range.from_s);
    scenario.check_time(last + range.step_s, "--to")?;
    scenario.set_seed(seed);
    let sensors = SensorsFile::of(&scenario, range.from_s);
    let mut rig = RigRecorder::new(Recorder::create(options)?, sensors, None, range.from_s)?;
    let cameras = scenario.rig.all_cameras();
    let bolometers: Vec<Option<Microbolometer>> = cameras
        .iter()
        .map(|c| match c.params.kind {
            CameraKind::Lwir(p) => Some(Microbolometer::new(
                p,
                &c.name,
                c.camera.width,
                c.camera.height,
                seed,
            )),
            _ => None,
        })
        .collect();
    let bar = crate::progress::bar(times.len() as u64, "recording frames");
    for (k, &t) in times.iter().enumerate() {
        let world = scenario.world.at(t);
        for (camera, bolometer) in cameras.iter().zip(&bolometers) {
            let frame = camera_frame(&camera.name);
            let renderer = CameraRenderer::new(world.geometry, camera);
            let image = match (camera.params.kind, bolometer) {
                (CameraKind::Lwir(_), Some(b)) => renderer
                    .lwir_radiance(&world)
                    .map(|r| convert::image_mono16(&b.expose(&r, t, k as u64, true).counts, t, &frame)),
                (CameraKind::Visual(p), _) => renderer.visual_radiance(&world).map(|r| {
                    let img = VisualSensor::new(p, &camera.name, seed).expose(&r, k as u64, true);
                    convert::image_mono8(&img, t, &frame)
                }),
                (CameraKind::Depth(_), _) => {
                    renderer.structured_light_depth(&world, seed, k as u64).map(|d| {
                        let mut m = convert::image_mono16(&d, t, &frame);
                        m.encoding = "16UC1".into();
                        m
                    })
                }
                _ => None,
            };
            if let Some(image) = image {
                rig.recorder()
                    .write(&super::image_topic(&camera.name), t, &image)?;
                rig.camera_info(&camera.name, t)?;
            }
            let depth = sim::truth::depth_image(world.geometry, camera, MAX_RANGE_M);
            let truth: ros2::Image = convert::image_32fc1(&depth, t, &frame);
            rig.recorder()
                .write(&format!("/{}/truth_depth", camera.name), t, &truth)?;
        }
        for lidar in &scenario.rig.lidars {
            let first_scan = (t * lidar.model.scan_hz).round() as u32;
            let cloud = lidar.cloud(&scenario.world, t, range.step_s, first_scan, seed);
            rig.lidar(&lidar.name, &cloud, t, super::beams_per_layer(&lidar.model))?;
        }
        bar.inc(1);
    }
    bar.finish_and_clear();
    rig.finish()
}
