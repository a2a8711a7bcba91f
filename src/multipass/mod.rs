//! The time-domain multi-pass simulation (the paper's "numerical straight
//! track simulation", figs 2-7): the profile leaving pass k is the input of
//! pass k + 1, each pass at its own speed ratio a_k (eq 1 and eq 4 per pass,
//! see [`crate::pass::time_domain`] for the exact per-pass discretisation).
//!
//! ## Scale factor
//! Growth over many passes can exceed what a double holds (ln 50,000-pass
//! growth ~ 745 > 709 for Table 1's coefficient taken as real). The state
//! carries the profile scaled by 2^-e and the integer e
//! ([`SimulationState::log2_scale`]); the true profile is `profile * 2^e`, its
//! log scale factor e ln 2. Renormalising multiplies by a power of two, which
//! is exact, so a run that renormalises gives the same bits as one that does
//! not (where both fit in a double).
//!
//! ## Fast kernel: a wavefront across passes
//! One mode's recursion along the track is a serial chain, but pass k + 1 at x_j
//! needs pass k only up to x_j. The fast kernel runs a block of P passes at once
//! in a skewed order: at step t, pass p of the block is at grid point
//! j = t - d p (d, the skew, a few samples), so the P recursions are
//! independent at every step and run side by side in SIMD lanes (AVX-512 or
//! AVX2 + FMA, chosen at run time; [`simd_path`]). With two threads
//! ([`SimulationOptions::threads`]) consecutive blocks are pipelined: block
//! k + 1 follows block k along the track in segments of 1024 steps. It
//! performs exactly the operations of the one-pass reference
//! ([`crate::pass::time_domain::TimeDomainPass::run_pass`]) in the same order,
//! so both give identical bits for any block size, skew and thread count
//! (tested).

// Index loops mirror the equations (lanes, modes, matrix entries).
#![allow(clippy::needless_range_loop)]

use std::ops::ControlFlow;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use crate::error::{Error, Result};
use crate::modal::ModalModel;
use crate::pass::time_domain::{PassCoefficients, TimeDomainPass};
use crate::spectrum::{SingleFrequency, SpectrumAnalyser, fit_growth_rate};
use crate::speed::SpeedDistribution;

/// SIMD chunk width in f64 lanes.
const W: usize = 8;
type Lanes = [f64; W];
/// Ring rows kept for the skew (a power of two > the largest skew).
const RING: usize = 8;
/// The largest skew d accepted (rows t - d and t - d - 1 must survive).
pub const MAX_SKEW: usize = RING - 2;

/// Which pass kernel runs the simulation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kernel {
    /// The wavefront across passes (SIMD; falls back to `Reference` where the
    /// CPU lacks FMA or the model has more than 4 modes). Same bits as `Reference`.
    Fast,
    /// One pass after the other, one grid point after the other.
    Reference,
}

/// Options of a simulation run.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulationOptions {
    /// The pass kernel.
    pub kernel: Kernel,
    /// Passes per wavefront sub-block, 1..=32 (in chunks of 8 SIMD lanes:
    /// 1, 2 or 4 chunks; 16, two chunks, is the default).
    pub block_passes: usize,
    /// Skew d of the wavefront, grid points between consecutive passes (1..=6).
    pub skew: usize,
    /// Renormalise when max |profile| leaves [1 / bound, bound].
    pub renormalise_bound: f64,
    /// Passes between renormalisation checks (0: the longest period that
    /// cannot overflow; a larger value is capped at it).
    pub renormalise_every: usize,
    /// Threads for one sequence: 1, or 2 to pipeline wavefront blocks over two
    /// cores (0: two where the machine has them). Same bits for any value.
    pub threads: usize,
}

impl Default for SimulationOptions {
    fn default() -> Self {
        SimulationOptions {
            kernel: Kernel::Fast,
            block_passes: 16,
            skew: 3,
            renormalise_bound: 2f64.powi(256),
            renormalise_every: 0,
            threads: 0,
        }
    }
}

/// The complete state of a simulation after some passes: everything a
/// checkpoint must hold.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulationState {
    /// Number of passes done.
    pub passes_done: usize,
    /// The profile z(x_j) scaled by 2^-log2_scale, m.
    pub profile: Vec<f64>,
    /// e of the scale factor: the true profile is `profile * 2^e`.
    pub log2_scale: i64,
}

impl SimulationState {
    /// The state before the first pass.
    pub fn initial(profile: &[f64]) -> Self {
        SimulationState {
            passes_done: 0,
            profile: profile.to_vec(),
            log2_scale: 0,
        }
    }

    /// ln of the scale factor, e ln 2.
    pub fn log_scale(&self) -> f64 {
        self.log2_scale as f64 * std::f64::consts::LN_2
    }

    /// The true profile, m (overflows to inf if it no longer fits a double).
    pub fn true_profile(&self) -> Vec<f64> {
        let s = self.log_scale().exp();
        self.profile.iter().map(|z| z * s).collect()
    }
}

