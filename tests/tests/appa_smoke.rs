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
    ] {
        assert_eq!(s.rows.iter().filter(|r| r.metric == m).count(), 1, "{m}");
    }
}

/// Property: with one consistent smoke, the laser agrees with the concentration instruments
/// when the smoke's true mass-specific extinction is used (eq. 28): propane's laser I/I0
/// equals the DRX-expected ratio at 6.5 m^2/g, wood's the one at 9 m^2/g, within the
/// photodiode noise; the configured noise is recovered from the clear baseline; the latex
/// smoke is optically thick and the propane and wood smokes thin.
#[test]
fn appa_instruments_agree_with_one_smoke() {
    let s = run("physics");
    let propane = value(&s, "propane.laser.intensity_ratio");
    assert!(
        (propane - value(&s, "propane.sigma6_5.drx.intensity_ratio")).abs() < 0.01,
        "{propane}"
    );
    let wood = value(&s, "wood.laser.intensity_ratio");
    assert!(
        (wood - value(&s, "wood.drx.intensity_ratio")).abs() < 0.01,
        "{wood}"
    );
    for (smoke, std) in [("latex", 0.0041), ("propane", 0.0014), ("wood", 0.0020)] {
        let b = value(&s, &format!("{smoke}.laser.baseline_std"));
        assert!((b / std - 1.0).abs() < 0.35, "{smoke} baseline std {b}");
    }
    assert!(value(&s, "latex.max_optical_thickness") > 3.0);
    assert!(value(&s, "propane.max_optical_thickness") < 1.0);
    assert!(value(&s, "wood.max_optical_thickness") < 1.0);
    assert!(value(&s, "latex.min_visibility_true_m") < 1.0);
}
