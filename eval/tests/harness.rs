//! The harness on a user's own scene, end to end from the command line: an L-shaped corridor
//! written by the test goes through a density suite (golden written, a passing check, a
//! failing one with exit 3), a chapter 4 experiment, ch3-alignment and the filter sweeps with
//! `--scenario`, `--set` checks, and `score` on a map with known errors.

mod common;

use common::{smokebench, text};
use std::path::Path;

fn temp_dir(name: &str) -> std::path::PathBuf {
    common::temp_dir("harness", name)
}

/// An L-shaped corridor: 6 m along +x, then 4 m along +y at the far end; a warm radiator, a
/// person-sized warm box, a latex smoke layer above 1.4 m; the chapter 4 head (spinning
/// UTM-30LX-EW, A35 pair) at the entrance. `with_stereo = false` leaves the pair out.
fn l_corridor(with_stereo: bool) -> String {
    let mut s = String::from(
        r#"
name = "l-corridor"
description = "L-shaped corridor with a radiator, a warm box and a smoke layer"
ambient_temperature_c = 20.0

[[materials]]
name = "wall"
emissivity = 0.9
reflectivity_905 = 0.6
albedo = 0.7

[[materials]]
name = "radiator"
emissivity = 0.95
temperature_c = 55.0
reflectivity_905 = 0.5
albedo = 0.6

[[materials]]
name = "person"
emissivity = 0.98
temperature_c = 33.0
reflectivity_905 = 0.4
albedo = 0.4

[[objects]]
name = "floor"
material = "wall"
shape = "cuboid"
size_m = [8.0, 7.0, 0.1]
center_m = [3.0, 2.0, -0.05]

[[objects]]
name = "ceiling"
material = "wall"
shape = "cuboid"
size_m = [8.0, 7.0, 0.1]
center_m = [3.0, 2.0, 2.45]

[[objects]]
name = "wall_right"
material = "wall"
shape = "cuboid"
size_m = [7.6, 0.1, 2.4]
center_m = [3.0, -0.8, 1.2]

[[objects]]
name = "wall_left"
material = "wall"
shape = "cuboid"
size_m = [5.3, 0.1, 2.4]
center_m = [1.85, 0.8, 1.2]

[[objects]]
name = "wall_end"
material = "wall"
shape = "cuboid"
size_m = [0.1, 5.6, 2.4]
center_m = [6.85, 2.0, 1.2]

[[objects]]
name = "wall_leg_inner"
material = "wall"
shape = "cuboid"
size_m = [0.1, 4.0, 2.4]
center_m = [4.45, 2.8, 1.2]

[[objects]]
name = "wall_back"
material = "wall"
shape = "cuboid"
size_m = [0.1, 1.7, 2.4]
center_m = [-0.85, 0.0, 1.2]

[[objects]]
name = "radiator"
material = "radiator"
shape = "cuboid"
size_m = [1.0, 0.1, 0.6]
center_m = [2.5, -0.7, 0.5]

[[objects]]
name = "person"
material = "person"
shape = "cuboid"
size_m = [0.4, 0.3, 1.7]
center_m = [3.5, 0.2, 0.85]

[smoke]
kind = "latex"
field = "uniform-layer"
concentration_mg_m3 = 40.0
region_min_m = [-0.8, -0.75, 1.4]
region_max_m = [6.8, 4.8, 2.4]
temperature_c = 60.0

[[lidars]]
name = "lidar_spin"
model = "utm30lx_ew"
position_m = [-0.3, 0.0, 0.48]
yaw_pitch_roll_deg = [0.0, 0.0, 0.0]
spin_rev_per_s = 0.5
"#,
    );
    if with_stereo {
        s.push_str(
            r#"
[[stereo]]
name = "lwir"
baseline_m = 0.168
[stereo.camera]
model = "a35"
width = 320
height = 256
focal_length_mm = 9.0
pixel_pitch_um = 25.0
position_m = [-0.3, 0.084, 0.57]
yaw_pitch_roll_deg = [0.0, 0.0, 0.0]
"#,
        );
    }
    s
}

