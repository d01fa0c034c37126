//! Radial lens distortion (the simplified calibration model of section 3.2.3).

/// Radial distortion of normalised image coordinates: a point at undistorted `(x, y)`, radius
/// `r`, images at `(x, y) (1 + k1 r^2 + k2 r^4)`.
///
/// ```
/// use pipeline::calibration::RadialDistortion;
/// let d = RadialDistortion { k1: -0.08, k2: 0.01 };
/// let (xd, yd) = d.distort(0.4, -0.3);
/// let (x, y) = d.undistort(xd, yd);
/// assert!((x - 0.4).abs() < 1e-12 && (y + 0.3).abs() < 1e-12);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RadialDistortion {
    /// Coefficient of r^2.
    pub k1: f64,
    /// Coefficient of r^4.
    pub k2: f64,
}

impl RadialDistortion {
    /// The distorted position of an undistorted normalised point.
    #[inline]
    pub fn distort(&self, x: f64, y: f64) -> (f64, f64) {
        let r2 = x * x + y * y;
        let f = 1.0 + self.k1 * r2 + self.k2 * r2 * r2;
        (x * f, y * f)
    }

    /// The undistorted position of a distorted normalised point (Newton iterations on the
    /// radius, converged to 1e-14).
    pub fn undistort(&self, xd: f64, yd: f64) -> (f64, f64) {
        let rd = (xd * xd + yd * yd).sqrt();
        if rd == 0.0 || (self.k1 == 0.0 && self.k2 == 0.0) {
            return (xd, yd);
        }
        // Solve g(r) = r (1 + k1 r^2 + k2 r^4) - rd = 0.
        let mut r = rd;
        for _ in 0..50 {
            let r2 = r * r;
            let g = r * (1.0 + self.k1 * r2 + self.k2 * r2 * r2) - rd;
            let dg = 1.0 + 3.0 * self.k1 * r2 + 5.0 * self.k2 * r2 * r2;
            let step = g / dg;
            r -= step;
            if step.abs() < 1e-15 {
                break;
            }
        }
        let s = r / rd;
        (xd * s, yd * s)
    }
}
