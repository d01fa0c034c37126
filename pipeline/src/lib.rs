//! The perception system of the seed's chapters 3-4, and the sensor-data types it runs on.
//!
//! `pipeline` knows nothing of the simulator: images, camera intrinsics, voxel grids and point
//! clouds are defined here, and the simulator (`sim`) produces exactly these types, as a sensor
//! driver would. The same code therefore runs on recorded camera and LIDAR data.

pub mod alignment;
pub mod calibration;
pub mod camera;
pub mod error;
pub mod feature;
pub mod filter;
pub mod fusion;
pub mod grid;
pub mod image;
pub mod io;
pub mod lidar;
pub mod motion;
mod simd;
pub mod stereo;
pub mod test_input;

pub use camera::PinholeCamera;
pub use error::PipelineError;
pub use filter::StereoFilter;
pub use grid::{GridSpec, VoxelIndex, traverse_segment};
pub use image::{Image, MAX_IMAGE_PIXELS};
pub use lidar::{LidarPoint, PointCloud, ReturnLabel};
pub use simd::{SIMD_ENV, simd_backend};
