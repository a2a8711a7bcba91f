//! The ring of a causal track (issue 23, docs/model.md "Damping in the time
//! domain"): each part's law (D2) by relaxation terms (eq (MW15)), the
//! kept modes of each Bloch wave coupled by the parts' stiffness (eq
//! (MW16)) and stepped in their complex modes (eq (MW17)-(MW18)), against
//! the same finite elements solved with the exact law, the infinite
//! causal track and the stationary contact.

use super::moving::{WHEEL, check_energy_balance, log_grid, project, stationary_compression};
use corrugation::pass::moving::MovingPass;
use corrugation::track::moving::{CAUSAL_FIT_TOLERANCE, Ring, RingOptions};
use corrugation::track::{DampingLaw, SupportKind, Track};
use num_complex::Complex64;

const BAND: [f64; 2] = [100.0, 1500.0];

fn causal_track(kind: SupportKind) -> Track {
    Track {
        kind,
        damping: DampingLaw::Causal {
            reference_hz: 100.0,
        },
        ..Track::example()
    }
}

/// The causal ring of the moving pass for [`BAND`]: its laws fitted from
/// half the band's bottom (as `MovingModel::new` does) to the cutoff.
fn causal_ring(kind: SupportKind) -> (Track, Ring) {
    let track = causal_track(kind);
    let options = RingOptions::for_band(&track, BAND).unwrap();
    let ring = Ring::causal(&track, options, BAND[0] / 2.0).unwrap();
    (track, ring)
}

/// Check 1 for a causal track: over the band (15 log-spaced frequencies),
/// above a sleeper and at midspan,
/// * the ring's finite elements solved with the exact law (D2) against the
///   infinite periodic causal track: within 2.5 % (measured 1.6-1.8 %);
/// * the causal ring's modal model (eq (MW16): the kept modes, the pad's
///   and the ballast's fitted laws coupling them, the rail's law per mode,
///   the residual) against those elements: within 7.5 % above a sleeper
///   (measured 6.7 %, near 320 Hz where |G| dips: the truncation's loss
///   coupling to the dropped modes, as for the hysteretic coupled modes'
///   5.3 %), 4.5 % at midspan (3.7 %) and 2.5 % on the continuous support
///   (1.7 %);
/// * so against the infinite causal track within 9 % (their sum);
/// * each part's fit within [`CAUSAL_FIT_TOLERANCE`].
///
/// The modes damped one by one (eq (MW4), the hysteretic track's time
/// domain) are printed against the same causal elements: they are not a
/// model of the causal track (70-135 % off).
#[test]
fn causal_ring_matches_the_causal_track() {
    for (kind, tolerances) in [
        (SupportKind::Discrete, [0.075, 0.045]),
        (SupportKind::Continuous, [0.025, 0.025]),
    ] {
        let (track, ring) = causal_ring(kind);
        let laws = ring.causal_damping().unwrap().laws();
        assert!(laws.iter().all(|l| l.error() <= CAUSAL_FIT_TOLERANCE));
        for (x, tolerance) in [0.0, 0.3].into_iter().zip(tolerances) {
            let (mut fe, mut modal, mut total, mut viscous) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
            for f in log_grid(BAND[0], BAND[1], 15) {
                let h = ring.element_receptance(x, f);
                let g = track.receptance(x, 0.0, f);
                let c = ring.causal_receptance(x, f).unwrap();
                fe = fe.max((h - g).norm() / g.norm());
                modal = modal.max((c - h).norm() / h.norm());
                total = total.max((c - g).norm() / g.norm());
                viscous = viscous.max((ring.receptance(x, f) - h).norm() / h.norm());
            }
            println!(
                "{kind:?} x {x}: elements against the track {fe:.4}, modal model against the \
                 elements {modal:.4}, against the track {total:.4}; modes damped one by one {viscous:.3}"
            );
            assert!(fe < 0.025, "{kind:?} x {x}: {fe}");
            assert!(modal < tolerance, "{kind:?} x {x}: {modal}");
            assert!(total < 0.09, "{kind:?} x {x}: {total}");
        }
    }
}

