//! `corrugation simulate`: the time-domain multi-pass simulation.
//!
//! ```text
//! corrugation simulate --model M.toml --profile-csv P.csv --speeds-file S.txt --out OUT.csv
//!     [--checkpoint C] [--snapshots 10,100] [--spectrum SPEC.csv]
//!     [--peak-band 250,350 [--peak-out PEAK.csv] [--peak-every K]] [--summary S.json]
//!     [--simd auto|avx512|avx2|scalar]
//! corrugation simulate --model M.toml --profile bump --length 6 --dx 2e-4
//!     --dist normal --std 0.05 --seed 1 --passes 50000 --acceleration 1000 --out OUT.csv
//! ```
//!
//! The simulation, its checkpoint ([`corrugation::multipass::Checkpoint`]) and
//! the accelerated-wear error ([`corrugation::growth::accelerated_wear_error`])
//! are the library's; this file reads the inputs, chooses the paths and
//! writes the outputs.

use std::io::IsTerminal;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use anyhow::{Result, anyhow, bail};
use clap::Args as ClapArgs;
use corrugation::ModalModel;
use corrugation::formats::{parse_profile, parse_speed_ratios, parse_third_octave_spectrum};
use corrugation::growth::{AcceleratedWearError, GrowthOptions, accelerated_wear_error};
use corrugation::multipass::{
    BandPeak, Checkpoint, Fingerprint, Simd, SimulationOptions, SimulationState, Simulator,
    sequence_speeds, simulate_observed,
};
use corrugation::profile::{Grid, bump, roughness, sine, step};
use corrugation::spectrum::SpectrumAnalyser;
use corrugation::speed::{Family, SpeedDistribution, Spread};
use serde::Serialize;

use super::common::{fmt_f64, load_model, read_text, to_json, write_atomic};

/// Generated initial profiles.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ProfileKind {
    /// amplitude sin(2 pi x / wavelength).
    Sine,
    /// height for x >= position.
    Step,
    /// height on [position, position + bump-length) (the paper's impulse).
    Bump,
    /// Random roughness from a one-third-octave spectrum (--roughness-spectrum).
    Roughness,
}

/// Instruction sets of the fast kernel (same bits with each).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SimdKind {
    /// The best this CPU has (AVX-512, else AVX2, else scalar).
    Auto,
    /// AVX-512F + FMA.
    Avx512,
    /// AVX2 + FMA.
    Avx2,
    /// No SIMD: one pass after the other.
    Scalar,
}

impl From<SimdKind> for Simd {
    fn from(k: SimdKind) -> Simd {
        match k {
            SimdKind::Auto => Simd::Auto,
            SimdKind::Avx512 => Simd::Avx512,
            SimdKind::Avx2 => Simd::Avx2,
            SimdKind::Scalar => Simd::Scalar,
        }
    }
}

/// The environment variable read for the instruction set when `--simd` is
/// not given (values as `--simd`; `none` means `scalar`).
pub const SIMD_ENV: &str = "CORRUGATION_SIMD";

/// Random speed distributions (symmetric about 1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum DistKind {
    /// Normal.
    Normal,
    /// Uniform.
    Uniform,
    /// Symmetric triangle.
    Triangular,
}

