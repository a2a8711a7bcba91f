//! A simulation request and its executor: the run of `corrugation simulate`
//! (and of the Python `simulate`) as typed inputs, for any front end.
//!
//! A [`SimulationRequest`] names the real model (its `wear_gain` the real
//! per-pass K_b), the grid spacing dx (m), the initial profile z_0(x_j) (m),
//! the speed ratio a_k of every model pass, the accelerated-wear factor F
//! (K_b -> F K_b, each model pass standing for F real passes), the band
//! whose largest spectral peak is recorded (Hz at mean speed), the passes
//! whose profile is handed to the front end, the checkpoint cadence and the
//! cancellation flag ([`SimulationOptions::cancel`]). [`SimulationRequest::prepare`]
//! checks it before any pass runs (a fitted model inside its band, the
//! accelerated model, the step coefficients of the slowest and the fastest
//! pass); [`PreparedSimulation::run`] runs the passes of eq (1) + eq (4)
//! ([`super::simulate_observed`]) from a [`Checkpoint`], telling a
//! [`SimulationObserver`] what it records. The front end keeps the files,
//! the progress display and the signal handling.
//!
//! # Example
//! A request run from the start gives the bits of [`super::simulate`]:
//! ```
//! use corrugation::ModalModel;
//! use corrugation::multipass::{SimulationOptions, SimulationRequest, simulate};
//! let m = ModalModel::example(1e-4);
//! let z0: Vec<f64> = (0..500).map(|j| 1e-6 * (0.3 * j as f64).sin()).collect();
//! let speeds = vec![1.0, 1.05, 0.95, 1.02];
//! let request = SimulationRequest::new(m.clone(), 2e-4, z0.clone(), speeds.clone());
//! let run = corrugation::multipass::run(request, &mut ()).unwrap();
//! let direct = simulate(&m, 2e-4, &z0, &speeds, &SimulationOptions::default()).unwrap();
//! assert_eq!(run.state.profile, direct.profile);
//! ```

use std::ops::ControlFlow;
use std::sync::Arc;
use std::time::{Duration, Instant};

use super::{
    BandPeak, Checkpoint, Fingerprint, MovingEngine, MovingModel, PassEngine, SimulationOptions,
    SimulationState, Simulator, check_fit_band, observe_engine, sequence_speeds,
};
use crate::error::{Error, Result};
use crate::growth::{AcceleratedWearError, GrowthOptions, accelerated_wear_error};
use crate::modal::ModalModel;
use crate::spectrum::{SpectrumAnalyser, SpectrumBin};
use crate::speed::SpeedDistribution;

/// Mode-steps (grid points x modes, per pass) between two observations of
/// a run, whatever else it observes: the checkpoint cadence is checked
/// there, so checkpoints come well under a second of work apart.
pub const OBSERVE_MODE_STEPS: f64 = 2e8;

/// The speed ratios of the model passes of a run (pass speed / mean speed).
#[derive(Debug, Clone, PartialEq)]
pub enum SpeedSequence {
    /// One ratio per pass, as given (a speeds file).
    Given(Vec<f64>),
    /// `passes` passes at the one ratio `ratio`.
    Constant {
        /// The speed ratio of every pass.
        ratio: f64,
        /// Model passes.
        passes: usize,
    },
    /// `passes` ratios drawn from `distribution` with
    /// [`sequence_speeds`] (ChaCha8 seeded by `seed`, stream 0).
    Drawn {
        /// The distribution of the ratio.
        distribution: SpeedDistribution,
        /// The seed of the draw.
        seed: u64,
        /// Model passes.
        passes: usize,
    },
}

impl SpeedSequence {
    /// The number of model passes.
    pub fn passes(&self) -> usize {
        match self {
            SpeedSequence::Given(v) => v.len(),
            SpeedSequence::Constant { passes, .. } | SpeedSequence::Drawn { passes, .. } => *passes,
        }
    }

    /// The speed ratio of every pass, in order.
    pub fn ratios(self) -> Vec<f64> {
        match self {
            SpeedSequence::Given(v) => v,
            SpeedSequence::Constant { ratio, passes } => vec![ratio; passes],
            SpeedSequence::Drawn {
                distribution,
                seed,
                passes,
            } => sequence_speeds(&distribution, seed, 0, passes),
        }
    }
}

/// The model passes n = N / F that stand for `real_passes` N real passes
/// at the accelerated-wear factor `factor` F; refused unless N is a
/// positive multiple of F (to 1e-9 relative).
///
/// # Example
/// ```
/// use corrugation::multipass::model_passes;
/// assert_eq!(model_passes(50_000, 1000.0).unwrap(), 50);
/// assert!(model_passes(50_001, 1000.0).is_err());
/// assert!(model_passes(10, 1000.0).is_err());
/// ```
pub fn model_passes(real_passes: usize, factor: f64) -> Result<usize> {
    let n = real_passes as f64 / factor;
    let r = n.round();
    if r < 1.0 || (r - n).abs() > 1e-9 * n.max(1.0) {
        return Err(Error::invalid(
            "passes",
            real_passes,
            format!("is not a positive multiple of acceleration = {factor}"),
        ));
    }
    Ok(r as usize)
}

