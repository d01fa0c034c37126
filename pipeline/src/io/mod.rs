//! Reading and writing sensor data: PNG (8/16-bit grayscale), PFM float images, PLY clouds.

mod pfm;
mod ply;
mod png;

pub use pfm::{parse_pfm, read_pfm, write_pfm};
pub use ply::{
    PlyTable, parse_ply, read_lidar_ply, read_ply, read_stereo_ply, write_lidar_ply, write_stereo_ply,
};
pub use png::{decode_gray, read_gray, write_gray8, write_gray16};
