//! `corrugation response`: the one-pass frequency response ln|A(i w; a)|.

use std::path::PathBuf;

use anyhow::{Result, anyhow, bail};
use clap::Args as ClapArgs;
use corrugation::ModalModel;
use corrugation::growth::fitted::FittedModelReport;
use corrugation::growth::receptance::Band;
use corrugation::growth::track_report::TrackModelReport;
use corrugation::pass::transfer::{PassTransfer, linear_grid};
use corrugation::physical::track::TrackDerivation;
use serde::Serialize;

use super::budget::BudgetArgs;
use super::common::{FITTED_FLAGS, emit, fmt_f64, load_any_model, read_text, to_json, with_flags};
use super::output::{Outputs, Slot, parse_count};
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

/// Memory of `response`, bytes per frequency: three f64 columns (24) and
/// their text, about 26 characters a number (pretty JSON; CSV a little
/// less), rounded up. Measured: 97 bytes a point at 4e6 points (JSON).
const RESPONSE_BYTES_PER_POINT: f64 = 110.0;

/// Time of `response`, seconds per frequency and mode (ln|A| in all modes)
/// plus the formatting of a row; measured with the release build on the
/// 2-core development machine under load: 0.3 us (JSON) to 1.1 us (CSV) a
/// point with 2 modes.
const RESPONSE_SECONDS_PER_POINT: f64 = 1.2e-6;
const RESPONSE_SECONDS_PER_MODE: f64 = 5e-8;

