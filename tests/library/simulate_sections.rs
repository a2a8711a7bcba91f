//! The time-domain pass of a rational D(s) (`TimeDomainPass::from_sections`)
//! against independent results: the modal simulation of the same dynamics,
//! the frequency-domain pass transfer A(i w; a) = 1 + K_b H(k)^2 (1 - D(i a w)),
//! and the same simulation on a grid 8 times finer.

// Only the models and sections of the shared module are used here.
#[allow(dead_code)]
use crate::simulate_kernel_common;

use corrugation::fit::Section;
use corrugation::modal::ModalModel;
use corrugation::multipass::{SimulationOptions, SimulationState, Simulator, simulate};
use corrugation::pass::ContactFilter;
use corrugation::pass::filter::hertz_line_filter;
use corrugation::pass::time_domain::TimeDomainPass;
use num_complex::Complex64;
use proptest::prelude::*;
use simulate_kernel_common::{model, random_sections};

/// A modal mode as the section K_ci / (s^2 + 2 zeta w s + w^2).
fn modal_sections(m: &ModalModel) -> Vec<Section> {
    m.modes()
        .iter()
        .map(|md| {
            let w = md.angular_frequency();
            Section::Second {
                b1: 0.0,
                b0: md.force_gain(m.contact_stiffness()),
                a1: 2.0 * md.damping_ratio * w,
                a0: w * w,
            }
        })
        .collect()
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

/// The sections of a modal model simulate as the modal model: 30 passes of
/// 1-5 modes (the paper's two modes, an overdamped one, ...) at spread speeds
/// agree to 1e-11 of max |z|. The two differ only in rounding: the modal
/// pass scales the state by r_i = (k_c / m_i)(p_i - 1) / w_i^2 and weights it
/// by 1 - p_i, the section pass by 1 and -K_ci / w_i^2 (same product); the
/// relative rounding of ~1e-16 per step grows through the feedback of 30
/// passes by at most the passes' gain.
#[test]
fn modal_sections_give_the_modal_simulation() {
    for modes in 1..=5 {
        let m = model(modes, 3e-3);
        let z0: Vec<f64> = (0..3000)
            .map(|j| 1e-6 * ((0.07 * j as f64).sin() + if j == 400 { 1.0 } else { 0.0 }))
            .collect();
        let speeds: Vec<f64> = (0..30)
            .map(|k| 0.9 + 0.2 * ((k * 7) % 11) as f64 / 10.0)
            .collect();
        let opts = SimulationOptions::default();
        let modal = simulate(&m, 2e-4, &z0, &speeds, &opts).unwrap();
        let sim = Simulator::from_sections(
            &modal_sections(&m),
            m.wear_gain(),
            m.mean_speed(),
            2e-4,
            ContactFilter::None,
            opts,
        )
        .unwrap();
        let mut st = SimulationState::initial(&z0);
        sim.advance(&mut st, &speeds).unwrap();
        assert_eq!(st.log2_scale, modal.log2_scale);
        let scale = max_abs(&modal.profile);
        for (a, b) in st.profile.iter().zip(&modal.profile) {
            assert!((a - b).abs() <= 1e-11 * scale, "{modes} modes: {a} {b}");
        }
    }
}

/// The complex gain G of one pass on z = cos(k x): the least-squares fit of
/// (out - z) / K_b = Re(G) cos(k x) - Im(G) sin(k x) over the points
/// [from, to).
fn measured_gain(
    z: &[f64],
    out: &[f64],
    kb: f64,
    k: f64,
    dx: f64,
    from: usize,
    to: usize,
) -> Complex64 {
    let (mut cc, mut ss, mut cs, mut gc, mut gs) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for j in from..to {
        let (s, c) = (k * j as f64 * dx).sin_cos();
        let g = (out[j] - z[j]) / kb;
        cc += c * c;
        ss += s * s;
        cs += c * s;
        gc += g * c;
        gs += g * s;
    }
    let det = cc * ss - cs * cs;
    let alpha = (gc * ss - gs * cs) / det;
    let beta = (gs * cc - gc * cs) / det;
    Complex64::new(alpha, -beta)
}

fn d_of(sections: &[Section], s: Complex64) -> Complex64 {
    sections.iter().map(|sec| sec.eval(s)).sum()
}

/// Well-damped random sections (zeta >= 0.05 for pairs), so that the start
/// transient (the modes start at rest at x = 0) has died out in the second
/// half of the track: decay e^{-zeta w t} with t = x / (a V).
fn damped_sections(count: usize, seed: u64) -> Vec<Section> {
    random_sections(count, seed)
        .into_iter()
        .map(|s| match s {
            Section::Second { b1, b0, a1, a0 } => {
                let w = a0.sqrt();
                Section::Second {
                    b1,
                    b0,
                    a1: a1.max(0.1 * w),
                    a0,
                }
            }
            first => first,
        })
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]
    /// One pass of a random rational D (pairs with numerators, real poles,
    /// overdamped pairs) over a sine of one wavelength lambda gives the growth
    /// of the frequency domain, G = 1 - D(i a k V) (k = 2 pi / lambda), to the
    /// grid's first-order-hold error. The FOH integrates the linear
    /// interpolant of the sampled sine exactly; that interpolant differs from
    /// the sine by at most (k dx)^2 / 8 of its amplitude, and the bracket
    /// passes the difference through 1 - D, whose gain is at most
    /// 1 + sum_i max |D_i| (`dynamic_gain_bound`): the tolerance is
    /// (k dx)^2 / 8 (1 + bound), plus 1e-9 for the least-squares fit.
    #[test]
    fn sections_growth_matches_the_frequency_domain(
        count in 1usize..=10,
        seed in 0u64..500,
        wavelength_points in 20.0f64..400.0,
        a in 0.8f64..1.25,
    ) {
        let secs = damped_sections(count, seed);
        let (dx, v, kb) = (2e-4, 22.22, 1e-3);
        let pass = TimeDomainPass::from_sections(&secs, kb, v, dx).unwrap();
        let n = 40_000;
        let k = std::f64::consts::TAU / (wavelength_points * dx);
        let z: Vec<f64> = (0..n).map(|j| (k * j as f64 * dx).cos()).collect();
        let mut out = vec![0.0; n];
        pass.run_pass(a, &z, &mut out).unwrap();
        let g = measured_gain(&z, &out, kb, k, dx, n / 2, n);
        let expect = Complex64::new(1.0, 0.0) - d_of(&secs, Complex64::new(0.0, a * k * v));
        let tol = (k * dx).powi(2) / 8.0 * (1.0 + pass.dynamic_gain_bound()) + 1e-9;
        prop_assert!((g - expect).norm() <= tol, "{} vs {}: {} > {}", g, expect, (g - expect).norm(), tol);
    }
}

