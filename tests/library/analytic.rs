//! Checks of the analytic (residue) solution against closed forms, limits
//! and identities. The independent numerical inverse Laplace transform is in
//! `tests/analytic_inverse.rs`.
#![allow(clippy::needless_range_loop)]

use corrugation::ModalModel;
use corrugation::analytic::{AnalyticOptions, AnalyticSolution, InitialProfile, Precision};

fn two_mode(wear_gain: f64) -> ModalModel {
    ModalModel::example(wear_gain)
}

fn one_mode(wear_gain: f64, zeta: f64) -> ModalModel {
    let mut m = two_mode(wear_gain).into_parts();
    m.modes.truncate(1);
    m.modes[0].damping_ratio = zeta;
    ModalModel::from_parts(m).unwrap()
}

fn grid(n: usize, len: f64) -> Vec<f64> {
    (0..n).map(|k| len * (k as f64 + 0.5) / n as f64).collect()
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |a, &b| a.max(b.abs()))
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
}

/// Step response of one pass, one mode, derived by hand:
/// Z_1 = (h/s)(alpha - K_b K_c / (a^2 s^2 + 2 zeta w a s + w^2)), so
/// z_1(t) = h [alpha - K_b (K_c/w^2)(1 - e^{-zeta w t/a}(cos(w_d t/a)
///          + zeta/sqrt(1-zeta^2) sin(w_d t/a)))], w_d = w sqrt(1 - zeta^2).
#[test]
fn one_pass_one_mode_step_matches_the_closed_form() {
    for (kb, zeta, a) in [(1e-4, 0.0021, 1.0), (0.05, 0.3, 0.93), (-0.2, 0.01, 1.2)] {
        let model = one_mode(kb, zeta);
        let m = model.modes()[0];
        let w = m.angular_frequency();
        let kc = m.force_gain(model.contact_stiffness());
        let h = 1e-7;
        let sol = AnalyticSolution::new(&model, &[a], InitialProfile::Step { height: h }).unwrap();
        let x = grid(400, 0.5);
        let p = sol.profile_at(&x).unwrap();
        let exact: Vec<f64> = x
            .iter()
            .map(|&xi| {
                let t = xi / model.mean_speed();
                let wd = w * (1.0 - zeta * zeta).sqrt();
                let e = (-zeta * w * t / a).exp();
                let osc =
                    (wd * t / a).cos() + zeta / (1.0 - zeta * zeta).sqrt() * (wd * t / a).sin();
                h * (1.0 + kb - kb * kc / (w * w) * (1.0 - e * osc))
            })
            .collect();
        // The closed form in double has ~1e-15 relative error (|w t| <= 4e1);
        // 1e-12 of max|z| leaves room for both evaluations.
        let d = max_diff(&p.z, &exact);
        assert!(d <= 1e-12 * max_abs(&exact), "kb {kb}: {d:e}");
        assert!(p.error_estimate <= 1e-12 * max_abs(&exact));
        assert_eq!(p.precision_used, Precision::Double);
    }
}

/// A critically damped mode (zeta = 1) is a double pole of one pass:
/// z_1(t) = h[alpha - K_b (K_c/w^2)(1 - e^{-w t/a}(1 + w t/a))].
#[test]
fn critically_damped_mode_is_a_confluent_pole() {
    let (kb, a) = (0.1, 1.1);
    let model = one_mode(kb, 1.0);
    let m = model.modes()[0];
    let w = m.angular_frequency();
    let kc = m.force_gain(model.contact_stiffness());
    let sol = AnalyticSolution::new(&model, &[a], InitialProfile::Step { height: 1.0 }).unwrap();
    let x = grid(100, 0.1);
    let p = sol.profile_at(&x).unwrap();
    for (xi, zi) in x.iter().zip(&p.z) {
        let u = w * xi / model.mean_speed() / a;
        let exact = 1.0 + kb - kb * kc / (w * w) * (1.0 - (-u).exp() * (1.0 + u));
        // 1e-12: a few hundred ulps of the O(1) result.
        assert!((zi - exact).abs() < 1e-12, "{xi}: {zi} vs {exact}");
    }
}

