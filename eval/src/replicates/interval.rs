//! Statistics over seeds: each metric's mean, spread and two-sided 95% confidence interval of
//! the mean (Student's t), and the interval of paired per-seed differences.

/// Two-sided 95% quantiles `t_{0.975, df}` of Student's t distribution for 1 to 30 degrees of
/// freedom, from the standard table (NIST/SEMATECH e-Handbook of Statistical Methods, section
/// 1.3.6.7.2, "Critical values of the Student's t distribution").
const T_975: [f64; 30] = [
    12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160, 2.145, 2.131,
    2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042,
];

/// The standard normal's 0.975 quantile.
const Z_975: f64 = 1.959_963_984_540_054;

/// Student's t 0.975 quantile for `df` degrees of freedom (`df >= 1`): the table up to 30, then
/// the Cornish-Fisher expansion in 1/df (Abramowitz and Stegun 26.7.5), which meets the table's
/// last entry to 1e-3.
///
/// ```
/// assert_eq!(eval::replicates::t_975(4), 2.776);
/// assert!((eval::replicates::t_975(1000) - 1.962).abs() < 1e-3);
/// ```
pub fn t_975(df: usize) -> f64 {
    match df {
        0 => f64::INFINITY,
        1..=30 => T_975[df - 1],
        _ => {
            let (z, v) = (Z_975, df as f64);
            let g1 = (z.powi(3) + z) / 4.0;
            let g2 = (5.0 * z.powi(5) + 16.0 * z.powi(3) + 3.0 * z) / 96.0;
            let g3 = (3.0 * z.powi(7) + 19.0 * z.powi(5) + 17.0 * z.powi(3) - 15.0 * z) / 384.0;
            z + g1 / v + g2 / (v * v) + g3 / (v * v * v)
        }
    }
}

/// Statistics of one metric over the seeds that give it a value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReplicateStats {
    /// Seeds with a value.
    pub n: usize,
    /// Their mean.
    pub mean: f64,
    /// Their sample standard deviation (n - 1 in the denominator; 0 for one seed).
    pub sd: f64,
    /// The smallest value.
    pub min: f64,
    /// The largest value.
    pub max: f64,
}

impl ReplicateStats {
    /// Half the width of the two-sided 95% confidence interval of the mean,
    /// `t_{0.975, n-1} sd / sqrt(n)` (infinite for one seed: one value bounds nothing).
    pub fn half_width_95(&self) -> f64 {
        if self.n < 2 {
            return f64::INFINITY;
        }
        t_975(self.n - 1) * self.sd / (self.n as f64).sqrt()
    }

    /// The 95% confidence interval of the mean, `(low, high)`.
    pub fn interval_95(&self) -> (f64, f64) {
        let h = self.half_width_95();
        (self.mean - h, self.mean + h)
    }
}

