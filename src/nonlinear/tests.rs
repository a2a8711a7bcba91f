//! Tests of the nonlinear pass: the laws against independent evaluations,
//! the linear law against the linear pass, the small-amplitude limit, and
//! the step-doubling error estimate against a fine reference.

use super::*;
use crate::physical::PhysicalParameters;

const DX: f64 = 2e-4;

fn table1() -> (PhysicalParameters, NonlinearPass) {
    let params = PhysicalParameters::table1();
    let pass = NonlinearPass::new(&params, DX).unwrap();
    (params, pass)
}

/// A sine of amplitude `amp` at the Table 1 growth peak (74.51 mm) over
/// `points` grid points.
fn sine(amp: f64, points: usize, dx: f64) -> Vec<f64> {
    (0..points)
        .map(|j| amp * (std::f64::consts::TAU * j as f64 * dx / 0.07451).sin())
        .collect()
}

fn max_abs(v: impl Iterator<Item = f64>) -> f64 {
    v.fold(0.0, |m, x| m.max(x.abs()))
}

/// The instantaneous-load wear against the full chain of `physical` (a
/// Hertz solve at each load, Carter, T gamma: an independent evaluation),
/// to 1e-12; gross slip and contact loss as stated.
#[test]
fn wear_law_is_the_physical_chain_at_each_load() {
    let (params, pass) = table1();
    let w = pass.wear();
    let traction = params.traction_ratio * params.friction_coefficient * params.wheel_load;
    for k in [0.5, 0.8, 1.0, 1.3, 2.0, 4.0] {
        let p = k * params.wheel_load;
        let direct = params.steady_wear_at(p, traction).unwrap() * params.wear_acceleration;
        assert!((w.depth(p) / direct - 1.0).abs() < 1e-12, "P = {k} P0");
    }
    // Gross slip below P = T / mu: the value at T = mu P (q = 1).
    let slip = traction / params.friction_coefficient;
    let at_slip = w.depth(0.5 * slip);
    assert_eq!(w.depth(0.25 * slip), at_slip);
    assert!((at_slip / w.steady_wear - 1.0 / creep_factor(params.traction_ratio)).abs() < 1e-12);
    // Continuous at P = T / mu (f(1 - e) = 1 - sqrt(e); e ~ 1e-16 there).
    assert!((w.depth(slip) / at_slip - 1.0).abs() < 1e-7);
    assert_eq!(w.depth(0.0), 0.0);
    assert_eq!(w.variation(params.wheel_load), 0.0);
}

/// Linearised at P0 the wear chain gives eq (4)'s K_b: k_c d(variation)/dP
/// = K_b, by a central difference of step 1e-4 P0 (truncation ~1e-8,
/// rounding ~1e-12; tolerance 1e-7).
#[test]
fn linearised_wear_is_the_wear_gain() {
    let (params, pass) = table1();
    let (p0, h) = (params.wheel_load, 1e-4 * params.wheel_load);
    let w = pass.wear();
    let slope = (w.variation(p0 + h) - w.variation(p0 - h)) / (2.0 * h);
    let kb = pass.model().wear_gain;
    assert!(
        (slope * pass.law().stiffness / kb - 1.0).abs() < 1e-7,
        "{slope}"
    );
}

/// The Hertz law: P0 + k_c (b + n(b)) = C_H (delta0 + b)^(3/2) to 1e-13
/// of P0; the tangent at P0 is k_c (central difference, 1e-8); n -> delta0
/// r^2 / 4 at small r.
#[test]
fn hertz_remainder_is_the_law_minus_its_tangent() {
    let (_, pass) = table1();
    let law = pass.law();
    for r in [-1.5, -1.0, -0.7, -0.01, -1e-7, 0.0, 1e-9, 0.003, 0.5, 3.0] {
        let b = r * law.approach;
        let direct = law.coefficient * (law.approach + b).max(0.0).powf(1.5);
        let (n, _) = law.remainder(b);
        let split = law.load + law.stiffness * (b + n);
        assert!((split - direct).abs() < 1e-13 * law.load, "r = {r}");
        assert!((law.force(b) - direct).abs() < 1e-13 * law.load, "r = {r}");
    }
    let h = 1e-6 * law.approach;
    let tangent = (law.force(h) - law.force(-h)) / (2.0 * h);
    assert!((tangent / law.stiffness - 1.0).abs() < 1e-8);
    let r = 1e-6;
    let (n, dn) = law.remainder(r * law.approach);
    assert!((n / (law.approach * r * r / 4.0) - 1.0).abs() < 1e-6);
    assert!((dn / (r / 2.0) - 1.0).abs() < 1e-6);
}

