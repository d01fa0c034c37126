//! StereoWMeanWv: weighted (mean shift) averaging in the Haar wavelet domain (seed
//! appendix C).

use super::{Haar, WAVELET_SIZE, check_odd_box, check_wavelet_size};
use crate::filter::average::mean_shift_image;
use crate::filter::{FilterInfo, ParamInfo, Params, StereoFilter, check_window, current};
use crate::{Image, PipelineError};

/// StereoWMeanWv (seed appendix C): every level of the per-pixel Haar transform ([`Haar`]) is
/// filtered with the spatial weighted mean of StereoWMeanST / StereoMeanShift
/// ([`mean_shift_image`], 10 passes) over a `weighted_averaging_box_size` window, then the
/// image is reconstructed.
///
/// The range kernel uses `color_closeness_strength` as `h`; the spatial closeness weight is
/// applied, raised to `1 / power_of_color_closeness`. The seed gives this filter a "Power of
/// color closeness" but no "Color closeness used" switch, and its top settings differ in
/// that power between scenes (table 17: 4, 2, 4), so the spatial weight is taken to be on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StereoWMeanWv {
    /// "Box size (wavelet size)": 4 or 8.
    pub box_size: usize,
    /// "Weighted averaging box size" (odd; table 6: 5, 9, 13, 17, 21).
    pub weighted_averaging_box_size: usize,
    /// "Color closeness strength" `h` (> 0).
    pub color_closeness_strength: f64,
    /// "Power of color closeness" `p` (> 0): the spatial weight is raised to `1 / p`.
    pub power_of_color_closeness: f64,
}

/// Mean shift passes, as StereoMeanShift (appendix C: "10 passes").
const PASSES: usize = 10;

/// Table 6 parameters of StereoWMeanWv; defaults are table 17's top overall setting.
pub const INFO: FilterInfo = FilterInfo {
    name: "StereoWMeanWv",
    description: "weighted mean (mean shift) of each Haar wavelet level",
    params: &[
        WAVELET_SIZE,
        ParamInfo {
            key: "weighted_averaging_box_size",
            table6: "5,9,13,17,21",
            default: "9",
        },
        ParamInfo {
            key: "color_closeness_strength",
            table6: "2,4,8,16,32",
            default: "32",
        },
        ParamInfo {
            key: "power_of_color_closeness",
            table6: "1,2,3,4",
            default: "4",
        },
    ],
    temporal: false,
};

impl StereoWMeanWv {
    /// Reads the parameters of [`INFO`] (unset ones take their defaults) and checks them.
    pub fn from_params(p: &mut Params) -> Result<Self, PipelineError> {
        let f = Self {
            box_size: p.window("box_size", 4, 1)?,
            weighted_averaging_box_size: p.odd("weighted_averaging_box_size", 9, 1)?,
            color_closeness_strength: p.f64_in(
                "color_closeness_strength",
                32.0,
                f64::MIN_POSITIVE,
                f64::MAX,
            )?,
            power_of_color_closeness: p.f64_in(
                "power_of_color_closeness",
                4.0,
                f64::MIN_POSITIVE,
                f64::MAX,
            )?,
        };
        f.check()?;
        Ok(f)
    }

    /// Fails on a wavelet size other than 4 or 8, an even averaging box or a strength or power
    /// that is not positive.
    fn check(&self) -> Result<(), PipelineError> {
        check_wavelet_size("StereoWMeanWv", self.box_size)?;
        check_odd_box(
            "StereoWMeanWv",
            "weighted_averaging_box_size",
            self.weighted_averaging_box_size,
        )?;
        for (key, x) in [
            ("color_closeness_strength", self.color_closeness_strength),
            ("power_of_color_closeness", self.power_of_color_closeness),
        ] {
            if !(x > 0.0 && x.is_finite()) {
                return Err(PipelineError::invalid(
                    &format!("StereoWMeanWv.{key}"),
                    x,
                    "must be a finite number > 0",
                ));
            }
        }
        Ok(())
    }
}

impl StereoFilter for StereoWMeanWv {
    fn name(&self) -> &'static str {
        "StereoWMeanWv"
    }
    fn apply(&self, frames: &[&Image<f32>]) -> Result<Image<f32>, PipelineError> {
        let img = current(frames)?;
        self.check()?;
        check_window(self.name(), "box_size", self.box_size, img)?;
        let b = self.weighted_averaging_box_size;
        check_window(self.name(), "weighted_averaging_box_size", b, img)?;
        let haar = Haar::new(self.box_size)?;
        let (h, p) = (self.color_closeness_strength, self.power_of_color_closeness);
        Ok(haar.filter_levels(img, |_, _, level| {
            mean_shift_image(level, b, b, h, true, p, PASSES)
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Property: a tiny colour closeness strength keeps every coefficient (only equal values
    /// get weight), so the image comes back unchanged; a large one smooths noise.
    #[test]
    fn strength_controls_smoothing() {
        let img = crate::test_input::image(&mut crate::test_input::Lcg::new(3), 20, 16, |_, state| {
            ((state >> 40) % 1000) as f32
        });
        let f = StereoWMeanWv {
            box_size: 4,
            weighted_averaging_box_size: 5,
            color_closeness_strength: 1e-3,
            power_of_color_closeness: 4.0,
        };
        let out = f.apply(&[&img]).unwrap();
        assert!(
            out.as_slice()
                .iter()
                .zip(img.as_slice())
                .all(|(a, b)| (a - b).abs() < 1e-2)
        );
        let smooth = StereoWMeanWv {
            color_closeness_strength: 1e5,
            ..f
        }
        .apply(&[&img])
        .unwrap();
        let var = |x: &Image<f32>| {
            let m = x.as_slice().iter().map(|&x| f64::from(x)).sum::<f64>() / 320.0;
            x.as_slice()
                .iter()
                .map(|&x| (f64::from(x) - m).powi(2))
                .sum::<f64>()
        };
        assert!(var(&smooth) < 0.5 * var(&img));
    }

    /// Property: bad parameters are refused, naming the parameter; the defaults are table 17's.
    #[test]
    fn bad_parameters() {
        let build = |pairs: &[(&str, &str)]| {
            let pairs: Vec<(String, String)> = pairs
                .iter()
                .map(|(k, v)| (k.to_string(), v.to_string()))
                .collect();
            StereoWMeanWv::from_params(&mut Params::new("StereoWMeanWv", &pairs))
        };
        let f = build(&[]).unwrap();
        assert_eq!(
            (
                f.box_size,
                f.weighted_averaging_box_size,
                f.color_closeness_strength,
                f.power_of_color_closeness
            ),
            (4, 9, 32.0, 4.0)
        );
        let e = build(&[("box_size", "5")]).unwrap_err().to_string();
        assert!(e.contains("StereoWMeanWv.box_size"), "{e}");
        let e = build(&[("weighted_averaging_box_size", "8")])
            .unwrap_err()
            .to_string();
        assert!(e.contains("StereoWMeanWv.weighted_averaging_box_size"), "{e}");
        let e = build(&[("color_closeness_strength", "0")])
            .unwrap_err()
            .to_string();
        assert!(e.contains("StereoWMeanWv.color_closeness_strength"), "{e}");
    }
}
