//! Camera calibration and stereo rectification (section 3.2.3): the simplified radial
//! distortion model, its removal, its estimation with the focal length from images of a grid
//! target, and rectification of a pair to the epipolar constraint.

mod distortion;
mod grid;
mod rectify;
mod remap;

pub use distortion::RadialDistortion;
pub use grid::{GridCalibration, GridTarget, calibrate_from_grid};
pub use rectify::{CameraModel, Rectification, StereoCalibration, undistort, undistort_map};
pub use remap::Remap;
