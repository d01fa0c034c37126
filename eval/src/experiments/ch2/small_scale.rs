//! `ch2-small-scale`: the eleven sensors of table 1 in the small-scale apparatus, through the
//! dense latex foam test and the light propane test (sections 2.2.1, 2.3.1, 2.4, table 3).
//!
//! Every sample time, every sensor takes one reading; each sensor's reading is reduced to one
//! signal (a range, an edge count, a valid-depth fraction), compared with its clear value.
//! Table 3 is computed from these signals; the light test is also run without the flame's
//! light and with the gas at ambient temperature, so the two effects are separated by
//! simulation rather than asserted.

use super::{edge_count, laser_visibility_m, write_panels_csv};
use crate::EvalError;
use crate::experiments::{Experiment, RunOptions, Scale};
use crate::figures::{Panel, Series, line_chart};
use crate::output::ExperimentOutput;
use glam::DVec3;
use pipeline::Point3;
use rayon::prelude::*;
use scenarios::Scenario;
use scenarios::experiments::{Ch2, Ch2SmallFile};
use sim::camera::{CameraKind, CameraRenderer, Microbolometer, VisualSensor};
use sim::geometry::Viewpoint;

/// The `ch2-small-scale` experiment.
pub struct Ch2SmallScaleExperiment;

/// How a sensor's signal is judged (table 3).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SignalKind {
    /// A range: attenuated when off by the attenuation change, failed when off by the range
    /// failure change or lost.
    Range,
    /// An image metric: attenuated when changed by the attenuation change, failed when below
    /// the image failure fraction of its clear value.
    Image,
}

/// One sensor of table 1: its id in results, its device in the scenario, and its signal.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SmallScaleSensor {
    /// Id in results (the issue's).
    pub id: &'static str,
    /// How its signal is judged.
    pub kind: SignalKind,
    /// What the signal is, for tables and figures.
    pub signal: &'static str,
}

/// The sensors of table 1, in its order.
pub const SENSORS: [SmallScaleSensor; 11] = [
    SmallScaleSensor {
        id: "hokuyo_utm30lx",
        kind: SignalKind::Range,
        signal: "median upward range (m)",
    },
    SmallScaleSensor {
        id: "ibeo_lux",
        kind: SignalKind::Range,
        signal: "median upward range, last echo (m)",
    },
    SmallScaleSensor {
        id: "senscomp_6500",
        kind: SignalKind::Range,
        signal: "range (m)",
    },
    SmallScaleSensor {
        id: "maxbotix_7092",
        kind: SignalKind::Range,
        signal: "range (m)",
    },
    SmallScaleSensor {
        id: "hp_webcam",
        kind: SignalKind::Image,
        signal: "edge pixels",
    },
    SmallScaleSensor {
        id: "kinect_rgb",
        kind: SignalKind::Image,
        signal: "edge pixels",
    },
    SmallScaleSensor {
        id: "kinect_depth",
        kind: SignalKind::Image,
        signal: "pixels with depth within 5% of truth (fraction)",
    },
    SmallScaleSensor {
        id: "flir_sc655",
        kind: SignalKind::Image,
        signal: "edge pixels",
    },
    SmallScaleSensor {
        id: "flir_tau320",
        kind: SignalKind::Image,
        signal: "edge pixels",
    },
    SmallScaleSensor {
        id: "atn_night_vision",
        kind: SignalKind::Image,
        signal: "edge pixels",
    },
    SmallScaleSensor {
        id: "micropilot_m",
        kind: SignalKind::Range,
        signal: "range (m)",
    },
];

/// One sample of a test: time, visibility, gas temperature, and every sensor's signal.
#[derive(Clone, Debug, PartialEq)]
pub struct Sample {
    /// Time, s.
    pub t_s: f64,
    /// Visibility along the laser extinction path (eq. 1-2 on its exact transmittance), m
    /// (capped at 1000).
    pub visibility_m: f64,
    /// Gas temperature 0.15 m below the ceiling (the thermocouple), C.
    pub gas_c: f64,
    /// Signals in [`SENSORS`] order (NaN: no reading).
    pub signals: Vec<f64>,
    /// The sonars' true and temperature-corrected ranges (senscomp, maxbotix), m.
    pub sonar_truth: [f64; 2],
    /// The sonars' corrected ranges, m.
    pub sonar_corrected: [f64; 2],
    /// The IBEO's median first-echo range, m.
    pub ibeo_first_m: f64,
    /// Heated-target contrast of the two thermal cameras (SC655, Tau 320), counts.
    pub target_contrast: [f64; 2],
}

/// One test's samples.
#[derive(Clone, Debug, PartialEq)]
pub struct TestRun {
    /// `dense`, `light`, `light_without_flame`, `light_ambient_gas`.
    pub name: &'static str,
    /// The samples.
    pub samples: Vec<Sample>,
}

/// Table 3's values for one sensor and test.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Judgement {
    /// The clear value of the signal.
    pub clear: f64,
    /// Visibility at the first 10% change, m (`None`: never).
    pub attenuation_visibility_m: Option<f64>,
    /// Visibility at failure, m (`None`: never).
    pub failure_visibility_m: Option<f64>,
    /// Largest change over the test, %.
    pub max_change_pct: f64,
}

/// Everything the small-scale experiment computed.
pub struct SmallScaleRun {
    /// The tests: dense, light, light without flame light, light with ambient gas.
    pub tests: Vec<TestRun>,
}

impl SmallScaleRun {
    /// The test of this name.
    pub fn test(&self, name: &str) -> Option<&TestRun> {
        self.tests.iter().find(|t| t.name == name)
    }
}

