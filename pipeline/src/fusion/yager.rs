//! Yager's rule: Dempster's combination without normalisation, the conflict assigned to
//! ignorance.

use super::Mass;

/// Yager's rule of combination: the conjunctive sums of eq. 20-21 without the division by
/// `1 - K`; the conflict `K = mL(Occ) mIR(F) + mL(F) mIR(Occ)` goes to `m({Occ, F})`. Conflicting
/// sensors therefore yield ignorance instead of a confident compromise.
///
/// ```
/// use pipeline::fusion::{Mass, yager};
/// let m = yager(Mass::new(0.9, 0.0).unwrap(), Mass::new(0.0, 0.9).unwrap());
/// assert!(m.occupied < 0.1 && m.free < 0.1 && m.ignorance() > 0.8);
/// ```
#[inline]
pub fn yager(l: Mass, ir: Mass) -> Mass {
    let (tl, tir) = (l.ignorance(), ir.ignorance());
    Mass {
        occupied: l.occupied * ir.occupied + (l.occupied * tir + tl * ir.occupied),
        free: l.free * ir.free + (l.free * tir + tl * ir.free),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fusion::dempster;

    /// Property: Yager equals Dempster without conflict, keeps the vacuous identity, and never
    /// exceeds Dempster's (normalised) masses.
    #[test]
    fn agrees_with_dempster_without_conflict() {
        let a = Mass::new(0.4, 0.0).unwrap();
        let b = Mass::new(0.3, 0.0).unwrap();
        let (y, d) = (yager(a, b), dempster(a, b));
        assert!((y.occupied - d.occupied).abs() < 1e-6);
        assert_eq!(yager(a, Mass::VACUOUS), a);
        for (p, q) in [(0.3, 0.2), (0.1, 0.6), (0.45, 0.45)] {
            let c = Mass::new(p, q).unwrap();
            let (y, d) = (yager(a, c), dempster(a, c));
            assert!(y.occupied <= d.occupied + 1e-6 && y.free <= d.free + 1e-6);
            assert!((y.occupied + y.free + y.ignorance() - 1.0).abs() < 1e-5);
        }
    }
}
