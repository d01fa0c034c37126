//! LIDAR beams with a footprint (`sim::lidar`): mixed returns at edges split the beam's energy
//! by area, and the default sub-ray count is converged.

use glam::DVec3;
use sim::geometry::Viewpoint;
use sim::lidar::{BeamEcho, LidarModel, beam_echoes, footprint_offsets};

/// A scenario of white objects (`objects`: their `[[objects]]` tables) in clear air.
fn white_scene(name: &str, objects: &str) -> scenarios::Scenario {
    let toml = format!(
        r#"name = "{name}"
description = "white objects in clear air"
ambient_temperature_c = 20.0

[[materials]]
name = "white"
emissivity = 0.9
reflectivity_905 = 0.9
albedo = 0.9

{objects}"#
    );
    scenarios::Scenario::from_toml(&toml, &format!("{name}.toml"), &scenarios::EmbeddedSource).unwrap()
}

/// A far wall at 6 m and a near plate at 2 m whose edge lies `edge_m` off the beam's axis
/// (the plate covers the side beyond it), both white, in clear air.
fn edge_scene(edge_m: f64) -> scenarios::Scenario {
    let objects = format!(
        r#"[[objects]]
name = "far"
material = "white"
shape = "cuboid"
size_m = [0.1, 4.0, 4.0]
center_m = [6.05, 0.0, 0.0]

[[objects]]
name = "near"
material = "white"
shape = "cuboid"
size_m = [0.02, 1.0, 1.0]
center_m = [2.01, {}, 0.0]
"#,
        edge_m + 0.5
    );
    white_scene("edge", &objects)
}

/// The echoes of one beam along +x with a 2 degree footprint sampled by `n` sub-rays.
fn echoes(s: &scenarios::Scenario, n: usize) -> (Vec<BeamEcho>, f64) {
    let mut model = LidarModel::preset("utm30lx_ew").unwrap();
    model.divergence_deg = [2.0, 2.0];
    model.sub_rays = n;
    let world = s.world.at(0.0);
    let view = Viewpoint::new(&s.world.geometry, DVec3::ZERO);
    let sub: Vec<(DVec3, f64)> = footprint_offsets(model.divergence_deg, n)
        .into_iter()
        .map(|(da, de, w)| (DVec3::new(da.cos() * de.cos(), da.sin() * de.cos(), de.sin()), w))
        .collect();
    let mut scratch = Default::default();
    let mut out = Vec::new();
    beam_echoes(
        &world,
        &view,
        DVec3::X,
        &sub,
        &model,
        0.0,
        0.0,
        &mut scratch,
        &mut out,
    );
    let half_width_at_2m = 2.0 * 1f64.to_radians().tan();
    (out, half_width_at_2m)
}

/// Property: a beam half on a near edge and half on a far wall gives two echoes (they lie
/// more than half a pulse apart), at the two ranges, with amplitudes in proportion to the
/// footprint areas on each: the near plate's share within 0.03 of the analytic area of the
/// disc beyond the edge (an edge near the axis, and a chord at half the radius), and the two
/// shares summing to one.
#[test]
fn mixed_edge_returns_split_by_area() {
    let white = 0.9 / std::f64::consts::PI;
    // The share of a disc beyond a chord at `d` radii from its centre.
    let beyond = |d: f64| (d.acos() - d * (1.0 - d * d).sqrt()) / std::f64::consts::PI;
    for (offset, analytic) in [(0.05, beyond(0.05)), (0.5, beyond(0.5))] {
        let (_, r) = echoes(&edge_scene(0.0), 61);
        let (out, _) = echoes(&edge_scene(offset * r), 61);
        assert_eq!(out.len(), 2, "{offset}: {out:?}");
        assert!(
            (out[0].range_m - 2.0).abs() < 0.02 && (out[1].range_m - 6.0).abs() < 0.02,
            "{out:?}"
        );
        let near = out[0].amplitude / (white / 4.0);
        let far = out[1].amplitude / (white / 36.0);
        assert!(
            (near - analytic).abs() < 0.03,
            "{offset}: near share {near} vs {analytic}"
        );
        assert!((near + far - 1.0).abs() < 0.01, "{near} + {far}");
    }
    // The axis alone sees one surface only.
    let (out, r) = echoes(&edge_scene(0.0), 1);
    let _ = r;
    assert_eq!(out.len(), 1, "{out:?}");
}

