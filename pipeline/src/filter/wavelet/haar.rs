//! The per-pixel 2-D Haar transform shared by the wavelet filters (seed appendix C,
//! StereoWienFWv, StereoAvgWv, StereoWMeanWv; Haar wavelet: seed reference 31).

use crate::{Image, PipelineError};
use rayon::prelude::*;

/// The orthonormal Haar decomposition matrix `H` of size `N` (a power of two) and the
/// per-pixel block transform built on it.
///
/// Row 0 of `H` is the average `1 / sqrt(N)`; the next rows are the differences of ever finer
/// scales (`H_2N = [H_N (x) [1 1]; I_N (x) [1 -1]] / sqrt(2)`), so lower frequencies come
/// first, as appendix C orders the "levels". `H H^T = I`: `H^T` is the reconstruction matrix.
///
/// At pixel `(u, v)` the block `B(u, v)[a][b] = L(u + a, v + b)` (`a, b < N`: the block whose
/// top-left corner is the pixel; past the border the nearest border pixel is repeated) is
/// transformed to `C(u, v) = H B H^T`. Coefficient `(i, j)` of all pixels is one image (a
/// "level"). After filtering the levels, each pixel's block is reconstructed, `H^T C H`, and
/// its output is the reconstructed value at its own position, the block's top-left element:
/// `sum_ij H[i][0] H[j][0] C_ij(u, v)`.
#[derive(Clone, Debug, PartialEq)]
pub struct Haar {
    size: usize,
    matrix: Vec<f64>,
}

impl Haar {
    /// The Haar transform of size `size` (a power of two, at least 2).
    pub fn new(size: usize) -> Result<Self, PipelineError> {
        if size < 2 || !size.is_power_of_two() {
            return Err(PipelineError::invalid(
                "haar size",
                size,
                "must be a power of two, at least 2",
            ));
        }
        let mut h = vec![1.0_f64];
        let mut n = 1;
        while n < size {
            // H_2n from H_n: averages of the coarser rows, then differences of neighbours.
            let mut next = vec![0.0_f64; 4 * n * n];
            let s = std::f64::consts::FRAC_1_SQRT_2;
            for i in 0..n {
                for j in 0..n {
                    next[i * 2 * n + 2 * j] = h[i * n + j] * s;
                    next[i * 2 * n + 2 * j + 1] = h[i * n + j] * s;
                }
                next[(n + i) * 2 * n + 2 * i] = s;
                next[(n + i) * 2 * n + 2 * i + 1] = -s;
            }
            h = next;
            n *= 2;
        }
        Ok(Self { size, matrix: h })
    }

    /// `N`.
    pub fn size(&self) -> usize {
        self.size
    }

    /// `H[i][j]`.
    #[inline]
    pub fn h(&self, i: usize, j: usize) -> f64 {
        self.matrix[i * self.size + j]
    }

