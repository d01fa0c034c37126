//! The simulation core on the built-in scenes: exact truth, agreement of the two ray-query
//! paths, the wavelength behaviour of smoke across densities, voxel truth, and scenario files
//! with voxel-grid smoke read from disk.

use glam::DVec3;
use sim::geometry::Viewpoint;
use sim::smoke::{AxisBox, Smoke, SmokeKind, SmokeOptics, UniformLayer, visibility, wavelengths};
use sim::truth::{LabelOptions, VoxelLabel, depth_image, voxel_labels};
use sim::{Timeline, World};

fn workspace() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// Property: the hallway's truth depth is finite everywhere (a closed scene) and its centre
/// pixel looks through the doorway at the fire room's back wall, 10.2 m away.
#[test]
fn hallway_truth_depth_is_exact() {
    let s = scenarios::load("hallway-large-scale").unwrap();
    let cam = s.rig.main().unwrap();
    let depth = depth_image(&s.world.geometry, cam, 100.0);
    assert!(depth.as_slice().iter().all(|z| z.is_finite() && *z > 0.0));
    // 320 x 256: the optical axis passes between the four central pixels.
    let c = [
        depth.get(127, 159),
        depth.get(127, 160),
        depth.get(128, 159),
        depth.get(128, 160),
    ];
    for z in c {
        assert!((f64::from(z) - 10.2).abs() < 1e-3, "{z}");
    }
}

/// Property: from every camera of every built-in scene, the light buffer and the BVH give the
/// same closest hit in every direction.
#[test]
fn light_buffer_equals_bvh_in_builtin_scenes() {
    let mut lcg = pipeline::test_input::Lcg::new(12345);
    let mut next = || lcg.uniform() - 0.5;
    for name in scenarios::builtin_names() {
        let s = scenarios::load(name).unwrap();
        for cam in s.rig.all_cameras() {
            let g = &s.world.geometry;
            let view = Viewpoint::new(g, cam.origin_in_world());
            for _ in 0..20000 {
                let d = DVec3::new(next(), next(), next()).normalize();
                let a = g.closest_hit(cam.origin_in_world(), d, 200.0);
                let b = view.closest_hit(d, 200.0);
                match (a, b) {
                    (Some(a), Some(b)) => {
                        assert!(
                            (a.distance - b.distance).abs() < 1e-5 * (1.0 + a.distance),
                            "{name}: {a:?} {b:?}"
                        );
                    }
                    (None, None) => {}
                    (a, b) => panic!("{name} {}: {a:?} vs {b:?}", cam.name),
                }
            }
        }
    }
}

/// Property (chapter 2, appendix A): across visibilities 30 to 0.5 m in a 1.3 m uniform layer,
/// the LWIR transmittance stays high while the visible one collapses, from soot's spectral
/// optics alone; at 1 m visibility the LWIR visibility exceeds 10 m under every built-in
/// refractive-index set (soot absorbs about as 1/lambda, so the ratio cannot fall far below
/// lambda_LWIR / lambda_visible).
#[test]
fn smoke_density_sweep_keeps_the_wavelength_ordering() {
    let optics = SmokeOptics::for_kind(SmokeKind::Latex);
    let mut last = (1.0, 1.0);
    for v in [30.0, 10.0, 5.0, 4.0, 2.0, 1.0, 0.5] {
        let mass =
            visibility::extinction_from_visibility(v, visibility::C_CHAPTER_2) / optics.sigma_s_m2_per_g;
        let smoke = Smoke::laminar(
            Box::new(UniformLayer {
                region: AxisBox::new(DVec3::new(-1.0, -1.0, 0.53), DVec3::new(1.0, 1.0, 1.83)),
                concentration: Timeline::constant(mass),
                temperature: Timeline::constant(330.0),
                ambient_k: 293.15,
            }),
            optics.clone(),
        );
        let snap = smoke.at(0.0);
        let (a, b) = (DVec3::new(0.0, 0.0, 0.5), DVec3::new(0.0, 0.0, 1.83));
        let visible = snap.transmittance(a, b, wavelengths::VISIBLE_UM);
        let lwir = snap.transmittance(a, b, wavelengths::LWIR_UM);
        let radar = snap.transmittance(a, b, wavelengths::RADAR_26GHZ_UM);
        // Tolerance: at the densest level (0.5 m) the 1.3 m layer still passes about 80% in the
        // LWIR with the default optics.
        assert!(lwir > 0.7, "LWIR transmittance {lwir} at {v} m");
        // (Soot as a Rayleigh absorber at 11.5 mm: optical depth of order 1e-4.)
        assert!(radar > 0.999, "radar {radar}");
        assert!(visible < last.0 && lwir < last.1, "monotonic in density");
        if v <= 1.0 {
            assert!(visible < 0.05, "visible {visible} at {v} m");
            let lwir_vis = visibility::visibility_from_extinction(
                snap.extinction(DVec3::new(0.0, 0.0, 1.0), 10.0),
                visibility::C_CHAPTER_2,
            );
            assert!(lwir_vis > 10.0 * v, "LWIR visibility {lwir_vis} at {v} m");
            for index in sim::smoke::SootIndexSet::ALL {
                let other = SmokeOptics::from_particles(
                    optics.sigma_s_m2_per_g,
                    index,
                    sim::smoke::FractalAggregates::for_kind(SmokeKind::Latex),
                )
                .unwrap();
                let ratio = other.mass_extinction(wavelengths::HENE_UM) / other.mass_extinction(10.0);
                assert!(ratio > 10.0, "{}: {ratio}", index.name());
            }
        }
        last = (visible, lwir);
    }
}

