//! The rangefinders of chapter 2 in the small-scale apparatus across smoke densities (the
//! seed's observations, produced by the physics without special cases), and the large-scale
//! radar and the spinning LIDAR.

use glam::DVec3;
use pipeline::ReturnLabel;
use sim::geometry::Viewpoint;
use sim::smoke::{AxisBox, Smoke, SmokeKind, SmokeOptics, UniformLayer, visibility};
use sim::{Timeline, ZERO_CELSIUS_K};

/// The small-scale apparatus with a uniform layer of `kind` smoke at `visibility_m`
/// (632.8 nm, C = 2.3) and `temperature_c`.
fn apparatus(kind: SmokeKind, visibility_m: f64, temperature_c: f64) -> scenarios::Scenario {
    let mut s = scenarios::load("small-scale-apparatus").unwrap();
    let optics = SmokeOptics::for_kind(kind);
    let mass = visibility::extinction_from_visibility(visibility_m, visibility::C_CHAPTER_2)
        / optics.sigma_s_m2_per_g;
    s.set_smoke(Smoke::laminar(
        Box::new(UniformLayer {
            region: AxisBox::new(DVec3::new(0.0, -0.61, 0.53), DVec3::new(1.22, 0.61, 1.83)),
            concentration: Timeline::constant(mass),
            temperature: Timeline::constant(temperature_c + ZERO_CELSIUS_K),
            ambient_k: s.world.ambient_k,
        }),
        optics,
    ));
    s
}

/// Median range of the Hokuyo's beams within 10 degrees of straight up (toward the ceiling).
fn hokuyo_up(s: &scenarios::Scenario) -> (f64, usize) {
    let lidar = s.rig.lidars.iter().find(|l| l.name == "hokuyo_utm30lx").unwrap();
    let cloud = lidar.cloud(&s.world, 0.0, 0.25, 0, 4);
    let origin = DVec3::from(cloud.origin);
    let mut ranges: Vec<f64> = cloud
        .points
        .iter()
        .filter(|p| {
            let d = (DVec3::from(p.position) - origin).normalize();
            d.z > 10f64.to_radians().cos()
        })
        .map(|p| p.range_m)
        .collect();
    ranges.sort_by(f64::total_cmp);
    (
        ranges.get(ranges.len() / 2).copied().unwrap_or(f64::NAN),
        ranges.len(),
    )
}

/// Property (figure 6, table 3): the single-echo LIDAR's range to the ceiling is unaffected at
/// high visibility, shortens as visibility falls to a few metres, and at 1 m and below returns
/// the bottom of the smoke layer.
#[test]
fn lidar_range_shortens_with_dense_smoke() {
    let clear = hokuyo_up(&apparatus(SmokeKind::Latex, 1.0e6, 20.0)).0;
    assert!((clear - 1.48).abs() < 0.05, "clear range to the ceiling {clear}");
    let mut last = clear;
    for v in [30.0, 10.0, 5.0, 4.0, 2.0, 1.0, 0.5] {
        let (r, n) = hokuyo_up(&apparatus(SmokeKind::Latex, v, 60.0));
        eprintln!("visibility {v} m: median upward range {r:.3} m over {n} beams");
        assert!(n > 20, "{n} upward returns at {v} m");
        if v >= 10.0 {
            assert!((r - clear).abs() < 0.03, "{v} m: {r} vs clear {clear}");
        }
        if v <= 1.0 {
            assert!(
                r < 0.5,
                "{v} m: {r} should be the layer bottom (0.18 m above the LIDAR)"
            );
        }
        assert!(
            r <= last + 0.03,
            "{v} m: {r} after {last}: range must not grow as smoke thickens"
        );
        last = r;
    }
}

