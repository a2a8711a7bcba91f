//! The simulation request and its executor ([`corrugation::multipass::SimulationRequest`])
//! against the library's direct functions: a request run gives the bits of
//! `simulate` (with and without accelerated wear), its band peaks those of
//! `band_peak_history`, its snapshots the profiles of shorter runs; a run
//! stopped with a checkpoint and resumed gives the bits of an uninterrupted
//! one; the work estimate scales as its formula says.

use std::ops::ControlFlow;
use std::time::Duration;

use corrugation::ModalModel;
use corrugation::estimate::{self, SimulationSize};
use corrugation::multipass::{
    self, CancelFlag, Checkpoint, Ending, PeakBand, SimulationError, SimulationObserver,
    SimulationOptions, SimulationRequest, SimulationState, SpeedSequence, band_peak_history,
    sequence_speeds, simulate,
};
use corrugation::speed::{Family, SpeedDistribution, Spread};
use proptest::prelude::*;

const DX: f64 = 2e-4;

/// A sine of `points` points at DFT bin 5 (277.75 Hz at 22.22 m/s on 0.4 m).
fn sine(points: usize) -> Vec<f64> {
    let lambda = points as f64 * DX / 5.0;
    (0..points)
        .map(|j| 1e-6 * (std::f64::consts::TAU * j as f64 * DX / lambda).sin())
        .collect()
}

/// Records what the executor hands over.
#[derive(Default)]
struct Tape {
    snapshots: Vec<SimulationState>,
    checkpoints: Vec<Checkpoint>,
    progress: Vec<usize>,
}

impl SimulationObserver for Tape {
    fn progress(&mut self, passes_done: usize) {
        self.progress.push(passes_done);
    }
    fn snapshot(&mut self, state: &SimulationState) -> ControlFlow<()> {
        self.snapshots.push(state.clone());
        ControlFlow::Continue(())
    }
    fn checkpoint(&mut self, checkpoint: &Checkpoint) -> ControlFlow<()> {
        self.checkpoints.push(checkpoint.clone());
        ControlFlow::Continue(())
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(8))]

    /// Any speeds, any F: the request's profile is `simulate`'s of the
    /// accelerated model, bit for bit.
    #[test]
    fn a_request_gives_the_bits_of_simulate(
        seed in 0u64..1000,
        passes in 1usize..40,
        factor in prop::sample::select(vec![1.0, 10.0, 250.0]),
    ) {
        let m = ModalModel::example(1e-5);
        let speeds = sequence_speeds(&SpeedDistribution::Normal { std: 0.05 }, seed, 0, passes);
        let z0 = sine(1000);
        let request = SimulationRequest {
            acceleration: factor,
            ..SimulationRequest::new(m.clone(), DX, z0.clone(), speeds.clone())
        };
        let run = multipass::run(request, &mut ()).unwrap();
        let accelerated = if factor > 1.0 { m.accelerated(factor).unwrap() } else { m };
        let direct = simulate(&accelerated, DX, &z0, &speeds, &SimulationOptions::default()).unwrap();
        prop_assert_eq!(run.ending, Ending::Finished);
        prop_assert_eq!(run.state.passes_done, passes);
        prop_assert_eq!(&run.state.profile, &direct.profile);
        prop_assert_eq!(run.state.log2_scale, direct.log2_scale);
    }
}

