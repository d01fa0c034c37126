//! `ch3-filters-object` and `ch3-filters-boundary`: the filter-selection sweeps of section
//! 3.5.1. Each job is one filter setting on one scene: offset alignment of every frame, the
//! filter (on the frame history for temporal filters), undistortion (the simulated pairs are
//! rectified but for lens distortion), Sobel gradient magnitude, and bi-directional SAD at
//! every stereo setting of table 8, scored against exact truth as section 3.5.1.1 scores.

use super::super::ch2::write_panels_csv;
use crate::EvalError;
use crate::experiments::{Experiment, RunOptions, Scale};
use crate::figures::{BarPanel, bar_chart};
use crate::output::ExperimentOutput;
use glam::DVec3;
use pipeline::Image;
use pipeline::alignment::{AlignMethod, AlignOptions, align};
use pipeline::calibration::undistort_map;
use pipeline::filter::{FilterInfo, filter_infos};
use pipeline::stereo::{BiSad, sobel_magnitude};
use rayon::prelude::*;
use scenarios::Scenario;
use sim::camera::{CameraImage, StereoRenderer};
use sim::geometry::Viewpoint;
use std::collections::BTreeMap;
use std::time::Instant;

/// Object location (section 3.5.1.1.1) or boundary location (3.5.1.1.2).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sweep {
    /// Per-target accuracy in the bucket and heater scene.
    Object,
    /// Whole-scene accuracy in the hallway.
    Boundary,
}

impl Sweep {
    fn name(self) -> &'static str {
        match self {
            Sweep::Object => "object",
            Sweep::Boundary => "boundary",
        }
    }

    /// The experiment running the sweep.
    fn experiment(self) -> &'static dyn Experiment {
        match self {
            Sweep::Object => &Ch3FiltersObjectExperiment,
            Sweep::Boundary => &Ch3FiltersBoundaryExperiment,
        }
    }
}

/// Where the sweeps' scene of the user's is named in the chapter 3 configuration.
const SWEEP_SCENE: crate::experiments::SceneKeys = crate::experiments::SceneKeys {
    scenario: "sweep_scene.scenario",
    clear: &[],
};

/// The `ch3-filters-object` experiment.
pub struct Ch3FiltersObjectExperiment;
/// The `ch3-filters-boundary` experiment.
pub struct Ch3FiltersBoundaryExperiment;

/// Filters the boundary sweep leaves out for their processing time, as the seed did.
const BOUNDARY_DROPPED: [&str; 3] = ["StereoNLMeans", "StereoAvgWv", "StereoWMeanWv"];

/// The seed's top settings where they differ from the filters' defaults (tables 17 and 19,
/// "Total" columns; the defaults are table 17's).
fn top_setting(sweep: Sweep, filter: &str) -> Vec<(&'static str, &'static str)> {
    match (sweep, filter) {
        (_, "StereoWienF") => vec![("noise_level", "256")],
        (Sweep::Boundary, "StereoAvgT") => vec![("number_of_frames", "7")],
        (Sweep::Boundary, "StereoWMeanT") => vec![("number_of_frames", "9")],
        (Sweep::Boundary, "StereoAvgST") => vec![("number_of_frames", "7")],
        (Sweep::Boundary, "StereoWMeanST") => vec![
            ("spatial_color_closeness_used", "1"),
            ("temporal_color_closeness_used", "0"),
            ("power_of_temporal_color_closeness", "1"),
            ("number_of_frames", "7"),
        ],
        (Sweep::Boundary, "StereoFrS") => vec![("box_size", "5"), ("cut_frequency_1", "1")],
        (Sweep::Boundary, "StereoFrT") => vec![("number_of_frames", "15"), ("cut_frequency_1", "4")],
        (Sweep::Boundary, "StereoWienFWv") => {
            vec![("noise_level", "40000"), ("noise_level_low_frequency", "100")]
        }
        (Sweep::Boundary, "StereoWienFC") => {
            vec![("noise_level", "32"), ("number_of_consecutive_applications", "5")]
        }
        _ => vec![],
    }
}

/// Table 6's discrete values of a parameter (`None` where they depend on another parameter).
fn table6_values(text: &str) -> Option<Vec<String>> {
    if let Some((a, rest)) = text.split_once(" by ")
        && let Some((step, b)) = rest.split_once(" to ")
    {
        let (a, step, b): (f64, f64, f64) = (
            a.trim().parse().ok()?,
            step.trim().parse().ok()?,
            b.trim().parse().ok()?,
        );
        let n = ((b - a) / step).round() as usize;
        return Some(
            (0..=n)
                .map(|i| format!("{}", ((a + i as f64 * step) * 1000.0).round() / 1000.0))
                .collect(),
        );
    }
    if text.contains('(') || text.contains('*') {
        return None;
    }
    Some(
        text.split(',')
            .map(|v| v.trim().to_string())
            .filter(|v| !v.is_empty())
            .collect(),
    )
}

/// One job of a sweep: a filter setting.
#[derive(Clone, Debug, PartialEq)]
pub struct Job {
    /// Filter name (`none` for the unfiltered case).
    pub filter: String,
    /// Its parameters.
    pub params: Vec<(String, String)>,
}

impl Job {
    fn label(&self) -> String {
        self.params
            .iter()
            .map(|(k, v)| format!("{k}={v}"))
            .collect::<Vec<_>>()
            .join(" ")
    }
}

/// Table 6's values of a cut frequency given the window (`box_size` or `number_of_frames`)
/// and, for the second, the first cut: `0.25 (w - 1)` (or `FCut1`) by 1 to `0.5 (w - 1)`.
fn cut_values(window: f64, from: Option<f64>) -> Vec<String> {
    let lo = from.unwrap_or((0.25 * (window - 1.0)).ceil());
    let hi = (0.5 * (window - 1.0)).floor();
    let mut v = Vec::new();
    let mut x = lo;
    while x <= hi + 1e-9 {
        v.push(format!("{x}"));
        x += 1.0;
    }
    v
}

