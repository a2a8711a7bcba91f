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
//! AVX2 + FMA, chosen at run time). It performs exactly the operations of the
//! one-pass reference ([`crate::pass::time_domain::TimeDomainPass::run_pass`])
//! in the same order, so both give identical bits (tested).

use std::ops::ControlFlow;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use crate::error::{Error, Result};
use crate::modal::ModalModel;
use crate::pass::time_domain::{PassCoefficients, TimeDomainPass};
use crate::spectrum::{SingleFrequency, fit_growth_rate};
use crate::speed::SpeedDistribution;

/// SIMD chunk width in f64 lanes.
const W: usize = 8;
type Lanes = [f64; W];
/// Ring rows kept for the skew (a power of two > the largest skew).
const RING: usize = 8;
/// The largest skew d accepted.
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
    /// Passes per wavefront block (rounded up to a multiple of 8 lanes; 8, 16
    /// or 32 are compiled).
    pub block_passes: usize,
    /// Skew d of the wavefront, grid points between consecutive passes (1..=6).
    pub skew: usize,
    /// Renormalise when max |profile| leaves [1 / bound, bound].
    pub renormalise_bound: f64,
}

impl Default for SimulationOptions {
    fn default() -> Self {
        SimulationOptions {
            kernel: Kernel::Fast,
            block_passes: 16,
            skew: 3,
            renormalise_bound: 2f64.powi(256),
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
        Ok(Simulator { pass, options })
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
        let block = match self.options.kernel {
            Kernel::Fast => self.options.block_passes,
            Kernel::Reference => 1,
        };
        for chunk in speed_ratios.chunks(block) {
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
                        &state.profile,
                        &mut scratch,
                    );
                    std::mem::swap(&mut state.profile, &mut scratch);
                }
            }
            state.passes_done += chunk.len();
            renormalise(state, self.options.renormalise_bound);
        }
        Ok(())
    }
}

