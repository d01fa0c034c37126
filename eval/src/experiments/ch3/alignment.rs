//! `ch3-alignment`: the offset (eq. 4) and linear means-fitting (eq. 5-8) intensity alignment
//! methods on an approximately isothermal scene, a thermally diverse scene and a scene with a
//! fire in view (section 3.4): table 4, histograms (figures 25-27), epipolar lines (28-30).

use super::super::ch2::write_panels_csv;
use crate::EvalError;
use crate::experiments::{Experiment, RunOptions};
use crate::figures::{Panel, Series, line_chart};
use crate::output::ExperimentOutput;
use glam::DVec3;
use pipeline::alignment::{AlignMethod, AlignOptions, align};
use pipeline::calibration::undistort_map;
use pipeline::{Image, Point3};
use scenarios::Scenario;
use scenarios::experiments::{AlignmentSceneFile, Ch3, FeatureFile};
use sim::camera::{CameraImage, StereoRenderer};

/// The `ch3-alignment` experiment.
pub struct Ch3AlignmentExperiment;

/// The methods compared, with their names in results.
const METHODS: [(&str, AlignMethod); 3] = [
    ("original", AlignMethod::None),
    ("offset", AlignMethod::Offset),
    ("linear", AlignMethod::Linear),
];

/// The seed's table 4 (average absolute feature intensity difference: original, offset,
/// linear).
fn seed_table4(scene: &str, feature: &str) -> Option<[f64; 3]> {
    Some(match (scene, feature) {
        ("isothermal", "left_target") => [170.2, 3.7, 4.7],
        ("isothermal", "right_target") => [175.0, 5.1, 4.3],
        ("diverse", "pipe_upper") => [91.5, 37.5, 7.6],
        ("diverse", "pipe_lower") => [139.0, 10.2, 6.7],
        ("fire", "fire") => [545.0, 654.0, 512.5],
        ("fire", "pipe") => [111.2, 14.1, 12.8],
        _ => return None,
    })
}

/// Mean of a `size` x `size` window of `image` centred on (row, column); `None` outside.
fn window(image: &Image<f32>, at: (f64, f64), size: usize) -> Option<Vec<f32>> {
    let half = size as f64 / 2.0;
    let (u0, v0) = ((at.0 - half).round(), (at.1 - half).round());
    if u0 < 0.0 || v0 < 0.0 || u0 as usize + size > image.height() || v0 as usize + size > image.width() {
        return None;
    }
    let (u0, v0) = (u0 as usize, v0 as usize);
    Some(
        (0..size)
            .flat_map(|du| (0..size).map(move |dv| (du, dv)))
            .map(|(du, dv)| image.get(u0 + du, v0 + dv))
            .collect(),
    )
}

impl Experiment for Ch3AlignmentExperiment {
    fn id(&self) -> &'static str {
        "ch3-alignment"
    }

    fn description(&self) -> &'static str {
        "Intensity alignment (offset and linear means fitting) on isothermal, thermally diverse and fire scenes (table 4, figures 25-30)"
    }

    fn config_name(&self) -> Option<&'static str> {
        Some("ch3")
    }

    fn scene_keys(&self) -> Option<crate::experiments::SceneKeys> {
        Some(crate::experiments::SceneKeys {
            scenario: "own_scene.scenario",
            clear: &[],
        })
    }

    fn run(&self, options: &RunOptions, out: &mut ExperimentOutput) -> Result<(), EvalError> {
        let (text, file) = options.config_text(self)?;
        let mut ch3 = Ch3::from_toml(&text, &file)?;
        ch3.set_seed(options.seed);
        let mut rows = Vec::new();
        for (k, (scene, scenario)) in ch3.config.alignment.iter().zip(&ch3.alignment).enumerate() {
            rows.extend(align_scene(
                k,
                scene,
                scenario,
                ch3.derived_feature_size,
                options.seed,
                out,
            )?);
        }
        write_table4(&rows, out)?;
        let notes = match ch3.derived_feature_size {
            None => notes(&rows, out),
            Some(_) => own_scene_notes(&rows),
        };
        out.note(&notes);
        Ok(())
    }
}

