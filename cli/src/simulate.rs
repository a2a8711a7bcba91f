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
//! The simulation, its checkpoint ([`corrugation::multipass::Checkpoint`]),
//! the accelerated-wear error ([`corrugation::growth::accelerated_wear_error`])
//! and the checks of the passes, the speed sequence, the peak band, the
//! snapshots and the checkpoint cadence ([`corrugation::multipass::RunFlags`])
//! are the library's; the run's files (the inputs read, the outputs
//! declared, the checkpoint resumed or saved, what a stopped run commits)
//! are the I/O crate's ([`corrugation_io::simulation`]). This file maps the
//! flags to the request and the files, words the refusals in the flags'
//! terms, checks the budget, and keeps the terminal: the progress bar,
//! Ctrl-C and the command that resumes.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use anyhow::{Result, anyhow, bail};
use clap::Args as ClapArgs;
use corrugation::ModalModel;
use corrugation::estimate::{self, SimulationSize};
use corrugation::growth::AcceleratedWearError;
use corrugation::multipass::run_flags::Passes;
use corrugation::multipass::{
    CancelFlag, PassModel, PeakBand, PreparedSimulation, RunFlags, Simd, SimulationError,
    SimulationOptions, SimulationRequest,
};
use corrugation::profile::{Grid, ProfileFlags};
use corrugation::speed::Family;
use corrugation_io::simulation::{
    Named, Outcome, SimulationFiles, SimulationFront, Slots, default_checkpoint, measured_profile,
    roughness_profile, sibling, simd_choice, speed_ratios,
};

use super::budget::BudgetArgs;
use super::common::{fmt_f64, keep_warnings, to_json, with_flags};
use super::output::{self, Outputs, parse_count, parse_seed};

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

impl ProfileKind {
    /// The library's kind.
    fn library(self) -> corrugation::profile::ProfileKind {
        use corrugation::profile::ProfileKind as Kind;
        match self {
            ProfileKind::Sine => Kind::Sine,
            ProfileKind::Step => Kind::Step,
            ProfileKind::Bump => Kind::Bump,
            ProfileKind::Roughness => Kind::Roughness,
        }
    }
}

/// The contact law of `simulate --contact`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ContactArg {
    /// The linearised contact spring and wear (the modal model).
    Linear,
    /// The Hertz law, contact loss and the wear of the instantaneous load
    /// (needs --physical).
    Hertz,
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

impl DistKind {
    /// The library's family.
    fn family(self) -> Family {
        match self {
            DistKind::Normal => Family::Normal,
            DistKind::Uniform => Family::Uniform,
            DistKind::Triangular => Family::Triangular,
        }
    }
}

