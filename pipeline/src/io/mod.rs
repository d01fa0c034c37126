//! Reading and writing sensor data: PNG (8/16-bit grayscale) and PFM float images.

mod pfm;
mod png;

pub use pfm::{read_pfm, write_pfm};
pub use png::{read_gray, write_gray8, write_gray16};
