//! Cost of the moving wheel (issue 23's target: one wheel over 30 m of
//! discrete track on a 0.2 mm grid, one pass, well under a second; a
//! four-wheel train within 3 times one wheel), with the ring's build and
//! the fixed-contact pass of the same length as the baseline, all in the
//! same run. The example track, the ring for 100 Hz - 1.5 kHz (81 bays,
//! 12 elements per bay, 246 real modes), 22 m/s. Measured (2-core Zen 4,
//! shared, 2026-12-25, bd8eadf's binary and the new one alternating,
//! fastest of three, best of 6-8 rounds; docs/model.md "Cost"): one wheel
//! 30 m 54.0-56.6 ms before, 49.1-49.2 after the fused sweep and the
//! trailing wheels' places; four wheels 286.9-318.5 against 238.5-270.5;
//! the causal ring's one wheel 270.2-273.3 against 214.2 with its complex
//! modes' fused sweep. With the
//! coefficients interleaved by blocks of four modes (2-core AVX2, the
//! binaries of 6ae0638 and the new one alternating, best of 8 rounds):
//! four wheels 285.4 against 271.5 ms, one wheel over 48 m 105.2 against
//! 93.7 ms; with h^2 / (6 m) once a pass and the small system unrolled,
//! four wheels 277.5 against 261.8 ms, one wheel 58.9 against 56.4.

use corrugation::ModalModel;
use corrugation::pass::moving::{MovingPass, MovingWheel};
use corrugation::pass::time_domain::TimeDomainPass;
use corrugation::track::Track;
use corrugation::track::moving::{Ring, RingOptions};

fn main() {
    divan::main();
}

const WHEEL: MovingWheel = MovingWheel {
    contact_stiffness: 1.25e9,
    mass: 350.0,
    load: 6.5e4,
    wear_gain: 1e-7,
};

const POINTS: usize = 150_000;

fn ring() -> Ring {
    let track = Track::example();
    Ring::new(
        &track,
        RingOptions::for_band(&track, [100.0, 1500.0]).unwrap(),
    )
    .unwrap()
}

fn profile() -> Vec<f64> {
    (0..POINTS)
        .map(|j| 1e-6 * (0.01 * j as f64).sin())
        .collect()
}

#[divan::bench(sample_count = 3, sample_size = 1)]
fn ring_build() -> Ring {
    ring()
}

#[divan::bench(sample_count = 3, sample_size = 1)]
fn one_wheel_30_m(b: divan::Bencher) {
    let pass = MovingPass::new(ring(), WHEEL, 2e-4).unwrap();
    let z = profile();
    b.bench(|| pass.run(22.0, divan::black_box(&z)).unwrap());
}

/// The causal ring of the same track (`damping = "causal"`, its laws
/// fitted from 50 Hz: docs/model.md "The ring of a causal track").
fn causal_ring() -> Ring {
    let track = Track {
        damping: corrugation::track::DampingLaw::Causal {
            reference_hz: 100.0,
        },
        ..Track::example()
    };
    let options = RingOptions::for_band(&track, [100.0, 1500.0]).unwrap();
    Ring::causal(&track, options, 50.0).unwrap()
}

#[divan::bench(sample_count = 3, sample_size = 1)]
fn causal_ring_build() -> MovingPass {
    MovingPass::new(causal_ring(), WHEEL, 2e-4).unwrap()
}

/// One wheel over 30 m of the causal ring: its complex modes (eq (MW17)).
#[divan::bench(sample_count = 3, sample_size = 1)]
fn causal_one_wheel_30_m(b: divan::Bencher) {
    let pass = MovingPass::new(causal_ring(), WHEEL, 2e-4).unwrap();
    let z = profile();
    b.bench(|| pass.run(22.0, divan::black_box(&z)).unwrap());
}

/// Four wheels (two bogies of 2.5 m, 15.7 m apart): the issue's "within
/// 3 times one wheel".
#[divan::bench(sample_count = 3, sample_size = 1)]
fn four_wheels_30_m(b: divan::Bencher) {
    let wheels = [(0.0, WHEEL), (2.5, WHEEL), (15.7, WHEEL), (18.2, WHEEL)];
    let pass = MovingPass::with_wheels(ring(), &wheels, 2e-4).unwrap();
    let z = profile();
    b.bench(|| pass.run_train(22.0, divan::black_box(&z)).unwrap());
}

/// One wheel over the train's travel (the profile and the train's 18.2
/// m: 241,000 steps, as many as the four wheels' pass takes): the four
/// wheels against it are the cost of three more wheels per step.
#[divan::bench(sample_count = 3, sample_size = 1)]
fn one_wheel_48_m(b: divan::Bencher) {
    let pass = MovingPass::new(ring(), WHEEL, 2e-4).unwrap();
    let z: Vec<f64> = (0..POINTS + 91_000)
        .map(|j| 1e-6 * (0.01 * j as f64).sin())
        .collect();
    b.bench(|| pass.run(22.0, divan::black_box(&z)).unwrap());
}

/// The baseline: the fixed-contact pass of the example modal model over
/// the same 150,000 points.
#[divan::bench(sample_count = 3, sample_size = 1)]
fn baseline_fixed_contact_30_m(b: divan::Bencher) {
    let model = ModalModel::example(1e-4);
    let pass = TimeDomainPass::new(&model, 2e-4).unwrap();
    let z = profile();
    let mut out = vec![0.0; POINTS];
    b.bench_local(|| pass.run_pass(1.0, divan::black_box(&z), &mut out).unwrap());
}
