//! The plans against the direct sums of the DFT, X_k = sum_j x_j
//! e^{-+2 pi i j k / n}, and the real plans against their inverses.
//!
//! An integration test, not unit tests in `src/lib.rs`: the library's
//! unit-test build compiled all of rustfft's and realfft's algorithms for
//! f64 a second time (26 s of CPU in CI) for what its public functions
//! test alone (`[lib] test = false` in Cargo.toml).

use corrugation_fft::num_complex::Complex64;
use corrugation_fft::{complex_pair, real_forward, real_inverse, real_pair};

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
