//! `ch2-large-scale`: the large-scale hallway with the dense latex foam fire (sections 2.2.3,
//! 2.2.4, 2.3.2): thermal and visual stereo distances to two targets in clear air and dense
//! smoke (table 2), the LIDAR's ranges to two targets against time and visibility (figure 16),
//! the radar's range against time (figure 17).

use super::{laser_visibility_m, write_panels_csv};
use crate::EvalError;
use crate::experiments::{Experiment, RunOptions, Scale};
use crate::figures::{Panel, Series, line_chart};
use crate::output::ExperimentOutput;
use glam::DVec3;
use pipeline::alignment::{AlignMethod, AlignOptions, align};
use pipeline::calibration::undistort_map;
use pipeline::stereo::BiSad;
use pipeline::{Image, Point3};
use scenarios::experiments::{Ch2, Ch2LargeFile};
use sim::StereoRig;
use sim::camera::{CameraImage, StereoRenderer};
use sim::geometry::Viewpoint;

/// The `ch2-large-scale` experiment.
pub struct Ch2LargeScaleExperiment;

/// Per target: its stereo distance (`None`: no value), matched fraction and matched pixels.
type TargetDistances = Vec<(Option<f64>, f64, usize)>;

/// The stereo distance to each target (`None` where there is no value), the fraction of its
/// pixels that matched and their number.
fn stereo_distances(
    ch2: &Ch2,
    pair: &StereoRig,
    t: f64,
    seed: u64,
    thermal: bool,
) -> Result<(TargetDistances, Image<f32>), EvalError> {
    let l = &ch2.config.large_scale;
    let scenario = &ch2.hallway;
    let renderer = StereoRenderer::new(&scenario.world.geometry, pair, seed);
    let frame = renderer.render(&scenario.world.at(t), (t * 10.0) as u64, true);
    let to_f32 = |img: &CameraImage| -> Image<f32> {
        match img {
            CameraImage::Lwir(f) => f.values(),
            CameraImage::Visual(v) => v.map(f32::from),
            CameraImage::Depth(d) => d.map(f32::from),
        }
    };
    let (raw_l, raw_r) = (to_f32(&frame.left), to_f32(&frame.right));
    let right = if thermal {
        align(&raw_l, &raw_r, AlignMethod::Offset, &AlignOptions::default())?.right
    } else {
        raw_r
    };
    let ul = undistort_map(&pair.left.camera_model()).apply(&raw_l, 0.0);
    let ur = undistort_map(&pair.right.camera_model()).apply(&right, 0.0);
    let (fl, fr) = if thermal {
        let filter = pipeline::filter::build(&l.ir_filter, &[])?;
        let (a, b, _) = pipeline::filter::apply_to_pair(filter.as_ref(), &[&ul], &[&ur])?;
        (a, b)
    } else {
        (ul.clone(), ur)
    };
    let sad = BiSad {
        box_size: l.sad_box,
        min_disparity: 0,
        max_disparity: l.max_disparity,
        match_quality_cutoff: l.sad_cutoff as f32,
        lr_tolerance: 1,
    };
    let d = sad.compute(&fl, &fr)?;
    let cam = &pair.left.camera;
    let camera_from_world = pair.left.world_from_camera.inverse();
    let mut out = Vec::new();
    for target in &l.stereo_targets {
        let Some(o) = scenario.raw.objects.iter().find(|o| o.name == target.object) else {
            return Err(EvalError::Scene(format!(
                "large_scale: no object {}",
                target.object
            )));
        };
        let scenarios::file::ShapeFile::Cuboid { size_m: size } = o.shape else {
            return Err(EvalError::Scene(format!(
                "large_scale: target {} is not a cuboid",
                target.object
            )));
        };
        let (c, s) = (DVec3::from(o.center_m), DVec3::from(size));
        // The face toward the cameras, with a margin of half a SAD box: a textureless face
        // matches at its outline.
        let face_x = c.x - 0.5 * s.x;
        let (mut u0, mut u1, mut v0, mut v1) =
            (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
        for (dy, dz) in [(-1.0, -1.0), (-1.0, 1.0), (1.0, -1.0), (1.0, 1.0)] {
            let p = DVec3::new(face_x, c.y + dy * s.y / 2.0, c.z + dz * s.z / 2.0);
            if let Some((u, v)) = cam.project(Point3::from(camera_from_world.transform_point(p))) {
                u0 = u0.min(u);
                u1 = u1.max(u);
                v0 = v0.min(v);
                v1 = v1.max(v);
            }
        }
        let margin = (l.sad_box / 2) as f64;
        let clamp = |x: f64, n: usize| x.clamp(0.0, n as f64 - 1.0) as usize;
        let (u0, u1, v0, v1) = (
            clamp(u0 - margin, cam.height),
            clamp(u1 + margin, cam.height),
            clamp(v0 - margin, cam.width),
            clamp(v1 + margin, cam.width),
        );
        let mut depths = Vec::new();
        let mut n = 0usize;
        for u in u0..=u1 {
            for v in v0..=v1 {
                n += 1;
                let disp = d.disparity.get(u, v);
                if disp.is_finite() && disp > 0.0 {
                    depths.push(pair.baseline_m * cam.fx / f64::from(disp));
                }
            }
        }
        let fraction = depths.len() as f64 / n.max(1) as f64;
        let enough = depths.len() >= l.min_valid_pixels;
        depths.sort_by(f64::total_cmp);
        let value = (enough && !depths.is_empty()).then(|| depths[depths.len() / 2]);
        out.push((value, fraction, depths.len()));
    }
    Ok((out, ul))
}

/// An 8-bit view of a left image: a visual image as it is, a thermal one stretched from its
/// 1st to its 99th percentile.
fn display8(image: &Image<f32>, thermal: bool) -> Image<u8> {
    if !thermal {
        return image.map(|v| v.clamp(0.0, 255.0) as u8);
    }
    let mut sorted: Vec<f32> = image
        .as_slice()
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .collect();
    sorted.sort_by(f32::total_cmp);
    let at = |q: f64| {
        sorted
            .get(((sorted.len().saturating_sub(1)) as f64 * q) as usize)
            .copied()
            .unwrap_or(0.0)
    };
    let (lo, hi) = (at(0.01), at(0.99));
    let span = (hi - lo).max(1e-6);
    image.map(|v| (255.0 * ((v - lo) / span).clamp(0.0, 1.0)) as u8)
}

/// One sample of the hallway test.
struct Sample {
    t: f64,
    visibility_m: f64,
    /// Visibility at every laser extinction system of the hallway, m.
    lasers_m: Vec<f64>,
    /// Gas temperature 12 mm below the ceiling at CEILING_X_M, C.
    ceiling_c: Vec<f64>,
    /// Gas temperature 3.6 m in at PROFILE_Z_M, C.
    profile_c: Vec<f64>,
    lidar: Vec<f64>,
    radar_m: Vec<f64>,
}

/// Distances along the hallway of the ceiling thermocouples (0.9 m apart), m.
const CEILING_X_M: [f64; 7] = [0.9, 1.8, 2.7, 3.6, 4.5, 5.4, 6.3];
/// Heights of the vertical thermocouple tree 3.6 m into the hallway (figure 14b), m.
const PROFILE_Z_M: [f64; 5] = [1.44, 1.69, 1.94, 2.19, 2.43];

fn samples(ch2: &Ch2, l: &Ch2LargeFile, dt: f64, seed: u64) -> Result<Vec<Sample>, EvalError> {
    let s = &ch2.hallway;
    let world = &s.world;
    let miss = |w: &str| EvalError::Scene(format!("large_scale: no {w}"));
    let lidar = s
        .rig
        .lidars
        .iter()
        .find(|x| x.name == l.lidar)
        .ok_or_else(|| miss(&l.lidar))?;
    let radars = l
        .radars
        .iter()
        .map(|n| s.rig.radars.iter().find(|x| &x.name == n).ok_or_else(|| miss(n)))
        .collect::<Result<Vec<_>, _>>()?;
    let laser = s
        .laser_extinction
        .iter()
        .find(|x| x.name == l.laser)
        .ok_or_else(|| miss(&l.laser))?;
    let lidar_view = Viewpoint::new(&world.geometry, lidar.origin_in_world());
    let radar_views: Vec<Viewpoint> = radars
        .iter()
        .map(|r| Viewpoint::new(&world.geometry, r.world_from_radar.translation))
        .collect();
    let origin = lidar.origin_in_world();
    let dirs: Vec<DVec3> = l
        .lidar_targets
        .iter()
        .map(|t| (DVec3::from(t.point_m) - origin).normalize_or_zero())
        .collect();
    let n = (l.duration_s / dt).floor() as usize + 1;
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let t = i as f64 * dt;
        let at = world.at(t);
        let visibility_m = laser_visibility_m(laser, &at.smoke);
        let lasers_m = s
            .laser_extinction
            .iter()
            .map(|x| laser_visibility_m(x, &at.smoke))
            .collect();
        let gas = |x: f64, z: f64| at.smoke.gas_temperature(DVec3::new(x, 0.0, z)) - sim::ZERO_CELSIUS_K;
        let ceiling_c = CEILING_X_M.iter().map(|&x| gas(x, 2.428)).collect();
        let profile_c = PROFILE_Z_M.iter().map(|&z| gas(3.6, z)).collect();
        let scan_no = (t * lidar.model.scan_hz).round() as u32;
        let points = lidar.scan(
            world,
            &lidar_view,
            t,
            scan_no,
            sim::rng::stream_seed(seed, i as u64, &l.lidar),
        );
        // Per target, the return of the beam closest in direction (within 1 degree).
        let lidar_ranges = dirs
            .iter()
            .map(|dir| {
                points
                    .iter()
                    .map(|p| {
                        (
                            (DVec3::from(p.position) - origin).normalize_or_zero().dot(*dir),
                            p.range_m,
                        )
                    })
                    .filter(|(c, _)| *c > 1f64.to_radians().cos())
                    .fold(
                        (f64::NEG_INFINITY, f64::NAN),
                        |b, x| if x.0 > b.0 { x } else { b },
                    )
                    .1
            })
            .collect();
        let radar_m = radars
            .iter()
            .zip(&radar_views)
            .map(|(r, view)| {
                let mut rng = sim::rng::stream(seed, i as u64, &r.name);
                r.measure(&at, view, &mut rng).map_or(f64::NAN, |x| x.range_m)
            })
            .collect();
        out.push(Sample {
            t,
            visibility_m,
            lasers_m,
            ceiling_c,
            profile_c,
            lidar: lidar_ranges,
            radar_m,
        });
    }
    Ok(out)
}

