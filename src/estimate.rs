//! Work estimates: the memory (bytes) and time (s) of every command's work,
//! from its sizes, before the work starts, with one set of calibrated
//! constants. A front end compares them with its limits (the command line's
//! `--max-memory` and `--allow-long`) and says what it refuses.
//!
//! Every time constant was measured on this project's 2-core development
//! machine (the release build unless said) and rounded to the safe side; a
//! memory figure counts the arrays and the output text a run holds, plus
//! [`PROGRAM_BYTES`] for the program.
//!
//! # Example
//! A 30,000-point track through 20,000 passes of the example model's two
//! modes on the fast kernel with two threads: 1.2e12 mode-steps at 2e9 per
//! second and thread.
//! ```
//! use corrugation::ModalModel;
//! use corrugation::estimate::{SimulationSize, simulation};
//! use corrugation::multipass::Simd;
//! let m = ModalModel::example(1e-4);
//! let size = SimulationSize { points: 30_000, passes: 20_000, snapshots: 0, peak_rows: 0, threads: 2 };
//! let e = simulation(&m, 2e-4, Simd::Avx2, &size);
//! assert!((e.seconds - 0.3).abs() < 1e-12);
//! assert!(e.bytes > 5e7 && e.bytes < 6e7);
//! ```

use crate::analytic::Precision;
use crate::modal::ModalModel;
use crate::multipass::Simd;
use crate::pass::ContactFilter;

/// The memory (bytes) and time (s) a piece of work is estimated at.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WorkEstimate {
    /// Memory, bytes.
    pub bytes: f64,
    /// Time on this machine, s.
    pub seconds: f64,
}

/// Memory of the program itself, bytes.
pub const PROGRAM_BYTES: f64 = 5e7;

/// Mode-steps (grid points x passes x modes) per second of the fast kernel
/// on one core (30,000 points x 20,000 passes x 2 modes in 0.6 s of CPU;
/// about 4e9 with the two-thread pipeline; a fitted track of 22 sections
/// runs faster per mode-step).
pub const MODE_STEPS_PER_SECOND_PER_THREAD: f64 = 2e9;

/// Mode-steps per second of the one-pass reference (one thread), which
/// runs a model with the contact filter on and `--simd scalar`: 3.9e8 to
/// 4.4e8 measured (`cargo bench --bench simulate`, reference cases).
pub const REFERENCE_MODE_STEPS_PER_SECOND: f64 = 3e8;

/// Multiply-adds per second of the contact filter's two convolutions per
/// pass (grid points x weights each): 4.1e9 measured (30,000 points x 107
/// weights x 2 in 1.57 ms).
pub const FILTER_MULTIPLY_ADDS_PER_SECOND: f64 = 3e9;

/// Mode-steps per second of the single nonlinear (Hertz) pass (one core;
/// about 1.5e8 measured, rounded down). It runs the last pass three times
/// over with its step-doubling estimate.
pub const HERTZ_MODE_STEPS_PER_SECOND: f64 = 1e8;

/// The same for the wavefront over passes that runs all but the last Hertz
/// pass (about 2.5 times the single pass, measured; rounded down).
pub const HERTZ_WAVEFRONT_MODE_STEPS_PER_SECOND: f64 = 2e8;

/// The sizes of a `simulate` run (the linear contact).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SimulationSize {
    /// Grid points.
    pub points: usize,
    /// Model passes.
    pub passes: usize,
    /// Snapshot profiles held until the end.
    pub snapshots: usize,
    /// Band-peak rows recorded.
    pub peak_rows: usize,
    /// Threads asked for (0: up to two).
    pub threads: usize,
}

/// The passes' kernel as the simulator chooses it: the one-pass reference
/// (with the contact filter's weights) or the fast wavefront.
fn reference_weights(model: &ModalModel, dx: f64, simd: Simd) -> Option<usize> {
    let filter_weights = match model.filter() {
        ContactFilter::None => 0,
        ContactFilter::Hertz { semi_axis } => {
            crate::pass::time_domain::hertz_weight_count(semi_axis, dx)
        }
    };
    (filter_weights > 0 || simd.resolve().ok() == Some(Simd::Scalar)).then_some(filter_weights)
}

