//! Shared by the fast-kernel tests (one file per instruction set of the fast
//! kernel, `SimulationOptions::simd`): the test models and a case runner.

use corrugation::modal::{ModalModel, ModalModelParts, Mode};
use corrugation::multipass::{Kernel, Simd, SimulationOptions, simulate};

pub fn model(modes: usize, wear_gain: f64) -> ModalModel {
    let all = [
        Mode {
            frequency_hz: 297.53,
            damping_ratio: 0.0021,
            modal_mass: 580763.7,
            wheel_participation: 40.733,
        },
        Mode {
            frequency_hz: 5095.9,
            damping_ratio: 0.01,
            modal_mass: 50.004,
            wheel_participation: -0.003507,
        },
        Mode {
            frequency_hz: 800.0,
            damping_ratio: 1.7,
            modal_mass: 3000.0,
            wheel_participation: 0.5,
        },
        Mode {
            frequency_hz: 120.0,
            damping_ratio: 0.3,
            modal_mass: 9000.0,
            wheel_participation: 2.0,
        },
        Mode {
            frequency_hz: 1500.0,
            damping_ratio: 0.05,
            modal_mass: 700.0,
            wheel_participation: -0.2,
        },
    ];
    ModalModel::from_parts(ModalModelParts {
        name: None,
        mean_speed: 22.22,
        contact_stiffness: 1.254e9,
        wheel_load: None,
        wear_gain,
        wear_acceleration: 1.0,
        contact_filter: None,
        contact_semi_axis: None,
        fit_band_hz: None,
        fit_error: None,
        fit_sections: Vec::new(),
        modes: all[..modes].to_vec(),
    })
    .unwrap()
}

#[allow(clippy::too_many_arguments)]
pub fn run(
    m: &ModalModel,
    z: &[f64],
    speeds: &[f64],
    kernel: Kernel,
    simd: Simd,
    block: usize,
    skew: usize,
    threads: usize,
) -> Vec<f64> {
    let opts = SimulationOptions {
        kernel,
        simd,
        block_passes: block,
        skew,
        threads: Some(threads),
        ..SimulationOptions::default()
    };
    simulate(m, 2e-4, z, speeds, &opts).unwrap().profile
}

pub fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// The reference's and the fast kernel's bits (on the instruction set
/// `simd`) for one random case: a profile of `points` values and `passes`
/// speed ratios in [0.8, 1.2] from a 64-bit LCG seeded by `seed`.
#[allow(clippy::too_many_arguments)]
pub fn reference_and_fast_bits(
    simd: Simd,
    modes: usize,
    points: usize,
    passes: usize,
    block: usize,
    skew: usize,
    threads: usize,
    seed: u64,
) -> (Vec<u64>, Vec<u64>) {
    let m = model(modes, 3e-3);
    let mut x = seed.wrapping_mul(6364136223846793005).wrapping_add(1);
    let mut next = || {
        x = x
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (x >> 11) as f64 / (1u64 << 53) as f64
    };
    let z: Vec<f64> = (0..points).map(|_| next() - 0.5).collect();
    let speeds: Vec<f64> = (0..passes).map(|_| 0.8 + 0.4 * next()).collect();
    let r = run(&m, &z, &speeds, Kernel::Reference, Simd::Scalar, 1, 1, 1);
    let f = run(&m, &z, &speeds, Kernel::Fast, simd, block, skew, threads);
    (bits(&r), bits(&f))
}

/// `count` random stable sections of a rational D(s) from a 64-bit LCG
/// seeded by `seed`: every third a real pole r / (s + p), the others pole
/// pairs (b1 s + b0) / (s^2 + a1 s + a0) with a numerator s-term, damping
/// ratios from 0.002 to 3 (overdamped ones included), 30 Hz to 6 kHz.
pub fn random_sections(count: usize, seed: u64) -> Vec<corrugation::fit::Section> {
    use corrugation::fit::Section;
    let mut x = seed
        .wrapping_mul(2862933555777941757)
        .wrapping_add(3037000493);
    let mut next = || {
        x = x
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (x >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..count)
        .map(|i| {
            let w = std::f64::consts::TAU * 30.0 * 200f64.powf(next());
            if i % 3 == 2 {
                Section::First {
                    r: w * (next() - 0.3),
                    p: w,
                }
            } else {
                let zeta = 0.002 * 1500f64.powf(next());
                Section::Second {
                    b1: w * (next() - 0.5),
                    b0: w * w * (next() - 0.3),
                    a1: 2.0 * zeta * w,
                    a0: w * w,
                }
            }
        })
        .collect()
}

/// [`reference_and_fast_bits`] for a pass of `sections` random sections
/// ([`random_sections`]): the reference's and the fast kernel's bits.
#[allow(clippy::too_many_arguments)]
pub fn section_reference_and_fast_bits(
    simd: Simd,
    sections: usize,
    points: usize,
    passes: usize,
    block: usize,
    skew: usize,
    threads: usize,
    seed: u64,
) -> (Vec<u64>, Vec<u64>) {
    use corrugation::multipass::{SimulationState, Simulator};
    use corrugation::pass::ContactFilter;
    let secs = random_sections(sections, seed);
    let mut x = seed.wrapping_mul(6364136223846793005).wrapping_add(7);
    let mut next = || {
        x = x
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (x >> 11) as f64 / (1u64 << 53) as f64
    };
    let z: Vec<f64> = (0..points).map(|_| next() - 0.5).collect();
    let speeds: Vec<f64> = (0..passes).map(|_| 0.8 + 0.4 * next()).collect();
    let go = |kernel, simd, block, skew, threads| {
        let opts = SimulationOptions {
            kernel,
            simd,
            block_passes: block,
            skew,
            threads: Some(threads),
            ..SimulationOptions::default()
        };
        let sim =
            Simulator::from_sections(&secs, 3e-3, 22.22, 2e-4, ContactFilter::None, opts).unwrap();
        let mut st = SimulationState::initial(&z);
        sim.advance(&mut st, &speeds).unwrap();
        // The true profile (the scale is a power of two: exact).
        bits(&st.true_profile())
    };
    (
        go(Kernel::Reference, Simd::Scalar, 1, 1, 1),
        go(Kernel::Fast, simd, block, skew, threads),
    )
}
