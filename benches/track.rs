//! Cost of the discrete track's receptance: 2,000 driving-point receptances
//! (20-3000 Hz) of the example track (the target: well under a
//! second) by the exact periodic (Floquet) solution, against a baseline
//! measured in the same run: the direct dense solution of 401 supports
//! around the load for the same 2,000 frequencies (one 401 x 401 complex
//! solve per frequency, `tests/library/track_common.rs`).

#[path = "../tests/library/track_common.rs"]
mod track_common;

use corrugation::track::Track;

fn main() {
    divan::main();
}

fn frequencies() -> Vec<f64> {
    (0..2000)
        .map(|i| 20.0 * 150f64.powf(i as f64 / 1999.0))
        .collect()
}

#[divan::bench]
fn floquet_2000_frequencies(b: divan::Bencher) {
    let track = Track::example();
    let f = frequencies();
    b.bench(|| track.receptances(divan::black_box(0.3), 0.0, &f));
}

/// The baseline: one sample (one to two minutes), the same frequencies.
#[divan::bench(sample_count = 1, sample_size = 1)]
fn baseline_dense_401_supports_2000_frequencies(b: divan::Bencher) {
    let track = Track::example();
    let f = frequencies();
    b.bench(|| {
        f.iter()
            .map(|&f| track_common::dense_receptance(&track, divan::black_box(0.3), 0.0, f, 401))
            .collect::<Vec<_>>()
    });
}
