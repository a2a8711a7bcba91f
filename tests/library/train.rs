//! The pass of a train (docs/model.md, "The pass of a train") against its
//! limits: one wheel is the one-wheel pass on receptances; wheels far apart
//! add their increments; two wheels match the closed form of the 2 x 2
//! solve; and the growth of a one-wheel train is the track's.

use corrugation::growth::receptance::Band;
use corrugation::growth::report::{GrowthRequest, report_growth};
use corrugation::growth::source::TrackPass;
use corrugation::growth::train::TrainPass;
use corrugation::pass::ReceptanceTransfer;
use corrugation::pass::receptance::RailReceptance;
use corrugation::physical::track::{TrackDerivation, derive_track};
use corrugation::physical::train::derive_train;
use corrugation::plausible::Plausibility;
use corrugation::speed::SpeedDistribution;
use corrugation::train::Train;
use std::f64::consts::TAU;

const EXAMPLE: &str = include_str!("../../examples/track-60e1-physical.toml");

fn track(position: &str, support: &str) -> TrackDerivation {
    let text = EXAMPLE
        .replace(
            "contact_position = \"midspan\"",
            &format!("contact_position = {position}"),
        )
        .replace(
            "support = \"discrete\"",
            &format!("support = \"{support}\""),
        );
    derive_track(&text, None, None).unwrap()
}

fn one_wheel(d: &TrackDerivation) -> &ReceptanceTransfer {
    &d.transfer
}

/// One wheel: ln|A| of the train equals the one-wheel transfer's to 1e-12
/// relative (the same quantity by an N x N solve), on every support and
/// position, with and without a spread of the speed ratio.
#[test]
fn one_wheel_is_the_one_wheel_pass() {
    for (pos, support) in [
        ("\"midspan\"", "discrete"),
        ("\"sleeper\"", "discrete"),
        ("0.17", "discrete"),
        ("\"average\"", "discrete"),
        ("\"midspan\"", "continuous"),
    ] {
        let d = track(pos, support);
        let t = derive_train(&d, &Train::single()).unwrap();
        for f in [35.0, 280.0, 1010.0, 2900.0] {
            for a in [0.8, 1.0, 1.13] {
                let w = TAU * f;
                let one = one_wheel(&d).log_gain(w, a);
                let train = t.transfer.log_gain(w, a);
                assert!(
                    (train / one - 1.0).abs() < 1e-12,
                    "{pos} {support} {f} Hz a {a}: {train} vs {one}"
                );
            }
        }
    }
}

/// Two wheels 400 m apart on a continuous support (decay of at least 0.8
/// dB/m: the coupling is below 1e-15): A - 1 is twice the one wheel's.
#[test]
fn wheels_far_apart_add_their_increments() {
    let d = track("\"midspan\"", "continuous");
    // 400 m is outside the plausible spacing of a train's wheels: allowed.
    let text = "[[wheel]]\noffset = 0.0\n[[wheel]]\noffset = 400.0\n";
    let far = Train::from_toml_str(text, &mut Plausibility::allowing()).unwrap();
    assert!(Train::from_toml_str(text, &mut Plausibility::strict()).is_err());
    let t = derive_train(&d, &far).unwrap();
    for f in [90.0, 450.0, 1200.0] {
        let w = TAU * f;
        let one = d.transfer.increment_at(w, 1.0);
        let two = t.transfer.increment_at(w, 1.0);
        assert!(
            (two - one * 2.0).norm() < 1e-9 * one.norm(),
            "{f} Hz: {two} vs 2 x {one}"
        );
    }
}

