//! `corrugation response`: the one-pass frequency response ln|A(i w; a)|.

use std::path::PathBuf;

use anyhow::{Result, bail};
use clap::Args as ClapArgs;
use corrugation::pass::transfer::{PassTransfer, linear_grid};
use serde::Serialize;

use super::budget::BudgetArgs;
use super::common::{emit, fmt_f64, load_model, to_json};
use super::output::{Outputs, Slot, parse_count};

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
    #[arg(long)]
    pub model: PathBuf,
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
    let mut outputs = Outputs::new();
    outputs.input("--model", &args.model);
    let slot = outputs.optional("--out", args.out.as_deref())?;
    let model = load_model(&args.model)?;
    let n = args.points as f64;
    args.budget.check(
        &format!("the response at {} frequencies", args.points),
        RESPONSE_BYTES_PER_POINT * n,
        n * (RESPONSE_SECONDS_PER_POINT + RESPONSE_SECONDS_PER_MODE * model.modes.len() as f64),
    )?;
    let tf = PassTransfer::new(&model);
    let freqs = linear_grid(args.fmin, args.fmax, args.points);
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
    if let Some(k) = log_gain.iter().position(|g| !g.is_finite()) {
        bail!(
            "ln|A| at {} Hz (speed ratio {}) is not a finite number; this is outside what the model evaluates",
            freqs[k],
            args.speed_ratio
        );
    }
    let wavelength_m: Vec<f64> = freqs.iter().map(|&f| model.wavelength_of(f)).collect();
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
        })?,
    };
    deliver(outputs, slot, text)
}
