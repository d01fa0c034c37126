//! Regular voxel grids and exact segment traversal through them.
//!
//! Shared by the smoke grids and ground truth of the simulator and by the fusion space of
//! chapter 4 (section 4.2.1), which traverses every ray per resolution level.

mod dda;
mod spec;

pub use dda::traverse_segment;
pub use spec::{GridSpec, VoxelIndex};
