//! Eight-lane f32 vectors for the hot loops, with a portable backend and an AVX2 one chosen at
//! run time. Kernels are written once, generic over [`F32x8`], and instantiated per backend;
//! the two give identical results (the same operations in the same order, lane by lane).
//!
//! Masks are vectors whose lanes are all ones (true) or all zeros (false), as AVX compares
//! produce them.

/// Lanes per vector.
pub(crate) const LANES: usize = 8;

/// An eight-lane f32 vector. The AVX2 backend may only be instantiated inside functions
/// compiled with `#[target_feature(enable = "avx2")]` and reached after run-time detection.
pub(crate) trait F32x8: Copy {
    /// Every lane `x`.
    fn splat(x: f32) -> Self;
    /// Lanes from an array.
    fn load(a: &[f32; LANES]) -> Self;
    /// Lanes into an array.
    fn store(self, a: &mut [f32; LANES]);
    /// Lane-wise sum.
    fn add(self, o: Self) -> Self;
    /// Lane-wise difference.
    fn sub(self, o: Self) -> Self;
    /// Lane-wise absolute value.
    fn abs(self) -> Self;
    /// Lane-wise `self < o ? self : o` (the AVX `min` convention).
    fn min(self, o: Self) -> Self;
    /// Mask of `self < o`.
    fn lt(self, o: Self) -> Self;
    /// Mask of `self >= o`.
    fn ge(self, o: Self) -> Self;
    /// Mask of `self > o`.
    fn gt(self, o: Self) -> Self;
    /// Bitwise and (of masks).
    fn and(self, o: Self) -> Self;
    /// `mask ? a : b` lane by lane.
    fn select(mask: Self, a: Self, b: Self) -> Self;
    /// The transpose of an 8x8 tile of rows.
    fn transpose(tile: &[[f32; LANES]; LANES]) -> [[f32; LANES]; LANES];
}

/// Plain arrays; the compiler vectorises what it can.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Portable([f32; LANES]);

const TRUE: f32 = f32::from_bits(u32::MAX);

impl Portable {
    #[inline(always)]
    fn map2(self, o: Self, f: impl Fn(f32, f32) -> f32) -> Self {
        Portable(std::array::from_fn(|i| f(self.0[i], o.0[i])))
    }
}

impl F32x8 for Portable {
    #[inline(always)]
    fn splat(x: f32) -> Self {
        Portable([x; LANES])
    }
    #[inline(always)]
    fn load(a: &[f32; LANES]) -> Self {
        Portable(*a)
    }
    #[inline(always)]
    fn store(self, a: &mut [f32; LANES]) {
        *a = self.0;
    }
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        self.map2(o, |a, b| a + b)
    }
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        self.map2(o, |a, b| a - b)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        Portable(self.0.map(f32::abs))
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        self.map2(o, |a, b| if a < b { a } else { b })
    }
    #[inline(always)]
    fn lt(self, o: Self) -> Self {
        self.map2(o, |a, b| if a < b { TRUE } else { 0.0 })
    }
    #[inline(always)]
    fn ge(self, o: Self) -> Self {
        self.map2(o, |a, b| if a >= b { TRUE } else { 0.0 })
    }
    #[inline(always)]
    fn gt(self, o: Self) -> Self {
        self.map2(o, |a, b| if a > b { TRUE } else { 0.0 })
    }
    #[inline(always)]
    fn and(self, o: Self) -> Self {
        self.map2(o, |a, b| f32::from_bits(a.to_bits() & b.to_bits()))
    }
    #[inline(always)]
    fn select(mask: Self, a: Self, b: Self) -> Self {
        Portable(std::array::from_fn(|i| {
            if mask.0[i].to_bits() != 0 { a.0[i] } else { b.0[i] }
        }))
    }
    #[inline(always)]
    fn transpose(tile: &[[f32; LANES]; LANES]) -> [[f32; LANES]; LANES] {
        std::array::from_fn(|j| std::array::from_fn(|i| tile[i][j]))
    }
}

