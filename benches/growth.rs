//! A 41-point sweep of G_r against the std of a normal speed spread (fig 7/9
//! style, 0..10 %), against a naive baseline measured in the same run: the
//! slow adaptive reference of `tests/growth_common` (adaptive Gauss-Legendre with
//! no knowledge of the resonances, like a general-purpose `quad`, over a
//! dense 0.05 Hz frequency grid plus golden-section refinement), which the
//! reference tests show agrees with the fast path to ~1e-14. The baseline is
//! timed for ONE sweep point (5 % std); multiply by 41 for a sweep.
//!
//! Run: `cargo bench --bench growth`.

use corrugation::growth::{GrowthOptions, SpreadMeasure, growth_rate, sweep};
use corrugation::pass::PassTransfer;
use corrugation::speed::{Family, SpeedDistribution, Spread};
use divan::black_box;

#[path = "../tests/growth_common/mod.rs"]
mod reference;

fn main() {
    divan::main();
}

/// The fast path: 41 points, rayon over points (all cores).
#[divan::bench(sample_count = 20)]
fn sweep_41_points_parallel() -> f64 {
    let m = reference::example(2e-7);
    let s = sweep(
        &m,
        Family::Normal,
        SpreadMeasure::Std,
        black_box(0.1),
        41,
        &GrowthOptions::default(),
    )
    .unwrap();
    s.growth_rate[40]
}

/// The fast path on one thread.
#[divan::bench(sample_count = 20)]
fn sweep_41_points_one_thread() -> f64 {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let m = reference::example(2e-7);
    pool.install(|| {
        sweep(
            &m,
            Family::Normal,
            SpreadMeasure::Std,
            black_box(0.1),
            41,
            &GrowthOptions::default(),
        )
        .unwrap()
        .growth_rate[40]
    })
}

/// The fast path, one point (5 % std), one thread: the per-point cost.
#[divan::bench(sample_count = 50)]
fn one_point_fast() -> f64 {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let m = reference::example(2e-7);
    let d = SpeedDistribution::symmetric(Family::Normal, Spread::Std(black_box(0.05))).unwrap();
    pool.install(|| {
        growth_rate(&m, &d, &GrowthOptions::default())
            .unwrap()
            .growth_rate
    })
}

/// The naive baseline, one point (5 % std), one thread.
#[divan::bench(sample_count = 3, sample_size = 1)]
fn one_point_naive_adaptive_reference() -> f64 {
    let m = reference::example(2e-7);
    let tf = PassTransfer::new(&m);
    let d = SpeedDistribution::symmetric(Family::Normal, Spread::Std(black_box(0.05))).unwrap();
    let r = reference::Reference::new();
    r.peak(&tf, &d, 250.0, 420.0, 3401).1.exp_m1()
}
