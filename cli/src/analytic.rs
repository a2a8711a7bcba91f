//! `corrugation analytic`: the analytic (residue) solution for the profile
//! after the passes listed in a speeds file.

use std::path::PathBuf;

use anyhow::{Result, anyhow, bail};
use clap::Args as ClapArgs;
use corrugation::analytic::request::{ProfileRequest, ProfileShape, position_count};
use corrugation::analytic::{
    AnalyticOptions, AnalyticProfile, AnalyticSolution, InitialProfile, Precision,
};
use corrugation::{Error, ModalModel};
use corrugation_io::documents::AnalyticDocument;
use corrugation_io::{sources, work};

use super::budget::BudgetArgs;
use super::common::{checked, load_any_model, to_json, with_flags};
use super::output::Outputs;

/// The initial profiles offered.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ProfileKind {
    /// z_0 = A delta(x), A the area in m^2 (default 1); the delta term
    /// alpha^n A delta(x) is reported apart (json `delta_coefficient`).
    Impulse,
    /// z_0 = A for x >= 0 (default A = 1e-7 m).
    Step,
    /// z_0 = A sin(2 pi x / L) for x >= 0 (defaults 1e-9 m, 0.025 m).
    Sine,
    /// z_0 = A for x0 <= x < x0 + l (defaults A = 1e-6 m, l = 1e-3 m, x0 = 0).
    Bump,
}

/// Which arithmetic to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum PrecisionChoice {
    /// Double, switching to double-double where double is not accurate enough.
    Auto,
    /// Double only (refused where not accurate enough).
    Double,
    /// Double-double only.
    DoubleDouble,
}

/// Arguments of `corrugation analytic`.
// The field docs are the --help text, verbatim (clap): not Markdown.
#[allow(rustdoc::broken_intra_doc_links)]
#[derive(Debug, ClapArgs)]
#[command(group(clap::ArgGroup::new("positions").required(true).args(["x", "length"])))]
pub struct Args {
    /// Model TOML: modes, or a fitted model ([[section]] tables; a sine
    /// whose frequencies lie in its `fit_band_hz` only).
    #[arg(long)]
    pub model: PathBuf,
    /// Contact filter: `none` solves without the model's filter (the
    /// residues need a rational A; a model with `contact_filter = "hertz"`
    /// is refused otherwise).
    #[arg(long, value_enum)]
    pub contact_filter: Option<super::track_growth::FilterArg>,
    /// Initial profile.
    #[arg(long, value_enum)]
    pub profile: ProfileKind,
    /// Amplitude A: impulse area (m^2), step or bump height (m), sine amplitude (m).
    #[arg(long, allow_negative_numbers = true)]
    pub amplitude: Option<f64>,
    /// Sine wavelength L, m (--profile sine) [default: 0.025].
    #[arg(long, value_name = "M", allow_negative_numbers = true)]
    pub wavelength: Option<f64>,
    /// Bump length l, m (--profile bump) [default: 0.001].
    #[arg(long, value_name = "M", allow_negative_numbers = true)]
    pub bump_length: Option<f64>,
    /// Bump start x0, m (--profile bump) [default: 0].
    #[arg(long, value_name = "M", allow_negative_numbers = true)]
    pub position: Option<f64>,
    /// Text file with one pass speed ratio (pass speed / mean speed) per
    /// line, in pass order; lines starting with `#` are comments, blank
    /// lines only at the end (docs/formats.md).
    #[arg(long)]
    pub speeds_file: PathBuf,
    /// Positions x (m), comma separated.
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    pub x: Option<Vec<f64>>,
    /// Grid form: positions 0, dx, 2 dx, ... up to this length (m).
    #[arg(
        long,
        alias = "length-m",
        requires = "dx",
        allow_negative_numbers = true
    )]
    pub length: Option<f64>,
    /// Grid spacing (m), with --length.
    #[arg(long, requires = "length", allow_negative_numbers = true)]
    pub dx: Option<f64>,
    /// Relative accuracy demanded (of max |z| over the positions).
    #[arg(long, default_value_t = 1e-8, allow_negative_numbers = true)]
    pub tolerance: f64,
    /// Arithmetic.
    #[arg(long, value_enum, default_value_t = PrecisionChoice::Auto)]
    pub precision: PrecisionChoice,
    /// Output format: json (keys profile, passes, precision, x, z,
    /// error_estimate, point_error, delta_coefficient) or csv (columns x_m,
    /// z_m, error_m; the summary goes to stderr).
    #[arg(long, value_enum, default_value_t = AnalyticFormat::Json)]
    pub format: AnalyticFormat,
    /// Write to this file (atomically, at the end) instead of stdout.
    /// A missing folder on the path is created.
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    #[command(flatten)]
    pub budget: BudgetArgs,
}

