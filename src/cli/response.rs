//! `corrugation response`: the one-pass frequency response ln|A(i w; a)|.

use std::path::PathBuf;

use anyhow::{Result, bail};
use clap::Args as ClapArgs;
use corrugation::pass::transfer::{PassTransfer, linear_grid};
use serde::Serialize;

use super::common::{Format, emit, fmt_f64, load_model, to_json};

/// Arguments of `corrugation response`.
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// Modal model TOML (see `corrugation model --help`).
    #[arg(long)]
    pub model: PathBuf,
    /// Speed ratio a of the pass (pass speed / mean speed).
    #[arg(long, default_value_t = 1.0)]
    pub speed_ratio: f64,
    /// Lowest frequency at mean speed, Hz (included).
    #[arg(long, default_value_t = 10.0)]
    pub fmin: f64,
    /// Highest frequency at mean speed, Hz (included).
    #[arg(long, default_value_t = 2000.0)]
    pub fmax: f64,
    /// Number of linearly spaced frequencies from fmin to fmax.
    #[arg(long, default_value_t = 400)]
    pub points: usize,
    /// Use the paper's independent-mode form, eq (11), instead of the exact
    /// multi-mode A (for comparison only).
    #[arg(long)]
    pub independent_modes: bool,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Json)]
    pub format: Format,
    /// Write to this file (atomically) instead of stdout.
    #[arg(long)]
    pub out: Option<PathBuf>,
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

/// Runs the subcommand.
pub fn run(args: Args) -> Result<()> {
    let model = load_model(&args.model)?;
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
    if args.points == 0 {
        bail!("--points = 0: at least one frequency is needed");
    }
    if args.format == Format::Toml {
        bail!("--format toml: response output is json or csv");
    }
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
    let wavelength_m: Vec<f64> = freqs.iter().map(|&f| model.wavelength_of(f)).collect();
    let text = match args.format {
        Format::Csv => {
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
        _ => to_json(&Response {
            speed_ratio: args.speed_ratio,
            spacing: "linear",
            independent_modes: args.independent_modes,
            frequency_hz: freqs,
            wavelength_m,
            log_gain,
        })?,
    };
    emit(&text, args.out.as_deref())
}
