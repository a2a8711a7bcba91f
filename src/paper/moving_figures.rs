//! Figure 19 and the report's sections "The moving wheel on a real track"
//! and "Against observations" (docs/model.md, "The study with the moving
//! wheel"): the study of figs 15-17 redone with the wheel rolling over the
//! sleepers ([`crate::pass::moving`]) instead of standing at one place in
//! the bay.
//!
//! The track, wheel, contact and wear are those of figs 15-17 (the
//! embedded [`TRACK_FILE`]: 60E1 on discrete supports every 0.6 m, Table
//! 1's wheel, K_b per real pass, the Hertz filter), the track as the ring
//! of [`Ring`] that resolves [`RING_BAND_HZ`]. For a wavelength lambda at
//! speed V the moving pass runs over cos(k x) and sin(k x) (k = 2 pi /
//! lambda) and over the smooth rail, on a grid of [`Window`]; the
//! compression per unit profile c(x) = (z'(x) - z(x) - z'_0(x)) / K_b of
//! the complex profile e^{ikx} (eq (MW10), the smooth pass z'_0
//! subtracted: the model is linear in z), times e^{-ikx}, is bay-periodic
//! once the start has died out. Its mean over whole bays is the growth of
//! the wavelength itself, ln|1 + K_b H(k)^2 c_0| per pass (eq (MS1)); its
//! mean over a twelfth of the bay the local growth at that place (eq
//! (MS2)).
//!
//! * **Fig 19a**: the growth per pass against the frequency at mean
//!   speed: the moving wheel (at the frequencies of [`pass_grid`], and between
//!   them by eq (MS3)), a bogie (per wheel), against the fixed-position
//!   model of figs 15-17 at midspan, above a sleeper and bay-averaged.
//! * **Fig 19b**: the growth against the position in the bay at the
//!   fastest-growing and at the pinned-pinned wavelength, against the
//!   fixed-position model at each `contact_position`.
//! * **Fig 19c**: the expected growth under a normal speed spread of 5 %
//!   (eq (MS4)), moving against fixed-position, and the grind-interval
//!   factors.

use crate::numeric::par;
use num_complex::Complex64;

use crate::contact_filter::ContactFilter;
use crate::error::{Error, Result};
use crate::figures::{Curve, CurveStyle, Figure};
use crate::pass::moving::{MovingPass, MovingWheel};
use crate::pass::receptance::{BayPosition, RailReceptance, ReceptanceTransfer, WheelReceptance};
use crate::physical::track::{TrackDerivation, derive_track};
use crate::track::moving::{Ring, RingOptions};
use crate::track::summary::frequency_grid;
use crate::track::{DampingLaw, Track};

use super::track_figures::{CLAIM_STD, TRACK_FILE};
use super::{PaperRun, PaperSettings};

/// The study's band, Hz at mean speed (wavelengths 15 mm to 556 mm at
/// 22.22 m/s): the pinned-pinned band and the P2 resonance's.
pub const BAND_HZ: [f64; 2] = [40.0, 1480.0];

/// The band the ring resolves: [`BAND_HZ`] at the slowest and the fastest
/// of [`SPEED_RATIOS`].
pub const RING_BAND_HZ: [f64; 2] = [0.9 * BAND_HZ[0], 1.1 * BAND_HZ[1]];

/// The speed ratios at which the moving pass runs (the spread's
/// correction is interpolated between them, eq (MS3)).
pub const SPEED_RATIOS: [f64; 3] = [0.9, 1.0, 1.1];

/// The frequencies of the moving pass: [`PASS_GRID`]'s counts of
/// log-spaced points over 40-800 Hz and over 800-1480 Hz (the
/// pinned-pinned band, where the moving wheel departs from the stationary
/// one within a few per cent in f).
pub const PASS_GRID: [usize; 2] = [10, 14];

/// The bogie runs at every third frequency of the pass grid.
pub const BOGIE_EVERY: usize = 3;

/// The pass grid's split, Hz.
pub const PASS_SPLIT_HZ: f64 = 800.0;

/// The moving passes' frequencies at the pass's own speed, Hz:
/// [`PASS_GRID`] over [`BAND_HZ`] (halved with `quick`).
pub fn pass_grid(quick: bool) -> Vec<f64> {
    let [lo, hi] = PASS_GRID.map(|n| if quick { n.div_ceil(2) } else { n });
    let mut f = frequency_grid(BAND_HZ[0], PASS_SPLIT_HZ, lo, true);
    f.extend(
        frequency_grid(PASS_SPLIT_HZ, BAND_HZ[1], hi + 1, true)
            .into_iter()
            .skip(1),
    );
    f
}

/// The fine grid of the stationary compressions and of the growth
/// spectra (log-spaced over [`BAND_HZ`] widened by a quarter).
pub const FINE: usize = 800;

/// The bogie of fig 18 (offsets, m).
pub const BOGIE: [f64; 2] = [0.0, 2.5];

/// How one moving pass is laid out.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Window {
    /// Grid points per wavelength (at least).
    pub points_per_wavelength: f64,
    /// The longest grid step, m.
    pub max_step: f64,
    /// Bays run before the window (the start dies out), beyond the
    /// wheels' spread.
    pub settle_bays: usize,
    /// Bays averaged.
    pub bays: usize,
    /// Positions in the bay (equal parts of it).
    pub positions: usize,
}

impl Window {
    /// The study's: 12 points per wavelength, steps of at most 5 mm, one
    /// bay to settle, two averaged, twelve places in the bay.
    pub const STUDY: Window = Window {
        points_per_wavelength: 12.0,
        max_step: 5e-3,
        settle_bays: 1,
        bays: 2,
        positions: 12,
    };

    /// Grid steps per bay for `wavelength` on bays of `spacing` (m): a
    /// whole number, so that every bay has the same points.
    pub fn steps_per_bay(&self, wavelength: f64, spacing: f64) -> usize {
        let dx = (wavelength / self.points_per_wavelength).min(self.max_step);
        (spacing / dx).ceil().max(1.0) as usize
    }
}

/// The study's track, wheel and ring.
#[derive(Debug, Clone)]
pub struct MovingSetup {
    /// The derivation of [`TRACK_FILE`].
    pub derivation: TrackDerivation,
    /// Its track (discrete supports).
    pub track: Track,
    /// The ring resolving `band_hz` of [`MovingSetup::new`].
    pub ring: Ring,
    /// One wheel's pass on `ring`, whose ring and complex modes the
    /// study's passes share ([`MovingPass::on_grid`]).
    pub pass: MovingPass,
    /// The wheel, with a wear gain of 1 (the passes give the compression;
    /// the growth applies K_b).
    pub wheel: MovingWheel,
    /// K_b per real pass.
    pub wear_gain: f64,
    /// The mean speed V, m/s.
    pub speed: f64,
    /// The contact filter H(k).
    pub filter: ContactFilter,
}

impl MovingSetup {
    /// [`TRACK_FILE`] with its ring for `band_hz` (Hz, at the pass speeds).
    pub fn new(band_hz: [f64; 2]) -> Result<MovingSetup> {
        MovingSetup::with_damping(band_hz, DampingLaw::Hysteretic)
    }

