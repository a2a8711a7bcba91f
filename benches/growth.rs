//! A 41-point sweep of G_r against the std of a normal speed spread (fig 7/9
//! style, 0..10 %), against a naive baseline measured in the same run: the
//! slow adaptive reference of `tests/library/growth_common.rs` (adaptive Gauss-Legendre with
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

#[path = "../tests/library/growth_common.rs"]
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

/// A pool of one thread: the track cases are timed on one core (the issue's
/// figures are per G_r, parallelism not counted).
fn one_thread() -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
}

/// One G_r (5 % normal spread) on a physical model with a track, as
/// `growth --physical` computes it, everything it needs included: the
/// physical file parsed and derived (k_c, K_b, the track), the receptance
/// table over the band's wheel frequencies (with its interpolation check),
/// then the search and quadrature of `growth::receptance`, on ONE thread.
/// `support` is "continuous" or "discrete" (60E1, the example file's
/// parameters, midspan, contact filter on). The issue asks for < 20 ms
/// (continuous) and < 50 ms (discrete); `table1_one_gr_one_thread` is the
/// modal baseline of the same run.
fn track_one_gr(text: &str) -> f64 {
    track_one_gr_with(
        text,
        &SpeedDistribution::Normal {
            std: black_box(0.05),
        },
    )
}

/// [`track_one_gr`] under the speed distribution `dist`.
fn track_one_gr_with(text: &str, dist: &SpeedDistribution) -> f64 {
    use corrugation::growth::receptance::{Band, growth_rate_on};
    use corrugation::growth::track_report::tabulated;
    let d = corrugation::physical::track::derive_track(text, None, None).unwrap();
    let dist = dist.clone();
    let band = Band::default();
    let (tf, _) = tabulated(&d.transfer, &band, &dist).unwrap();
    growth_rate_on(&tf, tf.mean_speed(), &dist, &band, tf.grid_step())
        .unwrap()
        .growth_rate
}

/// The example file with its support replaced.
fn example_with(support: &str) -> String {
    include_str!("../examples/track-60e1-physical.toml").replace(
        "support = \"discrete\"",
        &format!("support = \"{support}\""),
    )
}

/// One G_r on the continuous 60E1 track (see [`track_one_gr`]).
#[divan::bench(sample_count = 10)]
fn track_continuous_one_gr_one_thread(bencher: divan::Bencher) {
    let text = example_with("continuous");
    let pool = one_thread();
    bencher.bench_local(|| pool.install(|| track_one_gr(black_box(&text))));
}

/// One G_r on the discrete 60E1 track (see [`track_one_gr`]).
#[divan::bench(sample_count = 10)]
fn track_discrete_one_gr_one_thread(bencher: divan::Bencher) {
    let text = example_with("discrete");
    let pool = one_thread();
    bencher.bench_local(|| pool.install(|| track_one_gr(black_box(&text))));
}

/// One G_r on the discrete 60E1 track at constant speed (see
/// [`track_one_gr`]): the one-wheel baseline of
/// [`track_discrete_train4_gr_constant_one_thread`].
#[divan::bench(sample_count = 10)]
fn track_discrete_one_gr_constant_one_thread(bencher: divan::Bencher) {
    let text = example_with("discrete");
    let pool = one_thread();
    bencher.bench_local(|| {
        pool.install(|| track_one_gr_with(black_box(&text), &SpeedDistribution::Constant))
    });
}

/// One G_r per train pass of the four-axle metro car of
/// examples/train-metro-car.toml (wheels at 0, 2.5, 12.6 and 15.1 m) on
/// the discrete 60E1 track of the example file (midspan, contact filter
/// on), as `growth --physical FILE --train CAR` computes its peak,
/// everything it needs included: the track and the train derived, the
/// rail's transfer receptances tabulated over the band's wheel
/// frequencies (with their interpolation check), then the fine scan,
/// refinement, quadrature and table-error term of
/// [`corrugation::growth::train::TrainPass`], on ONE thread. The issue
/// asks for at most 4 times the one wheel's G_r of the same run
/// ([`track_discrete_one_gr_one_thread`] for the 5 % normal spread,
/// [`track_discrete_one_gr_constant_one_thread`] at constant speed).
fn track_train4_gr(text: &str, dist: &SpeedDistribution) -> f64 {
    use corrugation::growth::receptance::Band;
    use corrugation::growth::report::GrowthRequest;
    use corrugation::growth::source::PassModel;
    use corrugation::growth::train::TrainPass;
    let d = corrugation::physical::track::derive_track(text, None, None).unwrap();
    let mut p = corrugation::plausible::Plausibility::strict();
    let train = corrugation::train::Train::from_toml_str(
        include_str!("../examples/train-metro-car.toml"),
        &mut p,
    )
    .unwrap();
    let t = corrugation::physical::train::derive_train(&d, &train).unwrap();
    let name = match dist {
        SpeedDistribution::Constant => "constant",
        _ => "normal",
    };
    let request = GrowthRequest::named(name);
    let pass = TrainPass::new(&d, &t, &Band::default(), dist, &request).unwrap();
    pass.peak(dist).unwrap().growth_rate
}

/// The four-axle car at a 5 % normal spread (see [`track_train4_gr`]).
#[divan::bench(sample_count = 10)]
fn track_discrete_train4_gr_one_thread(bencher: divan::Bencher) {
    let text = example_with("discrete");
    let pool = one_thread();
    let dist = SpeedDistribution::Normal { std: 0.05 };
    bencher.bench_local(|| pool.install(|| track_train4_gr(black_box(&text), &dist)));
}

/// The four-axle car at constant speed (see [`track_train4_gr`]).
#[divan::bench(sample_count = 10)]
fn track_discrete_train4_gr_constant_one_thread(bencher: divan::Bencher) {
    let text = example_with("discrete");
    let pool = one_thread();
    let dist = SpeedDistribution::Constant;
    bencher.bench_local(|| pool.install(|| track_train4_gr(black_box(&text), &dist)));
}

/// The modal baseline beside the track: one G_r (5 % normal) of the
/// `table1` preset, one thread.
#[divan::bench(sample_count = 20)]
fn table1_one_gr_one_thread(bencher: divan::Bencher) {
    let pool = one_thread();
    bencher.bench_local(|| {
        pool.install(|| {
            let m = corrugation::physical::table1_model();
            let d = SpeedDistribution::Normal {
                std: black_box(0.05),
            };
            growth_rate(&m, &d, &GrowthOptions::default())
                .unwrap()
                .growth_rate
        })
    });
}

/// The receptance table alone of [`track_discrete_one_gr_one_thread`]
/// (the split of its cost: table against search and quadrature).
#[divan::bench(sample_count = 10)]
fn track_discrete_table_only_one_thread(bencher: divan::Bencher) {
    use corrugation::growth::receptance::Band;
    use corrugation::growth::track_report::tabulated;
    let pool = one_thread();
    bencher.bench_local(|| {
        pool.install(|| {
            let d = corrugation::physical::track::derive_track(
                include_str!("../examples/track-60e1-physical.toml"),
                None,
                None,
            )
            .unwrap();
            let dist = SpeedDistribution::Normal {
                std: black_box(0.05),
            };
            let (_, tab) = tabulated(&d.transfer, &Band::default(), &dist).unwrap();
            tab.map_or(0, |t| t.points)
        })
    });
}
