//! The time-domain multi-pass simulation (the paper's "numerical straight
//! track simulation", figs 2-7): the profile leaving pass k is the input of
//! pass k + 1, each pass at its own speed ratio a_k:
//!
//! ```text
//! y_i'' + 2 zeta_i w_i y_i' + w_i^2 y_i = (k_c / m_i)(p_i - 1) z_{k-1}(x)     eq (1)
//! z_k(x) = z_{k-1}(x) + K_b [ z_{k-1}(x) + sum_i (1 - p_i) y_i(x) ]             eq (4)
//! ```
//!
//! with the profile z on the grid x_j = j dx (m), the modal deflections y_i
//! (m) in the wheel's time x / (a_k V), and the wear gain K_b per pass
//! (dimensionless); see [`crate::pass::time_domain`] for the exact per-pass
//! discretisation.
//!
//! This file is the user API: [`SimulationOptions`], [`SimulationState`],
//! [`Simulator`], [`simulate`] and [`simulate_observed`]. Beside it:
//!
//! * `scale.rs`: the state carries the profile scaled by 2^-e and the
//!   integer e ([`SimulationState::log2_scale`]), renormalised by exact
//!   powers of two, so growth past what a double holds (ln 50,000-pass
//!   growth ~ 745 > 709) is simulated with the same bits.
//! * `pipeline.rs`: the fast kernel's wavefront across passes: a block of P
//!   passes runs at once in a skewed order (pass p of the block at grid
//!   point j = t - d p at step t), P recursions side by side in SIMD lanes;
//!   with two threads ([`SimulationOptions::threads`]) consecutive blocks
//!   are pipelined along the track.
//! * `kernel.rs`: the wavefront step, compiled per instruction set and chosen
//!   explicitly by [`SimulationOptions::simd`] ([`Simd`]).
//! * `checkpoint.rs`: [`Checkpoint`], the state with the [`Fingerprint`] of
//!   its inputs, saved and loaded atomically, so any front end can resume.
//! * `request.rs`: [`SimulationRequest`] and its executor ([`run`],
//!   [`PreparedSimulation::run`]): a whole run of `simulate` (acceleration,
//!   band peaks, snapshots, checkpoint cadence, cancellation) for any front
//!   end, which observes it through a [`SimulationObserver`].
//! * `engine.rs`: [`PassEngine`], the one abstraction of the passes under
//!   the executor: the [`Simulator`] of eq (1) + eq (4) and the
//!   [`MovingEngine`] of the wheels rolling over the track's supports.
//! * `analysis.rs`: the band-peak history of figs 4-6 and the Monte Carlo of
//!   fig 7.
//!
//! The fast kernel performs exactly the operations of the one-pass reference
//! ([`crate::pass::time_domain::TimeDomainPass::run_pass`]) in the same
//! order, so both give identical bits for any block size, skew, thread count
//! and instruction set (tested).

use std::ops::ControlFlow;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use crate::error::{Error, Result};
use crate::modal::ModalModel;
use crate::pass::filter::ContactFilter;
use crate::pass::time_domain::TimeDomainPass;
use crate::sections::Section;

mod analysis;
mod bay_map;
mod checkpoint;
mod engine;
mod filtered;
mod kernel;
mod pipeline;
mod request;
pub mod run_flags;
mod scale;

pub use analysis::{
    BandPeak, GrowthSample, MonteCarloSpec, band_peak_history, monte_carlo, sequence_speeds,
};
pub use bay_map::{BAY_BINS, BayCell, bay_map_wavelengths};
pub use checkpoint::{Checkpoint, CheckpointError, Fingerprint};
pub use engine::{LastPass, MOVING_MAX_HZ, MovingEngine, MovingModel, PassEngine, moving_band};
pub use kernel::{MAX_SKEW, Simd};
pub use request::{
    AccelerationSummary, Ending, MovingSummary, OBSERVE_MODE_STEPS, PassModel, PeakBand,
    PreparedSimulation, SimulationError, SimulationObserver, SimulationRequest, SimulationRun,
    SimulationSummary, SpeedSequence, check_finite, exact_true_profile, model_passes, run,
    true_profile,
};
pub use run_flags::RunFlags;

