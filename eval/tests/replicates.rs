//! Seed replicates on one machine (`run <id> --seeds N`) and the scorecard reading them.

mod common;

use common::{smokebench, text};
use std::path::Path;

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Property: `run --seeds 3` writes the first seed's result and the joined replicates, whose
/// means are the seeds' values averaged (the seeds are exactly the runs of `run --seed S`), and
/// leaves no work folder; the report puts the replicates in their own section, and the
/// scorecard reads the claims on that experiment from them.
#[test]
fn run_with_seeds_joins_and_the_scorecard_reads_the_replicates() {
    let dir = common::temp_dir("replicates", "run");
    let out = dir.join("r");
    let o = smokebench(&[
        "run",
        "ch3-alignment",
        "--quick",
        "--seed",
        "5",
        "--seeds",
        "3",
        "--out",
        s(&out),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .collect();
    let mut sorted = names.clone();
    sorted.sort();
    assert_eq!(sorted, ["ch3-alignment", "ch3-alignment-seeds"], "{names:?}");

    // Seed 7 run on its own gives the values the join holds for seed 7.
    let alone = dir.join("alone");
    let o = smokebench(&[
        "run",
        "ch3-alignment",
        "--quick",
        "--seed",
        "7",
        "--out",
        s(&alone),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let seed7 = eval::Summary::read(&alone.join("ch3-alignment/summary.csv")).unwrap();
    let per_seed = eval::replicates::read_per_seed(&out.join("ch3-alignment-seeds"))
        .unwrap()
        .expect("a replicates folder");
    assert_eq!(per_seed.of, "ch3-alignment");
    assert_eq!(per_seed.seeds, [5, 6, 7]);
    let merged = eval::Summary::read(&out.join("ch3-alignment-seeds/summary.csv")).unwrap();
    let mut checked = 0;
    for row in seed7.rows.iter().filter(|r| !r.note.contains("wall clock")) {
        let values = per_seed.values(&row.metric).expect("every metric joined");
        assert_eq!(values[2], row.ours, "{}", row.metric);
        let present: Vec<f64> = values.iter().flatten().copied().collect();
        if present.len() == 3 {
            let mean = present.iter().sum::<f64>() / 3.0;
            let ours = merged.ours(&row.metric).unwrap();
            assert!(
                (ours - mean).abs() <= 1e-5 * mean.abs().max(1.0),
                "{}",
                row.metric
            );
            checked += 1;
        }
    }
    assert!(checked > 3, "only {checked} metrics compared");

    let o = smokebench(&["report", "--out", s(&out)]);
    assert!(o.status.success(), "{}", text(&o));
    let report = std::fs::read_to_string(out.join("REPORT.md")).unwrap();
    assert!(report.contains("## Seed replicates"), "no replicates section");
    assert!(
        !report.contains("\n## ch3-alignment-seeds"),
        "replicates listed as an experiment"
    );
    assert!(
        report.contains("\n### ch3-alignment-seeds"),
        "replicates not in their section"
    );
    let card = std::fs::read_to_string(out.join("scorecard.csv")).unwrap();
    let mut r = csv::Reader::from_reader(card.as_bytes());
    let rows: Vec<csv::StringRecord> = r.records().map(|x| x.unwrap()).collect();
    let alignment: Vec<&csv::StringRecord> = rows
        .iter()
        .filter(|r| r[0].starts_with("ch3.alignment"))
        .collect();
    assert!(!alignment.is_empty());
    for row in alignment {
        assert!(
            row[3].contains("ch3-alignment-seeds/"),
            "{}: metrics {}",
            &row[0],
            &row[3]
        );
        assert!(row[4].contains("over 3 seeds"), "{}: ours {}", &row[0], &row[4]);
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// Property: bad replicate requests are refused in one line, leaving nothing behind.
#[test]
fn bad_seed_counts_are_refused() {
    let dir = common::temp_dir("replicates", "bad");
    let out = dir.join("r");
    for (args, needle) in [
        (
            vec!["run", "ch3-alignment", "--quick", "--seeds", "1"],
            "2 to 100 seeds",
        ),
        (
            vec!["run", "ch3-alignment", "--quick", "--seeds", "101"],
            "2 to 100 seeds",
        ),
        (
            vec![
                "run",
                "ch3-filters-boundary",
                "--quick",
                "--seeds",
                "2",
                "--shard",
                "1/2",
            ],
            "cannot be used with",
        ),
        (vec!["reproduce", "--quick", "--seeds", "0"], "--seeds 0"),
    ] {
        let mut full = args.clone();
        full.extend(["--out", s(&out)]);
        let o = smokebench(&full);
        assert!(!o.status.success(), "{args:?} succeeded");
        let t = text(&o);
        assert!(t.contains(needle), "{args:?}: {t}");
        assert!(!t.contains("panicked"), "{args:?}: {t}");
        assert!(
            !out.exists() || std::fs::read_dir(&out).unwrap().next().is_none(),
            "{args:?} wrote files"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}
