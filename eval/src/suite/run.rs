//! Running a suite: a clear frame of the scene fits the separation curve and gives the seed's
//! baseline; then every level's frame goes through the frame pipeline and every variant is
//! scored against exact truth.

use super::file::{LevelKind, Suite};
use crate::EvalError;
use crate::figures::{Panel, Series, line_chart};
use crate::fusion_metrics::smoke_percentage;
use crate::harness::{
    Frame, FramePipeline, LwirHead, MapRequest, MapScore, PipelineSpec, Regions, STATES, Stages,
    clear_curve_of, lidar_frame,
};
use crate::output::ExperimentOutput;
use pipeline::fusion::{StateMap, ThresholdCurve};
use pipeline::{Point3, PointCloud};
use scenarios::Scenario;
use scenarios::experiments::Ch4;
use sim::StereoRig;
use sim::lidar::Lidar;

/// How a suite is run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SuiteOptions {
    /// Shorter LIDAR clouds (the suite's `quick_frame_s`).
    pub quick: bool,
    /// Seed of the noise and the smoke's turbulence.
    pub seed: u64,
    /// Run only slice `k` of `n` of the levels (1-based).
    pub shard: Option<(usize, usize)>,
}

/// The columns of `scores.csv`.
pub const SCORES_HEADER: [&str; 7] = [
    "level",
    "variant",
    "state",
    "region",
    "accuracy",
    "inaccuracy",
    "truth_voxels",
];

/// One row of `scores.csv`.
#[derive(Clone, Debug, PartialEq)]
pub struct LevelScore {
    /// The level's label (its visibility or concentration as written).
    pub level: String,
    /// Variant name.
    pub variant: String,
    /// `occupied` or `free`.
    pub state: String,
    /// `overall` or `slice_z<height>`.
    pub region: String,
    /// Accuracy against exact truth.
    pub accuracy: f64,
    /// Inaccuracy against exact truth.
    pub inaccuracy: f64,
    /// Truth voxels of the state in the region.
    pub truth_voxels: usize,
}

impl LevelScore {
    /// Level `level`'s score of one map, state and region, against exact truth.
    fn of(level: &str, s: MapScore) -> Self {
        LevelScore {
            level: level.to_string(),
            variant: s.map,
            state: s.state.name().to_string(),
            region: s.region,
            accuracy: s.truth.accuracy,
            inaccuracy: s.truth.inaccuracy,
            truth_voxels: s.truth.truth,
        }
    }

    /// The row as written.
    pub fn to_row(&self) -> Vec<String> {
        vec![
            self.level.clone(),
            self.variant.clone(),
            self.state.clone(),
            self.region.clone(),
            format!("{:.5}", self.accuracy),
            format!("{:.5}", self.inaccuracy),
            self.truth_voxels.to_string(),
        ]
    }
}

/// Per-level facts besides the scores (for the summary).
#[derive(Clone, Debug, PartialEq)]
pub struct LevelFacts {
    /// The level's label.
    pub level: String,
    /// The layer's concentration, mg/m^3.
    pub concentration_mg_m3: f64,
    /// Smoke returns among the low-attenuation returns, %.
    pub smoke_pct: Option<f64>,
    /// LWIR cloud points after fill-in.
    pub lwir_points: Option<usize>,
}

/// The region name of a slice at `z` m.
pub fn slice_name(z: f64) -> String {
    format!("slice_z{z:.2}")
}

/// The suite's levels that shard `k` of `n` runs (every level without a shard).
pub fn shard_levels(levels: usize, shard: Option<(usize, usize)>) -> Vec<usize> {
    (0..levels)
        .filter(|i| shard.is_none_or(|(k, n)| i % n == k - 1))
        .collect()
}