/// The band whose largest spectral peak a run records (figs 4-6).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PeakBand {
    /// Lower edge, Hz at mean speed.
    pub low_hz: f64,
    /// Upper edge, Hz at mean speed.
    pub high_hz: f64,
    /// Record after every this many passes (>= 1; pass 0 included).
    pub every: usize,
}

/// The dynamics of the passes of a request: what [`PassEngine`] runs them.
#[derive(Debug, Clone, PartialEq)]
pub enum PassModel {
    /// The fixed contact on a modal or fitted model (eq (1) + eq (4)).
    Modal(ModalModel),
    /// The wheels rolling over the ring of a track (eq (MW7)-(MW10));
    /// boxed, as it is the larger by far.
    Moving(Box<MovingModel>),
}

impl From<ModalModel> for PassModel {
    fn from(m: ModalModel) -> Self {
        PassModel::Modal(m)
    }
}

impl From<MovingModel> for PassModel {
    fn from(m: MovingModel) -> Self {
        PassModel::Moving(Box::new(m))
    }
}

impl PassModel {
    /// V, m/s.
    pub fn mean_speed(&self) -> f64 {
        match self {
            PassModel::Modal(m) => m.mean_speed,
            PassModel::Moving(m) => m.mean_speed(),
        }
    }

    /// The modal model, if it is one.
    pub fn modal(&self) -> Option<&ModalModel> {
        match self {
            PassModel::Modal(m) => Some(m),
            PassModel::Moving(_) => None,
        }
    }
}

/// What a simulation is asked to do: the typed inputs of `simulate`.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulationRequest {
    /// The real model (its `wear_gain` the real per-pass K_b): a modal
    /// model or the moving wheels.
    pub model: PassModel,
    /// Grid spacing, m.
    pub dx: f64,
    /// The initial profile z_0(x_j), x_j = j dx, m.
    pub initial: Vec<f64>,
    /// The speed ratio of every model pass.
    pub speeds: Vec<f64>,
    /// The accelerated-wear factor F >= 1 (1: none).
    pub acceleration: f64,
    /// The wavelengths (m) the profile holds, for the band of a fitted
    /// model ([`check_fit_band`]); `None`: the grid's [2 dx, N dx].
    pub wavelength_m: Option<[f64; 2]>,
    /// The band whose peak is recorded, if any.
    pub peak_band: Option<PeakBand>,
    /// Passes after which the profile is handed to
    /// [`SimulationObserver::snapshot`] (0: the initial profile).
    pub snapshots: Vec<usize>,
    /// Time between two checkpoints handed to
    /// [`SimulationObserver::checkpoint`] (`None`: none).
    pub checkpoint_every: Option<Duration>,
    /// Stop after this pass, with a checkpoint (a testing hook).
    pub stop_after: Option<usize>,
    /// Kernel, threads, instruction set and cancellation flag.
    pub options: SimulationOptions,
}

impl SimulationRequest {
    /// The plain run of `model` on `dx` from `initial` through `speeds`:
    /// no acceleration, nothing recorded, the default options.
    pub fn new(model: impl Into<PassModel>, dx: f64, initial: Vec<f64>, speeds: Vec<f64>) -> Self {
        SimulationRequest {
            model: model.into(),
            dx,
            initial,
            speeds,
            acceleration: 1.0,
            wavelength_m: None,
            peak_band: None,
            snapshots: Vec::new(),
            checkpoint_every: None,
            stop_after: None,
            options: SimulationOptions::default(),
        }
    }