/// The complex modes of each wave (eq (MW17), the decomposition of its
/// state matrix) give the modal model's receptance by their residues: the
/// same numbers as the direct solve of eq (MW16) per frequency, to 1e-12
/// relative (measured 1.4e-14 above a sleeper, 2.4e-14 at midspan), over
/// the band and beyond it (50 Hz - 3 kHz).
#[test]
fn complex_modes_are_the_modal_model() {
    let (_, ring) = causal_ring(SupportKind::Discrete);
    let modes = ring.wave_modes().unwrap();
    // Per wave of three kept modes: q, v, and one relaxation variable per
    // term of the pad's and the ballast's laws (each of rank 1 in a bay).
    let laws = ring.causal_damping().unwrap().laws();
    let terms = laws[1].terms().len() + laws[2].terms().len();
    assert!(modes.iter().all(|w| w.values.len() == 2 * w.count + terms));
    assert!(modes.iter().flat_map(|w| &w.values).all(|l| l.re < 0.0));
    for x in [0.0, 0.3, 0.15] {
        let mut worst = 0.0f64;
        for f in log_grid(50.0, 3000.0, 21) {
            let a = ring.causal_receptance(x, f).unwrap();
            let b = ring.complex_mode_receptance(&modes, x, f);
            worst = worst.max((a - b).norm() / a.norm());
        }
        println!("x {x}: residues against the direct solve {worst:.2e}");
        assert!(worst < 1e-12, "x {x}: {worst}");
    }
}

/// Check 3 on the causal ring: one wheel over discrete supports, slow (2
/// m/s, the grid lambda / 32, 1.25 m): the compression per unit profile
/// of a sine over four wavelengths about each of 9 places in the bay
/// against the stationary contact on the same causal ring's modal model
/// ([`Ring::causal_receptance`]) averaged over the same window (16
/// points): within 1.5 % at 800 Hz (measured 0.6 %), as check 3 on the
/// hysteretic ring. (At 300 Hz both rings' moving passes depart from their
/// stationary contact by about 3 % above a sleeper: 2.8 % here, 3.6 % on
/// the hysteretic ring's check 3 setup at 300 Hz, measured.)
#[test]
fn slow_causal_pass_over_sleepers_follows_the_stationary_contact() {
    let (_, ring) = causal_ring(SupportKind::Discrete);
    for f in [800.0] {
        let v = 2.0;
        let lambda = v / f;
        let pass = MovingPass::new(ring.clone(), WHEEL, lambda / 32.0).unwrap();
        let dx = pass.dx();
        let k = std::f64::consts::TAU * f / v;
        let n = (1.25 / dx).round() as usize;
        let z: Vec<f64> = (0..n).map(|j| 1e-6 * (k * j as f64 * dx).sin()).collect();
        let with = pass.run(v, &z).unwrap();
        let without = pass.run(v, &vec![0.0; n]).unwrap();
        let half = (2.0 * lambda / dx).round() as usize;
        let mut worst = 0.0f64;
        for i in 0..=8 {
            let offset = 0.075 * i as f64;
            let c = ((0.6 + offset) / dx).round() as usize;
            let local = project(&with.force, &without.force, &z, k, dx, c - half, c + half);
            let own = (0..16)
                .map(|p| {
                    let x = offset + (p as f64 + 0.5 - 8.0) * 2.0 * half as f64 * dx / 16.0;
                    stationary_compression(ring.causal_receptance(x, f).unwrap(), f)
                })
                .sum::<Complex64>()
                / 16.0;
            worst = worst.max((local - own).norm() / own.norm());
        }
        println!("f {f}: moving against the stationary contact, worst {worst:.2e}");
        assert!(worst < 0.015, "f {f}: {worst}");
    }
}

