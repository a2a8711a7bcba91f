//! The fast kernel forced to the `avx2` path (CORRUGATION_SIMD=avx2) against
//! the one-pass reference: identical bits. One test per process: the level
//! is read once.

mod simulate_kernel_common;

use proptest::prelude::*;
use simulate_kernel_common::reference_and_fast_bits;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]
    /// Every mode count (1-4 take the SIMD path, 5 the fallback), sub-block
    /// size (one, two or four SIMD chunks, partly filled), skew, thread count (the
    /// two-thread pipeline) and track length (shorter than the wavefront's
    /// ramp, and longer than a pipeline segment) gives the reference's bits.
    #[test]
    fn fast_avx2_equals_reference_bitwise(
        modes in 1usize..=5,
        points in prop_oneof![2usize..400, 1000usize..3000],
        passes in 1usize..80,
        block in 1usize..=32,
        skew in 1usize..=6,
        threads in 1usize..=2,
        seed in 0u64..1000,
    ) {
        // SAFETY: set before any simulation in this process, and this file
        // has no other test running concurrently.
        unsafe { std::env::set_var("CORRUGATION_SIMD", "avx2") };
        let (r, f) = reference_and_fast_bits(modes, points, passes, block, skew, threads, seed);
        prop_assert_eq!(r, f);
        // avx2 where the CPU has it (none on a CPU without AVX2 + FMA).
        prop_assert_ne!(corrugation::multipass::simd_path(), "avx512");
    }
}
