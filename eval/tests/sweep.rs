//! `smokebench sweep` and `merge --missing` from the command line, without a cluster: the
//! array's tasks are run by hand (`SLURM_ARRAY_TASK_ID=K bash array.sh`, as the scripts
//! allow), `sbatch` is a stub on the PATH that records what it was asked. The real Slurm
//! path is tested by scripts/test-slurm.

mod common;

use common::{files_under, smokebench, stderr, text};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn temp_dir(name: &str) -> PathBuf {
    common::temp_dir("sweep", name)
}

/// Runs task `k` of the sweep in `dir` as Slurm would, with one CPU.
fn run_task(dir: &Path, k: usize) -> Output {
    Command::new("bash")
        .arg(dir.join("array.sh"))
        .env("SLURM_ARRAY_TASK_ID", k.to_string())
        .env("SLURM_CPUS_PER_TASK", "1")
        .output()
        .expect("bash runs")
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// The CSV rows of `path` without its wall-clock columns (`*time_ms`) and rows.
fn rows_without_timings(path: &Path) -> Vec<Vec<String>> {
    let mut r = csv::Reader::from_path(path).unwrap();
    let header: Vec<String> = r.headers().unwrap().iter().map(str::to_string).collect();
    let keep: Vec<usize> = (0..header.len())
        .filter(|&i| !header[i].ends_with("time_ms"))
        .collect();
    r.records()
        .map(|rec| rec.unwrap())
        .filter(|rec| !(header[0] == "metric" && rec[0].ends_with(".time_ms")))
        .map(|rec| keep.iter().map(|&i| rec[i].to_string()).collect())
        .collect()
}

/// Property: a sweep's tasks run by hand and merged from the sweep folder give the result
/// of an unsharded run (apart from wall-clock timings); `merge --missing` says complete
/// (exit 0); running the sweep command again on the same folder rewrites the scripts, while
/// another sweep into a folder with results is refused.
#[test]
fn a_sweep_run_task_by_task_merges_into_the_unsharded_result() {
    let dir = temp_dir("tasks");
    let sweep = dir.join("sw");
    let args = [
        "sweep",
        "ch3-filters-boundary",
        "--quick",
        "--tasks",
        "3",
        "--out",
        s(&sweep),
    ];
    let o = smokebench(&args);
    assert!(o.status.success(), "{}", text(&o));
    for f in ["sweep.toml", "array.sh", "merge.sh", "submit.sh"] {
        assert!(sweep.join(f).is_file(), "{f} not written");
    }
    for k in 1..=3 {
        let o = run_task(&sweep, k);
        assert!(o.status.success(), "task {k}: {}", text(&o));
    }
    let o = smokebench(&["merge", "--missing", s(&sweep)]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert!(text(&o).contains("all 3 shards"), "{}", text(&o));
    let o = smokebench(&["merge", s(&sweep)]);
    assert!(o.status.success(), "{}", text(&o));
    let plain = dir.join("plain");
    let o = smokebench(&["run", "ch3-filters-boundary", "--quick", "--out", s(&plain)]);
    assert!(o.status.success(), "{}", text(&o));
    for f in [
        "jobs.csv",
        "summary.csv",
        "tables19_20_top_settings.csv",
        "figures38_40_top_filters.csv",
    ] {
        assert_eq!(
            rows_without_timings(&plain.join("ch3-filters-boundary").join(f)),
            rows_without_timings(&sweep.join("ch3-filters-boundary").join(f)),
            "{f}"
        );
    }
    // The same sweep again: allowed (the scripts are rewritten).
    let o = smokebench(&args);
    assert!(o.status.success(), "{}", text(&o));
    // Another sweep into the folder with results: refused.
    let o = smokebench(&[
        "sweep",
        "ch3-filters-boundary",
        "--quick",
        "--tasks",
        "2",
        "--out",
        s(&sweep),
    ]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("holds a sweep"), "{}", stderr(&o));
    std::fs::remove_dir_all(&dir).ok();
}

/// Property: a task killed while it runs (as a scheduler's time limit does) leaves nothing
/// that merge takes for complete: `merge --missing` names that shard alone as incomplete
/// and exits 3, `merge` refuses and writes no result; after the task is run again the
/// sweep merges.
#[test]
fn a_killed_task_is_named_and_the_partial_set_refused() {
    let dir = temp_dir("killed");
    let sweep = dir.join("sw");
    let o = smokebench(&[
        "sweep",
        "ch3-filters-boundary",
        "--quick",
        "--tasks",
        "2",
        "--out",
        s(&sweep),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(run_task(&sweep, 1).status.success());
    let mut child = Command::new("bash")
        .arg(sweep.join("array.sh"))
        .env("SLURM_ARRAY_TASK_ID", "2")
        .env("SLURM_CPUS_PER_TASK", "1")
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    // Killed once its staging folder exists (it is working).
    let shard = sweep.join("shards/2");
    let started = std::time::Instant::now();
    while !std::fs::read_dir(&shard)
        .map(|d| {
            d.flatten()
                .any(|e| e.file_name().to_string_lossy().contains(".partial-"))
        })
        .unwrap_or(false)
    {
        assert!(started.elapsed().as_secs() < 60, "task 2 never started writing");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let o = smokebench(&["merge", "--missing", s(&sweep)]);
    assert_eq!(o.status.code(), Some(3), "{}", text(&o));
    let out = String::from_utf8_lossy(&o.stdout).to_string();
    assert!(out.contains("shard 2/2 (task 2): incomplete"), "{out}");
    assert!(!out.contains("shard 1/2"), "{out}");
    assert!(out.contains("sbatch --array=2 "), "{out}");
    let o = smokebench(&["merge", s(&sweep)]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("missing or incomplete: 2"), "{}", stderr(&o));
    assert!(!sweep.join("ch3-filters-boundary").exists());
    // The shard folders as a list: the killed one is simply absent.
    let o = smokebench(&[
        "merge",
        "--missing",
        s(&sweep.join("shards/1/ch3-filters-boundary")),
    ]);
    assert_eq!(o.status.code(), Some(3), "{}", text(&o));
    assert!(text(&o).contains("shard 2/2 (task 2): absent"), "{}", text(&o));
    // Run again, the task cleans what the killed one left and the sweep merges.
    assert!(run_task(&sweep, 2).status.success());
    let leftovers: Vec<PathBuf> = files_under(&shard)
        .into_iter()
        .filter(|p| p.to_string_lossy().contains(".partial-"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
    let o = smokebench(&["merge", s(&sweep)]);
    assert!(o.status.success(), "{}", text(&o));
    std::fs::remove_dir_all(&dir).ok();
}

/// A stub `sbatch` in `dir/bin` that appends its arguments to `dir/sbatch.log` and prints
/// job ids 100, 101, ... (in `--parsable` form, with a cluster name).
fn stub_sbatch(dir: &Path) -> PathBuf {
    let bin = dir.join("bin");
    std::fs::create_dir_all(&bin).unwrap();
    let log = dir.join("sbatch.log");
    let script = format!(
        "#!/bin/bash\necho \"$*\" >> '{log}'\nn=$(wc -l < '{log}')\necho \"$((99 + n));testcluster\"\n",
        log = log.display()
    );
    let path = bin.join("sbatch");
    std::fs::write(&path, script).unwrap();
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o755)).unwrap();
    bin
}

fn with_path(bin: &Path, args: &[&str]) -> Output {
    let path = format!("{}:{}", bin.display(), std::env::var("PATH").unwrap_or_default());
    Command::new(env!("CARGO_BIN_EXE_smokebench"))
        .env("PATH", path)
        .args(args)
        .output()
        .unwrap()
}

/// Property: `sweep --slurm` submits the array, then the merge job with
/// `--dependency=afterok` on the array's id, and prints both ids; `--resubmit` submits only
/// the missing tasks (`--array=K,...%M` under `--max-running M`) and a merge job after them;
/// the scheduler options reach the scripts' `#SBATCH` lines.
#[test]
fn slurm_submission_chains_the_merge_after_the_array() {
    let dir = temp_dir("sbatch");
    let bin = stub_sbatch(&dir);
    let sweep = dir.join("sw");
    let o = with_path(
        &bin,
        &[
            "sweep",
            "hallway-density",
            "--quick",
            "--tasks",
            "3",
            "--slurm",
            "--partition",
            "debug",
            "--time",
            "0-00:30:00",
            "--cpus-per-task",
            "2",
            "--max-running",
            "2",
            "--out",
            s(&sweep),
        ],
    );
    assert!(o.status.success(), "{}", text(&o));
    let out = String::from_utf8_lossy(&o.stdout).to_string();
    assert_eq!(out, "array_job=100\nmerge_job=101\n");
    let log = std::fs::read_to_string(dir.join("sbatch.log")).unwrap();
    let lines: Vec<&str> = log.lines().collect();
    assert_eq!(
        lines[0],
        format!("--parsable {}", sweep.join("array.sh").display())
    );
    assert_eq!(
        lines[1],
        format!(
            "--parsable --dependency=afterok:100 {}",
            sweep.join("merge.sh").display()
        )
    );
    let array = std::fs::read_to_string(sweep.join("array.sh")).unwrap();
    for line in [
        "#SBATCH --array=1-3%2",
        "#SBATCH --partition=debug",
        "#SBATCH --time=0-00:30:00",
        "#SBATCH --cpus-per-task=2",
    ] {
        assert!(array.contains(line), "{line} not in array.sh:\n{array}");
    }
    assert!(
        array.contains("suite hallway-density --quick --seed 1 --shard \"$K/3\""),
        "{array}"
    );
    // Nothing ran: every task is missing, so all three are resubmitted.
    let o = with_path(
        &bin,
        &["sweep", s(&sweep), "--resubmit", "--slurm", "--time", "01:00:00"],
    );
    assert!(o.status.success(), "{}", text(&o));
    let log = std::fs::read_to_string(dir.join("sbatch.log")).unwrap();
    let lines: Vec<&str> = log.lines().collect();
    assert_eq!(
        lines[2],
        format!("--parsable --array=1,2,3%2 {}", sweep.join("array.sh").display())
    );
    assert_eq!(
        lines[3],
        format!(
            "--parsable --dependency=afterok:102 {}",
            sweep.join("merge.sh").display()
        )
    );
    let array = std::fs::read_to_string(sweep.join("array.sh")).unwrap();
    assert!(array.contains("#SBATCH --time=01:00:00") && array.contains("#SBATCH --partition=debug"));
    assert!(
        std::fs::read_to_string(sweep.join("jobs.log"))
            .unwrap()
            .contains("array_job=102 merge_job=103 tasks=1,2,3")
    );
    // No sbatch at all: one clear error.
    let o = Command::new(env!("CARGO_BIN_EXE_smokebench"))
        .env("PATH", "/nonexistent")
        .args([
            "sweep",
            "ch3-filters-boundary",
            "--quick",
            "--tasks",
            "2",
            "--slurm",
            "--out",
            s(&dir.join("x")),
        ])
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(stderr(&o).contains("cannot run sbatch"), "{}", stderr(&o));
    std::fs::remove_dir_all(&dir).ok();
}

/// Property: seed replicates run every seed once over the tasks, and their merge gives each
/// metric's mean, sd and range over the seeds, the mean equal to the seeds' own values
/// averaged.
#[test]
fn seed_replicates_merge_into_mean_and_spread() {
    let dir = temp_dir("seeds");
    let sweep = dir.join("sw");
    let o = smokebench(&[
        "sweep",
        "ch3-alignment",
        "--quick",
        "--seeds",
        "3",
        "--seed",
        "5",
        "--tasks",
        "2",
        "--out",
        s(&sweep),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    for k in 1..=2 {
        let o = run_task(&sweep, k);
        assert!(o.status.success(), "task {k}: {}", text(&o));
    }
    let o = smokebench(&["merge", s(&sweep)]);
    assert!(o.status.success(), "{}", text(&o));
    let merged = eval::Summary::read(&sweep.join("ch3-alignment-seeds/summary.csv")).unwrap();
    let seeds: Vec<eval::Summary> = [5, 6, 7]
        .iter()
        .map(|seed| {
            eval::Summary::read(&sweep.join(format!("seeds/{seed}/ch3-alignment/summary.csv"))).unwrap()
        })
        .collect();
    let mut checked = 0;
    for row in &merged.rows {
        let values: Vec<f64> = seeds.iter().filter_map(|s| s.ours(&row.metric)).collect();
        if values.len() == 3 {
            let mean = values.iter().sum::<f64>() / 3.0;
            let ours = row.ours.unwrap();
            assert!(
                (ours - mean).abs() <= 1e-5 * mean.abs().max(1.0),
                "{}: {ours} vs {mean}",
                row.metric
            );
            assert!(row.note.starts_with("mean of 3 seeds (5..=7)"), "{}", row.note);
            checked += 1;
        }
    }
    assert!(checked > 3, "only {checked} metrics checked");
    let table = std::fs::read_to_string(sweep.join("ch3-alignment-seeds/replicates.csv")).unwrap();
    assert!(table.starts_with("metric,seeds,mean,sd,min,max,ci95_low,ci95_high,unit\n"));
    std::fs::remove_dir_all(&dir).ok();
}

/// Property: bad sweeps are refused in one line naming the problem, writing no scripts.
#[test]
fn bad_sweeps_are_refused_in_one_line() {
    let dir = temp_dir("bad");
    let out = dir.join("sw");
    for (args, needle) in [
        (vec!["sweep", "ch4-hallway", "--tasks", "2"], "no jobs to shard"),
        (vec!["sweep", "nope", "--tasks", "2"], "neither an experiment"),
        (
            vec!["sweep", "ch3-filters-boundary", "--quick", "--tasks", "99"],
            "at most 14 tasks",
        ),
        (
            vec![
                "sweep",
                "ch3-filters-boundary",
                "--quick",
                "--tasks",
                "2",
                "--time",
                "9:99:00",
            ],
            "--time",
        ),
        (
            vec![
                "sweep",
                "ch3-filters-boundary",
                "--quick",
                "--tasks",
                "2",
                "--partition",
                "a;b",
            ],
            "--partition",
        ),
        (
            vec!["sweep", "hallway-density", "--full", "--tasks", "2"],
            "no --full",
        ),
        (
            vec!["sweep", "ch3-alignment", "--seeds", "0", "--tasks", "1"],
            "--seeds 0",
        ),
    ] {
        let mut a = args.clone();
        a.extend(["--out", s(&out)]);
        let o = smokebench(&a);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {}", text(&o));
        let err = stderr(&o);
        assert_eq!(err.trim().lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(!out.join("array.sh").exists(), "{args:?} wrote scripts");
    }
    let o = smokebench(&["merge", "--missing", s(&dir.join("nothing-here"))]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(
        stderr(&o).contains("number of shards is unknown"),
        "{}",
        stderr(&o)
    );
    std::fs::remove_dir_all(&dir).ok();
}
