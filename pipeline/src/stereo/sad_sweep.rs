//! One row of the bi-directional SAD (seed appendix B): the window costs `C(d, v)` of every
//! disparity, slid down the image by running sums, and both winner-take-all searches.
//!
//! Layout: the disparities of one column are lanes (16 per group), so the entering and leaving
//! absolute differences of a column are contiguous loads of the right row read backwards.
//! Per band of rows the sweep keeps the column sums (the window's vertical sum of `|L - R|`
//! per column and disparity); a row step adds the entering row's differences, removes the
//! leaving row's, and a running sum along the row turns column sums into window costs. Each
//! pixel's cost vector is searched at once: the left winner, its disparity and the second best
//! by lane reductions; the right winner by a diagonal of running minima that shifts one lane
//! per pixel (right pixel `v - d` sits in lane `d`). Nothing is stored per disparity but the
//! column sums, and the cost does not grow with the box size.
//!
//! Three kernels: portable Rust (also compiled for AVX2, for ranges wider than the vector
//! kernels hold in registers), AVX2 (each group as two 8-lane halves) and AVX-512. They
//! perform the same floating-point operations in the same order, lane by lane, so they give
//! identical results (tested bit for bit).

use crate::simd::Backend;

/// Disparity lanes per group (one AVX-512 vector).
const GROUP: usize = 16;

/// The most groups the vector kernels take (128 disparities); wider ranges run the portable
/// kernel.
#[cfg(target_arch = "x86_64")]
const MAX_VECTOR_GROUPS: usize = 8;

/// Winner-take-all results of one row. Indices are disparity indices (disparity minus
/// `min_disparity`); `u32::MAX` and infinity mark pixels without a valid window.
pub(super) struct RowWinners {
    /// Best cost of each left pixel.
    pub best: Vec<f32>,
    /// Disparity index of that best (the first on ties).
    pub best_k: Vec<u32>,
    /// Best cost over disparities more than one away from `best_k`.
    pub second: Vec<f32>,
    /// Disparity index of each right pixel's best (the first on ties).
    pub right_k: Vec<u32>,
}

impl RowWinners {
    /// Buffers for rows of width `w`.
    pub fn new(w: usize) -> Self {
        Self {
            best: vec![f32::INFINITY; w],
            best_k: vec![u32::MAX; w],
            second: vec![f32::INFINITY; w],
            right_k: vec![u32::MAX; w],
        }
    }

    fn clear(&mut self) {
        self.best.fill(f32::INFINITY);
        self.best_k.fill(u32::MAX);
        self.second.fill(f32::INFINITY);
        self.right_k.fill(u32::MAX);
    }
}

/// 16 lanes on a cache line.
#[derive(Clone, Copy)]
#[repr(C, align(64))]
struct Lanes([f32; GROUP]);

/// The sliding state of one band of rows.
pub(super) struct Sweep {
    w: usize,
    box_size: usize,
    min_disparity: usize,
    nd: usize,
    groups: usize,
    /// `col[t * groups + g].0[j]`: the vertical window sum of `|L(r, t) - R(r, t - d)|` for
    /// `d = min_disparity + 16 g + j` over the rows entered and not yet left.
    col: Vec<Lanes>,
    /// Right rows reversed and zero-padded: `rev[i] = R[w - 1 - i]`.
    rev_enter: Vec<f32>,
    rev_leave: Vec<f32>,
    /// `keep[k * groups + g]`: lanes of group `g` more than one disparity away from index `k`
    /// (the AVX-512 kernel's second-best masks).
    keep: Vec<u16>,
    /// Portable kernel scratch: the window costs and the masked costs (per group), the right
    /// diagonal's minima and their disparity indices (per lane).
    run: Vec<Lanes>,
    cv: Vec<Lanes>,
    diag: Vec<f32>,
    diag_k: Vec<f32>,
}

/// Lane numbers as floats.
const IOTA: [f32; GROUP] = [
    0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0, 11.0, 12.0, 13.0, 14.0, 15.0,
];

/// Lanes of group `g` among the first `n` lanes.
#[inline(always)]
fn lane_mask(n: usize, g: usize) -> u16 {
    let b = n.saturating_sub(GROUP * g).min(GROUP);
    if b == GROUP {
        u16::MAX
    } else {
        ((1_u32 << b) - 1) as u16
    }
}

/// `f32` disparity index to `u32` (infinity: none).
#[inline(always)]
fn to_index(k: f32) -> u32 {
    if k.is_finite() { k as u32 } else { u32::MAX }
}

impl Sweep {
    /// An empty sweep (no rows entered) for rows of width `w`.
    pub fn new(w: usize, box_size: usize, min_disparity: usize, nd: usize) -> Self {
        let groups = nd.div_ceil(GROUP);
        let lanes = groups * GROUP;
        let padded = w + min_disparity + lanes + GROUP;
        let mut keep = vec![u16::MAX; lanes * groups];
        for k in 0..lanes {
            for j in k.saturating_sub(1)..(k + 2).min(lanes) {
                keep[k * groups + j / GROUP] &= !(1 << (j % GROUP));
            }
        }
        Self {
            w,
            box_size,
            min_disparity,
            nd,
            groups,
            col: vec![Lanes([0.0; GROUP]); w * groups],
            rev_enter: vec![0.0; padded],
            rev_leave: vec![0.0; padded],
            keep,
            run: vec![Lanes([0.0; GROUP]); groups],
            cv: vec![Lanes([0.0; GROUP]); groups],
            diag: vec![0.0; lanes],
            diag_k: vec![0.0; lanes],
        }
    }