use kernel::Isa;
use pipeline::{Plan, run_block, run_reference};

/// Which pass kernel runs the simulation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kernel {
    /// The wavefront across passes, with the SIMD instruction set of
    /// [`SimulationOptions::simd`] (the reference where that is
    /// [`Simd::Scalar`] or the pass has a contact filter; up to 4 modal
    /// modes a kernel compiled per mode count, otherwise one looping over
    /// any number of modes and sections). Same bits as `Reference`.
    Fast,
    /// One pass after the other, one grid point after the other.
    Reference,
}

/// A cancellation flag a simulation polls between wavefront blocks (about
/// every [`CANCEL_POLL_MODE_STEPS`] mode-steps, a few hundredths of a second
/// of work): once it is set the run stops at the next block boundary with a
/// consistent state. The front end owns the flag and its signal handling
/// (the command line sets one on Ctrl-C; a Python front end its own).
///
/// # Example
/// ```
/// use corrugation::ModalModel;
/// use corrugation::multipass::{CancelFlag, SimulationOptions, SimulationState, simulate_observed};
/// let m = ModalModel::example(1e-4);
/// let flag = CancelFlag::new();
/// flag.cancel();
/// let opts = SimulationOptions { cancel: Some(flag.clone()), ..SimulationOptions::default() };
/// let mut st = SimulationState::initial(&vec![1e-6; 300]);
/// let done = simulate_observed(&m, 2e-4, &mut st, &[1.0; 40], &opts, &[], |_| {
///     std::ops::ControlFlow::Continue(())
/// })
/// .unwrap();
/// assert!(!done && st.passes_done == 0); // stopped before the first block
/// ```
#[derive(Debug, Clone, Default)]
pub struct CancelFlag(Flag);

#[derive(Debug, Clone)]
enum Flag {
    Shared(Arc<AtomicBool>),
    Static(&'static AtomicBool),
}

impl Default for Flag {
    fn default() -> Self {
        Flag::Shared(Arc::new(AtomicBool::new(false)))
    }
}

impl CancelFlag {
    /// A new flag, not set.
    pub fn new() -> Self {
        Self::default()
    }

    /// A flag shared with the caller.
    pub fn shared(flag: Arc<AtomicBool>) -> Self {
        CancelFlag(Flag::Shared(flag))
    }

    /// A flag in a static (e.g. one set by a signal handler).
    pub fn from_static(flag: &'static AtomicBool) -> Self {
        CancelFlag(Flag::Static(flag))
    }

    fn atomic(&self) -> &AtomicBool {
        match &self.0 {
            Flag::Shared(a) => a,
            Flag::Static(a) => a,
        }
    }

    /// Sets the flag: the run stops at its next poll.
    pub fn cancel(&self) {
        self.atomic().store(true, Ordering::SeqCst);
    }

    /// Whether the flag is set.
    pub fn is_cancelled(&self) -> bool {
        self.atomic().load(Ordering::Relaxed)
    }
}

impl PartialEq for CancelFlag {
    /// The same flag (not merely the same value).
    fn eq(&self, other: &Self) -> bool {
        std::ptr::eq(self.atomic(), other.atomic())
    }
}

/// Mode-steps (passes x grid points x modes) between two polls of a
/// [`CancelFlag`]: about 0.06 s of work at the kernel's ~4e9 mode-steps/s.
pub const CANCEL_POLL_MODE_STEPS: f64 = 2.5e8;

/// Options of a simulation run. None of them changes the result's bits.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulationOptions {
    /// The pass kernel.
    pub kernel: Kernel,
    /// The instruction set of the fast kernel (default [`Simd::Auto`], the
    /// best this CPU has); one the CPU lacks is refused by [`Simulator::new`].
    pub simd: Simd,
    /// Passes per wavefront sub-block, 1..=32 (in chunks of 8 SIMD lanes:
    /// 1, 2 or 4 chunks; 16, two chunks, is the default).
    pub block_passes: usize,
    /// Skew d of the wavefront, grid points between consecutive passes (1..=6).
    pub skew: usize,
    /// Renormalise when max |profile| leaves [1 / bound, bound].
    pub renormalise_bound: f64,
    /// Passes between renormalisation checks (`None`: the longest period
    /// that cannot overflow; a larger value is capped at it).
    pub renormalise_every: Option<usize>,
    /// Threads for one sequence: 1, or 2 to pipeline wavefront blocks over two
    /// cores (`None`: two where the machine has them). Same bits for any value.
    pub threads: Option<usize>,
    /// Stop at the next wavefront block once this flag is set (`None`: run
    /// to the end). [`Simulator::advance`] and [`simulate`] then return
    /// [`Error::Cancelled`], [`simulate_observed`] returns `Ok(false)`; the
    /// state holds exactly the passes done.
    pub cancel: Option<CancelFlag>,
}