    /// Checks the request before any pass runs: F finite and >= 1, the
    /// snapshots and the recording interval, a fitted model inside its band
    /// at every speed ratio ([`SimulationError::FitBand`]), the accelerated
    /// model, and the step coefficients of the slowest and the fastest pass
    /// ([`SimulationError::UncomputablePass`]).
    pub fn prepare(self) -> std::result::Result<PreparedSimulation, SimulationError> {
        let f = self.acceleration;
        if !(f.is_finite() && f >= 1.0) {
            return Err(Error::invalid("acceleration", f, "must be a finite number >= 1").into());
        }
        if let Some(b) = self.peak_band.filter(|b| b.every == 0) {
            return Err(Error::invalid("peak_band.every", b.every, "must be >= 1").into());
        }
        let n = self.speeds.len();
        if let Some(k) = self.snapshots.iter().find(|&&k| k > n) {
            return Err(Error::invalid("snapshots", k, format!("beyond the {n} passes")).into());
        }
        let grid = [2.0 * self.dx, self.initial.len() as f64 * self.dx];
        let wavelengths = self.wavelength_m.unwrap_or(grid);
        let (model, engine, work) = match &self.model {
            PassModel::Modal(m) => {
                check_fit_band(m, wavelengths, &self.speeds).map_err(SimulationError::FitBand)?;
                let model = if f > 1.0 {
                    (m.accelerated(f)).map_err(SimulationError::Acceleration)?
                } else {
                    m.clone()
                };
                let sim = Simulator::new(&model, self.dx, self.options.clone())?;
                let work = model.sections().len().max(1);
                (PassModel::Modal(model), Engine::Fixed(Arc::new(sim)), work)
            }
            PassModel::Moving(m) => {
                check_moving_band(m, self.dx, wavelengths, &self.speeds)?;
                if f > 1.0 {
                    return Err(SimulationError::Acceleration(Error::invalid(
                        "acceleration",
                        f,
                        "the moving pass runs real passes only (F = 1): the error of the \
                         accelerated-wear shortcut is estimated on the fixed-contact pass only \
                         (eq (36))",
                    )));
                }
                let engine = MovingEngine::new((**m).clone(), self.options.cancel.clone());
                let work = engine.work_per_point();
                (self.model.clone(), Engine::Moving(Arc::new(engine)), work)
            }
        };
        let kernel = checked_kernel(engine.get(), &self.speeds)?;
        Ok(PreparedSimulation {
            request: self,
            model,
            engine,
            work,
            kernel,
        })
    }
}

/// Refuses a moving run whose profile's frequencies at some pass speed
/// leave the band its ring resolves: the wavelengths [l_min, l_max] (m)
/// at the speed ratios [a_min, a_max] give a_min V / l_max to a_max V /
/// l_min (Hz), which must lie in the ring's band (to 1e-9 relative).
fn check_moving_band(
    m: &MovingModel,
    dx: f64,
    wavelengths: [f64; 2],
    speeds: &[f64],
) -> std::result::Result<(), SimulationError> {
    let (lo_a, hi_a) = speeds
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(l, h), &a| (l.min(a), h.max(a)));
    if speeds.is_empty() {
        return Ok(());
    }
    let v = m.mean_speed();
    let (f_lo, f_hi) = (lo_a * v / wavelengths[1], hi_a * v / wavelengths[0]);
    let [b_lo, b_hi] = m.band_hz();
    let tol = 1e-9;
    if f_lo < b_lo * (1.0 - tol)
        || f_hi > b_hi * (1.0 + tol)
        || !(f_lo.is_finite() && f_hi.is_finite())
    {
        return Err(SimulationError::MovingBand(Error::invalid(
            "band",
            format!("{f_lo:.6e},{f_hi:.6e} Hz"),
            format!(
                "the profile's wavelengths {:.4e} to {:.4e} m at speed ratios {lo_a} to {hi_a} \
                 (V = {v} m/s, grid dx = {dx} m) span these frequencies, outside the band \
                 {b_lo:.6e} to {b_hi:.6e} Hz the moving ring resolves",
                wavelengths[0], wavelengths[1]
            ),
        )));
    }
    Ok(())
}

/// The engine of a prepared run: the fixed-contact simulator or the
/// moving wheels (kept typed, so a front end can read the moving wheels'
/// last forces).
#[derive(Debug, Clone)]
enum Engine {
    Fixed(Arc<Simulator>),
    Moving(Arc<MovingEngine>),
}

impl Engine {
    fn get(&self) -> &dyn PassEngine {
        match self {
            Engine::Fixed(s) => s.as_ref(),
            Engine::Moving(m) => m.as_ref(),
        }
    }
}

/// The engine's kernel name, refusing speed ratios whose pass it cannot
/// compute: the exact step coefficients (e^{A theta} and the first-order
/// hold weights at the step h = dx / (a V)) must be finite at the smallest
/// and the largest ratio (a ratio of 1e308 makes a V overflow and h = 0).
fn checked_kernel(
    engine: &dyn PassEngine,
    speeds: &[f64],
) -> std::result::Result<String, SimulationError> {
    let pick = |better: fn(f64, f64) -> bool| {
        speeds
            .iter()
            .enumerate()
            .fold(None, |best: Option<(usize, f64)>, (k, &a)| match best {
                Some((_, b)) if !better(a, b) => best,
                _ => Some((k, a)),
            })
    };
    for (k, a) in [pick(|a, b| a < b), pick(|a, b| a > b)]
        .into_iter()
        .flatten()
    {
        if let Some(time_step) = engine.uncomputable(a) {
            return Err(SimulationError::UncomputablePass {
                pass: k + 1,
                speed_ratio: a,
                time_step,
            });
        }
    }
    Ok(engine.kernel_name())
}