/// The linear law is the linear pass (`pass::time_domain`), to 1e-14 of
/// the largest change (the two sum the hold's terms in another order).
#[test]
fn linear_law_is_the_linear_pass() {
    let (_, pass) = table1();
    let z = sine(1e-6, 8000, DX);
    let out = pass.run_pass(1.03, &z, ContactLaw::Linear).unwrap();
    let reference = TimeDomainPass::new(pass.model(), DX).unwrap();
    let mut lin = vec![0.0; z.len()];
    reference.run_pass(1.03, &z, &mut lin).unwrap();
    let change = max_abs(lin.iter().zip(&z).map(|(a, b)| a - b));
    let diff = max_abs(out.profile.iter().zip(&lin).map(|(a, b)| a - b));
    // Both end with z + K_b b rounded to the ulp of z (the profile is 1e6
    // times the change): allow 2 eps max |z| beside 1e-14 of the change.
    let zmax = max_abs(z.iter().copied());
    assert!(
        diff <= 1e-14 * change + 2.0 * f64::EPSILON * zmax,
        "{diff} of {change}"
    );
    assert_eq!(out.steady_wear, 0.0);
}

/// The difference between the Hertz and the linear pass (profile change,
/// max-norm) over the linear change, on 6 m of a sine at the peak.
fn relative_difference(pass: &NonlinearPass, amp: f64) -> f64 {
    let z = sine(amp, 30_000, DX);
    let hz = pass.run_pass(1.0, &z, ContactLaw::Hertz).unwrap();
    let lin = pass.run_pass(1.0, &z, ContactLaw::Linear).unwrap();
    let change = max_abs(lin.profile.iter().zip(&z).map(|(a, b)| a - b));
    max_abs(hz.profile.iter().zip(&lin.profile).map(|(a, b)| a - b)) / change
}

/// The small-amplitude test: at 1e-12 m the passes agree to 1e-5,
/// and the difference is of first order in the amplitude: halving it halves
/// the difference (ratio 2 within 2 %).
#[test]
fn small_amplitudes_agree_with_the_linear_pass_to_first_order() {
    let (_, pass) = table1();
    let d1 = relative_difference(&pass, 1e-12);
    let d2 = relative_difference(&pass, 0.5e-12);
    assert!(d1 < 1e-5, "{d1}");
    assert!((d1 / d2 / 2.0 - 1.0).abs() < 0.02, "{d1} {d2}");
}

/// The step-doubling estimate against the error measured on a reference
/// at dx / 16 (whose own error is 256 times smaller): the estimate bounds
/// the real error of the profile and the force, and is within 3 times of
/// it (so it says something), with and without contact loss.
#[test]
fn step_doubling_bounds_the_real_error() {
    let params = PhysicalParameters::table1();
    let pass = NonlinearPass::new(&params, DX).unwrap();
    let fine = NonlinearPass::new(&params, DX / 16.0).unwrap();
    for amp in [2e-8, 3e-6] {
        let z = sine(amp, 10_000, DX);
        let e = pass
            .run_pass_with_error(1.0, &z, ContactLaw::Hertz)
            .unwrap();
        let mut zf = z.clone();
        for _ in 0..4 {
            zf = refine(&zf);
        }
        let r = fine.run_pass(1.0, &zf, ContactLaw::Hertz).unwrap();
        let real = max_abs(
            e.pass
                .profile
                .iter()
                .enumerate()
                .map(|(j, x)| x - r.profile[16 * j]),
        );
        let real_f = max_abs(
            e.pass
                .force
                .iter()
                .enumerate()
                .map(|(j, x)| x - r.force[16 * j]),
        );
        assert!(
            real <= e.profile_error && e.profile_error < 3.0 * real,
            "{amp}: {real} {}",
            e.profile_error
        );
        assert!(
            real_f <= e.force_error && e.force_error < 3.0 * real_f,
            "{amp}: {real_f} {}",
            e.force_error
        );
        if amp > 1e-6 {
            assert!(e.pass.contact_loss_fraction > 0.0);
        } else {
            assert_eq!(e.pass.contact_loss_fraction, 0.0);
        }
    }
}

/// Passes one after another with `run_pass` (the reference of the
/// wavefront).
fn pass_by_pass(pass: &NonlinearPass, speeds: &[f64], z0: &[f64], law: ContactLaw) -> PassOutput {
    let mut z = z0.to_vec();
    let mut last = None;
    for &a in speeds {
        let out = pass.run_pass(a, &z, law).unwrap();
        z = out.profile.clone();
        last = Some(out);
    }
    last.unwrap()
}

