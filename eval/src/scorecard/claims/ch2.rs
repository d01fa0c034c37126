//! Chapter 2: the sensors in the small-scale apparatus (table 3) and the large-scale hallway.

use super::{Claim, VISIBILITY_FACTOR};
use crate::scorecard::evidence::{Check, Evidence, Reading};
use crate::summary::format_decimals;

fn small(metric: &str) -> String {
    format!("ch2-small-scale/{metric}")
}

fn large(metric: &str) -> String {
    format!("ch2-large-scale/{metric}")
}

/// The small-scale experiment's failure criterion for images as a change, % (an image metric
/// below `image_failure_fraction` of clear, scenarios/data/experiments/ch2.toml: 10%, a 90%
/// change); `None` if the built-in configuration cannot be read.
fn image_failure_change_pct() -> Option<f64> {
    let text = scenarios::builtin_data("experiments/ch2.toml")?;
    let config: scenarios::experiments::Ch2File = toml::from_str(text).ok()?;
    Some(100.0 * (1.0 - config.small_scale.image_failure_fraction))
}

/// Holds when the light test changes the device's signal by the failure criterion or more
/// ("flooded during the whole light test").
fn flooded(ev: &Evidence, what: &str, id: &str) -> Check {
    let key = small(&format!("{id}.light.max_change_pct"));
    match image_failure_change_pct() {
        Some(limit) => ev.above(what, &key, limit),
        None => Check::new(
            format!("{what} at the failure criterion"),
            format!("{what} n/a"),
            None,
        ),
    }
}

/// Each device's dense-test attenuation and failure visibilities within a factor of the seed's;
/// a threshold the device never crossed fails (the seed saw it cross).
fn thresholds(ev: &Evidence, devices: &[(&str, &str)], attenuation_m: f64, failure_m: f64) -> Vec<Check> {
    let mut checks = Vec::new();
    for (id, label) in devices {
        for (threshold, seed_m) in [("attenuation", attenuation_m), ("failure", failure_m)] {
            let what = format!("{label} {threshold} visibility");
            let key = small(&format!("{id}.dense.{threshold}_visibility_m"));
            checks.push(ev.crossed(&what, &key, |ev| {
                ev.near_factor(&what, &key, seed_m, VISIBILITY_FACTOR)
            }));
        }
    }
    checks
}

fn light_unaffected(ev: &Evidence, devices: &[(&str, &str)]) -> Vec<Check> {
    devices
        .iter()
        .map(|(id, label)| {
            ev.below(
                &format!("{label} light-test change %"),
                &small(&format!("{id}.light.max_change_pct")),
                10.0,
            )
        })
        .collect()
}

const THERMAL: [(&str, &str); 2] = [("flir_sc655", "SC655"), ("flir_tau320", "Tau320")];
const LIDARS: [(&str, &str); 2] = [("hokuyo_utm30lx", "Hokuyo"), ("ibeo_lux", "IBEO")];
const VISUAL: [(&str, &str); 2] = [("hp_webcam", "webcam"), ("kinect_rgb", "Kinect RGB")];
const SONARS: [(&str, &str); 2] = [("senscomp_6500", "Senscomp"), ("maxbotix_7092", "Maxbotix")];

/// Distances to the large-scale targets, m (table 2's "actual").
const TARGETS: [(&str, f64); 2] = [("target1", 3.0), ("target2", 4.90)];