/// Property: in the hallway, the voxel on target 1's face is occupied, voxels along the
/// camera's line of sight before it are free, and voxels behind the wall are unknown.
#[test]
fn hallway_voxel_truth() {
    let s = scenarios::load("hallway-large-scale").unwrap();
    let cam = s.rig.main().unwrap();
    let origin = cam.origin_in_world();
    let grid =
        pipeline::GridSpec::cubic(pipeline::Point3::new(0.05, -1.05, -0.05), 0.1, [60, 22, 26]).unwrap();
    let labels = voxel_labels(
        &s.world.geometry,
        &grid,
        &LabelOptions {
            sensor_origin: origin,
            max_range_m: 20.0,
            occupied_requires_view: false,
        },
    );
    let at = |p: [f64; 3]| labels[grid.linear(grid.index_of(p.into()).unwrap())];
    // Target 1: front face at x = 3.2, centred at (y, z) = (0.3, 1.85).
    assert_eq!(at([3.2, 0.3, 1.85]), VoxelLabel::Occupied);
    assert_eq!(at([2.0, 0.2, 1.6]), VoxelLabel::Free);
    assert_eq!(at([1.0, 0.0, 1.3]), VoxelLabel::Free);
    // Inside the right wall (y in [-0.85, -0.75]) is unknown; beyond it too.
    assert_eq!(at([2.0, -1.0, 1.0]), VoxelLabel::Unknown);
    // The floor (z = 0) is occupied.
    assert_eq!(at([2.0, 0.0, 0.0]), VoxelLabel::Occupied);
    let counts = |l| labels.iter().filter(|&&x| x == l).count();
    assert!(counts(VoxelLabel::Free) > 5000 && counts(VoxelLabel::Occupied) > 1000);
}

/// Property: the laser extinction systems see the front arrive first at 3.7 m, then at 1.1 m,
/// and the dense layer brings the 632.8 nm visibility below 1 m (figure 15).
#[test]
fn hallway_front_reaches_the_far_laser_first() {
    let s = scenarios::load("hallway-large-scale").unwrap();
    let world: &World = &s.world;
    let arrival = |name: &str| {
        let laser = s.laser_extinction.iter().find(|l| l.name == name).unwrap();
        (0..1000).find(|&t| laser.true_ratio(&world.at(f64::from(t)).smoke) < 0.999)
    };
    let (near, far) = (arrival("laser_1p1").unwrap(), arrival("laser_3p7").unwrap());
    assert!(far < near, "front at 3.7 m ({far} s) before 1.1 m ({near} s)");
    let laser = &s.laser_extinction[0];
    let min_vis = (0..1000)
        .map(|t| {
            let r = laser.true_ratio(&world.at(f64::from(t)).smoke);
            visibility::visibility_from_extinction(laser.extinction(r), visibility::C_CHAPTER_2)
        })
        .fold(f64::INFINITY, f64::min);
    assert!(min_vis < 1.0, "{min_vis}");
}

/// Property: a user scenario file with a voxel-grid smoke read from CSV loads from disk, and
/// its optical depth along a line is the exact sum over the voxels crossed, scaled by the
/// timeline.
#[test]
fn grid_smoke_scenario_file_from_disk() {
    let path = workspace().join("scenarios/examples/grid-smoke.toml");
    let s = scenarios::load(path.to_str().unwrap()).unwrap_or_else(|e| panic!("{e}"));
    let text = std::fs::read_to_string(workspace().join("scenarios/examples/grid-smoke.csv")).unwrap();
    // Sum by hand along the line y = 0.125 + (-0.5 + 0.25 * 2) ... i.e. through voxels iy = 2,
    // iz = 4, for x from 1.5 to 2.5 (all four ix).
    let mut expected = 0.0;
    for line in text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("ix"))
    {
        let f: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        if f[1] == 2.0 && f[2] == 4.0 {
            expected += f[3] / 1000.0 * 0.25;
        }
    }
    let (a, b) = (DVec3::new(0.0, 0.125, 1.125), DVec3::new(3.9, 0.125, 1.125));
    let at0 = s.world.at(0.0).smoke.state.mass_path(a, b);
    let at60 = s.world.at(60.0).smoke.state.mass_path(a, b);
    assert!((at0 - expected).abs() < 1e-12, "{at0} vs {expected}");
    assert!((at60 - 2.0 * expected).abs() < 1e-12);
    let bad = workspace().join("scenarios/examples/missing.toml");
    assert!(scenarios::load(bad.to_str().unwrap()).is_err());
}