#[cfg(target_arch = "x86_64")]
pub(crate) use avx2::Avx2;

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::{F32x8, LANES};
    use std::arch::x86_64::*;

    /// One AVX register. Values exist only inside AVX2-enabled functions (see [`F32x8`]), so
    /// every intrinsic below runs on a CPU that has it.
    #[derive(Clone, Copy, Debug)]
    pub(crate) struct Avx2(__m256);

    // SAFETY (every method): an `Avx2` value exists only in code compiled for and running on
    // an AVX2 CPU (module contract); loads and stores are unaligned, through `&[f32; 8]`.
    impl F32x8 for Avx2 {
        #[inline(always)]
        fn splat(x: f32) -> Self {
            Avx2(unsafe { _mm256_set1_ps(x) })
        }
        #[inline(always)]
        fn load(a: &[f32; LANES]) -> Self {
            Avx2(unsafe { _mm256_loadu_ps(a.as_ptr()) })
        }
        #[inline(always)]
        fn store(self, a: &mut [f32; LANES]) {
            unsafe { _mm256_storeu_ps(a.as_mut_ptr(), self.0) }
        }
        #[inline(always)]
        fn add(self, o: Self) -> Self {
            Avx2(unsafe { _mm256_add_ps(self.0, o.0) })
        }
        #[inline(always)]
        fn sub(self, o: Self) -> Self {
            Avx2(unsafe { _mm256_sub_ps(self.0, o.0) })
        }
        #[inline(always)]
        fn abs(self) -> Self {
            Avx2(unsafe { _mm256_andnot_ps(_mm256_set1_ps(-0.0), self.0) })
        }
        #[inline(always)]
        fn min(self, o: Self) -> Self {
            Avx2(unsafe { _mm256_min_ps(self.0, o.0) })
        }
        #[inline(always)]
        fn lt(self, o: Self) -> Self {
            Avx2(unsafe { _mm256_cmp_ps::<_CMP_LT_OQ>(self.0, o.0) })
        }
        #[inline(always)]
        fn ge(self, o: Self) -> Self {
            Avx2(unsafe { _mm256_cmp_ps::<_CMP_GE_OQ>(self.0, o.0) })
        }
        #[inline(always)]
        fn gt(self, o: Self) -> Self {
            Avx2(unsafe { _mm256_cmp_ps::<_CMP_GT_OQ>(self.0, o.0) })
        }
        #[inline(always)]
        fn and(self, o: Self) -> Self {
            Avx2(unsafe { _mm256_and_ps(self.0, o.0) })
        }
        #[inline(always)]
        fn select(mask: Self, a: Self, b: Self) -> Self {
            Avx2(unsafe { _mm256_blendv_ps(b.0, a.0, mask.0) })
        }
        #[inline(always)]
        fn transpose(tile: &[[f32; LANES]; LANES]) -> [[f32; LANES]; LANES] {
            unsafe {
                let r: [__m256; LANES] = std::array::from_fn(|i| _mm256_loadu_ps(tile[i].as_ptr()));
                let t0 = _mm256_unpacklo_ps(r[0], r[1]);
                let t1 = _mm256_unpackhi_ps(r[0], r[1]);
                let t2 = _mm256_unpacklo_ps(r[2], r[3]);
                let t3 = _mm256_unpackhi_ps(r[2], r[3]);
                let t4 = _mm256_unpacklo_ps(r[4], r[5]);
                let t5 = _mm256_unpackhi_ps(r[4], r[5]);
                let t6 = _mm256_unpacklo_ps(r[6], r[7]);
                let t7 = _mm256_unpackhi_ps(r[6], r[7]);
                let s0 = _mm256_shuffle_ps::<0x44>(t0, t2);
                let s1 = _mm256_shuffle_ps::<0xEE>(t0, t2);
                let s2 = _mm256_shuffle_ps::<0x44>(t1, t3);
                let s3 = _mm256_shuffle_ps::<0xEE>(t1, t3);
                let s4 = _mm256_shuffle_ps::<0x44>(t4, t6);
                let s5 = _mm256_shuffle_ps::<0xEE>(t4, t6);
                let s6 = _mm256_shuffle_ps::<0x44>(t5, t7);
                let s7 = _mm256_shuffle_ps::<0xEE>(t5, t7);
                let c = [
                    _mm256_permute2f128_ps::<0x20>(s0, s4),
                    _mm256_permute2f128_ps::<0x20>(s1, s5),
                    _mm256_permute2f128_ps::<0x20>(s2, s6),
                    _mm256_permute2f128_ps::<0x20>(s3, s7),
                    _mm256_permute2f128_ps::<0x31>(s0, s4),
                    _mm256_permute2f128_ps::<0x31>(s1, s5),
                    _mm256_permute2f128_ps::<0x31>(s2, s6),
                    _mm256_permute2f128_ps::<0x31>(s3, s7),
                ];
                let mut out = [[0.0_f32; LANES]; LANES];
                for (o, c) in out.iter_mut().zip(c) {
                    _mm256_storeu_ps(o.as_mut_ptr(), c);
                }
                out
            }
        }
    }
}

