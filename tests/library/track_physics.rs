//! Track physics (issue 11): the receptance of a Timoshenko rail on
//! continuous and discrete supports, checked against independent methods,
//! closed forms, physical identities and the reference data in
//! `tests/data/` (docs/model.md, "Track models"). Every tolerance is stated
//! with its reason.

use crate::track_common;

use corrugation::track::timoshenko::Beam;
use corrugation::track::{RailSection, Support, SupportKind, Track};
use num_complex::Complex64;
use proptest::prelude::*;
use track_common::dense_receptance;

type C = Complex64;

fn continuous(track: Track) -> Track {
    Track {
        kind: SupportKind::Continuous,
        ..track
    }
}

/// The rows of `tests/data/track-receptance-example.csv`: frequency, then
/// continuous, sleeper and midspan receptances (m/N).
fn reference() -> Vec<(f64, [C; 3])> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/track-receptance-example.csv"
    );
    let text = std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("the reference data {path} is missing: {e}"));
    let rows: Vec<(f64, [C; 3])> = text
        .lines()
        .skip(1)
        .map(|line| {
            let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
            let c = |i: usize| C::new(v[i], v[i + 1]);
            (v[0], [c(1), c(3), c(5)])
        })
        .collect();
    assert_eq!(rows.len(), 300, "the reference CSV has 300 frequencies");
    rows
}

// ---------------------------------------------------------------------------
// Continuous support: closed form against a direct wavenumber integral.

/// The beam's dynamic stiffness in k, written from the two equations of
/// motion with the rotation eliminated (not from the library's dispersion
/// coefficients): K(k) = kGA k^2 (EI k^2 - rho I w^2) / (EI k^2 + kGA - rho I w^2) + s - m w^2.
fn stiffness_in_k(beam: &Beam, omega: f64, s: C, k: f64) -> C {
    let (ei, kga) = (beam.bending_stiffness, beam.shear_stiffness);
    let ri = beam.rotary_inertia * omega * omega;
    let k2 = k * k;
    kga * k2 * (ei * k2 - ri) / (ei * k2 + kga - ri) + s - beam.mass_per_length * omega * omega
}

/// Gauss-Legendre nodes and weights on [-1, 1] (Newton on P_n).
fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    (0..n)
        .map(|i| {
            let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
            let mut dp = 0.0;
            for _ in 0..100 {
                let (mut p0, mut p1) = (1.0, x);
                for j in 2..=n {
                    let p2 = ((2 * j - 1) as f64 * x * p1 - (j - 1) as f64 * p0) / j as f64;
                    p0 = p1;
                    p1 = p2;
                }
                dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
                let dx = p1 / dp;
                x -= dx;
                if dx.abs() < 1e-16 {
                    break;
                }
            }
            (x, 2.0 / ((1.0 - x * x) * dp * dp))
        })
        .collect()
}

fn panel(f: &dyn Fn(f64) -> C, a: f64, b: f64, rule: &[(f64, f64)]) -> C {
    let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
    rule.iter()
        .map(|&(x, w)| f(mid + half * x) * (w * half))
        .sum()
}

/// Adaptive bisection of 20-point Gauss-Legendre panels until a panel's
/// estimate changes by less than `tol` (absolute) or 1e-15 relative.
fn adaptive(f: &dyn Fn(f64) -> C, a: f64, b: f64, tol: f64, rule: &[(f64, f64)], depth: u32) -> C {
    let whole = panel(f, a, b, rule);
    let m = 0.5 * (a + b);
    let halves = panel(f, a, m, rule) + panel(f, m, b, rule);
    let change = (whole - halves).norm();
    if change <= tol || change <= 1e-15 * halves.norm() || depth > 30 {
        halves
    } else {
        adaptive(f, a, m, tol, rule, depth + 1) + adaptive(f, m, b, tol, rule, depth + 1)
    }
}