/// Every combination of table 6's values for one filter (the `--full` grid): cut
/// frequencies follow their window, the second cut only for band-pass and notch filters, the
/// low-frequency wavelet noise level at most the noise level.
fn full_grid(info: &FilterInfo) -> Vec<Vec<(String, String)>> {
    let mut combos: Vec<Vec<(String, String)>> = vec![Vec::new()];
    for p in info.params {
        let mut next = Vec::new();
        for c in &combos {
            let get = |k: &str| {
                c.iter()
                    .find(|(key, _)| key == k)
                    .and_then(|(_, v)| v.parse::<f64>().ok())
            };
            let values: Vec<String> = match p.key {
                "cut_frequency_1" => {
                    let w = get("box_size").or(get("number_of_frames")).unwrap_or(11.0);
                    cut_values(w, None)
                }
                "cut_frequency_2" => {
                    let kind = c
                        .iter()
                        .find(|(k, _)| k == "type")
                        .map(|(_, v)| v.as_str())
                        .unwrap_or("low-pass");
                    if matches!(kind, "band-pass" | "notch") {
                        let w = get("box_size").or(get("number_of_frames")).unwrap_or(11.0);
                        cut_values(w, get("cut_frequency_1"))
                    } else {
                        vec![]
                    }
                }
                "noise_level_low_frequency" => table6_values("5,10,50,80,100,1000,10000,20000,40000")
                    .unwrap_or_default()
                    .into_iter()
                    .filter(|v| v.parse::<f64>().ok() <= get("noise_level"))
                    .collect(),
                _ => table6_values(p.table6).unwrap_or_default(),
            };
            if values.is_empty() {
                next.push(c.clone());
            }
            for v in values {
                let mut c = c.clone();
                c.push((p.key.to_string(), v));
                next.push(c);
            }
        }
        combos = next;
    }
    combos
}

/// The jobs of a sweep at a scale: `--quick` each filter at the seed's top setting; default
/// also every table 6 value of each parameter, one parameter at a time; `--full` the complete
/// table 6 grid (tens of thousands of jobs: run it as shards).
pub fn jobs(sweep: Sweep, scale: Scale) -> Result<Vec<Job>, EvalError> {
    let mut out = vec![Job {
        filter: "none".into(),
        params: vec![],
    }];
    let infos: Vec<FilterInfo> = filter_infos()
        .into_iter()
        .filter(|f| f.name.starts_with("Stereo"))
        .filter(|f| sweep == Sweep::Object || !BOUNDARY_DROPPED.contains(&f.name))
        .collect();
    for info in infos {
        if scale == Scale::Full {
            for params in full_grid(&info) {
                if pipeline::filter::build(info.name, &params).is_ok() {
                    out.push(Job {
                        filter: info.name.into(),
                        params,
                    });
                }
            }
            continue;
        }
        let top = top_setting(sweep, info.name);
        let base: Vec<(String, String)> = top.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect();
        out.push(Job {
            filter: info.name.into(),
            params: base.clone(),
        });
        if scale == Scale::Default {
            for p in info.params {
                let Some(values) = table6_values(p.table6) else {
                    continue;
                };
                let current = base
                    .iter()
                    .find(|(k, _)| k == p.key)
                    .map(|(_, v)| v.clone())
                    .unwrap_or_else(|| p.default.to_string());
                for v in values.into_iter().filter(|v| *v != current) {
                    let mut params: Vec<(String, String)> =
                        base.iter().filter(|(k, _)| k != p.key).cloned().collect();
                    params.push((p.key.to_string(), v));
                    // Settings the filter refuses (e.g. a temporal cut beyond (N - 1) / 2)
                    // are not jobs.
                    if pipeline::filter::build(info.name, &params).is_ok() {
                        out.push(Job {
                            filter: info.name.into(),
                            params,
                        });
                    }
                }
            }
        }
    }
    Ok(out)
}

/// The frames of one scene, aligned, with what scoring needs.
struct SceneData {
    name: String,
    left: Vec<Image<f32>>,
    right: Vec<Image<f32>>,
    undistort: (pipeline::calibration::Remap, pipeline::calibration::Remap),
    /// Object location: per target, (pixel indices, closest, second-closest disparity).
    targets: Vec<(String, Vec<usize>, f32, f32)>,
    /// Boundary location: per pixel, the true disparity and the accepted deviation.
    truth: Vec<(usize, f32, f32)>,
}

/// Frames rendered per scene (table 6's longest temporal window).
const FRAMES: usize = 27;

fn scene_data(sweep: Sweep, scene: &SweepSceneSpec, seed: u64) -> Result<SceneData, EvalError> {
    let SweepSceneSpec {
        name,
        scenario,
        targets: target_names,
        ..
    } = scene;
    if sweep == Sweep::Object && target_names.is_empty() {
        return Err(EvalError::Scene(format!(
            "{}: object location needs targets: --set 'sweep_scene.targets=[\"NAME\", ...]' (its objects: {})",
            scenario.name,
            scenario.object_names()
        )));
    }
    let Some(pair) = scene.pair() else {
        return Err(EvalError::Scene(format!("{}: no stereo pair", scenario.name)));
    };
    let renderer = StereoRenderer::new(
        &scenario.world.geometry,
        pair,
        sim::rng::stream_seed(seed, 0, name),
    );
    let mut left = Vec::with_capacity(FRAMES);
    let mut right = Vec::with_capacity(FRAMES);
    for k in 0..FRAMES {
        let frame = renderer.render(&scenario.world.at(k as f64 / 30.0), k as u64, true);
        let (CameraImage::Lwir(l), CameraImage::Lwir(r)) = (frame.left, frame.right) else {
            return Err(EvalError::Scene(format!(
                "{}: the pair is not LWIR",
                scenario.name
            )));
        };
        let (l, r) = (l.values(), r.values());
        // Offset alignment before the filters (section 3.5.1.1.1).
        let r = align(&l, &r, AlignMethod::Offset, &AlignOptions::default())?.right;
        left.push(l);
        right.push(r);
    }
    let cam = &pair.left.camera;
    let bf = (pair.baseline_m * cam.fx) as f32;
    let depth = sim::truth::depth_image(&scenario.world.geometry, &pair.left, 50.0);
    let mut targets = Vec::new();
    let mut truth = Vec::new();
    match sweep {
        Sweep::Object => {
            let view = Viewpoint::new(&scenario.world.geometry, pair.left.origin_in_world());
            for target in target_names {
                let Some(id) = scenario.world.geometry.find(target) else {
                    return Err(EvalError::Scene(format!("{}: no object {target}", scenario.name)));
                };
                let mut pixels = Vec::new();
                let mut disparities = Vec::new();
                for u in 0..cam.height {
                    for v in 0..cam.width {
                        let ray = DVec3::from(cam.ray_in_camera(u as f64 + 0.5, v as f64 + 0.5));
                        let dir = pair.left.world_from_camera.transform_vector(ray).normalize();
                        if view.closest_hit(dir, 50.0).is_some_and(|h| h.object == id) {
                            pixels.push(u * cam.width + v);
                            disparities.push(bf / depth.get(u, v));
                        }
                    }
                }
                disparities.sort_by(f32::total_cmp);
                let d = disparities
                    .get(disparities.len() / 2)
                    .copied()
                    .unwrap_or(f32::NAN);
                let closest = d.round();
                let second = if d >= closest {
                    closest + 1.0
                } else {
                    closest - 1.0
                };
                targets.push((target.clone(), pixels, closest, second));
            }
        }
        Sweep::Boundary => {
            // Accurate: within one disparity plus the LIDAR's 30 mm accuracy (section 3.5.1.1.2).
            for (i, &z) in depth.as_slice().iter().enumerate() {
                if z.is_finite() && z > 0.0 {
                    let d = bf / z;
                    truth.push((i, d, 1.0 + d * d * 0.03 / bf));
                }
            }
        }
    }
    Ok(SceneData {
        name: name.clone(),
        left,
        right,
        undistort: (
            undistort_map(&pair.left.camera_model()),
            undistort_map(&pair.right.camera_model()),
        ),
        targets,
        truth,
    })
}