    /// Adds one row pair to the column sums without searching (the first rows of a band).
    pub fn add_row(&mut self, backend: Backend, left: &[f32], right: &[f32]) {
        self.run_kernel(backend, (left, right), None, None);
    }

    /// One row step: `enter` is added to the column sums, `leave` (if any) removed, and the
    /// winners of the row whose window the sums now cover are written to `out`.
    pub fn step(
        &mut self,
        backend: Backend,
        enter: (&[f32], &[f32]),
        leave: Option<(&[f32], &[f32])>,
        out: &mut RowWinners,
    ) {
        out.clear();
        self.run_kernel(backend, enter, leave, Some(out));
    }

    fn run_kernel(
        &mut self,
        backend: Backend,
        enter: (&[f32], &[f32]),
        leave: Option<(&[f32], &[f32])>,
        out: Option<&mut RowWinners>,
    ) {
        let w = self.w;
        for (x, &y) in self.rev_enter[..w].iter_mut().zip(enter.1.iter().rev()) {
            *x = y;
        }
        if let Some((_, r)) = leave {
            for (x, &y) in self.rev_leave[..w].iter_mut().zip(r.iter().rev()) {
                *x = y;
            }
        }
        let le = enter.0;
        let ll = leave.map(|l| l.0);
        match backend {
            #[cfg(target_arch = "x86_64")]
            Backend::Avx512 if self.groups <= MAX_VECTOR_GROUPS => {
                macro_rules! dispatch {
                    ($($g:literal)*) => {
                        match self.groups {
                            // SAFETY: Backend::Avx512 is only made on CPUs with AVX-512 F.
                            $($g => unsafe { avx512::sweep::<$g>(self, le, ll, out) },)*
                            _ => self.portable(le, ll, out),
                        }
                    };
                }
                dispatch!(1 2 3 4 5 6 7 8)
            }
            #[cfg(target_arch = "x86_64")]
            Backend::Avx2 | Backend::Avx512 if self.groups <= MAX_VECTOR_GROUPS => {
                macro_rules! dispatch {
                    ($($g:literal $h:literal)*) => {
                        match self.groups {
                            // SAFETY: Backend::Avx2 and Avx512 are only made on CPUs with AVX2.
                            $($g => unsafe { avx2::sweep::<$g, $h>(self, le, ll, out) },)*
                            _ => self.portable(le, ll, out),
                        }
                    };
                }
                dispatch!(1 2 2 4 3 6 4 8 5 10 6 12 7 14 8 16)
            }
            // SAFETY: Backend::Avx2 and Avx512 are only made on CPUs with AVX2.
            #[cfg(target_arch = "x86_64")]
            Backend::Avx2 | Backend::Avx512 => unsafe { self.portable_avx2(le, ll, out) },
            _ => self.portable(le, ll, out),
        }
    }

    /// [`Sweep::portable`] compiled for AVX2 (auto-vectorised lane loops).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn portable_avx2(&mut self, le: &[f32], ll: Option<&[f32]>, out: Option<&mut RowWinners>) {
        self.portable(le, ll, out)
    }

    /// The sweep in plain Rust: the operations of [`avx512::sweep`] lane by lane, written as
    /// loops over 16-lane groups that the compiler vectorises. Per column `t`: the column sums
    /// take the entering row and drop the leaving one ([`portable_columns`]); with winners
    /// asked, the window costs slide along the row ([`portable_window`]), the disparities
    /// whose right window leaves the image are masked ([`portable_valid`]), and the left
    /// ([`portable_left`]) and right ([`portable_right`]) winners are searched.
    #[inline(always)]
    fn portable(&mut self, le: &[f32], ll: Option<&[f32]>, mut out: Option<&mut RowWinners>) {
        let (w, bx, md, nd, groups) = (self.w, self.box_size, self.min_disparity, self.nd, self.groups);
        let a = bx / 2;
        let Sweep {
            col,
            rev_enter,
            rev_leave,
            run,
            cv,
            diag,
            diag_k,
            ..
        } = self;
        run.fill(Lanes([0.0; GROUP]));
        diag.fill(f32::INFINITY);
        diag_k.fill(f32::INFINITY);
        let full: Vec<u16> = (0..groups).map(|g| lane_mask(nd, g)).collect();
        let mut masks = vec![0_u16; groups];
        for t in 0..w {
            let base = w - 1 - t + md;
            let entering = (le[t], &rev_enter[..]);
            let leaving = ll.map(|ll| (ll[t], &rev_leave[..]));
            portable_columns(&mut col[t * groups..(t + 1) * groups], base, entering, leaving);
            let Some(out) = out.as_deref_mut() else { continue };
            let left_behind = t.checked_sub(bx).map(|tb| &col[tb * groups..(tb + 1) * groups]);
            portable_window(run, &col[t * groups..(t + 1) * groups], left_behind);
            if t + 1 < bx {
                continue;
            }
            // The window of pixel v covers columns t - box + 1 ..= t; disparity index k is
            // valid while the right window stays inside: md + k <= v - a.
            let v = t - a;
            let n_valid = (v + 1).saturating_sub(a + md).min(nd);
            for (g, m) in masks.iter_mut().enumerate() {
                *m = if n_valid == nd {
                    full[g]
                } else {
                    lane_mask(n_valid, g)
                };
            }
            portable_valid(cv, run, &masks);
            if let Some((best, bk, second)) = portable_left(cv) {
                out.best[v] = best;
                out.best_k[v] = bk as u32;
                out.second[v] = second;
            }
            portable_right(cv, diag, diag_k);
            if let Some(vr) = v.checked_sub(md + nd - 1) {
                out.right_k[vr] = to_index(diag_k[nd - 1]);
            }
        }
        if let Some(out) = out {
            // Right pixels still in the diagonal after the last pixel w - 1 - a.
            for k in 0..nd - 1 {
                if let Some(vr) = (w - 1 - a).checked_sub(md + k) {
                    out.right_k[vr] = to_index(diag_k[k]);
                }
            }
        }
    }
}

