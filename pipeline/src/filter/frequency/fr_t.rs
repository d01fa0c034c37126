//! StereoFrT: temporal frequency filtering of each pixel's recent values (seed appendix C).

use super::band::{FrequencyType, bin_index, check_cuts};
use crate::filter::{FilterInfo, ParamInfo, Params, StereoFilter, current};
use crate::{Image, PipelineError};
use rayon::prelude::*;
use rustfft::FftPlanner;
use rustfft::num_complex::Complex;

/// StereoFrT (seed appendix C): for each pixel, its last `number_of_frames` values (the
/// current frame last) are transformed by a 1-D FFT, the bins outside the pass set of
/// [`FrequencyType`] (index `|k|`, `k` signed) are set to 0, the inverse FFT is taken and the
/// absolute value of the current (last) sample is the output.
///
/// That sample is a fixed linear combination of the pixel's values, so the filter is
/// computed as `|sum_t kernel[t] frame_t|` with [`StereoFrT::kernel`]. At the start of a
/// stream, with fewer frames than `number_of_frames`, the transform is taken over the frames
/// there are (the kernel is recomputed for that length, once per call).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct StereoFrT {
    /// "Number of frames" (NFrames; table 6: 5, 7, 11, 15, 19, 23, 27), the current included.
    pub number_of_frames: usize,
    /// Filter "Type".
    pub r#type: FrequencyType,
    /// "Cut frequency 1" (FCut1), a bin index in `0..=(number_of_frames - 1) / 2`.
    pub cut_frequency_1: usize,
    /// "Cut frequency 2" (band-pass and notch only), in
    /// `cut_frequency_1..=(number_of_frames - 1) / 2`.
    pub cut_frequency_2: usize,
}

/// Table 6 parameters of StereoFrT; defaults are table 17's top overall setting.
pub const INFO: FilterInfo = FilterInfo {
    name: "StereoFrT",
    description: "temporal frequency filter (FFT of each pixel's recent values, bins masked, |current| of the inverse)",
    params: &[
        ParamInfo {
            key: "number_of_frames",
            table6: "5,7,11,15,19,23,27",
            default: "11",
        },
        ParamInfo {
            key: "type",
            table6: "low-pass, high-pass, band-pass, notch",
            default: "low-pass",
        },
        ParamInfo {
            key: "cut_frequency_1",
            table6: "0.25*(number_of_frames-1) by 1 to 0.5*(number_of_frames-1)",
            default: "4",
        },
        ParamInfo {
            key: "cut_frequency_2",
            table6: "cut_frequency_1 by 1 to 0.5*(number_of_frames-1) (band-pass, notch)",
            default: "cut_frequency_1",
        },
    ],
    temporal: true,
};

impl StereoFrT {
    /// Reads the parameters of [`INFO`] (unset ones take their defaults) and checks them.
    pub fn from_params(p: &mut Params) -> Result<Self, PipelineError> {
        let number_of_frames = p.usize_min("number_of_frames", 11, 1)?;
        let r#type = FrequencyType::read(p, "low-pass")?;
        let cut_frequency_1 = p.usize_min("cut_frequency_1", 4, 0)?;
        let cut_frequency_2 = p.usize_min("cut_frequency_2", cut_frequency_1, 0)?;
        let f = Self {
            number_of_frames,
            r#type,
            cut_frequency_1,
            cut_frequency_2,
        };
        f.check()?;
        Ok(f)
    }

    /// Fails on no frames or cut frequencies out of range.
    fn check(&self) -> Result<(), PipelineError> {
        if self.number_of_frames == 0 {
            return Err(PipelineError::invalid(
                "StereoFrT.number_of_frames",
                0,
                "must be at least 1",
            ));
        }
        check_cuts(
            "StereoFrT",
            "number_of_frames",
            self.number_of_frames,
            self.cut_frequency_1,
            self.cut_frequency_2,
        )
    }

    /// The kernel over `n` frames, oldest first: the last sample of `ifft(mask * fft(x))`
    /// (MATLAB normalisation, `1 / n` in the inverse) equals `sum_t kernel[t] x[t]`, with
    /// `kernel[t] = m((n - 1 - t) mod n)` and `m = ifft(mask)` (real: the mask is symmetric).
    /// Computed with rustfft; the cut frequencies are used as they are, also when `n` is
    /// shorter than `number_of_frames`.
    pub fn kernel(&self, n: usize) -> Vec<f64> {
        let (c1, c2) = (self.cut_frequency_1, self.cut_frequency_2);
        let mut m: Vec<Complex<f64>> = (0..n)
            .map(|k| {
                let i = bin_index(k, n);
                Complex::new(
                    if self.r#type.keeps(i * i, c1, c2) {
                        1.0
                    } else {
                        0.0
                    },
                    0.0,
                )
            })
            .collect();
        FftPlanner::<f64>::new().plan_fft_inverse(n).process(&mut m);
        let scale = 1.0 / n as f64;
        (0..n).map(|t| m[(2 * n - 1 - t) % n].re * scale).collect()
    }
}

