//! The physics of smokebench: scenes, materials, smoke fields, exact optical depth, sensor
//! instruments and exact ground truth.
//!
//! A [`World`] holds the scene's geometry and materials and its smoke field; [`World::at`]
//! freezes it at a time `t` into a [`WorldAt`], which sensors query. Geometry is ray-cast
//! through a BVH (obvhs) over parry3d primitives; smoke optical depth along a segment is exact
//! for every field (closed form for laminar layers, per-voxel sums by 3D DDA for grids and for
//! turbulent layers), never fixed-step marching; smoke optics come from soot's refractive index
//! and fractal-aggregate optics. Sensors produce the sensor-data types of `pipeline`.

pub mod camera;
pub mod error;
pub mod flames;
pub mod geometry;
pub mod instruments;
pub mod lidar;
pub mod lighting;
pub mod material;
pub mod radiometry;
pub mod random_field;
pub mod rangefinder;
pub mod rig;
pub mod rng;
pub mod robot;
pub mod smoke;
pub mod thermal;
pub mod timeline;
pub mod transform;
pub mod truth;
pub mod world;

pub use error::SimError;
pub use geometry::{Geometry, Hit, ObjectSpec, ShapeKind};
pub use material::{Material, SootDeposit, SurfaceProperties, Temperature};
pub use rig::{CameraMount, Rig, StereoRig};
pub use smoke::{SmokeField, SmokeOptics, SmokeState};
pub use timeline::{Timeline, ValueBound};
pub use transform::RigidTransform;
pub use world::{World, WorldAt};

/// 0 degrees Celsius in kelvin.
pub const ZERO_CELSIUS_K: f64 = 273.15;
