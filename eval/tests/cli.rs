//! The command line end to end: listings, runs, renders, and every kind of bad input giving
//! one clear line, a non-zero exit and no result files.

mod common;

use common::{files_under, smokebench, stderr};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn temp_dir(name: &str) -> PathBuf {
    common::temp_dir("cli", name)
}

/// Asserts a failure: non-zero exit, exactly one line on stderr containing `expected`.
fn assert_one_line_error(o: &Output, expected: &str) {
    assert!(!o.status.success(), "expected failure, got success");
    let err = stderr(o);
    let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "expected one line, got:\n{err}");
    assert!(err.contains(expected), "expected '{expected}' in:\n{err}");
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn list_prints_id_tab_description() {
    let o = smokebench(&["list"]);
    assert!(o.status.success());
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.lines()
            .all(|l| l.split('\t').count() == 2 && !l.split('\t').nth(1).unwrap_or("").is_empty())
    );
    assert!(out.lines().any(|l| l.starts_with("appA-smoke\t")));
    let o = smokebench(&["list", "--scenarios"]);
    let out = String::from_utf8_lossy(&o.stdout);
    for name in [
        "hallway-large-scale",
        "small-scale-apparatus",
        "saffir-compartment",
    ] {
        assert!(out.lines().any(|l| l.starts_with(&format!("{name}\t"))), "{out}");
    }
}

