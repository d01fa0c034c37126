//! Bayesian occupancy by log-odds, with OctoMap's default parameters (the `bayes` variant).

/// Log-odds occupancy updates as in OctoMap (Hornung et al. 2013): a hit adds
/// `logit(hit)`, a miss adds `logit(miss)`, the sum is clamped to
/// `[logit(clamp_min), logit(clamp_max)]`, and a voxel is occupied when its probability
/// exceeds `threshold`. The defaults are OctoMap's.
///
/// ```
/// use pipeline::fusion::LogOdds;
/// let b = LogOdds::default();
/// let l = b.update(0.0, true);
/// assert!((b.probability(l) - 0.7).abs() < 1e-6);
/// // Clamping: many misses stop at the lower clamp (about 0.12).
/// let mut l = 0.0;
/// for _ in 0..100 { l = b.update(l, false); }
/// assert!((b.probability(l) - b.clamp_min).abs() < 1e-5);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LogOdds {
    /// Probability of a hit (OctoMap: 0.7).
    pub hit: f32,
    /// Probability of a miss (OctoMap: 0.4).
    pub miss: f32,
    /// Lower clamp (OctoMap: 0.1192).
    pub clamp_min: f32,
    /// Upper clamp (OctoMap: 0.971).
    pub clamp_max: f32,
    /// Occupancy threshold (OctoMap: 0.5).
    pub threshold: f32,
}

impl Default for LogOdds {
    fn default() -> Self {
        Self {
            hit: 0.7,
            miss: 0.4,
            clamp_min: 0.1192,
            clamp_max: 0.971,
            threshold: 0.5,
        }
    }
}

/// `ln(p / (1 - p))`.
#[inline]
pub(crate) fn logit(p: f32) -> f32 {
    (p / (1.0 - p)).ln()
}

impl LogOdds {
    /// The log-odds after one hit (`true`) or miss (`false`), clamped.
    #[inline]
    pub fn update(&self, l: f32, hit: bool) -> f32 {
        let step = if hit { logit(self.hit) } else { logit(self.miss) };
        (l + step).clamp(logit(self.clamp_min), logit(self.clamp_max))
    }

    /// The probability of a log-odds value.
    #[inline]
    pub fn probability(&self, l: f32) -> f32 {
        1.0 / (1.0 + (-l).exp())
    }
}
