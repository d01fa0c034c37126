//! Noise-variance-based filters: StereoLLMMSE, StereoWienF (MATLAB `wiener2`) and the
//! consecutive Wiener filter StereoWienFC (appendix C).

use super::params::{FilterInfo, ParamInfo, Params};
use super::{StereoFilter, check_window, current};
use crate::{Image, PipelineError};
use rayon::prelude::*;

/// Rows per band of the window sums: bands run in parallel, each sliding its vertical sums
/// from its first row. Fixed, so results do not depend on the thread count.
const BAND: usize = 32;

/// Horizontal zero-padded running sums of `x` and `x^2` of one row (f64), into `rs`, `rq`.
fn horizontal_row(src: &[f32], a: usize, rs: &mut [f64], rq: &mut [f64]) {
    let w = src.len();
    let (mut s, mut q) = (0.0_f64, 0.0_f64);
    for x in src.iter().take(a.min(w)) {
        let x = f64::from(*x);
        s += x;
        q += x * x;
    }
    for v in 0..w {
        if v + a < w {
            let x = f64::from(src[v + a]);
            s += x;
            q += x * x;
        }
        if v > a {
            let x = f64::from(src[v - a - 1]);
            s -= x;
            q -= x * x;
        }
        rs[v] = s;
        rq[v] = q;
    }
}

/// [`horizontal_row`] for `N` rows at once (rows of `rs` and `rq` in order), the same
/// operations per row.
fn horizontal_rows<const N: usize>(src: [&[f32]; N], a: usize, rs: &mut [f64], rq: &mut [f64]) {
    let w = src[0].len();
    let (mut s, mut q) = ([0.0_f64; N], [0.0_f64; N]);
    for i in 0..N {
        for x in src[i].iter().take(a.min(w)) {
            let x = f64::from(*x);
            s[i] += x;
            q[i] += x * x;
        }
    }
    for v in 0..w {
        for i in 0..N {
            if v + a < w {
                let x = f64::from(src[i][v + a]);
                s[i] += x;
                q[i] += x * x;
            }
            if v > a {
                let x = f64::from(src[i][v - a - 1]);
                s[i] -= x;
                q[i] -= x * x;
            }
            rs[i * w + v] = s[i];
            rq[i * w + v] = q[i];
        }
    }
}

/// Calls `row(u, sums, sums_of_squares)` with the zero-padded window sums of the rows
/// `u0..u1` (one band), in order: horizontal running sums of the band's rows and its margin,
/// then vertical running sums from the band's first row.
fn window_rows_of_band(
    image: &Image<f32>,
    box_size: usize,
    u0: usize,
    u1: usize,
    mut row: impl FnMut(usize, &[f64], &[f64]),
) {
    let (w, h) = (image.width(), image.height());
    let a = box_size / 2;
    let lo = u0.saturating_sub(a);
    let hi = (u1 + a).min(h);
    let (mut hs, mut hq) = (vec![0.0_f64; (hi - lo) * w], vec![0.0_f64; (hi - lo) * w]);
    // Four rows at a time: independent running sums whose additions overlap (each row's own
    // arithmetic is that of horizontal_row).
    let mut r = lo;
    while r + 4 <= hi {
        let o = (r - lo) * w;
        horizontal_rows::<4>(
            std::array::from_fn(|i| image.row(r + i)),
            a,
            &mut hs[o..o + 4 * w],
            &mut hq[o..o + 4 * w],
        );
        r += 4;
    }
    for r in r..hi {
        let o = (r - lo) * w;
        horizontal_row(image.row(r), a, &mut hs[o..o + w], &mut hq[o..o + w]);
    }
    let (mut s, mut q) = (vec![0.0_f64; w], vec![0.0_f64; w]);
    for r in lo..(u0 + a).min(h) {
        let o = (r - lo) * w;
        for v in 0..w {
            s[v] += hs[o + v];
            q[v] += hq[o + v];
        }
    }
    for u in u0..u1 {
        if u + a < h {
            let o = (u + a - lo) * w;
            for v in 0..w {
                s[v] += hs[o + v];
                q[v] += hq[o + v];
            }
        }
        if u > a && u - a > lo {
            let o = (u - a - 1 - lo) * w;
            for v in 0..w {
                s[v] -= hs[o + v];
                q[v] -= hq[o + v];
            }
        }
        row(u, &s, &q);
    }
}

