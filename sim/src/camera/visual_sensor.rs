//! A visible-band image sensor: exposure, shot and read noise, gamma, 8 bits.

use super::VisualParams;
use crate::rng::stream;
use pipeline::Image;
use rand_distr::{Distribution, StandardNormal};
use rayon::prelude::*;

/// The image sensor of a visual camera.
#[derive(Clone, Debug)]
pub struct VisualSensor {
    params: VisualParams,
    name: String,
    seed: u64,
}

impl VisualSensor {
    /// The sensor of camera `name`.
    pub fn new(params: VisualParams, name: &str, seed: u64) -> Self {
        Self {
            params,
            name: name.to_string(),
            seed,
        }
    }

    /// Electrons per unit relative radiance for this frame: fixed so that a white surface in
    /// clear air reaches `white_level` of full well, or (auto exposure) so that the frame's
    /// mean sits at half of that, within 6 stops of the fixed exposure.
    pub fn exposure(&self, radiance: &Image<f32>) -> f64 {
        let p = &self.params;
        let fixed = p.white_level * p.full_well_e / p.ambient_radiance;
        if !p.auto_exposure {
            return fixed;
        }
        let mean = radiance.as_slice().iter().map(|&x| f64::from(x)).sum::<f64>()
            / radiance.as_slice().len().max(1) as f64;
        if mean <= 0.0 {
            return fixed * 64.0;
        }
        (0.5 * p.white_level * p.full_well_e / mean).clamp(fixed / 64.0, fixed * 64.0)
    }

    /// An 8-bit frame: electrons `k L` with shot noise (Gaussian of variance equal to the
    /// signal) and read noise, clipped at full well, gamma-encoded.
    pub fn expose(&self, radiance: &Image<f32>, frame: u64, noise: bool) -> Image<u8> {
        let p = self.params;
        let k = self.exposure(radiance);
        let width = radiance.width();
        let mut out = Image::filled(width, radiance.height(), 0_u8);
        out.as_mut_slice()
            .par_chunks_mut(width)
            .enumerate()
            .for_each(|(u, row)| {
                let mut rng = noise.then(|| stream(self.seed, frame, &format!("visual/{}/{u}", self.name)));
                for (v, dn) in row.iter_mut().enumerate() {
                    let e = k * f64::from(radiance.get(u, v)).max(0.0);
                    let mut signal = e;
                    if let Some(rng) = rng.as_mut() {
                        let z: f64 = StandardNormal.sample(rng);
                        signal += z * (e + p.read_noise_e * p.read_noise_e).sqrt();
                    }
                    let level = (signal / p.full_well_e).clamp(0.0, 1.0);
                    *dn = (255.0 * level.powf(1.0 / p.gamma)).round() as u8;
                }
            });
        out
    }
}