/// Runs passes on a [`SimulationState`] (the engine behind [`simulate`]).
#[derive(Debug, Clone)]
pub struct Simulator {
    pass: TimeDomainPass,
    options: SimulationOptions,
    /// Passes between renormalisations that cannot overflow a double.
    safe_chunk: usize,
}

impl Simulator {
    /// Prepares `model` on a grid of spacing `dx` (m).
    pub fn new(model: &ModalModel, dx: f64, options: SimulationOptions) -> Result<Self> {
        let pass = TimeDomainPass::new(model, dx)?;
        if options.skew == 0 || options.skew > MAX_SKEW {
            return Err(Error::invalid(
                "skew",
                options.skew,
                format!("must be 1..={MAX_SKEW}"),
            ));
        }
        if options.block_passes == 0 {
            return Err(Error::invalid("block_passes", 0, "must be >= 1"));
        }
        if !(options.renormalise_bound.is_finite() && options.renormalise_bound > 1.0) {
            return Err(Error::invalid(
                "renormalise_bound",
                options.renormalise_bound,
                "must be finite and > 1",
            ));
        }
        let mut safe_chunk = safe_chunk(model, options.renormalise_bound);
        if options.renormalise_every > 0 {
            safe_chunk = safe_chunk.min(options.renormalise_every);
        }
        Ok(Simulator {
            pass,
            options,
            safe_chunk,
        })
    }

    /// The one-pass engine.
    pub fn pass(&self) -> &TimeDomainPass {
        &self.pass
    }

    /// The options.
    pub fn options(&self) -> &SimulationOptions {
        &self.options
    }

    /// Runs the passes of `speed_ratios` (one per pass, in order) on `state`.
    pub fn advance(&self, state: &mut SimulationState, speed_ratios: &[f64]) -> Result<()> {
        for (k, &a) in speed_ratios.iter().enumerate() {
            TimeDomainPass::check_speed_ratio(a).map_err(|_| {
                Error::invalid(
                    format!("speed_ratio[{}]", state.passes_done + k + 1),
                    a,
                    "must be a finite number > 0",
                )
            })?;
        }
        if state.profile.is_empty() {
            state.passes_done += speed_ratios.len();
            return Ok(());
        }
        let mut scratch = vec![0.0; state.profile.len()];
        let threads = match self.options.threads {
            0 => std::thread::available_parallelism().map_or(1, |n| n.get().min(2)),
            t => t,
        };
        // Renormalisation happens only after absolute pass numbers that are
        // multiples of `period`, so the state after any pass is the same
        // however the passes are split between calls (checkpoints).
        let period = self.safe_chunk;
        let mut rest = speed_ratios;
        while !rest.is_empty() {
            let to_boundary = period - state.passes_done % period;
            let (chunk, tail) = rest.split_at(to_boundary.min(rest.len()));
            rest = tail;
            let coefs = chunk
                .iter()
                .map(|&a| self.pass.coefficients(a))
                .collect::<Result<Vec<_>>>()?;
            match self.options.kernel {
                Kernel::Reference => {
                    for c in &coefs {
                        self.pass.run_pass_with(c, &state.profile, &mut scratch);
                        std::mem::swap(&mut state.profile, &mut scratch);
                    }
                }
                Kernel::Fast => {
                    run_block(
                        &self.pass,
                        &coefs,
                        self.options.skew,
                        self.options.block_passes,
                        threads,
                        &mut state.profile,
                        &mut scratch,
                    );
                }
            }
            state.passes_done += chunk.len();
            if state.passes_done.is_multiple_of(period) {
                renormalise(state, self.options.renormalise_bound);
            }
        }
        Ok(())
    }
}

/// Passes that may run between renormalisations: the per-pass growth of the
/// profile is bounded by g = 1 + |K_b| (1 + sum_i K_ci / min_w |D_i(i w)|)
/// (the largest |A(i w)| over frequency and speed), and the run may use at
/// most a quarter of the exponent range left above the renormalisation bound
/// (a factor 4 of margin for transients above the steady gain).
fn safe_chunk(model: &ModalModel, bound: f64) -> usize {
    let kc = model.contact_stiffness;
    let sum: f64 = model
        .modes
        .iter()
        .map(|m| {
            let z = m.damping_ratio;
            let w2 = m.angular_frequency().powi(2);
            let min_d = if z < std::f64::consts::FRAC_1_SQRT_2 {
                w2 * 2.0 * z * (1.0 - z * z).sqrt()
            } else {
                w2
            };
            m.force_gain(kc) / min_d
        })
        .sum();
    let ln_g = (model.wear_gain.abs() * (1.0 + sum)).ln_1p();
    let room = (f64::MAX.ln() - bound.ln()) / 4.0;
    ((room / ln_g).floor() as usize).clamp(1, 1024)
}

/// Rescales the profile by a power of two when max |z| leaves [1/bound, bound]
/// (exact; a zero profile is left alone).
fn renormalise(state: &mut SimulationState, bound: f64) {
    let max = max_abs(&state.profile);
    if max == 0.0 || !max.is_finite() || (max <= bound && max >= 1.0 / bound) {
        return;
    }
    let e = max.log2().round() as i32;
    let factor = 2f64.powi(-e);
    for z in &mut state.profile {
        *z *= factor;
    }
    state.log2_scale += e as i64;
}