/// One column's sums of [`Sweep::portable`]: lane `j` of each group `g` of `ct` adds
/// `|x - rev[base + 16 g + j]|` of the entering row's pixel `x` and its reversed right row
/// `rev`, and subtracts the same of the leaving row's (if any).
#[inline(always)]
fn portable_columns(ct: &mut [Lanes], base: usize, entering: (f32, &[f32]), leaving: Option<(f32, &[f32])>) {
    let (xe, rev_enter) = entering;
    match leaving {
        Some((xl, rev_leave)) => {
            for (g, cg) in ct.iter_mut().enumerate() {
                // Local copies: the compiler cannot tell the buffers apart otherwise and
                // would not vectorise.
                let (re, rl) = (
                    group_at(rev_enter, base + GROUP * g),
                    group_at(rev_leave, base + GROUP * g),
                );
                let mut c = cg.0;
                for j in 0..GROUP {
                    let e = (xe - re[j]).abs();
                    let l = (xl - rl[j]).abs();
                    c[j] += e - l;
                }
                cg.0 = c;
            }
        }
        None => {
            for (g, cg) in ct.iter_mut().enumerate() {
                let re = group_at(rev_enter, base + GROUP * g);
                let mut c = cg.0;
                for j in 0..GROUP {
                    c[j] += (xe - re[j]).abs();
                }
                cg.0 = c;
            }
        }
    }
}

/// The running sum along the row of [`Sweep::portable`]: `run` takes the column that enters
/// the window (`entered`) and drops the one `box_size` columns back (`left_behind`, once there
/// is one).
#[inline(always)]
fn portable_window(run: &mut [Lanes], entered: &[Lanes], left_behind: Option<&[Lanes]>) {
    for (g, rg) in run.iter_mut().enumerate() {
        let (mut r, c) = (rg.0, entered[g].0);
        for j in 0..GROUP {
            r[j] += c[j];
        }
        if let Some(behind) = left_behind {
            let c = behind[g].0;
            for j in 0..GROUP {
                r[j] -= c[j];
            }
        }
        rg.0 = r;
    }
}

/// The window costs `run` with the lanes outside `masks` (per group) set to infinity, into `cv`.
#[inline(always)]
fn portable_valid(cv: &mut [Lanes], run: &[Lanes], masks: &[u16]) {
    for ((c, r), &m) in cv.iter_mut().zip(run.iter()).zip(masks) {
        let r = r.0;
        c.0 = if m == u16::MAX {
            r
        } else {
            std::array::from_fn(|j| if m >> j & 1 == 1 { r[j] } else { f32::INFINITY })
        };
    }
}

/// The left winner of one pixel's costs `cv`: the minimum, the first lane holding it and the
/// minimum over the lanes more than one away from it; none where every cost is infinite.
#[inline(always)]
fn portable_left(cv: &[Lanes]) -> Option<(f32, usize, f32)> {
    const INF: f32 = f32::INFINITY;
    let mut m = [INF; GROUP];
    for c in cv.iter() {
        for j in 0..GROUP {
            m[j] = if c.0[j] < m[j] { c.0[j] } else { m[j] };
        }
    }
    let best = across_lanes_min(m);
    if best >= INF {
        return None;
    }
    let mut bk = 0;
    for (g, c) in cv.iter().enumerate() {
        let mut bits = 0_u32;
        for j in 0..GROUP {
            bits |= ((c.0[j] == best) as u32) << j;
        }
        if bits != 0 {
            bk = GROUP * g + bits.trailing_zeros() as usize;
            break;
        }
    }
    let mut m = [INF; GROUP];
    for (g, c) in cv.iter().enumerate() {
        // Lane j of group g is index 16 g + j; bk's offset from the group in i32.
        let rel = bk as i32 - (GROUP * g) as i32;
        for j in 0..GROUP {
            let x = if (j as i32 - rel).abs() > 1 { c.0[j] } else { INF };
            m[j] = if x < m[j] { x } else { m[j] };
        }
    }
    Some((best, bk, across_lanes_min(m)))
}