/// alpha(x) = (1/pi) int_0^inf cos(k x) / K(k) dk, with the large-k part
/// 1 / (kGA (k^2 + a^2)) taken out and integrated exactly
/// (e^{-a|x|} / (2 a kGA)); the rest (O(k^-4)) integrated to k = 4000 / m,
/// where its tail is below 1e-13 of the result.
fn wavenumber_integral(beam: &Beam, omega: f64, s: C, x: f64) -> C {
    let a = 5.0;
    let kga = beam.shear_stiffness;
    let rest = |k: f64| {
        (C::new(1.0, 0.0) / stiffness_in_k(beam, omega, s, k) - 1.0 / (kga * (k * k + a * a)))
            * (k * x).cos()
            / std::f64::consts::PI
    };
    let rule = gauss_legendre(20);
    let scale = beam.green(omega, s, 0.0).norm();
    let mut sum = C::new(0.0, 0.0);
    let edges: Vec<f64> = (0..=40)
        .map(|i| i as f64 * 0.5)
        .chain((1..=16).map(|i| 20.0 * 200f64.powf(i as f64 / 16.0)))
        .collect();
    for w in edges.windows(2) {
        sum += adaptive(&rest, w[0], w[1], 1e-13 * scale, &rule, 0);
    }
    sum + (-a * x.abs()).exp() / (2.0 * a * kga)
}

#[test]
fn continuous_closed_form_matches_the_wavenumber_integral() {
    // Tolerance 1e-8 relative (the issue's): the integral is accurate to
    // ~1e-12; the closed form is exact up to rounding.
    let track = Track::example();
    let beam = Beam::new(&track.rail, track.rail_loss_factor);
    let mut worst: f64 = 0.0;
    for &f in &[0.0, 20.0, 75.0, 200.0, 510.0, 1000.0, 2000.0, 3000.0] {
        let omega = std::f64::consts::TAU * f;
        let s = track.support.dynamic_stiffness(omega) / track.sleeper_spacing;
        for &x in &[0.0, 0.45, -1.3, 2.5] {
            let closed = beam.green(omega, s, x);
            let integral = wavenumber_integral(&beam, omega, s, x);
            let err = (closed - integral).norm() / integral.norm();
            worst = worst.max(err);
            assert!(
                err < 1e-8,
                "{f} Hz, x = {x}: {closed} vs {integral} ({err:e})"
            );
        }
    }
    // The free rail (s = 0), as used by the dense second method below.
    for &f in &[20.0, 1000.0, 3000.0] {
        let omega = std::f64::consts::TAU * f;
        let zero = C::new(0.0, 0.0);
        for &x in &[0.0, 0.6, -1.8] {
            let (closed, integral) = (
                beam.green(omega, zero, x),
                wavenumber_integral(&beam, omega, zero, x),
            );
            let err = (closed - integral).norm() / integral.norm();
            worst = worst.max(err);
            assert!(err < 1e-8, "free rail {f} Hz, x = {x}: {err:e}");
        }
    }
    eprintln!("continuous vs wavenumber integral: worst {worst:.1e}");
}

#[test]
fn continuous_and_discrete_match_the_reference_data() {
    // The reference is converged to ~1e-10 (401 supports); we require 1e-8
    // relative for every row, 20-3000 Hz, all three columns.
    let track = Track::example();
    let cont = continuous(track);
    let mut worst = [0.0f64; 3];
    for (f, [c, s, m]) in reference() {
        let ours = [
            cont.receptance(0.0, 0.0, f),
            track.receptance(0.0, 0.0, f),
            track.receptance(0.3, 0.0, f),
        ];
        for (i, (a, b)) in ours.iter().zip([c, s, m]).enumerate() {
            let err = (a - b).norm() / b.norm();
            worst[i] = worst[i].max(err);
            assert!(err < 1e-8, "column {i} at {f} Hz: {a} vs {b} ({err:e})");
        }
    }
    eprintln!("reference CSV: worst relative error continuous/sleeper/midspan {worst:?}");
}

// ---------------------------------------------------------------------------
// Discrete supports: a second method, the continuous limit, pinned-pinned.

