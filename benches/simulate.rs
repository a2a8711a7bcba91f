//! The paper's case: 6 m at 0.2 mm (30,000 points), 2 modes, 50,000 passes
//! (3e9 mode-steps). Throughput is reported in mode-steps (items) per second;
//! the fast kernel and the one-pass reference (fewer passes, same per-step
//! work) run in the same process.
//!
//! Beside it, the same case shape on a fitted model of a real track: the
//! pass transfer's dynamic part D = k_c G / (1 + k_c G) of the example
//! physical file's discrete track (`examples/track-60e1-physical.toml`)
//! fitted as `corrugation model --physical` fits it (20-3000 Hz, 400
//! samples, the default tolerance 1e-3: 22 sections, 10 of them real
//! poles), K_b = 1e-7 as the paper's case. A mode-step is one section
//! advanced one grid point for one pass; the issue asks the fast kernel to
//! keep its cost per mode-step on a fitted model of 10-20 sections beside
//! the two-mode `table1` case's. The
//! contact filter (a = 6 mm, the one-pass convolution before and after the
//! dynamics) is measured separately, on the reference beside the unfiltered
//! reference.

use corrugation::fit::{FitOptions, Section, fit_pass_dynamics};

use corrugation::multipass::{Kernel, SimulationOptions, SimulationState, Simulator, simulate};
use corrugation::pass::ContactFilter;
use divan::counter::ItemsCount;

#[path = "paper_case.rs"]
mod paper_case;
use paper_case::{DX, inputs};

fn run(bencher: divan::Bencher, passes: usize, options: SimulationOptions) {
    let (m, z, speeds) = inputs(passes);
    let steps = (z.len() * passes * m.modes().len()) as u64;
    bencher
        .counter(ItemsCount::new(steps))
        .bench(|| simulate(&m, DX, divan::black_box(&z), &speeds, &options).unwrap());
}

/// The contract: 50,000 passes with the fast kernel (default options).
#[divan::bench(sample_count = 3, sample_size = 1)]
fn fast_paper_case_50000_passes(bencher: divan::Bencher) {
    run(bencher, 50_000, SimulationOptions::default());
}

/// The fast kernel on 2,000 passes: (sub-block passes, skew, threads).
/// (8, 3, 1) is the shape of fig 7's Monte Carlo (observations every 8
/// passes: one chunk of 8 lanes) on one core.
#[divan::bench(sample_count = 5, sample_size = 1, args = [(8, 3, 1), (8, 6, 1), (16, 3, 1), (16, 6, 1), (24, 3, 1), (32, 2, 1), (32, 3, 1), (16, 3, 2), (32, 3, 2)])]
fn fast_2000_passes_block_skew_threads(
    bencher: divan::Bencher,
    (block, skew, threads): (usize, usize, usize),
) {
    run(
        bencher,
        2_000,
        SimulationOptions {
            block_passes: block,
            skew,
            threads: Some(threads),
            ..SimulationOptions::default()
        },
    );
}

/// The straightforward one-pass-at-a-time reference, 500 passes.
#[divan::bench(sample_count = 3, sample_size = 1)]
fn reference_500_passes(bencher: divan::Bencher) {
    run(
        bencher,
        500,
        SimulationOptions {
            kernel: Kernel::Reference,
            ..SimulationOptions::default()
        },
    );
}

/// The fitted sections of the example track's D(s), as `corrugation model
/// --physical examples/track-60e1-physical.toml --fmin 20 --fmax 3000`
/// fits them (see the module docs).
fn fit_track() -> Vec<Section> {
    let d = corrugation::physical::track::derive_track(
        include_str!("../examples/track-60e1-physical.toml"),
        None,
        None,
    )
    .unwrap();
    fit_pass_dynamics(&d.transfer, [20.0, 3000.0], 400, &FitOptions::default())
        .unwrap()
        .sections
}