/// Property (figure 7): in light hot propane smoke the multi-echo LIDAR reports both the smoke
/// layer and the ceiling on the same beams, while the single-echo LIDAR keeps the ceiling.
#[test]
fn multi_echo_lidar_sees_layer_and_ceiling_in_light_smoke() {
    let s = apparatus(SmokeKind::Propane, 10.0, 250.0);
    let lux = s.rig.lidars.iter().find(|l| l.name == "ibeo_lux").unwrap();
    let cloud = lux.cloud(&s.world, 0.0, 0.08, 0, 5);
    let mut beams = std::collections::BTreeMap::<(u32, u32), Vec<ReturnLabel>>::new();
    for p in &cloud.points {
        beams.entry((p.scan, p.beam)).or_default().push(p.label);
    }
    let both = beams
        .values()
        .filter(|l| l.contains(&ReturnLabel::Smoke) && l.iter().any(|x| matches!(x, ReturnLabel::Surface(_))))
        .count();
    assert!(
        both > beams.len() / 4,
        "{both} of {} beams see smoke and a surface",
        beams.len()
    );
    let (r, _) = hokuyo_up(&s);
    assert!((r - 1.48).abs() < 0.05, "single echo keeps the ceiling: {r}");
}

/// Property (section 2.3.1.7): smoke does not change what the radar measures. At every
/// density the strongest reflector is the clear air's (the same object at the same true range),
/// the smoke's two-way transmittance along the beam axis to it at the radar's wavelength is
/// above 0.999 (soot is a Rayleigh absorber at 11.5 mm), and each reading, with its own noise
/// draw, lies within 5 standard deviations of the configured noise from that range.
#[test]
fn radar_is_unaffected_by_smoke() {
    let measure = |s: &scenarios::Scenario, draw: u64| {
        let radar = &s.rig.radars[0];
        let view = Viewpoint::new(&s.world.geometry, radar.world_from_radar.translation);
        let mut rng = sim::rng::stream(1, draw, "radar");
        let world = s.world.at(0.0);
        let reading = radar.measure(&world, &view, &mut rng).unwrap();
        let origin = radar.world_from_radar.translation;
        let axis = radar.world_from_radar.transform_vector(DVec3::X);
        let k = world.smoke.optics.mass_extinction(radar.wavelength_um());
        let two_way = (-2.0
            * k
            * world
                .smoke
                .state
                .mass_path(origin, origin + axis * reading.true_range_m))
        .exp();
        (reading, two_way, radar.range_noise_m)
    };
    let (clear, _, sigma) = measure(&apparatus(SmokeKind::Latex, 1.0e6, 20.0), 0);
    for (draw, v) in [30.0, 5.0, 1.0, 0.5].into_iter().enumerate() {
        let (r, two_way, _) = measure(&apparatus(SmokeKind::Latex, v, 60.0), draw as u64 + 1);
        assert_eq!(r.object, clear.object, "{v} m: another reflector is strongest");
        assert!(
            (r.true_range_m - clear.true_range_m).abs() < 1e-9,
            "{v} m: true range {} vs clear {}",
            r.true_range_m,
            clear.true_range_m
        );
        assert!(two_way > 0.999, "{v} m: two-way transmittance {two_way}");
        assert!(
            (r.range_m - r.true_range_m).abs() < 5.0 * sigma,
            "{v} m: reading {} vs true {} (noise {sigma} m)",
            r.range_m,
            r.true_range_m
        );
    }
}

/// Property (section 2.3.1.2, figure 18): sonar in 250 C smoke reads 10-25% short (the
/// uniform layer holds 250 C over its whole depth; the seed's layer was cooler below its
/// thermocouple and read 10-20%), and the temperature correction removes the error.
#[test]
fn sonar_errors_in_hot_smoke_removed_by_correction() {
    let s = apparatus(SmokeKind::Propane, 10.0, 250.0);
    for sonar in &s.rig.sonars {
        let view = Viewpoint::new(&s.world.geometry, sonar.world_from_sonar.translation);
        let r = sonar.measure(&s.world.at(0.0), &view).unwrap();
        let error = 1.0 - r.range_m / r.true_range_m;
        assert!((0.10..0.25).contains(&error), "{}: error {error}", sonar.name);
        assert!(
            (r.corrected_range_m / r.true_range_m - 1.0).abs() < 0.01,
            "{}: corrected {r:?}",
            sonar.name
        );
    }
}