/// Arguments of `corrugation simulate`.
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// Modal model TOML (its wear_gain is the real per-pass K_b).
    #[arg(long)]
    pub model: PathBuf,
    /// Measured initial profile: CSV with header x,z (m), x uniform from 0.
    #[arg(long, conflicts_with = "profile")]
    pub profile_csv: Option<PathBuf>,
    /// Generated initial profile (on --length / --dx).
    #[arg(long, value_enum)]
    pub profile: Option<ProfileKind>,
    /// Track length for generated profiles, m (N = length / dx points).
    #[arg(long, default_value_t = 6.0)]
    pub length: f64,
    /// Grid spacing for generated profiles, m.
    #[arg(long, default_value_t = 2e-4)]
    pub dx: f64,
    /// Sine amplitude, m.
    #[arg(long, default_value_t = 1e-6)]
    pub amplitude: f64,
    /// Sine wavelength, m.
    #[arg(long, default_value_t = 0.074)]
    pub wavelength: f64,
    /// Step or bump height, m.
    #[arg(long, default_value_t = 1e-6)]
    pub height: f64,
    /// Step or bump position, m.
    #[arg(long, default_value_t = 0.1)]
    pub position: f64,
    /// Bump length, m.
    #[arg(long, default_value_t = 1e-3)]
    pub bump_length: f64,
    /// One-third-octave roughness spectrum: CSV wavelength_m,level_db (dB re 1 um).
    #[arg(long)]
    pub roughness_spectrum: Option<PathBuf>,
    /// Seed of the random roughness phases.
    #[arg(long, default_value_t = 0)]
    pub roughness_seed: u64,
    /// Speed ratios, one per line, one line per (model) pass.
    #[arg(long, conflicts_with_all = ["speed_ratio", "dist"])]
    pub speeds_file: Option<PathBuf>,
    /// A constant speed ratio for every pass (with --passes).
    #[arg(long, conflicts_with = "dist")]
    pub speed_ratio: Option<f64>,
    /// Random speeds (with --std or --width95, --seed, --passes).
    #[arg(long, value_enum)]
    pub dist: Option<DistKind>,
    /// Standard deviation of the speed ratio.
    #[arg(long, conflicts_with = "width95")]
    pub std: Option<f64>,
    /// Width of the central interval holding 95 % of passes.
    #[arg(long)]
    pub width95: Option<f64>,
    /// Seed of the random speeds (ChaCha8, stream 0).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Real passes (with --speed-ratio or --dist); with --acceleration F,
    /// passes / F model passes are run.
    #[arg(long)]
    pub passes: Option<u64>,
    /// Accelerated-wear factor F: K_b -> F K_b, each model pass standing for F
    /// real passes. The exact error of the shortcut and eq (36)'s estimate
    /// are printed on stderr and in the summary.
    #[arg(long, default_value_t = 1.0)]
    pub acceleration: f64,
    /// Profile after the last pass: CSV x,z (m).
    #[arg(long)]
    pub out: PathBuf,
    /// Also write the profile after these (model) pass numbers, to
    /// <out stem>.pass<k>.csv next to --out.
    #[arg(long, value_delimiter = ',')]
    pub snapshots: Vec<usize>,
    /// Amplitude spectrum of the final profile: CSV frequency_hz,wavelength_m,amplitude.
    #[arg(long)]
    pub spectrum: Option<PathBuf>,
    /// Track the largest spectral peak in this band (Hz at mean speed), e.g. 250,350.
    #[arg(long, value_delimiter = ',', num_args = 1)]
    pub peak_band: Option<Vec<f64>>,
    /// CSV of the band's peak against pass number (default <out stem>.peak.csv).
    #[arg(long)]
    pub peak_out: Option<PathBuf>,
    /// Record the band's peak every this many passes.
    #[arg(long, default_value_t = 1)]
    pub peak_every: usize,
    /// JSON summary of the run.
    #[arg(long)]
    pub summary: Option<PathBuf>,
    /// Checkpoint file: saved atomically every --checkpoint-seconds; a rerun of
    /// the same command resumes from it and writes identical output.
    #[arg(long)]
    pub checkpoint: Option<PathBuf>,
    /// Seconds of work between checkpoints.
    #[arg(long, default_value_t = 5.0)]
    pub checkpoint_seconds: f64,
    /// Threads for the simulation (0: up to two).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Instruction set of the fast kernel [default: auto, the best this CPU
    /// has]. Every choice gives the same bits; one the CPU lacks is refused.
    /// Without --simd the environment variable CORRUGATION_SIMD (same
    /// values) is read, if set.
    #[arg(long, value_enum)]
    pub simd: Option<SimdKind>,
    /// Testing hook: save the checkpoint after this many passes and stop.
    #[arg(long, hide = true)]
    pub stop_after: Option<usize>,
}

