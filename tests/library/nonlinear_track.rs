//! The Hertz pass on a track (docs/model.md, "The Hertz pass on a track"):
//! the fixed-contact Hertz pass on the fitted closed-loop D(s) of a track
//! ([`NonlinearPass::on_track`]) against two independent routes: with the
//! linear law, the linear time-domain pass of the same fitted model; with
//! the Hertz law, the wheel rolling over the same track in the time domain
//! (the moving Hertz pass, eq (MW11)) at a slow speed, where the moving
//! load's own effect is small.

use corrugation::fit::{FitOptions, fit_pass_dynamics};
use corrugation::nonlinear::{ContactLaw, NonlinearPass};
use corrugation::pass::moving::{MovingContact, MovingPass, MovingWheel};
use corrugation::pass::receptance::RailReceptance;
use corrugation::pass::time_domain::TimeDomainPass;
use corrugation::physical::track::{TrackDerivation, derive_track};
use corrugation::track::Track;
use corrugation::track::moving::{Ring, RingOptions};

/// The README's 60E1 track on a continuous support, the contact filter off
/// (the Hertz pass has none).
fn continuous() -> TrackDerivation {
    let text = include_str!("../../examples/track-60e1-physical.toml")
        .replace("support = \"discrete\"", "support = \"continuous\"")
        .replace("contact_filter = \"hertz\"", "contact_filter = \"none\"");
    derive_track(&text, None, None).unwrap()
}

/// The fixed-contact Hertz pass of `d` on the fit of D over 20-3000 Hz to
/// 1e-2 (a continuous support's receptance is not rational, and the ring's
/// has many modes: the default 1e-3 takes more than 40 poles; the best at
/// most 40 are 2.1e-3 and 6.1e-3).
fn fixed(d: &TrackDerivation, dx: f64) -> NonlinearPass {
    let options = FitOptions {
        tolerance: 1e-2,
        ..FitOptions::default()
    };
    let fit = fit_pass_dynamics(&d.transfer, [20.0, 3000.0], 400, &options).unwrap();
    NonlinearPass::on_track(d, fit, dx).unwrap()
}

/// A sine of amplitude `a` (m), wavelength `lambda` (m), on `n` points of `dx`.
fn sine(a: f64, lambda: f64, dx: f64, n: usize) -> Vec<f64> {
    let k = std::f64::consts::TAU / lambda;
    (0..n).map(|j| a * (k * j as f64 * dx).sin()).collect()
}

/// The linear law: the Hertz pass's stepper on the fitted sections (their
/// velocity terms included) is the linear time-domain pass of the same
/// model: the profile change K_b b of a 1 um sine at 800 Hz agrees to
/// 1e-9 of its largest value (the two differ by the order of their sums
/// and fused multiply-adds: measured about 1e-13).
#[test]
fn the_linear_law_on_a_fitted_track_is_the_linear_time_domain_pass() {
    let d = continuous();
    let (v, f) = (d.transfer.mean_speed(), 800.0);
    let dx = v / f / 32.0;
    let pass = fixed(&d, dx);
    assert!(pass.model().is_fitted());
    let z = sine(1e-6, v / f, dx, 4000);
    let hertz = pass.run_pass(1.0, &z, ContactLaw::Linear).unwrap();
    let linear = TimeDomainPass::new(pass.model(), dx).unwrap();
    let mut out = vec![0.0; z.len()];
    linear.run_pass(1.0, &z, &mut out).unwrap();
    let scale = out
        .iter()
        .zip(&z)
        .map(|(o, z)| (o - z).abs())
        .fold(0.0, f64::max);
    let worst = (hertz.profile.iter().zip(&out))
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    println!("largest change {scale:.4e} m, largest difference {worst:.4e} m");
    assert!(
        scale > 0.0 && worst <= 1e-9 * scale,
        "{worst} against {scale}"
    );
    // Several passes take the one-by-one route (the wavefront carries no
    // velocity terms): the same as the passes one after another.
    let twice = pass.run_passes(&[1.0, 0.9], &z, ContactLaw::Hertz).unwrap();
    let first = pass.run_pass(1.0, &z, ContactLaw::Hertz).unwrap();
    let second = pass
        .run_pass(0.9, &first.profile, ContactLaw::Hertz)
        .unwrap();
    assert_eq!(twice, second);
}