/// Three passes of a random D (10 sections) on a grid of 0.2 mm against the
/// same on a grid of 0.025 mm (every 8th point compared), over a smooth
/// profile (a Gaussian bump of 3 mm standard deviation and a sine of 20 mm):
/// the change of the profile agrees to 1e-3 of its largest value (measured
/// 7.6e-4: the bump's scale sigma = 15 dx gives (dx / sigma)^2 / 8 = 5.6e-4
/// per unit gain); the difference is the coarse grid's O(dx^2) FOH error,
/// and halving dx cuts it by 4 +- 20 % (second-order convergence, checked
/// on 0.2 / 0.1 mm).
#[test]
fn sections_converge_to_a_fine_grid_reference() {
    let secs = damped_sections(10, 42);
    let (v, kb) = (22.22, 1e-3);
    let length = 0.6;
    let profile = |x: f64| {
        (-(x - 0.1).powi(2) / (2.0 * 3e-3f64.powi(2))).exp()
            + 0.3 * (std::f64::consts::TAU * x / 0.02).sin()
    };
    let change = |dx: f64| -> Vec<f64> {
        let n = (length / dx).round() as usize;
        let z0: Vec<f64> = (0..n).map(|j| profile(j as f64 * dx)).collect();
        let pass = TimeDomainPass::from_sections(&secs, kb, v, dx).unwrap();
        let mut z = z0.clone();
        let mut out = vec![0.0; n];
        for a in [1.0, 0.9, 1.1] {
            pass.run_pass(a, &z, &mut out).unwrap();
            std::mem::swap(&mut z, &mut out);
        }
        z.iter().zip(&z0).map(|(a, b)| (a - b) / kb).collect()
    };
    let coarse = change(2e-4);
    let half = change(1e-4);
    let fine = change(2.5e-5);
    let err = |c: &[f64], stride: usize| {
        c.iter()
            .enumerate()
            .map(|(j, v)| (v - fine[j * stride]).abs())
            .fold(0.0f64, f64::max)
    };
    let scale = max_abs(&fine);
    let (e1, e2) = (err(&coarse, 8), err(&half, 4));
    assert!(e1 <= 1e-3 * scale, "{e1} vs {scale}");
    // fine has its own error e1 / 64: the ratio (e1 - e1/64) / (e2 - e1/64) ~ 4.
    let ratio = e1 / e2;
    assert!((ratio - 4.0).abs() < 0.8, "convergence ratio {ratio}");
}

