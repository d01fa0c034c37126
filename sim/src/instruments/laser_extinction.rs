//! The laser extinction system (sections 2.2.1 and A.3.3.1): a HeNe laser across the smoke to
//! a silicon photodiode.

use crate::rng::SimRng;
use crate::smoke::{SmokeSnapshot, visibility, wavelengths};
use glam::DVec3;
use rand_distr::{Distribution, Normal};

/// A laser beam from `from` to `to` and a photodiode whose reading of `I / I0` carries
/// Gaussian noise (the baseline standard deviations of section A.4.2 are 0.0041, 0.0014 and
/// 0.0020 for the latex foam, propane and wood tests).
#[derive(Clone, Debug, PartialEq)]
pub struct LaserExtinction {
    /// Name of the instrument.
    pub name: String,
    /// Laser aperture, world frame.
    pub from: DVec3,
    /// Photodiode, world frame.
    pub to: DVec3,
    /// Wavelength, um (632.8 nm).
    pub wavelength_um: f64,
    /// Standard deviation of the photodiode's `I / I0` reading.
    pub noise_std: f64,
}

impl LaserExtinction {
    /// A HeNe system between two points.
    pub fn hene(name: &str, from: DVec3, to: DVec3, noise_std: f64) -> Self {
        Self {
            name: name.to_string(),
            from,
            to,
            wavelength_um: wavelengths::HENE_UM,
            noise_std,
        }
    }

    /// Beam path length `L_p`, m.
    pub fn path_length(&self) -> f64 {
        self.from.distance(self.to)
    }

    /// The exact `I / I0` through the smoke (eq. 25 along the real path).
    pub fn true_ratio(&self, smoke: &SmokeSnapshot) -> f64 {
        smoke.transmittance(self.from, self.to, self.wavelength_um)
    }

    /// One noisy photodiode reading of `I / I0`.
    pub fn measure(&self, smoke: &SmokeSnapshot, rng: &mut SimRng) -> f64 {
        let noise = Normal::new(0.0, self.noise_std.max(0.0))
            .map(|n| n.sample(rng))
            .unwrap_or(0.0);
        self.true_ratio(smoke) + noise
    }

    /// Average extinction coefficient over the path from a reading (eq. 30), 1/m.
    pub fn extinction(&self, ratio: f64) -> f64 {
        visibility::extinction_from_intensity_ratio(ratio, self.path_length())
    }
}
