//! The mean shift iteration shared by StereoMeanShift, StereoWMeanST, StereoWMeanWv and the
//! row-based mean shift filter.

use crate::Image;
use crate::simd::Backend;
use rayon::prelude::*;

/// Passes of the seed's mean shift filters: "iterating to a final value using 10 passes"
/// (appendix C, StereoMeanShift and StereoWMeanST).
pub const MEAN_SHIFT_PASSES: usize = 10;

/// Spatial mean shift (appendix C, StereoMeanShift): for each pixel, starting from its own
/// value `y_0 = L(u, v)`, `passes` times
///
/// `y_n = sum_W L(u2, v2) k(y_(n-1) - L(u2, v2)) G(u2, v2)^(1/p) / sum_W k(..) G(..)^(1/p)`
///
/// with the range kernel `k(x) = exp(-0.5 (x / h)^2)` (`h` = colour closeness strength) and,
/// when `spatial_weight` is true, the spatial closeness `G = exp(-0.5 r^2 / a^2)` (`r` the
/// distance to the centre, `a = (box - 1) / 2`) raised to `1 / p`; otherwise `G = 1`. The
/// window is `rows` x `cols` (odd), clipped to the image. (The seed prints `L(u, v)` in the
/// numerator; the neighbour's value `L(u2, v2)` is the mean shift it cites.)
///
/// This is [`mean_shift_stack`] with one frame of temporal weight 1.
pub fn mean_shift_image(
    image: &Image<f32>,
    rows: usize,
    cols: usize,
    h: f64,
    spatial_weight: bool,
    power: f64,
    passes: usize,
) -> Image<f32> {
    mean_shift_stack(&[image], &[1.0], rows, cols, h, spatial_weight, power, passes)
}

/// Spatio-temporal mean shift (appendix C, StereoWMeanST, the Top / Bottom formula): as
/// [`mean_shift_image`], with the sums also running over the frames `f_N` of `frames` (oldest
/// first, the current frame last), each neighbour weighted by `temporal[f_N]` (the seed's
/// `G_T(f_N)^(1/p_T)`, supplied by the caller):
///
/// `y_n = sum_fN sum_W L(u2, v2, f_N) k(y_(n-1) - L(u2, v2, f_N)) G_W^(1/p) G_T(f_N)^(1/p_T) / Bottom`
///
/// starting from the current frame's value `y_0 = L(u, v, f)`. A pixel whose value no longer
/// changes stops early (further passes would return the same value); one whose weights all
/// vanish keeps its last value.
///
/// Panics when `frames` is empty, when `temporal` has not one weight per frame, or when the
/// frames differ in size (callers check with [`super::super::current`]).
#[allow(clippy::too_many_arguments)]
pub fn mean_shift_stack(
    frames: &[&Image<f32>],
    temporal: &[f64],
    rows: usize,
    cols: usize,
    h: f64,
    spatial_weight: bool,
    power: f64,
    passes: usize,
) -> Image<f32> {
    let current = *frames.last().expect("mean_shift_stack needs at least one frame");
    assert_eq!(temporal.len(), frames.len(), "one temporal weight per frame");
    let (w, ht) = (current.width(), current.height());
    assert!(
        frames.iter().all(|f| f.width() == w && f.height() == ht),
        "frames differ in size"
    );
    let (ar, ac) = ((rows / 2) as isize, (cols / 2) as isize);
    let a2 = (ar.max(ac).max(1) as f64).powi(2);
    // Spatial weights of the window, row-major (`cols` per row).
    let spatial: Vec<f64> = (-ar..=ar)
        .flat_map(|du| (-ac..=ac).map(move |dv| (du, dv)))
        .map(|(du, dv)| {
            if spatial_weight {
                (-0.5 * (du * du + dv * dv) as f64 / a2).exp().powf(1.0 / power)
            } else {
                1.0
            }
        })
        .collect();
    let row_len = (2 * ac + 1) as usize;
    let inv_h2 = 0.5 / (h * h);
    let shift = Shift {
        frames,
        temporal,
        spatial: &spatial,
        row_len,
        ar,
        ac,
        inv_h2,
        passes,
    };
    let backend = Backend::best();
    let mut out = Image::filled(w, ht, 0.0_f32);
    out.as_mut_slice()
        .par_chunks_mut(w)
        .enumerate()
        .for_each(|(u, row)| shift.row_on(backend, u, row));
    out
}

/// The fixed inputs of one [`mean_shift_stack`] call.
struct Shift<'a> {
    frames: &'a [&'a Image<f32>],
    temporal: &'a [f64],
    spatial: &'a [f64],
    row_len: usize,
    ar: isize,
    ac: isize,
    inv_h2: f64,
    passes: usize,
}

