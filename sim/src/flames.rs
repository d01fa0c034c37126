//! Hot surfaces as light sources: flames and burning fuel light the scene in the visible and
//! near infrared (the flame-light effects of table 3).

use crate::WorldAt;
use crate::radiometry::Band;
use glam::DVec3;

/// Surfaces hotter than this are treated as light sources, K.
pub const GLOW_THRESHOLD_K: f64 = 700.0;

/// A hot object approximated, for the light it casts, by a glowing sphere.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HotSource {
    /// Centre, world frame.
    pub center: DVec3,
    /// Radius of the sphere of the same projected size, m.
    pub radius_m: f64,
    /// Surface temperature, K.
    pub temperature_k: f64,
    /// Emissivity.
    pub emissivity: f64,
}

impl HotSource {
    /// Radiance of the source in `band`, W / (m^2 sr).
    pub fn radiance(&self, band: Band) -> f64 {
        self.emissivity * band.radiance(self.temperature_k)
    }
}

/// The hot objects of the world at its time.
pub fn hot_sources(world: &WorldAt) -> Vec<HotSource> {
    world
        .geometry
        .objects()
        .iter()
        .filter_map(|o| {
            let m = &world.materials[o.spec.material];
            let t = m.temperature.at(world.t);
            (t > GLOW_THRESHOLD_K).then(|| {
                let (lo, hi) = o.aabb();
                HotSource {
                    center: (lo + hi) * 0.5,
                    radius_m: 0.5 * (hi - lo).length() / 3f64.sqrt(),
                    temperature_k: t,
                    emissivity: m.emissivity,
                }
            })
        })
        .collect()
}

/// The irradiance from `sources` at `point`, expressed as the radiance of a white Lambertian
/// surface it would light (E / pi), W / (m^2 sr) in `band`: `sum L_src r^2 / d^2` (a sphere of
/// radius r at distance d subtends pi r^2 / d^2 at normal incidence; occlusion and the surface's
/// orientation are ignored).
pub fn illumination(sources: &[HotSource], point: DVec3, band: Band) -> f64 {
    sources
        .iter()
        .map(|s| {
            let d2 = (point - s.center).length_squared().max(s.radius_m * s.radius_m);
            s.radiance(band) * s.radius_m * s.radius_m / d2
        })
        .sum()
}
