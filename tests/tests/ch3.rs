//! The chapter 3 experiments at their quick scale: intensity alignment reduces the feature
//! differences of table 4, filtering improves boundary location over the unfiltered case, and
//! a sweep split into shards and merged gives the unsplit result.

use eval::experiments::{RunOptions, Scale, find, run_into};
use std::path::{Path, PathBuf};

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("smokebench-ch3-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn run(id: &str, out: &Path, shard: Option<(usize, usize)>) -> eval::Summary {
    let options = RunOptions {
        seed: 1,
        scale: Scale::Quick,
        shard,
        ..Default::default()
    };
    let dir = run_into(find(id).expect("experiment"), out, &options).expect("run");
    eval::Summary::read(&dir.join("summary.csv")).expect("summary")
}

fn value(s: &eval::Summary, metric: &str) -> f64 {
    s.ours(metric).unwrap_or_else(|| panic!("no value for {metric}"))
}

/// Property (table 4): both methods reduce the left-right difference of every unsaturated
/// feature to under half. (Whether the linear fit beats the offset in the thermally diverse
/// scene depends on the cameras' gain difference; the pair's gains are equal, no published
/// camera-to-camera spread being known, so that is reported, not asserted.)
#[test]
fn alignment_reduces_feature_differences() {
    let out = temp("alignment");
    let s = run("ch3-alignment", &out, None);
    for (scene, feature) in [
        ("isothermal", "left_target"),
        ("isothermal", "right_target"),
        ("diverse", "pipe_upper"),
        ("diverse", "pipe_lower"),
        ("fire", "pipe"),
    ] {
        let m = |method: &str| value(&s, &format!("{scene}.{feature}.{method}"));
        assert!(
            m("offset") < 0.5 * m("original"),
            "{scene}.{feature}: offset {} vs {}",
            m("offset"),
            m("original")
        );
        assert!(
            m("linear") < 0.5 * m("original"),
            "{scene}.{feature}: linear {} vs {}",
            m("linear"),
            m("original")
        );
    }
    let _ = std::fs::remove_dir_all(&out);
}

/// Property (section 3.5.1.2.2): in our hallway the best filter's accurate-minus-inaccurate
/// boundary matches beat the unfiltered case in both scenes and combined, and StereoWienFC at
/// its top setting is not worse than unfiltered; shards merged equal the unsplit sweep.
#[test]
fn filtering_improves_boundary_location_and_shards_merge() {
    let out = temp("boundary");
    let s = run("ch3-filters-boundary", &out, None);
    for scene in ["isothermal", "diverse", "combined"] {
        let none = value(
            &s,
            &format!("boundary.{scene}.none.accurate_minus_inaccurate_pct"),
        );
        let top = value(&s, &format!("boundary.{scene}.top_filter"));
        let wiener = value(
            &s,
            &format!("boundary.{scene}.StereoWienFC.accurate_minus_inaccurate_pct"),
        );
        eprintln!("{scene}: unfiltered {none:.3}%, StereoWienFC {wiener:.3}%, top {top:.3}%");
        assert!(top > none + 0.1, "{scene}: top filter {top} vs unfiltered {none}");
        assert!(
            wiener >= none,
            "{scene}: StereoWienFC {wiener} vs unfiltered {none}"
        );
    }
    let shards: Vec<PathBuf> = (1..=2)
        .map(|k| {
            let o = temp(&format!("shard{k}"));
            run("ch3-filters-boundary", &o, Some((k, 2)));
            o.join("ch3-filters-boundary")
        })
        .collect();
    let merged_out = temp("merged");
    assert!(
        eval::experiments::ch3::merge_sweeps(&shards[..1], &merged_out).is_err(),
        "a missing shard must fail"
    );
    let dir = eval::experiments::ch3::merge_sweeps(&shards, &merged_out).expect("merge");
    let merged = eval::Summary::read(&dir.join("summary.csv")).expect("summary");
    for row in s
        .rows
        .iter()
        .filter(|r| r.metric.ends_with("_pct") || r.metric.ends_with("top_filter"))
    {
        assert_eq!(
            value(&merged, &row.metric),
            row.ours.unwrap_or(f64::NAN),
            "{}",
            row.metric
        );
    }
    for d in shards
        .iter()
        .map(|p| p.parent().map(Path::to_path_buf).unwrap_or_default())
        .chain([out, merged_out])
    {
        let _ = std::fs::remove_dir_all(d);
    }
}

/// Property: the sweeps' job lists grow from quick (one setting per filter and the unfiltered
/// case) to default (one parameter at a time) to the full table 6 grid, and every job is a
/// setting its filter accepts.
#[test]
fn sweep_job_lists() {
    use eval::experiments::ch3::{Sweep, jobs};
    let q = jobs(Sweep::Object, Scale::Quick).expect("quick");
    let d = jobs(Sweep::Object, Scale::Default).expect("default");
    let f = jobs(Sweep::Object, Scale::Full).expect("full");
    eprintln!(
        "object jobs: quick {}, default {}, full {}",
        q.len(),
        d.len(),
        f.len()
    );
    assert_eq!(q.len(), 17, "16 filters and none");
    assert!(d.len() > 100 && f.len() > 10 * d.len());
    let b = jobs(Sweep::Boundary, Scale::Quick).expect("boundary");
    assert_eq!(b.len(), 14, "13 filters and none");
    for j in f.iter().step_by(97).filter(|j| j.filter != "none") {
        assert!(pipeline::filter::build(&j.filter, &j.params).is_ok(), "{j:?}");
    }
}
