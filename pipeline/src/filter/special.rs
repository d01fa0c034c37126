//! Special filters: anisotropic diffusion (StereoAniDif) and non-local means
//! (StereoNLMeans), appendix C.

use super::params::{FilterInfo, ParamInfo, Params};
use super::{StereoFilter, check_window, current};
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
    let info = INFOS.iter().find(|i| i.name == name)?;
    let mut p = Params::new(info.name, pairs);
    let result = (|| -> Result<Box<dyn StereoFilter>, PipelineError> {
        Ok(if info.name == "StereoAniDif" {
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
                search_area_box_size: p.usize_min("search_area_box_size", 5, 1)?,
                h_parameter: p.f64_in("h_parameter", 11.0, f64::MIN_POSITIVE, f64::MAX)?,
            })
        })
    })();
    Some(result.and_then(|f| p.finish().map(|_| f)))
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
            b.as_mut_slice().par_chunks_mut(w).enumerate().for_each(|(u, row)| {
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

impl StereoFilter for NlMeans {
    fn name(&self) -> &'static str {
        "StereoNLMeans"
    }
    fn apply(&self, frames: &[&Image<f32>]) -> Result<Image<f32>, PipelineError> {
        let img = current(frames)?;
        check_window(self.name(), "box_size", self.box_size, img)?;
        let (w, h) = (img.width() as isize, img.height() as isize);
        let s = self.search_area_box_size as isize;
        let r = (self.box_size / 2) as isize;
        let inv_h2 = 1.0 / (self.h_parameter * self.h_parameter);
        // Per offset, the squared-difference image is box-summed with a summed-area table, so
        // every patch distance costs O(1).
        let n = (w * h) as usize;
        let mut num = vec![0.0_f64; n];
        let mut den = vec![0.0_f64; n];
        let mut diff = Image::filled(w as usize, h as usize, 0.0_f32);
        for dy in -s..=s {
            for dx in -s..=s {
                for u in 0..h {
                    for v in 0..w {
                        let (uu, vv) = (u + dy, v + dx);
                        let d = if uu >= 0 && uu < h && vv >= 0 && vv < w {
                            img.get(u as usize, v as usize) - img.get(uu as usize, vv as usize)
                        } else {
                            0.0
                        };
                        diff.set(u as usize, v as usize, d * d);
                    }
                }
                let table = super::box_stats::SummedArea::new(&diff);
                let num_rows = num.par_chunks_mut(w as usize);
                num_rows.zip(den.par_chunks_mut(w as usize)).enumerate().for_each(|(u, (nr, dr))| {
                    let u = u as isize;
                    let uu = u + dy;
                    if uu < 0 || uu >= h {
                        return;
                    }
                    for v in 0..w {
                        let vv = v + dx;
                        if vv < 0 || vv >= w {
                            continue;
                        }
                        // Patch pixels whose partner falls outside the image are not counted.
                        let (pu0, pu1) = ((u - r).max(0).max(-dy), (u + r + 1).min(h).min(h - dy));
                        let (pv0, pv1) = ((v - r).max(0).max(-dx), (v + r + 1).min(w).min(w - dx));
                        let (sum, _, count) = table.rect(pu0, pu1, pv0, pv1);
                        let d2 = sum / count.max(1) as f64;
                        let weight = (-d2 * inv_h2).exp();
                        nr[v as usize] += weight * f64::from(img.get(uu as usize, vv as usize));
                        dr[v as usize] += weight;
                    }
                });
            }
        }
        Image::from_vec(w as usize, h as usize, num.iter().zip(&den).map(|(a, b)| (a / b) as f32).collect())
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
        assert!(small.get(3, 7) > 0.2 && small.get(3, 8) < 0.8, "{} {}", small.get(3, 7), small.get(3, 8));
        let flat = Image::filled(9, 9, 3.0_f32);
        assert_eq!(f.apply(&[&flat]).unwrap(), flat);
    }

    /// Property: NL-means with a tiny h changes nothing (only a pixel's own patch matches);
    /// a constant image stays constant; noise is reduced with a large h.
    #[test]
    fn nl_means_tiny_h_is_identity() {
        let mut state = 9u64;
        let img = Image::from_vec(
            12,
            10,
            (0..120)
                .map(|_| {
                    state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                    ((state >> 40) % 1000) as f32
                })
                .collect(),
        )
        .unwrap();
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
        let out = NlMeans { h_parameter: 5.0, ..tiny }.apply(&[&flat]).unwrap();
        assert!(out.as_slice().iter().all(|&x| (x - 7.0).abs() < 1e-5));
        let smooth = NlMeans { h_parameter: 1e4, ..tiny }.apply(&[&img]).unwrap();
        let var = |i: &Image<f32>| {
            let m = i.as_slice().iter().sum::<f32>() / 120.0;
            i.as_slice().iter().map(|x| (x - m).powi(2)).sum::<f32>()
        };
        assert!(var(&smooth) < 0.5 * var(&img));
    }
}