/// Check 5 on the causal ring: over a pass of one wheel over the sleepers
/// (20 m/s, a sine of 800 Hz on grids of lambda / 32 and lambda / 64,
/// discrete supports), the work of the contact forces on the ring equals
/// the energy its waves store (their masses, the static springs and the
/// Maxwell elements' springs of eq (MW17)) plus what the rail's dashpots
/// and the Maxwell elements' dashpots dissipate, and the work on the
/// wheel its kinetic energy: the mismatch falls as h^2 (to about a
/// quarter, within 0.1-0.45, when dx halves) and is below 5e-3 of the
/// work on the finer grid, as check 5 on the hysteretic ring. And the
/// refusals: a causal track's ring by `Ring::new`, a hysteretic track's
/// by `Ring::causal`.
#[test]
fn contact_work_on_the_causal_ring_is_stored_and_dissipated() {
    let (track, ring) = causal_ring(SupportKind::Discrete);
    check_energy_balance(&ring);
    assert!(Ring::new(&track, ring_options()).is_err());
    assert!(Ring::causal(&Track::example(), ring_options(), 50.0).is_err());
}

fn ring_options() -> RingOptions {
    RingOptions {
        bays: 8,
        elements_per_bay: 4,
        cutoff_hz: 2000.0,
    }
}

/// The two kernels on one system: a track whose parts' loss factors are
/// all 1e-5, so that the causal law (D2) is 1 + 1e-5 i to within 1e-5
/// over the band and the hysteretic ring's modes damped one by one and
/// the causal ring's complex modes integrate the same, nearly undamped
/// ring (8 bays, 4 elements a bay, modes to 2 kHz). One wheel with the
/// linear contact and a bogie of two with the Hertz contact over a sine
/// of 80 mm (20 m/s, 0.6 m, dx 2 mm): every force of the complex modes
/// within 1e-4 P0 of the real modes' (measured 7.0e-6 P0 for the wheel
/// and 3.3e-5 P0 for the bogie, of forces swinging 6-9 % of P0: the two
/// rings differ by their damping, 1e-5).
#[test]
fn complex_and_real_modes_agree_on_a_lightly_damped_ring() {
    use corrugation::pass::moving::MovingContact;
    let light = |damping| Track {
        damping,
        rail_loss_factor: 1e-5,
        support: corrugation::track::Support {
            pad_loss_factor: 1e-5,
            ballast_loss_factor: 1e-5,
            ..Track::example().support
        },
        ..Track::example()
    };
    let real = Ring::new(&light(DampingLaw::Hysteretic), ring_options()).unwrap();
    let causal = Ring::causal(
        &light(DampingLaw::Causal {
            reference_hz: 100.0,
        }),
        ring_options(),
        50.0,
    )
    .unwrap();
    let (dx, v) = (2e-3, 20.0);
    let z: Vec<f64> = (0..300)
        .map(|j| 1e-6 * (std::f64::consts::TAU * j as f64 * dx / 0.08).sin())
        .collect();
    let bogie = [(0.0, WHEEL), (0.25, WHEEL)];
    for (wheels, contact) in [
        (&bogie[..1], MovingContact::Linear),
        (&bogie[..], MovingContact::Hertz),
    ] {
        let run = |ring: &Ring| {
            let pass = MovingPass::with_wheels(ring.clone(), wheels, dx).unwrap();
            pass.with_contact(contact).run_train(v, &z).unwrap()
        };
        let (a, b) = (run(&real), run(&causal));
        let mut worst = 0.0f64;
        for (fa, fb) in a.forces.iter().zip(&b.forces) {
            for (x, y) in fa.iter().zip(fb) {
                worst = worst.max((x - y).abs() / WHEEL.load);
            }
        }
        let swing = a.forces[0]
            .iter()
            .fold(0.0f64, |m, f| m.max((f / WHEEL.load - 1.0).abs()));
        println!(
            "{} wheels, {contact:?}: forces differ by {worst:.2e} P0 (swing {swing:.2e} P0)",
            wheels.len()
        );
        assert!(worst < 1e-4, "{worst}");
    }
}

