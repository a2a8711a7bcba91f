//! The fast filtered pass (`multipass/filtered.rs`: the passes one after
//! the other, the bracket vectorised) against the one-pass reference
//! (`Kernel::Reference`), bit for bit: modal modes and fitted-style
//! sections with numerators (velocity weights), several semi-axes (short
//! windows convolved directly, long ones by FFT), grids shorter than a
//! chunk and longer, speeds different in every pass, many passes.

use corrugation::fit::Section;
use corrugation::modal::{FilterKind, ModalModel};
use corrugation::multipass::{Kernel, Simd, SimulationOptions, SimulationState, Simulator};
use corrugation::pass::ContactFilter;

use crate::simulate_kernel_common::model;

/// Sections with and without an s-term in the numerator and a real pole
/// (nonzero velocity weights, the reference's skipped terms).
fn sections(count: usize) -> Vec<Section> {
    (0..count)
        .map(|i| {
            let w = std::f64::consts::TAU * 40.0 * 60f64.powf(i as f64 / count.max(2) as f64);
            let zeta = 0.02 + 0.05 * (i % 3) as f64;
            match i % 4 {
                3 => Section::First {
                    r: 0.3 * w / count as f64,
                    p: w,
                },
                1 => Section::Second {
                    b1: 0.0,
                    b0: w * w / (2.0 * count as f64),
                    a1: 2.0 * zeta * w,
                    a0: w * w,
                },
                _ => Section::Second {
                    b1: 0.02 * w,
                    b0: w * w / (2.0 * count as f64),
                    a1: 2.0 * zeta * w,
                    a0: w * w,
                },
            }
        })
        .collect()
}

fn profile(n: usize) -> Vec<f64> {
    (0..n)
        .map(|j| 1e-6 * ((0.013 * j as f64).sin() + 0.3 * (0.21 * j as f64).cos()))
        .collect()
}

fn speeds(count: usize) -> Vec<f64> {
    (0..count)
        .map(|k| 1.0 + 0.07 * (0.9 * k as f64).sin())
        .collect()
}

/// Runs `sim` over the passes from `z0`.
fn run(sim: &Simulator, z0: &[f64], speeds: &[f64]) -> Vec<f64> {
    let mut st = SimulationState::initial(z0);
    sim.advance(&mut st, speeds).unwrap();
    st.profile
}

fn options(kernel: Kernel) -> SimulationOptions {
    SimulationOptions {
        kernel,
        ..SimulationOptions::default()
    }
}

/// The fast kernel on each instruction set this CPU has (the bracket four
/// modes to an AVX2 register, eight to an AVX-512 one), and the kernel
/// name each gives.
fn fast_options() -> Vec<(SimulationOptions, &'static str)> {
    [
        (Simd::Avx512, "filtered-avx512"),
        (Simd::Avx2, "filtered-avx2"),
    ]
    .into_iter()
    .filter(|(simd, _)| simd.is_available())
    .map(|(simd, name)| {
        let o = SimulationOptions {
            simd,
            ..options(Kernel::Fast)
        };
        (o, name)
    })
    .collect()
}

#[test]
fn filtered_fast_pass_is_the_reference_bit_for_bit_on_sections() {
    // 6 mm at 0.2 mm: 107 weights (direct on short grids, FFT on long);
    // 2 mm at 0.5 mm: a long sinc tail; 20 mm: a wide patch.
    for (count, dx, semi_axis, n) in [
        (22, 2e-4, 6e-3, 3000),
        (5, 2e-4, 6e-3, 40),
        (1, 5e-4, 2e-3, 1000),
        (9, 2e-4, 2e-2, 777),
        (4, 1e-3, 6e-3, 129),
    ] {
        let filter = ContactFilter::Hertz { semi_axis };
        let secs = sections(count);
        let make = |o| Simulator::from_sections(&secs, 1e-3, 22.22, dx, filter, o).unwrap();
        let slow = make(options(Kernel::Reference));
        let (z0, speeds) = (profile(n), speeds(30));
        let b = run(&slow, &z0, &speeds);
        for (o, name) in fast_options() {
            let fast = make(o);
            assert_eq!(fast.kernel_name(), name);
            let a = run(&fast, &z0, &speeds);
            assert!(
                a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()),
                "{name}: {count} sections, dx {dx}, a {semi_axis}, {n} points"
            );
        }
        // The passes moved the profile (the comparison is not of copies).
        let moved = b
            .iter()
            .zip(&z0)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        assert!(moved > 1e-12, "{moved:e}");
    }
}

#[test]
fn filtered_fast_pass_is_the_reference_bit_for_bit_on_modes() {
    for modes in [1, 2, 5] {
        for semi_axis in [3e-3, 6e-3] {
            let mut m = model(modes, 1e-4).into_parts();
            m.contact_filter = Some(FilterKind::Hertz);
            m.contact_semi_axis = Some(semi_axis);
            let m = ModalModel::from_parts(m).unwrap();
            let make = |o| Simulator::new(&m, 2e-4, o).unwrap();
            let slow = make(options(Kernel::Reference));
            let (z0, speeds) = (profile(2500), speeds(60));
            let b = run(&slow, &z0, &speeds);
            for (o, name) in fast_options() {
                let fast = make(o);
                let a = run(&fast, &z0, &speeds);
                let same = a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits());
                assert!(same, "{name}: {modes} modes, a {semi_axis}");
                assert_eq!(fast.kernel_name(), name);
            }
            let name = make(options(Kernel::Fast)).kernel_name();
            assert!(
                name.starts_with("filtered-avx") || name == "reference",
                "{name}"
            );
            assert_eq!(slow.kernel_name(), "reference");
        }
    }
}