/// Arguments of `corrugation simulate`.
///
/// The initial profile is `--profile-csv FILE` or `--profile KIND` (with
/// that kind's parameters only); the passes are `--speeds-file FILE` or
/// `--passes N` with `--speed-ratio A`, `--dist D --std S | --width95 W`, or
/// neither (every pass at the mean speed). Flags that would be ignored by
/// the chosen form are refused.
// The field docs are the --help text, verbatim (clap): not Markdown.
#[allow(rustdoc::invalid_html_tags)]
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// Modal model TOML (its wear_gain is the real per-pass K_b).
    #[arg(
        long,
        value_name = "FILE",
        required_unless_present = "physical",
        conflicts_with = "physical"
    )]
    pub model: Option<PathBuf>,
    /// Physical parameters TOML (lumped rail layers): the model is derived
    /// from it (`corrugation model --physical`); needed by --contact hertz.
    #[arg(long, value_name = "FILE")]
    pub physical: Option<PathBuf>,
    /// Contact law: `linear` (the linearised spring and wear of the modal
    /// model, the default) or `hertz` (the Hertz law with contact loss and
    /// the wear of the instantaneous load; needs --physical). The Hertz
    /// pass runs one pass at a time and does not take --checkpoint,
    /// --snapshots, --spectrum, --peak-band, --simd, --threads or
    /// --acceleration (set the physical file's wear_acceleration instead).
    #[arg(long, value_enum, default_value_t = ContactArg::Linear)]
    pub contact: ContactArg,
    /// With --contact hertz: CSV x,force_n of the contact force of the last
    /// pass. With --moving: CSV x_m,wheel1_n,... (each wheel's contact
    /// force over the last pass, N).
    #[arg(long, value_name = "FILE")]
    pub force_out: Option<PathBuf>,
    /// The wheels roll over the track's supports (needs --physical FILE
    /// with a `[track]`): the rail a ring of Timoshenko elements on the
    /// sleepers, x = 0 above a sleeper, each pass at its own speed
    /// (docs/model.md, "The moving wheel in the simulation"). Linear contact,
    /// or --contact hertz (the Hertz law with contact loss, eq (MW11));
    /// the file's contact filter for one wheel (--contact-filter none with
    /// --train); no --acceleration.
    #[arg(long)]
    pub moving: bool,
    /// With --moving: the train (docs/formats.md, "Train file"); one wheel
    /// at the physical file's load and mass without it.
    #[arg(long, value_name = "FILE")]
    pub train: Option<PathBuf>,
    /// With --moving: CSV of the last pass's growth against wavelength and
    /// position in the bay (docs/model.md, "The bay map"; columns in
    /// docs/formats.md).
    #[arg(long, value_name = "FILE")]
    pub bay_map: Option<PathBuf>,
    /// Contact filter: `none` simulates without the model's filter (the
    /// model's `contact_filter`, applied as a convolution along x, is the
    /// default); `hertz` needs the model's `contact_semi_axis`.
    #[arg(long, value_enum)]
    pub contact_filter: Option<super::track_growth::FilterArg>,
    /// Measured initial profile: CSV with header x,z (m), x uniform from 0.
    #[arg(long, value_name = "FILE", conflicts_with_all = [
        "profile", "length", "dx", "amplitude", "wavelength", "height", "position",
        "bump_length", "roughness_spectrum", "roughness_seed",
    ])]
    pub profile_csv: Option<PathBuf>,
    /// Generated initial profile (on --length / --dx).
    #[arg(long, value_enum)]
    pub profile: Option<ProfileKind>,
    /// Track length for generated profiles, m (N = length / dx points, 2 to
    /// 1e9) [default: 6].
    #[arg(long, value_name = "M", allow_negative_numbers = true)]
    pub length: Option<f64>,
    /// Grid spacing for generated profiles, m [default: 0.0002].
    #[arg(long, value_name = "M", allow_negative_numbers = true)]
    pub dx: Option<f64>,
    /// Sine amplitude, m (--profile sine) [default: 1e-6].
    #[arg(long, value_name = "M", allow_negative_numbers = true)]
    pub amplitude: Option<f64>,
    /// Sine wavelength, m (--profile sine) [default: 0.074].
    #[arg(long, value_name = "M", allow_negative_numbers = true)]
    pub wavelength: Option<f64>,
    /// Step or bump height, m (--profile step, bump) [default: 1e-6].
    #[arg(long, value_name = "M", allow_negative_numbers = true)]
    pub height: Option<f64>,
    /// Step or bump position, m (--profile step, bump) [default: 0.1].
    #[arg(long, value_name = "M", allow_negative_numbers = true)]
    pub position: Option<f64>,
    /// Bump length, m (--profile bump) [default: 0.001].
    #[arg(long, value_name = "M", allow_negative_numbers = true)]
    pub bump_length: Option<f64>,
    /// One-third-octave roughness spectrum (--profile roughness): CSV
    /// wavelength_m,level_db (dB re 1 um).
    #[arg(long, value_name = "FILE")]
    pub roughness_spectrum: Option<PathBuf>,
    /// Seed of the random roughness phases (--profile roughness) [default: 0].
    #[arg(long, value_name = "N", allow_negative_numbers = true, value_parser = parse_seed)]
    pub roughness_seed: Option<u64>,
    /// Speed ratios, one per line, one line per (model) pass.
    #[arg(long, value_name = "FILE", conflicts_with_all = [
        "speed_ratio", "dist", "passes", "std", "width95", "seed",
    ])]
    pub speeds_file: Option<PathBuf>,
    /// A constant speed ratio for every pass (with --passes).
    #[arg(long, value_name = "A", conflicts_with_all = ["dist", "std", "width95", "seed"], allow_negative_numbers = true)]
    pub speed_ratio: Option<f64>,
    /// Random speeds (with --std or --width95, --seed, --passes).
    #[arg(long, value_enum)]
    pub dist: Option<DistKind>,
    /// Standard deviation of the speed ratio (with --dist).
    #[arg(
        long,
        value_name = "S",
        conflicts_with = "width95",
        requires = "dist",
        allow_negative_numbers = true
    )]
    pub std: Option<f64>,
    /// Width of the central interval holding 95 % of passes (with --dist).
    #[arg(
        long,
        value_name = "W",
        requires = "dist",
        allow_negative_numbers = true
    )]
    pub width95: Option<f64>,
    /// Seed of the random speeds (ChaCha8, stream 0; with --dist) [default: 0].
    #[arg(long, value_name = "N", requires = "dist", allow_negative_numbers = true, value_parser = parse_seed)]
    pub seed: Option<u64>,
    /// Real passes (with --speed-ratio or --dist, or alone for every pass at
    /// the mean speed; 50000, 5e4 and 50_000 are accepted); with
    /// --acceleration F, passes / F model passes are run.
    #[arg(long, value_name = "N", value_parser = parse_count, allow_negative_numbers = true)]
    pub passes: Option<usize>,
    /// Accelerated-wear factor F >= 1: K_b -> F K_b, each model pass standing
    /// for F real passes. The exact error of the shortcut and eq (36)'s
    /// estimate are printed on stderr and in the summary.
    #[arg(
        long,
        value_name = "F",
        default_value_t = 1.0,
        allow_negative_numbers = true
    )]
    pub acceleration: f64,
    /// Profile after the last pass: CSV x,z (m) (x,z_scaled where the
    /// profile no longer fits a double, see --summary). A missing folder on the path is created.
    #[arg(long, value_name = "FILE")]
    pub out: PathBuf,
    /// Also write the profile after these (model) pass numbers, to
    /// <out stem>.pass<k>.csv next to --out (comma separated; 0 is the
    /// initial profile).
    #[arg(long, value_name = "K,...", value_delimiter = ',', value_parser = parse_count, allow_negative_numbers = true)]
    pub snapshots: Vec<usize>,
    /// Amplitude spectrum of the final profile: CSV frequency_hz,wavelength_m,amplitude.
    #[arg(long, value_name = "FILE")]
    pub spectrum: Option<PathBuf>,
    /// Track the largest spectral peak in this band (Hz at mean speed), e.g. 250,350.
    #[arg(
        long,
        value_name = "F1,F2",
        value_delimiter = ',',
        num_args = 1,
        allow_negative_numbers = true
    )]
    pub peak_band: Option<Vec<f64>>,
    /// CSV of the band's peak against pass number (with --peak-band)
    /// [default: <out stem>.peak.csv].
    #[arg(long, value_name = "FILE", requires = "peak_band")]
    pub peak_out: Option<PathBuf>,
    /// Record the band's peak every this many passes (with --peak-band)
    /// [default: 1].
    #[arg(long, value_name = "K", value_parser = parse_count, requires = "peak_band", allow_negative_numbers = true)]
    pub peak_every: Option<usize>,
    /// JSON summary of the run.
    #[arg(long, value_name = "FILE")]
    pub summary: Option<PathBuf>,
    /// Checkpoint file (not with --contact hertz): saved atomically every
    /// --checkpoint-seconds and at
    /// Ctrl-C; a rerun of the same command resumes from it and writes
    /// identical output. Locked for the run. Without it, Ctrl-C saves one
    /// beside --out (<out>.checkpoint) and prints the command to resume.
    #[arg(long, value_name = "FILE")]
    pub checkpoint: Option<PathBuf>,
    /// Seconds of work between checkpoints (with --checkpoint) [default: 5].
    #[arg(
        long,
        value_name = "S",
        requires = "checkpoint",
        allow_negative_numbers = true
    )]
    pub checkpoint_seconds: Option<f64>,
    /// Threads for the simulation (0: up to two).
    #[arg(long, value_name = "N", default_value_t = 0, value_parser = parse_count, allow_negative_numbers = true)]
    pub threads: usize,
    /// Instruction set of the fast kernel [default: auto, the best this CPU
    /// has]. Every choice gives the same bits; one the CPU lacks is refused.
    /// Without --simd the environment variable CORRUGATION_SIMD (same
    /// values) is read, if set.
    #[arg(long, value_enum)]
    pub simd: Option<SimdKind>,
    #[command(flatten)]
    pub budget: BudgetArgs,
    /// Testing hook: save the checkpoint after this many passes and stop.
    #[arg(long, hide = true, value_parser = parse_count, allow_negative_numbers = true)]
    pub stop_after: Option<usize>,
}