/// A world point's projection into camera `m`, pixels.
fn project(m: &sim::CameraMount, point_in_world: DVec3) -> Option<(f64, f64)> {
    m.camera.project(Point3::from(
        m.world_from_camera.inverse().transform_point(point_in_world),
    ))
}

/// The mean absolute difference of two feature windows, counts.
fn mean_abs_difference(a: &[f32], b: &[f32]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| f64::from((x - y).abs()))
        .sum::<f64>()
        / a.len() as f64
}

/// The pair's LWIR frame (both cameras exposed at `world_left` and `world_right`), undistorted;
/// `None` when the pair is not LWIR.
fn undistorted_pair(
    renderer: &StereoRenderer,
    pair: &sim::StereoRig,
    world_left: &sim::WorldAt,
    world_right: &sim::WorldAt,
) -> Option<(Image<f32>, Image<f32>)> {
    let frame = renderer.render_pair(world_left, world_right, 1, true);
    let (CameraImage::Lwir(l), CameraImage::Lwir(r)) = (&frame.left, &frame.right) else {
        return None;
    };
    Some((
        undistort_map(&pair.left.camera_model()).apply(&l.values(), 0.0),
        undistort_map(&pair.right.camera_model()).apply(&r.values(), 0.0),
    ))
}

/// One scene of table 4: its pair rendered and undistorted, every feature's difference after
/// each method (rows of table 4, and the summary's), the unsynchronised exposures of a scene
/// with flames, and its histogram (figures 25-27) and epipolar line (28-30) figures. With
/// `derived_feature_size` (a user's scene) the features are derived from the scene
/// ([`derived_features`]) and no seed value stands beside them.
fn align_scene(
    k: usize,
    scene: &AlignmentSceneFile,
    scenario: &Scenario,
    derived_feature_size: Option<usize>,
    seed: u64,
    out: &mut ExperimentOutput,
) -> Result<Vec<Vec<String>>, EvalError> {
    let Some(pair) = scenario.rig.stereo.iter().find(|p| p.name == scene.stereo) else {
        return Err(EvalError::Scene(format!(
            "alignment[{k}]: no stereo pair {}",
            scene.stereo
        )));
    };
    let renderer = StereoRenderer::new(
        &scenario.world.geometry,
        pair,
        sim::rng::stream_seed(seed, k as u64, &scene.scene),
    );
    let world = scenario.world.at(0.0);
    let Some((left, right)) = undistorted_pair(&renderer, pair, &world, &world) else {
        return Err(EvalError::Scene(format!(
            "alignment[{k}]: stereo pair {} is not LWIR",
            scene.stereo
        )));
    };
    let derived;
    let scene = match derived_feature_size {
        None => scene,
        Some(size) => {
            derived = AlignmentSceneFile {
                features: derived_features(scenario, pair, size, (&left, &right)),
                ..scene.clone()
            };
            if derived.features.is_empty() {
                return Err(EvalError::Scene(format!(
                    "{}: no object or flame of the scene is seen by both cameras of {} with a {size}x{size} window inside both images",
                    scenario.name, pair.name
                )));
            }
            &derived
        }
    };
    let own = derived_feature_size.is_some();
    let points = feature_points(scene, scenario, pair, &left)?;
    let range = left
        .as_slice()
        .iter()
        .chain(right.as_slice())
        .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    let mut rows = Vec::new();
    let mut hist_panels = Vec::new();
    let mut line_panels = Vec::new();
    for (j, (method_name, method)) in METHODS.into_iter().enumerate() {
        let aligned = align(&left, &right, method, &AlignOptions::default())?;
        for (f, point) in scene.features.iter().zip(&points) {
            let diff = feature_difference(&scene.scene, f, pair, *point, (&left, &aligned.right))?;
            let seed = seed_table4(&scene.scene, &f.name).filter(|_| !own);
            out.summary.push(
                &format!("{}.{}.{method_name}", scene.scene, f.name),
                Some(diff),
                seed.map(|s| s[j]),
                "counts",
                &format!(
                    "average absolute difference over the {0}x{0} feature windows; gain {1:.4}, offset {2:.1}{3}",
                    f.size,
                    aligned.gain,
                    aligned.offset,
                    if !own && scene.scene == "isothermal" && method_name == "original" {
                        "; by construction (the pair's offset is calibrated on this row of table 4)"
                    } else {
                        ""
                    }
                ),
            );
            rows.push(vec![
                scene.scene.clone(),
                f.name.clone(),
                format!("{0}x{0}", f.size),
                method_name.to_string(),
                format!("{diff:.1}"),
                seed.map(|s| format!("{:.1}", s[j])).unwrap_or_default(),
            ]);
        }
        hist_panels.push(histogram_panel(
            &scene.scene,
            method_name,
            &left,
            &aligned.right,
            range,
        ));
        line_panels.extend(epipolar_panels(&scene.scene, method_name, &left, &aligned.right));
    }
    if !scenario.world.flames.is_empty() {
        write_delayed_exposures(scene, scenario, pair, &renderer, &points, out)?;
    }
    write_scene_figures(k, &scene.scene, &hist_panels, &line_panels, out)?;
    Ok(rows)
}