/// Why a simulation request is refused or its run stopped with an error.
#[derive(Debug, Clone, PartialEq)]
pub enum SimulationError {
    /// An input out of range, or an error of the library's passes.
    Invalid(Error),
    /// The fitted model is asked outside its band ([`check_fit_band`]).
    FitBand(Error),
    /// The model cannot be accelerated by F ([`ModalModel::accelerated`];
    /// the moving pass takes F = 1 only).
    Acceleration(Error),
    /// The profile's frequencies at some pass speed leave the band the
    /// moving ring resolves.
    MovingBand(Error),
    /// The pass (from 1) at this speed ratio cannot be computed: its time
    /// step dx / (a V) (s) gives step coefficients that are not finite.
    UncomputablePass {
        /// Pass number, from 1.
        pass: usize,
        /// Its speed ratio.
        speed_ratio: f64,
        /// Its time step dx / (a V), s.
        time_step: f64,
    },
    /// The profile is not a finite number after `pass` passes at grid
    /// point `point` (from 0): nothing of it should be written.
    NonFinite {
        /// Passes done.
        pass: usize,
        /// Grid index, from 0.
        point: usize,
        /// The value there.
        value: f64,
    },
    /// No DFT bin of the grid lies in the recorded band (Hz).
    NoBinInBand {
        /// Lower edge, Hz.
        low_hz: f64,
        /// Upper edge, Hz.
        high_hz: f64,
    },
}

impl From<Error> for SimulationError {
    fn from(e: Error) -> Self {
        SimulationError::Invalid(e)
    }
}

impl std::fmt::Display for SimulationError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SimulationError::Invalid(e)
            | SimulationError::FitBand(e)
            | SimulationError::MovingBand(e)
            | SimulationError::Acceleration(e) => write!(f, "{e}"),
            SimulationError::UncomputablePass {
                pass,
                speed_ratio,
                time_step,
            } => write!(
                f,
                "pass {pass} at speed ratio {speed_ratio:e}: the pass cannot be computed (its \
                 time step dx / (a V) = {time_step:e} s gives step coefficients that are not \
                 finite numbers); speed ratios are pass speed / mean speed, near 1"
            ),
            SimulationError::NonFinite { pass, point, value } => write!(
                f,
                "refused: the simulated profile is not a finite number after pass {pass} \
                 (point {}: {value})",
                point + 1
            ),
            SimulationError::NoBinInBand { low_hz, high_hz } => write!(
                f,
                "peak band {low_hz},{high_hz}: no DFT bin of this grid lies in the band"
            ),
        }
    }
}

impl std::error::Error for SimulationError {}

/// What a front end hears of a run. Every method has a default that does
/// nothing; `()` is the observer that hears nothing.
pub trait SimulationObserver {
    /// After each observed pass: the passes done so far (a progress bar).
    fn progress(&mut self, _passes_done: usize) {}
    /// The state after a pass of [`SimulationRequest::snapshots`] (once
    /// each; on a resumed run only those after the checkpoint, and 0).
    /// `Break` stops the run ([`Ending::Aborted`]).
    fn snapshot(&mut self, _state: &SimulationState) -> ControlFlow<()> {
        ControlFlow::Continue(())
    }
    /// A checkpoint to save: every [`SimulationRequest::checkpoint_every`]
    /// and at [`SimulationRequest::stop_after`]. `Break` stops the run
    /// ([`Ending::Aborted`]).
    fn checkpoint(&mut self, _checkpoint: &Checkpoint) -> ControlFlow<()> {
        ControlFlow::Continue(())
    }
}

impl SimulationObserver for () {}

/// How the passes of a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ending {
    /// Every pass ran.
    Finished,
    /// Stopped after [`SimulationRequest::stop_after`].
    Stopped,
    /// Stopped by the cancellation flag.
    Cancelled,
    /// Stopped by the observer (`Break`).
    Aborted,
}

/// The state a run reached, the band peaks recorded and how it ended.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulationRun {
    /// The state after the passes done.
    pub state: SimulationState,
    /// The band peaks, in pass order (those of the checkpoint included).
    pub band_peaks: Vec<BandPeak>,
    /// How it ended.
    pub ending: Ending,
}

/// A checked [`SimulationRequest`], ready to run.
#[derive(Debug, Clone)]
pub struct PreparedSimulation {
    request: SimulationRequest,
    /// The model simulated: the real one accelerated by F.
    model: PassModel,
    engine: Engine,
    /// Mode-steps per grid point of one pass (the observation cadence).
    work: usize,
    kernel: String,
}

/// Prepares `request` and runs it from the start.
pub fn run(
    request: SimulationRequest,
    observer: &mut impl SimulationObserver,
) -> std::result::Result<SimulationRun, SimulationError> {
    let prepared = request.prepare()?;
    let start = prepared.start();
    prepared.run(start, observer)
}

impl PreparedSimulation {
    /// The request as given.
    pub fn request(&self) -> &SimulationRequest {
        &self.request
    }