    /// [`MovingSetup::new`] with the track's damping law `damping` (its
    /// ring by [`Ring::of_track`], a causal law fitted from the band's
    /// bottom).
    pub fn with_damping(band_hz: [f64; 2], damping: DampingLaw) -> Result<MovingSetup> {
        let derivation = derive_track(TRACK_FILE, None, None)?;
        let tf = &derivation.transfer;
        let RailReceptance::Track { track, .. } = tf.rail() else {
            return Err(Error::refused("the moving study needs a modelled track"));
        };
        let WheelReceptance::Rigid { mass } = tf.wheel() else {
            return Err(Error::refused("the moving study needs a rigid wheel"));
        };
        let track = Track { damping, ..*track };
        let ring = Ring::of_track(&track, RingOptions::for_band(&track, band_hz)?, band_hz[0])?;
        let wheel = MovingWheel {
            contact_stiffness: tf.contact_stiffness(),
            mass: *mass,
            load: derivation.parameters.wheel_load,
            wear_gain: 1.0,
        };
        let pass = MovingPass::new(ring.clone(), wheel, track.sleeper_spacing / 12.0)?;
        Ok(MovingSetup {
            pass,
            wear_gain: tf.wear_gain(),
            speed: tf.mean_speed(),
            filter: ContactFilter::Hertz {
                semi_axis: derivation.contact.semi_axis_rolling,
            },
            derivation,
            track,
            ring,
            wheel,
        })
    }

    /// The fixed-position pass transfer of figs 15-17 at `position`.
    pub fn fixed(&self, position: BayPosition) -> Result<ReceptanceTransfer> {
        self.fixed_on(self.track, position)
    }

    /// The same wheel, contact and wear on another `track`.
    pub fn fixed_on(&self, track: Track, position: BayPosition) -> Result<ReceptanceTransfer> {
        ReceptanceTransfer::new(
            self.wear_gain,
            self.wheel.contact_stiffness,
            self.speed,
            self.filter,
            WheelReceptance::Rigid {
                mass: self.wheel.mass,
            },
            RailReceptance::Track { track, position },
        )
    }

    /// ln|1 + K_b H(k)^2 c| (eq (MS1)) for the compression `c` at
    /// `wavelength` (m), as 0.5 log1p(2 Re w + |w|^2), w = K_b H^2 c (the
    /// form of [`ReceptanceTransfer::log_gain`]: accurate where |w| << 1).
    pub fn log_gain(&self, wavelength: f64, c: Complex64) -> f64 {
        let h = self.filter.gain(std::f64::consts::TAU / wavelength);
        let w = self.wear_gain * h * h * c;
        0.5 * (2.0 * w.re + w.norm_sqr()).ln_1p()
    }

    /// The stationary compression of the ring's own modal receptance at
    /// `x` (m past a sleeper), 1 / (1 + k_c (G_w + G_r(x))), G_w = -1 /
    /// (m_w w^2): the fixed-position model on the moving pass's track.
    pub fn ring_compression(&self, x: f64, frequency_hz: f64) -> Complex64 {
        let w = std::f64::consts::TAU * frequency_hz;
        let gw = -1.0 / (self.wheel.mass * w * w);
        let g = self.ring.pass_receptance(x, frequency_hz);
        1.0 / (1.0 + self.wheel.contact_stiffness * (g + gw))
    }

    /// The bay mean of [`MovingSetup::ring_compression`] (24-point
    /// midpoint rule): what the moving wheel gives as V -> 0.
    pub fn ring_mean_compression(&self, frequency_hz: f64) -> Complex64 {
        let l = self.track.sleeper_spacing;
        (0..24)
            .map(|i| self.ring_compression((i as f64 + 0.5) * l / 24.0, frequency_hz))
            .sum::<Complex64>()
            / 24.0
    }
}

/// The moving pass's answer at one wavelength and speed.
#[derive(Debug, Clone, PartialEq)]
pub struct MovingResponse {
    /// The frequency at this speed, Hz.
    pub frequency_hz: f64,
    /// The pass speed, m/s.
    pub speed: f64,
    /// The wavelength, m.
    pub wavelength: f64,
    /// c_0: the compression per unit profile averaged over whole bays,
    /// summed over the wheels (eq (MS1)).
    pub mean: Complex64,
    /// Per position in the bay: its mean place (m past a sleeper) and
    /// the compression there (eq (MS2)).
    pub local: Vec<(f64, Complex64)>,
}

/// The bays of one pass: (the window's first bay, all bays of the
/// profile) for wheels spread over `spread` m.
fn layout(window: &Window, spacing: f64, spread: f64) -> (usize, usize) {
    let behind = (spread / spacing - 1e-9).ceil().max(0.0) as usize;
    let start = window.settle_bays + behind;
    (start, start + window.bays + behind)
}

/// The profile after a pass of `wheels` (offsets, m) at `speed` (m/s)
/// over the smooth rail (z = 0), `per_bay` steps per bay, `bays` bays.
pub fn smooth_pass(
    setup: &MovingSetup,
    wheels: &[f64],
    speed: f64,
    per_bay: usize,
    bays: usize,
) -> Result<Vec<f64>> {
    let pass = train_pass(setup, wheels, per_bay)?;
    Ok(pass.run_train(speed, &vec![0.0; per_bay * bays])?.profile)
}

fn train_pass(setup: &MovingSetup, wheels: &[f64], per_bay: usize) -> Result<MovingPass> {
    let dx = setup.track.sleeper_spacing / per_bay as f64;
    let placed: Vec<(f64, MovingWheel)> = wheels.iter().map(|&o| (o, setup.wheel)).collect();
    setup.pass.on_grid(&placed, dx)
}

/// The moving pass of `wheels` (offsets, m) at `speed` (m/s) over the
/// wavelength of `frequency_hz` at that speed, laid out by `window`;
/// `smooth` the smooth rail's profile after the same pass
/// ([`smooth_pass`] with [`Window::steps_per_bay`] and the bays of the
/// layout), computed here where `None`.
pub fn moving_response(
    setup: &MovingSetup,
    wheels: &[f64],
    speed: f64,
    frequency_hz: f64,
    window: &Window,
    smooth: Option<&[f64]>,
) -> Result<MovingResponse> {
    let spacing = setup.track.sleeper_spacing;
    let wavelength = speed / frequency_hz;
    let per_bay = window.steps_per_bay(wavelength, spacing);
    let spread = wheels.last().copied().unwrap_or(0.0);
    let (start, bays) = layout(window, spacing, spread);
    let n = per_bay * bays;
    let owned;
    let smooth = match smooth {
        Some(s) if s.len() == n => s,
        Some(s) => {
            return Err(Error::invalid(
                "smooth",
                s.len(),
                format!("the smooth pass must have the layout's {n} points"),
            ));
        }
        None => {
            owned = smooth_pass(setup, wheels, speed, per_bay, bays)?;
            &owned
        }
    };
    let pass = train_pass(setup, wheels, per_bay)?;
    let dx = pass.dx();
    let k = std::f64::consts::TAU / wavelength;
    let cos: Vec<f64> = (0..n).map(|j| (k * j as f64 * dx).cos()).collect();
    let sin: Vec<f64> = (0..n).map(|j| (k * j as f64 * dx).sin()).collect();
    let after_cos = pass.run_train(speed, &cos)?.profile;
    let after_sin = pass.run_train(speed, &sin)?.profile;
    let mut sums = vec![(0.0, Complex64::new(0.0, 0.0), 0usize); window.positions];
    let mut mean = Complex64::new(0.0, 0.0);
    let (a, b) = (start * per_bay, (start + window.bays) * per_bay);
    for j in a..b {
        let c = Complex64::new(
            after_cos[j] - cos[j] - smooth[j],
            after_sin[j] - sin[j] - smooth[j],
        ) * Complex64::from_polar(1.0, -k * j as f64 * dx);
        mean += c;
        let i = j % per_bay;
        let slot = &mut sums[i * window.positions / per_bay];
        *slot = (slot.0 + i as f64 * dx, slot.1 + c, slot.2 + 1);
    }
    let local = sums
        .into_iter()
        .filter(|s| s.2 > 0)
        .map(|(x, c, m)| (x / m as f64, c / m as f64))
        .collect();
    Ok(MovingResponse {
        frequency_hz,
        speed,
        wavelength,
        mean: mean / (b - a) as f64,
        local,
    })
}

