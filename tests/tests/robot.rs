//! The moving robot end to end: a rapier3d drive through the hallway, the spinning LIDAR
//! sampled per beam along it, deskewing in the pipeline, and the `moving-robot` experiment's
//! run deterministic for any thread count.

use eval::experiments::ch4::{find_lidar, find_pair};
use eval::experiments::moving_robot::{SENSORS, VIEWS, run_moving};
use eval::harness::MovingHead;
use pipeline::ReturnLabel;
use pipeline::motion::{Deskew, deskew};
use scenarios::experiments::Ch4;
use sim::robot::{BaseSpec, Controller, DriveSpec, MotionLimits, drive};

/// A 4-s drive at up to 0.5 m/s down the hallway from the chapter 4 rig, from 4 s (clear air:
/// the test's smoke leaves the fire room at 55 s).
fn clear_drive(ch4: &Ch4) -> (sim::robot::DriveResult, sim::RigidTransform) {
    let lidar = find_lidar(&ch4.hallway, "lidar_spin", "test").expect("lidar_spin");
    let start = MovingHead::base_under(lidar, 0.0);
    let spec = DriveSpec {
        base: BaseSpec::default(),
        limits: MotionLimits::default(),
        controller: Controller::Velocity {
            forward_m_s: 0.5,
            yaw_rate_rad_s: 0.0,
        },
        start,
        t_start_s: 4.0,
        max_duration_s: 4.0,
        dt_s: 0.01,
        sway: None,
    };
    (drive(&ch4.hallway.world.geometry, &spec).expect("drive"), start)
}

/// The hallway's head (its spinning LIDAR and A35 pair) on the base of [`clear_drive`].
fn head<'a>(ch4: &'a Ch4, start: sim::RigidTransform) -> (MovingHead<'a>, &'a sim::lidar::Lidar) {
    let lidar = find_lidar(&ch4.hallway, "lidar_spin", "test").expect("lidar_spin");
    let pair = find_pair(&ch4.hallway, "a35", "test").expect("a35");
    (
        MovingHead::new(&ch4.hallway.world, lidar, pair, &ch4.config.lwir, 0.5, start, 3),
        lidar,
    )
}

/// Property: a cloud of a static scene from a moving robot, deskewed with the true poses, lies
/// on the scene's surfaces within the range noise (every surface return within 4 sigma + a
/// voxel-test margin of a surface), as a stationary cloud does; placed with one pose per frame
/// instead, a measurable share of returns lies off the surfaces (6% here: the test fails if
/// the deskew does nothing).
#[test]
fn deskewed_moving_cloud_lies_on_the_surfaces() {
    let ch4 = Ch4::builtin().expect("built-in ch4");
    let world = &ch4.hallway.world;
    let (d, start) = clear_drive(&ch4);
    assert_eq!(d.collisions, 0);
    let (head, lidar) = head(&ch4, start);
    let path = &d.trajectory;
    // A frame while the base cruises at 0.5 m/s (after its 1.7-s ramp).
    let (t0, duration) = (6.0, 1.0);
    let cloud = head.cloud(path, t0, duration, 1);
    let poses = path.to_pose_stream().expect("poses");
    let sigma = lidar.model.range_noise_m;
    let on_surface = |p: pipeline::Point3<f64>| {
        let h = glam::DVec3::splat(4.0 * sigma + 0.005);
        let c = glam::DVec3::from(p);
        world.geometry.box_touches_surface(c - h, c + h)
    };
    let share_on = |mode: Deskew| {
        let placed = deskew(&cloud, &poses, mode);
        let surface: Vec<_> = placed
            .cloud
            .points
            .iter()
            .filter(|p| matches!(p.label, ReturnLabel::Surface(_)) && p.range_m > 0.5)
            .collect();
        assert!(surface.len() > 10_000, "{} surface returns", surface.len());
        surface.iter().filter(|p| on_surface(p.position)).count() as f64 / surface.len() as f64
    };
    let deskewed = share_on(Deskew::PerBeam);
    let skewed = share_on(Deskew::Single(t0 + 0.5 * duration));
    assert!(
        deskewed > 0.995,
        "deskewed: {deskewed:.4} of surface returns on a surface"
    );
    // Returns shifted along the direction of travel stay on the walls, floor and ceiling that
    // run along it; those of the surfaces across it (the closet, the end wall) leave them.
    assert!(
        skewed < 0.97 && skewed < deskewed - 0.03,
        "one pose per frame: {skewed:.4} on a surface (motion distortion expected)"
    );
}

/// Property: the per-beam poses of the moving LIDAR are the trajectory's at the beam times: a
/// return's position mapped back by the pose at its `time_s` reproduces its range from the
/// emitter at that pose.
#[test]
fn returns_carry_their_beam_times() {
    let ch4 = Ch4::builtin().expect("built-in ch4");
    let (d, start) = clear_drive(&ch4);
    let (head, _) = head(&ch4, start);
    let cloud = head.cloud(&d.trajectory, 6.0, 0.1, 1);
    let (lo, hi) = cloud
        .points
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.time_s), b.max(p.time_s))
        });
    assert!(lo >= 6.0 && hi < 6.1, "beam times {lo}..{hi}");
    let o = glam::DVec3::from(cloud.origin);
    for p in cloud.points.iter().step_by(97) {
        // In the base frame the emitter is fixed, so the range is the distance to it.
        let r = (glam::DVec3::from(p.position) - o).length();
        assert!((r - p.range_m).abs() < 1e-6, "range {r} vs {}", p.range_m);
    }
}

/// Property: the whole `moving-robot` quick run (trajectory, clouds, LWIR, fusion, scores) is
/// identical with 1 and 2 threads for the same seed.
#[test]
fn moving_robot_is_deterministic_across_threads() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("pool");
        pool.install(|| {
            let mut ch4 = Ch4::builtin().expect("built-in ch4");
            ch4.set_seed(5);
            run_moving(&ch4, true, 5, None).expect("quick moving run")
        })
    };
    let (a, b) = (run(1), run(2));
    assert_eq!(a.drive, b.drive, "same trajectory");
    assert_eq!(a.points, b.points);
    assert_eq!(a.scores, b.scores, "same scores");
    assert_eq!(a.scores.len() % (VIEWS.len() * SENSORS.len()), 0);
    assert!(a.drive.finished && a.drive.collisions == 0);
}
