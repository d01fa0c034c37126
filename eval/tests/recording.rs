//! MCAP recordings: written and read back with the same crates field by field, recorded
//! experiments run back through `fuse --mcap` and `stereo --mcap`, and bad recordings refused.

mod common;

use common::{files_under, smokebench, stderr, temp_dir, text};
use eval::recording::{Compression, Recorder, RecordingOptions, RecordingReader, RigRecorder, convert, ros2};
use eval::sensors_file::SensorsFile;
use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use pipeline::fusion::{EvidenceMap, FusionSpace, LevelSpec, StateMap, VoxelState};
use pipeline::stereo::{StereoCloud, StereoPoint};
use pipeline::{Image, LidarPoint, Point3, PointCloud, ReturnLabel};

fn dir(name: &str) -> std::path::PathBuf {
    temp_dir("recording", name)
}

/// Property: everything a rig recorder writes comes back from the file: every field of the
/// LIDAR points (in the LIDAR's frame, to float32), images pixel for pixel, camera models,
/// static and moving transforms, stereo points and voxel maps with their masses, at the
/// simulation clock's times. A recorder dropped before `finish` leaves no file.
#[test]
fn a_rig_recording_reads_back_field_by_field() {
    let scenario = scenarios::load("hallway-large-scale").expect("built-in scene");
    let sensors =
        SensorsFile::of(&scenario, 0.0).restricted_to(&["lidar_spin", "hokuyo"], &["a35_left", "a35_right"]);
    assert_eq!(sensors.cameras.len(), 2);
    let path = dir("fields").join("rig.mcap");
    let world_from_base = Isometry3::from_parts(
        Translation3::new(1.5, -0.25, 0.0),
        UnitQuaternion::from_euler_angles(0.0, 0.0, 0.3),
    );
    let base_from_world = Isometry3::identity();
    let mut rig = RigRecorder::new(
        Recorder::create(&RecordingOptions {
            path: path.clone(),
            compression: Compression::Lz4,
        })
        .expect("create"),
        sensors.clone(),
        Some(base_from_world),
        10.0,
    )
    .expect("rig");
    rig.base_pose(10.25, &world_from_base).expect("pose");
    // A cloud in the base frame with every field set.
    let points: Vec<LidarPoint> = (0..500)
        .map(|k| LidarPoint {
            position: Point3::new(
                1.0 + 0.01 * k as f64,
                -0.5 + 0.002 * k as f64,
                0.2 + 0.003 * k as f64,
            ),
            range_m: 0.0,
            intensity: 1000.0 + k as f32,
            echo: (k % 3) as u8,
            scan: 0,
            beam: k as u32,
            time_s: 10.0 + k as f64 * 1e-3,
            label: ReturnLabel::Unknown,
        })
        .collect();
    let cloud = PointCloud {
        points,
        origin: Point3::origin(),
    };
    rig.lidar("lidar_spin", &cloud, 10.0, None).expect("cloud");
    let counts = Image::from_vec(5, 4, (0..20).map(|v| (v * 800) as f32).collect()).expect("image");
    rig.camera_counts("a35_left", &counts, 10.5).expect("image");
    let stereo = StereoCloud {
        points: vec![StereoPoint {
            position: Point3::new(2.0, 0.1, 1.2),
            disparity: 7.5,
            cost: 42.0,
            row: 3,
            col: 9,
        }],
        origin: Point3::origin(),
    };
    rig.stereo("a35", &stereo, 10.5).expect("stereo");
    let space = FusionSpace::new(&[LevelSpec {
        voxel_size: 0.5,
        lo: Point3::origin(),
        hi: Point3::new(1.0, 1.0, 1.0),
    }])
    .expect("space");
    let mut states = StateMap::filled(&space, VoxelState::Unknown);
    states.levels[0][1] = VoxelState::Occupied;
    states.levels[0][6] = VoxelState::Free;
    let mut masses = EvidenceMap::vacuous(&space);
    masses.occupied[0][1] = 0.75;
    masses.free[0][6] = 0.5;
    rig.map("fused", &space, &states, Some(&masses), 11.0)
        .expect("map");
    let summary = rig.finish().expect("finish");
    assert_eq!(summary.messages["/lidar_spin/points"], 1);
    assert_eq!(summary.bytes, std::fs::metadata(&path).expect("file").len());

    let rec = RecordingReader::open(&path).expect("open");
    // Transforms: base_link -> each sensor as sensors.toml puts it; the base's pose on /tf.
    let tf = rec.static_transforms().expect("tf_static");
    let lidar_entry = sensors
        .lidars
        .iter()
        .find(|l| l.name == "lidar_spin")
        .expect("lidar");
    let base_from_lidar = pipeline::fusion::isometry_from_matrix(lidar_entry.world_from_lidar).expect("pose");
    let got = tf.lookup("base_link", "lidar_spin").expect("lidar frame");
    assert!((got.translation.vector - base_from_lidar.translation.vector).norm() < 1e-12);
    assert!(got.rotation.angle_to(&base_from_lidar.rotation) < 1e-12);
    assert!(tf.lookup("base_link", "a35_left_optical").is_ok());
    let poses = rec.dynamic_poses("world", "base_link").expect("tf");
    assert_eq!(poses.len(), 1);
    assert_eq!(poses[0].0, 10.25);
    assert!((poses[0].1.translation.vector - world_from_base.translation.vector).norm() < 1e-12);
    // The cloud: in the LIDAR's frame, with time (a moving base) and echo.
    let clouds = rec
        .messages::<ros2::PointCloud2>("/lidar_spin/points")
        .expect("clouds");
    assert_eq!(clouds.len(), 1);
    let (t, msg) = &clouds[0];
    assert_eq!(*t, 10.0);
    let names: Vec<&str> = msg.fields.iter().map(|f| f.name.0.as_str()).collect();
    assert_eq!(names, ["x", "y", "z", "intensity", "time", "echo"]);
    assert_eq!(msg.header.frame_id.0, "lidar_spin");
    let back = convert::cloud_of(msg, "cloud").expect("decode");
    assert_eq!(back.points.len(), cloud.points.len());
    let lidar_from_base = base_from_lidar.inverse();
    for (a, b) in cloud.points.iter().zip(&back.points) {
        let q = lidar_from_base * a.position;
        for (x, y) in q.iter().zip(b.position.iter()) {
            assert_eq!(*x as f32 as f64, *y);
        }
        assert_eq!(a.intensity, b.intensity);
        assert_eq!(a.echo, b.echo);
        assert!((a.time_s - b.time_s).abs() < 1e-6, "{} vs {}", a.time_s, b.time_s);
    }
    // The image and its camera model.
    let images = rec
        .messages::<ros2::Image>("/a35_left/image_raw")
        .expect("images");
    assert_eq!(images[0].1.encoding.0, "mono16");
    assert_eq!(images[0].1.header.frame_id.0, "a35_left_optical");
    assert_eq!(convert::image_of(&images[0].1, "image").expect("pixels"), counts);
    let info = rec
        .messages::<ros2::CameraInfo>("/a35_left/camera_info")
        .expect("info");
    let cam = sensors
        .cameras
        .iter()
        .find(|c| c.name == "a35_left")
        .expect("camera");
    assert_eq!(info[0].1, convert::camera_info(cam, 10.5, "a35_left_optical"));
    assert_eq!(info[0].1.d[..2], [cam.k1, cam.k2]);
    // The stereo cloud and the map.
    let s = rec.messages::<ros2::PointCloud2>("/a35/points").expect("stereo");
    let mut as_f32 = stereo.clone();
    as_f32.points[0].position = stereo.points[0].position.map(|v| v as f32 as f64);
    assert_eq!(
        convert::stereo_cloud_of(&s[0].1, "stereo").expect("decode"),
        as_f32
    );
    let m = rec.messages::<ros2::PointCloud2>("/map/fused").expect("map");
    assert_eq!(m[0].1.width, 2);
    let names: Vec<&str> = m[0].1.fields.iter().map(|f| f.name.0.as_str()).collect();
    assert_eq!(
        names,
        ["x", "y", "z", "size", "level", "state", "m_occupied", "m_free"]
    );
    let f32_at = |k: usize, o: usize| {
        let b = &m[0].1.data.0[k * m[0].1.point_step as usize + o..][..4];
        f32::from_le_bytes([b[0], b[1], b[2], b[3]])
    };
    let grid = &space.levels()[0];
    let c1 = grid.center(grid.unlinear(1));
    assert_eq!(
        Point3::new(f32_at(0, 0), f32_at(0, 4), f32_at(0, 8)),
        c1.map(|v| v as f32)
    );
    assert_eq!(m[0].1.data.0[17], 1, "the first voxel is occupied");
    assert_eq!(f32_at(0, 18), 0.75);
    assert_eq!(f32_at(1, 22), 0.5);

    // A recorder dropped unfinished removes its partial file and never makes the target.
    let unfinished = dir("unfinished");
    {
        let mut r = Recorder::create(&RecordingOptions {
            path: unfinished.join("x.mcap"),
            compression: Compression::Zstd,
        })
        .expect("create");
        r.write(
            "/a",
            0.0,
            &convert::image_mono8(&Image::filled(2, 2, 7u8), 0.0, "f"),
        )
        .expect("write");
    }
    assert!(
        files_under(&unfinished).is_empty(),
        "{:?}",
        files_under(&unfinished)
    );
}