/// The seed's table 2 values (the seed column): (visual, thermal) x (target1, target2) x
/// (clear, dense); `None` is the seed's "No value".
fn seed_table2(system: &str, target: &str, condition: &str) -> Option<f64> {
    match (system, target, condition) {
        ("visual_stereo", "target1", "clear") => Some(3.07),
        ("visual_stereo", "target2", "clear") => Some(4.96),
        ("ir_stereo", "target1", _) => Some(3.00),
        ("ir_stereo", "target2", _) => Some(4.91),
        _ => None,
    }
}

impl Experiment for Ch2LargeScaleExperiment {
    fn id(&self) -> &'static str {
        "ch2-large-scale"
    }

    fn description(&self) -> &'static str {
        "Large-scale hallway in dense latex smoke: thermal and visual stereo (table 2), LIDAR (fig. 16) and radar (fig. 17)"
    }

    fn config_name(&self) -> Option<&'static str> {
        Some("ch2")
    }

    fn scene_keys(&self) -> Option<crate::experiments::SceneKeys> {
        Some(crate::experiments::SceneKeys {
            scenario: "large_scale.scenario",
            clear: &[],
        })
    }

    fn run(&self, options: &RunOptions, out: &mut ExperimentOutput) -> Result<(), EvalError> {
        let (text, file) = options.config_text(self)?;
        let mut ch2 = Ch2::from_toml(&text, &file)?;
        ch2.set_seed(options.seed);
        let l = &ch2.config.large_scale;
        let s = &ch2.hallway;
        let pair = |name: &str| {
            s.rig
                .stereo
                .iter()
                .find(|p| p.name == name)
                .ok_or_else(|| EvalError::Scene(format!("large_scale: no stereo pair {name}")))
        };
        let (ir, visual) = (pair(&l.ir_stereo)?, pair(&l.visual_stereo)?);
        let (rows, missing_values) = table2_rows(&ch2, ir, visual, options.seed, out)?;
        write_lighting(s, l, visual, out);
        write_table2(&rows, out)?;
        write_heating(s, l, out)?;
        let dt = if options.scale == Scale::Quick {
            l.quick_sample_s
        } else {
            l.sample_s
        };
        let samples = samples(&ch2, l, dt, options.seed)?;
        write_lidar_onset(l, &samples, out);
        write_radar_variation(l, &samples, out);
        write_min_visibility(&samples, out);
        write_figures(&ch2, &samples, out)?;
        out.note(&format!(
            "Thermal pair: offset alignment, undistortion, {} (default parameters), bi-directional SAD (box {}, cutoff {}) on \
             intensity; visual pair: undistortion and the same SAD (the seed used the Bumblebee2's own software). Clear \
             pairs at {} s, dense at {} s (visibility below 1 m). The LIDAR's targets are the beams toward the points of \
             `lidar_targets` in `ch2.toml` (the seed's targets were 1.25 m and 3.0 m away).\n{}",
            l.ir_filter, l.sad_box, l.sad_cutoff, l.clear_time_s, l.dense_time_s, missing_values
        ));
        let why = why_ours_differs(l, ir, visual, out);
        out.note(&why);
        Ok(())
    }
}

