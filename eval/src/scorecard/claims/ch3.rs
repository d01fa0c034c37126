//! Chapter 3: intensity alignment (table 4), the filter sweeps (figures 34-40) and feature
//! distortion (figures 42-43).

use super::Claim;
use crate::scorecard::evidence::{Check, Evidence};
use crate::summary::format_decimals;

fn align(metric: &str) -> String {
    format!("ch3-alignment/{metric}")
}

/// The scenes and features of table 4 other than the fire feature.
const FEATURES: [(&str, &str); 5] = [
    ("isothermal", "left_target"),
    ("isothermal", "right_target"),
    ("diverse", "pipe_upper"),
    ("diverse", "pipe_lower"),
    ("fire", "pipe"),
];

const SCENES: [&str; 3] = ["isothermal", "diverse", "combined"];

/// StereoWienFC's score at least 90% of the top filter's in each scene of a test: the seed's own
/// measure of "almost as well" (section 3.5.1.2.1).
fn wienfc_near_top(ev: &Evidence, experiment: &str, test: &str) -> Vec<Check> {
    SCENES
        .iter()
        .map(|scene| {
            ev.at_least_times(
                &format!("{test} {scene}"),
                (
                    "StereoWienFC",
                    &format!("{experiment}/{test}.{scene}.StereoWienFC.accurate_minus_inaccurate_pct"),
                ),
                ("top filter", &format!("{experiment}/{test}.{scene}.top_filter")),
                0.9,
            )
        })
        .collect()
}

fn peak_width(test: &str, set: &str, filter: &str) -> String {
    format!("ch3-feature/{test}.{set}.{filter}.peak_width_px")
}