/// The summary's `acceleration` object: the library's
/// [`AcceleratedWearError`] under the summary's key names, the accelerated
/// gain and the exact error taken at the real model's growth peak.
#[derive(Debug, Clone, Copy, Serialize)]
struct AccelerationSummary {
    factor: f64,
    real_passes: f64,
    peak_frequency_hz: f64,
    log_gain_real: f64,
    log_gain_accelerated: f64,
    exact_error_ln: f64,
    exact_error_percent: f64,
    eq36_estimate_percent: f64,
    sharpness_ratio: f64,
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

#[derive(Serialize)]
struct Summary {
    model_passes: usize,
    real_passes: f64,
    points: usize,
    dx: f64,
    track_length: f64,
    mean_speed: f64,
    wear_gain_per_model_pass: f64,
    acceleration: Option<AccelerationSummary>,
    speed_ratio_mean: f64,
    speed_ratio_std: f64,
    log_scale: f64,
    log_max_abs_profile: f64,
    output_scaled: bool,
    final_band_peak: Option<BandPeak>,
}

fn initial_profile(args: &Args) -> Result<(f64, Vec<f64>)> {
    if let Some(p) = &args.profile_csv {
        let text = read_text(p)?;
        let profile = parse_profile(&text)
            .and_then(|p| p.from_origin())
            .map_err(|e| anyhow!("{}: {e}", p.display()))?;
        return Ok((profile.spacing, profile.heights));
    }
    let kind = args
        .profile
        .ok_or_else(|| anyhow!("give an initial profile: --profile-csv FILE or --profile KIND"))?;
    let grid = Grid::from_length(args.length, args.dx)?;
    let z = match kind {
        ProfileKind::Sine => sine(grid, args.amplitude, args.wavelength)?,
        ProfileKind::Step => step(grid, args.height, args.position)?,
        ProfileKind::Bump => bump(grid, args.height, args.bump_length, args.position)?,
        ProfileKind::Roughness => {
            let p = args
                .roughness_spectrum
                .as_ref()
                .ok_or_else(|| anyhow!("--profile roughness needs --roughness-spectrum FILE"))?;
            let bands = parse_third_octave_spectrum(&read_text(p)?)
                .map_err(|e| anyhow!("{}: {e}", p.display()))?;
            roughness(grid, &bands, args.roughness_seed)
                .map_err(|e| anyhow!("{}: {e}", p.display()))?
        }
    };
    Ok((grid.dx, z))
}

/// Model passes from real passes and F.
fn model_passes(real: u64, factor: f64) -> Result<usize> {
    let n = real as f64 / factor;
    let r = n.round();
    if r < 1.0 || (r - n).abs() > 1e-9 * n.max(1.0) {
        bail!("--passes = {real} is not a positive multiple of --acceleration = {factor}");
    }
    Ok(r as usize)
}

fn speed_ratios(args: &Args) -> Result<Vec<f64>> {
    if let Some(p) = &args.speeds_file {
        let text = read_text(p)?;
        return parse_speed_ratios(&text).map_err(|e| anyhow!("{}: {e}", p.display()));
    }
    let real = args.passes.ok_or_else(|| {
        anyhow!("give --speeds-file FILE, or --passes N with --speed-ratio A or --dist")
    })?;
    let n = model_passes(real, args.acceleration)?;
    if let Some(a) = args.speed_ratio {
        if !(a.is_finite() && a > 0.0) {
            bail!("--speed-ratio = {a}: must be a finite number > 0");
        }
        return Ok(vec![a; n]);
    }
    let dist = match args.dist {
        None => return Ok(vec![1.0; n]),
        Some(d) => d,
    };
    let family = match dist {
        DistKind::Normal => Family::Normal,
        DistKind::Uniform => Family::Uniform,
        DistKind::Triangular => Family::Triangular,
    };
    let spread = match (args.std, args.width95) {
        (Some(s), None) => Spread::Std(s),
        (None, Some(w)) => Spread::Width95(w),
        _ => bail!("--dist needs exactly one of --std S or --width95 W"),
    };
    let d = SpeedDistribution::symmetric(family, spread)?;
    Ok(sequence_speeds(&d, args.seed, 0, n))
}

fn profile_csv(dx: f64, z: &[f64], log2_scale: i64) -> (String, bool) {
    let factor = 2f64.powi(log2_scale.clamp(-2000, 2000) as i32);
    let exact = log2_scale == 0
        || (log2_scale.abs() < 1000
            && z.iter()
                .all(|v| *v == 0.0 || ((v * factor).is_normal() && (v * factor) / factor == *v)));
    let mut s = String::with_capacity(z.len() * 48);
    s.push_str(if exact { "x,z\n" } else { "x,z_scaled\n" });
    for (j, v) in z.iter().enumerate() {
        let val = if exact { v * factor } else { *v };
        s.push_str(&fmt_f64(j as f64 * dx));
        s.push(',');
        s.push_str(&fmt_f64(val));
        s.push('\n');
    }
    (s, !exact)
}

fn sibling(out: &Path, suffix: &str) -> PathBuf {
    let stem = out
        .file_stem()
        .map_or_else(|| "out".to_string(), |s| s.to_string_lossy().into_owned());
    out.with_file_name(format!("{stem}{suffix}"))
}

/// The instruction set: `--simd` if given, else the environment variable
/// [`SIMD_ENV`] if set, else auto; refused (naming where it came from) if
/// this CPU lacks it.
fn simd_choice(flag: Option<SimdKind>) -> Result<Simd> {
    let (simd, from) = match flag {
        Some(k) => (Simd::from(k), format!("--simd {}", Simd::from(k))),
        None => match std::env::var(SIMD_ENV) {
            Ok(v) if !v.trim().is_empty() => (
                v.parse::<Simd>().map_err(|_| {
                    anyhow!("{SIMD_ENV} = {v:?}: must be auto, avx512, avx2 or scalar")
                })?,
                format!("{SIMD_ENV} = {v}"),
            ),
            _ => (Simd::Auto, "auto".to_string()),
        },
    };
    match simd.resolve() {
        Ok(_) => Ok(simd),
        Err(corrugation::Error::InvalidParameter { reason, .. }) => bail!("{from}: {reason}"),
        Err(e) => bail!("{from}: {e}"),
    }
}

/// The error of the accelerated-wear shortcut for the real model (its
/// wear_gain read as the real per-pass K_b), at constant speed, printed on
/// stderr.
fn acceleration_error(
    real_model: &ModalModel,
    factor: f64,
    real_passes: f64,
) -> Result<AccelerationSummary> {
    let real = ModalModel {
        wear_acceleration: 1.0,
        ..real_model.clone()
    };
    let e = accelerated_wear_error(
        &real,
        &SpeedDistribution::Constant,
        factor,
        real_passes,
        &GrowthOptions::default(),
    )?;
    eprintln!(
        "accelerated wear F = {factor}: exact error of the shortcut at the growth peak \
         ({:.2} Hz) = {:.4e} in ln amplitude ({:.4e} %); eq (36) estimate {:.4e} %",
        e.peak_frequency_hz,
        e.exact_log_error_at_real_peak,
        100.0 * e.exact_log_error_at_real_peak.exp_m1(),
        e.paper_estimate_percent
    );
    Ok(AccelerationSummary::from(&e))
}

/// The checked inputs of a run.
struct Run {
    /// The model simulated: the real one accelerated by F.
    model: ModalModel,
    /// Grid spacing, m.
    dx: f64,
    /// The initial profile, m.
    initial: Vec<f64>,
    /// The speed ratio of every model pass.
    speeds: Vec<f64>,
    /// The acceleration factor F.
    factor: f64,
    /// The band whose peak is tracked (Hz at mean speed).
    band: Option<(f64, f64)>,
    /// The accelerated-wear error (F > 1).
    acceleration: Option<AccelerationSummary>,
    options: SimulationOptions,
}

impl Run {
    /// Reads and checks every input before any pass runs.
    fn prepare(args: &Args) -> Result<Run> {
        let real_model = load_model(&args.model)?;
        let factor = args.acceleration;
        if !(factor.is_finite() && factor >= 1.0) {
            bail!("--acceleration = {factor}: must be a finite number >= 1");
        }
        let (dx, initial) = initial_profile(args)?;
        let speeds = speed_ratios(args)?;
        let (model, acceleration) = if factor > 1.0 {
            let real_passes = speeds.len() as f64 * factor;
            (
                real_model.accelerated(factor)?,
                Some(acceleration_error(&real_model, factor, real_passes)?),
            )
        } else {
            (real_model, None)
        };
        let band = match &args.peak_band {
            None => None,
            Some(v) if v.len() == 2 && v[0].is_finite() && v[1] > v[0] => Some((v[0], v[1])),
            Some(v) => bail!("--peak-band = {v:?}: give two frequencies F1,F2 (Hz) with F1 < F2"),
        };
        if args.peak_every == 0 {
            bail!("--peak-every = 0: must be >= 1");
        }
        if !(args.checkpoint_seconds.is_finite() && args.checkpoint_seconds > 0.0) {
            bail!(
                "--checkpoint-seconds = {}: must be > 0",
                args.checkpoint_seconds
            );
        }
        if let Some(k) = args.snapshots.iter().find(|&&k| k > speeds.len()) {
            bail!(
                "--snapshots: pass {k} is beyond the {} passes of the run",
                speeds.len()
            );
        }
        let options = SimulationOptions {
            threads: (args.threads > 0).then_some(args.threads),
            simd: simd_choice(args.simd)?,
            ..SimulationOptions::default()
        };
        // Validates the model on the grid early.
        Simulator::new(&model, dx, options.clone())?;
        Ok(Run {
            model,
            dx,
            initial,
            speeds,
            factor,
            band,
            acceleration,
            options,
        })
    }

