//! Axis-aligned regions of space and exact chords of segments through them.

use glam::DVec3;

/// An axis-aligned box; bounds may be infinite (a layer unbounded in x and y).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AxisBox {
    /// Minimum corner.
    pub lo: DVec3,
    /// Maximum corner.
    pub hi: DVec3,
}

impl AxisBox {
    /// A box from its corners.
    pub fn new(lo: DVec3, hi: DVec3) -> Self {
        Self { lo, hi }
    }

    /// True when the closed box contains `p`.
    #[inline]
    pub fn contains(&self, p: DVec3) -> bool {
        p.cmpge(self.lo).all() && p.cmple(self.hi).all()
    }

    /// True when the box has no volume.
    pub fn is_empty(&self) -> bool {
        self.lo.cmpge(self.hi).any()
    }

    /// The part of the segment `from -> to` inside the box, as distances `(s0, s1)` from `from`
    /// (slab method, exact up to rounding). `None` when the segment misses the box.
    ///
    /// ```
    /// use glam::DVec3;
    /// use sim::smoke::AxisBox;
    /// let layer = AxisBox::new(DVec3::new(f64::NEG_INFINITY, f64::NEG_INFINITY, 1.0),
    ///                          DVec3::new(f64::INFINITY, f64::INFINITY, 2.0));
    /// let (s0, s1) = layer.chord(DVec3::ZERO, DVec3::new(0.0, 0.0, 3.0)).unwrap();
    /// assert_eq!((s0, s1), (1.0, 2.0));
    /// ```
    #[inline]
    pub fn chord(&self, from: DVec3, to: DVec3) -> Option<(f64, f64)> {
        let delta = to - from;
        let length = delta.length();
        if !(length > 0.0) || self.is_empty() {
            return None;
        }
        let (mut u0, mut u1) = (0.0_f64, 1.0_f64);
        for a in 0..3 {
            let (o, d, lo, hi) = (from[a], delta[a], self.lo[a], self.hi[a]);
            if d == 0.0 {
                if o < lo || o > hi {
                    return None;
                }
            } else {
                let inv = 1.0 / d;
                let (ta, tb) = ((lo - o) * inv, (hi - o) * inv);
                u0 = u0.max(ta.min(tb));
                u1 = u1.min(ta.max(tb));
                if u0 >= u1 {
                    return None;
                }
            }
        }
        Some((u0 * length, u1 * length))
    }

    /// Length of the part of the segment inside the box.
    #[inline]
    pub fn chord_length(&self, from: DVec3, to: DVec3) -> f64 {
        self.chord(from, to).map_or(0.0, |(a, b)| b - a)
    }
}
