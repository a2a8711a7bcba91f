//! A second, independent method for the discretely supported rail, shared
//! by `tests/track_physics.rs` and `benches/track.rs`: the direct dense
//! solution of a finite row of N supports around the load on the infinite
//! free rail (the free-rail Green's function superposition of Heckl 1995 and
//! Thompson, *Railway Noise and Vibration*, ch. 3):
//!
//! u_m + Z sum_p G(x_m - x_p) u_p = G(x_m - x_F),
//! w(x) = G(x - x_F) - Z sum_p G(x - x_p) u_p,
//!
//! with G the free rail's point-force Green's function, Z the seat's dynamic
//! stiffness and u_p the rail displacement at support p. The row is cut off
//! after N supports (the library's solution is for an infinite row).

#![allow(dead_code)]

use corrugation::track::Track;
use corrugation::track::timoshenko::Beam;
use num_complex::Complex64;

/// The receptance (m/N) at `load + distance` for a unit force at `load` (m
/// past the middle support), with `supports` supports (odd) centred on the
/// load's bay, at `frequency_hz` > 0.
pub fn dense_receptance(
    track: &Track,
    load: f64,
    distance: f64,
    frequency_hz: f64,
    supports: usize,
) -> Complex64 {
    let omega = std::f64::consts::TAU * frequency_hz;
    let beam = Beam::new(&track.rail, track.rail_loss_factor);
    let z = track.support.dynamic_stiffness(omega);
    let free = Complex64::new(0.0, 0.0);
    let green = |x: f64| beam.green(omega, free, x);
    let spacing = track.sleeper_spacing;
    let half = (supports / 2) as i64;
    let positions: Vec<f64> = (-half..=half).map(|n| n as f64 * spacing).collect();
    // G((m - p) L) for m - p in -(n-1)..=(n-1): a Toeplitz matrix.
    let n = positions.len();
    let lags: Vec<Complex64> = (0..n).map(|d| green(d as f64 * spacing)).collect();
    let mut a = vec![Complex64::new(0.0, 0.0); n * n];
    for m in 0..n {
        for p in 0..n {
            a[m * n + p] = z * lags[m.abs_diff(p)];
        }
        a[m * n + m] += 1.0;
    }
    let rhs: Vec<Complex64> = positions.iter().map(|&x| green(x - load)).collect();
    let u = solve(a, rhs, n);
    let x = load + distance;
    let sum: Complex64 = positions
        .iter()
        .zip(&u)
        .map(|(&xp, &up)| green(x - xp) * up)
        .sum();
    green(x - load) - z * sum
}

/// Solves the dense n x n system `a` x = `b` (row-major) by Gaussian
/// elimination with partial pivoting.
pub fn solve(mut a: Vec<Complex64>, mut b: Vec<Complex64>, n: usize) -> Vec<Complex64> {
    for k in 0..n {
        let p = (k..n)
            .max_by(|&i, &j| a[i * n + k].norm().total_cmp(&a[j * n + k].norm()))
            .unwrap();
        if p != k {
            for j in 0..n {
                a.swap(k * n + j, p * n + j);
            }
            b.swap(k, p);
        }
        let pivot = a[k * n + k];
        let (top, bottom) = a.split_at_mut((k + 1) * n);
        let row_k = &top[k * n..];
        for i in 0..n - k - 1 {
            let row_i = &mut bottom[i * n..(i + 1) * n];
            let f = row_i[k] / pivot;
            if f == Complex64::new(0.0, 0.0) {
                continue;
            }
            for j in k..n {
                row_i[j] -= f * row_k[j];
            }
            b[k + 1 + i] = b[k + 1 + i] - f * b[k];
        }
    }
    let mut x = vec![Complex64::new(0.0, 0.0); n];
    for k in (0..n).rev() {
        let s: Complex64 = (k + 1..n).map(|j| a[k * n + j] * x[j]).sum();
        x[k] = (b[k] - s) / a[k * n + k];
    }
    x
}
