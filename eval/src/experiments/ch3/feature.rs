//! `ch3-feature`: the effect of the top filters of table 9 on a circular feature (section
//! 3.5.2): the Hough transform for circles on the Sobel gradient magnitude of a heated
//! spherical bulb, maximum accumulator value against radius, normalised per filter
//! (figures 42-43), and the width of each peak.

use super::super::ch2::write_panels_csv;
use crate::EvalError;
use crate::experiments::{Experiment, RunOptions};
use crate::figures::{Panel, Series, line_chart};
use crate::output::ExperimentOutput;
use pipeline::Image;
use pipeline::feature::hough_circle_profile;
use scenarios::Scenario;
use sim::camera::{CameraImage, StereoRenderer};

/// The `ch3-feature` experiment.
pub struct Ch3FeatureExperiment;

type Setting = (&'static str, &'static [(&'static str, &'static str)]);

const NLMEANS: Setting = (
    "StereoNLMeans",
    &[
        ("box_size", "3"),
        ("search_area_box_size", "5"),
        ("h_parameter", "11"),
    ],
);
const WIENFC_OBJECT: Setting = (
    "StereoWienFC",
    &[
        ("box_size", "3"),
        ("noise_level", "256"),
        ("number_of_consecutive_applications", "9"),
    ],
);
const WIENFC_BOUNDARY: Setting = (
    "StereoWienFC",
    &[
        ("box_size", "3"),
        ("noise_level", "32"),
        ("number_of_consecutive_applications", "5"),
    ],
);
const ANIDIF_BOUNDARY: Setting = (
    "StereoAniDif",
    &[
        ("function", "exponential"),
        ("iterations", "10"),
        ("gamma", "0.1"),
        ("k", "200"),
    ],
);
const AVGS: Setting = ("StereoAvgS", &[("method", "mean"), ("box_size", "5")]);
const FRS: Setting = (
    "StereoFrS",
    &[("box_size", "15"), ("cut_frequency_1", "4"), ("type", "low-pass")],
);

/// Table 9: the filters and settings of each column (object detection / boundary location x
/// isothermal / diverse / total).
const TABLE9: [(&str, &str, &[Setting]); 6] = [
    (
        "object",
        "isothermal",
        &[
            NLMEANS,
            (
                "StereoAvgST",
                &[("method", "mean"), ("box_size", "5"), ("number_of_frames", "7")],
            ),
            WIENFC_OBJECT,
        ],
    ),
    (
        "object",
        "diverse",
        &[
            NLMEANS,
            (
                "StereoAvgST",
                &[("method", "mean"), ("box_size", "5"), ("number_of_frames", "11")],
            ),
            WIENFC_OBJECT,
            AVGS,
        ],
    ),
    (
        "object",
        "total",
        &[
            NLMEANS,
            (
                "StereoAvgST",
                &[("method", "mean"), ("box_size", "5"), ("number_of_frames", "9")],
            ),
            WIENFC_OBJECT,
            AVGS,
            FRS,
        ],
    ),
    (
        "boundary",
        "isothermal",
        &[
            WIENFC_BOUNDARY,
            (
                "StereoAniDif",
                &[
                    ("function", "exponential"),
                    ("iterations", "10"),
                    ("gamma", "0.15"),
                    ("k", "20"),
                ],
            ),
            ("StereoWienF", &[("box_size", "3"), ("noise_level", "128")]),
        ],
    ),
    (
        "boundary",
        "diverse",
        &[
            (
                "StereoAvgST",
                &[("method", "mean"), ("box_size", "5"), ("number_of_frames", "3")],
            ),
            (
                "StereoWienFC",
                &[
                    ("box_size", "3"),
                    ("noise_level", "64"),
                    ("number_of_consecutive_applications", "3"),
                ],
            ),
            ANIDIF_BOUNDARY,
        ],
    ),
    (
        "boundary",
        "total",
        &[
            (
                "StereoAvgST",
                &[("method", "mean"), ("box_size", "5"), ("number_of_frames", "7")],
            ),
            WIENFC_BOUNDARY,
            ANIDIF_BOUNDARY,
            ("StereoWienF", &[("box_size", "3"), ("noise_level", "256")]),
        ],
    ),
];

/// Radii searched, px (the 60 mm bulb 1 m away is about 11 px in radius).
const RADII: std::ops::RangeInclusive<usize> = 3..=24;

/// Frames rendered for the temporal filters (the largest table 9 window).
const FRAMES: u64 = 11;

/// The width of the peak of a normalised profile: the radii whose value is at least half way
/// from the profile's minimum to its maximum, px (smaller is sharper).
pub fn peak_width(profile: &[(usize, f64)]) -> f64 {
    let (lo, hi) = profile
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.1), b.max(p.1))
        });
    if !(hi > lo) {
        return f64::NAN;
    }
    profile.iter().filter(|p| (p.1 - lo) / (hi - lo) >= 0.5).count() as f64
}