impl Args {
    /// The library's initial profile of the flags ([`ProfileFlags`]).
    fn profile_flags(&self) -> ProfileFlags {
        ProfileFlags {
            kind: self.profile.map(ProfileKind::library),
            measured: self.profile_csv.is_some(),
            amplitude: self.amplitude,
            wavelength: self.wavelength,
            height: self.height,
            position: self.position,
            bump_length: self.bump_length,
            roughness_spectrum: self.roughness_spectrum.is_some(),
            roughness_seed: self.roughness_seed,
            length: self.length,
            dx: self.dx,
        }
    }

    /// Refuses a run without an initial profile and a generated-profile
    /// parameter that the chosen kind would ignore ([`ProfileFlags::check`]).
    pub(super) fn check_profile(&self) -> Result<()> {
        (self.profile_flags().check()).map_err(|e| with_flags(&e, PROFILE_FLAGS))
    }

    /// The wavelengths (m) a profile of the run holds, for the band check
    /// of a fitted model ([`ProfileFlags::wavelengths`]).
    pub(super) fn wavelengths(&self, dx: f64, points: usize) -> [f64; 2] {
        self.profile_flags().wavelengths(dx, points)
    }

    /// The grid of a generated profile from --length / --dx
    /// ([`ProfileFlags::grid`]), a kept implausible length noted.
    fn grid(&self) -> Result<Grid> {
        let mut plausibility = super::common::plausibility();
        let grid = self.profile_flags().grid(&mut plausibility, "--length");
        keep_warnings(Path::new("--length"), &plausibility);
        grid.map_err(|e| with_flags(&e, &[("length", "--length"), ("dx", "--dx")]))
    }

