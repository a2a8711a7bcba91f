//! Vector fitting (`corrugation::fit`): known rational functions recovered,
//! noisy data fitted to its noise, D(0) = 1 when asked, the pass transfer's
//! dynamic part D(s) = k_c G / (1 + k_c G) of a real track, refusals.

use corrugation::Error;
use corrugation::fit::{ErrorScale, FitOptions, RationalFit, vector_fit};
use corrugation::track::Track;
use num_complex::Complex64;
use proptest::prelude::*;
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};

const TAU: f64 = std::f64::consts::TAU;

fn jw(f_hz: f64) -> Complex64 {
    Complex64::new(0.0, TAU * f_hz)
}

fn log_grid(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|k| lo * (hi / lo).powf(k as f64 / (n - 1) as f64))
        .collect()
}

/// Points halfway (geometrically) between the samples: not fitted on.
fn midpoints(grid: &[f64]) -> Vec<f64> {
    grid.windows(2).map(|w| (w[0] * w[1]).sqrt()).collect()
}

/// A sum of pole-residue terms in s (rad/s): pairs (a, r) with their
/// conjugates, and real (a, r).
#[derive(Debug, Clone)]
struct Known {
    pairs: Vec<(Complex64, Complex64)>,
    reals: Vec<(f64, f64)>,
}

impl Known {
    fn eval(&self, s: Complex64) -> Complex64 {
        let pairs: Complex64 = self
            .pairs
            .iter()
            .map(|&(a, r)| r / (s - a) + r.conj() / (s - a.conj()))
            .sum();
        let reals: Complex64 = self.reals.iter().map(|&(a, r)| r / (s - a)).sum();
        pairs + reals
    }

    fn order(&self) -> usize {
        2 * self.pairs.len() + self.reals.len()
    }
}

