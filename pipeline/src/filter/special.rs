//! Special filters: anisotropic diffusion (StereoAniDif) and non-local means
//! (StereoNLMeans), appendix C.

use super::params::{FilterInfo, ParamInfo, Params};
use super::{StereoFilter, check_window, current};
use crate::simd::Backend;
use crate::{Image, PipelineError};
use rayon::prelude::*;

/// The conduction function of anisotropic diffusion.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Diffusion {
    /// `c = exp(-(d / k)^2)`.
    Exponential,
    /// `c = 1 / (1 + (d / k)^2)`.
    InverseQuadratic,
}

/// StereoAniDif (Perona-Malik): `L <- L + gamma (c_N d_N + c_E d_E + c_W d_W + c_S d_S)` for
/// `iterations` passes, with `d` the differences to the four neighbours (zero across the
/// border) and `c` the conduction function of `d / k`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AnisotropicDiffusion {
    /// Conduction function.
    pub function: Diffusion,
    /// Passes.
    pub iterations: usize,
    /// Step `g` (stable up to 0.25).
    pub gamma: f64,
    /// Edge scale `k`.
    pub k: f64,
}

/// StereoNLMeans: every pixel becomes the weighted mean of the pixels within
/// `search_area_box_size` rows and columns of it, weighted `exp(-d2 / h^2)` with `d2` the mean
/// squared difference between the `box_size` patches around the two pixels (pixels outside the
/// image are ignored, in the search and in the patches).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NlMeans {
    /// Patch size (odd).
    pub box_size: usize,
    /// Search half-size, pixels before and after in rows and columns.
    pub search_area_box_size: usize,
    /// Colour closeness strength `h`.
    pub h_parameter: f64,
}

const INFOS: [FilterInfo; 2] = [
    FilterInfo {
        name: "StereoAniDif",
        description: "anisotropic diffusion (Perona-Malik)",
        params: &[
            ParamInfo {
                key: "function",
                table6: "exponential, 1/k",
                default: "exponential",
            },
            ParamInfo {
                key: "iterations",
                table6: "1,10,100,200",
                default: "10",
            },
            ParamInfo {
                key: "gamma",
                table6: "0 by 0.01 to 0.25",
                default: "0.1",
            },
            ParamInfo {
                key: "k",
                table6: "1,5,10,20,50,100,200",
                default: "200",
            },
        ],
        temporal: false,
    },
    FilterInfo {
        name: "StereoNLMeans",
        description: "non-local means",
        params: &[
            ParamInfo {
                key: "box_size",
                table6: "3,5,7,9,11",
                default: "3",
            },
            ParamInfo {
                key: "search_area_box_size",
                table6: "5,10,20,40,80",
                default: "5",
            },
            ParamInfo {
                key: "h_parameter",
                table6: "1,3,5,7,9,11",
                default: "11",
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
        Ok(if name == "StereoAniDif" {
            let function = match p.choice("function", "exponential", &["exponential", "exp", "1/k"])? {
                "1/k" => Diffusion::InverseQuadratic,
                _ => Diffusion::Exponential,
            };
            Box::new(AnisotropicDiffusion {
                function,
                iterations: p.usize_min("iterations", 10, 0)?,
                gamma: p.f64_in("gamma", 0.1, 0.0, 0.25)?,
                k: p.f64_in("k", 200.0, f64::MIN_POSITIVE, f64::MAX)?,
            })
        } else {
            Box::new(NlMeans {
                box_size: p.odd("box_size", 3, 1)?,
                search_area_box_size: p.window("search_area_box_size", 5, 1)?,
                h_parameter: p.f64_in("h_parameter", 11.0, f64::MIN_POSITIVE, f64::MAX)?,
            })
        })
    })
}

impl StereoFilter for AnisotropicDiffusion {
    fn name(&self) -> &'static str {
        "StereoAniDif"
    }
    fn apply(&self, frames: &[&Image<f32>]) -> Result<Image<f32>, PipelineError> {
        let img = current(frames)?;
        let (w, h) = (img.width(), img.height());
        let mut a = img.clone();
        let mut b = img.clone();
        let inv_k2 = 1.0 / (self.k * self.k);
        let c = |d: f32| -> f32 {
            let x = f64::from(d) * f64::from(d) * inv_k2;
            (match self.function {
                Diffusion::Exponential => (-x).exp(),
                Diffusion::InverseQuadratic => 1.0 / (1.0 + x),
            }) as f32
        };
        let g = self.gamma as f32;
        for _ in 0..self.iterations {
            let src = &a;
            b.as_mut_slice()
                .par_chunks_mut(w)
                .enumerate()
                .for_each(|(u, row)| {
                    for (v, out) in row.iter_mut().enumerate() {
                        let x = src.get(u, v);
                        let dn = if u > 0 { src.get(u - 1, v) - x } else { 0.0 };
                        let ds = if u + 1 < h { src.get(u + 1, v) - x } else { 0.0 };
                        let dw = if v > 0 { src.get(u, v - 1) - x } else { 0.0 };
                        let de = if v + 1 < w { src.get(u, v + 1) - x } else { 0.0 };
                        *out = x + g * (c(dn) * dn + c(de) * de + c(dw) * dw + c(ds) * ds);
                    }
                });
            std::mem::swap(&mut a, &mut b);
        }
        Ok(a)
    }
}