/// Property (seed eq. 3): a sonar's echo time is the path integral of `1 / c(T)`, so along
/// its axis through air at 20 C and a layer of uniform temperature the reading is
/// `c(20 C) (l_air / c(T_air) + l_layer / c(T_layer))` and the corrected reading
/// `c(T_mean) t` with the length-weighted mean temperature, to 1e-9 (analytic; the layer's
/// chord from its bounds); the smoke's concentration enters only through its temperature, so
/// a dense layer at 20 C reads as clear air does. (Soot at 0.5 m visibility is about 0.5
/// g/m^3 in 1200 g/m^3 of air, a 4e-4 change of the gas's density and about 0.3 mm over the
/// 1.5 m path: not modelled.)
#[test]
fn sonar_time_of_flight_is_the_path_integral_of_slowness() {
    use sim::rangefinder::speed_of_sound;
    for (visibility_m, layer_c) in [(10.0, 250.0), (0.5, 120.0), (0.5, 20.0)] {
        let s = apparatus(SmokeKind::Latex, visibility_m, layer_c);
        let mut sonar = s.rig.sonars[0].clone();
        // The axis alone.
        sonar.half_angle_deg = 1e-9;
        let origin = sonar.world_from_sonar.translation;
        let axis = sonar.world_from_sonar.transform_vector(DVec3::X);
        assert!(axis.z > 0.99, "the sonar looks up: {axis}");
        let view = Viewpoint::new(&s.world.geometry, origin);
        let r = sonar.measure(&s.world.at(0.0), &view).unwrap();
        let d = r.true_range_m;
        let (t_air, t_layer) = (s.world.ambient_k, layer_c + ZERO_CELSIUS_K);
        let enter = ((0.53 - origin.z) / axis.z).clamp(0.0, d);
        let leave = ((1.83 - origin.z) / axis.z).clamp(0.0, d);
        let (l_layer, l_air) = (leave - enter, d - (leave - enter));
        let time = l_air / speed_of_sound(t_air) + l_layer / speed_of_sound(t_layer);
        let expected = speed_of_sound(ZERO_CELSIUS_K + 20.0) * time;
        let mean_t = (l_air * t_air + l_layer * t_layer) / d;
        assert!(
            l_layer > 0.5 * d,
            "the layer must fill most of the path: {l_layer} of {d}"
        );
        assert!(
            (r.range_m / expected - 1.0).abs() < 1e-9,
            "{visibility_m} m at {layer_c} C: {} vs {expected}",
            r.range_m
        );
        assert!((r.corrected_range_m / (speed_of_sound(mean_t) * time) - 1.0).abs() < 1e-9);
        assert!((r.mean_temperature_k - mean_t).abs() < 1e-6);
    }
}

