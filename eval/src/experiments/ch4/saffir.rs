//! `ch4-saffir`: the SAFFiR shipboard compartment (sections 4.3.3, 4.4.2): one 5-s cloud and
//! one LWIR pair with the fire established, through the chapter 4 pipeline.

use super::{STATES, clear_clouds, find_lidar, find_pair, regions};
use crate::EvalError;
use crate::experiments::{Experiment, RunOptions};
use crate::fusion_metrics::{StateScore, smoke_percentage};
use crate::fusion_view::{
    VIEW_SHADE_M, compose_grid, occupied_view, side_of_lidar, slice_compare, slice_origin,
    with_distance_scale, with_metre_axes, write_rgb,
};
use crate::harness::{
    Frame, FramePipeline, LwirHead, MapKind, MapRequest, MapScore, PipelineSpec, Stages, clear_curve_of,
};
use crate::output::ExperimentOutput;
use pipeline::fusion::{FusionSpace, StateMap, ThresholdCurve, Variant, VoxelState};
use pipeline::{Point3, PointCloud, ReturnLabel};
use scenarios::experiments::{Ch4, Ch4SaffirFile, OccupiedViewFile};
use std::time::Instant;

/// The `ch4-saffir` experiment.
pub struct Ch4SaffirExperiment;

/// The separation curve of the chapter 4 LIDAR, fitted from the hallway's clear frames (the
/// same sensor; the compartment has smoke in view from the start).
pub fn clear_curve(ch4: &Ch4, seed: u64) -> Result<ThresholdCurve, EvalError> {
    Ok(clear_curve_of(
        &clear_clouds(ch4, ch4.config.hallway.frames, seed)?,
        &ch4.config.fusion.separation.curve_fit(),
    )?
    .1)
}

impl Experiment for Ch4SaffirExperiment {
    fn id(&self) -> &'static str {
        "ch4-saffir"
    }

    fn description(&self) -> &'static str {
        "SAFFiR compartment: one LIDAR cloud and one LWIR pair in the fire's smoke, with and without separation (section 4.4.2)"
    }

    fn config_name(&self) -> Option<&'static str> {
        Some("ch4")
    }

    fn records(&self) -> bool {
        true
    }

    fn scene_keys(&self) -> Option<crate::experiments::SceneKeys> {
        Some(crate::experiments::SceneKeys {
            scenario: "saffir.scenario",
            clear: &[],
        })
    }

    fn run(&self, options: &RunOptions, out: &mut ExperimentOutput) -> Result<(), EvalError> {
        let started = Instant::now();
        let mut stages = Stages::new();
        let (text, file) = options.config_text(self)?;
        let mut ch4 = Ch4::from_toml(&text, &file)?;
        ch4.set_seed(options.seed);
        let c = &ch4.config.saffir;
        let scenario = &ch4.saffir;
        let world = &scenario.world;
        let lidar = find_lidar(scenario, &c.lidar, "saffir.lidar")?;
        let pair = find_pair(scenario, &c.stereo, "saffir.stereo")?;
        let frame_s = ch4.config.hallway.frame_s;

        // 1. The separation curve (hallway clear frames), and the frame pipeline on the
        // compartment with the higher SAD cutoff; no baseline (smoke is in view from the start).
        let curve = stages.time("lidar simulation", || clear_curve(&ch4, options.seed))?;
        let head = LwirHead::new(
            world,
            pair,
            &ch4.config.lwir,
            c.match_quality_cutoff,
            options.seed,
        )?;
        let frame_pipeline = FramePipeline::new(
            PipelineSpec {
                world,
                lidar,
                head: Some(head),
                curve,
                fusion: &ch4.config.fusion,
                vertical_m: Some(c.vertical_m),
                truth_max_range_m: c.truth_max_range_m,
                regions: regions(c.upper_slice_z_m, c.lower_slice_z_m),
                seed: options.seed,
                space_origin: None,
            },
            Point3::from(lidar.origin_in_world()),
            &mut stages,
        )?
        .with_masses(options.record.is_some());

        // 2. One 5-s cloud and one pair with the fire established, through the pipeline.
        let frame = Frame {
            number: 1,
            lidar_t0_s: c.time_s,
            lidar_duration_s: frame_s,
            lwir_t_s: Some(c.time_s + 0.5 * frame_s),
        };
        let requests = [
            MapRequest::variant("lidar", Variant::LidarOnly),
            MapRequest {
                name: "lidar_no_separation".into(),
                kind: MapKind::LidarWithoutSeparation,
            },
            MapRequest::variant("lwir", Variant::LwirOnly),
            MapRequest::variant("fused", Variant::Ds),
        ];
        let result = frame_pipeline.run(&frame, &requests, &mut None, &mut stages)?;
        if let Some(mut rec) = crate::experiments::start_recording(options, out, scenario, None, c.time_s)? {
            rec.truth(&frame_pipeline.fusion.space, &frame_pipeline.truth, c.time_s)?;
            rec.pipeline_frame(lidar, pair, &frame, &result, &frame_pipeline.fusion.space)?;
            crate::experiments::finish_recording(Some(rec), self.id())?;
        }
        let cloud = &result.lidar.cloud;
        let smoke_pct = smoke_percentage(cloud, &result.lidar.separation);
        let Some(lwir) = &result.lwir else {
            return Err(EvalError::Scene("saffir: the frame has no LWIR pair".into()));
        };
        let lwir_points = lwir.valid;
        let filtered_left = &lwir.filtered_left;
        let maps = &result.maps;
        let fusion = &frame_pipeline.fusion;
        let truth = &frame_pipeline.truth;

        // 4. Figures 77-79, scores, summary.
        let t = Instant::now();
        figure77_lwir_image(filtered_left, out)?;
        figure78_occupied_views(&fusion.space, maps, truth, (cloud.origin, &c.view), out)?;
        let all_scores = scores_by_map(maps, &result.scores);
        figure79_slices(&fusion.space, maps, truth, c, out)?;
        write_scores(&all_scores, out)?;
        push_summary(cloud, smoke_pct, lwir_points, &all_scores, out);
        out.note(&saffir_notes(&all_scores));
        stages.add("figures and files", t.elapsed().as_secs_f64());
        stages.log("ch4-saffir", started);
        Ok(())
    }
}

