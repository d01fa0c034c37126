//! The smoke-characterisation instruments of appendix A: the laser extinction system, the
//! gravimetric filter sampler, and the DustTrak DRX photometer.

mod dust_monitor;
mod gravimetric;
mod laser_extinction;

pub use dust_monitor::{DustMonitor, DustReading};
pub use gravimetric::GravimetricSampler;
pub use laser_extinction::LaserExtinction;
