//! Hot loops compiled for the widest vectors the processor has.
//!
//! The crate is built for the x86-64 baseline (SSE2), so that one binary runs everywhere.
//! A loop over particles or pairs written so that it vectorises then runs two numbers at a
//! time; [`widest!`] compiles it again for AVX-512F and for AVX2, and runs the widest
//! version the processor has (checked at run time, once per call: a cached flag). Vector
//! additions, products, divisions and square roots round as the scalar ones, and Rust never
//! fuses a product and a sum into one multiply-add by itself, so every version computes the
//! same bits: results do not depend on the processor. The drift of `bench collapse` on one
//! thread took half the time with AVX-512 than with SSE2 (BENCHMARKS.md, session 17).

/// In an `impl` block: `$vis fn $name(&self, args) -> R`, which runs `self.$any(args)`
/// (an `#[inline(always)]` method, so that it is compiled into each version) as `$wide`
/// for AVX-512F, as `$avx2` for AVX2, or as it is.
macro_rules! widest {
    ($(#[$m:meta])* $vis:vis fn $name:ident = $any:ident / $wide:ident / $avx2:ident
        (&self $(, $a:ident : $t:ty)* $(,)?) $(-> $r:ty)?) => {
        $(#[$m])*
        $vis fn $name(&self $(, $a: $t)*) $(-> $r)? {
            #[cfg(target_arch = "x86_64")]
            {
                if std::is_x86_feature_detected!("avx512f") {
                    // SAFETY: the processor has AVX-512F (checked just above).
                    return unsafe { self.$wide($($a),*) };
                }
                if std::is_x86_feature_detected!("avx2") {
                    // SAFETY: the processor has AVX2 (checked just above).
                    return unsafe { self.$avx2($($a),*) };
                }
            }
            self.$any($($a),*)
        }

        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = "avx512f")]
        fn $wide(&self $(, $a: $t)*) $(-> $r)? {
            self.$any($($a),*)
        }

        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = "avx2")]
        fn $avx2(&self $(, $a: $t)*) $(-> $r)? {
            self.$any($($a),*)
        }
    };
}
pub(crate) use widest;
