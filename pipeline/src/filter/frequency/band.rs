//! The pass set of the frequency filters (seed appendix C, StereoFrS and StereoFrT): which
//! FFT bins "Type", "Cut frequency 1" and "Cut frequency 2" keep.

use crate::PipelineError;
use crate::filter::Params;

/// The frequency filter type of StereoFrS and StereoFrT (table 6, "Type").
///
/// A bin's frequency index is its radial index `r = sqrt(kx^2 + ky^2)` (1-D: `r = |k|`), with
/// `k` taken as signed, so bins `k` and `N - k` have the same index `min(k, N - k)`. With
/// `c1` = cut frequency 1 and `c2` = cut frequency 2 the kept bins are:
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrequencyType {
    /// `r <= c1`.
    LowPass,
    /// `r > c1`.
    HighPass,
    /// `c1 <= r <= c2`.
    BandPass,
    /// All but `c1 <= r <= c2`.
    Notch,
}

impl FrequencyType {
    /// Reads parameter `type` (low-pass, high-pass, band-pass, notch; case-insensitive).
    pub fn read(p: &mut Params, default: &'static str) -> Result<Self, PipelineError> {
        Ok(
            match p.choice("type", default, &["low-pass", "high-pass", "band-pass", "notch"])? {
                "low-pass" => FrequencyType::LowPass,
                "high-pass" => FrequencyType::HighPass,
                "band-pass" => FrequencyType::BandPass,
                _ => FrequencyType::Notch,
            },
        )
    }

    /// Whether a bin of squared radial index `r2` (`kx^2 + ky^2`, or `k^2` in 1-D) is kept
    /// with cut frequencies `c1 <= c2`. Squares are compared, so the test is exact.
    pub fn keeps(self, r2: usize, c1: usize, c2: usize) -> bool {
        let band = c1 * c1 <= r2 && r2 <= c2 * c2;
        match self {
            FrequencyType::LowPass => r2 <= c1 * c1,
            FrequencyType::HighPass => r2 > c1 * c1,
            FrequencyType::BandPass => band,
            FrequencyType::Notch => !band,
        }
    }
}

/// The signed magnitude `min(k, n - k)` of FFT bin `k` of an `n`-point transform.
#[inline]
pub fn bin_index(k: usize, n: usize) -> usize {
    k.min(n - k)
}

/// Checks the cut frequencies of a window of `window` samples (parameter `window_key`):
/// both within `0..=(window - 1) / 2` (table 6's upper end `0.5 (window - 1)`, the largest
/// index an odd window resolves) and `c2 >= c1`. The seed's lower end `0.25 (window - 1)` is
/// the range it searched, not a limit of the filter, so smaller cuts are allowed.
pub fn check_cuts(
    filter: &str,
    window_key: &str,
    window: usize,
    c1: usize,
    c2: usize,
) -> Result<(), PipelineError> {
    let max = window.saturating_sub(1) / 2;
    for (key, c) in [("cut_frequency_1", c1), ("cut_frequency_2", c2)] {
        if c > max {
            return Err(PipelineError::invalid(
                &format!("{filter}.{key}"),
                c,
                &format!(
                    "must lie in 0..={max}, at most ({window_key} - 1) / 2 with {window_key} = {window}"
                ),
            ));
        }
    }
    if c2 < c1 {
        return Err(PipelineError::invalid(
            &format!("{filter}.cut_frequency_2"),
            c2,
            &format!("must be at least cut_frequency_1 = {c1}"),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Property: the four types keep the bins appendix C describes, notch being the complement
    /// of band-pass and high-pass that of low-pass; bins k and N - k share an index.
    #[test]
    fn pass_sets() {
        for r2 in 0..40 {
            let (lo, hi) = (
                FrequencyType::LowPass.keeps(r2, 2, 4),
                FrequencyType::HighPass.keeps(r2, 2, 4),
            );
            assert_eq!(lo, r2 <= 4);
            assert_eq!(lo, !hi);
            let (band, notch) = (
                FrequencyType::BandPass.keeps(r2, 2, 4),
                FrequencyType::Notch.keeps(r2, 2, 4),
            );
            assert_eq!(band, (4..=16).contains(&r2));
            assert_eq!(band, !notch);
        }
        // (1, 1): radius sqrt(2) > 1 is cut by a low-pass at 1.
        assert!(!FrequencyType::LowPass.keeps(2, 1, 1));
        assert_eq!(bin_index(1, 7), 1);
        assert_eq!(bin_index(6, 7), 1);
        assert_eq!(bin_index(0, 7), 0);
    }

    /// Property: cut frequencies outside 0..=(window - 1) / 2 or with c2 < c1 are refused,
    /// naming the parameter.
    #[test]
    fn cut_checks() {
        assert!(check_cuts("F", "box_size", 15, 0, 7).is_ok());
        let e = check_cuts("F", "box_size", 15, 8, 8).unwrap_err().to_string();
        assert!(e.contains("F.cut_frequency_1") && e.contains("0..=7"), "{e}");
        let e = check_cuts("F", "box_size", 15, 3, 8).unwrap_err().to_string();
        assert!(e.contains("F.cut_frequency_2"), "{e}");
        let e = check_cuts("F", "box_size", 15, 4, 3).unwrap_err().to_string();
        assert!(e.contains("F.cut_frequency_2") && e.contains("at least"), "{e}");
    }
}
