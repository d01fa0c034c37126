//! Feature detection for the filter distortion test of section 3.5.2.

mod hough;

pub use hough::{hough_circle_profile, sobel_gradients};