impl Default for SimulationOptions {
    fn default() -> Self {
        SimulationOptions {
            kernel: Kernel::Fast,
            simd: Simd::Auto,
            block_passes: 16,
            skew: 3,
            renormalise_bound: 2f64.powi(256),
            renormalise_every: None,
            threads: None,
            cancel: None,
        }
    }
}

/// The complete state of a simulation after some passes: everything a
/// [`Checkpoint`] must hold besides the fingerprint.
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
///
/// # Example
/// Passes run in two calls give the bits of one call; a skew beyond
/// [`MAX_SKEW`] is refused.
/// ```
/// use corrugation::ModalModel;
/// use corrugation::multipass::{SimulationOptions, SimulationState, Simulator, simulate};
/// let m = ModalModel::example(1e-4);
/// let z0: Vec<f64> = (0..500).map(|j| 1e-6 * (0.3 * j as f64).sin()).collect();
/// let speeds = [1.0, 1.05, 0.95, 1.02];
/// let sim = Simulator::new(&m, 2e-4, SimulationOptions::default()).unwrap();
/// let mut st = SimulationState::initial(&z0);
/// sim.advance(&mut st, &speeds[..1]).unwrap();
/// sim.advance(&mut st, &speeds[1..]).unwrap();
/// assert_eq!(st.passes_done, 4);
/// let once = simulate(&m, 2e-4, &z0, &speeds, &SimulationOptions::default()).unwrap();
/// assert_eq!(st.profile, once.profile);
/// let bad = SimulationOptions { skew: 7, ..SimulationOptions::default() };
/// assert!(Simulator::new(&m, 2e-4, bad).is_err());
/// ```
#[derive(Debug, Clone)]
pub struct Simulator {
    pass: TimeDomainPass,
    options: SimulationOptions,
    /// How the fast kernel runs (the options resolved on this machine).
    plan: Plan,
    /// Passes between renormalisations that cannot overflow a double.
    safe_chunk: usize,
}

impl Simulator {
    /// Prepares `model` on a grid of spacing `dx` (m): a model of either
    /// form, through its contact filter ([`TimeDomainPass::new`]; a fitted
    /// model runs its sections, exactly as [`Simulator::from_sections`]).
    /// Refuses options out of range and an instruction set
    /// ([`SimulationOptions::simd`]) this CPU lacks. The band of a fitted
    /// model is the caller's to check ([`check_fit_band`]).
    pub fn new(model: &ModalModel, dx: f64, options: SimulationOptions) -> Result<Self> {
        Self::from_pass(TimeDomainPass::new(model, dx)?, options)
    }

