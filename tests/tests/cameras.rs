//! The cameras on the built-in scenes: LWIR against visual through dense smoke (chapter 2,
//! figures 9 and 11), left/right intensity misalignment and drift (section 3.2.1), saturation by
//! fire, and the files `render` writes.

use glam::DVec3;
use sim::CameraMount;
use sim::camera::{CameraKind, CameraRenderer, Microbolometer};

/// The pixel (row, column) where a camera images a world point.
fn pixel_of(mount: &CameraMount, point: DVec3) -> (usize, usize) {
    let p = mount.world_from_camera.inverse().transform_point(point);
    let (u, v) = mount.camera.project(p.into()).expect("in front of the camera");
    (u.round() as usize, v.round() as usize)
}

fn contrast(mount: &CameraMount, image: &pipeline::Image<f32>, a: DVec3, b: DVec3) -> f64 {
    let (pa, pb) = (pixel_of(mount, a), pixel_of(mount, b));
    f64::from(image.get(pa.0, pa.1)) - f64::from(image.get(pb.0, pb.1))
}

/// Property: a heated target behind the 1.3 m latex layer at its densest (below 1 m
/// visibility) keeps most of its clear LWIR contrast, while the visual contrast of a white
/// target against a black one collapses, from the physics alone.
#[test]
fn lwir_sees_through_dense_smoke_where_visual_fails() {
    let s = scenarios::load("small-scale-apparatus").unwrap();
    let thermal = s.rig.camera("flir_tau320").unwrap();
    let visual = s.rig.camera("kinect_rgb").unwrap();
    let hot = DVec3::new(0.74, 0.48, 1.81);
    let beside = DVec3::new(0.74, 0.36, 1.83);
    let (white, black) = (DVec3::new(0.61, 0.25, 1.81), DVec3::new(0.36, 0.25, 1.81));
    let (clear, dense) = (5.0, 150.0);
    let laser = &s.laser_extinction[0];
    let ratio = laser.true_ratio(&s.world.at(dense).smoke);
    let beta = laser.extinction(ratio);
    assert!(
        sim::smoke::visibility::visibility_from_extinction(beta, 2.3) < 1.0,
        "the test needs dense smoke"
    );
    let tr = CameraRenderer::new(&s.world.geometry, thermal);
    let vr = CameraRenderer::new(&s.world.geometry, visual);
    let lwir = |t| contrast(thermal, &tr.lwir_radiance(&s.world.at(t)).unwrap(), hot, beside);
    let vis = |t| contrast(visual, &vr.visual_radiance(&s.world.at(t)).unwrap(), white, black);
    let (l0, l1, v0, v1) = (lwir(clear), lwir(dense), vis(clear), vis(dense));
    assert!(l0 > 0.0 && v0 > 0.0);
    assert!(l1 / l0 > 0.6, "LWIR keeps {} of its contrast", l1 / l0);
    assert!(v1 / v0 < 0.05, "visual keeps {} of its contrast", v1 / v0);
}

const PAIR: &str = r#"name = "isothermal-room"
description = "a closed isothermal room seen by an LWIR pair"
ambient_temperature_c = 22.0

[[materials]]
name = "wall"
emissivity = 0.9
reflectivity_905 = 0.5
albedo = 0.5

[[objects]]
name = "box"
material = "wall"
shape = "cuboid"
size_m = [0.2, 8.0, 8.0]
center_m = [4.1, 0.0, 1.0]

[[stereo]]
name = "pair"
baseline_m = 0.168
right_gain_ratio = 1.0
right_offset_counts = 170.0
right_drift_counts_per_min = 6.0
[stereo.camera]
model = "a35"
width = 160
height = 128
focal_length_px = 180.0
position_m = [0.0, 0.0, 1.0]
yaw_pitch_roll_deg = [0.0, 0.0, 0.0]
drift_counts_per_min = 0.0
nuc_interval_s = 0.0
"#;