/// Zero-padded box sums of `x` and `x^2` over a `box_size` window, by separable running sums
/// (f64, cost independent of the window size).
#[cfg(test)]
fn box_sums_zero_padded(image: &Image<f32>, box_size: usize) -> (Vec<f64>, Vec<f64>) {
    let (w, h) = (image.width(), image.height());
    let (mut sum, mut sum_sq) = (vec![0.0_f64; w * h], vec![0.0_f64; w * h]);
    window_rows_of_band(image, box_size, 0, h, |u, s, q| {
        sum[u * w..(u + 1) * w].copy_from_slice(s);
        sum_sq[u * w..(u + 1) * w].copy_from_slice(q);
    });
    (sum, sum_sq)
}

/// MATLAB's `wiener2(L, [box box], noise)`: with zero-padded local mean `m` and variance `s2`
/// over the window, `out = m + (L - m) max(0, s2 - noise) / max(s2, noise)` (seed appendix C,
/// StereoWienF). Without a noise level, the noise is the mean of the local variances (summed
/// per band, then over the bands in order). Window sums are separable running sums in f64
/// (independent of the box size), the output is formed in the same pass as the vertical sums,
/// in parallel bands of rows.
pub fn wiener2(image: &Image<f32>, box_size: usize, noise: Option<f64>) -> Image<f32> {
    let (w, h) = (image.width(), image.height());
    let n = (box_size * box_size) as f64;
    let noise = noise.unwrap_or_else(|| {
        let parts: Vec<f64> = (0..h.div_ceil(BAND))
            .into_par_iter()
            .map(|b| {
                let mut part = 0.0_f64;
                window_rows_of_band(image, box_size, b * BAND, ((b + 1) * BAND).min(h), |_, s, q| {
                    part += s
                        .iter()
                        .zip(q)
                        .map(|(s, q)| q / n - (s / n) * (s / n))
                        .sum::<f64>();
                });
                part
            })
            .collect();
        parts.iter().sum::<f64>() / (w * h).max(1) as f64
    });
    let mut out = Image::filled(w, h, 0.0_f32);
    out.as_mut_slice()
        .par_chunks_mut(BAND * w)
        .enumerate()
        .for_each(|(b, rows)| {
            let u0 = b * BAND;
            window_rows_of_band(image, box_size, u0, u0 + rows.len() / w, |u, s, q| {
                let src = image.row(u);
                let row = &mut rows[(u - u0) * w..(u - u0 + 1) * w];
                for v in 0..w {
                    let m = s[v] / n;
                    let s2 = q[v] / n - m * m;
                    let gain = (s2 - noise).max(0.0) / s2.max(noise);
                    let gain = if gain.is_finite() { gain } else { 0.0 };
                    row[v] = (m + (f64::from(src[v]) - m) * gain) as f32;
                }
            });
        });
    out
}

/// StereoWienF: one pass of [`wiener2`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Wiener {
    /// Window size (odd).
    pub box_size: usize,
    /// Assumed noise variance; `None` = the mean local variance (wiener2's default).
    pub noise_level: Option<f64>,
}

/// StereoWienFC: [`wiener2`] applied `number_of_consecutive_applications` times.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WienerConsecutive {
    /// One pass.
    pub pass: Wiener,
    /// Passes.
    pub number_of_consecutive_applications: usize,
}

/// StereoLLMMSE: `out = m + (L - m) s2 / (s2 + noise)` with the local mean and variance over a
/// window clipped to the image (LLMMSE estimator, Kuan et al.).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Llmmse {
    /// Window size (odd).
    pub box_size: usize,
    /// Assumed noise variance.
    pub noise_level: f64,
}

const BOX: ParamInfo = ParamInfo {
    key: "box_size",
    table6: "3,5,7,9,11",
    default: "3",
};

const INFOS: [FilterInfo; 3] = [
    FilterInfo {
        name: "StereoLLMMSE",
        description: "local linear minimum mean square error filter",
        params: &[
            BOX,
            ParamInfo {
                key: "noise_level",
                table6: "2,4,6,8,16,32,64,128,256",
                default: "16",
            },
        ],
        temporal: false,
    },
    FilterInfo {
        name: "StereoWienF",
        description: "Wiener filter (MATLAB wiener2: zero-padded local statistics)",
        params: &[
            BOX,
            ParamInfo {
                key: "noise_level",
                table6: "2,4,6,8,16,32,64,128,256",
                default: "unset: the mean local variance (wiener2)",
            },
        ],
        temporal: false,
    },
    FilterInfo {
        name: "StereoWienFC",
        description: "consecutive Wiener filter (wiener2 applied repeatedly)",
        params: &[
            BOX,
            ParamInfo {
                key: "noise_level",
                table6: "2,4,6,8,16,32,64,128,256",
                default: "256",
            },
            ParamInfo {
                key: "number_of_consecutive_applications",
                table6: "1,3,5,7,9",
                default: "9",
            },
        ],
        temporal: false,
    },
];

