//! Bi-directional SAD correspondence matching (seed appendix B).

#[cfg(target_arch = "x86_64")]
use crate::simd::Avx2;
use crate::simd::{Backend, F32x8, LANES, Portable};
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
        // Rows in bands, each band sliding its window sums down one row at a time.
        let threads = rayon::current_num_threads().max(1);
        let band = h.div_ceil(threads * 2).max(1);
        let rows: Vec<(usize, Vec<f32>, Vec<f32>)> = (0..h)
            .step_by(band)
            .collect::<Vec<_>>()
            .into_par_iter()
            .flat_map_iter(|u0| match backend {
                // SAFETY: `Backend` values other than Portable are only made for CPUs that
                // have their features.
                #[cfg(target_arch = "x86_64")]
                Backend::Avx512 => unsafe { self.band_avx512(left, right, u0, band) },
                #[cfg(target_arch = "x86_64")]
                Backend::Avx2 => unsafe { self.band_avx2(left, right, u0, band) },
                _ => self.band::<Portable>(left, right, u0, band),
            })
            .collect();
        for (u, drow, crow) in rows {
            disparity.row_mut(u).copy_from_slice(&drow);
            cost.row_mut(u).copy_from_slice(&crow);
        }
        Ok(Disparity { disparity, cost })
    }

    /// [`BiSad::band`] on the AVX2 backend, compiled for AVX-512 (VL): the same operations,
    /// with mask registers and 32 vector registers.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,avx512f,avx512vl")]
    fn band_avx512(
        &self,
        left: &Image<f32>,
        right: &Image<f32>,
        u0: usize,
        band: usize,
    ) -> Vec<(usize, Vec<f32>, Vec<f32>)> {
        self.band::<Avx2>(left, right, u0, band)
    }

    /// [`BiSad::band`] on the AVX2 backend.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn band_avx2(
        &self,
        left: &Image<f32>,
        right: &Image<f32>,
        u0: usize,
        band: usize,
    ) -> Vec<(usize, Vec<f32>, Vec<f32>)> {
        self.band::<Avx2>(left, right, u0, band)
    }

    /// The rows `u0..u0 + band` of the disparity map: (row, disparities, costs).
    #[inline(always)]
    fn band<S: F32x8>(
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
        let mut slider = WindowSlider::new(w, self.min_disparity, nd, self.box_size);
        let mut scratch = RowScratch::new(w);
        let mut out = Vec::with_capacity(u1 - u0);
        // The window sums for row u0: rows u0 - a ..= u0 + a entered one by one (clipped rows
        // are outside the valid region anyway and are left out).
        for r in u0.saturating_sub(a)..(u0 + a + 1).min(h) {
            slider.slide::<S>(Some((left.row(r), right.row(r))), None);
        }
        for u in u0..u1 {
            if u > u0 {
                let enter = (u + a < h).then(|| (left.row(u + a), right.row(u + a)));
                let leave = (u > a).then(|| (left.row(u - a - 1), right.row(u - a - 1)));
                if enter.is_some() || leave.is_some() {
                    slider.slide::<S>(enter, leave);
                }
            }
            let mut drow = vec![f32::INFINITY; w];
            let mut crow = vec![f32::INFINITY; w];
            if u >= a && u + a < h {
                self.match_row::<S>(&slider.sums, w, nd, &mut drow, &mut crow, &mut scratch);
            }
            out.push((u, drow, crow));
        }
        out
    }

    /// Winner-take-all both ways for one row, from its window sums: blocks of [`LANES`]
    /// pixels, each carrying its best, best disparity and second best across the disparities
    /// in registers.
    #[inline(always)]
    fn match_row<S: F32x8>(
        &self,
        sums: &[f32],
        w: usize,
        nd: usize,
        drow: &mut [f32],
        crow: &mut [f32],
        scratch: &mut RowScratch,
    ) {
        let a = self.box_size / 2;
        let RowScratch {
            best,
            best_k,
            second,
            right_k,
            right_in_left,
        } = scratch;
        const INF: f32 = f32::INFINITY;
        let md = self.min_disparity;
        // The disparity index range [full, any) where `d <= limit(lane)` holds for every lane /
        // for some lane, given the smallest and largest lane limits.
        let ranges = |min_limit: i64, max_limit: i64| -> (usize, usize) {
            let clamp = |x: i64| x.clamp(0, nd as i64) as usize;
            (clamp(min_limit - md as i64 + 1), clamp(max_limit - md as i64 + 1))
        };
        let lane = S::load(&std::array::from_fn(|i| i as f32));
        let neg_lane = S::load(&std::array::from_fn(|i| -(i as f32)));
        let (inf, one) = (S::splat(INF), S::splat(1.0));
        // BLOCKS blocks of LANES pixels at a time: independent dependency chains.
        const BLOCKS: usize = 8;
        const SPAN: usize = BLOCKS * LANES;
        for v0 in (0..w).step_by(SPAN) {
            let lanes = SPAN.min(w - v0);
            let off: [usize; BLOCKS] = std::array::from_fn(|bi| v0 + bi * LANES);
            // Left pixel v: C(d, v) valid for d <= v - a (and v < w - a, fixed per lane).
            let mut b = [inf; BLOCKS];
            let mut bk = [inf; BLOCKS];
            let (full, any) = ranges(v0 as i64 - a as i64, (v0 + SPAN - 1) as i64 - a as i64);
            for k in 0..full {
                let kv = S::splat(k as f32);
                for bi in 0..BLOCKS {
                    let c = load8::<S>(sums, k * w + off[bi]);
                    let better = c.lt(b[bi]);
                    b[bi] = S::select(better, c, b[bi]);
                    bk[bi] = S::select(better, kv, bk[bi]);
                }
            }
            for k in full..any {
                let kv = S::splat(k as f32);
                for bi in 0..BLOCKS {
                    // Valid lanes: i >= md + k + a - v.
                    let c = load8::<S>(sums, k * w + off[bi]);
                    let valid = lane.ge(S::splat((md + k + a) as f32 - off[bi] as f32));
                    let better = c.lt(b[bi]).and(valid);
                    b[bi] = S::select(better, c, b[bi]);
                    bk[bi] = S::select(better, kv, bk[bi]);
                }
            }
            // Second best, more than one disparity away from the best.
            let mut s2 = [inf; BLOCKS];
            for k in 0..any {
                let kv = S::splat(k as f32);
                for bi in 0..BLOCKS {
                    let c = load8::<S>(sums, k * w + off[bi]);
                    let far = kv.sub(bk[bi]).abs().gt(one);
                    let take = if k < full {
                        far
                    } else {
                        far.and(lane.ge(S::splat((md + k + a) as f32 - off[bi] as f32)))
                    };
                    s2[bi] = s2[bi].min(S::select(take, c, inf));
                }
            }
            // Right pixel vr: C_R(vr, d) = C(d, vr + d), valid for d <= w - a - 1 - vr (and
            // vr >= a, fixed per lane); the limit decreases along the lanes.
            let mut rb = [inf; BLOCKS];
            let mut rk = [inf; BLOCKS];
            let first_limit = w as i64 - a as i64 - 1 - v0 as i64;
            let (full, any) = ranges(first_limit - (SPAN as i64 - 1), first_limit);
            for k in 0..full {
                let kv = S::splat(k as f32);
                for bi in 0..BLOCKS {
                    let c = load8::<S>(sums, k * w + off[bi] + md + k);
                    let better = c.lt(rb[bi]);
                    rb[bi] = S::select(better, c, rb[bi]);
                    rk[bi] = S::select(better, kv, rk[bi]);
                }
            }
            for k in full..any {
                let kv = S::splat(k as f32);
                let d = md + k;
                for bi in 0..BLOCKS {
                    // Valid lanes: v + i + d + a < w, i.e. -i >= v + d + a + 1 - w.
                    let c = load8::<S>(sums, k * w + off[bi] + d);
                    let valid = neg_lane.ge(S::splat((off[bi] + d + a + 1) as f32 - w as f32));
                    let better = c.lt(rb[bi]).and(valid);
                    rb[bi] = S::select(better, c, rb[bi]);
                    rk[bi] = S::select(better, kv, rk[bi]);
                }
            }
            let mut out = [[[0.0_f32; LANES]; BLOCKS]; 4];
            for bi in 0..BLOCKS {
                b[bi].store(&mut out[0][bi]);
                bk[bi].store(&mut out[1][bi]);
                s2[bi].store(&mut out[2][bi]);
                rk[bi].store(&mut out[3][bi]);
            }
            let to_index = |x: f32| if x.is_finite() { x as u32 } else { u32::MAX };
            for i in 0..lanes {
                let (v, bi, li) = (v0 + i, i / LANES, i % LANES);
                let inside = v + a < w;
                best[v] = if inside { out[0][bi][li] } else { INF };
                best_k[v] = if inside {
                    to_index(out[1][bi][li])
                } else {
                    u32::MAX
                };
                second[v] = if inside { out[2][bi][li] } else { INF };
                right_k[v] = if v >= a {
                    to_index(out[3][bi][li])
                } else {
                    u32::MAX
                };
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
    right_k: Vec<u32>,
    right_in_left: Vec<u32>,
}

impl RowScratch {
    fn new(w: usize) -> Self {
        Self {
            best: vec![0.0; w],
            best_k: vec![0; w],
            second: vec![0.0; w],
            right_k: vec![0; w],
            right_in_left: vec![0; w],
        }
    }
}

/// The [`LANES`] values of `v` from `o`. The buffers read here are padded so that every
/// read stays inside them (checked in debug builds); the hot loops skip the bounds checks.
#[inline(always)]
fn load8<S: F32x8>(v: &[f32], o: usize) -> S {
    debug_assert!(o + LANES <= v.len(), "read past a padded buffer");
    if o + LANES > v.len() {
        // Unreachable by the padding; a defined answer all the same.
        return S::splat(0.0);
    }
    // SAFETY: o + LANES <= v.len() (just checked; the branch is never taken and predicted).
    S::load(unsafe { &*(v.as_ptr().add(o) as *const [f32; LANES]) })
}

/// Disparity groups of [`LANES`] carried together by [`WindowSlider::slide`] (independent
/// running sums, so their additions overlap).
const GROUPS: usize = 2;

/// The window sums `C(d, v)` of one row for every disparity, kept up to date as the window
/// slides down one row: the entering row pair's absolute differences added and the leaving
/// pair's removed. The horizontal box sum of that change is a running sum along the row
/// carried for [`LANES`] disparities at once (the right row read backwards makes the
/// disparities of one pixel contiguous), so its cost does not depend on the box size.
struct WindowSlider {
    w: usize,
    min_disparity: usize,
    /// Groups of [`LANES`] disparities, rounded up to a multiple of [`GROUPS`].
    groups: usize,
    box_size: usize,
    /// `sums[k * w + v]`: C(min_disparity + k, v); meaningful where the window fits.
    sums: Vec<f32>,
    /// Right rows reversed and zero-padded: `rev[i] = R[w - 1 - i]`.
    rev_enter: Vec<f32>,
    rev_leave: Vec<f32>,
    zeros: Vec<f32>,
    /// The last `box_size` row changes of the groups in flight, for the running sums.
    ring: Vec<[[f32; LANES]; GROUPS]>,
    /// Window sums of [`LANES`] consecutive pixels of the groups in flight, transposed into
    /// `sums` when full: `tile[g][i]` for pixel `v0 + i`.
    tile: [[[f32; LANES]; LANES]; GROUPS],
}

impl WindowSlider {
    fn new(w: usize, min_disparity: usize, nd: usize, box_size: usize) -> Self {
        let groups = nd.div_ceil(LANES).div_ceil(GROUPS) * GROUPS;
        let padded = w + min_disparity + groups * LANES + LANES;
        Self {
            w,
            min_disparity,
            groups,
            box_size,
            // Slack past the last row: the right-pixel blocks of `match_row` read up to
            // w + max disparity + 4 LANES past a row start.
            sums: vec![0.0; groups * LANES * w + w + min_disparity + nd + 10 * LANES],
            rev_enter: vec![0.0; padded],
            rev_leave: vec![0.0; padded],
            zeros: vec![0.0; w],
            ring: vec![[[0.0; LANES]; GROUPS]; box_size],
            tile: [[[0.0; LANES]; LANES]; GROUPS],
        }
    }

    /// Adds the window change of one row step: `enter` and `leave` are (left row, right row)
    /// pairs, either absent at the image borders.
    #[inline(always)]
    fn slide<S: F32x8>(&mut self, enter: Option<(&[f32], &[f32])>, leave: Option<(&[f32], &[f32])>) {
        let w = self.w;
        let a = self.box_size / 2;
        for (rev, row) in [
            (&mut self.rev_enter, enter.map(|e| e.1)),
            (&mut self.rev_leave, leave.map(|l| l.1)),
        ] {
            match row {
                Some(r) => {
                    for (x, &y) in rev[..w].iter_mut().zip(r.iter().rev()) {
                        *x = y;
                    }
                }
                None => rev[..w].fill(0.0),
            }
        }
        let le = enter.map_or(&self.zeros[..], |e| e.0);
        let ll = leave.map_or(&self.zeros[..], |l| l.0);
        let zero = S::splat(0.0);
        for g0 in (0..self.groups).step_by(GROUPS) {
            self.ring.fill([[0.0; LANES]; GROUPS]);
            let mut run = [zero; GROUPS];
            let mut slot = 0;
            let d0: [usize; GROUPS] = std::array::from_fn(|gi| self.min_disparity + (g0 + gi) * LANES);
            for t in 0..w + a {
                // The change at column t for lane j, disparity d0 + j:
                // |L(t) - R(t - d)| entering minus leaving; R(t - d) = rev[w - 1 - t + d].
                let mut delta = [zero; GROUPS];
                if t < w {
                    let (xe, xl) = (S::splat(le[t]), S::splat(ll[t]));
                    for gi in 0..GROUPS {
                        let base = w - 1 - t + d0[gi];
                        let re = load8::<S>(&self.rev_enter, base);
                        let rl = load8::<S>(&self.rev_leave, base);
                        delta[gi] = xe.sub(re).abs().sub(xl.sub(rl).abs());
                    }
                }
                let ring = &mut self.ring[slot];
                for gi in 0..GROUPS {
                    run[gi] = run[gi].add(delta[gi].sub(S::load(&ring[gi])));
                    delta[gi].store(&mut ring[gi]);
                }
                slot = if slot + 1 == self.box_size { 0 } else { slot + 1 };
                if t < a {
                    continue;
                }
                // The running sums now cover columns t - box + 1 ..= t: pixel v = t - a.
                let v = t - a;
                let i = v % LANES;
                for gi in 0..GROUPS {
                    run[gi].store(&mut self.tile[gi][i]);
                }
                if i + 1 == LANES || v + 1 == w {
                    let v0 = v - i;
                    let n = i + 1;
                    for gi in 0..GROUPS {
                        let columns = S::transpose(&self.tile[gi]);
                        for (j, column) in columns.iter().enumerate() {
                            let k = (g0 + gi) * LANES + j;
                            let s = &mut self.sums[k * w + v0..k * w + v0 + n];
                            if let Ok(s) = <&mut [f32; LANES]>::try_from(&mut *s) {
                                S::load(s).add(S::load(column)).store(s);
                            } else {
                                for (x, &y) in s.iter_mut().zip(column) {
                                    *x += y;
                                }
                            }
                        }
                    }
                }
            }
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
                    if let Some(c) = cost(u, vr + d, d) {
                        if best.is_none_or(|(b, _)| c < b) {
                            best = Some((c, d));
                        }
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
        ] {
            let sad = BiSad {
                box_size,
                min_disparity,
                max_disparity,
                match_quality_cutoff: cutoff,
                lr_tolerance: tol,
            };
            let fast = sad.compute(&left, &right).unwrap();
            for backend in Backend::available() {
                let other = sad.compute_with(&left, &right, backend).unwrap();
                assert_eq!(fast, other, "{backend:?} disagrees: {sad:?}");
            }
            let slow = brute_force(&sad, &left, &right);
            assert!(slow.valid_count() > 20, "test case too weak: {sad:?}");
            for u in 0..h {
                for v in 0..w {
                    assert_eq!(
                        (fast.disparity.get(u, v), fast.cost.get(u, v)),
                        (slow.disparity.get(u, v), slow.cost.get(u, v)),
                        "{sad:?} at ({u}, {v})"
                    );
                }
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