/// The judgement of sensor `k`'s signal over `test` (table 3's criteria). A criterion first
/// met at a reading is placed between it and the reading before by linear interpolation of
/// the signal's measure (its change from clear, or its fraction of clear) to the criterion's
/// threshold, the visibility there from the extinction coefficient (`C / V`) interpolated
/// the same way; a reading whose range or image is lost meets it at that reading.
pub fn judge(cfg: &Ch2SmallFile, test: &TestRun, k: usize) -> Judgement {
    let kind = SENSORS[k].kind;
    let clear = clear_mean(cfg, test, |s| s.signals[k]);
    let change = |v: f64| relative_change(v, clear);
    // The failure measure, rising through `failure_at` at failure.
    let (failure_measure, failure_at): (Box<dyn Fn(f64) -> f64>, f64) = match kind {
        SignalKind::Range => (
            Box::new(|v: f64| if v.is_finite() { change(v) } else { f64::INFINITY }),
            cfg.range_failure_change,
        ),
        SignalKind::Image => (
            Box::new(|v: f64| {
                if v.is_finite() && clear != 0.0 {
                    -v / clear
                } else {
                    f64::INFINITY
                }
            }),
            -cfg.image_failure_fraction,
        ),
    };
    // The visibility where `measure` crosses `at` between the previous reading and this one.
    let crossing = |previous: Option<(f64, f64)>, now: (f64, f64), at: f64| -> f64 {
        let (m1, v1) = now;
        match previous {
            Some((m0, v0)) if m1.is_finite() && m0.is_finite() && m1 > m0 && v0 > 0.0 && v1 > 0.0 => {
                let f = ((at - m0) / (m1 - m0)).clamp(0.0, 1.0);
                1.0 / (1.0 / v0 + f * (1.0 / v1 - 1.0 / v0))
            }
            _ => v1,
        }
    };
    let mut j = Judgement {
        clear,
        ..Default::default()
    };
    let mut previous: Option<(f64, f64, f64)> = None;
    for s in test.samples.iter().filter(|s| s.t_s >= cfg.baseline_until_s) {
        let v = s.signals[k];
        let c = change(v);
        // A lost reading meets the criterion there, not between readings.
        let (c_measure, fail) = (if v.is_finite() { c } else { f64::INFINITY }, failure_measure(v));
        j.max_change_pct = j.max_change_pct.max(100.0 * c);
        if j.attenuation_visibility_m.is_none() && c >= cfg.attenuation_change {
            j.attenuation_visibility_m = Some(crossing(
                previous.map(|p| (p.0, p.2)),
                (c_measure, s.visibility_m),
                cfg.attenuation_change,
            ));
        }
        if j.failure_visibility_m.is_none() && fail >= failure_at {
            j.failure_visibility_m = Some(crossing(
                previous.map(|p| (p.1, p.2)),
                (fail, s.visibility_m),
                failure_at,
            ));
        }
        previous = Some((c_measure, fail, s.visibility_m));
    }
    j
}

/// The devices of one scenario, prepared once.
struct Devices<'a> {
    scenario: &'a Scenario,
    views: Vec<Viewpoint<'a>>,
    renderers: Vec<(usize, CameraRenderer<'a>)>,
    truth_depth: Option<pipeline::Image<f32>>,
}

fn device_error(what: &str) -> EvalError {
    EvalError::Scene(format!("small-scale-apparatus: no {what}"))
}

/// Runs the four small-scale tests (`quick`: coarser sampling).
pub fn run_small_scale(ch2: &Ch2, seed: u64, quick: bool) -> Result<SmallScaleRun, EvalError> {
    let cfg = &ch2.config.small_scale;
    let dt = if quick { cfg.quick_sample_s } else { cfg.sample_s };
    let runs = [
        ("dense", &ch2.dense, cfg.dense.duration_s),
        ("light", &ch2.light, cfg.light.duration_s),
        (
            "light_without_flame",
            &ch2.light_without_flame,
            cfg.light.duration_s,
        ),
        ("light_ambient_gas", &ch2.light_ambient_gas, cfg.light.duration_s),
    ];
    let mut tests = Vec::new();
    for (name, scenario, duration) in runs {
        let devices = prepare(scenario)?;
        let n = (duration / dt).floor() as usize + 1;
        let bar = crate::progress::bar(n as u64, &format!("ch2 small scale {name}"));
        let mut samples = Vec::with_capacity(n);
        for i in 0..n {
            samples.push(sample(cfg, &devices, i as f64 * dt, i as u64, seed)?);
            bar.inc(1);
        }
        bar.finish_and_clear();
        tests.push(TestRun { name, samples });
    }
    Ok(SmallScaleRun { tests })
}

/// One reading of every sensor of `scenario` at time `t` (noise of draw `frame`), as the
/// tests take them.
pub fn readings(
    cfg: &Ch2SmallFile,
    scenario: &Scenario,
    t: f64,
    frame: u64,
    seed: u64,
) -> Result<Sample, EvalError> {
    sample(cfg, &prepare(scenario)?, t, frame, seed)
}

fn prepare(scenario: &Scenario) -> Result<Devices<'_>, EvalError> {
    let g = &scenario.world.geometry;
    let mut views = Vec::new();
    for id in ["hokuyo_utm30lx", "ibeo_lux"] {
        let l = scenario
            .rig
            .lidars
            .iter()
            .find(|l| l.name == id)
            .ok_or_else(|| device_error(id))?;
        views.push(Viewpoint::new(g, l.origin_in_world()));
    }
    for id in ["senscomp_6500", "maxbotix_7092"] {
        let s = scenario
            .rig
            .sonars
            .iter()
            .find(|s| s.name == id)
            .ok_or_else(|| device_error(id))?;
        views.push(Viewpoint::new(g, s.world_from_sonar.translation));
    }
    let r = scenario
        .rig
        .radars
        .iter()
        .find(|r| r.name == "micropilot_m")
        .ok_or_else(|| device_error("micropilot_m"))?;
    views.push(Viewpoint::new(g, r.world_from_radar.translation));
    let mut renderers = Vec::new();
    for (k, s) in SENSORS.iter().enumerate() {
        if let Some(m) = scenario.rig.camera(s.id) {
            renderers.push((k, CameraRenderer::new(g, m)));
        }
    }
    for id in [
        "hp_webcam",
        "kinect_rgb",
        "kinect_depth",
        "flir_sc655",
        "flir_tau320",
        "atn_night_vision",
    ] {
        if scenario.rig.camera(id).is_none() {
            return Err(device_error(id));
        }
    }
    let truth_depth = scenario
        .rig
        .camera("kinect_depth")
        .map(|m| sim::truth::depth_image(g, m, 20.0));
    Ok(Devices {
        scenario,
        views,
        renderers,
        truth_depth,
    })
}