/// Table 2's rows (and the summary's): both pairs' distances to the targets, clear and
/// dense, with the left images; and a note line for every value ours has where the seed's
/// has none or the other way round.
fn table2_rows(
    ch2: &Ch2,
    ir: &sim::StereoRig,
    visual: &sim::StereoRig,
    seed: u64,
    out: &mut ExperimentOutput,
) -> Result<(Vec<Vec<String>>, String), EvalError> {
    let l = &ch2.config.large_scale;
    let mut rows = Vec::new();
    let mut notes = String::new();
    for (system, rig, thermal) in [("ir_stereo", ir, true), ("visual_stereo", visual, false)] {
        for (condition, t) in [("clear", l.clear_time_s), ("dense", l.dense_time_s)] {
            let (d, left) = stereo_distances(ch2, rig, t, seed, thermal)?;
            out.write_png8(
                &format!("table2_{system}_{condition}_left.png"),
                &display8(&left, thermal),
            )?;
            for (target, (value, fraction, matched)) in l.stereo_targets.iter().zip(d) {
                out.summary.push(
                    &format!("{system}.{}.{condition}_matched_px", target.name),
                    Some(matched as f64),
                    None,
                    "px",
                    "pixels of the target's face and outline with a disparity (a distance needs 20)",
                );
                let metric = format!("{system}.{}.{condition}_m", target.name);
                let seed_m = seed_table2(system, &target.name, condition);
                let note = format!(
                    "median distance of the matched pixels over the target's face and outline; {:.1}% of them matched (no value below {} pixels); actual {:.2} m",
                    100.0 * fraction,
                    l.min_valid_pixels,
                    target.distance_m
                );
                out.summary.push(&metric, value, seed_m, "m", &note);
                rows.push(vec![
                    system.to_string(),
                    target.name.clone(),
                    condition.to_string(),
                    format!("{:.2}", target.distance_m),
                    value
                        .map(|v| format!("{v:.3}"))
                        .unwrap_or_else(|| "No value".into()),
                    format!("{:.3}", fraction),
                    seed_m
                        .map(|v| format!("{v:.2}"))
                        .unwrap_or_else(|| "No value".into()),
                ]);
                if value.is_some() != seed_m.is_some() {
                    notes.push_str(&format!(
                        "- {metric}: ours {}, the seed's {}.\n",
                        value
                            .map(|v| format!("{v:.2} m"))
                            .unwrap_or_else(|| "no value".into()),
                        seed_m
                            .map(|v| format!("{v:.2} m"))
                            .unwrap_or_else(|| "no value".into())
                    ));
                }
            }
        }
    }
    Ok((rows, notes))
}