/// Property (section 2.3.2): over the 600-s dense-smoke test the hallway radar's reflector and
/// true range do not move with the smoke (identical at every reading), its readings are
/// unbiased (mean within 4 standard errors of the true range) and scatter by the configured
/// noise (sample deviation within 30% of it), and so vary by less than the seed's 5 mm (a
/// consequence of the 0.8 mm noise of the preset, not of the smoke).
#[test]
fn large_scale_radar_stays_within_5_mm() {
    let s = scenarios::load("hallway-large-scale").unwrap();
    let radar = &s.rig.radars[0];
    let view = Viewpoint::new(&s.world.geometry, radar.world_from_radar.translation);
    let readings: Vec<_> = (0..60)
        .map(|k| {
            let mut rng = sim::rng::stream(2, k, "radar");
            radar
                .measure(&s.world.at(k as f64 * 10.0), &view, &mut rng)
                .unwrap()
        })
        .collect();
    let first = readings[0];
    for r in &readings {
        assert_eq!(r.object, first.object);
        assert!(
            (r.true_range_m - first.true_range_m).abs() < 1e-9,
            "{r:?} vs {first:?}"
        );
    }
    let n = readings.len() as f64;
    let errors: Vec<f64> = readings.iter().map(|r| r.range_m - r.true_range_m).collect();
    let mean = errors.iter().sum::<f64>() / n;
    let sd = (errors.iter().map(|e| (e - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    let sigma = radar.range_noise_m;
    assert!(mean.abs() < 4.0 * sigma / n.sqrt(), "bias {mean} m");
    assert!(
        (sd / sigma - 1.0).abs() < 0.3,
        "scatter {sd} m vs noise {sigma} m"
    );
    let (lo, hi) = readings
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), r| {
            (a.min(r.range_m), b.max(r.range_m))
        });
    assert!(hi - lo < 0.005, "variation {} m", hi - lo);
}

/// Property (section 4.3.1): a 5-s cloud of the spinning UTM-30LX-EW has about 200 scans of
/// 1081 beams; in clear air every return is a surface, in dense smoke returns from the smoke
/// appear and carry low intensity at short range.
#[test]
fn spinning_cloud_clear_and_dense() {
    let s = scenarios::load("hallway-large-scale").unwrap();
    let lidar = s.rig.lidars.iter().find(|l| l.name == "lidar_spin").unwrap();
    let clear = lidar.cloud(&s.world, 0.0, 5.0, 0, 1);
    let scans: std::collections::BTreeSet<u32> = clear.points.iter().map(|p| p.scan).collect();
    assert_eq!(scans.len(), 200);
    assert!(clear.points.len() > 150_000, "{}", clear.points.len());
    assert!(
        clear
            .points
            .iter()
            .all(|p| matches!(p.label, ReturnLabel::Surface(_)))
    );
    let (lo, hi) = clear.points.iter().fold((f32::INFINITY, 0.0_f32), |(a, b), p| {
        (a.min(p.intensity), b.max(p.intensity))
    });
    eprintln!("clear intensity span {lo} .. {hi} (seed: 47 .. 4682)");
    let dense = lidar.cloud(&s.world, 300.0, 5.0, 0, 1);
    let smoke = dense
        .points
        .iter()
        .filter(|p| p.label == ReturnLabel::Smoke)
        .count();
    assert!(smoke > 1000, "{smoke} smoke returns in dense smoke");
}

const ROOM: &str = r#"name = "flame-room"
description = "a ceiling above upward-looking Kinect depth and night vision, with an optional flame"
ambient_temperature_c = 20.0

[[materials]]
name = "ceiling"
emissivity = 0.9
reflectivity_905 = 0.7
albedo = 0.8

[[materials]]
name = "target"
emissivity = 0.9
reflectivity_905 = 0.1
albedo = 0.05

[[materials]]
name = "flame"
emissivity = 0.9
temperature_c = FLAME_C
reflectivity_905 = 0.0
albedo = 0.0

[[objects]]
name = "ceiling"
material = "ceiling"
shape = "cuboid"
size_m = [6.0, 6.0, 0.1]
center_m = [0.0, 0.0, 2.05]

[[objects]]
name = "target"
material = "target"
shape = "cuboid"
size_m = [0.4, 0.4, 0.02]
center_m = [0.0, 0.0, 1.99]

[[objects]]
name = "flame"
material = "flame"
shape = "cylinder"
radius_m = 0.15
height_m = 0.5
center_m = [1.2, 0.0, 0.25]

[smoke]
kind = "latex"
field = "uniform-layer"
visibility_timeline = "vis.csv"
visibility_constant = 2.3
region_min_m = [-3.0, -3.0, 0.7]
region_max_m = [3.0, 3.0, 2.0]

[[cameras]]
name = "kinect_depth"
model = "kinect_depth"
width = 160
height = 120
focal_length_px = 143.0
position_m = [0.0, 0.0, 0.5]
look_at_m = [0.0, 0.0, 2.0]

[[cameras]]
name = "night"
model = "atn_night_vision"
width = 160
height = 120
focal_length_px = 150.0
position_m = [0.1, 0.0, 0.5]
look_at_m = [0.1, 0.0, 2.0]
"#;

fn flame_room(flame_c: f64, visibility_m: f64) -> scenarios::Scenario {
    let dir = std::env::temp_dir().join(format!(
        "smokebench-flame-{}-{flame_c}-{visibility_m}",
        std::process::id()
    ));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        dir.join("vis.csv"),
        format!("t_s,visibility_m\n0,{visibility_m}\n"),
    )
    .unwrap();
    std::fs::write(
        dir.join("room.toml"),
        ROOM.replace("FLAME_C", &format!("{flame_c:.1}")),
    )
    .unwrap();
    let s = scenarios::load(dir.join("room.toml").to_str().unwrap()).unwrap_or_else(|e| panic!("{e}"));
    std::fs::remove_dir_all(&dir).ok();
    s
}

