//! Cost of the optimal speed policy (minimax LP with cutting planes) against
//! a baseline measured in the same run: one G_r evaluation of the uniform
//! distribution on the same limits by the growth analysis.

use corrugation::ModalModel;
use corrugation::growth::{GrowthOptions, growth_rate};
use corrugation::optimize::{
    LpPath, MeanConstraint, ModalPolicyPass, OptimizeSettings, PolicyLimits, cutting_planes_with,
    optimal_policy,
};
use corrugation::speed::SpeedDistribution;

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