/// The contact filter's growth per pass of a sine, without dynamics (no
/// sections: D = 0, A = 1 + K_b H(k)^2) and with them
/// (A = 1 + K_b H(k)^2 (1 - D)), against the closed-form H(k) = 3 (sin u -
/// u cos u) / u^3, u = k a, for wavelengths from 3 a to 100 a, a = 6 mm on
/// a 0.2 mm grid, and a = 2 mm (dx / a = 0.1): to 1e-3 (the convolution's
/// own error, the truncation of its window, is below 1e-5; with dynamics the
/// FOH tolerance above is added).
#[test]
fn contact_filter_growth_is_h_squared() {
    let (dx, v, kb) = (2e-4, 22.22, 1e-3);
    let secs = damped_sections(6, 7);
    for semi_axis in [6e-3, 2e-3] {
        for ratio in [3.0, 4.0, 6.0, 10.0, 20.0, 50.0, 100.0] {
            let lambda = ratio * semi_axis;
            let k = std::f64::consts::TAU / lambda;
            let h = hertz_line_filter(k * semi_axis);
            // Whole wavelengths in the window, far from both ends (2 a + 20 lambda).
            let n = ((40.0 * lambda + 20.0 * semi_axis) / dx).ceil() as usize;
            let z: Vec<f64> = (0..n).map(|j| (k * j as f64 * dx).cos()).collect();
            let (from, to) = (n / 2, n - (4.0 * semi_axis / dx) as usize);
            let mut out = vec![0.0; n];
            let bare = TimeDomainPass::from_sections(&[], kb, v, dx)
                .unwrap()
                .with_contact_filter(ContactFilter::Hertz { semi_axis })
                .unwrap();
            bare.run_pass(1.0, &z, &mut out).unwrap();
            let g = measured_gain(&z, &out, kb, k, dx, from, to);
            assert!(
                (g - h * h).norm() < 1e-3,
                "a {semi_axis} lambda/a {ratio}: {g} vs {}",
                h * h
            );
            let pass = TimeDomainPass::from_sections(&secs, kb, v, dx)
                .unwrap()
                .with_contact_filter(ContactFilter::Hertz { semi_axis })
                .unwrap();
            pass.run_pass(1.05, &z, &mut out).unwrap();
            let g = measured_gain(&z, &out, kb, k, dx, from, to);
            let one_minus_d =
                Complex64::new(1.0, 0.0) - d_of(&secs, Complex64::new(0.0, 1.05 * k * v));
            let tol = 1e-3 + (k * dx).powi(2) / 8.0 * (1.0 + pass.dynamic_gain_bound());
            assert!(
                (g - h * h * one_minus_d).norm() < tol,
                "dynamics, lambda/a {ratio}"
            );
        }
    }
}

