//! Bi-directional SAD correspondence matching (seed appendix B).

use crate::{Image, PipelineError};
use rayon::prelude::*;

/// A disparity map with its matching costs.
#[derive(Clone, Debug, PartialEq)]
pub struct Disparity {
    /// Whole-number disparity of every left pixel, px; infinity where no valid match.
    pub disparity: Image<f32>,
    /// How far the best match stands out: the second-best SAD cost minus the best, for every
    /// valid pixel; infinity elsewhere.
    pub cost: Image<f32>,
}

impl Disparity {
    /// Number of valid pixels.
    pub fn valid_count(&self) -> usize {
        self.disparity.as_slice().iter().filter(|d| d.is_finite()).count()
    }
}

/// Bi-directional SAD (appendix B): for every left pixel the SAD cost
/// `C_L(u, v, d) = sum_W |L(u2, v2) - R(u2, v2 - d)|` over a `box_size` window for
/// `d_min <= d <= d_max`, winner-take-all; the same from the right image,
/// `C_R(u, v, d) = sum_W |L(u2, v2 + d) - R(u2, v2)|`, translated to the left frame (keeping the
/// largest disparity landing on each left pixel); a match is kept when the two agree within
/// `lr_tolerance` and its best cost stands out from the second best by at least
/// `match_quality_cutoff` (table 8: `((box - 1) / 2) x [10, 30, 50, 70, 90]`). The second best is
/// taken over disparities more than one away from the best (the immediate neighbours of a
/// whole-number minimum are not competing matches). Window sums are running sums: the cost
/// does not grow with the box size.
///
/// ```
/// use pipeline::{Image, stereo::BiSad};
/// let w = 64;
/// let left = Image::from_vec(w, 16, (0..w * 16).map(|k| ((k * 7919) % 97) as f32).collect()).unwrap();
/// let mut right = Image::filled(w, 16, 0.0_f32);
/// for u in 0..16 { for v in 0..w - 5 { right.set(u, v, left.get(u, v + 5)); } }
/// let d = BiSad { box_size: 5, min_disparity: 0, max_disparity: 16, match_quality_cutoff: 0.0, lr_tolerance: 0 }
///     .compute(&left, &right).unwrap();
/// assert_eq!(d.disparity.get(8, 40), 5.0);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BiSad {
    /// Matching window size (odd).
    pub box_size: usize,
    /// Smallest disparity searched, px.
    pub min_disparity: usize,
    /// Largest disparity searched, px.
    pub max_disparity: usize,
    /// Required margin of the second-best cost over the best.
    pub match_quality_cutoff: f32,
    /// Largest left-right disagreement kept, px.
    pub lr_tolerance: u32,
}

impl BiSad {
    /// Checks the parameters against the images.
    pub fn validate(&self, left: &Image<f32>, right: &Image<f32>) -> Result<(), PipelineError> {
        if left.width() != right.width() || left.height() != right.height() {
            return Err(PipelineError::SizeMismatch(format!(
                "left {}x{} and right {}x{} images",
                left.width(),
                left.height(),
                right.width(),
                right.height()
            )));
        }
        if self.box_size == 0 || self.box_size % 2 == 0 {
            return Err(PipelineError::invalid("box_size", self.box_size, "must be odd"));
        }
        if self.box_size > left.width() || self.box_size > left.height() {
            return Err(PipelineError::invalid(
                "box_size",
                self.box_size,
                &format!("is larger than the {}x{} images", left.width(), left.height()),
            ));
        }
        if self.max_disparity >= left.width() {
            return Err(PipelineError::invalid(
                "max_disparity",
                self.max_disparity,
                &format!("must be smaller than the image width {}", left.width()),
            ));
        }
        if self.min_disparity > self.max_disparity {
            return Err(PipelineError::invalid(
                "min_disparity",
                self.min_disparity,
                "must not exceed max_disparity",
            ));
        }
        if !(self.match_quality_cutoff.is_finite() && self.match_quality_cutoff >= 0.0) {
            return Err(PipelineError::invalid(
                "match_quality_cutoff",
                self.match_quality_cutoff,
                "must be >= 0",
            ));
        }
        Ok(())
    }