#[test]
fn no_passes_and_no_wear_return_the_initial_profile() {
    let x = grid(300, 0.3);
    let profiles = [
        InitialProfile::Step { height: 1e-7 },
        InitialProfile::Sine {
            amplitude: 1e-9,
            wavelength: 0.025,
        },
        InitialProfile::Bump {
            length: 1e-3,
            height: 1e-6,
            position: 0.1,
        },
    ];
    for prof in profiles {
        let want: Vec<f64> = x.iter().map(|&xi| prof.value_at(xi)).collect();
        let scale = max_abs(&want);
        for (model, speeds) in [
            (two_mode(1e-3), vec![]),
            (two_mode(0.0), vec![1.0, 0.95, 1.05, 1.0]),
        ] {
            let p = AnalyticSolution::new(&model, &speeds, prof)
                .unwrap()
                .profile_at(&x)
                .unwrap();
            // The sine's residues at +-ib reproduce sin(bt) to ~1e-15 relative.
            let d = max_diff(&p.z, &want);
            assert!(d <= 1e-13 * scale, "{prof:?}: {d:e}");
        }
    }
    // Impulse, no passes: no smooth part, the delta keeps its area.
    let p = AnalyticSolution::new(&two_mode(1e-3), &[], InitialProfile::Impulse { area: 2.0 })
        .unwrap()
        .profile_at(&x)
        .unwrap();
    assert!(p.z.iter().all(|&v| v == 0.0));
    assert_eq!(p.delta_coefficient, Some(2.0));
}

#[test]
fn linear_in_the_amplitude() {
    let model = two_mode(2e-4);
    let speeds: Vec<f64> = (0..40)
        .map(|k| 0.95 + 0.1 * ((k * 7) % 40) as f64 / 40.0)
        .collect();
    let x = grid(200, 0.4);
    let z = |amp: f64| {
        AnalyticSolution::new(
            &model,
            &speeds,
            InitialProfile::Sine {
                amplitude: amp,
                wavelength: 0.074,
            },
        )
        .unwrap()
        .profile_at(&x)
        .unwrap()
    };
    let a = z(1e-9);
    let b = z(-3.5e-6);
    let scale = max_abs(&b.z);
    for (p, q) in a.z.iter().zip(&b.z) {
        // Scaling by -3500 is exact up to one rounding of each value.
        assert!((p * -3500.0 - q).abs() <= 1e-15 * scale + 1e-15 * q.abs());
    }
}

/// The paper's remark: the impulse response is the time derivative of the
/// step response. In x: z_impulse(x; A = 1) = d/dx z_step(x; h = 1).
/// Derivative by a fourth-order central difference with dx = 2e-5 m:
/// truncation ~ dx^4 z^(5) / 30 ~ (dx w / V)^4 (|z'|) ~ 1e-9 relative for
/// the 5 kHz mode; tolerance 1e-7 of max |z'|.
#[test]
fn impulse_is_the_derivative_of_the_step() {
    let model = two_mode(5e-3);
    let speeds: Vec<f64> = (0..30).map(|k| 0.97 + 0.002 * k as f64).collect();
    let x = grid(60, 0.3);
    let imp = AnalyticSolution::new(&model, &speeds, InitialProfile::Impulse { area: 1.0 })
        .unwrap()
        .profile_at(&x)
        .unwrap();
    let step =
        AnalyticSolution::new(&model, &speeds, InitialProfile::Step { height: 1.0 }).unwrap();
    let dx = 2e-5;
    let mut pts = Vec::new();
    for &xi in &x {
        for k in [-2.0, -1.0, 1.0, 2.0] {
            pts.push(xi + k * dx);
        }
    }
    let s = step.profile_at(&pts).unwrap().z;
    let deriv: Vec<f64> = (0..x.len())
        .map(|i| {
            let f = &s[4 * i..4 * i + 4];
            (f[0] - 8.0 * f[1] + 8.0 * f[2] - f[3]) / (12.0 * dx)
        })
        .collect();
    let scale = max_abs(&imp.z);
    let d = max_diff(&imp.z, &deriv);
    assert!(d <= 1e-7 * scale, "{d:e} vs {scale:e}");
    let alpha_n = (1.0 + 5e-3f64).powi(30);
    assert!((imp.delta_coefficient.unwrap() - alpha_n).abs() < 1e-13 * alpha_n);
}