/// Two equal wheels s apart: by Cramer's rule on the 2 x 2 system,
/// A - 1 = 2 K_b H^2 [(d + G0) - G1 cos(k s)] / (k_c ((d + G0)^2 - G1^2)),
/// d = 1/k_c + G_w, G0 and G1 the rail's point and transfer receptances.
#[test]
fn two_wheels_match_the_closed_form() {
    let d = track("\"midspan\"", "continuous");
    let s = 2.5;
    let t = derive_train(&d, &Train::at_offsets(&[0.0, s]).unwrap()).unwrap();
    let RailReceptance::Track { track, .. } = d.transfer.rail() else {
        panic!("a modelled track")
    };
    let (kc, kb, v) = (
        d.transfer.contact_stiffness(),
        d.transfer.wear_gain(),
        d.transfer.mean_speed(),
    );
    let mass = d.parameters.wheel_mass;
    for (f, a) in [(120.0, 1.0), (640.0, 0.9), (1500.0, 1.2), (2400.0, 1.0)] {
        let w = TAU * f;
        let k = w / v;
        let fw = a * f;
        let h = d.transfer.filter().gain(k);
        let g0 = track.receptance(0.0, 0.0, fw);
        let g1 = track.receptance(0.0, s, fw);
        let dd = 1.0 / kc - 1.0 / (mass * (TAU * fw).powi(2)) + g0;
        let closed = (dd - g1 * (k * s).cos()) * (2.0 * kb * h * h / kc) / (dd * dd - g1 * g1);
        let train = t.transfer.increment_at(w, a);
        assert!(
            (train - closed).norm() < 1e-10 * closed.norm(),
            "{f} Hz: {train} vs {closed}"
        );
    }
}

/// The growth of a one-wheel train is the track's (the same peak and rate
/// within their error estimates), and its document has the same keys.
#[test]
fn one_wheel_train_grows_as_the_track() {
    let d = track("\"midspan\"", "discrete");
    let t = derive_train(&d, &Train::single()).unwrap();
    let dist = SpeedDistribution::Normal { std: 0.05 };
    let request = GrowthRequest::named("normal");
    let band = Band::default();
    let a = report_growth(
        &TrackPass::new(&d, &band, &dist, &request).unwrap(),
        &dist,
        &request,
    )
    .unwrap();
    let b = report_growth(
        &TrainPass::new(&d, &t, &band, &dist, &request).unwrap(),
        &dist,
        &request,
    )
    .unwrap();
    let tol = 2.0 * (a.error_estimate + b.error_estimate) + 1e-9 * a.log_gain_peak.abs();
    assert!(
        (a.log_gain_peak - b.log_gain_peak).abs() < tol,
        "{a:?}\n{b:?}"
    );
    assert!((a.peak_frequency_hz / b.peak_frequency_hz - 1.0).abs() < 1e-3);
    assert_eq!(b.wheels, 1);
    assert_eq!(
        b.growth_rate_per_wheel,
        b.growth_rate.max(b.growth_rate_per_wheel)
    );
    let (ka, kb) = (
        serde_json::to_value(&a).unwrap(),
        serde_json::to_value(&b).unwrap(),
    );
    let keys = |v: &serde_json::Value| v.as_object().unwrap().keys().cloned().collect::<Vec<_>>();
    assert_eq!(keys(&ka), keys(&kb));
}

/// What a bogie gives on the continuous reference track (printed: the
/// issue's comparison), and the per-wheel rate's identity.
#[test]
fn bogie_on_a_continuous_track() {
    let d = track("\"midspan\"", "continuous");
    let request = GrowthRequest::named("normal");
    let band = Band::default();
    for offsets in [vec![0.0], vec![0.0, 2.5]] {
        let t = derive_train(&d, &Train::at_offsets(&offsets).unwrap()).unwrap();
        for dist in [
            SpeedDistribution::Constant,
            SpeedDistribution::Normal { std: 0.05 },
        ] {
            let pass = TrainPass::new(&d, &t, &band, &dist, &request).unwrap();
            let r = report_growth(&pass, &dist, &request).unwrap();
            eprintln!(
                "{} wheels {:?}: G_r {:.4e} per wheel {:.4e} at {:.1} Hz ({:.1} mm), factor {:?}, err {:.1e}, points {:?}",
                offsets.len(),
                dist,
                r.growth_rate,
                r.growth_rate_per_wheel,
                r.peak_frequency_hz,
                1e3 * r.peak_wavelength_m,
                r.grind_interval_factor,
                r.error_estimate,
                r.search_points
            );
            let per = (r.log_gain_peak / offsets.len() as f64).exp_m1();
            assert_eq!(r.growth_rate_per_wheel, per);
        }
    }
}