/// Rescales the profile by a power of two when max |z| leaves [1/bound, bound]
/// (exact; a zero profile is left alone).
fn renormalise(state: &mut SimulationState, bound: f64) {
    let max = state.profile.iter().fold(0.0f64, |m, z| m.max(z.abs()));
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
    let options = SimulationOptions {
        kernel: Kernel::Reference,
        ..SimulationOptions::default()
    };
    let observe: Vec<usize> = (spec.fit_from_pass..=spec.passes).collect();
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

// ---------------------------------------------------------------------------
// The wavefront kernel.

/// Runs the passes `coefs` (in order) on `input` into `output`, using the
/// SIMD wavefront where available and the reference otherwise. Same bits
/// either way.
fn run_block(
    pass: &TimeDomainPass,
    coefs: &[PassCoefficients],
    skew: usize,
    input: &[f64],
    output: &mut [f64],
) {
    let m = pass.mode_count();
    let n = coefs.len();
    let fast = n >= 2 && m <= 4 && simd_level() != SimdLevel::None;
    if !fast {
        let mut a = input.to_vec();
        for c in coefs {
            pass.run_pass_with(c, &a, output);
            a.copy_from_slice(output);
        }
        return;
    }
    match (m, n.div_ceil(W)) {
        (1, 1) => dispatch::<1, 1>(pass, coefs, skew, input, output),
        (1, 2) => dispatch::<1, 2>(pass, coefs, skew, input, output),
        (1, _) => dispatch_chunked::<1>(pass, coefs, skew, input, output),
        (2, 1) => dispatch::<2, 1>(pass, coefs, skew, input, output),
        (2, 2) => dispatch::<2, 2>(pass, coefs, skew, input, output),
        (2, _) => dispatch_chunked::<2>(pass, coefs, skew, input, output),
        (3, 1) => dispatch::<3, 1>(pass, coefs, skew, input, output),
        (3, 2) => dispatch::<3, 2>(pass, coefs, skew, input, output),
        (3, _) => dispatch_chunked::<3>(pass, coefs, skew, input, output),
        (4, 1) => dispatch::<4, 1>(pass, coefs, skew, input, output),
        (4, 2) => dispatch::<4, 2>(pass, coefs, skew, input, output),
        (4, _) => dispatch_chunked::<4>(pass, coefs, skew, input, output),
        _ => unreachable!("m <= 4 checked above"),
    }
}

/// Blocks of more than 16 passes: consecutive sub-blocks of 16 (C = 2).
fn dispatch_chunked<const M: usize>(
    pass: &TimeDomainPass,
    coefs: &[PassCoefficients],
    skew: usize,
    input: &[f64],
    output: &mut [f64],
) {
    let mut a = input.to_vec();
    for sub in coefs.chunks(2 * W) {
        if sub.len() > W {
            dispatch::<M, 2>(pass, sub, skew, &a, output);
        } else if sub.len() >= 2 {
            dispatch::<M, 1>(pass, sub, skew, &a, output);
        } else {
            pass.run_pass_with(&sub[0], &a, output);
        }
        a.copy_from_slice(output);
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

fn simd_level() -> SimdLevel {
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

/// Lane-major coefficients of one block: for chunk c, mode i, entry k
/// (phi00, phi01, phi10, phi11, bp0, bp1, bc0, bc1), the 8 lanes.
struct BlockCoefs<const M: usize, const C: usize> {
    coef: [[[Lanes; 8]; M]; C],
    weights: [f64; M],
}

impl<const M: usize, const C: usize> BlockCoefs<M, C> {
    fn new(pass: &TimeDomainPass, coefs: &[PassCoefficients]) -> Self {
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
        BlockCoefs { coef, weights }
    }
}

fn dispatch<const M: usize, const C: usize>(
    pass: &TimeDomainPass,
    coefs: &[PassCoefficients],
    skew: usize,
    input: &[f64],
    output: &mut [f64],
) {
    let bc = BlockCoefs::<M, C>::new(pass, coefs);
    let kb = pass.wear_gain();
    let active = coefs.len();
    match simd_level() {
        #[cfg(target_arch = "x86_64")]
        SimdLevel::Avx512 => {
            // SAFETY: the CPU supports avx512f and fma (checked at run time).
            unsafe { wavefront_avx512::<M, C>(&bc, kb, active, skew, input, output) }
        }
        #[cfg(target_arch = "x86_64")]
        SimdLevel::Avx2 => {
            // SAFETY: the CPU supports avx2 and fma (checked at run time).
            unsafe { wavefront_avx2::<M, C>(&bc, kb, active, skew, input, output) }
        }
        _ => wavefront::<M, C>(&bc, kb, active, skew, input, output),
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx2,fma")]
fn wavefront_avx512<const M: usize, const C: usize>(
    bc: &BlockCoefs<M, C>,
    kb: f64,
    active: usize,
    skew: usize,
    input: &[f64],
    output: &mut [f64],
) {
    wavefront::<M, C>(bc, kb, active, skew, input, output)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn wavefront_avx2<const M: usize, const C: usize>(
    bc: &BlockCoefs<M, C>,
    kb: f64,
    active: usize,
    skew: usize,
    input: &[f64],
    output: &mut [f64],
) {
    wavefront::<M, C>(bc, kb, active, skew, input, output)
}

/// The wavefront over a block of `active` (<= 8 C) passes with skew d: at step
/// t lane p is at grid point j = t - d p, reading lane p - 1's output of step
/// t - d (the same j) from a ring of rows. Row layout: index 7 holds the
/// block's input for lane 0, indices 8.. the lanes' outputs.
#[inline(always)]
fn wavefront<const M: usize, const C: usize>(
    bc: &BlockCoefs<M, C>,
    kb: f64,
    active: usize,
    skew: usize,
    input: &[f64],
    output: &mut [f64],
) {
    let n = input.len();
    let d = skew;
    debug_assert!(d >= 1 && d <= MAX_SKEW && active >= 1 && active <= C * W);
    let lanes = C * W;
    let mut ring = [[0.0f64; 8 + 4 * W]; RING];
    debug_assert!(lanes <= 4 * W);
    let mut state = [[[[0.0f64; W]; 2]; M]; C];
    let mut prev = [[0.0f64; W]; C];
    for t in 0..d {
        ring[(t + RING - d) % RING][7] = input.get(t).copied().unwrap_or(0.0);
    }
    let last = active - 1;
    let t_end = n + d * last;
    // Until every lane has passed j = 1, lanes at j <= 0 are held at rest.
    let ramp_end = (d * (lanes - 1) + 1).min(t_end);
    for t in 0..ramp_end {
        step::<M, C, true>(bc, kb, &mut ring, &mut state, &mut prev, t, d);
        finish_step(&mut ring, input, output, t, d, last);
    }
    for t in ramp_end..t_end {
        step::<M, C, false>(bc, kb, &mut ring, &mut state, &mut prev, t, d);
        finish_step(&mut ring, input, output, t, d, last);
    }
}

#[inline(always)]
fn finish_step(
    ring: &mut [[f64; 8 + 4 * W]; RING],
    input: &[f64],
    output: &mut [f64],
    t: usize,
    d: usize,
    last: usize,
) {
    let wr = t & (RING - 1);
    ring[wr][7] = input.get(t + d).copied().unwrap_or(0.0);
    if t >= d * last {
        output[t - d * last] = ring[wr][8 + last];
    }
}

#[inline(always)]
fn step<const M: usize, const C: usize, const RAMP: bool>(
    bc: &BlockCoefs<M, C>,
    kb: f64,
    ring: &mut [[f64; 8 + 4 * W]; RING],
    state: &mut [[[Lanes; 2]; M]; C],
    prev: &mut [Lanes; C],
    t: usize,
    d: usize,
) {
    let rd = (t + RING - d) & (RING - 1);
    let wr = t & (RING - 1);
    for c in 0..C {
        let mut uc = [0.0; W];
        uc.copy_from_slice(&ring[rd][7 + c * W..7 + c * W + W]);
        let up = prev[c];
        let mut s = uc;
        for i in 0..M {
            let k = &bc.coef[c][i];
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
                s[l] = bc.weights[i].mul_add(yn, s[l]);
            }
        }
        let row = &mut ring[wr][8 + c * W..8 + c * W + W];
        for l in 0..W {
            row[l] = kb.mul_add(s[l], uc[l]);
        }
        prev[c] = uc;
    }
}