/// The scenario's LIDAR (spinning or fixed) and LWIR pair the suite names, or one error
/// listing what the scenario has.
fn sensors<'a>(
    suite: &Suite,
    scenario: &'a Scenario,
) -> Result<(&'a Lidar, Option<&'a StereoRig>), EvalError> {
    let f = &suite.file;
    let lidar = scenario.rig.lidars.iter().find(|l| l.name == f.lidar);
    let pair = f.stereo.as_ref().map(|name| scenario.lwir_pair(name));
    match (lidar, pair) {
        (Some(l), None) => Ok((l, None)),
        (Some(l), Some(Some(p))) => Ok((l, Some(p))),
        _ => Err(EvalError::Usage(format!(
            "{}: suite {} needs a LIDAR '{}'{}: scenario {} has {}",
            suite.source,
            f.name,
            f.lidar,
            f.stereo
                .as_ref()
                .map(|s| format!(" and an LWIR stereo pair '{s}'"))
                .unwrap_or_default(),
            scenario.name,
            scenario.sensor_inventory()
        ))),
    }
}

/// The suite's scenario with every smoke layer set to `level` (`None`: smoke removed) and its
/// turbulence drawn from `seed`; returns the concentration set, mg/m^3 (of each layer).
fn scene_at(suite: &Suite, level: Option<f64>, seed: u64) -> Result<(Scenario, f64), EvalError> {
    let mut scenario = scenarios::load(&suite.resolve(&suite.file.scenario))
        .map_err(|e| EvalError::Usage(format!("{}: field scenario: {e}", suite.source)))?;
    let Some(smoke) = scenario.raw.smoke.first() else {
        return Err(EvalError::Usage(format!(
            "{}: scenario {}: the levels set the smoke's concentration, and the scenario has no [smoke] table",
            suite.source, scenario.name
        )));
    };
    if let Some(other) = scenario
        .raw
        .smoke
        .iter()
        .find(|s| s.field.concentration().is_none())
    {
        return Err(EvalError::Usage(format!(
            "{}: scenario {}: the levels set every smoke layer's concentration; one of its smoke fields is '{}' \
             (uniform-layer or two-zone needed)",
            suite.source,
            scenario.name,
            other.field.name()
        )));
    }
    let concentration_mg_m3 = match (level, suite.level_kind) {
        (None, _) => 0.0,
        (Some(c), LevelKind::Concentration) => c,
        (Some(v), LevelKind::Visibility) => {
            // V = C / beta, beta = sigma_s M_s at 632.8 nm (seed eq. 28-29, 32), with the
            // scenario's visibility constant.
            let c = smoke
                .field
                .concentration()
                .and_then(|c| c.visibility_constant)
                .unwrap_or(sim::smoke::visibility::C_APPENDIX_A);
            let beta = sim::smoke::visibility::extinction_from_visibility(v, c);
            1000.0 * beta / scenario.world.smoke.optics.sigma_s_m2_per_g
        }
    };
    let mut overrides = toml::Table::new();
    overrides.insert(
        "concentration_mg_m3".into(),
        toml::Value::Float(concentration_mg_m3),
    );
    scenario.override_smoke(&overrides, &format!("{} level", suite.level_kind.key()))?;
    scenario.set_seed(seed);
    Ok((scenario, concentration_mg_m3))
}

/// The experiment configuration the suite takes its LWIR and fusion settings from.
fn config(suite: &Suite) -> Result<Ch4, EvalError> {
    match suite.file.config.as_deref() {
        None | Some("ch4") => Ok(Ch4::builtin()?),
        Some(path) => {
            let path = suite.resolve(path);
            let text =
                std::fs::read_to_string(&path).map_err(|e| EvalError::io(std::path::Path::new(&path), e))?;
            Ok(Ch4::from_toml(&text, &path)?)
        }
    }
}