/// Each map's scores: (state, region, score) in the frame's order.
fn scores_by_map(maps: &[(String, StateMap)], scores: &[MapScore]) -> Vec<(String, Vec<MapStateScore>)> {
    maps.iter()
        .map(|(n, _)| {
            let of_map = scores.iter().filter(|s| &s.map == n);
            (
                n.clone(),
                of_map.map(|s| (s.state, s.region.clone(), s.truth)).collect(),
            )
        })
        .collect()
}

/// Figure 79: the upper and lower slices of every map (the unseparated LIDAR's left out)
/// against truth, per state.
fn figure79_slices(
    space: &FusionSpace,
    maps: &[(String, StateMap)],
    truth: &StateMap,
    c: &Ch4SaffirFile,
    out: &ExperimentOutput,
) -> Result<(), EvalError> {
    let mut cells = Vec::new();
    for (slice, z) in [("upper", c.upper_slice_z_m), ("lower", c.lower_slice_z_m)] {
        for state in STATES {
            for (name, map) in maps.iter().filter(|(n, _)| n != "lidar_no_separation") {
                cells.push((
                    format!("{slice} {}: {name}", state.name()),
                    with_metre_axes(
                        &slice_compare(space, map, truth, state, z, 30.0),
                        slice_origin(space),
                        30.0,
                    )?,
                ));
            }
        }
    }
    write_rgb(
        &out.path("figure79_slices.png"),
        &compose_grid(
            "SAFFiR slices: strong = indicated and true, pale = missed, black = false",
            &cells,
            6,
        )?,
    )
}

/// `figure78_79_scores.csv`: every map's accuracy and inaccuracy per state and region.
fn write_scores(all_scores: &Scores, out: &ExperimentOutput) -> Result<(), EvalError> {
    let mut rows = Vec::new();
    for (name, s) in all_scores {
        for (state, region, sc) in s {
            rows.push(vec![
                name.to_string(),
                state.name().to_string(),
                region.to_string(),
                format!("{:.5}", sc.accuracy),
                format!("{:.5}", sc.inaccuracy),
                sc.truth.to_string(),
                sc.matched.to_string(),
                sc.mismatched.to_string(),
            ]);
        }
    }
    out.write_text_csv(
        "figure78_79_scores.csv",
        &[
            "map",
            "state",
            "region",
            "accuracy",
            "inaccuracy",
            "truth_voxels",
            "indicated_true",
            "indicated_false",
        ],
        &rows,
    )
}

/// The summary: the cloud's smoke, the LWIR points, and every map's scores.
fn push_summary(
    cloud: &PointCloud,
    smoke_pct: Option<f64>,
    lwir_points: usize,
    all_scores: &Scores,
    out: &mut ExperimentOutput,
) {
    out.summary.push(
        "separation.smoke_pct_low_attenuation",
        smoke_pct,
        None,
        "%",
        "smoke returns among the low-attenuation returns of the cloud",
    );
    out.summary.push(
        "lidar.smoke_returns",
        Some(
            cloud
                .points
                .iter()
                .filter(|p| p.label == ReturnLabel::Smoke)
                .count() as f64,
        ),
        None,
        "returns",
        "smoke returns in the cloud (furthest per beam)",
    );
    out.summary.push(
        "lwir.points",
        Some(lwir_points as f64),
        None,
        "points",
        "LWIR cloud size after fill-in",
    );
    for (name, s) in all_scores {
        for (state, region, sc) in s {
            for (metric, v) in [("accuracy", sc.accuracy), ("inaccuracy", sc.inaccuracy)] {
                out.summary.push(
                    &format!("{}.{region}.{name}.{metric}.all", state.name()),
                    Some(v),
                    None,
                    "fraction",
                    "the single frame, against exact truth",
                );
            }
        }
    }
}

