//! Cost of the optimal speed policy (minimax LP with cutting planes) against
//! a baseline measured in the same run: one G_r evaluation of the uniform
//! distribution on the same limits by the growth analysis.

use corrugation::ModalModel;
use corrugation::growth::{GrowthOptions, growth_rate};
use corrugation::optimize::{MeanConstraint, OptimizeSettings, PolicyLimits, optimal_policy};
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