/// [`moving_response`] at every frequency of `frequency_hz` and every
/// speed of `speeds`, in parallel, the smooth passes shared by the
/// frequencies of one grid step; per speed, per frequency.
pub fn moving_responses(
    setup: &MovingSetup,
    wheels: &[f64],
    speeds: &[f64],
    frequency_hz: &[f64],
    window: &Window,
) -> Result<Vec<Vec<MovingResponse>>> {
    let spacing = setup.track.sleeper_spacing;
    let spread = wheels.last().copied().unwrap_or(0.0);
    let bays = layout(window, spacing, spread).1;
    let per = |v: f64, f: f64| window.steps_per_bay(v / f, spacing);
    let mut keys: Vec<(usize, usize)> = Vec::new();
    for (s, &v) in speeds.iter().enumerate() {
        for &f in frequency_hz {
            if !keys.contains(&(s, per(v, f))) {
                keys.push((s, per(v, f)));
            }
        }
    }
    let smooth: Vec<Vec<f64>> = par::try_map(keys.len(), &|i| {
        let (s, p) = keys[i];
        smooth_pass(setup, wheels, speeds[s], p, bays)
    })?;
    let jobs: Vec<(usize, f64)> = (0..speeds.len())
        .flat_map(|s| frequency_hz.iter().map(move |&f| (s, f)))
        .collect();
    let flat: Vec<MovingResponse> = par::try_map(jobs.len(), &|j| {
        let (s, f) = jobs[j];
        let key = keys.iter().position(|&k| k == (s, per(speeds[s], f)));
        let own = key.map(|i| smooth[i].as_slice());
        moving_response(setup, wheels, speeds[s], f, window, own)
    })?;
    let mut out: Vec<Vec<MovingResponse>> = Vec::new();
    for chunk in flat.chunks(frequency_hz.len().max(1)) {
        out.push(chunk.to_vec());
    }
    Ok(out)
}

/// Linear interpolation of `y` on the increasing `x` at `at` (held at the
/// ends).
fn interpolate(x: &[f64], y: &[Complex64], at: f64) -> Complex64 {
    if at <= x[0] {
        return y[0];
    }
    let k = x.partition_point(|&v| v < at);
    if k >= x.len() {
        return y[x.len() - 1];
    }
    let t = (at - x[k - 1]) / (x[k] - x[k - 1]);
    y[k - 1] + (y[k] - y[k - 1]) * t
}

/// The compression as a function of the frequency at the pass's speed
/// and of the speed ratio: a tabulated stationary compression (on a fine
/// log grid) times the moving correction R(f, a) = c_0 / c_stat of the
/// moving passes (eq (MS3)), linear in ln f between their frequencies and
/// quadratic in a through [`SPEED_RATIOS`] (held at the end ratios
/// beyond them). With no correction, the stationary compression itself.
#[derive(Debug, Clone, PartialEq)]
pub struct CompressionTable {
    /// ln f of the fine grid.
    ln_f: Vec<f64>,
    /// The stationary compression on it.
    stationary: Vec<Complex64>,
    /// ln f of the moving passes' grid and, per speed ratio of
    /// [`SPEED_RATIOS`], R there.
    correction: Option<(Vec<f64>, Vec<Vec<Complex64>>)>,
}

impl CompressionTable {
    /// The stationary compression `c` tabulated at `frequency_hz`.
    pub fn stationary(frequency_hz: &[f64], c: impl Fn(f64) -> Complex64 + Sync) -> Self {
        CompressionTable {
            ln_f: frequency_hz.iter().map(|f| f.ln()).collect(),
            stationary: par::map(frequency_hz.len(), &|i| c(frequency_hz[i])),
            correction: None,
        }
    }

    /// With the moving passes' correction: `responses` per speed ratio of
    /// [`SPEED_RATIOS`], on one frequency grid.
    /// One list alone is the correction at the mean speed (a = 1) only,
    /// for the growth at constant speed.
    pub fn with_moving(mut self, responses: &[Vec<MovingResponse>]) -> Result<Self> {
        if responses.len() != SPEED_RATIOS.len() && responses.len() != 1 {
            return Err(Error::invalid(
                "responses",
                responses.len(),
                "one list per speed ratio of SPEED_RATIOS, or one at the mean speed",
            ));
        }
        let ln_f: Vec<f64> = responses[0].iter().map(|r| r.frequency_hz.ln()).collect();
        let ratios = responses
            .iter()
            .map(|row| {
                row.iter()
                    .map(|r| r.mean / self.stationary_at(r.frequency_hz.ln()))
                    .collect()
            })
            .collect();
        self.correction = Some((ln_f, ratios));
        Ok(self)
    }

    fn stationary_at(&self, ln_f: f64) -> Complex64 {
        interpolate(&self.ln_f, &self.stationary, ln_f)
    }

    /// R(f, a) (1 without the moving passes).
    pub fn correction(&self, frequency_hz: f64, speed_ratio: f64) -> Complex64 {
        let Some((ln_f, ratios)) = &self.correction else {
            return Complex64::new(1.0, 0.0);
        };
        let at: Vec<Complex64> = ratios
            .iter()
            .map(|r| interpolate(ln_f, r, frequency_hz.ln()))
            .collect();
        if at.len() == 1 {
            // The mean speed's alone ([`CompressionTable::with_moving`]).
            return if speed_ratio == 1.0 {
                at[0]
            } else {
                Complex64::new(f64::NAN, f64::NAN)
            };
        }
        let a = speed_ratio.clamp(SPEED_RATIOS[0], SPEED_RATIOS[2]);
        let [x0, x1, x2] = SPEED_RATIOS;
        let l0 = (a - x1) * (a - x2) / ((x0 - x1) * (x0 - x2));
        let l1 = (a - x0) * (a - x2) / ((x1 - x0) * (x1 - x2));
        let l2 = (a - x0) * (a - x1) / ((x2 - x0) * (x2 - x1));
        at[0] * l0 + at[1] * l1 + at[2] * l2
    }

    /// The compression at `frequency_hz` (at the pass's own speed) and
    /// speed ratio a.
    pub fn at(&self, frequency_hz: f64, speed_ratio: f64) -> Complex64 {
        self.stationary_at(frequency_hz.ln()) * self.correction(frequency_hz, speed_ratio)
    }
}