#[test]
fn discrete_matches_the_dense_solution_of_401_supports() {
    // The dense row of 401 supports is cut off 120 m from the load, where
    // the least-decaying wave has fallen by >= 90 dB on the way out and as
    // much on the way back: 1e-8 relative.
    let track = Track::example();
    let mut worst: f64 = 0.0;
    for &f in &[
        20.0, 95.0, 300.0, 700.0, 1000.0, 1075.0, 1200.0, 2000.0, 3000.0,
    ] {
        for &(load, distance) in &[
            (0.0, 0.0),
            (0.3, 0.0),
            (0.17, 0.0),
            (0.17, 0.95),
            (0.42, -2.05),
        ] {
            let ours = track.receptance(load, distance, f);
            let dense = dense_receptance(&track, load, distance, f, 401);
            let err = (ours - dense).norm() / dense.norm();
            worst = worst.max(err);
            assert!(
                err < 1e-8,
                "{f} Hz, load {load}, distance {distance}: {ours} vs {dense} ({err:e})"
            );
        }
    }
    eprintln!("discrete vs dense 401 supports: worst {worst:.1e}");
}

/// The example track with the spacing divided by `n` and every seat value
/// scaled with it (the same values per metre).
fn refined(n: f64) -> Track {
    let t = Track::example();
    let r = 1.0 / n;
    Track {
        sleeper_spacing: t.sleeper_spacing * r,
        support: Support {
            pad_stiffness: t.support.pad_stiffness * r,
            sleeper_mass: t.support.sleeper_mass * r,
            ballast_stiffness: t.support.ballast_stiffness * r,
            ..t.support
        },
        ..t
    }
}

#[test]
fn discrete_tends_to_continuous_as_the_spacing_shrinks() {
    // The error of the discrete model against the continuous one falls as
    // L^2 (second order in k L): we require the worst relative difference
    // over 20-3000 Hz (sleeper and midspan) to fall by >= 3.5 (ideal 4) per
    // halving of L, and to be below 1e-3 at L = 0.6 / 64.
    let freqs: Vec<f64> = (0..40)
        .map(|i| 20.0 * 150f64.powf(i as f64 / 39.0))
        .collect();
    let error = |n: f64| {
        let t = refined(n);
        let c = continuous(t);
        let half = 0.5 * t.sleeper_spacing;
        freqs
            .iter()
            .flat_map(|&f| {
                let reference = c.receptance(0.0, 0.0, f);
                [0.0, half].map(|x| (t.receptance(x, 0.0, f) - reference).norm() / reference.norm())
            })
            .fold(0.0, f64::max)
    };
    let errors: Vec<f64> = [8.0, 16.0, 32.0, 64.0].iter().map(|&n| error(n)).collect();
    eprintln!("discrete vs continuous, L = 0.6/8 .. 0.6/64: {errors:?}");
    for w in errors.windows(2) {
        assert!(w[0] / w[1] > 3.5, "{errors:?}");
    }
    assert!(errors[3] < 1e-3, "{errors:?}");
}

/// The frequency of the largest |receptance| at midspan in [lo, hi] Hz:
/// a 1 Hz scan refined by golden sections to 1e-6 Hz.
fn midspan_peak(track: &Track, lo: f64, hi: f64) -> f64 {
    let mag = |f: f64| track.receptance(0.5 * track.sleeper_spacing, 0.0, f).norm();
    let n = (hi - lo) as usize;
    let best = (0..=n)
        .map(|i| lo + i as f64)
        .max_by(|&a, &b| mag(a).total_cmp(&mag(b)))
        .unwrap();
    let (mut a, mut b) = (best - 1.0, best + 1.0);
    let g = 0.5 * (5f64.sqrt() - 1.0);
    while b - a > 1e-6 {
        let (c, d) = (b - g * (b - a), a + g * (b - a));
        if mag(c) > mag(d) { b = d } else { a = c }
    }
    0.5 * (a + b)
}