/// The mean absolute difference of feature `f`'s windows about its projections of
/// `point_in_world` into the left image and the aligned right one, counts.
fn feature_difference(
    scene: &str,
    f: &FeatureFile,
    pair: &sim::StereoRig,
    point_in_world: DVec3,
    (left, aligned_right): (&Image<f32>, &Image<f32>),
) -> Result<f64, EvalError> {
    let (Some(pl), Some(pr)) = (
        project(&pair.left, point_in_world),
        project(&pair.right, point_in_world),
    ) else {
        return Err(EvalError::Scene(format!(
            "{scene}: feature {} is behind a camera",
            f.name
        )));
    };
    let (Some(a), Some(b)) = (window(left, pl, f.size), window(aligned_right, pr, f.size)) else {
        return Err(EvalError::Scene(format!(
            "{scene}: feature {} is out of view",
            f.name
        )));
    };
    Ok(mean_abs_difference(&a, &b))
}

/// Scene `k`'s figures 25-27 (histograms of the three methods) and 28-30 (epipolar lines),
/// with their data.
fn write_scene_figures(
    k: usize,
    scene: &str,
    hist_panels: &[Panel],
    line_panels: &[Panel],
    out: &ExperimentOutput,
) -> Result<(), EvalError> {
    // A user's scene is named by its scenario, which may hold any character: in file names
    // only letters, digits, '-' and '_' are kept (others become '_').
    let scene: String = scene
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect();
    let name = format!("figure{}_histograms_{scene}", 25 + k);
    line_chart(&out.path(&format!("{name}.png")), hist_panels, 1, 3, (1500, 420))?;
    write_panels_csv(out, &format!("{name}.csv"), hist_panels)?;
    let name = format!("figure{}_epipolar_{scene}", 28 + k);
    line_chart(&out.path(&format!("{name}.png")), line_panels, 3, 2, (1200, 1000))?;
    write_panels_csv(out, &format!("{name}.csv"), line_panels)
}

