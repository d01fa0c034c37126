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
    }
}

/// Property: with one consistent smoke, the laser agrees with the concentration history when
/// the smoke's true mass-specific extinction is used (eq. 28): without the layer's turbulent
/// structure, propane's exact I/I0 equals exp(-6.5 M L) for its input history (the seed's DRX
/// readings of table 15), wood's exp(-9 M L) for table 16's; with the structure the laser sees
/// more light than the mean concentration implies (intermittency at the interface and the
/// convexity of exp); the configured noise is recovered from the clear baseline; the latex smoke
/// is optically thick and the propane and wood smokes thin.
#[test]
fn appa_instruments_agree_with_one_smoke() {
    let s = run("physics");
    let expected = |sigma: f64, drx_mg: &[f64]| {
        drx_mg
            .iter()
            .map(|m| sim::smoke::visibility::mass_intensity_ratio(sigma, m / 1000.0, 1.5))
            .sum::<f64>()
            / drx_mg.len() as f64
    };
    let propane = value(&s, "propane.laser.intensity_ratio_laminar");
    let p_expected = expected(6.5, &[50.0, 54.0, 54.0, 54.0, 54.0]);
    assert!((propane - p_expected).abs() < 0.01, "{propane} vs {p_expected}");
    let wood = value(&s, "wood.laser.intensity_ratio_laminar");
    let w_expected = expected(9.0, &[6.0, 9.0, 28.0, 30.0, 40.0]);
    assert!((wood - w_expected).abs() < 0.01, "{wood} vs {w_expected}");
    for smoke in ["propane", "wood"] {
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
