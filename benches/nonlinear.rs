//! The nonlinear (Hertz) pass against the linear fast kernel, per
//! mode-step (grid points x passes x modes), in the same run: Table 1's
//! derived model, 6 m at 0.2 mm (30,000 points), a 0.1 um sine at the
//! peak wavelength. Throughput in mode-steps (items) per second. Measured
//! on a 2-core Zen 3 (AVX2), quiet: the linear kernel 1.50e9, the Hertz
//! wavefront on 64 passes 2.86e8 (5.2x the linear per mode-step; 15x
//! before the explicit SIMD packs, under load). Measured again (shared
//! machine, fastest of 20 samples, 3 runs, all in the same run): the
//! linear kernel 1.72-1.80e9, the Hertz wavefront 3.14-3.34e8 (5.4-5.5x;
//! 6.1x before its one pass over the modes, `correct_advance`), the
//! wavefront with the linear law 7.6-8.6e8 (2.1-2.3x: the modal steps and
//! hand-over alone; docs/architecture.md, "The Hertz wavefront"). Again
//! for issue 25 (shared machine, fastest of 30 samples, main's build
//! alternating with the new one, three rounds): the Hertz wavefront
//! 316-325 Mitem/s against the linear kernel's 1710-1763 (5.26-5.58x a
//! round), the divider alone 2.0x the linear kernel per mode-step. On a
//! 2-core Zen 4 with AVX-512 (2026-12-25, fastest of 20 samples, best of
//! 6 rounds, builds alternating): the linear kernel 3.0-3.6e9, the Hertz
//! wavefront 639-758 Mitem/s (4.6-5.3x) before the stop test went into
//! the mask registers, 715-813 after (4.2-4.4x).

use corrugation::multipass::{SimulationOptions, simulate};
use corrugation::nonlinear::{ContactLaw, NonlinearPass};
use corrugation::physical::PhysicalParameters;
use corrugation::profile::{Grid, sine};
use divan::counter::ItemsCount;

const DX: f64 = 2e-4;

fn profile() -> Vec<f64> {
    sine(Grid::from_length(6.0, DX).unwrap(), 1e-7, 0.07451).unwrap()
}

fn main() {
    divan::main();
}

/// The baseline: the linear fast kernel, 2,000 passes, one thread (the
/// nonlinear pass runs on one core).
#[divan::bench(sample_count = 5, sample_size = 1)]
fn linear_fast_kernel_2000_passes_1_thread(bencher: divan::Bencher) {
    let pass = NonlinearPass::new(&PhysicalParameters::table1(), DX).unwrap();
    let model = pass.model().clone();
    let z = profile();
    let speeds = vec![1.0; 2000];
    let options = SimulationOptions {
        threads: Some(1),
        ..SimulationOptions::default()
    };
    let steps = (z.len() * speeds.len() * model.modes().len()) as u64;
    bencher
        .counter(ItemsCount::new(steps))
        .bench(|| simulate(&model, DX, divan::black_box(&z), &speeds, &options).unwrap());
}

/// The Hertz pass, 20 passes.
#[divan::bench(sample_count = 5, sample_size = 1)]
fn hertz_pass_20_passes(bencher: divan::Bencher) {
    let pass = NonlinearPass::new(&PhysicalParameters::table1(), DX).unwrap();
    let z0 = profile();
    let steps = (z0.len() * 20 * pass.model().modes().len()) as u64;
    bencher.counter(ItemsCount::new(steps)).bench(|| {
        let mut z = z0.clone();
        for _ in 0..20 {
            z = pass
                .run_pass(1.0, divan::black_box(&z), ContactLaw::Hertz)
                .unwrap()
                .profile;
        }
        z
    });
}