/// The features of a user's scene, `size` pixels square: for every object, the point of its
/// surface the left camera sees on the line to the object's centre (its bounding box's),
/// where the right camera sees that point too; and every flame (its point found on its axis
/// as for table 4's fire, [`feature_points`]) whose axis midpoint both cameras see. Only
/// features whose windows lie inside both images are kept, in the scene's order.
fn derived_features(
    scenario: &Scenario,
    pair: &sim::StereoRig,
    size: usize,
    (left, right): (&Image<f32>, &Image<f32>),
) -> Vec<FeatureFile> {
    let geometry = &scenario.world.geometry;
    let in_both = |point_in_world: DVec3| {
        project(&pair.left, point_in_world)
            .zip(project(&pair.right, point_in_world))
            .is_some_and(|(pl, pr)| window(left, pl, size).is_some() && window(right, pr, size).is_some())
            && geometry.is_visible(pair.right.origin_in_world(), point_in_world)
    };
    let mut features = Vec::new();
    let left_origin = pair.left.origin_in_world();
    for object in geometry.objects() {
        let (lo, hi) = object.aabb();
        let towards = (lo + hi) / 2.0 - left_origin;
        let Some(dir) = towards.try_normalize() else {
            continue;
        };
        let reach = towards.length() + (hi - lo).length();
        let Some(hit) = geometry.closest_hit(left_origin, dir, reach) else {
            continue;
        };
        if hit.object == object.id && in_both(hit.point_in_world) {
            features.push(FeatureFile {
                name: object.spec.name.clone(),
                point_m: Some(hit.point_in_world.to_array()),
                on_flame: None,
                size,
            });
        }
    }
    for flame in &scenario.world.flames {
        let (base, _, height) = flame.bounds();
        let middle = base + DVec3::Z * (height / 2.0);
        if in_both(middle) && geometry.is_visible(left_origin, middle) {
            features.push(FeatureFile {
                name: flame.spec().name.clone(),
                point_m: None,
                on_flame: Some(flame.spec().name.clone()),
                size,
            });
        }
    }
    features
}

/// Each feature's point: given, or found on a flame's axis (the lowest window of the left
/// image with at most one saturated pixel).
fn feature_points(
    scene: &AlignmentSceneFile,
    scenario: &Scenario,
    pair: &sim::StereoRig,
    left: &Image<f32>,
) -> Result<Vec<DVec3>, EvalError> {
    let opts = AlignOptions::default();
    let saturated = opts.saturation - opts.saturation_margin * opts.full_scale;
    let mut points = Vec::with_capacity(scene.features.len());
    for f in &scene.features {
        let point = match (&f.point_m, &f.on_flame) {
            (Some(p), _) => DVec3::from(*p),
            (None, Some(name)) => {
                let Some(flame) = scenario.world.flames.iter().find(|fl| &fl.spec().name == name) else {
                    return Err(EvalError::Scene(format!("{}: no flame {name}", scene.scene)));
                };
                let (base, _, height) = flame.bounds();
                let steps = (height / 0.01).ceil() as usize;
                let at = |k: usize| base + DVec3::Z * (k as f64 * 0.01);
                (0..=steps)
                    .map(at)
                    .find(|p| {
                        project(&pair.left, *p)
                            .and_then(|pl| window(left, pl, f.size))
                            .is_some_and(|w| w.iter().filter(|x| **x >= saturated).count() <= 1)
                    })
                    .unwrap_or_else(|| at(steps))
            }
            (None, None) => {
                return Err(EvalError::Scene(format!(
                    "{}: feature {} has no point",
                    scene.scene, f.name
                )));
            }
        };
        points.push(point);
    }
    Ok(points)
}

/// One panel of figures 25-27: the left and the aligned right image's histograms, 64 bins over
/// the pair's range `(lo, hi)`.
fn histogram_panel(
    scene: &str,
    method_name: &str,
    left: &Image<f32>,
    right: &Image<f32>,
    (lo, hi): (f32, f32),
) -> Panel {
    let bins = 64usize;
    let hist = |img: &Image<f32>| -> Vec<(f64, f64)> {
        let mut h = vec![0usize; bins];
        for &x in img.as_slice() {
            let b = (((x - lo) / (hi - lo).max(1e-6)) * bins as f32) as usize;
            h[b.min(bins - 1)] += 1;
        }
        h.iter()
            .enumerate()
            .map(|(i, &c)| {
                (
                    f64::from(lo) + (i as f64 + 0.5) * f64::from(hi - lo) / bins as f64,
                    c as f64,
                )
            })
            .collect()
    };
    Panel {
        x_log: false,
        // The seed's figure 27 (fire) uses a log count axis to show the hot tail.
        y_log: scene == "fire",
        title: format!("{scene}: {method_name}"),
        x_label: "intensity (counts)".into(),
        y_label: "pixels".into(),
        series: vec![
            Series {
                name: "left".into(),
                points: hist(left),
                color: 0,
                markers: false,
                thin: false,
            },
            Series {
                name: "right".into(),
                points: hist(right),
                color: 1,
                markers: false,
                thin: false,
            },
        ],
        x_range: None,
        y_range: None,
    }
}