/// One job's best stereo setting on one scene.
#[derive(Clone, Debug, PartialEq)]
pub struct JobResult {
    /// Scene name.
    pub scene: String,
    /// Accurate matches, % (per target averaged, or of the scene's truth pixels).
    pub accurate_pct: f64,
    /// Inaccurate matches, %.
    pub inaccurate_pct: f64,
    /// SAD box of the best setting.
    pub box_size: usize,
    /// SAD cutoff of the best setting.
    pub cutoff: f64,
    /// Filter time for the pair, ms.
    pub time_ms: f64,
}

fn score(sweep: Sweep, scene: &SceneData, d: &Image<f32>) -> (f64, f64) {
    let px = d.as_slice();
    match sweep {
        Sweep::Object => {
            let (mut a, mut i) = (0.0, 0.0);
            for (_, pixels, c, s) in &scene.targets {
                let (mut acc, mut inacc) = (0usize, 0usize);
                for &p in pixels {
                    let v = px[p];
                    if v.is_finite() {
                        if v == *c || v == *s {
                            acc += 1;
                        } else {
                            inacc += 1;
                        }
                    }
                }
                let n = pixels.len().max(1) as f64;
                a += 100.0 * acc as f64 / n;
                i += 100.0 * inacc as f64 / n;
            }
            let n = scene.targets.len().max(1) as f64;
            (a / n, i / n)
        }
        Sweep::Boundary => {
            let (mut acc, mut inacc) = (0usize, 0usize);
            for &(p, t, tol) in &scene.truth {
                let v = px[p];
                if v.is_finite() {
                    if (v - t).abs() <= tol {
                        acc += 1;
                    } else {
                        inacc += 1;
                    }
                }
            }
            let n = scene.truth.len().max(1) as f64;
            (100.0 * acc as f64 / n, 100.0 * inacc as f64 / n)
        }
    }
}

fn run_job(sweep: Sweep, scene: &SceneData, job: &Job) -> Result<JobResult, EvalError> {
    let last = scene.left.len() - 1;
    let start = Instant::now();
    let (fl, fr) = if job.filter == "none" {
        (scene.left[last].clone(), scene.right[last].clone())
    } else {
        let filter = pipeline::filter::build(&job.filter, &job.params)?;
        let l: Vec<&Image<f32>> = scene.left.iter().collect();
        let r: Vec<&Image<f32>> = scene.right.iter().collect();
        let (a, b, _) = pipeline::filter::apply_to_pair(filter.as_ref(), &l, &r)?;
        (a, b)
    };
    let time_ms = 1000.0 * start.elapsed().as_secs_f64();
    let (ul, ur) = (
        scene.undistort.0.apply(&fl, 0.0),
        scene.undistort.1.apply(&fr, 0.0),
    );
    let (sl, sr) = (sobel_magnitude(&ul), sobel_magnitude(&ur));
    let mut best: Option<JobResult> = None;
    for box_size in [3usize, 5] {
        // One match per box; each cutoff only drops low-margin matches (Disparity::with_cutoff).
        let sad = BiSad {
            box_size,
            min_disparity: 0,
            max_disparity: MAX_DISPARITY,
            match_quality_cutoff: 0.0,
            lr_tolerance: 1,
        };
        let matched = sad.compute(&sl, &sr)?;
        for m in [10.0, 30.0, 50.0, 70.0, 90.0] {
            let cutoff = ((box_size - 1) / 2) as f64 * m;
            let d = matched.with_cutoff(cutoff as f32);
            let (a, i) = score(sweep, scene, &d);
            if best
                .as_ref()
                .is_none_or(|b| a - i > b.accurate_pct - b.inaccurate_pct)
            {
                best = Some(JobResult {
                    scene: scene.name.clone(),
                    accurate_pct: a,
                    inaccurate_pct: i,
                    box_size,
                    cutoff,
                    time_ms,
                });
            }
        }
    }
    best.ok_or_else(|| EvalError::Usage("no stereo setting".into()))
}

/// One scene of a sweep: its name in results, the scenario, its pair (none: the first), the
/// objects object location scores, and whether it is a built-in scene (the seed's values
/// stand beside its results).
struct SweepSceneSpec {
    name: String,
    scenario: Scenario,
    stereo: Option<String>,
    targets: Vec<String>,
    builtin: bool,
}

impl SweepSceneSpec {
    /// The scene's stereo pair.
    fn pair(&self) -> Option<&sim::StereoRig> {
        match &self.stereo {
            None => self.scenario.rig.stereo.first(),
            Some(n) => self.scenario.rig.stereo.iter().find(|p| &p.name == n),
        }
    }
}