/// The discrete filter's transform against H(k): at wavenumbers up to
/// pi / dx the weights' transform sum_m c_m cos(k m dx) (the weights are
/// symmetric) is H(k a) to 1e-5, they sum to 1, and a flat profile far from
/// the ends passes unchanged (A(0) = 1 with D(0) = 1).
#[test]
fn filter_weights_transform_to_h() {
    let dx = 2e-4;
    for a in [6e-3, 2e-3, 5e-4] {
        let pass = TimeDomainPass::from_sections(&[], 1e-3, 20.0, dx)
            .unwrap()
            .with_contact_filter(ContactFilter::Hertz { semi_axis: a })
            .unwrap();
        let w = pass.filter_weights();
        let half = w.len() / 2;
        assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-14);
        for i in 0..=40 {
            let k = std::f64::consts::PI / dx * i as f64 / 41.0;
            let t: f64 = w
                .iter()
                .enumerate()
                .map(|(idx, c)| c * (k * (idx as f64 - half as f64) * dx).cos())
                .sum();
            let h = hertz_line_filter(k * a);
            assert!((t - h).abs() < 1e-5, "a {a} k {k}: {t} vs {h}");
        }
    }
    // Flat profile, D(0) = 1 (b0 / a0 = 1): unchanged in the interior, once
    // the start transient has decayed (e^{-zeta w t} = e^{-25} at x_5000).
    let secs = [Section::Second {
        b1: 50.0,
        b0: 4e6,
        a1: 1000.0,
        a0: 4e6,
    }];
    let pass = TimeDomainPass::from_sections(&secs, 1e-3, 20.0, dx)
        .unwrap()
        .with_contact_filter(ContactFilter::Hertz { semi_axis: 6e-3 })
        .unwrap();
    let z = vec![1.0; 6000];
    let mut out = vec![0.0; 6000];
    pass.run_pass(1.0, &z, &mut out).unwrap();
    assert!((out[5000] - 1.0).abs() < 1e-12, "{}", out[5000] - 1.0);
    // The edge convention, without dynamics (D = 0): the profile is zero
    // outside the grid, so at x = 0 the patch sees the weights of m <= 0 of
    // a flat profile (u_0 ~ 1/2) and lays half of that again:
    // z_1(0) - 1 = K_b sum_m c_m u_{-m}, u_i = sum_{0 <= i - m < N} c_m.
    let bare = TimeDomainPass::from_sections(&[], 1e-3, 20.0, dx)
        .unwrap()
        .with_contact_filter(ContactFilter::Hertz { semi_axis: 6e-3 })
        .unwrap();
    bare.run_pass(1.0, &z, &mut out).unwrap();
    let w = bare.filter_weights();
    let half = w.len() as i64 / 2;
    let u = |i: i64| -> f64 {
        (-half..=half)
            .filter(|m| (0..6000).contains(&(i - m)))
            .map(|m| w[(m + half) as usize])
            .sum()
    };
    let edge: f64 = (-half..=half)
        .filter(|m| (0..6000).contains(&(-m)))
        .map(|m| w[(m + half) as usize] * u(-m))
        .sum();
    assert!(((out[0] - 1.0) / 1e-3 - edge).abs() < 1e-12);
    assert!(edge > 0.3 && edge < 0.5, "{edge}");
    assert!(((out[3000] - 1.0) / 1e-3 - 1.0).abs() < 1e-12);
}

/// The filter routes the fast kernel to the reference: same bits either way.
#[test]
fn filtered_simulation_same_bits_on_both_kernels() {
    use corrugation::multipass::Kernel;
    let secs = damped_sections(5, 3);
    let z0: Vec<f64> = (0..1500).map(|j| (0.05 * j as f64).sin()).collect();
    let speeds = [1.0, 0.95, 1.05, 1.0];
    let run = |kernel| {
        let opts = SimulationOptions {
            kernel,
            ..SimulationOptions::default()
        };
        let sim = Simulator::from_sections(
            &secs,
            1e-3,
            22.22,
            2e-4,
            ContactFilter::Hertz { semi_axis: 5e-3 },
            opts,
        )
        .unwrap();
        let mut st = SimulationState::initial(&z0);
        sim.advance(&mut st, &speeds).unwrap();
        st.profile
    };
    assert_eq!(run(Kernel::Fast), run(Kernel::Reference));
    assert!(
        Simulator::from_sections(
            &secs,
            1e-3,
            22.22,
            2e-4,
            ContactFilter::Hertz { semi_axis: -1.0 },
            SimulationOptions::default()
        )
        .is_err()
    );
}
