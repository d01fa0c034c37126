//! `smokebench bench`: speed figures of the hot paths, measured on this machine.

use crate::EvalError;
use glam::DVec3;
use rayon::prelude::*;
use sim::camera::{CameraKind, CameraRenderer, Microbolometer};
use sim::geometry::Viewpoint;
use std::time::Instant;

/// One measured figure.
#[derive(Clone, Debug, PartialEq)]
pub struct BenchFigure {
    /// What was measured.
    pub name: String,
    /// The figure.
    pub value: f64,
    /// Its unit.
    pub unit: String,
    /// How it was measured.
    pub detail: String,
}

/// Seconds per call of `f`: after a warm-up, `trials` trials each repeat `f` for at least
/// `trial_seconds`; the median trial's time per call.
fn median_seconds(trials: usize, trial_seconds: f64, mut f: impl FnMut() -> f64) -> f64 {
    std::hint::black_box(f());
    let mut times: Vec<f64> = (0..trials.max(1))
        .map(|_| {
            let start = Instant::now();
            let mut calls = 0usize;
            while calls == 0 || start.elapsed().as_secs_f64() < trial_seconds {
                std::hint::black_box(f());
                calls += 1;
            }
            start.elapsed().as_secs_f64() / calls as f64
        })
        .collect();
    times.sort_by(f64::total_cmp);
    times[times.len() / 2]
}

