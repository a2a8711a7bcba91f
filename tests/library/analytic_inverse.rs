//! The residue sums against an independent numerical inverse Laplace
//! transform: z_n(t) = (1 / 2 pi i) times the contour integral of
//! W(s) Z_0(s) e^{st} around every singularity, evaluated by the trapezoid
//! rule on circles (exponentially convergent for analytic periodic
//! integrands), in double-double, with W formed directly from eq (8) in its
//! polynomial form (no factoring, no residues, no pole grouping).
#![allow(clippy::needless_range_loop)]

use corrugation::ModalModel;
use corrugation::analytic::{AnalyticSolution, InitialProfile};

use crate::analytic_reference;
use analytic_reference::{C, D, d, transform};

fn two_mode(wear_gain: f64) -> ModalModel {
    ModalModel::example(wear_gain)
}

/// A circle: centre, radius, points, weight (2 for an upper-half circle whose
/// mirror is accounted by taking twice the real part).
struct Circle {
    centre: num_complex::Complex64,
    radius: f64,
    points: usize,
    weight: f64,
}

fn circles(
    model: &ModalModel,
    speeds: &[f64],
    prof: &InitialProfile,
    points: usize,
) -> Vec<Circle> {
    let (amin, amax) = speeds.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &a| {
        (lo.min(a), hi.max(a))
    });
    let mut out = Vec::new();
    if !speeds.is_empty() && model.wear_gain() != 0.0 {
        for m in model.modes() {
            let w = m.angular_frequency();
            let q = num_complex::Complex64::new(
                -m.damping_ratio * w,
                w * (1.0 - m.damping_ratio.powi(2)).sqrt(),
            );
            let (p1, p2) = (q / amin, q / amax);
            let c = (p1 + p2) / 2.0;
            let spread = (p1 - c).norm();
            out.push(Circle {
                centre: c,
                radius: 1.6 * spread + 0.03 * w,
                points,
                weight: 2.0,
            });
        }
    }
    match *prof {
        InitialProfile::Step { .. } => out.push(Circle {
            centre: 0.0.into(),
            radius: 300.0,
            points: 128,
            weight: 1.0,
        }),
        InitialProfile::Sine { wavelength, .. } => out.push(Circle {
            centre: num_complex::Complex64::new(
                0.0,
                std::f64::consts::TAU * model.mean_speed() / wavelength,
            ),
            radius: 300.0,
            points: 128,
            weight: 2.0,
        }),
        _ => {}
    }
    out
}

/// z_n(x) by the contour integrals, each trapezoid sum with `points` nodes.
fn reference(
    model: &ModalModel,
    speeds: &[f64],
    prof: &InitialProfile,
    x: &[f64],
    points: usize,
) -> Vec<f64> {
    let mut acc = vec![d(0.0); x.len()];
    for circ in circles(model, speeds, prof, points) {
        let n = circ.points;
        let c = C::new(d(circ.centre.re), d(circ.centre.im));
        let rho = d(circ.radius);
        // The same at every node: 1 / n (a division is a product with the
        // reciprocal), and t = x / V at every position.
        let (inv_n, per_node) = (d(n as f64).recip(), d(1.0) / d(n as f64));
        let ts: Vec<D> = x.iter().map(|&xi| d(xi) / d(model.mean_speed())).collect();
        for k in 0..n {
            let th = D::tau() * d(k as f64) * inv_n;
            let (sn, cs) = th.sin_cos();
            let dz = C::new(rho * cs, rho * sn);
            let s = c + dz;
            // (1 / 2 pi i) ds = (1 / 2 pi i) i dz dtheta -> dz / n per node.
            let f = transform(model, speeds, prof, s) * dz.scale(per_node);
            for (i, &t) in ts.iter().enumerate() {
                let e = C::new(s.re * t, s.im * t).exp();
                acc[i] = acc[i] + (f * e).re * d(circ.weight);
            }
        }
    }
    acc.into_iter().map(|v| v.to_f64()).collect()
}

fn lcg_speeds(n: usize, lo: f64, hi: f64, seed: u64) -> Vec<f64> {
    let mut s = seed;
    (0..n)
        .map(|_| {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            lo + (hi - lo) * ((s >> 11) as f64 / (1u64 << 53) as f64)
        })
        .collect()
}

fn sequences() -> Vec<(&'static str, Vec<f64>)> {
    let mut mix = vec![1.0; 20];
    mix.extend(vec![0.985; 15]);
    mix.extend(vec![1.02; 15]);
    let mut near: Vec<f64> = (0..20).map(|k| 1.0 + 1e-10 * k as f64).collect();
    near.extend(vec![0.99; 10]);
    near.extend(lcg_speeds(5, 0.975, 1.025, 7));
    // 20 passes at one speed and one 3.4e-4 away: at K_b = 1e-2 their
    // residues are ~1e23 times the result unless grouped by reach.
    let mut close = vec![1.0; 20];
    close.extend([0.99966, 1.0228, 1.0203, 0.98864, 0.98832]);
    vec![
        ("repeated+close", close),
        ("distinct", lcg_speeds(40, 0.97, 1.03, 42)),
        ("constant", vec![1.0; 50]),
        ("repeated", mix),
        ("nearly equal", near),
    ]
}