/// Runs the suite's levels (those of the shard) from its clear scene ([`prepare`]), writing
/// `scores.csv`, the summary, the figures and `suite.toml` through `out`; returns the scores.
pub fn run_suite(
    suite: &Suite,
    suite_text: &str,
    options: &SuiteOptions,
    clear_scene: Scenario,
    out: &mut ExperimentOutput,
) -> Result<Vec<LevelScore>, EvalError> {
    let started = std::time::Instant::now();
    let mut stages = Stages::new();
    let f = &suite.file;
    let ch4 = config(suite)?;
    let frame_s = suite.frame_s(options.quick);
    let slices: Vec<(String, f64)> = f.slices_z_m.iter().map(|&z| (slice_name(z), z)).collect();
    let slice_refs: Vec<(&str, f64)> = slices.iter().map(|(n, z)| (n.as_str(), *z)).collect();
    let cutoff = f
        .match_quality_cutoff
        .unwrap_or(ch4.config.lwir.match_quality_cutoff);
    let maps: Vec<MapRequest> = suite
        .variants
        .iter()
        .map(|v| MapRequest::variant(v.name(), *v))
        .collect();

    // 1. The clear frame (the scene with its smoke removed): separation curve and baseline.
    let (lidar, _) = sensors(suite, &clear_scene)?;
    let clear_cloud: PointCloud = stages.time("lidar simulation", || {
        lidar_frame(&clear_scene.world, lidar, f.time_s, frame_s, 0, options.seed)
    });
    let (clear_cloud, curve): (PointCloud, ThresholdCurve) = stages.time("separation", || {
        clear_curve_of(&[(0, clear_cloud)], &ch4.config.fusion.separation.curve_fit())
    })?;
    drop(clear_scene);
    // The baseline is the same at every level (same space, same clear cloud): made once.
    let mut clear_cloud = Some(clear_cloud);
    let mut baseline: Option<StateMap> = None;

    // 2. Every level of the shard: the scene with that smoke, one frame through the pipeline.
    let mut scores = Vec::new();
    let mut facts = Vec::new();
    let levels = shard_levels(suite.levels.len(), options.shard);
    let bar = crate::progress::bar(levels.len() as u64, &format!("suite {}", f.name));
    for &i in &levels {
        let level = suite.levels[i];
        let label = Suite::level_label(level);
        let (scene, concentration_mg_m3) = scene_at(suite, Some(level), options.seed)?;
        let (lidar, pair) = sensors(suite, &scene)?;
        let head = pair
            .map(|p| LwirHead::new(&scene.world, p, &ch4.config.lwir, cutoff, options.seed))
            .transpose()?;
        let frame_pipeline = FramePipeline::new(
            PipelineSpec {
                world: &scene.world,
                lidar,
                head,
                curve: curve.clone(),
                fusion: &ch4.config.fusion,
                vertical_m: f.vertical_m,
                truth_max_range_m: f.truth_max_range_m.unwrap_or(12.0),
                regions: Regions::overall_and(&slice_refs),
                seed: options.seed,
                space_origin: f.space_origin_m.map(Point3::from),
            },
            Point3::from(lidar.origin_in_world()),
            &mut stages,
        )?;
        let frame_pipeline = match (&baseline, clear_cloud.take()) {
            (Some(b), _) => frame_pipeline.with_baseline_map(b.clone()),
            (None, Some(cloud)) => {
                let clear = frame_pipeline.separate(cloud, &mut stages);
                let fp = frame_pipeline.with_baseline(&clear, &mut stages)?;
                baseline = fp.baseline.clone();
                fp
            }
            (None, None) => frame_pipeline,
        };
        let frame = level_frame(f.time_s, frame_s, pair.is_some());
        let result = frame_pipeline.run(&frame, &maps, &mut None, &mut stages)?;
        facts.push(LevelFacts {
            level: label.clone(),
            concentration_mg_m3,
            smoke_pct: smoke_percentage(&result.lidar.cloud, &result.lidar.separation),
            lwir_points: result.lwir.as_ref().map(|l| l.valid),
        });
        scores.extend(result.scores.into_iter().map(|s| LevelScore::of(&label, s)));
        bar.inc(1);
    }
    bar.finish_and_clear();
    let t = std::time::Instant::now();
    let suite_path = out.path("suite.toml");
    std::fs::write(&suite_path, suite_text).map_err(|e| EvalError::io(&suite_path, e))?;
    write_facts(out, &facts)?;
    write_outputs(suite, &scores, out)?;
    stages.add("figures and files", t.elapsed().as_secs_f64());
    stages.log(&format!("suite {}", f.name), started);
    Ok(scores)
}