/// `exp(-x)` for `x >= 0` without a library call, so the weight loop of NL-means vectorises:
/// `2^-t` with `t = x log2(e)` split into its integer part (the float exponent) and fraction
/// (a degree-7 Taylor polynomial of `exp` on `(-ln 2, 0]`, error below 2e-6). Zero for
/// `t >= 126`.
#[inline(always)]
fn exp_neg(x: f32) -> f32 {
    let t = (x * std::f32::consts::LOG2_E).clamp(0.0, 126.0);
    // floor(t) (t in [0, 126]; NaN, which `as` turns into 0, replaced by 0 first), without
    // the range checks of `as`, so the conversion is one vector instruction.
    let t_or_zero = if t >= 0.0 { t } else { 0.0 };
    // SAFETY: t_or_zero is in [0, 126], representable in i32.
    let i: i32 = unsafe { t_or_zero.to_int_unchecked() };
    let y = -(t - i as f32) * std::f32::consts::LN_2;
    let mut p = 1.0 / 5040.0;
    p = p * y + 1.0 / 720.0;
    p = p * y + 1.0 / 120.0;
    p = p * y + 1.0 / 24.0;
    p = p * y + 1.0 / 6.0;
    p = p * y + 0.5;
    p = p * y + 1.0;
    p = p * y + 1.0;
    let scale = f32::from_bits(((127 - i) as u32) << 23);
    if t >= 126.0 { 0.0 } else { p * scale }
}

/// The squared differences of rows `rows` of `img` to their partners at offset `(dy, dx)`
/// over the columns `cols` (those with a partner), into `diff`: one row per image row, padded
/// by `r` zeros on both sides, 0 where the partner is absent.
#[inline(always)]
fn squared_differences(
    img: &Image<f32>,
    rows: std::ops::Range<usize>,
    (dy, dx): (isize, isize),
    cols: std::ops::Range<usize>,
    r: usize,
    diff: &mut [f32],
) {
    let (w, h) = (img.width(), img.height());
    let pw = w + 2 * r;
    let (v0, v1) = (cols.start, cols.end);
    for (k, u) in rows.enumerate() {
        let uu = u as isize + dy;
        let row = &mut diff[k * pw..(k + 1) * pw];
        row.fill(0.0);
        if uu < 0 || uu >= h as isize {
            continue;
        }
        let a = &img.row(u)[v0..v1];
        let p = &img.row(uu as usize)[(v0 as isize + dx) as usize..(v1 as isize + dx) as usize];
        for ((o, &x), &y) in row[r + v0..r + v1].iter_mut().zip(a).zip(p) {
            let d = x - y;
            *o = d * d;
        }
    }
}

/// Horizontal patch sums of the first `rows` padded rows of `diff` (width `w` plus `b - 1`)
/// into `hsum` (width `w`): `b` shifted adds of each padded row (vectorised, exact; no
/// running-sum drift).
#[inline(always)]
fn horizontal_sums(diff: &[f32], rows: usize, w: usize, b: usize, hsum: &mut [f32]) {
    let pw = w + 2 * (b / 2);
    for k in 0..rows {
        let src = &diff[k * pw..(k + 1) * pw];
        let dst = &mut hsum[k * w..(k + 1) * w];
        dst.copy_from_slice(&src[..w]);
        for j in 1..b {
            for (d, &x) in dst.iter_mut().zip(&src[j..j + w]) {
                *d += x;
            }
        }
    }
}

