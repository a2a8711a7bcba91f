//! The analytic (residue) solution on a pass transfer whose dynamic part is
//! a sum of fitted sections (`AnalyticSolution::from_sections`;
//! docs/model.md, "Analytic solutions" 2.4), against independent methods:
//!
//! * the modal path on the same model written as sections (to rounding);
//! * closed forms (one pass of a first-order section; two passes at one
//!   speed: a double pole);
//! * the frequency-domain product for a sine after the transients have
//!   decayed: z_n -> A |W(i b)| sin(b t + arg W(i b)), W = prod_k A(i b; a_k);
//! * a direct time-domain reference: the cascade of the passes' ODEs
//!   integrated by classical Runge-Kutta (RK4), its own error bounded by
//!   step halving;
//! * a property test over random sections (numerators, complex pairs,
//!   overdamped pairs, real poles) and random speeds with repeats.

use corrugation::ModalModel;
use corrugation::analytic::{
    AnalyticOptions, AnalyticSolution, FILTER_NOT_RATIONAL, InitialProfile, SectionModel,
};
use corrugation::fit::Section;
use corrugation::pass::ContactFilter;
use num_complex::Complex64;
use proptest::prelude::*;

const V: f64 = 30.0;

fn model(sections: &[Section], wear_gain: f64) -> SectionModel<'_> {
    SectionModel {
        sections,
        wear_gain,
        mean_speed: V,
        contact_filter: ContactFilter::None,
    }
}

fn solve(m: &SectionModel<'_>, speeds: &[f64], profile: InitialProfile) -> AnalyticSolution {
    AnalyticSolution::from_sections(m, speeds, profile, AnalyticOptions::default()).unwrap()
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |a, &b| a.max(b.abs()))
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
}

/// The sections of a modal model: K_ci / (s^2 + 2 zeta_i w_i s + w_i^2).
fn modal_sections(m: &ModalModel) -> Vec<Section> {
    m.modes()
        .iter()
        .map(|mode| {
            let w = mode.angular_frequency();
            Section::Second {
                b1: 0.0,
                b0: mode.force_gain(m.contact_stiffness()),
                a1: 2.0 * mode.damping_ratio * w,
                a0: w * w,
            }
        })
        .collect()
}

/// The cascade of the passes as ODEs in mean-speed time t, integrated by
/// RK4 from rest at t = 0 with fixed step `dt`: pass k at speed ratio a
/// maps its input y_{k-1} to y_k = (1 + K_b) y_{k-1} - K_b sum_j w_j with,
/// per section, a^2 x'' + a1 a x' + a0 x = y_{k-1}, w = b1 a x' + b0 x
/// (the section (b1 a s + b0) / (a^2 s^2 + a1 a s + a0), i.e. D(a s)), or
/// a x' + p x = y_{k-1}, w = r x. y_0 = z_0(t) for t >= 0. Returns y_n at
/// the multiples of `every` steps.
struct Cascade<'a> {
    sections: &'a [Section],
    wear_gain: f64,
    speeds: &'a [f64],
}

