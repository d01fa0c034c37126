//! The Hough transform for circles on the gradient magnitude (section 3.5.2, figure 41).

use crate::{Image, PipelineError};

/// The horizontal and vertical Sobel gradients (edges replicated).
pub fn sobel_gradients(image: &Image<f32>) -> (Image<f32>, Image<f32>) {
    let (w, h) = (image.width(), image.height());
    let mut gx = Image::filled(w, h, 0.0_f32);
    let mut gy = Image::filled(w, h, 0.0_f32);
    for u in 0..h {
        let (up, mid, down) = (
            image.row(u.saturating_sub(1)),
            image.row(u),
            image.row((u + 1).min(h - 1)),
        );
        for v in 0..w {
            let (l, r) = (v.saturating_sub(1), (v + 1).min(w - 1));
            gx.set(
                u,
                v,
                (up[r] + 2.0 * mid[r] + down[r]) - (up[l] + 2.0 * mid[l] + down[l]),
            );
            gy.set(
                u,
                v,
                (down[l] + 2.0 * down[v] + down[r]) - (up[l] + 2.0 * up[v] + up[r]),
            );
        }
    }
    (gx, gy)
}

/// The largest accumulator value of the circle Hough transform at each radius of `radii`
/// (pixels): every pixel votes, with its gradient magnitude as weight, for the two candidate
/// centres one radius away along its gradient direction (both signs, so bright and dark
/// circles count), splatting bilinearly. A sharp circle gives a sharp peak at its radius;
/// smoothing widens it (section 3.5.2). Pixels whose gradient is below 1% of the image's
/// largest do not vote.
///
/// ```
/// use pipeline::{Image, feature::hough_circle_profile};
/// let mut img = Image::filled(64, 64, 0.0_f32);
/// for u in 0..64 { for v in 0..64 {
///     let r = (((u as f64 - 32.0).powi(2) + (v as f64 - 32.0).powi(2)) as f64).sqrt();
///     if r < 12.0 { img.set(u, v, 100.0); }
/// } }
/// let profile = hough_circle_profile(&img, &(4..=20).collect::<Vec<_>>()).unwrap();
/// let best = profile.iter().max_by(|a, b| a.1.total_cmp(&b.1)).unwrap();
/// assert!((best.0 as i32 - 12).abs() <= 1);
/// ```
pub fn hough_circle_profile(image: &Image<f32>, radii: &[usize]) -> Result<Vec<(usize, f64)>, PipelineError> {
    if radii.is_empty() || radii.contains(&0) {
        return Err(PipelineError::invalid(
            "radii",
            format!("{radii:?}"),
            "must be positive and not empty",
        ));
    }
    let (w, h) = (image.width(), image.height());
    let (gx, gy) = sobel_gradients(image);
    let mag: Vec<f32> = gx
        .as_slice()
        .iter()
        .zip(gy.as_slice())
        .map(|(a, b)| (a * a + b * b).sqrt())
        .collect();
    let max = mag.iter().copied().fold(0.0_f32, f32::max);
    let floor = 0.01 * max;
    let mut acc = vec![0.0_f64; w * h];
    let mut profile = Vec::with_capacity(radii.len());
    for &r in radii {
        acc.iter_mut().for_each(|a| *a = 0.0);
        for u in 0..h {
            for v in 0..w {
                let m = mag[u * w + v];
                if m <= floor || m == 0.0 {
                    continue;
                }
                let (dx, dy) = (gx.get(u, v) / m, gy.get(u, v) / m);
                for sign in [-1.0_f32, 1.0] {
                    let cu = u as f32 + sign * r as f32 * dy;
                    let cv = v as f32 + sign * r as f32 * dx;
                    let (u0, v0) = (cu.floor(), cv.floor());
                    let (fu, fv) = (f64::from(cu - u0), f64::from(cv - v0));
                    for (du, dv, wt) in [
                        (0, 0, (1.0 - fu) * (1.0 - fv)),
                        (0, 1, (1.0 - fu) * fv),
                        (1, 0, fu * (1.0 - fv)),
                        (1, 1, fu * fv),
                    ] {
                        let (uu, vv) = (u0 as isize + du, v0 as isize + dv);
                        if uu >= 0 && vv >= 0 && (uu as usize) < h && (vv as usize) < w {
                            acc[uu as usize * w + vv as usize] += wt * f64::from(m);
                        }
                    }
                }
            }
        }
        profile.push((r, acc.iter().copied().fold(0.0, f64::max)));
    }
    Ok(profile)
}
