//! `smokebench render`: a scenario's sensor outputs and exact truth at one time.

use crate::EvalError;
use crate::output::atomic_write;
use pipeline::Image;
use sim::camera::{CameraKind, CameraRenderer, LwirFrame, Microbolometer, VisualSensor};
use sim::smoke::visibility;
use std::path::{Path, PathBuf};

/// Farthest range of truth rays, m.
const MAX_RANGE_M: f64 = 200.0;

/// Renders `scenario` (a built-in name or a file) at time `t` into `out_dir`: every camera's
/// sensor output (LWIR raw counts as 16-bit PNG and, in the camera's raw convention, PFM;
/// an 8-bit display image scaled with the same limits for both images of a stereo pair;
/// visual 8-bit PNG), the exact truth depth of every camera and truth disparity of every
/// stereo pair (in the undistorted pinhole geometry), the laser extinction readings, and
/// `sensors.toml` (every sensor's pose, intrinsics and distortion, [`crate::sensors_file`]).
/// Noise and the smoke's turbulent structure are drawn from `seed` (frame 0). Returns the files
/// written, the main camera's first. The files are written into a staging folder inside
/// `out_dir` and moved into place only when every one is complete, so a failed render leaves
/// no file behind (and an output folder it created is removed again).
pub fn render(scenario: &str, t: f64, seed: u64, out_dir: &Path) -> Result<Vec<PathBuf>, EvalError> {
    render_with(scenario, t, seed, out_dir, false)
}

/// [`render`], with `undistort`: also every LWIR camera's raw counts with the lens's radial
/// distortion removed (`<camera>_lwir_raw_undistorted.pfm`, the pinhole geometry of the truth
/// depth and disparity; pixels that map from outside the image are 0).
pub fn render_with(
    scenario: &str,
    t: f64,
    seed: u64,
    out_dir: &Path,
    undistort: bool,
) -> Result<Vec<PathBuf>, EvalError> {
    if !(t.is_finite() && t >= 0.0) {
        return Err(EvalError::Usage(format!(
            "--time {t}: must be a finite number of seconds >= 0 (scenario time starts at 0)"
        )));
    }
    let mut scenario = scenarios::load(scenario)?;
    scenario.check_time(t, "--time")?;
    scenario.set_seed(seed);
    let created = !out_dir.exists();
    std::fs::create_dir_all(out_dir).map_err(|e| EvalError::io(out_dir, e))?;
    crate::output::clean_stale(out_dir);
    let staging = out_dir.join(format!(".render.partial-{}", crate::output::unique_suffix()));
    let outcome = std::fs::create_dir_all(&staging)
        .map_err(|e| EvalError::io(&staging, e))
        .and_then(|()| render_into(&scenario, t, seed, &staging, undistort))
        .and_then(|files| {
            files
                .into_iter()
                .map(|f| {
                    let to = out_dir.join(f.file_name().unwrap_or_default());
                    std::fs::rename(&f, &to).map_err(|e| EvalError::io(&to, e))?;
                    Ok(to)
                })
                .collect::<Result<Vec<_>, EvalError>>()
        });
    let _ = std::fs::remove_dir_all(&staging);
    if outcome.is_err() && created {
        // Only if empty: files moved in before a failed move stay complete and in place.
        let _ = std::fs::remove_dir(out_dir);
    }
    outcome
}

/// The files of [`render`], written into `out_dir`.
fn render_into(
    scenario: &scenarios::Scenario,
    t: f64,
    seed: u64,
    out_dir: &Path,
    undistort: bool,
) -> Result<Vec<PathBuf>, EvalError> {
    let world = scenario.world.at(t);
    let mut written = Vec::new();
    let mut cameras = scenario.rig.all_cameras();
    if let Some(main) = scenario.rig.main() {
        cameras.sort_by_key(|c| c.name != main.name);
    }
    let mut lwir_frames: Vec<(String, LwirFrame)> = Vec::new();
    for camera in cameras {
        let frame = render_camera(camera, &world, t, seed, out_dir, undistort, &mut written)?;
        if let Some(frame) = frame {
            lwir_frames.push((camera.name.clone(), frame));
        }
    }
    write_lidars(scenario, t, seed, out_dir, &mut written)?;
    if !scenario.rig.radars.is_empty() || !scenario.rig.sonars.is_empty() {
        written.push(write_rangefinders(scenario, &world, seed, out_dir)?);
    }
    write_lwir_displays(scenario, &lwir_frames, out_dir, &mut written)?;
    write_truth_disparities(scenario, &world, out_dir, &mut written)?;
    if !scenario.laser_extinction.is_empty() {
        written.push(write_laser_extinction(scenario, &world, out_dir)?);
    }
    let sensors = out_dir.join("sensors.toml");
    let text = crate::sensors_file::SensorsFile::of(scenario, t).to_toml()?;
    std::fs::write(&sensors, text).map_err(|e| EvalError::io(&sensors, e))?;
    written.push(sensors);
    Ok(written)
}

