//! A robot that moves (the seed's section 5.2): a wheeled base as a rapier3d rigid body among
//! the scene's own parry3d shapes, driven by a velocity or waypoint controller with
//! acceleration limits, its true trajectory and the pose its wheel odometry believes.
//!
//! [`drive`] runs the platform at a fixed step and records `world_from_base(t)`; sensors
//! mounted on the base by fixed transforms (`base_from_lidar`, `base_from_camera`) take their
//! poses from the [`Trajectory`] per beam or at exposure time.

mod controller;
mod drive;
mod odometry;
mod platform;
mod trajectory;

pub use controller::{Controller, MotionLimits, WaypointController};
pub use drive::{DriveResult, DriveSpec, GaitSway, drive};
pub use odometry::{OdometryModel, odometry};
pub use platform::{BaseSpec, Platform, yaw_of};
pub use trajectory::Trajectory;
