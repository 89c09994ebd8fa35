//! Instruction sets as proof values: a kernel that runs AVX2 code takes an [`Avx2`] (or
//! [`Avx2Fma`]) token, a zero-sized value that only run-time detection creates, so a safe
//! function can never run those instructions on a CPU without them. The token is chosen
//! once, where a structure is built (a BVH, a render), and stored there; queries dispatch on
//! the stored value with [`dispatch!`](crate::dispatch) instead of detecting again.
//!
//! Kernels are written once, generic over [`Simd`], and ask the token for the AVX2 proof
//! ([`Simd::avx2`]): [`Portable`] answers `None`, so its build is the portable code;
//! [`Avx2`] answers `Some` and the kernel takes its intrinsics branch. [`Vectorize::vectorize`]
//! runs a closure inside a function compiled with the token's features, so `#[inline(always)]`
//! kernels called from it are compiled with them (as `pulp`'s `Arch::dispatch` does).
//!
//! ```
//! use raycast_core::simd::{Avx2, Simd};
//!
//! /// Sums eight lanes; the AVX2 branch is taken only with a proof in hand.
//! #[inline(always)]
//! fn sum<S: Simd>(s: S, x: &[f32; 8]) -> f32 {
//!     if let Some(_proof) = s.avx2() {
//!         // Intrinsics would go here, justified by `_proof`.
//!     }
//!     x.iter().sum()
//! }
//!
//! let simd = Avx2::detect(); // once, stored beside the data
//! let x = [1.0; 8];
//! assert_eq!(raycast_core::dispatch!(simd, |s| sum(s, &x)), 8.0);
//! ```

use std::fmt::Debug;

/// An instruction-set level a kernel can be compiled for, as a proof value.
pub trait Simd: Copy + Debug + Send + Sync + 'static {
    /// The proof that AVX2 may run, when this level has it.
    fn avx2(self) -> Option<Avx2>;
}

/// Runs code compiled with a token's target features.
pub trait Vectorize: Simd {
    /// Calls `f` from inside a function compiled with this token's features, so that the
    /// `#[inline(always)]` kernels `f` calls are compiled with them too. Sound for any `f`:
    /// the token proves the running CPU has the features.
    fn vectorize<R>(self, f: impl FnOnce(Self) -> R) -> R;
}

/// The baseline of the target (SSE2 on x86_64): no proof needed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Portable;

impl Simd for Portable {
    #[inline(always)]
    fn avx2(self) -> Option<Avx2> {
        None
    }
}

/// Proof that the running CPU has AVX2. Zero-sized; only [`Avx2::detect`] (and
/// [`Avx2Fma::avx2`]) create one.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Avx2(());

impl Avx2 {
    /// The proof, when the CPU has AVX2 (always `None` off x86_64).
    #[must_use]
    #[inline]
    pub fn detect() -> Option<Self> {
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") {
            return Some(Self(()));
        }
        None
    }
}

impl Simd for Avx2 {
    #[inline(always)]
    fn avx2(self) -> Option<Avx2> {
        Some(self)
    }
}

impl Vectorize for Avx2 {
    #[inline(always)]
    fn vectorize<R>(self, f: impl FnOnce(Self) -> R) -> R {
        #[cfg(target_arch = "x86_64")]
        {
            #[target_feature(enable = "avx2")]
            fn with_avx2<R>(t: Avx2, f: impl FnOnce(Avx2) -> R) -> R {
                f(t)
            }
            // SAFETY: an `Avx2` exists only where `Avx2::detect` found AVX2 on this CPU.
            unsafe { with_avx2(self, f) }
        }
        #[cfg(not(target_arch = "x86_64"))]
        f(self)
    }
}

/// Proof that the running CPU has AVX2 and FMA. Zero-sized; only [`Avx2Fma::detect`]
/// creates one. Rust never contracts `a·b + c` into an FMA on its own, so code compiled
/// with FMA enabled rounds as the portable build does unless it calls FMA explicitly.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Avx2Fma(());

impl Avx2Fma {
    /// The proof, when the CPU has AVX2 and FMA (always `None` off x86_64).
    #[must_use]
    #[inline]
    pub fn detect() -> Option<Self> {
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
            return Some(Self(()));
        }
        None
    }
}

impl Simd for Avx2Fma {
    #[inline(always)]
    fn avx2(self) -> Option<Avx2> {
        Some(Avx2(()))
    }
}

impl Vectorize for Avx2Fma {
    #[inline(always)]
    fn vectorize<R>(self, f: impl FnOnce(Self) -> R) -> R {
        #[cfg(target_arch = "x86_64")]
        {
            #[target_feature(enable = "avx2,fma")]
            fn with_avx2_fma<R>(t: Avx2Fma, f: impl FnOnce(Avx2Fma) -> R) -> R {
                f(t)
            }
            // SAFETY: an `Avx2Fma` exists only where `Avx2Fma::detect` found AVX2 and FMA.
            unsafe { with_avx2_fma(self, f) }
        }
        #[cfg(not(target_arch = "x86_64"))]
        f(self)
    }
}

/// Runs `body` with `s` bound to the stored token of `$simd` (an `Option` of a
/// [`Vectorize`] token): with the token inside a function compiled for its features, or
/// with `s` = [`Portable`](crate::simd::Portable) when there is none. `body` is written once
/// and built twice, so it must compile for both (a kernel generic over
/// [`Simd`](crate::simd::Simd)).
#[macro_export]
macro_rules! dispatch {
    ($simd:expr, |$s:ident| $body:expr) => {
        match $simd {
            ::core::option::Option::Some($s) => $crate::simd::Vectorize::vectorize(
                $s,
                #[inline(always)]
                move |$s| $body,
            ),
            ::core::option::Option::None => {
                let $s = $crate::simd::Portable;
                $body
            }
        }
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The tokens are free to store and carry: no bytes, and `Option` of one is a flag.
    #[test]
    fn tokens_are_zero_sized() {
        assert_eq!(size_of::<Avx2>(), 0);
        assert_eq!(size_of::<Avx2Fma>(), 0);
        assert_eq!(size_of::<Option<Avx2>>(), 1);
    }

    /// Dispatch runs the body once, with the level the token says.
    #[test]
    fn dispatch_takes_the_stored_level() {
        let level = |s: Option<Avx2>| crate::dispatch!(s, |t| t.avx2().is_some());
        assert!(!level(None));
        assert_eq!(level(Avx2::detect()), Avx2::detect().is_some());
        let fma = Avx2Fma::detect();
        assert_eq!(
            crate::dispatch!(fma, |t| t.avx2()),
            fma.map(|_| Avx2::detect().expect("FMA detection implies AVX2"))
        );
    }
}
