//! Sobel gradient magnitude.

use crate::Image;
use rayon::prelude::*;

/// The gradient magnitude `sqrt(Gx^2 + Gy^2)` of the horizontal and vertical 3x3 Sobel
/// operators (section 3.5.1.1.1), edges replicated at the border.
///
/// ```
/// use pipeline::{Image, stereo::sobel_magnitude};
/// let mut img = Image::filled(6, 4, 0.0_f32);
/// for u in 0..4 { for v in 3..6 { img.set(u, v, 10.0); } }
/// let g = sobel_magnitude(&img);
/// assert_eq!(g.get(1, 0), 0.0);
/// assert_eq!(g.get(1, 2), 40.0); // |Gx| = 4 x 10 next to the step
/// ```
pub fn sobel_magnitude(image: &Image<f32>) -> Image<f32> {
    let (w, h) = (image.width(), image.height());
    let mut out = Image::filled(w, h, 0.0_f32);
    if w == 0 || h == 0 {
        return out;
    }
    out.as_mut_slice()
        .par_chunks_mut(w)
        .enumerate()
        .for_each(|(u, row)| {
            let up = image.row(u.saturating_sub(1));
            let mid = image.row(u);
            let down = image.row((u + 1).min(h - 1));
            for (v, o) in row.iter_mut().enumerate() {
                let (l, r) = (v.saturating_sub(1), (v + 1).min(w - 1));
                let gx = (up[r] + 2.0 * mid[r] + down[r]) - (up[l] + 2.0 * mid[l] + down[l]);
                let gy = (down[l] + 2.0 * down[v] + down[r]) - (up[l] + 2.0 * up[v] + up[r]);
                *o = (gx * gx + gy * gy).sqrt();
            }
        });
    out
}