/// The filters of this family.
pub fn infos() -> Vec<FilterInfo> {
    INFOS.to_vec()
}

/// Builds a filter of this family.
pub fn build(name: &str, pairs: &[(String, String)]) -> Option<Result<Box<dyn StereoFilter>, PipelineError>> {
    Params::build_in(&INFOS, name, pairs, |name, p| {
        let box_size = p.odd("box_size", 3, 1)?;
        let f: Box<dyn StereoFilter> = match name {
            "StereoLLMMSE" => {
                let noise_level = p.f64_in("noise_level", 16.0, 0.0, f64::MAX)?;
                Box::new(Llmmse {
                    box_size,
                    noise_level,
                })
            }
            "StereoWienF" => {
                let given = pairs.iter().any(|(k, _)| k.trim() == "noise_level");
                let noise = p.f64_in("noise_level", 256.0, 0.0, f64::MAX)?;
                Box::new(Wiener {
                    box_size,
                    noise_level: given.then_some(noise),
                })
            }
            _ => {
                let noise = p.f64_in("noise_level", 256.0, 0.0, f64::MAX)?;
                let n = p.usize_min("number_of_consecutive_applications", 9, 1)?;
                Box::new(WienerConsecutive {
                    pass: Wiener {
                        box_size,
                        noise_level: Some(noise),
                    },
                    number_of_consecutive_applications: n,
                })
            }
        };
        Ok(f)
    })
}

impl StereoFilter for Wiener {
    fn name(&self) -> &'static str {
        "StereoWienF"
    }
    fn apply(&self, frames: &[&Image<f32>]) -> Result<Image<f32>, PipelineError> {
        let img = current(frames)?;
        check_window(self.name(), "box_size", self.box_size, img)?;
        Ok(wiener2(img, self.box_size, self.noise_level))
    }
}

impl StereoFilter for WienerConsecutive {
    fn name(&self) -> &'static str {
        "StereoWienFC"
    }
    fn apply(&self, frames: &[&Image<f32>]) -> Result<Image<f32>, PipelineError> {
        let img = current(frames)?;
        check_window(self.name(), "box_size", self.pass.box_size, img)?;
        let mut out = wiener2(img, self.pass.box_size, self.pass.noise_level);
        for _ in 1..self.number_of_consecutive_applications {
            out = wiener2(&out, self.pass.box_size, self.pass.noise_level);
        }
        Ok(out)
    }
}