/// Constant-speed traffic (one pole of order n per root) against the same
/// traffic with the speeds split as 1 + k 1e-12 (n distinct, nearly
/// coincident poles, grouped): the exact answers differ by about the mean
/// shift (3e-11) x (n K_b)(|p| t) ~ 1.2e-10 of max |z| (mode 1, |p| t = 34),
/// so 1e-9.
#[test]
fn constant_speed_equals_speeds_split_by_tiny_amounts() {
    let model = two_mode(2e-3);
    let n = 60;
    let x = grid(200, 0.4);
    for prof in [
        InitialProfile::Step { height: 1e-7 },
        InitialProfile::Sine {
            amplitude: 1e-9,
            wavelength: 0.0747,
        },
    ] {
        let equal = vec![1.0; n];
        let split: Vec<f64> = (0..n).map(|k| 1.0 + 1e-12 * k as f64).collect();
        let a = AnalyticSolution::new(&model, &equal, prof)
            .unwrap()
            .profile_at(&x)
            .unwrap();
        let b = AnalyticSolution::new(&model, &split, prof)
            .unwrap()
            .profile_at(&x)
            .unwrap();
        let scale = max_abs(&a.z);
        let d = max_diff(&a.z, &b.z);
        assert!(d <= 1e-9 * scale, "{prof:?}: {d:e} vs {scale:e}");
    }
}

/// The estimated error of the double-precision sums bounds their actual
/// error, measured against the double-double sums, including cases where
/// double is not accurate enough and the estimate must say so.
#[test]
fn error_estimate_bounds_the_double_precision_error() {
    let x = grid(100, 0.45);
    for (kb, n) in [(2e-4, 50), (1e-2, 100), (1e-2, 200), (3e-2, 150)] {
        let model = two_mode(kb);
        for speeds in [
            vec![1.0; n],
            (0..n)
                .map(|k| 0.9 + 0.2 * ((k * 37) % n) as f64 / n as f64)
                .collect::<Vec<_>>(),
            (0..n).map(|k| [0.95, 1.0, 1.05][k % 3]).collect::<Vec<_>>(),
        ] {
            let sol = AnalyticSolution::new(&model, &speeds, InitialProfile::Step { height: 1.0 })
                .unwrap();
            let d = sol.evaluate_unchecked(&x, Precision::Double).unwrap();
            let q = sol.evaluate_unchecked(&x, Precision::DoubleDouble).unwrap();
            let scale = max_abs(&q.z);
            // The double-double sums must themselves be acceptable (1e-8).
            assert!(q.error_estimate <= 1e-8 * scale, "{:e}", q.error_estimate);
            for i in 0..x.len() {
                let actual = (d.z[i] - q.z[i]).abs();
                assert!(
                    actual <= d.point_error[i] + q.point_error[i],
                    "kb {kb} n {n} x {}: actual {actual:e} > estimate {:e}",
                    x[i],
                    d.point_error[i]
                );
            }
            eprintln!(
                "kb {kb} n {n}: double error est {:.2e} actual {:.2e} (max|z| {:.2e}); dd est {:.2e}",
                d.error_estimate,
                max_diff(&d.z, &q.z),
                scale,
                q.error_estimate
            );
        }
    }
}

#[test]
fn automatic_precision_switch_and_refusal() {
    let x = grid(50, 0.45);
    // Well conditioned: double suffices.
    let easy = AnalyticSolution::new(
        &two_mode(2e-4),
        &vec![1.0; 50],
        InitialProfile::Step { height: 1e-7 },
    )
    .unwrap()
    .profile_at(&x)
    .unwrap();
    assert_eq!(easy.precision_used, Precision::Double);
    // n K_b = 2 with mixed speeds: the notes' 1e11 cancellation; double-double.
    let speeds: Vec<f64> = (0..200)
        .map(|k| 0.9 + 0.2 * ((k * 37) % 200) as f64 / 200.0)
        .collect();
    let hard = AnalyticSolution::new(
        &two_mode(1e-2),
        &speeds,
        InitialProfile::Step { height: 1e-7 },
    )
    .unwrap()
    .profile_at(&x)
    .unwrap();
    assert_eq!(
        hard.precision_used,
        Precision::DoubleDouble,
        "{:e}",
        hard.error_estimate
    );
    assert!(hard.error_estimate <= 1e-8 * max_abs(&hard.z));
    // Forcing double on the hard case is refused, not answered wrongly.
    let forced = AnalyticSolution::with_options(
        &two_mode(1e-2),
        &speeds,
        InitialProfile::Step { height: 1e-7 },
        AnalyticOptions {
            precision: Some(Precision::Double),
            ..AnalyticOptions::default()
        },
    )
    .unwrap()
    .profile_at(&x);
    assert!(
        matches!(forced, Err(corrugation::Error::Accuracy { .. })),
        "{forced:?}"
    );
}