/// One pixel's step of the right winners' diagonal: lane `k` follows right pixel `v - md - k`,
/// so the minima `diag` and their indices `diag_k` shift one lane, then keep the first minimum
/// over increasing disparity against the costs `cv`.
#[inline(always)]
fn portable_right(cv: &[Lanes], diag: &mut [f32], diag_k: &mut [f32]) {
    const INF: f32 = f32::INFINITY;
    let (ds, dks) = (diag.as_chunks_mut::<GROUP>().0, diag_k.as_chunks_mut::<GROUP>().0);
    let (mut carry, mut carry_k) = (INF, INF);
    for (g, ((c, sg), skg)) in cv.iter().zip(ds).zip(dks).enumerate() {
        let (old, old_k) = (*sg, *skg);
        let mut s: [f32; GROUP] = std::array::from_fn(|j| if j == 0 { carry } else { old[j - 1] });
        let mut sk: [f32; GROUP] = std::array::from_fn(|j| if j == 0 { carry_k } else { old_k[j - 1] });
        (carry, carry_k) = (old[GROUP - 1], old_k[GROUP - 1]);
        let (c, kbase) = (c.0, (GROUP * g) as f32);
        for j in 0..GROUP {
            let lt = c[j] < s[j];
            s[j] = if lt { c[j] } else { s[j] };
            sk[j] = if lt { kbase + IOTA[j] } else { sk[j] };
        }
        (*sg, *skg) = (s, sk);
    }
}

/// The 16 values of `v` from `o` (zeros past its end, which the padding never reaches).
#[inline(always)]
fn group_at(v: &[f32], o: usize) -> [f32; GROUP] {
    v.get(o..)
        .and_then(|x| x.first_chunk::<GROUP>())
        .copied()
        .unwrap_or([0.0; GROUP])
}

/// The minimum across the 16 lanes, in halving steps.
#[inline(always)]
fn across_lanes_min(mut m: [f32; GROUP]) -> f32 {
    let mut n = GROUP;
    while n > 1 {
        n /= 2;
        for j in 0..n {
            m[j] = if m[j + n] < m[j] { m[j + n] } else { m[j] };
        }
    }
    m[0]
}

#[cfg(target_arch = "x86_64")]
mod avx512 {
    use super::{GROUP, RowWinners, Sweep, lane_mask, to_index};
    use std::arch::x86_64::*;

    /// Lane-wise absolute value.
    #[target_feature(enable = "avx512f")]
    #[inline]
    fn abs(x: __m512) -> __m512 {
        _mm512_castsi512_ps(_mm512_and_si512(
            _mm512_castps_si512(x),
            _mm512_set1_epi32(0x7fff_ffff),
        ))
    }

    /// Minimum over the 16 lanes, in every lane.
    #[target_feature(enable = "avx512f")]
    #[inline]
    fn hmin(x: __m512) -> __m512 {
        let x = _mm512_min_ps(x, _mm512_shuffle_f32x4::<0b01_00_11_10>(x, x));
        let x = _mm512_min_ps(x, _mm512_shuffle_f32x4::<0b10_11_00_01>(x, x));
        let x = _mm512_min_ps(x, _mm512_permute_ps::<0b01_00_11_10>(x));
        _mm512_min_ps(x, _mm512_permute_ps::<0b10_11_00_01>(x))
    }

    /// Lane-wise minimum of the groups, pairwise (a shallow dependency tree).
    #[target_feature(enable = "avx512f")]
    #[inline]
    fn tree_min<const G: usize>(v: &[__m512; G]) -> __m512 {
        let mut x = *v;
        let mut n = G;
        while n > 1 {
            let half = n / 2;
            for i in 0..half {
                x[i] = _mm512_min_ps(x[i], x[i + n - half]);
            }
            n -= half;
        }
        x[0]
    }

    /// The element one lane down across the chain of groups: lane 0 of `cur` takes lane 15 of
    /// `prev`.
    #[target_feature(enable = "avx512f")]
    #[inline]
    fn shift_in(cur: __m512, prev: __m512) -> __m512 {
        _mm512_castsi512_ps(_mm512_alignr_epi32::<15>(
            _mm512_castps_si512(cur),
            _mm512_castps_si512(prev),
        ))
    }