#[test]
fn pinned_pinned_peak_against_its_beam_formula_and_the_reference() {
    let track = Track::example();
    let peak = midspan_peak(&track, 900.0, 1300.0);
    let timoshenko = track.rail.pinned_pinned_frequency_hz(track.sleeper_spacing);
    let r = track.rail;
    let euler =
        std::f64::consts::PI / (2.0 * 0.36) * (r.bending_stiffness / r.mass_per_length).sqrt();
    eprintln!(
        "pinned-pinned: peak {peak:.2} Hz, Timoshenko {timoshenko:.2} Hz, Euler-Bernoulli {euler:.2} Hz"
    );
    // The stiff pads lift the peak a little above the pinned-pinned
    // frequency of the free bay: within 3 %. Euler-Bernoulli is > 25 % off.
    assert!(
        (peak / timoshenko - 1.0).abs() < 0.03,
        "{peak} vs {timoshenko}"
    );
    assert!(euler / peak - 1.0 > 0.25, "{euler} vs {peak}");
    // The reference data (log spacing 1.7 %) peaks at the grid point nearest ours.
    let rows = reference();
    let (grid_peak, _) = rows
        .iter()
        .filter(|(f, _)| (900.0..1300.0).contains(f))
        .map(|(f, [_, _, m])| (*f, m.norm()))
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap();
    assert!(
        (grid_peak / peak - 1.0).abs() < 0.017,
        "{grid_peak} vs {peak}"
    );
}

#[test]
fn pinned_pinned_formula_limits_and_published_value() {
    // Euler-Bernoulli limit (shear 1e6 times stiffer, no rotary inertia):
    // (pi / (2 L^2)) sqrt(EI / m) to 1e-5.
    let stiff = RailSection {
        bending_stiffness: 6.4e6,
        mass_per_length: 60.0,
        shear_stiffness: 2.49e14,
        rotary_inertia: 1e-9,
    };
    let euler = std::f64::consts::PI / (2.0 * 0.36) * (6.4e6f64 / 60.0).sqrt();
    assert!((stiff.pinned_pinned_frequency_hz(0.6) / euler - 1.0).abs() < 1e-5);
    // UIC60 with E = 210 GPa, G = 81 GPa, I = 3038.3 cm^4, A = 76.7 cm^2,
    // 60.2 kg/m, rho = 7850 kg/m^3: 1068 Hz at kappa = 0.40 and 1034 Hz at
    // 0.34 on 0.6 m bays, 940 Hz at 0.40 on 0.65 m (the published
    // Timoshenko values, quoted to 1 Hz): within 1 Hz.
    let uic60 = |kappa: f64| RailSection {
        bending_stiffness: 210e9 * 3038.3e-8,
        mass_per_length: 60.2,
        shear_stiffness: kappa * 81e9 * 76.7e-4,
        rotary_inertia: 7850.0 * 3038.3e-8,
    };
    for (kappa, span, hz) in [
        (0.40, 0.6, 1068.0),
        (0.34, 0.6, 1034.0),
        (0.40, 0.65, 940.0),
    ] {
        let f = uic60(kappa).pinned_pinned_frequency_hz(span);
        assert!(
            (f - hz).abs() < 1.0,
            "kappa {kappa}, span {span}: {f} vs {hz}"
        );
    }
}

#[test]
fn sleeper_and_midspan_approach_each_other_away_from_bay_resonances() {
    // The gap |alpha_mid - alpha_sleeper| / |alpha_continuous| of the
    // example track, by band:
    // * 20-110 Hz (wavelengths > 8 bays): below 6 %; it tends to the static
    //   gap (1/K_mid - 1/K_sleeper) K_continuous of the finite-element
    //   statics (the local bending between sleepers): the lossless track at
    //   2 Hz is within 1 % of it (inertia there: (2 / 75)^2 ~ 1e-3);
    // * at the pinned-pinned resonance (1.0-1.2 kHz): above 100 %;
    // * 2.5-3 kHz, towards the second bay mode (k = 2 pi / L, nodes at both
    //   points): below 7 %.
    let track = Track::example();
    let cont = continuous(track);
    let gap_of = |track: Track, f: f64| {
        let (s, m) = (track.receptance(0.0, 0.0, f), track.receptance(0.3, 0.0, f));
        (m - s).norm() / continuous(track).receptance(0.0, 0.0, f).norm()
    };
    let gap = |f: f64| gap_of(track, f);
    let band = |lo: f64, hi: f64| (0..=20).map(move |i| lo + (hi - lo) * i as f64 / 20.0);
    let static_gap = (1.0 / track.static_stiffness(0.3) - 1.0 / track.static_stiffness(0.0))
        * cont.static_stiffness(0.0);
    let quasi_static = gap_of(lossless(track), 2.0);
    assert!(
        (quasi_static / static_gap - 1.0).abs() < 0.01,
        "{quasi_static} vs {static_gap}"
    );
    assert!(band(20.0, 110.0).all(|f| gap(f) < 0.06));
    assert!(band(1000.0, 1200.0).all(|f| gap(f) > 1.0));
    assert!(band(2500.0, 3000.0).all(|f| gap(f) < 0.07));
}

