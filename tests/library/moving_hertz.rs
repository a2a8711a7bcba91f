//! The Hertz contact in the moving pass (issue 23, docs/model.md "The
//! moving wheel", the Hertz moving contact, eq (MW11)): small amplitudes
//! give the linear moving pass to first order in the amplitude, a large
//! one loses contact (F = 0, never below), and the contact's work still
//! balances the energy stored and dissipated.

use corrugation::pass::moving::{MovingContact, MovingPass, MovingWheel};
use corrugation::track::moving::{Ring, RingOptions};
use corrugation::track::{SupportKind, Track};

const WHEEL: MovingWheel = MovingWheel {
    contact_stiffness: 1.25e9,
    mass: 350.0,
    load: 6.5e4,
    wear_gain: 1e-7,
};

/// The static approach delta0 = 3 P0 / (2 k_c) of WHEEL's Hertz law, m.
const DELTA0: f64 = 1.5 * 6.5e4 / 1.25e9;

fn ring_of(kind: SupportKind) -> Ring {
    let track = Track {
        kind,
        ..Track::example()
    };
    Ring::new(
        &track,
        RingOptions::for_band(&track, [100.0, 1500.0]).unwrap(),
    )
    .unwrap()
}

/// A sine of amplitude `a` (m) at `f` Hz for speed `v` on `dx`, 1.5 m.
fn sine(a: f64, f: f64, v: f64, dx: f64) -> Vec<f64> {
    let k = std::f64::consts::TAU * f / v;
    let n = (1.5 / dx).round() as usize;
    (0..n).map(|j| a * (k * (j as f64 * dx)).sin()).collect()
}

/// The sine's force less the smooth rail's, max over the pass, and the
/// Hertz pass's deviation from the linear one in it (N), and each pass's
/// least force.
fn deviation(linear: &MovingPass, hertz: &MovingPass, v: f64, z: &[f64]) -> [f64; 4] {
    let smooth = vec![0.0; z.len()];
    let (l0, h0) = (
        linear.run(v, &smooth).unwrap(),
        hertz.run(v, &smooth).unwrap(),
    );
    let (l, h) = (linear.run(v, z).unwrap(), hertz.run(v, z).unwrap());
    let mut out = [0.0, 0.0, f64::MAX, f64::MAX];
    for j in 0..z.len() {
        let (dl, dh) = (l.force[j] - l0.force[j], h.force[j] - h0.force[j]);
        out[0] = out[0].max(dl.abs());
        out[1] = out[1].max((dh - dl).abs());
        out[2] = out[2].min(l.force[j]);
        out[3] = out[3].min(h.force[j]);
    }
    out
}

/// Small amplitude: the Hertz law C_H (delta0 + b)^(3/2) is its tangent
/// P0 + k_c b to a relative b / (4 delta0), so the Hertz pass's dynamic
/// force (less the smooth rail's) is the linear pass's to first order in
/// the amplitude a: relative deviation below a / (2 delta0) + 1e-3 (the
/// 1e-3: the cross term with the smooth rail's own ripple, measured
/// 4.4e-4), below 1e-3 at a = 0.1 um, and growing with a (measured on a
/// continuous support at 20 m/s, 800 Hz: 4.4e-4, 1.2e-3, 4.2e-3, 2.3e-2
/// at a = 0.1, 1, 4, 20 um; a / delta0 = 1.3e-3 ... 0.26).
#[test]
fn small_amplitude_hertz_is_the_linear_pass() {
    let ring = ring_of(SupportKind::Continuous);
    let (f, v) = (800.0, 20.0);
    let dx = v / f / 32.0;
    let linear = MovingPass::new(ring, WHEEL, dx).unwrap();
    let hertz = linear.clone().with_contact(MovingContact::Hertz);
    assert_eq!(hertz.contact(), MovingContact::Hertz);
    let mut last = 0.0;
    for a in [1e-7, 1e-6, 4e-6, 2e-5] {
        let [lin, dev, ..] = deviation(&linear, &hertz, v, &sine(a, f, v, dx));
        let rel = dev / lin;
        println!(
            "a {a:e}: relative deviation {rel:.4e} (a / delta0 {:.4e})",
            a / DELTA0
        );
        assert!(rel < 0.5 * a / DELTA0 + 1e-3, "a {a}: {rel}");
        assert!(rel > last, "a {a}: {rel} <= {last}");
        if a == 1e-7 {
            assert!(rel < 1e-3, "{rel}");
        }
        last = rel;
    }
}

