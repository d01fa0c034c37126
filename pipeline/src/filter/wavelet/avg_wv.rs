//! StereoAvgWv: mean, median or mode averaging in the Haar wavelet domain (seed appendix C).

use super::{Haar, WAVELET_SIZE, check_odd_box, check_wavelet_size};
use crate::filter::box_stats::local_mean_clipped;
use crate::filter::{FilterInfo, Method, ParamInfo, Params, StereoFilter, check_window, current};
use crate::{Image, PipelineError};
use rayon::prelude::*;

/// StereoAvgWv (seed appendix C): every level of the per-pixel Haar transform ([`Haar`]) is
/// replaced by the mean, median or mode of the `averaging_box_size_in_wavelet_domain` window
/// around each pixel, then the image is reconstructed. The window is clipped to the image
/// (border windows use only the coefficients inside).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct StereoAvgWv {
    /// "Box size (wavelet size)": 4 or 8.
    pub box_size: usize,
    /// "Method".
    pub method: Method,
    /// "Averaging box size in wavelet domain" (odd; table 6: 3 to 11).
    pub averaging_box_size_in_wavelet_domain: usize,
}

/// Table 6 parameters of StereoAvgWv; defaults are table 17's top overall setting.
pub const INFO: FilterInfo = FilterInfo {
    name: "StereoAvgWv",
    description: "mean/median/mode averaging of each Haar wavelet level",
    params: &[
        WAVELET_SIZE,
        ParamInfo {
            key: "method",
            table6: "mean, mode, median",
            default: "mean",
        },
        ParamInfo {
            key: "averaging_box_size_in_wavelet_domain",
            table6: "3,5,7,9,11",
            default: "5",
        },
    ],
    temporal: false,
};

impl StereoAvgWv {
    /// Reads the parameters of [`INFO`] (unset ones take their defaults) and checks them.
    pub fn from_params(p: &mut Params) -> Result<Self, PipelineError> {
        let f = Self {
            box_size: p.window("box_size", 4, 1)?,
            method: Method::read(p, "mean")?,
            averaging_box_size_in_wavelet_domain: p.odd("averaging_box_size_in_wavelet_domain", 5, 1)?,
        };
        f.check()?;
        Ok(f)
    }

    /// Fails on a wavelet size other than 4 or 8 or an even averaging box.
    fn check(&self) -> Result<(), PipelineError> {
        check_wavelet_size("StereoAvgWv", self.box_size)?;
        check_odd_box(
            "StereoAvgWv",
            "averaging_box_size_in_wavelet_domain",
            self.averaging_box_size_in_wavelet_domain,
        )?;
        Ok(())
    }
}

/// The median or mode ([`Method::of`]) of the `box_size` window around each pixel, clipped to
/// the image; one scratch buffer per row.
fn local_statistic_clipped(image: &Image<f32>, box_size: usize, method: Method) -> Image<f32> {
    let (w, h) = (image.width(), image.height());
    let a = box_size / 2;
    let mut out = Image::filled(w, h, 0.0_f32);
    out.as_mut_slice()
        .par_chunks_mut(w)
        .enumerate()
        .for_each(|(u, row)| {
            let mut scratch = Vec::with_capacity(box_size * box_size);
            let rows = u.saturating_sub(a)..(u + a + 1).min(h);
            for (v, o) in row.iter_mut().enumerate() {
                let cols = v.saturating_sub(a)..(v + a + 1).min(w);
                scratch.clear();
                for uu in rows.clone() {
                    scratch.extend_from_slice(&image.row(uu)[cols.clone()]);
                }
                *o = method.of(&mut scratch);
            }
        });
    out
}

impl StereoFilter for StereoAvgWv {
    fn name(&self) -> &'static str {
        "StereoAvgWv"
    }
    fn apply(&self, frames: &[&Image<f32>]) -> Result<Image<f32>, PipelineError> {
        let img = current(frames)?;
        self.check()?;
        check_window(self.name(), "box_size", self.box_size, img)?;
        let b = self.averaging_box_size_in_wavelet_domain;
        check_window(self.name(), "averaging_box_size_in_wavelet_domain", b, img)?;
        let haar = Haar::new(self.box_size)?;
        Ok(haar.filter_levels(img, |_, _, level| match self.method {
            Method::Mean => local_mean_clipped(level, b),
            method => local_statistic_clipped(level, b, method),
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

    /// Property: the median/mode window statistic equals a brute-force one (clipped window),
    /// and a mean over a 1-pixel window leaves the image unchanged.
    #[test]
    fn window_statistics() {
        let img = random(8, 6, 1);
        let med = local_statistic_clipped(&img, 3, Method::Median);
        for u in 0..6usize {
            for v in 0..8usize {
                let mut vals: Vec<f32> = (u.saturating_sub(1)..(u + 2).min(6))
                    .flat_map(|uu| (v.saturating_sub(1)..(v + 2).min(8)).map(move |vv| (uu, vv)))
                    .map(|(uu, vv)| img.get(uu, vv))
                    .collect();
                assert_eq!(med.get(u, v), Method::Median.of(&mut vals));
            }
        }
        let f = StereoAvgWv {
            box_size: 4,
            method: Method::Mean,
            averaging_box_size_in_wavelet_domain: 1,
        };
        let out = f.apply(&[&img]).unwrap();
        assert!(
            out.as_slice()
                .iter()
                .zip(img.as_slice())
                .all(|(a, b)| (a - b).abs() < 1e-3)
        );
    }

    /// Property: every method keeps a constant image; averaging smooths a noisy one.
    #[test]
    fn constants_stay_noise_smooths() {
        let flat = Image::filled(14, 12, 321.0_f32);
        let noisy = random(30, 24, 7);
        let var = |x: &Image<f32>| {
            let m = x.as_slice().iter().map(|&x| f64::from(x)).sum::<f64>() / x.as_slice().len() as f64;
            x.as_slice()
                .iter()
                .map(|&x| (f64::from(x) - m).powi(2))
                .sum::<f64>()
        };
        for method in [Method::Mean, Method::Median, Method::Mode] {
            for box_size in [4, 8] {
                let f = StereoAvgWv {
                    box_size,
                    method,
                    averaging_box_size_in_wavelet_domain: 5,
                };
                let out = f.apply(&[&flat]).unwrap();
                assert!(
                    out.as_slice().iter().all(|&x| (x - 321.0).abs() < 1e-2),
                    "{method:?} {box_size}"
                );
            }
        }
        let mean = StereoAvgWv::from_params(&mut Params::new("StereoAvgWv", &[])).unwrap();
        assert!(var(&mean.apply(&[&noisy]).unwrap()) < 0.5 * var(&noisy));
    }

    /// Property: bad parameters are refused, naming the parameter.
    #[test]
    fn bad_parameters() {
        let build = |pairs: &[(&str, &str)]| {
            let pairs: Vec<(String, String)> = pairs
                .iter()
                .map(|(k, v)| (k.to_string(), v.to_string()))
                .collect();
            StereoAvgWv::from_params(&mut Params::new("StereoAvgWv", &pairs))
        };
        let e = build(&[("box_size", "5")]).unwrap_err().to_string();
        assert!(e.contains("StereoAvgWv.box_size"), "{e}");
        let e = build(&[("averaging_box_size_in_wavelet_domain", "6")])
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("StereoAvgWv.averaging_box_size_in_wavelet_domain"),
            "{e}"
        );
        let e = build(&[("method", "max")]).unwrap_err().to_string();
        assert!(e.contains("StereoAvgWv.method"), "{e}");
    }
}