#[test]
fn band_peaks_and_snapshots_are_those_of_the_direct_functions() {
    let m = ModalModel::example(1e-4);
    let z0 = sine(2000);
    let speeds = sequence_speeds(&SpeedDistribution::Normal { std: 0.03 }, 7, 0, 30);
    let request = SimulationRequest {
        peak_band: Some(PeakBand {
            low_hz: 250.0,
            high_hz: 350.0,
            every: 4,
        }),
        snapshots: vec![0, 5, 17],
        ..SimulationRequest::new(m.clone(), DX, z0.clone(), speeds.clone())
    };
    let mut tape = Tape::default();
    let run = multipass::run(request, &mut tape).unwrap();
    let history = band_peak_history(&m, DX, &z0, &speeds, (250.0, 350.0), 4).unwrap();
    assert_eq!(run.band_peaks, history);
    assert_eq!(run.band_peaks.len(), 30 / 4 + 1);
    let passes: Vec<usize> = tape.snapshots.iter().map(|s| s.passes_done).collect();
    assert_eq!(passes, [0, 5, 17]);
    for s in &tape.snapshots {
        let prefix = simulate(
            &m,
            DX,
            &z0,
            &speeds[..s.passes_done],
            &SimulationOptions::default(),
        )
        .unwrap();
        assert_eq!(s.profile, prefix.profile, "pass {}", s.passes_done);
    }
    assert_eq!(tape.progress.last(), Some(&30));
    assert!(tape.checkpoints.is_empty(), "no cadence asked");
}

#[test]
fn a_run_stopped_with_a_checkpoint_resumes_to_the_same_bits() {
    let m = ModalModel::example(1e-4);
    let z0 = sine(1500);
    let speeds = sequence_speeds(
        &SpeedDistribution::Uniform {
            lower: 0.9,
            upper: 1.1,
        },
        3,
        0,
        25,
    );
    let base = SimulationRequest {
        peak_band: Some(PeakBand {
            low_hz: 250.0,
            high_hz: 350.0,
            every: 1,
        }),
        checkpoint_every: Some(Duration::from_secs(3600)),
        ..SimulationRequest::new(m, DX, z0, speeds)
    };
    let whole = multipass::run(base.clone(), &mut ()).unwrap();
    let prepared = SimulationRequest {
        stop_after: Some(11),
        ..base.clone()
    }
    .prepare()
    .unwrap();
    let mut tape = Tape::default();
    let first = prepared.run(prepared.start(), &mut tape).unwrap();
    assert_eq!(first.ending, Ending::Stopped);
    assert_eq!(first.state.passes_done, 11);
    // The stop pass hands over its checkpoint (the hour's cadence never came).
    assert_eq!(tape.checkpoints.len(), 1);
    let ck = Checkpoint::from_bytes(&tape.checkpoints[0].to_bytes()).unwrap();
    assert_eq!(ck, prepared.checkpoint(&first));
    let resumed = base.prepare().unwrap();
    ck.check(resumed.fingerprint()).unwrap();
    let rest = resumed.run(ck, &mut ()).unwrap();
    assert_eq!(rest.ending, Ending::Finished);
    assert_eq!(rest.state, whole.state);
    assert_eq!(rest.band_peaks, whole.band_peaks);
}

#[test]
fn a_cancelled_run_stops_before_its_first_block_and_says_so() {
    let m = ModalModel::example(1e-4);
    let flag = CancelFlag::new();
    flag.cancel();
    let request = SimulationRequest {
        options: SimulationOptions {
            cancel: Some(flag),
            ..SimulationOptions::default()
        },
        ..SimulationRequest::new(m, DX, sine(500), vec![1.0; 40])
    };
    let run = multipass::run(request, &mut ()).unwrap();
    assert_eq!((run.ending, run.state.passes_done), (Ending::Cancelled, 0));
}

#[test]
fn requests_the_passes_cannot_compute_are_refused_before_any_pass() {
    let m = ModalModel::example(1e-4);
    let request = SimulationRequest::new(m.clone(), DX, sine(500), vec![1.0, 1e308, 1.0]);
    match request.prepare().map(|_| ()) {
        Err(SimulationError::UncomputablePass {
            pass, speed_ratio, ..
        }) => assert_eq!((pass, speed_ratio), (2, 1e308)),
        other => panic!("{other:?}"),
    }
    let slow = SimulationRequest {
        acceleration: 0.5,
        ..SimulationRequest::new(m.clone(), DX, sine(500), vec![1.0])
    };
    assert!(matches!(
        slow.prepare().map(|_| ()),
        Err(SimulationError::Invalid(_))
    ));
    let beyond = SimulationRequest {
        snapshots: vec![2],
        ..SimulationRequest::new(m, DX, sine(500), vec![1.0])
    };
    assert!(beyond.prepare().is_err());
}