    /// The model simulated: the real one with K_b -> F K_b.
    pub fn model(&self) -> &PassModel {
        &self.model
    }

    /// The pass engine of the run.
    pub fn engine(&self) -> &dyn PassEngine {
        self.engine.get()
    }

    /// With moving wheels: the last pass this run ran, its input profile
    /// and each wheel's contact force over it ([`MovingEngine::last_pass`]);
    /// `None` for a fixed contact or before any pass.
    pub fn moving_last_pass(&self) -> Option<super::LastPass> {
        match &self.engine {
            Engine::Moving(m) => m.last_pass(),
            Engine::Fixed(_) => None,
        }
    }

    /// The name of the pass kernel the run takes ([`Simulator::kernel_name`]).
    pub fn kernel_name(&self) -> &str {
        &self.kernel
    }

    /// The fingerprint of everything that shapes the outputs: the
    /// simulated model, the grid, the initial profile, the speeds, F and
    /// the recorded band (with its interval).
    pub fn fingerprint(&self) -> Fingerprint {
        let r = &self.request;
        let fp = match &self.model {
            PassModel::Modal(m) => Fingerprint::of_simulation(m, r.dx, &r.initial, &r.speeds),
            PassModel::Moving(m) => Fingerprint::of_moving(m, &r.initial, &r.speeds),
        }
        .with_f64s(&[r.acceleration]);
        match r.peak_band {
            Some(b) => fp.with_f64s(&[b.low_hz, b.high_hz, b.every as f64]),
            None => fp,
        }
    }

    /// The checkpoint before the first pass.
    pub fn start(&self) -> Checkpoint {
        Checkpoint::start(self.fingerprint(), &self.request.initial)
    }

    /// The checkpoint of the state a run reached (to resume it).
    pub fn checkpoint(&self, run: &SimulationRun) -> Checkpoint {
        Checkpoint {
            fingerprint: self.fingerprint(),
            state: run.state.clone(),
            band_peaks: run.band_peaks.clone(),
        }
    }

    /// The exact error of the accelerated-wear shortcut at the real model's
    /// growth peak, at constant speed, with eq (36)'s estimate
    /// ([`accelerated_wear_error`]); `None` at F = 1.
    pub fn acceleration_error(&self) -> Result<Option<AcceleratedWearError>> {
        let r = &self.request;
        let Some(model) = r.model.modal().filter(|_| r.acceleration > 1.0) else {
            return Ok(None);
        };
        let real = ModalModel {
            wear_acceleration: 1.0,
            ..model.clone()
        };
        let real_passes = r.speeds.len() as f64 * r.acceleration;
        accelerated_wear_error(
            &real,
            &SpeedDistribution::Constant,
            r.acceleration,
            real_passes,
            &GrowthOptions::default(),
        )
        .map(Some)
    }

    /// Passes after which the run is observed: snapshots, band peaks, every
    /// [`OBSERVE_MODE_STEPS`] mode-steps from `from`, the stop pass.
    fn observe_after(&self, from: usize) -> Vec<usize> {
        let r = &self.request;
        let total = r.speeds.len();
        let mut observe: Vec<usize> = r.snapshots.clone();
        if let Some(b) = r.peak_band {
            observe.extend((0..=total).step_by(b.every));
        }
        let steps = (r.initial.len().max(1) * self.work) as f64;
        let per_chunk = (OBSERVE_MODE_STEPS / steps).max(1.0) as usize;
        observe.extend((from..=total).step_by(per_chunk.max(1)));
        if let Some(k) = r.stop_after {
            observe.push(k.min(total));
        }
        observe
    }

    /// Runs the passes from the checkpoint `from` (its state and band
    /// peaks; [`PreparedSimulation::start`] for a fresh run) to the end, or
    /// until the stop pass, the cancellation flag or the observer stops it.
    /// Every observed state is checked finite ([`SimulationError::NonFinite`]).
    pub fn run(
        &self,
        from: Checkpoint,
        observer: &mut impl SimulationObserver,
    ) -> std::result::Result<SimulationRun, SimulationError> {
        let r = &self.request;
        let mut state = from.state;
        let observe = self.observe_after(state.passes_done);
        let mut rec = Recorder {
            prepared: self,
            observer,
            analyser: SpectrumAnalyser::new(r.initial.len(), r.dx, self.model.mean_speed())?,
            fingerprint: from.fingerprint,
            peaks: from.band_peaks,
            last_snapshot: None,
            first_pass: state.passes_done,
            last_save: Instant::now(),
        };
        let mut failure = None;
        let (mut stopped, mut aborted) = (false, false);
        let finished = observe_engine(self.engine.get(), &mut state, &r.speeds, &observe, |st| {
            rec.observer.progress(st.passes_done);
            match rec.record(st) {
                Err(e) => failure = Some(e),
                Ok(ControlFlow::Break(())) => aborted = true,
                Ok(ControlFlow::Continue(())) if r.stop_after == Some(st.passes_done) => {
                    stopped = true
                }
                Ok(ControlFlow::Continue(())) => return ControlFlow::Continue(()),
            }
            ControlFlow::Break(())
        })?;
        if let Some(e) = failure {
            return Err(e);
        }
        let ending = match (finished, stopped, aborted) {
            (_, _, true) => Ending::Aborted,
            (true, _, _) => Ending::Finished,
            (false, true, _) => Ending::Stopped,
            (false, false, _) => Ending::Cancelled,
        };
        Ok(SimulationRun {
            state,
            band_peaks: rec.peaks,
            ending,
        })
    }

