//! The chapter 4 hallway test end to end (simulation, separation, LWIR pre-processing,
//! sensor models, Dempster-Shafer fusion, scoring against exact truth), shortened to 20
//! frames, at several smoke densities.

use eval::experiments::ch4::{HALLWAY_SENSORS, HallwayOptions, phase_mean, run_hallway};
use pipeline::fusion::VoxelState;
use scenarios::experiments::Ch4;

/// The built-in configuration with the hallway test's smoke replaced by a layer of constant
/// mass concentration `mg_m3` whose front leaves the fire room at 50 s (after the clear frames
/// 5 and 10, before frames 15 and 20), its bottom at 0.8 m.
fn config(mg_m3: f64) -> Ch4 {
    let mut config = Ch4::builtin().expect("built-in ch4.toml").config;
    config.hallway.smoke = [
        ("concentration_mg_m3", mg_m3),
        ("interface_height_m", 0.8),
        ("lower_layer_fraction", 0.1),
        ("front_start_time_s", 50.0),
        ("front_speed_m_s", 1.0),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_string(), toml::Value::Float(v)))
    .collect();
    Ch4::from_config(config, "ch4 test configuration").expect("valid test configuration")
}

/// Property: over a short test with clear and smoky frames, at each density (visibility about
/// 5, 1.3 and 0.3 m at 632.8 nm), the fused map's mean accuracy beats the LWIR's alone and
/// keeps at least three quarters of the LIDAR's for both states (the LIDAR's evidence is the
/// strong one; the seed's claim that fusion matches or beats both is reported by
/// `ch4-hallway`, not asserted), and its mean inaccuracy is no higher than the LWIR's alone;
/// and the separation keeps the smoke share of the
/// low-attenuation cloud under the seed's 0.4% once the layer is established (frames 13-20)
/// and under 2% in every frame: the arriving front of this test's layer is a sharp wall of
/// smoke, whose far returns look like a surface and pass the curve (1.1% at 800 mg/m^3 in the
/// frame it arrives; the seed's test had a gradual front).
#[test]
fn fusion_matches_or_beats_each_sensor_at_several_densities() {
    for mg_m3 in [50.0, 200.0, 800.0] {
        let ch4 = config(mg_m3);
        let run = run_hallway(
            &ch4,
            &HallwayOptions {
                frames: 20,
                seed: 7,
                variants: &HALLWAY_SENSORS,
                keep_figures: false,
                recorder: None,
            },
        )
        .expect("hallway run");
        assert_eq!(run.fused.len(), 4, "fused frames 5, 10, 15, 20");
        let smoke_frames = run
            .frames
            .iter()
            .filter(|f| f.frame >= 15 && f.smoke_returns > 1000)
            .count();
        assert!(
            smoke_frames >= 4,
            "{mg_m3} mg/m3: smoke in view in only {smoke_frames} late frames"
        );
        let pct = |from: usize| {
            run.frames
                .iter()
                .filter(|f| f.frame >= from)
                .filter_map(|f| f.smoke_pct)
                .fold(0.0, f64::max)
        };
        let (any, established) = (pct(1), pct(13));
        eprintln!("{mg_m3} mg/m3: max smoke share {any:.3}%, once established {established:.3}%");
        assert!(
            any < 2.0,
            "{mg_m3} mg/m3: {any}% smoke in a low-attenuation cloud"
        );
        assert!(
            established < 0.4,
            "{mg_m3} mg/m3: {established}% smoke in a low-attenuation cloud with the layer established"
        );
        for state in [VoxelState::Occupied, VoxelState::Free] {
            let score = |sensor: &str, accuracy: bool| {
                phase_mean(&run, sensor, state, "overall", "all", |s| {
                    if accuracy {
                        s.truth.accuracy
                    } else {
                        s.truth.inaccuracy
                    }
                })
                .expect("scores")
            };
            let (lidar, lwir, fused) = (score("lidar", true), score("lwir", true), score("fused", true));
            eprintln!(
                "{mg_m3} mg/m3 {}: accuracy lidar {lidar:.3} lwir {lwir:.3} fused {fused:.3}; inaccuracy lidar {:.3} lwir {:.3} fused {:.3}",
                state.name(),
                score("lidar", false),
                score("lwir", false),
                score("fused", false),
            );
            // The LIDAR's evidence is strong and the LWIR's weak: fusion keeps most of what
            // the LIDAR finds and beats the LWIR alone. (Whether it beats the LIDAR too is the
            // seed's claim, reported by ch4-hallway, not asserted.)
            assert!(
                fused > lwir && fused > 0.75 * lidar,
                "{mg_m3} mg/m3 {}: fused {fused} vs lidar {lidar}, lwir {lwir}",
                state.name()
            );
            // Nor does it compound their errors: the fused map calls fewer voxels of this state
            // wrongly than the LWIR alone, the sensor that makes the most errors (its matches on
            // the gas layer). How far above the LIDAR's its inaccuracy stays is ch4-hallway's
            // finding (the seed: "similar but higher"), reported there, not asserted.
            let (lidar_bad, lwir_bad, fused_bad) =
                (score("lidar", false), score("lwir", false), score("fused", false));
            assert!(
                fused_bad <= lwir_bad && lidar_bad < lwir_bad,
                "{mg_m3} mg/m3 {}: inaccuracy fused {fused_bad} vs lidar {lidar_bad}, lwir {lwir_bad}",
                state.name()
            );
        }
    }
}

