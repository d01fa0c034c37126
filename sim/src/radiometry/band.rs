//! Band radiance: Planck's law integrated over a camera's spectral band.

use super::planck::{C1_W_UM4_PER_M2_SR, C2_UM_K};

/// A spectral band, micrometres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Band {
    /// Short-wave edge, um.
    pub lo_um: f64,
    /// Long-wave edge, um.
    pub hi_um: f64,
}

/// `F(x) = integral from x to infinity of t^3 / (e^t - 1) dt`, by the series that converges
/// fastest: `pi^4/15` minus the Bernoulli series of the integral from 0 for small `x`, the
/// exponential series `sum e^(-n x) (x^3/n + 3x^2/n^2 + 6x/n^3 + 6/n^4)` otherwise. Both are
/// summed to double precision.
fn tail_integral(x: f64) -> f64 {
    const PI4_15: f64 =
        std::f64::consts::PI * std::f64::consts::PI * std::f64::consts::PI * std::f64::consts::PI / 15.0;
    if x < 2.0 {
        // t^3 / (e^t - 1) = sum_k B_k t^(k+2) / k!, integrated term by term from 0 to x.
        // Bernoulli numbers B_0.. B_20 (odd ones beyond B_1 vanish).
        const B: [f64; 21] = [
            1.0,
            -0.5,
            1.0 / 6.0,
            0.0,
            -1.0 / 30.0,
            0.0,
            1.0 / 42.0,
            0.0,
            -1.0 / 30.0,
            0.0,
            5.0 / 66.0,
            0.0,
            -691.0 / 2730.0,
            0.0,
            7.0 / 6.0,
            0.0,
            -3617.0 / 510.0,
            0.0,
            43867.0 / 798.0,
            0.0,
            -174611.0 / 330.0,
        ];
        let mut sum = 0.0;
        let mut factorial = 1.0;
        let mut power = x * x * x; // x^(k+3)
        for (k, b) in B.iter().enumerate() {
            if k > 0 {
                factorial *= k as f64;
            }
            sum += b / factorial * power / (k as f64 + 3.0);
            power *= x;
        }
        PI4_15 - sum
    } else {
        let mut sum = 0.0;
        for n in 1..200 {
            let nf = n as f64;
            let term = (-nf * x).exp()
                * (x * x * x / nf
                    + 3.0 * x * x / (nf * nf)
                    + 6.0 * x / (nf * nf * nf)
                    + 6.0 / (nf * nf * nf * nf));
            sum += term;
            if term < 1e-17 * sum {
                break;
            }
        }
        sum
    }
}

impl Band {
    /// The centre of the band: where the visible and near-infrared cameras evaluate smoke
    /// extinction (the LWIR cameras integrate over sub-bands instead).
    pub fn effective_wavelength_um(&self) -> f64 {
        0.5 * (self.lo_um + self.hi_um)
    }

    /// The 8-14 um band of the FLIR Tau and A35 class (section 2.2.2, table 1).
    pub const TAU_A35: Band = Band {
        lo_um: 8.0,
        hi_um: 14.0,
    };
    /// The 7.5-13.5 um band of the FLIR SC655 (table 1).
    pub const SC655: Band = Band {
        lo_um: 7.5,
        hi_um: 13.5,
    };

    /// Blackbody radiance in the band, W / (m^2 sr), exact to double precision:
    /// `integral of I_lambda,b (seed eq. 24) over [lo, hi]`
    /// `= C1 T^4 / C2^4 * (F(C2 / (hi T)) - F(C2 / (lo T)))`.
    ///
    /// ```
    /// use sim::radiometry::{Band, spectral_radiance};
    /// let exact = Band::TAU_A35.radiance(300.0);
    /// // A midpoint sum with 20000 steps agrees to better than 1e-6.
    /// let n = 20000;
    /// let h = 6.0 / n as f64;
    /// let sum: f64 = (0..n).map(|k| spectral_radiance(8.0 + (k as f64 + 0.5) * h, 300.0) * h).sum();
    /// assert!((exact / sum - 1.0).abs() < 1e-6);
    /// ```
    pub fn radiance(&self, t_k: f64) -> f64 {
        if t_k <= 0.0 {
            return 0.0;
        }
        let x_hi = C2_UM_K / (self.hi_um * t_k);
        let x_lo = C2_UM_K / (self.lo_um * t_k);
        let t2 = t_k * t_k;
        C1_W_UM4_PER_M2_SR * t2 * t2 / C2_UM_K.powi(4) * (tail_integral(x_hi) - tail_integral(x_lo))
    }

