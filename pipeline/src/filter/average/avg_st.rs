//! StereoAvgST: mean, median or mode over a spatio-temporal block (appendix C,
//! spatial-temporal average).

use super::super::{FilterInfo, Method, ParamInfo, Params, StereoFilter, check_window, current};
use super::block::{block_mean, block_statistic};
use crate::{Image, PipelineError};

/// StereoAvgST (seed appendix C), StereoAvgS and StereoAvgT combined:
/// `L_out(u, v, f) = method(L(u - a : u + a, v - a : v + a, f + 1 - N_T : f))` with
/// `a = (N_S - 1) / 2`, over the last `N_T` frames (the current one included; fewer at the
/// start of a stream). Windows are clipped at the image border, as in StereoAvgS. The mean
/// uses running sums per frame, so its cost does not depend on the box size.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StereoAvgST {
    /// "Method": mean, median or mode.
    pub method: Method,
    /// "Box size" `N_S` (odd).
    pub box_size: usize,
    /// "Number of frames" `N_T` (>= 1).
    pub number_of_frames: usize,
}

impl Default for StereoAvgST {
    /// The seed's top setting for all scenes (table 17, "Total"): mean over 5x5 x 9 frames.
    fn default() -> Self {
        Self {
            method: Method::Mean,
            box_size: 5,
            number_of_frames: 9,
        }
    }
}

impl StereoAvgST {
    /// Name, parameters (table 6) and defaults (table 17).
    pub const INFO: FilterInfo = FilterInfo {
        name: "StereoAvgST",
        description: "mean, median or mode over a box through the last frames",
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
            ParamInfo {
                key: "number_of_frames",
                table6: "3,5,7,9,11",
                default: "9",
            },
        ],
        temporal: true,
    };

    /// Reads `method`, `box_size` (odd) and `number_of_frames`; unset ones take the defaults.
    pub fn read(p: &mut Params) -> Result<Self, PipelineError> {
        let d = Self::default();
        Ok(Self {
            method: Method::read(p, "mean")?,
            box_size: p.odd("box_size", d.box_size, 1)?,
            number_of_frames: p.usize_min("number_of_frames", d.number_of_frames, 1)?,
        })
    }
}

impl StereoFilter for StereoAvgST {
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
        Ok(match self.method {
            Method::Mean => block_mean(recent, self.box_size),
            m => block_statistic(recent, self.box_size, m),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::super::{StereoAvgS, StereoAvgT};
    use super::*;

    fn frames(n: usize, w: usize, h: usize) -> Vec<Image<f32>> {
        (0..n)
            .map(|k| {
                Image::from_vec(w, h, (0..w * h).map(|i| ((i * 7 + k * 19) % 23) as f32).collect()).unwrap()
            })
            .collect()
    }

    fn close(a: &Image<f32>, b: &Image<f32>) -> bool {
        a.as_slice()
            .iter()
            .zip(b.as_slice())
            .all(|(x, y)| (x - y).abs() < 1e-4)
    }

    /// Property: hand-computed block mean and median at a corner: 2 frames x 4 pixels.
    #[test]
    fn corner_by_hand() {
        let a = Image::from_vec(3, 3, vec![1.0, 2.0, 0.0, 4.0, 5.0, 0.0, 0.0, 0.0, 0.0]).unwrap();
        let b = Image::from_vec(3, 3, vec![10.0, 20.0, 0.0, 40.0, 50.0, 0.0, 0.0, 0.0, 0.0]).unwrap();
        let f = StereoAvgST {
            method: Method::Mean,
            box_size: 3,
            number_of_frames: 2,
        };
        // Corner (0, 0): 1 2 4 5 10 20 40 50.
        assert!((f.apply(&[&a, &b]).unwrap().get(0, 0) - 132.0 / 8.0).abs() < 1e-5);
        let median = StereoAvgST {
            method: Method::Median,
            ..f
        };
        // Sorted 1 2 4 5 10 20 40 50: (5 + 10) / 2.
        assert_eq!(median.apply(&[&a, &b]).unwrap().get(0, 0), 7.5);
    }

    /// Property: one frame is StereoAvgS; a 1x1 box is StereoAvgT (every method); only the
    /// last N_T frames count.
    #[test]
    fn reduces_to_spatial_and_temporal() {
        let s = frames(6, 8, 6);
        let refs: Vec<&Image<f32>> = s.iter().collect();
        for method in [Method::Mean, Method::Median, Method::Mode] {
            let st = StereoAvgST {
                method,
                box_size: 3,
                number_of_frames: 4,
            };
            let spatial = StereoAvgS { method, box_size: 3 }.apply(&refs).unwrap();
            assert!(close(&st.apply(&refs[5..]).unwrap(), &spatial), "{method:?}");
            let temporal = StereoAvgT {
                method,
                number_of_frames: 4,
            }
            .apply(&refs)
            .unwrap();
            let one = StereoAvgST { box_size: 1, ..st }.apply(&refs).unwrap();
            assert!(close(&one, &temporal), "{method:?}");
            // Changing a frame older than N_T changes nothing.
            let mut older = s.clone();
            older[0] = Image::filled(8, 6, 1e4);
            let older_refs: Vec<&Image<f32>> = older.iter().collect();
            assert_eq!(st.apply(&older_refs).unwrap(), st.apply(&refs).unwrap());
        }
    }

    /// Property: a constant stream stays constant (borders included) for every method, also
    /// with fewer frames than N_T.
    #[test]
    fn constant_stream_stays() {
        let flat = Image::filled(9, 7, 640.0_f32);
        for method in [Method::Mean, Method::Median, Method::Mode] {
            let f = StereoAvgST {
                method,
                ..Default::default()
            };
            assert_eq!(f.frames_needed(), 9);
            for n in [1, 3, 9, 12] {
                let refs = vec![&flat; n];
                let out = f.apply(&refs).unwrap();
                assert!(
                    out.as_slice().iter().all(|&x| (x - 640.0).abs() < 1e-3),
                    "{method:?} {n}"
                );
            }
        }
    }
}
