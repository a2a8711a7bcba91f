//! The flags of `corrugation simulate` (clap's [`Args`] and its value
//! enums, their help the `--help` text), the library's fields named by
//! them, and the input files they name: below both the run
//! (`simulate.rs`) and the two kinds of pass it hands a run to
//! (`nonlinear.rs` for `--contact hertz`, `moving.rs` for `--moving`), so
//! that neither of those imports the run.

use std::path::{Path, PathBuf};

use anyhow::Result;
use clap::Args as ClapArgs;
use corrugation::multipass::run_flags::Passes;
use corrugation::multipass::{RunFlags, Simd};
use corrugation::profile::{Grid, ProfileFlags};
use corrugation::speed::Family;
use corrugation_io::pass_source::PassFile;
use corrugation_io::simulation::{Named, measured_profile, roughness_profile, speed_ratios};

use super::budget::BudgetArgs;
use super::common::{checked, keep_warnings, with_flags};
use super::output::{parse_count, parse_seed};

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
    pub(super) fn profile_flags(&self) -> ProfileFlags {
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
    pub(super) fn grid(&self) -> Result<Grid> {
        let mut plausibility = super::common::plausibility();
        let grid = self.profile_flags().grid(&mut plausibility, "--length");
        keep_warnings(Path::new("--length"), &plausibility);
        grid.map_err(|e| with_flags(&e, &[("length", "--length"), ("dx", "--dx")]))
    }

    /// The generated initial profile on `grid`, m ([`ProfileFlags::generate`];
    /// the roughness of the --roughness-spectrum file, its errors naming it).
    pub(super) fn generated(&self, grid: Grid) -> Result<Vec<f64>> {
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
        let read = |p: &Path| checked(p, |plausibility| speed_ratios(p, plausibility));
        let given = self.speeds_file.as_deref().map(read).transpose()?;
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
    pub(super) fn run_flags(&self) -> RunFlags {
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
pub(super) fn run_error(e: corrugation::Error) -> anyhow::Error {
    with_flags(&e, RUN_FLAGS)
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

impl Args {
    /// The file of the run's pass model: `--model`, else `--physical`.
    pub(super) fn pass_file(&self) -> Option<PassFile<'_>> {
        match (&self.model, &self.physical) {
            (Some(m), _) => Some(PassFile::Model(m)),
            (None, p) => p.as_deref().map(PassFile::Physical),
        }
    }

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
        inputs
            .iter()
            .filter_map(|(f, p)| Named::given(f, p))
            .collect()
    }
}