/// E[ln|1 + K_b H(k)^2 c(a f, a)|] over a normal speed ratio of standard
/// deviation `std` truncated at 4 std (eq (MS4)), by the trapezoidal rule
/// on 161 points (the weights renormalised; `std` = 0: constant speed),
/// at the frequency `frequency_hz` at mean speed.
pub fn expected_log_gain(
    setup: &MovingSetup,
    table: &CompressionTable,
    frequency_hz: f64,
    std: f64,
) -> f64 {
    let wavelength = setup.speed / frequency_hz;
    let at = |a: f64| setup.log_gain(wavelength, table.at(a * frequency_hz, a));
    if std == 0.0 {
        return at(1.0);
    }
    let (mut sum, mut weight) = (0.0, 0.0);
    for i in 0..=160 {
        let u = -4.0 + 0.05 * i as f64;
        let w = (-0.5 * u * u).exp() * if i == 0 || i == 160 { 0.5 } else { 1.0 };
        sum += w * at(1.0 + std * u);
        weight += w;
    }
    sum / weight
}

/// The peak of `y` on `x` (grid maximum): (x, y).
fn peak(x: &[f64], y: &[f64]) -> (f64, f64) {
    x.iter()
        .zip(y)
        .fold((f64::NAN, f64::NEG_INFINITY), |b, (&a, &v)| {
            if v > b.1 { (a, v) } else { b }
        })
}

/// One row of the study's table: a model's fastest-growing frequency and
/// growth at constant speed and under the spread, and the factor.
#[derive(Debug, Clone, PartialEq)]
pub struct StudyRow {
    /// The model.
    pub label: String,
    /// Frequency of the fastest growth at constant speed (mean speed), Hz.
    pub peak_hz: f64,
    /// ln(1 + G_r(0)) per pass.
    pub peak_log_gain: f64,
    /// Frequency of the fastest expected growth under the spread, Hz.
    pub spread_peak_hz: f64,
    /// ln(1 + G_r(sigma)) per pass.
    pub spread_log_gain: f64,
}

impl StudyRow {
    /// The grind-interval factor ln(1 + G_r(0)) / ln(1 + G_r(sigma))
    /// (`None` where the spread's growth is not positive).
    pub fn factor(&self) -> Option<f64> {
        (self.spread_log_gain > 0.0).then(|| self.peak_log_gain / self.spread_log_gain)
    }
}

/// The growth spectra of one model on `frequency_hz` at constant speed
/// and under a normal spread of `std`, and its row.
pub fn spectra(
    setup: &MovingSetup,
    label: &str,
    table: &CompressionTable,
    frequency_hz: &[f64],
    std: f64,
) -> (StudyRow, [Vec<f64>; 2]) {
    let run = |s: f64| -> Vec<f64> {
        par::map(frequency_hz.len(), &|i| {
            expected_log_gain(setup, table, frequency_hz[i], s)
        })
    };
    let (constant, spread) = (run(0.0), run(std));
    let (p0, g0) = peak(frequency_hz, &constant);
    let (p1, g1) = peak(frequency_hz, &spread);
    let row = StudyRow {
        label: label.into(),
        peak_hz: p0,
        peak_log_gain: g0,
        spread_peak_hz: p1,
        spread_log_gain: g1,
    };
    (row, [constant, spread])
}

/// The growth against the position in the bay at one wavelength.
#[derive(Debug, Clone, PartialEq)]
pub struct BayMap {
    /// "fastest-growing" or "pinned-pinned".
    pub label: String,
    /// The frequency at mean speed, Hz, and the wavelength, m.
    pub frequency_hz: f64,
    /// The wavelength, m.
    pub wavelength: f64,
    /// The places, m past a sleeper.
    pub x: Vec<f64>,
    /// ln|1 + K_b H^2 c(x)| of the moving wheel (eq (MS2)).
    pub moving: Vec<f64>,
    /// The fixed-position model of figs 15-17 with the wheel at x.
    pub fixed: Vec<f64>,
    /// The ring's stationary compression at x (the moving wheel's V -> 0).
    pub ring: Vec<f64>,
}

impl BayMap {
    /// The moving map of `r` against the fixed-position models.
    pub fn of(setup: &MovingSetup, label: &str, r: &MovingResponse) -> Result<BayMap> {
        let x: Vec<f64> = r.local.iter().map(|p| p.0).collect();
        let w = std::f64::consts::TAU * r.frequency_hz;
        let fixed = x
            .iter()
            .map(|&at| Ok(setup.fixed(BayPosition::At(at))?.log_gain(w, 1.0)))
            .collect::<Result<_>>()?;
        Ok(BayMap {
            label: label.into(),
            frequency_hz: r.frequency_hz,
            wavelength: r.wavelength,
            moving: r
                .local
                .iter()
                .map(|p| setup.log_gain(r.wavelength, p.1))
                .collect(),
            ring: x
                .iter()
                .map(|&at| setup.log_gain(r.wavelength, setup.ring_compression(at, r.frequency_hz)))
                .collect(),
            fixed,
            x,
        })
    }

    /// The place of the fastest local growth of the moving wheel, m.
    pub fn fastest_at(&self) -> f64 {
        peak(&self.x, &self.moving).0
    }
}

/// Everything the stage computes.
#[derive(Debug, Clone)]
pub struct MovingStudy {
    /// The track, the wheel, the ring.
    pub setup: MovingSetup,
    /// The moving passes' frequencies at mean speed, Hz.
    pub grid_hz: Vec<f64>,
    /// One wheel, per speed ratio a of [`SPEED_RATIOS`], per frequency f
    /// of `grid_hz` taken at that speed (the wavelength a V / f).
    pub one: Vec<Vec<MovingResponse>>,
    /// The bogie's frequencies (every [`BOGIE_EVERY`]th of `grid_hz`).
    pub bogie_hz: Vec<f64>,
    /// The bogie at mean speed, per frequency of `bogie_hz`.
    pub bogie: Vec<MovingResponse>,
    /// The fixed-position bogie of fig 18 (filter on, midspan) per wheel,
    /// ln|A_train| / 2 at `bogie_hz`.
    pub bogie_fixed: Vec<f64>,
    /// The spectra's frequencies at mean speed, Hz.
    pub spectrum_hz: Vec<f64>,
    /// Per model: its row and its spectra (constant speed, spread).
    pub models: Vec<(StudyRow, [Vec<f64>; 2])>,
    /// Fig 19b.
    pub maps: Vec<BayMap>,
    /// The wall time of the moving passes, s.
    pub pass_seconds: f64,
    /// The same study on the causal track.
    pub causal: CausalStudy,
}

/// The study on the causal track (`damping = "causal"`; docs/model.md, "The study with the moving wheel").
#[derive(Debug, Clone, PartialEq)]
pub struct CausalStudy {
    /// Per model: its row and its spectra (constant speed, spread).
    pub models: Vec<(StudyRow, [Vec<f64>; 2])>,
    /// The moving passes' frequencies.
    pub points: usize,
    /// The wall time of its moving passes, s.
    pub pass_seconds: f64,
}

/// The study's models: the moving wheel, its V -> 0 limit on the same
/// ring, and the fixed-position model of figs 15-17 at midspan, above a
/// sleeper and bay-averaged.
fn model_tables(
    setup: &MovingSetup,
    fine: &[f64],
    one: &[Vec<MovingResponse>],
) -> Result<Vec<(String, CompressionTable)>> {
    let l = setup.track.sleeper_spacing;
    let ring = CompressionTable::stationary(fine, |f| setup.ring_mean_compression(f));
    let mut out = vec![
        ("moving wheel".to_string(), ring.clone().with_moving(one)?),
        ("ring, stationary bay mean (V -> 0)".to_string(), ring),
    ];
    for (label, position) in [
        (
            "fixed position, midspan (figs 15-17)",
            BayPosition::At(0.5 * l),
        ),
        ("fixed position, above a sleeper", BayPosition::At(0.0)),
        (
            "fixed position, bay-averaged receptance",
            BayPosition::Average,
        ),
    ] {
        let tf = setup.fixed(position)?;
        let table =
            CompressionTable::stationary(fine, |f| tf.compression(std::f64::consts::TAU * f));
        out.push((label.to_string(), table));
    }
    Ok(out)
}

