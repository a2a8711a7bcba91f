//! The time-domain simulation against independent results: the
//! frequency-domain pass product (eq 10), the closed-form steady response of
//! one mode to a sine, exact identities (K_b = 0, linearity, power-of-two
//! renormalisation) and the Monte Carlo's determinism and fitted growth.

use std::f64::consts::TAU;

use corrugation::growth::{GrowthOptions, growth_rate};
use corrugation::modal::{ModalModel, ModalModelParts, Mode};
use corrugation::multipass::{
    MonteCarloSpec, SimulationOptions, monte_carlo, sequence_speeds, simulate,
};
use corrugation::pass::PassTransfer;
use corrugation::pass::time_domain::TimeDomainPass;
use corrugation::speed::{Family, SpeedDistribution, Spread};
use num_complex::Complex64;

/// Two modes damped enough (zeta = 0.05) that transients die within a track
/// of a few metres.
fn damped(wear_gain: f64) -> ModalModel {
    ModalModel::from_parts(ModalModelParts {
        name: None,
        mean_speed: 22.22,
        contact_stiffness: 1.254e9,
        wheel_load: None,
        wear_gain,
        wear_acceleration: 1.0,
        contact_filter: None,
        contact_semi_axis: None,
        fit_band_hz: None,
        fit_error: None,
        fit_sections: Vec::new(),
        modes: vec![
            Mode {
                frequency_hz: 297.53,
                damping_ratio: 0.05,
                modal_mass: 580763.7,
                wheel_participation: 40.733,
            },
            Mode {
                frequency_hz: 5095.9,
                damping_ratio: 0.05,
                modal_mass: 50.004,
                wheel_participation: -0.003507,
            },
        ],
    })
    .unwrap()
}