/// The statistics of the values present (`None` when none is).
///
/// ```
/// let s = eval::replicates::replicate_stats(&[Some(1.0), None, Some(3.0)]).unwrap();
/// assert_eq!((s.n, s.mean, s.min, s.max), (2, 2.0, 1.0, 3.0));
/// assert!((s.sd - 2f64.sqrt()).abs() < 1e-12);
/// // 95% interval of the mean: t(1) = 12.706 times sd / sqrt(2) = 1 either side.
/// let (low, high) = s.interval_95();
/// assert!((low - (2.0 - 12.706)).abs() < 1e-9 && (high - (2.0 + 12.706)).abs() < 1e-9);
/// ```
pub fn replicate_stats(values: &[Option<f64>]) -> Option<ReplicateStats> {
    let v: Vec<f64> = values
        .iter()
        .flatten()
        .copied()
        .filter(|x| x.is_finite())
        .collect();
    if v.is_empty() {
        return None;
    }
    let n = v.len();
    let mean = v.iter().sum::<f64>() / n as f64;
    let sd = if n > 1 {
        (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt()
    } else {
        0.0
    };
    Some(ReplicateStats {
        n,
        mean,
        sd,
        min: v.iter().copied().fold(f64::INFINITY, f64::min),
        max: v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    })
}

/// The statistics of `f(a_s, b_s)` over the seeds `s` where both `a` and `b` have a value:
/// the paired comparison of two metrics measured under the same seeds (the seed's noise is
/// shared, so the difference's spread is smaller than either metric's).
///
/// ```
/// use eval::replicates::paired_stats;
/// // b is a shifted by 0.1 in every seed: the difference is exact although a varies.
/// let a = [Some(0.5), Some(0.7), Some(0.6)];
/// let b = [Some(0.4), Some(0.6), Some(0.5)];
/// let d = paired_stats(&a, &b, |x, y| x - y).unwrap();
/// assert!((d.mean - 0.1).abs() < 1e-12 && d.sd < 1e-12);
/// ```
pub fn paired_stats(
    a: &[Option<f64>],
    b: &[Option<f64>],
    f: impl Fn(f64, f64) -> f64,
) -> Option<ReplicateStats> {
    let d: Vec<Option<f64>> = a
        .iter()
        .zip(b)
        .map(|(x, y)| match (x, y) {
            (Some(x), Some(y)) => Some(f(*x, *y)),
            _ => None,
        })
        .collect();
    replicate_stats(&d)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Student's t density for `df` degrees of freedom, its normalising constant from the ratio
    /// r(v) = Gamma((v + 1) / 2) / Gamma(v / 2): r(1) = 1 / sqrt(pi), r(2) = sqrt(pi) / 2 and
    /// r(v + 2) = r(v) (v + 1) / v (from Gamma(x + 1) = x Gamma(x)).
    fn t_density(df: usize, t: f64) -> f64 {
        let pi = std::f64::consts::PI;
        let mut r = if df % 2 == 1 {
            1.0 / pi.sqrt()
        } else {
            pi.sqrt() / 2.0
        };
        let mut v = if df % 2 == 1 { 1 } else { 2 };
        while v < df {
            r *= (v + 1) as f64 / v as f64;
            v += 2;
        }
        let v = df as f64;
        r / (v * pi).sqrt() * (1.0 + t * t / v).powf(-(v + 1.0) / 2.0)
    }

    /// Property: every quantile, table or expansion, has 95% of Student's t distribution between
    /// its negative and itself (the density integrated by Simpson's rule, independent of both).
    #[test]
    fn quantiles_hold_95_percent() {
        for df in (1..=40).chain([60, 120, 500]) {
            let t = t_975(df);
            let n = 20_000;
            let h = t / n as f64;
            let mut s = t_density(df, 0.0) + t_density(df, t);
            for k in 1..n {
                s += t_density(df, k as f64 * h) * if k % 2 == 1 { 4.0 } else { 2.0 };
            }
            let central = 2.0 * s * h / 3.0;
            assert!((central - 0.95).abs() < 2e-4, "df {df}: {central}");
        }
    }

    /// Property: the expansion continues the table (within the table's 3 decimals at df 30) and
    /// falls toward the normal quantile.
    #[test]
    fn expansion_continues_the_table() {
        let v = 30.0;
        let z = Z_975;
        let g1 = (z.powi(3) + z) / 4.0;
        let g2 = (5.0 * z.powi(5) + 16.0 * z.powi(3) + 3.0 * z) / 96.0;
        let g3 = (3.0 * z.powi(7) + 19.0 * z.powi(5) + 17.0 * z.powi(3) - 15.0 * z) / 384.0;
        let at_30 = z + g1 / v + g2 / (v * v) + g3 / (v * v * v);
        assert!((at_30 - T_975[29]).abs() < 1e-3, "{at_30}");
        assert!(t_975(31) < t_975(30) && t_975(31) > t_975(100) && t_975(100) > Z_975);
    }

    /// Property: an interval of the mean narrows with more seeds of the same spread, and a
    /// single seed bounds nothing.
    #[test]
    fn intervals_narrow_with_seeds() {
        let three = replicate_stats(&[Some(1.0), Some(2.0), Some(3.0)]).unwrap();
        let six =
            replicate_stats(&[Some(1.0), Some(2.0), Some(3.0), Some(1.0), Some(2.0), Some(3.0)]).unwrap();
        assert!(six.half_width_95() < three.half_width_95());
        assert!((three.half_width_95() - 4.303 / 3f64.sqrt()).abs() < 1e-12);
        assert!(
            replicate_stats(&[Some(1.0)])
                .unwrap()
                .half_width_95()
                .is_infinite()
        );
        assert!(replicate_stats(&[None, Some(f64::NAN)]).is_none());
    }
}