    /// Prepares the pass of a rational dynamic part D(s) = sum of `sections`
    /// ([`TimeDomainPass::from_sections`]: wear gain K_b, mean speed V in
    /// m/s, grid spacing dx in m), optionally through a contact filter.
    ///
    /// # Example
    /// A modal mode as the section K_c / (s^2 + 2 zeta w s + w^2) gives the
    /// modal simulation to rounding:
    /// ```
    /// use corrugation::ModalModel;
    /// use corrugation::fit::Section;
    /// use corrugation::multipass::{SimulationOptions, Simulator, SimulationState, simulate};
    /// use corrugation::pass::ContactFilter;
    /// let m = ModalModel::example(1e-4);
    /// let sections: Vec<Section> = m.modes().iter().map(|md| {
    ///     let w = md.angular_frequency();
    ///     Section::Second { b1: 0.0, b0: md.force_gain(m.contact_stiffness()),
    ///                       a1: 2.0 * md.damping_ratio * w, a0: w * w }
    /// }).collect();
    /// let z0: Vec<f64> = (0..600).map(|j| 1e-6 * (0.2 * j as f64).sin()).collect();
    /// let speeds = [1.0, 1.05, 0.95];
    /// let sim = Simulator::from_sections(&sections, m.wear_gain(), m.mean_speed(), 2e-4,
    ///     ContactFilter::None, SimulationOptions::default()).unwrap();
    /// let mut st = SimulationState::initial(&z0);
    /// sim.advance(&mut st, &speeds).unwrap();
    /// let modal = simulate(&m, 2e-4, &z0, &speeds, &SimulationOptions::default()).unwrap();
    /// for (a, b) in st.profile.iter().zip(&modal.profile) {
    ///     assert!((a - b).abs() < 1e-12 * 1e-6);
    /// }
    /// ```
    pub fn from_sections(
        sections: &[Section],
        wear_gain: f64,
        mean_speed: f64,
        dx: f64,
        filter: ContactFilter,
        options: SimulationOptions,
    ) -> Result<Self> {
        let pass = TimeDomainPass::from_sections(sections, wear_gain, mean_speed, dx)?
            .with_contact_filter(filter)?;
        Self::from_pass(pass, options)
    }