/// The study's track with the causal law (D2) at the default reference
/// frequency (`damping = "causal"`, f_ref 100 Hz), its ring the causal
/// ring of docs/model.md "The ring of a causal track" (the modes coupled,
/// stepped in their complex modes): one wheel on the halved pass grid at
/// the speed ratios of [`SPEED_RATIOS`] (eq (MS3)), so the growth at
/// constant speed and under the spread of `std` (eq (MS4)), against the
/// same causal track's fixed-position model (the infinite periodic causal
/// track) and the ring's own V -> 0 limit. Both sides have one damping
/// law, so the rows differ by the moving wheel and by the ring's
/// discretisation only.
fn causal_models(fine: &[f64], spectrum_hz: &[f64], std: f64) -> Result<CausalStudy> {
    let law = DampingLaw::Causal {
        reference_hz: crate::track::DEFAULT_DAMPING_REFERENCE_HZ,
    };
    let setup = MovingSetup::with_damping(RING_BAND_HZ, law)?;
    let grid_hz = pass_grid(true);
    let speeds: Vec<f64> = SPEED_RATIOS.iter().map(|a| a * setup.speed).collect();
    let t = std::time::Instant::now();
    let one = moving_responses(&setup, &[0.0], &speeds, &grid_hz, &Window::STUDY)?;
    let seconds = t.elapsed().as_secs_f64();
    let ring = CompressionTable::stationary(fine, |f| setup.ring_mean_compression(f));
    let mut tables = vec![
        (
            "moving wheel, causal ring".to_string(),
            ring.clone().with_moving(&one)?,
        ),
        (
            "causal ring, stationary bay mean (V -> 0)".to_string(),
            ring,
        ),
    ];
    let l = setup.track.sleeper_spacing;
    for (label, position) in [
        ("fixed position, midspan", BayPosition::At(0.5 * l)),
        (
            "fixed position, bay-averaged receptance",
            BayPosition::Average,
        ),
    ] {
        let tf = setup.fixed(position)?;
        let table =
            CompressionTable::stationary(fine, |f| tf.compression(std::f64::consts::TAU * f));
        tables.push((label.to_string(), table));
    }
    let rows = (tables.iter())
        .map(|(label, table)| spectra(&setup, label, table, spectrum_hz, std))
        .collect();
    Ok(CausalStudy {
        models: rows,
        points: grid_hz.len(),
        pass_seconds: seconds,
    })
}

/// The fixed-position bogie (fig 18's, midspan, filter on) per wheel at
/// `grid_hz`.
fn bogie_fixed(setup: &MovingSetup, grid_hz: &[f64]) -> Result<Vec<f64>> {
    let d = TrackDerivation {
        transfer: setup.derivation.transfer.clone().with_filter(setup.filter),
        ..setup.derivation.clone()
    };
    let t = crate::physical::train::derive_train(&d, &crate::train::Train::at_offsets(&BOGIE)?)?;
    Ok(grid_hz
        .iter()
        .map(|&f| t.transfer.log_gain(std::f64::consts::TAU * f, 1.0) / BOGIE.len() as f64)
        .collect())
}

/// Computes the study (module docs) at the resolution of `s`
/// ([`pass_grid`]).
pub fn compute(s: &PaperSettings) -> Result<MovingStudy> {
    let setup = MovingSetup::new(RING_BAND_HZ)?;
    let grid_hz = pass_grid(s.quick);
    let bogie_hz: Vec<f64> = grid_hz
        .iter()
        .copied()
        .skip(1)
        .step_by(BOGIE_EVERY)
        .collect();
    let speeds: Vec<f64> = SPEED_RATIOS.iter().map(|a| a * setup.speed).collect();
    let window = Window::STUDY;
    let t = std::time::Instant::now();
    // The same frequencies at each speed: the correction of eq (MS3) is
    // tabulated in f.
    let one = moving_responses(&setup, &[0.0], &speeds, &grid_hz, &window)?;
    let bogie =
        moving_responses(&setup, &BOGIE, &[setup.speed], &bogie_hz, &window)?.swap_remove(0);
    let pass_seconds = t.elapsed().as_secs_f64();
    let fine = frequency_grid(0.75 * BAND_HZ[0], 1.3 * BAND_HZ[1], FINE, true);
    let spectrum_hz = frequency_grid(
        BAND_HZ[0],
        BAND_HZ[1],
        if s.quick { 120 } else { 240 },
        true,
    );
    let models = model_tables(&setup, &fine, &one)?
        .iter()
        .map(|(label, table)| spectra(&setup, label, table, &spectrum_hz, CLAIM_STD))
        .collect();
    let causal = causal_models(&fine, &spectrum_hz, CLAIM_STD)?;
    let at_mean = &one[1];
    let fastest = (0..at_mean.len())
        .max_by(|&a, &b| {
            let g = |r: &MovingResponse| setup.log_gain(r.wavelength, r.mean);
            g(&at_mean[a]).total_cmp(&g(&at_mean[b]))
        })
        .unwrap_or(0);
    let pp = setup
        .track
        .rail
        .pinned_pinned_frequency_hz(setup.track.sleeper_spacing);
    let nearest = (0..grid_hz.len())
        .min_by(|&a, &b| {
            (grid_hz[a] / pp)
                .ln()
                .abs()
                .total_cmp(&(grid_hz[b] / pp).ln().abs())
        })
        .unwrap_or(0);
    let mut maps = vec![BayMap::of(&setup, "fastest-growing", &at_mean[fastest])?];
    if nearest != fastest {
        maps.push(BayMap::of(&setup, "pinned-pinned", &at_mean[nearest])?);
    }
    Ok(MovingStudy {
        bogie_fixed: bogie_fixed(&setup, &bogie_hz)?,
        bogie_hz,
        setup,
        grid_hz,
        one,
        bogie,
        spectrum_hz,
        models,
        maps,
        pass_seconds,
        causal,
    })
}

fn fig19a(st: &MovingStudy) -> Figure {
    let mut fig = Figure::new(
        "fig19a_moving_growth_spectrum",
        "Fig 19a: growth per pass with the wheel rolling over the sleepers, against the fixed-position model",
        "frequency at mean speed f = V / wavelength, Hz",
        "ln|A|, Np per real pass (per wheel for the bogie)",
    );
    fig.curves = model_curves(st, 0, |row| row.label.clone());
    let setup = &st.setup;
    let at = |r: &[MovingResponse], per: f64| -> Vec<f64> {
        r.iter()
            .map(|r| setup.log_gain(r.wavelength, r.mean) / per)
            .collect()
    };
    let n = st.models.len();
    for (label, x, y, c) in [
        (
            "moving wheel, the passes",
            &st.grid_hz,
            at(&st.one[1], 1.0),
            0,
        ),
        (
            "moving bogie (0, 2.5 m), per wheel",
            &st.bogie_hz,
            at(&st.bogie, 2.0),
            n,
        ),
        (
            "fixed-position bogie (fig 18, midspan), per wheel",
            &st.bogie_hz,
            st.bogie_fixed.clone(),
            n + 1,
        ),
    ] {
        fig.curves
            .push(Curve::new(label, x.clone(), y, CurveStyle::Points, c));
    }
    fig.note = Some(format!(
        "{}; constant speed {:.2} m/s; the moving wheel on the ring of {} bays x {} elements ({} real modes, {:.0}-{:.0} Hz resolved), {} passes per speed, between them eq (MS3); Hertz filter on",
        track_line(&st.setup.track),
        st.setup.speed,
        st.setup.ring.options().bays,
        st.setup.ring.options().elements_per_bay,
        st.setup.ring.real_mode_count(),
        RING_BAND_HZ[0],
        RING_BAND_HZ[1],
        st.grid_hz.len(),
    ));
    fig
}