/// Hands the text of a run to its `--out` (declared in `outputs`, written
/// atomically with the other outputs) or to stdout.
pub fn deliver(mut outputs: Outputs, slot: Option<Slot>, text: String) -> Result<()> {
    match slot {
        Some(s) => {
            outputs.set(s, text);
            outputs.commit()
        }
        None => emit(&text, None),
    }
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

#[derive(Serialize)]
struct Response {
    speed_ratio: f64,
    spacing: &'static str,
    independent_modes: bool,
    frequency_hz: Vec<f64>,
    wavelength_m: Vec<f64>,
    log_gain: Vec<f64>,
    /// With a track: what the response used (no table: direct receptances);
    /// with a fitted model: its form and the evaluated band.
    #[serde(skip_serializing_if = "Option::is_none")]
    model: Option<ModelUsed>,
}

/// The `model` of the response's JSON.
#[derive(Serialize)]
#[serde(untagged)]
enum ModelUsed {
    Track(Box<TrackModelReport>),
    Fitted(FittedModelReport),
}

/// Time of `response` on a track, seconds per frequency: one driving-point
/// receptance of a discrete track by the periodic (Floquet) solution, an
/// upper bound (the `track` bench computes 2,000 in well under a second).
const TRACK_SECONDS_PER_POINT: f64 = 1e-3;

/// What `response` evaluates: a modal model, or a track's receptances.
enum Source {
    Modal(ModalModel),
    Track(Box<TrackDerivation>),
}

/// The model of `--model` or `--physical` (a `[track]`, or `[rail]` layers
/// derived to their modal model); `--contact-filter` only with a track.
fn source(args: &Args) -> Result<(&'static str, PathBuf, Source)> {
    match (&args.model, &args.physical) {
        (Some(m), None) => {
            if args.contact_filter.is_some() {
                bail!(
                    "--contact-filter applies to --physical FILE with a [track] table, not to --model (a modal model has no contact filter)"
                );
            }
            let model = load_any_model(m)?;
            corrugation::growth::fitted::require_exact(&model, 1.0, args.independent_modes)
                .map_err(|e| anyhow!("{}: {}", m.display(), with_flags(e, FITTED_FLAGS)))?;
            // A fitted model holds on its band only: every frequency times
            // the speed ratio must lie in it.
            PassTransfer::new(&model)
                .check_band([args.fmin, args.fmax], [args.speed_ratio; 2])
                .map_err(|e| {
                    let band = [("fmin", "--fmin"), ("fmax", "--fmax")];
                    anyhow!(
                        "{}: --fmin {} to --fmax {} Hz at --speed-ratio {}: {}",
                        m.display(),
                        args.fmin,
                        args.fmax,
                        args.speed_ratio,
                        with_flags(band_reason(&e), &band)
                    )
                })?;
            Ok(("--model", m.clone(), Source::Modal(model)))
        }
        (None, Some(p)) => {
            let text = read_text(p)?;
            if corrugation::physical::track::has_track(&text) {
                if args.independent_modes {
                    bail!("--independent-modes applies to modal models; a track has no modes");
                }
                let d = track_growth::load(p, args.contact_filter)?;
                return Ok(("--physical", p.clone(), Source::Track(Box::new(d))));
            }
            if args.contact_filter.is_some() {
                bail!(
                    "{}: --contact-filter needs a [track] table in the physical file (this one has [rail] layers: its modal model is analysed, without a filter)",
                    p.display()
                );
            }
            let d = super::common::derive_physical(p, &text)?;
            Ok(("--physical", p.clone(), Source::Modal(d.model)))
        }
        _ => bail!("give exactly one of --model FILE and --physical FILE"),
    }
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

/// Runs the subcommand.
pub fn run(args: Args) -> Result<()> {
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
    check_grid(&args)?;
    let (flag, path, src) = source(&args)?;
    let mut outputs = Outputs::new();
    outputs.input(flag, &path);
    let slot = outputs.optional("--out", args.out.as_deref())?;
    let n = args.points as f64;
    let per_point = match &src {
        Source::Modal(m) => {
            RESPONSE_SECONDS_PER_POINT + RESPONSE_SECONDS_PER_MODE * m.modes.len() as f64
        }
        Source::Track(_) => RESPONSE_SECONDS_PER_POINT + TRACK_SECONDS_PER_POINT,
    };
    args.budget.check(
        &format!("the response at {} frequencies", args.points),
        RESPONSE_BYTES_PER_POINT * n,
        n * per_point,
    )?;
    let freqs = linear_grid(args.fmin, args.fmax, args.points);
    let (log_gain, mean_speed, model) = match &src {
        Source::Modal(model) => {
            let tf = PassTransfer::new(model);
            let log_gain: Vec<f64> = freqs
                .iter()
                .map(|&f| {
                    let w = std::f64::consts::TAU * f;
                    if args.independent_modes {
                        tf.log_gain_independent(w, args.speed_ratio)
                    } else {
                        tf.log_gain(w, args.speed_ratio)
                    }
                })
                .collect();
            let band = Band {
                fmin_hz: args.fmin,
                fmax_hz: args.fmax,
            };
            let fitted = FittedModelReport::of(model, &band).map(ModelUsed::Fitted);
            (log_gain, model.mean_speed, fitted)
        }
        Source::Track(d) => {
            use rayon::prelude::*;
            let tf = &d.transfer;
            let log_gain: Vec<f64> = freqs
                .par_iter()
                .map(|&f| tf.log_gain(std::f64::consts::TAU * f, args.speed_ratio))
                .collect();
            let band = Band {
                fmin_hz: args.fmin,
                fmax_hz: args.fmax,
            };
            let report = TrackModelReport::of(d, tf, None, &band);
            (
                log_gain,
                tf.mean_speed(),
                Some(ModelUsed::Track(Box::new(report))),
            )
        }
    };
    if let Some(k) = log_gain.iter().position(|g| !g.is_finite()) {
        bail!(
            "ln|A| at {} Hz (speed ratio {}) is not a finite number; this is outside what the model evaluates",
            freqs[k],
            args.speed_ratio
        );
    }
    let wavelength_m: Vec<f64> = freqs.iter().map(|&f| mean_speed / f).collect();
    let text = match args.format {
        TableFormat::Csv => {
            let mut s = String::from("frequency_hz,wavelength_m,log_gain\n");
            for k in 0..freqs.len() {
                s.push_str(&format!(
                    "{},{},{}\n",
                    fmt_f64(freqs[k]),
                    fmt_f64(wavelength_m[k]),
                    fmt_f64(log_gain[k])
                ));
            }
            s
        }
        TableFormat::Json => to_json(&Response {
            speed_ratio: args.speed_ratio,
            spacing: "linear",
            independent_modes: args.independent_modes,
            frequency_hz: freqs,
            wavelength_m,
            log_gain,
            model,
        })?,
    };
    deliver(outputs, slot, text)
}

/// The reason of a library error (its text after `field = value: `, where
/// the command line states the flags and values itself).
fn band_reason(e: &corrugation::Error) -> String {
    match e {
        corrugation::Error::InvalidParameter { reason, .. } => reason.clone(),
        other => other.to_string(),
    }
}
