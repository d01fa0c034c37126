//! Evidential fusion of chapter 4 (section 4.2): LIDAR separation into low- and
//! high-attenuation returns, the multi-resolution voxel space, the LIDAR and LWIR sensor
//! models, Dempster's rule (and the Yager and Bayesian alternatives), thresholds to
//! occupied / free / unknown.
//!
//! A frame reads top-down as [`separate`] -> [`LidarSensorModel::apply`] and
//! [`LwirSensorModel::apply`] -> halving -> [`dempster`] per voxel and level ->
//! [`Thresholds::state`]; [`FrameFusion`] runs that flow once per frame for every
//! [`Variant`] asked for.

mod dempster;
mod evidence;
mod extrinsics;
mod level_traversal;
mod lidar_model;
mod log_odds;
mod lwir_model;
mod mass;
mod separation;
mod space;
mod variant;
mod yager;

pub use dempster::dempster;
pub use evidence::{EvidenceMap, StateMap};
pub use extrinsics::{isometry_from_matrix, parse_matrix, transform_lidar, transform_stereo};
pub use lidar_model::{LidarSensorModel, Origins};
pub use log_odds::LogOdds;
pub use lwir_model::LwirSensorModel;
pub use mass::{Mass, Thresholds, VoxelState};
pub use separation::{CurveFit, OutlierFilter, Separation, ThresholdCurve, separate};
pub use space::{FusionSpace, LevelSpec};
pub use variant::{Frame, FrameFusion, Fused, Fusion, Variant};
pub use yager::yager;

/// What a sensor model did with a cloud.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ModelReport {
    /// Points traced.
    pub used: usize,
    /// Points skipped: not finite, on the sensor, or without a usable disparity.
    pub skipped_invalid: usize,
    /// Traced points whose position lies outside every level (their rays still give free
    /// evidence inside).
    pub outside: usize,
    /// Ray-voxel updates made (over all levels).
    pub voxel_visits: u64,
}

impl ModelReport {
    fn merge(&mut self, other: &ModelReport) {
        self.used += other.used;
        self.skipped_invalid += other.skipped_invalid;
        self.outside += other.outside;
        self.voxel_visits += other.voxel_visits;
    }
}
