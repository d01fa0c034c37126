//! StereoFrS: spatial frequency filtering of each pixel's neighbourhood (seed appendix C).

use super::band::{FrequencyType, bin_index, check_cuts};
use crate::filter::{FilterInfo, ParamInfo, Params, StereoFilter, check_window, current};
use crate::{Image, PipelineError};
use rayon::prelude::*;
use rustfft::FftPlanner;
use rustfft::num_complex::Complex;

/// StereoFrS (seed appendix C): for each pixel, the `box_size` x `box_size` neighbourhood
/// centred on it is transformed by a 2-D FFT, the bins outside the pass set of
/// [`FrequencyType`] (radial index `sqrt(kx^2 + ky^2)`) are set to 0, the inverse FFT is taken
/// and the absolute value of its centre element is the output.
///
/// The centre of `ifft(mask * fft(patch))` is a fixed linear combination of the patch, so the
/// filter is computed as the spatial correlation of the image with [`StereoFrS::kernel`]
/// followed by `abs()`: identical to the per-pixel FFT, at `box_size^2` operations per pixel.
/// Neighbours outside the image take the value of the nearest border pixel (edge
/// replication; the seed does not say how it treats the border).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct StereoFrS {
    /// Neighbourhood size "box" (odd; table 6: 5, 7, 11, 15, 19, 23, 27).
    pub box_size: usize,
    /// Filter "Type".
    pub r#type: FrequencyType,
    /// "Cut frequency 1" (FCut1), a radial bin index in `0..=(box_size - 1) / 2`.
    pub cut_frequency_1: usize,
    /// "Cut frequency 2" (band-pass and notch only), in `cut_frequency_1..=(box_size - 1) / 2`.
    pub cut_frequency_2: usize,
}

/// Table 6 parameters of StereoFrS; defaults are table 17's top overall setting.
pub const INFO: FilterInfo = FilterInfo {
    name: "StereoFrS",
    description: "spatial frequency filter (FFT of each neighbourhood, bins masked, |centre| of the inverse)",
    params: &[
        ParamInfo {
            key: "box_size",
            table6: "5,7,11,15,19,23,27",
            default: "15",
        },
        ParamInfo {
            key: "type",
            table6: "low-pass, high-pass, band-pass, notch",
            default: "low-pass",
        },
        ParamInfo {
            key: "cut_frequency_1",
            table6: "0.25*(box_size-1) by 1 to 0.5*(box_size-1)",
            default: "4",
        },
        ParamInfo {
            key: "cut_frequency_2",
            table6: "cut_frequency_1 by 1 to 0.5*(box_size-1) (band-pass, notch)",
            default: "cut_frequency_1",
        },
    ],
    temporal: false,
};

impl StereoFrS {
    /// Reads the parameters of [`INFO`] (unset ones take their defaults) and checks them.
    pub fn from_params(p: &mut Params) -> Result<Self, PipelineError> {
        let box_size = p.odd("box_size", 15, 1)?;
        let r#type = FrequencyType::read(p, "low-pass")?;
        let cut_frequency_1 = p.usize_min("cut_frequency_1", 4, 0)?;
        let cut_frequency_2 = p.usize_min("cut_frequency_2", cut_frequency_1, 0)?;
        let f = Self {
            box_size,
            r#type,
            cut_frequency_1,
            cut_frequency_2,
        };
        f.check()?;
        Ok(f)
    }

    /// Fails on an even box or cut frequencies out of range.
    fn check(&self) -> Result<(), PipelineError> {
        if self.box_size.is_multiple_of(2) {
            return Err(PipelineError::invalid(
                "StereoFrS.box_size",
                self.box_size,
                "must be odd (a window centred on the pixel)",
            ));
        }
        check_cuts(
            "StereoFrS",
            "box_size",
            self.box_size,
            self.cut_frequency_1,
            self.cut_frequency_2,
        )
    }