impl StereoFilter for Llmmse {
    fn name(&self) -> &'static str {
        "StereoLLMMSE"
    }
    fn apply(&self, frames: &[&Image<f32>]) -> Result<Image<f32>, PipelineError> {
        let img = current(frames)?;
        check_window(self.name(), "box_size", self.box_size, img)?;
        let table = super::box_stats::SummedArea::new(img);
        let a = (self.box_size / 2) as isize;
        let w = img.width();
        let mut out = Image::filled(w, img.height(), 0.0_f32);
        out.as_mut_slice()
            .par_chunks_mut(w)
            .enumerate()
            .for_each(|(u, row)| {
                for (v, o) in row.iter_mut().enumerate() {
                    let (ui, vi) = (u as isize, v as isize);
                    let (s, q, n) = table.rect(ui - a, ui + a + 1, vi - a, vi + a + 1);
                    let n = n as f64;
                    let m = s / n;
                    let s2 = (q / n - m * m).max(0.0);
                    let gain = s2 / (s2 + self.noise_level);
                    let gain = if gain.is_finite() { gain } else { 0.0 };
                    *o = (m + (f64::from(img.get(u, v)) - m) * gain) as f32;
                }
            });
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Property: wiener2 equals its formula on a hand-computed 3x3 case, borders included
    /// (zero padding: the corner's window holds four image pixels and five zeros).
    #[test]
    fn wiener2_matches_hand_computation() {
        let img = Image::from_vec(3, 3, vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]).unwrap();
        let out = wiener2(&img, 3, Some(2.0));
        // Centre: mean 5, variance (285 / 9) - 25 = 6.6667, gain (6.6667 - 2) / 6.6667.
        assert!((f64::from(out.get(1, 1)) - 5.0).abs() < 1e-5);
        // Corner (0, 0): pixels 1, 2, 4, 5 and zeros: mean 12/9, mean square 46/9.
        let m: f64 = 12.0 / 9.0;
        let s2: f64 = 46.0 / 9.0 - m * m;
        let expected = m + (1.0 - m) * (s2 - 2.0).max(0.0) / s2.max(2.0);
        assert!(
            (f64::from(out.get(0, 0)) - expected).abs() < 1e-5,
            "{} vs {expected}",
            out.get(0, 0)
        );
        // Default noise: the mean local variance.
        let default = wiener2(&img, 3, None);
        let (sum, sq) = box_sums_zero_padded(&img, 3);
        let mean_var: f64 = (0..9).map(|i| sq[i] / 9.0 - (sum[i] / 9.0).powi(2)).sum::<f64>() / 9.0;
        assert_eq!(default, wiener2(&img, 3, Some(mean_var)));
    }

    /// Property: wiener2 with its estimated noise (a sum over the whole image) and with a
    /// given one is bit-identical for 1, 2 and 3 threads, on an image of several bands.
    #[test]
    fn same_result_for_any_thread_count() {
        let img = Image::from_vec(
            37,
            101,
            (0..37 * 101)
                .map(|i| ((i as f32) * 0.731).sin() * 50.0 + (i % 7) as f32 * 0.37)
                .collect(),
        )
        .unwrap();
        let run = |threads: usize, noise: Option<f64>| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| wiener2(&img, 5, noise))
        };
        for noise in [None, Some(3.0)] {
            let one = run(1, noise);
            for threads in [2, 3] {
                let other = run(threads, noise);
                assert!(
                    one.as_slice()
                        .iter()
                        .zip(other.as_slice())
                        .all(|(a, b)| a.to_bits() == b.to_bits()),
                    "{threads} threads, noise {noise:?}"
                );
            }
        }
    }

    /// Property: a constant image stays constant away from the zero-padded border, for every
    /// filter of this family, and consecutive passes smooth noise further.
    #[test]
    fn constants_stay_and_passes_smooth() {
        let flat = Image::filled(20, 12, 500.0_f32);
        for f in [
            build("StereoWienF", &[]).unwrap().unwrap(),
            build(
                "StereoWienFC",
                &[("number_of_consecutive_applications".into(), "3".into())],
            )
            .unwrap()
            .unwrap(),
            build("StereoLLMMSE", &[]).unwrap().unwrap(),
        ] {
            let out = f.apply(&[&flat]).unwrap();
            for u in 3..9 {
                for v in 3..17 {
                    assert!((out.get(u, v) - 500.0).abs() < 1e-3, "{}", f.name());
                }
            }
        }
        // LLMMSE clips its window: borders stay too.
        let out = build("StereoLLMMSE", &[])
            .unwrap()
            .unwrap()
            .apply(&[&flat])
            .unwrap();
        assert!((out.get(0, 0) - 500.0).abs() < 1e-3);
        let noisy = crate::test_input::image(&mut crate::test_input::Lcg::new(1), 40, 30, |_, state| {
            1000.0 + ((state >> 40) as f32 / (1u64 << 24) as f32 - 0.5) * 40.0
        });
        let std = |img: &Image<f32>| {
            let vals: Vec<f64> = (5..25)
                .flat_map(|u| (5..35).map(move |v| (u, v)))
                .map(|(u, v)| f64::from(img.get(u, v)))
                .collect();
            let m = vals.iter().sum::<f64>() / vals.len() as f64;
            (vals.iter().map(|x| (x - m).powi(2)).sum::<f64>() / vals.len() as f64).sqrt()
        };
        let one = wiener2(&noisy, 3, Some(256.0));
        let three = WienerConsecutive {
            pass: Wiener {
                box_size: 3,
                noise_level: Some(256.0),
            },
            number_of_consecutive_applications: 3,
        }
        .apply(&[&noisy])
        .unwrap();
        assert!(std(&one) < std(&noisy) && std(&three) < std(&one));
    }

    /// Property: bad parameters are refused with the parameter named.
    #[test]
    fn bad_parameters() {
        let e = build("StereoWienF", &[("box_size".into(), "4".into())])
            .unwrap()
            .unwrap_err()
            .to_string();
        assert!(e.contains("StereoWienF.box_size") && e.contains("odd"), "{e}");
        let e = build("StereoWienF", &[("boxsize".into(), "3".into())])
            .unwrap()
            .unwrap_err()
            .to_string();
        assert!(e.contains("unknown parameter"), "{e}");
        let f = build("StereoWienF", &[("box_size".into(), "11".into())])
            .unwrap()
            .unwrap();
        let small = Image::filled(8, 8, 0.0_f32);
        assert!(
            f.apply(&[&small])
                .unwrap_err()
                .to_string()
                .contains("larger than")
        );
    }
}
