//! `corrugation response`: the one-pass frequency response ln|A(i w; a)|.

use std::path::PathBuf;

use anyhow::{Result, anyhow};
use clap::Args as ClapArgs;
use corrugation::growth::response::ResponseRequest;
use corrugation::growth::source::Source;
use corrugation_io::sources;

use super::budget::BudgetArgs;
use super::common::{Cli, to_json, with_flags};
use super::output::{Outputs, parse_count};
use super::track_growth::{self, FilterArg};

/// The output formats of `response`, `growth`, `sweep` and `receptance`
/// (`optimize` and `site`: json only; a model's TOML is `model`'s).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum TableFormat {
    /// JSON on stdout (or in the output file).
    Json,
    /// CSV with a header row.
    Csv,
}

/// Arguments of `corrugation response`.
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// Modal model TOML (see `corrugation model --help`).
    #[arg(long, required_unless_present = "physical")]
    pub model: Option<PathBuf>,
    /// Physical parameters TOML: with a `[track]` table (see
    /// examples/track-60e1-physical.toml) ln|A| is computed on the pass
    /// transfer on receptances, no modes; with `[rail]` layers it is
    /// derived to its modal model.
    #[arg(long, conflicts_with = "model")]
    pub physical: Option<PathBuf>,
    /// Contact filter with a track: `hertz` (the default with a track) or
    /// `none`; overrides the file's `contact_filter`.
    #[arg(long, value_enum)]
    pub contact_filter: Option<FilterArg>,
    /// A train (TOML, docs/formats.md "Train file"): ln|A| of the pass of
    /// its wheels, coupled through the rail; with --physical FILE with a
    /// `[track]` table.
    #[arg(long)]
    pub train: Option<PathBuf>,
    /// Speed ratio a of the pass (pass speed / mean speed), > 0.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub speed_ratio: f64,
    /// Lowest frequency at mean speed, Hz (included), >= 0.
    #[arg(long, default_value_t = 10.0, allow_negative_numbers = true)]
    pub fmin: f64,
    /// Highest frequency at mean speed, Hz (included), >= --fmin; any
    /// finite value (far above the modes ln|A| tends to ln(1 + K_b)).
    #[arg(long, default_value_t = 2000.0, allow_negative_numbers = true)]
    pub fmax: f64,
    /// Number of linearly spaced frequencies from fmin to fmax (1000, 1_000
    /// or 1e3); 1 needs --fmin = --fmax.
    #[arg(long, default_value = "400", value_parser = parse_count, allow_negative_numbers = true)]
    pub points: usize,
    /// Use the paper's independent-mode form, eq (11), instead of the exact
    /// multi-mode A (for comparison only).
    #[arg(long)]
    pub independent_modes: bool,
    /// Output format.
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

/// The source of `--model` or `--physical`, parsed once (a `[track]`, or
/// `[rail]` layers derived to their modal model); `--contact-filter` only
/// with a track; what the source cannot take refused by the library
/// ([`ResponseRequest::check_source`]).
fn source(args: &Args, request: &ResponseRequest) -> Result<(&'static str, PathBuf, Source)> {
    let (model, physical) = (args.model.as_deref(), args.physical.as_deref());
    let given = track_growth::source_of(model, physical, args.contact_filter, args.train.is_some());
    let (flag, path, source) = given?;
    let flagged = |e| with_flags(&e, RESPONSE_FLAGS);
    match &source {
        Source::Track(_) => request.check_source(&source).map_err(flagged)?,
        Source::Model(_) if flag == "--model" => (request.check_source(&source))
            .map_err(|e| anyhow!("{}: {}", path.display(), flagged(e)))?,
        Source::Model(_) => {}
    }
    Ok((flag, path, source))
}

/// The command line's flags for the fields of a [`ResponseRequest`]
/// (and of the options a fitted model refuses), which the library's
/// messages name.
const RESPONSE_FLAGS: &[(&str, &str)] = &[
    ("speed_ratio", "--speed-ratio"),
    ("fmin", "--fmin"),
    ("fmax", "--fmax"),
    ("points", "--points"),
    ("independent_modes", "--independent-modes"),
    ("damping_scale", "--damping-scale"),
];

/// Runs the subcommand: the request checked, the source parsed once, its
/// response the library's ([`ResponseRequest::report`]: alone or with the
/// train on the track), its work estimated for the budget first.
pub fn run(args: Args) -> Result<()> {
    let request = ResponseRequest {
        speed_ratio: args.speed_ratio,
        fmin: args.fmin,
        fmax: args.fmax,
        points: args.points,
        independent_modes: args.independent_modes,
    };
    request
        .check()
        .map_err(|e| with_flags(&e, RESPONSE_FLAGS))?;
    let (flag, path, src) = source(&args, &request)?;
    let mut outputs = Outputs::new();
    outputs.inputs([
        (flag, Some(path.as_path())),
        ("--train", args.train.as_deref()),
    ]);
    let slot = outputs.optional("--out", args.out.as_deref())?;
    let train = match (&src, &args.train) {
        (Source::Track(d), Some(t)) => Some(sources::train_on(t, d, &Cli)?),
        _ => None,
    };
    corrugation_io::work::response(&src, train.as_ref(), args.points, &args.budget)?;
    let r = request
        .report(&src, train.as_ref())
        .map_err(|e| anyhow!("{e}"))?;
    let text = match args.format {
        TableFormat::Csv => corrugation::tables::response_csv(&r),
        TableFormat::Json => to_json(&r)?,
    };
    outputs.deliver(slot, text)
}