fn run_fitted(
    bencher: divan::Bencher,
    passes: usize,
    filter: ContactFilter,
    options: SimulationOptions,
) {
    let (m, z, speeds) = inputs(passes);
    let sections = fit_track();
    let sim =
        Simulator::from_sections(&sections, 1e-7, m.mean_speed(), DX, filter, options).unwrap();
    let steps = (z.len() * passes * sections.len()) as u64;
    bencher.counter(ItemsCount::new(steps)).bench(|| {
        let mut st = SimulationState::initial(divan::black_box(&z));
        sim.advance(&mut st, &speeds).unwrap();
        st
    });
}

/// The paper's two-mode `table1` case on 2,000 passes, default options (the
/// baseline of the fitted-track cases).
#[divan::bench(sample_count = 5, sample_size = 1)]
fn table1_fast_2000_passes(bencher: divan::Bencher) {
    run(bencher, 2_000, SimulationOptions::default());
}

/// The fitted track (22 sections) on 2,000 passes, default options.
#[divan::bench(sample_count = 5, sample_size = 1)]
fn fitted_track_fast_2000_passes(bencher: divan::Bencher) {
    run_fitted(
        bencher,
        2_000,
        ContactFilter::None,
        SimulationOptions::default(),
    );
}

/// 24 pole pairs with numerators (30 Hz to 6 kHz, damping ratios 0.01 to
/// 0.3) on 2,000 passes, default options: the kernel's cost per mode-step
/// at the largest section count tested bitwise.
#[divan::bench(sample_count = 5, sample_size = 1)]
fn sections_24_fast_2000_passes(bencher: divan::Bencher) {
    let (m, z, speeds) = inputs(2_000);
    let sections: Vec<Section> = (0..24)
        .map(|i| {
            let w = std::f64::consts::TAU * 30.0 * 200f64.powf(i as f64 / 23.0);
            let zeta = 0.01 * 30f64.powf(((i * 7) % 24) as f64 / 23.0);
            Section::Second {
                b1: 0.01 * w,
                b0: w * w / 24.0,
                a1: 2.0 * zeta * w,
                a0: w * w,
            }
        })
        .collect();
    let sim = Simulator::from_sections(
        &sections,
        1e-7,
        m.mean_speed(),
        DX,
        ContactFilter::None,
        SimulationOptions::default(),
    )
    .unwrap();
    let steps = (z.len() * speeds.len() * sections.len()) as u64;
    bencher.counter(ItemsCount::new(steps)).bench(|| {
        let mut st = SimulationState::initial(divan::black_box(&z));
        sim.advance(&mut st, &speeds).unwrap();
        st
    });
}

/// The fitted track on the paper's 50,000 passes, default options.
#[divan::bench(sample_count = 1, sample_size = 1)]
fn fitted_track_fast_50000_passes(bencher: divan::Bencher) {
    run_fitted(
        bencher,
        50_000,
        ContactFilter::None,
        SimulationOptions::default(),
    );
}

fn reference() -> SimulationOptions {
    SimulationOptions {
        kernel: Kernel::Reference,
        ..SimulationOptions::default()
    }
}

/// The fitted track on the one-pass reference, 40 passes, no filter.
#[divan::bench(sample_count = 3, sample_size = 1)]
fn fitted_track_reference_40_passes(bencher: divan::Bencher) {
    run_fitted(bencher, 40, ContactFilter::None, reference());
}

/// The fitted track with the Hertz contact filter (a = 6 mm: 2 x 107
/// weights per point per pass), 40 passes (the filter runs on the
/// reference whatever the kernel).
#[divan::bench(sample_count = 3, sample_size = 1)]
fn fitted_track_hertz_filter_40_passes(bencher: divan::Bencher) {
    run_fitted(
        bencher,
        40,
        ContactFilter::Hertz { semi_axis: 6e-3 },
        SimulationOptions::default(),
    );
}

fn main() {
    divan::main();
}
