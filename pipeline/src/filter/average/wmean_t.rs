//! StereoWMeanT: the weighted temporal mean of each pixel (appendix C, temporal average).

use super::super::{FilterInfo, ParamInfo, Params, StereoFilter, current};
use super::positive;
use crate::{Image, PipelineError};
use rayon::prelude::*;

/// StereoWMeanT (seed appendix C): each pixel becomes the mean of its values over the last
/// `N_T` frames `f_N` (the current frame `f` included), weighted by closeness to its current
/// value, in one pass (no iteration):
///
/// `L_out(u, v, f) = sum_fN L(u, v, f_N) w(f_N) / sum_fN w(f_N)`,
/// `w(f_N) = exp(-0.5 abs((L(u, v, f_N) - L(u, v, f))^2 / h))`
///
/// with `h` the "Color closeness value". As printed in the seed, the *squared* difference is
/// divided by `h` itself (not by `h^2` as in the mean shift filters' range kernel), so `h`
/// acts as a variance here. With fewer than `N_T` frames, the frames there are are used.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StereoWMeanT {
    /// "Color closeness value" `h` (> 0).
    pub color_closeness_value: f64,
    /// "Number of frames" `N_T` (>= 1).
    pub number_of_frames: usize,
}

impl Default for StereoWMeanT {
    /// The seed's top setting for all scenes (table 17): h = 2 over 5 frames.
    fn default() -> Self {
        Self {
            color_closeness_value: 2.0,
            number_of_frames: 5,
        }
    }
}

impl StereoWMeanT {
    /// Name, parameters (table 6) and defaults (table 17).
    pub const INFO: FilterInfo = FilterInfo {
        name: "StereoWMeanT",
        description: "weighted temporal mean (weights exp(-0.5 (L(f_N) - L(f))^2 / h))",
        params: &[
            ParamInfo {
                key: "color_closeness_value",
                table6: "2,4,8,16,32",
                default: "2",
            },
            ParamInfo {
                key: "number_of_frames",
                table6: "3,5,7,9,11",
                default: "5",
            },
        ],
        temporal: true,
    };

    /// Reads `color_closeness_value` and `number_of_frames`; unset ones take the defaults.
    pub fn read(p: &mut Params) -> Result<Self, PipelineError> {
        let d = Self::default();
        Ok(Self {
            color_closeness_value: positive(
                p,
                Self::INFO.name,
                "color_closeness_value",
                d.color_closeness_value,
            )?,
            number_of_frames: p.usize_min("number_of_frames", d.number_of_frames, 1)?,
        })
    }
}

impl StereoFilter for StereoWMeanT {
    fn name(&self) -> &'static str {
        Self::INFO.name
    }
    fn frames_needed(&self) -> usize {
        self.number_of_frames
    }
    fn apply(&self, frames: &[&Image<f32>]) -> Result<Image<f32>, PipelineError> {
        let img = current(frames)?;
        let recent = &frames[frames.len() - self.number_of_frames.min(frames.len())..];
        let h = self.color_closeness_value;
        let w = img.width();
        let mut out = Image::filled(w, img.height(), 0.0_f32);
        out.as_mut_slice()
            .par_chunks_mut(w)
            .enumerate()
            .for_each(|(u, row)| {
                let now = img.row(u);
                let rows: Vec<&[f32]> = recent.iter().map(|f| f.row(u)).collect();
                for (v, o) in row.iter_mut().enumerate() {
                    let c = f64::from(now[v]);
                    let (mut num, mut den) = (0.0_f64, 0.0_f64);
                    for r in &rows {
                        let x = f64::from(r[v]);
                        let d = x - c;
                        let weight = (-0.5 * (d * d / h).abs()).exp();
                        num += weight * x;
                        den += weight;
                    }
                    // The current frame's own weight is 1, so `den >= 1`.
                    *o = (num / den) as f32;
                }
            });
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pixel_stream(values: &[f32]) -> Vec<Image<f32>> {
        values
            .iter()
            .map(|&x| Image::from_vec(1, 1, vec![x]).unwrap())
            .collect()
    }

    fn at(f: StereoWMeanT, frames: &[Image<f32>]) -> f64 {
        let refs: Vec<&Image<f32>> = frames.iter().collect();
        f64::from(f.apply(&refs).unwrap().get(0, 0))
    }

    /// Property: the weights divide the squared difference by h, as the seed prints it:
    /// values 0 then 2 with h = 2 weigh the old frame exp(-0.5 * 4 / 2) = exp(-1) (dividing
    /// by h^2 would give exp(-0.5)).
    #[test]
    fn squared_difference_over_h_by_hand() {
        let f = StereoWMeanT {
            color_closeness_value: 2.0,
            number_of_frames: 5,
        };
        let got = at(f, &pixel_stream(&[0.0, 2.0]));
        let e = (-1.0_f64).exp();
        assert!((got - 2.0 / (1.0 + e)).abs() < 1e-6, "{got}");
        let by_h2 = 2.0 / (1.0 + (-0.5_f64).exp());
        assert!((got - by_h2).abs() > 1e-2);
    }

    /// Property: with a huge h every weight is 1: the plain temporal mean of the last N_T
    /// frames (StereoAvgT mean).
    #[test]
    fn huge_h_is_the_temporal_mean() {
        let s = pixel_stream(&[1000.0, 3.0, 50.0, 8.0]);
        let f = StereoWMeanT {
            color_closeness_value: 1e12,
            number_of_frames: 3,
        };
        assert!((at(f, &s) - 61.0 / 3.0).abs() < 1e-4);
        let img: Vec<Image<f32>> = (0..4)
            .map(|k| {
                Image::from_vec(5, 3, (0..15).map(|i| ((i * 7 + k * 13) % 29) as f32).collect()).unwrap()
            })
            .collect();
        let refs: Vec<&Image<f32>> = img.iter().collect();
        let got = f.apply(&refs).unwrap();
        let mean = super::super::StereoAvgT {
            method: super::super::super::Method::Mean,
            number_of_frames: 3,
        }
        .apply(&refs)
        .unwrap();
        for (a, b) in got.as_slice().iter().zip(mean.as_slice()) {
            assert!((a - b).abs() < 1e-4, "{a} vs {b}");
        }
    }

    /// Property: a value far from the current one is ignored with a small h; fewer frames
    /// than N_T are fine; a constant stream stays constant.
    #[test]
    fn outliers_fewer_frames_constants() {
        let f = StereoWMeanT::default();
        assert_eq!(f.frames_needed(), 5);
        assert!((at(f, &pixel_stream(&[900.0, 10.0])) - 10.0).abs() < 1e-6);
        assert_eq!(at(f, &pixel_stream(&[4.0])), 4.0);
        let flat = Image::filled(7, 5, 12.5_f32);
        assert_eq!(f.apply(&[&flat, &flat, &flat]).unwrap(), flat);
    }
}