/// The scenes of a sweep: the user's one (`[sweep_scene]` of the configuration, named after
/// its scenario), or the two built-in ones, approximately isothermal and thermally diverse.
fn scenes(sweep: Sweep, options: &RunOptions) -> Result<Vec<SweepSceneSpec>, EvalError> {
    let (text, file) = options.config_text(sweep.experiment())?;
    let ch3 = scenarios::experiments::Ch3::from_toml(&text, &file)?;
    let mut scenes = match ch3.sweep_scene {
        Some(own) => vec![SweepSceneSpec {
            name: own.scene.scenario.name.clone(),
            scenario: own.scene.scenario,
            stereo: Some(own.scene.stereo),
            targets: own.targets,
            builtin: false,
        }],
        None => builtin_scenes(sweep)?
            .into_iter()
            .map(|(name, scenario)| SweepSceneSpec {
                name: name.to_string(),
                scenario,
                stereo: None,
                targets: match sweep {
                    Sweep::Object => vec!["bucket".into(), "heater".into()],
                    Sweep::Boundary => Vec::new(),
                },
                builtin: true,
            })
            .collect(),
    };
    for s in &mut scenes {
        s.scenario.set_seed(options.seed);
    }
    Ok(scenes)
}

/// The two built-in scenes of a sweep: approximately isothermal and thermally diverse.
fn builtin_scenes(sweep: Sweep) -> Result<Vec<(&'static str, Scenario)>, EvalError> {
    let set_temperature = |s: &mut Scenario, material: &str, c: f64| {
        if let Some(m) = s.world.materials.iter_mut().find(|m| m.name == material) {
            m.temperature = sim::Temperature::Constant(c + sim::ZERO_CELSIUS_K);
        }
    };
    Ok(match sweep {
        Sweep::Object => {
            let iso = scenarios::load("ch3-object-scene")?;
            let mut diverse = scenarios::load("ch3-object-scene")?;
            // Ice water in the bucket, the heater on (section 3.5.1.1.1).
            set_temperature(&mut diverse, "bucket", 2.0);
            set_temperature(&mut diverse, "heater", 70.0);
            vec![("isothermal", iso), ("diverse", diverse)]
        }
        Sweep::Boundary => {
            let diverse = scenarios::load("ch3-smoke-hallway")?;
            let mut iso = scenarios::load("ch3-smoke-hallway")?;
            // The same hallway at room temperature, without smoke: approximately isothermal,
            // with the usual stratification of a room (upper walls and pipe a kelvin or two
            // warmer, the lower pipe cooler; assumed, +-2 K).
            set_temperature(&mut iso, "wall_hot", 21.0);
            set_temperature(&mut iso, "pipe_hot", 22.0);
            set_temperature(&mut iso, "pipe_cold", 18.0);
            let ambient_k = iso.world.ambient_k;
            let optics = iso.world.smoke.optics.clone();
            iso.set_smoke(sim::smoke::Smoke::laminar(
                Box::new(sim::smoke::NoSmoke { ambient_k }),
                optics,
            ));
            vec![("isothermal", iso), ("diverse", diverse)]
        }
    })
}

/// The seed's top filters of a scene (section 3.5.1.2).
fn seed_tops(sweep: Sweep, scene: &str) -> &'static str {
    match (sweep, scene) {
        (Sweep::Object, "isothermal") => "StereoNLMeans, StereoAvgST, StereoWienFC; StereoWienFC chosen",
        (Sweep::Object, "diverse") => {
            "StereoNLMeans, StereoAvgST, then several incl. StereoWienFC and StereoAvgS"
        }
        (Sweep::Object, _) => "StereoNLMeans, StereoAvgST, StereoFrS, StereoWienFC",
        (Sweep::Boundary, "isothermal") => "StereoWienFC, StereoAniDif, StereoWienF",
        (Sweep::Boundary, "diverse") => "StereoAvgST, StereoWienFC, StereoAniDif",
        (Sweep::Boundary, _) => "StereoWienFC about 6%, StereoAniDif, StereoAvgST; unfiltered under 2%",
    }
}

/// The seed's number for a metric (boundary, combined: StereoWienFC about 6%, unfiltered under
/// 2%, section 3.5.1.2.2).
fn seed_value(sweep: Sweep, scene: &str, filter: &str) -> (Option<f64>, &'static str) {
    match (sweep, scene, filter) {
        (Sweep::Boundary, "combined", "StereoWienFC") => (Some(6.0), "seed: about 6% (section 3.5.1.2.2)"),
        (Sweep::Boundary, "combined", "none") => (Some(2.0), "seed: under 2% (section 3.5.1.2.2)"),
        _ => (None, "best setting of the filter: accurate minus inaccurate, %"),
    }
}

fn run_sweep(sweep: Sweep, options: &RunOptions, out: &mut ExperimentOutput) -> Result<(), EvalError> {
    let all_jobs = jobs(sweep, options.scale)?;
    let selected: Vec<(usize, &Job)> = all_jobs
        .iter()
        .enumerate()
        .filter(|(i, _)| options.shard.is_none_or(|(k, n)| i % n == k - 1))
        .collect();
    if selected.len() > 1000 {
        eprintln!(
            "{}: {} of {} jobs in this run (about 1 s each on 2 cores); split it with --shard K/N and join with smokebench merge",
            sweep.name(),
            selected.len(),
            all_jobs.len()
        );
    }
    let specs = scenes(sweep, options)?;
    let data: Vec<SceneData> = specs
        .iter()
        .map(|s| scene_data(sweep, s, options.seed))
        .collect::<Result<_, _>>()?;
    let bar = crate::progress::bar(selected.len() as u64, &format!("ch3 {} sweep", sweep.name()));
    let results: Vec<(usize, Vec<JobResult>)> = selected
        .par_iter()
        .map(|(i, job)| {
            let r = data
                .iter()
                .map(|scene| run_job(sweep, scene, job))
                .collect::<Result<Vec<_>, _>>();
            bar.inc(1);
            r.map(|r| (*i, r))
        })
        .collect::<Result<_, _>>()?;
    bar.finish_and_clear();
    if sweep == Sweep::Boundary {
        write_figure37(&data, out)?;
    }
    let names = scene_names(&specs);
    write_sweep(
        sweep,
        &names,
        &all_jobs,
        &results,
        options.scale,
        options.shard,
        out,
    )
}