    /// The generated initial profile on `grid`, m ([`ProfileFlags::generate`];
    /// the roughness of the --roughness-spectrum file, its errors naming it).
    fn generated(&self, grid: Grid) -> Result<Vec<f64>> {
        if let (Some(ProfileKind::Roughness), Some(p)) = (self.profile, &self.roughness_spectrum) {
            return roughness_profile(p, grid, self.roughness_seed.unwrap_or(0));
        }
        (self.profile_flags().generate(grid, None)).map_err(|e| with_flags(&e, GENERATED_FLAGS))
    }

    /// The initial profile and its spacing (m): the measured one, or the
    /// generated one on --length / --dx.
    pub(super) fn initial_profile(&self) -> Result<(f64, Vec<f64>)> {
        if let Some(p) = &self.profile_csv {
            return measured_profile(p);
        }
        let grid = self.grid()?;
        Ok((grid.dx, self.generated(grid)?))
    }

    /// The passes of the run: the --speeds-file's ratios (read), or the
    /// model passes of the flags ([`RunFlags::passes`]).
    pub(super) fn passes(&self) -> Result<Passes> {
        let mut plausibility = super::common::plausibility();
        let given = (self.speeds_file.as_deref())
            .map(|p| {
                speed_ratios(p, &mut plausibility).inspect(|_| keep_warnings(p, &plausibility))
            })
            .transpose()?;
        self.run_flags().passes(given).map_err(run_error)
    }

    /// The speed ratios of `passes` ([`Passes::sequence`]).
    pub(super) fn speeds(&self, passes: Passes) -> Result<Vec<f64>> {
        Ok(passes
            .sequence(&self.run_flags())
            .map_err(run_error)?
            .ratios())
    }

    /// The library's request of the run's passes and observations
    /// ([`RunFlags`]), as the flags give it.
    fn run_flags(&self) -> RunFlags {
        RunFlags {
            passes: self.passes,
            acceleration: self.acceleration,
            speed_ratio: self.speed_ratio,
            dist: self.dist.map(DistKind::family),
            std: self.std,
            width95: self.width95,
            seed: self.seed,
            peak_band: self.peak_band.clone(),
            peak_every: self.peak_every,
            checkpoint_seconds: self.checkpoint_seconds,
            snapshots: self.snapshots.clone(),
        }
    }
}