pub(super) const CLAIMS: &[Claim] = &[
    Claim {
        id: "ch2.thermal_no_effect",
        section: "2.3.1.5, table 3",
        seed_statement: "Thermal cameras: no effect in dense, low-temperature smoke nor in light, high-temperature smoke; the image remains clear",
        by_construction: None,
        rule: "table 3's criterion (a signal attenuated by 10%) on the edge pixels of both cameras in both tests, \
               and the 100 C target's contrast changing by under 10% in the dense test",
        checks: |ev| {
            let mut c = Vec::new();
            for (id, label) in THERMAL {
                c.push(ev.never(
                    &format!("{label} dense attenuation"),
                    &small(&format!("{id}.dense.attenuation_visibility_m")),
                ));
                c.push(ev.below(
                    &format!("{label} light-test change %"),
                    &small(&format!("{id}.light.max_change_pct")),
                    10.0,
                ));
                c.push(ev.below(
                    &format!("{label} dense target contrast change %"),
                    &small(&format!("{id}.dense.target_contrast_change_pct")),
                    10.0,
                ));
            }
            c
        },
    },
    Claim {
        id: "ch2.radar_no_effect",
        section: "2.3.1.7, 2.3.2, table 3",
        seed_statement: "Radar: no effect; under 6% change in both small-scale tests, under 5 mm variation over the large-scale test",
        by_construction: None,
        rule: "the Micropilot's range never attenuated by 10% in the dense test, changed by under 6% in the light \
               test, and the large-scale radars varied by under 5 mm (a variation set by the radars' assumed range \
               noise, since the soot optics leave millimetre waves unattenuated)",
        checks: |ev| {
            vec![
                ev.never(
                    "Micropilot dense attenuation",
                    &small("micropilot_m.dense.attenuation_visibility_m"),
                ),
                ev.below(
                    "Micropilot light-test change %",
                    &small("micropilot_m.light.max_change_pct"),
                    6.0,
                ),
                ev.below(
                    "large-scale radar variation mm",
                    &large("radar.max_variation_mm"),
                    5.0,
                ),
            ]
        },
    },
    Claim {
        id: "ch2.lidar_attenuation_4m_failure_1m",
        section: "2.3.1.1, table 3",
        seed_statement: "LIDAR (Hokuyo UTM-30LX, IBEO Lux): attenuation at 4 m visibility; failure at 1 m visibility",
        by_construction: None,
        rule: "each LIDAR's attenuation and failure visibility within a factor 1.25 of 4 m and 1 m",
        checks: |ev| thresholds(ev, &LIDARS, 4.0, 1.0),
    },
    Claim {
        id: "ch2.lidar_no_effect_light",
        section: "2.3.1.1, table 3",
        seed_statement: "LIDAR: no effect in light, high-temperature smoke (the result is consistent with the no-smoke baseline)",
        by_construction: None,
        rule: "each LIDAR's signal changes by under 10% (table 3's criterion) over the light test",
        checks: |ev| light_unaffected(ev, &LIDARS),
    },
    Claim {
        id: "ch2.visual_attenuation_8m_failure_1m",
        section: "2.3.1.3, table 3",
        seed_statement: "Visual cameras: attenuation at 8 m visibility; failure at 1 m visibility",
        by_construction: None,
        rule: "the webcam's and the Kinect RGB camera's edge-pixel attenuation and failure visibility within a factor 1.25 of 8 m and 1 m",
        checks: |ev| thresholds(ev, &VISUAL, 8.0, 1.0),
    },
    Claim {
        id: "ch2.visual_no_effect_light",
        section: "2.3.1.3, table 3",
        seed_statement: "Visual cameras: the high-temperature, light smoke tests had no effect on the edges identified with either camera",
        by_construction: None,
        rule: "each visual camera's edge pixels change by under 10% over the light test",
        checks: |ev| light_unaffected(ev, &VISUAL),
    },
    Claim {
        id: "ch2.kinect_depth_poor_and_flooded",
        section: "2.3.1.4, table 3",
        seed_statement: "Kinect depth: poor results even with more than 8 m visibility in dense smoke; flooded by the fire's light during the whole light test",
        by_construction: None,
        rule: "the dense-test failure visibility at or above 8 m (within a factor 1.25), and the light test's depth \
               fraction changing by 90% or more (the experiment's failure criterion for images)",
        checks: |ev| {
            vec![
                ev.crossed(
                    "Kinect depth dense failure visibility",
                    &small("kinect_depth.dense.failure_visibility_m"),
                    |ev| {
                        ev.above(
                            "Kinect depth dense failure visibility",
                            &small("kinect_depth.dense.failure_visibility_m"),
                            8.0 / VISIBILITY_FACTOR,
                        )
                    },
                ),
                flooded(ev, "Kinect depth light-test change %", "kinect_depth"),
            ]
        },
    },
    Claim {
        id: "ch2.night_vision_failure_4m_and_flooded",
        section: "2.3.1.6, table 3",
        seed_statement: "Night vision: failure at about 4 m visibility; flooded by the fire's light during the whole light test",
        by_construction: None,
        rule: "the dense-test failure visibility within a factor 1.25 of 4 m, and the light test's edge pixels \
               changing by 90% or more (the experiment's failure criterion for images)",
        checks: |ev| {
            vec![
                ev.crossed(
                    "night vision failure visibility",
                    &small("atn_night_vision.dense.failure_visibility_m"),
                    |ev| {
                        ev.near_factor(
                            "night vision failure visibility",
                            &small("atn_night_vision.dense.failure_visibility_m"),
                            4.0,
                            VISIBILITY_FACTOR,
                        )
                    },
                ),
                flooded(ev, "night vision light-test change %", "atn_night_vision"),
            ]
        },
    },
    Claim {
        id: "ch2.sonar_temperature_error_corrected",
        section: "2.3.1.2, 2.4, eq. 3",
        seed_statement: "Sonar: a 10-20% error from the hot gas's speed of sound, which a correction with the path's gas temperature removes",
        by_construction: Some(
            "the light test's gas temperatures are built from the seed's thermocouple readings (its 250 C peak), and \
             the error is the speed of sound of eq. 3 in that gas",
        ),
        rule: "each sonar's largest light-test error between 10% and 20% (10% slack on each end), and the corrected \
               error under half of it",
        checks: |ev| {
            let mut c = Vec::new();
            for (id, label) in SONARS {
                let err = ev.value(&small(&format!("{id}.light.max_error_pct")));
                let corrected = ev.value(&small(&format!("{id}.light.corrected_max_error_pct")));
                let f = |v: Option<f64>| format_decimals(v, 1);
                c.push(Check::new(
                    format!("{label} error within 9-22%"),
                    format!("{label} error {}%", f(err)),
                    err.map(|e| (9.0..=22.0).contains(&e)),
                ));
                c.push(Check::new(
                    format!("{label} corrected error under half the error"),
                    format!("{label} corrected {}%", f(corrected)),
                    match (err, corrected) {
                        (Some(e), Some(k)) => Some(k < 0.5 * e),
                        _ => None,
                    },
                ));
            }
            c
        },
    },
    Claim {
        id: "ch2.ir_stereo_clear_and_dense_within_2pct",
        section: "2.3.2, table 2, 2.5",
        seed_statement: "Thermal IR stereo located both targets to within 2% of the actual distance in clear and in dense smoke (<1 m visibility)",
        by_construction: None,
        rule: "the median distance of each target's matched pixels within 2% of 3.0 m and 4.90 m, clear and dense",
        checks: |ev| {
            let mut c = Vec::new();
            for phase in ["clear", "dense"] {
                for (target, actual) in TARGETS {
                    c.push(ev.near_relative(
                        &format!("IR {target} {phase} m"),
                        &large(&format!("ir_stereo.{target}.{phase}_m")),
                        actual,
                        0.02,
                    ));
                }
            }
            c
        },
    },
    Claim {
        id: "ch2.visual_stereo_clear_only",
        section: "2.3.2, table 2",
        seed_statement: "Visual stereo: both targets within 3% in clear air; no value for either target in dense smoke",
        by_construction: None,
        rule: "each target's distance within 3% of actual in clear air, and in dense smoke either no distance or one \
               more than 10% off (not a located target)",
        checks: |ev| {
            let mut c = Vec::new();
            for (target, actual) in TARGETS {
                c.push(ev.near_relative(
                    &format!("visual {target} clear m"),
                    &large(&format!("visual_stereo.{target}.clear_m")),
                    actual,
                    0.03,
                ));
            }
            for (target, actual) in TARGETS {
                let key = large(&format!("visual_stereo.{target}.dense_m"));
                let reading = ev.reading(&key);
                let (ours, holds) = match reading {
                    Reading::Absent => (format!("visual {target} dense n/a"), None),
                    Reading::Empty => (format!("visual {target} dense: no value"), Some(true)),
                    Reading::Value(v) => (
                        format!("visual {target} dense {v:.2} m"),
                        Some((v - actual).abs() > 0.10 * actual),
                    ),
                };
                c.push(Check::new(
                    format!("visual {target} not located in dense smoke"),
                    ours,
                    holds,
                ));
            }
            c
        },
    },
    Claim {
        id: "ch2.ir_stereo_better_when_hotter",
        section: "2.3.2",
        seed_statement: "As the temperature of the target increased, the thermal IR stereo vision system provided better disparity mapping",
        by_construction: None,
        rule: "more matched pixels on each target in the dense phase (targets heated by the layer) than in clear air",
        checks: |ev| {
            TARGETS
                .iter()
                .map(|(target, _)| {
                    ev.exceeds(
                        &format!("IR {target} matched px"),
                        ("dense", &large(&format!("ir_stereo.{target}.dense_matched_px"))),
                        ("clear", &large(&format!("ir_stereo.{target}.clear_matched_px"))),
                        0.0,
                    )
                })
                .collect()
        },
    },
    Claim {
        id: "ch2.lidar_large_scale_onset_5m",
        section: "2.3.2, 2.4",
        seed_statement: "Large-scale: the LIDAR response began decreasing when the smoke visibility decreased to 5 m",
        by_construction: None,
        rule: "the highest visibility at which a target's range first shortens by 10% within a factor 1.25 of 5 m",
        checks: |ev| {
            let key = large("lidar.attenuation_onset_visibility_m");
            vec![ev.crossed("LIDAR onset visibility", &key, |ev| {
                ev.near_factor("LIDAR onset visibility", &key, 5.0, VISIBILITY_FACTOR)
            })]
        },
    },
    Claim {
        id: "ch2.lwir_visibility_over_20x",
        section: "2.4",
        seed_statement: "A visibility of 1.0 m in the visible range will have a visibility greater than 20 m in the far infrared",
        by_construction: None,
        rule: "each fuel's soot mass extinction at 632.8 nm over its 8-14 um band value (RDG-FA optics) above 20",
        checks: |ev| {
            ["latex", "propane", "wood"]
                .iter()
                .map(|fuel| {
                    ev.above(
                        &format!("{fuel} visible/LWIR extinction"),
                        &format!("appA-smoke/{fuel}.extinction_ratio.visible_over_lwir"),
                        20.0,
                    )
                })
                .collect()
        },
    },
];