/// max |z| (NaN-free input), in a vectorisable form.
fn max_abs(z: &[f64]) -> f64 {
    let mut acc = [0.0f64; W];
    let mut chunks = z.chunks_exact(W);
    for ch in &mut chunks {
        for l in 0..W {
            let a = ch[l].abs();
            acc[l] = if a > acc[l] { a } else { acc[l] };
        }
    }
    let tail = chunks
        .remainder()
        .iter()
        .fold(0.0f64, |m, v| m.max(v.abs()));
    acc.iter().fold(tail, |m, &v| m.max(v))
}

/// The result of [`simulate`].
#[derive(Debug, Clone, PartialEq)]
pub struct SimulationResult {
    /// Profile after the last pass, scaled by 2^-log2_scale, m.
    pub profile: Vec<f64>,
    /// e: the true profile is `profile * 2^e`.
    pub log2_scale: i64,
    /// ln of the scale factor (e ln 2).
    pub log_scale: f64,
    /// Passes run.
    pub passes: usize,
}

/// Simulates `speed_ratios.len()` passes of `model` over the profile `initial`
/// (z(x_j) at x_j = j dx, m), pass k at speed ratio `speed_ratios[k - 1]`.
pub fn simulate(
    model: &ModalModel,
    dx: f64,
    initial: &[f64],
    speed_ratios: &[f64],
    options: &SimulationOptions,
) -> Result<SimulationResult> {
    let mut state = SimulationState::initial(initial);
    simulate_observed(model, dx, &mut state, speed_ratios, options, &[], |_| {
        ControlFlow::Continue(())
    })?;
    Ok(SimulationResult {
        log_scale: state.log_scale(),
        profile: state.profile,
        log2_scale: state.log2_scale,
        passes: speed_ratios.len(),
    })
}

/// Continues `state` through the passes `speed_ratios[state.passes_done..]`,
/// calling `observer` with the state after every pass number listed in
/// `observe_after` (pass numbers counted from 1; 0 means the initial state)
/// and after the last pass. The observer may stop the run early by returning
/// `ControlFlow::Break` (the "stop after k passes" hook: the state is then a
/// valid checkpoint). Returns whether the run reached the end.
pub fn simulate_observed(
    model: &ModalModel,
    dx: f64,
    state: &mut SimulationState,
    speed_ratios: &[f64],
    options: &SimulationOptions,
    observe_after: &[usize],
    mut observer: impl FnMut(&SimulationState) -> ControlFlow<()>,
) -> Result<bool> {
    let sim = Simulator::new(model, dx, options.clone())?;
    if state.passes_done > speed_ratios.len() {
        return Err(Error::invalid(
            "passes_done",
            state.passes_done,
            "the state has run more passes than the sequence holds",
        ));
    }
    let mut stops: Vec<usize> = observe_after
        .iter()
        .copied()
        .filter(|&k| k >= state.passes_done && k <= speed_ratios.len())
        .collect();
    stops.push(speed_ratios.len());
    stops.sort_unstable();
    stops.dedup();
    for stop in stops {
        if stop > state.passes_done {
            let from = state.passes_done;
            sim.advance(state, &speed_ratios[from..stop])?;
        }
        if observer(state).is_break() {
            return Ok(state.passes_done == speed_ratios.len());
        }
    }
    Ok(true)
}

/// The largest spectral peak in a band after one pass (figs 4-6).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct BandPeak {
    /// Pass number (0: the initial profile).
    pub pass: usize,
    /// Frequency of the peak's bin at mean speed, Hz.
    pub frequency_hz: f64,
    /// Its wavelength, m.
    pub wavelength_m: f64,
    /// ln of the true peak amplitude (ln m), scale factor included.
    pub ln_amplitude: f64,
}

/// The height of the largest spectral peak in [f_low, f_high] (Hz at mean
/// speed) of the profile after every `every`-th pass, pass 0 included (the
/// paper's figs 4-6). One real FFT per observed pass (about 1 ms for 30,000
/// points), so 50 passes of the paper's track cost well under a second.
pub fn band_peak_history(
    model: &ModalModel,
    dx: f64,
    initial: &[f64],
    speed_ratios: &[f64],
    band: (f64, f64),
    every: usize,
) -> Result<Vec<BandPeak>> {
    if every == 0 {
        return Err(Error::invalid("every", 0, "must be >= 1"));
    }
    let mut analyser = SpectrumAnalyser::new(initial.len(), dx, model.mean_speed)?;
    let observe: Vec<usize> = (0..=speed_ratios.len()).step_by(every).collect();
    let mut out = Vec::with_capacity(observe.len());
    let mut failure = None;
    let mut state = SimulationState::initial(initial);
    simulate_observed(
        model,
        dx,
        &mut state,
        speed_ratios,
        &SimulationOptions::default(),
        &observe,
        |st| {
            if !st.passes_done.is_multiple_of(every) {
                return ControlFlow::Continue(());
            }
            match analyser.peak_in_band(&st.profile, band.0, band.1) {
                Ok(Some(p)) => {
                    out.push(BandPeak {
                        pass: st.passes_done,
                        frequency_hz: p.frequency_hz,
                        wavelength_m: p.wavelength_m,
                        ln_amplitude: p.amplitude.ln() + st.log_scale(),
                    });
                    ControlFlow::Continue(())
                }
                Ok(None) => {
                    failure = Some(Error::invalid(
                        "band",
                        format!("{},{}", band.0, band.1),
                        "no DFT bin of this grid lies in the band",
                    ));
                    ControlFlow::Break(())
                }
                Err(e) => {
                    failure = Some(e);
                    ControlFlow::Break(())
                }
            }
        },
    )?;
    match failure {
        Some(e) => Err(e),
        None => Ok(out),
    }
}

