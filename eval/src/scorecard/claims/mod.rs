//! The seed's claims, each with the checks that test it against our metrics.

mod appa;
mod ch2;
mod ch3;
mod ch4;

use super::evidence::{Check, Evidence};

/// Margin within which two accuracy or inaccuracy fractions are "similar": the seed's own
/// "within 5%" of chapter 4 (section 4.4.1.2.2), read as 0.05 of the fraction.
pub const SIMILAR: f64 = 0.05;

/// Factor within which a visibility threshold agrees with the seed's: the seed calls its
/// large-scale LIDAR onset at 5 m "similar" to the small-scale 4 m (section 2.3.2), a factor 1.25.
pub const VISIBILITY_FACTOR: f64 = 1.25;

/// A claim of the seed and how it is tested.
pub struct Claim {
    /// Stable id, e.g. `ch2.thermal_no_effect`.
    pub id: &'static str,
    /// The seed's section, table or figure.
    pub section: &'static str,
    /// What the seed says, in its words where short enough.
    pub seed_statement: &'static str,
    /// When the claim's outcome follows from an input taken from the seed: which input.
    pub by_construction: Option<&'static str>,
    /// How the checks read the claim (the tolerance and its source).
    pub rule: &'static str,
    /// The checks, evaluated on a results folder's metrics.
    pub checks: fn(&Evidence) -> Vec<Check>,
}

/// Every claim, chapter by chapter.
pub fn all() -> Vec<&'static Claim> {
    ch2::CLAIMS
        .iter()
        .chain(ch3::CLAIMS)
        .chain(ch4::CLAIMS)
        .chain(appa::CLAIMS)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Property: claim ids are unique and every claim has a section, a statement and a rule.
    #[test]
    fn claims_are_well_formed() {
        let claims = all();
        let mut ids: Vec<&str> = claims.iter().map(|c| c.id).collect();
        ids.sort();
        let n = ids.len();
        ids.dedup();
        assert_eq!(ids.len(), n, "a claim id is used twice");
        for c in claims {
            assert!(
                !c.section.is_empty() && !c.seed_statement.is_empty() && !c.rule.is_empty(),
                "{}",
                c.id
            );
        }
    }

    /// Property: every claim the issue of the scorecard names exists.
    #[test]
    fn named_claims_exist() {
        let ids: Vec<&str> = all().iter().map(|c| c.id).collect();
        for id in [
            "ch2.thermal_no_effect",
            "ch2.radar_no_effect",
            "ch2.lidar_attenuation_4m_failure_1m",
            "ch2.lidar_no_effect_light",
            "ch2.visual_attenuation_8m_failure_1m",
            "ch2.kinect_depth_poor_and_flooded",
            "ch2.night_vision_failure_4m_and_flooded",
            "ch2.sonar_temperature_error_corrected",
            "ch2.ir_stereo_clear_and_dense_within_2pct",
            "ch2.visual_stereo_clear_only",
            "ch2.lidar_large_scale_onset_5m",
            "ch3.alignment_both_better_than_none",
            "ch3.linear_better_when_diverse",
            "ch3.fire_feature_not_fixed",
            "ch3.wienfc_top_choice_object",
            "ch3.wienfc_top_choice_boundary",
            "ch3.wienfc_triples_unfiltered_boundary",
            "ch3.wienfc_keeps_feature",
            "ch4.separation_under_0_4pct",
            "ch4.clear_lidar_best_occupied_fused_within_5pct",
            "ch4.dense_fused_better_occupied",
            "ch4.lidar_no_occupied_in_some_dense_frames",
            "ch4.thinning_fused_better_overall_and_upper",
            "ch4.free_fused_better_in_smoke",
            "ch4.upper_free_over_0_4_when_lidar_0",
            "ch4.fused_inaccuracy_similar",
            "ch4.saffir_separation_needed",
            "ch4.saffir_fused_better_upper_similar_lower",
            "appA.latex_optically_thick",
            "appA.laser_matches_gravimetric_sigma9",
        ] {
            assert!(ids.contains(&id), "claim {id} is missing");
        }
    }
}
