//! The appendix A experiment end to end: its results contract, and the physical consistency of
//! the simulated instruments with each other.

use eval::Summary;
use eval::experiments::{self, RunOptions, Scale};

fn run(tag: &str) -> Summary {
    let dir = std::env::temp_dir().join(format!("smokebench-appa-{}-{tag}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let experiment = experiments::find("appA-smoke").unwrap();
    let out = experiments::run_into(
        experiment,
        &dir,
        &RunOptions {
            seed: 3,
            scale: Scale::Quick,
            shard: None,
            ..Default::default()
        },
    )
    .unwrap();
    let summary = Summary::read(&out.join("summary.csv")).unwrap();
    for f in [
        "figure88_intensity_ratio.png",
        "figure88_intensity_ratio.csv",
        "table11.csv",
        "table15_propane.csv",
        "table16_wood.csv",
        "optics_spectra.csv",
        "optics_spectra.png",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    std::fs::remove_dir_all(&dir).ok();
    summary
}

fn value(s: &Summary, metric: &str) -> f64 {
    s.ours(metric).unwrap_or_else(|| panic!("no value for {metric}"))
}

/// Property: the summary names every metric the issue requires, each once.
#[test]
fn appa_keeps_the_results_contract() {
    let s = run("contract");
    for m in [
        "propane.gravimetric.intensity_ratio",
        "wood.gravimetric.intensity_ratio",
        "propane.drx.intensity_ratio",
        "wood.drx.intensity_ratio",
        "latex.gravimetric.intensity_ratio",
        "latex.drx100.intensity_ratio",
        "propane.sigma6_5.gravimetric.intensity_ratio",
        "propane.sigma6_5.drx.intensity_ratio",
        "latex.min_visibility_m",
        "latex.extinction_ratio.visible_over_lwir",
        "propane.laser.two_sigma",
    ] {
        assert_eq!(s.rows.iter().filter(|r| r.metric == m).count(), 1, "{m}");
        let v = value(&s, m);
        assert!(v.is_finite() && v >= 0.0, "{m} = {v}");
    }
}

/// Property: the summary's instruments are related as the seed's equations relate them, so a
/// metric computed with the wrong sigma_s, path length, visibility constant or set of readings
/// fails: each gravimetric intensity ratio is eq. 28, `exp(-sigma_s M L_p)`, on the gravimetric
/// concentration (sigma_s 9 m^2/g, 6.5 for the `sigma6_5` row, L_p = 1.5 m); the exact minimum
/// visibility is `C L_p / tau_max` (eq. 1-2 and 31, C = 3) of the largest optical thickness;
/// the laser's intensity ratio and two_sigma are the mean and twice the sample deviation of its
/// five table readings; the filtered photodiode's minimum visibility is no lower than the
/// exact one (averaging cannot show the smoke's deepest dip deeper); the turbulent layer passes
/// more light than its laminar counterfactual (intermittency at the interface and the convexity
/// of exp); the configured noise is recovered from the clear baseline (a calibration, within
/// 35%); the latex smoke is optically thick and the propane and wood smokes thin. (Summary
/// values carry six significant digits: relations hold to 1e-5.)
#[test]
fn appa_instruments_agree_with_one_smoke() {
    let s = run("physics");
    let close = |a: f64, b: f64, what: &str| {
        assert!((a / b - 1.0).abs() < 1e-5, "{what}: {a} vs {b}");
    };
    let l_p = 1.5;
    for smoke in ["propane", "wood", "latex"] {
        let m = value(&s, &format!("{smoke}.gravimetric.mass_concentration_mg_m3")) / 1000.0;
        close(
            value(&s, &format!("{smoke}.gravimetric.intensity_ratio")),
            (-9.0 * m * l_p).exp(),
            &format!("{smoke}: eq. 28 on the gravimetric concentration"),
        );
        close(
            value(&s, &format!("{smoke}.min_visibility_true_m")),
            3.0 * l_p / value(&s, &format!("{smoke}.max_optical_thickness")),
            &format!("{smoke}: exact visibility from the optical thickness"),
        );
        assert!(
            value(&s, &format!("{smoke}.min_visibility_m"))
                >= value(&s, &format!("{smoke}.min_visibility_true_m")),
            "{smoke}: the filtered reading shows a deeper dip than the smoke"
        );
    }
    let m = value(&s, "propane.gravimetric.mass_concentration_mg_m3") / 1000.0;
    close(
        value(&s, "propane.sigma6_5.gravimetric.intensity_ratio"),
        (-6.5 * m * l_p).exp(),
        "propane: eq. 28 with sigma_s 6.5",
    );
    for smoke in ["propane", "wood"] {
        let table: Vec<f64> = [150, 300, 450, 600, 750]
            .iter()
            .map(|t| value(&s, &format!("{smoke}.laser.t{t}.intensity_ratio")))
            .collect();
        let mean = table.iter().sum::<f64>() / 5.0;
        let sd = (table.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / 4.0).sqrt();
        assert!((value(&s, &format!("{smoke}.laser.intensity_ratio")) - mean).abs() < 2e-6);
        assert!((value(&s, &format!("{smoke}.laser.two_sigma")) - 2.0 * sd).abs() < 2e-6);
        let turbulent = value(&s, &format!("{smoke}.laser.intensity_ratio"));
        let laminar = value(&s, &format!("{smoke}.laser.intensity_ratio_laminar"));
        assert!(turbulent > laminar, "{smoke}: {turbulent} vs laminar {laminar}");
    }
    for (smoke, std) in [("latex", 0.0041), ("propane", 0.0014), ("wood", 0.0020)] {
        let b = value(&s, &format!("{smoke}.laser.baseline_std"));
        assert!((b / std - 1.0).abs() < 0.35, "{smoke} baseline std {b}");
    }
    assert!(value(&s, "latex.max_optical_thickness") > 3.0);
    assert!(value(&s, "propane.max_optical_thickness") < 1.0);
    assert!(value(&s, "wood.max_optical_thickness") < 1.0);
    assert!(value(&s, "latex.min_visibility_true_m") < 1.0);
}