    /// `H B H^T` of an `N` x `N` block (row-major).
    pub fn forward_block(&self, block: &[f64]) -> Vec<f64> {
        let n = self.size;
        let mut c = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                c[i * n + j] = (0..n)
                    .flat_map(|a| (0..n).map(move |b| (a, b)))
                    .map(|(a, b)| self.h(i, a) * block[a * n + b] * self.h(j, b))
                    .sum();
            }
        }
        c
    }

    /// `H^T C H` of an `N` x `N` coefficient block (row-major): the inverse of
    /// [`Haar::forward_block`].
    pub fn inverse_block(&self, coeffs: &[f64]) -> Vec<f64> {
        let n = self.size;
        let mut b = vec![0.0; n * n];
        for a in 0..n {
            for c in 0..n {
                b[a * n + c] = (0..n)
                    .flat_map(|i| (0..n).map(move |j| (i, j)))
                    .map(|(i, j)| self.h(i, a) * coeffs[i * n + j] * self.h(j, c))
                    .sum();
            }
        }
        b
    }

    /// The weight of level `(i, j)` in a pixel's output, `H[i][0] H[j][0]`. It is zero for the
    /// difference rows whose support excludes the block's first element, so only
    /// `(log2 N + 1)^2` levels reach the output.
    pub fn reconstruction_weight(&self, i: usize, j: usize) -> f64 {
        self.h(i, 0) * self.h(j, 0)
    }

    /// The levels with a non-zero [`Haar::reconstruction_weight`].
    pub fn contributing_levels(&self) -> Vec<(usize, usize)> {
        let rows: Vec<usize> = (0..self.size).filter(|&i| self.h(i, 0) != 0.0).collect();
        rows.iter()
            .flat_map(|&i| rows.iter().map(move |&j| (i, j)))
            .collect()
    }

    /// Level `(i, j)` of every pixel: `C_ij(u, v) = sum_ab H[i][a] H[j][b] L(u + a, v + b)`,
    /// edge-replicated, computed separably (rows with `H[j]`, then columns with `H[i]`).
    pub fn coefficient_image(&self, image: &Image<f32>, i: usize, j: usize) -> Image<f32> {
        let (w, h) = (image.width(), image.height());
        let taps = |r: usize| -> Vec<(usize, f64)> {
            (0..self.size)
                .map(|a| (a, self.h(r, a)))
                .filter(|t| t.1 != 0.0)
                .collect()
        };
        let (row_taps, col_taps) = (taps(j), taps(i));
        let mut horizontal = vec![0.0_f64; w * h];
        horizontal.par_chunks_mut(w).enumerate().for_each(|(u, out)| {
            let src = image.row(u);
            for (v, o) in out.iter_mut().enumerate() {
                *o = row_taps
                    .iter()
                    .map(|&(b, c)| c * f64::from(src[(v + b).min(w - 1)]))
                    .sum();
            }
        });
        let mut out = Image::filled(w, h, 0.0_f32);
        out.as_mut_slice()
            .par_chunks_mut(w)
            .enumerate()
            .for_each(|(u, row)| {
                for &(a, c) in &col_taps {
                    let src = &horizontal[(u + a).min(h - 1) * w..][..w];
                    for (o, x) in row.iter_mut().zip(src) {
                        *o += (c * x) as f32;
                    }
                }
            });
        out
    }

    /// All `N^2` levels, level `(i, j)` at index `i N + j`.
    pub fn forward(&self, image: &Image<f32>) -> Vec<Image<f32>> {
        let n = self.size;
        (0..n * n)
            .map(|k| self.coefficient_image(image, k / n, k % n))
            .collect()
    }

    /// Each pixel's reconstructed top-left block element from all `N^2` levels (as
    /// [`Haar::forward`] orders them): `sum_ij H[i][0] H[j][0] C_ij(u, v)`.
    pub fn inverse(&self, levels: &[Image<f32>]) -> Result<Image<f32>, PipelineError> {
        let n = self.size;
        if levels.len() != n * n {
            return Err(PipelineError::SizeMismatch(format!(
                "{} levels for a {n}x{n} Haar transform",
                levels.len()
            )));
        }
        let first = &levels[0];
        if levels
            .iter()
            .any(|l| l.width() != first.width() || l.height() != first.height())
        {
            return Err(PipelineError::SizeMismatch("Haar levels differ in size".into()));
        }
        let mut out = Image::filled(first.width(), first.height(), 0.0_f32);
        for (k, level) in levels.iter().enumerate() {
            accumulate(&mut out, level, self.reconstruction_weight(k / n, k % n));
        }
        Ok(out)
    }

    /// The whole wavelet filter: every level that reaches the output is computed, passed
    /// through `filter(i, j, level)` and added to the reconstruction with its weight. Levels
    /// of weight zero are skipped: filtered or not, they do not change the output, so this
    /// equals filtering all `N^2` levels and reconstructing. Levels are filtered in parallel
    /// and added in level order, so the sum (and the output) is the same for any thread count.
    pub fn filter_levels<F>(&self, image: &Image<f32>, filter: F) -> Image<f32>
    where
        F: Fn(usize, usize, &Image<f32>) -> Image<f32> + Sync,
    {
        let (w, h) = (image.width(), image.height());
        let parts: Vec<Image<f32>> = self
            .contributing_levels()
            .into_par_iter()
            .map(|(i, j)| {
                let mut part = filter(i, j, &self.coefficient_image(image, i, j));
                let weight = self.reconstruction_weight(i, j) as f32;
                part.as_mut_slice().iter_mut().for_each(|x| *x *= weight);
                part
            })
            .collect();
        let mut out = Image::filled(w, h, 0.0_f32);
        for part in &parts {
            accumulate(&mut out, part, 1.0);
        }
        out
    }
}