#[test]
fn speed_sequences_are_the_library_draws() {
    let d = SpeedDistribution::symmetric(Family::Normal, Spread::Std(0.04)).unwrap();
    let drawn = SpeedSequence::Drawn {
        distribution: d.clone(),
        seed: 9,
        passes: 12,
    };
    assert_eq!(drawn.passes(), 12);
    assert_eq!(drawn.ratios(), sequence_speeds(&d, 9, 0, 12));
    let constant = SpeedSequence::Constant {
        ratio: 1.1,
        passes: 3,
    };
    assert_eq!(constant.ratios(), [1.1; 3]);
}

#[test]
fn the_simulation_estimate_follows_its_formula() {
    let m = ModalModel::example(1e-4);
    let size = SimulationSize {
        points: 10_000,
        passes: 1_000,
        snapshots: 2,
        peak_rows: 11,
        threads: 1,
    };
    let one = estimate::simulation(&m, DX, multipass::Simd::Auto, &size);
    let double = estimate::simulation(
        &m,
        DX,
        multipass::Simd::Auto,
        &SimulationSize {
            passes: 2_000,
            ..size
        },
    );
    // Time is linear in the passes on either kernel.
    assert!((double.seconds / one.seconds - 2.0).abs() < 1e-12);
    // Memory: per point 168 + 48 per snapshot, per pass 16 + 32 per mode,
    // 100 per peak row, and the program.
    let bytes = 10_000.0 * (168.0 + 96.0) + 1_000.0 * (16.0 + 64.0) + 1100.0 + 5e7;
    assert!((one.bytes - bytes).abs() < 1e-6, "{}", one.bytes);
    // The fit's time grows with the cube of the order above 40.
    let (f40, f80) = (estimate::fit(1000, 40), estimate::fit(1000, 80));
    assert!((f80.seconds / f40.seconds - 8.0).abs() < 1e-12);
    assert!((f80.bytes / f40.bytes - 2.0).abs() < 1e-12);
}

#[test]
fn the_hertz_sequence_is_one_pass_after_another_with_the_last_estimated() {
    use corrugation::nonlinear::{ContactLaw, HertzSummary, NonlinearPass};
    use corrugation::physical::PhysicalParameters;
    let params = PhysicalParameters::table1();
    let pass = NonlinearPass::new(&params, DX).unwrap();
    let z0: Vec<f64> = sine(2000).iter().map(|z| 0.1 * z).collect();
    let speeds = [1.0, 1.03, 0.98, 1.01];
    let run = pass
        .run_sequence(&speeds, z0.clone(), ContactLaw::Hertz)
        .unwrap();
    let mut z = z0;
    let mut last = None;
    for &a in &speeds {
        let o = pass.run_pass(a, &z, ContactLaw::Hertz).unwrap();
        z = o.profile.clone();
        last = Some(o);
    }
    let last = last.unwrap();
    assert_eq!(run.pass.profile, last.profile);
    assert_eq!(run.pass.force, last.force);
    assert!(run.profile_error.is_finite() && run.profile_error >= 0.0);
    let s = HertzSummary::of(&pass, &run, &speeds, DX, params.wheel_load);
    assert_eq!((s.model_passes, s.points), (4, 2000));
    assert!((s.speed_ratio_mean - 1.005).abs() < 1e-15);
    assert_eq!(s.steady_wear_m, 4.0 * last.steady_wear);
    assert!(
        pass.run_sequence(&[], vec![0.0; 10], ContactLaw::Hertz)
            .is_err()
    );
}