    /// The fingerprint of everything that shapes the outputs.
    fn fingerprint(&self, peak_every: usize) -> Fingerprint {
        let fp = Fingerprint::of_simulation(&self.model, self.dx, &self.initial, &self.speeds)
            .with_f64s(&[self.factor]);
        match self.band {
            Some((a, b)) => fp.with_f64s(&[a, b, peak_every as f64]),
            None => fp,
        }
    }

    /// Passes after which the observer runs: snapshots, band peaks, every
    /// ~2e8 mode-steps from `from` (so that checkpoints come often: well
    /// under a second of work) and the --stop-after pass.
    fn observe_after(&self, args: &Args, from: usize) -> Vec<usize> {
        let total = self.speeds.len();
        let mut observe: Vec<usize> = args.snapshots.clone();
        if self.band.is_some() {
            observe.extend((0..=total).step_by(args.peak_every));
        }
        let steps = (self.initial.len().max(1) * self.model.modes.len()) as f64;
        let per_chunk = (2e8 / steps).max(1.0) as usize;
        observe.extend((from..=total).step_by(per_chunk.max(1)));
        if let Some(k) = args.stop_after {
            observe.push(k.min(total));
        }
        observe
    }
}

/// What the observer records after the passes it sees: band peaks,
/// snapshots and checkpoints.
struct Recorder<'a> {
    args: &'a Args,
    dx: f64,
    band: Option<(f64, f64)>,
    analyser: SpectrumAnalyser,
    fingerprint: Fingerprint,
    peaks: Vec<BandPeak>,
    /// The pass the run (re)started from.
    first_pass: usize,
    last_save: Instant,
    interval: Duration,
}

