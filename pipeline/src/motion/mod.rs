//! A sensor that moves: pose streams (true or odometry) and the deskewing of a spinning
//! LIDAR's cloud from its beam times (the seed's section 5.2, "properly handling motion
//! effects on the sensors").

mod deskew;
mod pose_stream;

pub use deskew::{Deskew, MovingCloud, deskew};
pub use pose_stream::{Bracket, MAX_POSES, PoseStream, bracket};
