//! Cost of the analytic residue sums: 1,000 passes, 2 modes, 2,000 output
//! points (the target: well under 1 s), against a baseline measured
//! in the same run: the frequency response ln|W(i w)| of the same passes at
//! 2,000 frequencies (eq 10, O(n M) per frequency).

use corrugation::ModalModel;
use corrugation::analytic::{AnalyticSolution, InitialProfile};
use corrugation::pass::transfer::PassTransfer;

fn main() {
    divan::main();
}

fn model(wear_gain: f64) -> ModalModel {
    ModalModel::example(wear_gain)
}

/// Deterministic speeds spread over +-5 % (all distinct).
fn distinct_speeds(n: usize) -> Vec<f64> {
    let mut s = 12345u64;
    (0..n)
        .map(|_| {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            0.95 + 0.1 * ((s >> 11) as f64 / (1u64 << 53) as f64)
        })
        .collect()
}

fn grid() -> Vec<f64> {
    (1..=2000).map(|k| 2.0 * k as f64 / 2000.0).collect()
}

const KB: f64 = 2e-4;

#[divan::bench]
fn baseline_log_gain_1000_passes_2000_freqs(b: divan::Bencher) {
    let tf = PassTransfer::new(&model(KB));
    let speeds = distinct_speeds(1000);
    let omegas: Vec<f64> = (1..=2000)
        .map(|k| std::f64::consts::TAU * k as f64)
        .collect();
    b.bench(|| {
        omegas
            .iter()
            .map(|&w| tf.log_gain_of_passes(w, &speeds))
            .sum::<f64>()
    });
}

#[divan::bench]
fn step_distinct_speeds_1000_passes_2000_points(b: divan::Bencher) {
    let m = model(KB);
    let speeds = distinct_speeds(1000);
    let x = grid();
    b.bench(|| {
        AnalyticSolution::new(&m, &speeds, InitialProfile::Step { height: 1e-7 })
            .unwrap()
            .profile_at(&x)
            .unwrap()
    });
}

#[divan::bench]
fn step_constant_speed_1000_passes_2000_points(b: divan::Bencher) {
    let m = model(KB);
    let speeds = vec![1.0; 1000];
    let x = grid();
    b.bench(|| {
        AnalyticSolution::new(&m, &speeds, InitialProfile::Step { height: 1e-7 })
            .unwrap()
            .profile_at(&x)
            .unwrap()
    });
}

#[divan::bench]
fn sine_ten_speeds_100_each_2000_points(b: divan::Bencher) {
    let m = model(KB);
    let speeds: Vec<f64> = (0..1000).map(|k| 0.95 + 0.01 * (k % 10) as f64).collect();
    let x = grid();
    b.bench(|| {
        AnalyticSolution::new(
            &m,
            &speeds,
            InitialProfile::Sine {
                amplitude: 1e-9,
                wavelength: 0.025,
            },
        )
        .unwrap()
        .profile_at(&x)
        .unwrap()
    });
}

/// The paper's figs 2-6 case: Table 1 accelerated 1000 times, the first 30
/// passes of the seed-2007 normal sequence (std 2.5 %), a 25 mm sine, the
/// 6 m track at 0.2 mm (30,000 points). Refused before the reach-rule fix.
#[divan::bench]
fn paper_sine_30_passes_30000_points(b: divan::Bencher) {
    use corrugation::multipass::sequence_speeds;
    use corrugation::speed::{Family, SpeedDistribution, Spread};
    let m = corrugation::physical::table1_model()
        .accelerated(1000.0)
        .unwrap();
    let dist = SpeedDistribution::symmetric(Family::Normal, Spread::Std(0.025)).unwrap();
    let speeds = sequence_speeds(&dist, 2007, 0, 50);
    let x: Vec<f64> = (0..30_000).map(|j| j as f64 * 2e-4).collect();
    b.bench(|| {
        AnalyticSolution::new(
            &m,
            &speeds[..30],
            InitialProfile::Sine {
                amplitude: 1e-9,
                wavelength: 0.025,
            },
        )
        .unwrap()
        .profile_at(&x)
        .unwrap()
    });
}