    /// The amplitude spectrum of the profile of `state`, true amplitudes
    /// (m, the scale factor e^{e ln 2} applied), at frequencies at mean
    /// speed (Hz).
    pub fn spectrum(&self, state: &SimulationState) -> Result<Vec<SpectrumBin>> {
        let r = &self.request;
        let mut analyser = SpectrumAnalyser::new(r.initial.len(), r.dx, self.model.mean_speed())?;
        let scale = state.log_scale().exp();
        Ok(analyser
            .spectrum(&state.profile)?
            .into_iter()
            .map(|b| SpectrumBin {
                amplitude: b.amplitude * scale,
                ..b
            })
            .collect())
    }
}

/// What the executor records after the passes it observes.
struct Recorder<'a, O> {
    prepared: &'a PreparedSimulation,
    observer: &'a mut O,
    analyser: SpectrumAnalyser,
    fingerprint: Fingerprint,
    peaks: Vec<BandPeak>,
    /// The last pass handed to [`SimulationObserver::snapshot`].
    last_snapshot: Option<usize>,
    /// The pass the run (re)started from.
    first_pass: usize,
    last_save: Instant,
}

impl<O: SimulationObserver> Recorder<'_, O> {
    /// Checks the state finite, records the band peak, hands over the
    /// snapshot and the checkpoint due after pass `st.passes_done`.
    fn record(
        &mut self,
        st: &SimulationState,
    ) -> std::result::Result<ControlFlow<()>, SimulationError> {
        let r = &self.prepared.request;
        let k = st.passes_done;
        check_finite(st)?;
        if let Some(b) = r.peak_band
            && k.is_multiple_of(b.every)
            && self.peaks.last().is_none_or(|p| p.pass < k)
            && (k > self.first_pass || self.peaks.is_empty())
        {
            let p = self
                .analyser
                .peak_in_band(&st.profile, b.low_hz, b.high_hz)?
                .ok_or(SimulationError::NoBinInBand {
                    low_hz: b.low_hz,
                    high_hz: b.high_hz,
                })?;
            self.peaks.push(BandPeak {
                pass: k,
                frequency_hz: p.frequency_hz,
                wavelength_m: p.wavelength_m,
                ln_amplitude: p.amplitude.ln() + st.log_scale(),
            });
        }
        if r.snapshots.contains(&k)
            && (k > self.first_pass || k == 0)
            && self.last_snapshot.is_none_or(|s| s < k)
        {
            self.last_snapshot = Some(k);
            if self.observer.snapshot(st).is_break() {
                return Ok(ControlFlow::Break(()));
            }
        }
        if let Some(interval) = r.checkpoint_every
            && (self.last_save.elapsed() >= interval || r.stop_after == Some(k))
        {
            let ck = Checkpoint {
                fingerprint: self.fingerprint,
                state: st.clone(),
                band_peaks: self.peaks.clone(),
            };
            if self.observer.checkpoint(&ck).is_break() {
                return Ok(ControlFlow::Break(()));
            }
            self.last_save = Instant::now();
        }
        Ok(ControlFlow::Continue(()))
    }
}

/// Refuses a state whose (scaled) profile is not finite, naming the first
/// such point.
pub fn check_finite(state: &SimulationState) -> std::result::Result<(), SimulationError> {
    match state
        .profile
        .iter()
        .enumerate()
        .find(|(_, z)| !z.is_finite())
    {
        Some((j, z)) => Err(SimulationError::NonFinite {
            pass: state.passes_done,
            point: j,
            value: *z,
        }),
        None => Ok(()),
    }
}

/// The true profile z 2^e (m) of a scaled profile `z` (m) with exponent
/// `log2_scale` e, where every value of it is exactly representable (e = 0,
/// or |e| < 1000 with every non-zero z 2^e a normal double that divides
/// back to z); `None` where it is not (write z and e instead).
///
/// # Example
/// ```
/// use corrugation::multipass::exact_true_profile;
/// assert_eq!(exact_true_profile(&[1.5, -0.25], 3), Some(vec![12.0, -2.0]));
/// assert_eq!(exact_true_profile(&[1.0], 2000), None);
/// assert_eq!(exact_true_profile(&[1e300], 100), None); // overflows
/// ```
pub fn exact_true_profile(z: &[f64], log2_scale: i64) -> Option<Vec<f64>> {
    let factor = 2f64.powi(log2_scale.clamp(-2000, 2000) as i32);
    let exact = log2_scale == 0
        || (log2_scale.abs() < 1000
            && z.iter()
                .all(|v| *v == 0.0 || ((v * factor).is_normal() && (v * factor) / factor == *v)));
    exact.then(|| z.iter().map(|v| v * factor).collect())
}

