//! Statistics over spatio-temporal blocks clipped at the image border: the shared core of
//! StereoAvgS (one frame), StereoAvgT (a 1x1 box) and StereoAvgST.

use super::super::Method;
use super::super::box_stats::SummedArea;
use crate::Image;
use rayon::prelude::*;

/// The mean of every `box_size` x `box_size` x `frames.len()` block (appendix C, StereoAvgST
/// with Method = mean), the window clipped at the image border (a border block averages only
/// the pixels inside), by running sums: one summed-area table per frame, so the cost does not
/// depend on the box size.
///
/// `frames` must be non-empty and of equal sizes (callers check with
/// [`super::super::current`]).
pub(super) fn block_mean(frames: &[&Image<f32>], box_size: usize) -> Image<f32> {
    let last = frames[frames.len() - 1];
    let (w, h) = (last.width(), last.height());
    let tables: Vec<SummedArea> = frames.par_iter().map(|f| SummedArea::new(f)).collect();
    let a = (box_size / 2) as isize;
    let mut out = Image::filled(w, h, 0.0_f32);
    out.as_mut_slice()
        .par_chunks_mut(w)
        .enumerate()
        .for_each(|(u, row)| {
            let u = u as isize;
            for (v, o) in row.iter_mut().enumerate() {
                let v = v as isize;
                let (mut sum, mut count) = (0.0_f64, 0usize);
                for t in &tables {
                    let (s, _, n) = t.rect(u - a, u + a + 1, v - a, v + a + 1);
                    sum += s;
                    count += n;
                }
                *o = (sum / count.max(1) as f64) as f32;
            }
        });
    out
}

/// `method` (mean, median or mode) of every `box_size` x `box_size` x `frames.len()` block,
/// clipped at the image border, by gathering the block's values into a scratch buffer
/// allocated once per row.
///
/// `frames` must be non-empty and of equal sizes.
pub(super) fn block_statistic(frames: &[&Image<f32>], box_size: usize, method: Method) -> Image<f32> {
    let last = frames[frames.len() - 1];
    let (w, h) = (last.width(), last.height());
    let a = box_size / 2;
    let mut out = Image::filled(w, h, 0.0_f32);
    out.as_mut_slice()
        .par_chunks_mut(w)
        .enumerate()
        .for_each(|(u, row)| {
            let (u0, u1) = (u.saturating_sub(a), (u + a + 1).min(h));
            let mut scratch = Vec::with_capacity(box_size * box_size * frames.len());
            for (v, o) in row.iter_mut().enumerate() {
                let (v0, v1) = (v.saturating_sub(a), (v + a + 1).min(w));
                scratch.clear();
                for f in frames {
                    for uu in u0..u1 {
                        scratch.extend_from_slice(&f.row(uu)[v0..v1]);
                    }
                }
                *o = method.of(&mut scratch);
            }
        });
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn noise(w: usize, h: usize, seed: u64) -> Image<f32> {
        crate::test_input::image(&mut crate::test_input::Lcg::new(seed), w, h, |_, state| {
            ((state >> 40) % 50) as f32
        })
    }

    /// Property: the running-sum block mean equals the gathered mean (a brute-force sum over
    /// the clipped block) at every pixel, borders included, for several box sizes.
    #[test]
    fn running_sum_mean_equals_gathered_mean() {
        let (a, b, c) = (noise(9, 7, 1), noise(9, 7, 2), noise(9, 7, 3));
        let frames = [&a, &b, &c];
        for box_size in [1, 3, 5, 7] {
            let fast = block_mean(&frames, box_size);
            let slow = block_statistic(&frames, box_size, Method::Mean);
            for (x, y) in fast.as_slice().iter().zip(slow.as_slice()) {
                assert!((x - y).abs() < 1e-4, "box {box_size}: {x} vs {y}");
            }
        }
    }

    /// Property: the scratch buffer is refilled per pixel: a median computed along a row
    /// does not see the previous pixel's values (checked against a per-pixel fresh vector).
    #[test]
    fn median_uses_only_its_block() {
        let (a, b) = (noise(8, 6, 4), noise(8, 6, 5));
        let out = block_statistic(&[&a, &b], 3, Method::Median);
        for u in 0..6usize {
            for v in 0..8usize {
                let mut vals = Vec::new();
                for f in [&a, &b] {
                    for uu in u.saturating_sub(1)..(u + 2).min(6) {
                        for vv in v.saturating_sub(1)..(v + 2).min(8) {
                            vals.push(f.get(uu, vv));
                        }
                    }
                }
                assert_eq!(out.get(u, v), Method::Median.of(&mut vals), "({u}, {v})");
            }
        }
    }
}
