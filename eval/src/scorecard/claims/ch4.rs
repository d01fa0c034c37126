//! Chapter 4: smoke separation and evidential fusion in the hallway (section 4.4.1) and the
//! SAFFiR ship (section 4.4.2). Every claim about fusion checks inaccuracy beside accuracy.

use super::{Claim, SIMILAR};
use crate::scorecard::evidence::{Check, Evidence};

fn hallway(state: &str, region: &str, map: &str, measure: &str, phase: &str) -> String {
    format!("ch4-hallway/{state}.{region}.{map}.{measure}.{phase}")
}

fn saffir(state: &str, region: &str, map: &str, measure: &str) -> String {
    format!("ch4-saffir/{state}.{region}.{map}.{measure}.all")
}

/// Fused accuracy above `sensor`'s in a hallway phase.
fn fused_above(ev: &Evidence, state: &str, region: &str, sensor: &str, phase: &str) -> Check {
    ev.exceeds(
        &format!("{phase} {state} {region} accuracy"),
        ("fused", &hallway(state, region, "fused", "accuracy", phase)),
        (sensor, &hallway(state, region, sensor, "accuracy", phase)),
        0.0,
    )
}

/// Fused inaccuracy at most [`SIMILAR`] above the LIDAR's (the seed: "similar but higher").
fn inaccuracy_similar(ev: &Evidence, state: &str, region: &str, phase: &str) -> Check {
    ev.not_above(
        &format!("{phase} {state} {region} inaccuracy"),
        ("fused", &hallway(state, region, "fused", "inaccuracy", phase)),
        ("LIDAR", &hallway(state, region, "lidar", "inaccuracy", phase)),
        SIMILAR,
    )
}

