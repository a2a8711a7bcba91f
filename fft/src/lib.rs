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
