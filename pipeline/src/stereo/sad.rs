//! Bi-directional SAD correspondence matching (seed appendix B).

use super::sad_sweep::{RowWinners, Sweep};
use crate::simd::Backend;
use crate::{Image, PipelineError};
use rayon::prelude::*;

/// Rows per band of [`BiSad::compute`]: bands run in parallel, each sliding its window sums
/// down from its first row. Fixed, so results do not depend on the thread count.
const BAND: usize = 32;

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
    /// The disparity map the same matching would give with a higher `match_quality_cutoff`:
    /// the cutoff only drops matches whose margin (the cost map) is below it, so a sweep over
    /// cutoffs needs one [`BiSad::compute`] at the lowest.
    pub fn with_cutoff(&self, cutoff: f32) -> Image<f32> {
        let mut d = self.disparity.clone();
        for (x, &c) in d.as_mut_slice().iter_mut().zip(self.cost.as_slice()) {
            if c < cutoff {
                *x = f32::INFINITY;
            }
        }
        d
    }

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
        if self.box_size == 0 || self.box_size.is_multiple_of(2) {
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
        if self.min_disparity >= self.max_disparity {
            return Err(PipelineError::invalid(
                "max_disparity",
                self.max_disparity,
                &format!(
                    "must exceed min_disparity {} (the match quality compares the best disparity with the next)",
                    self.min_disparity
                ),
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
        self.compute_with(left, right, Backend::best())
    }

    /// [`BiSad::compute`] on a given backend (the results are identical on all of them).
    fn compute_with(
        &self,
        left: &Image<f32>,
        right: &Image<f32>,
        backend: Backend,
    ) -> Result<Disparity, PipelineError> {
        self.validate(left, right)?;
        let (w, h) = (left.width(), left.height());
        let mut disparity = Image::filled(w, h, f32::INFINITY);
        let mut cost = Image::filled(w, h, f32::INFINITY);
        disparity
            .as_mut_slice()
            .par_chunks_mut(BAND * w)
            .zip(cost.as_mut_slice().par_chunks_mut(BAND * w))
            .enumerate()
            .for_each(|(bi, (drows, crows))| self.band(left, right, bi * BAND, drows, crows, backend));
        Ok(Disparity { disparity, cost })
    }

    /// The rows `u0..u0 + BAND` of the disparity map into `drows` and `crows` (row-major,
    /// pre-filled with infinity). Only rows whose window fits, `a <= u < h - a`, are matched.
    fn band(
        &self,
        left: &Image<f32>,
        right: &Image<f32>,
        u0: usize,
        drows: &mut [f32],
        crows: &mut [f32],
        backend: Backend,
    ) {
        let (w, h) = (left.width(), left.height());
        let a = self.box_size / 2;
        let nd = self.max_disparity - self.min_disparity + 1;
        let first = u0.max(a);
        let last = (u0 + drows.len() / w).min(h - a);
        if first >= last {
            return;
        }
        let mut sweep = Sweep::new(w, self.box_size, self.min_disparity, nd);
        let mut winners = RowWinners::new(w);
        let mut right_in_left = vec![u32::MAX; w];
        // The window of row `first` less its last row; each step enters one row.
        for r in first - a..first + a {
            sweep.add_row(backend, left.row(r), right.row(r));
        }
        for u in first..last {
            let enter = (left.row(u + a), right.row(u + a));
            let leave = (u > first).then(|| (left.row(u - a - 1), right.row(u - a - 1)));
            sweep.step(backend, enter, leave, &mut winners);
            let o = (u - u0) * w;
            self.finish_row(
                &winners,
                &mut right_in_left,
                &mut drows[o..o + w],
                &mut crows[o..o + w],
            );
        }
    }

    /// Left-right consistency and the cutoff for one row of winners.
    fn finish_row(
        &self,
        winners: &RowWinners,
        right_in_left: &mut [u32],
        drow: &mut [f32],
        crow: &mut [f32],
    ) {
        let w = drow.len();
        let a = self.box_size / 2;
        let md = self.min_disparity as u32;
        // right_in_left[v]: 1 + the largest right disparity landing on left pixel v (appendix
        // B keeps the largest), 0 for none. Branch-free: the decisions are data-dependent.
        right_in_left.fill(0);
        for (vr, &k) in winners.right_k.iter().enumerate() {
            if k != u32::MAX {
                let d = md + k;
                let vl = vr + d as usize;
                if let Some(x) = right_in_left.get_mut(vl) {
                    *x = (*x).max(d + 1);
                }
            }
        }
        for v in a..w - a {
            let (k, r) = (winners.best_k[v], right_in_left[v]);
            let dl = md.wrapping_add(k);
            let margin = winners.second[v] - winners.best[v];
            let keep = k != u32::MAX
                && r != 0
                && dl.abs_diff(r - 1) <= self.lr_tolerance
                && !(margin < self.match_quality_cutoff);
            drow[v] = if keep { dl as f32 } else { f32::INFINITY };
            crow[v] = if keep { margin } else { f32::INFINITY };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Property: a search range of one disparity (max = min, e.g. `--max-disparity 0`) is
    /// refused naming max_disparity: the match quality needs a second-best disparity.
    #[test]
    fn a_single_disparity_is_refused() {
        let img = Image::filled(16, 8, 1.0_f32);
        let sad = BiSad {
            box_size: 3,
            min_disparity: 0,
            max_disparity: 0,
            match_quality_cutoff: 0.0,
            lr_tolerance: 1,
        };
        let Err(err) = sad.compute(&img, &img) else {
            panic!("refused")
        };
        let err = err.to_string();
        assert!(err.contains("max_disparity"), "{err}");
    }

    fn texture(w: usize, h: usize, seed: u64) -> Image<f32> {
        crate::test_input::image(&mut crate::test_input::Lcg::new(seed), w, h, |_, s| {
            ((s >> 33) % 256) as f32
        })
    }

    /// Property: matching at a cutoff equals matching at cutoff 0 and then dropping the
    /// matches whose margin is below the cutoff, for every cutoff of table 8.
    #[test]
    fn cutoff_after_matching_equals_cutoff_in_matching() {
        let (w, h) = (96, 48);
        let left = texture(w, h, 5);
        let mut right = texture(w, h, 6);
        for u in 0..h {
            for v in 0..w - 4 {
                // A noisy shift, so margins spread over the cutoffs.
                right.set(u, v, 0.5 * left.get(u, v + 4) + 0.5 * right.get(u, v));
            }
        }
        for box_size in [3, 5] {
            let base = BiSad {
                box_size,
                min_disparity: 0,
                max_disparity: 20,
                match_quality_cutoff: 0.0,
                lr_tolerance: 1,
            };
            let all = base.compute(&left, &right).unwrap();
            for m in [10.0, 30.0, 50.0, 70.0, 90.0] {
                let cutoff = ((box_size - 1) / 2) as f32 * m;
                let direct = BiSad {
                    match_quality_cutoff: cutoff,
                    ..base
                }
                .compute(&left, &right)
                .unwrap();
                assert_eq!(
                    all.with_cutoff(cutoff),
                    direct.disparity,
                    "box {box_size} cutoff {cutoff}"
                );
            }
        }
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

    /// Appendix B evaluated literally: every window summed pixel by pixel, both winners,
    /// the largest right disparity landing on each left pixel, consistency and cutoff.
    fn brute_force(sad: &BiSad, left: &Image<f32>, right: &Image<f32>) -> Disparity {
        let (w, h) = (left.width(), left.height());
        let a = sad.box_size / 2;
        let cost = |u: usize, v: usize, d: usize| -> Option<f32> {
            if u < a || u + a >= h || v < a + d || v + a >= w {
                return None;
            }
            let mut s = 0.0_f32;
            for uu in u - a..=u + a {
                for vv in v - a..=v + a {
                    s += (left.get(uu, vv) - right.get(uu, vv - d)).abs();
                }
            }
            Some(s)
        };
        let mut disparity = Image::filled(w, h, f32::INFINITY);
        let mut margin = Image::filled(w, h, f32::INFINITY);
        for u in 0..h {
            let mut right_in_left: Vec<Option<usize>> = vec![None; w];
            for vr in 0..w {
                let mut best: Option<(f32, usize)> = None;
                for d in sad.min_disparity..=sad.max_disparity {
                    if let Some(c) = cost(u, vr + d, d)
                        && best.is_none_or(|(b, _)| c < b)
                    {
                        best = Some((c, d));
                    }
                }
                if let Some((_, d)) = best {
                    let vl = vr + d;
                    if right_in_left[vl].is_none_or(|x| d > x) {
                        right_in_left[vl] = Some(d);
                    }
                }
            }
            for v in 0..w {
                let costs: Vec<(usize, f32)> = (sad.min_disparity..=sad.max_disparity)
                    .filter_map(|d| cost(u, v, d).map(|c| (d, c)))
                    .collect();
                let Some(&(bd, bc)) = costs
                    .iter()
                    .fold(None, |acc: Option<&(usize, f32)>, x| match acc {
                        Some(b) if b.1 <= x.1 => Some(b),
                        _ => Some(x),
                    })
                else {
                    continue;
                };
                let second = costs
                    .iter()
                    .filter(|(d, _)| d.abs_diff(bd) > 1)
                    .map(|&(_, c)| c)
                    .fold(f32::INFINITY, f32::min);
                let Some(dr) = right_in_left[v] else { continue };
                if bd.abs_diff(dr) as u32 > sad.lr_tolerance || second - bc < sad.match_quality_cutoff {
                    continue;
                }
                disparity.set(u, v, bd as f32);
                margin.set(u, v, second - bc);
            }
        }
        Disparity {
            disparity,
            cost: margin,
        }
    }

    /// Every backend's matching equals [`brute_force`] pixel for pixel; the definition must
    /// keep more than `min_valid` matches (else the case tests little).
    fn assert_every_backend_equals_brute_force(
        sad: &BiSad,
        left: &Image<f32>,
        right: &Image<f32>,
        min_valid: usize,
    ) {
        let slow = brute_force(sad, left, right);
        assert!(slow.valid_count() > min_valid, "test case too weak: {sad:?}");
        for backend in Backend::available() {
            let fast = sad.compute_with(left, right, backend).unwrap();
            for u in 0..left.height() {
                for v in 0..left.width() {
                    assert_eq!(
                        (fast.disparity.get(u, v), fast.cost.get(u, v)),
                        (slow.disparity.get(u, v), slow.cost.get(u, v)),
                        "{backend:?} {sad:?} at ({u}, {v})"
                    );
                }
            }
        }
    }

    /// Property: on integer textures (every sum exact in f32) the running-sum matcher equals
    /// appendix B evaluated literally, pixel for pixel, for several boxes, ranges and cutoffs.
    #[test]
    fn equals_brute_force_definition() {
        let (w, h) = (61, 23);
        let left = texture(w, h, 5);
        let mut right = texture(w, h, 6);
        // A shifted copy in the upper half, noise below: real matches and ambiguous ones.
        for u in 0..h / 2 {
            for v in 0..w - 4 {
                right.set(u, v, left.get(u, v + 4) + ((u * 7 + v * 3) % 5) as f32);
            }
        }
        for (box_size, min_disparity, max_disparity, cutoff, tol) in [
            (3, 0, 12, 0.0, 0),
            (5, 2, 20, 30.0, 1),
            (7, 0, 9, 100.0, 0),
            (1, 1, 17, 0.0, 2),
            (3, 5, 6, 0.0, 0),
        ] {
            let sad = BiSad {
                box_size,
                min_disparity,
                max_disparity,
                match_quality_cutoff: cutoff,
                lr_tolerance: tol,
            };
            assert_every_backend_equals_brute_force(&sad, &left, &right, 20);
        }
    }

    /// Property: the definition holds across bands of rows (several bands, the last one
    /// short) and for a disparity range wider than the vector kernel keeps in registers
    /// (151 disparities: the portable kernel on every backend), with a minimum disparity.
    #[test]
    fn equals_brute_force_over_bands_and_wide_ranges() {
        let (w, h) = (190, 75);
        let left = texture(w, h, 11);
        let mut right = texture(w, h, 12);
        for u in 0..h {
            for v in 0..w - 9 {
                right.set(u, v, left.get(u, v + 9) + ((u + 2 * v) % 3) as f32);
            }
        }
        for (box_size, min_disparity, max_disparity, cutoff, tol) in
            [(3, 0, 150, 0.0, 1), (5, 4, 37, 20.0, 0), (9, 0, 16, 40.0, 1)]
        {
            let sad = BiSad {
                box_size,
                min_disparity,
                max_disparity,
                match_quality_cutoff: cutoff,
                lr_tolerance: tol,
            };
            assert_every_backend_equals_brute_force(&sad, &left, &right, 1000);
        }
    }

    /// Property: on real-valued images (where the order of float operations shows) every
    /// backend and every thread count give bit-identical disparities and costs.
    #[test]
    fn backends_and_thread_counts_agree_bit_for_bit() {
        let (w, h) = (150, 101);
        let rough = texture(w, h, 21);
        let left = Image::from_vec(
            w,
            h,
            (0..w * h)
                .map(|i| (i as f32 * 0.37).sin() * 40.0 + rough.as_slice()[i] * 0.113)
                .collect(),
        )
        .unwrap();
        let mut right = Image::filled(w, h, 0.0_f32);
        for u in 0..h {
            for v in 0..w {
                right.set(u, v, left.get(u, (v + 6).min(w - 1)) * 1.01 + 0.3);
            }
        }
        let sad = BiSad {
            box_size: 7,
            min_disparity: 2,
            max_disparity: 69,
            match_quality_cutoff: 1.0,
            lr_tolerance: 1,
        };
        let reference = sad.compute_with(&left, &right, Backend::Portable).unwrap();
        assert!(reference.valid_count() > 5000, "{}", reference.valid_count());
        for backend in Backend::available() {
            for threads in [1, 2, 3] {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .unwrap();
                let d = pool.install(|| sad.compute_with(&left, &right, backend)).unwrap();
                let same = |a: &Image<f32>, b: &Image<f32>| {
                    a.as_slice()
                        .iter()
                        .zip(b.as_slice())
                        .all(|(x, y)| x.to_bits() == y.to_bits())
                };
                assert!(
                    same(&d.disparity, &reference.disparity) && same(&d.cost, &reference.cost),
                    "{backend:?} with {threads} threads differs from the portable kernel"
                );
            }
        }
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