/// One fitted growth rate of [`monte_carlo`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GrowthSample {
    /// Fitted slope of ln|Z_k(f)| against model pass number k (per model pass).
    pub log_growth_per_pass: f64,
    /// The same per real pass: divided by the model's wear acceleration F.
    pub log_growth_per_real_pass: f64,
}

/// What [`monte_carlo`] runs and fits.
#[derive(Debug, Clone, PartialEq)]
pub struct MonteCarloSpec {
    /// Passes per sequence (model passes).
    pub passes: usize,
    /// Number of independent speed sequences.
    pub sequences: usize,
    /// Seed; sequence s draws from `ChaCha8Rng::seed_from_u64(seed)` on stream s.
    pub seed: u64,
    /// The fixed frequency at mean speed where ln amplitude is fitted (Hz),
    /// normally the theory's growth peak.
    pub frequency_hz: f64,
    /// First pass number included in the fit (0 includes the initial profile).
    pub fit_from_pass: usize,
    /// Passes between the observations fitted (1: every pass). Observing
    /// every 8th or 16th pass lets the wavefront kernel fill its SIMD lanes;
    /// the last pass is always observed.
    pub observe_every: usize,
}

/// The speed ratios of Monte Carlo sequence `index`: `passes` draws of `dist`
/// from `ChaCha8Rng::seed_from_u64(seed)` with `set_stream(index)`.
pub fn sequence_speeds(dist: &SpeedDistribution, seed: u64, index: u64, passes: usize) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(index);
    dist.sample_n(&mut rng, passes)
}

/// The Monte Carlo of fig 7: `spec.sequences` independent speed sequences
/// (each its own ChaCha8 stream), each simulated for `spec.passes` passes
/// from `initial`, with the growth rate fitted as the least-squares slope of
/// ln|Z_k(f)| against pass number k at the fixed frequency `spec.frequency_hz`.
/// Runs sequences in parallel (rayon); the result, in sequence order, is the
/// same for any number of threads (no floating-point reduction across threads).
pub fn monte_carlo(
    model: &ModalModel,
    dx: f64,
    initial: &[f64],
    dist: &SpeedDistribution,
    spec: &MonteCarloSpec,
) -> Result<Vec<GrowthSample>> {
    dist.validate()?;
    if spec.passes < spec.fit_from_pass + 2 {
        return Err(Error::invalid(
            "passes",
            spec.passes,
            "need at least two passes after fit_from_pass to fit a slope",
        ));
    }
    let probe = SingleFrequency::new(initial.len(), dx, model.mean_speed, spec.frequency_hz)?;
    let factor = model.wear_acceleration;
    if spec.observe_every == 0 {
        return Err(Error::invalid("observe_every", 0, "must be >= 1"));
    }
    // `observe_every` passes between observations run as one wavefront
    // block (same bits as the reference); sequences run in parallel.
    let options = SimulationOptions {
        block_passes: spec.observe_every.min(32),
        threads: 1,
        ..SimulationOptions::default()
    };
    let mut observe: Vec<usize> = (spec.fit_from_pass..=spec.passes)
        .step_by(spec.observe_every)
        .collect();
    if observe.last() != Some(&spec.passes) {
        observe.push(spec.passes);
    }
    if observe.len() < 2 {
        return Err(Error::invalid(
            "observe_every",
            spec.observe_every,
            "leaves fewer than two observations to fit a slope",
        ));
    }
    (0..spec.sequences as u64)
        .into_par_iter()
        .map(|s| {
            let speeds = sequence_speeds(dist, spec.seed, s, spec.passes);
            let mut state = SimulationState::initial(initial);
            let mut logs = Vec::with_capacity(observe.len());
            simulate_observed(model, dx, &mut state, &speeds, &options, &observe, |st| {
                logs.push(probe.log_amplitude(&st.profile) + st.log_scale());
                ControlFlow::Continue(())
            })?;
            let passes: Vec<f64> = observe.iter().map(|&k| k as f64).collect();
            let slope = fit_growth_rate(&passes, &logs)?;
            Ok(GrowthSample {
                log_growth_per_pass: slope,
                log_growth_per_real_pass: slope / factor,
            })
        })
        .collect()
}