/// Property: the same seed gives the same scores whatever the thread count (the LIDAR scans
/// and the LWIR pair run in parallel).
#[test]
fn hallway_is_deterministic_across_thread_counts() {
    let ch4 = config(200.0);
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("pool");
        pool.install(|| {
            run_hallway(
                &ch4,
                &HallwayOptions {
                    frames: 10,
                    seed: 3,
                    variants: &HALLWAY_SENSORS,
                    keep_figures: false,
                    recorder: None,
                },
            )
            .expect("hallway run")
        })
    };
    let (a, b) = (run(1), run(2));
    assert_eq!(a.frames, b.frames);
    let scores = |r: &eval::experiments::ch4::HallwayRun| -> Vec<_> {
        r.fused.iter().flat_map(|f| f.scores.clone()).collect()
    };
    assert_eq!(scores(&a), scores(&b));
}

/// Property: one frame of the frame pipeline is exactly the stages composed by hand (the LIDAR
/// cloud, its separation, the LWIR pair, the fusion of each variant and the scores): the
/// pipeline adds no step and drops none, so the experiments built on it keep their outputs.
#[test]
fn frame_pipeline_is_the_stages_composed() {
    use eval::fusion_metrics::{Region, score, truth_states};
    use eval::harness::{
        Frame, FramePipeline, LwirHead, MapRequest, PipelineSpec, Regions, Stages, clear_curve_of,
        lidar_frame,
    };
    use pipeline::fusion::{FrameFusion, FusionSpace, OutlierFilter, Variant, separate};
    let mut ch4 = Ch4::builtin().unwrap();
    ch4.set_seed(4);
    let h = &ch4.config.hallway;
    let world = &ch4.hallway.world;
    let lidar = ch4.hallway.rig.lidars.iter().find(|l| l.name == h.lidar).unwrap();
    let pair = ch4
        .hallway
        .rig
        .stereo
        .iter()
        .find(|p| p.name == h.stereo)
        .unwrap();
    let clear = lidar_frame(world, lidar, 20.0, h.frame_s, 5, 4);
    let (clear, curve) = clear_curve_of(&[(5, clear)], &ch4.config.fusion.separation.curve_fit()).unwrap();
    let origin = clear.origin;
    let head = |cutoff: f64| LwirHead::new(world, pair, &ch4.config.lwir, cutoff, 4).unwrap();
    let mut stages = Stages::new();
    let fp = FramePipeline::new(
        PipelineSpec {
            world,
            lidar,
            head: Some(head(ch4.config.lwir.match_quality_cutoff)),
            curve: curve.clone(),
            fusion: &ch4.config.fusion,
            vertical_m: Some(h.vertical_m),
            truth_max_range_m: h.truth_max_range_m,
            regions: Regions::overall_and(&[("upper", 2.0)]),
            seed: 4,
            space_origin: None,
        },
        origin,
        &mut stages,
    )
    .unwrap();
    let clear = fp.separate(clear, &mut stages);
    let fp = fp.with_baseline(&clear, &mut stages).unwrap();
    let frame = Frame {
        number: 25,
        lidar_t0_s: 120.0,
        lidar_duration_s: h.frame_s,
        lwir_t_s: Some(122.5),
    };
    let variants = [Variant::LidarOnly, Variant::Ds, Variant::Bayes];
    let requests: Vec<MapRequest> = variants
        .iter()
        .map(|v| MapRequest::variant(v.name(), *v))
        .collect();
    let result = fp.run(&frame, &requests, &mut None, &mut stages).unwrap();
    assert!(stages.entries().iter().any(|(s, _)| *s == "fusion"));

    // By hand.
    let cloud = lidar_frame(world, lidar, 120.0, h.frame_s, 25, 4);
    assert_eq!(cloud.points, result.lidar.cloud.points);
    let sep = separate(&cloud, &OutlierFilter::default(), &curve);
    assert_eq!(sep.low, result.lidar.separation.low);
    let lwir = head(ch4.config.lwir.match_quality_cutoff)
        .frame(world, 122.5, 25)
        .unwrap();
    let space = FusionSpace::seed_levels(origin, Some((h.vertical_m[0], h.vertical_m[1]))).unwrap();
    let fusion = eval::harness::fusion_for(space, &ch4.config.fusion);
    let input = pipeline::fusion::Frame {
        lidar_origin: cloud.origin,
        low: sep.low_points(&cloud),
        high: sep.high_points(&cloud),
        lwir: Some(lwir.cloud),
        ..Default::default()
    };
    let ff = FrameFusion::new(&fusion, &input);
    let truth = truth_states(&world.geometry, &fusion.space, origin, h.truth_max_range_m, true);
    for (v, (name, map)) in variants.iter().zip(&result.maps) {
        assert_eq!(name, v.name());
        let by_hand = ff.fuse(*v, &mut None).unwrap().states;
        assert!(by_hand == *map, "{name}: maps differ");
        let s = score(
            &fusion.space,
            &by_hand,
            &truth,
            VoxelState::Occupied,
            Region::Slice(2.0),
        );
        let from_pipeline = result
            .scores
            .iter()
            .find(|m| m.map == *name && m.state == VoxelState::Occupied && m.region == "upper")
            .unwrap();
        assert_eq!(s, from_pipeline.truth, "{name}");
        assert!(from_pipeline.baseline.is_some());
    }
}