/// Runs every benchmark (fewer repeats with `quick`).
pub fn run(quick: bool) -> Result<Vec<BenchFigure>, EvalError> {
    let (trials, trial_seconds) = if quick { (3, 0.1) } else { (9, 0.3) };
    let scenario = scenarios::load("hallway-large-scale")?;
    let Some(mount) = scenario.rig.main() else {
        return Err(EvalError::Builtin(
            "hallway-large-scale has no main camera".into(),
        ));
    };
    let camera = mount.camera;
    let origin = mount.origin_in_world();
    let rays: Vec<DVec3> = (0..camera.height)
        .flat_map(|u| (0..camera.width).map(move |v| (u, v)))
        .map(|(u, v)| {
            mount
                .world_from_camera
                .transform_vector(DVec3::from(camera.ray_in_camera(u as f64, v as f64)).normalize())
        })
        .collect();
    let n = rays.len() as f64;
    let width = camera.width;
    let geometry = &scenario.world.geometry;
    let threads = rayon::current_num_threads();
    let per_frame = format!(
        "{}x{} primary rays of {} in hallway-large-scale, rayon over rows, {threads} threads, median of {trials} trials",
        camera.width, camera.height, mount.name
    );

    let hit = median_seconds(trials, trial_seconds, || {
        rays.par_chunks(width)
            .map(|row| {
                row.iter()
                    .map(|d| {
                        geometry
                            .closest_hit(origin, *d, 100.0)
                            .map_or(0.0, |h| h.distance + h.normal_in_world.x)
                    })
                    .sum::<f64>()
            })
            .sum()
    });
    // The light buffer path cameras use, built anew for every frame (its build is timed).
    let view_hit = median_seconds(trials, trial_seconds, || {
        let view = Viewpoint::new(geometry, origin);
        rays.par_chunks(width)
            .map(|row| {
                row.iter()
                    .map(|d| {
                        view.closest_hit(*d, 100.0)
                            .map_or(0.0, |h| h.distance + h.normal_in_world.x)
                    })
                    .sum::<f64>()
            })
            .sum()
    });
    let view = Viewpoint::new(geometry, origin);
    let view_reused = median_seconds(trials, trial_seconds, || {
        rays.par_chunks(width)
            .map(|row| {
                row.iter()
                    .map(|d| {
                        view.closest_hit(*d, 100.0)
                            .map_or(0.0, |h| h.distance + h.normal_in_world.x)
                    })
                    .sum::<f64>()
            })
            .sum()
    });
    let build = median_seconds(trials, trial_seconds, || {
        Viewpoint::new(geometry, origin).origin().x
    });
    // Dense smoke: 5 minutes into the latex test, the layer is at its thickest. The scenario's
    // smoke is turbulent; its laminar mean is timed beside it.
    let world = scenario.world.at(300.0);
    let laminar = scenario.world.smoke.field.at(300.0);
    let k_lwir = world
        .smoke
        .optics
        .band_mass_extinction(sim::radiometry::Band::TAU_A35, world.ambient_k);
    let depth_through = |state: &dyn sim::SmokeState, light_buffer: bool| {
        median_seconds(trials, trial_seconds, || {
            let view = Viewpoint::new(geometry, origin);
            rays.par_chunks(width)
                .map(|row| {
                    row.iter()
                        .map(|d| {
                            let hit = if light_buffer {
                                view.closest_hit(*d, 100.0)
                            } else {
                                geometry.closest_hit(origin, *d, 100.0)
                            };
                            match hit {
                                Some(h) => k_lwir * state.mass_path(origin, h.point_in_world),
                                None => 0.0,
                            }
                        })
                        .sum::<f64>()
                })
                .sum()
        })
    };
    let with_smoke = depth_through(laminar.as_ref(), true);
    let bvh_smoke = depth_through(laminar.as_ref(), false);
    let turbulent = depth_through(world.smoke.state.as_ref(), true);
    let turbulence_voxel_mm = scenario
        .world
        .smoke
        .structure
        .as_ref()
        .map_or(0.0, |t| t.voxel_m() * 1000.0);
    // An A35 stereo pair of the hallway in dense smoke, noise and distortion included: the
    // cameras and their light buffers are prepared once (fixed mount), each pair renders both
    // radiance images (with lens blur) and exposes both microbolometers.
    let Some(pair) = scenario.rig.stereo.iter().find(|s| s.name == "a35") else {
        return Err(EvalError::Builtin("hallway-large-scale has no a35 pair".into()));
    };
    let left = CameraRenderer::new(geometry, &pair.left);
    let right = CameraRenderer::new(geometry, &pair.right);
    let bolometer = |m: &sim::CameraMount| match m.params.kind {
        CameraKind::Lwir(p) => Ok(Microbolometer::new(
            p,
            &m.name,
            m.camera.width,
            m.camera.height,
            1,
        )),
        CameraKind::Visual(_) | CameraKind::Depth(_) => {
            Err(EvalError::Builtin("the a35 pair is not LWIR".into()))
        }
    };
    let (bl, br) = (bolometer(&pair.left)?, bolometer(&pair.right)?);
    let mut frame = 0u64;
    let pair_seconds = median_seconds(trials, trial_seconds, || {
        frame += 1;
        let (ll, rr) = rayon::join(|| left.lwir_radiance(&world), || right.lwir_radiance(&world));
        let (Some(ll), Some(rr)) = (ll, rr) else {
            return 0.0;
        };
        let a = bl.expose(&ll, 300.0, frame, true);
        let b = br.expose(&rr, 300.0, frame, true);
        f64::from(a.counts.get(0, 0)) + f64::from(b.counts.get(0, 0))
    });
    // The SAFFiR pair with the crib's flame in view (volumetric, flickering), heated steel.
    let saffir = scenarios::load("saffir-compartment")?;
    let Some(saffir_pair) = saffir.rig.stereo.iter().find(|s| s.name == "lwir") else {
        return Err(EvalError::Builtin("saffir-compartment has no lwir pair".into()));
    };
    let (sl, sr) = (
        CameraRenderer::new(&saffir.world.geometry, &saffir_pair.left),
        CameraRenderer::new(&saffir.world.geometry, &saffir_pair.right),
    );
    let (sbl, sbr) = (bolometer(&saffir_pair.left)?, bolometer(&saffir_pair.right)?);
    let mut saffir_frame = 0u64;
    let flame_pair_seconds = median_seconds(trials, trial_seconds, || {
        saffir_frame += 1;
        // Successive frames at 10 Hz: the flame flickers between them.
        let world = saffir.world.at(300.0 + 0.1 * saffir_frame as f64);
        let (ll, rr) = rayon::join(|| sl.lwir_radiance(&world), || sr.lwir_radiance(&world));
        let (Some(ll), Some(rr)) = (ll, rr) else {
            return 0.0;
        };
        let a = sbl.expose(&ll, world.t, saffir_frame, true);
        let b = sbr.expose(&rr, world.t, saffir_frame, true);
        f64::from(a.counts.get(0, 0)) + f64::from(b.counts.get(0, 0))
    });
    // The surfaces' heating over the 605-s hallway test (121 frames of 5 s), from scratch.
    let Some(heating) = scenario.world.heating.as_ref() else {
        return Err(EvalError::Builtin(
            "hallway-large-scale has no surfaces that heat".into(),
        ));
    };
    let patches = heating.patches().len();
    let heating_seconds = median_seconds(trials.min(5), 0.0, || {
        heating.reset();
        heating.history_until(&scenario.world, 605.0).end_s()
    });
    // One 5-s cloud of the spinning UTM-30LX-EW in dense smoke, waveforms and echoes included.
    let Some(lidar) = scenario.rig.lidars.iter().find(|l| l.name == "lidar_spin") else {
        return Err(EvalError::Builtin("hallway-large-scale has no lidar_spin".into()));
    };
    let mut beams = 0usize;
    let sub_rays = lidar.model.sub_rays;
    let cloud_seconds = median_seconds(trials.min(5), trial_seconds, || {
        let cloud = lidar.cloud(&scenario.world, 300.0, 5.0, 0, 1);
        beams = (5.0 * lidar.model.scan_hz) as usize * lidar.model.azimuths().len();
        cloud.points.len() as f64
    });
    // The same LIDAR on a base driving down the hallway at 0.5 m/s: every beam from its own
    // pose (BVH casts from arbitrary origins instead of a light buffer), 1-s cloud.
    let start_pose = crate::harness::MovingHead::base_under(lidar, 0.0);
    let base_from_lidar = start_pose.inverse() * lidar.world_from_lidar;
    let path = sim::robot::Trajectory {
        samples: (0..=200)
            .map(|k| {
                let t = 300.0 + 0.01 * k as f64;
                let ahead =
                    sim::RigidTransform::from_translation(DVec3::new(0.5 * 0.01 * k as f64, 0.0, 0.0));
                (t, ahead * start_pose)
            })
            .collect(),
    };
    let world_from_base = |t: f64| path.world_from_base(t);
    let moving_seconds = median_seconds(trials.min(5), trial_seconds, || {
        let cloud = lidar.cloud_moving(
            &scenario.world,
            &world_from_base,
            base_from_lidar,
            300.0,
            1.0,
            0,
            1,
        );
        cloud.points.len() as f64
    });
    // The LWIR pipeline on that pair (raw 14-bit frames of the A35 pair in dense smoke).
    let (ll, rr) = (left.lwir_radiance(&world), right.lwir_radiance(&world));
    let (Some(ll), Some(rr)) = (ll, rr) else {
        return Err(EvalError::Builtin("the a35 pair is not LWIR".into()));
    };
    let (raw_l, raw_r) = (
        bl.expose(&ll, 300.0, 1, true).values(),
        br.expose(&rr, 300.0, 1, true).values(),
    );
    let sad = pipeline::stereo::BiSad {
        box_size: 5,
        min_disparity: 0,
        max_disparity: 64,
        match_quality_cutoff: 20.0,
        lr_tolerance: 1,
    };
    let (gl, gr) = (
        pipeline::stereo::sobel_magnitude(&raw_l),
        pipeline::stereo::sobel_magnitude(&raw_r),
    );
    let sad_ms = 1e3
        * median_seconds(trials, trial_seconds, || {
            sad.compute(&gl, &gr).map_or(0.0, |d| d.valid_count() as f64)
        });
    let sad11_ms = 1e3
        * median_seconds(trials, trial_seconds, || {
            pipeline::stereo::BiSad { box_size: 11, ..sad }
                .compute(&gl, &gr)
                .map_or(0.0, |d| d.valid_count() as f64)
        });
    let wiener = pipeline::filter::build(
        "StereoWienF",
        &[
            ("box_size".into(), "3".into()),
            ("noise_level".into(), "256".into()),
        ],
    )?;
    let wiener_ms = 1e3
        * median_seconds(trials, trial_seconds, || {
            wiener.apply(&[&raw_l]).map_or(0.0, |i| f64::from(i.get(0, 0)))
        });
    let wfc = pipeline::filter::build(
        "StereoWienFC",
        &[
            ("box_size".into(), "3".into()),
            ("noise_level".into(), "256".into()),
            ("number_of_consecutive_applications".into(), "9".into()),
        ],
    )?;
    let wfc_ms = 1e3
        * median_seconds(trials, trial_seconds, || {
            wfc.apply(&[&raw_l]).map_or(0.0, |i| f64::from(i.get(0, 0)))
        });
    let nlm = pipeline::filter::build(
        "StereoNLMeans",
        &[
            ("box_size".into(), "3".into()),
            ("search_area_box_size".into(), "5".into()),
            ("h_parameter".into(), "11".into()),
        ],
    )?;
    let nlm_ms = 1e3
        * median_seconds(trials.min(5), trial_seconds, || {
            nlm.apply(&[&raw_l]).map_or(0.0, |i| f64::from(i.get(0, 0)))
        });
    // Chapter 4 LWIR preprocessing: align, undistort, WienerFC (boundary settings of table 19:
    // box 3, noise 32, 5 passes), Sobel, bi-SAD, fill-in, cloud.
    let (map_l, map_r) = (
        pipeline::calibration::undistort_map(&pair.left.camera_model()),
        pipeline::calibration::undistort_map(&pair.right.camera_model()),
    );
    let ch4_filter = pipeline::filter::build(
        "StereoWienFC",
        &[
            ("box_size".into(), "3".into()),
            ("noise_level".into(), "32".into()),
            ("number_of_consecutive_applications".into(), "5".into()),
        ],
    )?;
    let preprocess_s = median_seconds(trials, trial_seconds, || {
        let run = || -> Result<usize, pipeline::PipelineError> {
            let aligned = pipeline::alignment::align(
                &raw_l,
                &raw_r,
                pipeline::alignment::AlignMethod::Offset,
                &Default::default(),
            )?;
            let (ul, ur) = rayon::join(|| map_l.apply(&raw_l, 0.0), || map_r.apply(&aligned.right, 0.0));
            let (fl, fr, _) = pipeline::filter::apply_to_pair(ch4_filter.as_ref(), &[&ul], &[&ur])?;
            let (sl, sr) = rayon::join(
                || pipeline::stereo::sobel_magnitude(&fl),
                || pipeline::stereo::sobel_magnitude(&fr),
            );
            let d = sad.compute(&sl, &sr)?;
            let filled = pipeline::stereo::fill_in_diamond(&d.disparity, 2, 0.5)?;
            let cloud = pipeline::stereo::disparity_to_cloud(
                &filled,
                &d.cost,
                &pair.left.camera,
                pair.baseline_m,
                &nalgebra::Isometry3::identity(),
            );
            Ok(cloud.points.len())
        };
        run().map_or(0.0, |n| n as f64)
    });
    // One fusion frame (section 4.2): the dense-smoke 5-s cloud separated with a curve fitted
    // to the clear cloud, the LWIR cloud of the preprocessing above, three levels, both sensor
    // models, Dempster, thresholds, and the metrics against exact voxel truth.
    let clear = lidar.cloud(&scenario.world, 0.0, 5.0, 0, 1);
    let smoky = lidar.cloud(&scenario.world, 300.0, 5.0, 0, 1);
    let curve = pipeline::fusion::ThresholdCurve::fit(&clear, &Default::default())?;
    let stereo = {
        let aligned = pipeline::alignment::align(
            &raw_l,
            &raw_r,
            pipeline::alignment::AlignMethod::Offset,
            &Default::default(),
        )?;
        let (ul, ur) = (map_l.apply(&raw_l, 0.0), map_r.apply(&aligned.right, 0.0));
        let (fl, fr, _) = pipeline::filter::apply_to_pair(ch4_filter.as_ref(), &[&ul], &[&ur])?;
        let d = sad.compute(
            &pipeline::stereo::sobel_magnitude(&fl),
            &pipeline::stereo::sobel_magnitude(&fr),
        )?;
        let filled = pipeline::stereo::fill_in_diamond(&d.disparity, 2, 0.5)?;
        pipeline::stereo::disparity_to_cloud(
            &filled,
            &d.cost,
            &pair.left.camera,
            pair.baseline_m,
            &pair.left.world_from_camera.to_isometry(),
        )
    };
    let lidar_origin = smoky.origin;
    let space = pipeline::fusion::FusionSpace::seed_levels(lidar_origin, Some((0.0, 2.44)))?;
    let truth =
        crate::fusion_metrics::truth_states(&scenario.world.geometry, &space, lidar_origin, 30.0, true);
    let fusion = pipeline::fusion::Fusion::new(space);
    let mut visits = 0u64;
    let fusion_s = median_seconds(trials.min(5), trial_seconds, || {
        let sep = pipeline::fusion::separate(&smoky, &Default::default(), &curve);
        let frame = pipeline::fusion::Frame {
            lidar_origin,
            low: sep.low_points(&smoky),
            high: sep.high_points(&smoky),
            lwir: Some(stereo.clone()),
            ..Default::default()
        };
        let ff = pipeline::fusion::FrameFusion::new(&fusion, &frame);
        let Ok(fused) = ff.fuse(pipeline::fusion::Variant::Ds, &mut None) else {
            return 0.0;
        };
        visits = ff.lidar().1.voxel_visits + ff.lwir().1.voxel_visits;
        let mut acc = 0.0;
        for state in [
            pipeline::fusion::VoxelState::Occupied,
            pipeline::fusion::VoxelState::Free,
        ] {
            acc += crate::fusion_metrics::score(
                &fusion.space,
                &fused.states,
                &truth,
                state,
                crate::fusion_metrics::Region::Overall,
            )
            .accuracy;
        }
        acc
    });
    // One chapter 4 frame into an MCAP recording (zstd): the dense-smoke 5-s cloud, the A35
    // pair's raw counts with their camera models, the stereo cloud; written and finished.
    let record_path = std::env::temp_dir().join(format!("smokebench-bench-{}.mcap", std::process::id()));
    let sensors = crate::sensors_file::SensorsFile::of(&scenario, 300.0);
    let mut record_bytes = 0u64;
    let record_s = median_seconds(trials.min(5), trial_seconds, || {
        let run = || -> Result<u64, EvalError> {
            let options = crate::recording::RecordingOptions {
                path: record_path.clone(),
                compression: crate::recording::Compression::Zstd,
            };
            let recorder = crate::recording::Recorder::create(&options)?;
            let mut rig = crate::recording::RigRecorder::new(recorder, sensors.clone(), None, 300.0)?;
            rig.lidar(
                &lidar.name,
                &smoky,
                300.0,
                crate::recording::beams_per_layer(&lidar.model),
            )?;
            rig.camera_counts("a35_left", &raw_l, 302.5)?;
            rig.camera_counts("a35_right", &raw_r, 302.5)?;
            rig.stereo("a35", &stereo, 302.5)?;
            Ok(rig.finish()?.bytes)
        };
        record_bytes = run().unwrap_or(0);
        record_bytes as f64
    });
    let _ = std::fs::remove_file(&record_path);
    let smoke_detail = format!(
        "{per_frame}; plus the exact optical depth camera-to-hit of the laminar two-zone layer (8-14 um band mean), t = 300 s"
    );
    // The whole default ch4-hallway experiment (simulation, pipeline, scoring, figures), once:
    // it takes tens of seconds. Its stage times go to stderr.
    let (scale, scale_name) = if quick {
        (crate::experiments::Scale::Quick, "--quick (30 frames)")
    } else {
        (
            crate::experiments::Scale::Default,
            "default (121 frames, 605 s of sensor time)",
        )
    };
    let dir = std::env::temp_dir().join(format!("smokebench-bench-{}", std::process::id()));
    let start = Instant::now();
    let ran = crate::experiments::run_into(
        &crate::experiments::Ch4HallwayExperiment,
        &dir,
        &crate::experiments::RunOptions {
            scale,
            ..Default::default()
        },
    );
    let hallway_s = start.elapsed().as_secs_f64();
    let _ = std::fs::remove_dir_all(&dir);
    ran?;
    // The whole moving-robot experiment, once.
    let start = Instant::now();
    let ran = crate::experiments::run_into(
        &crate::experiments::MovingRobotExperiment,
        &dir,
        &crate::experiments::RunOptions {
            scale,
            ..Default::default()
        },
    );
    let moving_s = start.elapsed().as_secs_f64();
    let _ = std::fs::remove_dir_all(&dir);
    ran?;
    // The built-in hallway density suite (a clear frame and 5 levels, 4 variants), once.
    let suite_dir = std::env::temp_dir().join(format!("smokebench-bench-suite-{}", std::process::id()));
    let Some((_, suite_text)) = crate::suite::builtin_suites()
        .into_iter()
        .find(|(n, _)| *n == "hallway-density")
    else {
        return Err(EvalError::Builtin("no built-in suite hallway-density".into()));
    };
    let suite = crate::suite::Suite::parse(suite_text, "suites/hallway-density.toml", None)?;
    let start = Instant::now();
    let ran = crate::suite::run_into(
        &suite,
        suite_text,
        &crate::suite::SuiteOptions {
            quick,
            seed: 1,
            shard: None,
        },
        &suite_dir,
    );
    let suite_s = start.elapsed().as_secs_f64();
    let _ = std::fs::remove_dir_all(&suite_dir);
    ran?;
    Ok(vec![
        BenchFigure {
            name: "hallway-density suite".into(),
            value: suite_s,
            unit: "s".into(),
            detail: format!(
                "clear frame + {} levels x {} variants, {} clouds, files written; one run, {threads} threads",
                suite.levels.len(),
                suite.variants.len(),
                if quick { "2-s (--quick)" } else { "5-s" }
            ),
        },
        BenchFigure {
            name: "ch4-hallway run".into(),
            value: hallway_s,
            unit: "s".into(),
            detail: format!("{scale_name}, simulation included, figures and files written; one run, {threads} threads; stage times on stderr"),
        },
        BenchFigure {
            name: "moving-robot run".into(),
            value: moving_s,
            unit: "s".into(),
            detail: format!(
                "{}, drive, clouds per beam, LWIR pairs, 4 views x 2 maps accumulated, figures and files written; one run, {threads} threads",
                if quick { "--quick (1.5 m)" } else { "default (8.2 m, 22 frames)" }
            ),
        },
        BenchFigure {
            name: "closest hit, light buffer (cameras)".into(),
            value: n / view_hit / 1e6,
            unit: "Mrays/s".into(),
            detail: format!("{per_frame}; Viewpoint built per frame, included"),
        },
        BenchFigure {
            name: "closest hit, light buffer reused".into(),
            value: n / view_reused / 1e6,
            unit: "Mrays/s".into(),
            detail: format!("{per_frame}; one Viewpoint for every frame of a fixed camera"),
        },
        BenchFigure {
            name: "closest hit + optical depth, light buffer".into(),
            value: n / with_smoke / 1e6,
            unit: "Mrays/s".into(),
            detail: smoke_detail.clone(),
        },
        BenchFigure {
            name: "closest hit + turbulent optical depth, light buffer".into(),
            value: n / turbulent / 1e6,
            unit: "Mrays/s".into(),
            detail: format!(
                "{per_frame}; plus the exact optical depth camera-to-hit through the turbulent layer (voxel pieces of {turbulence_voxel_mm:.0} mm, wavy interface), t = 300 s"
            ),
        },
        BenchFigure {
            name: "closest hit, BVH (any origin)".into(),
            value: n / hit / 1e6,
            unit: "Mrays/s".into(),
            detail: per_frame.clone(),
        },
        BenchFigure {
            name: "closest hit + optical depth, BVH".into(),
            value: n / bvh_smoke / 1e6,
            unit: "Mrays/s".into(),
            detail: smoke_detail,
        },
        BenchFigure {
            name: "A35 stereo pair, dense smoke".into(),
            value: 1.0 / pair_seconds,
            unit: "pairs/s".into(),
            detail: format!(
                "hallway-large-scale a35 pair at t = 300 s: LWIR transfer with path emission, distortion, blur, FPN, NETD noise, 14-bit; {threads} threads, median of {trials} trials"
            ),
        },
        BenchFigure {
            name: "A35 stereo pair, SAFFiR crib flame".into(),
            value: 1.0 / flame_pair_seconds,
            unit: "pairs/s".into(),
            detail: format!(
                "saffir-compartment lwir pair from t = 300 s at 10 Hz: volumetric flickering flame (0.575 m, 350 kW) in view, wood smoke layer, heated steel; {threads} threads, median of {trials} trials"
            ),
        },
        BenchFigure {
            name: "surface heating, hallway 605 s".into(),
            value: heating_seconds,
            unit: "s".into(),
            detail: format!(
                "hallway-large-scale from rest: {patches} patches, 1-D implicit conduction every 1 s, hemisphere radiation (16 rays) through the smoke every 10 s, rays cast once; {threads} threads"
            ),
        },
        BenchFigure {
            name: "spinning LIDAR 5-s cloud, dense smoke".into(),
            value: cloud_seconds,
            unit: "s".into(),
            detail: format!(
                "{beams} beams ({:.2} M beams/s) of {sub_rays} sub-rays each over the footprint: waveform with smoke backscatter, up to 3 echoes, noise; hallway-large-scale t = 300 s, {threads} threads",
                beams as f64 / cloud_seconds / 1e6
            ),
        },
        BenchFigure {
            name: "spinning LIDAR 1-s cloud, moving base, dense smoke".into(),
            value: moving_seconds,
            unit: "s".into(),
            detail: format!(
                "the same LIDAR on a base at 0.5 m/s: each of {} beams ({:.2} M beams/s) cast from its own pose through the BVH; {threads} threads",
                beams / 5,
                (beams / 5) as f64 / moving_seconds / 1e6
            ),
        },
        BenchFigure {
            name: "bi-directional SAD, box 5".into(),
            value: sad_ms,
            unit: "ms".into(),
            detail: format!(
                "320x256 Sobel pair of the A35 frames, disparities 0-64, both directions, cutoff and consistency; box 11: {sad11_ms:.2} ms; {threads} threads, {} kernels ({} picks)",
                pipeline::simd_backend().unwrap_or("?"),
                pipeline::SIMD_ENV
            ),
        },
        BenchFigure {
            name: "StereoWienF (3, 256)".into(),
            value: wiener_ms,
            unit: "ms".into(),
            detail: "one 320x256 image".into(),
        },
        BenchFigure {
            name: "StereoWienFC (3, 256, 9 passes)".into(),
            value: wfc_ms,
            unit: "ms".into(),
            detail: "one 320x256 image".into(),
        },
        BenchFigure {
            name: "StereoNLMeans (3, 5, 11)".into(),
            value: nlm_ms,
            unit: "ms".into(),
            detail: "one 320x256 image".into(),
        },
        BenchFigure {
            name: "chapter 4 LWIR preprocessing".into(),
            value: 1.0 / preprocess_s,
            unit: "pairs/s".into(),
            detail: "align, undistort, WienerFC (3, 32, 5), Sobel, bi-SAD (5, 0-64), fill-in, cloud of the A35 pair".into(),
        },
        BenchFigure {
            name: "fusion frame (ds)".into(),
            value: fusion_s * 1e3,
            unit: "ms".into(),
            detail: format!(
                "{} LIDAR points + {} LWIR points, 3 levels ({} voxels): separation, both sensor models, Dempster, thresholds, metrics; {:.0} M ray-voxel updates/s",
                smoky.points.len(),
                stereo.points.len(),
                fusion.space.voxel_count(),
                visits as f64 / fusion_s / 1e6
            ),
        },
        BenchFigure {
            name: "MCAP recording of a chapter 4 frame".into(),
            value: record_s * 1e3,
            unit: "ms".into(),
            detail: format!(
                "{} LIDAR points (PointCloud2), the A35 pair (mono16 + CameraInfo), {} stereo points, /tf_static: \
                 CDR-encoded, zstd chunks, summary, file closed; {:.1} MB on disk ({:.0} MB/s)",
                smoky.points.len(),
                stereo.points.len(),
                record_bytes as f64 / 1e6,
                record_bytes as f64 / 1e6 / record_s
            ),
        },
        BenchFigure {
            name: "light buffer build".into(),
            value: build * 1e3,
            unit: "ms".into(),
            detail: "one Viewpoint of hallway-large-scale from the camera, single thread".into(),
        },
    ])
}
