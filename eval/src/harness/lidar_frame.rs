//! One LIDAR cloud of a frame, and the separation curve fitted from clear clouds.

use crate::EvalError;
use pipeline::PointCloud;
use pipeline::fusion::{CurveFit, ThresholdCurve};
use sim::World;
use sim::lidar::Lidar;

/// The clear clouds together, and the separation curve fitted from them by `fit` (section
/// 4.2.4.1).
pub fn clear_curve_of(
    clouds: &[(usize, PointCloud)],
    fit: &CurveFit,
) -> Result<(PointCloud, ThresholdCurve), EvalError> {
    let union = PointCloud {
        points: clouds
            .iter()
            .flat_map(|(_, c)| c.points.iter().copied())
            .collect(),
        origin: clouds.first().map(|(_, c)| c.origin).unwrap_or_default(),
    };
    let frames: Vec<usize> = clouds.iter().map(|(k, _)| *k).collect();
    let curve = ThresholdCurve::fit(&union, fit)
        .map_err(|e| EvalError::Usage(format!("clear frames {frames:?}: {e}")))?;
    Ok((union, curve))
}

/// One 5-s (or `duration`-s) cloud of `lidar` from `t0`, the furthest return per beam
/// (section 4.3.1.1), noise seeded from (seed, frame).
pub fn lidar_frame(
    world: &World,
    lidar: &Lidar,
    t0: f64,
    duration: f64,
    frame: u64,
    seed: u64,
) -> PointCloud {
    let first_scan = (t0 * lidar.model.scan_hz).round().max(0.0) as u32;
    lidar
        .cloud(
            world,
            t0,
            duration,
            first_scan,
            sim::rng::stream_seed(seed, frame, &lidar.name),
        )
        .furthest_per_beam()
}
