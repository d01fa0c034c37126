//! Exact ground truth from the geometry: per-pixel depth and disparity, voxel labels.

mod depth;
mod voxel_labels;

pub use depth::{depth_image, disparity_from_depth};
pub use voxel_labels::{LabelOptions, VoxelLabel, voxel_labels};