impl Recorder<'_> {
    fn record(&mut self, st: &SimulationState) -> Result<()> {
        let k = st.passes_done;
        if let Some((lo, hi)) = self.band
            && k.is_multiple_of(self.args.peak_every)
            && self.peaks.last().is_none_or(|r| r.pass < k)
            && (k > self.first_pass || self.peaks.is_empty())
        {
            let p = self
                .analyser
                .peak_in_band(&st.profile, lo, hi)?
                .ok_or_else(|| {
                    anyhow!("--peak-band {lo},{hi}: no DFT bin of this grid lies in the band")
                })?;
            self.peaks.push(BandPeak {
                pass: k,
                frequency_hz: p.frequency_hz,
                wavelength_m: p.wavelength_m,
                ln_amplitude: p.amplitude.ln() + st.log_scale(),
            });
        }
        if self.args.snapshots.contains(&k) && (k > self.first_pass || k == 0) {
            let (text, _) = profile_csv(self.dx, &st.profile, st.log2_scale);
            let path = sibling(&self.args.out, &format!(".pass{k}.csv"));
            write_atomic(&path, text.as_bytes())?;
        }
        if let Some(c) = &self.args.checkpoint
            && (self.last_save.elapsed() >= self.interval || self.args.stop_after == Some(k))
        {
            let ck = Checkpoint {
                fingerprint: self.fingerprint,
                state: st.clone(),
                band_peaks: self.peaks.clone(),
            };
            ck.save(c).map_err(|e| anyhow!("{}: {e}", c.display()))?;
            self.last_save = Instant::now();
        }
        Ok(())
    }
}

