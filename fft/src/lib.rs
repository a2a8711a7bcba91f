//! The FFT plans of `corrugation`: rustfft's complex FFTs and realfft's
//! real FFTs of f64, made here and handed out as trait objects.
//!
//! Why a crate of its own: the planners are generic over the float type,
//! so every crate that calls `FftPlanner::<f64>::new()` compiles all of
//! rustfft's algorithms for f64 itself (the butterflies, the SSE and AVX
//! paths, Bluestein's and Rader's algorithms). In the core library that
//! was about a quarter of its LLVM IR (`cargo llvm-lines`: 448,000 of
//! 1,940,000 lines), compiled twice, once for the library and once for
//! its unit tests (docs/architecture.md, "Build and CI time"). Behind the
//! plain functions below they are compiled once, in this crate; a plan is
//! used through its trait object (`process`, `process_with_scratch`, the
//! scratch lengths), as before. The plans are rustfft's and realfft's
//! own, chosen by their planners at run time (AVX, SSE or scalar), so
//! every FFT gives the bits it gave when the core planned it itself.
//!
//! ```
//! use corrugation_fft::{num_complex::Complex64, real_pair};
//! // A cosine of 3 cycles over 16 points: bin 3 holds n / 2, the rest 0.
//! let n = 16;
//! let (forward, inverse) = real_pair(n);
//! let mut x: Vec<f64> = (0..n)
//!     .map(|j| (std::f64::consts::TAU * 3.0 * j as f64 / n as f64).cos())
//!     .collect();
//! let original = x.clone();
//! let mut spectrum = forward.make_output_vec();
//! forward.process(&mut x, &mut spectrum).unwrap();
//! assert!((spectrum[3] - Complex64::new(8.0, 0.0)).norm() < 1e-12);
//! // realfft's inverse is unnormalised: n times the input.
//! let mut back = inverse.make_output_vec();
//! inverse.process(&mut spectrum, &mut back).unwrap();
//! for (b, o) in back.iter().zip(&original) {
//!     assert!((b / n as f64 - o).abs() < 1e-12);
//! }
//! ```

use std::sync::Arc;

pub use realfft::{ComplexToReal, RealToComplex};
pub use rustfft::Fft;
pub use rustfft::num_complex;

/// realfft's forward real FFT of `len` points (len real values to len / 2
/// + 1 complex bins, unnormalised: X_k = sum_j x_j e^{-2 pi i j k / len}).
pub fn real_forward(len: usize) -> Arc<dyn RealToComplex<f64>> {
    realfft::RealFftPlanner::<f64>::new().plan_fft_forward(len)
}

/// realfft's inverse real FFT of `len` points (len / 2 + 1 bins to len
/// real values, unnormalised: x_j = sum_k X_k e^{2 pi i j k / len} over
/// the full spectrum, len times the input of [`real_forward`]).
pub fn real_inverse(len: usize) -> Arc<dyn ComplexToReal<f64>> {
    realfft::RealFftPlanner::<f64>::new().plan_fft_inverse(len)
}

/// The forward and inverse real FFTs of `len` points from one planner (the
/// inverse reuses what the forward plan made), as [`real_forward`] and
/// [`real_inverse`].
pub fn real_pair(len: usize) -> (Arc<dyn RealToComplex<f64>>, Arc<dyn ComplexToReal<f64>>) {
    let mut planner = realfft::RealFftPlanner::<f64>::new();
    (planner.plan_fft_forward(len), planner.plan_fft_inverse(len))
}

/// rustfft's forward and inverse complex FFTs of `len` points from one
/// planner (unnormalised: X_k = sum_j x_j e^{-+2 pi i j k / len}).
pub fn complex_pair(len: usize) -> (Arc<dyn Fft<f64>>, Arc<dyn Fft<f64>>) {
    let mut planner = rustfft::FftPlanner::<f64>::new();
    (planner.plan_fft_forward(len), planner.plan_fft_inverse(len))
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_complex::Complex64;

    /// The direct sum X_k = sum_j x_j e^{sign 2 pi i j k / n}.
    fn dft(x: &[Complex64], sign: f64) -> Vec<Complex64> {
        let n = x.len();
        (0..n)
            .map(|k| {
                (0..n)
                    .map(|j| {
                        let a = sign * std::f64::consts::TAU * (j * k % n) as f64 / n as f64;
                        x[j] * Complex64::new(a.cos(), a.sin())
                    })
                    .sum()
            })
            .collect()
    }

    fn signal(n: usize) -> Vec<f64> {
        (0..n).map(|j| ((j * 7 + 3) % 11) as f64 - 4.5).collect()
    }

    /// Lengths of every kind the planners treat apart: powers of two, mixed
    /// radices, primes (Rader's, Bluestein's), odd lengths for the real FFT.
    const LENGTHS: [usize; 9] = [1, 2, 8, 12, 30, 64, 97, 210, 1031];

    #[test]
    fn complex_plans_are_the_direct_sums() {
        for n in LENGTHS {
            let x: Vec<Complex64> = (signal(n).iter().zip(signal(n).iter().rev()))
                .map(|(&a, &b)| Complex64::new(a, b))
                .collect();
            let (forward, inverse) = complex_pair(n);
            let (mut f, mut i) = (x.clone(), x.clone());
            forward.process(&mut f);
            inverse.process(&mut i);
            let tol = 1e-12 * n as f64 * 10.0;
            for (got, want) in f.iter().zip(dft(&x, -1.0)) {
                assert!((got - want).norm() <= tol, "n {n}: {got} against {want}");
            }
            for (got, want) in i.iter().zip(dft(&x, 1.0)) {
                assert!((got - want).norm() <= tol, "n {n}: {got} against {want}");
            }
        }
    }

    #[test]
    fn real_plans_are_the_direct_sums_and_invert() {
        for n in LENGTHS.into_iter().filter(|&n| n > 1) {
            let x = signal(n);
            let want = dft(
                &x.iter()
                    .map(|&v| Complex64::new(v, 0.0))
                    .collect::<Vec<_>>(),
                -1.0,
            );
            let tol = 1e-12 * n as f64 * 10.0;
            for (forward, inverse) in [real_pair(n), (real_forward(n), real_inverse(n))] {
                let mut input = x.clone();
                let mut spectrum = forward.make_output_vec();
                forward.process(&mut input, &mut spectrum).unwrap();
                assert_eq!(spectrum.len(), n / 2 + 1);
                for (got, want) in spectrum.iter().zip(&want) {
                    assert!((got - want).norm() <= tol, "n {n}: {got} against {want}");
                }
                let mut back = inverse.make_output_vec();
                inverse.process(&mut spectrum, &mut back).unwrap();
                for (b, v) in back.iter().zip(&x) {
                    assert!((b / n as f64 - v).abs() <= tol, "n {n}: {b} against {v}");
                }
            }
        }
    }
}