/// The room light the visual pair sees (sim::lighting), clear and dense (summary rows).
fn write_lighting(
    s: &scenarios::Scenario,
    l: &Ch2LargeFile,
    visual: &sim::StereoRig,
    out: &mut ExperimentOutput,
) {
    if let sim::camera::CameraKind::Visual(vp) = visual.left.params.kind {
        let lambda = vp.band.effective_wavelength_um();
        for (condition, t) in [("clear", l.clear_time_s), ("dense", l.dense_time_s)] {
            let world = s.world.at(t);
            if world.luminaires.is_empty() {
                break;
            }
            let light = sim::lighting::RoomLight::new(
                &world,
                world.smoke.optics.mass_extinction(lambda),
                world.smoke.optics.albedo(lambda),
            );
            let floor: Vec<f64> = (0..27)
                .map(|k| {
                    let p = DVec3::new(0.5 + 0.25 * k as f64, 0.0, 0.0);
                    light.illuminance_lx(&world, p, DVec3::Z)
                })
                .collect();
            out.summary.push(
                &format!("lighting.floor_illuminance_lx.{condition}"),
                Some(floor.iter().sum::<f64>() / floor.len() as f64),
                None,
                "lx",
                &format!(
                    "mean illuminance on the hallway floor's centreline (x 0.5-7.0 m) at {t} s, the luminaires' direct \
                     light plus the interreflected; the luminaires' flux was set by the lumen method for 100 lx"
                ),
            );
            let ir = light.interreflection();
            out.summary.push(
                &format!("lighting.interreflected_lx.{condition}"),
                Some(ir.illuminance_lx),
                None,
                "lx",
                &format!(
                    "Sumpner's integrating-sphere estimate at {t} s: enclosure {:.1} m^2, mean reflectance {:.2}, \
                     {:.0}% of directions escape, smoke absorption {:.3} 1/m over a {:.2} m mean chord",
                    ir.area_m2,
                    ir.mean_reflectance,
                    100.0 * ir.escape_fraction,
                    ir.smoke_absorption_per_m,
                    ir.mean_chord_m
                ),
            );
        }
    }
}

