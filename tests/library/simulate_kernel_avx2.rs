//! The fast kernel on the AVX2 instruction set (`Simd::Avx2`) against the
//! one-pass reference: identical bits, where the CPU has AVX2 + FMA (and a
//! clear refusal where it does not).

use crate::simulate_kernel_common;

use corrugation::modal::ModalModel;
use corrugation::multipass::{Simd, SimulationOptions, simulate};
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
        if Simd::Avx2.is_available() {
            let (r, f) =
                reference_and_fast_bits(Simd::Avx2, modes, points, passes, block, skew, threads, seed);
            prop_assert_eq!(r, f);
        } else {
            let options = SimulationOptions { simd: Simd::Avx2, ..SimulationOptions::default() };
            let e = simulate(&ModalModel::example(1e-4), 2e-4, &[0.0; 8], &[1.0], &options)
                .unwrap_err()
                .to_string();
            prop_assert!(e.contains("avx2") && e.contains("lacks"), "{}", e);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(16))]
    /// Rational sections (numerators, real poles, overdamped pairs; 1 to 24
    /// of them: the kernel looping over modes) give the reference's bits for
    /// every sub-block size, skew, thread count and track length.
    #[test]
    fn fast_avx2_sections_equal_reference_bitwise(
        sections in 1usize..=24,
        points in prop_oneof![2usize..400, 1000usize..2200],
        passes in 1usize..40,
        block in 1usize..=32,
        skew in 1usize..=6,
        threads in 1usize..=2,
        seed in 0u64..1000,
    ) {
        if Simd::Avx2.is_available() {
            let (r, f) = simulate_kernel_common::section_reference_and_fast_bits(
                Simd::Avx2, sections, points, passes, block, skew, threads, seed,
            );
            prop_assert_eq!(r, f);
        }
    }
}

/// The AVX2 modal kernel past its ramp runs chunk by chunk over blocks of
/// 256 steps: every mode count 1-4 with sub-blocks of one to four chunks,
/// three of them active under a four-chunk kernel (17-24 passes), the last
/// chunk partly filled, tracks longer than a block and than a pipeline
/// segment (1,024 steps), one and two threads, give the reference's bits.
#[test]
fn avx2_blocked_chunks_equal_reference_bitwise() {
    if !Simd::Avx2.is_available() {
        return;
    }
    for (modes, block, passes) in [
        (2, 20, 41),
        (1, 24, 30),
        (3, 16, 35),
        (4, 8, 9),
        (2, 32, 70),
    ] {
        for (points, skew, threads) in [(1300, 3, 2), (700, 6, 1), (2500, 1, 2)] {
            let (r, f) =
                reference_and_fast_bits(Simd::Avx2, modes, points, passes, block, skew, threads, 7);
            assert_eq!(
                r, f,
                "modes {modes} block {block} passes {passes} points {points} skew {skew} threads {threads}"
            );
        }
    }
}