    /// [`Sweep::portable`] on AVX-512 F with `G` groups of 16 disparities in registers, in the
    /// same steps: [`columns`], [`window`], [`valid`], [`left`] and [`right`].
    ///
    /// # Safety
    /// The CPU must have AVX-512 F.
    #[target_feature(enable = "avx512f")]
    pub(super) unsafe fn sweep<const G: usize>(
        sweep: &mut Sweep,
        le: &[f32],
        ll: Option<&[f32]>,
        mut out: Option<&mut RowWinners>,
    ) {
        let (w, bx, md, nd) = (sweep.w, sweep.box_size, sweep.min_disparity, sweep.nd);
        // The bounds every unchecked access below relies on.
        assert!(sweep.groups == G && le.len() >= w && ll.is_none_or(|l| l.len() >= w));
        assert!(sweep.col.len() >= w * G && sweep.keep.len() >= GROUP * G * G);
        assert!(sweep.rev_enter.len() >= w + md + G * GROUP && sweep.rev_leave.len() >= w + md + G * GROUP);
        assert!(
            out.as_ref()
                .is_none_or(|o| o.best.len() >= w && o.best_k.len() >= w && o.second.len() >= w)
        );
        let a = bx / 2;
        let inf = _mm512_set1_ps(f32::INFINITY);
        let col = sweep.col.as_mut_ptr() as *mut f32;
        let (re, rl) = (sweep.rev_enter.as_ptr(), sweep.rev_leave.as_ptr());
        let keep = sweep.keep.as_ptr();
        let iota = _mm512_setr_ps(
            0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0, 11.0, 12.0, 13.0, 14.0, 15.0,
        );
        let mut kvec = [iota; G];
        let mut full = [0_u16; G];
        for g in 0..G {
            kvec[g] = _mm512_add_ps(iota, _mm512_set1_ps((GROUP * g) as f32));
            full[g] = lane_mask(nd, g);
        }
        let (last_g, last_j) = ((nd - 1) / GROUP, (nd - 1) % GROUP);
        let mut run = [_mm512_setzero_ps(); G];
        let mut diag = [inf; G];
        let mut diag_k = [inf; G];
        let mut lanes_out = [[0.0_f32; GROUP]; G];
        for t in 0..w {
            let base = w - 1 - t + md;
            // SAFETY: t < w, so ct + 16 G stays in col, and base + 16 G <= w + md + 16 G - 1
            // in the padded rows (asserted above).
            let ct = unsafe { col.add(t * G * GROUP) };
            let entering = (_mm512_set1_ps(unsafe { *le.get_unchecked(t) }), unsafe {
                re.add(base)
            });
            let leaving = ll.map(|ll| {
                (_mm512_set1_ps(unsafe { *ll.get_unchecked(t) }), unsafe {
                    rl.add(base)
                })
            });
            // SAFETY: as above.
            let cs = unsafe { columns::<G>(ct, entering, leaving) };
            let Some(out) = out.as_deref_mut() else { continue };
            // SAFETY: t - bx < w.
            let left_behind = if t >= bx {
                Some(unsafe { col.add((t - bx) * G * GROUP) } as *const f32)
            } else {
                None
            };
            // SAFETY: as above.
            unsafe { window::<G>(&mut run, &cs, left_behind) };
            if t + 1 < bx {
                continue;
            }
            let v = t - a;
            let n_valid = (v + 1).saturating_sub(a + md).min(nd);
            let cv = valid::<G>(&run, &full, n_valid, nd);
            // SAFETY: keep holds 16 G x G masks (asserted above).
            if let Some((best, bk, second)) = unsafe { left::<G>(&cv, keep) } {
                // SAFETY: v < w and the row buffers hold w entries (asserted above).
                unsafe {
                    *out.best.get_unchecked_mut(v) = best;
                    *out.best_k.get_unchecked_mut(v) = bk as u32;
                    *out.second.get_unchecked_mut(v) = second;
                }
            }
            right::<G>(&cv, &kvec, &mut diag, &mut diag_k);
            if let Some(vr) = v.checked_sub(md + nd - 1) {
                // SAFETY: a local array of 16 floats.
                unsafe { _mm512_storeu_ps(lanes_out[0].as_mut_ptr(), diag_k[last_g]) };
                out.right_k[vr] = to_index(lanes_out[0][last_j]);
            }
        }
        if let Some(out) = out {
            for g in 0..G {
                // SAFETY: local arrays of 16 floats.
                unsafe { _mm512_storeu_ps(lanes_out[g].as_mut_ptr(), diag_k[g]) };
            }
            // Right pixels still in the diagonal after the last pixel w - 1 - a.
            for k in 0..nd - 1 {
                if let Some(vr) = (w - 1 - a).checked_sub(md + k) {
                    out.right_k[vr] = to_index(lanes_out[k / GROUP][k % GROUP]);
                }
            }
        }
    }

    /// One column's sums: the `G` groups at `ct` add `|x - rev[16 g ..]|` of the entering
    /// row's pixel (broadcast) and its reversed right row from the column's base, and subtract
    /// the same of the leaving row's (if any); the new sums are returned too.
    ///
    /// # Safety
    /// `ct` holds 16 `G` floats, 64-byte aligned, and each `rev` pointer 16 `G` readable floats.
    #[target_feature(enable = "avx512f")]
    #[inline]
    unsafe fn columns<const G: usize>(
        ct: *mut f32,
        entering: (__m512, *const f32),
        leaving: Option<(__m512, *const f32)>,
    ) -> [__m512; G] {
        let (xe, re) = entering;
        let mut cs = [_mm512_set1_ps(f32::INFINITY); G];
        match leaving {
            Some((xl, rl)) => {
                for g in 0..G {
                    // SAFETY: the caller's bounds.
                    unsafe {
                        let e = abs(_mm512_sub_ps(xe, _mm512_loadu_ps(re.add(GROUP * g))));
                        let l = abs(_mm512_sub_ps(xl, _mm512_loadu_ps(rl.add(GROUP * g))));
                        let c = _mm512_add_ps(_mm512_load_ps(ct.add(GROUP * g)), _mm512_sub_ps(e, l));
                        _mm512_store_ps(ct.add(GROUP * g), c);
                        cs[g] = c;
                    }
                }
            }
            None => {
                for g in 0..G {
                    // SAFETY: the caller's bounds.
                    unsafe {
                        let e = abs(_mm512_sub_ps(xe, _mm512_loadu_ps(re.add(GROUP * g))));
                        let c = _mm512_add_ps(_mm512_load_ps(ct.add(GROUP * g)), e);
                        _mm512_store_ps(ct.add(GROUP * g), c);
                        cs[g] = c;
                    }
                }
            }
        }
        cs
    }

    /// The running sum along the row: `run` takes the entered column's sums `cs` and drops
    /// the column `box_size` back (`left_behind`, once there is one).
    ///
    /// # Safety
    /// `left_behind` holds 16 `G` floats, 64-byte aligned.
    #[target_feature(enable = "avx512f")]
    #[inline]
    unsafe fn window<const G: usize>(
        run: &mut [__m512; G],
        cs: &[__m512; G],
        left_behind: Option<*const f32>,
    ) {
        for g in 0..G {
            run[g] = _mm512_add_ps(run[g], cs[g]);
        }
        if let Some(cb) = left_behind {
            for g in 0..G {
                // SAFETY: the caller's bounds.
                run[g] = _mm512_sub_ps(run[g], unsafe { _mm512_load_ps(cb.add(GROUP * g)) });
            }
        }
    }

