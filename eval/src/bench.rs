//! `smokebench bench`: speed figures of the hot paths, measured on this machine.

use crate::EvalError;
use glam::DVec3;
use rayon::prelude::*;
use sim::smoke::wavelengths;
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

/// Times `f` over `repeats` runs after a warm-up and returns the median seconds per run.
fn median_seconds(repeats: usize, mut f: impl FnMut() -> f64) -> f64 {
    std::hint::black_box(f());
    let mut times: Vec<f64> = (0..repeats.max(1))
        .map(|_| {
            let start = Instant::now();
            std::hint::black_box(f());
            start.elapsed().as_secs_f64()
        })
        .collect();
    times.sort_by(f64::total_cmp);
    times[times.len() / 2]
}

/// Runs every benchmark (fewer repeats with `quick`).
pub fn run(quick: bool) -> Result<Vec<BenchFigure>, EvalError> {
    let repeats = if quick { 5 } else { 31 };
    let scenario = scenarios::load("hallway-large-scale")?;
    let Some(mount) = scenario.rig.main() else {
        return Err(EvalError::Usage("hallway-large-scale has no main camera".into()));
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
        "{}x{} primary rays of {} in hallway-large-scale, rayon over rows, {threads} threads, median of {repeats}",
        camera.width, camera.height, mount.name
    );

    let hit = median_seconds(repeats, || {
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
    let distance = median_seconds(repeats, || {
        rays.par_chunks(width)
            .map(|row| {
                row.iter()
                    .map(|d| geometry.closest_distance(origin, *d, 100.0).unwrap_or(0.0))
                    .sum::<f64>()
            })
            .sum()
    });
    // Dense smoke: 5 minutes into the latex test, the layer is at its thickest.
    let world = scenario.world.at(300.0);
    let with_smoke = median_seconds(repeats, || {
        rays.par_chunks(width)
            .map(|row| {
                row.iter()
                    .map(|d| match geometry.closest_hit(origin, *d, 100.0) {
                        Some(h) => world
                            .smoke
                            .optical_depth(origin, h.point_in_world, wavelengths::LWIR_UM),
                        None => 0.0,
                    })
                    .sum::<f64>()
            })
            .sum()
    });
    Ok(vec![
        BenchFigure {
            name: "closest hit with normal".into(),
            value: n / hit / 1e6,
            unit: "Mrays/s".into(),
            detail: per_frame.clone(),
        },
        BenchFigure {
            name: "closest distance only".into(),
            value: n / distance / 1e6,
            unit: "Mrays/s".into(),
            detail: per_frame.clone(),
        },
        BenchFigure {
            name: "closest hit + two-zone optical depth".into(),
            value: n / with_smoke / 1e6,
            unit: "Mrays/s".into(),
            detail: format!("{per_frame}; exact optical depth camera-to-hit at 11 um, t = 300 s"),
        },
    ])
}