/// Property: the default 7 sub-rays are converged: one scan of the chapter 4 spinning LIDAR in
/// the hallway's dense smoke (t = 300 s) gives the same number of returns (within 1%), mean
/// surface range and mean intensity (within 1%) as 37 sub-rays.
#[test]
fn seven_sub_rays_are_converged() {
    let stats = |n: usize| {
        let mut s = scenarios::load("hallway-large-scale").unwrap();
        let lidar = s.rig.lidars.iter_mut().find(|l| l.name == "lidar_spin").unwrap();
        lidar.model.sub_rays = n;
        let lidar = lidar.clone();
        let view = Viewpoint::new(&s.world.geometry, lidar.origin_in_world());
        let points = lidar.scan(&s.world, &view, 300.0, 0, 7);
        let count = points.len() as f64;
        let surface: Vec<_> = points
            .iter()
            .filter(|p| matches!(p.label, pipeline::lidar::ReturnLabel::Surface(_)))
            .collect();
        let range = surface.iter().map(|p| p.range_m).sum::<f64>() / surface.len() as f64;
        let intensity = points.iter().map(|p| f64::from(p.intensity)).sum::<f64>() / count;
        (count, range, intensity)
    };
    let (a, b) = (stats(7), stats(37));
    println!("7 sub-rays: {a:?}; 37: {b:?}");
    assert!((a.0 / b.0 - 1.0).abs() < 0.01, "returns {a:?} vs {b:?}");
    assert!((a.1 / b.1 - 1.0).abs() < 0.01, "range {a:?} vs {b:?}");
    assert!((a.2 / b.2 - 1.0).abs() < 0.01, "intensity {a:?} vs {b:?}");
}

/// Property: a footprint spread in range over a wall met at grazing incidence (its sub-rays'
/// pulses add up to one smeared echo) is labelled the wall, not smoke: the label looks at all
/// the hard targets' pulses together.
#[test]
fn grazing_wall_echo_is_a_surface() {
    let s = white_scene(
        "graze",
        r#"[[objects]]
name = "wall"
material = "white"
shape = "cuboid"
size_m = [20.0, 0.1, 4.0]
center_m = [5.0, 1.05, 0.0]
"#,
    );
    let mut model = LidarModel::preset("utm30lx_ew").unwrap();
    model.divergence_deg = [2.0, 2.0];
    let world = s.world.at(0.0);
    let view = Viewpoint::new(&s.world.geometry, DVec3::ZERO);
    let axis = DVec3::new(1.0, 0.15, 0.0).normalize();
    let (yaw, pitch) = (axis.y.atan2(axis.x), 0.0f64);
    let sub: Vec<(DVec3, f64)> = footprint_offsets(model.divergence_deg, 37)
        .into_iter()
        .map(|(da, de, w)| {
            let (a, e) = (yaw + da, pitch + de);
            (DVec3::new(a.cos() * e.cos(), a.sin() * e.cos(), e.sin()), w)
        })
        .collect();
    let ranges: Vec<f64> = sub
        .iter()
        .filter_map(|(d, _)| {
            s.world
                .geometry
                .closest_hit(DVec3::ZERO, *d, 50.0)
                .map(|h| h.distance)
        })
        .collect();
    let spread =
        ranges.iter().cloned().fold(f64::MIN, f64::max) - ranges.iter().cloned().fold(f64::MAX, f64::min);
    assert!(spread > 0.2, "the footprint must spread in range: {spread} m");
    let mut scratch = Default::default();
    let mut out = Vec::new();
    beam_echoes(
        &world,
        &view,
        axis,
        &sub,
        &model,
        0.0,
        0.0,
        &mut scratch,
        &mut out,
    );
    assert!(!out.is_empty());
    for e in &out {
        assert!(matches!(e.source, sim::lidar::EchoSource::Surface(0)), "{out:?}");
    }
}
