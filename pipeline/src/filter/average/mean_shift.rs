//! The mean shift iteration shared by StereoMeanShift, StereoWMeanST (spatial part),
//! StereoWMeanWv and the row-based mean shift filter.

use crate::Image;
use rayon::prelude::*;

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
pub fn mean_shift_image(
    image: &Image<f32>,
    rows: usize,
    cols: usize,
    h: f64,
    spatial_weight: bool,
    power: f64,
    passes: usize,
) -> Image<f32> {
    let (w, ht) = (image.width(), image.height());
    let (ar, ac) = ((rows / 2) as isize, (cols / 2) as isize);
    let a2 = (ar.max(ac).max(1) as f64).powi(2);
    // Spatial weights of the window, row-major.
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
    let inv_h2 = 0.5 / (h * h);
    let mut out = Image::filled(w, ht, 0.0_f32);
    out.as_mut_slice().par_chunks_mut(w).enumerate().for_each(|(u, row)| {
        for (v, o) in row.iter_mut().enumerate() {
            let mut y = f64::from(image.get(u, v));
            for _ in 0..passes {
                let (mut num, mut den) = (0.0, 0.0);
                let mut k = 0;
                for du in -ar..=ar {
                    for dv in -ac..=ac {
                        let (uu, vv) = (u as isize + du, v as isize + dv);
                        let g = spatial[k];
                        k += 1;
                        if uu < 0 || vv < 0 || uu >= ht as isize || vv >= w as isize {
                            continue;
                        }
                        let x = f64::from(image.get(uu as usize, vv as usize));
                        let d = y - x;
                        let weight = (-d * d * inv_h2).exp() * g;
                        num += weight * x;
                        den += weight;
                    }
                }
                if den > 0.0 {
                    y = num / den;
                }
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
}