#[test]
fn bad_inputs_are_refused() {
    let m = two_mode(1e-4);
    assert!(
        AnalyticSolution::new(&m, &[1.0, f64::NAN], InitialProfile::Step { height: 1.0 }).is_err()
    );
    assert!(AnalyticSolution::new(&m, &[0.0], InitialProfile::Step { height: 1.0 }).is_err());
    assert!(
        AnalyticSolution::new(
            &m,
            &[1.0],
            InitialProfile::Sine {
                amplitude: 1.0,
                wavelength: -1.0
            }
        )
        .is_err()
    );
    let s = AnalyticSolution::new(&m, &[1.0], InitialProfile::Step { height: 1.0 }).unwrap();
    assert!(s.profile_at(&[0.1, f64::INFINITY]).is_err());
    assert!(s.profile_on_grid(1.0, 0.0).is_err());
}

/// The paper's conditions with accelerated wear (50 model passes standing
/// for 50,000 real ones, K_b = 2e-4), profiles over 5 m: answered, in
/// double precision, to the 1e-8 accuracy.
#[test]
fn paper_conditions_are_answered_in_double() {
    let model = two_mode(2e-4);
    let x: Vec<f64> = (1..=500).map(|k| 5.0 * k as f64 / 500.0).collect();
    let mut s = 99u64;
    let spread: Vec<f64> = (0..50)
        .map(|_| {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            0.9 + 0.2 * ((s >> 11) as f64 / (1u64 << 53) as f64)
        })
        .collect();
    for speeds in [vec![1.0; 50], spread] {
        for prof in [
            InitialProfile::Sine {
                amplitude: 1e-9,
                wavelength: 0.0747,
            },
            InitialProfile::Sine {
                amplitude: 1e-9,
                wavelength: 0.025,
            },
            InitialProfile::Step { height: 1e-7 },
            InitialProfile::Impulse { area: 1.0 },
            InitialProfile::Bump {
                length: 1e-3,
                height: 1e-6,
                position: 0.5,
            },
        ] {
            let p = AnalyticSolution::new(&model, &speeds, prof)
                .unwrap()
                .profile_at(&x)
                .unwrap();
            assert_eq!(p.precision_used, Precision::Double, "{prof:?}");
            assert!(p.error_estimate <= 1e-8 * max_abs(&p.z));
        }
    }
}

/// An overdamped mode (zeta = 2.5: two real poles per pass), one pass:
/// z_1 = h [alpha - K_b K_c/w^2 (1 - (p2 e^{p1 t} - p1 e^{p2 t}) / (p2 - p1))],
/// p1,2 = w(-zeta -+ sqrt(zeta^2 - 1)) / a; also x < 0 gives 0 and x = 0
/// the limit from the right, h alpha.
#[test]
fn overdamped_mode_and_the_ends_of_the_profile() {
    let (kb, zeta, a) = (0.03, 2.5, 0.9);
    let model = one_mode(kb, zeta);
    let m = model.modes()[0];
    let w = m.angular_frequency();
    let kc = m.force_gain(model.contact_stiffness());
    let sq = (zeta * zeta - 1.0f64).sqrt();
    let (p1, p2) = (w * (-zeta - sq) / a, w * (-zeta + sq) / a);
    let sol = AnalyticSolution::new(&model, &[a], InitialProfile::Step { height: 1.0 }).unwrap();
    let mut x = grid(50, 0.05);
    x.extend([-0.1, 0.0]);
    let p = sol.profile_at(&x).unwrap();
    for (xi, zi) in x.iter().zip(&p.z) {
        let exact = if *xi < 0.0 {
            0.0
        } else {
            let t = xi / model.mean_speed();
            let tr = (p2 * (p1 * t).exp() - p1 * (p2 * t).exp()) / (p2 - p1);
            1.0 + kb - kb * kc / (w * w) * (1.0 - tr)
        };
        // 1e-12: a few hundred ulps of the O(1) result.
        assert!((zi - exact).abs() < 1e-12, "{xi}: {zi} vs {exact}");
    }
    assert!((p.z[51] - (1.0 + kb)).abs() < 1e-14);
}