/// Random stable functions of order 2-20 with poles in 15-700 Hz (inside
/// the sampled 10-1000 Hz), damping ratios 0.02-0.3 (resolved by the
/// 400-point grid, 1.2 % spacing), residues O(w), and 0-3 real poles.
fn known_function() -> impl Strategy<Value = Known> {
    (
        2usize..=20,
        any::<bool>(),
        prop::collection::vec((0.0..1.0f64, 0.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64), 20),
    )
        .prop_map(|(order, extra_reals, draws)| {
            let reals = (order % 2 + if extra_reals && order >= 4 { 2 } else { 0 }).min(order);
            let pairs = (order - reals) / 2;
            let omega = |u: f64| TAU * 15.0 * (700.0f64 / 15.0).powf(u);
            let mut known = Known {
                pairs: Vec::new(),
                reals: Vec::new(),
            };
            for &(u, z, x, y) in draws.iter().take(pairs) {
                let w = omega(u);
                let zeta = 0.02 + 0.28 * z;
                let a = Complex64::new(-zeta * w, w * (1.0 - zeta * zeta).sqrt());
                known.pairs.push((a, w * Complex64::new(x, y)));
            }
            for &(u, _, x, _) in draws.iter().skip(pairs).take(reals) {
                let p = omega(u);
                known.reals.push((-p, p * x));
            }
            known
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Exact samples of a known rational function of order 2-20 are fitted
    /// to 1e-10 of max |f| (the tolerance asked) at an order no higher than
    /// the function's, and the fit agrees off the samples (at the midpoints)
    /// to 1e-9 of max |f|: the function is recovered, not interpolated.
    #[test]
    fn a_known_rational_function_is_recovered(known in known_function()) {
        let f_hz = log_grid(10.0, 1000.0, 400);
        let data: Vec<Complex64> = f_hz.iter().map(|&f| known.eval(jw(f))).collect();
        let options = FitOptions {
            tolerance: 1e-10,
            max_order: known.order(),
            error_scale: ErrorScale::MaxData,
            ..FitOptions::default()
        };
        let fit = vector_fit(&f_hz, &data, &options).unwrap();
        prop_assert!(fit.error <= 1e-10);
        prop_assert!(fit.order() <= known.order());
        let scale = data.iter().map(|v| v.norm()).fold(0.0, f64::max);
        for f in midpoints(&f_hz) {
            let e = (fit.eval_hz(f) - known.eval(jw(f))).norm() / scale;
            prop_assert!(e < 1e-9, "at {} Hz: {:e}", f, e);
        }
    }
}

fn six_pole_function() -> Known {
    let pair = |f: f64, zeta: f64, r: Complex64| {
        let w = TAU * f;
        (
            Complex64::new(-zeta * w, w * (1.0 - zeta * zeta).sqrt()),
            w * r,
        )
    };
    Known {
        pairs: vec![
            pair(40.0, 0.1, Complex64::new(0.2, -0.5)),
            pair(180.0, 0.05, Complex64::new(-0.1, 0.3)),
            pair(600.0, 0.2, Complex64::new(0.4, 0.1)),
        ],
        reals: vec![],
    }
}

/// Data with complex Gaussian noise (sigma = 5e-5 of max |f| per part, so
/// |noise| reaches about 1.7e-4 over 400 samples): the fit at a tolerance of
/// 3e-4 stops at the function's order 6, its error is the noise's size
/// (above 5e-5: a 6-pole fit cannot follow the noise), and it is closer to
/// the clean function than the noise is (within 5e-5: least squares over
/// 800 rows averages 12 unknowns).
#[test]
fn noisy_data_is_fitted_to_its_noise_level() {
    let known = six_pole_function();
    let f_hz = log_grid(10.0, 1000.0, 400);
    let clean: Vec<Complex64> = f_hz.iter().map(|&f| known.eval(jw(f))).collect();
    let scale = clean.iter().map(|v| v.norm()).fold(0.0, f64::max);
    let sigma = 5e-5 * scale;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(12);
    let normal = Normal::new(0.0, sigma).unwrap();
    let noisy: Vec<Complex64> = clean
        .iter()
        .map(|v| v + Complex64::new(normal.sample(&mut rng), normal.sample(&mut rng)))
        .collect();
    let options = FitOptions {
        tolerance: 3e-4,
        error_scale: ErrorScale::MaxData,
        ..FitOptions::default()
    };
    let fit = vector_fit(&f_hz, &noisy, &options).unwrap();
    assert_eq!(fit.order(), 6);
    let noisy_scale = noisy.iter().map(|v| v.norm()).fold(0.0, f64::max);
    assert!(fit.error * noisy_scale > sigma, "{}", fit.error);
    let off = f_hz
        .iter()
        .zip(&clean)
        .map(|(&f, v)| (fit.eval_hz(f) - v).norm())
        .fold(0.0, f64::max);
    assert!(off < sigma, "{:e} vs {sigma:e}", off);
}

/// D(s) of a wheel (600 kg) on a contact spring (1.25e9 N/m) on a rail
/// mass (150 kg) on a viscously damped pad (1e8 N/m, zeta 0.2): exactly
/// rational of order 4, with D(0) = 1.
fn lumped_d(s: Complex64) -> Complex64 {
    let (mw, kc, mr, kp): (f64, f64, f64, f64) = (600.0, 1.25e9, 150.0, 1e8);
    let c = 2.0 * 0.2 * (kp * mr).sqrt();
    let g = 1.0 / (mw * s * s) + 1.0 / (mr * s * s + c * s + kp);
    kc * g / (1.0 + kc * g)
}

/// With `unit_dc` the fit is 1 at s = 0 to rounding (4 ulp, the sum of
/// four quotients), both by its real-arithmetic sum and by `eval(0)`; the
/// exact function is recovered (order 4, 1e-10 of max |1 - D|).
#[test]
fn unit_dc_makes_the_fit_one_at_zero() {
    let f_hz = log_grid(20.0, 3000.0, 300);
    let d: Vec<Complex64> = f_hz.iter().map(|&f| lumped_d(jw(f))).collect();
    let options = FitOptions {
        tolerance: 1e-10,
        unit_dc: true,
        ..FitOptions::default()
    };
    let fit = vector_fit(&f_hz, &d, &options).unwrap();
    assert_eq!(fit.order(), 4);
    assert!(
        (fit.dc_value() - 1.0).abs() <= 4.0 * f64::EPSILON,
        "{}",
        fit.dc_value() - 1.0
    );
    let at_zero = fit.eval(Complex64::new(0.0, 0.0));
    assert!(
        (at_zero.re - 1.0).abs() <= 4.0 * f64::EPSILON && at_zero.im == 0.0,
        "{at_zero}"
    );
    // A fit of data that is not 1 at 0 Hz, forced to 1 there, pays for it:
    // the same data scaled by 1.01 misses 1e-3 at order 4 with the constraint
    // and meets 1e-10 without it.
    let scaled: Vec<Complex64> = d.iter().map(|v| v * 1.01).collect();
    let four = FitOptions {
        max_order: 4,
        ..options
    };
    assert!(
        vector_fit(
            &f_hz,
            &scaled,
            &FitOptions {
                tolerance: 1e-3,
                ..four
            }
        )
        .is_err()
    );
    let free = vector_fit(
        &f_hz,
        &scaled,
        &FitOptions {
            unit_dc: false,
            ..four
        },
    )
    .unwrap();
    assert!((free.dc_value() - 1.01).abs() < 1e-8, "{}", free.dc_value());
}

/// The example track's driving-point receptance at midspan (0.3 m), a
/// rigid wheel of 600 kg and k_c = 1.25e9 N/m: the closed loop
/// D = k_c G / (1 + k_c G), G = G_w + G_r, G_w = 1 / (m_w s^2) = -1/(m_w w^2).
fn track_d(track: &Track, f_hz: &[f64]) -> Vec<Complex64> {
    let kc = 1.25e9;
    f_hz.iter()
        .map(|&f| {
            let w = TAU * f;
            let g = Complex64::new(-1.0 / (600.0 * w * w), 0.0) + track.receptance(0.3, 0.0, f);
            kc * g / (1.0 + kc * g)
        })
        .collect()
}

fn track_grid() -> Vec<f64> {
    log_grid(20.0, 3000.0, 400)
}

/// max |fit - D| / max |1 - D| on 4,000 frequencies across the band (ten
/// times the fitted grid, mostly off it).
fn fine_error(track: &Track, fit: &RationalFit) -> f64 {
    let fine = log_grid(20.0, 3000.0, 4000);
    let d = track_d(track, &fine);
    let scale = d.iter().map(|v| (1.0 - v).norm()).fold(0.0, f64::max);
    fine.iter()
        .zip(&d)
        .map(|(&f, v)| (fit.eval_hz(f) - v).norm())
        .fold(0.0, f64::max)
        / scale
}

fn reached(e: &Error) -> f64 {
    let text = e.to_string();
    let after = text
        .split("error ")
        .nth(1)
        .expect("the message names the error");
    after.split_whitespace().next().unwrap().parse().unwrap()
}

/// The example track (discrete supports, midspan), 20-3000 Hz, with
/// D(0) = 1: its constant loss factors (hysteretic damping; the ballast's is
/// 1.0) make G_r slightly non-causal. Without the comb of real poles
/// (`comb_poles = 0`: relocated, flipped poles only) the fit levels off
/// near 2e-3 of max |1 - D| (order 20-40), so the issue's 1e-3 is refused
/// with the error reached (between 1e-3 and 3e-3). With the comb (the
/// default) 1e-3 is met at an order of at most 40. The fit holds between
/// the samples: within 1.5 times its error on 4,000 frequencies, and its
/// poles are stable. The order and error are printed for the report.
#[test]
fn the_example_track_meets_the_issue_tolerance_with_the_comb() {
    let track = Track::example();
    let f_hz = track_grid();
    let d = track_d(&track, &f_hz);
    let options = FitOptions {
        unit_dc: true,
        ..FitOptions::default()
    };
    let without = FitOptions {
        comb_poles: 0,
        ..options
    };
    let refused = vector_fit(&f_hz, &d, &without).unwrap_err();
    assert!(matches!(refused, Error::Accuracy { .. }), "{refused}");
    let floor = reached(&refused);
    assert!(floor > 1e-3 && floor < 3e-3, "{refused}");
    let fit = vector_fit(&f_hz, &d, &options).unwrap();
    println!("example track without the comb: {refused}");
    println!(
        "example track at 1e-3: order {}, error {:.3e}",
        fit.order(),
        fit.error
    );
    assert!(fit.error <= 1e-3 && fit.order() <= 40);
    assert!(fit.poles().iter().all(|p| p.re < 0.0));
    assert!((fit.dc_value() - 1.0).abs() <= 1e-15);
    let fine = fine_error(&track, &fit);
    assert!(fine < 1.5 * fit.error, "{fine:e} vs {:e}", fit.error);
    // The round trip through the TOML form keeps every coefficient.
    let back = RationalFit::from_toml_str(&fit.to_toml_string()).unwrap();
    assert_eq!(back, fit);
}

/// The same track with the pad's and the ballast's loss factors lowered to
/// 0.1 (from 0.25 and 1.0; the rail's stays 0.02): the data are then nearly
/// causal and the issue's 1e-3 is met (order 26 today; at most 40), within
/// 1.5 times the error between the samples.
#[test]
fn a_nearly_causal_track_meets_the_issue_tolerance() {
    let mut track = Track::example();
    track.support.pad_loss_factor = 0.1;
    track.support.ballast_loss_factor = 0.1;
    let f_hz = track_grid();
    let d = track_d(&track, &f_hz);
    let options = FitOptions {
        unit_dc: true,
        ..FitOptions::default()
    };
    let fit = vector_fit(&f_hz, &d, &options).unwrap();
    println!(
        "track with support loss factors 0.1: order {}, error {:.3e}",
        fit.order(),
        fit.error
    );
    assert!(fit.error <= 1e-3);
    assert!(fit.poles().iter().all(|p| p.re < 0.0));
    let fine = fine_error(&track, &fit);
    assert!(fine < 1.5 * fit.error, "{fine:e} vs {:e}", fit.error);
}

/// max_order 4 cannot follow the track's modes: refused, naming the best
/// error reached (above the tolerance, and at least what order 4 reaches
/// on the lumped model's four poles would be: far above 1e-3).
#[test]
fn a_too_small_max_order_is_refused_with_the_error_reached() {
    let track = Track::example();
    let f_hz = track_grid();
    let d = track_d(&track, &f_hz);
    let options = FitOptions {
        max_order: 4,
        unit_dc: true,
        ..FitOptions::default()
    };
    let e = vector_fit(&f_hz, &d, &options).unwrap_err();
    let text = e.to_string();
    assert!(
        text.contains("max_order = 4") && text.contains("tolerance 1e-3"),
        "{text}"
    );
    let error = reached(&e);
    assert!(error > 1e-2 && error.is_finite(), "{text}");
    // The same order at that tolerance is accepted.
    let ok = vector_fit(
        &f_hz,
        &d,
        &FitOptions {
            tolerance: 1.01 * error,
            ..options
        },
    )
    .unwrap();
    assert!(ok.order() <= 4 && ok.error <= 1.01 * error);
}

/// Bad input is refused with the field and the reason, never a panic.
#[test]
fn bad_input_names_the_field() {
    let f = [10.0, 20.0, 30.0, 40.0];
    let v = [Complex64::new(1.0, 0.5); 4];
    let msg =
        |f: &[f64], v: &[Complex64], o: FitOptions| vector_fit(f, v, &o).unwrap_err().to_string();
    let two = FitOptions {
        max_order: 2,
        ..FitOptions::default()
    };
    assert!(msg(&f, &v[..3], two).starts_with("values = 3"));
    assert!(msg(&[10.0, 5.0, 30.0, 40.0], &v, two).starts_with("frequencies_hz[1] = 5"));
    assert!(msg(&[10.0, f64::NAN, 30.0, 40.0], &v, two).starts_with("frequencies_hz[1] = NaN"));
    assert!(
        msg(
            &f,
            &v,
            FitOptions {
                max_order: 0,
                ..two
            }
        )
        .starts_with("max_order = 0")
    );
    assert!(
        msg(
            &f,
            &v,
            FitOptions {
                max_order: 4,
                ..two
            }
        )
        .contains("more samples than poles")
    );
    assert!(
        msg(
            &f,
            &v,
            FitOptions {
                tolerance: -1.0,
                ..two
            }
        )
        .starts_with("tolerance = -1")
    );
    let mut nan = v;
    nan[2].im = f64::INFINITY;
    assert!(msg(&f, &nan, two).starts_with("values[2]"));
}

/// The TOML form refuses a section with mixed or missing keys, an unstable
/// pole and an unknown key, naming the section.
#[test]
fn bad_toml_names_the_section() {
    let good = "fit_band_hz = [20.0, 3000.0]\nfit_error = 1e-3\n\n[[section]]\nb1 = 1.0\nb0 = 2.0\na1 = 3.0\na0 = 4.0\n\n[[section]]\nr = 1.0\np = 5.0\n";
    let fit = RationalFit::from_toml_str(good).unwrap();
    assert_eq!(fit.order(), 3);
    // F(0) = 2/4 + 1/5.
    assert!((fit.dc_value() - 0.7).abs() < 1e-15);
    let err = |t: String| RationalFit::from_toml_str(&t).unwrap_err().to_string();
    assert!(err(good.replace("p = 5.0", "p = -5.0")).contains("section[1].p = -5"));
    assert!(err(good.replace("a0 = 4.0", "a0 = 0.0")).contains("section[0].a0 = 0"));
    assert!(err(good.replace("r = 1.0", "b1 = 1.0")).contains("section[1]"));
    assert!(err(good.replace("b0 = 2.0\n", "")).contains("section[0]"));
    assert!(err(good.replace("fit_error", "fit_eror")).contains("fit_eror"));
    assert!(err(good.replace("[20.0, 3000.0]", "[3000.0, 20.0]")).contains("fit_band_hz"));
}