/// Runs the passes from the checkpoint `ck` (or the start) to the end,
/// recording as it goes; the final state and the recorder.
fn run_passes<'a>(
    args: &'a Args,
    run: &Run,
    ck: Checkpoint,
) -> Result<(SimulationState, Recorder<'a>)> {
    let mut state = ck.state;
    let observe = run.observe_after(args, state.passes_done);
    let bar = if std::io::stderr().is_terminal() {
        indicatif::ProgressBar::new(run.speeds.len() as u64)
    } else {
        indicatif::ProgressBar::hidden()
    };
    bar.set_position(state.passes_done as u64);
    let mut rec = Recorder {
        args,
        dx: run.dx,
        band: run.band,
        analyser: SpectrumAnalyser::new(run.initial.len(), run.dx, run.model.mean_speed)?,
        fingerprint: ck.fingerprint,
        peaks: ck.band_peaks,
        first_pass: state.passes_done,
        last_save: Instant::now(),
        interval: Duration::from_secs_f64(args.checkpoint_seconds),
    };
    let mut failure: Option<anyhow::Error> = None;
    let mut stopped = false;
    let (model, dx, speeds) = (&run.model, run.dx, &run.speeds);
    let finished = simulate_observed(
        model,
        dx,
        &mut state,
        speeds,
        &run.options,
        &observe,
        |st| {
            bar.set_position(st.passes_done as u64);
            if let Err(e) = rec.record(st) {
                failure = Some(e);
                return ControlFlow::Break(());
            }
            if args.stop_after == Some(st.passes_done) {
                stopped = true;
                return ControlFlow::Break(());
            }
            ControlFlow::Continue(())
        },
    )?;
    bar.finish_and_clear();
    if let Some(e) = failure {
        return Err(e);
    }
    if stopped && !finished {
        let saved = if args.checkpoint.is_some() {
            " (checkpoint saved)"
        } else {
            ""
        };
        bail!(
            "stopped after pass {} as asked by --stop-after{saved}",
            state.passes_done
        );
    }
    Ok((state, rec))
}