impl Experiment for Ch3FeatureExperiment {
    fn id(&self) -> &'static str {
        "ch3-feature"
    }

    fn description(&self) -> &'static str {
        "Feature distortion: Hough circle profile of a heated bulb, unfiltered and with the top filters of table 9 (figures 42-43)"
    }

    fn config_name(&self) -> Option<&'static str> {
        Some("ch3")
    }

    fn scene_keys(&self) -> Option<crate::experiments::SceneKeys> {
        Some(crate::experiments::SceneKeys {
            scenario: "feature_scene.scenario",
            clear: &[],
        })
    }

    fn run(&self, options: &RunOptions, out: &mut ExperimentOutput) -> Result<(), EvalError> {
        let (text, file) = options.config_text(self)?;
        let mut own = scenarios::experiments::Ch3::from_toml(&text, &file)?.feature_scene;
        let frames = match &mut own {
            None => bulb_frames(options.seed)?,
            Some(own) => scene_frames(own, options.seed)?,
        };
        let latest = frames.len() - 1;
        let radii: Vec<usize> = RADII.collect();
        let radius_note = match own {
            None => "radius of the profile's maximum (the bulb is about 11 px in radius)",
            Some(_) => "radius of the profile's maximum",
        };
        let unfiltered = normalised(hough_circle_profile(&frames[latest], &radii)?);
        let mut rows = Vec::new();
        let mut figures: Vec<(&str, Vec<Panel>)> =
            vec![("figure42_object", Vec::new()), ("figure43_boundary", Vec::new())];
        for (group, scene, settings) in TABLE9 {
            let mut series = vec![profile_series("unfiltered", &unfiltered, 6)];
            record_peak([group, scene, "none"], &unfiltered, radius_note, out, &mut rows);
            for (c, (name, params)) in settings.iter().enumerate() {
                let params: Vec<(String, String)> = params
                    .iter()
                    .map(|(k, v)| (k.to_string(), v.to_string()))
                    .collect();
                let filter = pipeline::filter::build(name, &params)?;
                let history: Vec<&Image<f32>> = frames.iter().collect();
                let (filtered, _, _) = pipeline::filter::apply_to_pair(filter.as_ref(), &history, &history)?;
                let profile = normalised(hough_circle_profile(&filtered, &radii)?);
                record_peak([group, scene, name], &profile, radius_note, out, &mut rows);
                series.push(profile_series(name, &profile, c));
            }
            if let Some((_, panels)) = figures.iter_mut().find(|(f, _)| f.ends_with(group)) {
                panels.push(Panel {
                    x_log: false,
                    y_log: false,
                    title: format!("{group}: {scene}"),
                    x_label: "radius (px)".into(),
                    y_label: "max. accumulator (normalised)".into(),
                    series,
                    x_range: None,
                    y_range: Some((0.0, 1.05)),
                });
            }
        }
        for (name, panels) in &figures {
            line_chart(&out.path(&format!("{name}.png")), panels, 1, 3, (1500, 430))?;
            write_panels_csv(out, &format!("{name}.csv"), panels)?;
        }
        out.write_text_csv(
            "peaks.csv",
            &["group", "scene", "filter", "peak_width_px", "peak_radius_px"],
            &rows,
        )?;
        out.note(&match &own {
            None => feature_notes(&rows),
            Some(own) => own_scene_notes(own, &rows),
        });
        Ok(())
    }
}

/// The left LWIR frames of a user's scene, its pair `own.stereo` (smoke and flames move; a
/// static scene's frames differ by their noise only).
fn scene_frames(
    own: &mut scenarios::experiments::SceneWithPair,
    seed: u64,
) -> Result<Vec<Image<f32>>, EvalError> {
    own.scenario.set_seed(seed);
    let scenario = &own.scenario;
    let Some(pair) = scenario.rig.stereo.iter().find(|p| p.name == own.stereo) else {
        return Err(EvalError::Scene(format!(
            "{}: no stereo pair {}",
            scenario.name, own.stereo
        )));
    };
    left_frames(scenario, pair, seed)
}

/// The notes of a user's scene: what was run, and each filter's peak width beside the
/// unfiltered one.
fn own_scene_notes(own: &scenarios::experiments::SceneWithPair, rows: &[Vec<String>]) -> String {
    let mut notes = format!(
        "Your scene {} seen by the left camera of its pair {}: {FRAMES} frames from time 0 at 30 Hz (the temporal \
         filters use them; the others filter the last), the Hough transform for circles on the Sobel gradient \
         magnitude, maximum accumulator against radius ({}-{} px), normalised per filter. Peak width = radii in \
         the upper half of the normalised profile (smaller is sharper); peak radius = the radius of the \
         maximum. A profile without a clear peak means the image holds no dominant circle of these radii.\n\n\
         The filters are table 9's, each at its setting for one column (group and scene of table 9).\n\n\
         | group | table 9 column | filter | peak width (px) | peak radius (px) |\n|---|---|---|---:|---:|\n",
        own.scenario.name,
        own.stereo,
        RADII.start(),
        RADII.end()
    );
    for r in rows {
        notes.push_str(&format!(
            "| {} | {} | {} | {} | {} |\n",
            r[0], r[1], r[2], r[3], r[4]
        ));
    }
    notes
}