/// Median of the finite values (NaN when none).
fn median(mut v: Vec<f64>) -> f64 {
    v.retain(|x| x.is_finite());
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Mean of `image` over a (2r+1)^2 window around the projection of `point`.
fn window_mean(image: &pipeline::Image<f32>, mount: &sim::CameraMount, point: DVec3, r: usize) -> f64 {
    let p = mount.world_from_camera.inverse().transform_point(point);
    let Some((u, v)) = mount.camera.project(Point3::from(p)) else {
        return f64::NAN;
    };
    let (u, v) = (u.round() as i64, v.round() as i64);
    let r_i = r as i64;
    if u < r_i || v < r_i || u + r_i >= image.height() as i64 || v + r_i >= image.width() as i64 {
        return f64::NAN;
    }
    let (mut s, mut n) = (0.0, 0usize);
    for du in -(r as i64)..=r as i64 {
        for dv in -(r as i64)..=r as i64 {
            let (uu, vv) = (u + du, v + dv);
            if uu >= 0 && vv >= 0 && (uu as usize) < image.height() && (vv as usize) < image.width() {
                s += f64::from(image.get(uu as usize, vv as usize));
                n += 1;
            }
        }
    }
    if n == 0 { f64::NAN } else { s / n as f64 }
}

fn object_center(scenario: &Scenario, name: &str) -> Option<DVec3> {
    scenario
        .raw
        .objects
        .iter()
        .find(|o| o.name == name)
        .map(|o| DVec3::from(o.center_m))
}

fn sample(cfg: &Ch2SmallFile, d: &Devices, t: f64, frame: u64, seed: u64) -> Result<Sample, EvalError> {
    let s = d.scenario;
    let world = &s.world;
    let at = world.at(t);
    let mut signals = vec![f64::NAN; SENSORS.len()];
    // Visibility from the laser extinction system (eq. 1-2), and the thermocouple.
    let laser = s
        .laser_extinction
        .iter()
        .find(|l| l.name == cfg.laser)
        .ok_or_else(|| device_error(&cfg.laser))?;
    let visibility_m = laser_visibility_m(laser, &at.smoke);
    let ceiling_z = object_center(s, "ceiling").map_or(1.83, |c| c.z - 0.05);
    let gas_c = at.smoke.gas_temperature(DVec3::new(0.61, 0.0, ceiling_z - 0.15)) - sim::ZERO_CELSIUS_K;

    // LIDARs: the median range of the beams near straight up (the IBEO: its last echo).
    let cone = cfg.lidar_up_cone_deg.to_radians().cos();
    let mut ibeo_first_m = f64::NAN;
    for (k, id) in [(0usize, "hokuyo_utm30lx"), (1, "ibeo_lux")] {
        let lidar = s
            .rig
            .lidars
            .iter()
            .find(|l| l.name == id)
            .ok_or_else(|| device_error(id))?;
        let scan_no = (t * lidar.model.scan_hz).round() as u32;
        let points = lidar.scan(
            world,
            &d.views[k],
            t,
            scan_no,
            sim::rng::stream_seed(seed, frame, id),
        );
        let (first_m, last_m) = upward_ranges(&points, lidar.origin_in_world(), cone);
        signals[k] = last_m;
        if k == 1 {
            ibeo_first_m = first_m;
        }
    }
    // Sonars.
    let mut sonar_truth = [f64::NAN; 2];
    let mut sonar_corrected = [f64::NAN; 2];
    for (j, (k, id)) in [(2usize, "senscomp_6500"), (3, "maxbotix_7092")]
        .into_iter()
        .enumerate()
    {
        let sonar = s
            .rig
            .sonars
            .iter()
            .find(|x| x.name == id)
            .ok_or_else(|| device_error(id))?;
        if let Some(r) = sonar.measure(&at, &d.views[k]) {
            signals[k] = r.range_m;
            sonar_truth[j] = r.true_range_m;
            sonar_corrected[j] = r.corrected_range_m;
        }
    }
    // Radar.
    let radar = s
        .rig
        .radars
        .iter()
        .find(|r| r.name == "micropilot_m")
        .ok_or_else(|| device_error("micropilot_m"))?;
    let mut rng = sim::rng::stream(seed, frame, "micropilot_m");
    signals[10] = radar
        .measure(&at, &d.views[4], &mut rng)
        .map_or(f64::NAN, |r| r.range_m);

    let target_contrast = camera_signals(cfg, d, &at, (t, frame, seed), ceiling_z, &mut signals);
    Ok(Sample {
        t_s: t,
        visibility_m,
        gas_c,
        signals,
        sonar_truth,
        sonar_corrected,
        ibeo_first_m,
        target_contrast,
    })
}

/// Every camera's signal at time `t` (rendered in parallel) into `signals`, and the heated-target
/// contrast of the SC655 and the Tau 320: the 100 C target against the ceiling (at `ceiling_z`)
/// between the two heated targets; the 60 C target where the 100 C one is out of view.
fn camera_signals(
    cfg: &Ch2SmallFile,
    d: &Devices,
    at: &sim::WorldAt,
    (t, frame, seed): (f64, u64, u64),
    ceiling_z: f64,
    signals: &mut [f64],
) -> [f64; 2] {
    let s = d.scenario;
    let targets: Vec<DVec3> = ["target_heated_100c", "target_heated_60c"]
        .iter()
        .filter_map(|n| object_center(s, n))
        .collect();
    let reference = (targets.len() == 2)
        .then(|| DVec3::new(0.5 * (targets[0].x + targets[1].x), targets[0].y, ceiling_z));
    let contrast_points = (&targets[..], reference);
    let camera_results: Vec<(usize, f64, f64)> = d
        .renderers
        .par_iter()
        .map(|(k, renderer)| camera_signal(cfg, d, *k, renderer, at, t, frame, seed, contrast_points))
        .collect();
    let mut target_contrast = [f64::NAN; 2];
    for (k, v, c) in camera_results {
        signals[k] = v;
        if SENSORS[k].id == "flir_sc655" {
            target_contrast[0] = c;
        }
        if SENSORS[k].id == "flir_tau320" {
            target_contrast[1] = c;
        }
    }
    target_contrast
}

/// The median over the beams near straight up (within the cone of cosine `cone`) of each
/// beam's first and last echo range, m.
fn upward_ranges(points: &[pipeline::LidarPoint], origin: DVec3, cone: f64) -> (f64, f64) {
    let mut echoes: std::collections::BTreeMap<u32, (f64, f64)> = Default::default();
    for p in points {
        let dir = (DVec3::from(p.position) - origin).normalize_or_zero();
        if dir.z >= cone {
            let e = echoes.entry(p.beam).or_insert((f64::INFINITY, 0.0));
            e.0 = e.0.min(p.range_m);
            e.1 = e.1.max(p.range_m);
        }
    }
    (
        median(echoes.values().map(|x| x.0).collect()),
        median(echoes.values().map(|x| x.1).collect()),
    )
}

/// Camera `k`'s signal at `t` (edge count of a visual or LWIR image, the depth camera's share
/// of pixels within 5% of truth) and an LWIR camera's heated-target contrast: the first
/// target in view against the reference point (`contrast_points`), counts.
fn camera_signal(
    cfg: &Ch2SmallFile,
    d: &Devices,
    k: usize,
    renderer: &CameraRenderer,
    at: &sim::WorldAt,
    t: f64,
    frame: u64,
    seed: u64,
    (targets, reference): (&[DVec3], Option<DVec3>),
) -> (usize, f64, f64) {
    let s = d.scenario;
    let id = SENSORS[k].id;
    let Some(mount) = s.rig.camera(id) else {
        return (k, f64::NAN, f64::NAN);
    };
    let noise_seed = sim::rng::stream_seed(seed, 0, id);
    match mount.params.kind {
        CameraKind::Visual(p) => {
            let Some(radiance) = renderer.visual_radiance(at) else {
                return (k, f64::NAN, f64::NAN);
            };
            let img = VisualSensor::new(p, id, noise_seed).expose(&radiance, frame, true);
            let f = img.map(f32::from);
            (
                k,
                edge_count(&f, (cfg.edge_threshold_fraction * 255.0) as f32) as f64,
                f64::NAN,
            )
        }
        CameraKind::Lwir(p) => {
            let Some(radiance) = renderer.lwir_radiance(at) else {
                return (k, f64::NAN, f64::NAN);
            };
            let bolo = Microbolometer::new(p, id, mount.camera.width, mount.camera.height, noise_seed);
            let img = bolo.expose(&radiance, t, frame, true).values();
            let edges = edge_count(&img, (cfg.edge_threshold_fraction * 16383.0) as f32) as f64;
            let contrast = reference
                .and_then(|rp| {
                    targets
                        .iter()
                        .map(|&tp| window_mean(&img, mount, tp, 2) - window_mean(&img, mount, rp, 2))
                        .find(|c| c.is_finite())
                })
                .unwrap_or(f64::NAN);
            (k, edges, contrast)
        }
        CameraKind::Depth(_) => {
            let Some(depth) = renderer.structured_light_depth(at, noise_seed, frame) else {
                return (k, f64::NAN, f64::NAN);
            };
            let Some(truth) = &d.truth_depth else {
                return (k, f64::NAN, f64::NAN);
            };
            let (mut good, mut n) = (0usize, 0usize);
            for (&mm, &z) in depth.as_slice().iter().zip(truth.as_slice()) {
                if z.is_finite() {
                    n += 1;
                    let m = f64::from(mm) / 1000.0;
                    good += (mm > 0 && (m - f64::from(z)).abs() <= 0.05 * f64::from(z)) as usize;
                }
            }
            (k, if n > 0 { good as f64 / n as f64 } else { f64::NAN }, f64::NAN)
        }
    }
}

/// The seed's table 3 entry for a sensor (dense, light), for the seed column.
fn seed_table3(id: &str) -> (&'static str, &'static str) {
    match id {
        "hokuyo_utm30lx" | "ibeo_lux" => (
            "Attenuation at 4 m visibility; failure at 1 m visibility",
            "No effect",
        ),
        "hp_webcam" | "kinect_rgb" => (
            "Attenuation at 8 m visibility; failure at 1 m visibility",
            "No effect",
        ),
        "kinect_depth" => (
            "Poor results even with >8 m visibility (particle blocking and flooding by light from the fire)",
            "Sensor flooded by light from fire during whole test",
        ),
        "atn_night_vision" => (
            "Failure at about 4 m visibility",
            "Sensor flooded by light from fire during whole test",
        ),
        "flir_sc655" | "flir_tau320" | "micropilot_m" => ("No effect", "No effect"),
        _ => (
            "Some attenuation with temperature change",
            "Attenuation with temperature change",
        ),
    }
}

/// The seed's numbers for table 3's metrics (the seed column).
fn seed_values(id: &str) -> (Option<f64>, Option<f64>) {
    match id {
        "hokuyo_utm30lx" | "ibeo_lux" => (Some(4.0), Some(1.0)),
        "hp_webcam" | "kinect_rgb" => (Some(8.0), Some(1.0)),
        "atn_night_vision" => (None, Some(4.0)),
        _ => (None, None),
    }
}

/// The mean of `f` over the test's clear (pre-ignition) samples; NaN without finite values.
fn clear_mean(cfg: &Ch2SmallFile, test: &TestRun, f: impl Fn(&Sample) -> f64) -> f64 {
    let v: Vec<f64> = test
        .samples
        .iter()
        .filter(|s| s.t_s < cfg.baseline_until_s)
        .map(f)
        .filter(|v| v.is_finite())
        .collect();
    if v.is_empty() {
        f64::NAN
    } else {
        v.iter().sum::<f64>() / v.len() as f64
    }
}

/// `|v - clear| / |clear|`; 1 (a lost signal) where either is not finite or `clear` is 0.
fn relative_change(v: f64, clear: f64) -> f64 {
    if !v.is_finite() || !clear.is_finite() || clear == 0.0 {
        1.0
    } else {
        (v - clear).abs() / clear.abs()
    }
}

/// The largest excess, over the samples, of sensor `k`'s change from clear in `test` over its
/// change at the same time in the counterfactual `without` (the same test with one cause
/// removed), %.
fn effect(cfg: &Ch2SmallFile, test: &TestRun, without: &TestRun, k: usize) -> f64 {
    let (a, b) = (
        clear_mean(cfg, test, |s| s.signals[k]),
        clear_mean(cfg, without, |s| s.signals[k]),
    );
    test.samples
        .iter()
        .zip(&without.samples)
        .filter(|(s, _)| s.t_s >= cfg.baseline_until_s)
        .map(|(s, w)| 100.0 * (relative_change(s.signals[k], a) - relative_change(w.signals[k], b)))
        .fold(0.0, f64::max)
}

fn describe(j: &Judgement) -> String {
    match (j.attenuation_visibility_m, j.failure_visibility_m) {
        (None, None) => format!("No effect (largest change {:.1}%)", j.max_change_pct),
        (Some(a), None) => format!("Attenuation at {a:.1} m visibility; no failure"),
        (Some(a), Some(f)) => format!("Attenuation at {a:.1} m visibility; failure at {f:.1} m visibility"),
        (None, Some(f)) => format!("Failure at {f:.1} m visibility"),
    }
}

impl Experiment for Ch2SmallScaleExperiment {
    fn id(&self) -> &'static str {
        "ch2-small-scale"
    }

    fn description(&self) -> &'static str {
        "Eleven sensors in the small-scale apparatus through dense latex and light propane smoke (section 2.3.1, table 3)"
    }

    fn config_name(&self) -> Option<&'static str> {
        Some("ch2")
    }

    fn scene_keys(&self) -> Option<crate::experiments::SceneKeys> {
        Some(crate::experiments::SceneKeys {
            scenario: "small_scale.scenario",
            clear: &[],
        })
    }

    fn run(&self, options: &RunOptions, out: &mut ExperimentOutput) -> Result<(), EvalError> {
        let (text, file) = options.config_text(self)?;
        let mut ch2 = Ch2::from_toml(&text, &file)?;
        ch2.set_seed(options.seed);
        let run = run_small_scale(&ch2, options.seed, options.scale == Scale::Quick)?;
        write_small_scale(&ch2, &run, out)
    }
}