/// Writes the final profile (and says so where it had to be written
/// scaled) and its spectrum; whether the profile was scaled.
fn write_profile(
    args: &Args,
    run: &Run,
    state: &SimulationState,
    rec: &mut Recorder,
) -> Result<bool> {
    let (text, scaled) = profile_csv(run.dx, &state.profile, state.log2_scale);
    if scaled {
        eprintln!(
            "the final profile does not fit a double: {} holds z_scaled, the true profile is \
             z_scaled * exp({}) (see --summary)",
            args.out.display(),
            fmt_f64(state.log_scale())
        );
    }
    write_atomic(&args.out, text.as_bytes())?;
    if let Some(p) = &args.spectrum {
        let mut s = String::from("frequency_hz,wavelength_m,amplitude\n");
        let scale = state.log_scale().exp();
        for b in rec.analyser.spectrum(&state.profile)? {
            s.push_str(&format!(
                "{},{},{}\n",
                fmt_f64(b.frequency_hz),
                fmt_f64(b.wavelength_m),
                fmt_f64(b.amplitude * scale)
            ));
        }
        write_atomic(p, s.as_bytes())?;
    }
    Ok(scaled)
}

/// The band peaks' CSV (--peak-out, default <out stem>.peak.csv).
fn write_peaks(args: &Args, peaks: &[BandPeak]) -> Result<()> {
    let mut s = String::from("pass,frequency_hz,wavelength_m,ln_amplitude,amplitude\n");
    for r in peaks {
        s.push_str(&format!(
            "{},{},{},{},{}\n",
            r.pass,
            fmt_f64(r.frequency_hz),
            fmt_f64(r.wavelength_m),
            fmt_f64(r.ln_amplitude),
            fmt_f64(r.ln_amplitude.exp())
        ));
    }
    let path = args
        .peak_out
        .clone()
        .unwrap_or_else(|| sibling(&args.out, ".peak.csv"));
    write_atomic(&path, s.as_bytes())
}

/// The --summary JSON.
fn summary(run: &Run, state: &SimulationState, peaks: &[BandPeak], scaled: bool) -> Summary {
    let (speeds, total) = (&run.speeds, run.speeds.len());
    let mean = speeds.iter().sum::<f64>() / total.max(1) as f64;
    let var = speeds.iter().map(|a| (a - mean) * (a - mean)).sum::<f64>() / total.max(1) as f64;
    let max_abs = state.profile.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let n_points = run.initial.len();
    Summary {
        model_passes: total,
        real_passes: total as f64 * run.factor,
        points: n_points,
        dx: run.dx,
        track_length: n_points as f64 * run.dx,
        mean_speed: run.model.mean_speed,
        wear_gain_per_model_pass: run.model.wear_gain,
        acceleration: run.acceleration,
        speed_ratio_mean: mean,
        speed_ratio_std: var.sqrt(),
        log_scale: state.log_scale(),
        log_max_abs_profile: max_abs.ln() + state.log_scale(),
        output_scaled: scaled,
        final_band_peak: peaks.last().copied().filter(|r| r.pass == total),
    }
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<()> {
    let run = Run::prepare(&args)?;
    let fingerprint = run.fingerprint(args.peak_every);
    let ck = match &args.checkpoint {
        Some(c) => Checkpoint::resume_or_start(c, fingerprint, &run.initial)
            .map_err(|e| anyhow!("{}: {e}", c.display()))?,
        None => Checkpoint::start(fingerprint, &run.initial),
    };
    if ck.state.passes_done > 0 {
        eprintln!(
            "resuming from the checkpoint after pass {}",
            ck.state.passes_done
        );
    }
    let (state, mut rec) = run_passes(&args, &run, ck)?;
    let scaled = write_profile(&args, &run, &state, &mut rec)?;
    if run.band.is_some() {
        write_peaks(&args, &rec.peaks)?;
    }
    if let Some(p) = &args.summary {
        let s = summary(&run, &state, &rec.peaks, scaled);
        write_atomic(p, to_json(&s)?.as_bytes())?;
    }
    if let Some(c) = &args.checkpoint {
        Checkpoint::remove(c).map_err(|e| anyhow!("{}: {e}", c.display()))?;
    }
    Ok(())
}