/// The fast scan of a train (the phases outside the speed average, the
/// average interpolated from a coarse grid) against the generic scan of
/// ln|A_train| at the same speed nodes: within its stated bound, which is
/// below 1e-3 of K_b (the second order, |w|^2, near resonances), under
/// constant, normal, uniform and empirical
/// speeds, on both supports.
#[test]
fn the_fast_scan_is_within_its_bound_of_the_scan() {
    use corrugation::growth::receptance::{LogGain, expected_log_gain_on, scan_nodes};
    for support in ["discrete", "continuous"] {
        let d = track("\"midspan\"", support);
        let t = derive_train(&d, &Train::at_offsets(&[0.0, 2.5, 12.6, 15.1]).unwrap()).unwrap();
        let dists = [
            SpeedDistribution::Constant,
            SpeedDistribution::Normal { std: 0.05 },
            SpeedDistribution::Uniform {
                lower: 0.93,
                upper: 1.07,
            },
            SpeedDistribution::Empirical {
                ratios: vec![0.9, 0.97, 1.0, 1.04, 1.09],
            },
        ];
        for dist in dists {
            let band = Band {
                fmin_hz: 150.0,
                fmax_hz: 1600.0,
            };
            let request = GrowthRequest::named("x");
            let pass = TrainPass::new(&d, &t, &band, &dist, &request).unwrap();
            let tf = pass.transfer();
            let grid: Vec<f64> = (0..97)
                .map(|i| (TAU * 150.0).ln() + (1600.0f64 / 150.0).ln() * i as f64 / 96.0)
                .collect();
            let nodes = scan_nodes(&dist);
            let smooth = match dist {
                SpeedDistribution::Normal { std } => tf.receptance_step().max(std / 6.0),
                _ => tf.receptance_step(),
            };
            let fast = LogGain::fast_scan(tf, &nodes, &grid, smooth)
                .unwrap()
                .unwrap();
            let mut worst: f64 = 0.0;
            for (nu, (v, b)) in grid.iter().zip(&fast) {
                let scan = expected_log_gain_on(tf, &dist, nu.exp(), true)
                    .unwrap()
                    .value;
                assert!(
                    (v - scan).abs() <= *b,
                    "{support} {dist:?} {}: {v} vs {scan} (bound {b})",
                    nu.exp() / TAU
                );
                let kb = tf.wear_gain();
                assert!(*b < 1e-3 * kb, "{support} {dist:?}: bound {b} (K_b {kb})");
                worst = worst.max(b / kb);
            }
            eprintln!("fast scan {support} {dist:?}: worst bound / K_b {worst:.1e}");
        }
    }
}