/// A raised-cosine bump of `length` (m) starting at `start` (m), height 1e-6.
fn smooth_bump(points: usize, dx: f64, start: f64, length: f64) -> Vec<f64> {
    (0..points)
        .map(|j| {
            let u = (j as f64 * dx - start) / length;
            if (0.0..=1.0).contains(&u) {
                0.5e-6 * (1.0 - (TAU * u).cos())
            } else {
                0.0
            }
        })
        .collect()
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

/// z_n - z_0 by the frequency domain: prod_k A(i w; a_k) - 1 applied to the
/// DFT of z_0 zero-padded to 8 N (the response's tail beyond 8 N is e^-100
/// small, so the circular convolution is the linear one), first N points.
fn frequency_domain_change(model: &ModalModel, dx: f64, z0: &[f64], speeds: &[f64]) -> Vec<f64> {
    let n = z0.len();
    let nf = 8 * n;
    let (fwd, inv) = corrugation_fft::real_pair(nf);
    let mut x = vec![0.0; nf];
    x[..n].copy_from_slice(z0);
    let mut spec = fwd.make_output_vec();
    fwd.process(&mut x, &mut spec).unwrap();
    let tf = PassTransfer::new(model);
    for (m, c) in spec.iter_mut().enumerate() {
        let w = TAU * m as f64 * model.mean_speed() / (nf as f64 * dx);
        let s = Complex64::new(0.0, w);
        let mut prod = Complex64::new(1.0, 0.0);
        for &a in speeds {
            prod *= tf.eval(s, a);
        }
        *c *= (prod - 1.0) / nf as f64;
    }
    spec[0].im = 0.0;
    spec[nf / 2].im = 0.0;
    let mut out = inv.make_output_vec();
    inv.process(&mut spec, &mut out).unwrap();
    out.truncate(n);
    out
}

fn simulated_change(model: &ModalModel, dx: f64, z0: &[f64], speeds: &[f64]) -> Vec<f64> {
    let r = simulate(model, dx, z0, speeds, &SimulationOptions::default()).unwrap();
    let s = r.log_scale.exp();
    r.profile.iter().zip(z0).map(|(z, z0)| z * s - z0).collect()
}

#[test]
fn change_after_n_passes_equals_frequency_domain_product() {
    // 20 passes, speed ratios 0.9..1.1, K_b = 1e-3 (z_n - z_0 is ~5 % of z_0).
    let model = damped(1e-3);
    let speeds: Vec<f64> = (0..20).map(|k| 0.9 + 0.01 * k as f64).collect();
    let mut errors = Vec::new();
    for dx in [4e-4, 2e-4] {
        let n = (1.5 / dx) as usize;
        let z0 = smooth_bump(n, dx, 0.05, 0.04);
        let td = simulated_change(&model, dx, &z0, &speeds);
        let fd = frequency_domain_change(&model, dx, &z0, &speeds);
        let diff: Vec<f64> = td.iter().zip(&fd).map(|(a, b)| a - b).collect();
        let rel = max_abs(&diff) / max_abs(&fd);
        errors.push(rel);
    }
    // Measured: 9.37e-5 at dx = 0.4 mm and 2.34e-5 at 0.2 mm (max-norm,
    // relative to max |z_n - z_0|), ratio 4.00. The agreement is the grid's
    // own error: it falls by 4 (second order: the piecewise-linear profile
    // against the band-limited one of the DFT) when dx halves. Tolerances:
    // 2e-4 and 5e-5 (about 2x measured), ratio within [3.5, 4.5].
    assert!(errors[0] < 2e-4 && errors[1] < 5e-5, "{errors:?}");
    let ratio = errors[0] / errors[1];
    assert!((3.5..=4.5).contains(&ratio), "{errors:?} ratio {ratio}");
}

#[test]
fn one_pass_matches_the_closed_form_steady_sine_response() {
    // One mode, speed ratio 1.1, sine of 74 mm, dx = 10 um: after 0.3 s of
    // wheel time (28 decay times of the zeta = 0.05 mode, e^-28 ~ 1e-12) the
    // response is the steady one, y = Im[c Z e^{i W tau} / (w^2 - W^2 + 2 i zeta w W)].
    let mut model = damped(2e-3).into_parts();
    model.modes.truncate(1);
    let model = ModalModel::from_parts(model).unwrap();
    let (a, lambda, amp, dx) = (1.1, 0.074, 1e-6, 1e-5);
    let v = a * model.mean_speed();
    let n = (0.3 * v / dx) as usize;
    let z: Vec<f64> = (0..n)
        .map(|j| amp * (TAU * j as f64 * dx / lambda).sin())
        .collect();
    let pass = TimeDomainPass::new(&model, dx).unwrap();
    let y = &pass.mode_responses(a, &z).unwrap()[0];
    let mut out = vec![0.0; n];
    pass.run_pass(a, &z, &mut out).unwrap();
    let m = &model.modes()[0];
    let w = m.angular_frequency();
    let c = model.contact_stiffness() / m.modal_mass * (m.wheel_participation - 1.0);
    let big_w = TAU * v / lambda; // frequency in the wheel's time
    let h = c / Complex64::new(w * w - big_w * big_w, 2.0 * m.damping_ratio * w * big_w);
    // And the whole pass against eq (8): z_1 = Im[Z A(i w_t; a) e^{i w_t t}].
    let tf = PassTransfer::new(&model);
    let a_pass = tf.eval(Complex64::new(0.0, TAU * model.mean_speed() / lambda), a);
    let (mut err_y, mut err_z, mut err_dz) = (0.0f64, 0.0f64, 0.0f64);
    for j in (n - 20_000)..n {
        let x = j as f64 * dx;
        let e = Complex64::from_polar(amp, TAU * x / lambda);
        err_y = err_y.max((y[j] - (h * e).im).abs());
        err_z = err_z.max((out[j] - (a_pass * e).im).abs());
        err_dz = err_dz.max(((out[j] - z[j]) - ((a_pass - 1.0) * e).im).abs());
    }
    let y_amp = (h * amp).norm();
    let dz_amp = ((a_pass - 1.0) * amp).norm();
    // Grid error of the piecewise-linear sine: (W h)^2 / 12 = 6.0e-8 relative
    // (W h = 2 pi dx / lambda; the first-order hold's sinc^2 factor).
    // Measured: 6.008e-8 for y (the predicted value to 4 digits), 4.8e-8 for
    // z_1 - z_0 and z_1. Tolerance 3x.
    let grid = (TAU * dx / lambda).powi(2) / 12.0;
    assert!(
        err_y < 3.0 * grid * y_amp,
        "y: {err_y:e} vs {:e}",
        grid * y_amp
    );
    assert!(
        err_dz < 3.0 * grid * dz_amp + 1e-22,
        "dz: {err_dz:e} vs {:e}",
        grid * dz_amp
    );
    assert!(err_z < 3.0 * grid * dz_amp + 4e-22, "z: {err_z:e}");
}

#[test]
fn zero_wear_gain_leaves_the_profile_unchanged() {
    let model = damped(0.0);
    let z0 = smooth_bump(3000, 2e-4, 0.05, 0.04);
    let speeds = [0.9, 1.0, 1.2, 0.95, 1.05, 1.1, 0.85, 1.0, 1.3, 0.7];
    let r = simulate(&model, 2e-4, &z0, &speeds, &SimulationOptions::default()).unwrap();
    assert_eq!(r.log2_scale, 0);
    // z + 0 * bracket is z exactly.
    assert_eq!(r.profile, z0);
}

#[test]
fn simulation_is_linear_in_the_initial_profile() {
    let model = damped(5e-3);
    let n = 4000;
    let z1 = smooth_bump(n, 2e-4, 0.05, 0.04);
    let z2: Vec<f64> = (0..n).map(|j| 1e-6 * (j as f64 * 0.37).sin()).collect();
    let mix: Vec<f64> = z1.iter().zip(&z2).map(|(a, b)| 3.0 * a - 0.7 * b).collect();
    let speeds: Vec<f64> = (0..40)
        .map(|k| 1.0 + 0.1 * (k as f64 * 1.3).sin())
        .collect();
    let run = |z: &[f64]| {
        let r = simulate(&model, 2e-4, z, &speeds, &SimulationOptions::default()).unwrap();
        let s = r.log_scale.exp();
        r.profile.iter().map(|v| v * s).collect::<Vec<f64>>()
    };
    let (r1, r2, rm) = (run(&z1), run(&z2), run(&mix));
    let lin: Vec<f64> = r1.iter().zip(&r2).map(|(a, b)| 3.0 * a - 0.7 * b).collect();
    let diff: Vec<f64> = rm.iter().zip(&lin).map(|(a, b)| a - b).collect();
    // Rounding only: ~40 passes x a few ulps, tolerance 1e-13 of the max.
    assert!(
        max_abs(&diff) <= 1e-13 * max_abs(&rm),
        "{:e}",
        max_abs(&diff) / max_abs(&rm)
    );
}

#[test]
fn renormalising_gives_the_same_bits_as_not() {
    // K_b = 0.02 grows the profile by ~e^9 over 300 passes: fits a double, so
    // a run renormalising every 7 passes (bound 2) must equal, after
    // rescaling by its 2^e, a run that never renormalises, bit for bit.
    let model = damped(0.02);
    let z0 = smooth_bump(600, 2e-4, 0.01, 0.02);
    let speeds: Vec<f64> = (0..300)
        .map(|k| 1.0 + 0.03 * (k as f64 * 0.7).sin())
        .collect();
    let plain = simulate(&model, 2e-4, &z0, &speeds, &SimulationOptions::default()).unwrap();
    let opts = SimulationOptions {
        renormalise_bound: 2.0,
        renormalise_every: Some(7),
        ..SimulationOptions::default()
    };
    let renorm = simulate(&model, 2e-4, &z0, &speeds, &opts).unwrap();
    assert_eq!(plain.log2_scale, 0);
    // The profile grows from 1e-6 to ~8e-3 m: e = -8 at the end.
    assert!(renorm.log2_scale < -5, "{}", renorm.log2_scale);
    assert!(max_abs(&renorm.profile) <= 2.0 && max_abs(&renorm.profile) >= 0.5);
    let f = 2f64.powi(renorm.log2_scale as i32);
    let back: Vec<u64> = renorm.profile.iter().map(|v| (v * f).to_bits()).collect();
    let want: Vec<u64> = plain.profile.iter().map(|v| v.to_bits()).collect();
    assert_eq!(back, want);
    assert!((renorm.log_scale - renorm.log2_scale as f64 * std::f64::consts::LN_2).abs() < 1e-12);
}

fn mc_case() -> (ModalModel, f64, Vec<f64>, SpeedDistribution, MonteCarloSpec) {
    let model = damped(1e-3);
    let dx = 2e-4;
    // 4.4 m: the zeta = 0.05 response decays by e^-18 along the track.
    let z0 = smooth_bump(22_000, dx, 0.02, 0.002);
    let dist = SpeedDistribution::symmetric(Family::Normal, Spread::Std(0.05)).unwrap();
    let peak = growth_rate(
        &model,
        &SpeedDistribution::Constant,
        &GrowthOptions::default(),
    )
    .unwrap();
    let spec = MonteCarloSpec {
        passes: 60,
        sequences: 6,
        seed: 42,
        frequency_hz: peak.peak_frequency_hz,
        fit_from_pass: 0,
        observe_every: 1,
    };
    (model, dx, z0, dist, spec)
}

#[test]
fn monte_carlo_is_thread_count_independent_and_fits_the_pass_product() {
    let (model, dx, z0, dist, spec) = mc_case();
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| monte_carlo(&model, dx, &z0, &dist, &spec).unwrap())
    };
    let one = run(1);
    let two = run(2);
    let three = run(3);
    assert_eq!(one, two);
    assert_eq!(one, three);
    // Each fitted slope against the frequency domain: ln|Z_k(w)| - ln|Z_0(w)|
    // = sum_{j<=k} ln|A(i w; a_j)| (the track holds the transients), so the
    // slope is the least-squares slope of those partial sums. Measured
    // 1.5e-5 to 1.9e-5 relative (the grid error (w h)^2/12 ~ 2e-5 of the
    // 300 Hz content; leakage of the finite track ~e^-18). Tolerance 1e-4.
    let tf = PassTransfer::new(&model);
    let w = TAU * spec.frequency_hz;
    for (s, sample) in one.iter().enumerate() {
        let speeds = sequence_speeds(&dist, spec.seed, s as u64, spec.passes);
        let mut cum = vec![0.0];
        for &a in &speeds {
            cum.push(cum.last().unwrap() + tf.log_gain(w, a));
        }
        let x: Vec<f64> = (0..=spec.passes).map(|k| k as f64).collect();
        let want = corrugation::spectrum::fit_growth_rate(&x, &cum).unwrap();
        assert!(
            (sample.log_growth_per_pass - want).abs() <= 1e-4 * want.abs(),
            "sequence {s}: {} vs {want}",
            sample.log_growth_per_pass
        );
    }
}