/// One camera's truth depth and image (raw, and undistorted on request, for an LWIR camera;
/// 8-bit for a visual one; millimetres for a depth camera); an LWIR camera's frame is returned
/// for the display images. A camera that sees nothing at `t` writes its depth only.
fn render_camera(
    camera: &sim::rig::CameraMount,
    world: &sim::WorldAt,
    t: f64,
    seed: u64,
    out_dir: &Path,
    undistort: bool,
    written: &mut Vec<PathBuf>,
) -> Result<Option<LwirFrame>, EvalError> {
    let depth = sim::truth::depth_image(world.geometry, camera, MAX_RANGE_M);
    written.extend(write_depth(out_dir, &camera.name, &depth)?);
    let renderer = CameraRenderer::new(world.geometry, camera);
    let (w, h) = (camera.camera.width, camera.camera.height);
    match camera.params.kind {
        CameraKind::Lwir(p) => {
            let Some(radiance) = renderer.lwir_radiance(world) else {
                return Ok(None);
            };
            let frame = Microbolometer::new(p, &camera.name, w, h, seed).expose(&radiance, t, 0, true);
            let png = out_dir.join(format!("{}_lwir_raw.png", camera.name));
            atomic_write(&png, |f| {
                pipeline::io::write_gray16(f, &frame.counts).map_err(EvalError::from)
            })?;
            let pfm = out_dir.join(format!("{}_lwir_raw.pfm", camera.name));
            atomic_write(&pfm, |f| {
                pipeline::io::write_pfm(f, &frame.values()).map_err(EvalError::from)
            })?;
            written.push(png);
            written.push(pfm);
            if undistort {
                let image =
                    pipeline::calibration::undistort_map(&camera.camera_model()).apply(&frame.values(), 0.0);
                let path = out_dir.join(format!("{}_lwir_raw_undistorted.pfm", camera.name));
                atomic_write(&path, |f| {
                    pipeline::io::write_pfm(f, &image).map_err(EvalError::from)
                })?;
                written.push(path);
            }
            return Ok(Some(frame));
        }
        CameraKind::Visual(p) => {
            let Some(radiance) = renderer.visual_radiance(world) else {
                return Ok(None);
            };
            let image = VisualSensor::new(p, &camera.name, seed).expose(&radiance, 0, true);
            let png = out_dir.join(format!("{}_visual.png", camera.name));
            atomic_write(&png, |f| {
                pipeline::io::write_gray8(f, &image).map_err(EvalError::from)
            })?;
            written.push(png);
        }
        CameraKind::Depth(_) => {
            let Some(depth) = renderer.structured_light_depth(world, seed, 0) else {
                return Ok(None);
            };
            let png = out_dir.join(format!("{}_depth_mm.png", camera.name));
            atomic_write(&png, |f| {
                pipeline::io::write_gray16(f, &depth).map_err(EvalError::from)
            })?;
            written.push(png);
        }
    }
    Ok(None)
}

/// LIDARs: a spinning mount's 5-s cloud from `t`; a fixed LIDAR's single scan at `t`.
fn write_lidars(
    scenario: &scenarios::Scenario,
    t: f64,
    seed: u64,
    out_dir: &Path,
    written: &mut Vec<PathBuf>,
) -> Result<(), EvalError> {
    for lidar in &scenario.rig.lidars {
        let duration = if lidar.spin.is_some() {
            5.0
        } else {
            1.0 / lidar.model.scan_hz
        };
        let cloud = lidar.cloud(&scenario.world, t, duration, 0, seed);
        let ply = out_dir.join(format!("{}_lidar.ply", lidar.name));
        atomic_write(&ply, |f| {
            pipeline::io::write_lidar_ply(f, &cloud).map_err(EvalError::from)
        })?;
        written.push(ply);
    }
    Ok(())
}