/// The speed policy of a one-wheel train is the track's (the same LP on the
/// same ln|A|, verified on the train's finer grid: G_r within 1e-3); a
/// bogie's policy grows no faster than its conventional candidates.
#[test]
fn the_policy_of_a_train() {
    use corrugation::optimize::track::{TrackPolicyPass, policy_on_band};
    use corrugation::optimize::train::TrainPolicyPass;
    use corrugation::optimize::{MeanConstraint, OptimizeSettings, PolicyLimits};
    let d = track("\"midspan\"", "discrete");
    let limits = PolicyLimits {
        min_ratio: 0.85,
        max_ratio: 1.15,
        max_std: None,
        mean: MeanConstraint::MeanSpeed,
    };
    let settings = OptimizeSettings::default();
    let band = Band {
        fmin_hz: 150.0,
        fmax_hz: 1500.0,
    };
    let one = derive_train(&d, &Train::single()).unwrap();
    let a = policy_on_band(
        &TrackPolicyPass::new(&d, &limits, &settings, &band).unwrap(),
        &limits,
        &settings,
        &mut |_, _| {},
    )
    .unwrap();
    let b = policy_on_band(
        &TrainPolicyPass::new(&d, &one, &limits, &settings, &band).unwrap(),
        &limits,
        &settings,
        &mut |_, _| {},
    )
    .unwrap();
    assert!(
        (a.growth_rate / b.growth_rate - 1.0).abs() < 1e-3,
        "{} vs {}",
        a.growth_rate,
        b.growth_rate
    );
    let bogie = derive_train(&d, &Train::at_offsets(&[0.0, 2.5]).unwrap()).unwrap();
    let p = policy_on_band(
        &TrainPolicyPass::new(&d, &bogie, &limits, &settings, &band).unwrap(),
        &limits,
        &settings,
        &mut |_, _| {},
    )
    .unwrap();
    assert!(p.growth_rate < p.baseline_growth_rate);
    for c in p.comparisons.iter().filter(|c| c.feasible) {
        assert!(
            p.growth_rate <= c.growth_rate * (1.0 + 1e-3),
            "{}: {} vs {}",
            c.name,
            p.growth_rate,
            c.growth_rate
        );
    }
}

/// `contact_position = "average"` with a bogie on discrete supports: the
/// rail's matrix averaged over the train's position in the bay (the Gauss
/// rule between the kinks at the sleepers) against a 4000-point periodic
/// trapezoid rule of each entry (O(h^2) at the kinks: ~1e-7 here), the
/// 2 x 2 system then solved by Cramer's rule: A - 1 to 1e-5.
#[test]
fn the_bay_average_of_a_bogie_matches_a_fine_trapezoid() {
    use num_complex::Complex64 as C;
    let d = track("\"average\"", "discrete");
    let s = 2.5;
    let t = derive_train(&d, &Train::at_offsets(&[0.0, s]).unwrap()).unwrap();
    let RailReceptance::Track { track, .. } = d.transfer.rail() else {
        panic!("a modelled track")
    };
    let (kc, kb, v) = (
        d.transfer.contact_stiffness(),
        d.transfer.wear_gain(),
        d.transfer.mean_speed(),
    );
    let mass = d.parameters.wheel_mass;
    let l = track.sleeper_spacing;
    let n = 4000;
    for (f, a) in [(300.0, 1.0), (1070.0, 1.0), (1700.0, 0.93)] {
        let fw = a * f;
        let avg = |sj: f64, sl: f64| -> C {
            (0..n)
                .map(|i| {
                    let u = l * i as f64 / n as f64;
                    track.receptance(u - sl, sl - sj, fw)
                })
                .sum::<C>()
                / n as f64
        };
        let (g00, g01, g11) = (avg(0.0, 0.0), avg(0.0, s), avg(s, s));
        let w = TAU * f;
        let k = w / v;
        let h = d.transfer.filter().gain(k);
        let dd = 1.0 / kc - 1.0 / (mass * (TAU * fw).powi(2));
        let (m00, m11) = (dd + g00, dd + g11);
        let det = m00 * m11 - g01 * g01;
        let b = [C::from_polar(h, 0.0), C::from_polar(h, -k * s)];
        let p0 = (b[0] * m11 - g01 * b[1]) / det;
        let p1 = (m00 * b[1] - g01 * b[0]) / det;
        let inc = (p0 + p1 * C::from_polar(1.0, k * s)) * (kb * h / kc);
        let train = t.transfer.increment_at(w, a);
        assert!(
            (train - inc).norm() < 1e-5 * inc.norm(),
            "{f} Hz: {train} vs {inc}"
        );
    }
}
