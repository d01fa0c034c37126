//! Deterministic random streams: every draw comes from an RNG seeded from
//! (experiment seed, frame, sensor), so results do not depend on the number of threads.

use rand::SeedableRng;
use rand::rngs::Xoshiro256PlusPlus;

/// The RNG type of every simulated noise source.
pub type SimRng = Xoshiro256PlusPlus;

/// SplitMix64 finaliser: a bijective 64-bit mix.
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// FNV-1a hash of a stream name (stable across platforms and Rust versions).
fn fnv1a(name: &str) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in name.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// The seed of the stream for (`seed`, `frame`, `sensor`).
pub fn stream_seed(seed: u64, frame: u64, sensor: &str) -> u64 {
    mix(mix(mix(seed) ^ frame) ^ fnv1a(sensor))
}

/// An RNG for (`seed`, `frame`, `sensor`).
///
/// ```
/// use rand::RngExt;
/// let mut a = sim::rng::stream(7, 3, "laser");
/// let mut b = sim::rng::stream(7, 3, "laser");
/// let x: f64 = a.random();
/// assert_eq!(x, b.random::<f64>());
/// ```
pub fn stream(seed: u64, frame: u64, sensor: &str) -> SimRng {
    SimRng::seed_from_u64(stream_seed(seed, frame, sensor))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Property: distinct (frame, sensor) pairs give distinct streams.
    #[test]
    fn streams_differ_by_frame_and_sensor() {
        let a = stream_seed(1, 0, "left");
        assert_ne!(a, stream_seed(1, 1, "left"));
        assert_ne!(a, stream_seed(1, 0, "right"));
        assert_ne!(a, stream_seed(2, 0, "left"));
    }
}