impl NlMeans {
    /// Rows `u0 .. u0 + band` of the output (see [`StereoFilter::apply`]).
    #[inline(always)]
    fn band_generic(&self, img: &Image<f32>, u0: usize, band: usize, out_rows: &mut [f32], inv_h2: f32) {
        let (w, h) = (img.width(), img.height());
        let s = self.search_area_box_size as isize;
        let b = self.box_size;
        let r = b / 2;
        let u1 = (u0 + band).min(h);
        let (lo, hi) = (u0.saturating_sub(r), (u1 + r).min(h));
        let rows = hi - lo;
        // Rows of squared differences padded by r zeros on both sides.
        let pw = w + 2 * r;
        let mut num = vec![0.0_f32; (u1 - u0) * w];
        let mut den = vec![0.0_f32; (u1 - u0) * w];
        let mut diff = vec![0.0_f32; rows * pw];
        let mut hsum = vec![0.0_f32; rows * w];
        let mut vsum = vec![0.0_f32; w];
        let mut inv_cols = vec![0.0_f32; w];
        let mut weight = vec![0.0_f32; w];
        for dy in -s..=s {
            for dx in -s..=s {
                // Squared differences to the partner at (u + dy, v + dx); 0 where absent.
                let (v0, v1) = ((-dx).max(0) as usize, (w as isize - dx.max(0)).max(0) as usize);
                if v0 >= v1 {
                    continue;
                }
                squared_differences(img, lo..hi, (dy, dx), v0..v1, r, &mut diff);
                horizontal_sums(&diff, rows, w, b, &mut hsum);
                // Patch columns valid for both pixels.
                for (v, c) in inv_cols.iter_mut().enumerate() {
                    let lo_v = (v as isize - r as isize).max(0).max(-dx);
                    let hi_v = ((v + r + 1) as isize).min(w as isize).min(w as isize - dx);
                    *c = 1.0 / (hi_v - lo_v).max(1) as f32;
                }
                // Vertical running sums over the patch height (at most band + 2r steps).
                vsum.fill(0.0);
                for pu in u0.saturating_sub(r)..(u0 + r).min(hi) {
                    for (a, b) in vsum.iter_mut().zip(&hsum[(pu - lo) * w..(pu - lo + 1) * w]) {
                        *a += b;
                    }
                }
                for u in u0..u1 {
                    if u + r < hi {
                        for (a, b) in vsum.iter_mut().zip(&hsum[(u + r - lo) * w..(u + r - lo + 1) * w]) {
                            *a += b;
                        }
                    }
                    if u > r && u - r > lo {
                        for (a, b) in vsum.iter_mut().zip(&hsum[(u - r - 1 - lo) * w..(u - r - lo) * w]) {
                            *a -= b;
                        }
                    }
                    let uu = u as isize + dy;
                    if uu < 0 || uu >= h as isize {
                        continue;
                    }
                    let pu0 = (u as isize - r as isize).max(0).max(-dy);
                    let pu1 = ((u + r + 1) as isize).min(h as isize).min(h as isize - dy);
                    let scale = inv_h2 / (pu1 - pu0).max(1) as f32;
                    let partner =
                        &img.row(uu as usize)[(v0 as isize + dx) as usize..(v1 as isize + dx) as usize];
                    let base = (u - u0) * w;
                    let (nr, dr) = (&mut num[base + v0..base + v1], &mut den[base + v0..base + v1]);
                    // Weights first (a pure vectorisable map), then the sums.
                    let wt = &mut weight[v0..v1];
                    for ((o, &sum), &ic) in wt.iter_mut().zip(&vsum[v0..v1]).zip(&inv_cols[v0..v1]) {
                        *o = exp_neg(sum * ic * scale);
                    }
                    for (((n, d), &p), &wg) in nr.iter_mut().zip(dr.iter_mut()).zip(partner).zip(wt.iter()) {
                        *n += wg * p;
                        *d += wg;
                    }
                }
            }
        }
        for (o, (n, d)) in out_rows.iter_mut().zip(num.iter().zip(&den)) {
            *o = n / d;
        }
    }

    /// [`NlMeans::band_generic`] compiled for AVX2 and FMA.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn band_avx2(&self, img: &Image<f32>, u0: usize, band: usize, out_rows: &mut [f32], inv_h2: f32) {
        self.band_generic(img, u0, band, out_rows, inv_h2)
    }

    /// [`NlMeans::band_generic`] compiled for AVX-512 (F, VL).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma,avx512f,avx512vl")]
    fn band_avx512(&self, img: &Image<f32>, u0: usize, band: usize, out_rows: &mut [f32], inv_h2: f32) {
        self.band_generic(img, u0, band, out_rows, inv_h2)
    }

    fn band(
        &self,
        img: &Image<f32>,
        u0: usize,
        band: usize,
        out_rows: &mut [f32],
        inv_h2: f32,
        backend: Backend,
    ) {
        match backend {
            // SAFETY: `Backend` values other than Portable are only made for CPUs that have
            // their features (AVX2 implies FMA on every CPU that has both detected below).
            #[cfg(target_arch = "x86_64")]
            Backend::Avx512 if std::arch::is_x86_feature_detected!("fma") => unsafe {
                self.band_avx512(img, u0, band, out_rows, inv_h2)
            },
            #[cfg(target_arch = "x86_64")]
            Backend::Avx2 | Backend::Avx512 if std::arch::is_x86_feature_detected!("fma") => unsafe {
                self.band_avx2(img, u0, band, out_rows, inv_h2)
            },
            _ => self.band_generic(img, u0, band, out_rows, inv_h2),
        }
    }
}