    /// The correlation kernel, `box_size^2` weights row-major: the centre of
    /// `ifft2(mask * fft2(patch))` (MATLAB normalisation, `1 / N^2` in the inverse) equals
    /// `sum_x kernel[x] patch[x]`, with `kernel[x] = m((c - x) mod N)`, `m = ifft2(mask)` and
    /// `c = (N - 1) / 2` the centre. The mask is symmetric (`k` and `N - k` are kept alike), so
    /// `m` is real. Computed once with rustfft.
    pub fn kernel(&self) -> Vec<f64> {
        let n = self.box_size;
        let (c1, c2) = (self.cut_frequency_1, self.cut_frequency_2);
        let mut m: Vec<Complex<f64>> = (0..n * n)
            .map(|k| {
                let (ky, kx) = (bin_index(k / n, n), bin_index(k % n, n));
                let keep = self.r#type.keeps(ky * ky + kx * kx, c1, c2);
                Complex::new(if keep { 1.0 } else { 0.0 }, 0.0)
            })
            .collect();
        let ifft = FftPlanner::<f64>::new().plan_fft_inverse(n);
        // Rows, then columns (by transposing), then back.
        ifft.process(&mut m);
        let mut t: Vec<Complex<f64>> = (0..n * n).map(|k| m[(k % n) * n + k / n]).collect();
        ifft.process(&mut t);
        let scale = 1.0 / (n * n) as f64;
        let m: Vec<f64> = (0..n * n).map(|k| t[(k % n) * n + k / n].re * scale).collect();
        let c = n / 2;
        (0..n * n)
            .map(|x| {
                let (i, j) = (x / n, x % n);
                m[((c + n - i) % n) * n + (c + n - j) % n]
            })
            .collect()
    }
}