/// `table2.csv`.
fn write_table2(rows: &[Vec<String>], out: &ExperimentOutput) -> Result<(), EvalError> {
    out.write_text_csv(
        "table2.csv",
        &[
            "system",
            "target",
            "condition",
            "actual_m",
            "ours_m",
            "matched_fraction",
            "seed_m",
        ],
        rows,
    )?;
    Ok(())
}

/// The surfaces' heating: the wall temperature figure and the rises of the walls and targets
/// at the dense time.
fn write_heating(
    s: &scenarios::Scenario,
    l: &Ch2LargeFile,
    out: &mut ExperimentOutput,
) -> Result<(), EvalError> {
    super::wall_heating::write_wall_heating(s, 3.65, &[0.0, 100.0, l.dense_time_s, 600.0], out)?;
    let axis = DVec3::new(2.0, 0.0, 1.3);
    for (metric, to, what) in [
        (
            "hallway.upper_wall.temperature_rise_k",
            DVec3::new(2.0, -0.75, 2.2),
            "the right wall 2.2 m up, 2 m into the hallway (inside the layer)",
        ),
        (
            "hallway.lower_wall.temperature_rise_k",
            DVec3::new(2.0, -0.75, 0.8),
            "the right wall 0.8 m up, 2 m into the hallway (below the layer)",
        ),
        (
            "hallway.target1.temperature_rise_k",
            DVec3::new(3.2, 0.3, 1.85),
            "the face of target 1 (plywood, inside the layer)",
        ),
        (
            "hallway.target2.temperature_rise_k",
            DVec3::new(5.1, -0.3, 1.85),
            "the face of target 2 (plywood, inside the layer)",
        ),
    ] {
        let t = l.dense_time_s;
        out.summary.push(
            &format!("{metric}.t{}", t as i64),
            super::wall_heating::temperature_rise(s, axis, to, 0.0, t),
            None,
            "K",
            &format!(
                "surface temperature rise of {what} from 0 to {t:.0} s (1-D conduction under convection and radiation, sim::thermal)"
            ),
        );
    }
    Ok(())
}