/// The index of sensor `id` in [`SENSORS`] (0 if unknown).
fn k_of(id: &str) -> usize {
    SENSORS.iter().position(|s| s.id == id).unwrap_or(0)
}

/// The four small-scale tests a result is written from.
#[derive(Clone, Copy)]
struct Tests<'a> {
    dense: &'a TestRun,
    light: &'a TestRun,
    /// The light test with the flame's light removed.
    no_flame: &'a TestRun,
    /// The light test with the gas at ambient temperature.
    cold_gas: &'a TestRun,
}

impl<'a> Tests<'a> {
    fn of(run: &'a SmallScaleRun) -> Result<Self, EvalError> {
        let test = |n: &str| {
            run.test(n)
                .ok_or_else(|| EvalError::Usage(format!("ch2-small-scale: test {n} did not run")))
        };
        Ok(Self {
            dense: test("dense")?,
            light: test("light")?,
            no_flame: test("light_without_flame")?,
            cold_gas: test("light_ambient_gas")?,
        })
    }
}

/// Writes the small-scale result: the LIDARs' footprints, the signals, figures 5-13 and 18,
/// table 3 with its summary rows, and the notes.
fn write_small_scale(ch2: &Ch2, run: &SmallScaleRun, out: &mut ExperimentOutput) -> Result<(), EvalError> {
    let cfg = &ch2.config.small_scale;
    let tests = Tests::of(run)?;
    write_footprints(ch2, out);
    write_signals(run, out)?;
    write_signal_figures(tests, out)?;
    write_figure18(cfg, tests.dense, out)?;
    let rows = table3_rows(cfg, tests, out);
    write_sonar_errors(tests.light, out);
    write_target_contrast(cfg, tests, out);
    write_test_extremes(tests, out);
    write_table3(&rows, out)?;
    out.note(&notes(cfg, tests, &rows));
    Ok(())
}

