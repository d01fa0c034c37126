//! Dempster's rule of combination, seed eq. 20-23.

use super::Mass;

/// Dempster's rule of combination of two masses over {Occ, F} (seed eq. 20-23):
///
/// `m(Occ) = [mL(Occ) mIR(Occ) + mL(Occ) mIR(Θ) + mL(Θ) mIR(Occ)] / (1 - K)`,
/// `m(F) = [mL(F) mIR(F) + mL(F) mIR(Θ) + mL(Θ) mIR(F)] / (1 - K)`,
/// with the conflict `K = mL(Occ) mIR(F) + mL(F) mIR(Occ)` and `Θ = {Occ, F}`. Under total
/// conflict (`K = 1`) the rule is undefined; the result is then total ignorance.
///
/// ```
/// use pipeline::fusion::{Mass, dempster};
/// let a = Mass::new(0.4, 0.1).unwrap();
/// assert_eq!(dempster(a, Mass::VACUOUS), a);
/// let b = Mass::new(0.3, 0.2).unwrap();
/// assert_eq!(dempster(a, b), dempster(b, a));
/// ```
#[inline]
pub fn dempster(l: Mass, ir: Mass) -> Mass {
    let (tl, tir) = (l.ignorance(), ir.ignorance());
    let conflict = l.occupied * ir.free + l.free * ir.occupied;
    let norm = 1.0 - conflict;
    if norm <= f32::EPSILON {
        return Mass::VACUOUS;
    }
    // The two cross terms are added first, so swapping the arguments gives the same bits.
    let occupied = (l.occupied * ir.occupied + (l.occupied * tir + tl * ir.occupied)) / norm;
    let free = (l.free * ir.free + (l.free * tir + tl * ir.free)) / norm;
    Mass { occupied, free }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn masses() -> Vec<Mass> {
        let mut out = Vec::new();
        for i in 0..=10 {
            for j in 0..=(10 - i) {
                out.push(Mass::new(i as f32 / 10.0, j as f32 / 10.0).unwrap());
            }
        }
        out
    }

    /// Property: the vacuous mass is the identity; the rule is commutative; results stay in
    /// [0, 1] and, with the ignorance, sum to 1 (eq. 22-23).
    #[test]
    fn identity_commutative_and_normalised() {
        for &a in &masses() {
            let id = dempster(a, Mass::VACUOUS);
            assert!((id.occupied - a.occupied).abs() < 1e-6 && (id.free - a.free).abs() < 1e-6);
            for &b in &masses() {
                let (ab, ba) = (dempster(a, b), dempster(b, a));
                assert!((ab.occupied - ba.occupied).abs() < 1e-6 && (ab.free - ba.free).abs() < 1e-6);
                for x in [ab.occupied, ab.free, ab.ignorance()] {
                    assert!((-1e-6..=1.0 + 1e-6).contains(&x), "{a:?} {b:?} -> {ab:?}");
                }
                let total = ab.occupied + ab.free + ab.ignorance();
                let conflict = a.occupied * b.free + a.free * b.occupied;
                if conflict < 1.0 - 1e-3 {
                    assert!((total - 1.0).abs() < 1e-5, "{a:?} {b:?} -> {ab:?}");
                }
            }
        }
    }

    /// Property: with no ignorance on either side (Bayesian masses) the rule is the normalised
    /// product `p q / (p q + (1 - p)(1 - q))`.
    #[test]
    fn zero_ignorance_is_bayes_product() {
        for p in [0.1_f32, 0.3, 0.5, 0.8, 0.95] {
            for q in [0.2_f32, 0.4, 0.6, 0.9] {
                let m = dempster(Mass::new(p, 1.0 - p).unwrap(), Mass::new(q, 1.0 - q).unwrap());
                let bayes = p * q / (p * q + (1.0 - p) * (1.0 - q));
                assert!(
                    (m.occupied - bayes).abs() < 1e-5,
                    "{p} {q}: {} vs {bayes}",
                    m.occupied
                );
                assert!((m.free - (1.0 - bayes)).abs() < 1e-5);
            }
        }
    }

    /// Property: the seed's halving keeps the conflict below 1/2, and agreeing sensors
    /// reinforce each other.
    #[test]
    fn halved_masses_reinforce() {
        let l = Mass::new(0.495, 0.0).unwrap();
        let ir = Mass::new(0.3, 0.0).unwrap();
        let m = dempster(l, ir);
        assert!(m.occupied > l.occupied && m.occupied > ir.occupied);
        let c = dempster(Mass::new(0.495, 0.0).unwrap(), Mass::new(0.0, 0.495).unwrap());
        assert!(c.occupied > 0.0 && c.free > 0.0 && (c.occupied - c.free).abs() < 1e-6);
    }
}
