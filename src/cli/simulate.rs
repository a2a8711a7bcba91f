//! `corrugation simulate`: the time-domain multi-pass simulation.
//!
//! ```text
//! corrugation simulate --model M.toml --profile-csv P.csv --speeds-file S.txt --out OUT.csv
//!     [--checkpoint C] [--snapshots 10,100] [--spectrum SPEC.csv]
//!     [--peak-band 250,350 [--peak-out PEAK.csv] [--peak-every K]] [--summary S.json]
//! corrugation simulate --model M.toml --profile bump --length 6 --dx 2e-4
//!     --dist normal --std 0.05 --seed 1 --passes 50000 --acceleration 1000 --out OUT.csv
//! ```

use std::io::IsTerminal;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use anyhow::{Context, Result, anyhow, bail};
use clap::Args as ClapArgs;
use corrugation::ModalModel;
use corrugation::formats::{parse_profile, parse_speed_ratios, parse_third_octave_spectrum};
use corrugation::multipass::{
    AccelerationError, SimulationOptions, SimulationState, Simulator, acceleration_error,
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
    /// Testing hook: save the checkpoint after this many passes and stop.
    #[arg(long, hide = true)]
    pub stop_after: Option<usize>,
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
    acceleration: Option<AccelerationError>,
    speed_ratio_mean: f64,
    speed_ratio_std: f64,
    log_scale: f64,
    log_max_abs_profile: f64,
    output_scaled: bool,
    final_band_peak: Option<PeakRow>,
}