/// The continuous track's ring (band 100-3000 Hz) and the same file with
/// the ring's own receptance (`Ring::receptance`, uniform along a
/// continuous support) as its measured track, tabulated at 600 points
/// evenly spaced in ln f over 15-3200 Hz: the fixed-contact route on the
/// moving pass's own track dynamics, so that the two routes differ only by
/// the fit and the moving load's effect. (The ring's time-domain damping
/// puts its contact force per unit profile about 10 % from the infinite
/// track's at 200 and 800 Hz here, more than check 1's 7 % for the
/// hysteretic ring: the routes are compared on one track model.)
fn ring_and_its_track() -> (Ring, TrackDerivation) {
    let d = continuous();
    let track: Track = match d.transfer.rail() {
        RailReceptance::Track { track, .. } => *track,
        _ => panic!("a modelled track"),
    };
    let ring = Ring::new(
        &track,
        RingOptions::for_band(&track, [100.0, 3000.0]).unwrap(),
    )
    .unwrap();
    let mut csv = String::from("frequency_hz,real,imag\n");
    for k in 0..600 {
        let f = 15.0 * (3200.0f64 / 15.0).powf(k as f64 / 599.0);
        let g = ring.receptance(0.1, f);
        csv += &format!("{f:e},{:e},{:e}\n", g.re, g.im);
    }
    let text = include_str!("../../examples/track-60e1-physical.toml");
    let head = &text[..text.find("[track]").unwrap()];
    let text = head.replace("contact_filter = \"hertz\"", "contact_filter = \"none\"")
        + "[track]\nsupport = \"measured\"\nmeasured = \"ring.csv\"\n";
    (ring, derive_track(&text, Some(&csv), None).unwrap())
}

/// The forces of the fixed-contact and the moving pass over the second
/// half of a pass at `v` m/s over a sine of amplitude `a` and wavelength
/// `lambda`: (the largest difference, the largest |P - P0| of the fixed
/// pass, the points out of contact of each).
fn forces(
    d: &TrackDerivation,
    ring: &Ring,
    law: ContactLaw,
    [v, a, lambda]: [f64; 3],
) -> (f64, f64, usize, usize) {
    let dx = lambda / 32.0;
    let z = sine(a, lambda, dx, (1.2 / dx) as usize);
    let pass = fixed(d, dx);
    let f = pass
        .run_pass(v / d.transfer.mean_speed(), &z, law)
        .unwrap()
        .force;
    let wheel = MovingWheel {
        contact_stiffness: d.contact.contact_stiffness,
        mass: d.parameters.wheel_mass,
        load: d.contact.load,
        wear_gain: 1e-7,
    };
    let moving = MovingPass::new(ring.clone(), wheel, dx).unwrap();
    let moving = match law {
        ContactLaw::Linear => moving,
        ContactLaw::Hertz => moving.with_contact(MovingContact::Hertz),
    };
    let m = moving.run(v, &z).unwrap().force;
    let p0 = d.contact.load;
    let half = z.len() / 2;
    let (mut diff, mut scale) = (0.0f64, 0.0f64);
    for j in half..z.len() {
        diff = diff.max((f[j] - m[j]).abs());
        scale = scale.max((f[j] - p0).abs());
    }
    let lost = |x: &[f64]| x[half..].iter().filter(|&&p| p <= 0.0).count();
    (diff, scale, lost(&f), lost(&m))
}

/// Slow (2 m/s, 800 Hz: lambda 2.5 mm): the fixed-contact Hertz pass on
/// the fitted D of the ring's receptance against the wheel rolling over
/// the ring. The two routes differ by the fit (1e-2) and the moving load's
/// effect, which are the same with either contact law: so the Hertz
/// forces, at an amplitude that takes the load from about 0.3 to 1.8 P0
/// and at one that lifts the wheel off the rail, must agree as well as the
/// linear forces do (1.5 times the linear difference plus 0.2 % of the
/// force range, for the harmonics that the nonlinearity makes above the
/// ring's band; measured: linear 1.06 %, Hertz 0.54 % and 0.51 %), and
/// the wheel must leave the rail at nearly the same points (within 5 % of
/// them; measured: the same 2,400 points).
#[test]
fn the_hertz_pass_on_a_track_is_the_moving_hertz_pass_at_slow_speed() {
    let (ring, d) = ring_and_its_track();
    let (v, lambda) = (2.0, 2.5e-3);
    let p0 = d.contact.load;
    // The linear force per metre of amplitude sets the amplitudes.
    let (diff, scale, ..) = forces(&d, &ring, ContactLaw::Linear, [v, 1e-6, lambda]);
    let per_metre = scale / 1e-6;
    let linear = diff / scale;
    println!("linear: |P - P0| {per_metre:.4e} N/m of amplitude, relative difference {linear:.3e}");
    for (share, loses) in [(0.7, false), (1.5, true)] {
        let a = share * p0 / per_metre;
        let (diff, scale, lost_f, lost_m) = forces(&d, &ring, ContactLaw::Hertz, [v, a, lambda]);
        let rel = diff / scale;
        println!(
            "Hertz at a = {a:.3e} m: relative difference {rel:.3e}, out of contact {lost_f} (fixed) and {lost_m} (moving)"
        );
        assert!(rel < 1.5 * linear + 2e-3, "a {a}: {rel} against {linear}");
        if loses {
            assert!(lost_f > 0 && lost_m > 0, "{lost_f} {lost_m}");
            let (lf, lm) = (lost_f as f64, lost_m as f64);
            assert!((lf - lm).abs() <= 0.05 * lf.max(lm), "{lost_f} {lost_m}");
        } else {
            assert_eq!((lost_f, lost_m), (0, 0));
        }
    }
}