/// The work of a simulation of `model` on the grid `dx` (m) with the
/// instruction set `simd`. Memory: per grid point the initial profile, the
/// state, the scratch buffer and the checkpoint's copy (8 bytes each), the
/// checkpoint's text (~24), the spectrum's buffers and text (~64) and ~48
/// bytes of CSV text for the final profile and each snapshot; per pass the
/// speed ratio and its coefficients (~16 + 32 per mode); 100 bytes per
/// band-peak row. Time: points x passes x modes at
/// [`MODE_STEPS_PER_SECOND_PER_THREAD`] per thread (up to two) on the fast
/// kernel, at [`REFERENCE_MODE_STEPS_PER_SECOND`] on the reference, plus
/// the filter's two convolutions per pass (each
/// [`crate::pass::convolution::convolution_cost`] multiply-add
/// equivalents) at [`FILTER_MULTIPLY_ADDS_PER_SECOND`].
pub fn simulation(model: &ModalModel, dx: f64, simd: Simd, size: &SimulationSize) -> WorkEstimate {
    let (n, p) = (size.points as f64, size.passes as f64);
    let m = model.sections().len().max(1) as f64;
    let bytes = n * (32.0 + 24.0 + 64.0 + 48.0 * (1.0 + size.snapshots as f64))
        + p * (16.0 + 32.0 * m)
        + 100.0 * size.peak_rows as f64
        + PROGRAM_BYTES;
    let threads = if size.threads == 0 {
        2.0
    } else {
        size.threads.min(2) as f64
    };
    let seconds = match reference_weights(model, dx, simd) {
        None => n * p * m / (MODE_STEPS_PER_SECOND_PER_THREAD * threads),
        Some(weights) => {
            n * p * m / REFERENCE_MODE_STEPS_PER_SECOND
                + 2.0 * p * crate::pass::convolution::convolution_cost(size.points, weights)
                    / FILTER_MULTIPLY_ADDS_PER_SECOND
        }
    };
    WorkEstimate { bytes, seconds }
}

/// The work of `passes` Hertz passes over `points` grid points of a model
/// of `modes` modes (or sections): all but the last on the wavefront
/// ([`HERTZ_WAVEFRONT_MODE_STEPS_PER_SECOND`]) where `wavefront`, else one
/// after another ([`HERTZ_MODE_STEPS_PER_SECOND`]: a fitted model's
/// sections with velocity terms), the last three times over
/// ([`HERTZ_MODE_STEPS_PER_SECOND`]); seven arrays and ~96 bytes of text
/// per point.
pub fn hertz_simulation(
    points: usize,
    passes: usize,
    modes: usize,
    wavefront: bool,
) -> WorkEstimate {
    let (n, p) = (points as f64, passes as f64 + 2.0);
    let rate = if wavefront {
        HERTZ_WAVEFRONT_MODE_STEPS_PER_SECOND
    } else {
        HERTZ_MODE_STEPS_PER_SECOND
    };
    WorkEstimate {
        bytes: n * (7.0 * 8.0 + 96.0) + PROGRAM_BYTES,
        seconds: n * modes as f64 * (p / rate + 3.0 / HERTZ_MODE_STEPS_PER_SECOND),
    }
}

/// Mode-steps per second of the moving pass on this machine, per wheel
/// (docs/model.md, "The moving wheel", Cost: 150,000 steps of 246 modes in
/// 77-81 ms on a quiet machine with the sweeps in AVX2 registers, 4.6e8;
/// halved for a machine shared with other work and for a CPU without
/// AVX2, whose plain loops take 1.3 times as long).
pub const MOVING_MODE_STEPS_PER_SECOND: f64 = 2.3e8;

/// The memory of a moving run of `points` x `passes` with `snapshots`
/// snapshots: the profile, each wheel's forces and the snapshots (8 bytes a
/// point, four arrays and one a snapshot) and the speeds (8 bytes a pass),
/// checked before the speeds are drawn.
///
/// # Example
/// ```
/// let e = corrugation::estimate::moving_memory(1000, 2, 50);
/// assert_eq!(e.bytes, 8.0 * (1000.0 * 6.0 + 50.0));
/// ```
pub fn moving_memory(points: usize, snapshots: usize, passes: usize) -> WorkEstimate {
    WorkEstimate {
        bytes: 8.0 * (points as f64 * (4.0 + snapshots as f64) + passes as f64),
        seconds: 0.0,
    }
}

/// The time of a moving run: `points` x `passes` x `modes` mode-steps for
/// each of `wheels` wheels at [`MOVING_MODE_STEPS_PER_SECOND`].
///
/// # Example
/// The cost of docs/model.md: 150,000 steps of 246 modes, one wheel.
/// ```
/// let e = corrugation::estimate::moving_time(1500, 100, 246, 1);
/// assert!((e.seconds - 0.160_434_782_608_695_65).abs() < 1e-12);
/// ```
pub fn moving_time(points: usize, passes: usize, modes: usize, wheels: usize) -> WorkEstimate {
    let steps = points as f64 * passes as f64 * modes as f64;
    WorkEstimate {
        bytes: 0.0,
        seconds: steps * wheels as f64 / MOVING_MODE_STEPS_PER_SECOND,
    }
}