/// The per-wheel sweeps over the modes in AVX2 registers against the same
/// sweeps as plain loops (`MovingPass::with_vector_sweeps(false)`), bit
/// for bit: on the example track's hysteretic ring (246 real modes) and
/// its causal ring (646 complex modes; neither count a multiple of four,
/// so the remainder's modes run too), three wheels (0, 0.25 and 2.5 m)
/// with the linear and the Hertz contact, over 2,000 points of a sine of
/// 50 mm with a second one of 13 mm. Where the CPU lacks AVX2 both are the
/// plain loops (and the test says so).
#[test]
fn vector_sweeps_give_the_plain_loops_bits() {
    use corrugation::pass::moving::MovingContact;
    let hysteretic = Track::example();
    let real = Ring::new(
        &hysteretic,
        RingOptions::for_band(&hysteretic, BAND).unwrap(),
    )
    .unwrap();
    let (_, causal) = causal_ring(SupportKind::Discrete);
    let dx = 1e-3;
    let z: Vec<f64> = (0..2000)
        .map(|j| {
            let x = j as f64 * dx;
            1e-6 * (std::f64::consts::TAU * x / 0.05).sin()
                + 3e-7 * (std::f64::consts::TAU * x / 0.013).cos()
        })
        .collect();
    // One wheel and three (the fused sweep's registers: one per wheel).
    let three = [(0.0, WHEEL), (0.25, WHEEL), (2.5, WHEEL)];
    for (ring, wheels) in [
        (&real, &three[..1]),
        (&real, &three[..]),
        (&causal, &three[..1]),
        (&causal, &three[..]),
    ] {
        for contact in [MovingContact::Linear, MovingContact::Hertz] {
            let pass = MovingPass::with_wheels(ring.clone(), wheels, dx)
                .unwrap()
                .with_contact(contact);
            if !pass.vector_sweeps() {
                println!("this CPU has no AVX2: both runs are the plain loops");
            }
            let a = pass.run_train(22.0, &z).unwrap();
            let b = pass.with_vector_sweeps(false).run_train(22.0, &z).unwrap();
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<u64>>();
            assert_eq!(bits(&a.profile), bits(&b.profile), "{contact:?}");
            for (fa, fb) in a.forces.iter().zip(&b.forces) {
                assert_eq!(bits(fa), bits(fb), "{contact:?}");
            }
            let last = a.forces.last().unwrap();
            assert!(last.iter().any(|f| (f - WHEEL.load).abs() > 1.0));
        }
    }
}

/// A pass made on another grid and train by `on_grid` from a one-wheel
/// pass on the causal ring shares that pass's complex modes instead of
/// decomposing the waves again, and is the pass `with_wheels` makes
/// (every field equal, the complex modes included) and runs to the same
/// bits.
#[test]
fn a_pass_on_another_grid_shares_the_complex_modes() {
    let (_, ring) = causal_ring(SupportKind::Discrete);
    let template = MovingPass::new(ring.clone(), WHEEL, 0.05).unwrap();
    let wheels = [(0.0, WHEEL), (0.5, WHEEL)];
    let shared = template.on_grid(&wheels, 2e-3).unwrap();
    let own = MovingPass::with_wheels(ring, &wheels, 2e-3).unwrap();
    assert!(shared == own);
    assert_eq!(shared.complex_mode_count(), template.complex_mode_count());
    let z: Vec<f64> = (0..600).map(|j| 1e-6 * (0.3 * j as f64).sin()).collect();
    let (a, b) = (
        shared.run_train(20.0, &z).unwrap(),
        own.run_train(20.0, &z).unwrap(),
    );
    assert!(a == b);
}