    /// The disparity map of `left` against `right` (rectified, same size).
    pub fn compute(&self, left: &Image<f32>, right: &Image<f32>) -> Result<Disparity, PipelineError> {
        self.validate(left, right)?;
        let (w, h) = (left.width(), left.height());
        let mut disparity = Image::filled(w, h, f32::INFINITY);
        let mut cost = Image::filled(w, h, f32::INFINITY);
        // Rows in bands, each band keeping running column sums of |L - R(shifted)| per
        // disparity; per row, the costs of every (d, v) are formed by a horizontal running sum.
        let threads = rayon::current_num_threads().max(1);
        let band = h.div_ceil(threads * 2).max(1);
        let rows: Vec<(usize, Vec<f32>, Vec<f32>)> = (0..h)
            .step_by(band)
            .collect::<Vec<_>>()
            .into_par_iter()
            .flat_map_iter(|u0| self.band(left, right, u0, band))
            .collect();
        for (u, drow, crow) in rows {
            disparity.row_mut(u).copy_from_slice(&drow);
            cost.row_mut(u).copy_from_slice(&crow);
        }
        Ok(Disparity { disparity, cost })
    }

    /// The rows `u0..u1` of the disparity map: (row, disparities, costs).
    #[inline(always)]
    fn band_generic(
        &self,
        left: &Image<f32>,
        right: &Image<f32>,
        u0: usize,
        band: usize,
    ) -> Vec<(usize, Vec<f32>, Vec<f32>)> {
        let (w, h) = (left.width(), left.height());
        let a = self.box_size / 2;
        let nd = self.max_disparity - self.min_disparity + 1;

        let u1 = (u0 + band).min(h);
        let mut colsum = vec![0.0_f32; nd * w];
        let mut costs = vec![f32::INFINITY; nd * w];
        let mut scratch = RowScratch::new(w);
        let mut out = Vec::with_capacity(u1 - u0);
        // Initialise the column sums for row u0: rows u0 - a ..= u0 + a (clipped rows
        // are outside the valid region anyway and are left out).
        let add_row = |colsum: &mut [f32], r: usize, sign: f32| {
            let lr = left.row(r);
            let rr = right.row(r);
            for k in 0..nd {
                let d = self.min_disparity + k;
                let cs = &mut colsum[k * w + d..(k + 1) * w];
                for ((c, &l), &x) in cs.iter_mut().zip(&lr[d..]).zip(&rr[..w - d]) {
                    *c += sign * (l - x).abs();
                }
            }
        };
        for r in u0.saturating_sub(a)..(u0 + a + 1).min(h) {
            add_row(&mut colsum, r, 1.0);
        }
        for u in u0..u1 {
            if u > u0 {
                if u + a < h {
                    add_row(&mut colsum, u + a, 1.0);
                }
                if u > a {
                    add_row(&mut colsum, u - a - 1, -1.0);
                }
            }
            let mut drow = vec![f32::INFINITY; w];
            let mut crow = vec![f32::INFINITY; w];
            if u >= a && u + a < h {
                self.match_row(&colsum, &mut costs, w, nd, &mut drow, &mut crow, &mut scratch);
            }
            out.push((u, drow, crow));
        }
        out
    }

