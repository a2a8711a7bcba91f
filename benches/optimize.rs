//! Cost of the optimal speed policy (minimax LP with cutting planes) against
//! a baseline measured in the same run: one G_r evaluation of the uniform
//! distribution on the same limits by the growth analysis. Also the
//! verification of a mixture, and its grid's maxima by the exact scan (the
//! baseline) and ranked by the modes' bounded scan.

use corrugation::growth::{GrowthOptions, growth_rate};
use corrugation::optimize::mixture::{log_grid_with_seeds, refined_maxima, scanned_maxima};
use corrugation::optimize::{
    LpPath, MeanConstraint, ModalPolicyPass, OptimizeSettings, PolicyLimits, SpeedMixture,
    cutting_planes_with, optimal_policy, verify_mixture,
};
use corrugation::speed::SpeedDistribution;
use corrugation::{ModalModel, PassTransfer};

fn main() {
    divan::main();
}

fn model() -> ModalModel {
    ModalModel::from_toml_str(include_str!("../examples/site/model.toml")).unwrap()
}

const LIMITS: PolicyLimits = PolicyLimits {
    min_ratio: 0.9,
    max_ratio: 1.1,
    max_std: None,
    mean: MeanConstraint::MeanSpeed,
};

#[divan::bench(sample_count = 5)]
fn baseline_uniform_growth_rate() -> f64 {
    let d = SpeedDistribution::Uniform {
        lower: 0.9,
        upper: 1.1,
    };
    growth_rate(&model(), &d, &GrowthOptions::default())
        .unwrap()
        .growth_rate
}

#[divan::bench(sample_count = 5)]
fn optimal_policy_exact_atoms() -> f64 {
    optimal_policy(&model(), &LIMITS, &OptimizeSettings::default())
        .unwrap()
        .growth_rate
}

#[divan::bench(sample_count = 3)]
fn optimal_policy_smeared_0_01() -> f64 {
    let s = OptimizeSettings {
        speed_precision: 0.01,
        ..OptimizeSettings::default()
    };
    optimal_policy(&model(), &LIMITS, &s).unwrap().growth_rate
}

/// The uniform on [0.9, 1.1] as the comparisons hold it (panels of
/// zeta x_min / 2: 848 nodes).
fn uniform_mixture(m: &ModalModel) -> SpeedMixture {
    let d = SpeedDistribution::Uniform {
        lower: 0.9,
        upper: 1.1,
    };
    SpeedMixture::from_distribution(&d, 0.5 * m.min_damping_ratio() * 0.9).unwrap()
}

/// One comparison's verification (`verify_mixture`: two rankings of the
/// grid over 20-3000 Hz at zeta / 8, the maxima refined): the modes'
/// bounded scan where the build has it.
#[divan::bench(sample_count = 5)]
fn verify_mixture_uniform() -> f64 {
    let m = model();
    let mix = uniform_mixture(&m);
    let step = m.min_damping_ratio() / 8.0;
    verify_mixture(std::slice::from_ref(&m), &mix, (20.0, 3000.0), step).log_growth
}

/// The grid of [`verify_mixture_uniform`]'s mixture over 100-700 Hz at
/// zeta / 8 (seeded with every node's resonances), with its transfer.
fn ranking_setup() -> (PassTransfer, SpeedMixture, Vec<f64>) {
    let m = model();
    let mix = uniform_mixture(&m);
    let tau = std::f64::consts::TAU;
    let seeds: Vec<f64> = m
        .modes()
        .iter()
        .flat_map(|md| mix.ratios.iter().map(move |x| md.angular_frequency() / x))
        .collect();
    let grid = log_grid_with_seeds(
        tau * 100.0,
        tau * 700.0,
        m.min_damping_ratio() / 8.0,
        &seeds,
    );
    (PassTransfer::new(&m), mix, grid)
}

/// The baseline of [`ranked_maxima`]: the exact E[ln|A|] at every grid
/// point (`refined_maxima`), every local maximum refined.
#[divan::bench(sample_count = 5)]
fn exact_maxima(b: divan::Bencher) {
    let (tf, mix, grid) = ranking_setup();
    let f = |w: f64| mix.expected_log_gain(&tf, w);
    b.bench(|| refined_maxima(&f, &grid, f64::NEG_INFINITY, 1).0.len());
}

/// The same maxima ranked by the modes' bounded scan
/// (`PassTransfer::mixture_scan`, `scanned_maxima`), the scan included.
#[divan::bench(sample_count = 5)]
fn ranked_maxima(b: divan::Bencher) {
    let (tf, mix, grid) = ranking_setup();
    let f = |w: f64| mix.expected_log_gain(&tf, w);
    b.bench(|| {
        let scan = tf.mixture_scan(&mix.ratios, &mix.weights, &grid).unwrap();
        scanned_maxima(&scan, &f, &grid, f64::NEG_INFINITY, 1)
            .0
            .len()
    });
}

/// The cutting-plane loop on the exact-atom example with its LP on `path`.
fn loop_on(path: LpPath) -> f64 {
    let s = OptimizeSettings::default();
    let pass = ModalPolicyPass::new(&model(), &LIMITS, &s).unwrap();
    cutting_planes_with(&pass, &LIMITS, &s, path, &mut |_, _| {})
        .unwrap()
        .top
        .value
}

/// The loop with its LP kept warm (the default path).
#[divan::bench(sample_count = 5)]
fn cutting_planes_warm_lp() -> f64 {
    loop_on(LpPath::Warm)
}

/// The same loop with its LP rebuilt and solved from scratch at every
/// solve (the reference path), same run.
#[divan::bench(sample_count = 5)]
fn cutting_planes_from_scratch_lp() -> f64 {
    loop_on(LpPath::FromScratch)
}
