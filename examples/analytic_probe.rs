use corrugation::analytic::{AnalyticSolution, InitialProfile, Precision};
use corrugation::{ModalModel, Mode};
use std::time::Instant;
fn main() {
    let m = ModalModel { name: None, mean_speed: 22.22, contact_stiffness: 1.254e9, wear_gain: 2e-4, wear_acceleration: 1.0,
        modes: vec![Mode { frequency_hz: 297.53, damping_ratio: 0.0021, modal_mass: 580763.7, wheel_participation: 40.733 },
                    Mode { frequency_hz: 5095.9, damping_ratio: 0.01, modal_mass: 50.004, wheel_participation: -0.003507 }] };
    let mut s = 12345u64;
    let distinct: Vec<f64> = (0..1000).map(|_| { s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407); 0.95 + 0.1 * ((s >> 11) as f64 / (1u64 << 53) as f64) }).collect();
    let x: Vec<f64> = (1..=2000).map(|k| 2.0 * k as f64 / 2000.0).collect();
    for (name, sp) in [("distinct", distinct), ("constant", vec![1.0; 1000])] {
        let t0 = Instant::now();
        let sol = AnalyticSolution::new(&m, &sp, InitialProfile::Step { height: 1e-7 }).unwrap();
        let t1 = Instant::now();
        let d = sol.evaluate_unchecked(&x[..1], Precision::Double).unwrap();
        let t2 = Instant::now();
        let d = sol.evaluate_unchecked(&x, Precision::Double).unwrap();
        let t3 = Instant::now();
        let p = sol.profile_at(&x).unwrap();
        let maxz = p.z.iter().fold(0.0f64, |a, &b| a.max(b.abs()));
        eprintln!("{name}: groups {} setup {:?} build {:?} eval {:?}; double est {:e} max|z| {:e}; chosen {:?} est {:e}",
            sol.pole_groups(), t1 - t0, t2 - t1, t3 - t2, d.error_estimate, maxz, p.precision_used, p.error_estimate);
    }
}