impl Cascade<'_> {
    fn states_per_pass(&self) -> usize {
        self.sections
            .iter()
            .map(|s| match s {
                Section::Second { .. } => 2,
                Section::First { .. } => 1,
            })
            .sum()
    }

    /// The derivative of the state at time t, and the output y_n.
    fn deriv(&self, z0: f64, x: &[f64], dx: &mut [f64]) -> f64 {
        let per = self.states_per_pass();
        let mut y = z0;
        for (k, &a) in self.speeds.iter().enumerate() {
            let base = k * per;
            let mut i = base;
            let mut w = 0.0;
            for s in self.sections {
                match *s {
                    Section::Second { b1, b0, a1, a0 } => {
                        let (p, v) = (x[i], x[i + 1]);
                        dx[i] = v;
                        dx[i + 1] = (y - a1 * a * v - a0 * p) / (a * a);
                        w += b1 * a * v + b0 * p;
                        i += 2;
                    }
                    Section::First { r, p } => {
                        dx[i] = (y - p * x[i]) / a;
                        w += r * x[i];
                        i += 1;
                    }
                }
            }
            y = (1.0 + self.wear_gain) * y - self.wear_gain * w;
        }
        y
    }

    fn run(&self, z0: &dyn Fn(f64) -> f64, dt: f64, steps: usize, every: usize) -> Vec<f64> {
        let n = self.states_per_pass() * self.speeds.len();
        let mut x = vec![0.0; n];
        let (mut k1, mut k2, mut k3, mut k4) =
            (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let mut tmp = vec![0.0; n];
        let mut out = Vec::new();
        for step in 0..=steps {
            let t = step as f64 * dt;
            let y = self.deriv(z0(t), &x, &mut k1);
            if step % every == 0 {
                out.push(y);
            }
            if step == steps {
                break;
            }
            for i in 0..n {
                tmp[i] = x[i] + 0.5 * dt * k1[i];
            }
            self.deriv(z0(t + 0.5 * dt), &tmp, &mut k2);
            for i in 0..n {
                tmp[i] = x[i] + 0.5 * dt * k2[i];
            }
            self.deriv(z0(t + 0.5 * dt), &tmp, &mut k3);
            for i in 0..n {
                tmp[i] = x[i] + dt * k3[i];
            }
            self.deriv(z0(t + dt), &tmp, &mut k4);
            for i in 0..n {
                x[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
        out
    }
}

/// The largest pole modulus of D(a s) over the speeds, 1/s.
fn fastest_pole(sections: &[Section], speeds: &[f64]) -> f64 {
    let amin = speeds.iter().cloned().fold(f64::INFINITY, f64::min);
    let q = sections
        .iter()
        .flat_map(|s| s.poles())
        .map(|p| p.norm())
        .fold(0.0, f64::max);
    q / amin
}

/// The analytic profile against the RK4 cascade on t in [0, t_end] (at
/// `points` + 1 equally spaced times), RK4 run at dt and dt / 2 with
/// dt = 0.004 / (fastest pole). Returns (max |analytic - RK4(dt/2)| less
/// the analytic error estimate, max |RK4(dt) - RK4(dt/2)|, max |z|).
fn against_rk4(
    m: &SectionModel<'_>,
    speeds: &[f64],
    profile: InitialProfile,
    t_end: f64,
    points: usize,
) -> (f64, f64, f64) {
    let fast = fastest_pole(m.sections, speeds);
    let mut steps = ((t_end * fast / 0.004).ceil() as usize).max(points);
    steps = steps.div_ceil(points) * points;
    let dt = t_end / steps as f64;
    let z0 = move |t: f64| profile.value_at(V * t);
    let cascade = Cascade {
        sections: m.sections,
        wear_gain: m.wear_gain,
        speeds,
    };
    let coarse = cascade.run(&z0, dt, steps, steps / points);
    let fine = cascade.run(&z0, dt / 2.0, 2 * steps, 2 * steps / points);
    let x: Vec<f64> = (0..=points)
        .map(|i| V * t_end * i as f64 / points as f64)
        .collect();
    let p = solve(m, speeds, profile).profile_at(&x).unwrap();
    // The analytic result is accurate to its own error estimate (at most
    // the default 1e-8 of max |z|), which the comparison allows for.
    (
        (max_diff(&p.z, &fine) - p.error_estimate).max(0.0),
        max_diff(&coarse, &fine),
        max_abs(&fine),
    )
}

/// W(i b) = prod_k A(i b; a_k).
fn product_of_passes(m: &SectionModel<'_>, speeds: &[f64], b: f64) -> Complex64 {
    speeds
        .iter()
        .map(|&a| m.pass_transfer(Complex64::new(0.0, b), a))
        .product()
}

/// The analytic sine response after the transients (t in [t0, t0 + 0.05]
/// s) against the steady state A |W(i b)| sin(b t + arg W(i b)); returns
/// (max difference less the analytic error estimate, amplitude A |W(i b)|).
fn against_frequency_product(
    m: &SectionModel<'_>,
    speeds: &[f64],
    wavelength: f64,
    t0: f64,
) -> (f64, f64) {
    let amplitude = 1e-6;
    let b = std::f64::consts::TAU * V / wavelength;
    let w = product_of_passes(m, speeds, b);
    let x: Vec<f64> = (0..50).map(|i| V * (t0 + 1e-3 * i as f64)).collect();
    let profile = InitialProfile::Sine {
        amplitude,
        wavelength,
    };
    let p = solve(m, speeds, profile).profile_at(&x).unwrap();
    let steady: Vec<f64> = x
        .iter()
        .map(|&xi| amplitude * w.norm() * (b * xi / V + w.arg()).sin())
        .collect();
    (
        (max_diff(&p.z, &steady) - p.error_estimate).max(0.0),
        amplitude * w.norm(),
    )
}

/// Sections with every kind of term: an underdamped pair with a numerator
/// b1 s + b0, a lightly damped one without, an overdamped pair (two real
/// poles) with a numerator, and two real poles.
fn mixed_sections() -> Vec<Section> {
    let w1 = std::f64::consts::TAU * 60.0;
    let w2 = std::f64::consts::TAU * 240.0;
    vec![
        Section::Second {
            b1: 0.3 * w1,
            b0: 0.5 * w1 * w1,
            a1: 2.0 * 0.2 * w1,
            a0: w1 * w1,
        },
        Section::Second {
            b1: 0.0,
            b0: -0.2 * w2 * w2,
            a1: 2.0 * 0.08 * w2,
            a0: w2 * w2,
        },
        // Roots -300 and -1200 1/s.
        Section::Second {
            b1: -150.0,
            b0: 2.0e5,
            a1: 1500.0,
            a0: 3.6e5,
        },
        Section::First { r: 400.0, p: 800.0 },
        Section::First { r: -90.0, p: 150.0 },
    ]
}

#[test]
fn a_modal_model_as_sections_gives_the_modal_result_to_rounding() {
    // The roots of a0 = w^2, a1 = 2 zeta w differ from the modal ones by
    // rounding at most (a few 1e-16 relative; the overdamped mode's nearer
    // root is formed without cancellation as a0 / (farther root)); the
    // residue sums amplify that by their cancellation (< 1e2 here: K_b n <=
    // 0.1). Tolerance: 1e-13 of max |z| (measured: at most 3e-16).
    let speeds_distinct: Vec<f64> = (0..50).map(|k| 0.95 + 0.002 * k as f64).collect();
    let x: Vec<f64> = (0..300).map(|k| 0.002 + 0.01 * k as f64).collect();
    let mut overdamped = ModalModel::example(0.01).into_parts();
    overdamped.modes[0].damping_ratio = 1.7;
    let overdamped = ModalModel::from_parts(overdamped).unwrap();
    let cases = [
        (ModalModel::example(2e-4), speeds_distinct.clone()),
        (ModalModel::example(2e-3), vec![1.0; 50]),
        (overdamped, vec![1.0, 1.0, 1.05, 0.97]),
    ];
    let profiles = [
        InitialProfile::Step { height: 1e-6 },
        InitialProfile::Sine {
            amplitude: 1e-6,
            wavelength: 0.05,
        },
        InitialProfile::Impulse { area: 1e-9 },
    ];
    for (mm, speeds) in &cases {
        let x = &x[..];
        let sections = modal_sections(mm);
        let sm = SectionModel {
            mean_speed: mm.mean_speed(),
            ..model(&sections, mm.wear_gain())
        };
        for p in profiles {
            let modal = AnalyticSolution::new(mm, speeds, p)
                .unwrap()
                .profile_at(x)
                .unwrap();
            let general = solve(&sm, speeds, p).profile_at(x).unwrap();
            let d = max_diff(&modal.z, &general.z);
            let scale = max_abs(&modal.z);
            assert!(d <= 1e-13 * scale, "{p:?}: {d:e} of {scale:e}");
            assert_eq!(modal.delta_coefficient, general.delta_coefficient);
            assert!(general.error_estimate <= 1e-10 * scale);
        }
    }
}

#[test]
fn one_pass_of_a_real_pole_and_a_double_pole_match_their_closed_forms() {
    let (r, p, kb, h) = (600.0, 900.0, 0.04, 1e-6);
    let sections = [Section::First { r, p }];
    let m = model(&sections, kb);
    let x: Vec<f64> = (0..200).map(|k| 0.0005 + 0.002 * k as f64).collect();
    let alpha = 1.0 + kb;
    // One pass at a: z_1 = h [alpha - K_b (r / p)(1 - e^{-p t / a})].
    let a = 0.93;
    let z = solve(&m, &[a], InitialProfile::Step { height: h })
        .profile_at(&x)
        .unwrap()
        .z;
    let closed: Vec<f64> = x
        .iter()
        .map(|&xi| h * (alpha - kb * r / p * (1.0 - (-p * xi / V / a).exp())))
        .collect();
    assert!(max_diff(&z, &closed) <= 1e-14 * h);
    // Two passes at a: Z = (h / s)(alpha - c / (s + l))^2, c = K_b r / a,
    // l = p / a, a double pole at -l:
    // z_2 = h [alpha^2 - 2 alpha c (1 - e^{-lt}) / l
    //          + c^2 ((1 - e^{-lt}) / l^2 - t e^{-lt} / l)].
    let (c, l) = (kb * r / a, p / a);
    let closed: Vec<f64> = x
        .iter()
        .map(|&xi| {
            let t = xi / V;
            let e = (-l * t).exp();
            h * (alpha * alpha - 2.0 * alpha * c * (1.0 - e) / l
                + c * c * ((1.0 - e) / (l * l) - t * e / l))
        })
        .collect();
    let z = solve(&m, &[a, a], InitialProfile::Step { height: h })
        .profile_at(&x)
        .unwrap()
        .z;
    assert!(
        max_diff(&z, &closed) <= 1e-14 * h,
        "{:e}",
        max_diff(&z, &closed)
    );
    // Speeds 1e-9 apart: a nearly confluent group, within 1e-8 relative of
    // the double pole (the speeds differ by 1e-9; the result is smooth in
    // them).
    let z = solve(
        &m,
        &[a, a * (1.0 + 1e-9)],
        InitialProfile::Step { height: h },
    )
    .profile_at(&x)
    .unwrap()
    .z;
    assert!(max_diff(&z, &closed) <= 1e-8 * h);
}

#[test]
fn mixed_sections_match_the_time_domain_cascade() {
    // RK4's error is bounded by step halving (asserted below 1e-11 of
    // max |z|; measured up to 2e-13); the analytic result must agree with
    // the finer RK4 run to 1e-11 of max |z| (measured: up to 2e-14).
    let sections = mixed_sections();
    for (kb, speeds) in [
        (0.03, vec![1.0, 0.95, 1.08]),
        (-0.02, vec![1.02, 1.02, 0.9, 1.02]),
    ] {
        let m = model(&sections, kb);
        for profile in [
            InitialProfile::Step { height: 1e-6 },
            InitialProfile::Sine {
                amplitude: 1e-6,
                wavelength: 0.3,
            },
        ] {
            let (d, rk, zmax) = against_rk4(&m, &speeds, profile, 0.08, 80);
            assert!(rk <= 1e-11 * zmax, "RK4 step halving {rk:e} of {zmax:e}");
            assert!(
                d <= 1e-11 * zmax,
                "{profile:?} {speeds:?}: {d:e} of {zmax:e}"
            );
        }
    }
}

#[test]
fn poles_of_two_passes_that_meet_are_summed_as_one_group() {
    // An overdamped pair with roots -1000 and -900 1/s: at speed ratios 1
    // and 0.9 the first pass's pole -1000 and the second's -900 / 0.9 meet
    // (to rounding): a confluent pair of different roots and speeds.
    let sections = [
        Section::Second {
            b1: 300.0,
            b0: 5e5,
            a1: 1900.0,
            a0: 9e5,
        },
        Section::First { r: 50.0, p: 400.0 },
    ];
    let m = model(&sections, 0.05);
    let speeds = [1.0, 0.9, 0.9];
    let poles = sections[0].poles();
    // Section::poles gives -900, then -1000.
    assert!((poles[0].re / 0.9 - poles[1].re).abs() < 1e-9 * 1000.0);
    let (d, rk, zmax) = against_rk4(&m, &speeds, InitialProfile::Step { height: 1e-6 }, 0.02, 40);
    assert!(rk <= 1e-11 * zmax, "RK4 step halving {rk:e}");
    assert!(d <= 1e-11 * zmax, "{d:e} of {zmax:e}");
}

#[test]
fn sine_steady_state_is_the_product_of_the_pass_transfers() {
    // After t0 = 4 s the slowest transient, e^{-Re(q) t / a} with
    // |Re q| >= 0.2 * 2 pi 60 = 75 1/s, is below e^{-270}: z_n is the
    // steady state to rounding. Tolerance: 1e-11 of the amplitude
    // (measured: up to 2e-12).
    let sections = mixed_sections();
    let speeds: Vec<f64> = (0..12).map(|k| 0.9 + 0.017 * k as f64).collect();
    for (kb, wavelength) in [(0.02, 0.5), (-0.03, 0.125), (0.01, 0.08)] {
        let m = model(&sections, kb);
        let (d, amp) = against_frequency_product(&m, &speeds, wavelength, 4.0);
        assert!(d <= 1e-11 * amp, "L {wavelength}: {d:e} of {amp:e}");
    }
}

#[test]
fn a_contact_filter_is_refused_with_its_reason() {
    let sections = mixed_sections();
    let mut m = model(&sections, 0.01);
    m.contact_filter = ContactFilter::Hertz { semi_axis: 6e-3 };
    let e = AnalyticSolution::from_sections(
        &m,
        &[1.0],
        InitialProfile::Step { height: 1e-6 },
        AnalyticOptions::default(),
    )
    .unwrap_err();
    assert_eq!(
        e.to_string(),
        format!("contact_filter = hertz: {FILTER_NOT_RATIONAL}")
    );
}

/// A random section: an underdamped pair (w in 2 pi [30, 300] 1/s, zeta in
/// [0.15, 0.7]), an overdamped pair (real roots in [-2000, -150]) or a real
/// pole (p in [150, 2000]), with numerators of either sign.
fn section() -> impl Strategy<Value = Section> {
    let under =
        (30.0f64..300.0, 0.15f64..0.7, -0.5f64..0.5, -1.0f64..1.0).prop_map(|(f, zeta, b1, b0)| {
            let w = std::f64::consts::TAU * f;
            Section::Second {
                b1: b1 * w,
                b0: b0 * w * w,
                a1: 2.0 * zeta * w,
                a0: w * w,
            }
        });
    let over = (
        150.0f64..2000.0,
        150.0f64..2000.0,
        -0.5f64..0.5,
        -1.0f64..1.0,
    )
        .prop_map(|(p1, p2, b1, b0)| Section::Second {
            b1: b1 * (p1 + p2),
            b0: b0 * p1 * p2,
            a1: p1 + p2,
            a0: p1 * p2,
        });
    let first = (150.0f64..2000.0, -1.0f64..1.0).prop_map(|(p, r)| Section::First { r: r * p, p });
    prop_oneof![under, over, first]
}

/// 1 to 5 passes, speeds in [0.9, 1.1] drawn from 3 values (repeats common).
fn speeds() -> impl Strategy<Value = Vec<f64>> {
    (
        prop::collection::vec(0.9f64..1.1, 3),
        prop::collection::vec(0usize..3, 1..=5),
    )
        .prop_map(|(v, idx)| idx.into_iter().map(|i| v[i]).collect())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// Random sections and speeds: the sine's steady state is the product
    /// of the pass transfers (1e-10 of the amplitude; measured up to
    /// 2e-12) and the step response is the RK4 cascade's (1e-11 of max |z|
    /// beyond the analytic error estimate, RK4's own step halving below
    /// 1e-11; measured up to 2e-14 and 2e-13). Both beyond the analytic
    /// result's own error estimate.
    #[test]
    fn random_sections_match_both_references(
        sections in prop::collection::vec(section(), 1..=4),
        kb in prop_oneof![-0.05f64..-0.001, 0.001f64..0.05],
        speeds in speeds(),
        wavelength in 0.1f64..1.0,
    ) {
        let m = model(&sections, kb);
        // The slowest decay: the smallest |Re q| >= min(0.15 * 2 pi 30, 150)
        // = 28 1/s, over the fastest speed 1.1: e^{-28 * 3 / 1.1} < 1e-33.
        let (d, amp) = against_frequency_product(&m, &speeds, wavelength, 3.0);
        prop_assert!(d <= 1e-10 * amp, "sine: {:e} of {:e}", d, amp);
        let (d, rk, zmax) = against_rk4(&m, &speeds, InitialProfile::Step { height: 1e-6 }, 0.03, 30);
        prop_assert!(rk <= 1e-11 * zmax, "RK4 step halving {:e} of {:e}", rk, zmax);
        prop_assert!(d <= 1e-11 * zmax, "step: {:e} of {:e}", d, zmax);
    }
}
