//! `corrugation analytic`: the analytic (residue) solution for the profile
//! after the passes listed in a speeds file.

use std::path::{Path, PathBuf};

use anyhow::{Result, anyhow, bail};
use clap::Args as ClapArgs;
use corrugation::Error;
use corrugation::analytic::{
    AnalyticOptions, AnalyticProfile, AnalyticSolution, InitialProfile, Precision,
};
use corrugation::formats::parse_speed_ratios;
use serde::Serialize;

use super::common::{Format, emit, fmt_f64, load_model, read_text, to_json};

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
#[derive(Debug, ClapArgs)]
#[command(group(clap::ArgGroup::new("positions").required(true).args(["x", "length"])))]
pub struct Args {
    /// Modal model TOML.
    #[arg(long)]
    pub model: PathBuf,
    /// Initial profile.
    #[arg(long, value_enum)]
    pub profile: ProfileKind,
    /// Amplitude A: impulse area (m^2), step or bump height (m), sine amplitude (m).
    #[arg(long, allow_negative_numbers = true)]
    pub amplitude: Option<f64>,
    /// Sine wavelength L, m.
    #[arg(long, default_value_t = 0.025, allow_negative_numbers = true)]
    pub wavelength: f64,
    /// Bump length l, m.
    #[arg(long, default_value_t = 1e-3, allow_negative_numbers = true)]
    pub bump_length: f64,
    /// Bump start x0, m.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub position: f64,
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
    #[arg(long, default_value_t = 1e-8)]
    pub tolerance: f64,
    /// Arithmetic.
    #[arg(long, value_enum, default_value_t = PrecisionChoice::Auto)]
    pub precision: PrecisionChoice,
    /// Output format (csv: columns x_m, z_m, error_m; the summary goes to stderr).
    #[arg(long, value_enum, default_value_t = Format::Json)]
    pub format: Format,
    /// Write to this file (atomically) instead of stdout.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Reads a speed-ratio file ([`parse_speed_ratios`]); a refused line is
/// reported as `path:line: reason`.
fn read_speed_ratios(path: &Path) -> Result<Vec<f64>> {
    parse_speed_ratios(&read_text(path)?).map_err(|e| match e {
        Error::Line { line, reason, .. } => anyhow!("{}:{line}: {reason}", path.display()),
        e => anyhow!("{}: {e}", path.display()),
    })
}

#[derive(Serialize)]
struct Output<'a> {
    profile: &'static str,
    passes: usize,
    precision: &'static str,
    x: &'a [f64],
    z: &'a [f64],
    error_estimate: f64,
    point_error: &'a [f64],
    #[serde(skip_serializing_if = "Option::is_none")]
    delta_coefficient: Option<f64>,
}

fn profile_name(p: ProfileKind) -> &'static str {
    match p {
        ProfileKind::Impulse => "impulse",
        ProfileKind::Step => "step",
        ProfileKind::Sine => "sine",
        ProfileKind::Bump => "bump",
    }
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<()> {
    let model = load_model(&args.model)?;
    let speeds = read_speed_ratios(&args.speeds_file)?;
    if args.format == Format::Toml {
        bail!("--format toml: analytic output is json or csv");
    }
    let amp = args.amplitude;
    if let Some(a) = amp
        && !a.is_finite()
    {
        bail!("--amplitude = {a}: must be a finite number");
    }
    let profile = match args.profile {
        ProfileKind::Impulse => InitialProfile::Impulse {
            area: amp.unwrap_or(1.0),
        },
        ProfileKind::Step => InitialProfile::Step {
            height: amp.unwrap_or(1e-7),
        },
        ProfileKind::Sine => InitialProfile::Sine {
            amplitude: amp.unwrap_or(1e-9),
            wavelength: args.wavelength,
        },
        ProfileKind::Bump => InitialProfile::Bump {
            length: args.bump_length,
            height: amp.unwrap_or(1e-6),
            position: args.position,
        },
    };
    let options = AnalyticOptions {
        relative_tolerance: args.tolerance,
        precision: match args.precision {
            PrecisionChoice::Auto => None,
            PrecisionChoice::Double => Some(Precision::Double),
            PrecisionChoice::DoubleDouble => Some(Precision::DoubleDouble),
        },
        ..AnalyticOptions::default()
    };
    let sol = AnalyticSolution::with_options(&model, &speeds, profile, options)
        .map_err(|e| anyhow!("{e}"))?;
    let result: AnalyticProfile = match (&args.x, args.length, args.dx) {
        (Some(x), _, _) => sol.profile_at(x),
        (None, Some(len), Some(dx)) => sol.profile_on_grid(len, dx),
        _ => bail!("give --x or both --length and --dx"),
    }
    .map_err(|e| anyhow!("{e}"))?;
    let text = match args.format {
        Format::Csv => {
            let mut s = String::from("x_m,z_m,error_m\n");
            for i in 0..result.x.len() {
                s.push_str(&format!(
                    "{},{},{}\n",
                    fmt_f64(result.x[i]),
                    fmt_f64(result.z[i]),
                    fmt_f64(result.point_error[i])
                ));
            }
            let delta = result
                .delta_coefficient
                .map(|d| format!(", delta coefficient {} m^2", fmt_f64(d)))
                .unwrap_or_default();
            eprintln!(
                "analytic: {} passes, {} precision, error estimate {} m{delta}",
                result.passes,
                result.precision_used.name(),
                fmt_f64(result.error_estimate)
            );
            s
        }
        _ => to_json(&Output {
            profile: profile_name(args.profile),
            passes: result.passes,
            precision: result.precision_used.name(),
            x: &result.x,
            z: &result.z,
            error_estimate: result.error_estimate,
            point_error: &result.point_error,
            delta_coefficient: result.delta_coefficient,
        })?,
    };
    emit(&text, args.out.as_deref())
}