/// The accelerated-wear shortcut K_b -> F K_b, n -> n / F passes, and its error.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct AccelerationError {
    /// The factor F.
    pub factor: f64,
    /// Real passes n.
    pub real_passes: f64,
    /// Frequency at mean speed of the constant-speed growth peak of the real
    /// model, Hz (where both gains are evaluated).
    pub peak_frequency_hz: f64,
    /// ln g(K_b): ln|A(i w*; 1)| per real pass at the peak.
    pub log_gain_real: f64,
    /// ln g(F K_b): per accelerated pass at the same frequency.
    pub log_gain_accelerated: f64,
    /// The exact error of the shortcut in ln amplitude:
    /// n [ln g(K_b) - ln g(F K_b) / F] (positive: the shortcut under-predicts).
    pub exact_error_ln: f64,
    /// The same as a percentage of amplitude, 100 (e^err - 1).
    pub exact_error_percent: f64,
    /// The paper's eq (36) estimate, 100 (n / 2)(F - 1) G_r^2 (%), G_r = g(K_b) - 1.
    pub eq36_estimate_percent: f64,
    /// F K_b / (4 zeta_min): must be << 1 for the shortcut (refused above 0.1).
    pub sharpness_ratio: f64,
}

/// The frequency (rad/s at mean speed) maximising ln|A(i w; 1)| and that
/// maximum: a scan around each mode's resonance at a fraction of its
/// half-power bandwidth, then golden-section refinement.
pub fn constant_speed_peak(model: &ModalModel) -> (f64, f64) {
    let tf = crate::pass::PassTransfer::new(model);
    let f = |w: f64| tf.log_gain(w, 1.0);
    let mut best = (0.0, f64::NEG_INFINITY);
    for m in &model.modes {
        let w0 = m.angular_frequency();
        let bw = (m.damping_ratio * w0).max(1e-6 * w0);
        let (lo, hi) = ((w0 - 50.0 * bw).max(1e-3 * w0), w0 + 50.0 * bw);
        let steps = 4000;
        for k in 0..=steps {
            let w = lo + (hi - lo) * k as f64 / steps as f64;
            let v = f(w);
            if v > best.1 {
                best = (w, v);
            }
        }
    }
    let dw = best.0 * 1e-3;
    let (mut a, mut b) = (best.0 - dw, best.0 + dw);
    let g = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..100 {
        let c = b - g * (b - a);
        let d = a + g * (b - a);
        if f(c) > f(d) {
            b = d;
        } else {
            a = c;
        }
    }
    let w = 0.5 * (a + b);
    let v = f(w);
    if v > best.1 { (w, v) } else { best }
}

/// The error of the accelerated-wear shortcut for `real_passes` passes of the
/// real model `model` with factor F (see [`AccelerationError`]). Refuses (an
/// [`Error::Accuracy`]) an F with F K_b / (4 zeta_min) > 0.1: the shortcut
/// then distorts the resonance it is meant to reproduce.
pub fn acceleration_error(
    model: &ModalModel,
    factor: f64,
    real_passes: f64,
) -> Result<AccelerationError> {
    let accel = model.accelerated(factor)?;
    let zeta_min = model.min_damping_ratio();
    let ratio = factor * model.wear_gain.abs() / (4.0 * zeta_min);
    if ratio > 0.1 {
        return Err(Error::Accuracy {
            reason: format!(
                "acceleration F = {factor}: F K_b / (4 zeta_min) = {ratio:.3} is not << 1 \
                 (must be <= 0.1); use a smaller F"
            ),
        });
    }
    let (w, ln_real) = constant_speed_peak(model);
    let ln_acc = crate::pass::PassTransfer::new(&accel).log_gain(w, 1.0);
    let err = real_passes * (ln_real - ln_acc / factor);
    let gr = ln_real.exp_m1();
    Ok(AccelerationError {
        factor,
        real_passes,
        peak_frequency_hz: w / std::f64::consts::TAU,
        log_gain_real: ln_real,
        log_gain_accelerated: ln_acc,
        exact_error_ln: err,
        exact_error_percent: 100.0 * err.exp_m1(),
        eq36_estimate_percent: 100.0 * real_passes / 2.0 * (factor - 1.0) * gr * gr,
        sharpness_ratio: ratio,
    })
}

// ---------------------------------------------------------------------------
// The wavefront kernel.

/// The largest wavefront sub-block (four SIMD chunks of 8 lanes).
const SUB_BLOCK: usize = 4 * W;
/// Steps per pipeline segment between progress hand-offs.
const SEGMENT: usize = 1024;

