//! `corrugation growth` and `corrugation sweep`: the expected growth rate
//! G_r under a speed distribution (eq 12-13, 33-34) and its sweep against
//! the spread of speeds (figs 9, 11-13).

use std::path::{Path, PathBuf};

use anyhow::{Result, anyhow, bail};
use clap::Args as ClapArgs;
use corrugation::formats::SpeedUnit;
use corrugation::growth::build::{PassError, PassInput, PassOptions, prepare};
use corrugation::growth::report::sweep_values;
use corrugation::growth::request::{
    ChosenDistribution, DistName, DistributionError, DistributionRequest, SweepRange,
};
use corrugation::growth::source::{Source, SourceKind};
use corrugation::speed::Family;

use super::budget::BudgetArgs;
use super::common::{Cli, flag_of, load_any_model, to_json, with_flags};
use super::output::{Outputs, Slot, parse_count};
use super::response::TableFormat;
use super::track_growth::{self, FilterArg};
use corrugation_io::sources;

/// Distribution families of `sweep --dist`: those with a spread.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SweepDist {
    /// Normal about the mean speed (eq 32).
    Normal,
    /// Uniform, symmetric about the mean speed (eq 30).
    Uniform,
    /// Symmetric triangle about the mean speed (eq 31).
    Triangular,
}

impl SweepDist {
    fn family(self) -> Family {
        match self {
            SweepDist::Normal => Family::Normal,
            SweepDist::Uniform => Family::Uniform,
            SweepDist::Triangular => Family::Triangular,
        }
    }
}

/// Distribution families of `--dist`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum DistArg {
    /// Every pass at the mean speed (the baseline).
    Constant,
    /// Normal about the mean speed (eq 32).
    Normal,
    /// Uniform, symmetric about the mean speed (eq 30).
    Uniform,
    /// Symmetric triangle about the mean speed (eq 31); or general with
    /// `--lower`, `--mode`, `--upper`.
    Triangular,
    /// Normal of standard deviation `--std` about the mean speed, truncated
    /// to [`--lower`, `--upper`].
    TruncatedNormal,
    /// The observed speeds of `--speeds-log` themselves.
    Empirical,
}

impl DistArg {
    /// The library's name of the family.
    fn dist_name(self) -> DistName {
        match self {
            DistArg::Constant => DistName::Constant,
            DistArg::Normal => DistName::Normal,
            DistArg::Uniform => DistName::Uniform,
            DistArg::Triangular => DistName::Triangular,
            DistArg::TruncatedNormal => DistName::TruncatedNormal,
            DistArg::Empirical => DistName::Empirical,
        }
    }
}

/// The command line's flags for the fields of a
/// [`DistributionRequest`], which the library's messages name.
const DIST_FLAGS: &[(&str, &str)] = &[
    ("dist", "--dist"),
    ("std", "--std"),
    ("width95", "--width95"),
    ("lower", "--lower"),
    ("mode", "--mode"),
    ("upper", "--upper"),
    ("speeds_log", "--speeds-log"),
    ("speed_unit", "--speed-unit"),
];

/// The command line's message of a refused request: the fields as flags.
fn dist_error(e: DistributionError) -> anyhow::Error {
    match e {
        DistributionError::Request(e) => with_flags(&e, DIST_FLAGS),
        // `std = 0.6: a uniform of std 0.6 ...`: the field in front only
        DistributionError::Value(e) => anyhow!("--{e}"),
        DistributionError::Mean { dist, given, error } => {
            let bounds: String = given.iter().map(|(k, v)| format!(" --{k} {v}")).collect();
            anyhow!("--dist {}{bounds}: {error}", dist.name())
        }
    }
}

/// The value parser of `--speed-unit`: the names of
/// [`SpeedUnit::ALL`] (as `--help` lists them), parsed by the library.
pub fn speed_unit_parser() -> impl clap::builder::TypedValueParser<Value = SpeedUnit> {
    use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};
    PossibleValuesParser::new(
        SpeedUnit::ALL.map(|u| PossibleValue::new(u.name()).help(u.description())),
    )
    .try_map(|s| s.parse::<SpeedUnit>())
}

