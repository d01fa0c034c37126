//! FMCW radar: the range of the strongest reflector in the beam.

use crate::RigidTransform;
use crate::WorldAt;
use crate::geometry::Viewpoint;
use crate::rng::SimRng;
use glam::{DQuat, DVec3};
use rand_distr::{Distribution, Normal};

/// A radar reading.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RadarReading {
    /// Reported range, m.
    pub range_m: f64,
    /// The strongest reflector's true range along its ray, m.
    pub true_range_m: f64,
    /// The strongest reflector's object id.
    pub object: u32,
}

/// A radar with a Gaussian beam: the Endress+Hauser Micropilot M level meter (26 GHz, 8 deg
/// beam, table 1) or the 24 GHz FMCW radar with a horn (section 2.2.4).
///
/// Each ray of the beam carries power `G(theta)^2 sigma cos^2 T^2 / R^4` (the radar equation
/// with a two-way antenna gain `G = exp(-ln 2 (theta / theta_half)^2)`, reflectivity `sigma`,
/// incidence `cos`, and the two-way transmittance of the smoke at the radar wavelength); the
/// radar reports the range of the strongest ray plus Gaussian noise.
#[derive(Clone, Debug, PartialEq)]
pub struct Radar {
    /// Name.
    pub name: String,
    /// Pose: the beam axis is the frame's +x.
    pub world_from_radar: RigidTransform,
    /// Carrier frequency, GHz.
    pub frequency_ghz: f64,
    /// Half-power half-angle of the beam, degrees.
    pub half_angle_deg: f64,
    /// Standard deviation of the range noise, m.
    pub range_noise_m: f64,
    /// Largest range, m.
    pub max_range_m: f64,
}

impl Radar {
    /// A preset: `micropilot_m` (26 GHz level meter, 8 deg full beam angle, 2 mm noise, 20 m)
    /// or `fmcw_24ghz` (24 GHz horn, 12 deg, 0.8 mm, 30 m).
    pub fn preset(model: &str, name: &str, world_from_radar: RigidTransform) -> Option<Self> {
        let (f, half, max, noise) = match model {
            "micropilot_m" => (26.0, 4.0, 20.0, 0.002),
            "fmcw_24ghz" => (24.0, 6.0, 30.0, 0.0008),
            _ => return None,
        };
        Some(Self {
            name: name.to_string(),
            world_from_radar,
            frequency_ghz: f,
            half_angle_deg: half,
            range_noise_m: noise,
            max_range_m: max,
        })
    }

    /// Wavelength, um.
    pub fn wavelength_um(&self) -> f64 {
        299_792_458.0 / (self.frequency_ghz * 1e9) * 1e6
    }

    /// One reading at the world's time.
    pub fn measure(&self, world: &WorldAt, view: &Viewpoint, rng: &mut SimRng) -> Option<RadarReading> {
        let origin = self.world_from_radar.translation;
        let half = self.half_angle_deg.to_radians();
        let k_ext = world.smoke.optics.mass_extinction(self.wavelength_um());
        let mut best: Option<(f64, f64, u32)> = None;
        // Rings out to 2.5 half-angles (two-way gain 2e-8 there), 24 rays per ring.
        let rings = 12;
        for ring in 0..=rings {
            let theta = 2.5 * half * ring as f64 / rings as f64;
            let n = if ring == 0 { 1 } else { 24 };
            for k in 0..n {
                let phi = std::f64::consts::TAU * k as f64 / n as f64;
                let d_in = DQuat::from_rotation_x(phi) * DVec3::new(theta.cos(), theta.sin(), 0.0);
                let dir = self.world_from_radar.transform_vector(d_in);
                let Some(hit) = view.closest_hit(dir, self.max_range_m) else {
                    continue;
                };
                let s = world.surface(&hit);
                let gain = (-std::f64::consts::LN_2 * (theta / half).powi(2)).exp();
                let cos = hit.normal_in_world.dot(-dir).clamp(0.0, 1.0);
                let t2 = (-2.0 * k_ext * world.smoke.state.mass_path(origin, hit.point_in_world)).exp();
                let power = gain * gain * s.radar_reflectivity * cos * cos * t2 / hit.distance.powi(4);
                if best.is_none_or(|b| power > b.0) {
                    best = Some((power, hit.distance, hit.object));
                }
            }
        }
        let (_, r, object) = best?;
        let noise = Normal::new(0.0, self.range_noise_m)
            .map(|n| n.sample(rng))
            .unwrap_or(0.0);
        Some(RadarReading {
            range_m: r + noise,
            true_range_m: r,
            object,
        })
    }
}