/// Seconds per (2 M n_d) x (n_d M) residue-product step of the analytic
/// solution, double precision (table1 model, 2 modes: 3,000 distinct speeds
/// built in 1.9 s).
pub const ANALYTIC_BUILD_SECONDS: f64 = 2.6e-8;

/// Seconds per output point and pole of the analytic solution (1,000
/// speeds at 30,000 points in 2.7 s).
pub const ANALYTIC_POINT_POLE_SECONDS: f64 = 2.5e-8;

/// Seconds per pole pair of the grouping at its worst (poles on one line:
/// 40,000 poles of 10,000 speeds grouped in 20 s).
pub const ANALYTIC_GROUP_SECONDS: f64 = 1.25e-8;

/// Double-double against double (docs/model.md, "Analytic solutions" 5).
pub const DOUBLE_DOUBLE_FACTOR: f64 = 15.0;

/// The work of the analytic solution's residue sums for `modes` modes (or
/// sections) M, the passes `speeds` (n_d distinct) and `points` output
/// positions, in `precision` (`None`: double, then double-double, the
/// worst case of `auto`): 2 M n_d + 2 poles, each set up with a product
/// over the n_d speeds; each output point sums every pole. Memory: the
/// series (~400 bytes per pass and pole order), the expansion's terms
/// (~8 kB per pole), the positions and results (~150 bytes per point).
pub fn analytic(
    modes: usize,
    speeds: &[f64],
    points: usize,
    precision: Option<Precision>,
) -> WorkEstimate {
    let mut sorted = speeds.to_vec();
    sorted.sort_by(f64::total_cmp);
    sorted.dedup();
    let (m, n_d, n) = (modes as f64, sorted.len() as f64, speeds.len() as f64);
    let poles = 2.0 * m * n_d + 2.0;
    let bytes = 400.0 * (2.0 * m * n) + 8e3 * poles + 150.0 * points as f64 + PROGRAM_BYTES;
    let double = ANALYTIC_BUILD_SECONDS * poles * n_d * m
        + ANALYTIC_POINT_POLE_SECONDS * points as f64 * poles
        + ANALYTIC_GROUP_SECONDS * poles * poles;
    let factor = match precision {
        Some(Precision::Double) => 1.0,
        Some(Precision::DoubleDouble) => DOUBLE_DOUBLE_FACTOR,
        None => 1.0 + DOUBLE_DOUBLE_FACTOR,
    };
    WorkEstimate {
        bytes,
        seconds: double * factor,
    }
}

/// Memory of `receptance`, bytes per frequency and receptance computed:
/// the three f64 columns (24), the complex value (16) and their text,
/// about 26 characters a number, rounded up.
pub const RECEPTANCE_BYTES_PER_POINT: f64 = 120.0;

/// Time of a modelled receptance, seconds per frequency: `cargo bench
/// --bench track` measured 2,000 frequencies of the discrete example track
/// in 25.8 ms (1.3e-5 s each, 2 shared cores); twice that, for the output
/// rows and a slower machine.
pub const MODELLED_RECEPTANCE_SECONDS_PER_POINT: f64 = 2.6e-5;

/// Time of a measured receptance, seconds per frequency: a binary search
/// and one interpolation, and the formatting of a row.
pub const MEASURED_RECEPTANCE_SECONDS_PER_POINT: f64 = 2e-6;

/// The work of `curves` receptances at `points` frequencies each, of a
/// modelled track (`modelled`) or a measured table.
pub fn receptance(points: usize, curves: usize, modelled: bool) -> WorkEstimate {
    let per_point = if modelled {
        MODELLED_RECEPTANCE_SECONDS_PER_POINT
    } else {
        MEASURED_RECEPTANCE_SECONDS_PER_POINT
    };
    let (n, c) = (points as f64, curves as f64);
    WorkEstimate {
        bytes: RECEPTANCE_BYTES_PER_POINT * n * c,
        seconds: per_point * n * c,
    }
}

/// Time of one point of a growth sweep on a track, seconds: the adaptive
/// growth analysis on the tabulated receptances; 33 ms a point measured
/// (normal spread, std up to 0.1, the 60E1 example track; dev build, 2-core
/// machine under load), rounded up.
pub const TRACK_SWEEP_SECONDS_PER_POINT: f64 = 0.05;