/// The wavefront over passes gives the bits of the passes one after
/// another: block sizes below, at and past [`LANES`], profiles shorter
/// than a block, shorter than, as long as and just longer than the skew
/// of a full block (`SKEW` (LANES - 1) points: no step with every lane
/// inside the profile, then one, two, three, four: the interior's
/// software pipeline over none to three steps), both laws, with and without contact
/// loss (3 um: the force touches zero), speed ratios different in every
/// lane; profiles from 0 and from an offset (a lane's first point is its
/// start, not a step from rest).
#[test]
fn wavefront_is_pass_after_pass_bit_for_bit() {
    let (_, pass) = table1();
    let span = super::wavefront::SKEW * (LANES - 1);
    let cases = [(2e-8, 4000), (3e-6, 4000), (1e-7, 3), (1e-7, 1)];
    let short = [
        (1e-7, span),
        (1e-7, span + 1),
        (1e-7, span + 2),
        (1e-7, span + 3),
        (1e-7, span + 4),
        (1e-7, 90),
    ];
    for (amp, points) in cases.into_iter().chain(short) {
        for offset in [0.0, 0.3 * amp] {
            let z0: Vec<f64> = sine(amp, points, DX).iter().map(|z| z + offset).collect();
            for count in [1, 5, LANES, 13, 2 * LANES + 1] {
                let speeds: Vec<f64> = (0..count).map(|k| 0.9 + 0.013 * k as f64).collect();
                for law in [ContactLaw::Hertz, ContactLaw::Linear] {
                    let fast = pass.run_passes(&speeds, &z0, law).unwrap();
                    let slow = pass_by_pass(&pass, &speeds, &z0, law);
                    let what = format!("{amp} m + {offset}, {points} points, {count} passes");
                    assert_eq!(fast, slow, "{what}, {law:?}");
                }
            }
        }
    }
    let lossy = pass
        .run_passes(&[1.0; 3], &sine(3e-6, 4000, DX), ContactLaw::Hertz)
        .unwrap();
    assert!(lossy.contact_loss_fraction > 0.0);
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(8))]
    /// The same for random amplitudes, speeds and pass counts.
    #[test]
    fn wavefront_matches_for_any_speeds(
        amp in 1e-9f64..5e-6,
        count in 1usize..12,
        spread in 0.0f64..0.2,
        points in 1usize..600,
    ) {
        let (_, pass) = table1();
        let z0 = sine(amp, points, DX);
        let speeds: Vec<f64> = (0..count).map(|k| 1.0 - spread * (k as f64 * 0.7).sin()).collect();
        let fast = pass.run_passes(&speeds, &z0, ContactLaw::Hertz).unwrap();
        let slow = pass_by_pass(&pass, &speeds, &z0, ContactLaw::Hertz);
        proptest::prop_assert_eq!(fast, slow);
    }
}

/// The observed wavefront gives every pass's tail and summary as the
/// passes one after another do (bit for bit), in order, for both laws, with
/// and without contact loss, blocks below, at and past [`LANES`]; its last
/// output is [`NonlinearPass::run_passes`]'s.
#[test]
fn observed_wavefront_is_every_single_pass() {
    let (_, pass) = table1();
    for (amp, points, from) in [(2e-8, 3000, 1000), (8e-6, 4000, 0), (1e-7, 5, 4)] {
        let z0 = sine(amp, points, DX);
        for count in [1, LANES, 2 * LANES + 3] {
            let speeds: Vec<f64> = (0..count).map(|k| 0.95 + 0.011 * k as f64).collect();
            for law in [ContactLaw::Hertz, ContactLaw::Linear] {
                let mut seen = Vec::new();
                let last = pass
                    .run_passes_observed(&speeds, &z0, law, from, |block| {
                        assert!(block.len() <= LANES);
                        seen.extend(block);
                        Ok(())
                    })
                    .unwrap();
                assert_eq!(seen.len(), count);
                if amp > 1e-6 && law == ContactLaw::Hertz {
                    assert!(seen.iter().any(|o| o.contact_loss_fraction > 0.0));
                }
                let mut z = z0.clone();
                for (k, (o, &a)) in seen.iter().zip(&speeds).enumerate() {
                    let single = pass.run_pass(a, &z, law).unwrap();
                    let what = format!("{amp} m, pass {k} of {count}, {law:?}");
                    assert_eq!(o.tail, single.profile[from..], "{what}");
                    assert_eq!(o.max_force_ratio, single.max_force_ratio, "{what}");
                    assert_eq!(
                        o.contact_loss_fraction, single.contact_loss_fraction,
                        "{what}"
                    );
                    z = single.profile;
                }
                assert_eq!(last, pass.run_passes(&speeds, &z0, law).unwrap());
                assert_eq!(last.profile, z);
            }
        }
    }
}

/// The observer's error stops the run; a tail past the grid is refused.
#[test]
fn observed_wavefront_stops_and_refuses() {
    let (_, pass) = table1();
    let z0 = sine(1e-8, 100, DX);
    let mut blocks = 0;
    let e = pass.run_passes_observed(&[1.0; 20], &z0, ContactLaw::Hertz, 50, |_| {
        blocks += 1;
        Err(Error::refused("enough"))
    });
    assert!(e.unwrap_err().to_string().contains("enough"));
    assert_eq!(blocks, 1);
    let e = pass.run_passes_observed(&[1.0], &z0, ContactLaw::Hertz, 100, |_| Ok(()));
    assert!(e.unwrap_err().to_string().contains("tail_from"));
}

/// Bad inputs are refused, not a panic.
#[test]
fn wavefront_refuses_empty_inputs() {
    let (_, pass) = table1();
    assert!(pass.run_passes(&[], &[0.0; 4], ContactLaw::Hertz).is_err());
    assert!(pass.run_passes(&[1.0], &[], ContactLaw::Hertz).is_err());
    assert!(
        pass.run_passes(&[-1.0], &[0.0; 4], ContactLaw::Hertz)
            .is_err()
    );
}