pub(super) const CLAIMS: &[Claim] = &[
    Claim {
        id: "ch4.separation_under_0_4pct",
        section: "4.4.1.1, figure 60",
        seed_statement: "Less than 0.4% of returns in the low-attenuation point cloud were smoke points",
        by_construction: None,
        rule: "the largest share of smoke returns in any frame's low-attenuation cloud under 0.4%",
        checks: |ev| {
            vec![ev.below(
                "largest smoke share %",
                "ch4-hallway/separation.smoke_pct_low_attenuation.max",
                0.4,
            )]
        },
    },
    Claim {
        id: "ch4.clear_lidar_best_occupied_fused_within_5pct",
        section: "4.4.1.2.2, figure 71",
        seed_statement: "Initially the fusion's occupied results were worse than the LIDAR's by less than 5% accuracy but better than the LWIR's by more than 60%",
        by_construction: None,
        rule: "clear phase, occupied, overall: LIDAR above fused by at most 0.05, fused above LWIR by more than 0.6, \
               and fused inaccuracy at most 0.05 above the LIDAR's",
        checks: |ev| {
            let acc = |m: &str| hallway("occupied", "overall", m, "accuracy", "clear");
            vec![
                ev.exceeds(
                    "clear occupied accuracy",
                    ("LIDAR", &acc("lidar")),
                    ("fused", &acc("fused")),
                    0.0,
                ),
                ev.not_above(
                    "clear occupied accuracy",
                    ("LIDAR", &acc("lidar")),
                    ("fused", &acc("fused")),
                    SIMILAR,
                ),
                ev.exceeds(
                    "clear occupied accuracy",
                    ("fused", &acc("fused")),
                    ("LWIR", &acc("lwir")),
                    0.6,
                ),
                inaccuracy_similar(ev, "occupied", "overall", "clear"),
            ]
        },
    },
    Claim {
        id: "ch4.dense_fused_better_occupied",
        section: "4.5",
        seed_statement: "For the occupied state in dense smoke, sensor fusion provided higher accuracies than the LIDAR",
        by_construction: None,
        rule: "dense phase, occupied, overall: fused accuracy above the LIDAR's and the LWIR's, and fused inaccuracy at most 0.05 above the LIDAR's",
        checks: |ev| {
            vec![
                fused_above(ev, "occupied", "overall", "lidar", "dense"),
                fused_above(ev, "occupied", "overall", "lwir", "dense"),
                inaccuracy_similar(ev, "occupied", "overall", "dense"),
            ]
        },
    },
    Claim {
        id: "ch4.lidar_no_occupied_in_some_dense_frames",
        section: "4.5, figures 64, 71",
        seed_statement: "The LIDAR failed to provide any occupied state information for some scenes in dense smoke",
        by_construction: None,
        rule: "the LIDAR's lowest occupied accuracy over the dense fused frames under 0.05",
        checks: |ev| {
            vec![ev.below(
                "LIDAR occupied accuracy, worst dense frame",
                "ch4-hallway/occupied.overall.lidar.accuracy.dense_min",
                SIMILAR,
            )]
        },
    },
    Claim {
        id: "ch4.thinning_fused_better_overall_and_upper",
        section: "4.5, figures 71, 73, 75",
        seed_statement: "As the smoke was thinning, sensor fusion gave higher occupied accuracies than the LIDAR overall and in the upper slice, the LIDAR higher in the lower slice",
        by_construction: None,
        rule: "thinning phase, occupied: fused above the LIDAR overall and in the upper slice, the LIDAR above fused \
               in the lower slice, and fused inaccuracy at most 0.05 above the LIDAR's overall",
        checks: |ev| {
            let acc = |region: &str, m: &str| hallway("occupied", region, m, "accuracy", "thinning");
            vec![
                fused_above(ev, "occupied", "overall", "lidar", "thinning"),
                fused_above(ev, "occupied", "upper", "lidar", "thinning"),
                ev.exceeds(
                    "thinning occupied lower accuracy",
                    ("LIDAR", &acc("lower", "lidar")),
                    ("fused", &acc("lower", "fused")),
                    0.0,
                ),
                inaccuracy_similar(ev, "occupied", "overall", "thinning"),
            ]
        },
    },
    Claim {
        id: "ch4.free_fused_better_in_smoke",
        section: "4.4.1.2.2, 4.5, figure 71b",
        seed_statement: "Sensor fusion had higher free-space accuracies than either sensor in dense and thinning smoke",
        by_construction: None,
        rule: "dense and thinning phases, free, overall: fused accuracy above the LIDAR's and the LWIR's, and fused inaccuracy at most 0.05 above the LIDAR's",
        checks: |ev| {
            let mut c = Vec::new();
            for phase in ["dense", "thinning"] {
                c.push(fused_above(ev, "free", "overall", "lidar", phase));
                c.push(fused_above(ev, "free", "overall", "lwir", phase));
                c.push(inaccuracy_similar(ev, "free", "overall", phase));
            }
            c
        },
    },
    Claim {
        id: "ch4.upper_free_over_0_4_when_lidar_0",
        section: "4.4.1.2.2, 4.5, figure 73b",
        seed_statement: "Sensor fusion provided more than 40% free-space accuracy in the upper slice in dense smoke when the LIDAR accuracy was 0%",
        by_construction: None,
        rule: "some dense fused frames where the LIDAR's upper free accuracy is under 0.05, and the fused upper free accuracy over those frames above 0.4",
        checks: |ev| {
            vec![
                ev.above(
                    "dense frames with the LIDAR blind upstairs",
                    "ch4-hallway/free.upper.lidar_blind_frames.dense",
                    0.0,
                ),
                ev.above(
                    "fused upper free accuracy in those frames",
                    "ch4-hallway/free.upper.fused.accuracy.dense_lidar_blind",
                    0.4,
                ),
            ]
        },
    },
    Claim {
        id: "ch4.fused_inaccuracy_similar",
        section: "4.4.1.2.2",
        seed_statement: "The fusion method provided similar but higher inaccuracy results compared to the individual sensors",
        by_construction: None,
        rule: "over the whole test, for both states overall and in both slices: fused inaccuracy at most 0.05 above the LIDAR's",
        checks: |ev| {
            let mut c = Vec::new();
            for state in ["occupied", "free"] {
                for region in ["overall", "upper", "lower"] {
                    c.push(inaccuracy_similar(ev, state, region, "all"));
                }
            }
            c
        },
    },
    Claim {
        id: "ch4.fused_better_over_whole_test",
        section: "4.4.1.2.2, 4.5",
        seed_statement: "Over the combined full range of conditions from clear to thick smoke, the evidential fusion gave better occupied and free results than either sensor alone",
        by_construction: None,
        rule: "whole test, overall: fused accuracy above the LIDAR's and the LWIR's for both states, and fused inaccuracy at most 0.05 above the LIDAR's",
        checks: |ev| {
            let mut c = Vec::new();
            for state in ["occupied", "free"] {
                c.push(fused_above(ev, state, "overall", "lidar", "all"));
                c.push(fused_above(ev, state, "overall", "lwir", "all"));
                c.push(inaccuracy_similar(ev, state, "overall", "all"));
            }
            c
        },
    },
    Claim {
        id: "ch4.saffir_separation_needed",
        section: "4.4.2, figure 78",
        seed_statement: "Without separating the high-attenuation returns the LIDAR map has significant errors; with it, the LIDAR cannot range to the occupied boundaries in the smoky upper room",
        by_construction: None,
        rule: "occupied inaccuracy without separation more than 0.05 above the one with it, and the separated LIDAR's \
               occupied accuracy in the upper slice more than 0.05 below its lower-slice accuracy",
        checks: |ev| {
            vec![
                ev.exceeds(
                    "occupied overall inaccuracy",
                    (
                        "no separation",
                        &saffir("occupied", "overall", "lidar_no_separation", "inaccuracy"),
                    ),
                    ("separated", &saffir("occupied", "overall", "lidar", "inaccuracy")),
                    SIMILAR,
                ),
                ev.exceeds(
                    "separated LIDAR occupied accuracy",
                    ("lower", &saffir("occupied", "lower", "lidar", "accuracy")),
                    ("upper", &saffir("occupied", "upper", "lidar", "accuracy")),
                    SIMILAR,
                ),
            ]
        },
    },
    Claim {
        id: "ch4.saffir_fused_better_upper_similar_lower",
        section: "4.4.2, 4.5, figure 79",
        seed_statement: "The fusion showed improved results over the LIDAR in the upper slice and similar results to the LIDAR in the lower slice, for both states",
        by_construction: None,
        rule: "fused accuracy above the LIDAR's in the upper slice and within 0.05 of it in the lower slice, for both \
               states, and fused upper inaccuracy at most 0.05 above the LIDAR's for both states",
        checks: |ev| {
            let mut c = Vec::new();
            for state in ["occupied", "free"] {
                c.push(ev.exceeds(
                    &format!("{state} upper accuracy"),
                    ("fused", &saffir(state, "upper", "fused", "accuracy")),
                    ("LIDAR", &saffir(state, "upper", "lidar", "accuracy")),
                    0.0,
                ));
                c.push(ev.similar(
                    &format!("{state} lower accuracy"),
                    ("fused", &saffir(state, "lower", "fused", "accuracy")),
                    ("LIDAR", &saffir(state, "lower", "lidar", "accuracy")),
                    SIMILAR,
                ));
                c.push(ev.not_above(
                    &format!("{state} upper inaccuracy"),
                    ("fused", &saffir(state, "upper", "fused", "inaccuracy")),
                    ("LIDAR", &saffir(state, "upper", "lidar", "inaccuracy")),
                    SIMILAR,
                ));
            }
            c
        },
    },
];