fn check(model: &ModalModel, prof: InitialProfile) {
    let x: Vec<f64> = (1..=24).map(|k| 0.4 * k as f64 / 24.0).collect();
    for (name, speeds) in sequences() {
        let sol = AnalyticSolution::new(model, &speeds, prof).unwrap();
        let p = sol.profile_at(&x).unwrap();
        let r1 = reference(model, &speeds, &prof, &x, 384);
        let r2 = reference(model, &speeds, &prof, &x, 768);
        let scale = r2.iter().fold(0.0f64, |a, &b| a.max(b.abs()));
        // The reference converged: doubling its nodes changes it by < 1e-13.
        let conv = r1
            .iter()
            .zip(&r2)
            .fold(0.0f64, |a, (u, v)| a.max((u - v).abs()));
        assert!(
            conv <= 1e-13 * scale,
            "{name}: reference not converged {conv:e}"
        );
        let mut worst = 0.0f64;
        for i in 0..x.len() {
            let diff = (p.z[i] - r2[i]).abs();
            worst = worst.max(diff);
            // The estimate must cover the actual error (plus the reference's
            // own, bounded by its convergence).
            assert!(
                diff <= p.point_error[i] + 2.0 * conv + 1e-15 * scale,
                "{name} {prof:?} x {}: diff {diff:e} > estimate {:e}",
                x[i],
                p.point_error[i]
            );
        }
        // The brief asks 1e-6 of max |z|; the method is accurate to 1e-8.
        assert!(
            worst <= 1e-8 * scale,
            "{name} {prof:?}: {worst:e} of {scale:e}"
        );
        eprintln!(
            "{name:>12} {:?} K_b {:e}: max diff {:.2e} of max|z| {:.2e} (estimate {:.2e}, {})",
            prof,
            model.wear_gain(),
            worst,
            scale,
            p.error_estimate,
            p.precision_used.name()
        );
    }
}

#[test]
fn step_against_contour_integral() {
    check(&two_mode(2e-4), InitialProfile::Step { height: 1e-7 });
    check(&two_mode(1e-2), InitialProfile::Step { height: 1e-7 });
}

#[test]
fn sine_against_contour_integral() {
    let prof = InitialProfile::Sine {
        amplitude: 1e-9,
        wavelength: 0.025,
    };
    check(&two_mode(2e-4), prof);
    check(&two_mode(1e-2), prof);
}

#[test]
fn impulse_against_contour_integral() {
    check(&two_mode(2e-4), InitialProfile::Impulse { area: 1.0 });
    check(&two_mode(1e-2), InitialProfile::Impulse { area: 1.0 });
}

mod random {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig { cases: 12, ..ProptestConfig::default() })]
        /// Random small pass sequences (speeds drawn from a few values, so
        /// repeats are common), signs and sizes of K_b, both profiles.
        #[test]
        fn random_sequences_match_the_contour_integral(
            picks in proptest::collection::vec(0usize..5, 1..9),
            jitter in 0.0f64..0.03,
            kb in -0.05f64..0.05,
            sine in any::<bool>(),
        ) {
            let values = [0.97, 1.0, 1.0 + jitter, 1.03, 1.0 - jitter * 1e-7];
            let speeds: Vec<f64> = picks.iter().map(|&i| values[i]).collect();
            let model = two_mode(kb);
            let prof = if sine {
                InitialProfile::Sine { amplitude: 1e-9, wavelength: 0.05 }
            } else {
                InitialProfile::Step { height: 1e-7 }
            };
            let x: Vec<f64> = (1..=8).map(|k| 0.1 * k as f64 / 8.0).collect();
            let p = AnalyticSolution::new(&model, &speeds, prof).unwrap().profile_at(&x).unwrap();
            let r = reference(&model, &speeds, &prof, &x, 384);
            let r2 = reference(&model, &speeds, &prof, &x, 768);
            let scale = r2.iter().fold(0.0f64, |a, &b| a.max(b.abs()));
            let conv = r.iter().zip(&r2).fold(0.0f64, |a, (u, v)| a.max((u - v).abs()));
            prop_assert!(conv <= 1e-13 * scale);
            for i in 0..x.len() {
                let diff = (p.z[i] - r2[i]).abs();
                // 1e-8 of max |z|: the accuracy promised; and within the estimate.
                prop_assert!(diff <= 1e-8 * scale, "{diff:e} vs {scale:e}");
                prop_assert!(diff <= p.point_error[i] + 2.0 * conv + 1e-15 * scale);
            }
        }
    }
}