#[test]
fn band_peak_history_follows_the_profile_pass_by_pass() {
    // Bookkeeping: each row equals the band peak of a separate k-pass run,
    // and a sine at a bin frequency inside the band is found at its own
    // amplitude on the initial profile (pass 0).
    let model = damped(2e-3);
    let (n, dx) = (6000, 2e-4);
    let length = n as f64 * dx;
    let lambda = length / 16.0; // bin 16: 296.27 Hz at 22.22 m/s
    let z0: Vec<f64> = (0..n)
        .map(|j| 1e-6 * (TAU * j as f64 * dx / lambda).sin())
        .collect();
    let speeds = [1.0, 0.95, 1.05, 1.1, 0.9];
    let rows =
        corrugation::multipass::band_peak_history(&model, dx, &z0, &speeds, (250.0, 350.0), 2)
            .unwrap();
    assert_eq!(
        rows.iter().map(|r| r.pass).collect::<Vec<_>>(),
        vec![0, 2, 4]
    );
    assert!((rows[0].frequency_hz - 22.22 / lambda).abs() < 1e-9);
    assert!((rows[0].ln_amplitude - 1e-6f64.ln()).abs() < 1e-12);
    let mut an = corrugation::spectrum::SpectrumAnalyser::new(n, dx, 22.22).unwrap();
    for r in &rows {
        let s = simulate(
            &model,
            dx,
            &z0,
            &speeds[..r.pass],
            &SimulationOptions::default(),
        )
        .unwrap();
        let p = an.peak_in_band(&s.profile, 250.0, 350.0).unwrap().unwrap();
        assert_eq!(p.frequency_hz, r.frequency_hz);
        assert_eq!(p.amplitude.ln() + s.log_scale, r.ln_amplitude);
    }
}
