//! The fusion process of chapter 4 on the simulated hallway, scored against exact voxel
//! truth: the LIDAR maps the clear hallway, smoke separation keeps smoke out of the occupied
//! map, and without it smoke becomes false occupied voxels (figure 78b).

use eval::fusion_metrics::{Region, score, smoke_percentage, truth_states};
use pipeline::fusion::{
    CurveFit, Frame, FrameFusion, Fusion, FusionSpace, OutlierFilter, ThresholdCurve, Variant, VoxelState,
    separate,
};

struct Hallway {
    scenario: scenarios::Scenario,
    clear: pipeline::PointCloud,
    smoky: pipeline::PointCloud,
}

fn hallway() -> Hallway {
    let scenario = scenarios::load("hallway-large-scale").unwrap();
    let lidar = scenario
        .rig
        .lidars
        .iter()
        .find(|l| l.name == "lidar_spin")
        .unwrap();
    let clear = lidar.cloud(&scenario.world, 0.0, 5.0, 0, 11);
    let smoky = lidar.cloud(&scenario.world, 300.0, 5.0, 0, 12);
    Hallway {
        scenario,
        clear,
        smoky,
    }
}

fn frame(cloud: &pipeline::PointCloud, curve: &ThresholdCurve) -> (Frame, f64) {
    let sep = separate(cloud, &OutlierFilter::default(), curve);
    let pct = smoke_percentage(cloud, &sep).unwrap_or(0.0);
    (
        Frame {
            lidar_origin: cloud.origin,
            low: sep.low_points(cloud),
            high: sep.high_points(cloud),
            lwir: None,
            ..Default::default()
        },
        pct,
    )
}

/// Property: in clear air the LIDAR alone finds most of the visible occupied voxels and much
/// of the free space, with few false occupied voxels; in dense smoke the separated map keeps
/// under 1% smoke among its low-attenuation points and has far fewer false occupied voxels
/// than the map without separation.
#[test]
fn lidar_maps_the_clear_hallway_and_separation_removes_smoke() {
    let h = hallway();
    let curve = ThresholdCurve::fit(&h.clear, &CurveFit::default()).unwrap();
    let space = FusionSpace::seed_levels(h.clear.origin, Some((0.0, 2.44))).unwrap();
    let truth = truth_states(&h.scenario.world.geometry, &space, h.clear.origin, 30.0, true);
    let fusion = Fusion::new(space);

    let (clear, _) = frame(&h.clear, &curve);
    let ff = FrameFusion::new(&fusion, &clear);
    let lidar = ff.fuse(Variant::LidarOnly, &mut None).unwrap();
    let occ = score(
        &fusion.space,
        &lidar.states,
        &truth,
        VoxelState::Occupied,
        Region::Overall,
    );
    let free = score(
        &fusion.space,
        &lidar.states,
        &truth,
        VoxelState::Free,
        Region::Overall,
    );
    eprintln!("clear: occupied {occ:?}\nclear: free {free:?}");
    assert!(
        occ.truth > 500 && free.truth > 5000,
        "truth too small: {occ:?} {free:?}"
    );
    assert!(occ.accuracy > 0.8, "clear occupied accuracy {}", occ.accuracy);
    assert!(free.accuracy > 0.5, "clear free accuracy {}", free.accuracy);
    assert!(
        occ.inaccuracy < 0.1,
        "clear occupied inaccuracy {}",
        occ.inaccuracy
    );

    let (smoky, pct) = frame(&h.smoky, &curve);
    eprintln!("smoke points in the low-attenuation cloud: {pct:.3}%");
    assert!(pct < 1.0, "{pct}% smoke kept");
    let ff = FrameFusion::new(&fusion, &smoky);
    let with = ff.fuse(Variant::Ds, &mut None).unwrap();
    let without = ff.fuse(Variant::DsNoSeparation, &mut None).unwrap();
    let (a, b) = (
        score(
            &fusion.space,
            &with.states,
            &truth,
            VoxelState::Occupied,
            Region::Overall,
        ),
        score(
            &fusion.space,
            &without.states,
            &truth,
            VoxelState::Occupied,
            Region::Overall,
        ),
    );
    eprintln!("smoke: with separation {a:?}\nsmoke: without {b:?}");
    assert!(
        b.mismatched > 2 * a.mismatched + 20,
        "no-separation false occupied {} vs {}",
        b.mismatched,
        a.mismatched
    );
}