/// The true profile z 2^e (m) of a scaled profile: exact powers of two for
/// |e| < 1000 (overflowing to infinity where z 2^e is beyond a double),
/// else z e^{e ln 2}.
pub fn true_profile(profile: Vec<f64>, log2_scale: i64) -> Vec<f64> {
    if log2_scale == 0 {
        return profile;
    }
    if log2_scale.abs() < 1000 {
        let factor = 2f64.powi(log2_scale as i32);
        return profile.into_iter().map(|v| v * factor).collect();
    }
    let s = (log2_scale as f64 * std::f64::consts::LN_2).exp();
    profile.into_iter().map(|v| v * s).collect()
}

/// The accelerated-wear error of a run, under the keys of `simulate
/// --summary`'s `acceleration` object: [`AcceleratedWearError`] with the
/// accelerated gain and the exact error taken at the real model's growth
/// peak (ln amplitude, and 100 (e^err - 1) %).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct AccelerationSummary {
    /// F.
    pub factor: f64,
    /// Real passes N.
    pub real_passes: f64,
    /// The real model's growth peak, Hz.
    pub peak_frequency_hz: f64,
    /// ln gain of the real model at its peak.
    pub log_gain_real: f64,
    /// ln gain of the accelerated model at the real peak.
    pub log_gain_accelerated: f64,
    /// The exact error there, ln amplitude.
    pub exact_error_ln: f64,
    /// The same in percent of amplitude.
    pub exact_error_percent: f64,
    /// Eq (36)'s estimate, percent.
    pub eq36_estimate_percent: f64,
    /// The peak's sharpness ratio.
    pub sharpness_ratio: f64,
}

impl From<&AcceleratedWearError> for AccelerationSummary {
    fn from(e: &AcceleratedWearError) -> Self {
        AccelerationSummary {
            factor: e.factor,
            real_passes: e.real_passes,
            peak_frequency_hz: e.peak_frequency_hz,
            log_gain_real: e.log_gain_real,
            log_gain_accelerated: e.log_gain_accelerated_at_real_peak,
            exact_error_ln: e.exact_log_error_at_real_peak,
            exact_error_percent: 100.0 * e.exact_log_error_at_real_peak.exp_m1(),
            eq36_estimate_percent: e.paper_estimate_percent,
            sharpness_ratio: e.sharpness,
        }
    }
}

/// The summary of a run (the keys of `simulate --summary`, in order).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SimulationSummary {
    /// Model passes run.
    pub model_passes: usize,
    /// Real passes they stand for (model passes x F).
    pub real_passes: f64,
    /// Grid points.
    pub points: usize,
    /// Grid spacing, m.
    pub dx: f64,
    /// points x dx, m.
    pub track_length: f64,
    /// V, m/s.
    pub mean_speed: f64,
    /// F K_b.
    pub wear_gain_per_model_pass: f64,
    /// The accelerated-wear error (F > 1).
    pub acceleration: Option<AccelerationSummary>,
    /// Mean of the speed ratios.
    pub speed_ratio_mean: f64,
    /// Their standard deviation (population).
    pub speed_ratio_std: f64,
    /// ln of the scale factor of the final profile.
    pub log_scale: f64,
    /// ln max |z| of the true final profile (ln m).
    pub log_max_abs_profile: f64,
    /// Whether the profile was written scaled.
    pub output_scaled: bool,
    /// The band peak after the last pass.
    pub final_band_peak: Option<BandPeak>,
    /// `modes` or `sections`.
    pub model_form: &'static str,
    /// Modes or sections.
    pub model_terms: usize,
    /// The fitted model's band, Hz.
    pub fit_band_hz: Option<[f64; 2]>,
    /// The contact filter's name.
    pub contact_filter: &'static str,
    /// The kernel's name.
    pub kernel: String,
    /// The moving wheels and their ring (a moving run only; absent
    /// otherwise, so a fixed-contact summary keeps its keys).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub moving: Option<MovingSummary>,
}