impl StereoFilter for StereoFrS {
    fn name(&self) -> &'static str {
        "StereoFrS"
    }
    fn apply(&self, frames: &[&Image<f32>]) -> Result<Image<f32>, PipelineError> {
        let img = current(frames)?;
        self.check()?;
        check_window(self.name(), "box_size", self.box_size, img)?;
        let kernel: Vec<f32> = self.kernel().iter().map(|&k| k as f32).collect();
        let n = self.box_size;
        let a = n / 2;
        let (w, h) = (img.width(), img.height());
        // The image edge-replicated by `a` on every side: patch pixel (i, j) of output pixel
        // (u, v) is padded[u + i][v + j].
        let pw = w + 2 * a;
        let clamp = |x: usize, len: usize| x.saturating_sub(a).min(len - 1);
        let mut padded = vec![0.0_f32; pw * (h + 2 * a)];
        padded.par_chunks_mut(pw).enumerate().for_each(|(pu, row)| {
            let src = img.row(clamp(pu, h));
            for (pv, x) in row.iter_mut().enumerate() {
                *x = src[clamp(pv, w)];
            }
        });
        let mut out = Image::filled(w, h, 0.0_f32);
        out.as_mut_slice()
            .par_chunks_mut(w)
            .enumerate()
            .for_each(|(u, row)| {
                for i in 0..n {
                    let src = &padded[(u + i) * pw..(u + i + 1) * pw];
                    for j in 0..n {
                        let k = kernel[i * n + j];
                        if k == 0.0 {
                            continue;
                        }
                        for (o, x) in row.iter_mut().zip(&src[j..j + w]) {
                            *o += k * x;
                        }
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

    fn random(w: usize, h: usize, seed: u64) -> Image<f32> {
        crate::test_input::image(&mut crate::test_input::Lcg::new(seed), w, h, |_, state| {
            ((state >> 40) % 1000) as f32
        })
    }

    /// The direct route of appendix C: per pixel, 2-D FFT of the edge-replicated patch, mask,
    /// inverse FFT, |centre|.
    fn direct(f: &StereoFrS, img: &Image<f32>) -> Image<f32> {
        let n = f.box_size;
        let a = n as isize / 2;
        let mut planner = FftPlanner::<f64>::new();
        let (fwd, inv) = (planner.plan_fft_forward(n), planner.plan_fft_inverse(n));
        let fft2 = |buf: &mut Vec<Complex<f64>>, plan: &std::sync::Arc<dyn rustfft::Fft<f64>>| {
            plan.process(buf);
            let mut t: Vec<Complex<f64>> = (0..n * n).map(|k| buf[(k % n) * n + k / n]).collect();
            plan.process(&mut t);
            *buf = (0..n * n).map(|k| t[(k % n) * n + k / n]).collect();
        };
        let (w, h) = (img.width() as isize, img.height() as isize);
        let mut out = Image::filled(img.width(), img.height(), 0.0_f32);
        for u in 0..h {
            for v in 0..w {
                let mut buf: Vec<Complex<f64>> = (0..n * n)
                    .map(|k| {
                        let uu = (u - a + (k / n) as isize).clamp(0, h - 1) as usize;
                        let vv = (v - a + (k % n) as isize).clamp(0, w - 1) as usize;
                        Complex::new(f64::from(img.get(uu, vv)), 0.0)
                    })
                    .collect();
                fft2(&mut buf, &fwd);
                for (k, b) in buf.iter_mut().enumerate() {
                    let (ky, kx) = (bin_index(k / n, n), bin_index(k % n, n));
                    if !f
                        .r#type
                        .keeps(ky * ky + kx * kx, f.cut_frequency_1, f.cut_frequency_2)
                    {
                        *b = Complex::new(0.0, 0.0);
                    }
                }
                fft2(&mut buf, &inv);
                let c = (n / 2) * n + n / 2;
                out.set(u as usize, v as usize, (buf[c].norm() / (n * n) as f64) as f32);
            }
        }
        out
    }

    /// Property: the fixed-kernel route equals the per-pixel FFT route, borders included, for
    /// every filter type.
    #[test]
    fn kernel_route_equals_per_pixel_fft() {
        let img = random(13, 11, 3);
        for (r#type, c1, c2) in [
            (FrequencyType::LowPass, 1, 1),
            (FrequencyType::HighPass, 2, 2),
            (FrequencyType::BandPass, 1, 2),
            (FrequencyType::Notch, 1, 2),
        ] {
            let f = StereoFrS {
                box_size: 7,
                r#type,
                cut_frequency_1: c1,
                cut_frequency_2: c2,
            };
            let fast = f.apply(&[&img]).unwrap();
            let slow = direct(&f, &img);
            for (a, b) in fast.as_slice().iter().zip(slow.as_slice()) {
                assert!((a - b).abs() < 1e-2, "{type:?}: {a} vs {b}");
            }
        }
    }

    /// Property: low-pass keeps a constant image (the kernel sums to 1); high-pass turns it
    /// into 0 (the DC bin is removed).
    #[test]
    fn constants_low_pass_keep_high_pass_zero() {
        let flat = Image::filled(20, 17, 700.0_f32);
        let low = StereoFrS {
            box_size: 15,
            r#type: FrequencyType::LowPass,
            cut_frequency_1: 4,
            cut_frequency_2: 4,
        };
        assert!(
            low.apply(&[&flat])
                .unwrap()
                .as_slice()
                .iter()
                .all(|&x| (x - 700.0).abs() < 1e-2)
        );
        let high = StereoFrS {
            r#type: FrequencyType::HighPass,
            ..low
        };
        assert!(
            high.apply(&[&flat])
                .unwrap()
                .as_slice()
                .iter()
                .all(|&x| x.abs() < 1e-2)
        );
    }

    /// Property: bad parameters are refused, naming the parameter; windows larger than the
    /// image are refused.
    #[test]
    fn bad_parameters() {
        let build = |pairs: &[(&str, &str)]| {
            let pairs: Vec<(String, String)> = pairs
                .iter()
                .map(|(k, v)| (k.to_string(), v.to_string()))
                .collect();
            StereoFrS::from_params(&mut Params::new("StereoFrS", &pairs))
        };
        let e = build(&[("box_size", "6")]).unwrap_err().to_string();
        assert!(e.contains("StereoFrS.box_size") && e.contains("odd"), "{e}");
        let e = build(&[("box_size", "7"), ("cut_frequency_1", "4")])
            .unwrap_err()
            .to_string();
        assert!(e.contains("StereoFrS.cut_frequency_1"), "{e}");
        let e = build(&[
            ("type", "band-pass"),
            ("cut_frequency_1", "3"),
            ("cut_frequency_2", "2"),
        ])
        .unwrap_err()
        .to_string();
        assert!(e.contains("StereoFrS.cut_frequency_2"), "{e}");
        let e = build(&[("type", "comb")]).unwrap_err().to_string();
        assert!(e.contains("StereoFrS.type"), "{e}");
        let f = build(&[]).unwrap();
        assert_eq!(
            (f.box_size, f.r#type, f.cut_frequency_1, f.cut_frequency_2),
            (15, FrequencyType::LowPass, 4, 4)
        );
        let e = f
            .apply(&[&Image::filled(10, 10, 0.0_f32)])
            .unwrap_err()
            .to_string();
        assert!(e.contains("larger than"), "{e}");
    }
}
