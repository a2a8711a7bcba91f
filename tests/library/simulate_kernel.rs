//! The fast wavefront kernel against the one-pass reference: identical bits,
//! with the instruction set chosen automatically and with AVX-512 asked for
//! explicitly (`SimulationOptions::simd`); an instruction set the CPU lacks
//! is refused with a clear message.

use crate::simulate_kernel_common;

use corrugation::modal::ModalModel;
use corrugation::multipass::{Simd, SimulationOptions, Simulator};
use proptest::prelude::*;
use simulate_kernel_common::reference_and_fast_bits;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    /// Every mode count (1-4 take the SIMD path, 5 the fallback), sub-block
    /// size (one, two or four SIMD chunks, partly filled), skew, thread count (the
    /// two-thread pipeline) and track length (shorter than the wavefront's
    /// ramp, and longer than a pipeline segment) gives the reference's bits.
    #[test]
    fn fast_equals_reference_bitwise(
        modes in 1usize..=5,
        points in prop_oneof![2usize..400, 1000usize..3000],
        passes in 1usize..80,
        block in 1usize..=32,
        skew in 1usize..=6,
        threads in 1usize..=2,
        seed in 0u64..1000,
    ) {
        let (r, f) =
            reference_and_fast_bits(Simd::Auto, modes, points, passes, block, skew, threads, seed);
        prop_assert_eq!(r, f);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]
    /// The same with AVX-512 asked for explicitly, where the CPU has it.
    #[test]
    fn fast_avx512_equals_reference_bitwise(
        modes in 1usize..=5,
        points in prop_oneof![2usize..400, 1000usize..3000],
        passes in 1usize..80,
        block in 1usize..=32,
        skew in 1usize..=6,
        threads in 1usize..=2,
        seed in 0u64..1000,
    ) {
        if Simd::Avx512.is_available() {
            let (r, f) = reference_and_fast_bits(
                Simd::Avx512, modes, points, passes, block, skew, threads, seed,
            );
            prop_assert_eq!(r, f);
        }
    }
}

/// Auto resolves to the best instruction set; one the CPU lacks is refused
/// by `Simulator::new` with a message naming it, never run.
#[test]
fn an_instruction_set_the_cpu_lacks_is_refused() {
    let m = ModalModel::example(1e-4);
    let best = Simd::Auto.resolve().unwrap();
    assert!(best.is_available() && best != Simd::Auto);
    if Simd::Avx512.is_available() {
        assert_eq!(best, Simd::Avx512);
    }
    for simd in Simd::ALL {
        let options = SimulationOptions {
            simd,
            ..SimulationOptions::default()
        };
        let made = Simulator::new(&m, 2e-4, options);
        if simd.is_available() {
            assert!(made.is_ok(), "{simd}");
        } else {
            let e = made.unwrap_err().to_string();
            assert!(e.contains(simd.name()) && e.contains("lacks"), "{e}");
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(16))]
    /// Rational sections (numerators, real poles, overdamped pairs; 1 to 24
    /// of them: the kernel looping over modes) give the reference's bits for
    /// every sub-block size, skew, thread count and track length.
    #[test]
    fn fast_sections_equal_reference_bitwise(
        sections in 1usize..=24,
        points in prop_oneof![2usize..400, 1000usize..2200],
        passes in 1usize..40,
        block in 1usize..=32,
        skew in 1usize..=6,
        threads in 1usize..=2,
        seed in 0u64..1000,
    ) {
        if Simd::Auto.is_available() {
            let (r, f) = simulate_kernel_common::section_reference_and_fast_bits(
                Simd::Auto, sections, points, passes, block, skew, threads, seed,
            );
            prop_assert_eq!(r, f);
        }
    }
}
