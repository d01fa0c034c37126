//! The chapter 2 small-scale apparatus across smoke densities: the physical ordering of table 3
//! (thermal cameras and radar unaffected, LIDAR and visual cameras degrading as visibility
//! falls), from one reading of every sensor per level.

use eval::experiments::ch2::{SENSORS, readings};
use glam::DVec3;
use scenarios::experiments::Ch2;
use sim::smoke::{AxisBox, Smoke, SmokeKind, SmokeOptics, UniformLayer, visibility};
use sim::{Timeline, ZERO_CELSIUS_K};

/// Every sensor's signal (in `SENSORS` order) and the two thermal cameras' heated-target
/// contrasts (counts) with a uniform latex layer of `visibility_m` (632.8 nm, C = 2.3) at
/// 20 C, before the fire is lit; noise of draw `frame`.
fn signals(ch2: &mut Ch2, visibility_m: f64, frame: u64) -> (Vec<f64>, [f64; 2]) {
    let optics = SmokeOptics::for_kind(SmokeKind::Latex);
    let mass = visibility::extinction_from_visibility(visibility_m, visibility::C_CHAPTER_2)
        / optics.sigma_s_m2_per_g;
    let ambient = ch2.dense.world.ambient_k;
    ch2.dense.set_smoke(Smoke::laminar(
        Box::new(UniformLayer {
            region: AxisBox::new(DVec3::new(0.0, -0.61, 0.53), DVec3::new(1.22, 0.61, 1.83)),
            concentration: Timeline::constant(mass),
            temperature: Timeline::constant(20.0 + ZERO_CELSIUS_K),
            ambient_k: ambient,
        }),
        optics,
    ));
    let sample = readings(&ch2.config.small_scale, &ch2.dense, 0.0, frame, 5).expect("readings");
    (sample.signals, sample.target_contrast)
}

/// Property (table 3): at visibilities 30, 10, 5, 4, 2, 1 and 0.5 m (each reading with its own
/// noise draw) the thermal cameras' edge counts stay within 10% of clear, and their heated
/// targets' contrast never grows as the layer thickens (by more than 1% of clear: the layer is
/// at the ambient 20 C, so it can only attenuate the targets' excess radiance) and keeps more
/// than half its clear value at 0.5 m (soot's visible/LWIR extinction ratio exceeds 10 under
/// every built-in refractive-index set, so the 1.3 m layer's LWIR transmittance stays above
/// exp(-0.6)); the radar's reading stays within 5 sqrt(2) noise deviations of clear's (two
/// independent draws); the LIDAR's range and the visual cameras' edge counts never grow as
/// visibility falls (tolerances: 3 cm; 10% of clear for edge-count noise), the visual cameras
/// keep at least 70% of their edges at 30 m and fewer than 10% at 0.5 m, and the LIDAR no
/// longer reaches the ceiling (range off by over 50%) at 1 m and below.
#[test]
fn small_scale_sensors_keep_table_3_ordering() {
    let mut ch2 = Ch2::builtin().expect("ch2.toml");
    let k = |id: &str| SENSORS.iter().position(|s| s.id == id).expect("sensor");
    let (clear, clear_contrast) = signals(&mut ch2, 1.0e6, 0);
    let radar_sigma = ch2
        .dense
        .rig
        .radars
        .iter()
        .find(|r| r.name == "micropilot_m")
        .expect("the micropilot_m radar")
        .range_noise_m;
    for (c, camera) in clear_contrast.iter().zip(["flir_sc655", "flir_tau320"]) {
        assert!(
            *c > 1000.0,
            "{camera}: heated-target contrast {c} counts in clear air"
        );
    }
    let mut last_contrast = clear_contrast;
    for id in ["flir_sc655", "flir_tau320", "hp_webcam", "kinect_rgb"] {
        assert!(
            clear[k(id)] > 100.0,
            "{id}: only {} edges in clear air",
            clear[k(id)]
        );
    }
    let mut last = clear.clone();
    for (draw, v) in [30.0, 10.0, 5.0, 4.0, 2.0, 1.0, 0.5].into_iter().enumerate() {
        let (s, contrast) = signals(&mut ch2, v, draw as u64 + 1);
        let rel = |id: &str| s[k(id)] / clear[k(id)];
        eprintln!(
            "{v} m: lidar {:.3} m, radar {:.4} m, webcam {:.2}, kinect_rgb {:.2}, sc655 {:.2}, tau320 {:.2}",
            s[k("hokuyo_utm30lx")],
            s[k("micropilot_m")],
            rel("hp_webcam"),
            rel("kinect_rgb"),
            rel("flir_sc655"),
            rel("flir_tau320")
        );
        for id in ["flir_sc655", "flir_tau320"] {
            assert!(
                (rel(id) - 1.0).abs() < 0.10,
                "{v} m: {id} edges at {:.2} of clear",
                rel(id)
            );
        }
        for (i, camera) in ["flir_sc655", "flir_tau320"].into_iter().enumerate() {
            let ratio = contrast[i] / clear_contrast[i];
            eprintln!(
                "{v} m: {camera} target contrast {:.0} counts, {ratio:.3} of clear",
                contrast[i]
            );
            assert!(
                contrast[i] <= last_contrast[i] + 0.01 * clear_contrast[i],
                "{v} m: {camera} contrast grew from {} to {}",
                last_contrast[i],
                contrast[i]
            );
            if v <= 0.5 {
                assert!(ratio > 0.5, "{v} m: {camera} contrast at {ratio} of clear");
            }
        }
        last_contrast = contrast;
        let radar = s[k("micropilot_m")] - clear[k("micropilot_m")];
        assert!(
            radar.abs() < 5.0 * std::f64::consts::SQRT_2 * radar_sigma,
            "{v} m: radar {} vs clear {} (noise {radar_sigma} m)",
            s[k("micropilot_m")],
            clear[k("micropilot_m")]
        );
        let lidar = s[k("hokuyo_utm30lx")];
        let lidar_before = last[k("hokuyo_utm30lx")];
        assert!(
            !lidar.is_finite() || lidar <= lidar_before + 0.03,
            "{v} m: LIDAR range {lidar} grew from {lidar_before}"
        );
        if v <= 1.0 {
            assert!(
                !lidar.is_finite() || (lidar / clear[k("hokuyo_utm30lx")] - 1.0).abs() > 0.5,
                "{v} m: LIDAR still at {lidar}"
            );
        }
        for id in ["hp_webcam", "kinect_rgb"] {
            assert!(
                s[k(id)] <= last[k(id)] + 0.10 * clear[k(id)],
                "{v} m: {id} edges grew from {} to {}",
                last[k(id)],
                s[k(id)]
            );
            if v >= 30.0 {
                assert!(rel(id) >= 0.7, "{v} m: {id} at {:.2} of clear", rel(id));
            }
            if v <= 0.5 {
                assert!(rel(id) < 0.1, "{v} m: {id} still at {:.2} of clear", rel(id));
            }
        }
        last = s;
    }
}
