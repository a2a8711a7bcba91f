//! The growth analysis against a slow, independent, high-accuracy
//! reference: adaptive 20-point Gauss-Legendre bisection (nodes computed
//! here by Newton's method, no knowledge of where the resonances are)
//! started from a uniform split of the support, and a dense uniform
//! frequency grid refined by golden-section search. The issue's
//! requirement: G_r relative error <= 1e-6.

use corrugation::growth::{
    GrowthOptions, ModeCoupling, expected_log_gain, expected_log_gain_with, growth_rate,
};
use corrugation::pass::PassTransfer;
use corrugation::speed::{Family, SpeedDistribution, Spread};
use std::f64::consts::TAU;

use crate::growth_common as reference;
use reference::{REF_TOL, Reference, example};

fn dists() -> Vec<(&'static str, SpeedDistribution)> {
    vec![
        ("constant", SpeedDistribution::Constant),
        (
            "normal 2%",
            SpeedDistribution::symmetric(Family::Normal, Spread::Std(0.02)).unwrap(),
        ),
        (
            "normal 0.1%",
            SpeedDistribution::symmetric(Family::Normal, Spread::Std(0.001)).unwrap(),
        ),
        (
            "uniform 5%",
            SpeedDistribution::symmetric(Family::Uniform, Spread::Std(0.05)).unwrap(),
        ),
        (
            "triangular 4%",
            SpeedDistribution::symmetric(Family::Triangular, Spread::Std(0.04)).unwrap(),
        ),
        (
            "skewed triangle",
            SpeedDistribution::Triangular {
                lower: 0.9,
                mode: 1.05,
                upper: 1.1,
            },
        ),
        (
            "truncated normal",
            SpeedDistribution::TruncatedNormal {
                center: 1.0,
                std: 0.06,
                lower: 0.92,
                upper: 1.2,
            },
        ),
        (
            "normal 20%",
            SpeedDistribution::symmetric(Family::Normal, Spread::Std(0.2)).unwrap(),
        ),
        (
            "uniform 30%",
            SpeedDistribution::symmetric(Family::Uniform, Spread::Std(0.3)).unwrap(),
        ),
    ]
}

#[test]
fn expected_log_gain_matches_reference_within_its_bound() {
    let model = example(2e-7);
    let tf = PassTransfer::new(&model);
    let reference = Reference::new();
    let opts = GrowthOptions::default();
    // Frequencies around the 300 Hz resonance (the sharp features), one
    // near the second mode and two far away.
    let freqs = [
        50.0, 280.0, 297.53, 298.2, 305.0, 318.0, 340.0, 1500.0, 5095.9, 5200.0,
    ];
    for (name, d) in dists() {
        for &f in &freqs {
            let w = TAU * f;
            let est = expected_log_gain_with(&tf, &d, w, &opts).unwrap();
            let r = reference.log_gain(&tf, &d, w);
            // The reference is good to its tolerance REF_TOL |K_b|; the
            // stated bound must cover the difference up to that.
            let diff = (est.value - r).abs();
            assert!(
                diff <= est.error + REF_TOL * model.wear_gain(),
                "{name} at {f} Hz: {} vs {r}: diff {diff:e} > bound {:e}",
                est.value,
                est.error
            );
            // The plain function gives the same value.
            assert_eq!(expected_log_gain(&tf, &d, w), est.value);
        }
    }
}

#[test]
fn growth_rate_relative_error_below_1e_6_against_reference() {
    let model = example(2e-7);
    let tf = PassTransfer::new(&model);
    let reference = Reference::new();
    let opts = GrowthOptions::default();
    for (name, d) in dists() {
        let g = growth_rate(&model, &d, &opts).unwrap();
        // The peak is the 300 Hz mode's; search 250-700 Hz on a 0.15 Hz
        // grid (the narrowest peak, at constant speed, is ~1.2 Hz wide: 8
        // points across it, so the best grid point's two cells bracket the
        // top; the 30 % uniform's sits at its lower edge, 297.53 / 0.48 =
        // 620 Hz). The golden-section search then closes in to 1e-9.
        let (f_ref, lg_ref) = reference.peak(&tf, &d, 250.0, 700.0, 3001);
        let gr_ref = lg_ref.exp_m1();
        let rel = (g.growth_rate - gr_ref).abs() / gr_ref;
        println!(
            "{name}: G_r {:.12e} ref {:.12e} rel {rel:.2e} (bound {:.1e}); peak {:.6} Hz ref {:.6}",
            g.growth_rate,
            gr_ref,
            g.error_estimate / g.growth_rate,
            g.peak_frequency_hz,
            f_ref
        );
        assert!(rel <= 1e-6, "{name}: relative error {rel:e}");
        // And the stated bound covers the difference, up to the reference's
        // own tolerance (ln g differs from G_r by a factor 1 + G_r ~ 1).
        assert!(
            (g.growth_rate - gr_ref).abs() <= g.error_estimate + 2.0 * REF_TOL * model.wear_gain(),
            "{name}: bound {:e}",
            g.error_estimate
        );
        // The peak frequency agrees to the flatness of the top: 1e-4 of it.
        assert!(
            (g.peak_frequency_hz - f_ref).abs() < 1e-4 * f_ref,
            "{name}: {} vs {f_ref}",
            g.peak_frequency_hz
        );
        // G_r is exactly expm1 of the peak log gain.
        assert_eq!(g.growth_rate, g.log_gain_peak.exp_m1());
    }
}

#[test]
fn independent_mode_option_matches_reference_too() {
    let model = example(2e-6);
    let tf = PassTransfer::new(&model);
    let reference = Reference::new();
    let d = SpeedDistribution::symmetric(Family::Normal, Spread::Std(0.03)).unwrap();
    let opts = GrowthOptions {
        coupling: ModeCoupling::Independent,
        ..GrowthOptions::default()
    };
    let w = TAU * 310.0;
    let est = expected_log_gain_with(&tf, &d, w, &opts).unwrap();
    let f = |x: f64| {
        let z = (x - 1.0) / 0.03;
        tf.log_gain_independent(w, x) * (-0.5 * z * z).exp() / (0.03 * TAU.sqrt())
    };
    let r = reference.integrate(&f, 1.0 - 0.27, 1.0 + 0.27, REF_TOL * 2e-6);
    assert!((est.value - r).abs() <= est.error + REF_TOL * 2e-6);
}