/// Runs the passes `coefs` (in order) on `profile` (the result is left in
/// `profile`; `scratch` is a buffer of the same length). Uses the SIMD
/// wavefront where available, pipelined over two threads when `threads >= 2`,
/// and the reference otherwise. Same bits in every case.
fn run_block(
    pass: &TimeDomainPass,
    coefs: &[PassCoefficients],
    skew: usize,
    sub_block: usize,
    threads: usize,
    profile: &mut Vec<f64>,
    scratch: &mut Vec<f64>,
) {
    let m = pass.mode_count();
    if m > 4 || simd_level() == SimdLevel::None {
        for c in coefs {
            pass.run_pass_with(c, profile, scratch);
            std::mem::swap(profile, scratch);
        }
        return;
    }
    let blocks: Vec<&[PassCoefficients]> = coefs.chunks(sub_block.clamp(1, SUB_BLOCK)).collect();
    let n = profile.len();
    if threads >= 2 && blocks.len() >= 2 {
        pipelined(pass, &blocks, skew, profile, scratch);
    } else {
        for b in &blocks {
            let mut wf = make_wavefront(pass, b, skew, n);
            let t_end = wf.t_end();
            wf.run(0, t_end, profile, scratch);
            std::mem::swap(profile, scratch);
        }
    }
}

/// A raw buffer pointer handed to the pipeline's threads.
#[derive(Clone, Copy)]
struct SharedBuf(*mut f64);
// SAFETY: the pipeline's progress counters order every access (see `pipelined`).
unsafe impl Send for SharedBuf {}
unsafe impl Sync for SharedBuf {}

/// Two threads: even sub-blocks on one, odd on the other. Sub-block k reads
/// buffer k % 2 and writes buffer (k + 1) % 2 in segments of steps, publishing
/// how many output points it has written (Release); sub-block k + 1 waits
/// (Acquire) until the points its next segment reads are published. Sub-block
/// k writes point j only after sub-block k - 1 has published j, i.e. after
/// k - 1 has read its input past j, so no point is read and written at once.
fn pipelined(
    pass: &TimeDomainPass,
    blocks: &[&[PassCoefficients]],
    skew: usize,
    profile: &mut Vec<f64>,
    scratch: &mut Vec<f64>,
) {
    use std::sync::atomic::{AtomicUsize, Ordering};
    let n = profile.len();
    let bufs = [
        SharedBuf(profile.as_mut_ptr()),
        SharedBuf(scratch.as_mut_ptr()),
    ];
    let progress: Vec<AtomicUsize> = blocks.iter().map(|_| AtomicUsize::new(0)).collect();
    let worker = |parity: usize| {
        for k in (parity..blocks.len()).step_by(2) {
            let mut wf = make_wavefront(pass, blocks[k], skew, n);
            let (t_end, lag) = (wf.t_end(), wf.lag());
            let (src, dst) = (bufs[k % 2], bufs[(k + 1) % 2]);
            let mut t = 0;
            while t < t_end {
                let t1 = (t + SEGMENT).min(t_end);
                let need = t1.min(n);
                if k > 0 {
                    let mut spins = 0u32;
                    while progress[k - 1].load(Ordering::Acquire) < need {
                        spins += 1;
                        if spins < 128 {
                            std::hint::spin_loop();
                        } else {
                            std::thread::yield_now();
                        }
                    }
                }
                let (i0, i1) = (t.min(n), need);
                let (o0, o1) = (t.saturating_sub(lag).min(n), t1.saturating_sub(lag).min(n));
                // SAFETY: [i0, i1) of `src` is published by sub-block k - 1 (or
                // is the initial profile) and is written by nobody now: the only
                // writer of `src`, sub-block k + 1, writes below our published
                // count o0 <= i0. [o0, o1) of `dst` is read by nobody now:
                // sub-block k - 1, its other user, reads at or above need >= o1.
                let (input, output) = unsafe {
                    (
                        std::slice::from_raw_parts(src.0.add(i0), i1 - i0),
                        std::slice::from_raw_parts_mut(dst.0.add(o0), o1 - o0),
                    )
                };
                wf.run(t, t1, input, output);
                progress[k].store(o1, Ordering::Release);
                t = t1;
            }
        }
    };
    std::thread::scope(|s| {
        let h = s.spawn(|| worker(1));
        worker(0);
        h.join().expect("pipeline thread panicked");
    });
    if blocks.len() % 2 == 1 {
        std::mem::swap(profile, scratch);
    }
}

/// A resumable wavefront over one sub-block.
trait WavefrontRun: Send {
    /// Steps in all: N + d (P - 1).
    fn t_end(&self) -> usize;
    /// d (P - 1): step t writes output point t - lag.
    fn lag(&self) -> usize;
    /// Runs steps [t0, t1): `input` holds the block input at points
    /// [min(t0, N), min(t1, N)), `output` receives points
    /// [t0 - lag, t1 - lag) clipped to [0, N).
    fn run(&mut self, t0: usize, t1: usize, input: &[f64], output: &mut [f64]);
}