fn track_line(t: &Track) -> String {
    format!(
        "60E1 on discrete supports every {} m (pad {:.2e} N/m, sleeper {} kg, ballast {:.1e} N/m)",
        t.sleeper_spacing,
        t.support.pad_stiffness,
        t.support.sleeper_mass,
        t.support.ballast_stiffness
    )
}

fn fig19b(st: &MovingStudy) -> Figure {
    let mut fig = Figure::new(
        "fig19b_moving_growth_in_the_bay",
        "Fig 19b: local growth per pass against the place in the bay, moving wheel and fixed position",
        "place in the bay, m past a sleeper",
        "ln|1 + K_b H^2 c(x)|, Np per real pass",
    );
    for (k, m) in st.maps.iter().enumerate() {
        let name = format!(
            "{}, {:.1} mm ({:.0} Hz)",
            m.label,
            1e3 * m.wavelength,
            m.frequency_hz
        );
        for (what, y, style) in [
            ("moving wheel", &m.moving, CurveStyle::Line),
            (
                "fixed position at x (figs 15-17)",
                &m.fixed,
                CurveStyle::Dashed,
            ),
            ("ring, stationary at x", &m.ring, CurveStyle::Points),
        ] {
            fig.curves.push(Curve::new(
                format!("{name}: {what}"),
                m.x.clone(),
                y.clone(),
                style,
                k,
            ));
        }
    }
    fig.note = Some(format!(
        "constant speed {:.2} m/s; the moving wheel's compression averaged over {} equal parts of the bay and {} bays (eq (MS2)); sleepers at 0 and {} m",
        st.setup.speed,
        Window::STUDY.positions,
        Window::STUDY.bays,
        st.setup.track.sleeper_spacing
    ));
    fig
}

fn fig19c(st: &MovingStudy) -> Figure {
    let mut fig = Figure::new(
        "fig19c_moving_growth_spread",
        format!(
            "Fig 19c: expected growth per pass under a normal speed spread of {:.0} %, moving wheel and fixed position",
            100.0 * CLAIM_STD
        ),
        "frequency at mean speed f = V / wavelength, Hz",
        "E[ln|A|], Np per real pass",
    );
    fig.curves = model_curves(st, 1, |row| {
        format!(
            "{} (factor {})",
            row.label,
            row.factor()
                .map_or("unbounded".into(), |f| format!("{f:.2}"))
        )
    });
    fig.note = Some(format!(
        "standard deviation {} of the speed ratio, truncated at 4 std (eq (MS4)); the moving wheel's compression at each speed from the passes at {:?} V (eq (MS3)); factor = ln(1 + G_r(0)) / ln(1 + G_r(sigma)), the peaks on the {} frequencies of the figure",
        CLAIM_STD,
        SPEED_RATIOS,
        st.spectrum_hz.len()
    ));
    fig
}

/// The models' curves of figs 19a and 19c: spectrum `which` of each model
/// (0 at constant speed, 1 under the spread), labelled by `label`, the two
/// moving-ring rows solid and the fixed-position rows dashed.
fn model_curves(st: &MovingStudy, which: usize, label: impl Fn(&StudyRow) -> String) -> Vec<Curve> {
    (st.models.iter().enumerate())
        .map(|(c, (row, spectra))| {
            let style = if c < 2 {
                CurveStyle::Line
            } else {
                CurveStyle::Dashed
            };
            let y = spectra[which].clone();
            Curve::new(label(row), st.spectrum_hz.clone(), y, style, c)
        })
        .collect()
}

/// A frequency at mean speed as "f Hz (lambda mm)".
fn at_speed(f: f64, speed: f64) -> String {
    format!("{f:.0} Hz ({:.1} mm)", 1e3 * speed / f)
}

/// The grid peak of the moving passes' own growth (per wheel), (f, ln).
fn grid_peak(st: &MovingStudy, r: &[MovingResponse], per: f64) -> (f64, f64) {
    let f: Vec<f64> = r.iter().map(|r| r.frequency_hz).collect();
    let y: Vec<f64> = r
        .iter()
        .map(|r| st.setup.log_gain(r.wavelength, r.mean) / per)
        .collect();
    peak(&f, &y)
}

/// The section "The moving wheel on a real track": the table of the
/// models, the bogie, the bay.
fn study_section(st: &MovingStudy) -> String {
    let v = st.setup.speed;
    let mut s = format!(
        "The study on a real track (figs 15-17) redone with the wheel rolling over the sleepers (fig 19, docs/model.md \"The study with the moving wheel\"): {}, Table 1's wheel, contact and wear per real pass, Hertz filter on, {v:.2} m/s. The moving pass ran at {} frequencies over {:.0}-{:.0} Hz ({} of them above {PASS_SPLIT_HZ:.0} Hz) at {:?} times the mean speed (one wheel) and at every third of them at the mean speed (the bogie), {} points per wavelength (steps of at most {} mm), {} bay to settle and {} averaged; the moving passes took {:.2} s. Peaks on the {} frequencies of fig 19a/c; the spread is normal with a standard deviation of {:.0} %. The fixed-position rows are the model of figs 15-17 on this band and grid by the same quadrature (fig 17 searches 20 Hz-3 kHz and refines its peaks, so its midspan numbers differ slightly).\n\n",
        track_line(&st.setup.track),
        st.grid_hz.len(),
        BAND_HZ[0],
        BAND_HZ[1],
        st.grid_hz.iter().filter(|&&f| f > PASS_SPLIT_HZ).count(),
        SPEED_RATIOS,
        Window::STUDY.points_per_wavelength,
        1e3 * Window::STUDY.max_step,
        Window::STUDY.settle_bays,
        Window::STUDY.bays,
        st.pass_seconds,
        st.spectrum_hz.len(),
        100.0 * CLAIM_STD,
    );
    s.push_str("| model | fastest growth, constant speed | ln(1 + G_r(0)) per pass | fastest growth under the spread | ln(1 + G_r(sigma)) | grind-interval factor | G_r(0) against the moving wheel |\n|---|---|---|---|---|---|---|\n");
    let base = st.models[0].0.peak_log_gain;
    for (row, _) in &st.models {
        s.push_str(&row_line(row, v, base));
    }
    let (f1, g1) = grid_peak(st, &st.one[1], 1.0);
    let (fb, gb) = grid_peak(st, &st.bogie, BOGIE.len() as f64);
    let (ff, gf) = peak(&st.bogie_hz, &st.bogie_fixed);
    s.push_str(&format!(
        "\nOn the moving passes' own {} frequencies (constant speed): one wheel grows fastest at {} ({g1:.4e} per pass); on {} of them the bogie (0, 2.5 m) at {} ({gb:.4e} per wheel pass, {:.2} times one wheel's fastest); the fixed-position bogie of fig 18 at midspan at {} ({gf:.4e} per wheel pass). The bogie's interference has structure finer than this grid (period V / 2.5 m = {:.1} Hz in f): these are grid values.\n\n",
        st.grid_hz.len(),
        at_speed(f1, v),
        st.bogie_hz.len(),
        at_speed(fb, v),
        gb / g1,
        at_speed(ff, v),
        v / BOGIE[1],
    ));
    for m in &st.maps {
        let range = |y: &[f64]| {
            let lo = y.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = y.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            format!("{lo:.3e} to {hi:.3e}")
        };
        s.push_str(&format!(
            "* Where in the bay ({}, {}): the moving wheel's local growth runs from {} per pass, fastest {:.3} m past a sleeper; the fixed-position model with the wheel at each place runs from {}, fastest at {:.3} m.\n",
            m.label,
            at_speed(m.frequency_hz, v),
            range(&m.moving),
            m.fastest_at(),
            range(&m.fixed),
            peak(&m.x, &m.fixed).0,
        ));
    }
    s.push_str(&causal_section(st));
    s.push_str("\nWhat the moving wheel leaves out: the wear of one pass feeds the next only through the wavelength's own bay mean (eq (MS1)); the bay-periodic modulation couples each wavelength to those 2 pi n / L away in wavenumber, and that coupling's many-pass eigen-corrugation is not computed. On the hysteretic track the ring's damping is viscous per mode (docs/model.md, \"The moving wheel\"; the causal table above has one law on both sides): the row \"ring, stationary bay mean\" is the moving model's own V -> 0 limit, so the moving effect is its difference from the first row and the track model's, from the fixed-position bay average.\n");
    s
}