    /// Prepares a simulator of a prepared pass (a modal model's, a section
    /// model's, with or without contact filter). Refuses options out of range
    /// and an instruction set this CPU lacks. With a contact filter the
    /// passes run one after the other (the filter's window reaches ahead of
    /// the wavefront's skew), the fast kernel's with the bracket vectorised
    /// (the reference's bits).
    pub fn from_pass(pass: TimeDomainPass, options: SimulationOptions) -> Result<Self> {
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
        let mut safe_chunk = scale::safe_chunk(&pass, options.renormalise_bound);
        if let Some(every) = options.renormalise_every.filter(|&n| n > 0) {
            safe_chunk = safe_chunk.min(every);
        }
        let plan = Plan {
            skew: options.skew,
            sub_block: options.block_passes,
            threads: options.threads.filter(|&t| t > 0).unwrap_or_else(|| {
                std::thread::available_parallelism().map_or(1, |n| n.get().min(2))
            }),
            isa: Isa::for_choice(options.simd)?,
        };
        Ok(Simulator {
            pass,
            options,
            plan,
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

    /// The name of the pass kernel the runs take (same bits with each):
    /// `reference` (the one pass after the other: [`Kernel::Reference`], no
    /// SIMD, or a contact filter), else `wavefront-<isa>-modal<N>` (the
    /// wavefront compiled for N = 1..=4 modal modes) or `wavefront-<isa>-sections`
    /// (the one looping over any number of modes and sections), with
    /// `<isa>` `avx512` or `avx2`; with a contact filter `filtered-<isa>`
    /// (the passes one after the other, the bracket vectorised: see
    /// `multipass/filtered.rs`) where the CPU has AVX2 and FMA.
    ///
    /// # Example
    /// ```
    /// use corrugation::ModalModel;
    /// use corrugation::multipass::{Kernel, SimulationOptions, Simulator};
    /// let m = ModalModel::example(1e-4);
    /// let opts = SimulationOptions { kernel: Kernel::Reference, ..SimulationOptions::default() };
    /// assert_eq!(Simulator::new(&m, 2e-4, opts).unwrap().kernel_name(), "reference");
    /// let fast = Simulator::new(&m, 2e-4, SimulationOptions::default()).unwrap();
    /// let name = fast.kernel_name();
    /// assert!(name == "reference" || name.ends_with("-modal2"), "{name}");
    /// ```
    pub fn kernel_name(&self) -> String {
        let filtered = self.pass.contact_filter() != ContactFilter::None;
        match self.plan.isa {
            Some(isa) if self.options.kernel == Kernel::Fast && !filtered => {
                let modal = self.pass.velocity_weights().iter().all(|&w| w == 0.0);
                let m = self.pass.mode_count();
                if modal && (1..=4).contains(&m) {
                    format!("wavefront-{}-modal{m}", isa.name())
                } else {
                    format!("wavefront-{}-sections", isa.name())
                }
            }
            Some(isa) if self.options.kernel == Kernel::Fast && filtered::available() => {
                let wide = isa.is_avx512() && filtered::wide_available();
                format!("filtered-{}", if wide { "avx512" } else { "avx2" })
            }
            _ => "reference".to_string(),
        }
    }

    /// Passes run between two polls of the cancellation flag on a grid of
    /// `points`: about [`CANCEL_POLL_MODE_STEPS`] mode-steps, whole
    /// two-thread wavefront blocks (unlimited without a flag).
    fn poll_passes(&self, points: usize) -> usize {
        if self.options.cancel.is_none() {
            return usize::MAX;
        }
        let per_pass = (points.max(1) * self.pass.mode_count().max(1)) as f64;
        let block = 2 * self.options.block_passes.max(1);
        let blocks = (CANCEL_POLL_MODE_STEPS / per_pass / block as f64).ceil();
        block * (blocks.max(1.0) as usize)
    }

    /// Runs the passes of `speed_ratios` (one per pass, in order) on `state`.
    /// With a [`SimulationOptions::cancel`] flag set it stops at the next
    /// wavefront block with [`Error::Cancelled`], `state` holding exactly
    /// the passes done (a valid checkpoint).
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
        // Renormalisation happens only after absolute pass numbers that are
        // multiples of `period`, so the state after any pass is the same
        // however the passes are split between calls (checkpoints).
        let period = self.safe_chunk;
        let mut rest = speed_ratios;
        while !rest.is_empty() {
            let to_boundary = period - state.passes_done % period;
            let piece = self.poll_passes(state.profile.len());
            let (chunk, tail) = rest.split_at(to_boundary.min(rest.len()).min(piece));
            rest = tail;
            if let Some(flag) = &self.options.cancel
                && flag.is_cancelled()
            {
                return Err(Error::Cancelled {
                    passes_done: state.passes_done,
                });
            }
            let coefs = chunk
                .iter()
                .map(|&a| self.pass.coefficients(a))
                .collect::<Result<Vec<_>>>()?;
            let filtered = self.pass.contact_filter() != ContactFilter::None;
            match self.options.kernel {
                Kernel::Fast if filtered && self.plan.isa.is_some() => {
                    let wide = self.plan.isa.is_some_and(|isa| isa.is_avx512());
                    let (profile, scratch) = (&mut state.profile, &mut scratch);
                    filtered::run_filtered(&self.pass, &coefs, profile, scratch, wide)
                }
                _ if filtered => {
                    run_reference(&self.pass, &coefs, &mut state.profile, &mut scratch)
                }
                Kernel::Reference => {
                    run_reference(&self.pass, &coefs, &mut state.profile, &mut scratch)
                }
                Kernel::Fast => run_block(
                    &self.pass,
                    &coefs,
                    self.plan,
                    &mut state.profile,
                    &mut scratch,
                ),
            }
            state.passes_done += chunk.len();
            if state.passes_done.is_multiple_of(period) {
                scale::renormalise(state, self.options.renormalise_bound);
            }
        }
        Ok(())
    }
}

/// The fitted band's check of a profile's wavelengths through the passes,
/// at its old path: the one check, in the pass layer
/// ([`crate::pass::transfer::check_fit_band`]; `analytic::check_fit_band`
/// applies it to an analytic profile).
pub use crate::pass::transfer::check_fit_band;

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
///
/// # Example
/// One pass over a flat profile z = c of a strongly damped mode: far from
/// the start the mode sits at its static deflection and eq (4) gives
/// z = A(0) c, with A(0) = 1 + K_b (1 - K_c / w^2) from eq (8).
/// ```
/// use corrugation::{ModalModel, ModalModelParts, Mode};
/// use corrugation::multipass::{SimulationOptions, simulate};
/// let m = ModalModel::from_parts(ModalModelParts {
///     name: None,
///     mean_speed: 22.22,
///     contact_stiffness: 1.254e9,
///     wheel_load: None,
///     wear_gain: 1e-4,
///     wear_acceleration: 1.0,
///     contact_filter: None,
///     contact_semi_axis: None,
///     fit_band_hz: None,
///     fit_error: None,
///     fit_sections: Vec::new(),
///     modes: vec![Mode {
///         frequency_hz: 800.0,
///         damping_ratio: 1.7,
///         modal_mass: 3000.0,
///         wheel_participation: 0.5,
///     }],
/// })
/// .unwrap();
/// let c = 1e-6;
/// let r = simulate(&m, 2e-4, &vec![c; 2000], &[1.0], &SimulationOptions::default()).unwrap();
/// let w = m.modes()[0].angular_frequency();
/// let a0 = 1.0 + m.wear_gain() * (1.0 - m.modes()[0].force_gain(m.contact_stiffness()) / (w * w));
/// assert!((r.profile[1999] / c - a0).abs() < 1e-12);
/// assert!((a0 - 1.0000995864).abs() < 1e-10);
/// assert_eq!((r.passes, r.log2_scale), (1, 0));
/// ```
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
/// valid checkpoint), and a set [`SimulationOptions::cancel`] flag stops it
/// at the next wavefront block (the state again a valid checkpoint). Returns
/// whether the run reached the end.
///
/// # Example
/// Stopped after pass 2 and continued, a run gives the bits of an
/// uninterrupted one:
/// ```
/// use std::ops::ControlFlow;
/// use corrugation::ModalModel;
/// use corrugation::multipass::{SimulationOptions, SimulationState, simulate, simulate_observed};
/// let m = ModalModel::example(1e-4);
/// let z0: Vec<f64> = (0..400).map(|j| if j == 50 { 1e-6 } else { 0.0 }).collect();
/// let speeds = [1.0, 0.97, 1.03, 1.01, 0.99];
/// let opts = SimulationOptions::default();
/// let mut st = SimulationState::initial(&z0);
/// let done = simulate_observed(&m, 2e-4, &mut st, &speeds, &opts, &[2], |s| {
///     if s.passes_done == 2 { ControlFlow::Break(()) } else { ControlFlow::Continue(()) }
/// })
/// .unwrap();
/// assert!(!done && st.passes_done == 2);
/// let done = simulate_observed(&m, 2e-4, &mut st, &speeds, &opts, &[], |_| {
///     ControlFlow::Continue(())
/// })
/// .unwrap();
/// assert!(done && st.passes_done == 5);
/// assert_eq!(st.profile, simulate(&m, 2e-4, &z0, &speeds, &opts).unwrap().profile);
/// ```
pub fn simulate_observed(
    model: &ModalModel,
    dx: f64,
    state: &mut SimulationState,
    speed_ratios: &[f64],
    options: &SimulationOptions,
    observe_after: &[usize],
    observer: impl FnMut(&SimulationState) -> ControlFlow<()>,
) -> Result<bool> {
    let sim = Simulator::new(model, dx, options.clone())?;
    observe_engine(&sim, state, speed_ratios, observe_after, observer)
}

/// [`simulate_observed`] on any [`PassEngine`]: continues `state` through
/// `speed_ratios[state.passes_done..]`, calling `observer` after every
/// pass number of `observe_after` and after the last pass (`Break` stops
/// the run; the engine's cancellation stops it with `Ok(false)`). Returns
/// whether the run reached the end.
pub fn observe_engine(
    engine: &dyn PassEngine,
    state: &mut SimulationState,
    speed_ratios: &[f64],
    observe_after: &[usize],
    mut observer: impl FnMut(&SimulationState) -> ControlFlow<()>,
) -> Result<bool> {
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
            match engine.advance(state, &speed_ratios[from..stop]) {
                Err(Error::Cancelled { .. }) => return Ok(false),
                r => r?,
            }
        }
        if observer(state).is_break() {
            return Ok(state.passes_done == speed_ratios.len());
        }
    }
    Ok(true)
}