/// Speeds split by 1e-9 relative steps (n distinct, nearly coincident poles,
/// grouped) against constant traffic at their mean speed (one pole of order
/// n): they differ in second order only, by about the speed variance
/// (3e-16) times n K_b (|p| t)^2 <~ 1e-11 of max |z| here; tolerance 1e-10.
#[test]
fn constant_speed_equals_speeds_split_by_1e_9() {
    let model = two_mode(2e-3);
    let n = 60;
    let x = grid(200, 0.4);
    let prof = InitialProfile::Step { height: 1e-7 };
    let split: Vec<f64> = (0..n).map(|k| 1.0 + 1e-9 * k as f64).collect();
    let mean = split.iter().sum::<f64>() / n as f64;
    let a = AnalyticSolution::new(&model, &vec![mean; n], prof)
        .unwrap()
        .profile_at(&x)
        .unwrap();
    let b = AnalyticSolution::new(&model, &split, prof)
        .unwrap()
        .profile_at(&x)
        .unwrap();
    let d = max_diff(&a.z, &b.z);
    assert!(d <= 1e-10 * max_abs(&a.z), "{d:e}");
}

/// A nearly critically damped mode (zeta = 1 - 1e-13): its two roots are
/// 2 sqrt(2e-13) w apart, inside the grouping tolerance, so they form one
/// group of two different roots of the same pass. The answer differs from
/// the critically damped closed form by O(1e-13) x K_b; tolerance 1e-11.
#[test]
fn nearly_critical_damping_groups_the_two_roots() {
    let (kb, a) = (0.1, 1.1);
    let model = one_mode(kb, 1.0 - 1e-13);
    let m = model.modes()[0];
    let w = m.angular_frequency();
    let kc = m.force_gain(model.contact_stiffness());
    let sol = AnalyticSolution::new(&model, &[a], InitialProfile::Step { height: 1.0 }).unwrap();
    let x = grid(60, 0.1);
    let p = sol.profile_at(&x).unwrap();
    for (xi, zi) in x.iter().zip(&p.z) {
        let u = w * xi / model.mean_speed() / a;
        let exact = 1.0 + kb - kb * kc / (w * w) * (1.0 - (-u).exp() * (1.0 + u));
        assert!((zi - exact).abs() < 1e-11, "{xi}: {zi} vs {exact}");
    }
}

/// A sine at the resonance of an almost undamped mode (zeta = 1e-8): the
/// profile's pole i b lies 1e-8 |b| from the pass poles and is grouped
/// with them. The grouped sum must equal the ungrouped one (group
/// tolerance 0: simple poles with residues ~1e8 times larger that cancel),
/// both in double-double, within their error estimates.
#[test]
fn profile_pole_grouped_with_pass_poles() {
    let model = one_mode(1e-3, 1e-8);
    let m = model.modes()[0];
    let wd = m.angular_frequency() * (1.0 - 1e-16f64).sqrt();
    let speeds = [1.0, 1.0];
    let prof = InitialProfile::Sine {
        amplitude: 1.0,
        wavelength: std::f64::consts::TAU * model.mean_speed() / wd,
    };
    let x = grid(40, 0.5);
    let run = |tol: f64| {
        AnalyticSolution::with_options(
            &model,
            &speeds,
            prof,
            AnalyticOptions {
                group_tolerance: tol,
                precision: Some(Precision::DoubleDouble),
                ..AnalyticOptions::default()
            },
        )
        .unwrap()
    };
    let grouped = run(1e-6);
    let ungrouped = run(0.0);
    assert!(grouped.pole_groups() < ungrouped.pole_groups());
    let a = grouped.profile_at(&x).unwrap();
    let b = ungrouped
        .evaluate_unchecked(&x, Precision::DoubleDouble)
        .unwrap();
    for i in 0..x.len() {
        let d = (a.z[i] - b.z[i]).abs();
        assert!(d <= a.point_error[i] + b.point_error[i], "{}: {d:e}", x[i]);
    }
    assert!(a.error_estimate <= 1e-8 * max_abs(&a.z));
    // The ungrouped sum is itself usable here, so the comparison is sharp.
    assert!(
        b.error_estimate <= 1e-8 * max_abs(&b.z),
        "{:e}",
        b.error_estimate
    );
    eprintln!(
        "grouped est {:e}, ungrouped est {:e}, max|z| {:e}",
        a.error_estimate,
        b.error_estimate,
        max_abs(&a.z)
    );
}