/// The panels of figures 28-30: the left and the aligned right image along rows 50 and 150.
fn epipolar_panels(scene: &str, method_name: &str, left: &Image<f32>, right: &Image<f32>) -> Vec<Panel> {
    [50usize, 150]
        .into_iter()
        .map(|row| {
            let line = |img: &Image<f32>| -> Vec<(f64, f64)> {
                (0..img.width())
                    .map(|v| (v as f64, f64::from(img.get(row.min(img.height() - 1), v))))
                    .collect()
            };
            Panel {
                x_log: false,
                y_log: false,
                title: format!("{scene}: {method_name}, row {row}"),
                x_label: "column".into(),
                y_label: "intensity (counts)".into(),
                series: vec![
                    Series {
                        name: "left".into(),
                        points: line(left),
                        color: 0,
                        markers: false,
                        thin: true,
                    },
                    Series {
                        name: "right".into(),
                        points: line(right),
                        color: 1,
                        markers: false,
                        thin: true,
                    },
                ],
                x_range: None,
                y_range: None,
            }
        })
        .collect()
}

/// Flickering flames and unsynchronised cameras: the same pair with the right camera exposed
/// half a frame and one frame (60 Hz) after the left, as free-running cameras are (the seed's
/// pair was recorded at 10 Hz; its synchronisation is not stated); summary rows
/// `<scene>.<feature>.<method>.right_delay_<ms>ms`.
fn write_delayed_exposures(
    scene: &AlignmentSceneFile,
    scenario: &Scenario,
    pair: &sim::StereoRig,
    renderer: &StereoRenderer,
    points: &[DVec3],
    out: &mut ExperimentOutput,
) -> Result<(), EvalError> {
    for delay_ms in [8.3, 16.7] {
        let Some((left, right)) = undistorted_pair(
            renderer,
            pair,
            &scenario.world.at(0.0),
            &scenario.world.at(delay_ms / 1000.0),
        ) else {
            continue;
        };
        for (method_name, method) in METHODS {
            let aligned = align(&left, &right, method, &AlignOptions::default())?;
            for (f, point) in scene.features.iter().zip(points) {
                let (Some(pl), Some(pr)) = (project(&pair.left, *point), project(&pair.right, *point)) else {
                    continue;
                };
                let diff = window(&left, pl, f.size)
                    .zip(window(&aligned.right, pr, f.size))
                    .map(|(a, b)| mean_abs_difference(&a, &b));
                out.summary.push(
                    &format!("{}.{}.{method_name}.right_delay_{:.0}ms", scene.scene, f.name, delay_ms.round()),
                    diff,
                    None,
                    "counts",
                    &format!(
                        "as {}.{}.{method_name}, the right camera exposed {delay_ms} ms after the left (unsynchronised 60 Hz cameras; the flames flicker at {:.1} Hz)",
                        scene.scene,
                        f.name,
                        scenario.world.flames[0].frequency_hz()
                    ),
                );
            }
        }
    }
    Ok(())
}

/// `table4.csv`.
fn write_table4(rows: &[Vec<String>], out: &ExperimentOutput) -> Result<(), EvalError> {
    out.write_text_csv(
        "table4.csv",
        &[
            "scene",
            "feature",
            "feature_size",
            "method",
            "avg_abs_difference_counts",
            "seed_counts",
        ],
        rows,
    )
}

