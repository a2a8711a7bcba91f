//! Cost of vector fitting the pass transfer's dynamic part
//! D = k_c G / (1 + k_c G) of the discrete example track (midspan, rigid
//! 600 kg wheel, k_c = 1.25e9 N/m, 400 samples over 20-3000 Hz, D(0) = 1;
//! the target: under 1 s), and the cost of evaluating the fit
//! against the direct receptance at 2,000 frequencies, measured in the
//! same run (the baseline: `Track::receptances`, the exact Floquet
//! solution).
//!
//! The example track's hysteretic loss factors leave the relocated poles
//! alone a causality floor near 2e-3 (`tests/library/fit.rs`); the comb of real
//! poles (`fit::FitOptions::comb_poles`) takes it below 1e-3:
//! `fit_to_1e_3` is the case (the default options),
//! `fit_to_1e_3_without_comb_refused` the full search to `max_order` 40
//! without the comb that ends in the refusal (the old worst case),
//! `fit_to_2_5e_3` a looser tolerance, and `fit_support_loss_0_1_to_1e_3`
//! the same track with its pad and ballast loss factors at 0.1.

use corrugation::fit::{FitOptions, RationalFit, vector_fit};
use corrugation::track::Track;
use num_complex::Complex64;

fn main() {
    divan::main();
}

fn grid(n: usize) -> Vec<f64> {
    (0..n)
        .map(|k| 20.0 * 150f64.powf(k as f64 / (n - 1) as f64))
        .collect()
}

fn track_d(track: &Track, f_hz: &[f64]) -> Vec<Complex64> {
    let kc = 1.25e9;
    f_hz.iter()
        .map(|&f| {
            let w = std::f64::consts::TAU * f;
            let g = Complex64::new(-1.0 / (600.0 * w * w), 0.0) + track.receptance(0.3, 0.0, f);
            kc * g / (1.0 + kc * g)
        })
        .collect()
}

fn options(tolerance: f64) -> FitOptions {
    FitOptions {
        tolerance,
        unit_dc: true,
        ..FitOptions::default()
    }
}

#[divan::bench(sample_count = 10)]
fn fit_to_1e_3(b: divan::Bencher) {
    let f = grid(400);
    let d = track_d(&Track::example(), &f);
    b.bench(|| vector_fit(divan::black_box(&f), &d, &options(1e-3)).unwrap());
}

#[divan::bench(sample_count = 10)]
fn fit_to_1e_3_without_comb_refused(b: divan::Bencher) {
    let f = grid(400);
    let d = track_d(&Track::example(), &f);
    let without = FitOptions {
        comb_poles: 0,
        ..options(1e-3)
    };
    b.bench(|| vector_fit(divan::black_box(&f), &d, &without).is_err());
}

#[divan::bench(sample_count = 10)]
fn fit_to_2_5e_3(b: divan::Bencher) {
    let f = grid(400);
    let d = track_d(&Track::example(), &f);
    b.bench(|| vector_fit(divan::black_box(&f), &d, &options(2.5e-3)).unwrap());
}

#[divan::bench(sample_count = 10)]
fn fit_support_loss_0_1_to_1e_3(b: divan::Bencher) {
    let mut track = Track::example();
    track.support.pad_loss_factor = 0.1;
    track.support.ballast_loss_factor = 0.1;
    let f = grid(400);
    let d = track_d(&track, &f);
    b.bench(|| vector_fit(divan::black_box(&f), &d, &options(1e-3)).unwrap());
}

fn fitted() -> RationalFit {
    let f = grid(400);
    vector_fit(&f, &track_d(&Track::example(), &f), &options(2.5e-3)).unwrap()
}

#[divan::bench]
fn eval_fit_2000_frequencies(b: divan::Bencher) {
    let fit = fitted();
    let f = grid(2000);
    b.bench(|| {
        f.iter()
            .map(|&f| fit.eval_hz(divan::black_box(f)))
            .collect::<Vec<_>>()
    });
}

/// The baseline: the direct receptance at the same 2,000 frequencies.
#[divan::bench]
fn baseline_receptance_2000_frequencies(b: divan::Bencher) {
    let track = Track::example();
    let f = grid(2000);
    b.bench(|| track.receptances(divan::black_box(0.3), 0.0, &f));
}