/// The command line's flags for the fields of [`RunFlags`], which the
/// library's messages name.
const RUN_FLAGS: &[(&str, &str)] = &[
    ("passes", "--passes"),
    ("acceleration", "--acceleration"),
    ("speed_ratio", "--speed-ratio"),
    ("dist", "--dist"),
    ("std", "--std"),
    ("width95", "--width95"),
    ("speeds_file", "--speeds-file"),
    ("peak_band", "--peak-band"),
    ("peak_every", "--peak-every"),
    ("checkpoint_seconds", "--checkpoint-seconds"),
    ("snapshots", "--snapshots"),
];

/// A refusal of [`RunFlags`] in the command line's words.
fn run_error(e: corrugation::Error) -> anyhow::Error {
    with_flags(&e, RUN_FLAGS)
}

/// `model` with its contact filter overridden by `--contact-filter`:
/// `none` clears it, `hertz` keeps a Hertz filter the model has (a model
/// without `contact_semi_axis` cannot take one).
pub(super) fn with_filter(
    mut model: ModalModel,
    filter: Option<super::track_growth::FilterArg>,
) -> Result<ModalModel> {
    use super::track_growth::FilterArg;
    match filter {
        None => {}
        Some(FilterArg::None) => {
            model = model.without_contact_filter();
        }
        Some(FilterArg::Hertz) if model.filter() == corrugation::pass::ContactFilter::None => {
            bail!(
                "--contact-filter hertz: the model has no Hertz filter (contact_filter = \
                     \"hertz\" with contact_semi_axis); fit it with the filter on"
            );
        }
        Some(FilterArg::Hertz) => {}
    }
    Ok(model)
}

/// "modes" or "sections" (the fitted form).
pub(super) fn model_form(model: &ModalModel) -> &'static str {
    if model.is_fitted() {
        "sections"
    } else {
        "modes"
    }
}

/// The command line's flags for the fields of [`ProfileFlags`], which the
/// library's messages name.
const PROFILE_FLAGS: &[(&str, &str)] = &[
    ("profile", "--profile"),
    ("profile_csv", "--profile-csv"),
    ("amplitude", "--amplitude"),
    ("wavelength", "--wavelength"),
    ("height", "--height"),
    ("position", "--position"),
    ("bump_length", "--bump-length"),
    ("roughness_spectrum", "--roughness-spectrum"),
    ("roughness_seed", "--roughness-seed"),
];

/// The flags of the generators' fields ([`ProfileFlags::generate`]; a
/// bump's `length` is `--bump-length`).
const GENERATED_FLAGS: &[(&str, &str)] = &[
    ("profile", "--profile"),
    ("roughness_spectrum", "--roughness-spectrum"),
    ("height", "--height"),
    ("position", "--position"),
    ("length", "--bump-length"),
    ("amplitude", "--amplitude"),
    ("wavelength", "--wavelength"),
];

/// Prints the error of the accelerated-wear shortcut (the real model's
/// wear_gain read as the real per-pass K_b, at constant speed) on stderr.
fn announce_acceleration(e: &AcceleratedWearError) {
    eprintln!(
        "accelerated wear F = {}: exact error of the shortcut at the growth peak \
         ({:.2} Hz) = {:.4e} in ln amplitude ({:.4e} %); eq (36) estimate {:.4e} %",
        e.factor,
        e.peak_frequency_hz,
        e.exact_log_error_at_real_peak,
        100.0 * e.exact_log_error_at_real_peak.exp_m1(),
        e.paper_estimate_percent
    );
}

/// The checked run: the library's prepared simulation and the
/// accelerated-wear error (F > 1).
struct Run {
    sim: PreparedSimulation,
    acceleration: Option<AcceleratedWearError>,
}

/// The model's file, for messages.
fn model_source(args: &Args) -> String {
    match (&args.model, &args.physical) {
        (Some(m), _) => m.display().to_string(),
        (None, Some(p)) => p.display().to_string(),
        (None, None) => String::from("the model"),
    }
}

/// Checks the flags that need no file ([`RunFlags::check_cadence`], the
/// profile's flags) and gives the band whose peak is recorded.
fn check_scalars(args: &Args) -> Result<Option<PeakBand>> {
    let flags = args.run_flags();
    flags.check_cadence().map_err(run_error)?;
    args.check_profile()?;
    flags.peak_band().map_err(run_error)
}