#[test]
fn unknown_experiment_and_scenario_fail_cleanly() {
    let dir = temp_dir("unknown");
    let o = smokebench(&["run", "no-such-experiment", "--out", dir.to_str().unwrap()]);
    assert_one_line_error(&o, "unknown experiment 'no-such-experiment'");
    assert_eq!(o.status.code(), Some(1));
    let o = smokebench(&["render", "no-such-scenario", "--out", dir.to_str().unwrap()]);
    assert_one_line_error(&o, "unknown scenario");
    // A path says what is wrong with it (issue 22, item 6).
    let missing = dir.join("missing.toml");
    let o = smokebench(&[
        "render",
        missing.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_one_line_error(&o, "missing.toml: no such file");
    let o = smokebench(&["render", dir.to_str().unwrap(), "--out", dir.to_str().unwrap()]);
    assert_one_line_error(&o, "is a folder, not a scenario file");
    assert!(files_under(&dir).is_empty());
}

#[test]
fn bad_arguments_give_one_line() {
    let o = smokebench(&["run", "appA-smoke", "--seed", "abc"]);
    assert_one_line_error(&o, "--seed");
    assert_eq!(o.status.code(), Some(2));
    let o = smokebench(&["--threads", "0", "list"]);
    assert_one_line_error(&o, "--threads");
    let o = smokebench(&["run", "appA-smoke", "--shard", "5/3"]);
    assert_one_line_error(&o, "K/N");
    let o = smokebench(&["frobnicate"]);
    assert_one_line_error(&o, "frobnicate");
    // A refused choice names the values taken, on the one line.
    let o = smokebench(&[
        "stereo", "--left", "l.png", "--right", "r.png", "--align", "bogus",
    ]);
    assert_one_line_error(&o, "[possible values: none, offset, linear, auto]");
    let o = smokebench(&[
        "stereo", "--left", "l.png", "--right", "r.png", "--match", "edges",
    ]);
    assert_one_line_error(&o, "[possible values: intensity, sobel]");
    let o = smokebench(&["bench", "--only", "LIDAR"]);
    assert_one_line_error(&o, "\"LIDAR clouds\", \"stereo and filters\"");
    let o = smokebench(&["render", "hallway-large-scale", "--time", "NaN"]);
    assert_one_line_error(&o, "--time");
    let dir = temp_dir("bad-args");
    let out = dir.join("out");
    let o = smokebench(&[
        "render",
        "hallway-large-scale",
        "--time",
        "-5",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_one_line_error(&o, "--time -5: must be a finite number of seconds >= 0");
    assert!(files_under(&out).is_empty());
    let o = smokebench(&[
        "fuse",
        "--lidar",
        "x.ply",
        "--slice-z",
        "NaN",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_one_line_error(&o, "'NaN' is not a finite number");
    let o = smokebench(&[
        "run",
        "ch3-alignment",
        "--shard",
        "1/2",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_one_line_error(&o, "--shard 1/2: ch3-alignment has no jobs to shard");
    assert!(files_under(&out).is_empty());
}

/// Property: clear air's laser extinction reads as an unlimited visibility, never `-inf` (the
/// extinction of a transmittance of exactly 1 is -0).
#[test]
fn clear_air_visibility_is_unlimited() {
    let dir = temp_dir("clear-vis");
    let file = dir.join("clear.toml");
    let clear = SCENARIO.replace("concentration_mg_m3 = 100.0", "concentration_mg_m3 = 0.0")
        + "\n[[laser_extinction]]\nname = \"laser\"\nfrom_m = [0.5, -1.0, 0.0]\nto_m = [0.5, 1.0, 0.0]\nnoise_std = 0.0\n";
    std::fs::write(&file, clear).unwrap();
    let out = dir.join("out");
    let o = smokebench(&["render", file.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = std::fs::read_to_string(out.join("laser_extinction.csv")).unwrap();
    assert!(!csv.contains("-inf"), "{csv}");
    assert!(csv.lines().nth(1).is_some_and(|l| l.contains("inf")), "{csv}");
}

/// A valid scenario file to corrupt one field at a time.
const SCENARIO: &str = r#"name = "box"
description = "a camera in front of a box"
ambient_temperature_c = 20.0

[[materials]]
name = "m"
emissivity = 0.9
reflectivity_905 = 0.5
albedo = 0.5

[[objects]]
name = "wall"
material = "m"
shape = "cuboid"
size_m = [0.2, 4.0, 4.0]
center_m = [3.1, 0.0, 0.0]

[smoke]
kind = "latex"
field = "uniform-layer"
concentration_mg_m3 = 100.0
region_min_m = [-10.0, -10.0, -10.0]
region_max_m = [10.0, 10.0, 10.0]

[[cameras]]
name = "cam"
model = "tau320"
width = 33
height = 25
focal_length_px = 40.0
position_m = [0.0, 0.0, 0.0]
look_at_m = [1.0, 0.0, 0.0]
"#;

#[test]
fn render_writes_truth_depth_of_a_scenario_file() {
    let dir = temp_dir("render");
    let file = dir.join("box.toml");
    std::fs::write(&file, SCENARIO).unwrap();
    let out = dir.join("out");
    let o = smokebench(&["render", file.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let png = out.join("cam_truth_depth_mm.png");
    let depth = pipeline::io::read_gray(&png).unwrap();
    // The centre pixel looks straight at the wall's face 3.0 m away.
    assert_eq!(depth.get(12, 16), 3000.0);
    let csv = std::fs::read_to_string(out.join("cam_truth_depth_m.csv")).unwrap();
    assert_eq!(csv.lines().count(), 25);
    let centre: f64 = csv
        .lines()
        .nth(12)
        .unwrap()
        .split(',')
        .nth(16)
        .unwrap()
        .parse()
        .unwrap();
    assert!((centre - 3.0).abs() < 1e-4);
    assert!(
        !files_under(&out)
            .iter()
            .any(|p| p.to_string_lossy().contains(".tmp-"))
    );
}

#[test]
fn malformed_scenario_files_name_file_line_and_field() {
    let cases: &[(&str, &str, &str)] = &[
        (
            "size_m = [0.2, 4.0, 4.0]",
            "size_m = [0.2, -4.0, 4.0]",
            "bad.toml:15: field objects[0].size_m[1]: -4 must be a finite number > 0",
        ),
        (
            "concentration_mg_m3 = 100.0",
            "concentration_mg_m3 = -5.0",
            "bad.toml:21: field smoke.concentration_mg_m3: -5",
        ),
        (
            "concentration_mg_m3 = 100.0",
            "concentration_mg_m3 = nan",
            "bad.toml:21: field smoke.concentration_mg_m3: nan",
        ),
        (
            "width = 33",
            "width = 0",
            "bad.toml:28: field cameras[0].width: 0 must be a positive number",
        ),
        (
            "height = 25",
            "height = -2",
            "bad.toml:29: field cameras[0].height: -2",
        ),
        (
            "albedo = 0.5\n",
            "albedo = 0.5\nalbedoo = 1\n",
            "bad.toml:10: field materials[0].albedoo: unknown field `albedoo`",
        ),
        ("name = \"box\"", "name = \"box", "bad.toml:1:"),
        (
            "focal_length_px = 40.0",
            "focal_length_px = 0.0",
            "bad.toml:30: field cameras[0].focal_length_px: 0",
        ),
        (
            "width = 33",
            "width = 1000000",
            "field cameras[0].width: 1000000x25 pixels exceed the limit of 8388608 pixels",
        ),
    ];
    for (from, to, expected) in cases {
        let dir = temp_dir("bad");
        let file = dir.join("bad.toml");
        std::fs::write(&file, SCENARIO.replacen(from, to, 1)).unwrap();
        let out = dir.join("out");
        let o = smokebench(&["render", file.to_str().unwrap(), "--out", out.to_str().unwrap()]);
        assert_one_line_error(&o, expected);
        assert!(files_under(&out).is_empty(), "partial output for {to}");
    }
}

#[test]
fn run_is_deterministic_for_any_thread_count_and_atomic() {
    let dir = temp_dir("run");
    let a = dir.join("a");
    let b = dir.join("b");
    let o = smokebench(&["run", "appA-smoke", "--seed", "7", "--out", a.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = smokebench(&[
        "--threads",
        "1",
        "run",
        "appA-smoke",
        "--seed",
        "7",
        "--out",
        b.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let sa = std::fs::read_to_string(a.join("appA-smoke/summary.csv")).unwrap();
    let sb = std::fs::read_to_string(b.join("appA-smoke/summary.csv")).unwrap();
    assert!(sa.starts_with("metric,ours,seed,unit,note\n"));
    assert_eq!(sa, sb, "same seed, different thread count, different results");
    let fa = std::fs::read_to_string(a.join("appA-smoke/figure88_intensity_ratio.csv")).unwrap();
    let fb = std::fs::read_to_string(b.join("appA-smoke/figure88_intensity_ratio.csv")).unwrap();
    assert_eq!(fa, fb);
    // A different seed changes the photodiode noise.
    let o = smokebench(&["run", "appA-smoke", "--seed", "8", "--out", b.to_str().unwrap()]);
    assert!(o.status.success());
    let fc = std::fs::read_to_string(b.join("appA-smoke/figure88_intensity_ratio.csv")).unwrap();
    assert_ne!(fa, fc);
    // No staging folders are left behind.
    assert!(
        std::fs::read_dir(&a)
            .unwrap()
            .flatten()
            .all(|e| !e.file_name().to_string_lossy().starts_with('.'))
    );
    // An output path that cannot be a folder fails without a partial result.
    let blocked = dir.join("blocked");
    std::fs::write(&blocked, "a file").unwrap();
    let o = smokebench(&["run", "appA-smoke", "--out", blocked.to_str().unwrap()]);
    assert!(!o.status.success());
    assert_eq!(stderr(&o).lines().count(), 1, "{}", stderr(&o));
}

/// Writes a 16-bit PNG pair: a random texture and the same shifted by `shift` columns.
fn write_pair(dir: &Path, shift: usize) -> (PathBuf, PathBuf) {
    let (w, h) = (96, 48);
    let mut lcg = pipeline::test_input::Lcg::new(5);
    let left: Vec<u16> = (0..w * h)
        .map(|_| 7000 + ((lcg.next_u64() >> 40) % 2000) as u16)
        .collect();
    let mut right = left.clone();
    for u in 0..h {
        for v in 0..w - shift {
            right[u * w + v] = left[u * w + v + shift];
        }
    }
    let (l, r) = (dir.join("left.png"), dir.join("right.png"));
    pipeline::io::write_gray16(&l, &pipeline::Image::from_vec(w, h, left).unwrap()).unwrap();
    pipeline::io::write_gray16(&r, &pipeline::Image::from_vec(w, h, right).unwrap()).unwrap();
    (l, r)
}

#[test]
fn stereo_command_on_recorded_pngs() {
    let dir = temp_dir("stereo");
    let (l, r) = write_pair(&dir, 6);
    let out = dir.join("out");
    let o = smokebench(&[
        "stereo",
        "--left",
        l.to_str().unwrap(),
        "--right",
        r.to_str().unwrap(),
        "--max-disparity",
        "16",
        "--box",
        "5",
        "--cutoff",
        "20",
        "--filter",
        "StereoWienFC",
        "--param",
        "box_size=3",
        "--param",
        "noise_level=32",
        "--param",
        "number_of_consecutive_applications=3",
        "--fill-in",
        "--baseline",
        "0.168",
        "--focal",
        "360",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let d = pipeline::io::read_pfm(&out.join("disparity.pfm")).unwrap();
    let right_ones = (5..43)
        .flat_map(|u| (20..90).map(move |v| (u, v)))
        .filter(|&(u, v)| d.get(u, v) == 6.0)
        .count();
    assert!(
        right_ones > 38 * 70 * 8 / 10,
        "{right_ones} pixels at the true disparity"
    );
    assert!(pipeline::io::read_pfm(&out.join("cost.pfm")).is_ok());
    let cloud = pipeline::io::read_ply(&out.join("cloud.ply")).unwrap();
    assert_eq!(cloud.names, ["x", "y", "z", "disparity", "cost"]);
    let z = cloud
        .rows
        .iter()
        .find(|row| row[3] == 6.0)
        .map(|row| row[2])
        .unwrap();
    assert!((z - 0.168 * 360.0 / 6.0).abs() < 1e-4);
    // Bad input: an even box, a disparity range as wide as the image, mismatched sizes,
    // an unknown filter or parameter.
    let base = [
        "stereo",
        "--left",
        l.to_str().unwrap(),
        "--right",
        r.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--cutoff",
        "20",
    ];
    let run = |extra: &[&str]| {
        let mut a: Vec<&str> = base.to_vec();
        a.extend_from_slice(extra);
        smokebench(&a)
    };
    assert_one_line_error(&run(&["--max-disparity", "16", "--box", "4"]), "box_size");
    assert_one_line_error(&run(&["--max-disparity", "96", "--box", "5"]), "max_disparity");
    assert_one_line_error(
        &run(&["--max-disparity", "16", "--box", "5", "--filter", "StereoBlur"]),
        "unknown filter",
    );
    assert_one_line_error(
        &run(&[
            "--max-disparity",
            "16",
            "--box",
            "5",
            "--filter",
            "StereoWienF",
            "--param",
            "boxsize=3",
        ]),
        "unknown parameter",
    );
    let small = dir.join("small.png");
    pipeline::io::write_gray16(&small, &pipeline::Image::filled(40, 20, 7000_u16)).unwrap();
    let o = smokebench(&[
        "stereo",
        "--left",
        l.to_str().unwrap(),
        "--right",
        small.to_str().unwrap(),
        "--max-disparity",
        "8",
        "--box",
        "5",
        "--cutoff",
        "0",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_one_line_error(&o, "40x20");
}

#[test]
fn filter_command_and_list() {
    let o = smokebench(&["filter", "--list"]);
    assert!(o.status.success());
    let text = String::from_utf8_lossy(&o.stdout);
    for name in [
        "StereoAvgS",
        "StereoMeanShift",
        "StereoAvgT",
        "StereoWMeanT",
        "StereoAvgST",
        "StereoWMeanST",
        "StereoFrS",
        "StereoFrT",
        "StereoLLMMSE",
        "StereoWienF",
        "StereoWienFWv",
        "StereoAvgWv",
        "StereoWMeanWv",
        "StereoAniDif",
        "StereoWienFC",
        "StereoNLMeans",
        "RowMeanShift",
    ] {
        assert!(
            text.lines().any(|l| l.starts_with(&format!("{name}\t"))),
            "{name} missing from --list"
        );
    }
    assert!(text.contains("  noise_level\t"));
    let dir = temp_dir("filter");
    let (l, _) = write_pair(&dir, 1);
    let out = dir.join("f.pfm");
    let o = smokebench(&[
        "filter",
        "--name",
        "StereoWienF",
        "--param",
        "box_size=3",
        "--in",
        l.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let f = pipeline::io::read_pfm(&out).unwrap();
    let input = pipeline::io::read_gray(&l).unwrap();
    // The command is the library's filter on the image in its own units (the raw counts, not
    // rescaled), with the given parameter, written without loss: bit for bit.
    let params = |b: &str| vec![("box_size".to_string(), b.to_string())];
    let expected = pipeline::filter::build("StereoWienF", &params("3"))
        .unwrap()
        .apply(&[&input])
        .unwrap();
    assert!(f == expected, "the written image is not the filter's output");
    let other = pipeline::filter::build("StereoWienF", &params("7"))
        .unwrap()
        .apply(&[&input])
        .unwrap();
    assert!(
        f != other && f != input,
        "the test must tell the parameter and the filter apart"
    );
    assert!(f.get(20, 40) > 6000.0 && f.get(20, 40) < 10000.0);
    let o = smokebench(&[
        "filter",
        "--name",
        "StereoWienF",
        "--param",
        "box_size=2",
        "--in",
        l.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_one_line_error(&o, "odd");
    let o = smokebench(&[
        "filter",
        "--name",
        "StereoWienF",
        "--in",
        dir.join("missing.png").to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_one_line_error(&o, "missing.png");
}

/// A rendered hallway LIDAR cloud (the spinning UTM-30LX-EW at t = 0), written by `render`.
fn rendered_lidar(dir: &Path) -> PathBuf {
    let o = smokebench(&[
        "render",
        "hallway-large-scale",
        "--time",
        "0",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    dir.join("lidar_spin_lidar.ply")
}

#[test]
fn fuse_command_on_recorded_clouds() {
    let dir = temp_dir("fuse");
    let lidar = rendered_lidar(&dir.join("render"));
    let out = dir.join("out");
    let o = smokebench(&[
        "fuse",
        "--lidar",
        lidar.to_str().unwrap(),
        "--baseline",
        lidar.to_str().unwrap(),
        "--vertical",
        "0,2.44",
        "--slice-z",
        "0.3",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = std::fs::read_to_string(out.join("voxels.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some("level,ix,iy,iz,x,y,z,size,occupied,free,state")
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    let occupied = rows.iter().filter(|r| r[10] == "occupied").count();
    let free = rows.iter().filter(|r| r[10] == "free").count();
    assert!(occupied > 500 && free > 2000, "{occupied} occupied, {free} free");
    assert!(rows.iter().all(|r| r.len() == 11 && r[10] != "unknown"));
    assert!(out.join("slice_z0.30.png").exists() && out.join("curve.csv").exists());
    // The stored curve is reused.
    let again = dir.join("again");
    let o = smokebench(&[
        "fuse",
        "--lidar",
        lidar.to_str().unwrap(),
        "--curve",
        out.join("curve.csv").to_str().unwrap(),
        "--variant",
        "bayes",
        "--out",
        again.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    // Bad input: one line, non-zero exit.
    let bad = dir.join("bad");
    let o = smokebench(&[
        "fuse",
        "--lidar",
        lidar.to_str().unwrap(),
        "--out",
        bad.to_str().unwrap(),
    ]);
    assert_one_line_error(&o, "--baseline");
    let o = smokebench(&[
        "fuse",
        "--lidar",
        lidar.to_str().unwrap(),
        "--variant",
        "dempster",
        "--out",
        bad.to_str().unwrap(),
    ]);
    assert_one_line_error(&o, "ds-no-separation");
    let no_intensity = dir.join("xyz.ply");
    std::fs::write(
        &no_intensity,
        "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n1 2 3\n",
    )
    .unwrap();
    let o = smokebench(&[
        "fuse",
        "--lidar",
        no_intensity.to_str().unwrap(),
        "--variant",
        "ds-no-separation",
        "--out",
        bad.to_str().unwrap(),
    ]);
    assert_one_line_error(&o, "intensity");
    let o = smokebench(&[
        "fuse",
        "--lidar",
        lidar.to_str().unwrap(),
        "--variant",
        "ds-no-separation",
        "--world-from-lidar",
        "2,0,0,0,0,1,0,0,0,0,1,0,0,0,0,1",
        "--out",
        bad.to_str().unwrap(),
    ]);
    assert_one_line_error(&o, "rotation");
    assert!(files_under(&bad).is_empty(), "{:?}", files_under(&bad));
    std::fs::remove_dir_all(&dir).ok();
}

/// Property: every instruction set SMOKEBENCH_SIMD can pick gives byte-identical stereo
/// output files, and a value the CPU cannot run is refused in one line before any work.
#[test]
fn simd_choice_changes_nothing_and_bad_values_are_refused() {
    let dir = temp_dir("simd");
    let (l, r) = write_pair(&dir, 5);
    let run = |simd: &str, out: &Path| {
        Command::new(env!("CARGO_BIN_EXE_smokebench"))
            .env("SMOKEBENCH_SIMD", simd)
            .args([
                "stereo",
                "--left",
                l.to_str().unwrap(),
                "--right",
                r.to_str().unwrap(),
                "--max-disparity",
                "40",
                "--box",
                "7",
                "--cutoff",
                "10",
                "--match",
                "sobel",
                "--out",
                out.to_str().unwrap(),
            ])
            .output()
            .expect("the smokebench binary runs")
    };
    let reference = dir.join("portable");
    let o = run("portable", &reference);
    assert!(o.status.success(), "{}", stderr(&o));
    let expected = std::fs::read(reference.join("disparity.pfm")).unwrap();
    let expected_cost = std::fs::read(reference.join("cost.pfm")).unwrap();
    for simd in ["avx2", "avx512"] {
        let out = dir.join(simd);
        let o = run(simd, &out);
        if !o.status.success() {
            // Not on this CPU: refused, naming the variable.
            assert_one_line_error(&o, "SMOKEBENCH_SIMD");
            continue;
        }
        assert_eq!(
            std::fs::read(out.join("disparity.pfm")).unwrap(),
            expected,
            "{simd}"
        );
        assert_eq!(
            std::fs::read(out.join("cost.pfm")).unwrap(),
            expected_cost,
            "{simd}"
        );
    }
    let bad = dir.join("bad");
    let o = run("sse9", &bad);
    assert_one_line_error(&o, "SMOKEBENCH_SIMD = sse9");
    assert!(
        files_under(&bad).is_empty(),
        "files written: {:?}",
        files_under(&bad)
    );
}

/// Property: input files whose headers claim more data than they hold, or more pixels than the
/// limit, are refused with one line naming the file, before anything is allocated (no abort):
/// PLY vertex counts (ASCII and binary) against the body, a PLY body longer than its header
/// says, PFM and PNG sizes against `pipeline::MAX_IMAGE_PIXELS`.
#[test]
fn oversized_headers_are_refused_before_allocation() {
    let dir = temp_dir("oversized");
    let ply_ascii = dir.join("big_ascii.ply");
    std::fs::write(
        &ply_ascii,
        "ply\nformat ascii 1.0\nelement vertex 1000000000\nproperty float x\nproperty float y\nproperty float z\nproperty float intensity\nend_header\n1 2 3 4\n",
    )
    .unwrap();
    let mut binary = b"ply\nformat binary_little_endian 1.0\nelement vertex 1000000000\nproperty float x\nproperty float y\nproperty float z\nproperty float intensity\nend_header\n".to_vec();
    binary.extend_from_slice(&[0u8; 16]);
    let ply_binary = dir.join("big_binary.ply");
    std::fs::write(&ply_binary, &binary).unwrap();
    let mut long = b"ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nproperty float intensity\nend_header\n".to_vec();
    long.extend_from_slice(&[0u8; 32]);
    let ply_long = dir.join("long.ply");
    std::fs::write(&ply_long, &long).unwrap();
    for (file, expected) in [
        (&ply_ascii, "claims 1000000000 vertices"),
        (&ply_binary, "the header's 1000000000 vertices need 16000000000"),
        (&ply_long, "16 more than the header's 1 vertices"),
    ] {
        let out = dir.join("out");
        let o = smokebench(&[
            "fuse",
            "--lidar",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_one_line_error(&o, expected);
        assert!(
            stderr(&o).contains(file.file_name().unwrap().to_str().unwrap()),
            "{}",
            stderr(&o)
        );
        assert!(
            files_under(&out).is_empty(),
            "partial output for {}",
            file.display()
        );
    }
    let pfm = dir.join("big.pfm");
    std::fs::write(&pfm, b"Pf\n100000 100000\n-1\n\0\0\0\0").unwrap();
    let o = smokebench(&[
        "filter",
        "--name",
        "StereoAvgS",
        "--in",
        pfm.to_str().unwrap(),
        "--out",
        dir.join("f.pfm").to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("100000x100000 pixels exceeds the limit"),
        "{}",
        stderr(&o)
    );
    assert!(!stderr(&o).contains("panicked"));
}

/// Property: `render` stages its files: a finished render leaves its files and no staging
/// folder; a render that fails (an unknown scenario, a bad time) creates no output folder.
#[test]
fn render_is_staged() {
    let dir = temp_dir("render-staged");
    let file = dir.join("box.toml");
    std::fs::write(&file, SCENARIO).unwrap();
    let out = dir.join("out");
    let o = smokebench(&["render", file.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().to_string())
        .collect();
    assert!(names.iter().any(|n| n == "cam_truth_depth_m.pfm"), "{names:?}");
    assert!(
        !names.iter().any(|n| n.starts_with('.')),
        "a staging folder was left: {names:?}"
    );
    let missing = dir.join("never");
    let o = smokebench(&["render", "no-such-scenario", "--out", missing.to_str().unwrap()]);
    assert!(!o.status.success());
    assert!(!missing.exists(), "a failed render created its output folder");
}

/// Property: `--constant` refuses an unknown name, a non-number and a value the builder cannot
/// use, each in one line; a valid override changes the run and is recorded in its run.toml.
#[test]
fn constants_are_overridden_and_recorded() {
    let o = smokebench(&[
        "--constant",
        "no.such=1",
        "run",
        "ch3-alignment",
        "--quick",
        "--out",
        "/nonexistent",
    ]);
    assert_one_line_error(&o, "unknown constant 'no.such'");
    let o = smokebench(&["--constant", "lwir.netd_k=abc", "run", "ch3-alignment", "--quick"]);
    assert_one_line_error(&o, "'abc' is not a number");
    let dir = temp_dir("constants");
    let out = dir.to_string_lossy().to_string();
    let o = smokebench(&[
        "--constant",
        "lwir.netd_k=-1",
        "run",
        "ch3-alignment",
        "--quick",
        "--out",
        &out,
    ]);
    assert_one_line_error(
        &o,
        "constants.toml: field lwir.netd_k: -1 must be a finite number > 0",
    );
    assert!(files_under(&dir).is_empty(), "a refused run left files behind");
    let base = dir.join("base");
    let noisy = dir.join("noisy");
    let o = smokebench(&[
        "run",
        "ch3-alignment",
        "--quick",
        "--out",
        &base.to_string_lossy(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = smokebench(&[
        "--constant",
        "lwir.netd_k=0.2",
        "run",
        "ch3-alignment",
        "--quick",
        "--out",
        &noisy.to_string_lossy(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let read =
        |d: &Path, f: &str| std::fs::read_to_string(d.join("ch3-alignment").join(f)).unwrap_or_default();
    assert_ne!(
        read(&base, "summary.csv"),
        read(&noisy, "summary.csv"),
        "NETD did not reach the cameras"
    );
    assert!(read(&noisy, "run.toml").contains("[constants]\n\"lwir.netd_k\" = 0.2"));
    assert!(!read(&base, "run.toml").contains("[constants]"));
    std::fs::remove_dir_all(&dir).ok();
}

/// Property: a sensitivity shard writes only its jobs, with the contract's columns; merging an
/// incomplete set of shards is refused and writes nothing.
#[test]
fn sensitivity_shards_and_merge_refuses_a_partial_set() {
    let dir = temp_dir("sensitivity");
    // As many shards as jobs, so the last shard runs the last job alone.
    let jobs = eval::experiments::sensitivity::jobs(&eval::RunOptions {
        scale: eval::Scale::Quick,
        ..Default::default()
    })
    .len();
    assert!(jobs > 2, "{jobs} sensitivity jobs");
    let shard = dir.join("last");
    let o = smokebench(&[
        "run",
        "sensitivity",
        "--quick",
        "--shard",
        &format!("{jobs}/{jobs}"),
        "--out",
        &shard.to_string_lossy(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let folder = shard.join("sensitivity");
    let text = std::fs::read_to_string(folder.join("sensitivity.csv")).unwrap_or_default();
    assert!(
        text.starts_with("constant,value,claim,metric,verdict\n"),
        "{text}"
    );
    let runs = std::fs::read_to_string(folder.join("runs.csv")).unwrap_or_default();
    assert!(runs.lines().count() > 1);
    let last = format!("{},", jobs - 1);
    assert!(runs.lines().skip(1).all(|l| l.starts_with(&last)), "{runs}");
    assert!(
        !folder.join(".runs").exists(),
        "the job's scratch runs were left behind"
    );
    let merged = dir.join("merged");
    let o = smokebench(&[
        "merge",
        &folder.to_string_lossy(),
        "--out",
        &merged.to_string_lossy(),
    ]);
    assert_one_line_error(&o, &format!("of the {jobs} jobs of sensitivity are missing"));
    assert!(!merged.join("sensitivity").exists());
    std::fs::remove_dir_all(&dir).ok();
}

/// Property: `fuse --poses` deskews a moving platform's cloud: a wall at x = 3 m seen from a
/// base driving along +x at 1 m/s (its returns at x = 3 - t in the base frame) is mapped as
/// one wall at 3 m with the poses, smeared over a metre without them; a bad pose file or beam
/// times outside the poses are one clear error each, and nothing is written.
#[test]
fn fuse_deskews_with_poses() {
    use nalgebra::Isometry3;
    use pipeline::motion::PoseStream;
    use pipeline::{LidarPoint, PointCloud, ReturnLabel};
    let dir = temp_dir("fuse-poses");
    let mut points = Vec::new();
    for k in 0..4000 {
        let t = k as f64 / 4000.0;
        let (y, z) = (
            -0.6 + 1.2 * ((k * 37) % 100) as f64 / 100.0,
            0.1 + 0.7 * ((k * 53) % 100) as f64 / 100.0,
        );
        let position = pipeline::Point3::new(3.0 - t, y, z);
        let range_m = ((3.0 - t) * (3.0 - t) + y * y + (z - 0.48) * (z - 0.48)).sqrt();
        points.push(LidarPoint {
            position,
            range_m,
            intensity: 3000.0,
            echo: 0,
            scan: k as u32 / 100,
            beam: k as u32 % 100,
            time_s: t,
            label: ReturnLabel::Unknown,
        });
    }
    let cloud = PointCloud {
        points,
        origin: pipeline::Point3::new(0.0, 0.0, 0.48),
    };
    let ply = dir.join("moving.ply");
    pipeline::io::write_lidar_ply(&ply, &cloud).unwrap();
    let poses = dir.join("poses.csv");
    PoseStream::new(vec![
        (0.0, Isometry3::identity()),
        (1.0, Isometry3::translation(1.0, 0.0, 0.0)),
    ])
    .unwrap()
    .save(&poses)
    .unwrap();
    let occupied_x = |out: &Path| -> Vec<f64> {
        std::fs::read_to_string(out.join("voxels.csv"))
            .unwrap()
            .lines()
            .skip(1)
            .filter(|l| l.ends_with(",occupied"))
            .map(|l| l.split(',').nth(4).unwrap().parse::<f64>().unwrap())
            .collect()
    };
    let with = dir.join("with");
    let o = smokebench(&[
        "fuse",
        "--lidar",
        ply.to_str().unwrap(),
        "--poses",
        poses.to_str().unwrap(),
        "--variant",
        "ds-no-separation",
        "--out",
        with.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let xs = occupied_x(&with);
    assert!(!xs.is_empty());
    assert!(
        xs.iter().all(|x| (x - 3.0).abs() <= 0.21),
        "deskewed wall voxels at {xs:?}"
    );
    let without = dir.join("without");
    let o = smokebench(&[
        "fuse",
        "--lidar",
        ply.to_str().unwrap(),
        "--variant",
        "ds-no-separation",
        "--out",
        without.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let xs = occupied_x(&without);
    let spread = xs.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
        - xs.iter().cloned().fold(f64::INFINITY, f64::min);
    assert!(
        spread > 0.7,
        "without poses the wall smears over about a metre: {spread} m"
    );
    // A bad pose file: named with its line and field.
    let bad = dir.join("bad.csv");
    std::fs::write(
        &bad,
        "t_s,x_m,y_m,z_m,qw,qx,qy,qz\n0,0,0,0,1,0,0,0\n1,x,0,0,1,0,0,0\n",
    )
    .unwrap();
    let out = dir.join("bad-out");
    let o = smokebench(&[
        "fuse",
        "--lidar",
        ply.to_str().unwrap(),
        "--poses",
        bad.to_str().unwrap(),
        "--variant",
        "ds-no-separation",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_one_line_error(&o, "bad.csv: line 3: x_m 'x' is not a finite number");
    assert!(!out.exists(), "nothing written");
    // Poses on another clock.
    let late = dir.join("late.csv");
    PoseStream::new(vec![
        (100.0, Isometry3::identity()),
        (101.0, Isometry3::identity()),
    ])
    .unwrap()
    .save(&late)
    .unwrap();
    let o = smokebench(&[
        "fuse",
        "--lidar",
        ply.to_str().unwrap(),
        "--poses",
        late.to_str().unwrap(),
        "--variant",
        "ds-no-separation",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_one_line_error(&o, "fall outside the poses");
    assert!(!out.exists(), "nothing written");
    std::fs::remove_dir_all(&dir).ok();
}

/// Property: bad `[robot]` values are refused before anything runs, each naming its field, and
/// nothing is written.
#[test]
fn moving_robot_refuses_bad_robot_settings() {
    let dir = temp_dir("robot-bad");
    for (set, field) in [
        ("robot.frame_s=-1", "robot.frame_s"),
        ("robot.dt_s=0.5", "robot.dt_s"),
        ("robot.voxel_m=0.0001", "robot.voxel_m"),
        ("robot.max_duration_s=1e9", "robot.max_duration_s"),
        ("robot.gait_sway_m=-0.1", "robot.gait_sway_m"),
    ] {
        let out = dir.join("out");
        let o = smokebench(&[
            "run",
            "moving-robot",
            "--quick",
            "--set",
            set,
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_one_line_error(&o, field);
        assert!(files_under(&out).is_empty(), "{set}: nothing written");
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// Property: a run cleans what a killed run left in its results folder: a staging folder of a
/// dead process is removed, and a result a killed run had set aside between its two renames is
/// renamed back under its name (issue 22, item 3).
#[test]
fn a_run_recovers_what_a_killed_run_left() {
    let dir = temp_dir("stale-staging");
    // Above Linux's largest pid (2^22): no such process.
    let aside = dir.join(".ch4-hallway.old-4194999-0");
    std::fs::create_dir_all(&aside).unwrap();
    std::fs::write(aside.join("summary.csv"), "metric,ours,seed,unit,note\n").unwrap();
    let partial = dir.join(".ch3-feature.partial-4194999-1");
    std::fs::create_dir_all(&partial).unwrap();
    std::fs::write(partial.join("half.csv"), "x").unwrap();
    let o = smokebench(&["run", "ch3-feature", "--quick", "--out", dir.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!aside.exists() && !partial.exists());
    assert_eq!(
        std::fs::read_to_string(dir.join("ch4-hallway/summary.csv")).unwrap(),
        "metric,ours,seed,unit,note\n"
    );
    assert!(dir.join("ch3-feature/summary.csv").is_file());
}