/// The LIDARs' beam footprints (summary rows).
fn write_footprints(ch2: &Ch2, out: &mut ExperimentOutput) {
    for id in ["hokuyo_utm30lx", "ibeo_lux"] {
        if let Some(l) = ch2.dense.rig.lidars.iter().find(|l| l.name == id) {
            let m = &l.model;
            out.summary.push(
                &format!("lidar.sub_rays.{}", m.name),
                Some(m.sub_rays as f64),
                None,
                "rays",
                &format!(
                    "sub-rays per beam over a top-hat footprint of {} x {} deg (along x across the scan); \
                     7 against 37 changes a hallway scan's returns, mean range and intensity by under 1% (tested)",
                    m.divergence_deg[0], m.divergence_deg[1]
                ),
            );
        }
    }
}

/// `signals_<test>.csv`: every sample of every test.
fn write_signals(run: &SmallScaleRun, out: &mut ExperimentOutput) -> Result<(), EvalError> {
    for test in &run.tests {
        let mut header: Vec<String> = vec!["t_s".into(), "visibility_m".into(), "gas_temperature_c".into()];
        header.extend(SENSORS.iter().map(|s| s.id.to_string()));
        header.extend(
            [
                "senscomp_6500_true_m",
                "senscomp_6500_corrected_m",
                "maxbotix_7092_true_m",
                "maxbotix_7092_corrected_m",
                "ibeo_lux_first_echo_m",
                "flir_sc655_target_contrast",
                "flir_tau320_target_contrast",
            ]
            .map(String::from),
        );
        let rows: Vec<Vec<Option<f64>>> = test
            .samples
            .iter()
            .map(|s| {
                let mut r = vec![Some(s.t_s), Some(s.visibility_m), Some(s.gas_c)];
                r.extend(s.signals.iter().map(|v| v.is_finite().then_some(*v)));
                for v in [
                    s.sonar_truth[0],
                    s.sonar_corrected[0],
                    s.sonar_truth[1],
                    s.sonar_corrected[1],
                    s.ibeo_first_m,
                    s.target_contrast[0],
                    s.target_contrast[1],
                ] {
                    r.push(v.is_finite().then_some(v));
                }
                r
            })
            .collect();
        let h: Vec<&str> = header.iter().map(|s| s.as_str()).collect();
        out.write_csv(&format!("signals_{}.csv", test.name), &h, &rows)?;
    }
    Ok(())
}

/// Figures 5-13: visibility and gas temperature, and every sensor's signal in both tests.
fn write_signal_figures(tests: Tests, out: &ExperimentOutput) -> Result<(), EvalError> {
    let Tests { dense, light, .. } = tests;
    let both = [("dense", dense), ("light", light)];
    // Figures 5 and 8 show the light test first, as the seed's do.
    let light_first = [("light", light), ("dense", dense)];
    let signal = |name: &str, ids: &[&str], y: &str| signal_figure(name, ids, y, both);
    let figures = [
        figure5_visibility_temperature(light_first),
        signal("figure6_hokuyo_utm30lx", &["hokuyo_utm30lx"], "range (m)"),
        figure7_ibeo_lux(both),
        figure8_sonar(light_first),
        signal(
            "figure9_visual_cameras",
            &["hp_webcam", "kinect_rgb"],
            "edge pixels",
        ),
        signal(
            "figure10_kinect_depth",
            &["kinect_depth"],
            "fraction of pixels with true depth",
        ),
        figure11_thermal_cameras(both),
        signal("figure12_night_vision", &["atn_night_vision"], "edge pixels"),
        signal("figure13_radar", &["micropilot_m"], "range (m)"),
    ];
    for (name, panels) in &figures {
        let cols = 2;
        let rows = panels.len().div_ceil(cols);
        line_chart(
            &out.path(&format!("{name}.png")),
            panels,
            rows,
            cols,
            (1100, 380 * rows as u32),
        )?;
        write_panels_csv(out, &format!("{name}.csv"), panels)?;
    }
    Ok(())
}