    /// The window costs with the disparity indices from `n_valid` on set to infinity (`full`:
    /// the masks of all `nd`).
    #[target_feature(enable = "avx512f")]
    #[inline]
    fn valid<const G: usize>(run: &[__m512; G], full: &[u16; G], n_valid: usize, nd: usize) -> [__m512; G] {
        let inf = _mm512_set1_ps(f32::INFINITY);
        let mut cv = [inf; G];
        if n_valid == nd {
            for g in 0..G {
                cv[g] = if full[g] == u16::MAX {
                    run[g]
                } else {
                    _mm512_mask_mov_ps(inf, full[g], run[g])
                };
            }
        } else {
            for g in 0..G {
                cv[g] = _mm512_mask_mov_ps(inf, lane_mask(n_valid, g), run[g]);
            }
        }
        cv
    }

    /// The left winner of one pixel's costs: the minimum, the first lane holding it and the
    /// minimum over the lanes more than one away (`keep`'s masks); none where all are infinite.
    ///
    /// # Safety
    /// `keep` holds 16 `G` x `G` masks.
    #[target_feature(enable = "avx512f")]
    #[inline]
    unsafe fn left<const G: usize>(cv: &[__m512; G], keep: *const u16) -> Option<(f32, usize, f32)> {
        let m = hmin(tree_min(cv));
        let best = _mm512_cvtss_f32(m);
        if best >= f32::INFINITY {
            return None;
        }
        let mut bits = 0_u128;
        for g in 0..G {
            bits |= (_mm512_cmp_ps_mask::<_CMP_EQ_OQ>(cv[g], m) as u128) << (GROUP * g);
        }
        let bk = bits.trailing_zeros() as usize;
        let inf = _mm512_set1_ps(f32::INFINITY);
        let mut sv = [inf; G];
        for g in 0..G {
            // SAFETY: bk < 16 G and keep holds 16 G x G masks.
            sv[g] = _mm512_mask_mov_ps(inf, unsafe { *keep.add(bk * G + g) }, cv[g]);
        }
        Some((best, bk, _mm512_cvtss_f32(hmin(tree_min(&sv)))))
    }