/// Where the speed ratios of a run come from, for messages.
fn speeds_source(args: &Args) -> String {
    match (&args.speeds_file, args.speed_ratio, args.dist) {
        (Some(p), _, _) => p.display().to_string(),
        (None, Some(_), _) => "--speed-ratio".to_string(),
        (None, None, Some(_)) => "--dist".to_string(),
        _ => "the passes at the mean speed".to_string(),
    }
}

/// The library's refusal of a run with the file or flag named.
fn refusal(args: &Args, e: SimulationError) -> anyhow::Error {
    match e {
        SimulationError::FitBand(e) => {
            let hint = match args.profile {
                Some(ProfileKind::Sine) => "",
                _ => {
                    "; a profile with every wavelength from 2 dx to its length needs the grid's \
                     a_max V / (2 dx) and a_min V / length in the band (a coarser --dx, a \
                     shorter --length, a sine, or a model fitted over a wider band)"
                }
            };
            anyhow!("{}: {e}{hint}", model_source(args))
        }
        e @ SimulationError::UncomputablePass { .. } => anyhow!("{}: {e}", speeds_source(args)),
        e @ SimulationError::NonFinite { .. } => anyhow!(
            "{e}; nothing is written. The passes' speed ratios ({}) or the model give passes \
             the simulation cannot compute",
            speeds_source(args)
        ),
        SimulationError::NoBinInBand { low_hz, high_hz } => {
            anyhow!("--peak-band {low_hz},{high_hz}: no DFT bin of this grid lies in the band")
        }
        SimulationError::MovingBand(e) => anyhow!("--moving on {}: {e}", model_source(args)),
        SimulationError::Invalid(e) | SimulationError::Acceleration(e) => anyhow::Error::from(e),
    }
}

/// The initial grid: the measured profile's, or --length / --dx.
fn initial_grid(args: &Args, measured: &Option<(f64, Vec<f64>)>) -> Result<Grid> {
    Ok(match measured {
        Some((dx, z)) => Grid {
            dx: *dx,
            points: z.len(),
        },
        None => args.grid()?,
    })
}

/// Refuses a snapshot beyond the passes of the run.
fn check_snapshots(args: &Args, passes: usize) -> Result<()> {
    args.run_flags().check_snapshots(passes).map_err(run_error)
}

/// Checks the memory and the time of the run against the budget flags.
fn check_budget(args: &Args, model: &ModalModel, grid: Grid, passes: usize) -> Result<Simd> {
    check_snapshots(args, passes)?;
    let peak_rows = args.run_flags().peak_rows(passes);
    let simd = simd_choice(args.simd.map(Simd::from), "--simd", SIMD_ENV)?;
    let size = SimulationSize {
        points: grid.points,
        passes,
        snapshots: args.snapshots.len(),
        peak_rows,
        threads: args.threads,
    };
    let work = estimate::simulation(model, grid.dx, simd, &size);
    args.budget.check(
        &format!("the simulation ({} points x {passes} passes)", grid.points),
        work.bytes,
        work.seconds,
    )?;
    Ok(simd)
}