// ---------------------------------------------------------------------------
// Identities and limits.

#[test]
fn transfer_receptance_is_reciprocal() {
    // G(x1 -> x2) = G(x2 -> x1) for points off the bay's symmetry, in the
    // same bay, several bays apart, either order: 1e-9 relative (the
    // two evaluations go through different bays' formulas; rounding ~1e-12).
    let track = Track::example();
    let l = track.sleeper_spacing;
    for &f in &[0.0, 50.0, 400.0, 1075.0, 2500.0] {
        for &(x1, x2) in &[(0.13, 0.47), (0.13, 1.70), (0.55, -0.8), (0.07, 3.31)] {
            let forward = track.receptance(x1, x2 - x1, f);
            let load = f64::rem_euclid(x2, l);
            let backward = track.receptance(load, x1 - x2, f);
            let err = (forward - backward).norm() / forward.norm();
            assert!(
                err < 1e-9,
                "{f} Hz, {x1} <-> {x2}: {forward} vs {backward} ({err:e})"
            );
        }
    }
}

fn lossless(track: Track) -> Track {
    Track {
        rail_loss_factor: 0.0,
        support: Support {
            pad_loss_factor: 0.0,
            ballast_loss_factor: 0.0,
            ..track.support
        },
        ..track
    }
}

#[test]
fn static_limit_is_the_inverse_static_stiffness() {
    // With every loss factor zero, receptance(x, 0, 0 Hz) = 1 / static
    // stiffness (a closed-form integral, continuous; a finite-element rail
    // on springs, discrete): 1e-9 relative, both exact up to rounding.
    let tracks = [
        Track::example(),
        Track {
            rail: RailSection::named("54E1").unwrap(),
            sleeper_spacing: 0.65,
            ..Track::example()
        },
        Track {
            rail: RailSection::named("136RE").unwrap(),
            sleeper_spacing: 0.5,
            ..Track::example()
        },
    ];
    for track in tracks.map(lossless) {
        for kind in [SupportKind::Continuous, SupportKind::Discrete] {
            let t = Track { kind, ..track };
            for &x in &[0.0, 0.17, 0.5 * t.sleeper_spacing, 0.41] {
                let a = t.receptance(x, 0.0, 0.0);
                let k = t.static_stiffness(x);
                assert!(a.im.abs() < 1e-12 * a.re, "{a}");
                assert!(
                    (a.re * k - 1.0).abs() < 1e-9,
                    "{kind:?} at {x}: {} vs {}",
                    1.0 / a.re,
                    k
                );
            }
        }
    }
}

#[test]
fn decay_rates_match_the_fall_of_the_transfer_receptance() {
    // Far from the load (>= 12 m) the least-decaying wave dominates: the
    // fall of |alpha| from 12 to 24 m, in dB/m, equals decay_db_per_m to
    // 1e-3 relative (the other waves have fallen far further).
    let track = Track::example();
    for kind in [SupportKind::Continuous, SupportKind::Discrete] {
        let t = Track { kind, ..track };
        for &f in &[500.0, 800.0, 1500.0, 2500.0] {
            let near = t.receptance(0.0, 12.0, f).norm();
            let far = t.receptance(0.0, 24.0, f).norm();
            let measured = 20.0 * (near / far).log10() / 12.0;
            let rate = t.decay_db_per_m(f);
            assert!(
                (measured / rate - 1.0).abs() < 1e-3,
                "{kind:?} {f} Hz: {measured} vs {rate}"
            );
        }
    }
}