fn make_wavefront(
    pass: &TimeDomainPass,
    coefs: &[PassCoefficients],
    skew: usize,
    n: usize,
) -> Box<dyn WavefrontRun> {
    fn mk<const M: usize, const C: usize>(
        pass: &TimeDomainPass,
        coefs: &[PassCoefficients],
        skew: usize,
        n: usize,
    ) -> Box<dyn WavefrontRun> {
        Box::new(Wavefront::<M, C>::new(pass, coefs, skew, n))
    }
    match (pass.mode_count(), coefs.len().div_ceil(W)) {
        (1, 1) => mk::<1, 1>(pass, coefs, skew, n),
        (1, 2) => mk::<1, 2>(pass, coefs, skew, n),
        (1, _) => mk::<1, 4>(pass, coefs, skew, n),
        (2, 1) => mk::<2, 1>(pass, coefs, skew, n),
        (2, 2) => mk::<2, 2>(pass, coefs, skew, n),
        (2, _) => mk::<2, 4>(pass, coefs, skew, n),
        (3, 1) => mk::<3, 1>(pass, coefs, skew, n),
        (3, 2) => mk::<3, 2>(pass, coefs, skew, n),
        (3, _) => mk::<3, 4>(pass, coefs, skew, n),
        (4, 1) => mk::<4, 1>(pass, coefs, skew, n),
        (4, 2) => mk::<4, 2>(pass, coefs, skew, n),
        (4, _) => mk::<4, 4>(pass, coefs, skew, n),
        _ => unreachable!("at most 4 modes and 32 passes per sub-block"),
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum SimdLevel {
    None,
    #[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
    Avx2,
    #[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
    Avx512,
}

/// The SIMD level of this CPU, detected once. The environment variable
/// `CORRUGATION_SIMD` = `avx2` or `none` lowers it (to test those paths on a
/// machine with AVX-512); it never raises it.
fn simd_level() -> SimdLevel {
    static LEVEL: std::sync::OnceLock<SimdLevel> = std::sync::OnceLock::new();
    *LEVEL.get_or_init(|| {
        let detected = detect_simd();
        match std::env::var("CORRUGATION_SIMD").as_deref() {
            Ok("none") => SimdLevel::None,
            Ok("avx2") if detected != SimdLevel::None => SimdLevel::Avx2,
            _ => detected,
        }
    })
}

fn detect_simd() -> SimdLevel {
    #[cfg(target_arch = "x86_64")]
    {
        if std::is_x86_feature_detected!("avx512f") && std::is_x86_feature_detected!("fma") {
            return SimdLevel::Avx512;
        }
        if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
            return SimdLevel::Avx2;
        }
    }
    SimdLevel::None
}

/// The SIMD path the fast kernel takes on this machine: "avx512", "avx2" or
/// "none" (the reference).
pub fn simd_path() -> &'static str {
    match simd_level() {
        SimdLevel::Avx512 => "avx512",
        SimdLevel::Avx2 => "avx2",
        SimdLevel::None => "none",
    }
}

/// One ring row: the outputs of all lanes at one step, cache-line aligned so
/// that every chunk is read back by the same aligned load that stored it.
#[derive(Clone, Copy)]
#[repr(C, align(64))]
struct Row([f64; 4 * W]);

/// The wavefront over a sub-block of `active` (<= 8 C) passes with skew d: at
/// step t lane p is at grid point j = t - d p, reading lane p - 1's output of
/// step t - d (the same j) from a ring of rows; lane 0 reads the block input.
/// Coefficients are lane-major: for chunk c, mode i, entry k (phi00, phi01,
/// phi10, phi11, bp0, bp1, bc0, bc1), the 8 lanes.
struct Wavefront<const M: usize, const C: usize> {
    coef: [[[Lanes; 8]; M]; C],
    weights: [f64; M],
    kb: f64,
    d: usize,
    last: usize,
    n: usize,
    ring: [Row; RING],
    state: [[[Lanes; 2]; M]; C],
    /// Lane 0's input at the previous step.
    z0_prev: f64,
}

impl<const M: usize, const C: usize> Wavefront<M, C> {
    fn new(pass: &TimeDomainPass, coefs: &[PassCoefficients], skew: usize, n: usize) -> Self {
        debug_assert!(C <= 4 && !coefs.is_empty() && coefs.len() <= C * W);
        let mut coef = [[[[0.0; W]; 8]; M]; C];
        for p in 0..C * W {
            // Padded lanes copy the last pass (finite, stable; never output).
            let pc = &coefs[p.min(coefs.len() - 1)];
            let (c, l) = (p / W, p % W);
            for (i, step) in pc.modes.iter().enumerate() {
                let vals = [
                    step.phi[0][0],
                    step.phi[0][1],
                    step.phi[1][0],
                    step.phi[1][1],
                    step.b_prev[0],
                    step.b_prev[1],
                    step.b_cur[0],
                    step.b_cur[1],
                ];
                for (k, v) in vals.into_iter().enumerate() {
                    coef[c][i][k][l] = v;
                }
            }
        }
        let mut weights = [0.0; M];
        weights.copy_from_slice(&pass.output_weights());
        Wavefront {
            coef,
            weights,
            kb: pass.wear_gain(),
            d: skew,
            last: coefs.len() - 1,
            n,
            ring: [Row([0.0; 4 * W]); RING],
            state: [[[[0.0; W]; 2]; M]; C],
            z0_prev: 0.0,
        }
    }