impl Run {
    /// Reads and checks every input, and the memory and time of the run,
    /// before anything large is allocated or any pass runs.
    fn prepare(args: &Args) -> Result<Run> {
        let band = check_scalars(args)?;
        let moving = args.moving.then(|| super::moving::load(args)).transpose()?;
        let modal = match moving {
            Some(_) => None,
            None => Some(with_filter(
                super::nonlinear::source_model(args)?,
                args.contact_filter,
            )?),
        };
        let measured = args
            .profile_csv
            .as_deref()
            .map(measured_profile)
            .transpose()?;
        let grid = initial_grid(args, &measured)?;
        let passes = args.passes()?;
        let (simd, model, speeds) = match (modal, &moving) {
            (Some(m), _) => {
                let simd = check_budget(args, &m, grid, passes.count())?;
                (simd, PassModel::Modal(m), args.speeds(passes)?)
            }
            (None, Some(source)) => {
                check_snapshots(args, passes.count())?;
                super::moving::check_memory(args, grid, passes.count())?;
                let speeds = args.speeds(passes)?;
                let wavelengths = args.wavelengths(grid.dx, grid.points);
                let m = super::moving::model(args, source, grid, wavelengths, &speeds)?;
                (Simd::Auto, PassModel::Moving(m), speeds)
            }
            (None, None) => bail!("give --model FILE or --physical FILE"),
        };
        let (dx, initial) = match measured {
            Some(m) => m,
            None => (grid.dx, args.generated(grid)?),
        };
        let request = SimulationRequest {
            wavelength_m: Some(args.wavelengths(dx, initial.len())),
            speeds,
            acceleration: args.acceleration,
            peak_band: band,
            snapshots: args.snapshots.clone(),
            checkpoint_every: (args.checkpoint.as_ref())
                .map(|_| args.run_flags().checkpoint_every()),
            stop_after: args.stop_after,
            options: SimulationOptions {
                threads: (args.threads > 0).then_some(args.threads),
                simd,
                cancel: Some(CancelFlag::from_static(output::interrupt())),
                ..SimulationOptions::default()
            },
            ..SimulationRequest::new(model, dx, initial, Vec::new())
        };
        let sim = request.prepare().map_err(|e| refusal(args, e))?;
        let acceleration = sim.acceleration_error()?;
        if let Some(e) = &acceleration {
            announce_acceleration(e);
        }
        Ok(Run { sim, acceleration })
    }
}

/// The command that resumes this run: the same arguments, with
/// `--checkpoint PATH` added where it was not given.
fn resume_command(checkpoint: &Path) -> String {
    let mut words: Vec<String> = std::env::args().collect();
    if let Some(k) = words.iter().position(|w| w == "--stop-after") {
        words.drain(k..(k + 2).min(words.len()));
    }
    if !words
        .iter()
        .any(|w| w == "--checkpoint" || w.starts_with("--checkpoint="))
    {
        words.push("--checkpoint".into());
        words.push(checkpoint.display().to_string());
    }
    let quote = |w: &String| {
        let plain = !w.is_empty()
            && w.chars()
                .all(|c| c.is_ascii_alphanumeric() || "-_./=:,+@%".contains(c));
        if plain {
            w.clone()
        } else {
            format!("'{}'", w.replace('\'', "'\\''"))
        }
    };
    words.iter().map(quote).collect::<Vec<_>>().join(" ")
}

/// The command line's side of a run ([`SimulationFront`]): the progress
/// bar on a terminal, the notes on stderr, the refusals in its words.
struct Front<'a> {
    args: &'a Args,
    bar: indicatif::ProgressBar,
}

impl SimulationFront for Front<'_> {
    fn started(&mut self, total: usize, from: usize) {
        if from > 0 {
            eprintln!("resuming from the checkpoint after pass {from}");
        }
        if std::io::stderr().is_terminal() {
            self.bar = indicatif::ProgressBar::new(total as u64);
        }
        self.bar.set_position(from as u64);
    }

    fn progress(&mut self, passes_done: usize) {
        self.bar.set_position(passes_done as u64);
    }

    fn finished(&mut self) {
        self.bar.finish_and_clear();
    }

    fn scaled(&mut self, log_scale: f64) {
        eprintln!(
            "the final profile does not fit a double: {} holds z_scaled, the true profile is \
             z_scaled * exp({}) (see --summary)",
            self.args.out.display(),
            fmt_f64(log_scale)
        );
    }

    fn refusal(&self, e: SimulationError) -> anyhow::Error {
        refusal(self.args, e)
    }

    fn json<T: serde::Serialize>(&self, value: &T) -> Result<String> {
        to_json(value)
    }
}

/// `p`, where given, named by `flag`.
pub(super) fn named(flag: &str, p: &Option<PathBuf>) -> Option<Named> {
    p.as_ref().map(|p| Named::new(flag, p))
}

impl Args {
    /// The input files given, each named by its flag: the model or the
    /// physical file, the measured profile, the speeds file, and with
    /// `roughness` the roughness spectrum.
    pub(super) fn input_files(&self, roughness: bool) -> Vec<Named> {
        let mut inputs = vec![
            ("--model", &self.model),
            ("--physical", &self.physical),
            ("--profile-csv", &self.profile_csv),
            ("--speeds-file", &self.speeds_file),
        ];
        if roughness {
            inputs.push(("--roughness-spectrum", &self.roughness_spectrum));
        }
        inputs.iter().filter_map(|(f, p)| named(f, p)).collect()
    }
}