/// `rangefinders.csv`: each radar's and sonar's reading at `t`.
fn write_rangefinders(
    scenario: &scenarios::Scenario,
    world: &sim::WorldAt,
    seed: u64,
    out_dir: &Path,
) -> Result<PathBuf, EvalError> {
    let path = out_dir.join("rangefinders.csv");
    let mut rows: Vec<[String; 6]> = Vec::new();
    let f = crate::summary::format_number;
    for (k, radar) in scenario.rig.radars.iter().enumerate() {
        let view = sim::geometry::Viewpoint::new(world.geometry, radar.world_from_radar.translation);
        let mut rng = sim::rng::stream(seed, k as u64, &format!("radar/{}", radar.name));
        let reading = radar.measure(world, &view, &mut rng);
        rows.push([
            radar.name.clone(),
            "radar".into(),
            reading.map(|r| f(r.range_m)).unwrap_or_default(),
            String::new(),
            reading.map(|r| f(r.true_range_m)).unwrap_or_default(),
            String::new(),
        ]);
    }
    for sonar in &scenario.rig.sonars {
        let view = sim::geometry::Viewpoint::new(world.geometry, sonar.world_from_sonar.translation);
        let reading = sonar.measure(world, &view);
        rows.push([
            sonar.name.clone(),
            "sonar".into(),
            reading.map(|r| f(r.range_m)).unwrap_or_default(),
            reading.map(|r| f(r.corrected_range_m)).unwrap_or_default(),
            reading.map(|r| f(r.true_range_m)).unwrap_or_default(),
            reading
                .map(|r| f(r.mean_temperature_k - sim::ZERO_CELSIUS_K))
                .unwrap_or_default(),
        ]);
    }
    atomic_write(&path, |p| {
        let mut w = csv::Writer::from_path(p).map_err(|e| EvalError::format(&path, e))?;
        w.write_record([
            "name",
            "kind",
            "range_m",
            "corrected_range_m",
            "true_range_m",
            "mean_gas_temperature_c",
        ])
        .map_err(|e| EvalError::format(&path, e))?;
        for r in &rows {
            w.write_record(r).map_err(|e| EvalError::format(&path, e))?;
        }
        w.flush().map_err(|e| EvalError::io(&path, e))
    })?;
    Ok(path)
}

/// Display images: both cameras of a pair share their limits, as the seed displays them.
fn write_lwir_displays(
    scenario: &scenarios::Scenario,
    lwir_frames: &[(String, LwirFrame)],
    out_dir: &Path,
    written: &mut Vec<PathBuf>,
) -> Result<(), EvalError> {
    let pair_of = |name: &str| {
        scenario
            .rig
            .stereo
            .iter()
            .find(|s| s.left.name == name || s.right.name == name)
            .map(|s| (s.left.name.clone(), s.right.name.clone()))
    };
    for (name, frame) in lwir_frames {
        let group: Vec<&LwirFrame> = match pair_of(name) {
            Some((l, r)) => lwir_frames
                .iter()
                .filter(|(n, _)| *n == l || *n == r)
                .map(|(_, f)| f)
                .collect(),
            None => vec![frame],
        };
        let (lo, hi) = display_limits(&group);
        let display: Image<u8> = frame.counts.map(|c| {
            ((f64::from(c) - lo) / (hi - lo).max(1.0) * 255.0)
                .round()
                .clamp(0.0, 255.0) as u8
        });
        let png = out_dir.join(format!("{name}_lwir_display.png"));
        atomic_write(&png, |f| {
            pipeline::io::write_gray8(f, &display).map_err(EvalError::from)
        })?;
        written.push(png);
    }
    Ok(())
}