    /// [`BiSad::band_generic`] compiled for AVX2 and FMA (the same arithmetic, wider vectors).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn band_avx2(
        &self,
        left: &Image<f32>,
        right: &Image<f32>,
        u0: usize,
        band: usize,
    ) -> Vec<(usize, Vec<f32>, Vec<f32>)> {
        self.band_generic(left, right, u0, band)
    }

    fn band(
        &self,
        left: &Image<f32>,
        right: &Image<f32>,
        u0: usize,
        band: usize,
    ) -> Vec<(usize, Vec<f32>, Vec<f32>)> {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") {
            // SAFETY: the CPU supports the features `band_avx2` is compiled for.
            return unsafe { self.band_avx2(left, right, u0, band) };
        }
        self.band_generic(left, right, u0, band)
    }

    /// Winner-take-all both ways for one row, from its column sums. Every loop runs along the
    /// row for one disparity at a time (contiguous, vectorisable).
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn match_row(
        &self,
        colsum: &[f32],
        costs: &mut [f32],
        w: usize,
        nd: usize,
        drow: &mut [f32],
        crow: &mut [f32],
        scratch: &mut RowScratch,
    ) {
        let a = self.box_size / 2;
        // C(d, v) for the left pixel v: window columns v - a ..= v + a, all >= d; a prefix sum
        // of the column sums, then differences (vectorisable).
        let RowScratch {
            best,
            best_k,
            second,
            right_best,
            right_k,
            right_in_left,
            prefix,
        } = scratch;
        best.fill(f32::INFINITY);
        best_k.fill(u32::MAX);
        right_best.fill(f32::INFINITY);
        right_k.fill(u32::MAX);
        for k in 0..nd {
            let d = self.min_disparity + k;
            let cs = &colsum[k * w..(k + 1) * w];
            let out = &mut costs[k * w..(k + 1) * w];
            let first = d + a;
            if first + a >= w {
                out.fill(f32::INFINITY);
                continue;
            }
            out[..first].fill(f32::INFINITY);
            out[w - a..].fill(f32::INFINITY);
            // prefix[j] = sum of cs[d .. d + j), in four interleaved chains (a single running
            // sum is a serial dependency), then each chain's offset added.
            prefix[0] = 0.0;
            let src = &cs[d..];
            let m = src.len();
            let chunk = m / 4;
            {
                let (p0, rest) = prefix[1..=m].split_at_mut(chunk);
                let (p1, rest) = rest.split_at_mut(chunk);
                let (p2, p3) = rest.split_at_mut(chunk);
                let (s0, srest) = src.split_at(chunk);
                let (s1, srest) = srest.split_at(chunk);
                let (s2, s3) = srest.split_at(chunk);
                let mut acc = [0.0_f32; 4];
                for i in 0..chunk {
                    acc[0] += s0[i];
                    acc[1] += s1[i];
                    acc[2] += s2[i];
                    acc[3] += s3[i];
                    p0[i] = acc[0];
                    p1[i] = acc[1];
                    p2[i] = acc[2];
                    p3[i] = acc[3];
                }
                for i in chunk..s3.len() {
                    acc[3] += s3[i];
                    p3[i] = acc[3];
                }
            }
            for c in 1..4 {
                let (start, end) = (c * chunk, if c == 3 { m } else { (c + 1) * chunk });
                // prefix[start] is already global (the previous chunk is fixed).
                let base = prefix[start];
                for p in &mut prefix[start + 1..=end] {
                    *p += base;
                }
            }
            // out[v] = sum cs[v - a ..= v + a] = prefix[v + a + 1 - d] - prefix[v - a - d],
            // and the winners of both directions updated in the same pass: left pixel v, and
            // the right pixel v - d it pairs with.
            let n = w - a - first;
            let hi = &prefix[first + a + 1 - d..first + a + 1 - d + n];
            let lo = &prefix[first - a - d..first - a - d + n];
            let kk = k as u32;
            let left = best[first..first + n]
                .iter_mut()
                .zip(best_k[first..first + n].iter_mut());
            let right = right_best[first - d..first - d + n]
                .iter_mut()
                .zip(right_k[first - d..first - d + n].iter_mut());
            for ((((o, &x), &y), (b, bk)), (rb, rk)) in out[first..first + n]
                .iter_mut()
                .zip(hi)
                .zip(lo)
                .zip(left)
                .zip(right)
            {
                let c = x - y;
                *o = c;
                let better = c < *b;
                *b = if better { c } else { *b };
                *bk = if better { kk } else { *bk };
                let better = c < *rb;
                *rb = if better { c } else { *rb };
                *rk = if better { kk } else { *rk };
            }
        }
        // Second best of the left match, more than one disparity away from the best.
        second.fill(f32::INFINITY);
        for k in 0..nd {
            let c = &costs[k * w..(k + 1) * w];
            let kk = k as u32;
            for ((s2, &bk), &x) in second.iter_mut().zip(best_k.iter()).zip(c) {
                // k within one of the best: k - bk + 1 in {0, 1, 2} (wrapping).
                let near = kk.wrapping_sub(bk).wrapping_add(1) <= 2;
                *s2 = if near { *s2 } else { s2.min(x) };
            }
        }
        right_in_left.fill(u32::MAX);
        for vr in 0..w {
            if right_k[vr] == u32::MAX {
                continue;
            }
            let d = self.min_disparity as u32 + right_k[vr];
            let vl = vr + d as usize;
            // Keep the largest disparity landing on a left pixel (appendix B).
            if vl < w && (right_in_left[vl] == u32::MAX || d > right_in_left[vl]) {
                right_in_left[vl] = d;
            }
        }
        for v in a..w - a {
            if best_k[v] == u32::MAX || right_in_left[v] == u32::MAX {
                continue;
            }
            let dl = self.min_disparity as u32 + best_k[v];
            let margin = second[v] - best[v];
            if dl.abs_diff(right_in_left[v]) > self.lr_tolerance || margin < self.match_quality_cutoff {
                continue;
            }
            drow[v] = dl as f32;
            crow[v] = margin;
        }
    }
}

/// Per-row buffers of [`BiSad::match_row`], allocated once per band of rows.
struct RowScratch {
    best: Vec<f32>,
    best_k: Vec<u32>,
    second: Vec<f32>,
    right_best: Vec<f32>,
    right_k: Vec<u32>,
    right_in_left: Vec<u32>,
    prefix: Vec<f32>,
}

