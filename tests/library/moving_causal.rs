//! The ring of a causal track (issue 23, docs/model.md "Damping in the time
//! domain"): each part's law (D2) by relaxation terms (eq (MW11)), the
//! kept modes of each Bloch wave coupled by the parts' stiffness (eq
//! (MW12)), against the same finite elements solved with the exact law
//! and against the infinite causal track.

use corrugation::pass::moving::{MovingPass, MovingWheel};
use corrugation::track::moving::{Ring, RingOptions};
use num_complex::Complex64;
use corrugation::track::{DampingLaw, SupportKind, Track};

const BAND: [f64; 2] = [100.0, 1500.0];

fn causal_ring(kind: SupportKind) -> (Track, Ring) {
    let track = Track {
        kind,
        damping: DampingLaw::Causal { reference_hz: 100.0 },
        ..Track::example()
    };
    let options = RingOptions::for_band(&track, BAND).unwrap();
    let ring = Ring::causal(&track, options, BAND[0] / 2.0).unwrap();
    (track, ring)
}

fn log_grid(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| lo * (hi / lo).powf(i as f64 / (n - 1) as f64))
        .collect()
}

#[test]
fn causal_ring_explore() {
    for kind in [SupportKind::Discrete, SupportKind::Continuous] {
        let (track, ring) = causal_ring(kind);
        let laws = ring.causal_damping().unwrap().laws();
        println!(
            "{kind:?}: {} modes, {} bays; terms {:?}",
            ring.real_mode_count(),
            ring.options().bays,
            laws.iter().map(|l| l.terms().len()).collect::<Vec<_>>()
        );
        let modes = ring.wave_modes().unwrap();
        let states: Vec<usize> = modes.iter().map(|m| m.values.len()).collect();
        println!("states per wave {states:?}");
        for x in [0.0, 0.3] {
            let mut residues = 0.0f64;
            for f in log_grid(BAND[0], BAND[1], 15) {
                let a = ring.causal_receptance(x, f).unwrap();
                let b = ring.complex_mode_receptance(&modes, x, f);
                residues = residues.max((a - b).norm() / a.norm());
            }
            println!("residues {residues:.3e}");
            let (mut fe, mut modal, mut viscous) = (0.0f64, 0.0f64, 0.0f64);
            for f in log_grid(BAND[0], BAND[1], 15) {
                let h = ring.element_receptance(x, f);
                let g = track.receptance(x, 0.0, f);
                fe = fe.max((h - g).norm() / g.norm());
                let m = (ring.causal_receptance(x, f).unwrap() - h).norm() / h.norm();
                println!("  f {f:.0}: modal {m:.4} |h| {:.3e} fe {:.4}", h.norm(), (h - g).norm() / g.norm());
                modal = modal.max(m);
                viscous = viscous.max((ring.receptance(x, f) - h).norm() / h.norm());
            }
            println!("{kind:?} x {x}: fe {fe:.4} modal {modal:.4} viscous {viscous:.4}");
        }
    }
}

const WHEEL: MovingWheel = MovingWheel {
    contact_stiffness: 1.25e9,
    mass: 350.0,
    load: 6.5e4,
    wear_gain: 1e-7,
};

/// (F - P0) / k_c over z projected on e^{ikx} over grid points [a, b).
fn project(with: &[f64], without: &[f64], z: &[f64], k: f64, dx: f64, a: usize, b: usize) -> Complex64 {
    let mut num = Complex64::new(0.0, 0.0);
    let mut den = Complex64::new(0.0, 0.0);
    for j in a..b {
        let e = Complex64::from_polar(1.0, -k * j as f64 * dx);
        num += e * (with[j] - without[j]) / WHEEL.contact_stiffness;
        den += e * z[j];
    }
    num / den
}

fn stationary_compression(g: Complex64, f: f64) -> Complex64 {
    let w = std::f64::consts::TAU * f;
    let gw = -1.0 / (WHEEL.mass * w * w);
    1.0 / (1.0 + WHEEL.contact_stiffness * (g + gw))
}

#[test]
fn causal_slow_pass_explore() {
    let (track, ring) = causal_ring(SupportKind::Discrete);
    for f in [300.0, 800.0] {
        let v = 2.0;
        let lambda = v / f;
        let t0 = std::time::Instant::now();
        let pass = MovingPass::new(ring.clone(), WHEEL, lambda / 32.0).unwrap();
        println!("build {:?}", t0.elapsed());
        let dx = pass.dx();
        let k = std::f64::consts::TAU * f / v;
        let n = (1.25 / dx).round() as usize;
        let z: Vec<f64> = (0..n).map(|j| 1e-6 * (k * j as f64 * dx).sin()).collect();
        let t0 = std::time::Instant::now();
        let with = pass.run(v, &z).unwrap();
        println!("pass of {n} steps {:?}", t0.elapsed());
        let without = pass.run(v, &vec![0.0; n]).unwrap();
        let half = (2.0 * lambda / dx).round() as usize;
        for i in 0..=8 {
            let offset = 0.075 * i as f64;
            let c = ((0.6 + offset) / dx).round() as usize;
            let local = project(&with.force, &without.force, &z, k, dx, c - half, c + half);
            let own = stationary_compression(ring.causal_receptance(offset, f).unwrap(), f);
            let rel = (local - own).norm() / own.norm();
            let infinite = stationary_compression(track.receptance(offset, 0.0, f), f);
            println!("f {f} x {offset:.3}: moving {local:.4} stationary {own:.4} (rel {rel:.2e}) track {infinite:.4}");
        }
        let worst = without.force.iter().fold(0.0f64, |w, x| w.max((x / WHEEL.load - 1.0).abs()));
        println!("smooth rail: force within {worst:.3e} of P0");
    }
}