#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
struct PeakRow {
    pass: usize,
    frequency_hz: f64,
    wavelength_m: f64,
    ln_amplitude: f64,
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

/// FNV-1a 64 of the inputs that determine the output.
struct Fingerprint(u64);
impl Fingerprint {
    fn new() -> Self {
        Fingerprint(0xcbf2_9ce4_8422_2325)
    }
    fn bytes(&mut self, b: &[u8]) {
        for &x in b {
            self.0 ^= x as u64;
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    fn f64s(&mut self, v: &[f64]) {
        for x in v {
            self.bytes(&x.to_bits().to_le_bytes());
        }
    }
}

#[derive(Serialize, serde::Deserialize)]
struct Checkpoint {
    version: u32,
    fingerprint: String,
    passes_done: usize,
    log2_scale: i64,
    profile_bits: Vec<u64>,
    /// (pass, frequency, wavelength, ln amplitude) as f64 bits.
    peak_rows: Vec<(usize, u64, u64, u64)>,
}

fn save_checkpoint(
    path: &Path,
    fp: &str,
    state: &SimulationState,
    peaks: &[PeakRow],
) -> Result<()> {
    let c = Checkpoint {
        version: 1,
        fingerprint: fp.to_string(),
        passes_done: state.passes_done,
        log2_scale: state.log2_scale,
        profile_bits: state.profile.iter().map(|v| v.to_bits()).collect(),
        peak_rows: peaks
            .iter()
            .map(|r| {
                (
                    r.pass,
                    r.frequency_hz.to_bits(),
                    r.wavelength_m.to_bits(),
                    r.ln_amplitude.to_bits(),
                )
            })
            .collect(),
    };
    write_atomic(path, serde_json::to_string(&c)?.as_bytes())
}

fn load_checkpoint(
    path: &Path,
    fp: &str,
    points: usize,
) -> Result<Option<(SimulationState, Vec<PeakRow>)>> {
    if !path.exists() {
        return Ok(None);
    }
    let text = read_text(path)?;
    let c: Checkpoint = serde_json::from_str(&text)
        .with_context(|| format!("{}: not a simulate checkpoint", path.display()))?;
    if c.version != 1 || c.fingerprint != fp || c.profile_bits.len() != points {
        bail!(
            "{}: the checkpoint was written by a different run (other inputs); delete it to start afresh",
            path.display()
        );
    }
    let state = SimulationState {
        passes_done: c.passes_done,
        profile: c.profile_bits.into_iter().map(f64::from_bits).collect(),
        log2_scale: c.log2_scale,
    };
    let peaks = c
        .peak_rows
        .into_iter()
        .map(|(p, f, w, l)| PeakRow {
            pass: p,
            frequency_hz: f64::from_bits(f),
            wavelength_m: f64::from_bits(w),
            ln_amplitude: f64::from_bits(l),
        })
        .collect();
    Ok(Some((state, peaks)))
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<()> {
    let real_model = load_model(&args.model)?;
    if !(args.acceleration.is_finite() && args.acceleration >= 1.0) {
        bail!(
            "--acceleration = {}: must be a finite number >= 1",
            args.acceleration
        );
    }
    let (dx, initial) = initial_profile(&args)?;
    let speeds = speed_ratios(&args)?;
    let n_points = initial.len();
    let factor = args.acceleration;
    let model: ModalModel = if factor > 1.0 {
        real_model.accelerated(factor)?
    } else {
        real_model.clone()
    };
    let real_passes = speeds.len() as f64 * factor;
    let accel = if factor > 1.0 {
        let e = acceleration_error(&real_model, factor, real_passes)?;
        eprintln!(
            "accelerated wear F = {factor}: exact error of the shortcut at the growth peak \
             ({:.2} Hz) = {:.4e} in ln amplitude ({:.4e} %); eq (36) estimate {:.4e} %",
            e.peak_frequency_hz, e.exact_error_ln, e.exact_error_percent, e.eq36_estimate_percent
        );
        Some(e)
    } else {
        None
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
    let total = speeds.len();
    for &k in &args.snapshots {
        if k > total {
            bail!("--snapshots: pass {k} is beyond the {total} passes of the run");
        }
    }
    let options = SimulationOptions {
        threads: args.threads,
        ..SimulationOptions::default()
    };
    // Validates the model on the grid early.
    Simulator::new(&model, dx, options.clone())?;

    let mut fp = Fingerprint::new();
    fp.bytes(model.to_toml_string().as_bytes());
    fp.f64s(&[dx, factor]);
    fp.f64s(&initial);
    fp.f64s(&speeds);
    if let Some((a, b)) = band {
        fp.f64s(&[a, b, args.peak_every as f64]);
    }
    let fp = format!("{:016x}", fp.0);

    let (mut state, mut peaks) = match &args.checkpoint {
        Some(c) => load_checkpoint(c, &fp, n_points)?
            .unwrap_or_else(|| (SimulationState::initial(&initial), Vec::new())),
        None => (SimulationState::initial(&initial), Vec::new()),
    };
    if state.passes_done > 0 {
        eprintln!(
            "resuming from the checkpoint after pass {}",
            state.passes_done
        );
    }

    let mut analyser = SpectrumAnalyser::new(n_points, dx, model.mean_speed)?;
    let mut observe: Vec<usize> = args.snapshots.clone();
    if band.is_some() {
        observe.extend((0..=total).step_by(args.peak_every));
    }
    // Bounded work between observer calls so that checkpoints come often:
    // about 2e8 mode-steps (well under a second).
    let per_chunk = (2e8 / (n_points.max(1) * model.modes.len()) as f64).max(1.0) as usize;
    observe.extend((state.passes_done..=total).step_by(per_chunk.max(1)));
    if let Some(k) = args.stop_after {
        observe.push(k.min(total));
    }

    let bar = if std::io::stderr().is_terminal() {
        indicatif::ProgressBar::new(total as u64)
    } else {
        indicatif::ProgressBar::hidden()
    };
    bar.set_position(state.passes_done as u64);
    let mut last_save = Instant::now();
    let interval = Duration::from_secs_f64(args.checkpoint_seconds);
    let mut failure: Option<anyhow::Error> = None;
    let mut stopped = false;
    let snapshots = args.snapshots.clone();
    let first_pass = state.passes_done;
    let finished = simulate_observed(&model, dx, &mut state, &speeds, &options, &observe, |st| {
        let k = st.passes_done;
        bar.set_position(k as u64);
        let step = (|| -> Result<()> {
            if let Some((lo, hi)) = band
                && k % args.peak_every == 0
                && peaks.last().is_none_or(|r| r.pass < k)
                && (k > first_pass || peaks.is_empty())
            {
                let p = analyser.peak_in_band(&st.profile, lo, hi)?.ok_or_else(|| {
                    anyhow!("--peak-band {lo},{hi}: no DFT bin of this grid lies in the band")
                })?;
                peaks.push(PeakRow {
                    pass: k,
                    frequency_hz: p.frequency_hz,
                    wavelength_m: p.wavelength_m,
                    ln_amplitude: p.amplitude.ln() + st.log_scale(),
                });
            }
            if snapshots.contains(&k) && (k > first_pass || k == 0) {
                let (text, _) = profile_csv(dx, &st.profile, st.log2_scale);
                write_atomic(
                    &sibling(&args.out, &format!(".pass{k}.csv")),
                    text.as_bytes(),
                )?;
            }
            if let Some(c) = &args.checkpoint
                && (last_save.elapsed() >= interval || args.stop_after == Some(k))
            {
                save_checkpoint(c, &fp, st, &peaks)?;
                last_save = Instant::now();
            }
            Ok(())
        })();
        if let Err(e) = step {
            failure = Some(e);
            return ControlFlow::Break(());
        }
        if args.stop_after == Some(k) {
            stopped = true;
            return ControlFlow::Break(());
        }
        ControlFlow::Continue(())
    })?;
    bar.finish_and_clear();
    if let Some(e) = failure {
        return Err(e);
    }
    if stopped && !finished {
        bail!(
            "stopped after pass {} as asked by --stop-after{}",
            state.passes_done,
            if args.checkpoint.is_some() {
                " (checkpoint saved)"
            } else {
                ""
            }
        );
    }

    let (text, scaled) = profile_csv(dx, &state.profile, state.log2_scale);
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
        for b in analyser.spectrum(&state.profile)? {
            s.push_str(&format!(
                "{},{},{}\n",
                fmt_f64(b.frequency_hz),
                fmt_f64(b.wavelength_m),
                fmt_f64(b.amplitude * scale)
            ));
        }
        write_atomic(p, s.as_bytes())?;
    }
    if band.is_some() {
        let mut s = String::from("pass,frequency_hz,wavelength_m,ln_amplitude,amplitude\n");
        for r in &peaks {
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
        write_atomic(&path, s.as_bytes())?;
    }
    if let Some(p) = &args.summary {
        let mean = speeds.iter().sum::<f64>() / total.max(1) as f64;
        let var = speeds.iter().map(|a| (a - mean) * (a - mean)).sum::<f64>() / total.max(1) as f64;
        let max_abs = state.profile.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let summary = Summary {
            model_passes: total,
            real_passes,
            points: n_points,
            dx,
            track_length: n_points as f64 * dx,
            mean_speed: model.mean_speed,
            wear_gain_per_model_pass: model.wear_gain,
            acceleration: accel,
            speed_ratio_mean: mean,
            speed_ratio_std: var.sqrt(),
            log_scale: state.log_scale(),
            log_max_abs_profile: max_abs.ln() + state.log_scale(),
            output_scaled: scaled,
            final_band_peak: peaks.last().copied().filter(|r| r.pass == total),
        };
        write_atomic(p, to_json(&summary)?.as_bytes())?;
    }
    if let Some(c) = &args.checkpoint
        && c.exists()
    {
        std::fs::remove_file(c)
            .with_context(|| format!("{}: cannot remove the finished checkpoint", c.display()))?;
    }
    Ok(())
}