pub(super) const CLAIMS: &[Claim] = &[
    Claim {
        id: "ch3.alignment_both_better_than_none",
        section: "3.4.2, table 4",
        seed_statement: "Both intensity alignment methods are better than no method in all three scenes (the fire feature aside)",
        by_construction: Some(
            "the simulated pair differs by the 170-count offset calibrated on table 4's isothermal originals, which \
             either method removes",
        ),
        rule: "for every feature but the fire, the offset and the linear method each leave a smaller average absolute difference than the original",
        checks: |ev| {
            let mut c = Vec::new();
            for (scene, feature) in FEATURES {
                for method in ["offset", "linear"] {
                    c.push(ev.exceeds(
                        &format!("{scene} {feature}"),
                        ("original", &align(&format!("{scene}.{feature}.original"))),
                        (method, &align(&format!("{scene}.{feature}.{method}"))),
                        0.0,
                    ));
                }
            }
            c
        },
    },
    Claim {
        id: "ch3.linear_better_when_diverse",
        section: "3.4.2, table 4",
        seed_statement: "For the thermally diverse scene the linear fitting method aligns both features better than the offset method",
        by_construction: None,
        rule: "the linear method's difference below the offset method's on both pipe features of the diverse scene",
        checks: |ev| {
            ["pipe_upper", "pipe_lower"]
                .iter()
                .map(|feature| {
                    ev.exceeds(
                        &format!("diverse {feature}"),
                        ("offset", &align(&format!("diverse.{feature}.offset"))),
                        ("linear", &align(&format!("diverse.{feature}.linear"))),
                        0.0,
                    )
                })
                .collect()
        },
    },
    Claim {
        id: "ch3.fire_feature_not_fixed",
        section: "3.4.2, table 4",
        seed_statement: "With fire present, both methods fail to better align the fire feature significantly (the offset even worsens it) but align the cooler pipe much better",
        by_construction: None,
        rule: "each method leaves the fire feature above half its original difference, and brings the pipe below half of its own",
        checks: |ev| {
            let mut c = Vec::new();
            for (feature, fixed) in [("fire", false), ("pipe", true)] {
                let original = ev.value(&align(&format!("fire.{feature}.original")));
                for method in ["offset", "linear"] {
                    let after = ev.value(&align(&format!("fire.{feature}.{method}")));
                    let f = |v: Option<f64>| format_decimals(v, 1);
                    c.push(Check::new(
                        format!(
                            "fire scene {feature}: {method} {} half the original",
                            if fixed { "below" } else { "above" }
                        ),
                        format!("{feature} original {} -> {method} {}", f(original), f(after)),
                        match (original, after) {
                            (Some(o), Some(a)) => Some((a < 0.5 * o) == fixed),
                            _ => None,
                        },
                    ));
                }
            }
            c
        },
    },
    Claim {
        id: "ch3.wienfc_top_choice_object",
        section: "3.5.1.2.1, figures 34-36",
        seed_statement: "StereoWienFC is the top filter choice for object location (near the top score, fast, single pair) in every scene",
        by_construction: None,
        rule: "StereoWienFC's accurate-minus-inaccurate at least 90% of the top filter's (the seed's own 'almost as \
               well', section 3.5.1.2.1) in the isothermal, diverse and combined object tests",
        checks: |ev| wienfc_near_top(ev, "ch3-filters-object", "object"),
    },
    Claim {
        id: "ch3.wienfc_top_choice_boundary",
        section: "3.5.1.2.2, figures 38-40",
        seed_statement: "StereoWienFC is the top filter choice for boundary location in every scene",
        by_construction: None,
        rule: "StereoWienFC's accurate-minus-inaccurate at least 90% of the top filter's in the isothermal, diverse \
               and combined boundary tests",
        checks: |ev| wienfc_near_top(ev, "ch3-filters-boundary", "boundary"),
    },
    Claim {
        id: "ch3.wienfc_triples_unfiltered_boundary",
        section: "3.5.1.2.2",
        seed_statement: "For the combined boundary data StereoWienFC's accurate minus inaccurate (6%) is more than triple the unfiltered case's (< 2%)",
        by_construction: None,
        rule: "StereoWienFC's combined boundary score at least 3 times the unfiltered one",
        checks: |ev| {
            vec![ev.at_least_times(
                "boundary combined",
                (
                    "StereoWienFC",
                    "ch3-filters-boundary/boundary.combined.StereoWienFC.accurate_minus_inaccurate_pct",
                ),
                (
                    "none",
                    "ch3-filters-boundary/boundary.combined.none.accurate_minus_inaccurate_pct",
                ),
                3.0,
            )]
        },
    },
    Claim {
        id: "ch3.wienfc_keeps_feature",
        section: "3.5.2.2, figures 42-43",
        seed_statement: "StereoWienFC preserves the circular feature (a peak as sharp as the unfiltered one or sharper)",
        by_construction: None,
        rule: "StereoWienFC's Hough peak no wider than the unfiltered one in every object and boundary set",
        checks: |ev| {
            let mut c = Vec::new();
            for test in ["object", "boundary"] {
                for set in ["isothermal", "diverse", "total"] {
                    c.push(ev.not_above(
                        &format!("{test} {set} peak width px"),
                        ("StereoWienFC", &peak_width(test, set, "StereoWienFC")),
                        ("none", &peak_width(test, set, "none")),
                        0.0,
                    ));
                }
            }
            c
        },
    },
    Claim {
        id: "ch3.smoothing_filters_widen_feature",
        section: "3.5.2.2, figure 42",
        seed_statement: "StereoAvgST, StereoAvgS and StereoFrS all tended to smooth out the feature, widening the range of high-scoring radii",
        by_construction: None,
        rule: "each of the three filters' Hough peak wider than the unfiltered one in the combined object set",
        checks: |ev| {
            ["StereoAvgST", "StereoAvgS", "StereoFrS"]
                .iter()
                .map(|filter| {
                    ev.exceeds(
                        "object total peak width px",
                        (filter, &peak_width("object", "total", filter)),
                        ("none", &peak_width("object", "total", "none")),
                        0.0,
                    )
                })
                .collect()
        },
    },
];
