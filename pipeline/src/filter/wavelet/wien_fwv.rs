//! StereoWienFWv: Wiener filtering in the Haar wavelet domain (seed appendix C).

use super::{Haar, WAVELET_SIZE, check_odd_box, check_wavelet_size};
use crate::filter::{FilterInfo, ParamInfo, Params, StereoFilter, check_window, current, wiener2};
use crate::{Image, PipelineError};

/// StereoWienFWv (seed appendix C): every level of the per-pixel Haar transform ([`Haar`]) is
/// filtered with MATLAB's `wiener2` ([`wiener2`], zero-padded local statistics) over
/// `wiener_box_size_in_wavelet_domain`, then the image is reconstructed.
///
/// The seed's "Noise level" is a matrix, one value per level, "varied so that the
/// lower-frequency noise estimates were always lower or equal to the higher frequency noise
/// estimates"; its top settings use one value for all levels (table 17: 10000 "(all)") or a
/// low-frequency and a high-frequency value (table 19: 100 and 40000). Here `noise_level`
/// applies to every level and `noise_level_low_frequency`, when set, replaces it for the
/// lowest-frequency level `(0, 0)` (the block average) only.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StereoWienFWv {
    /// "Box size (wavelet size)": 4 or 8.
    pub box_size: usize,
    /// "Wiener box size in wavelet domain" (odd; table 6: 3 to 11).
    pub wiener_box_size_in_wavelet_domain: usize,
    /// "Noise level" (a variance, in squared wavelet-coefficient units) of every level.
    pub noise_level: f64,
    /// The noise level of level `(0, 0)`; `None` = `noise_level`. At most `noise_level`.
    pub noise_level_low_frequency: Option<f64>,
}

/// Table 6 parameters of StereoWienFWv; defaults are table 17's top overall setting.
pub const INFO: FilterInfo = FilterInfo {
    name: "StereoWienFWv",
    description: "Wiener filter (wiener2) of each Haar wavelet level",
    params: &[
        WAVELET_SIZE,
        ParamInfo {
            key: "wiener_box_size_in_wavelet_domain",
            table6: "3,5,7,9,11",
            default: "3",
        },
        ParamInfo {
            key: "noise_level",
            table6: "5,10,50,80,100,1000,10000,20000,40000",
            default: "10000",
        },
        ParamInfo {
            key: "noise_level_low_frequency",
            table6: "5,10,50,80,100,1000,10000,20000,40000 (<= noise_level; level (0,0) only)",
            default: "unset: noise_level",
        },
    ],
    temporal: false,
};

impl StereoWienFWv {
    /// Reads the parameters of [`INFO`] (unset ones take their defaults) and checks them.
    pub fn from_params(p: &mut Params) -> Result<Self, PipelineError> {
        let box_size = p.window("box_size", 4, 1)?;
        let wiener_box_size_in_wavelet_domain = p.odd("wiener_box_size_in_wavelet_domain", 3, 1)?;
        let noise_level = p.f64("noise_level", 10000.0)?;
        // NaN marks "not given" (Params::f64 returns the default unchecked).
        let low = p.f64("noise_level_low_frequency", f64::NAN)?;
        let f = Self {
            box_size,
            wiener_box_size_in_wavelet_domain,
            noise_level,
            noise_level_low_frequency: (!low.is_nan()).then_some(low),
        };
        f.check()?;
        Ok(f)
    }

    /// Fails on a wavelet size other than 4 or 8, an even Wiener box, negative noise levels or
    /// a low-frequency noise level above `noise_level`.
    fn check(&self) -> Result<(), PipelineError> {
        check_wavelet_size("StereoWienFWv", self.box_size)?;
        check_odd_box(
            "StereoWienFWv",
            "wiener_box_size_in_wavelet_domain",
            self.wiener_box_size_in_wavelet_domain,
        )?;
        if !(self.noise_level >= 0.0 && self.noise_level.is_finite()) {
            return Err(PipelineError::invalid(
                "StereoWienFWv.noise_level",
                self.noise_level,
                "must be a finite number >= 0",
            ));
        }
        if let Some(low) = self.noise_level_low_frequency
            && !(low >= 0.0 && low <= self.noise_level)
        {
            return Err(PipelineError::invalid(
                "StereoWienFWv.noise_level_low_frequency",
                low,
                &format!(
                    "must lie in [0, noise_level = {}] (lower frequencies have lower or equal noise levels)",
                    self.noise_level
                ),
            ));
        }
        Ok(())
    }