fn suite_toml() -> &'static str {
    r#"
name = "l-density"
scenario = "l-corridor.toml"
lidar = "lidar_spin"
stereo = "lwir"
time_s = 0.0
visibility_m = [30, 3, 0.5]
variants = ["lidar-only", "lwir-only", "ds", "ds-no-separation"]
slices_z_m = [0.3, 2.0]
vertical_m = [0.0, 2.4]
quick_frame_s = 2.0
"#
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// Property: a suite on a user's scenario writes scores for every level x variant x state x
/// region, a golden written from it passes its own check, a golden whose accuracy is raised
/// fails with exit 3 and a table naming the row, and the outputs do not depend on threads.
#[test]
fn suite_on_a_user_scene_with_golden_checks() {
    let dir = temp_dir("suite");
    std::fs::write(dir.join("l-corridor.toml"), l_corridor(true)).unwrap();
    let suite = dir.join("l-density.toml");
    std::fs::write(&suite, suite_toml()).unwrap();
    let out = dir.join("out");
    let golden = dir.join("golden.csv");
    let (s, o, g) = (
        suite.to_str().unwrap(),
        out.to_str().unwrap(),
        golden.to_str().unwrap(),
    );
    let run = smokebench(&["suite", s, "--quick", "--out", o, "--write-golden", g]);
    assert!(run.status.success(), "{}", text(&run));
    let scores = read(&out.join("l-density/scores.csv"));
    let rows: Vec<&str> = scores.lines().skip(1).collect();
    // 3 levels x 4 variants x 2 states x 3 regions.
    assert_eq!(rows.len(), 3 * 4 * 2 * 3, "{scores}");
    assert!(scores.starts_with("level,variant,state,region,accuracy,inaccuracy,truth_voxels\n"));
    assert!(rows.iter().any(|r| r.starts_with("0.5,ds,occupied,slice_z2.00,")));
    for f in [
        "summary.csv",
        "run.toml",
        "suite.toml",
        "occupied_vs_level.png",
        "free_vs_level.csv",
    ] {
        assert!(out.join("l-density").join(f).is_file(), "{f}");
    }
    // The LIDAR sees the corridor: occupied accuracy overall well above nothing.
    let lidar_clear: f64 = rows
        .iter()
        .find(|r| r.starts_with("30,lidar-only,occupied,overall,"))
        .and_then(|r| r.split(',').nth(4))
        .and_then(|v| v.parse().ok())
        .unwrap();
    assert!(lidar_clear > 0.5, "{lidar_clear}");
    assert_eq!(read(&golden), scores);

    // Its own golden passes, with one thread too (same results for any thread count).
    let again = smokebench(&["--threads", "1", "suite", s, "--quick", "--out", o, "--check", g]);
    assert!(again.status.success(), "{}", text(&again));
    assert_eq!(read(&out.join("l-density/scores.csv")), scores);

    // A golden claiming better accuracy than today's fails with exit 3 and names the row.
    let raised: String = scores
        .lines()
        .map(|l| {
            if l.starts_with("3,ds,occupied,overall,") {
                let mut f: Vec<String> = l.split(',').map(str::to_string).collect();
                f[4] = format!("{:.5}", (f[4].parse::<f64>().unwrap() + 0.2).min(1.0));
                f.join(",")
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    let bad = dir.join("raised.csv");
    std::fs::write(&bad, raised + "\n").unwrap();
    let failed = smokebench(&[
        "suite",
        s,
        "--quick",
        "--out",
        o,
        "--check",
        bad.to_str().unwrap(),
    ]);
    assert_eq!(failed.status.code(), Some(3), "{}", text(&failed));
    let t = text(&failed);
    assert!(
        t.contains("3  ") && t.contains("ds") && t.contains("accuracy"),
        "{t}"
    );
    assert!(!t.contains("panicked"));
}

/// Property: the suite's shards merge into exactly the unsharded scores.
#[test]
fn suite_shards_merge_exactly() {
    let dir = temp_dir("shards");
    std::fs::write(dir.join("l-corridor.toml"), l_corridor(true)).unwrap();
    let suite = dir.join("l-density.toml");
    std::fs::write(&suite, suite_toml().replace("[30, 3, 0.5]", "[30, 1]")).unwrap();
    let s = suite.to_str().unwrap();
    let whole = dir.join("whole");
    assert!(
        smokebench(&["suite", s, "--quick", "--out", whole.to_str().unwrap()])
            .status
            .success()
    );
    let mut shards = Vec::new();
    for k in 1..=2 {
        let d = dir.join(format!("shard{k}"));
        let o = smokebench(&[
            "suite",
            s,
            "--quick",
            "--shard",
            &format!("{k}/2"),
            "--out",
            d.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", text(&o));
        shards.push(d.join("l-density").display().to_string());
    }
    let merged = dir.join("merged");
    let mut args = vec!["merge"];
    args.extend(shards.iter().map(String::as_str));
    args.extend(["--out", merged.to_str().unwrap()]);
    let o = smokebench(&args);
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(
        read(&merged.join("l-density/scores.csv")),
        read(&whole.join("l-density/scores.csv"))
    );
    // One shard alone is refused.
    let o = smokebench(&["merge", &shards[0], "--out", merged.to_str().unwrap()]);
    assert!(!o.status.success() && text(&o).contains("2/2"), "{}", text(&o));
}

/// Property: the filter-selection sweeps run on the user's scene: boundary location scores the
/// one scene (no seed value beside it), its shards merge into exactly the unsharded tables and
/// refuse a shard of the built-in scenes; object location needs targets that are objects of
/// the scene, and scores them.
#[test]
fn filter_sweeps_on_a_user_scene() {
    let dir = temp_dir("sweeps");
    let scene = dir.join("l-corridor.toml");
    std::fs::write(&scene, l_corridor(true)).unwrap();
    let sc = scene.to_str().unwrap();
    let whole = dir.join("whole");
    let run = |args: &[&str]| smokebench(&[&["run"], args].concat());
    let o = run(&[
        "ch3-filters-boundary",
        "--quick",
        "--scenario",
        sc,
        "--out",
        whole.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let tables = read(&whole.join("ch3-filters-boundary/tables19_20_top_settings.csv"));
    let rows: Vec<&str> = tables.lines().skip(1).collect();
    assert!(
        !rows.is_empty() && rows.iter().all(|r| r.starts_with("l-corridor,")),
        "{tables}"
    );
    let summary = read(&whole.join("ch3-filters-boundary/summary.csv"));
    assert!(
        summary.contains("boundary.l-corridor.StereoWienFC.accurate_minus_inaccurate_pct")
            && !summary.contains("combined")
            && !summary.contains("seed: about 6%"),
        "{summary}"
    );
    let notes = read(&whole.join("ch3-filters-boundary/notes.md"));
    assert!(
        notes.contains("are nearer than") && !notes.contains("(seed:"),
        "{notes}"
    );
    let mut shards = Vec::new();
    for k in 1..=2 {
        let d = dir.join(format!("shard{k}"));
        let o = run(&[
            "ch3-filters-boundary",
            "--quick",
            "--scenario",
            sc,
            "--shard",
            &format!("{k}/2"),
            "--out",
            d.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", text(&o));
        shards.push(d.join("ch3-filters-boundary").display().to_string());
    }
    let merged = dir.join("merged");
    let o = smokebench(&["merge", &shards[0], &shards[1], "--out", merged.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o));
    // Every job's scores (all but the last column, the filter's wall-clock time).
    let scores = |p: &Path| -> Vec<String> {
        let mut rows: Vec<String> = read(p)
            .lines()
            .map(|l| l.rsplit_once(',').map_or(l, |(a, _)| a).to_string())
            .collect();
        rows.sort();
        rows
    };
    assert_eq!(
        scores(&merged.join("ch3-filters-boundary/jobs.csv")),
        scores(&whole.join("ch3-filters-boundary/jobs.csv")),
        "merged scores equal the unsharded ones"
    );
    assert!(read(&merged.join("ch3-filters-boundary/run.toml")).contains("l-corridor.toml"));
    // A shard of the built-in scenes does not merge with the user's.
    let builtin = dir.join("builtin");
    let o = run(&[
        "ch3-filters-boundary",
        "--quick",
        "--shard",
        "2/2",
        "--out",
        builtin.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let b = builtin.join("ch3-filters-boundary").display().to_string();
    let o = smokebench(&["merge", &shards[0], &b, "--out", merged.to_str().unwrap()]);
    assert!(
        !o.status.success() && text(&o).contains("[overrides]"),
        "{}",
        text(&o)
    );

    let o = run(&[
        "ch3-filters-object",
        "--quick",
        "--scenario",
        sc,
        "--out",
        whole.to_str().unwrap(),
    ]);
    assert!(
        !o.status.success() && text(&o).contains("needs targets") && text(&o).contains("radiator"),
        "{}",
        text(&o)
    );
    let o = run(&[
        "ch3-filters-object",
        "--quick",
        "--scenario",
        sc,
        "--set",
        "sweep_scene.targets=[\"radiator\", \"nobody\"]",
        "--out",
        whole.to_str().unwrap(),
    ]);
    assert!(
        !o.status.success() && text(&o).contains("sweep_scene.targets[1]") && text(&o).contains("'nobody'"),
        "{}",
        text(&o)
    );
    let o = run(&[
        "ch3-filters-object",
        "--quick",
        "--scenario",
        sc,
        "--set",
        "sweep_scene.targets=[\"radiator\", \"person\"]",
        "--out",
        whole.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let notes = read(&whole.join("ch3-filters-object/notes.md"));
    assert!(
        notes.contains("averaged over the targets radiator, person"),
        "{notes}"
    );
}

/// Property: a chapter 4 experiment runs on the user's scene with `--scenario`; a scene
/// without the experiment's sensors gets one error listing what it has; `--set` changes the
/// configuration and refuses unknown keys and wrong types, naming the key.
#[test]
fn experiments_on_a_user_scene_and_set_overrides() {
    let dir = temp_dir("scenario");
    let scene = dir.join("l-corridor.toml");
    std::fs::write(&scene, l_corridor(true)).unwrap();
    let out = dir.join("out");
    let (sc, o) = (scene.to_str().unwrap(), out.to_str().unwrap());
    let run = smokebench(&[
        "run",
        "ch4-saffir",
        "--quick",
        "--scenario",
        sc,
        "--set",
        "saffir.time_s=0",
        "--out",
        o,
    ]);
    assert!(run.status.success(), "{}", text(&run));
    let meta = read(&out.join("ch4-saffir/run.toml"));
    assert!(
        meta.contains("[overrides]") && meta.contains("saffir.time_s=0"),
        "{meta}"
    );
    let summary = read(&out.join("ch4-saffir/summary.csv"));
    assert!(
        summary.contains("occupied.overall.lidar.accuracy.all"),
        "{summary}"
    );

    let bare = dir.join("no-stereo.toml");
    std::fs::write(&bare, l_corridor(false)).unwrap();
    let e = smokebench(&[
        "run",
        "ch4-hallway",
        "--quick",
        "--scenario",
        bare.to_str().unwrap(),
        "--out",
        o,
    ]);
    let t = text(&e);
    assert!(!e.status.success());
    assert!(
        t.contains("needs a spinning LIDAR 'lidar_spin' and an LWIR stereo pair 'a35'")
            && t.contains("lidars [lidar_spin (spinning)] and stereo []"),
        "{t}"
    );
    for (set, needle) in [
        ("hallway.framez=3", "hallway.framez"),
        ("hallway.frames=many", "hallway.frames"),
        ("fusion.cap=2", "fusion.cap"),
    ] {
        let e = smokebench(&["run", "ch4-hallway", "--quick", "--set", set, "--out", o]);
        assert!(!e.status.success(), "{set}");
        assert!(
            text(&e).contains(needle) && !text(&e).contains("panicked"),
            "{set}: {}",
            text(&e)
        );
    }
    // A configuration file of the user's replaces the built-in one.
    let config = dir.join("my-ch4.toml");
    let builtin = scenarios::builtin_data("experiments/ch4.toml").unwrap();
    std::fs::write(
        &config,
        builtin.replace("match_quality_cutoff = 60.0", "match_quality_cutoff = 80.0"),
    )
    .unwrap();
    let run = smokebench(&[
        "run",
        "ch4-saffir",
        "--quick",
        "--config",
        config.to_str().unwrap(),
        "--out",
        o,
    ]);
    assert!(run.status.success(), "{}", text(&run));
    assert!(read(&out.join("ch4-saffir/run.toml")).contains("my-ch4.toml"));
    std::fs::write(
        &config,
        builtin.replace("match_quality_cutoff = 60.0", "match_quality_cutoff = -1.0"),
    )
    .unwrap();
    let e = smokebench(&[
        "run",
        "ch4-saffir",
        "--quick",
        "--config",
        config.to_str().unwrap(),
        "--out",
        o,
    ]);
    assert!(
        !e.status.success() && text(&e).contains("saffir.match_quality_cutoff"),
        "{}",
        text(&e)
    );
    // ch3-alignment on the user's scene: the features are the scene's objects both cameras
    // see, with no seed value beside them; a scene without an LWIR pair is one clear error.
    let run = smokebench(&["run", "ch3-alignment", "--scenario", sc, "--out", o]);
    assert!(run.status.success(), "{}", text(&run));
    let table = read(&out.join("ch3-alignment/table4.csv"));
    for method in ["original", "offset", "linear"] {
        for object in ["radiator", "person"] {
            assert!(
                table.contains(&format!("l-corridor,{object},10x10,{method},")),
                "{object} {method}: {table}"
            );
        }
    }
    assert!(
        table.lines().skip(1).all(|l| l.ends_with(',')),
        "no seed value on a user's scene: {table}"
    );
    assert!(
        !table.contains(",floor,"),
        "the floor is hidden from the left camera: {table}"
    );
    // A scene named with characters a file name cannot hold still writes its figures.
    let odd = dir.join("odd-name.toml");
    std::fs::write(
        &odd,
        l_corridor(true).replace("name = \"l-corridor\"", "name = \"my scene/v2\""),
    )
    .unwrap();
    let run = smokebench(&[
        "run",
        "ch3-alignment",
        "--scenario",
        odd.to_str().unwrap(),
        "--out",
        o,
    ]);
    assert!(run.status.success(), "{}", text(&run));
    assert!(
        out.join("ch3-alignment/figure25_histograms_my_scene_v2.png")
            .is_file()
    );
    let e = smokebench(&[
        "run",
        "ch3-alignment",
        "--scenario",
        bare.to_str().unwrap(),
        "--out",
        o,
    ]);
    assert!(
        !e.status.success()
            && text(&e).contains("field own_scene.stereo: ch3-alignment needs an LWIR stereo pair")
            && text(&e).contains("stereo []"),
        "{}",
        text(&e)
    );
    let e = smokebench(&[
        "run",
        "ch3-alignment",
        "--scenario",
        sc,
        "--set",
        "own_scene.feature_size=0",
        "--out",
        o,
    ]);
    assert!(
        !e.status.success() && text(&e).contains("own_scene.feature_size"),
        "{}",
        text(&e)
    );
    // ch3-feature on the user's scene: the Hough profiles of its pair's left camera.
    let run = smokebench(&["run", "ch3-feature", "--scenario", sc, "--out", o]);
    assert!(run.status.success(), "{}", text(&run));
    let notes = read(&out.join("ch3-feature/notes.md"));
    assert!(
        notes.contains("Your scene l-corridor") && !notes.contains("seed:"),
        "{notes}"
    );
    assert!(!read(&out.join("ch3-feature/summary.csv")).contains("the bulb"));
    let e = smokebench(&["run", "sensitivity", "--quick", "--set", "a.b=1", "--out", o]);
    assert!(
        !e.status.success() && text(&e).contains("not taken"),
        "{}",
        text(&e)
    );
    assert!(!out.join("ch4-hallway").exists(), "a refused run left a result");
}

/// Property: `score` counts a map's errors exactly: a copy of truth with `n` occupied voxels
/// turned free and `m` free voxels turned occupied scores truth - n matched occupied and m
/// mismatched, truth - m matched free and n mismatched; a map on another space is refused.
#[test]
fn score_counts_known_errors_exactly() {
    use pipeline::fusion::{FusionSpace, VoxelState};
    let dir = temp_dir("score");
    let scene = dir.join("l-corridor.toml");
    std::fs::write(&scene, l_corridor(true)).unwrap();
    let scenario = scenarios::load(scene.to_str().unwrap()).unwrap();
    let origin = pipeline::Point3::new(-0.3, 0.0, 0.48);
    let space = FusionSpace::seed_levels(origin, Some((0.0, 2.4))).unwrap();
    let truth = eval::fusion_metrics::truth_states(&scenario.world.geometry, &space, origin, 12.0, true);
    let (n, m) = (7usize, 11usize);
    let (mut flipped_occ, mut flipped_free) = (0, 0);
    let mut csv = format!("{}\n", eval::score_cli::VOXELS_HEADER);
    let mut truth_counts = [0usize; 2];
    for (k, grid) in space.levels().iter().enumerate() {
        for li in 0..grid.len() {
            if space.is_covered(k, li) {
                continue;
            }
            let mut state = truth.levels[k][li];
            match state {
                VoxelState::Occupied => {
                    truth_counts[0] += 1;
                    if flipped_occ < n {
                        flipped_occ += 1;
                        state = VoxelState::Free;
                    }
                }
                VoxelState::Free => {
                    truth_counts[1] += 1;
                    if flipped_free < m {
                        flipped_free += 1;
                        state = VoxelState::Occupied;
                    }
                }
                VoxelState::Unknown => continue,
            }
            let i = grid.unlinear(li);
            let c = grid.center(i);
            csv.push_str(&format!(
                "{k},{},{},{},{:.3},{:.3},{:.3},{},0,0,{}\n",
                i[0],
                i[1],
                i[2],
                c[0],
                c[1],
                c[2],
                grid.voxel_size[0],
                state.name()
            ));
        }
    }
    let voxels = dir.join("voxels.csv");
    std::fs::write(&voxels, &csv).unwrap();
    let v = voxels.to_str().unwrap();
    let o = smokebench(&[
        "score",
        "--scenario",
        scene.to_str().unwrap(),
        "--voxels",
        v,
        "--vertical",
        "0,2.4",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let out = String::from_utf8_lossy(&o.stdout).to_string();
    let row = |state: &str| -> Vec<usize> {
        let l = out
            .lines()
            .find(|l| l.starts_with(&format!("{state}\toverall\t")))
            .unwrap();
        l.split('\t').skip(4).map(|x| x.parse().unwrap()).collect()
    };
    assert_eq!(
        row("occupied"),
        vec![truth_counts[0], truth_counts[0] - n, m],
        "{out}"
    );
    assert_eq!(
        row("free"),
        vec![truth_counts[1], truth_counts[1] - m, n],
        "{out}"
    );
    // Another space (no vertical clip) does not match the map's voxels.
    let o = smokebench(&["score", "--scenario", scene.to_str().unwrap(), "--voxels", v]);
    assert!(
        !o.status.success() && text(&o).contains("another fusion space"),
        "{}",
        text(&o)
    );
}

/// Property: the recorded-data path on a user's scene needs no hand-made transform: `render`
/// writes `sensors.toml`, `stereo --sensors --pair` undistorts and writes the cloud in the
/// world frame, `fuse` takes it; the same pair's cloud in the camera frame is refused with the
/// missing transform named and nothing written; `score` scores the fused map.
#[test]
fn recorded_data_path_with_sensors_file() {
    let dir = temp_dir("sensors");
    let scene = dir.join("l-corridor.toml");
    std::fs::write(&scene, l_corridor(true)).unwrap();
    let p = |n: &str| dir.join(n).display().to_string();
    let o = smokebench(&[
        "render",
        scene.to_str().unwrap(),
        "--undistort",
        "--out",
        &p("render"),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let sensors = read(&dir.join("render/sensors.toml"));
    assert!(
        sensors.contains("name = \"lwir_left\"") && sensors.contains("world_from_camera"),
        "{sensors}"
    );
    assert!(sensors.contains("points_in = \"world\""));
    let stereo = |extra: &[&str], out: &str| {
        let mut args = vec![
            "stereo".to_string(),
            "--left".into(),
            p("render/lwir_left_lwir_raw.pfm"),
            "--right".into(),
            p("render/lwir_right_lwir_raw.pfm"),
            "--max-disparity".into(),
            "64".into(),
            "--box".into(),
            "5".into(),
            "--cutoff".into(),
            "20".into(),
            "--fill-in".into(),
            "--out".into(),
            p(out),
        ];
        args.extend(extra.iter().map(|s| s.to_string()));
        let refs: Vec<&str> = args.iter().map(String::as_str).collect();
        smokebench(&refs)
    };
    let o = stereo(
        &["--sensors", &p("render/sensors.toml"), "--pair", "lwir"],
        "world",
    );
    assert!(o.status.success(), "{}", text(&o));
    let o = stereo(&["--baseline", "0.168", "--focal", "360"], "camera");
    assert!(o.status.success(), "{}", text(&o));
    // The pair undistorted by render, matched as a rectified pair, gives exactly the
    // disparities of the distorted pair matched with --sensors (one undistortion, one model).
    let o = smokebench(&[
        "stereo",
        "--left",
        &p("render/lwir_left_lwir_raw_undistorted.pfm"),
        "--right",
        &p("render/lwir_right_lwir_raw_undistorted.pfm"),
        "--max-disparity",
        "64",
        "--box",
        "5",
        "--cutoff",
        "20",
        "--fill-in",
        "--out",
        &p("undistorted"),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        std::fs::read(dir.join("undistorted/disparity.pfm")).unwrap()
            == std::fs::read(dir.join("world/disparity.pfm")).unwrap(),
        "undistorted disparities differ"
    );
    let fuse = |lwir: &str, out: &str| {
        smokebench(&[
            "fuse",
            "--lidar",
            &p("render/lidar_spin_lidar.ply"),
            "--lwir",
            &p(lwir),
            "--variant",
            "ds-no-separation",
            "--vertical",
            "0,2.4",
            "--out",
            &p(out),
        ])
    };
    let o = fuse("world/cloud.ply", "fused");
    assert!(o.status.success(), "{}", text(&o));
    let o = fuse("camera/cloud.ply", "refused");
    assert!(!o.status.success());
    assert!(text(&o).contains("--world-from-camera"), "{}", text(&o));
    assert!(!dir.join("refused").exists(), "a refused fuse wrote files");
    let o = smokebench(&[
        "score",
        "--scenario",
        scene.to_str().unwrap(),
        "--voxels",
        &p("fused/voxels.csv"),
        "--vertical",
        "0,2.4",
        "--out",
        &p("score"),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let scores = read(&dir.join("score/scores.csv"));
    let occupied: f64 = scores
        .lines()
        .find(|l| l.starts_with("occupied,overall,"))
        .and_then(|l| l.split(',').nth(2))
        .and_then(|v| v.parse().ok())
        .unwrap();
    assert!(occupied > 0.5, "{scores}");
}

/// Property: the built-in suites are listed; an unknown suite, a bad golden file and a bad
/// suite value are one clear error each, with no result folder left behind.
#[test]
fn suite_listing_and_bad_input() {
    let o = smokebench(&["list", "--suites"]);
    assert!(o.status.success());
    let listed = String::from_utf8_lossy(&o.stdout).to_string();
    assert!(
        listed.lines().any(|l| l.starts_with("hallway-density\t")),
        "{listed}"
    );
    assert!(
        listed.lines().any(|l| l.starts_with("saffir-density\t")),
        "{listed}"
    );
    assert!(
        listed.lines().any(|l| l.starts_with("small-scale-density\t")),
        "{listed}"
    );
    let dir = temp_dir("bad-suite");
    let out = dir.join("out");
    let o = smokebench(&["suite", "no-such-suite", "--out", out.to_str().unwrap()]);
    assert!(
        !o.status.success() && text(&o).contains("hallway-density"),
        "{}",
        text(&o)
    );
    let golden = dir.join("golden.csv");
    std::fs::write(&golden, "level,variant\n1,ds\n").unwrap();
    let o = smokebench(&[
        "suite",
        "hallway-density",
        "--quick",
        "--check",
        golden.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!o.status.success() && text(&o).contains("header"), "{}", text(&o));
    std::fs::write(dir.join("l-corridor.toml"), l_corridor(true)).unwrap();
    let suite = dir.join("bad.toml");
    std::fs::write(&suite, suite_toml().replace("[30, 3, 0.5]", "[30, 0, 0.5]")).unwrap();
    let o = smokebench(&["suite", suite.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    let t = text(&o);
    assert!(
        !o.status.success() && t.contains("visibility_m[1]") && t.contains("bad.toml"),
        "{t}"
    );
    assert!(!out.join("l-density").exists(), "a refused suite left a result");
}

/// Property: a scene time the heated surfaces cannot be recorded to (memory bounded before it
/// is allocated) is refused at once, naming the field, for `render`, a suite's `time_s` and
/// an experiment's frames; nothing is written.
#[test]
fn scene_times_beyond_the_heating_horizon_are_refused() {
    let dir = temp_dir("horizon");
    let out = dir.join("out");
    let o = out.to_str().unwrap();
    let started = std::time::Instant::now();
    let e = smokebench(&["render", "hallway-large-scale", "--time", "1e9", "--out", o]);
    assert!(
        !e.status.success() && text(&e).contains("--time") && text(&e).contains("beyond"),
        "{}",
        text(&e)
    );
    let e = smokebench(&[
        "run",
        "ch4-hallway",
        "--quick",
        "--set",
        "hallway.frames=100000",
        "--out",
        o,
    ]);
    assert!(
        !e.status.success() && text(&e).contains("hallway.frames"),
        "{}",
        text(&e)
    );
    let suite = dir.join("late.toml");
    let builtin = scenarios::builtin_data("suites/hallway-density.toml").unwrap();
    std::fs::write(&suite, builtin.replace("time_s = 120.0", "time_s = 1e8")).unwrap();
    let e = smokebench(&["suite", suite.to_str().unwrap(), "--quick", "--out", o]);
    assert!(!e.status.success() && text(&e).contains("time_s"), "{}", text(&e));
    assert!(
        started.elapsed().as_secs() < 60,
        "the refusals took {:?}",
        started.elapsed()
    );
    let left = common::files_under(&out);
    assert!(left.is_empty(), "a refused run left files: {left:?}");
}

/// Property: the slice views carry the seed's figure numbers 66-70 for the first five slice
/// frames only; a sixth frame a user asks for is drawn unnumbered instead of taking figure
/// 71's number.
#[test]
fn slice_frames_beyond_the_seeds_five_are_unnumbered() {
    let dir = temp_dir("slices");
    let out = dir.join("out");
    let o = smokebench(&[
        "run",
        "ch4-hallway",
        "--quick",
        "--set",
        "hallway.slice_frames=[5,10,15,20,25,30]",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let folder = out.join("ch4-hallway");
    for (fig, frame) in [(66, 5), (67, 10), (68, 15), (69, 20), (70, 25)] {
        assert!(
            folder
                .join(format!("figure{fig}_slices_frame{frame}.png"))
                .is_file(),
            "{fig}"
        );
    }
    assert!(folder.join("slices_frame30.png").is_file());
    assert!(!folder.join("figure71_slices_frame30.png").exists());
    std::fs::remove_dir_all(&dir).ok();
}