/// Each stereo pair's truth disparity (PFM, and 16-bit PNG as KITTI scales it).
fn write_truth_disparities(
    scenario: &scenarios::Scenario,
    world: &sim::WorldAt,
    out_dir: &Path,
    written: &mut Vec<PathBuf>,
) -> Result<(), EvalError> {
    for rig in &scenario.rig.stereo {
        let depth = sim::truth::depth_image(world.geometry, &rig.left, MAX_RANGE_M);
        let disparity = sim::truth::disparity_from_depth(&depth, rig.baseline_m, rig.left.camera.fx);
        let pfm = out_dir.join(format!("{}_truth_disparity.pfm", rig.name));
        atomic_write(&pfm, |p| {
            pipeline::io::write_pfm(p, &disparity).map_err(EvalError::from)
        })?;
        // KITTI convention: disparity x 256 in 16 bits, 0 where invalid.
        let png = out_dir.join(format!("{}_truth_disparity_x256.png", rig.name));
        let scaled: Image<u16> = disparity.map(|d| {
            if d.is_finite() {
                (d * 256.0).round().clamp(1.0, 65535.0) as u16
            } else {
                0
            }
        });
        atomic_write(&png, |p| {
            pipeline::io::write_gray16(p, &scaled).map_err(EvalError::from)
        })?;
        written.push(pfm);
        written.push(png);
    }
    Ok(())
}

/// `laser_extinction.csv`: each instrument's intensity ratio, optical depth, extinction and
/// visibility at `t`.
fn write_laser_extinction(
    scenario: &scenarios::Scenario,
    world: &sim::WorldAt,
    out_dir: &Path,
) -> Result<PathBuf, EvalError> {
    let path = out_dir.join("laser_extinction.csv");
    atomic_write(&path, |p| {
        let mut w = csv::Writer::from_path(p).map_err(|e| EvalError::format(&path, e))?;
        let io = |e: csv::Error| EvalError::format(&path, e);
        w.write_record([
            "name",
            "path_m",
            "intensity_ratio",
            "optical_depth",
            "extinction_per_m",
            "visibility_c3_m",
            "visibility_c2_3_m",
        ])
        .map_err(io)?;
        for l in &scenario.laser_extinction {
            let ratio = l.true_ratio(&world.smoke);
            let beta = l.extinction(ratio);
            let f = crate::summary::format_number;
            w.write_record([
                l.name.clone(),
                f(l.path_length()),
                f(ratio),
                f(-ratio.ln()),
                f(beta),
                f(visibility::visibility_from_extinction(
                    beta,
                    visibility::C_APPENDIX_A,
                )),
                f(visibility::visibility_from_extinction(
                    beta,
                    visibility::C_CHAPTER_2,
                )),
            ])
            .map_err(io)?;
        }
        w.flush().map_err(|e| EvalError::io(&path, e))
    })?;
    Ok(path)
}

/// The 0.5 and 99.5 percentiles of the counts of a group of frames.
fn display_limits(frames: &[&LwirFrame]) -> (f64, f64) {
    let mut all: Vec<u16> = frames
        .iter()
        .flat_map(|f| f.counts.as_slice().iter().copied())
        .collect();
    if all.is_empty() {
        return (0.0, 16383.0);
    }
    all.sort_unstable();
    let at = |q: f64| f64::from(all[((all.len() - 1) as f64 * q).round() as usize]);
    (at(0.005), at(0.995))
}

fn write_depth(out_dir: &Path, name: &str, depth: &Image<f32>) -> Result<Vec<PathBuf>, EvalError> {
    let png = out_dir.join(format!("{name}_truth_depth_mm.png"));
    let mm: Image<u16> = depth.map(|z| {
        if z.is_finite() {
            (f64::from(z) * 1000.0).round().clamp(1.0, 65535.0) as u16
        } else {
            0
        }
    });
    atomic_write(&png, |p| {
        pipeline::io::write_gray16(p, &mm).map_err(EvalError::from)
    })?;
    let pfm = out_dir.join(format!("{name}_truth_depth_m.pfm"));
    atomic_write(&pfm, |p| {
        pipeline::io::write_pfm(p, depth).map_err(EvalError::from)
    })?;
    let csv_path = out_dir.join(format!("{name}_truth_depth_m.csv"));
    atomic_write(&csv_path, |p| {
        let mut text = String::with_capacity(depth.width() * depth.height() * 7);
        for u in 0..depth.height() {
            let row: Vec<String> = depth
                .row(u)
                .iter()
                .map(|z| {
                    if z.is_finite() {
                        format!("{z:.4}")
                    } else {
                        String::new()
                    }
                })
                .collect();
            text.push_str(&row.join(","));
            text.push('\n');
        }
        std::fs::write(p, text).map_err(|e| EvalError::io(&csv_path, e))
    })?;
    Ok(vec![png, csv_path, pfm])
}