/// The files of the run, each named by its flag: the inputs, the outputs
/// and the checkpoint (--checkpoint, or `<out>.checkpoint` for Ctrl-C).
fn files(args: &Args) -> SimulationFiles {
    let peak_out = (args.peak_band.as_ref())
        .map(|_| (args.peak_out.clone()).unwrap_or_else(|| sibling(&args.out, ".peak.csv")));
    let checkpoint = match &args.checkpoint {
        Some(c) => Named::new("--checkpoint", c),
        None => Named::new(
            "the Ctrl-C checkpoint (beside --out)",
            default_checkpoint(&args.out),
        ),
    };
    let bay_wavelength = (args.profile == Some(ProfileKind::Sine))
        .then(|| (args.wavelength).unwrap_or(corrugation::profile::DEFAULT_SINE_WAVELENGTH));
    SimulationFiles {
        inputs: args.input_files(true),
        out: Named::new("--out", &args.out),
        spectrum: named("--spectrum", &args.spectrum),
        summary: named("--summary", &args.summary),
        peaks: named("--peak-out", &peak_out),
        snapshots: ("--snapshots".to_string(), args.snapshots.clone()),
        force: named("--force-out", &args.force_out).filter(|_| args.moving),
        bay_map: named("--bay-map", &args.bay_map).filter(|_| args.moving),
        bay_wavelength,
        checkpoint,
        resumable: args.checkpoint.is_some(),
    }
}

/// Declares the files of the run ([`files`]); notes a Ctrl-C checkpoint
/// left by an interrupted run, which this run does not resume.
fn declare(args: &Args, outputs: &mut Outputs) -> Result<(SimulationFiles, Slots)> {
    let files = files(args);
    let slots = files.declare(outputs)?;
    let c = &files.checkpoint.path;
    if !files.resumable && c.exists() {
        eprintln!(
            "note: {} exists (an interrupted run?); this run starts afresh: add \
             --checkpoint {} to resume from it",
            c.display(),
            c.display()
        );
    }
    Ok((files, slots))
}

/// What a run that did not finish says: a stop asked by --stop-after, or
/// Ctrl-C with the checkpoint saved and the command that resumes.
fn stopped_early(args: &Args, files: &SimulationFiles, outcome: Outcome) -> Result<()> {
    match outcome {
        Outcome::Finished => Ok(()),
        Outcome::Stopped { passes_done } => {
            let saved = match args.checkpoint {
                Some(_) => " (checkpoint saved)",
                None => "",
            };
            bail!("stopped after pass {passes_done} as asked by --stop-after{saved}");
        }
        Outcome::Cancelled { passes_done, total } => {
            let c = &files.checkpoint.path;
            Err(output::Interrupted(format!(
                "saved the checkpoint after pass {passes_done} of {total} to {}; resume with:\n  {}",
                c.display(),
                resume_command(c)
            ))
            .into())
        }
    }
}

/// Runs the subcommand: declares the outputs, checks the inputs and the
/// budget, runs the passes (resuming from the checkpoint), and commits
/// every output at the end. Ctrl-C saves the checkpoint and the snapshots
/// taken, prints the command that resumes, and exits 130.
pub fn run(args: Args) -> Result<()> {
    super::moving::check_flags(&args)?;
    if !args.moving && (args.contact == ContactArg::Hertz || args.force_out.is_some()) {
        if args.contact_filter == Some(super::track_growth::FilterArg::Hertz) {
            bail!(
                "--contact-filter hertz is for --contact linear (the Hertz pass has no contact \
                 filter; --contact-filter none turns a track file's filter off)"
            );
        }
        return super::nonlinear::run(&args);
    }
    // Its passes poll Ctrl-C and save the checkpoint.
    output::poll_interrupts();
    let mut outputs = Outputs::new();
    let (files, mut slots) = declare(&args, &mut outputs)?;
    let run = Run::prepare(&args)?;
    files.declare_snapshots(&mut outputs, &mut slots)?;
    let mut front = Front {
        args: &args,
        bar: indicatif::ProgressBar::hidden(),
    };
    let acceleration = run.acceleration.as_ref();
    let outcome = files.run(&run.sim, acceleration, slots, outputs, &mut front)?;
    stopped_early(&args, &files, outcome)
}
