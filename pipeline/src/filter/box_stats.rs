//! Local window statistics by running sums (summed-area tables): cost independent of the
//! window size.

use crate::Image;

/// A summed-area table of an image and of its squares (f64).
#[derive(Clone, Debug)]
pub struct SummedArea {
    width: usize,
    height: usize,
    sum: Vec<f64>,
    sum_sq: Vec<f64>,
}

impl SummedArea {
    /// Builds the tables: `sum[(u + 1) (w + 1) + v + 1]` is the sum over rows `< u + 1`,
    /// columns `< v + 1`.
    pub fn new(image: &Image<f32>) -> Self {
        let (w, h) = (image.width(), image.height());
        let mut sum = vec![0.0; (w + 1) * (h + 1)];
        let mut sum_sq = vec![0.0; (w + 1) * (h + 1)];
        for u in 0..h {
            let (mut row, mut row_sq) = (0.0, 0.0);
            let src = image.row(u);
            for v in 0..w {
                let x = f64::from(src[v]);
                row += x;
                row_sq += x * x;
                let i = (u + 1) * (w + 1) + v + 1;
                sum[i] = sum[i - (w + 1)] + row;
                sum_sq[i] = sum_sq[i - (w + 1)] + row_sq;
            }
        }
        Self {
            width: w,
            height: h,
            sum,
            sum_sq,
        }
    }

    /// Sum and sum of squares over rows `u0..u1`, columns `v0..v1` (half-open, clipped).
    #[inline]
    pub fn rect(&self, u0: isize, u1: isize, v0: isize, v1: isize) -> (f64, f64, usize) {
        let clip = |x: isize, n: usize| x.clamp(0, n as isize) as usize;
        let (u0, u1) = (clip(u0, self.height), clip(u1, self.height));
        let (v0, v1) = (clip(v0, self.width), clip(v1, self.width));
        if u1 <= u0 || v1 <= v0 {
            return (0.0, 0.0, 0);
        }
        let w = self.width + 1;
        let at = |t: &[f64], u: usize, v: usize| t[u * w + v];
        let s = at(&self.sum, u1, v1) - at(&self.sum, u0, v1) - at(&self.sum, u1, v0) + at(&self.sum, u0, v0);
        let q = at(&self.sum_sq, u1, v1) - at(&self.sum_sq, u0, v1) - at(&self.sum_sq, u1, v0)
            + at(&self.sum_sq, u0, v0);
        (s, q, (u1 - u0) * (v1 - v0))
    }
}

/// Local mean and variance over a `box_size` x `box_size` window, zero-padded at the borders
/// (the window always counts `box_size^2` pixels, outside ones as 0), as MATLAB's `wiener2`
/// computes them: mean = sum / n, variance = sum_sq / n - mean^2.
pub fn local_mean_var_zero_padded(image: &Image<f32>, box_size: usize) -> (Image<f32>, Image<f32>) {
    let table = SummedArea::new(image);
    let (w, h) = (image.width(), image.height());
    let a = (box_size / 2) as isize;
    let n = (box_size * box_size) as f64;
    let mut mean = Image::filled(w, h, 0.0_f32);
    let mut var = Image::filled(w, h, 0.0_f32);
    for u in 0..h {
        for v in 0..w {
            let (s, q, _) = table.rect(
                u as isize - a,
                u as isize + a + 1,
                v as isize - a,
                v as isize + a + 1,
            );
            let m = s / n;
            mean.set(u, v, m as f32);
            var.set(u, v, (q / n - m * m).max(0.0) as f32);
        }
    }
    (mean, var)
}

/// Local mean over a `box_size` window clipped to the image (border windows average only the
/// pixels inside).
pub fn local_mean_clipped(image: &Image<f32>, box_size: usize) -> Image<f32> {
    let table = SummedArea::new(image);
    let (w, h) = (image.width(), image.height());
    let a = (box_size / 2) as isize;
    let mut mean = Image::filled(w, h, 0.0_f32);
    for u in 0..h {
        for v in 0..w {
            let (s, _, n) = table.rect(
                u as isize - a,
                u as isize + a + 1,
                v as isize - a,
                v as isize + a + 1,
            );
            mean.set(u, v, (s / n.max(1) as f64) as f32);
        }
    }
    mean
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Property: window statistics equal brute-force sums, borders included.
    #[test]
    fn running_sums_equal_brute_force() {
        let data: Vec<f32> = (0..7 * 5).map(|k| ((k * 37) % 11) as f32).collect();
        let img = Image::from_vec(7, 5, data).unwrap();
        let (mean, var) = local_mean_var_zero_padded(&img, 3);
        let clipped = local_mean_clipped(&img, 3);
        for u in 0..5usize {
            for v in 0..7usize {
                let (mut s, mut q, mut c) = (0.0, 0.0, 0.0);
                for du in -1i32..=1 {
                    for dv in -1i32..=1 {
                        let (uu, vv) = (u as i32 + du, v as i32 + dv);
                        if (0..5).contains(&uu) && (0..7).contains(&vv) {
                            let x = f64::from(img.get(uu as usize, vv as usize));
                            s += x;
                            q += x * x;
                            c += 1.0;
                        }
                    }
                }
                let m = s / 9.0;
                assert!((f64::from(mean.get(u, v)) - m).abs() < 1e-5);
                assert!((f64::from(var.get(u, v)) - (q / 9.0 - m * m)).abs() < 1e-4);
                assert!((f64::from(clipped.get(u, v)) - s / c).abs() < 1e-5);
            }
        }
    }
}