/// Output formats of `corrugation analytic`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum AnalyticFormat {
    /// JSON on stdout (or in the --out file).
    Json,
    /// CSV x_m,z_m,error_m with a header row.
    Csv,
}

impl ProfileKind {
    /// The library's shape.
    fn shape(self) -> ProfileShape {
        match self {
            ProfileKind::Impulse => ProfileShape::Impulse,
            ProfileKind::Step => ProfileShape::Step,
            ProfileKind::Sine => ProfileShape::Sine,
            ProfileKind::Bump => ProfileShape::Bump,
        }
    }
}

/// The command line's flags for the fields of a [`ProfileRequest`] and of
/// [`position_count`], which the library's messages name.
const PROFILE_FLAGS: &[(&str, &str)] = &[
    ("profile", "--profile"),
    ("amplitude", "--amplitude"),
    ("wavelength", "--wavelength"),
    ("bump_length", "--bump-length"),
    ("position", "--position"),
    ("x", "--x"),
    ("length", "--length"),
    ("dx", "--dx"),
];

/// The initial profile of the flags ([`ProfileRequest`]: a parameter the
/// profile would ignore refused, the defaults applied) and the number of
/// positions asked for ([`position_count`]), refusals in flags.
fn profile_and_positions(args: &Args) -> Result<(InitialProfile, usize)> {
    let request = ProfileRequest {
        shape: args.profile.shape(),
        amplitude: args.amplitude,
        wavelength: args.wavelength,
        bump_length: args.bump_length,
        position: args.position,
    };
    let flagged = |e| with_flags(&e, PROFILE_FLAGS);
    request.check_flags().map_err(flagged)?;
    let profile = request.initial_profile().map_err(flagged)?;
    let points = position_count(args.x.as_deref(), args.length, args.dx).map_err(flagged)?;
    Ok((profile, points))
}

/// The library's arithmetic of a `--precision` choice (`None`: auto).
fn precision(choice: PrecisionChoice) -> Option<Precision> {
    match choice {
        PrecisionChoice::Auto => None,
        PrecisionChoice::Double => Some(Precision::Double),
        PrecisionChoice::DoubleDouble => Some(Precision::DoubleDouble),
    }
}

/// The library's refusal with what would work instead.
fn refusal(e: Error) -> anyhow::Error {
    match e {
        Error::Accuracy { .. } => anyhow!(
            "{e}\n  what works instead: the time-domain simulation (`corrugation simulate \
             --speeds-file FILE ...`) for the profile, or the expected growth rate \
             (`corrugation growth`) for the speed distribution"
        ),
        e => anyhow!("{e}"),
    }
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<()> {
    let mut outputs = Outputs::new();
    outputs.input("--model", &args.model);
    outputs.input("--speeds-file", &args.speeds_file);
    let out = outputs.optional("--out", args.out.as_deref())?;
    let (profile, points) = profile_and_positions(&args)?;
    let model = super::simulate::with_filter(load_any_model(&args.model)?, args.contact_filter)?;
    let ratios = &args.speeds_file;
    let speeds = checked(ratios, |p| sources::read_speed_ratios(ratios, p))?;
    let named = |e: Error| anyhow!("{}: {e}", args.model.display());
    corrugation::analytic::require_rational_filter(&model.filter()).map_err(named)?;
    corrugation::analytic::check_fit_band(&model, &profile, &speeds).map_err(named)?;
    work::analytic(
        &model,
        &speeds,
        points,
        precision(args.precision),
        &args.budget,
    )?;
    let options = AnalyticOptions {
        relative_tolerance: args.tolerance,
        precision: precision(args.precision),
        ..AnalyticOptions::default()
    };
    let sol = AnalyticSolution::with_options(&model, &speeds, profile, options).map_err(refusal)?;
    let result: AnalyticProfile = match (&args.x, args.length, args.dx) {
        (Some(x), _, _) => sol.profile_at(x),
        (None, Some(len), Some(dx)) => sol.profile_on_grid(len, dx),
        _ => bail!("give --x or both --length and --dx"),
    }
    .map_err(refusal)?;
    let text = render(&args, &model, &result)?;
    outputs.deliver(out, text)
}

/// The output text (and, for csv, the summary line on stderr).
fn render(args: &Args, model: &ModalModel, result: &AnalyticProfile) -> Result<String> {
    Ok(match args.format {
        AnalyticFormat::Csv => {
            let s = corrugation::tables::analytic_profile_csv(result);
            eprintln!("{}", corrugation_io::documents::analytic_summary(result));
            s
        }
        AnalyticFormat::Json => to_json(&AnalyticDocument::new(
            args.profile.shape().name(),
            result,
            model,
        ))?,
    })
}
