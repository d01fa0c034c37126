//! Deterministic inputs for tests: one small generator for every test that draws images,
//! clouds or rays, so no test needs an RNG crate or a copy of its own.
//!
//! Knuth's MMIX linear congruential generator (multiplier 6364136223846793005, increment
//! 1442695040888963407): the same sequence on every platform and for any thread count. It is
//! for test inputs only; the simulation's noise comes from `sim::rng`'s seeded streams.

use crate::Image;

/// A 64-bit linear congruential generator with Knuth's MMIX constants.
///
/// ```
/// use pipeline::test_input::Lcg;
/// let (mut a, mut b) = (Lcg::new(7), Lcg::new(7));
/// assert_eq!(a.next_u64(), b.next_u64());
/// let u = a.uniform();
/// assert!((0.0..1.0).contains(&u));
/// ```
#[derive(Clone, Debug)]
pub struct Lcg(u64);

impl Lcg {
    /// A generator starting from `seed` (its first value is the state after `seed`).
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    /// The next state.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        self.0
    }

    /// A uniform number in `[0, 1)` from the next state's top 53 bits.
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A `width` x `height` image whose pixel `k` (row order) is `pixel(k, state)` with the
/// generator's next state; the generator carries on from there (so successive images differ).
///
/// ```
/// use pipeline::test_input::{Lcg, image};
/// let img = image(&mut Lcg::new(3), 4, 2, |_, s| ((s >> 40) % 10) as f32);
/// assert!(img.as_slice().iter().all(|&v| (0.0..10.0).contains(&v)));
/// ```
pub fn image(
    lcg: &mut Lcg,
    width: usize,
    height: usize,
    mut pixel: impl FnMut(usize, u64) -> f32,
) -> Image<f32> {
    let mut out = Image::filled(width, height, 0.0_f32);
    for (k, v) in out.as_mut_slice().iter_mut().enumerate() {
        *v = pixel(k, lcg.next_u64());
    }
    out
}