/// Property: a moving robot's recording runs back through the pipeline: `fuse --mcap` places
/// each frame by /tf_static and the /tf poses (deskewing beam by beam), finds each frame's LWIR
/// cloud, and writes a frame folder per LIDAR message; `stereo --mcap` matches every recorded
/// pair with the cameras' CameraInfo and the baseline from /tf_static.
#[test]
fn recorded_runs_go_back_through_fuse_and_stereo() {
    let d = dir("runs");
    let out = d.join("results");
    let o = smokebench(&[
        "run",
        "moving-robot",
        "--quick",
        "--mcap",
        "--mcap-compression",
        "lz4",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let rec = out.join("moving-robot/recording.mcap");
    let reader = RecordingReader::open(&rec).expect("open");
    let topics: Vec<String> = reader.topics().iter().map(|t| t.topic.clone()).collect();
    for t in [
        "/tf",
        "/tf_static",
        "/lidar_spin/points",
        "/a35/points",
        "/map/fused",
        "/truth/map",
    ] {
        assert!(topics.iter().any(|x| x == t), "{t} missing from {topics:?}");
    }
    let frames = reader
        .messages::<ros2::PointCloud2>("/lidar_spin/points")
        .expect("clouds")
        .len();
    let curve = d.join("curve");
    // The curve from the stationary hallway's clear frames, as the experiment fits it.
    let hall = d.join("hall");
    let o = smokebench(&[
        "run",
        "ch4-hallway",
        "--quick",
        "--set",
        "hallway.quick_frames=10",
        "--mcap",
        "--out",
        hall.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let hall_rec = hall.join("ch4-hallway/recording.mcap");
    // The stationary hallway's maps carry their masses.
    let maps = RecordingReader::open(&hall_rec)
        .expect("open")
        .messages::<ros2::PointCloud2>("/map/fused")
        .expect("maps");
    assert_eq!(maps.len(), 2);
    let names: Vec<&str> = maps[0].1.fields.iter().map(|f| f.name.0.as_str()).collect();
    assert!(names.ends_with(&["m_occupied", "m_free"]), "{names:?}");
    let o = smokebench(&[
        "fuse",
        "--mcap",
        hall_rec.to_str().unwrap(),
        "--lidar-topic",
        "/lidar_spin/points",
        "--lwir-topic",
        "/a35/points",
        "--baseline-frames",
        "3",
        "--vertical",
        "0,2.44",
        "--out",
        curve.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let table = std::fs::read_to_string(curve.join("frames.csv")).expect("frames.csv");
    assert_eq!(table.lines().count(), 1 + 10, "{table}");
    // Frames 5 and 10 of the quick run carry a stereo pair (fuse_every = 5).
    let lwir_frames: Vec<&str> = table
        .lines()
        .skip(1)
        .filter(|l| l.split(',').nth(3) != Some("0"))
        .collect();
    assert_eq!(lwir_frames.len(), 2, "{table}");
    assert!(curve.join("frame_0004/voxels.csv").is_file());

    let fused = d.join("fused");
    let o = smokebench(&[
        "fuse",
        "--mcap",
        rec.to_str().unwrap(),
        "--lidar-topic",
        "/lidar_spin/points",
        "--lwir-topic",
        "/a35/points",
        "--curve",
        curve.join("curve.csv").to_str().unwrap(),
        "--vertical",
        "0,2.44",
        "--out",
        fused.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let table = std::fs::read_to_string(fused.join("frames.csv")).expect("frames.csv");
    assert_eq!(table.lines().count(), 1 + frames, "{table}");
    for line in table.lines().skip(1) {
        let v: Vec<f64> = line.split(',').map(|x| x.parse().expect("number")).collect();
        assert!(v[2] > 10_000.0 && v[3] > 1000.0 && v[4] > 100.0, "{line}");
    }
    let stereo = d.join("stereo");
    let o = smokebench(&[
        "stereo",
        "--mcap",
        rec.to_str().unwrap(),
        "--left-topic",
        "/a35_left/image_raw",
        "--right-topic",
        "/a35_right/image_raw",
        "--max-disparity",
        "64",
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
        "number_of_consecutive_applications=5",
        "--fill-in",
        "--out",
        stereo.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let table = std::fs::read_to_string(stereo.join("frames.csv")).expect("frames.csv");
    assert_eq!(table.lines().count(), 1 + frames, "{table}");
    // The last pair: the base has moved about 1.8 m since the recording began.
    let last = format!("frame_{:04}/cloud.ply", frames - 1);
    let cloud = pipeline::io::read_stereo_ply(&stereo.join(last)).expect("cloud");
    assert!(cloud.points.len() > 1000, "{} points", cloud.points.len());
    // In the world frame at the pose of its stamp: it lies where the experiment's own LWIR
    // cloud of that frame lies (the same images, aligned after undistortion here).
    let recorded = reader.messages::<ros2::PointCloud2>("/a35/points").expect("lwir");
    let own = convert::stereo_cloud_of(&recorded[frames - 1].1, "lwir").expect("decode");
    let centroid = |pts: &mut dyn Iterator<Item = Point3<f64>>| {
        let (mut c, mut n) = (nalgebra::Vector3::zeros(), 0.0);
        for p in pts {
            c += p.coords;
            n += 1.0;
        }
        Point3::from(c / n)
    };
    let a = centroid(&mut cloud.points.iter().map(|p| p.position));
    let b = centroid(&mut own.points.iter().map(|p| p.position));
    let gap = (a - b).norm();
    assert!(gap < 0.2, "centroids {a:?} and {b:?} are {gap} m apart");
}

/// Property: bad recordings and arguments give one clear line, a non-zero exit and no output:
/// a missing topic lists the topics there are, a topic of another type names both, a
/// truncated file names itself, `--mcap` on an experiment without frames names those with,
/// and a render with a zero step writes nothing.
#[test]
fn bad_recordings_are_refused_cleanly() {
    let d = dir("bad");
    let rec = d.join("r.mcap");
    let o = smokebench(&[
        "render",
        "hallway-large-scale",
        "--mcap",
        rec.to_str().unwrap(),
        "--from",
        "0",
        "--to",
        "0",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let fuse = |args: &[&str], out: &std::path::Path| {
        let mut all = vec!["fuse", "--mcap"];
        all.extend_from_slice(args);
        all.extend_from_slice(&["--out", out.to_str().unwrap()]);
        smokebench(&all)
    };
    let out = d.join("out1");
    let o = fuse(&[rec.to_str().unwrap(), "--lidar-topic", "/nope"], &out);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(
        e.contains("no messages on topic /nope") && e.contains("/lidar_spin/points"),
        "{e}"
    );
    assert!(!out.exists());
    let o = fuse(
        &[rec.to_str().unwrap(), "--lidar-topic", "/a35_left/image_raw"],
        &out,
    );
    let e = stderr(&o);
    assert!(
        !o.status.success() && e.contains("carries sensor_msgs/msg/Image"),
        "{e}"
    );
    assert!(!out.exists());
    // Truncated: the summary and part of the data are gone.
    let bytes = std::fs::read(&rec).expect("read");
    let cut = d.join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).expect("write");
    let o = fuse(
        &[cut.to_str().unwrap(), "--lidar-topic", "/lidar_spin/points"],
        &out,
    );
    let e = stderr(&o);
    assert!(!o.status.success() && e.contains("cut.mcap"), "{e}");
    assert!(!e.contains("panicked"), "{e}");
    assert!(!out.exists());
    // Garbage.
    let junk = d.join("junk.mcap");
    std::fs::write(&junk, b"not an mcap file at all").expect("write");
    let o = fuse(&[junk.to_str().unwrap(), "--lidar-topic", "/x"], &out);
    assert!(
        !o.status.success() && stderr(&o).contains("junk.mcap"),
        "{}",
        stderr(&o)
    );
    // --mcap where there are no frames; a zero step.
    let o = smokebench(&[
        "run",
        "ch2-small-scale",
        "--quick",
        "--mcap",
        "--out",
        d.join("r").to_str().unwrap(),
    ]);
    let e = stderr(&o);
    assert!(
        !o.status.success() && e.contains("ch4-hallway, ch4-saffir, moving-robot"),
        "{e}"
    );
    let none = d.join("none.mcap");
    let o = smokebench(&[
        "render",
        "hallway-large-scale",
        "--mcap",
        none.to_str().unwrap(),
        "--step",
        "0",
    ]);
    assert!(
        !o.status.success() && stderr(&o).contains("--step 0"),
        "{}",
        stderr(&o)
    );
    let o = smokebench(&[
        "render",
        "hallway-large-scale",
        "--mcap",
        none.to_str().unwrap(),
        "--mcap-compression",
        "gzip",
    ]);
    assert!(
        !o.status.success() && stderr(&o).contains("gzip"),
        "{}",
        stderr(&o)
    );
    assert!(!none.exists());
    assert!(
        files_under(&d)
            .iter()
            .all(|f| !f.to_string_lossy().contains("partial"))
    );
}