/// The moving wheels of a run and the ring they roll over (`simulate
/// --moving --summary`'s `moving` object).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct MovingSummary {
    /// Wheels of the train.
    pub wheels: usize,
    /// Each wheel's offset behind the first on the grid, m.
    pub wheel_offsets_m: Vec<f64>,
    /// Each wheel's wear gain per model pass K_b.
    pub wheel_wear_gains: Vec<f64>,
    /// `discrete` or `continuous`.
    pub support: &'static str,
    /// The band the ring resolves, Hz.
    pub band_hz: [f64; 2],
    /// The ring's bays N.
    pub ring_bays: usize,
    /// Its length N L, m.
    pub ring_length_m: f64,
    /// Elements per bay.
    pub elements_per_bay: usize,
    /// The modes' cutoff, Hz.
    pub cutoff_hz: f64,
    /// Real modes integrated (a causal ring's real modes are the basis of
    /// its complex ones).
    pub real_modes: usize,
    /// The track's damping law: `hysteretic` (the modes damped one by one,
    /// eq (MW4)) or `causal` (the complex modes, eq (MW17)).
    pub damping: &'static str,
    /// Complex first-order modes integrated (0 on a hysteretic ring).
    pub complex_modes: usize,
    /// The relaxation terms of the pad's and the ballast's fitted laws (eq
    /// (MW15); empty on a hysteretic ring).
    pub relaxation_terms: Vec<usize>,
    /// The largest relative error of the fitted laws over their band
    /// (`None` on a hysteretic ring).
    pub relaxation_fit_error: Option<f64>,
}

impl MovingSummary {
    /// The summary of `m`.
    pub fn of(m: &MovingModel) -> Self {
        let (pass, ring) = (m.pass(), m.pass().ring());
        let o = ring.options();
        let wheels = pass.wheels();
        MovingSummary {
            wheels: wheels.len(),
            wheel_offsets_m: wheels.iter().map(|w| w.0).collect(),
            wheel_wear_gains: wheels.iter().map(|w| w.1.wear_gain).collect(),
            support: match ring.track().kind {
                crate::track::SupportKind::Discrete => "discrete",
                crate::track::SupportKind::Continuous => "continuous",
            },
            band_hz: m.band_hz(),
            ring_bays: o.bays,
            ring_length_m: ring.length(),
            elements_per_bay: o.elements_per_bay,
            cutoff_hz: o.cutoff_hz,
            real_modes: pass.mode_count(),
            damping: ring.track().damping.name(),
            complex_modes: pass.complex_mode_count(),
            relaxation_terms: ring.causal_damping().map_or(Vec::new(), |c| {
                c.laws()[1..].iter().map(|l| l.terms().len()).collect()
            }),
            relaxation_fit_error: ring
                .causal_damping()
                .map(|c| c.laws().iter().map(|l| l.error()).fold(0.0, f64::max)),
        }
    }
}

impl PreparedSimulation {
    /// The summary of `run` (finished), with the accelerated-wear error
    /// `acceleration` ([`PreparedSimulation::acceleration_error`]) and
    /// whether the front end wrote the profile scaled.
    pub fn summary(
        &self,
        run: &SimulationRun,
        acceleration: Option<&AcceleratedWearError>,
        output_scaled: bool,
    ) -> SimulationSummary {
        let (r, state) = (&self.request, &run.state);
        let total = r.speeds.len();
        let mean = r.speeds.iter().sum::<f64>() / total.max(1) as f64;
        let var = r
            .speeds
            .iter()
            .map(|a| (a - mean) * (a - mean))
            .sum::<f64>()
            / total.max(1) as f64;
        let max_abs = state.profile.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let points = r.initial.len();
        SimulationSummary {
            model_passes: total,
            real_passes: total as f64 * r.acceleration,
            points,
            dx: r.dx,
            track_length: points as f64 * r.dx,
            mean_speed: self.model.mean_speed(),
            wear_gain_per_model_pass: match &self.model {
                PassModel::Modal(m) => m.wear_gain,
                PassModel::Moving(m) => m.pass().wheel().wear_gain,
            },
            acceleration: acceleration.map(AccelerationSummary::from),
            speed_ratio_mean: mean,
            speed_ratio_std: var.sqrt(),
            log_scale: state.log_scale(),
            log_max_abs_profile: max_abs.ln() + state.log_scale(),
            output_scaled,
            final_band_peak: run.band_peaks.last().copied().filter(|p| p.pass == total),
            model_form: match &self.model {
                PassModel::Modal(m) if m.is_fitted() => "sections",
                PassModel::Modal(_) => "modes",
                PassModel::Moving(_) => "moving",
            },
            model_terms: match &self.model {
                PassModel::Modal(m) => m.sections().len(),
                PassModel::Moving(m) => m.pass().mode_count(),
            },
            fit_band_hz: self.model.modal().and_then(|m| m.fit_band_hz()),
            contact_filter: match &self.model {
                PassModel::Modal(m) => m.filter().name(),
                PassModel::Moving(m) => m.pass().contact_filter().name(),
            },
            kernel: self.kernel.clone(),
            moving: match &self.model {
                PassModel::Moving(m) => Some(MovingSummary::of(m)),
                PassModel::Modal(_) => None,
            },
        }
    }
}