#[test]
fn validation_names_the_file_key() {
    type Spoil = fn(&mut Track);
    let cases: [(&str, Spoil); 11] = [
        ("sleeper_spacing", |t| t.sleeper_spacing = 0.0),
        ("pad_stiffness", |t| t.support.pad_stiffness = -1.0),
        ("pad_loss_factor", |t| t.support.pad_loss_factor = f64::NAN),
        ("sleeper_mass", |t| t.support.sleeper_mass = 0.0),
        ("ballast_stiffness", |t| {
            t.support.ballast_stiffness = f64::INFINITY
        }),
        ("ballast_loss_factor", |t| {
            t.support.ballast_loss_factor = -1.0
        }),
        ("rail_loss_factor", |t| t.rail_loss_factor = -0.01),
        ("rail.bending_stiffness", |t| t.rail.bending_stiffness = 0.0),
        ("rail.mass_per_length", |t| t.rail.mass_per_length = -60.0),
        ("rail.shear_stiffness", |t| {
            t.rail.shear_stiffness = f64::NAN
        }),
        ("rail.rotary_inertia", |t| t.rail.rotary_inertia = 0.0),
    ];
    for (key, spoil) in cases {
        let mut t = Track::example();
        spoil(&mut t);
        match t.validate() {
            Err(corrugation::Error::InvalidParameter { field, .. }) => assert_eq!(field, key),
            other => panic!("{key}: {other:?}"),
        }
    }
    assert!(Track::example().validate().is_ok());
}

fn any_track() -> impl Strategy<Value = Track> {
    let rail = prop_oneof![
        Just(RailSection::named("60E1").unwrap()),
        Just(RailSection::named("54E1").unwrap()),
        Just(RailSection::named("136RE").unwrap()),
        (2e6..1.5e7f64, 30.0..90.0f64, 5e7..6e8f64, 0.05..0.5f64).prop_map(|(ei, m, kga, ri)| {
            RailSection {
                bending_stiffness: ei,
                mass_per_length: m,
                shear_stiffness: kga,
                rotary_inertia: ri,
            }
        }),
    ];
    let loss = prop_oneof![Just(0.0), 0.0..2.0f64];
    (
        any::<bool>(),
        0.3..1.0f64,
        (
            6.0..9.5f64,
            loss.clone(),
            10.0..400.0f64,
            6.5..9.0f64,
            loss.clone(),
        ),
        rail,
        prop_oneof![Just(0.0), 0.0..0.1f64],
    )
        .prop_map(
            |(discrete, spacing, (kp, ep, ms, kb, eb), rail, er)| Track {
                kind: if discrete {
                    SupportKind::Discrete
                } else {
                    SupportKind::Continuous
                },
                sleeper_spacing: spacing,
                support: Support {
                    pad_stiffness: 10f64.powf(kp),
                    pad_loss_factor: ep,
                    sleeper_mass: ms,
                    ballast_stiffness: 10f64.powf(kb),
                    ballast_loss_factor: eb,
                },
                rail,
                rail_loss_factor: er,
                damping: corrugation::track::DampingLaw::Hysteretic,
            },
        )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// Valid tracks give finite driving-point receptances with Im <= 0
    /// (passivity: the mobility's real part is >= 0), up to 1e-9 |alpha|
    /// of rounding, at any position and frequency 0-8 kHz.
    #[test]
    fn driving_point_receptance_is_finite_and_passive(
        track in any_track(),
        position in 0.0..1.0f64,
        frequency in prop_oneof![Just(0.0), 0.0..8000.0f64],
    ) {
        prop_assert!(track.validate().is_ok());
        let x = position * track.sleeper_spacing;
        let a = track.receptance(x, 0.0, frequency);
        prop_assert!(a.re.is_finite() && a.im.is_finite(), "{a}");
        prop_assert!(a.im <= 1e-9 * a.norm(), "{a}");
        prop_assert!(track.decay_db_per_m(frequency).is_finite());
    }
}
