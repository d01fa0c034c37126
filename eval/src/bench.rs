//! `smokebench bench`: speed figures of the hot paths, measured on this machine.
//!
//! [`BENCHMARKS`] is the table of named benchmarks, each a function of one shared [`Setup`]
//! (the hallway-large-scale scene with its camera rays, and the A35 frames, clouds and stereo
//! cloud of its dense smoke at t = 300 s, made once and only when a benchmark needs them).

use crate::EvalError;
use glam::DVec3;
use pipeline::filter::{NlMeans, Wiener, WienerConsecutive};
use pipeline::{Image, PointCloud, StereoFilter};
use rayon::prelude::*;
use sim::camera::{CameraKind, CameraRenderer, Microbolometer};
use sim::geometry::Viewpoint;
use std::cell::OnceCell;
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

impl BenchFigure {
    fn new(name: &str, value: f64, unit: &str, detail: impl Into<String>) -> Self {
        Self {
            name: name.into(),
            value,
            unit: unit.into(),
            detail: detail.into(),
        }
    }
}

/// One named benchmark: the figures it measures on the shared setup.
#[derive(Clone, Copy)]
pub struct Benchmark {
    /// Its name.
    pub name: &'static str,
    /// Measures its figures.
    pub measure: fn(&Setup) -> Result<Vec<BenchFigure>, EvalError>,
}

/// Every benchmark of `smokebench bench`, in the order they run and print.
pub const BENCHMARKS: &[Benchmark] = &[
    Benchmark {
        name: "ray casting",
        measure: ray_casting,
    },
    Benchmark {
        name: "LWIR pairs",
        measure: lwir_pairs,
    },
    Benchmark {
        name: "surface heating",
        measure: surface_heating,
    },
    Benchmark {
        name: "LIDAR clouds",
        measure: lidar_clouds,
    },
    Benchmark {
        name: "stereo and filters",
        measure: stereo_and_filters,
    },
    Benchmark {
        name: "fusion frame",
        measure: fusion_frame,
    },
    Benchmark {
        name: "recording",
        measure: recording,
    },
    Benchmark {
        name: "whole runs",
        measure: whole_runs,
    },
];