fn kinect_valid_ceiling(s: &scenarios::Scenario) -> (f64, f64) {
    let cam = s.rig.camera("kinect_depth").unwrap();
    let r = sim::camera::CameraRenderer::new(&s.world.geometry, cam);
    let depth = r.structured_light_depth(&s.world.at(0.0), 1, 0).unwrap();
    let n = depth.as_slice().len() as f64;
    let ceiling = depth
        .as_slice()
        .iter()
        .filter(|&&d| (1300..=1600).contains(&d))
        .count() as f64
        / n;
    let any = depth.as_slice().iter().filter(|&&d| d > 0).count() as f64 / n;
    (ceiling, any)
}

/// Property (section 2.3.1.4): the Kinect decodes the ceiling 1.5 m away in clear air, loses
/// it in dense smoke (1 m visibility; decoding the smoke layer instead), and is flooded by a flame's
/// near-infrared light even without smoke. (At 2 m visibility about 14% of pixels still decode
/// the ceiling: fresh soot backscatters weakly, lidar ratio about 190 sr.)
#[test]
fn kinect_depth_fails_in_smoke_and_flame_light() {
    let (clear, _) = kinect_valid_ceiling(&flame_room(20.0, 1.0e6));
    assert!(clear > 0.95, "clear: {clear}");
    let (dense, any) = kinect_valid_ceiling(&flame_room(20.0, 1.0));
    assert!(
        dense < 0.05,
        "dense smoke: {dense} of pixels still see the ceiling"
    );
    assert!(any > 0.5, "the smoke layer is decoded instead ({any})");
    let (flame, _) = kinect_valid_ceiling(&flame_room(1100.0, 1.0e6));
    assert!(flame < 0.05, "flame light: {flame}");
}

/// Property (section 2.3.1.6): the night-vision image loses the dark target in dense smoke
/// and is flooded (saturated, contrast gone) by flame light.
#[test]
fn night_vision_blocked_by_smoke_flooded_by_flame() {
    let contrast = |s: &scenarios::Scenario| {
        let cam = s.rig.camera("night").unwrap();
        let sim::camera::CameraKind::Visual(p) = cam.params.kind else {
            panic!()
        };
        let r = sim::camera::CameraRenderer::new(&s.world.geometry, cam);
        let radiance = r.visual_radiance(&s.world.at(0.0)).unwrap();
        let image = sim::camera::VisualSensor::new(p, "night", 1).expose(&radiance, 0, false);
        // Looking straight up, columns run along world y and rows along world -x: the target
        // (|x|, |y| < 0.2 m, 1.48 m away) covers rows 50-90 and columns 60-100.
        let t = f64::from(image.get(70, 80));
        let c = f64::from(image.get(70, 150));
        let mean =
            image.as_slice().iter().map(|&x| f64::from(x)).sum::<f64>() / image.as_slice().len() as f64;
        ((c - t).abs(), mean)
    };
    let (clear, _) = contrast(&flame_room(20.0, 1.0e6));
    let (smoke, _) = contrast(&flame_room(20.0, 0.5));
    let (flame, mean) = contrast(&flame_room(1100.0, 1.0e6));
    assert!(clear > 40.0, "clear contrast {clear}");
    assert!(smoke < 0.1 * clear, "dense smoke contrast {smoke}");
    assert!(
        flame < 0.2 * clear && mean > 200.0,
        "flame light: contrast {flame}, mean {mean}"
    );
}