/// The visibility at which the LIDAR's range to each target first shortens by 10%, and the
/// highest of them (summary rows).
fn write_lidar_onset(l: &Ch2LargeFile, samples: &[Sample], out: &mut ExperimentOutput) {
    let clear: Vec<f64> = (0..l.lidar_targets.len())
        .map(|k| {
            let v: Vec<f64> = samples
                .iter()
                .filter(|s| s.t < l.clear_time_s + 1e-9)
                .map(|s| s.lidar[k])
                .filter(|x| x.is_finite())
                .collect();
            v.iter().sum::<f64>() / v.len().max(1) as f64
        })
        .collect();
    let mut onset: Option<f64> = None;
    for (k, target) in l.lidar_targets.iter().enumerate() {
        let first = samples
            .iter()
            .find(|s| !s.lidar[k].is_finite() || s.lidar[k] < 0.9 * clear[k])
            .map(|s| s.visibility_m);
        out.summary.push(
            &format!("lidar.{}.attenuation_onset_visibility_m", target.name),
            first,
            None,
            "m",
            &format!(
                "visibility when the range to this target (clear {:.2} m) first shortens by 10%",
                clear[k]
            ),
        );
        if let Some(v) = first {
            onset = Some(onset.map_or(v, |o: f64| o.max(v)));
        }
    }
    out.summary.push(
        "lidar.attenuation_onset_visibility_m",
        onset,
        Some(5.0),
        "m",
        "the highest visibility at which a target's range first shortens by 10% (seed: began decreasing at 5 m)",
    );
}

/// Each radar's range variation over the test, and the larger (summary rows).
fn write_radar_variation(l: &Ch2LargeFile, samples: &[Sample], out: &mut ExperimentOutput) {
    let mut worst: Option<f64> = None;
    for (k, name) in l.radars.iter().enumerate() {
        let r: Vec<f64> = samples
            .iter()
            .map(|s| s.radar_m[k])
            .filter(|v| v.is_finite())
            .collect();
        if r.is_empty() {
            out.summary.push(
                &format!("radar.{name}.variation_mm"),
                None,
                None,
                "mm",
                "no reading",
            );
            continue;
        }
        let variation = 1000.0
            * (r.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
                - r.iter().cloned().fold(f64::INFINITY, f64::min));
        let mean = r.iter().sum::<f64>() / r.len() as f64;
        out.summary.push(
            &format!("radar.{name}.variation_mm"),
            Some(variation),
            None,
            "mm",
            &format!("largest minus smallest range over the test; mean range {mean:.3} m"),
        );
        worst = Some(worst.map_or(variation, |w: f64| w.max(variation)));
    }
    out.summary.push(
        "radar.max_variation_mm",
        worst,
        Some(5.0),
        "mm",
        "the larger variation (largest minus smallest range) of the two radar targets over the test; seed: under 5 mm",
    );
}

/// The test's lowest laser visibility (summary row).
fn write_min_visibility(samples: &[Sample], out: &mut ExperimentOutput) {
    let min_vis = samples
        .iter()
        .map(|s| s.visibility_m)
        .fold(f64::INFINITY, f64::min);
    out.summary.push(
        "min_visibility_m",
        Some(min_vis),
        Some(1.0),
        "m",
        "lowest laser visibility; seed: below 1 m (figure 15); by construction (the hallway's visibility history is shaped on figure 15)",
    );
}

/// Figures 14-17: gas temperatures, visibility, LIDAR ranges and radar ranges over the test.
fn write_figures(ch2: &Ch2, samples: &[Sample], out: &ExperimentOutput) -> Result<(), EvalError> {
    figure16_lidar(ch2, samples, out)?;
    figure14_gas_temperatures(samples, out)?;
    figure15_visibility(ch2, samples, out)?;
    figure17_radar(ch2, samples, out)
}

/// Figure 16: the LIDAR ranges to the targets and the visibility over the test (PNG and CSV).
fn figure16_lidar(ch2: &Ch2, samples: &[Sample], out: &ExperimentOutput) -> Result<(), EvalError> {
    let l = &ch2.config.large_scale;
    let time = |f: &dyn Fn(&Sample) -> f64| samples.iter().map(|s| (s.t, f(s))).collect::<Vec<_>>();
    let panels16 = vec![
        Panel {
            x_log: false,
            y_log: false,
            title: "LIDAR ranges to the targets".into(),
            x_label: "time (s)".into(),
            y_label: "range (m)".into(),
            series: l
                .lidar_targets
                .iter()
                .enumerate()
                .map(|(k, t)| Series {
                    name: t.name.clone(),
                    points: time(&|s| s.lidar[k]),
                    color: k,
                    markers: false,
                    thin: false,
                })
                .collect(),
            x_range: None,
            y_range: Some((0.0, 3.5)),
        },
        Panel {
            x_log: false,
            y_log: false,
            title: "Visibility (laser at 1.1 m)".into(),
            x_label: "time (s)".into(),
            y_label: "visibility (m)".into(),
            series: vec![Series {
                name: "visibility".into(),
                points: time(&|s| s.visibility_m.min(30.0)),
                color: 2,
                markers: false,
                thin: false,
            }],
            x_range: None,
            y_range: Some((0.0, 30.0)),
        },
    ];
    line_chart(&out.path("figure16_lidar.png"), &panels16, 2, 1, (900, 700))?;
    write_panels_csv(out, "figure16_lidar.csv", &panels16)
}