/// The two tests, named, in a figure's panel order.
type NamedTests<'a> = [(&'static str, &'a TestRun); 2];

/// A signal of a test over time.
fn time_series(test: &TestRun, name: &str, color: usize, f: &dyn Fn(&Sample) -> f64) -> Series {
    Series {
        name: name.into(),
        points: test.samples.iter().map(|s| (s.t_s, f(s))).collect(),
        color,
        markers: false,
        thin: false,
    }
}

/// A panel of signals over time.
fn time_panel(title: &str, y: &str, series: Vec<Series>) -> Panel {
    Panel {
        x_log: false,
        y_log: false,
        title: title.into(),
        x_label: "time (s)".into(),
        y_label: y.into(),
        series,
        x_range: None,
        y_range: None,
    }
}

/// One panel per test, one series per sensor signal.
fn signal_figure(name: &str, ids: &[&str], y: &str, tests: NamedTests) -> (String, Vec<Panel>) {
    (
        name.into(),
        tests
            .iter()
            .map(|(n, t)| {
                time_panel(
                    &format!("{n} smoke"),
                    y,
                    ids.iter()
                        .enumerate()
                        .map(|(c, id)| {
                            let k = k_of(id);
                            time_series(t, id, c, &move |s: &Sample| s.signals[k])
                        })
                        .collect(),
                )
            })
            .collect(),
    )
}

/// Figure 5: each test's visibility and gas temperature.
fn figure5_visibility_temperature(tests: NamedTests) -> (String, Vec<Panel>) {
    (
        "figure5_visibility_temperature".into(),
        tests
            .iter()
            .flat_map(|(n, t)| {
                [
                    time_panel(
                        &format!("{n}: visibility"),
                        "visibility (m)",
                        vec![time_series(t, "laser extinction", 0, &|s| {
                            s.visibility_m.min(50.0)
                        })],
                    ),
                    time_panel(
                        &format!("{n}: gas temperature"),
                        "temperature (C)",
                        vec![time_series(t, "0.15 m below the ceiling", 1, &|s| s.gas_c)],
                    ),
                ]
            })
            .collect(),
    )
}

/// Figure 7: the IBEO's first and last echo.
fn figure7_ibeo_lux(tests: NamedTests) -> (String, Vec<Panel>) {
    let k = k_of("ibeo_lux");
    (
        "figure7_ibeo_lux".into(),
        tests
            .iter()
            .map(|(n, t)| {
                time_panel(
                    &format!("{n} smoke"),
                    "range (m)",
                    vec![
                        time_series(t, "first echo", 0, &|s| s.ibeo_first_m),
                        time_series(t, "last echo", 1, &move |s: &Sample| s.signals[k]),
                    ],
                )
            })
            .collect(),
    )
}

/// Figure 8: the sonars' readings, the temperature-corrected one and the true range.
fn figure8_sonar(tests: NamedTests) -> (String, Vec<Panel>) {
    (
        "figure8_sonar".into(),
        tests
            .iter()
            .map(|(n, t)| {
                time_panel(
                    &format!("{n} smoke"),
                    "range (m)",
                    vec![
                        time_series(t, "maxbotix_7092", 0, &|s| s.signals[3]),
                        time_series(t, "maxbotix_7092 corrected", 1, &|s| s.sonar_corrected[1]),
                        time_series(t, "senscomp_6500", 2, &|s| s.signals[2]),
                        time_series(t, "true range", 6, &|s| s.sonar_truth[1]),
                    ],
                )
            })
            .collect(),
    )
}

/// Figure 11: the thermal cameras' edge counts, then each test's heated-target contrast.
fn figure11_thermal_cameras(tests: NamedTests) -> (String, Vec<Panel>) {
    let mut thermal = signal_figure(
        "figure11_thermal_cameras",
        &["flir_sc655", "flir_tau320"],
        "edge pixels",
        tests,
    );
    for (n, t) in tests {
        thermal.1.push(time_panel(
            &format!("{n} smoke: 100 C target contrast"),
            "counts",
            vec![
                time_series(t, "flir_sc655", 0, &|s| s.target_contrast[0]),
                time_series(t, "flir_tau320", 1, &|s| s.target_contrast[1]),
            ],
        ));
    }
    thermal
}

/// Figure 18: response relative to clear against visibility (dense test).
fn write_figure18(cfg: &Ch2SmallFile, dense: &TestRun, out: &ExperimentOutput) -> Result<(), EvalError> {
    let rel = |k: usize, f: &dyn Fn(&Sample) -> f64| -> Vec<(f64, f64)> {
        let clear = judge(cfg, dense, k).clear;
        dense
            .samples
            .iter()
            .filter(|s| s.t_s >= cfg.baseline_until_s && s.visibility_m < 100.0)
            .map(|s| (s.visibility_m, f(s) / clear))
            .collect()
    };
    let fig18 = vec![Panel {
        x_log: false,
        y_log: false,
        title: "Response against visibility, dense smoke (1 = clear)".into(),
        x_label: "visibility (m)".into(),
        y_label: "signal / clear signal".into(),
        series: vec![
            Series {
                name: "LIDAR (hokuyo)".into(),
                points: rel(0, &|s| s.signals[0]),
                color: 0,
                markers: true,
                thin: true,
            },
            Series {
                name: "sonar, corrected (maxbotix)".into(),
                points: rel(3, &|s| s.sonar_corrected[1]),
                color: 1,
                markers: true,
                thin: true,
            },
            Series {
                name: "radar".into(),
                points: rel(10, &|s| s.signals[10]),
                color: 2,
                markers: true,
                thin: true,
            },
            Series {
                name: "visual camera edges (webcam)".into(),
                points: rel(4, &|s| s.signals[4]),
                color: 3,
                markers: true,
                thin: true,
            },
        ],
        x_range: Some((0.0, 30.0)),
        y_range: Some((0.0, 1.3)),
    }];
    line_chart(
        &out.path("figure18_visibility_response.png"),
        &fig18,
        1,
        1,
        (900, 500),
    )?;
    write_panels_csv(out, "figure18_visibility_response.csv", &fig18)?;
    Ok(())
}

