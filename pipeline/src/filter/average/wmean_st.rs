//! StereoWMeanST: the spatio-temporal mean shift filter (appendix C, spatial-temporal
//! average).

use super::super::{FilterInfo, ParamInfo, Params, StereoFilter, check_window, current};
use super::mean_shift::{MEAN_SHIFT_PASSES, mean_shift_stack};
use super::positive;
use crate::{Image, PipelineError};

/// StereoWMeanST (seed appendix C, the Top / Bottom formula): StereoMeanShift run through the
/// last `N_T` frames, [`mean_shift_stack`] for the seed's 10 passes ([`MEAN_SHIFT_PASSES`]).
/// Starting from the current frame's value, each pass sums over the frames `f_N` and the
/// `box_size` window `W` (clipped at the border)
///
/// `L(u2, v2, f_N) exp(-0.5 ((y - L(u2, v2, f_N)) / h)^2) G_W^(1/p_S) G_T(f_N)^(1/p_T)`
///
/// divided by the same sum without the `L(u2, v2, f_N)` factor. The spatial weight `G_W` is
/// that of StereoMeanShift (1 when `spatial_color_closeness_used` is off). The seed does not
/// define the temporal weight `G_T`; here it is the temporal analogue of `G_W`,
/// `G_T(f_N) = exp(-0.5 (f - f_N)^2 / a_T^2)` with `a_T = max(1, (N_T - 1) / 2)` from the
/// configured `number_of_frames` (so a frame's weight does not change while the history
/// fills), and 1 when `temporal_color_closeness_used` is off. The seed prints `L(u, v)` in
/// Top; the neighbour's value `L(u2, v2, f_N)` is used, as in StereoMeanShift.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StereoWMeanST {
    /// "Box size" (odd).
    pub box_size: usize,
    /// "Color closeness strength" `h` (> 0).
    pub color_closeness_strength: f64,
    /// "Spatial color closeness used": spatial weight `G_W` on or off.
    pub spatial_color_closeness_used: bool,
    /// "Power of spatial color closeness" `p_S` (> 0).
    pub power_of_spatial_color_closeness: f64,
    /// "Temporal color closeness used": temporal weight `G_T` on or off.
    pub temporal_color_closeness_used: bool,
    /// "Power of temporal color closeness" `p_T` (> 0).
    pub power_of_temporal_color_closeness: f64,
    /// "Number of frames" `N_T` (>= 1).
    pub number_of_frames: usize,
}

impl Default for StereoWMeanST {
    /// The seed's top setting for all scenes (table 17, "Total"): box 5, h = 16, no spatial
    /// weight (power 4), temporal weight on with power 4, 11 frames.
    fn default() -> Self {
        Self {
            box_size: 5,
            color_closeness_strength: 16.0,
            spatial_color_closeness_used: false,
            power_of_spatial_color_closeness: 4.0,
            temporal_color_closeness_used: true,
            power_of_temporal_color_closeness: 4.0,
            number_of_frames: 11,
        }
    }
}

impl StereoWMeanST {
    /// Name, parameters (table 6) and defaults (table 17).
    pub const INFO: FilterInfo = FilterInfo {
        name: "StereoWMeanST",
        description: "spatio-temporal mean shift (10 passes)",
        params: &[
            ParamInfo {
                key: "box_size",
                table6: "5,9,13,17,21",
                default: "5",
            },
            ParamInfo {
                key: "color_closeness_strength",
                table6: "2,4,8,16,32",
                default: "16",
            },
            ParamInfo {
                key: "spatial_color_closeness_used",
                table6: "0,1",
                default: "0",
            },
            ParamInfo {
                key: "power_of_spatial_color_closeness",
                table6: "1,2,3,4",
                default: "4",
            },
            ParamInfo {
                key: "temporal_color_closeness_used",
                table6: "0,1",
                default: "1",
            },
            ParamInfo {
                key: "power_of_temporal_color_closeness",
                table6: "1,2,3,4",
                default: "4",
            },
            ParamInfo {
                key: "number_of_frames",
                table6: "3,5,7,9,11",
                default: "11",
            },
        ],
        temporal: true,
    };

    /// Reads the parameters of [`StereoWMeanST::INFO`]; unset ones take the defaults.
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
            spatial_color_closeness_used: p
                .flag("spatial_color_closeness_used", d.spatial_color_closeness_used)?,
            power_of_spatial_color_closeness: positive(
                p,
                name,
                "power_of_spatial_color_closeness",
                d.power_of_spatial_color_closeness,
            )?,
            temporal_color_closeness_used: p
                .flag("temporal_color_closeness_used", d.temporal_color_closeness_used)?,
            power_of_temporal_color_closeness: positive(
                p,
                name,
                "power_of_temporal_color_closeness",
                d.power_of_temporal_color_closeness,
            )?,
            number_of_frames: p.usize_min("number_of_frames", d.number_of_frames, 1)?,
        })
    }

    /// `G_T(f_N)^(1/p_T)` for `n` frames, oldest first (the current frame, lag 0, last).
    pub fn temporal_weights(&self, n: usize) -> Vec<f64> {
        let a_t = ((self.number_of_frames as f64 - 1.0) / 2.0).max(1.0);
        (0..n)
            .map(|i| {
                if self.temporal_color_closeness_used {
                    let lag = (n - 1 - i) as f64;
                    (-0.5 * lag * lag / (a_t * a_t))
                        .exp()
                        .powf(1.0 / self.power_of_temporal_color_closeness)
                } else {
                    1.0
                }
            })
            .collect()
    }
}