/// Figure 14: the ceiling gas temperatures and the profile by height (PNG and CSV).
fn figure14_gas_temperatures(samples: &[Sample], out: &ExperimentOutput) -> Result<(), EvalError> {
    let time = |f: &dyn Fn(&Sample) -> f64| samples.iter().map(|s| (s.t, f(s))).collect::<Vec<_>>();
    let panels14 = vec![
        Panel {
            x_log: false,
            y_log: false,
            title: "(a) ceiling gas temperatures".into(),
            x_label: "time (s)".into(),
            y_label: "temperature (C)".into(),
            series: CEILING_X_M
                .iter()
                .enumerate()
                .map(|(k, x)| Series {
                    name: format!("{x} m"),
                    points: time(&|s| s.ceiling_c[k]),
                    color: k,
                    markers: false,
                    thin: false,
                })
                .collect(),
            x_range: None,
            y_range: None,
        },
        Panel {
            x_log: false,
            y_log: false,
            title: "(b) 3.6 m into the hallway, by height".into(),
            x_label: "time (s)".into(),
            y_label: "temperature (C)".into(),
            series: PROFILE_Z_M
                .iter()
                .enumerate()
                .map(|(k, z)| Series {
                    name: format!("z = {z} m"),
                    points: time(&|s| s.profile_c[k]),
                    color: k,
                    markers: false,
                    thin: false,
                })
                .collect(),
            x_range: None,
            y_range: None,
        },
    ];
    line_chart(
        &out.path("figure14_gas_temperatures.png"),
        &panels14,
        1,
        2,
        (1200, 450),
    )?;
    write_panels_csv(out, "figure14_gas_temperatures.csv", &panels14)
}

/// Figure 15: each laser extinction system's visibility (PNG and CSV).
fn figure15_visibility(ch2: &Ch2, samples: &[Sample], out: &ExperimentOutput) -> Result<(), EvalError> {
    let time = |f: &dyn Fn(&Sample) -> f64| samples.iter().map(|s| (s.t, f(s))).collect::<Vec<_>>();
    let panels15 = vec![Panel {
        x_log: false,
        y_log: false,
        title: "Visibility (laser extinction, C = 2.3)".into(),
        x_label: "time (s)".into(),
        y_label: "visibility (m)".into(),
        series: ch2
            .hallway
            .laser_extinction
            .iter()
            .enumerate()
            .map(|(k, x)| Series {
                name: x.name.clone(),
                points: time(&|s| s.lasers_m[k].min(30.0)),
                color: k,
                markers: false,
                thin: false,
            })
            .collect(),
        x_range: None,
        y_range: Some((0.0, 30.0)),
    }];
    line_chart(&out.path("figure15_visibility.png"), &panels15, 1, 1, (900, 450))?;
    write_panels_csv(out, "figure15_visibility.csv", &panels15)
}

/// Figure 17: each radar's range over the test, on a 10 cm scale about its mean (PNG and CSV).
fn figure17_radar(ch2: &Ch2, samples: &[Sample], out: &ExperimentOutput) -> Result<(), EvalError> {
    let l = &ch2.config.large_scale;
    let time = |f: &dyn Fn(&Sample) -> f64| samples.iter().map(|s| (s.t, f(s))).collect::<Vec<_>>();
    let panels17: Vec<Panel> = l
        .radars
        .iter()
        .enumerate()
        .map(|(k, name)| {
            let pts = time(&|s| s.radar_m[k]);
            let fin: Vec<f64> = pts.iter().map(|p| p.1).filter(|v| v.is_finite()).collect();
            let mean = fin.iter().sum::<f64>() / fin.len().max(1) as f64;
            Panel {
                x_log: false,
                y_log: false,
                title: format!("Radar range, {name}"),
                x_label: "time (s)".into(),
                y_label: "range (m)".into(),
                series: vec![Series {
                    name: name.clone(),
                    points: pts,
                    color: k,
                    markers: false,
                    thin: false,
                }],
                x_range: None,
                y_range: Some((mean - 0.05, mean + 0.05)),
            }
        })
        .collect();
    line_chart(
        &out.path("figure17_radar.png"),
        &panels17,
        1,
        panels17.len().max(1),
        (1200, 420),
    )?;
    write_panels_csv(out, "figure17_radar.csv", &panels17)
}

