//! StereoMeanShift: the spatial mean shift filter (appendix C, spatial averaging).

use super::super::{FilterInfo, ParamInfo, Params, StereoFilter, check_window, current};
use super::mean_shift::{MEAN_SHIFT_PASSES, mean_shift_image};
use super::positive;
use crate::{Image, PipelineError};

/// StereoMeanShift (seed appendix C): [`mean_shift_image`] over a `box_size` x `box_size`
/// window with colour closeness strength `h`, the spatial closeness weight on when
/// `color_closeness_used` is set and raised to `1 / power_of_color_closeness`, for the seed's
/// 10 passes ([`MEAN_SHIFT_PASSES`]). The seed's numerator prints `L(u, v)`; the neighbour's
/// value `L(u2, v2)` is used (the mean shift the seed cites; with `L(u, v)` the output would
/// always equal the input).
///
/// Table 6 calls the flag "Color closeness used", but appendix C says it switches the
/// *spatial* closeness weighting; that is what it does here.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StereoMeanShift {
    /// "Box size" (odd).
    pub box_size: usize,
    /// "Color closeness strength" `h` (> 0).
    pub color_closeness_strength: f64,
    /// "Color closeness used": spatial closeness weighting `G_W` on (true) or off (`G_W = 1`).
    pub color_closeness_used: bool,
    /// "Power of color closeness" `p_S` (> 0): `G_W` is raised to `1 / p_S`.
    pub power_of_color_closeness: f64,
}

impl Default for StereoMeanShift {
    /// The seed's top setting for all scenes (table 17): box 5, h = 32, no spatial weight,
    /// power 4.
    fn default() -> Self {
        Self {
            box_size: 5,
            color_closeness_strength: 32.0,
            color_closeness_used: false,
            power_of_color_closeness: 4.0,
        }
    }
}

impl StereoMeanShift {
    /// Name, parameters (table 6) and defaults (table 17).
    pub const INFO: FilterInfo = FilterInfo {
        name: "StereoMeanShift",
        description: "mean shift (range-weighted spatial mean, 10 passes)",
        params: &[
            ParamInfo {
                key: "box_size",
                table6: "5,9,13,17,21",
                default: "5",
            },
            ParamInfo {
                key: "color_closeness_strength",
                table6: "2,4,8,16,32",
                default: "32",
            },
            ParamInfo {
                key: "color_closeness_used",
                table6: "0,1",
                default: "0",
            },
            ParamInfo {
                key: "power_of_color_closeness",
                table6: "1,2,3,4",
                default: "4",
            },
        ],
        temporal: false,
    };

    /// Reads the parameters of [`StereoMeanShift::INFO`]; unset ones take the defaults.
    pub fn read(p: &mut Params) -> Result<Self, PipelineError> {
        let d = Self::default();
        let name = Self::INFO.name;
        Ok(Self {
            box_size: p.odd("box_size", d.box_size, 1)?,
            color_closeness_strength: positive(
                p,
                name,
                "color_closeness_strength",
                d.color_closeness_strength,
            )?,
            color_closeness_used: p.flag("color_closeness_used", d.color_closeness_used)?,
            power_of_color_closeness: positive(
                p,
                name,
                "power_of_color_closeness",
                d.power_of_color_closeness,
            )?,
        })
    }
}

impl StereoFilter for StereoMeanShift {
    fn name(&self) -> &'static str {
        Self::INFO.name
    }
    fn apply(&self, frames: &[&Image<f32>]) -> Result<Image<f32>, PipelineError> {
        let img = current(frames)?;
        check_window(self.name(), "box_size", self.box_size, img)?;
        Ok(mean_shift_image(
            img,
            self.box_size,
            self.box_size,
            self.color_closeness_strength,
            self.color_closeness_used,
            self.power_of_color_closeness,
            MEAN_SHIFT_PASSES,
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Property: a constant image stays constant, with and without spatial weighting.
    #[test]
    fn constants_stay() {
        let flat = Image::filled(11, 9, 250.0_f32);
        for used in [false, true] {
            let f = StereoMeanShift {
                color_closeness_used: used,
                ..Default::default()
            };
            assert_eq!(f.apply(&[&flat]).unwrap(), flat);
        }
    }

    /// Property: with h far above the image's range, one pass gives the plain clipped box
    /// mean, and further passes keep it (the weights are all 1): the filter then equals
    /// StereoAvgS mean.
    #[test]
    fn huge_h_is_the_box_mean() {
        let img = Image::from_vec(7, 6, (0..42).map(|k| ((k * 11) % 17) as f32).collect()).unwrap();
        let f = StereoMeanShift {
            color_closeness_strength: 1e9,
            ..Default::default()
        };
        let out = f.apply(&[&img]).unwrap();
        let mean = super::super::super::box_stats::local_mean_clipped(&img, 5);
        for (a, b) in out.as_slice().iter().zip(mean.as_slice()) {
            assert!((a - b).abs() < 1e-3, "{a} vs {b}");
        }
    }

    /// Property: spatial weighting pulls the result towards the centre pixel's
    /// neighbourhood: an isolated bright pixel keeps more of its brightness in the average
    /// with weighting on than off (h large, so only the spatial weight differs).
    #[test]
    fn spatial_weight_favours_near_pixels() {
        let mut img = Image::filled(9, 9, 0.0_f32);
        img.set(4, 4, 100.0);
        let off = StereoMeanShift {
            color_closeness_strength: 1e9,
            power_of_color_closeness: 1.0,
            ..Default::default()
        };
        let on = StereoMeanShift {
            color_closeness_used: true,
            ..off
        };
        let (a, b) = (
            off.apply(&[&img]).unwrap().get(4, 4),
            on.apply(&[&img]).unwrap().get(4, 4),
        );
        assert!((a - 4.0).abs() < 1e-3, "{a}");
        assert!(b > a + 1.0, "{b} vs {a}");
    }
}