/// Table 3's rows, every sensor judged in the dense and the light test, and their summary
/// rows.
fn table3_rows(cfg: &Ch2SmallFile, tests: Tests, out: &mut ExperimentOutput) -> Vec<Vec<String>> {
    let Tests {
        dense,
        light,
        no_flame,
        cold_gas,
    } = tests;
    let mut rows = Vec::new();
    for (k, s) in SENSORS.iter().enumerate() {
        let jd = judge(cfg, dense, k);
        let jl = judge(cfg, light, k);
        let (seed_dense, seed_light) = seed_table3(s.id);
        let flame_effect = effect(cfg, light, no_flame, k);
        let temperature_effect = effect(cfg, light, cold_gas, k);
        let light_text = light_test_text(cfg, jl.max_change_pct, flame_effect, temperature_effect);
        let opt = |v: Option<f64>| v.map(|v| format!("{v:.2}")).unwrap_or_default();
        rows.push(vec![
            s.id.to_string(),
            s.signal.to_string(),
            opt(jd.attenuation_visibility_m),
            opt(jd.failure_visibility_m),
            describe(&jd),
            format!("{:.1}", jl.max_change_pct),
            format!("{temperature_effect:.1}"),
            format!("{flame_effect:.1}"),
            light_text,
            seed_dense.to_string(),
            seed_light.to_string(),
        ]);
        let (seed_att, seed_fail) = seed_values(s.id);
        let vis_note = |what: &str| {
            format!(
                "visibility (laser, C = 2.3) when the {} first {what}, interpolated between the 5-s readings (linear in the signal's measure, the extinction coefficient likewise); empty: never",
                s.signal
            )
        };
        let att_what = format!("changes by {:.0}%", 100.0 * cfg.attenuation_change);
        let fail_what = match s.kind {
            SignalKind::Range => format!("is off by {:.0}% or lost", 100.0 * cfg.range_failure_change),
            SignalKind::Image => format!("falls below {:.0}% of clear", 100.0 * cfg.image_failure_fraction),
        };
        out.summary.push(
            &format!("{}.dense.attenuation_visibility_m", s.id),
            jd.attenuation_visibility_m,
            seed_att,
            "m",
            &vis_note(&att_what),
        );
        out.summary.push(
            &format!("{}.dense.failure_visibility_m", s.id),
            jd.failure_visibility_m,
            seed_fail,
            "m",
            &vis_note(&fail_what),
        );
        out.summary.push(
            &format!("{}.light.max_change_pct", s.id),
            Some(jl.max_change_pct),
            if matches!(
                s.id,
                "hokuyo_utm30lx" | "ibeo_lux" | "hp_webcam" | "kinect_rgb" | "flir_sc655" | "flir_tau320" | "micropilot_m"
            ) {
                Some(100.0 * cfg.attenuation_change)
            } else {
                None
            },
            "%",
            "largest change of the signal from clear over the light test; seed: under 10 where table 3 says 'No effect' (no 10% change)",
        );
        out.summary.push(
            &format!("{}.light.flame_light_effect_pct", s.id),
            Some(flame_effect),
            None,
            "%",
            "largest excess, sample by sample, of the change with the flame's light over the change without it (the flame at ambient temperature)",
        );
        out.summary.push(
            &format!("{}.light.gas_temperature_effect_pct", s.id),
            Some(temperature_effect),
            None,
            "%",
            "largest excess, sample by sample, of the change with the hot gas over the change with the gas at ambient temperature",
        );
    }
    rows
}

/// Table 3's light-test column for one sensor: "No effect" below the attenuation change, else
/// the largest change with its causes (flame light, gas temperature, else the smoke), from the
/// effects (%) of the counterfactual runs.
fn light_test_text(
    cfg: &Ch2SmallFile,
    max_change_pct: f64,
    flame_effect: f64,
    temperature_effect: f64,
) -> String {
    let threshold_pct = 100.0 * cfg.attenuation_change;
    if max_change_pct < threshold_pct {
        return format!("No effect (largest change {max_change_pct:.1}%)");
    }
    let mut causes = Vec::new();
    if flame_effect >= threshold_pct {
        causes.push("flame light");
    }
    if temperature_effect >= threshold_pct {
        causes.push("gas temperature");
    }
    if causes.is_empty() {
        causes.push("smoke");
    }
    format!("Changes by up to {max_change_pct:.1}% ({})", causes.join(", "))
}

/// The sonars' largest light-test errors, raw and corrected (summary rows).
fn write_sonar_errors(light: &TestRun, out: &mut ExperimentOutput) {
    for (j, id) in ["senscomp_6500", "maxbotix_7092"].iter().enumerate() {
        let k = k_of(id);
        let err = |f: &dyn Fn(&Sample) -> f64| {
            light
                .samples
                .iter()
                .map(|s| 100.0 * (f(s) / s.sonar_truth[j] - 1.0).abs())
                .filter(|v| v.is_finite())
                .fold(0.0, f64::max)
        };
        out.summary.push(
            &format!("{id}.light.max_error_pct"),
            Some(err(&|s| s.signals[k])),
            Some(20.0),
            "%",
            "largest error against the true range over the light test; seed: 10-20% (section 2.3.1.2)",
        );
        out.summary.push(
            &format!("{id}.light.corrected_max_error_pct"),
            Some(err(&|s| s.sonar_corrected[j])),
            None,
            "%",
            "the same after the correction with the path's mean gas temperature (eq. 3)",
        );
    }
}

/// The largest changes of the thermal cameras' 100 C target contrast (summary rows).
fn write_target_contrast(cfg: &Ch2SmallFile, tests: Tests, out: &mut ExperimentOutput) {
    let Tests { dense, light, .. } = tests;
    for (j, id) in ["flir_sc655", "flir_tau320"].iter().enumerate() {
        let change = |t: &TestRun| {
            let c = clear_mean(cfg, t, |s| s.target_contrast[j]);
            t.samples
                .iter()
                .map(|s| 100.0 * (s.target_contrast[j] / c - 1.0).abs())
                .filter(|v| v.is_finite())
                .fold(0.0, f64::max)
        };
        out.summary.push(
            &format!("{id}.dense.target_contrast_change_pct"),
            Some(change(dense)),
            None,
            "%",
            "largest change of the 100 C target's contrast against the ceiling over the dense test",
        );
        out.summary.push(
            &format!("{id}.light.target_contrast_change_pct"),
            Some(change(light)),
            None,
            "%",
            "the same over the light test",
        );
    }
}

