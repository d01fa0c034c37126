//! Appendix A: the smoke's optical thickness and the consistency of laser, gravimetric and DRX
//! data (section A.5).

use super::Claim;
use crate::scorecard::evidence::{Check, Evidence};
use crate::summary::format_decimals;

fn smoke(metric: &str) -> String {
    format!("appA-smoke/{metric}")
}

/// `|a - laser| <= laser two-sigma` for one fuel: the seed's "well within 95% confidence".
fn within_two_sigma(ev: &Evidence, fuel: &str, other: &str, label: &str) -> Check {
    let laser = ev.value(&smoke(&format!("{fuel}.laser.intensity_ratio")));
    let two_sigma = ev.value(&smoke(&format!("{fuel}.laser.two_sigma")));
    let value = ev.value(&smoke(&format!("{fuel}.{other}.intensity_ratio")));
    let f = |v: Option<f64>| format_decimals(v, 3);
    Check::new(
        format!("{fuel}: {label} I/I0 within the laser's 2 sigma of the laser's"),
        format!(
            "{fuel} laser {} +/- {}, {label} {}",
            f(laser),
            f(two_sigma),
            f(value)
        ),
        match (laser, two_sigma, value) {
            (Some(l), Some(s), Some(v)) => Some((v - l).abs() <= s),
            _ => None,
        },
    )
}

/// The smoke histories and the mass extinction both come from the seed's measurements.
const SMOKE_INPUTS: &str = "the smoke's concentration histories are built from the seed's DRX and gravimetric \
     readings and its extinction from the seed's sigma_s (9 m^2/g latex and wood, 6.5 propane), the same \
     constants eq. 28 and eq. 31 apply";

pub(super) const CLAIMS: &[Claim] = &[
    Claim {
        id: "appA.latex_optically_thick",
        section: "A.4, A.5.3, eq. 31",
        seed_statement: "The latex foam smoke is optically thick at 632.8 nm (optical thickness well over 1; visibility below 1 m)",
        by_construction: Some(SMOKE_INPUTS),
        rule: "the latex smoke's largest optical thickness over the laser path above 1 and its lowest laser visibility under 1 m",
        checks: |ev| {
            vec![
                ev.above(
                    "latex optical thickness",
                    &smoke("latex.max_optical_thickness"),
                    1.0,
                ),
                ev.below("latex laser visibility m", &smoke("latex.min_visibility_m"), 1.0),
            ]
        },
    },
    Claim {
        id: "appA.propane_wood_optically_thin",
        section: "A.5.3, eq. 31",
        seed_statement: "The propane and wood smokes were optically thin at 632.8 nm",
        by_construction: Some(SMOKE_INPUTS),
        rule: "each smoke's largest optical thickness over the laser path under 1",
        checks: |ev| {
            vec![
                ev.below(
                    "propane optical thickness",
                    &smoke("propane.max_optical_thickness"),
                    1.0,
                ),
                ev.below(
                    "wood optical thickness",
                    &smoke("wood.max_optical_thickness"),
                    1.0,
                ),
            ]
        },
    },
    Claim {
        id: "appA.laser_matches_gravimetric_sigma9",
        section: "A.5.2, tables 15-16",
        seed_statement: "With sigma_s = 9 m^2/g the averaged laser intensity ratio is within 0.01 of the gravimetric one for propane and wood, well within 2 standard deviations",
        by_construction: Some(SMOKE_INPUTS),
        rule: "for propane and wood, the gravimetric I/I0 (eq. 28, 9 m^2/g) within the laser's 2 standard deviations of the laser's mean",
        checks: |ev| {
            vec![
                within_two_sigma(ev, "propane", "gravimetric", "gravimetric"),
                within_two_sigma(ev, "wood", "gravimetric", "gravimetric"),
            ]
        },
    },
    Claim {
        id: "appA.propane_sigma6_5_consistent",
        section: "A.5.2",
        seed_statement: "Lowering sigma_s to 6.5 m^2/g for propane gives gravimetric and DRX intensity ratios both within range of the laser's",
        by_construction: Some(SMOKE_INPUTS),
        rule: "for propane with 6.5 m^2/g, the gravimetric and the DRX I/I0 within the laser's 2 standard deviations of its mean",
        checks: |ev| {
            vec![
                within_two_sigma(ev, "propane", "sigma6_5.gravimetric", "gravimetric (6.5)"),
                within_two_sigma(ev, "propane", "sigma6_5.drx", "DRX (6.5)"),
            ]
        },
    },
];
