//! LWIR stereo matching of chapter 3: Sobel gradient magnitude, bi-directional SAD
//! (appendix B), disparity fill-in by diamond morphology (section 3.2.5), and the conversion of
//! disparities to distances and point clouds.

mod cloud;
mod fill_in;
mod sad;
mod sad_sweep;
mod sobel;

pub use cloud::{StereoCloud, StereoPoint, disparity_to_cloud, disparity_to_depth};
pub use fill_in::fill_in_diamond;
pub use sad::{BiSad, Disparity};
pub use sobel::sobel_magnitude;