/// Every level's frame: number 1, so the same noise streams at every level (levels differ by
/// their smoke only), with the LWIR pair at the LIDAR frame's middle when there is one.
fn level_frame(time_s: f64, frame_s: f64, with_pair: bool) -> Frame {
    Frame {
        number: 1,
        lidar_t0_s: time_s,
        lidar_duration_s: frame_s,
        lwir_t_s: with_pair.then_some(time_s + 0.5 * frame_s),
    }
}

/// Writes `levels.csv` (the per-level facts).
pub fn write_facts(out: &ExperimentOutput, facts: &[LevelFacts]) -> Result<(), EvalError> {
    let rows: Vec<Vec<String>> = facts
        .iter()
        .map(|l| {
            vec![
                l.level.clone(),
                format!("{:.4}", l.concentration_mg_m3),
                l.smoke_pct.map(|v| format!("{v:.4}")).unwrap_or_default(),
                l.lwir_points.map(|v| v.to_string()).unwrap_or_default(),
            ]
        })
        .collect();
    out.write_text_csv(
        "levels.csv",
        &[
            "level",
            "concentration_mg_m3",
            "smoke_pct_low_attenuation",
            "lwir_points",
        ],
        &rows,
    )
}

/// Writes `scores.csv`, the summary and the figures of a suite's scores (also after a merge).
pub fn write_outputs(
    suite: &Suite,
    scores: &[LevelScore],
    out: &mut ExperimentOutput,
) -> Result<(), EvalError> {
    let rows: Vec<Vec<String>> = scores.iter().map(LevelScore::to_row).collect();
    out.write_text_csv("scores.csv", &SCORES_HEADER, &rows)?;
    let unit = match suite.level_kind {
        LevelKind::Visibility => "m visibility",
        LevelKind::Concentration => "mg/m^3",
    };
    for s in scores.iter().filter(|s| s.region == "overall") {
        for (metric, v) in [("accuracy", s.accuracy), ("inaccuracy", s.inaccuracy)] {
            out.summary.push(
                &format!("{}.{}.overall.{metric}.level_{}", s.variant, s.state, s.level),
                Some(v),
                None,
                "fraction",
                &format!("one frame at {} {unit}, against exact truth", s.level),
            );
        }
    }
    // Figures: accuracy and inaccuracy against the level, per state, one line per variant.
    let x_label = match suite.level_kind {
        LevelKind::Visibility => "visibility at 632.8 nm (m)",
        LevelKind::Concentration => "mass concentration (mg/m^3)",
    };
    for state in STATES {
        let mut panels = Vec::new();
        let mut csv = Vec::new();
        for (metric, pick) in [
            (
                "accuracy",
                (|s: &LevelScore| s.accuracy) as fn(&LevelScore) -> f64,
            ),
            ("inaccuracy", |s: &LevelScore| s.inaccuracy),
        ] {
            let mut series = Vec::new();
            for (k, v) in suite.variants.iter().enumerate() {
                let mut points: Vec<(f64, f64)> = scores
                    .iter()
                    .filter(|s| s.variant == v.name() && s.state == state.name() && s.region == "overall")
                    .filter_map(|s| s.level.parse::<f64>().ok().map(|x| (x, pick(s))))
                    .collect();
                points.sort_by(|a, b| a.0.total_cmp(&b.0));
                for (x, y) in &points {
                    csv.push(vec![
                        Suite::level_label(*x),
                        v.name().to_string(),
                        metric.to_string(),
                        format!("{y:.5}"),
                    ]);
                }
                series.push(Series {
                    name: v.name().to_string(),
                    points,
                    color: k,
                    markers: false,
                    thin: false,
                });
            }
            panels.push(Panel {
                title: format!("{} {metric}, whole space", state.name()),
                x_label: x_label.into(),
                y_label: metric.into(),
                series,
                x_range: None,
                y_range: Some((0.0, 1.0)),
                x_log: suite.levels.iter().all(|&l| l > 0.0) && suite.levels.len() > 1,
                y_log: false,
            });
        }
        let name = format!("{}_vs_level", state.name());
        line_chart(&out.path(&format!("{name}.png")), &panels, 1, 2, (1040, 420))?;
        out.write_text_csv(
            &format!("{name}.csv"),
            &["level", "variant", "metric", "value"],
            &csv,
        )?;
    }
    Ok(())
}

