//! StereoAvgS: spatial mean, median or mode over a box (appendix C, spatial averaging).

use super::super::box_stats::local_mean_clipped;
use super::super::{FilterInfo, Method, ParamInfo, Params, StereoFilter, check_window, current};
use super::block::block_statistic;
use crate::{Image, PipelineError};

/// StereoAvgS (seed appendix C): `L_out(u, v) = method(L(u - a : u + a, v - a : v + a))` with
/// `a = (N_S - 1) / 2`, `N_S` the "Box (kernel) size" and the method the mean, median or
/// mode. The seed does not say how it treats the border; here windows are clipped at the
/// image border (a border pixel's statistic is over the window's pixels inside the image).
/// The mean uses running sums, so its cost does not depend on the box size.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StereoAvgS {
    /// "Method": mean, median or mode.
    pub method: Method,
    /// "Box (kernel) size" `N_S` (odd).
    pub box_size: usize,
}

impl Default for StereoAvgS {
    /// The seed's top setting for all scenes (table 17): mean over a 5x5 box.
    fn default() -> Self {
        Self {
            method: Method::Mean,
            box_size: 5,
        }
    }
}

impl StereoAvgS {
    /// Name, parameters (table 6) and defaults (table 17).
    pub const INFO: FilterInfo = FilterInfo {
        name: "StereoAvgS",
        description: "spatial mean, median or mode over a box (clipped at the border)",
        params: &[
            ParamInfo {
                key: "method",
                table6: "mean, mode, median",
                default: "mean",
            },
            ParamInfo {
                key: "box_size",
                table6: "3,5,7,9,11",
                default: "5",
            },
        ],
        temporal: false,
    };

    /// Reads `method` and `box_size` (odd); unset ones take the defaults.
    pub fn read(p: &mut Params) -> Result<Self, PipelineError> {
        let d = Self::default();
        Ok(Self {
            method: Method::read(p, "mean")?,
            box_size: p.odd("box_size", d.box_size, 1)?,
        })
    }
}

impl StereoFilter for StereoAvgS {
    fn name(&self) -> &'static str {
        Self::INFO.name
    }
    fn apply(&self, frames: &[&Image<f32>]) -> Result<Image<f32>, PipelineError> {
        let img = current(frames)?;
        check_window(self.name(), "box_size", self.box_size, img)?;
        Ok(match self.method {
            Method::Mean => local_mean_clipped(img, self.box_size),
            m => block_statistic(&[img], self.box_size, m),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn img3x3(values: [f32; 9]) -> Image<f32> {
        Image::from_vec(3, 3, values.to_vec()).unwrap()
    }

    fn filter(method: Method, box_size: usize) -> StereoAvgS {
        StereoAvgS { method, box_size }
    }

    /// Property: mean and median equal hand-computed values at the centre, an edge and a
    /// corner (clipped windows of 9, 6 and 4 pixels).
    #[test]
    fn mean_and_median_by_hand() {
        // 1  2 30
        // 4  5  6
        // 7 80  9
        let img = img3x3([1.0, 2.0, 30.0, 4.0, 5.0, 6.0, 7.0, 80.0, 9.0]);
        let mean = filter(Method::Mean, 3).apply(&[&img]).unwrap();
        assert!((mean.get(1, 1) - 144.0 / 9.0).abs() < 1e-5);
        // Corner (0, 2): 2, 30, 5, 6.
        assert!((mean.get(0, 2) - 43.0 / 4.0).abs() < 1e-5);
        // Edge (2, 1): 4, 5, 6, 7, 80, 9.
        assert!((mean.get(2, 1) - 111.0 / 6.0).abs() < 1e-5);
        // Corner (0, 0): 1, 2, 4, 5.
        assert!((mean.get(0, 0) - 3.0).abs() < 1e-5);
        let median = filter(Method::Median, 3).apply(&[&img]).unwrap();
        // Sorted 1 2 4 5 6 7 9 30 80.
        assert_eq!(median.get(1, 1), 6.0);
        // 2 5 6 30: the two middle values averaged (MATLAB median).
        assert_eq!(median.get(0, 2), 5.5);
        // 4 5 6 7 9 80.
        assert_eq!(median.get(2, 1), 6.5);
    }

    /// Property: the mode is the most frequent window value, the smallest on ties.
    #[test]
    fn mode_by_hand() {
        // 1 1 2
        // 3 2 2
        // 5 5 5
        let img = img3x3([1.0, 1.0, 2.0, 3.0, 2.0, 2.0, 5.0, 5.0, 5.0]);
        let mode = filter(Method::Mode, 3).apply(&[&img]).unwrap();
        // Centre: 2 and 5 three times each -> 2.
        assert_eq!(mode.get(1, 1), 2.0);
        // Corner (0, 0): 1 1 3 2 -> 1.
        assert_eq!(mode.get(0, 0), 1.0);
        // Corner (2, 2): 2 2 5 5 -> 2; corner (2, 0): 3 2 5 5 -> 5.
        assert_eq!(mode.get(2, 2), 2.0);
        assert_eq!(mode.get(2, 0), 5.0);
    }

    /// Property: a constant image stays constant (borders included) for every method, and
    /// a 1x1 box is the identity.
    #[test]
    fn constants_stay_and_box_one_is_identity() {
        let flat = Image::filled(12, 9, 321.5_f32);
        for m in [Method::Mean, Method::Median, Method::Mode] {
            let out = filter(m, 5).apply(&[&flat]).unwrap();
            assert!(out.as_slice().iter().all(|&x| (x - 321.5).abs() < 1e-3), "{m:?}");
        }
        let img = img3x3([1.0, 2.0, 30.0, 4.0, 5.0, 6.0, 7.0, 80.0, 9.0]);
        for m in [Method::Mean, Method::Median, Method::Mode] {
            assert_eq!(filter(m, 1).apply(&[&img]).unwrap(), img, "{m:?}");
        }
    }

    /// Property: only the current (last) frame is filtered.
    #[test]
    fn uses_the_current_frame() {
        let old = Image::filled(5, 5, 0.0_f32);
        let now = Image::filled(5, 5, 7.0_f32);
        let out = filter(Method::Median, 3).apply(&[&old, &now]).unwrap();
        assert_eq!(out, now);
    }
}