/// The bulb scene's left LWIR frames: a static scene, so frames differ by their noise only.
fn bulb_frames(seed: u64) -> Result<Vec<Image<f32>>, EvalError> {
    let mut scenario = scenarios::load("ch3-bulb")?;
    scenario.set_seed(seed);
    let Some(pair) = scenario.rig.stereo.first() else {
        return Err(EvalError::Scene("ch3-bulb has no stereo pair".into()));
    };
    left_frames(&scenario, pair, seed)
}

/// [`FRAMES`] left LWIR frames of `pair` in `scenario` from time 0 at 30 frames per second,
/// the noise seeded from `seed`.
fn left_frames(scenario: &Scenario, pair: &sim::StereoRig, seed: u64) -> Result<Vec<Image<f32>>, EvalError> {
    let renderer = StereoRenderer::new(&scenario.world.geometry, pair, seed);
    (0..FRAMES)
        .map(
            |k| match renderer.render(&scenario.world.at(k as f64 / 30.0), k, true).left {
                CameraImage::Lwir(f) => Ok(f.values()),
                _ => Err(EvalError::Scene(format!("{}'s pair is not LWIR", scenario.name))),
            },
        )
        .collect()
}

/// A Hough profile scaled to its maximum.
fn normalised(p: Vec<(usize, f64)>) -> Vec<(usize, f64)> {
    let m = p.iter().map(|x| x.1).fold(0.0, f64::max);
    p.into_iter()
        .map(|(r, v)| (r, if m > 0.0 { v / m } else { 0.0 }))
        .collect()
}

/// A profile as a figure series.
fn profile_series(name: &str, profile: &[(usize, f64)], color: usize) -> Series {
    Series {
        name: name.into(),
        points: profile.iter().map(|&(r, v)| (r as f64, v)).collect(),
        color,
        markers: false,
        thin: false,
    }
}

/// A profile's peak width and radius: two summary rows and a row of `peaks.csv`, under
/// `[group, scene, filter]`.
fn record_peak(
    [group, scene, name]: [&str; 3],
    profile: &[(usize, f64)],
    radius_note: &str,
    out: &mut ExperimentOutput,
    rows: &mut Vec<Vec<String>>,
) {
    let peak = profile
        .iter()
        .fold((0usize, f64::NEG_INFINITY), |b, p| if p.1 > b.1 { *p } else { b });
    let width = peak_width(profile);
    out.summary.push(
        &format!("{group}.{scene}.{name}.peak_width_px"),
        Some(width),
        None,
        "px",
        "radii within the upper half of the normalised Hough profile (smaller is sharper)",
    );
    out.summary.push(
        &format!("{group}.{scene}.{name}.peak_radius_px"),
        Some(peak.0 as f64),
        None,
        "px",
        radius_note,
    );
    rows.push(vec![
        group.to_string(),
        scene.to_string(),
        name.to_string(),
        format!("{width}"),
        peak.0.to_string(),
    ]);
}

/// The note: each top filter's peak width against the unfiltered one, beside the seed's word.
fn feature_notes(rows: &[Vec<String>]) -> String {
    let width = |f: &str| {
        rows.iter()
            .find(|r| r[2] == f)
            .and_then(|r| r[3].parse::<f64>().ok())
            .unwrap_or(f64::NAN)
    };
    let base = width("none");
    let mut notes = format!(
        "A 60 mm bulb at 120 C, 1 m from an A35 (11 px radius), {FRAMES} noisy frames of the static scene (the \
         temporal filters use them; the others filter the last). Peak width = radii in the upper half of the \
         normalised profile; unfiltered: {base} px.\n\n"
    );
    for f in [
        "StereoNLMeans",
        "StereoWienFC",
        "StereoWienF",
        "StereoAniDif",
        "StereoAvgST",
        "StereoAvgS",
        "StereoFrS",
    ] {
        let w = width(f);
        notes.push_str(&format!(
            "- {f}: {w} px ({}; seed: {}).\n",
            if w > base {
                "widens the peak"
            } else if w < base {
                "sharpens the peak"
            } else {
                "keeps the peak"
            },
            match f {
                "StereoAvgST" | "StereoAvgS" | "StereoFrS" => "smooths the feature, widening the peak",
                _ => "preserves the feature",
            }
        ));
    }
    notes
}