/// Reads a `scores.csv`.
pub fn read_scores(path: &std::path::Path) -> Result<Vec<LevelScore>, EvalError> {
    let text = std::fs::read_to_string(path).map_err(|e| EvalError::io(path, e))?;
    let mut lines = text.lines();
    let header = lines.next().unwrap_or_default();
    if header.trim() != SCORES_HEADER.join(",") {
        return Err(EvalError::data(
            path,
            format!("header is '{header}', expected '{}'", SCORES_HEADER.join(",")),
        ));
    }
    let mut out = Vec::new();
    for (n, line) in lines.enumerate().filter(|(_, l)| !l.trim().is_empty()) {
        let line_no = n + 2;
        let f: Vec<&str> = line.split(',').map(str::trim).collect();
        if f.len() != SCORES_HEADER.len() {
            return Err(EvalError::data(
                path,
                format!(
                    "line {line_no}: {} fields, expected {}",
                    f.len(),
                    SCORES_HEADER.len()
                ),
            ));
        }
        let number = |i: usize| -> Result<f64, EvalError> {
            f[i].parse::<f64>().ok().filter(|v| v.is_finite()).ok_or_else(|| {
                EvalError::data(
                    path,
                    format!(
                        "line {line_no}: {} '{}' is not a finite number",
                        SCORES_HEADER[i], f[i]
                    ),
                )
            })
        };
        out.push(LevelScore {
            level: f[0].to_string(),
            variant: f[1].to_string(),
            state: f[2].to_string(),
            region: f[3].to_string(),
            accuracy: number(4)?,
            inaccuracy: number(5)?,
            truth_voxels: f[6].parse().map_err(|_| {
                EvalError::data(
                    path,
                    format!("line {line_no}: truth_voxels '{}' is not a whole number", f[6]),
                )
            })?,
        });
    }
    Ok(out)
}

/// The `run.toml` of a suite result.
pub fn run_toml(suite: &Suite, options: &SuiteOptions) -> String {
    format!(
        "experiment = \"suite\"\nsuite = \"{}\"\nsource = {:?}\nseed = {}\nscale = \"{}\"\nshard = \"{}\"\nsmokebench = \"{}\"\n",
        suite.file.name,
        suite.source,
        options.seed,
        if options.quick { "quick" } else { "default" },
        options.shard.map(|(k, n)| format!("{k}/{n}")).unwrap_or_default(),
        env!("CARGO_PKG_VERSION"),
    )
}

/// The suite's clear scene (smoke removed), with the scene, its smoke, its sensors and the
/// frame's time checked: done before anything is written.
pub fn prepare(suite: &Suite, options: &SuiteOptions) -> Result<Scenario, EvalError> {
    let (scene, _) = scene_at(suite, None, options.seed)?;
    sensors(suite, &scene)?;
    scene
        .check_time(suite.file.time_s + suite.frame_s(options.quick), "time_s")
        .map_err(|e| EvalError::Usage(format!("{}: {e}", suite.source)))?;
    Ok(scene)
}

/// Runs `suite` into `out_dir/<name>/`, atomically (nothing is left behind on failure and an
/// older result stays in place); returns the folder and the scores.
pub fn run_into(
    suite: &Suite,
    suite_text: &str,
    options: &SuiteOptions,
    out_dir: &std::path::Path,
) -> Result<(std::path::PathBuf, Vec<LevelScore>), EvalError> {
    if let Some((k, n)) = options.shard
        && (k == 0 || k > n)
    {
        return Err(EvalError::Usage(format!("--shard {k}/{n}: needs 1 <= K <= N")));
    }
    let clear_scene = prepare(suite, options)?;
    let mut out = ExperimentOutput::begin(out_dir, &suite.file.name)?;
    let scores = run_suite(suite, suite_text, options, clear_scene, &mut out)?;
    let p = out.path("run.toml");
    std::fs::write(&p, run_toml(suite, options)).map_err(|e| EvalError::io(&p, e))?;
    Ok((out.commit()?, scores))
}