impl StereoFilter for StereoFrT {
    fn name(&self) -> &'static str {
        "StereoFrT"
    }
    fn frames_needed(&self) -> usize {
        self.number_of_frames
    }
    fn apply(&self, frames: &[&Image<f32>]) -> Result<Image<f32>, PipelineError> {
        let img = current(frames)?;
        self.check()?;
        let n = frames.len().min(self.number_of_frames);
        let used = &frames[frames.len() - n..];
        let kernel: Vec<f32> = self.kernel(n).iter().map(|&k| k as f32).collect();
        let w = img.width();
        let mut out = Image::filled(w, img.height(), 0.0_f32);
        out.as_mut_slice()
            .par_chunks_mut(w)
            .enumerate()
            .for_each(|(u, row)| {
                for (frame, &k) in used.iter().zip(&kernel) {
                    if k == 0.0 {
                        continue;
                    }
                    for (o, x) in row.iter_mut().zip(frame.row(u)) {
                        *o += k * x;
                    }
                }
                for o in row.iter_mut() {
                    *o = o.abs();
                }
            });
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn stream(count: usize, w: usize, h: usize, seed: u64) -> Vec<Image<f32>> {
        let mut lcg = crate::test_input::Lcg::new(seed);
        (0..count)
            .map(|_| crate::test_input::image(&mut lcg, w, h, |_, state| 1.0 + ((state >> 40) % 1000) as f32))
            .collect()
    }

    /// The direct route of appendix C for one pixel's series: FFT, mask, inverse, |last|.
    fn direct(f: &StereoFrT, series: &[f64]) -> f64 {
        let n = series.len();
        let mut planner = FftPlanner::<f64>::new();
        let mut buf: Vec<Complex<f64>> = series.iter().map(|&x| Complex::new(x, 0.0)).collect();
        planner.plan_fft_forward(n).process(&mut buf);
        for (k, b) in buf.iter_mut().enumerate() {
            let i = bin_index(k, n);
            if !f.r#type.keeps(i * i, f.cut_frequency_1, f.cut_frequency_2) {
                *b = Complex::new(0.0, 0.0);
            }
        }
        planner.plan_fft_inverse(n).process(&mut buf);
        buf[n - 1].norm() / n as f64
    }

    /// Property: the fixed-kernel route equals the per-pixel FFT route for every type, with a
    /// full history and with a shorter (even-length) one.
    #[test]
    fn kernel_route_equals_per_pixel_fft() {
        let frames = stream(9, 5, 4, 11);
        for (r#type, c1, c2) in [
            (FrequencyType::LowPass, 1, 1),
            (FrequencyType::HighPass, 2, 2),
            (FrequencyType::BandPass, 1, 2),
            (FrequencyType::Notch, 1, 3),
        ] {
            let f = StereoFrT {
                number_of_frames: 7,
                r#type,
                cut_frequency_1: c1,
                cut_frequency_2: c2,
            };
            for available in [9, 4] {
                let refs: Vec<&Image<f32>> = frames[..available].iter().collect();
                let out = f.apply(&refs).unwrap();
                let used = &refs[refs.len() - available.min(7)..];
                for u in 0..4 {
                    for v in 0..5 {
                        let series: Vec<f64> = used.iter().map(|i| f64::from(i.get(u, v))).collect();
                        let expected = direct(&f, &series);
                        assert!(
                            (f64::from(out.get(u, v)) - expected).abs() < 1e-2,
                            "{type:?} {available}"
                        );
                    }
                }
            }
        }
    }

    /// Property: a low-pass at cut (N - 1) / 2 keeps every bin, so a (positive) stream passes
    /// unchanged, also while the history is still shorter than N.
    #[test]
    fn full_band_low_pass_is_identity() {
        let frames = stream(15, 6, 5, 5);
        let f = StereoFrT {
            number_of_frames: 11,
            r#type: FrequencyType::LowPass,
            cut_frequency_1: 5,
            cut_frequency_2: 5,
        };
        assert_eq!(f.frames_needed(), 11);
        for end in 1..=15 {
            let refs: Vec<&Image<f32>> = frames[..end].iter().collect();
            let out = f.apply(&refs).unwrap();
            for (a, b) in out.as_slice().iter().zip(frames[end - 1].as_slice()) {
                assert!((a - b).abs() < 1e-3, "{end}: {a} vs {b}");
            }
        }
    }

    /// Property: a constant stream stays constant through a low-pass and becomes 0 through a
    /// high-pass.
    #[test]
    fn constants_low_pass_keep_high_pass_zero() {
        let flat = Image::filled(4, 3, 250.0_f32);
        let refs = vec![&flat; 11];
        let low = StereoFrT::from_params(&mut Params::new("StereoFrT", &[])).unwrap();
        assert!(
            low.apply(&refs)
                .unwrap()
                .as_slice()
                .iter()
                .all(|&x| (x - 250.0).abs() < 1e-3)
        );
        let high = StereoFrT {
            r#type: FrequencyType::HighPass,
            ..low
        };
        assert!(
            high.apply(&refs)
                .unwrap()
                .as_slice()
                .iter()
                .all(|&x| x.abs() < 1e-3)
        );
    }

    /// Property: bad parameters are refused, naming the parameter.
    #[test]
    fn bad_parameters() {
        let build = |pairs: &[(&str, &str)]| {
            let pairs: Vec<(String, String)> = pairs
                .iter()
                .map(|(k, v)| (k.to_string(), v.to_string()))
                .collect();
            StereoFrT::from_params(&mut Params::new("StereoFrT", &pairs))
        };
        let e = build(&[("number_of_frames", "5"), ("cut_frequency_1", "3")])
            .unwrap_err()
            .to_string();
        assert!(e.contains("StereoFrT.cut_frequency_1"), "{e}");
        let e = build(&[("number_of_frames", "0")]).unwrap_err().to_string();
        assert!(e.contains("StereoFrT.number_of_frames"), "{e}");
        let e = build(&[
            ("type", "notch"),
            ("cut_frequency_1", "3"),
            ("cut_frequency_2", "1"),
        ])
        .unwrap_err()
        .to_string();
        assert!(e.contains("StereoFrT.cut_frequency_2"), "{e}");
    }
}