    /// d(radiance)/dT, W / (m^2 sr K), by the exact derivative of the integrand.
    pub fn radiance_derivative(&self, t_k: f64) -> f64 {
        // d/dT of integral of I(lambda, T) = integral of I * x e^x / ((e^x - 1) T); a
        // 64-point midpoint rule over the band is accurate to 1e-5 for these smooth integrands.
        let n = 64;
        let h = (self.hi_um - self.lo_um) / n as f64;
        (0..n)
            .map(|k| {
                let lambda = self.lo_um + (k as f64 + 0.5) * h;
                let x = C2_UM_K / (lambda * t_k);
                super::spectral_radiance(lambda, t_k) * x * x.exp() / (x.exp_m1() * t_k) * h
            })
            .sum()
    }
}

/// Band radiance tabulated every 0.1 K for fast lookup per ray, with the exact series outside
/// the table. Linear interpolation error is below 1e-6 relative over the table.
#[derive(Clone, Debug)]
pub struct BandTable {
    band: Band,
    t0: f64,
    step: f64,
    values: Vec<f64>,
}

impl BandTable {
    /// Tabulates `band` from 150 K to 2500 K.
    pub fn new(band: Band) -> Self {
        let (t0, t1, step) = (150.0_f64, 2500.0_f64, 0.1_f64);
        let n = ((t1 - t0) / step).round() as usize + 1;
        let values = (0..n).map(|k| band.radiance(t0 + k as f64 * step)).collect();
        Self {
            band,
            t0,
            step,
            values,
        }
    }

    /// The table of `band`, built once per process and shared.
    pub fn shared(band: Band) -> std::sync::Arc<BandTable> {
        static CACHE: std::sync::Mutex<Vec<(Band, std::sync::Arc<BandTable>)>> =
            std::sync::Mutex::new(Vec::new());
        let mut cache = CACHE.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
        if let Some((_, t)) = cache.iter().find(|(b, _)| *b == band) {
            return t.clone();
        }
        let table = std::sync::Arc::new(BandTable::new(band));
        cache.push((band, table.clone()));
        table
    }

    /// The band.
    pub fn band(&self) -> Band {
        self.band
    }

    /// Band radiance at `t_k`, W / (m^2 sr).
    #[inline]
    pub fn radiance(&self, t_k: f64) -> f64 {
        let f = (t_k - self.t0) / self.step;
        if f >= 0.0 {
            let i = f as usize;
            if i + 1 < self.values.len() {
                let w = f - i as f64;
                return self.values[i] + (self.values[i + 1] - self.values[i]) * w;
            }
        }
        self.band.radiance(t_k)
    }