/// Time of one point of a sweep on a fitted model, seconds per section: 54
/// ms a point measured with 22 sections (normal spread; dev build, 2-core
/// machine under load), 2.5 ms a section, rounded up.
pub const FITTED_SWEEP_SECONDS_PER_POINT_SECTION: f64 = 3e-3;

/// Memory of one sweep point, bytes (the result and its JSON text, ~0.5 KB
/// measured), rounded up.
pub const SWEEP_POINT_BYTES: f64 = 700.0;

/// The work of a sweep of `points` on a track.
pub fn track_sweep(points: usize) -> WorkEstimate {
    let n = points as f64;
    WorkEstimate {
        bytes: SWEEP_POINT_BYTES * n,
        seconds: TRACK_SWEEP_SECONDS_PER_POINT * n,
    }
}

/// The factor by which a train of `wheels` wheels multiplies the time of
/// an analysis of one wheel on the same track: the search grid is finer by
/// `grid_ratio` (the receptance's step over the train's,
/// [`crate::pass::train::TrainTransfer::grid_step`]), and each evaluation
/// is a dense solve of `wheels` equations, measured at about 1.5 times one
/// wheel's for 2 wheels; taken as 1 + wheels^3 / 8 (rounded up).
pub fn train_factor(wheels: usize, grid_ratio: f64) -> f64 {
    let n = wheels as f64;
    grid_ratio.max(1.0) * (1.0 + n * n * n / 8.0)
}

/// A sweep of `points` on a modal or fitted `model` with `threads` threads
/// ([`fitted_sweep`] for a fitted model, else [`modal_sweep`]).
pub fn model_sweep(model: &ModalModel, points: usize, threads: usize) -> WorkEstimate {
    if model.is_fitted() {
        return fitted_sweep(points, model.fit_sections().len());
    }
    modal_sweep(points, model.modes().len(), threads)
}

/// The work of a sweep of `points` on the pass `prepared` (the one sweep of
/// every source): [`model_sweep`] on a modal or fitted model, else
/// [`track_sweep`], scaled to a train ([`train_work`]).
pub fn sweep_of(
    prepared: &crate::growth::build::PreparedPass,
    points: usize,
    threads: usize,
) -> WorkEstimate {
    if let Some(model) = prepared.model() {
        return model_sweep(model, points, threads);
    }
    let one = track_sweep(points);
    match prepared.train() {
        Some((t, band)) => train_work(one, &t.transfer, band),
        None => one,
    }
}

/// One wheel's estimate `one` of an analysis scaled to the train `tf`
/// searched over `band` ([`train_factor`]: the grid step of the train at
/// the band's top frequency against its receptance table's step).
pub fn train_work(
    one: WorkEstimate,
    tf: &crate::pass::train::TrainTransfer,
    band: &crate::growth::receptance::Band,
) -> WorkEstimate {
    let step = tf.grid_step(std::f64::consts::TAU * band.fmax_hz);
    let factor = train_factor(tf.wheels().len(), tf.receptance_step() / step);
    WorkEstimate {
        bytes: one.bytes,
        seconds: one.seconds * factor,
    }
}

/// Time of one point of a sweep on a modal model, seconds per mode on one
/// core: G_r of a normal spread takes 0.16 ms with 2 modes (release build,
/// 2-core development machine), uniform 0.09 ms; rounded up.
pub const MODAL_SWEEP_SECONDS_PER_POINT_MODE: f64 = 1e-4;

/// The work of a sweep of `points` on a modal model of `modes` modes, its
/// points shared by `threads` threads.
pub fn modal_sweep(points: usize, modes: usize, threads: usize) -> WorkEstimate {
    let n = points as f64;
    WorkEstimate {
        bytes: SWEEP_POINT_BYTES * n,
        seconds: n * MODAL_SWEEP_SECONDS_PER_POINT_MODE * modes as f64 / threads.max(1) as f64,
    }
}

/// The work of a sweep of `points` on a fitted model of `sections` sections.
pub fn fitted_sweep(points: usize, sections: usize) -> WorkEstimate {
    let n = points as f64;
    WorkEstimate {
        bytes: SWEEP_POINT_BYTES * n,
        seconds: FITTED_SWEEP_SECONDS_PER_POINT_SECTION * n * sections.max(1) as f64,
    }
}