impl RowScratch {
    fn new(w: usize) -> Self {
        Self {
            best: vec![0.0; w],
            best_k: vec![0; w],
            second: vec![0.0; w],
            right_best: vec![0.0; w],
            right_k: vec![0; w],
            right_in_left: vec![0; w],
            prefix: vec![0.0; w + 1],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn texture(w: usize, h: usize, seed: u64) -> Image<f32> {
        let mut s = seed;
        Image::from_vec(
            w,
            h,
            (0..w * h)
                .map(|_| {
                    s = s
                        .wrapping_mul(6364136223846793005)
                        .wrapping_add(1442695040888963407);
                    ((s >> 33) % 256) as f32
                })
                .collect(),
        )
        .unwrap()
    }

    /// Property: a known integer shift of a random texture is recovered exactly in the valid
    /// region; pixels whose match left the right image (occluded) are invalid.
    #[test]
    fn recovers_known_shift_and_marks_occlusions() {
        let (w, h, shift) = (80, 40, 7);
        let left = texture(w, h, 3);
        let mut right = texture(w, h, 99);
        for u in 0..h {
            for v in 0..w - shift {
                right.set(u, v, left.get(u, v + shift));
            }
        }
        let sad = BiSad {
            box_size: 5,
            min_disparity: 0,
            max_disparity: 20,
            match_quality_cutoff: 20.0,
            lr_tolerance: 0,
        };
        let d = sad.compute(&left, &right).unwrap();
        for u in 2..h - 2 {
            for v in 2 + shift + 2..w - 2 - 2 {
                assert_eq!(d.disparity.get(u, v), shift as f32, "at ({u}, {v})");
                assert!(d.cost.get(u, v) >= 20.0);
            }
            // Left columns below the shift have no partner in the right image.
            for v in 0..shift {
                assert!(
                    d.disparity.get(u, v).is_infinite(),
                    "({u}, {v}) should be invalid"
                );
            }
        }
        // Borders of the window are invalid.
        assert!(d.disparity.get(0, 40).is_infinite());
    }

    /// Property: on a periodic texture the best and second-best costs tie, so the cutoff
    /// removes the ambiguous matches that a zero cutoff keeps.
    #[test]
    fn cutoff_removes_ambiguous_matches() {
        let (w, h) = (80, 20);
        let mut left = Image::filled(w, h, 0.0_f32);
        for u in 0..h {
            for v in 0..w {
                left.set(u, v, if (v / 2) % 4 == 0 { 100.0 } else { 0.0 });
            }
        }
        let mut right = Image::filled(w, h, 0.0_f32);
        for u in 0..h {
            for v in 0..w - 3 {
                right.set(u, v, left.get(u, v + 3));
            }
        }
        let loose = BiSad {
            box_size: 5,
            min_disparity: 0,
            max_disparity: 20,
            match_quality_cutoff: 0.0,
            lr_tolerance: 1,
        };
        let strict = BiSad {
            match_quality_cutoff: 20.0,
            ..loose
        };
        let (a, b) = (
            loose.compute(&left, &right).unwrap(),
            strict.compute(&left, &right).unwrap(),
        );
        // Count where every period of the texture lies within the search range (v >= 24).
        let count = |d: &Disparity| {
            (0..h)
                .flat_map(|u| (24..w).map(move |v| (u, v)))
                .filter(|&(u, v)| d.disparity.get(u, v).is_finite())
                .count()
        };
        assert!(count(&a) > 100, "{}", count(&a));
        assert_eq!(count(&b), 0, "ambiguous matches kept");
    }

    /// Property: bad parameters are refused with a clear message.
    #[test]
    fn bad_parameters() {
        let img = texture(32, 16, 1);
        let ok = BiSad {
            box_size: 5,
            min_disparity: 0,
            max_disparity: 8,
            match_quality_cutoff: 0.0,
            lr_tolerance: 0,
        };
        assert!(
            BiSad { box_size: 4, ..ok }
                .compute(&img, &img)
                .unwrap_err()
                .to_string()
                .contains("odd")
        );
        assert!(
            BiSad { box_size: 33, ..ok }
                .compute(&img, &img)
                .unwrap_err()
                .to_string()
                .contains("larger")
        );
        assert!(
            BiSad {
                max_disparity: 32,
                ..ok
            }
            .compute(&img, &img)
            .unwrap_err()
            .to_string()
            .contains("width")
        );
        let other = texture(30, 16, 2);
        assert!(matches!(
            ok.compute(&img, &other),
            Err(PipelineError::SizeMismatch(_))
        ));
    }
}