/// Figure 77: the filtered left LWIR image, and its centre enlarged twice.
fn figure77_lwir_image(
    filtered_left: &pipeline::Image<f32>,
    out: &mut ExperimentOutput,
) -> Result<(), EvalError> {
    let whole = crate::figures::linear_8bit(&[filtered_left]).remove(0);
    let (w, h) = whole.dimensions();
    let centre = image::imageops::crop_imm(&whole, w / 4, h / 4, w / 2, h / 2).to_image();
    let zoomed = image::imageops::resize(&centre, w, h, image::imageops::FilterType::Nearest);
    write_rgb(
        &out.path("figure77_lwir_image.png"),
        &compose_grid(
            "SAFFiR: filtered left LWIR image, linear 8-bit scaling",
            &[
                ("(a) filtered".to_string(), whole),
                ("(b) centre, enlarged 2x".to_string(), zoomed),
            ],
            2,
        )?,
    )?;
    Ok(())
}

/// Figure 78: the occupied views of the maps and of exact truth, from the configuration's eye
/// placed relative to the LIDAR's origin.
fn figure78_occupied_views(
    space: &pipeline::fusion::FusionSpace,
    maps: &[(String, pipeline::fusion::StateMap)],
    truth: &pipeline::fusion::StateMap,
    (lidar_origin, v): (Point3<f64>, &OccupiedViewFile),
    out: &mut ExperimentOutput,
) -> Result<(), EvalError> {
    let eye = Point3::new(
        lidar_origin.x + v.eye_offset_m[0],
        lidar_origin.y + v.eye_offset_m[1],
        v.eye_height_m,
    );
    let [width, height] = v.size_px;
    let view = |m: &StateMap| {
        with_distance_scale(
            &occupied_view(space, m, eye, width, height, v.hfov_deg),
            VIEW_SHADE_M,
        )
    };
    let titles = [
        "(a) LIDAR, separated",
        "(b) LIDAR, no separation",
        "(c) LWIR stereo",
        "(d) fused",
    ];
    let mut cells: Vec<(String, image::RgbImage)> = maps
        .iter()
        .zip(titles)
        .map(|((_, m), t)| view(m).map(|v| (t.to_string(), v)))
        .collect::<Result<_, _>>()?;
    cells.push(("exact truth".into(), view(truth)?));
    write_rgb(
        &out.path("figure78_occupied_views.png"),
        &compose_grid(
            &format!(
                "SAFFiR compartment, occupied state (viewpoint {} m {})",
                v.eye_offset_m[0].abs(),
                side_of_lidar(v.eye_offset_m[0])
            ),
            &cells,
            3,
        )?,
    )?;
    Ok(())
}

/// One state's score in one region: (state, region, score against truth).
type MapStateScore = (VoxelState, String, StateScore);

/// Every map's scores, by map name.
type Scores = [(String, Vec<MapStateScore>)];

fn saffir_notes(all: &Scores) -> String {
    let get = |map: &str, state: &str, region: &str| {
        all.iter()
            .find(|(n, _)| *n == map)
            .and_then(|(_, s)| s.iter().find(|(st, r, _)| st.name() == state && *r == region))
            .map(|(_, _, s)| *s)
            .unwrap_or_default()
    };
    let mut s = String::from(
        "One 5-s cloud and one LWIR pair with the fire established (the seed's single-frame assessment); \
         the separation curve is the hallway's (same LIDAR), fitted from its clear frames.\n\n",
    );
    let (with, without) = (
        get("lidar", "occupied", "overall"),
        get("lidar_no_separation", "occupied", "overall"),
    );
    s.push_str(&format!(
        "- Without separation the LIDAR indicates {} occupied voxels that are not occupied, with separation {} \
         (seed: significant errors without separation; scorecard `ch4.saffir_separation_needed`).\n",
        without.mismatched, with.mismatched,
    ));
    for state in ["occupied", "free"] {
        for region in ["upper", "lower"] {
            let (l, f) = (get("lidar", state, region), get("fused", state, region));
            s.push_str(&format!(
                "- {} slice, {state} (accuracy / inaccuracy): LIDAR {:.3} / {:.3}, fused {:.3} / {:.3} (seed: {}; \
                 `ch4.saffir_fused_better_upper_similar_lower`).\n",
                if region == "upper" { "Upper" } else { "Lower" },
                l.accuracy,
                l.inaccuracy,
                f.accuracy,
                f.inaccuracy,
                if region == "upper" {
                    "fusion improves on the LIDAR"
                } else {
                    "similar to the LIDAR"
                },
            ));
        }
    }
    s
}