impl StereoFilter for StereoWMeanST {
    fn name(&self) -> &'static str {
        Self::INFO.name
    }
    fn frames_needed(&self) -> usize {
        self.number_of_frames
    }
    fn apply(&self, frames: &[&Image<f32>]) -> Result<Image<f32>, PipelineError> {
        let img = current(frames)?;
        check_window(self.name(), "box_size", self.box_size, img)?;
        let recent = &frames[frames.len() - self.number_of_frames.min(frames.len())..];
        Ok(mean_shift_stack(
            recent,
            &self.temporal_weights(recent.len()),
            self.box_size,
            self.box_size,
            self.color_closeness_strength,
            self.spatial_color_closeness_used,
            self.power_of_spatial_color_closeness,
            MEAN_SHIFT_PASSES,
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::super::super::Method;
    use super::super::{StereoAvgST, StereoMeanShift};
    use super::*;

    fn frames(n: usize, w: usize, h: usize) -> Vec<Image<f32>> {
        (0..n)
            .map(|k| {
                Image::from_vec(w, h, (0..w * h).map(|i| ((i * 5 + k * 17) % 31) as f32).collect()).unwrap()
            })
            .collect()
    }

    /// Property: with one frame it is StereoMeanShift with the same spatial settings.
    #[test]
    fn one_frame_is_stereo_mean_shift() {
        let s = frames(1, 9, 8);
        let f = StereoWMeanST {
            color_closeness_strength: 8.0,
            spatial_color_closeness_used: true,
            power_of_spatial_color_closeness: 2.0,
            ..Default::default()
        };
        let spatial = StereoMeanShift {
            box_size: 5,
            color_closeness_strength: 8.0,
            color_closeness_used: true,
            power_of_color_closeness: 2.0,
        };
        assert_eq!(f.apply(&[&s[0]]).unwrap(), spatial.apply(&[&s[0]]).unwrap());
    }

    /// Property: with a huge h and both closeness weights off, every weight is 1: the
    /// StereoAvgST mean over the same block.
    #[test]
    fn huge_h_unweighted_is_the_block_mean() {
        let s = frames(5, 9, 7);
        let refs: Vec<&Image<f32>> = s.iter().collect();
        let f = StereoWMeanST {
            color_closeness_strength: 1e9,
            temporal_color_closeness_used: false,
            number_of_frames: 3,
            ..Default::default()
        };
        let mean = StereoAvgST {
            method: Method::Mean,
            box_size: 5,
            number_of_frames: 3,
        }
        .apply(&refs)
        .unwrap();
        let got = f.apply(&refs).unwrap();
        for (a, b) in got.as_slice().iter().zip(mean.as_slice()) {
            assert!((a - b).abs() < 1e-3, "{a} vs {b}");
        }
    }

    /// Property: the temporal weights by hand: N_T = 5 gives a_T = 2; lag 2 weighs
    /// exp(-0.5 * 4 / 4)^(1/p_T); the current frame weighs 1; with fewer frames the lags are
    /// those of the frames there are. With a 1x1 box and a huge h, the output is the
    /// G_T-weighted temporal mean.
    #[test]
    fn temporal_weights_by_hand() {
        let f = StereoWMeanST {
            box_size: 1,
            color_closeness_strength: 1e9,
            temporal_color_closeness_used: true,
            power_of_temporal_color_closeness: 2.0,
            number_of_frames: 5,
            ..Default::default()
        };
        let g = f.temporal_weights(3);
        let e = |lag: f64| (-0.5 * lag * lag / 4.0_f64).exp().sqrt();
        assert!((g[0] - e(2.0)).abs() < 1e-12 && (g[1] - e(1.0)).abs() < 1e-12 && g[2] == 1.0);
        let px: Vec<Image<f32>> = [30.0_f32, 0.0, 6.0]
            .iter()
            .map(|&x| Image::filled(1, 1, x))
            .collect();
        let refs: Vec<&Image<f32>> = px.iter().collect();
        let expected = (30.0 * e(2.0) + 6.0) / (e(2.0) + e(1.0) + 1.0);
        let got = f64::from(f.apply(&refs).unwrap().get(0, 0));
        assert!((got - expected).abs() < 1e-4, "{got} vs {expected}");
        let off = StereoWMeanST {
            temporal_color_closeness_used: false,
            ..f
        };
        assert!(off.temporal_weights(4).iter().all(|&x| x == 1.0));
    }

    /// Property: a constant stream stays constant for the default setting and with all
    /// weights on; a step far larger than h is kept through time.
    #[test]
    fn constants_stay_and_steps_are_kept() {
        let flat = Image::filled(10, 8, 99.0_f32);
        let all_on = StereoWMeanST {
            spatial_color_closeness_used: true,
            power_of_spatial_color_closeness: 1.0,
            ..Default::default()
        };
        for f in [StereoWMeanST::default(), all_on] {
            assert_eq!(f.frames_needed(), 11);
            assert_eq!(f.apply(&[&flat, &flat, &flat]).unwrap(), flat);
        }
        let mut step = Image::filled(10, 8, 0.0_f32);
        for u in 0..8 {
            for v in 5..10 {
                step.set(u, v, 1000.0);
            }
        }
        let out = StereoWMeanST::default().apply(&[&step, &step]).unwrap();
        assert!(out.get(4, 4).abs() < 1e-3 && (out.get(4, 5) - 1000.0).abs() < 1e-3);
    }
}