/// The study on the causal track ([`causal_models`]): one damping law on
/// both sides of the comparison.
fn causal_section(st: &MovingStudy) -> String {
    let v = st.setup.speed;
    let (rows, points, seconds) = (&st.causal.models, st.causal.points, st.causal.pass_seconds);
    let mut s = format!(
        "\nThe same track with the causal damping law (`damping = \"causal\"`, f_ref 100 Hz; docs/model.md \"The ring of a causal track\"): its ring couples each Bloch wave's modes by the pad's and the ballast's causal laws and steps them in their complex modes, so the moving wheel and the fixed-position model below have one damping law, and their difference is the moving wheel's and the ring's discretisation's (the causal ring's receptance is within 7 % of the causal track's over 100 Hz-1.5 kHz, tests/library/moving_causal.rs). One wheel at {points} frequencies at {ratios:?} times the mean speed (the moving passes took {seconds:.2} s), the spread normal with a standard deviation of {std:.0} %, as in the table above:\n\n| model (causal track) | fastest growth, constant speed | ln(1 + G_r(0)) per pass | fastest growth under the spread | ln(1 + G_r(sigma)) | grind-interval factor | G_r(0) against the moving wheel |\n|---|---|---|---|---|---|---|\n",
        ratios = SPEED_RATIOS,
        std = 100.0 * CLAIM_STD,
    );
    let base = rows.first().map_or(f64::NAN, |r| r.0.peak_log_gain);
    for (row, _) in rows {
        s.push_str(&row_line(row, v, base));
    }
    s
}

/// One row of a study table at mean speed `v` (m/s), its G_r(0) against
/// `base`.
fn row_line(row: &StudyRow, v: f64, base: f64) -> String {
    format!(
        "| {} | {} | {:.4e} | {} | {:.4e} | {} | {:+.1} % |\n",
        row.label,
        at_speed(row.peak_hz, v),
        row.peak_log_gain,
        at_speed(row.spread_peak_hz, v),
        row.spread_log_gain,
        row.factor()
            .map_or("unbounded".into(), |f| format!("{f:.2}")),
        100.0 * (row.peak_log_gain / base - 1.0)
    )
}

/// The representative published track of "Against observations": the
/// Thompson-style test track of rolland's tests (pads 300 MN/m, loss
/// factor 0.25; sleepers 162 kg; ballast 50 MN/m, loss factor 1; L =
/// 0.6 m; rail loss factor 0.01; /work/shared/research/track.md, tagged
/// `[SOURCE]`) on the study's 60E1 rail.
pub fn published_track(study: &Track) -> Track {
    Track {
        sleeper_spacing: 0.6,
        support: crate::track::Support {
            pad_stiffness: 3.0e8,
            pad_loss_factor: 0.25,
            sleeper_mass: 162.0,
            ballast_stiffness: 5.0e7,
            ballast_loss_factor: 1.0,
        },
        rail_loss_factor: 0.01,
        ..*study
    }
}

/// What one track model gives for Grassie's two straight-track types:
/// the P2 resonance (the largest contact compression in 30-200 Hz), the
/// growth peak overall and within each observed band.
#[derive(Debug, Clone, PartialEq)]
pub struct Observed {
    /// The model.
    pub label: String,
    /// The pinned-pinned frequency of the bay (closed form), Hz.
    pub pinned_pinned_hz: f64,
    /// The P2 resonance of the wheel on the track: the largest
    /// |1 / (1 + k_c (G_w + G_r))| in 30-200 Hz where it is a local
    /// maximum inside (1 Hz steps), Hz; `None` where the largest lies at
    /// an end.
    pub p2_hz: Option<f64>,
    /// Where |1 / (1 + k_c (G_w + G_r))| is largest in 30-600 Hz (the
    /// wheel on the contact spring and the track), Hz.
    pub compression_peak_hz: f64,
    /// The fastest growth over the spectrum: (f, ln(1 + G_r)).
    pub fastest: (f64, f64),
    /// Per observed band (P2 50-100 Hz, pinned-pinned 400-1200 Hz): the
    /// largest growth in it (f, ln) and whether it is a local maximum
    /// inside the band (not at its edge).
    pub in_band: [((f64, f64), bool); 2],
}

/// Grassie's bands (2009; tagged unverified in field.md): P2 resonance,
/// pinned-pinned, Hz.
pub const GRASSIE_BANDS_HZ: [[f64; 2]; 2] = [[50.0, 100.0], [400.0, 1200.0]];

/// The compression's scan for [`Observed`]: (the P2 resonance, the
/// largest |c| in 30-600 Hz), 1 Hz steps.
pub fn compression_scan(c: impl Fn(f64) -> Complex64 + Sync) -> (Option<f64>, f64) {
    let m: Vec<f64> = par::map(571, &|k| c((30 + k) as f64).norm());
    let largest = |hi: usize| {
        (0..=hi - 30)
            .max_by(|&a, &b| m[a].total_cmp(&m[b]))
            .map_or(f64::NAN, |k| (k + 30) as f64)
    };
    let p2 = Some(largest(200)).filter(|&h| h > 30.0 && h < 200.0);
    (p2, largest(600))
}

/// [`Observed`] of the growth spectrum `y` on `f` and the compression's
/// [`compression_scan`].
pub fn observe(
    label: &str,
    track: &Track,
    f: &[f64],
    y: &[f64],
    (p2, largest): (Option<f64>, f64),
) -> Observed {
    let band = |[lo, hi]: [f64; 2]| {
        let idx: Vec<usize> = (0..f.len()).filter(|&k| f[k] >= lo && f[k] <= hi).collect();
        let best = idx.iter().copied().max_by(|&a, &b| y[a].total_cmp(&y[b]));
        match best {
            Some(k) => {
                let inside = k > idx[0] && k < idx[idx.len() - 1];
                ((f[k], y[k]), inside)
            }
            None => ((f64::NAN, f64::NAN), false),
        }
    };
    Observed {
        label: label.into(),
        pinned_pinned_hz: track.rail.pinned_pinned_frequency_hz(track.sleeper_spacing),
        p2_hz: p2,
        compression_peak_hz: largest,
        fastest: peak(f, y),
        in_band: [band(GRASSIE_BANDS_HZ[0]), band(GRASSIE_BANDS_HZ[1])],
    }
}