/// Time of the fit of D(s) (a track's model), seconds per sample at
/// largest order 40: 3.5 ms measured (3,200 samples, 11.1 s, the 60E1
/// example track; dev build, 2-core machine under load), rounded up.
pub const FIT_SECONDS_PER_SAMPLE: f64 = 5e-3;

/// Memory of the fit, bytes per sample at largest order 40: 2.1 KB
/// measured (peak resident size, 400 against 3,200 samples), rounded up.
pub const FIT_BYTES_PER_SAMPLE: f64 = 3000.0;

/// The work of the fit of D(s) on `samples` samples up to order
/// `max_order`: memory growing with the largest order, time with its cube
/// (each order tried is a least-squares solve of samples x order
/// unknowns), never below those at order 40.
pub fn fit(samples: usize, max_order: usize) -> WorkEstimate {
    let n = samples as f64;
    let k = (max_order as f64 / 40.0).max(1.0);
    WorkEstimate {
        bytes: FIT_BYTES_PER_SAMPLE * n * k,
        seconds: FIT_SECONDS_PER_SAMPLE * n * k.powi(3),
    }
}

/// ln|A| evaluations per second and thread (the example model's two
/// modes, release build, under load: 0.2..5 took 34 s for about 3.9e9
/// evaluations on 2 threads).
pub const EVALUATIONS_PER_SECOND: f64 = 5e7;

/// Seconds per unit of simplex work (rows x atoms x (rows + atoms) per
/// solve; measured: 2001 atoms, 766 rows, 6 solves in about 40 s).
pub const SIMPLEX_SECONDS: f64 = 1.6e-9;

/// The seconds of an optimisation or a site assessment of `evaluations`
/// ln|A| evaluations and `simplex` simplex work on `threads` threads.
pub fn evaluation_seconds(evaluations: f64, simplex: f64, threads: usize) -> f64 {
    evaluations / (EVALUATIONS_PER_SECOND * threads.max(1) as f64) + SIMPLEX_SECONDS * simplex
}

/// Memory of `response`, bytes per frequency: three f64 columns (24) and
/// their text, about 26 characters a number, rounded up (97 bytes a point
/// measured at 4e6 points, JSON).
pub const RESPONSE_BYTES_PER_POINT: f64 = 110.0;

/// Time of `response`, seconds per frequency (the formatting of a row):
/// 0.3 us (JSON) to 1.1 us (CSV) a point with 2 modes, under load.
pub const RESPONSE_SECONDS_PER_POINT: f64 = 1.2e-6;

/// Time of `response`, seconds per frequency and mode (ln|A| in all modes).
pub const RESPONSE_SECONDS_PER_MODE: f64 = 5e-8;

/// Time of `response` on a track, seconds per frequency: one driving-point
/// receptance of a discrete track by the periodic (Floquet) solution, an
/// upper bound (the `track` bench computes 2,000 in well under a second).
pub const TRACK_RESPONSE_SECONDS_PER_POINT: f64 = 1e-3;

/// The work of `response` at `points` frequencies: of a modal model of
/// `modes` modes, or of a track (`modes` = `None`).
pub fn response(points: usize, modes: Option<usize>) -> WorkEstimate {
    let n = points as f64;
    let per_point = match modes {
        Some(m) => RESPONSE_SECONDS_PER_POINT + RESPONSE_SECONDS_PER_MODE * m as f64,
        None => RESPONSE_SECONDS_PER_POINT + TRACK_RESPONSE_SECONDS_PER_POINT,
    };
    WorkEstimate {
        bytes: RESPONSE_BYTES_PER_POINT * n,
        seconds: n * per_point,
    }
}

/// The work of `response` at `points` frequencies on `source`, alone or
/// with the train `train` derived on its track: [`response`] on the
/// model's modes (or on the track), the time scaled by [`train_factor`] of
/// the train's wheels (one grid).
///
/// # Example
/// ```
/// use corrugation::estimate::{response, response_of};
/// use corrugation::growth::source::Source;
/// let m = corrugation::physical::table1_model();
/// let modes = m.modes().len();
/// assert_eq!(response_of(&Source::Model(m), None, 400), response(400, Some(modes)));
/// ```
pub fn response_of(
    source: &crate::growth::source::Source,
    train: Option<&crate::physical::train::TrainDerivation>,
    points: usize,
) -> WorkEstimate {
    let modes = match source {
        crate::growth::source::Source::Model(m) => Some(m.modes().len()),
        crate::growth::source::Source::Track(_) => None,
    };
    let mut e = response(points, modes);
    if let Some(t) = train {
        e.seconds *= train_factor(t.transfer.wheels().len(), 1.0);
    }
    e
}
