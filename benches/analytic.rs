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

/// The example model's modes as fitted sections, K_ci / (s^2 +
/// 2 zeta w s + w^2): the same work as `step_distinct_speeds_1000_passes_2000_points`
/// through `AnalyticSolution::from_sections` (the general terms' cost
/// against the modal one, same run).
#[divan::bench]
fn sections_step_distinct_speeds_1000_passes_2000_points(b: divan::Bencher) {
    use corrugation::analytic::{AnalyticOptions, SectionModel};
    use corrugation::fit::Section;
    let m = model(KB);
    let sections: Vec<Section> = m
        .modes()
        .iter()
        .map(|mode| {
            let w = mode.angular_frequency();
            Section::Second {
                b1: 0.0,
                b0: mode.force_gain(m.contact_stiffness()),
                a1: 2.0 * mode.damping_ratio * w,
                a0: w * w,
            }
        })
        .collect();
    let sm = SectionModel {
        sections: &sections,
        wear_gain: m.wear_gain(),
        mean_speed: m.mean_speed(),
        contact_filter: corrugation::pass::ContactFilter::None,
    };
    let speeds = distinct_speeds(1000);
    let x = grid();
    b.bench(|| {
        AnalyticSolution::from_sections(
            &sm,
            &speeds,
            InitialProfile::Step { height: 1e-7 },
            AnalyticOptions::default(),
        )
        .unwrap()
        .profile_at(&x)
        .unwrap()
    });
}

/// A fitted-track-like D of 12 terms (8 underdamped sections with
/// numerators b1 s + b0 between 50 Hz and 2 kHz, 2 overdamped pairs and 2
/// real poles), 100 distinct speeds (+-5 %), a step, 2,000 points.
#[divan::bench]
fn sections_12_terms_step_distinct_speeds_100_passes_2000_points(b: divan::Bencher) {
    use corrugation::analytic::{AnalyticOptions, SectionModel};
    use corrugation::fit::Section;
    let mut sections: Vec<Section> = (0..8)
        .map(|k| {
            let w = std::f64::consts::TAU * 50.0 * 1.7f64.powi(k);
            Section::Second {
                b1: 0.05 * w,
                b0: 0.1 * w * w,
                a1: 2.0 * 0.05 * w,
                a0: w * w,
            }
        })
        .collect();
    sections.push(Section::Second {
        b1: 10.0,
        b0: 1e5,
        a1: 1500.0,
        a0: 3.6e5,
    });
    sections.push(Section::Second {
        b1: -5.0,
        b0: 2e6,
        a1: 6000.0,
        a0: 5e6,
    });
    sections.push(Section::First { r: 100.0, p: 800.0 });
    sections.push(Section::First {
        r: -40.0,
        p: 3000.0,
    });
    let sm = SectionModel {
        sections: &sections,
        wear_gain: KB,
        mean_speed: 30.0,
        contact_filter: corrugation::pass::ContactFilter::None,
    };
    let speeds = distinct_speeds(100);
    let x = grid();
    b.bench(|| {
        AnalyticSolution::from_sections(
            &sm,
            &speeds,
            InitialProfile::Step { height: 1e-7 },
            AnalyticOptions::default(),
        )
        .unwrap()
        .profile_at(&x)
        .unwrap()
    });
}
