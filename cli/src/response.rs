//! `corrugation response`: the one-pass frequency response ln|A(i w; a)|.

use std::path::{Path, PathBuf};

use anyhow::{Result, anyhow, bail};
use clap::Args as ClapArgs;
use corrugation::ModalModel;
use corrugation::growth::receptance::Band;
use corrugation::growth::response::{response_report, train_response_report};
use corrugation::growth::source::Source;
use corrugation::pass::transfer::{PassTransfer, linear_grid};

use super::budget::BudgetArgs;
use super::common::{FITTED_FLAGS, load_any_model, message_with_flags, to_json, with_flags};
use super::output::{Outputs, parse_count};
use super::track_growth::{self, FilterArg};

/// The output formats of `response`, `growth` and `sweep` (what they take;
/// the models' TOML is `corrugation model`'s).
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
/// with a track, `--independent-modes` only with modes.
fn source(args: &Args) -> Result<(&'static str, PathBuf, Source)> {
    match (&args.model, &args.physical) {
        (Some(m), None) => {
            if args.train.is_some() {
                return Err(track_growth::refuse_train_on(&format!(
                    "--model {}",
                    m.display()
                )));
            }
            if args.contact_filter.is_some() {
                bail!(
                    "--contact-filter applies to --physical FILE with a [track] table, not to --model (a modal model has no contact filter)"
                );
            }
            let model = load_any_model(m)?;
            check_fitted(args, m, &model)?;
            Ok(("--model", m.clone(), Source::Model(model)))
        }
        (None, Some(p)) => {
            let source = track_growth::load_physical(p, args.contact_filter)?;
            match &source {
                Source::Track(_) if args.independent_modes => {
                    bail!("--independent-modes applies to modal models; a track has no modes")
                }
                Source::Model(_) if args.train.is_some() => Err(track_growth::refuse_train_on(
                    &format!("--physical {} (with [rail] layers)", p.display()),
                )),
                Source::Model(_) if args.contact_filter.is_some() => bail!(
                    "{}: --contact-filter needs a [track] table in the physical file (this one has [rail] layers: its modal model is analysed, without a filter)",
                    p.display()
                ),
                _ => Ok(("--physical", p.clone(), source)),
            }
        }
        _ => bail!("give exactly one of --model FILE and --physical FILE"),
    }
}

/// A fitted `model` (file `m`) holds on its band only: every frequency
/// times the speed ratio must lie in it; it has no independent-mode form.
fn check_fitted(args: &Args, m: &Path, model: &ModalModel) -> Result<()> {
    corrugation::growth::fitted::require_exact(model, 1.0, args.independent_modes)
        .map_err(|e| anyhow!("{}: {}", m.display(), with_flags(&e, FITTED_FLAGS)))?;
    PassTransfer::new(model)
        .check_band([args.fmin, args.fmax], [args.speed_ratio; 2])
        .map_err(|e| {
            let band = [("fmin", "--fmin"), ("fmax", "--fmax")];
            anyhow!(
                "{}: --fmin {} to --fmax {} Hz at --speed-ratio {}: {}",
                m.display(),
                args.fmin,
                args.fmax,
                args.speed_ratio,
                band_reason(&e, &band)
            )
        })
}

/// Refuses what `--points` with `--fmin` and `--fmax` cannot mean: one
/// point of two different frequencies, or many copies of one.
fn check_grid(args: &Args) -> Result<()> {
    if args.points == 0 {
        bail!("--points = 0: at least one frequency is needed");
    }
    if args.points == 1 && args.fmax != args.fmin {
        bail!(
            "--points 1 with --fmin {} and --fmax {}: one point is --fmin only and --fmax would be ignored; give --points >= 2, or --fmax equal to --fmin",
            args.fmin,
            args.fmax
        );
    }
    if args.points > 1 && args.fmax == args.fmin {
        bail!(
            "--fmin = --fmax = {} with --points {}: the same frequency {} times; give --points 1, or --fmax > --fmin",
            args.fmin,
            args.points,
            args.points
        );
    }
    Ok(())
}

/// Refuses a speed ratio or a band `response` cannot take.
fn check_ranges(args: &Args) -> Result<()> {
    if !(args.speed_ratio.is_finite() && args.speed_ratio > 0.0) {
        bail!(
            "--speed-ratio = {}: must be a finite number > 0",
            args.speed_ratio
        );
    }
    if !(args.fmin.is_finite() && args.fmin >= 0.0) {
        bail!("--fmin = {}: must be a finite number >= 0", args.fmin);
    }
    if !(args.fmax.is_finite() && args.fmax >= args.fmin) {
        bail!(
            "--fmax = {}: must be finite and >= --fmin ({})",
            args.fmax,
            args.fmin
        );
    }
    check_grid(args)
}

/// Memory (bytes) and time (seconds) of the response of `src` at
/// `points` frequencies ([`corrugation::estimate::response`]).
fn estimate(src: &Source, points: usize) -> (f64, f64) {
    let modes = match src {
        Source::Model(m) => Some(m.modes().len()),
        Source::Track(_) => None,
    };
    let e = corrugation::estimate::response(points, modes);
    (e.bytes, e.seconds)
}

/// Runs the subcommand: the source parsed once, its response the
/// library's ([`response_report`]).
pub fn run(args: Args) -> Result<()> {
    check_ranges(&args)?;
    let (flag, path, src) = source(&args)?;
    let mut outputs = Outputs::new();
    outputs.input(flag, &path);
    if let Some(t) = &args.train {
        outputs.input("--train", t);
    }
    let slot = outputs.optional("--out", args.out.as_deref())?;
    let train = match (&src, &args.train) {
        (Source::Track(d), Some(t)) => Some(track_growth::load_train(t, d)?),
        _ => None,
    };
    let (bytes, mut seconds) = estimate(&src, args.points);
    if let Some(t) = &train {
        seconds *= corrugation::estimate::train_factor(t.transfer.wheels().len(), 1.0);
    }
    args.budget.check(
        &format!("the response at {} frequencies", args.points),
        bytes,
        seconds,
    )?;
    let freqs = linear_grid(args.fmin, args.fmax, args.points);
    let band = Band {
        fmin_hz: args.fmin,
        fmax_hz: args.fmax,
    };
    let r = match (&src, &train) {
        (Source::Track(d), Some(t)) => train_response_report(d, t, &freqs, &band, args.speed_ratio),
        _ => response_report(
            &src,
            &freqs,
            &band,
            args.speed_ratio,
            args.independent_modes,
        ),
    }
    .map_err(|e| anyhow!("{e}"))?;
    let text = match args.format {
        TableFormat::Csv => corrugation::tables::response_csv(&r),
        TableFormat::Json => to_json(&r)?,
    };
    outputs.deliver(slot, text)
}

/// The reason of a library error (its text after `field = value: `, where
/// the command line states the flags and values itself), the fields it
/// names written as their flags in `table`.
fn band_reason(e: &corrugation::Error, table: &[(&str, &str)]) -> String {
    match e {
        corrugation::Error::InvalidParameter { reason, .. } => message_with_flags(reason, table),
        other => with_flags(other, table).to_string(),
    }
}