/// The scenes a sweep's results are reported for: each scene, and `combined` (their mean)
/// where there are several.
fn scene_names(specs: &[SweepSceneSpec]) -> SceneNames {
    let mut names: Vec<String> = specs.iter().map(|d| d.name.clone()).collect();
    if names.len() > 1 {
        names.push("combined".into());
    }
    let builtin = specs.iter().all(|s| s.builtin);
    let targets: Vec<&str> = specs
        .first()
        .map(|d| d.targets.iter().map(String::as_str).collect())
        .unwrap_or_default();
    SceneNames {
        beyond_search: if builtin {
            String::new()
        } else {
            specs.iter().map(beyond_search).collect()
        },
        names,
        builtin,
        targets_text: if builtin {
            "the bucket and the heater".into()
        } else {
            format!("the targets {}", targets.join(", "))
        },
    }
}

/// The scenes of a sweep's report, and whether they are the built-in ones.
struct SceneNames {
    /// Each scene's name, then `combined` where there are several.
    names: Vec<String>,
    /// The built-in scenes (the seed's values stand beside ours).
    builtin: bool,
    /// Object location's targets, for the notes.
    targets_text: String,
    /// A user's scene: how much of it lies nearer than the searched disparities reach, for the
    /// notes (empty for the built-in scenes).
    beyond_search: String,
}

/// The largest disparity searched (table 8's stereo settings), pixels.
const MAX_DISPARITY: usize = 32;

/// The share of `spec`'s left-image pixels whose surface is nearer than the largest searched
/// disparity reaches (`B f / 32`): no setting can match them, for the notes.
fn beyond_search(spec: &SweepSceneSpec) -> String {
    let Some(pair) = spec.pair() else {
        return String::new();
    };
    let bf = pair.baseline_m * pair.left.camera.fx;
    let nearest = bf / MAX_DISPARITY as f64;
    let depth = sim::truth::depth_image(&spec.scenario.world.geometry, &pair.left, 50.0);
    let seen: Vec<f32> = depth
        .as_slice()
        .iter()
        .copied()
        .filter(|z| z.is_finite() && *z > 0.0)
        .collect();
    let near = seen.iter().filter(|z| f64::from(**z) < nearest).count();
    format!(
        " In {}, {:.1}% of the pixels with a surface in view are nearer than {nearest:.2} m (disparity above the \
         searched {MAX_DISPARITY}): no setting can match them, and they count against every filter alike.",
        spec.name,
        100.0 * near as f64 / seen.len().max(1) as f64
    )
}

/// Figure 37: the boundary scenes' left images (undistorted, scaled linearly together to 8 bits)
/// and the exact truth disparity (lighter = larger disparity, that is closer; black = none).
fn write_figure37(data: &[SceneData], out: &ExperimentOutput) -> Result<(), EvalError> {
    let lefts: Vec<Image<f32>> = data
        .iter()
        .filter_map(|d| d.left.first().map(|l| d.undistort.0.apply(l, f32::NAN)))
        .collect();
    let Some(first) = data.first().filter(|_| lefts.len() == data.len()) else {
        return Ok(());
    };
    // Each scene scaled on its own range (an isothermal scene spans few counts).
    let mut cells: Vec<(String, image::RgbImage)> = data
        .iter()
        .zip(lefts.iter().map(|l| crate::figures::linear_8bit(&[l]).remove(0)))
        .enumerate()
        .map(|(k, (d, img))| (format!("({}) {} scene, left", panel_letter(k), d.name), img))
        .collect();
    let (w, h) = (lefts[0].width(), lefts[0].height());
    let mut disparity = Image::filled(w, h, f32::NAN);
    for &(i, d, _) in &first.truth {
        disparity.set(i / w, i % w, d);
    }
    // Disparities from 60 (the smallest) to 255 (the largest) grey; no truth black.
    let mut shown = crate::figures::linear_8bit(&[&disparity]).remove(0);
    for (p, d) in shown.pixels_mut().zip(disparity.as_slice()) {
        if d.is_finite() {
            let g = (60.0 + 195.0 / 255.0 * f32::from(p.0[0])) as u8;
            *p = image::Rgb([g, g, g]);
        }
    }
    cells.push((
        format!("({}) exact truth disparity", panel_letter(data.len())),
        shown,
    ));
    crate::fusion_view::write_rgb(
        &out.path("figure37_boundary_scenes.png"),
        &crate::fusion_view::compose_grid(
            "Boundary location: left LWIR images (each scaled to 8 bits) and the truth disparity (lighter = closer, black = none)",
            &cells,
            3,
        )?,
    )
}

/// The letter of a figure's `k`-th panel: (a), (b), ...
fn panel_letter(k: usize) -> char {
    char::from(b'a' + (k % 26) as u8)
}

/// Writes a sweep's results (`results`: job index and its result per scene).
/// One filter at its best setting in one scene (or the combined scenes): its mean scores over
/// the scene's results.
struct Top {
    filter: String,
    accurate_pct: f64,
    inaccurate_pct: f64,
    time_ms: f64,
    setting: String,
}

impl Top {
    /// The ranking score: accurate minus inaccurate, %.
    fn score(&self) -> f64 {
        self.accurate_pct - self.inaccurate_pct
    }
}

/// The filters of the sweep, in the order of their first job.
fn filters_of(all_jobs: &[Job]) -> Vec<String> {
    let mut filters: Vec<String> = Vec::new();
    for j in all_jobs {
        if !filters.contains(&j.filter) {
            filters.push(j.filter.clone());
        }
    }
    filters
}

