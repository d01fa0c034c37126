//! Radar and sonar rangefinders of chapter 2.

mod radar;
mod sonar;

pub use radar::{Radar, RadarReading};
pub use sonar::{Sonar, SonarReading, speed_of_sound};