impl StereoFilter for NlMeans {
    fn name(&self) -> &'static str {
        "StereoNLMeans"
    }
    fn apply(&self, frames: &[&Image<f32>]) -> Result<Image<f32>, PipelineError> {
        let img = current(frames)?;
        check_window(self.name(), "box_size", self.box_size, img)?;
        let (w, h) = (img.width(), img.height());
        let inv_h2 = (1.0 / (self.h_parameter * self.h_parameter)) as f32;
        let mut out = Image::filled(w, h, 0.0_f32);
        let backend = Backend::best();
        // Bands of rows in parallel; per band and search offset, the squared differences of
        // the band's rows (plus the patch margin) are box-summed (horizontally by shifted adds,
        // vertically by running sums), so a patch distance costs a few vector operations. Pixels whose partner or patch
        // partner falls outside the image are left out; the count of valid patch pixels is the
        // product of the valid rows and columns.
        let band = 16usize;
        out.as_mut_slice()
            .par_chunks_mut(band * w)
            .enumerate()
            .for_each(|(b, out_rows)| {
                self.band(img, b * band, band, out_rows, inv_h2, backend);
            });
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn step(w: usize, h: usize, lo: f32, hi: f32) -> Image<f32> {
        let mut img = Image::filled(w, h, lo);
        for u in 0..h {
            for v in w / 2..w {
                img.set(u, v, hi);
            }
        }
        img
    }

    /// Property: anisotropic diffusion keeps a step much larger than K (the exponential
    /// conduction vanishes) while diffusing a step smaller than K.
    #[test]
    fn anisotropic_diffusion_keeps_steps_larger_than_k() {
        let f = AnisotropicDiffusion {
            function: Diffusion::Exponential,
            iterations: 50,
            gamma: 0.2,
            k: 5.0,
        };
        let big = f.apply(&[&step(16, 6, 0.0, 100.0)]).unwrap();
        assert!((big.get(3, 7) - 0.0).abs() < 1e-3 && (big.get(3, 8) - 100.0).abs() < 1e-3);
        let small = f.apply(&[&step(16, 6, 0.0, 1.0)]).unwrap();
        assert!(
            small.get(3, 7) > 0.2 && small.get(3, 8) < 0.8,
            "{} {}",
            small.get(3, 7),
            small.get(3, 8)
        );
        let flat = Image::filled(9, 9, 3.0_f32);
        assert_eq!(f.apply(&[&flat]).unwrap(), flat);
    }

    /// Property: NL-means with a tiny h changes nothing (only a pixel's own patch matches);
    /// a constant image stays constant; noise is reduced with a large h.
    #[test]
    fn nl_means_tiny_h_is_identity() {
        let img = crate::test_input::image(&mut crate::test_input::Lcg::new(9), 12, 10, |_, state| {
            ((state >> 40) % 1000) as f32
        });
        let tiny = NlMeans {
            box_size: 3,
            search_area_box_size: 3,
            h_parameter: 1e-3,
        };
        let out = tiny.apply(&[&img]).unwrap();
        for (a, b) in out.as_slice().iter().zip(img.as_slice()) {
            assert!((a - b).abs() < 1e-3);
        }
        let flat = Image::filled(8, 8, 7.0_f32);
        let out = NlMeans {
            h_parameter: 5.0,
            ..tiny
        }
        .apply(&[&flat])
        .unwrap();
        assert!(out.as_slice().iter().all(|&x| (x - 7.0).abs() < 1e-5));
        let smooth = NlMeans {
            h_parameter: 1e4,
            ..tiny
        }
        .apply(&[&img])
        .unwrap();
        let var = |i: &Image<f32>| {
            let m = i.as_slice().iter().sum::<f32>() / 120.0;
            i.as_slice().iter().map(|x| (x - m).powi(2)).sum::<f32>()
        };
        assert!(var(&smooth) < 0.5 * var(&img));
    }

    /// StereoNLMeans evaluated literally, in f64: every search offset, every patch pixel.
    fn nl_means_brute(f: &NlMeans, img: &Image<f32>) -> Image<f32> {
        let (w, h) = (img.width() as isize, img.height() as isize);
        let (s, r) = (f.search_area_box_size as isize, (f.box_size / 2) as isize);
        let at = |u: isize, v: isize| f64::from(img.get(u as usize, v as usize));
        let inside = |u: isize, v: isize| u >= 0 && u < h && v >= 0 && v < w;
        let mut out = Image::filled(img.width(), img.height(), 0.0_f32);
        for u in 0..h {
            for v in 0..w {
                let (mut num, mut den) = (0.0, 0.0);
                for dy in -s..=s {
                    for dx in -s..=s {
                        if !inside(u + dy, v + dx) {
                            continue;
                        }
                        let (mut sum, mut n) = (0.0, 0.0);
                        for i in -r..=r {
                            for j in -r..=r {
                                if inside(u + i, v + j) && inside(u + dy + i, v + dx + j) {
                                    sum += (at(u + i, v + j) - at(u + dy + i, v + dx + j)).powi(2);
                                    n += 1.0;
                                }
                            }
                        }
                        let weight = (-(sum / n) / (f.h_parameter * f.h_parameter)).exp();
                        num += weight * at(u + dy, v + dx);
                        den += weight;
                    }
                }
                out.set(u as usize, v as usize, (num / den) as f32);
            }
        }
        out
    }

    /// Property: the running-sum NL-means equals the definition evaluated literally (patches
    /// and search windows clipped at the borders), for several patch and search sizes.
    #[test]
    fn nl_means_equals_definition() {
        let (w, h) = (23, 19);
        let img = crate::test_input::image(&mut crate::test_input::Lcg::new(21), w, h, |k, state| {
            (k % 7) as f32 * 3.0 + ((state >> 40) % 20) as f32
        });
        for (box_size, search_area_box_size, h_parameter) in
            [(3, 5, 11.0), (5, 3, 7.0), (1, 2, 5.0), (7, 4, 20.0)]
        {
            let f = NlMeans {
                box_size,
                search_area_box_size,
                h_parameter,
            };
            let fast = f.apply(&[&img]).unwrap();
            let slow = nl_means_brute(&f, &img);
            for (k, (a, b)) in fast.as_slice().iter().zip(slow.as_slice()).enumerate() {
                assert!(
                    (a - b).abs() < 2e-3 * b.abs().max(1.0),
                    "{f:?} pixel {k}: {a} vs {b}"
                );
            }
        }
    }

    /// Property: the polynomial exp is within 2e-6 of exp(-x) over the range the weights use,
    /// and exactly 0 far out.
    #[test]
    fn exp_neg_is_accurate() {
        for k in 0..200_000 {
            let x = k as f32 * 1e-3;
            let e = (-f64::from(x)).exp();
            assert!((f64::from(exp_neg(x)) - e).abs() < 2e-6, "x = {x}");
        }
        assert_eq!(exp_neg(1e6), 0.0);
        assert_eq!(exp_neg(0.0), 1.0);
    }

    /// Property: every backend this CPU has (the portable one always) gives the NL-means image
    /// of the literal definition, band by band, and all of them the same image bit for bit.
    #[test]
    fn nl_means_backends_agree() {
        let img = Image::from_vec(40, 33, (0..40 * 33).map(|k| ((k * 7919) % 251) as f32).collect()).unwrap();
        let f = NlMeans {
            box_size: 3,
            search_area_box_size: 4,
            h_parameter: 30.0,
        };
        let reference = nl_means_brute(&f, &img);
        let backends = Backend::available();
        assert!(backends.contains(&Backend::Portable));
        let mut outs = Vec::new();
        for backend in backends {
            let mut out = Image::filled(40, 33, 0.0_f32);
            let inv_h2 = (1.0 / (f.h_parameter * f.h_parameter)) as f32;
            for (b, rows) in out.as_mut_slice().chunks_mut(16 * 40).enumerate() {
                f.band(&img, b * 16, 16, rows, inv_h2, backend);
            }
            for (k, (a, r)) in out.as_slice().iter().zip(reference.as_slice()).enumerate() {
                assert!(
                    (a - r).abs() < 2e-3 * r.abs().max(1.0),
                    "{} pixel {k}: {a} vs the definition's {r}",
                    backend.name()
                );
            }
            outs.push(out);
        }
        assert!(outs.windows(2).all(|p| p[0] == p[1]));
    }
}