/// The note on why ours differs from the seed: the clear hallway's thermal structure,
/// whole-pixel disparities, and the visual pair in dense smoke.
fn why_ours_differs(
    l: &Ch2LargeFile,
    ir: &sim::StereoRig,
    visual: &sim::StereoRig,
    out: &ExperimentOutput,
) -> String {
    let clear_thermal: Vec<String> = l
        .stereo_targets
        .iter()
        .map(|t| {
            let px = out
                .summary
                .ours(&format!("ir_stereo.{}.clear_matched_px", t.name))
                .unwrap_or(0.0);
            let m = out
                .summary
                .ours(&format!("ir_stereo.{}.clear_m", t.name))
                .map_or_else(
                    || "no value".to_string(),
                    |v| format!("{} m", crate::summary::format_number(v)),
                );
            format!("{} {px:.0} px, {m} (actual {:.2} m)", t.name, t.distance_m)
        })
        .collect();
    let mut why = format!(
        "\nWhy ours differs: (1) before the fire our hallway's only thermal structure is its texture (the air's \
         stratification and the surfaces' correlated temperature and emissivity offsets, `[thermal.texture]`, \
         tenths of a kelvin), so the clear thermal pair matches few pixels of the targets ({}); where the matches \
         are few, their median can sit off the target's disparity (a mismatch, not a range); the seed's clear \
         hallway had enough thermal structure for 3.00 and 4.91 m. Once the layer heats the walls and targets, \
         ours matches many more (the dense rows), as the seed saw. (2) Our disparities are whole pixels \
         (appendix B), so distances come in steps:",
        clear_thermal.join("; ")
    );
    for (name, rig) in [("thermal", ir), ("visual", visual)] {
        for t in &l.stereo_targets {
            let d = rig.baseline_m * rig.left.camera.fx / t.distance_m;
            why.push_str(&format!(
                " {name} {} at {:.2} m has disparity {d:.2} px, between {:.3} m ({} px) and {:.3} m ({} px);",
                t.name,
                t.distance_m,
                rig.baseline_m * rig.left.camera.fx / d.ceil(),
                d.ceil(),
                rig.baseline_m * rig.left.camera.fx / d.floor().max(1.0),
                d.floor()
            ));
        }
    }
    why.push_str(" the seed's Bumblebee2 software interpolates sub-pixel disparities.");
    let dense_visual: Vec<String> = l
        .stereo_targets
        .iter()
        .filter_map(|t| {
            let v = out.summary.ours(&format!("visual_stereo.{}.dense_m", t.name))?;
            Some(format!(
                "{} {} m (actual {:.2} m)",
                t.name,
                crate::summary::format_number(v),
                t.distance_m
            ))
        })
        .collect();
    if !dense_visual.is_empty() {
        why.push_str(&format!(
            " (3) In dense smoke the visual pair still matches on a few pixels of the targets ({}): the layer's \
             turbulent structure gives its airlight a texture, and the pair ranges that texture in the smoke \
             between it and the targets (the seed's visual system gave no value).{}",
            dense_visual.join(", "),
            match (
                out.summary.ours("lighting.floor_illuminance_lx.clear"),
                out.summary.ours("lighting.floor_illuminance_lx.dense"),
            ) {
                (Some(c), Some(d)) => format!(
                    " The hallway's ceiling luminaires sit in the layer: the floor receives {d:.1} lx in dense smoke \
                     against {c:.0} lx in clear air, and the light the smoke scatters glows around the luminaires."
                ),
                _ => String::new(),
            }
        ));
    }
    why.push('\n');
    why
}
