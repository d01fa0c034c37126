//! Planck's law of blackbody spectral radiance.

/// First radiation constant for spectral radiance, `2 h c^2`, in W um^4 / (m^2 sr).
pub const C1_W_UM4_PER_M2_SR: f64 = 1.191_042_972e8;
/// Second radiation constant `h c / k`, in um K.
pub const C2_UM_K: f64 = 14_387.768_8;

/// Blackbody spectral radiance `I_lambda,b` (seed eq. 24 with n = 1, air), W / (m^2 sr um), at
/// wavelength `lambda_um` and temperature `t_k`.
///
/// ```
/// // Wien's displacement: the peak of a 300 K blackbody is near 9.66 um.
/// let l = |x| sim::radiometry::spectral_radiance(x, 300.0);
/// assert!(l(9.66) > l(9.0) && l(9.66) > l(10.3));
/// ```
#[inline]
pub fn spectral_radiance(lambda_um: f64, t_k: f64) -> f64 {
    if t_k <= 0.0 {
        return 0.0;
    }
    let x = C2_UM_K / (lambda_um * t_k);
    C1_W_UM4_PER_M2_SR / (lambda_um.powi(5) * x.exp_m1())
}
