//! The contact filter in the time domain against the unfiltered fast
//! kernel, per mode-step (grid points x passes x sections), in the same
//! run, one thread each: the fitted track of `benches/simulate.rs` (the
//! example physical file's track fitted over 20-3000 Hz: 22 sections),
//! K_b = 1e-7, the paper's 30,000-point profile at 0.2 mm, the Hertz
//! filter of a = 6 mm (2 x 107 weights per point per pass). Throughput in
//! mode-steps (items) per second. Measured on a 2-core Zen 3 (AVX2), quiet:
//! unfiltered 1.49e9, filtered 4.2e8 (3.5x the unfiltered per mode-step),
//! the reference the filtered pass ran on before 1.6e8 (9.3x). With the
//! lagged bracket (`multipass/filtered.rs`), two runs beside the chunked
//! bracket before it, other work on the machine (medians, Mitem/s):
//! filtered 641.6 and 734.9 against unfiltered 1620 and 1459 (2.5x and
//! 2.0x the unfiltered per mode-step); the chunked bracket 480.6 and 456.6
//! against 1729 and 1672 (3.6x and 3.7x). Without the per-pass
//! allocations and copies (the convolutions lending their buffers, the
//! bracket's input and carries made once per run, the wear added in place)
//! and with the ramp compiled apart, beside the lagged bracket before it,
//! same runs, fastest of 5, 40 passes, Mitem/s: filtered 784 and 810
//! against unfiltered 1617 and 1634 (2.06x and 2.02x); before, 684 and 711
//! against 1449 and 1572 (2.12x and 2.21x); three more runs with other
//! work on the machine, fastest of 5: 1.94x, 2.09x and 2.09x against
//! 2.21x, 2.30x and 2.17x. The thread's CPU time (not counting time other
//! work took the core), best of 6 runs of 40 passes each, the two kernels
//! alternating, eight runs: 1.90-2.17x; with the other core compiling
//! 2.16-2.21x against 2.24-2.32x before. So about 2x, not yet clearly
//! under it. The bracket is a little over half a pass (the unfiltered
//! kernel's own cost per mode-step, FMA- and load-bound), the reference's
//! four real FFTs of 31,104 points 0.38, which the reference's bits keep;
//! the FFTs' share grows when other work shares the third-level cache.
//! With the bracket's sweeps compiled apart for their velocity terms and
//! the first band (no branch in the steps) and realfft's passes over the
//! bins fused with the spectra's product (`pass/convolution.rs`, realfft's
//! bits), CPU time from perf's cpu-clock samples of the 400-pass benches
//! (the kernels' own samples, so time other work took the core is not
//! counted), the three builds in the same session, other work on the
//! machine: before 2.10x and 2.02x the unfiltered kernel per mode-step;
//! the branchless bracket alone 1.86x and 1.79x; both 1.69x, 1.69x and
//! 1.68x. Later, the machine busier (load 3-7 on its 2 cores), four more
//! runs of each: the new build 1.74x, 1.72x, 2.11x and 2.12x (in the two
//! over 2x the bracket itself took 40 % longer, presumably other work on
//! the same core), the old 2.08x, 2.03x, 2.01x and 1.87x; the medians of
//! all the runs 1.72x against 2.03x. The bracket is now 0.91 of the
//! unfiltered kernel's time for the same mode-steps, the FFTs 0.57, the
//! fused pass over the bins 0.14, the copies and the sum into the profile
//! 0.06.
//! Divan's wall-clock ratios in the same runs scatter with the load the
//! other work put on the machine between the two benches (fastest of 5:
//! 1.33-2.06x after, 2.03-3.21x before), so the CPU-time ratio is the one
//! to compare. On a 2-core Zen 4 with AVX-512 (2026-12-25, fastest of 5,
//! best of 4 rounds, builds alternating): the unfiltered kernel 3.8-4.9e9
//! (its AVX-512 wavefront; 1.8e9 on AVX2 there), the filtered pass 0.88-
//! 0.91e9 with the AVX2 bracket (5.2x), 1.42-1.49e9 with the AVX-512 one
//! (2.5-3.3x; the FFTs now about half of it).

use corrugation::fit::{FitOptions, Section, fit_pass_dynamics};
use corrugation::multipass::{Kernel, SimulationOptions, SimulationState, Simulator};
use corrugation::pass::ContactFilter;
use divan::counter::ItemsCount;

#[path = "paper_case.rs"]
mod paper_case;
use paper_case::{DX, inputs};

fn main() {
    divan::main();
}

/// The fitted sections of the example track's D(s) (as in
/// `benches/simulate.rs`).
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

fn run_fitted(bencher: divan::Bencher, passes: usize, filter: ContactFilter, kernel: Kernel) {
    let (m, z, speeds) = inputs(passes);
    let sections = fit_track();
    let options = SimulationOptions {
        threads: Some(1),
        kernel,
        ..SimulationOptions::default()
    };
    let sim =
        Simulator::from_sections(&sections, 1e-7, m.mean_speed(), DX, filter, options).unwrap();
    let steps = (z.len() * passes * sections.len()) as u64;
    bencher.counter(ItemsCount::new(steps)).bench(|| {
        let mut st = SimulationState::initial(divan::black_box(&z));
        sim.advance(&mut st, &speeds).unwrap();
        st
    });
}

/// The baseline: the unfiltered fast kernel, 400 passes.
#[divan::bench(sample_count = 5, sample_size = 1)]
fn unfiltered_fast_400_passes(bencher: divan::Bencher) {
    run_fitted(bencher, 400, ContactFilter::None, Kernel::Fast);
}

/// The Hertz contact filter (a = 6 mm), 40 passes on the fast kernel
/// (`multipass/filtered.rs`).
#[divan::bench(sample_count = 5, sample_size = 1)]
fn hertz_filter_40_passes(bencher: divan::Bencher) {
    let filter = ContactFilter::Hertz { semi_axis: 6e-3 };
    run_fitted(bencher, 40, filter, Kernel::Fast);
}

/// The Hertz contact filter, 400 passes: the baseline's run length, so
/// that the once-per-run work (the FFT plans, the weights' spectrum, the
/// buffers) weighs on both alike.
#[divan::bench(sample_count = 5, sample_size = 1)]
fn hertz_filter_400_passes(bencher: divan::Bencher) {
    let filter = ContactFilter::Hertz { semi_axis: 6e-3 };
    run_fitted(bencher, 400, filter, Kernel::Fast);
}

/// The same on the one-pass reference (what the fast kernel ran before
/// `filtered.rs`), 10 passes.
#[divan::bench(sample_count = 3, sample_size = 1)]
fn hertz_filter_reference_10_passes(bencher: divan::Bencher) {
    let filter = ContactFilter::Hertz { semi_axis: 6e-3 };
    run_fitted(bencher, 10, filter, Kernel::Reference);
}
