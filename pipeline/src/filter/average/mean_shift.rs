//! The mean shift iteration shared by StereoMeanShift, StereoWMeanST, StereoWMeanWv and the
//! row-based mean shift filter.

use crate::Image;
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
    let mut out = Image::filled(w, ht, 0.0_f32);
    out.as_mut_slice()
        .par_chunks_mut(w)
        .enumerate()
        .for_each(|(u, row)| {
            let ui = u as isize;
            let (u0, u1) = ((ui - ar).max(0) as usize, (ui + ar + 1).min(ht as isize) as usize);
            for (v, o) in row.iter_mut().enumerate() {
                let vi = v as isize;
                let (v0, v1) = ((vi - ac).max(0) as usize, (vi + ac + 1).min(w as isize) as usize);
                // Offset of column v0 in a row of the spatial weights.
                let g0 = (v0 as isize - vi + ac) as usize;
                let mut y = f64::from(current.get(u, v));
                for _ in 0..passes {
                    let (mut num, mut den) = (0.0, 0.0);
                    for (frame, &gt) in frames.iter().zip(temporal) {
                        for uu in u0..u1 {
                            let gr = (uu as isize - ui + ar) as usize * row_len + g0;
                            let src = &frame.row(uu)[v0..v1];
                            for (&x, &g) in src.iter().zip(&spatial[gr..gr + (v1 - v0)]) {
                                let x = f64::from(x);
                                let d = y - x;
                                let weight = (-d * d * inv_h2).exp() * g * gt;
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
                *o = y as f32;
            }
        });
    out
}

#[cfg(test)]
mod tests {
    use super::*;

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