/// The instruction sets a kernel can run on. Values other than `Portable` are only handed out
/// by [`Backend::best`] and [`Backend::available`], on CPUs that have them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Backend {
    /// Plain Rust.
    Portable,
    /// The [`Avx2`] backend.
    #[cfg(target_arch = "x86_64")]
    Avx2,
    /// The [`Avx2`] backend compiled with AVX-512 F and VL: the same operations, with mask
    /// registers and 32 vector registers.
    #[cfg(target_arch = "x86_64")]
    Avx512,
}

impl Backend {
    /// Every backend this CPU runs, the fastest last.
    pub(crate) fn available() -> Vec<Backend> {
        #[allow(unused_mut)]
        let mut out = vec![Backend::Portable];
        #[cfg(target_arch = "x86_64")]
        {
            use std::arch::is_x86_feature_detected as has;
            if has!("avx2") {
                out.push(Backend::Avx2);
                if has!("avx512f") && has!("avx512vl") {
                    out.push(Backend::Avx512);
                }
            }
        }
        out
    }

    /// The fastest backend this CPU runs (detected once).
    pub(crate) fn best() -> Backend {
        static BEST: std::sync::OnceLock<Backend> = std::sync::OnceLock::new();
        *BEST.get_or_init(|| Backend::available().last().copied().unwrap_or(Backend::Portable))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ops<S: F32x8>(a: [f32; LANES], b: [f32; LANES]) -> Vec<[f32; LANES]> {
        let (x, y) = (S::load(&a), S::load(&b));
        let mut out = Vec::new();
        for v in [
            x.add(y),
            x.sub(y),
            x.abs(),
            x.min(y),
            S::select(x.lt(y), x, y),
            S::select(x.ge(y).and(y.gt(S::splat(0.0))), x, S::splat(7.0)),
        ] {
            let mut o = [0.0; LANES];
            v.store(&mut o);
            out.push(o);
        }
        let tile: [[f32; LANES]; LANES] =
            std::array::from_fn(|i| std::array::from_fn(|j| (i * 8 + j) as f32));
        out.extend(S::transpose(&tile));
        out
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn ops_avx2(a: [f32; LANES], b: [f32; LANES]) -> Vec<[f32; LANES]> {
        ops::<Avx2>(a, b)
    }

    /// Property: both backends agree lane for lane on every operation, and the transpose is
    /// the transpose.
    #[test]
    fn backends_agree() {
        let a = [1.0, -2.0, 3.5, 0.0, -0.0, 9.0, -7.25, 4.0];
        let b = [1.0, 2.0, -3.5, 5.0, 0.0, -9.0, 7.25, 4.5];
        let p = ops::<Portable>(a, b);
        assert_eq!(p[6 + 2][5], 5.0 * 8.0 + 2.0, "transpose");
        assert_eq!(p[0][1], 0.0);
        #[cfg(target_arch = "x86_64")]
        if Backend::available().contains(&Backend::Avx2) {
            // SAFETY: the CPU has AVX2.
            let v = unsafe { ops_avx2(a, b) };
            for (x, y) in p.iter().zip(&v) {
                for (a, b) in x.iter().zip(y) {
                    assert_eq!(a.to_bits(), b.to_bits());
                }
            }
        }
    }
}