    /// The noise level of level `(i, j)`.
    pub fn noise_of_level(&self, i: usize, j: usize) -> f64 {
        match self.noise_level_low_frequency {
            Some(low) if (i, j) == (0, 0) => low,
            _ => self.noise_level,
        }
    }
}

impl StereoFilter for StereoWienFWv {
    fn name(&self) -> &'static str {
        "StereoWienFWv"
    }
    fn apply(&self, frames: &[&Image<f32>]) -> Result<Image<f32>, PipelineError> {
        let img = current(frames)?;
        self.check()?;
        check_window(self.name(), "box_size", self.box_size, img)?;
        let b = self.wiener_box_size_in_wavelet_domain;
        check_window(self.name(), "wiener_box_size_in_wavelet_domain", b, img)?;
        let haar = Haar::new(self.box_size)?;
        Ok(haar.filter_levels(img, |i, j, level| {
            wiener2(level, b, Some(self.noise_of_level(i, j)))
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn random(w: usize, h: usize, seed: u64) -> Image<f32> {
        crate::test_input::image(&mut crate::test_input::Lcg::new(seed), w, h, |_, state| {
            ((state >> 40) % 1000) as f32
        })
    }

    fn filter(box_size: usize, noise: f64, low: Option<f64>) -> StereoWienFWv {
        StereoWienFWv {
            box_size,
            wiener_box_size_in_wavelet_domain: 3,
            noise_level: noise,
            noise_level_low_frequency: low,
        }
    }

    /// Property: with noise 0 wiener2 keeps every coefficient (gain 1), so the image comes
    /// back unchanged, for both wavelet sizes.
    #[test]
    fn zero_noise_changes_nothing() {
        let img = random(17, 14, 2);
        for n in [4, 8] {
            let out = filter(n, 0.0, None).apply(&[&img]).unwrap();
            for (a, b) in out.as_slice().iter().zip(img.as_slice()) {
                assert!((a - b).abs() < 1e-2, "{n}: {a} vs {b}");
            }
        }
    }

    /// Property: a large noise level smooths a noisy image (lower variance inside), and a low
    /// low-frequency noise level keeps more of the image than the same level everywhere.
    #[test]
    fn noise_level_smooths() {
        let img = random(30, 24, 6);
        let var = |x: &Image<f32>| {
            let vals: Vec<f64> = (4..20)
                .flat_map(|u| (4..26).map(move |v| (u, v)))
                .map(|(u, v)| f64::from(x.get(u, v)))
                .collect();
            let m = vals.iter().sum::<f64>() / vals.len() as f64;
            vals.iter().map(|x| (x - m).powi(2)).sum::<f64>() / vals.len() as f64
        };
        let all = filter(4, 1e6, None).apply(&[&img]).unwrap();
        let low = filter(4, 1e6, Some(0.0)).apply(&[&img]).unwrap();
        assert!(var(&all) < 0.5 * var(&img), "{} vs {}", var(&all), var(&img));
        let err = |x: &Image<f32>| {
            x.as_slice()
                .iter()
                .zip(img.as_slice())
                .map(|(a, b)| (a - b).abs())
                .sum::<f32>()
        };
        assert!(err(&low) < err(&all));
    }

    /// Property: bad parameters are refused, naming the parameter.
    #[test]
    fn bad_parameters() {
        let build = |pairs: &[(&str, &str)]| {
            let pairs: Vec<(String, String)> = pairs
                .iter()
                .map(|(k, v)| (k.to_string(), v.to_string()))
                .collect();
            StereoWienFWv::from_params(&mut Params::new("StereoWienFWv", &pairs))
        };
        let f = build(&[]).unwrap();
        assert_eq!(f, filter(4, 10000.0, None));
        let e = build(&[("box_size", "5")]).unwrap_err().to_string();
        assert!(e.contains("StereoWienFWv.box_size"), "{e}");
        let e = build(&[("wiener_box_size_in_wavelet_domain", "4")])
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("StereoWienFWv.wiener_box_size_in_wavelet_domain"),
            "{e}"
        );
        let e = build(&[("noise_level", "100"), ("noise_level_low_frequency", "1000")])
            .unwrap_err()
            .to_string();
        assert!(e.contains("StereoWienFWv.noise_level_low_frequency"), "{e}");
        let e = build(&[("noise_level", "-1")]).unwrap_err().to_string();
        assert!(e.contains("StereoWienFWv.noise_level"), "{e}");
        let ok = build(&[("noise_level", "40000"), ("noise_level_low_frequency", "100")]).unwrap();
        assert_eq!(
            (ok.noise_of_level(0, 0), ok.noise_of_level(0, 1)),
            (100.0, 40000.0)
        );
    }
}