/// f (Hz) -> the contact compression of `tf`.
fn compression(tf: &ReceptanceTransfer) -> impl Fn(f64) -> Complex64 + '_ {
    move |h| tf.compression(std::f64::consts::TAU * h)
}

/// The models of "Against observations": the moving wheel and the
/// fixed-position model (bay-averaged, midspan) on the study's track, the
/// fixed-position model on [`published_track`].
fn observations(st: &MovingStudy) -> Result<Vec<Observed>> {
    let setup = &st.setup;
    let f = &st.spectrum_hz;
    let tau = std::f64::consts::TAU;
    let scan = compression_scan(compression(&setup.fixed(BayPosition::Average)?));
    let mut out = vec![
        observe(
            "moving wheel, study track",
            &setup.track,
            f,
            &st.models[0].1[0],
            scan,
        ),
        observe(
            "fixed position, bay-averaged, study track",
            &setup.track,
            f,
            &st.models[4].1[0],
            scan,
        ),
    ];
    let published = published_track(&setup.track);
    let scan = compression_scan(compression(
        &setup.fixed_on(published, BayPosition::Average)?,
    ));
    let l = published.sleeper_spacing;
    for (name, position) in [
        ("bay-averaged", BayPosition::Average),
        ("midspan", BayPosition::At(0.5 * l)),
    ] {
        let tf = setup.fixed_on(published, position)?;
        let y: Vec<f64> = par::map(f.len(), &|i| tf.log_gain(tau * f[i], 1.0));
        let label = format!("fixed position, {name}, published track");
        out.push(observe(&label, &published, f, &y, scan));
    }
    Ok(out)
}

/// The section "Against observations".
fn observations_section(st: &MovingStudy, obs: &[Observed]) -> String {
    let v = st.setup.speed;
    let mut s = format!(
        "What the model gives for the corrugation types of Grassie's classification that a straight track can show, at {v:.2} m/s, constant speed, Table 1's wheel, contact and wear. Sources (as tagged in /work/shared/research/field.md and track.md): Grassie, Proc IMechE F 223 (2009) 581-596, the classification (verified, abstract) and its bands, P2 resonance 50-100 Hz and pinned-pinned 400-1200 Hz / 25-80 mm (unverified: common knowledge, not checked against the paper's text); Nielsen, JSV 267 (2003) 537-548, a Dutch tangent track's 30-40 mm corrugation traced to the low receptance near the sleepers around the pinned-pinned frequency (quoted, abstract); \"pinned-pinned corrugation is worse on the approach to sleepers\" (quoted, railmeasurement.com). The published track: the Thompson-style test track of rolland's tests (pads 300 MN/m, loss factor 0.25; sleepers 162 kg; ballast 50 MN/m, loss factor 1; L = 0.6 m; [SOURCE] in track.md) on the study's 60E1 rail, rail loss factor 0.01.\n\n"
    );
    s.push_str("| model | pinned-pinned frequency | P2 resonance (largest compression, 30-200 Hz) | fastest growth | largest growth in 50-100 Hz | largest growth in 400-1200 Hz |\n|---|---|---|---|---|---|\n");
    let cell = |((f, g), inside): ((f64, f64), bool)| {
        format!(
            "{} {g:.3e}{}",
            at_speed(f, v),
            if inside {
                ""
            } else {
                " (at the band's edge: no peak inside)"
            }
        )
    };
    for o in obs {
        s.push_str(&format!(
            "| {} | {:.0} Hz | {} | {} {:.3e} | {} | {} |\n",
            o.label,
            o.pinned_pinned_hz,
            o.p2_hz.map_or(
                format!(
                    "none inside (largest at the band's edge; largest in 30-600 Hz at {:.0} Hz)",
                    o.compression_peak_hz
                ),
                |h| at_speed(h, v)
            ),
            at_speed(o.fastest.0, v),
            o.fastest.1,
            cell(o.in_band[0]),
            cell(o.in_band[1]),
        ));
    }
    s.push('\n');
    for o in obs {
        let verdict = |k: usize, name: &str| {
            let [lo, hi] = GRASSIE_BANDS_HZ[k];
            let inside = o.fastest.0 >= lo && o.fastest.0 <= hi;
            let peak = o.in_band[k].1;
            format!(
                "its fastest growth {} {name}'s {lo:.0}-{hi:.0} Hz band{}",
                if inside { "lies in" } else { "lies outside" },
                if peak {
                    " and it has a growth peak inside that band"
                } else {
                    " and it has no growth peak inside that band"
                }
            )
        };
        s.push_str(&format!(
            "* {}: {}; {}.\n",
            o.label,
            verdict(0, "P2"),
            verdict(1, "the pinned-pinned type")
        ));
    }
    if let Some(m) = st.maps.iter().find(|m| m.label == "pinned-pinned") {
        let x = m.fastest_at();
        let l = st.setup.track.sleeper_spacing;
        s.push_str(&format!(
            "* Where in the bay, at the pinned-pinned wavelength ({}): the moving wheel grows fastest {x:.3} m past a sleeper ({} of the bay from the nearest sleeper).\n",
            at_speed(m.frequency_hz, v),
            format_args!("{:.0} %", 100.0 * x.min(l - x) / l)
        ));
    }
    s.push_str("\nWhat was compared: frequency bands and wavelengths at one speed, and where in the bay growth is fastest, against the ranges of a classification and one field study's abstract. What was not: no measured roughness spectrum, growth rate or site (Nielsen's track parameters and speeds are not in the notes, so its 30-40 mm is not reproduced as a number), no curves or lateral dynamics (rutting, heavy-haul and light-rail P2 corrugation involve curving and their own wheelsets), no nonlinear contact. The wear coefficient is Table 1's, so growth rates are relative.\n");
    s
}

/// The stage: fig 19 and the report's two sections.
pub fn stage(s: &PaperSettings, run: &mut PaperRun) -> Result<()> {
    let st = compute(s)?;
    let obs = observations(&st)?;
    run.figures.push(fig19a(&st));
    run.figures.push(fig19b(&st));
    run.figures.push(fig19c(&st));
    run.sections.push((
        "The moving wheel on a real track".into(),
        study_section(&st),
    ));
    run.sections.push((
        "Against observations".into(),
        observations_section(&st, &obs),
    ));
    run.settings.push((
        "moving-wheel study (fig 19)".into(),
        format!(
            "the study's discrete track as a ring of {} bays x {} elements ({} real modes, cutoff {:.0} Hz); the wheel rolling over the sleepers at {} frequencies and {:?} V, one wheel and a bogie (0, 2.5 m); docs/model.md \"The study with the moving wheel\"",
            st.setup.ring.options().bays,
            st.setup.ring.options().elements_per_bay,
            st.setup.ring.real_mode_count(),
            st.setup.ring.options().cutoff_hz,
            st.grid_hz.len(),
            SPEED_RATIOS
        ),
    ));
    Ok(())
}