    /// The temperature whose band radiance is `radiance` (inverse of [`BandTable::radiance`]).
    pub fn temperature(&self, radiance: f64) -> f64 {
        let i = self.values.partition_point(|&v| v < radiance);
        if i == 0 || i >= self.values.len() {
            // Outside the table: bisection on the exact series.
            let (mut lo, mut hi) = (1.0_f64, 1.0e5_f64);
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if self.band.radiance(mid) < radiance {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            return 0.5 * (lo + hi);
        }
        let (v0, v1) = (self.values[i - 1], self.values[i]);
        self.t0 + (i as f64 - 1.0 + (radiance - v0) / (v1 - v0)) * self.step
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::radiometry::spectral_radiance;

    fn simpson(band: Band, t: f64, n: usize) -> f64 {
        let h = (band.hi_um - band.lo_um) / n as f64;
        let f = |k: usize| spectral_radiance(band.lo_um + k as f64 * h, t);
        let mut s = f(0) + f(n);
        for k in 1..n {
            s += if k % 2 == 1 { 4.0 } else { 2.0 } * f(k);
        }
        s * h / 3.0
    }

    /// Property: the series and the table are within 0.1% (in fact 1e-6) of a fine numerical
    /// integral for both bands from 250 K to 1300 K, and the table inverts.
    #[test]
    fn band_radiance_matches_fine_integral() {
        for band in [Band::TAU_A35, Band::SC655] {
            let table = BandTable::new(band);
            let mut t = 250.0;
            while t <= 1300.0 {
                let reference = simpson(band, t, 20000);
                let series = band.radiance(t);
                let tabulated = table.radiance(t + 0.037);
                let reference_off = simpson(band, t + 0.037, 20000);
                assert!(
                    (series / reference - 1.0).abs() < 1e-9,
                    "{t} K: {series} vs {reference}"
                );
                assert!((tabulated / reference_off - 1.0).abs() < 1e-6, "{t} K table");
                assert!((table.temperature(series) - t).abs() < 1e-3);
                let d = band.radiance_derivative(t);
                let numeric = (band.radiance(t + 0.01) - band.radiance(t - 0.01)) / 0.02;
                assert!((d / numeric - 1.0).abs() < 1e-4, "derivative at {t}");
                t += 17.5;
            }
        }
        // The two sides of the series switch agree.
        assert!((tail_integral(2.0 - 1e-12) / tail_integral(2.0 + 1e-12) - 1.0).abs() < 1e-10);
    }

    /// Property (independent of the series and of any quadrature of Planck's law): over the
    /// whole spectrum the band radiance is Stefan-Boltzmann's `sigma T^4 / pi` (CODATA 2018
    /// `sigma` = 5.670374419e-8 W/(m^2 K^4)) to 1e-7, and the share of it below `lambda T`
    /// is the blackbody fraction `F(0 -> lambda T)` tabulated by Incropera, DeWitt, Bergman
    /// and Lavine (Fundamentals of Heat and Mass Transfer, 6th ed., 2007, table 12.1) to 1e-4
    /// (the table's older constants differ in the fifth decimal).
    #[test]
    fn band_radiance_meets_stefan_boltzmann_and_the_fraction_table() {
        const SIGMA: f64 = 5.670_374_419e-8;
        const FRACTIONS: [(f64, f64); 10] = [
            (1000.0, 0.000_321),
            (2000.0, 0.066_728),
            (2898.0, 0.250_108),
            (3000.0, 0.273_232),
            (4000.0, 0.480_877),
            (5000.0, 0.633_747),
            (6000.0, 0.737_818),
            (8000.0, 0.856_288),
            (10000.0, 0.914_199),
            (20000.0, 0.985_602),
        ];
        for t in [300.0, 650.0, 1200.0] {
            let stefan_boltzmann = SIGMA * t * t * t * t / std::f64::consts::PI;
            let whole = Band {
                lo_um: 1e-3,
                hi_um: 1e7,
            };
            let total = whole.radiance(t);
            assert!(
                (total / stefan_boltzmann - 1.0).abs() < 1e-7,
                "{t} K: {total} vs sigma T^4 / pi = {stefan_boltzmann}"
            );
            for (lambda_t, fraction) in FRACTIONS {
                let below = Band {
                    lo_um: 1e-3,
                    hi_um: lambda_t / t,
                }
                .radiance(t)
                    / stefan_boltzmann;
                assert!(
                    (below - fraction).abs() < 1e-4,
                    "{t} K, lambda T = {lambda_t} um K: fraction {below} vs the table's {fraction}"
                );
            }
        }
    }
}
