//! The instruction sets the hot kernels run on, detected at run time. A kernel is written in
//! plain Rust and compiled again inside `#[target_feature]` functions per backend, or, where
//! the compiler cannot find the vector form, written with intrinsics beside a portable twin
//! that performs the same floating-point operations in the same order; either way every
//! backend gives identical results.

/// The instruction sets a kernel can run on. Values other than `Portable` are only handed out
/// by [`Backend::best`] and [`Backend::available`], on CPUs that have them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Backend {
    /// Plain Rust.
    Portable,
    /// x86-64 with AVX2.
    #[cfg(target_arch = "x86_64")]
    Avx2,
    /// x86-64 with AVX2 and AVX-512 F and VL.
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

    /// The backend the kernels run on (chosen once): the one named by the environment
    /// variable [`SIMD_ENV`] if it is set to a backend this CPU runs, else the fastest.
    /// [`simd_backend`] reports the choice and refuses a bad value.
    pub(crate) fn best() -> Backend {
        static BEST: std::sync::OnceLock<Backend> = std::sync::OnceLock::new();
        *BEST.get_or_init(|| {
            let all = Backend::available();
            let fastest = all.last().copied().unwrap_or(Backend::Portable);
            match std::env::var(SIMD_ENV) {
                Ok(name) => all.into_iter().find(|b| b.name() == name).unwrap_or(fastest),
                Err(_) => fastest,
            }
        })
    }

    /// The backend's name, as [`SIMD_ENV`] takes it.
    pub(crate) fn name(self) -> &'static str {
        match self {
            Backend::Portable => "portable",
            #[cfg(target_arch = "x86_64")]
            Backend::Avx2 => "avx2",
            #[cfg(target_arch = "x86_64")]
            Backend::Avx512 => "avx512",
        }
    }
}

/// The environment variable that picks the instruction set of the hot kernels: `portable`,
/// `avx2` or `avx512` (results are identical on all; for benchmarks and checks).
pub const SIMD_ENV: &str = "SMOKEBENCH_SIMD";

/// The name of the instruction set the hot kernels run on (`portable`, `avx2`, `avx512`), or
/// an error naming [`SIMD_ENV`] when it asks for one this CPU lacks or that does not exist.
///
/// ```
/// let name = pipeline::simd_backend().unwrap();
/// assert!(["portable", "avx2", "avx512"].contains(&name));
/// ```
pub fn simd_backend() -> Result<&'static str, crate::PipelineError> {
    let all = Backend::available();
    if let Ok(name) = std::env::var(SIMD_ENV)
        && !all.iter().any(|b| b.name() == name)
    {
        let names: Vec<&str> = all.iter().map(|b| b.name()).collect();
        return Err(crate::PipelineError::invalid(
            SIMD_ENV,
            &name,
            &format!("this CPU runs {}", names.join(", ")),
        ));
    }
    Ok(Backend::best().name())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Property: the portable backend is always there and listed first; the best is the last
    /// available one.
    #[test]
    fn portable_first_best_last() {
        let all = Backend::available();
        assert_eq!(all[0], Backend::Portable);
        assert_eq!(Some(&Backend::best()), all.last());
    }
}