    /// The loop over steps (see [`WavefrontRun::run`]). The state and the
    /// ring live in locals during the loop so that the state stays in
    /// registers.
    #[inline(always)]
    fn run_steps(&mut self, t0: usize, t1: usize, input: &[f64], output: &mut [f64]) {
        let (n, d, lag, last) = (self.n, self.d, self.d * self.last, self.last);
        let i0 = t0.min(n);
        let o0 = t0.saturating_sub(lag).min(n);
        // Until every lane has passed j = 1, lanes at j <= 0 are held at rest.
        let ramp_end = d * (C * W - 1) + 1;
        let mut state = self.state;
        let mut ring = self.ring;
        let mut z0_prev = self.z0_prev;
        let (coef, weights, kb) = (&self.coef, &self.weights, self.kb);
        let mut t = t0;
        while t < t1 {
            let z0 = if t < n { input[t - i0] } else { 0.0 };
            if t < ramp_end {
                step::<M, C, true>(coef, weights, kb, &mut ring, &mut state, t, d, z0, z0_prev);
            } else {
                step::<M, C, false>(coef, weights, kb, &mut ring, &mut state, t, d, z0, z0_prev);
            }
            z0_prev = z0;
            if t >= lag {
                output[t - lag - o0] = ring[t & (RING - 1)].0[last];
            }
            t += 1;
        }
        self.state = state;
        self.ring = ring;
        self.z0_prev = z0_prev;
    }
}

/// One wavefront step. Lane l's inputs are lane l - 1's outputs of steps
/// t - d (the current point) and t - d - 1 (the previous one), read from the
/// ring by aligned loads and shifted by one lane; lane 0 of chunk 0 reads the
/// block input z0 (and z0_prev).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn step<const M: usize, const C: usize, const RAMP: bool>(
    coef: &[[[Lanes; 8]; M]; C],
    weights: &[f64; M],
    kb: f64,
    ring: &mut [Row; RING],
    state: &mut [[[Lanes; 2]; M]; C],
    t: usize,
    d: usize,
    z0: f64,
    z0_prev: f64,
) {
    let rd = (t + RING - d) & (RING - 1);
    let rp = (t + RING - d - 1) & (RING - 1);
    let wr = t & (RING - 1);
    for c in 0..C {
        let shifted = |row: &Row, lane0: f64| -> Lanes {
            let mut src = [0.0; W];
            src.copy_from_slice(&row.0[c * W..c * W + W]);
            let carry = if c == 0 { lane0 } else { row.0[c * W - 1] };
            std::array::from_fn(|l| if l == 0 { carry } else { src[l - 1] })
        };
        let uc = shifted(&ring[rd], z0);
        let up = shifted(&ring[rp], z0_prev);
        let mut s = uc;
        for i in 0..M {
            let k = &coef[c][i];
            let [y, v] = &mut state[c][i];
            for l in 0..W {
                let yn = k[0][l].mul_add(
                    y[l],
                    k[1][l].mul_add(v[l], k[4][l].mul_add(up[l], k[6][l] * uc[l])),
                );
                let vn = k[2][l].mul_add(
                    y[l],
                    k[3][l].mul_add(v[l], k[5][l].mul_add(up[l], k[7][l] * uc[l])),
                );
                let (yn, vn) = if RAMP && (t as isize - (d * (c * W + l)) as isize) < 1 {
                    (0.0, 0.0)
                } else {
                    (yn, vn)
                };
                y[l] = yn;
                v[l] = vn;
                s[l] = weights[i].mul_add(yn, s[l]);
            }
        }
        let row = &mut ring[wr].0[c * W..c * W + W];
        for l in 0..W {
            row[l] = kb.mul_add(s[l], uc[l]);
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx2,fma")]
fn run_avx512<const M: usize, const C: usize>(
    wf: &mut Wavefront<M, C>,
    t0: usize,
    t1: usize,
    input: &[f64],
    output: &mut [f64],
) {
    wf.run_steps(t0, t1, input, output)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn run_avx2<const M: usize, const C: usize>(
    wf: &mut Wavefront<M, C>,
    t0: usize,
    t1: usize,
    input: &[f64],
    output: &mut [f64],
) {
    wf.run_steps(t0, t1, input, output)
}

impl<const M: usize, const C: usize> WavefrontRun for Wavefront<M, C> {
    fn t_end(&self) -> usize {
        self.n + self.d * self.last
    }

    fn lag(&self) -> usize {
        self.d * self.last
    }

    fn run(&mut self, t0: usize, t1: usize, input: &[f64], output: &mut [f64]) {
        match simd_level() {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: the CPU supports avx512f and fma (checked at run time).
            SimdLevel::Avx512 => unsafe { run_avx512(self, t0, t1, input, output) },
            #[cfg(target_arch = "x86_64")]
            // SAFETY: the CPU supports avx2 and fma (checked at run time).
            SimdLevel::Avx2 => unsafe { run_avx2(self, t0, t1, input, output) },
            _ => self.run_steps(t0, t1, input, output),
        }
    }
}