/// The model of `growth` and `sweep`: a modal model, or a physical file
/// (with a `[track]`: the filter and the searched band).
#[derive(Debug, ClapArgs)]
pub struct SourceArgs {
    /// Modal model TOML.
    #[arg(long, required_unless_present = "physical")]
    pub model: Option<PathBuf>,
    /// Physical parameters TOML with a `[track]` table (see
    /// examples/track-60e1-physical.toml): computed on the pass transfer
    /// on receptances, no modes. A file with `[rail]` layers is derived to
    /// its modal model and analysed as with --model.
    #[arg(long, conflicts_with = "model")]
    pub physical: Option<PathBuf>,
    /// Contact filter with --physical: `hertz` (the default with a track)
    /// or `none`; overrides the file's `contact_filter`.
    #[arg(long, value_enum)]
    pub contact_filter: Option<FilterArg>,
    /// Lowest mean-speed frequency searched with a track, Hz (default 20;
    /// with a measured receptance, its lowest frequency over the lowest
    /// speed ratio); with `growth --model FITTED`, inside the band its fit
    /// allows (the default: that band's lower end).
    #[arg(long, allow_negative_numbers = true)]
    pub fmin: Option<f64>,
    /// Highest mean-speed frequency searched with a track, Hz (default 3000;
    /// with a measured receptance, its highest over the highest ratio); with
    /// `growth --model FITTED`, inside the band its fit allows (the default:
    /// that band's upper end).
    #[arg(long, allow_negative_numbers = true)]
    pub fmax: Option<f64>,
    /// A train (TOML, docs/formats.md "Train file"): its wheels on one rail,
    /// coupled through the rail's transfer receptance, one speed per train;
    /// with --physical FILE with a `[track]` table. G_r is then per train
    /// pass (also per wheel: `growth_rate_per_wheel`).
    #[arg(long)]
    pub train: Option<PathBuf>,
}