/// The Hertz pass, 40 passes in the wavefront over passes
/// (`NonlinearPass::run_passes`, sixteen passes side by side: blocks of
/// 16, 16 and 8; the bits of 40 single passes).
#[divan::bench(sample_count = 5, sample_size = 1)]
fn hertz_wavefront_40_passes(bencher: divan::Bencher) {
    let pass = NonlinearPass::new(&PhysicalParameters::table1(), DX).unwrap();
    let z0 = profile();
    let speeds = vec![1.0; 40];
    let steps = (z0.len() * speeds.len() * pass.model().modes().len()) as u64;
    bencher.counter(ItemsCount::new(steps)).bench(|| {
        pass.run_passes(&speeds, divan::black_box(&z0), ContactLaw::Hertz)
            .unwrap()
            .profile
    });
}

/// The Hertz pass, 64 passes in the wavefront (four full blocks of
/// sixteen lanes).
#[divan::bench(sample_count = 5, sample_size = 1)]
fn hertz_wavefront_64_passes(bencher: divan::Bencher) {
    let pass = NonlinearPass::new(&PhysicalParameters::table1(), DX).unwrap();
    let z0 = profile();
    let speeds = vec![1.0; 64];
    let steps = (z0.len() * speeds.len() * pass.model().modes().len()) as u64;
    bencher.counter(ItemsCount::new(steps)).bench(|| {
        pass.run_passes(&speeds, divan::black_box(&z0), ContactLaw::Hertz)
            .unwrap()
            .profile
    });
}

/// What `simulate --contact hertz --passes 40` runs: 39 passes in the
/// wavefront, the last with its step-doubling error estimate (counted as
/// 40 passes' mode-steps).
#[divan::bench(sample_count = 5, sample_size = 1)]
fn hertz_simulate_40_passes_with_error(bencher: divan::Bencher) {
    let pass = NonlinearPass::new(&PhysicalParameters::table1(), DX).unwrap();
    let z0 = profile();
    let speeds = vec![1.0; 39];
    let steps = (z0.len() * 40 * pass.model().modes().len()) as u64;
    bencher.counter(ItemsCount::new(steps)).bench(|| {
        let z = pass
            .run_passes(&speeds, divan::black_box(&z0), ContactLaw::Hertz)
            .unwrap()
            .profile;
        pass.run_pass_with_error(1.0, &z, ContactLaw::Hertz)
            .unwrap()
    });
}

/// The same pass with the linear law (the nonlinear code path without
/// Newton steps).
#[divan::bench(sample_count = 5, sample_size = 1)]
fn linear_law_pass_20_passes(bencher: divan::Bencher) {
    let pass = NonlinearPass::new(&PhysicalParameters::table1(), DX).unwrap();
    let z0 = profile();
    let steps = (z0.len() * 20 * pass.model().modes().len()) as u64;
    bencher.counter(ItemsCount::new(steps)).bench(|| {
        let mut z = z0.clone();
        for _ in 0..20 {
            z = pass
                .run_pass(1.0, divan::black_box(&z), ContactLaw::Linear)
                .unwrap()
                .profile;
        }
        z
    });
}

/// One Hertz pass with its step-doubling error estimate (three passes'
/// work: on dx and on dx / 2).
#[divan::bench(sample_count = 5, sample_size = 1)]
fn hertz_pass_with_error_estimate(bencher: divan::Bencher) {
    let pass = NonlinearPass::new(&PhysicalParameters::table1(), DX).unwrap();
    let z = profile();
    let steps = (z.len() * pass.model().modes().len()) as u64;
    bencher.counter(ItemsCount::new(steps)).bench(|| {
        pass.run_pass_with_error(1.0, divan::black_box(&z), ContactLaw::Hertz)
            .unwrap()
    });
}

/// The wavefront with the linear law, 64 passes (the modal steps of the
/// Hertz wavefront without its Newton iteration and wear law).
#[divan::bench(sample_count = 5, sample_size = 1)]
fn linear_law_wavefront_64_passes(bencher: divan::Bencher) {
    let pass = NonlinearPass::new(&PhysicalParameters::table1(), DX).unwrap();
    let z0 = profile();
    let speeds = vec![1.0; 64];
    let steps = (z0.len() * speeds.len() * pass.model().modes().len()) as u64;
    bencher.counter(ItemsCount::new(steps)).bench(|| {
        pass.run_passes(&speeds, divan::black_box(&z0), ContactLaw::Linear)
            .unwrap()
            .profile
    });
}