/// Without SIMD the filtered pass is the reference's.
#[test]
fn filtered_pass_without_simd_is_the_reference() {
    let secs = sections(6);
    let filter = ContactFilter::Hertz { semi_axis: 6e-3 };
    let scalar = SimulationOptions {
        simd: Simd::Scalar,
        ..SimulationOptions::default()
    };
    let sim = Simulator::from_sections(&secs, 1e-3, 22.22, 2e-4, filter, scalar).unwrap();
    assert_eq!(sim.kernel_name(), "reference");
    let slow =
        Simulator::from_sections(&secs, 1e-3, 22.22, 2e-4, filter, options(Kernel::Reference))
            .unwrap();
    let (z0, speeds) = (profile(500), speeds(7));
    assert_eq!(run(&sim, &z0, &speeds), run(&slow, &z0, &speeds));
}

/// The lagged bracket (mode i running i points behind, bands of three
/// groups of four modes over blocks of 256 steps) against the reference,
/// bit for bit, sign of zero included: mode counts that fill a band or
/// leave it short, pad a group or not, more than one band (up to 35 modes,
/// three bands); grids shorter than the lag of the last mode, one block
/// and several; a profile with exact zeros and negative zeros (the modes
/// at rest see +0 and -0, the sums keep the reference's signs).
#[test]
fn lagged_bracket_is_the_reference_bit_for_bit_sign_of_zero_included() {
    let bits = |z: &[f64]| z.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    for count in [1, 3, 4, 7, 12, 13, 25, 35] {
        for n in [1, 2, 5, 30, 257, 700] {
            // Zero over the first third, -0.0 at every seventh point.
            let z0: Vec<f64> = profile(n)
                .iter()
                .enumerate()
                .map(|(j, &z)| match j {
                    j if j % 7 == 3 => -0.0,
                    j if 3 * j < n => 0.0,
                    _ => z,
                })
                .collect();
            // 0.2 mm: short windows convolved directly (exact zeros stay).
            let filter = ContactFilter::Hertz { semi_axis: 1e-3 };
            let secs = sections(count);
            let make = |kernel| {
                Simulator::from_sections(&secs, 1e-3, 22.22, 2e-4, filter, options(kernel)).unwrap()
            };
            let (fast, slow) = (make(Kernel::Fast), make(Kernel::Reference));
            let speeds = speeds(4);
            let (a, b) = (run(&fast, &z0, &speeds), run(&slow, &z0, &speeds));
            assert_eq!(bits(&a), bits(&b), "{count} sections, {n} points");
        }
    }
}

/// A section with an s-term in the numerator (`with`: w'_i != 0) or a real
/// pole (w'_i = 0), mode `i` of `count`.
fn section(i: usize, count: usize, with: bool) -> Section {
    let w = std::f64::consts::TAU * 40.0 * 60f64.powf(i as f64 / count.max(2) as f64);
    if with {
        let zeta = 0.02 + 0.05 * (i % 3) as f64;
        Section::Second {
            b1: 0.02 * w,
            b0: w * w / (2.0 * count as f64),
            a1: 2.0 * zeta * w,
            a0: w * w,
        }
    } else {
        Section::First {
            r: 0.3 * w / count as f64,
            p: w,
        }
    }
}

/// The lagged bracket's groups of four modes where every mode adds its
/// velocity term, where none does and where some do (each group's sum
/// formed its own way), against the reference bit for bit: a model of
/// only velocity terms, a partial last group, groups of each kind in one
/// model across bands; the FFT convolution and the direct one.
#[test]
fn lagged_bracket_groups_with_all_none_and_some_velocity_terms() {
    let bits = |z: &[f64]| z.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    // Mode i adds a velocity term where the pattern says so.
    type Pattern = (&'static str, fn(usize) -> bool);
    let patterns: [Pattern; 4] = [
        ("all", |_| true),
        ("all, none, some, all", |i| match i / 4 {
            0 => true,
            1 => false,
            2 => i % 2 == 0,
            _ => true,
        }),
        ("none, all", |i| i >= 4),
        ("some, none", |i| i == 1),
    ];
    for (name, with) in patterns {
        for count in [2, 5, 8, 14, 22] {
            let secs: Vec<Section> = (0..count).map(|i| section(i, count, with(i))).collect();
            for (semi_axis, n) in [(6e-3, 3000), (1e-3, 700)] {
                let filter = ContactFilter::Hertz { semi_axis };
                let make = |kernel| {
                    Simulator::from_sections(&secs, 1e-3, 22.22, 2e-4, filter, options(kernel))
                        .unwrap()
                };
                let (fast, slow) = (make(Kernel::Fast), make(Kernel::Reference));
                let (z0, speeds) = (profile(n), speeds(5));
                let (a, b) = (run(&fast, &z0, &speeds), run(&slow, &z0, &speeds));
                assert_eq!(
                    bits(&a),
                    bits(&b),
                    "{name}: {count} sections, a {semi_axis}"
                );
                let moved = a
                    .iter()
                    .zip(&z0)
                    .map(|(x, y)| (x - y).abs())
                    .fold(0.0, f64::max);
                assert!(moved > 1e-12, "{name}: {moved:e}");
            }
        }
    }
}