/// Writes a sweep's result: every job's scores, each filter's top setting per scene (tables
/// 17-18 or 19-20, figures 34-36 or 38-40, summary rows) and the ranking notes.
fn write_sweep(
    sweep: Sweep,
    scenes: &SceneNames,
    all_jobs: &[Job],
    results: &[(usize, Vec<JobResult>)],
    scale: Scale,
    shard: Option<(usize, usize)>,
    out: &mut ExperimentOutput,
) -> Result<(), EvalError> {
    write_jobs(all_jobs, results, out)?;
    let filters = filters_of(all_jobs);
    let mut table = Vec::new();
    let mut panels = Vec::new();
    let mut ranking = String::new();
    for scene in &scenes.names {
        let scene = scene.as_str();
        let seeds = scenes.builtin.then_some(sweep);
        let tops = scene_tops(sweep, seeds, scene, &filters, all_jobs, results, out);
        ranking.push_str(&ranking_line(seeds, scene, &tops));
        for t in &tops {
            table.push(vec![
                scene.to_string(),
                t.filter.clone(),
                format!("{:.2}", t.accurate_pct),
                format!("{:.2}", t.inaccurate_pct),
                format!("{:.2}", t.score()),
                format!("{:.2}", t.time_ms),
                t.setting.clone(),
            ]);
        }
        panels.push(top_panel(sweep, scene, &tops));
    }
    write_top_settings(sweep, &table, &panels, out)?;
    let about_scenes = if scenes.builtin {
        "Where the rankings differ, our scenes are simulated with their own noise (NETD, fixed pattern) and \
         textures, and the default scale varies one parameter at a time around the seed's top settings where \
         the seed searched the whole grid (`--full`, as shards)."
            .to_string()
    } else {
        format!(
            "Your scene, as its scenario gives it. The default scale varies one parameter at a time around the \
             seed's top settings (`--full`: the whole grid, as shards).{}",
            scenes.beyond_search
        )
    };
    out.note(&format!(
        "Ranking by accurate minus inaccurate (each filter at its best setting):\n\n{ranking}\n{about_scenes}\n\n"
    ));
    out.note(&format!(
        "{} jobs ({} scale{}); each job's best of the 10 stereo settings of table 8 (box 3 and 5, cutoffs \
         ((box - 1) / 2) x [10, 30, 50, 70, 90]); disparities 0-32. {} Scores against exact truth from the scene \
         geometry. The filter order is the seed's: offset alignment, filter, undistortion, Sobel, SAD. x in the \
         CSV beside the bar chart is the filter's index in the chart.\n",
        results.len(),
        scale.name(),
        shard.map(|(k, n)| format!(", shard {k}/{n}")).unwrap_or_default(),
        match sweep {
            Sweep::Object => format!(
                "Accurate: the target's closest or second-closest whole disparity (table 7); per target, averaged over {}.",
                scenes.targets_text
            ),
            Sweep::Boundary =>
                "Accurate: within one disparity plus the 30 mm LIDAR accuracy of the true disparity, over every pixel with truth.".into(),
        }
    ));
    Ok(())
}

/// `jobs.csv`: every job on every scene (what `--shard` slices and `smokebench merge` joins).
fn write_jobs(
    all_jobs: &[Job],
    results: &[(usize, Vec<JobResult>)],
    out: &ExperimentOutput,
) -> Result<(), EvalError> {
    let mut rows = Vec::new();
    for (i, r) in results {
        let job = &all_jobs[*i];
        for x in r {
            rows.push(vec![
                i.to_string(),
                job.filter.clone(),
                job.label(),
                x.scene.to_string(),
                format!("{}", x.accurate_pct),
                format!("{}", x.inaccurate_pct),
                x.box_size.to_string(),
                format!("{}", x.cutoff),
                format!("{:.2}", x.time_ms),
            ]);
        }
    }
    out.write_text_csv(
        "jobs.csv",
        &[
            "job",
            "filter",
            "params",
            "scene",
            "accurate_pct",
            "inaccurate_pct",
            "box",
            "cutoff",
            "filter_time_ms",
        ],
        &rows,
    )
}

/// Each filter's top setting in `scene` (`combined`: both scenes), with its summary rows, and the
/// scene's top filter other than `none`.
fn scene_tops(
    sweep: Sweep,
    seeds: Option<Sweep>,
    scene: &str,
    filters: &[String],
    all_jobs: &[Job],
    results: &[(usize, Vec<JobResult>)],
    out: &mut ExperimentOutput,
) -> Vec<Top> {
    let value = |r: &Vec<JobResult>| -> (f64, f64) {
        let pick: Vec<&JobResult> = r
            .iter()
            .filter(|x| scene == "combined" || x.scene == scene)
            .collect();
        let n = pick.len().max(1) as f64;
        (
            pick.iter().map(|x| x.accurate_pct).sum::<f64>() / n,
            pick.iter().map(|x| x.inaccurate_pct).sum::<f64>() / n,
        )
    };
    let mut tops: Vec<Top> = Vec::new();
    for f in filters {
        let best = results
            .iter()
            .filter(|(i, _)| &all_jobs[*i].filter == f)
            .map(|(i, r)| {
                let (a, b) = value(r);
                let t = r.iter().map(|x| x.time_ms).sum::<f64>() / r.len().max(1) as f64;
                (*i, a, b, t)
            })
            .fold(None, |best: Option<(usize, f64, f64, f64)>, x| match best {
                Some(b) if b.1 - b.2 >= x.1 - x.2 => Some(b),
                _ => Some(x),
            });
        let Some((i, a, b, t)) = best else {
            continue;
        };
        let (seed, note) = match seeds {
            Some(sweep) => seed_value(sweep, scene, f),
            None => (None, "best setting of the filter: accurate minus inaccurate, %"),
        };
        let settings = all_jobs[i].label();
        out.summary.push(
            &format!("{}.{scene}.{f}.accurate_minus_inaccurate_pct", sweep.name()),
            Some(a - b),
            seed,
            "%",
            &format!(
                "{note}; setting: {}",
                if settings.is_empty() {
                    "defaults".into()
                } else {
                    settings.clone()
                }
            ),
        );
        out.summary.push(
            &format!("{}.{scene}.{f}.time_ms", sweep.name()),
            Some(t),
            None,
            "ms",
            "filter time for the pair at the best setting (wall clock; not a result to compare)",
        );
        tops.push(Top {
            filter: f.clone(),
            accurate_pct: a,
            inaccurate_pct: b,
            time_ms: t,
            setting: settings,
        });
    }
    if let Some(top) = tops
        .iter()
        .filter(|t| t.filter != "none")
        .fold(None, |b: Option<&Top>, x| match b {
            Some(b) if b.score() >= x.score() => Some(b),
            _ => Some(x),
        })
    {
        out.summary.push(
            &format!("{}.{scene}.top_filter", sweep.name()),
            Some(top.score()),
            None,
            "%",
            &format!(
                "{} (accurate minus inaccurate of the winner{})",
                top.filter,
                if seeds.is_some() {
                    "; seed: StereoWienFC is the top filter overall"
                } else {
                    ""
                }
            ),
        );
    }
    tops
}