impl Shift<'_> {
    /// [`Shift::row`] on the given backend (identical results on all).
    fn row_on(&self, backend: Backend, u: usize, row: &mut [f32]) {
        match backend {
            // SAFETY: Backend values other than Portable are only made on CPUs with their
            // features.
            #[cfg(target_arch = "x86_64")]
            Backend::Avx512 => unsafe { self.row_avx512(u, row) },
            #[cfg(target_arch = "x86_64")]
            Backend::Avx2 => unsafe { self.row_avx2(u, row) },
            _ => self.row(u, row),
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,avx512f,avx512vl")]
    fn row_avx512(&self, u: usize, row: &mut [f32]) {
        self.row(u, row)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn row_avx2(&self, u: usize, row: &mut [f32]) {
        self.row(u, row)
    }

    /// Output row `u`: pixels whose window fits horizontally [`LANES`] at a time (one pixel
    /// per lane, the same operations as [`Shift::pixel`]), the others one by one.
    #[inline(always)]
    fn row(&self, u: usize, row: &mut [f32]) {
        let w = row.len();
        let ac = self.ac as usize;
        // Interior pixels: ac <= v and v + ac < w.
        let (first, end) = (ac.min(w), w.saturating_sub(ac).max(ac.min(w)));
        let mut v = first;
        while v + LANES <= end {
            if let Ok(out) = <&mut [f32; LANES]>::try_from(&mut row[v..v + LANES]) {
                self.lanes(u, v, out);
            }
            v += LANES;
        }
        for (x, o) in row.iter_mut().enumerate() {
            if x < first || x >= v {
                *o = self.pixel(u, x);
            }
        }
    }

    /// The rows `u0..u1` of the window of row `u` (clipped to the image).
    #[inline(always)]
    fn window_rows(&self, u: usize) -> (usize, usize) {
        let ht = self.frames[0].height() as isize;
        let ui = u as isize;
        (
            (ui - self.ar).max(0) as usize,
            (ui + self.ar + 1).min(ht) as usize,
        )
    }

    /// One output pixel: starting from `y_0 = L(u, v)`, each pass sums over the frames, then
    /// the window's rows, then its columns (clipped to the image), in that order.
    #[inline(always)]
    fn pixel(&self, u: usize, v: usize) -> f32 {
        let current = self.frames[self.frames.len() - 1];
        let w = current.width() as isize;
        let (ar, ac) = (self.ar, self.ac);
        let (u0, u1) = self.window_rows(u);
        let vi = v as isize;
        let (v0, v1) = ((vi - ac).max(0) as usize, (vi + ac + 1).min(w) as usize);
        // Offset of column v0 in a row of the spatial weights.
        let g0 = (v0 as isize - vi + ac) as usize;
        let mut y = f64::from(current.get(u, v));
        for _ in 0..self.passes {
            let (mut num, mut den) = (0.0_f64, 0.0_f64);
            for (frame, &gt) in self.frames.iter().zip(self.temporal) {
                for uu in u0..u1 {
                    let gr = (uu as isize - u as isize + ar) as usize * self.row_len + g0;
                    let src = &frame.row(uu)[v0..v1];
                    for (&x, &g) in src.iter().zip(&self.spatial[gr..gr + (v1 - v0)]) {
                        let x = f64::from(x);
                        let d = y - x;
                        let weight = exp_neg(-d * d * self.inv_h2) * g * gt;
                        num += weight * x;
                        den += weight;
                    }
                }
            }
            if den <= 0.0 {
                break;
            }
            let next = num / den;
            if next == y {
                break;
            }
            y = next;
        }
        y as f32
    }

    /// [`Shift::pixel`] for the [`LANES`] pixels `v..v + LANES` of row `u`, whose windows fit
    /// horizontally: each lane follows its own pixel's passes exactly (a lane that has stopped
    /// would only recompute its own value), and the loop ends when every lane has stopped.
    #[inline(always)]
    fn lanes(&self, u: usize, v: usize, out: &mut [f32; LANES]) {
        let current = self.frames[self.frames.len() - 1];
        let ar = self.ar;
        let (u0, u1) = self.window_rows(u);
        let cols = 2 * self.ac as usize + 1;
        let v0 = v - self.ac as usize;
        let mut y: [f64; LANES] = std::array::from_fn(|j| f64::from(current.get(u, v + j)));
        for _ in 0..self.passes {
            let (mut num, mut den) = ([0.0_f64; LANES], [0.0_f64; LANES]);
            for (frame, &gt) in self.frames.iter().zip(self.temporal) {
                for uu in u0..u1 {
                    let gr = (uu as isize - u as isize + ar) as usize * self.row_len;
                    let src = frame.row(uu);
                    for dv in 0..cols {
                        let g = self.spatial[gr + dv];
                        let Some(xs) = src[v0 + dv..].first_chunk::<LANES>() else {
                            continue;
                        };
                        for j in 0..LANES {
                            let x = f64::from(xs[j]);
                            let d = y[j] - x;
                            let weight = exp_neg(-d * d * self.inv_h2) * g * gt;
                            num[j] += weight * x;
                            den[j] += weight;
                        }
                    }
                }
            }
            let mut moving = false;
            for j in 0..LANES {
                let next = if den[j] <= 0.0 { y[j] } else { num[j] / den[j] };
                moving |= next != y[j];
                y[j] = next;
            }
            if !moving {
                break;
            }
        }
        for j in 0..LANES {
            out[j] = y[j] as f32;
        }
    }
}

/// Pixels computed side by side by [`Shift::lanes`].
const LANES: usize = 8;

/// `1 / n!` for `n = 0..=13`.
const INV_FACTORIALS: [f64; 14] = {
    let mut c = [1.0_f64; 14];
    let mut n = 1;
    while n < 14 {
        c[n] = c[n - 1] / n as f64;
        n += 1;
    }
    c
};

/// `e^x` for `x <= 0`, in plain arithmetic the compiler vectorises: `x = k ln 2 + r` (Cody and
/// Waite's two-part ln 2, `k` rounded to nearest by the 1.5 * 2^52 trick, `|r| <= ln 2 / 2`),
/// `e^r` by its Taylor polynomial of degree 13 (truncation below 2e-17 relative, Horner), times
/// `2^k` built from its exponent bits. Within 2 ulp of `f64::exp` (tested); results below
/// `e^-708` (subnormal in f64) are flushed to 0, far beneath any weight that counts next to
/// the centre pixel's.
#[inline(always)]
pub(crate) fn exp_neg(x: f64) -> f64 {
    const MAGIC: f64 = 6_755_399_441_055_744.0; // 1.5 * 2^52
    const LOG2E: f64 = std::f64::consts::LOG2_E;
    // fdlibm's split of ln 2, as published (more digits than an f64 holds).
    #[allow(clippy::excessive_precision)]
    const LN2_HI: f64 = 6.931_471_803_691_238_2e-1;
    const LN2_LO: f64 = 1.908_214_929_270_587_7e-10;
    let xc = if x > -708.0 { x } else { -708.0 };
    let shifted = xc * LOG2E + MAGIC;
    let kf = shifted - MAGIC;
    // k from the low bits of the shifted sum (two's complement, |k| < 1100).
    let k = (shifted.to_bits() as i64).wrapping_sub(MAGIC.to_bits() as i64);
    let r = (xc - kf * LN2_HI) - kf * LN2_LO;
    let mut p = INV_FACTORIALS[13];
    for &c in INV_FACTORIALS[..13].iter().rev() {
        p = p * r + c;
    }
    let scale = f64::from_bits((k.wrapping_add(1023) as u64) << 52);
    if x > -708.0 { p * scale } else { 0.0 }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Property: the lane-parallel interior pixels equal the pixel-by-pixel evaluation bit
    /// for bit (several frames, a non-square window, spatial weight on and off, passes that
    /// stop at different times per pixel).
    #[test]
    fn lanes_equal_pixel_by_pixel() {
        let (w, h) = (45, 23);
        let frames: Vec<Image<f32>> = (0..3)
            .map(|k| {
                Image::from_vec(
                    w,
                    h,
                    (0..w * h)
                        .map(|i| ((i * 37 + k * 11) % 29) as f32 * 1.7 + ((i as f32) * 0.1).sin())
                        .collect(),
                )
                .unwrap()
            })
            .collect();
        let refs: Vec<&Image<f32>> = frames.iter().collect();
        let temporal = [0.5, 0.8, 1.0];
        for (rows, cols, spatial_weight, hh) in [(5, 7, true, 6.0), (3, 3, false, 2.0), (1, 9, true, 20.0)] {
            let out = mean_shift_stack(&refs, &temporal, rows, cols, hh, spatial_weight, 2.0, 10);
            let (ar, ac) = ((rows / 2) as isize, (cols / 2) as isize);
            let a2 = (ar.max(ac).max(1) as f64).powi(2);
            let spatial: Vec<f64> = (-ar..=ar)
                .flat_map(|du| (-ac..=ac).map(move |dv| (du, dv)))
                .map(|(du, dv)| {
                    if spatial_weight {
                        (-0.5 * (du * du + dv * dv) as f64 / a2).exp().powf(0.5)
                    } else {
                        1.0
                    }
                })
                .collect();
            let shift = Shift {
                frames: &refs,
                temporal: &temporal,
                spatial: &spatial,
                row_len: cols,
                ar,
                ac,
                inv_h2: 0.5 / (hh * hh),
                passes: 10,
            };
            for u in 0..h {
                for v in 0..w {
                    assert_eq!(
                        out.get(u, v).to_bits(),
                        shift.pixel(u, v).to_bits(),
                        "({u}, {v}) window {rows}x{cols}"
                    );
                }
            }
        }
    }

    /// Property: `exp_neg` is within 2 ulp of `f64::exp` from 0 down to -708 (a dense sweep),
    /// and 0 from there down.
    #[test]
    fn exp_neg_matches_std_exp() {
        let mut worst = 0.0_f64;
        for i in 0..=2_000_000 {
            let x = -707.99 * (i as f64 / 2_000_000.0).powi(2);
            let (got, want) = (exp_neg(x), x.exp());
            let ulp = (want.to_bits() as i64 - got.to_bits() as i64).abs() as f64;
            worst = worst.max(ulp);
        }
        assert!(worst <= 2.0, "worst {worst} ulp");
        assert_eq!(exp_neg(0.0), 1.0);
        assert_eq!(exp_neg(-708.0), 0.0);
        assert_eq!(exp_neg(-1000.0), 0.0);
        assert_eq!(exp_neg(f64::NEG_INFINITY), 0.0);
    }

    /// Property: constants stay; a step far larger than h is kept (edge-preserving).
    #[test]
    fn mean_shift_keeps_constants_and_large_steps() {
        let flat = Image::filled(9, 7, 42.0_f32);
        assert_eq!(mean_shift_image(&flat, 5, 5, 8.0, true, 2.0, 10), flat);
        let mut step = Image::filled(10, 6, 0.0_f32);
        for u in 0..6 {
            for v in 5..10 {
                step.set(u, v, 1000.0);
            }
        }
        let out = mean_shift_image(&step, 5, 5, 8.0, false, 1.0, 10);
        assert!(out.get(3, 4).abs() < 1e-3 && (out.get(3, 5) - 1000.0).abs() < 1e-3);
    }

    /// Property: one pass equals the formula evaluated by hand-written brute force (bounds
    /// checked per neighbour, spatial and temporal weights applied), borders included.
    #[test]
    fn one_pass_equals_the_formula() {
        let a = Image::from_vec(
            4,
            3,
            vec![1.0, 5.0, 2.0, 8.0, 3.0, 9.0, 4.0, 7.0, 6.0, 0.0, 2.0, 5.0],
        )
        .unwrap();
        let b = a.map(|x| 10.0 - x);
        let (h, p, temporal) = (3.0_f64, 2.0_f64, [0.25_f64, 1.0]);
        let out = mean_shift_stack(&[&a, &b], &temporal, 3, 3, h, true, p, 1);
        for u in 0..3isize {
            for v in 0..4isize {
                let y = f64::from(b.get(u as usize, v as usize));
                let (mut num, mut den) = (0.0, 0.0);
                for (f, gt) in [&a, &b].iter().zip(temporal) {
                    for du in -1..=1isize {
                        for dv in -1..=1isize {
                            let (uu, vv) = (u + du, v + dv);
                            if uu < 0 || vv < 0 || uu >= 3 || vv >= 4 {
                                continue;
                            }
                            let x = f64::from(f.get(uu as usize, vv as usize));
                            let g = (-0.5 * (du * du + dv * dv) as f64).exp().powf(1.0 / p);
                            let wgt = (-0.5 * ((y - x) / h).powi(2)).exp() * g * gt;
                            num += wgt * x;
                            den += wgt;
                        }
                    }
                }
                let got = f64::from(out.get(u as usize, v as usize));
                assert!(
                    (got - num / den).abs() < 1e-4,
                    "({u}, {v}): {got} vs {}",
                    num / den
                );
            }
        }
    }

    /// Property: the stack with one frame of weight 1 is the spatial mean shift, and a zero
    /// temporal weight removes a frame from the sums.
    #[test]
    fn stack_reduces_to_spatial() {
        let img = Image::from_vec(5, 4, (0..20).map(|k| ((k * 7) % 13) as f32).collect()).unwrap();
        let other = Image::filled(5, 4, 100.0_f32);
        let spatial = mean_shift_image(&img, 3, 3, 4.0, true, 1.0, 10);
        assert_eq!(
            mean_shift_stack(&[&other, &img], &[0.0, 1.0], 3, 3, 4.0, true, 1.0, 10),
            spatial
        );
        assert_ne!(
            mean_shift_stack(&[&other, &img], &[1.0, 1.0], 3, 3, 1e6, true, 1.0, 10),
            spatial
        );
    }
}
