//! A simulated world and its state at one time.

use crate::smoke::{Smoke, SmokeSnapshot};
use crate::{Geometry, Hit, Material, SurfaceProperties};

/// Geometry, materials and smoke of a scene.
#[derive(Debug)]
pub struct World {
    /// The scene's objects.
    pub geometry: Geometry,
    /// Material table indexed by [`crate::ObjectSpec::material`].
    pub materials: Vec<Material>,
    /// The smoke (clear air is a [`crate::smoke::NoSmoke`] field).
    pub smoke: Smoke,
    /// Ambient air temperature, K.
    pub ambient_k: f64,
}

impl World {
    /// The world frozen at time `t` (s).
    pub fn at(&self, t: f64) -> WorldAt<'_> {
        WorldAt {
            t,
            geometry: &self.geometry,
            materials: &self.materials,
            smoke: self.smoke.at(t),
            ambient_k: self.ambient_k,
        }
    }
}

/// The world at one time: what sensors query.
pub struct WorldAt<'a> {
    /// The time, s.
    pub t: f64,
    /// The scene's objects.
    pub geometry: &'a Geometry,
    /// Material table.
    pub materials: &'a [Material],
    /// The smoke at this time.
    pub smoke: SmokeSnapshot<'a>,
    /// Ambient air temperature, K.
    pub ambient_k: f64,
}

impl WorldAt<'_> {
    /// The surface properties at a hit.
    pub fn surface(&self, hit: &Hit) -> SurfaceProperties {
        self.materials[hit.material].surface_at(hit.point_in_world, self.t)
    }
}