/// The ranking note's line for `scene`: the top three, StereoWienFC's rank, and how many filters
/// better the unfiltered case.
fn ranking_line(seeds: Option<Sweep>, scene: &str, tops: &[Top]) -> String {
    let mut ranked: Vec<&Top> = tops.iter().collect();
    ranked.sort_by(|a, b| b.score().total_cmp(&a.score()));
    let rank_of = |f: &str| ranked.iter().position(|t| t.filter == f).map(|p| p + 1);
    let none = tops
        .iter()
        .find(|t| t.filter == "none")
        .map(Top::score)
        .unwrap_or(f64::NAN);
    let better = tops
        .iter()
        .filter(|t| t.filter != "none" && t.score() > none)
        .count();
    format!(
        "- {scene}: top three {}; StereoWienFC ranks {} of {}; unfiltered {none:.2}%, bettered by {better} of {} filters{}.\n",
        ranked
            .iter()
            .take(3)
            .map(|t| format!("{} {:.2}%", t.filter, t.score()))
            .collect::<Vec<_>>()
            .join(", "),
        rank_of("StereoWienFC")
            .map(|r| r.to_string())
            .unwrap_or_else(|| "-".into()),
        ranked.len(),
        tops.len().saturating_sub(1),
        seeds
            .map(|sweep| format!(" (seed: {})", seed_tops(sweep, scene)))
            .unwrap_or_default(),
    )
}

/// One panel of figures 34-36 or 38-40: every filter's top accurate, inaccurate and their
/// difference in `scene`.
fn top_panel(sweep: Sweep, scene: &str, tops: &[Top]) -> BarPanel {
    BarPanel {
        title: format!("{} location, {scene}", sweep.name()),
        y_label: "% of truth".into(),
        categories: tops
            .iter()
            .map(|t| t.filter.trim_start_matches("Stereo").to_string())
            .collect(),
        series: vec![
            (
                "accurate".into(),
                tops.iter().map(|t| Some(t.accurate_pct)).collect(),
            ),
            (
                "inaccurate".into(),
                tops.iter().map(|t| Some(t.inaccurate_pct)).collect(),
            ),
            (
                "accurate - inaccurate".into(),
                tops.iter().map(|t| Some(t.score())).collect(),
            ),
        ],
        y_range: None,
    }
}

/// Tables 17-18 or 19-20 (`tables*_top_settings.csv`) and figures 34-36 or 38-40 with the CSV
/// beside them.
fn write_top_settings(
    sweep: Sweep,
    table: &[Vec<String>],
    panels: &[BarPanel],
    out: &ExperimentOutput,
) -> Result<(), EvalError> {
    let (first, id) = match sweep {
        Sweep::Object => (34, "tables17_18_top_settings.csv"),
        Sweep::Boundary => (38, "tables19_20_top_settings.csv"),
    };
    out.write_text_csv(
        id,
        &[
            "scene",
            "filter",
            "accurate_pct",
            "inaccurate_pct",
            "accurate_minus_inaccurate_pct",
            "filter_time_ms",
            "setting",
        ],
        table,
    )?;
    let name = format!("figures{}_{}_top_filters", first, first + 2);
    bar_chart(&out.path(&format!("{name}.png")), panels, 3, 1, (1500, 1300))?;
    let line_panels: Vec<crate::figures::Panel> = panels
        .iter()
        .map(|p| crate::figures::Panel {
            title: p.title.clone(),
            series: p
                .series
                .iter()
                .map(|(n, v)| crate::figures::Series {
                    name: n.clone(),
                    points: v
                        .iter()
                        .enumerate()
                        .map(|(i, x)| (i as f64, x.unwrap_or(f64::NAN)))
                        .collect(),
                    ..Default::default()
                })
                .collect(),
            ..Default::default()
        })
        .collect();
    write_panels_csv(out, &format!("{name}.csv"), &line_panels)
}

impl Experiment for Ch3FiltersObjectExperiment {
    fn id(&self) -> &'static str {
        "ch3-filters-object"
    }

    fn description(&self) -> &'static str {
        "Filter selection, object location: every filter over table 6 settings x table 8 stereo settings (tables 17-18, figures 34-36)"
    }

    fn run(&self, options: &RunOptions, out: &mut ExperimentOutput) -> Result<(), EvalError> {
        run_sweep(Sweep::Object, options, out)
    }

    fn config_name(&self) -> Option<&'static str> {
        Some("ch3")
    }

    fn scene_keys(&self) -> Option<crate::experiments::SceneKeys> {
        Some(SWEEP_SCENE)
    }

    fn shardable(&self) -> bool {
        true
    }
}

impl Experiment for Ch3FiltersBoundaryExperiment {
    fn id(&self) -> &'static str {
        "ch3-filters-boundary"
    }

    fn description(&self) -> &'static str {
        "Filter selection, boundary location in the hallway (tables 19-20, figures 38-40)"
    }

    fn run(&self, options: &RunOptions, out: &mut ExperimentOutput) -> Result<(), EvalError> {
        run_sweep(Sweep::Boundary, options, out)
    }

    fn config_name(&self) -> Option<&'static str> {
        Some("ch3")
    }

    fn scene_keys(&self) -> Option<crate::experiments::SceneKeys> {
        Some(SWEEP_SCENE)
    }

    fn shardable(&self) -> bool {
        true
    }
}

