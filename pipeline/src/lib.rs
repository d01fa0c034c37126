//! The perception system of the seed's chapters 3-4, and the sensor-data types it runs on.
//!
//! `pipeline` knows nothing of the simulator: images, camera intrinsics, voxel grids and point
//! clouds are defined here, and the simulator (`sim`) produces exactly these types, as a sensor
//! driver would. The same code therefore runs on recorded camera and LIDAR data.
//!
//! # Points and transforms
//!
//! Every point, direction and pose in this crate's API is nalgebra's: [`Point3`] for
//! positions (a return, a cloud's origin, a grid's corner), [`Vector3`] for directions and
//! per-axis sizes (a camera ray, a voxel's edges), [`Isometry3`] for rigid transforms named by
//! the frames they join (`frame_from_lidar`). nalgebra because this is the recorded-data side:
//! the stereo geometry needs its matrices and decompositions (rectification, calibration), and
//! poses from a recording's `/tf` arrive as quaternion and translation. The simulator works in
//! glam, the types parry3d 0.31 and rapier3d 0.36 take. The two meet where the simulator's
//! sensors and ground truth hand data to this crate, and the conversion is written once:
//! nalgebra's `convert-glam033` `From` impls (`Point3::from(point_in_world)`,
//! `DVec3::from(p.position)`), and `sim::RigidTransform::to_isometry` for poses. No code
//! copies components by hand across the boundary. Kernels that step along each axis in turn
//! (the voxel DDA, the grid's index arithmetic) index a point's coordinates as `p[a]`.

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
pub use nalgebra::{Isometry3, Point3, Vector3};
pub use simd::{SIMD_ENV, simd_backend};