/// A large amplitude (100 um, beyond delta0 = 78 um): the linear pass's
/// force goes below zero (a pull the rail cannot give), the Hertz pass's
/// stays at or above zero and is exactly zero where the wheel has left
/// the rail (discrete supports, 20 m/s, 800 Hz); the Hertz pass's work
/// on the modes and the wheel still balances the energy stored and
/// dissipated, to the trapezoid rule's error of the integrals: second
/// order in the step as for the linear pass (measured 3.5e-3, 8.7e-4,
/// 2.2e-4 of the work on lambda / 32, / 64, / 128), though the force
/// has a kink at each lift-off and landing.
#[test]
fn large_amplitude_loses_contact_and_balances_energy() {
    let ring = ring_of(SupportKind::Discrete);
    let (f, v) = (800.0, 20.0);
    let mut mismatch = Vec::new();
    for cells in [32.0, 64.0, 128.0] {
        let dx = v / f / cells;
        let linear = MovingPass::new(ring.clone(), WHEEL, dx).unwrap();
        let hertz = linear.clone().with_contact(MovingContact::Hertz);
        let z = sine(1e-4, f, v, dx);
        let [.., min_l, min_h] = deviation(&linear, &hertz, v, &z);
        let h = hertz.run(v, &z).unwrap();
        let lost = h.force.iter().filter(|&&f| f == 0.0).count();
        println!(
            "dx {dx:e}: least force linear {min_l:.4e} N, Hertz {min_h:.4e} N, {lost} points out of contact"
        );
        assert!(min_l < 0.0 && min_h == 0.0 && lost > 0);
        assert!(h.force.iter().all(|&f| f >= 0.0));
        let e = hertz.run_energy(v, &z).unwrap();
        let track = e.work_on_track - e.track_energy_change - e.track_dissipated;
        let wheel = e.work_on_wheels - e.wheel_energy_change;
        let scale = e.work_on_track.abs().max(e.wheel_energy_change.abs());
        println!(
            "energy mismatch: track {:.3e}, wheel {:.3e}",
            track / scale,
            wheel / scale
        );
        mismatch.push((track / scale).abs().max((wheel / scale).abs()));
    }
    assert!(mismatch[2] < 1e-3, "{mismatch:?}");
    for w in mismatch.windows(2) {
        assert!((0.15..0.35).contains(&(w[1] / w[0])), "{mismatch:?}");
    }
}

/// The sine's complex amplitude in `w` over the middle half, m.
fn amplitude(w: &[f64], k: f64, dx: f64) -> num_complex::Complex64 {
    let n = w.len();
    let range = n / 4..3 * n / 4;
    let count = range.len() as f64;
    range
        .map(|j| w[j] * num_complex::Complex64::from_polar(2.0 / count, -k * j as f64 * dx))
        .sum()
}

/// The contact filter (`with_contact_filter`): on a continuous support,
/// the linear contact, a sine of 25 mm (800 Hz at 20 m/s) under a Hertz
/// ellipse of semi-axis 6 mm, the wear the sine adds (the filtered pass's
/// wear on the sine less that on the smooth rail) is H(k)^2 times the
/// unfiltered pass's, H(k) = 3 (sin u - u cos u) / u^3 at u = k a the
/// closed form of the Hertz line filter: as the fixed-contact pass's
/// A = 1 + K_b H(k)^2 (1 - D), to 1e-4 (measured: H^2 = 0.624596, the
/// pass 0.624598 - 3e-6 i; the discrete weights and the ends).
#[test]
fn contact_filter_gives_the_wear_h_squared() {
    use corrugation::pass::ContactFilter;
    let (ratio, h2, filtered) = filtered_wear_ratio(&[(0.0, WHEEL)]);
    println!("H^2 {h2:.6}, measured {ratio:.6}");
    assert!((ratio - h2).norm() < 1e-4 * h2, "{ratio} {h2}");
    assert!(h2 < 0.8, "{h2}");
    assert_eq!(
        filtered.contact_filter(),
        ContactFilter::Hertz { semi_axis: 6e-3 }
    );
    assert!(
        filtered
            .with_contact_filter(ContactFilter::Hertz { semi_axis: -1.0 })
            .is_err()
    );
}

/// The contact filter with a train of wheels of one ellipse (a bogie of
/// two equal wheels 2.5 m apart): every wheel sees the profile through the
/// same H(k), and the wear they lay, summed, goes through it once more, so
/// the wear the sine adds is again H(k)^2 times the unfiltered train's, to
/// 1e-4 as for one wheel (the test above).
#[test]
fn contact_filter_of_a_train_gives_the_wear_h_squared() {
    let (ratio, h2, _) = filtered_wear_ratio(&[(0.0, WHEEL), (2.5, WHEEL)]);
    println!("train: H^2 {h2:.6}, measured {ratio:.6}");
    assert!((ratio - h2).norm() < 1e-4 * h2, "{ratio} {h2}");
}

/// The setup of the two tests above for the wheels `wheels` (offset m,
/// wheel): the ratio of the wear a sine of 25 mm adds at 20 m/s with the
/// Hertz filter of semi-axis 6 mm to that without, the closed form
/// H(k)^2, and the filtered pass.
fn filtered_wear_ratio(wheels: &[(f64, MovingWheel)]) -> (num_complex::Complex64, f64, MovingPass) {
    use corrugation::pass::ContactFilter;
    let ring = ring_of(SupportKind::Continuous);
    let (f, v, a) = (800.0, 20.0, 6e-3);
    let dx = v / f / 32.0;
    let k = std::f64::consts::TAU * f / v;
    let plain = MovingPass::with_wheels(ring, wheels, dx).unwrap();
    let filtered = plain
        .clone()
        .with_contact_filter(ContactFilter::Hertz { semi_axis: a })
        .unwrap();
    let z = sine(1e-6, f, v, dx);
    let smooth = vec![0.0; z.len()];
    let wear = |p: &MovingPass| -> Vec<f64> {
        let (r, r0) = (
            p.run_train(v, &z).unwrap(),
            p.run_train(v, &smooth).unwrap(),
        );
        (0..z.len())
            .map(|j| r.profile[j] - z[j] - r0.profile[j])
            .collect()
    };
    let (c, cf) = (
        amplitude(&wear(&plain), k, dx),
        amplitude(&wear(&filtered), k, dx),
    );
    assert!(c.norm() > 0.0);
    let h = corrugation::pass::filter::hertz_line_filter(k * a);
    (cf / c, h * h, filtered)
}