/// Runs the benchmarks named in `only` (every one when it is empty), in [`BENCHMARKS`]' order,
/// with fewer repeats with `quick`. A name that is not a benchmark's is refused, listing the
/// names, before anything is measured.
pub fn run(quick: bool, only: &[String]) -> Result<Vec<BenchFigure>, EvalError> {
    if let Some(unknown) = only
        .iter()
        .find(|n| !BENCHMARKS.iter().any(|b| b.name == n.as_str()))
    {
        let names: Vec<String> = BENCHMARKS.iter().map(|b| format!("\"{}\"", b.name)).collect();
        return Err(EvalError::Usage(format!(
            "--only: no benchmark is named \"{unknown}\"; the benchmarks are {}",
            names.join(", ")
        )));
    }
    let setup = Setup::new(quick)?;
    let mut figures = Vec::new();
    for b in BENCHMARKS
        .iter()
        .filter(|b| only.is_empty() || only.iter().any(|n| n == b.name))
    {
        figures.extend((b.measure)(&setup)?);
    }
    Ok(figures)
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

/// What the benchmarks share: the scene, the main camera's rays and, made on first use, the
/// A35 frames and the LIDAR clouds of dense smoke.
pub struct Setup {
    quick: bool,
    trials: usize,
    trial_seconds: f64,
    threads: usize,
    scenario: scenarios::Scenario,
    /// The main camera's primary rays in the world frame, row by row.
    rays_in_world: Vec<DVec3>,
    origin: DVec3,
    width: usize,
    per_frame: String,
    a35_raw: OnceCell<(Image<f32>, Image<f32>)>,
    clouds: OnceCell<(PointCloud, PointCloud)>,
    stereo_cloud: OnceCell<pipeline::stereo::StereoCloud>,
}

/// Dense smoke: 5 minutes into the latex test, the layer is at its thickest.
const DENSE_S: f64 = 300.0;

/// The chapter 4 bi-SAD settings (box 5, disparities 0-64).
const SAD: pipeline::stereo::BiSad = pipeline::stereo::BiSad {
    box_size: 5,
    min_disparity: 0,
    max_disparity: 64,
    match_quality_cutoff: 20.0,
    lr_tolerance: 1,
};

/// Chapter 4's LWIR filter: WienerFC with table 19's boundary settings (box 3, noise 32, 5
/// passes).
const CH4_FILTER: WienerConsecutive = WienerConsecutive {
    pass: Wiener {
        box_size: 3,
        noise_level: Some(32.0),
    },
    number_of_consecutive_applications: 5,
};

impl Setup {
    /// Loads hallway-large-scale and casts its main camera's rays (fewer repeats with `quick`).
    pub fn new(quick: bool) -> Result<Self, EvalError> {
        let (trials, trial_seconds) = if quick { (3, 0.1) } else { (9, 0.3) };
        let scenario = scenarios::load("hallway-large-scale")?;
        let Some(mount) = scenario.rig.main() else {
            return Err(EvalError::Builtin(
                "hallway-large-scale has no main camera".into(),
            ));
        };
        let camera = mount.camera;
        let origin = mount.origin_in_world();
        let rays_in_world: Vec<DVec3> = (0..camera.height)
            .flat_map(|u| (0..camera.width).map(move |v| (u, v)))
            .map(|(u, v)| {
                mount
                    .world_from_camera
                    .transform_vector(DVec3::from(camera.ray_in_camera(u as f64, v as f64)).normalize())
            })
            .collect();
        let threads = rayon::current_num_threads();
        let per_frame = format!(
            "{}x{} primary rays of {} in hallway-large-scale, rayon over rows, {threads} threads, median of {trials} trials",
            camera.width, camera.height, mount.name
        );
        let width = camera.width;
        Ok(Self {
            quick,
            trials,
            trial_seconds,
            threads,
            scenario,
            rays_in_world,
            origin,
            width,
            per_frame,
            a35_raw: OnceCell::new(),
            clouds: OnceCell::new(),
            stereo_cloud: OnceCell::new(),
        })
    }

    /// Seconds per call of `f`, with this run's trials.
    fn median(&self, f: impl FnMut() -> f64) -> f64 {
        median_seconds(self.trials, self.trial_seconds, f)
    }

    /// Seconds per call of `f`, with at most 5 trials (for the slow calls).
    fn median_of_few(&self, f: impl FnMut() -> f64) -> f64 {
        median_seconds(self.trials.min(5), self.trial_seconds, f)
    }

    /// Sums `per_ray` over the main camera's rays, rayon over rows.
    fn over_rays(&self, per_ray: impl Fn(DVec3) -> f64 + Sync) -> f64 {
        self.rays_in_world
            .par_chunks(self.width)
            .map(|row| row.iter().map(|d| per_ray(*d)).sum::<f64>())
            .sum()
    }

    fn a35(&self) -> Result<&sim::StereoRig, EvalError> {
        self.scenario
            .rig
            .stereo
            .iter()
            .find(|s| s.name == "a35")
            .ok_or_else(|| EvalError::Builtin("hallway-large-scale has no a35 pair".into()))
    }

    fn lidar(&self) -> Result<&sim::lidar::Lidar, EvalError> {
        self.scenario
            .rig
            .lidars
            .iter()
            .find(|l| l.name == "lidar_spin")
            .ok_or_else(|| EvalError::Builtin("hallway-large-scale has no lidar_spin".into()))
    }

    /// The A35 pair's raw 14-bit frames in dense smoke (frame 1).
    fn a35_raw(&self) -> Result<&(Image<f32>, Image<f32>), EvalError> {
        if let Some(raw) = self.a35_raw.get() {
            return Ok(raw);
        }
        let pair = self.a35()?;
        let world = self.scenario.world.at(DENSE_S);
        let geometry = &self.scenario.world.geometry;
        let (left, right) = (
            CameraRenderer::new(geometry, &pair.left),
            CameraRenderer::new(geometry, &pair.right),
        );
        let (bl, br) = (bolometer(&pair.left)?, bolometer(&pair.right)?);
        let (Some(ll), Some(rr)) = (left.lwir_radiance(&world), right.lwir_radiance(&world)) else {
            return Err(EvalError::Builtin("the a35 pair is not LWIR".into()));
        };
        let raw = (
            bl.expose(&ll, DENSE_S, 1, true).values(),
            br.expose(&rr, DENSE_S, 1, true).values(),
        );
        Ok(self.a35_raw.get_or_init(|| raw))
    }

    /// The spinning LIDAR's 5-s clouds in clear air (t = 0) and in dense smoke.
    fn clouds(&self) -> Result<&(PointCloud, PointCloud), EvalError> {
        if let Some(c) = self.clouds.get() {
            return Ok(c);
        }
        let lidar = self.lidar()?;
        let clear = lidar.cloud(&self.scenario.world, 0.0, 5.0, 0, 1);
        let smoky = lidar.cloud(&self.scenario.world, DENSE_S, 5.0, 0, 1);
        Ok(self.clouds.get_or_init(|| (clear, smoky)))
    }

    /// Chapter 4's LWIR preprocessing of the A35 frames: align, undistort, WienerFC, Sobel,
    /// bi-SAD, fill-in, and the cloud in the camera frame (`world_from_camera` identity) or
    /// the world's.
    fn preprocess(
        &self,
        maps: &(pipeline::calibration::Remap, pipeline::calibration::Remap),
        in_world: bool,
    ) -> Result<pipeline::stereo::StereoCloud, EvalError> {
        let pair = self.a35()?;
        let (raw_l, raw_r) = self.a35_raw()?;
        let aligned = pipeline::alignment::align(
            raw_l,
            raw_r,
            pipeline::alignment::AlignMethod::Offset,
            &Default::default(),
        )?;
        let (ul, ur) = rayon::join(|| maps.0.apply(raw_l, 0.0), || maps.1.apply(&aligned.right, 0.0));
        let (fl, fr, _) = pipeline::filter::apply_to_pair(&CH4_FILTER, &[&ul], &[&ur])?;
        let (sl, sr) = rayon::join(
            || pipeline::stereo::sobel_magnitude(&fl),
            || pipeline::stereo::sobel_magnitude(&fr),
        );
        let d = SAD.compute(&sl, &sr)?;
        let filled = pipeline::stereo::fill_in_diamond(&d.disparity, 2, 0.5)?;
        let world_from_camera = if in_world {
            pair.left.world_from_camera.to_isometry()
        } else {
            nalgebra::Isometry3::identity()
        };
        Ok(pipeline::stereo::disparity_to_cloud(
            &filled,
            &d.cost,
            &pair.left.camera,
            pair.baseline_m,
            &world_from_camera,
        ))
    }

    fn undistort_maps(
        &self,
    ) -> Result<(pipeline::calibration::Remap, pipeline::calibration::Remap), EvalError> {
        let pair = self.a35()?;
        Ok((
            pipeline::calibration::undistort_map(&pair.left.camera_model()),
            pipeline::calibration::undistort_map(&pair.right.camera_model()),
        ))
    }

    /// The LWIR stereo cloud of the A35 frames in the world frame.
    fn stereo_cloud(&self) -> Result<&pipeline::stereo::StereoCloud, EvalError> {
        if let Some(c) = self.stereo_cloud.get() {
            return Ok(c);
        }
        let cloud = self.preprocess(&self.undistort_maps()?, true)?;
        Ok(self.stereo_cloud.get_or_init(|| cloud))
    }
}

/// The microbolometer of an LWIR camera mount.
fn bolometer(m: &sim::CameraMount) -> Result<Microbolometer, EvalError> {
    match m.params.kind {
        CameraKind::Lwir(p) => Ok(Microbolometer::new(
            p,
            &m.name,
            m.camera.width,
            m.camera.height,
            1,
        )),
        CameraKind::Visual(_) | CameraKind::Depth(_) => {
            Err(EvalError::Builtin(format!("{} is not an LWIR camera", m.name)))
        }
    }
}

/// Closest hits of the main camera's rays (BVH, light buffer built per frame or reused), with
/// the exact optical depth to the hit through the laminar and the turbulent layer, and the
/// light buffer's build.
fn ray_casting(s: &Setup) -> Result<Vec<BenchFigure>, EvalError> {
    let geometry = &s.scenario.world.geometry;
    let origin = s.origin;
    let n = s.rays_in_world.len() as f64;
    let hit = s.median(|| {
        s.over_rays(|d| {
            geometry
                .closest_hit(origin, d, 100.0)
                .map_or(0.0, |h| h.distance + h.normal_in_world.x)
        })
    });
    // The light buffer path cameras use, built anew for every frame (its build is timed).
    let view_hit = s.median(|| {
        let view = Viewpoint::new(geometry, origin);
        s.over_rays(|d| {
            view.closest_hit(d, 100.0)
                .map_or(0.0, |h| h.distance + h.normal_in_world.x)
        })
    });
    let view = Viewpoint::new(geometry, origin);
    let view_reused = s.median(|| {
        s.over_rays(|d| {
            view.closest_hit(d, 100.0)
                .map_or(0.0, |h| h.distance + h.normal_in_world.x)
        })
    });
    let build = s.median(|| Viewpoint::new(geometry, origin).origin().x);
    let (with_smoke, bvh_smoke, turbulent) = optical_depth_times(s);
    let turbulence_voxel_mm = s
        .scenario
        .world
        .smoke
        .structure
        .as_ref()
        .map_or(0.0, |t| t.voxel_m() * 1000.0);
    let per_frame = &s.per_frame;
    let smoke_detail = format!(
        "{per_frame}; plus the exact optical depth camera-to-hit of the laminar two-zone layer (8-14 um band mean), t = 300 s"
    );
    Ok(vec![
        BenchFigure::new(
            "closest hit, light buffer (cameras)",
            n / view_hit / 1e6,
            "Mrays/s",
            format!("{per_frame}; Viewpoint built per frame, included"),
        ),
        BenchFigure::new(
            "closest hit, light buffer reused",
            n / view_reused / 1e6,
            "Mrays/s",
            format!("{per_frame}; one Viewpoint for every frame of a fixed camera"),
        ),
        BenchFigure::new(
            "closest hit + optical depth, light buffer",
            n / with_smoke / 1e6,
            "Mrays/s",
            smoke_detail.clone(),
        ),
        BenchFigure::new(
            "closest hit + turbulent optical depth, light buffer",
            n / turbulent / 1e6,
            "Mrays/s",
            format!(
                "{per_frame}; plus the exact optical depth camera-to-hit through the turbulent layer (voxel pieces of {turbulence_voxel_mm:.0} mm, wavy interface), t = 300 s"
            ),
        ),
        BenchFigure::new(
            "closest hit, BVH (any origin)",
            n / hit / 1e6,
            "Mrays/s",
            per_frame.clone(),
        ),
        BenchFigure::new(
            "closest hit + optical depth, BVH",
            n / bvh_smoke / 1e6,
            "Mrays/s",
            smoke_detail,
        ),
        BenchFigure::new(
            "light buffer build",
            build * 1e3,
            "ms",
            "one Viewpoint of hallway-large-scale from the camera, single thread",
        ),
    ])
}

/// Median seconds for the closest hit plus the exact LWIR optical depth camera-to-hit of every
/// ray, at t = 300 s: through the laminar mean of the scenario's smoke with the light buffer
/// and with the BVH, and through the turbulent smoke itself with the light buffer.
fn optical_depth_times(s: &Setup) -> (f64, f64, f64) {
    let geometry = &s.scenario.world.geometry;
    let origin = s.origin;
    let world = s.scenario.world.at(DENSE_S);
    let laminar = s.scenario.world.smoke.field.at(DENSE_S);
    let k_lwir = world
        .smoke
        .optics
        .band_mass_extinction(sim::radiometry::Band::TAU_A35, world.ambient_k);
    let depth_through = |state: &dyn sim::SmokeState, light_buffer: bool| {
        s.median(|| {
            let view = Viewpoint::new(geometry, origin);
            s.over_rays(|d| {
                let hit = if light_buffer {
                    view.closest_hit(d, 100.0)
                } else {
                    geometry.closest_hit(origin, d, 100.0)
                };
                match hit {
                    Some(h) => k_lwir * state.mass_path(origin, h.point_in_world),
                    None => 0.0,
                }
            })
        })
    };
    (
        depth_through(laminar.as_ref(), true),
        depth_through(laminar.as_ref(), false),
        depth_through(world.smoke.state.as_ref(), true),
    )
}

/// The A35 pair of the hallway in dense smoke and the SAFFiR pair with the crib's flame in
/// view, noise and distortion included: the cameras and their light buffers are prepared once
/// (fixed mounts), each pair renders both radiance images (with lens blur) and exposes both
/// microbolometers.
fn lwir_pairs(s: &Setup) -> Result<Vec<BenchFigure>, EvalError> {
    let threads = s.threads;
    let trials = s.trials;
    let geometry = &s.scenario.world.geometry;
    let world = s.scenario.world.at(DENSE_S);
    let pair = s.a35()?;
    let left = CameraRenderer::new(geometry, &pair.left);
    let right = CameraRenderer::new(geometry, &pair.right);
    let (bl, br) = (bolometer(&pair.left)?, bolometer(&pair.right)?);
    let mut frame = 0u64;
    let pair_seconds = s.median(|| {
        frame += 1;
        let (ll, rr) = rayon::join(|| left.lwir_radiance(&world), || right.lwir_radiance(&world));
        let (Some(ll), Some(rr)) = (ll, rr) else {
            return 0.0;
        };
        let a = bl.expose(&ll, DENSE_S, frame, true);
        let b = br.expose(&rr, DENSE_S, frame, true);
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
    let flame_pair_seconds = s.median(|| {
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
    Ok(vec![
        BenchFigure::new(
            "A35 stereo pair, dense smoke",
            1.0 / pair_seconds,
            "pairs/s",
            format!(
                "hallway-large-scale a35 pair at t = 300 s: LWIR transfer with path emission, distortion, blur, FPN, NETD noise, 14-bit; {threads} threads, median of {trials} trials"
            ),
        ),
        BenchFigure::new(
            "A35 stereo pair, SAFFiR crib flame",
            1.0 / flame_pair_seconds,
            "pairs/s",
            format!(
                "saffir-compartment lwir pair from t = 300 s at 10 Hz: volumetric flickering flame (0.575 m, 350 kW) in view, wood smoke layer, heated steel; {threads} threads, median of {trials} trials"
            ),
        ),
    ])
}

/// The surfaces' heating over the 605-s hallway test (121 frames of 5 s), from scratch.
fn surface_heating(s: &Setup) -> Result<Vec<BenchFigure>, EvalError> {
    let threads = s.threads;
    let Some(heating) = s.scenario.world.heating.as_ref() else {
        return Err(EvalError::Builtin(
            "hallway-large-scale has no surfaces that heat".into(),
        ));
    };
    let patches = heating.patches().len();
    let heating_seconds = median_seconds(s.trials.min(5), 0.0, || {
        heating.reset();
        heating.history_until(&s.scenario.world, 605.0).end_s()
    });
    Ok(vec![BenchFigure::new(
        "surface heating, hallway 605 s",
        heating_seconds,
        "s",
        format!(
            "hallway-large-scale from rest: {patches} patches, 1-D implicit conduction every 1 s, hemisphere radiation (16 rays) through the smoke every 10 s, rays cast once; {threads} threads"
        ),
    )])
}

/// One 5-s cloud of the spinning UTM-30LX-EW in dense smoke, waveforms and echoes included,
/// and a 1-s cloud of the same LIDAR on a base driving down the hallway at 0.5 m/s (every beam
/// from its own pose: BVH casts from arbitrary origins instead of a light buffer).
fn lidar_clouds(s: &Setup) -> Result<Vec<BenchFigure>, EvalError> {
    let threads = s.threads;
    let lidar = s.lidar()?;
    let world = &s.scenario.world;
    let beams = (5.0 * lidar.model.scan_hz) as usize * lidar.model.azimuths().len();
    let sub_rays = lidar.model.sub_rays;
    let cloud_seconds = s.median_of_few(|| lidar.cloud(world, DENSE_S, 5.0, 0, 1).points.len() as f64);
    let start_pose = crate::harness::MovingHead::base_under(lidar, 0.0);
    let base_from_lidar = start_pose.inverse() * lidar.world_from_lidar;
    let path = sim::robot::Trajectory {
        samples: (0..=200)
            .map(|k| {
                let t = DENSE_S + 0.01 * k as f64;
                let ahead =
                    sim::RigidTransform::from_translation(DVec3::new(0.5 * 0.01 * k as f64, 0.0, 0.0));
                (t, ahead * start_pose)
            })
            .collect(),
    };
    let world_from_base = |t: f64| path.world_from_base(t);
    let moving_seconds = s.median_of_few(|| {
        lidar
            .cloud_moving(world, &world_from_base, base_from_lidar, DENSE_S, 1.0, 0, 1)
            .points
            .len() as f64
    });
    Ok(vec![
        BenchFigure::new(
            "spinning LIDAR 5-s cloud, dense smoke",
            cloud_seconds,
            "s",
            format!(
                "{beams} beams ({:.2} M beams/s) of {sub_rays} sub-rays each over the footprint: waveform with smoke backscatter, up to 3 echoes, noise; hallway-large-scale t = 300 s, {threads} threads",
                beams as f64 / cloud_seconds / 1e6
            ),
        ),
        BenchFigure::new(
            "spinning LIDAR 1-s cloud, moving base, dense smoke",
            moving_seconds,
            "s",
            format!(
                "the same LIDAR on a base at 0.5 m/s: each of {} beams ({:.2} M beams/s) cast from its own pose through the BVH; {threads} threads",
                beams / 5,
                (beams / 5) as f64 / moving_seconds / 1e6
            ),
        ),
    ])
}

/// The LWIR pipeline on the A35 pair's raw frames: bi-SAD on the Sobel pair, three filters,
/// and chapter 4's whole preprocessing.
fn stereo_and_filters(s: &Setup) -> Result<Vec<BenchFigure>, EvalError> {
    let threads = s.threads;
    let (raw_l, raw_r) = s.a35_raw()?;
    let (gl, gr) = (
        pipeline::stereo::sobel_magnitude(raw_l),
        pipeline::stereo::sobel_magnitude(raw_r),
    );
    let sad_ms = 1e3 * s.median(|| SAD.compute(&gl, &gr).map_or(0.0, |d| d.valid_count() as f64));
    let sad11_ms = 1e3
        * s.median(|| {
            pipeline::stereo::BiSad { box_size: 11, ..SAD }
                .compute(&gl, &gr)
                .map_or(0.0, |d| d.valid_count() as f64)
        });
    let filter_ms = |filter: &dyn StereoFilter| {
        1e3 * s.median(|| filter.apply(&[raw_l]).map_or(0.0, |i| f64::from(i.get(0, 0))))
    };
    let wiener = Wiener {
        box_size: 3,
        noise_level: Some(256.0),
    };
    let wiener_ms = filter_ms(&wiener);
    let wfc_ms = filter_ms(&WienerConsecutive {
        pass: wiener,
        number_of_consecutive_applications: 9,
    });
    let nlm = NlMeans {
        box_size: 3,
        search_area_box_size: 5,
        h_parameter: 11.0,
    };
    let nlm_ms = 1e3 * s.median_of_few(|| nlm.apply(&[raw_l]).map_or(0.0, |i| f64::from(i.get(0, 0))));
    let maps = s.undistort_maps()?;
    let preprocess_s = s.median(|| s.preprocess(&maps, false).map_or(0.0, |c| c.points.len() as f64));
    Ok(vec![
        BenchFigure::new(
            "bi-directional SAD, box 5",
            sad_ms,
            "ms",
            format!(
                "320x256 Sobel pair of the A35 frames, disparities 0-64, both directions, cutoff and consistency; box 11: {sad11_ms:.2} ms; {threads} threads, {} kernels ({} picks)",
                pipeline::simd_backend().unwrap_or("?"),
                pipeline::SIMD_ENV
            ),
        ),
        BenchFigure::new("StereoWienF (3, 256)", wiener_ms, "ms", "one 320x256 image"),
        BenchFigure::new(
            "StereoWienFC (3, 256, 9 passes)",
            wfc_ms,
            "ms",
            "one 320x256 image",
        ),
        BenchFigure::new("StereoNLMeans (3, 5, 11)", nlm_ms, "ms", "one 320x256 image"),
        BenchFigure::new(
            "chapter 4 LWIR preprocessing",
            1.0 / preprocess_s,
            "pairs/s",
            "align, undistort, WienerFC (3, 32, 5), Sobel, bi-SAD (5, 0-64), fill-in, cloud of the A35 pair",
        ),
    ])
}

/// One fusion frame (section 4.2): the dense-smoke 5-s cloud separated with a curve fitted to
/// the clear cloud, the LWIR cloud of the preprocessing, three levels, both sensor models,
/// Dempster, thresholds, and the metrics against exact voxel truth.
fn fusion_frame(s: &Setup) -> Result<Vec<BenchFigure>, EvalError> {
    let (clear, smoky) = s.clouds()?;
    let stereo = s.stereo_cloud()?;
    let curve = pipeline::fusion::ThresholdCurve::fit(clear, &Default::default())?;
    let lidar_origin = smoky.origin;
    let space = pipeline::fusion::FusionSpace::seed_levels(lidar_origin, Some((0.0, 2.44)))?;
    let truth =
        crate::fusion_metrics::truth_states(&s.scenario.world.geometry, &space, lidar_origin, 30.0, true);
    let fusion = pipeline::fusion::Fusion::new(space);
    let mut visits = 0u64;
    let fusion_s = s.median_of_few(|| {
        let sep = pipeline::fusion::separate(smoky, &Default::default(), &curve);
        let frame = pipeline::fusion::Frame {
            lidar_origin,
            low: sep.low_points(smoky),
            high: sep.high_points(smoky),
            lwir: Some(stereo.clone()),
            ..Default::default()
        };
        let ff = pipeline::fusion::FrameFusion::new(&fusion, &frame);
        let Ok(fused) = ff.fuse(pipeline::fusion::Variant::Ds, &mut None) else {
            return 0.0;
        };
        visits = ff.lidar().1.voxel_visits + ff.lwir().1.voxel_visits;
        [
            pipeline::fusion::VoxelState::Occupied,
            pipeline::fusion::VoxelState::Free,
        ]
        .into_iter()
        .map(|state| {
            crate::fusion_metrics::score(
                &fusion.space,
                &fused.states,
                &truth,
                state,
                crate::fusion_metrics::Region::Overall,
            )
            .accuracy
        })
        .sum()
    });
    Ok(vec![BenchFigure::new(
        "fusion frame (ds)",
        fusion_s * 1e3,
        "ms",
        format!(
            "{} LIDAR points + {} LWIR points, 3 levels ({} voxels): separation, both sensor models, Dempster, thresholds, metrics; {:.0} M ray-voxel updates/s",
            smoky.points.len(),
            stereo.points.len(),
            fusion.space.voxel_count(),
            visits as f64 / fusion_s / 1e6
        ),
    )])
}

/// One chapter 4 frame into an MCAP recording (zstd): the dense-smoke 5-s cloud, the A35
/// pair's raw counts with their camera models, the stereo cloud; written and finished.
fn recording(s: &Setup) -> Result<Vec<BenchFigure>, EvalError> {
    let (_, smoky) = s.clouds()?;
    let stereo = s.stereo_cloud()?;
    let (raw_l, raw_r) = s.a35_raw()?;
    let lidar = s.lidar()?;
    let record_path = std::env::temp_dir().join(format!("smokebench-bench-{}.mcap", std::process::id()));
    let sensors = crate::sensors_file::SensorsFile::of(&s.scenario, DENSE_S);
    let mut record_bytes = 0u64;
    let record_s = s.median_of_few(|| {
        let run = || -> Result<u64, EvalError> {
            let options = crate::recording::RecordingOptions {
                path: record_path.clone(),
                compression: crate::recording::Compression::Zstd,
            };
            let recorder = crate::recording::Recorder::create(&options)?;
            let mut rig = crate::recording::RigRecorder::new(recorder, sensors.clone(), None, DENSE_S)?;
            rig.lidar(
                &lidar.name,
                smoky,
                DENSE_S,
                crate::recording::beams_per_layer(&lidar.model),
            )?;
            rig.camera_counts("a35_left", raw_l, 302.5)?;
            rig.camera_counts("a35_right", raw_r, 302.5)?;
            rig.stereo("a35", stereo, 302.5)?;
            Ok(rig.finish()?.bytes)
        };
        record_bytes = run().unwrap_or(0);
        record_bytes as f64
    });
    let _ = std::fs::remove_file(&record_path);
    Ok(vec![BenchFigure::new(
        "MCAP recording of a chapter 4 frame",
        record_s * 1e3,
        "ms",
        format!(
            "{} LIDAR points (PointCloud2), the A35 pair (mono16 + CameraInfo), {} stereo points, /tf_static: \
             CDR-encoded, zstd chunks, summary, file closed; {:.1} MB on disk ({:.0} MB/s)",
            smoky.points.len(),
            stereo.points.len(),
            record_bytes as f64 / 1e6,
            record_bytes as f64 / 1e6 / record_s
        ),
    )])
}

/// The built-in hallway density suite (a clear frame and 5 levels, 4 variants), the whole
/// default ch4-hallway experiment (simulation, pipeline, scoring, figures) and the moving
/// robot, once each: they take tens of seconds. ch4-hallway's stage times go to stderr.
fn whole_runs(s: &Setup) -> Result<Vec<BenchFigure>, EvalError> {
    let (quick, threads) = (s.quick, s.threads);
    let Some((_, suite_text)) = crate::suite::builtin_suites()
        .into_iter()
        .find(|(n, _)| *n == "hallway-density")
    else {
        return Err(EvalError::Builtin("no built-in suite hallway-density".into()));
    };
    let suite = crate::suite::Suite::parse(suite_text, "suites/hallway-density.toml", None)?;
    let suite_dir = std::env::temp_dir().join(format!("smokebench-bench-suite-{}", std::process::id()));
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
    let (scale, scale_name) = if quick {
        (crate::experiments::Scale::Quick, "--quick (30 frames)")
    } else {
        (
            crate::experiments::Scale::Default,
            "default (121 frames, 605 s of sensor time)",
        )
    };
    let once = |experiment: &dyn crate::experiments::Experiment| -> Result<f64, EvalError> {
        let dir = std::env::temp_dir().join(format!("smokebench-bench-{}", std::process::id()));
        let start = Instant::now();
        let ran = crate::experiments::run_into(
            experiment,
            &dir,
            &crate::experiments::RunOptions {
                scale,
                ..Default::default()
            },
        );
        let seconds = start.elapsed().as_secs_f64();
        let _ = std::fs::remove_dir_all(&dir);
        ran.map(|_| seconds)
    };
    let hallway_s = once(&crate::experiments::Ch4HallwayExperiment)?;
    let moving_s = once(&crate::experiments::MovingRobotExperiment)?;
    Ok(vec![
        BenchFigure::new(
            "hallway-density suite",
            suite_s,
            "s",
            format!(
                "clear frame + {} levels x {} variants, {} clouds, files written; one run, {threads} threads",
                suite.levels.len(),
                suite.variants.len(),
                if quick { "2-s (--quick)" } else { "5-s" }
            ),
        ),
        BenchFigure::new(
            "ch4-hallway run",
            hallway_s,
            "s",
            format!(
                "{scale_name}, simulation included, figures and files written; one run, {threads} threads; stage times on stderr"
            ),
        ),
        BenchFigure::new(
            "moving-robot run",
            moving_s,
            "s",
            format!(
                "{}, drive, clouds per beam, LWIR pairs, 4 views x 2 maps accumulated, figures and files written; one run, {threads} threads",
                if quick {
                    "--quick (1.5 m)"
                } else {
                    "default (8.2 m, 22 frames)"
                }
            ),
        ),
    ])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Property: a name that is no benchmark's is refused before any setup, and the message
    /// lists every benchmark's name.
    #[test]
    fn an_unknown_benchmark_is_refused_with_the_names() {
        let Err(EvalError::Usage(message)) = run(true, &["LIDAR".to_string()]) else {
            panic!("an unknown name was not refused as a usage error");
        };
        assert!(message.contains("\"LIDAR\""), "{message}");
        for b in BENCHMARKS {
            assert!(message.contains(&format!("\"{}\"", b.name)), "{message}");
        }
    }
}