/// Arguments of `corrugation growth`.
// The field docs are the --help text, verbatim (clap): not Markdown.
#[allow(rustdoc::broken_intra_doc_links)]
#[derive(Debug, ClapArgs)]
pub struct Args {
    #[command(flatten)]
    pub source: SourceArgs,
    /// Speed distribution (symmetric about the mean speed; `empirical` uses
    /// `--speeds-log`).
    #[arg(long, value_enum)]
    pub dist: DistArg,
    /// Standard deviation of the speed ratio (pass speed / mean speed),
    /// e.g. 0.05 for 5 %.
    #[arg(long, conflicts_with = "width95", allow_negative_numbers = true)]
    pub std: Option<f64>,
    /// Width of the central interval holding 95 % of passes, as a speed
    /// ratio (e.g. 0.2 for +-10 %).
    #[arg(long, allow_negative_numbers = true)]
    pub width95: Option<f64>,
    /// Lower bound of the speed ratio: with --upper for a uniform on
    /// [lower, upper] (eq 30), with --mode and --upper for a general
    /// triangle (eq 31), with --std and --upper for a truncated normal.
    /// The bounds must give mean speed ratio 1 (within 1e-9).
    #[arg(long, allow_negative_numbers = true)]
    pub lower: Option<f64>,
    /// Mode c of a general triangular distribution (eq 31), speed ratio.
    #[arg(long, allow_negative_numbers = true)]
    pub mode: Option<f64>,
    /// Upper bound of the speed ratio (see --lower).
    #[arg(long, allow_negative_numbers = true)]
    pub upper: Option<f64>,
    /// Multiply every mode's damping ratio by this factor (fig 12).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub damping_scale: f64,
    /// Use the paper's independent-mode form, eq (11)/(13), instead of the
    /// exact multi-mode A.
    #[arg(long)]
    pub independent_modes: bool,
    /// Observed pass speeds for `--dist empirical`: a CSV file with a header
    /// column `speed_kmh` (km/h), `speed_ms` (m/s) or `speed` (in
    /// `--speed-unit`, default km/h), or one number per line with
    /// `--speed-unit`; `#` comments and blank lines skipped (docs/formats.md).
    /// The log's mean speed replaces the model's `mean_speed`.
    #[arg(long)]
    pub speeds_log: Option<PathBuf>,
    /// Unit of a speeds log of bare numbers or of a column `speed`; must
    /// agree with the header column's unit when it names one.
    #[arg(long, value_parser = speed_unit_parser())]
    pub speed_unit: Option<SpeedUnit>,
    /// Output format (every source: modal, fitted, a physical file with
    /// [rail] layers or a [track]).
    #[arg(long, value_enum, default_value_t = TableFormat::Json)]
    pub format: TableFormat,
    /// Write to this file (atomically) instead of stdout.
    /// A missing folder on the path is created.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Arguments of `corrugation sweep`.
// The field docs are the --help text, verbatim (clap): not Markdown.
#[allow(rustdoc::broken_intra_doc_links)]
#[derive(Debug, ClapArgs)]
pub struct SweepArgs {
    #[command(flatten)]
    pub source: SourceArgs,
    /// Distribution family.
    #[arg(long, value_enum)]
    pub dist: SweepDist,
    /// Sweep the standard deviation of the speed ratio from 0 to this value.
    #[arg(long, required_unless_present_any = ["variance_max", "width95_max"], conflicts_with_all = ["variance_max", "width95_max"], allow_negative_numbers = true)]
    pub std_max: Option<f64>,
    /// Sweep the variance from 0 to this value instead (matched variance, fig 9).
    #[arg(long, conflicts_with = "width95_max", allow_negative_numbers = true)]
    pub variance_max: Option<f64>,
    /// Sweep the 95 % width from 0 to this value instead (fig 11).
    #[arg(long, allow_negative_numbers = true)]
    pub width95_max: Option<f64>,
    /// Number of evenly spaced points, both ends included (41, 1e3); at
    /// least 2.
    #[arg(long, default_value = "41", value_parser = parse_count, allow_negative_numbers = true)]
    pub points: usize,
    /// Multiply every mode's damping ratio by this factor (fig 12).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub damping_scale: f64,
    /// Use the paper's independent-mode form, eq (11)/(13).
    #[arg(long)]
    pub independent_modes: bool,
    /// Output format (every source: modal, fitted, a physical file with
    /// [rail] layers or a [track]).
    #[arg(long, value_enum, default_value_t = TableFormat::Json)]
    pub format: TableFormat,
    /// Write to this file (atomically) instead of stdout.
    /// A missing folder on the path is created.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Memory and time limits of the run.
    #[command(flatten)]
    pub budget: BudgetArgs,
}

/// The distribution `growth` was asked for (the library's rules,
/// [`DistributionRequest`]); `--dist empirical` reads `--speeds-log`.
fn choose(args: &Args, model_mean_speed: f64) -> Result<ChosenDistribution> {
    let request = DistributionRequest {
        dist: args.dist.dist_name(),
        std: args.std,
        width95: args.width95,
        lower: args.lower,
        mode: args.mode,
        upper: args.upper,
        observed: args.speeds_log.is_some() || args.speed_unit.is_some(),
    };
    if args.dist != DistArg::Empirical {
        let dist = request.distribution().map_err(dist_error)?;
        return Ok(ChosenDistribution {
            dist,
            observed_mean_speed: None,
            speeds_count: None,
        });
    }
    request.check().map_err(dist_error)?;
    let Some(log) = &args.speeds_log else {
        bail!("--dist empirical needs --speeds-log FILE");
    };
    let (chosen, warning) =
        sources::observed(&request, log, args.speed_unit, model_mean_speed, &Cli)?;
    if let Some(w) = warning {
        eprintln!("warning: {w}");
    }
    Ok(chosen)
}

/// The source of `--model` or `--physical`, parsed once
/// ([`corrugation::growth::source::Source`]): a modal or fitted model, a
/// physical file's derived modal model (`[rail]` layers), or its track
/// (`[track]`, the filter overridden by `--contact-filter`). Refuses the
/// track-only flags without a track (`--fmin`/`--fmax` also apply to a
/// fitted model where `fitted_band` allows them).
fn load_source(src: &SourceArgs, fitted_band: bool) -> Result<(PathBuf, Source)> {
    let band_flags = src.fmin.is_some() || src.fmax.is_some();
    let track_flags = src.contact_filter.is_some() || band_flags;
    match (&src.model, &src.physical) {
        (Some(m), None) => {
            if src.train.is_some() {
                return Err(track_growth::refuse_train_on("--model", m, false));
            }
            let model = load_any_model(m)?;
            if src.contact_filter.is_some() || (band_flags && !(fitted_band && model.is_fitted())) {
                bail!(
                    "--contact-filter, --fmin and --fmax apply to --physical FILE with a [track] table, not to --model (a modal model has no contact filter; its search is seeded by its modes, a fitted model's by its band; `growth --model FITTED` takes --fmin and --fmax inside its band)"
                );
            }
            Ok((m.clone(), Source::Model(model)))
        }
        (None, Some(p)) => {
            let source = track_growth::load_physical(p, src.contact_filter)?;
            if src.train.is_some() && source.kind() != SourceKind::Track {
                return Err(track_growth::refuse_train_on("--physical", p, true));
            }
            if track_flags && source.kind() != SourceKind::Track {
                bail!(
                    "{}: --contact-filter, --fmin and --fmax need a [track] table in the physical file (this one has [rail] layers: its modal model is analysed, without a filter)",
                    p.display()
                );
            }
            Ok((p.clone(), source))
        }
        _ => bail!("give exactly one of --model FILE and --physical FILE"),
    }
}

/// The outputs of `growth` or `sweep`: the source and a speeds log as
/// inputs, `--out` the one output.
fn outputs_of(
    src: &SourceArgs,
    path: &Path,
    log: Option<&Path>,
    out: Option<&Path>,
) -> Result<(Outputs, Option<Slot>)> {
    let flag = if src.model.is_some() {
        "--model"
    } else {
        "--physical"
    };
    let mut outputs = Outputs::new();
    let train = src.train.as_deref();
    outputs.inputs([
        (flag, Some(path)),
        ("--speeds-log", log),
        ("--train", train),
    ]);
    let slot = outputs.optional("--out", out)?;
    Ok((outputs, slot))
}

/// The command line's flags for the fields of a request
/// ([`corrugation::growth::build::PassOptions`]), which the library's
/// messages name.
const PASS_FLAGS: &[(&str, &str)] = &[
    ("damping_scale", "--damping-scale"),
    ("independent_modes", "--independent-modes"),
    ("fmin", "--fmin"),
    ("fmax", "--fmax"),
];

/// A refusal of the library's pass builder in the command line's words:
/// the fields as flags, the input it is about named (the source's `path`,
/// `--speeds-log`, the train's file; `spread` in front of a refusal under
/// the distribution, where a sweep names its maximum).
fn pass_error(e: PassError, src: &SourceArgs, path: &Path, spread: Option<&str>) -> anyhow::Error {
    let (input, error) = match e {
        PassError::DampingScale(e) => {
            return anyhow!(e.message("--damping-scale", &path.display().to_string()));
        }
        PassError::At { input, error } => (input, error),
    };
    let text = error.render(&|f| flag_of(PASS_FLAGS, f));
    match (input, spread) {
        (PassInput::Source, _) => anyhow!("{}: {text}", path.display()),
        (PassInput::Distribution, Some(r)) => anyhow!("{r}: {text}"),
        (PassInput::Request | PassInput::Distribution | PassInput::Analysis, _) => {
            anyhow!("{text}")
        }
        (PassInput::Observed, _) => anyhow!("--speeds-log: {text}"),
        (PassInput::Train, _) => match &src.train {
            Some(t) => anyhow!("{}: {text}", t.display()),
            None => anyhow!("--train: {text}"),
        },
    }
}

/// The library's options of the request ([`PassOptions`]): the modal
/// options, the band and the train of `--train` (read, its wheels derived
/// by the library on the source's track).
fn pass_options(
    src: &SourceArgs,
    damping_scale: f64,
    independent_modes: bool,
) -> Result<PassOptions> {
    Ok(PassOptions {
        damping_scale,
        independent_modes,
        fmin: src.fmin,
        fmax: src.fmax,
        train: src
            .train
            .as_deref()
            .map(track_growth::read_train)
            .transpose()?,
    })
}

/// Runs `corrugation growth`: the source parsed once, its pass prepared by
/// the library ([`prepare`]: the damping scaled, the mean speed of an
/// observed log, a fitted model's band or a track's, a train) and analysed
/// by the one growth document ([`corrugation::growth::report::report_growth`]).
pub fn run(args: Args) -> Result<()> {
    let (path, source) = load_source(&args.source, true)?;
    let (outputs, slot) = outputs_of(
        &args.source,
        &path,
        args.speeds_log.as_deref(),
        args.out.as_deref(),
    )?;
    let named = |e| pass_error(e, &args.source, &path, None);
    let options = pass_options(&args.source, args.damping_scale, args.independent_modes)?;
    let builder = prepare(source, options).map_err(named)?;
    let chosen = choose(&args, builder.mean_speed())?;
    let prepared = builder
        .growth(args.dist.dist_name(), &chosen)
        .map_err(named)?;
    let out = prepared.growth_report(&chosen.dist).map_err(named)?;
    let text = match args.format {
        TableFormat::Csv => corrugation::tables::growth_csv(&out),
        TableFormat::Json => to_json(&out)?,
    };
    outputs.deliver(slot, text)
}

/// The flags of a sweep's range ([`SweepRange`]).
const SWEEP_FLAGS: &[(&str, &str)] = &[
    ("std_max", "--std-max"),
    ("variance_max", "--variance-max"),
    ("width95_max", "--width95-max"),
    ("points", "--points"),
    ("dist", "--dist"),
];

/// The abscissa of a sweep ([`SweepRange::new`]) and the flag that gave
/// its maximum, its errors in flags.
fn sweep_range(args: &SweepArgs) -> Result<(SweepRange, String)> {
    let r = SweepRange::new(
        args.std_max,
        args.variance_max,
        args.width95_max,
        args.points,
    )
    .map_err(|e| super::common::with_flags(&e, SWEEP_FLAGS))?;
    let flag = super::common::flag_of(SWEEP_FLAGS, r.field()).unwrap_or_default();
    Ok((r, flag))
}

/// [`SweepRange::check_ends`] for the sweep's family, in flags.
fn check_sweep_ends(args: &SweepArgs, range: &SweepRange) -> Result<()> {
    range
        .check_ends(args.dist.family())
        .map_err(|e| super::common::with_flags(&e, SWEEP_FLAGS))
}

/// Runs `corrugation sweep`: the source parsed once, its pass prepared by
/// the library for the widest spread ([`prepare`]) and analysed by the one
/// sweep document ([`corrugation::growth::report::report_sweep`]), its work
/// estimated for the budget first ([`corrugation::estimate::sweep_of`]).
pub fn run_sweep(args: SweepArgs) -> Result<()> {
    let (range, flag) = sweep_range(&args)?;
    let (measure, max) = (range.measure(), range.max());
    let (path, source) = load_source(&args.source, false)?;
    let (outputs, slot) = outputs_of(&args.source, &path, None, args.out.as_deref())?;
    // A track's ends are checked before its band is chosen for the widest
    // spread, a model's after the budget (its analysis checks each spread).
    let track = source.kind() == SourceKind::Track;
    if track {
        check_sweep_ends(&args, &range)?;
    }
    // The spreads' checks before the budget, their values after it (1e9
    // of them are 8 GB).
    let spreads =
        |n| sweep_values(args.dist.family(), max, n).map_err(|e| anyhow!("{flag} = {max:?}: {e}"));
    spreads(2)?;
    let at_max = format!("{flag} = {max:?}");
    let named = |e| pass_error(e, &args.source, &path, Some(&at_max));
    let options = pass_options(&args.source, args.damping_scale, args.independent_modes)?;
    let prepared = prepare(source, options)
        .and_then(|b| b.sweep(args.dist.family(), measure, max))
        .map_err(named)?;
    let threads = rayon::current_num_threads();
    corrugation_io::work::sweep(&prepared, args.points, threads, track, &args.budget)?;
    // The pass (a track's receptance tabulated) only once the budget holds.
    let values = spreads(args.points)?;
    let pass = prepared.pass().map_err(named)?;
    if !track {
        check_sweep_ends(&args, &range)?;
    }
    let s = prepared
        .report_sweep(pass.as_ref(), args.dist.family(), measure, &values)
        .map_err(named)?;
    let text = match args.format {
        TableFormat::Csv => corrugation::tables::sweep_csv(&s),
        TableFormat::Json => to_json(&s)?,
    };
    outputs.deliver(slot, text)
}