/// `out += weight * x`.
fn accumulate(out: &mut Image<f32>, x: &Image<f32>, weight: f64) {
    let weight = weight as f32;
    for (o, &x) in out.as_mut_slice().iter_mut().zip(x.as_slice()) {
        *o += weight * x;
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

    /// Property: the wavelet filter's output is bit-identical for 1, 2 and 3 threads (its
    /// levels are summed in one order whatever the thread count; a parallel reduce would sum
    /// them in an order that depends on the thread count).
    #[test]
    fn same_result_for_any_thread_count() {
        let img = random(61, 47, 5);
        for size in [4, 8] {
            let haar = Haar::new(size).unwrap();
            let run = |threads: usize| {
                rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .unwrap()
                    .install(|| {
                        haar.filter_levels(&img, |i, j, level| {
                            let mut l = level.clone();
                            let g = 1.0 + 0.37 * (i * size + j) as f32;
                            l.as_mut_slice()
                                .iter_mut()
                                .for_each(|x| *x = *x * g + x.abs().sqrt() * 1.7);
                            l
                        })
                    })
            };
            let one = run(1);
            for threads in [2, 3] {
                let other = run(threads);
                assert!(
                    one.as_slice()
                        .iter()
                        .zip(other.as_slice())
                        .all(|(a, b)| a.to_bits() == b.to_bits()),
                    "size {size}, {threads} threads"
                );
            }
        }
    }

    /// Property: H is orthonormal (H H^T = I), its first row the average, and sizes that are
    /// not powers of two are refused.
    #[test]
    fn haar_matrix_is_orthonormal() {
        for n in [2, 4, 8] {
            let haar = Haar::new(n).unwrap();
            for i in 0..n {
                assert!((haar.h(0, i) - 1.0 / (n as f64).sqrt()).abs() < 1e-12);
                for k in 0..n {
                    let dot: f64 = (0..n).map(|j| haar.h(i, j) * haar.h(k, j)).sum();
                    assert!(
                        (dot - if i == k { 1.0 } else { 0.0 }).abs() < 1e-12,
                        "{n}: {i} {k}"
                    );
                }
            }
        }
        assert_eq!(Haar::new(4).unwrap().contributing_levels().len(), 9);
        assert_eq!(Haar::new(8).unwrap().contributing_levels().len(), 16);
        assert!(Haar::new(5).is_err() && Haar::new(1).is_err());
    }

    /// Property: the coefficient images are H B H^T of each pixel's edge-replicated block
    /// (checked at an interior and a bottom-right border pixel), and H^T C H gives the block
    /// back.
    #[test]
    fn levels_are_the_block_transform() {
        let img = random(9, 7, 4);
        let haar = Haar::new(4).unwrap();
        let levels = haar.forward(&img);
        for (u, v) in [(2, 3), (5, 8)] {
            let block: Vec<f64> = (0..16)
                .map(|k| f64::from(img.get((u + k / 4).min(6), (v + k % 4).min(8))))
                .collect();
            let c = haar.forward_block(&block);
            for k in 0..16 {
                assert!(
                    (f64::from(levels[k].get(u, v)) - c[k]).abs() < 1e-3,
                    "({u}, {v}) level {k}"
                );
            }
            let back = haar.inverse_block(&c);
            assert!(back.iter().zip(&block).all(|(a, b)| (a - b).abs() < 1e-9));
        }
    }

    /// Property: forward then inverse with no filtering reproduces the image (to 1e-3), for
    /// both wavelet sizes, and so does filter_levels with the identity filter.
    #[test]
    fn forward_inverse_is_identity() {
        let img = random(13, 10, 8);
        for n in [4, 8] {
            let haar = Haar::new(n).unwrap();
            let back = haar.inverse(&haar.forward(&img)).unwrap();
            let same = haar.filter_levels(&img, |_, _, level| level.clone());
            for ((a, b), c) in back.as_slice().iter().zip(same.as_slice()).zip(img.as_slice()) {
                assert!(
                    (a - c).abs() < 1e-3 && (b - c).abs() < 1e-3,
                    "{n}: {a} {b} vs {c}"
                );
            }
        }
        assert!(Haar::new(4).unwrap().inverse(&[img]).is_err());
    }
}