/// The notes of a user's scene: what the features are, and the table.
fn own_scene_notes(rows: &[Vec<String>]) -> String {
    let mut notes = String::from(
        "Your scene's LWIR pair, aligned by the offset (eq. 4) and linear means-fitting (eq. 5-8) methods of \
         section 3.4. Each feature is a window around the projection, in each undistorted image, of the point of an \
         object's surface the left camera sees towards the object's centre (where the right camera sees it too), \
         or of a flame's point found on its axis as for table 4's fire; the value is the average absolute \
         intensity difference (14-bit counts) between the left window and the aligned right one. Pixels within \
         6% of saturation are ignored by both methods. A lower difference after a method is better; a feature \
         the methods cannot bring together differs between the views (a flame seen along different chords, a \
         surface whose radiance depends on the view).\n\n",
    );
    notes.push_str("| scene | feature | window | method | difference (counts) |\n|---|---|---|---|---:|\n");
    for r in rows {
        notes.push_str(&format!(
            "| {} | {} | {} | {} | {} |\n",
            r[0], r[1], r[2], r[3], r[4]
        ));
    }
    notes
}

/// The notes: table 4 beside the seed's, the fire feature, and what the scorecard's claims on
/// alignment test.
fn notes(rows: &[Vec<String>], out: &ExperimentOutput) -> String {
    let mut notes = String::from(
        "Average absolute intensity difference (14-bit counts) between a feature's window in the left image and in \
         the aligned right image, both undistorted, the windows centred on the feature's projection in each camera \
         (the A35 pair's right camera reads 170 counts higher on an isothermal scene at the room's temperature, the \
         seed's own measurement of its cameras: the isothermal scene's original differences repeat it by \
         construction; the gains are equal, no camera-to-camera gain spread being found published; NETD noise and \
         fixed-pattern noise included). Pixels within 6% of saturation are ignored by both methods (section 3.4.1).\n\n",
    );
    notes.push_str("| scene | feature | method | ours | seed |\n|---|---|---|---:|---:|\n");
    for r in rows {
        notes.push_str(&format!(
            "| {} | {} | {} | {} | {} |\n",
            r[0], r[1], r[3], r[4], r[5]
        ));
    }
    let get = |scene: &str, feature: &str, method: &str| {
        rows.iter()
            .find(|r| r[0] == scene && r[1] == feature && r[3] == method)
            .and_then(|r| r[4].parse::<f64>().ok())
            .unwrap_or(f64::NAN)
    };
    let (fo, ff) = (get("fire", "fire", "original"), get("fire", "fire", "offset"));
    notes.push_str(&format!(
        "\n- The fire feature: original {fo:.1}, offset {ff:.1}, linear {:.1} counts (seed: 545.0, 654.0, 512.5; \
         neither method helps, the offset worsens it; scorecard `ch3.fire_feature_not_fixed`). Our fire is a volumetric flame (`sim::flames`: \
         Heskestad height, McCaffrey temperatures, puffing at 1.5/sqrt(D) Hz, turbulent fluctuations); the two \
         cameras see it along different chords, so its radiance differs between the views even when they expose \
         together. With free-running cameras the right one exposes later and the flame has moved: original \
         {:.1} and {:.1} counts with the right camera 8.3 and 16.7 ms late (the `right_delay` rows), which no \
         global alignment can remove.\n",
        get("fire", "fire", "linear"),
        out.summary.ours("fire.fire.original.right_delay_8ms").unwrap_or(f64::NAN),
        out.summary.ours("fire.fire.original.right_delay_17ms").unwrap_or(f64::NAN),
    ));
    notes.push_str(
        "- Whether both methods reduce every other feature's difference (seed: they do) is scorecard claim \
         `ch3.alignment_both_better_than_none`, by construction here: the pair's calibrated offset is what they remove.\n\
         - Whether the linear fit beats the offset on both pipe features of the thermally diverse scene (seed: it \
         does, because the right camera's gain differs) is `ch3.linear_better_when_diverse`; our cameras' gains are \
         equal (no camera-to-camera gain spread found published), so the linear fit has no gain difference to \
         correct, and its slope follows the scene's noise and structure instead.\n\
         - Our differences are set by the simulated cameras' 170-count offset difference (calibration: table 4's \
         isothermal originals, so those rows hold by construction), their noise and the scene's own structure \
         seen from two viewpoints; the seed's by its two A35s, so the sizes differ while the ordering is the \
         physics of eq. 4-8.\n",
    );
    notes
}