/// Property: on an isothermal scene the right camera's raw mean exceeds the left's by the
/// configured 170 counts, and the gap grows by the configured drift (6 counts/min).
#[test]
fn left_right_offset_and_drift_as_configured() {
    let dir = std::env::temp_dir().join(format!("smokebench-pair-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("pair.toml");
    std::fs::write(&file, PAIR).unwrap();
    let s = scenarios::load(file.to_str().unwrap()).unwrap_or_else(|e| panic!("{e}"));
    let pair = &s.rig.stereo[0];
    let mean_at = |mount: &CameraMount, t: f64| {
        let CameraKind::Lwir(p) = mount.params.kind else {
            panic!()
        };
        let r = CameraRenderer::new(&s.world.geometry, mount);
        let radiance = r.lwir_radiance(&s.world.at(t)).unwrap();
        let frame =
            Microbolometer::new(p, &mount.name, 160, 128, 9).expose(&radiance, t, (t as u64) + 1, true);
        frame.counts.as_slice().iter().map(|&c| f64::from(c)).sum::<f64>()
            / frame.counts.as_slice().len() as f64
    };
    let gap0 = mean_at(&pair.right, 0.0) - mean_at(&pair.left, 0.0);
    let gap600 = mean_at(&pair.right, 600.0) - mean_at(&pair.left, 600.0);
    assert!((gap0 - 170.0).abs() < 1.0, "gap {gap0}");
    assert!((gap600 - gap0 - 60.0).abs() < 1.0, "drift {}", gap600 - gap0);
    std::fs::remove_dir_all(&dir).ok();
}

/// Property: the burning crib in view of the SAFFiR A35 pair saturates pixels at 16383 while
/// the room-temperature bulkheads do not.
#[test]
fn fire_in_view_saturates() {
    let s = scenarios::load("saffir-compartment").unwrap();
    let left = s.rig.camera("lwir_left").unwrap();
    let CameraKind::Lwir(p) = left.params.kind else {
        panic!()
    };
    let r = CameraRenderer::new(&s.world.geometry, left);
    let radiance = r.lwir_radiance(&s.world.at(0.0)).unwrap();
    let frame = Microbolometer::new(p, &left.name, 320, 256, 1).expose(&radiance, 0.0, 0, true);
    let (u, v) = pixel_of(left, DVec3::new(2.744, 0.6, 0.19));
    assert_eq!(frame.counts.get(u, v), 16383);
    let saturated = frame.counts.as_slice().iter().filter(|&&c| c == 16383).count();
    assert!(
        saturated > 50 && saturated < frame.counts.as_slice().len() / 4,
        "{saturated}"
    );
}

/// Property: `render` writes raw LWIR 16-bit PNGs named with lwir and left/right, display
/// images, visual images, truth depth and disparity for the hallway's pairs.
#[test]
fn render_writes_every_camera() {
    let dir = std::env::temp_dir().join(format!("smokebench-render-{}", std::process::id()));
    let files = eval::render::render("hallway-large-scale", 300.0, 1, &dir).unwrap();
    let names: Vec<String> = files
        .iter()
        .map(|f| f.file_name().unwrap().to_string_lossy().to_string())
        .collect();
    for n in [
        "ir_left_lwir_raw.png",
        "ir_right_lwir_raw.png",
        "ir_left_lwir_display.png",
        "a35_left_lwir_raw.png",
        "a35_right_lwir_raw.pfm",
        "bumblebee2_left_visual.png",
        "ir_truth_disparity.pfm",
        "ir_left_truth_depth_mm.png",
        "lidar_spin_lidar.ply",
        "hokuyo_lidar.ply",
        "rangefinders.csv",
    ] {
        assert!(names.iter().any(|x| x == n), "{n} missing");
    }
    let raw = pipeline::io::read_gray(&dir.join("ir_left_lwir_raw.png")).unwrap();
    assert_eq!((raw.width(), raw.height()), (320, 256));
    assert!(raw.as_slice().iter().all(|&x| x <= 16383.0));
    let cloud = pipeline::io::read_lidar_ply(&dir.join("lidar_spin_lidar.ply")).unwrap();
    assert!(cloud.points.len() > 100_000);
    assert!(
        cloud
            .points
            .iter()
            .any(|p| p.label == pipeline::ReturnLabel::Smoke)
    );
    assert!((cloud.origin[2] - 0.48).abs() < 1e-9);
    let csv = std::fs::read_to_string(dir.join("rangefinders.csv")).unwrap();
    assert!(csv.starts_with("name,kind,range_m"));
    std::fs::remove_dir_all(&dir).ok();
}

/// Property: a stereo frame of the chapter 2 pair carries both raw images and the left truth,
/// whose disparity is B f / Z; the same seed and frame give the same images.
#[test]
fn stereo_frame_with_truth() {
    use sim::camera::{CameraImage, StereoRenderer};
    let s = scenarios::load("hallway-large-scale").unwrap();
    let rig = s.rig.stereo.iter().find(|r| r.name == "ir").unwrap();
    let renderer = StereoRenderer::new(&s.world.geometry, rig, 5);
    let world = s.world.at(300.0);
    let a = renderer.render(&world, 3, true);
    let b = renderer.render(&world, 3, true);
    assert_eq!(a, b);
    let (CameraImage::Lwir(l), CameraImage::Lwir(r)) = (&a.left, &a.right) else {
        panic!("LWIR pair")
    };
    assert_ne!(l.counts, r.counts);
    let (u, v) = (100, 160);
    let z = f64::from(a.truth_depth.get(u, v));
    let d = f64::from(a.truth_disparity.get(u, v));
    assert!((d - 0.15 * rig.left.camera.fx / z).abs() < 1e-3);
}
