//! StereoAvgT: temporal mean, median or mode of each pixel (appendix C, temporal average).

use super::super::{FilterInfo, Method, ParamInfo, Params, StereoFilter, current};
use super::block::block_statistic;
use crate::{Image, PipelineError};

/// StereoAvgT (seed appendix C): `L_out(u, v, f) = method(L(u, v, f + 1 - N_T : f))`, the mean,
/// median or mode of each pixel over the last `N_T` frames, the current frame `f` included.
/// At the start of a stream, with fewer than `N_T` frames, the frames there are are used.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StereoAvgT {
    /// "Method": mean, median or mode.
    pub method: Method,
    /// "Number of frames" `N_T` (>= 1).
    pub number_of_frames: usize,
}

impl Default for StereoAvgT {
    /// The seed's top setting for all scenes (table 17): mean over 5 frames.
    fn default() -> Self {
        Self {
            method: Method::Mean,
            number_of_frames: 5,
        }
    }
}

impl StereoAvgT {
    /// Name, parameters (table 6) and defaults (table 17).
    pub const INFO: FilterInfo = FilterInfo {
        name: "StereoAvgT",
        description: "temporal mean, median or mode of each pixel over the last frames",
        params: &[
            ParamInfo {
                key: "method",
                table6: "mean, mode, median",
                default: "mean",
            },
            ParamInfo {
                key: "number_of_frames",
                table6: "3,5,7,9,11",
                default: "5",
            },
        ],
        temporal: true,
    };

    /// Reads `method` and `number_of_frames`; unset ones take the defaults.
    pub fn read(p: &mut Params) -> Result<Self, PipelineError> {
        let d = Self::default();
        Ok(Self {
            method: Method::read(p, "mean")?,
            number_of_frames: p.usize_min("number_of_frames", d.number_of_frames, 1)?,
        })
    }
}

impl StereoFilter for StereoAvgT {
    fn name(&self) -> &'static str {
        Self::INFO.name
    }
    fn frames_needed(&self) -> usize {
        self.number_of_frames
    }
    fn apply(&self, frames: &[&Image<f32>]) -> Result<Image<f32>, PipelineError> {
        current(frames)?;
        let recent = &frames[frames.len() - self.number_of_frames.min(frames.len())..];
        // A 1x1 box: the statistic of each pixel's values through time.
        Ok(block_statistic(recent, 1, self.method))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A stream of 1x2 frames whose pixel (0, 0) takes `values` and pixel (0, 1) is 0.
    fn stream(values: &[f32]) -> Vec<Image<f32>> {
        values
            .iter()
            .map(|&x| Image::from_vec(2, 1, vec![x, 0.0]).unwrap())
            .collect()
    }

    fn at(f: StereoAvgT, frames: &[Image<f32>]) -> f32 {
        let refs: Vec<&Image<f32>> = frames.iter().collect();
        f.apply(&refs).unwrap().get(0, 0)
    }

    /// Property: the statistics equal hand-computed values over the last N_T frames only.
    #[test]
    fn statistics_by_hand() {
        let s = stream(&[100.0, 1.0, 2.0, 10.0, 4.0, 3.0]);
        let f = |method, number_of_frames| StereoAvgT {
            method,
            number_of_frames,
        };
        // Last 3: 10, 4, 3.
        assert!((at(f(Method::Mean, 3), &s) - 17.0 / 3.0).abs() < 1e-5);
        assert_eq!(at(f(Method::Median, 3), &s), 4.0);
        // Last 5: 1, 2, 10, 4, 3 (the 100 is out).
        assert!((at(f(Method::Mean, 5), &s) - 4.0).abs() < 1e-5);
        assert_eq!(at(f(Method::Median, 5), &s), 3.0);
        // Mode: 5, 7, 5, 7, 9 -> 5 (smallest of the most frequent).
        let m = stream(&[5.0, 7.0, 5.0, 7.0, 9.0]);
        assert_eq!(at(f(Method::Mode, 5), &m), 5.0);
        // Last 4: 7, 5, 7, 9 -> 7.
        assert_eq!(at(f(Method::Mode, 4), &m), 7.0);
    }

    /// Property: with fewer frames than N_T, the statistic is over the frames there are.
    #[test]
    fn fewer_frames_than_needed() {
        let f = StereoAvgT::default();
        assert_eq!(f.frames_needed(), 5);
        let s = stream(&[2.0, 6.0]);
        assert!((at(f, &s) - 4.0).abs() < 1e-6);
        assert_eq!(at(f, &s[1..]), 6.0);
    }

    /// Property: a constant stream stays constant for every method.
    #[test]
    fn constant_stream_stays() {
        let flat = Image::filled(6, 4, 77.0_f32);
        for method in [Method::Mean, Method::Median, Method::Mode] {
            let f = StereoAvgT {
                method,
                number_of_frames: 3,
            };
            assert_eq!(f.apply(&[&flat, &flat, &flat, &flat]).unwrap(), flat);
        }
    }
}