    /// One pixel's step of the right winners' diagonal: shifted one lane across the groups,
    /// then the first minimum over increasing disparity against the costs `cv` (indices
    /// `kvec`).
    #[target_feature(enable = "avx512f")]
    #[inline]
    fn right<const G: usize>(
        cv: &[__m512; G],
        kvec: &[__m512; G],
        diag: &mut [__m512; G],
        diag_k: &mut [__m512; G],
    ) {
        let inf = _mm512_set1_ps(f32::INFINITY);
        let (mut prev, mut prev_k) = (inf, inf);
        for g in 0..G {
            let shifted = shift_in(diag[g], prev);
            let shifted_k = shift_in(diag_k[g], prev_k);
            prev = diag[g];
            prev_k = diag_k[g];
            let lt = _mm512_cmp_ps_mask::<_CMP_LT_OQ>(cv[g], shifted);
            diag[g] = _mm512_mask_mov_ps(shifted, lt, cv[g]);
            diag_k[g] = _mm512_mask_mov_ps(shifted_k, lt, kvec[g]);
        }
    }
}

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::{GROUP, RowWinners, Sweep, to_index};
    use std::arch::x86_64::*;

    /// Lane-wise absolute value.
    #[target_feature(enable = "avx2")]
    #[inline]
    fn abs(x: __m256) -> __m256 {
        _mm256_and_ps(x, _mm256_castsi256_ps(_mm256_set1_epi32(0x7fff_ffff)))
    }

    /// Minimum over the 8 lanes, in every lane.
    #[target_feature(enable = "avx2")]
    #[inline]
    fn hmin(x: __m256) -> __m256 {
        let x = _mm256_min_ps(x, _mm256_permute2f128_ps::<0x01>(x, x));
        let x = _mm256_min_ps(x, _mm256_permute_ps::<0b01_00_11_10>(x));
        _mm256_min_ps(x, _mm256_permute_ps::<0b10_11_00_01>(x))
    }

    /// Lane-wise minimum of the halves, pairwise.
    #[target_feature(enable = "avx2")]
    #[inline]
    fn tree_min<const H: usize>(v: &[__m256; H]) -> __m256 {
        let mut x = *v;
        let mut n = H;
        while n > 1 {
            let half = n / 2;
            for i in 0..half {
                x[i] = _mm256_min_ps(x[i], x[i + n - half]);
            }
            n -= half;
        }
        x[0]
    }

    /// [`Sweep::portable`] on AVX2 with `G` groups of 16 disparities, each as two 8-lane
    /// halves (`H = 2 G`); masks are vectors here, lane indices compared as floats. The same
    /// steps: [`columns`], [`window`], [`valid`], [`left`] and [`right`].
    ///
    /// # Safety
    /// The CPU must have AVX2.
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn sweep<const G: usize, const H: usize>(
        sweep: &mut Sweep,
        le: &[f32],
        ll: Option<&[f32]>,
        mut out: Option<&mut RowWinners>,
    ) {
        let (w, bx, md, nd) = (sweep.w, sweep.box_size, sweep.min_disparity, sweep.nd);
        // The bounds every unchecked access below relies on.
        assert!(H == 2 * G && sweep.groups == G && le.len() >= w && ll.is_none_or(|l| l.len() >= w));
        assert!(sweep.col.len() >= w * G);
        assert!(sweep.rev_enter.len() >= w + md + G * GROUP && sweep.rev_leave.len() >= w + md + G * GROUP);
        assert!(
            out.as_ref()
                .is_none_or(|o| o.best.len() >= w && o.best_k.len() >= w && o.second.len() >= w)
        );
        let a = bx / 2;
        let inf = _mm256_set1_ps(f32::INFINITY);
        let col = sweep.col.as_mut_ptr() as *mut f32;
        let (re, rl) = (sweep.rev_enter.as_ptr(), sweep.rev_leave.as_ptr());
        let iota = _mm256_setr_ps(0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0);
        let mut kvec = [iota; H];
        for (h, k) in kvec.iter_mut().enumerate() {
            *k = _mm256_add_ps(iota, _mm256_set1_ps((HALF * h) as f32));
        }
        let (last_h, last_j) = ((nd - 1) / HALF, (nd - 1) % HALF);
        let mut run = [_mm256_setzero_ps(); H];
        let mut diag = [inf; H];
        let mut diag_k = [inf; H];
        let mut lanes_out = [[0.0_f32; HALF]; H];
        for t in 0..w {
            let base = w - 1 - t + md;
            // SAFETY: t < w, so ct + 16 G stays in col, and base + 16 G <= w + md + 16 G - 1
            // in the padded rows (asserted above).
            let ct = unsafe { col.add(t * G * GROUP) };
            let entering = (_mm256_set1_ps(unsafe { *le.get_unchecked(t) }), unsafe {
                re.add(base)
            });
            let leaving = ll.map(|ll| {
                (_mm256_set1_ps(unsafe { *ll.get_unchecked(t) }), unsafe {
                    rl.add(base)
                })
            });
            // SAFETY: as above.
            let cs = unsafe { columns::<H>(ct, entering, leaving) };
            let Some(out) = out.as_deref_mut() else { continue };
            // SAFETY: t - bx < w.
            let left_behind = if t >= bx {
                Some(unsafe { col.add((t - bx) * G * GROUP) } as *const f32)
            } else {
                None
            };
            // SAFETY: as above.
            unsafe { window::<H>(&mut run, &cs, left_behind) };
            if t + 1 < bx {
                continue;
            }
            let v = t - a;
            let n_valid = (v + 1).saturating_sub(a + md).min(nd);
            let cv = valid::<H>(&run, &kvec, n_valid, nd);
            // Left winner: the first lane holding the minimum, then the minimum over the lanes
            // more than one away from it.
            if let Some((best, bk, second)) = left::<H>(&cv, &kvec) {
                // SAFETY: v < w and the row buffers hold w entries (asserted above).
                unsafe {
                    *out.best.get_unchecked_mut(v) = best;
                    *out.best_k.get_unchecked_mut(v) = bk as u32;
                    *out.second.get_unchecked_mut(v) = second;
                }
            }
            right::<H>(&cv, &kvec, &mut diag, &mut diag_k);
            if let Some(vr) = v.checked_sub(md + nd - 1) {
                // SAFETY: a local array of 8 floats.
                unsafe { _mm256_storeu_ps(lanes_out[0].as_mut_ptr(), diag_k[last_h]) };
                out.right_k[vr] = to_index(lanes_out[0][last_j]);
            }
        }
        if let Some(out) = out {
            for h in 0..H {
                // SAFETY: local arrays of 8 floats.
                unsafe { _mm256_storeu_ps(lanes_out[h].as_mut_ptr(), diag_k[h]) };
            }
            // Right pixels still in the diagonal after the last pixel w - 1 - a.
            for k in 0..nd - 1 {
                if let Some(vr) = (w - 1 - a).checked_sub(md + k) {
                    out.right_k[vr] = to_index(lanes_out[k / HALF][k % HALF]);
                }
            }
        }
    }

    /// Lanes per half.
    const HALF: usize = 8;

    /// One column's sums: the `H` halves at `ct` add `|x - rev[8 h ..]|` of the entering row's
    /// pixel (broadcast) and its reversed right row from the column's base, and subtract the
    /// same of the leaving row's (if any); the new sums are returned too.
    ///
    /// # Safety
    /// `ct` holds 8 `H` floats, 32-byte aligned, and each `rev` pointer 8 `H` readable floats.
    #[target_feature(enable = "avx2")]
    #[inline]
    unsafe fn columns<const H: usize>(
        ct: *mut f32,
        entering: (__m256, *const f32),
        leaving: Option<(__m256, *const f32)>,
    ) -> [__m256; H] {
        let (xe, re) = entering;
        let mut cs = [_mm256_set1_ps(f32::INFINITY); H];
        match leaving {
            Some((xl, rl)) => {
                for h in 0..H {
                    // SAFETY: the caller's bounds.
                    unsafe {
                        let e = abs(_mm256_sub_ps(xe, _mm256_loadu_ps(re.add(HALF * h))));
                        let l = abs(_mm256_sub_ps(xl, _mm256_loadu_ps(rl.add(HALF * h))));
                        let c = _mm256_add_ps(_mm256_load_ps(ct.add(HALF * h)), _mm256_sub_ps(e, l));
                        _mm256_store_ps(ct.add(HALF * h), c);
                        cs[h] = c;
                    }
                }
            }
            None => {
                for h in 0..H {
                    // SAFETY: the caller's bounds.
                    unsafe {
                        let e = abs(_mm256_sub_ps(xe, _mm256_loadu_ps(re.add(HALF * h))));
                        let c = _mm256_add_ps(_mm256_load_ps(ct.add(HALF * h)), e);
                        _mm256_store_ps(ct.add(HALF * h), c);
                        cs[h] = c;
                    }
                }
            }
        }
        cs
    }

    /// The running sum along the row: `run` takes the entered column's sums `cs` and drops
    /// the column `box_size` back (`left_behind`, once there is one).
    ///
    /// # Safety
    /// `left_behind` holds 8 `H` floats, 32-byte aligned.
    #[target_feature(enable = "avx2")]
    #[inline]
    unsafe fn window<const H: usize>(
        run: &mut [__m256; H],
        cs: &[__m256; H],
        left_behind: Option<*const f32>,
    ) {
        for h in 0..H {
            run[h] = _mm256_add_ps(run[h], cs[h]);
        }
        if let Some(cb) = left_behind {
            for h in 0..H {
                // SAFETY: the caller's bounds.
                run[h] = _mm256_sub_ps(run[h], unsafe { _mm256_load_ps(cb.add(HALF * h)) });
            }
        }
    }

    /// The window costs with the disparity indices from `n_valid` on (compared as floats with
    /// the lane indices `kvec`) set to infinity.
    #[target_feature(enable = "avx2")]
    #[inline]
    fn valid<const H: usize>(
        run: &[__m256; H],
        kvec: &[__m256; H],
        n_valid: usize,
        nd: usize,
    ) -> [__m256; H] {
        let inf = _mm256_set1_ps(f32::INFINITY);
        let mut cv = [inf; H];
        if n_valid == nd {
            let nd_v = _mm256_set1_ps(nd as f32);
            for h in 0..H {
                cv[h] = if HALF * (h + 1) <= nd {
                    run[h]
                } else {
                    _mm256_blendv_ps(inf, run[h], _mm256_cmp_ps::<_CMP_LT_OQ>(kvec[h], nd_v))
                };
            }
        } else {
            let n_v = _mm256_set1_ps(n_valid as f32);
            for h in 0..H {
                cv[h] = _mm256_blendv_ps(inf, run[h], _mm256_cmp_ps::<_CMP_LT_OQ>(kvec[h], n_v));
            }
        }
        cv
    }

    /// The left winner of one pixel's costs: the minimum, the first lane holding it and the
    /// minimum over the lanes more than one away (lane indices `kvec`); none where all are
    /// infinite.
    #[target_feature(enable = "avx2")]
    #[inline]
    fn left<const H: usize>(cv: &[__m256; H], kvec: &[__m256; H]) -> Option<(f32, usize, f32)> {
        let m = hmin(tree_min(cv));
        let best = _mm256_cvtss_f32(m);
        if best >= f32::INFINITY {
            return None;
        }
        let mut bits = 0_u128;
        for h in 0..H {
            let eq = _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_EQ_OQ>(cv[h], m)) as u32;
            bits |= (eq as u128) << (HALF * h);
        }
        let bk = bits.trailing_zeros() as usize;
        let bkv = _mm256_set1_ps(bk as f32);
        let (inf, one) = (_mm256_set1_ps(f32::INFINITY), _mm256_set1_ps(1.0));
        let mut sv = [inf; H];
        for h in 0..H {
            let far = _mm256_cmp_ps::<_CMP_GT_OQ>(abs(_mm256_sub_ps(kvec[h], bkv)), one);
            sv[h] = _mm256_blendv_ps(inf, cv[h], far);
        }
        Some((best, bk, _mm256_cvtss_f32(hmin(tree_min(&sv)))))
    }

    /// One pixel's step of the right winners' diagonal: every half rotated one lane up, lane 0
    /// taken from the previous half's lane 7, then the first minimum over increasing disparity
    /// against the costs `cv` (indices `kvec`).
    #[target_feature(enable = "avx2")]
    #[inline]
    fn right<const H: usize>(
        cv: &[__m256; H],
        kvec: &[__m256; H],
        diag: &mut [__m256; H],
        diag_k: &mut [__m256; H],
    ) {
        let inf = _mm256_set1_ps(f32::INFINITY);
        // Rotation one lane up: lane 0 takes lane 7.
        let rot = _mm256_setr_epi32(7, 0, 1, 2, 3, 4, 5, 6);
        let (mut prev, mut prev_k) = (inf, inf);
        for h in 0..H {
            let (r, rk) = (
                _mm256_permutevar8x32_ps(diag[h], rot),
                _mm256_permutevar8x32_ps(diag_k[h], rot),
            );
            let shifted = _mm256_blend_ps::<0b0000_0001>(r, prev);
            let shifted_k = _mm256_blend_ps::<0b0000_0001>(rk, prev_k);
            (prev, prev_k) = (r, rk);
            let lt = _mm256_cmp_ps::<_CMP_LT_OQ>(cv[h], shifted);
            diag[h] = _mm256_blendv_ps(shifted, cv[h], lt);
            diag_k[h] = _mm256_blendv_ps(shifted_k, kvec[h], lt);
        }
    }
}
