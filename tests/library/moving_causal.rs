//! The ring of a causal track (issue 23, docs/model.md "Damping in the time
//! domain"): each part's law (D2) by relaxation terms (eq (MW11)), the
//! kept modes of each Bloch wave coupled by the parts' stiffness (eq
//! (MW12)), against the same finite elements solved with the exact law
//! and against the infinite causal track.

use corrugation::track::moving::{Ring, RingOptions};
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