/// `smokebench merge`: joins the `jobs.csv` of the shards of one sweep (folders written by
/// `run ch3-filters-* --shard K/N`, same seed and scale) into one complete result in
/// `out_dir/<id>/`. Fails, writing nothing, when a job is missing or the shards disagree.
pub fn merge_sweeps(
    dirs: &[std::path::PathBuf],
    out_dir: &std::path::Path,
) -> Result<std::path::PathBuf, EvalError> {
    if dirs.is_empty() {
        return Err(EvalError::Usage("merge: give the shards' result folders".into()));
    }
    let mut meta: Option<ShardMeta> = None;
    let mut found: ShardJobs = BTreeMap::new();
    let mut overrides = crate::experiments::ConfigOverrides::default();
    for dir in dirs {
        let (m, o) = shard_meta(dir, meta.as_ref())?;
        meta = Some(m);
        overrides = o;
        read_shard_jobs(dir, &mut found)?;
    }
    let Some((id, seed, scale_name, _)) = meta else {
        return Err(EvalError::Usage("merge: no shard".into()));
    };
    let sweep = if id == "ch3-filters-object" {
        Sweep::Object
    } else {
        Sweep::Boundary
    };
    let scale = match scale_name.as_str() {
        "quick" => Scale::Quick,
        "full" => Scale::Full,
        _ => Scale::Default,
    };
    let all_jobs = jobs(sweep, scale)?;
    let options = RunOptions {
        seed: seed
            .parse()
            .map_err(|_| EvalError::Usage(format!("merge: seed '{seed}' is not a number")))?,
        scale,
        overrides,
        ..RunOptions::default()
    };
    // The shards' scenes, as their run.toml's overrides name them.
    let specs = scenes(sweep, &options)?;
    check_every_job(&all_jobs, &found, specs.len(), &id, &scale_name)?;
    let results: Vec<(usize, Vec<JobResult>)> = found.into_iter().map(|(i, (_, _, r))| (i, r)).collect();
    let mut out = ExperimentOutput::begin(out_dir, &id)?;
    if sweep == Sweep::Boundary {
        let data: Vec<SceneData> = specs
            .iter()
            .map(|s| scene_data(sweep, s, options.seed))
            .collect::<Result<_, _>>()?;
        write_figure37(&data, &out)?;
    }
    write_sweep(
        sweep,
        &scene_names(&specs),
        &all_jobs,
        &results,
        scale,
        None,
        &mut out,
    )?;
    out.note(&format!("\nMerged from {} shard folders.\n", dirs.len()));
    let info = format!(
        "experiment = \"{id}\"\nseed = {seed}\nscale = \"{scale_name}\"\nshard = \"\"\nmerged_shards = {}\nsmokebench = \"{}\"\n{}",
        dirs.len(),
        env!("CARGO_PKG_VERSION"),
        options.overrides.run_toml_section(),
    );
    let p = out.path("run.toml");
    std::fs::write(&p, info).map_err(|e| EvalError::io(&p, e))?;
    out.commit()
}

/// A shard's experiment, seed, scale and overrides (as TOML text), as its run.toml records
/// them.
type ShardMeta = (String, String, String, String);

/// The merged jobs: filter, setting label and the results of each scene.
type ShardJobs = BTreeMap<usize, (String, String, Vec<JobResult>)>;

/// A shard's experiment, seed, scale and overrides: a ch3 sweep, and the same as the first
/// shard's.
fn shard_meta(
    dir: &std::path::Path,
    first: Option<&ShardMeta>,
) -> Result<(ShardMeta, crate::experiments::ConfigOverrides), EvalError> {
    let record = crate::run_record::RunRecord::read(dir)?;
    let run = record.path();
    let overrides = crate::experiments::ConfigOverrides::from_record(&record)?;
    let m = (
        record.text("experiment"),
        record.text("seed"),
        record.text("scale"),
        overrides.run_toml_section(),
    );
    if !m.0.starts_with("ch3-filters-") {
        return Err(EvalError::data(
            run,
            format!("experiment {} is not a ch3 filter sweep", m.0),
        ));
    }
    match first {
        Some(first) if first.0 != m.0 || first.1 != m.1 || first.2 != m.2 => Err(EvalError::data(
            run,
            format!(
                "{} seed {} scale {} differs from the first shard's {} seed {} scale {}",
                m.0, m.1, m.2, first.0, first.1, first.2
            ),
        )),
        Some(first) if first.3 != m.3 => Err(EvalError::data(
            run,
            format!(
                "its [overrides] (scene and configuration changes) differ from the first shard's:{}\nagainst{}",
                if m.3.is_empty() { " none" } else { &m.3 },
                if first.3.is_empty() { " none" } else { &first.3 }
            ),
        )),
        _ => Ok((m, overrides)),
    }
}

/// A shard's `jobs.csv` rows added to `found` (a job's scene kept once).
fn read_shard_jobs(dir: &std::path::Path, found: &mut ShardJobs) -> Result<(), EvalError> {
    let path = dir.join("jobs.csv");
    let mut reader = csv::Reader::from_path(&path).map_err(|e| EvalError::format(&path, e))?;
    for (line, row) in reader.records().enumerate() {
        let row = row.map_err(|e| EvalError::format(&path, e))?;
        let bad = |what: &str| EvalError::Usage(format!("{}:{}: bad {what}", path.display(), line + 2));
        let get = |k: usize| row.get(k).ok_or_else(|| bad("row"));
        let job: usize = get(0)?.parse().map_err(|_| bad("job"))?;
        let scene = match get(3)? {
            "" => return Err(bad("scene")),
            name => name.to_string(),
        };
        let num = |k: usize, what: &str| -> Result<f64, EvalError> {
            get(k)?.parse::<f64>().map_err(|_| bad(what))
        };
        let r = JobResult {
            scene,
            accurate_pct: num(4, "accurate_pct")?,
            inaccurate_pct: num(5, "inaccurate_pct")?,
            box_size: num(6, "box")? as usize,
            cutoff: num(7, "cutoff")?,
            time_ms: num(8, "filter_time_ms")?,
        };
        let e = found.entry(job).or_insert_with(|| {
            (
                get(1).unwrap_or("").to_string(),
                get(2).unwrap_or("").to_string(),
                Vec::new(),
            )
        });
        if !e.2.iter().any(|x| x.scene == r.scene) {
            e.2.push(r);
        }
    }
    Ok(())
}

/// Every job of the sweep merged, each the job this smokebench would run.
fn check_every_job(
    all_jobs: &[Job],
    found: &ShardJobs,
    scenes: usize,
    id: &str,
    scale_name: &str,
) -> Result<(), EvalError> {
    let missing: Vec<usize> = (0..all_jobs.len())
        .filter(|i| found.get(i).is_none_or(|f| f.2.len() < scenes))
        .collect();
    if !missing.is_empty() {
        return Err(EvalError::Usage(format!(
            "merge: {} of the {} jobs of {id} ({scale_name}) are missing, e.g. job {}: give every shard",
            missing.len(),
            all_jobs.len(),
            missing[0]
        )));
    }
    for (i, (filter, label, _)) in found {
        let Some(job) = all_jobs.get(*i) else {
            return Err(EvalError::Usage(format!(
                "merge: job {i} is not a job of {id} ({scale_name})"
            )));
        };
        if &job.filter != filter || &job.label() != label {
            return Err(EvalError::Usage(format!(
                "merge: job {i} is {filter} {label} in the shards but {} {} in this smokebench",
                job.filter,
                job.label()
            )));
        }
    }
    Ok(())
}