/// The dense test's lowest visibility and the light test's hottest gas (summary rows).
fn write_test_extremes(tests: Tests, out: &mut ExperimentOutput) {
    let Tests { dense, light, .. } = tests;
    let min_vis = dense
        .samples
        .iter()
        .map(|s| s.visibility_m)
        .fold(f64::INFINITY, f64::min);
    out.summary.push(
        "dense.min_visibility_m",
        Some(min_vis),
        None,
        "m",
        "lowest laser visibility of the dense test; seed: below 1 m within the first minute; by construction (the dense test's visibility history is shaped on figure 5b)",
    );
    out.summary.push(
        "light.max_gas_temperature_c",
        Some(
            light
                .samples
                .iter()
                .map(|s| s.gas_c)
                .fold(f64::NEG_INFINITY, f64::max),
        ),
        Some(250.0),
        "C",
        "thermocouple 0.15 m below the ceiling; seed: about 250 C; by construction (the light test's temperature history is shaped on figure 5a's 250 C peak)",
    );
}

/// `table3.csv`.
fn write_table3(rows: &[Vec<String>], out: &ExperimentOutput) -> Result<(), EvalError> {
    out.write_text_csv(
        "table3.csv",
        &[
            "sensor",
            "signal",
            "dense_attenuation_visibility_m",
            "dense_failure_visibility_m",
            "dense (ours)",
            "light_max_change_pct",
            "light_gas_temperature_effect_pct",
            "light_flame_light_effect_pct",
            "light (ours)",
            "dense (seed)",
            "light (seed)",
        ],
        rows,
    )?;
    Ok(())
}

/// The notes: table 3 beside the seed's, and where ours differs, and why.
fn notes(cfg: &Ch2SmallFile, tests: Tests, rows: &[Vec<String>]) -> String {
    let Tests {
        dense,
        light,
        no_flame,
        ..
    } = tests;
    let mut notes = String::from(
        "Table 3 computed from the simulated signals (`table3.csv`): each sensor's signal against its clear value \
         (the readings before ignition at 10 s), visibility from the simulated laser extinction system. The \
         effects of gas temperature and flame light are separated by re-running the light test with the gas at \
         ambient temperature and with the flame's light removed.\n\n| sensor | dense (ours) | dense (seed) | light (ours) | light (seed) |\n|---|---|---|---|---|\n",
    );
    for r in rows {
        notes.push_str(&format!(
            "| {} | {} | {} | {} | {} |\n",
            r[0], r[4], r[9], r[8], r[10]
        ));
    }
    let j = |id: &str, t: &TestRun| judge(cfg, t, k_of(id));
    let f = |v: Option<f64>| v.map(|v| format!("{v:.1} m")).unwrap_or_else(|| "never".into());
    notes.push_str(&format!(
        "\nWhere ours differs, and why:\n\n\
         - LIDARs: ours keep the ceiling until the smoke's own echo outgrows it and then jump to the layer (Hokuyo \
         attenuation {}, failure {}); the seed saw the distance affected from 4 m. Our beams have a footprint \
         (7 sub-rays over the divergence), but the smoke's return is taken along the axis for the whole \
         footprint, and the overlap function is still a smooth step between two assumed ranges, which set \
         where the layer's echo overtakes the ceiling. The IBEO reports its last echo, and its receiver is about 25 \
         times as sensitive as the UTM-30LX's (both set from their datasheets' ranges on a 10% target, 50 m and \
         10 m), so its last echo stays on the ceiling for as long as the ceiling's return clears its threshold \
         (attenuation {}, failure {}); `sensitivity` varies that noise over its range.\n\
         - Visual cameras: the edge metric with a fixed threshold is sensitive to the contrast of each camera's view: \
         the Kinect camera's ceiling edges lie near the threshold and lose 10% already at {}, the webcam's at {} \
         (seed: 8 m for both). In the light test the propane layer's dip to 5 m visibility costs the Kinect \
         camera {:.0}% of its edges (seed: no effect).\n\
         - Sonars: {:.1}% short at most in the light test (seed 10-20%): the uniform layer holds the thermocouple's \
         temperature over its whole depth, where the seed's layer was cooler below the thermocouple.\n\
         - Thermal cameras: edges unchanged in both tests, as the seed; the heated target's contrast against the \
         ceiling drops by up to {:.0}% (Tau 320) in the dense test (soot's LWIR extinction from its refractive index \
         and fractal-aggregate optics, appA-smoke's optics figure, and the warm gas's own emission), which the seed's \
         images did not show.\n\
         - Night vision: fails at {} in dense smoke (seed: about 4 m); flame light changes it by {:.0}% more than \
         the same test without the flame's light (seed: flooded during the whole light test).\n",
        f(j("hokuyo_utm30lx", dense).attenuation_visibility_m),
        f(j("hokuyo_utm30lx", dense).failure_visibility_m),
        f(j("ibeo_lux", dense).attenuation_visibility_m),
        f(j("ibeo_lux", dense).failure_visibility_m),
        f(j("kinect_rgb", dense).attenuation_visibility_m),
        f(j("hp_webcam", dense).attenuation_visibility_m),
        j("kinect_rgb", light).max_change_pct,
        light
            .samples
            .iter()
            .map(|s| 100.0 * (1.0 - s.signals[k_of("maxbotix_7092")] / s.sonar_truth[1]))
            .filter(|v| v.is_finite())
            .fold(0.0, f64::max),
        dense
            .samples
            .iter()
            .map(|s| s.target_contrast[1])
            .filter(|v| v.is_finite())
            .fold(f64::NAN, |m: f64, v| if m.is_nan() { v } else { m.min(v) })
            .mul_add(-100.0 / clear_mean(cfg, dense, |s| s.target_contrast[1]), 100.0),
        f(j("atn_night_vision", dense).failure_visibility_m),
        effect(cfg, light, no_flame, k_of("atn_night_vision")),
    ));
    notes
}
