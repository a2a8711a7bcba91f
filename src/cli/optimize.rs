//! `corrugation optimize`: the speed policy with the least growth (minimax
//! LP, see `corrugation::optimize`), compared with the conventional
//! distributions of the same limits; optional PNG plot.
//!
//! The optimisation and its report are the library's
//! ([`corrugation::optimize::assess`]); this file reads the flags, drives
//! the spinner and writes the JSON and the plot.

use std::io::IsTerminal;
use std::path::PathBuf;

use anyhow::{Result, bail};
use clap::Args as ClapArgs;
use corrugation::ModalModel;
use corrugation::optimize::{
    Assessment, OptimizeSettings, PolicyFlags, PolicyLimits, Progress, SpeedMixture,
    assess_with_progress, settings_from,
};
use corrugation::pass::PassTransfer;

use super::common::{Format, emit, load_model, to_json, write_atomic};
use super::plot::{Panel, Series, render_png};

/// Arguments of `corrugation optimize`.
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// Modal model TOML.
    #[arg(long)]
    pub model: PathBuf,
    /// Lowest speed ratio allowed (pass speed / mean speed), < 1.
    #[arg(long)]
    pub min_ratio: f64,
    /// Highest speed ratio allowed, > 1.
    #[arg(long)]
    pub max_ratio: f64,
    /// Cap on the standard deviation of the speed ratio (with --timetable:
    /// on the root-mean-square deviation from 1).
    #[arg(long)]
    pub max_std: Option<f64>,
    /// Timetable form: keep the mean running time (E[1/x] = 1) instead of
    /// the mean speed (E[x] = 1).
    #[arg(long)]
    pub timetable: bool,
    /// Speed-holding precision (std of the speed ratio) by which each atom
    /// of the policy is smeared; 0 for exact speeds.
    #[arg(long, default_value_t = 0.0)]
    pub speed_precision: f64,
    /// Be robust against every damping ratio scaled by a factor in LO,HI.
    #[arg(long, value_name = "LO,HI")]
    pub robust_damping: Option<String>,
    /// Be robust against each mode's frequency scaled by a factor in LO,HI.
    #[arg(long, value_name = "LO,HI")]
    pub robust_frequency: Option<String>,
    /// Number of atoms (speed ratios) in the LP; 0 = automatic (spacing
    /// zeta_min / 2).
    #[arg(long, default_value_t = 0)]
    pub atoms: usize,
    /// Lowest frequency of the search band, Hz (default: a quarter of the
    /// lowest resonance seen at the highest ratio).
    #[arg(long)]
    pub fmin: Option<f64>,
    /// Highest frequency of the search band, Hz (default: four times the
    /// highest resonance seen at the lowest ratio).
    #[arg(long)]
    pub fmax: Option<f64>,
    /// Relative tolerance between the LP bound and the verified peak.
    #[arg(long, default_value_t = 1e-4)]
    pub tolerance: f64,
    /// Output format (json only).
    #[arg(long, value_enum, default_value_t = Format::Json)]
    pub format: Format,
    /// Write the JSON to this file (atomically) instead of stdout.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Also write a PNG plot of the policy and its growth spectrum.
    #[arg(long)]
    pub plot: Option<PathBuf>,
}

/// Parses `LO,HI` for the flag `flag`.
pub(crate) fn parse_range(flag: &str, text: &str) -> Result<(f64, f64)> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if parts.len() != 2 {
        bail!("{flag} = {text:?}: expected LO,HI (two numbers separated by a comma)");
    }
    let num = |s: &str| -> Result<f64> {
        match s.parse::<f64>() {
            Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
            _ => bail!("{flag} = {text:?}: {s:?} is not a finite number > 0"),
        }
    };
    let (lo, hi) = (num(parts[0])?, num(parts[1])?);
    if hi < lo {
        bail!("{flag} = {text:?}: need LO <= HI");
    }
    Ok((lo, hi))
}

/// A progress spinner on stderr, hidden unless stderr is a terminal.
pub(crate) fn spinner(message: &str) -> indicatif::ProgressBar {
    let bar = if std::io::stderr().is_terminal() {
        indicatif::ProgressBar::new_spinner()
    } else {
        indicatif::ProgressBar::hidden()
    };
    bar.set_message(message.to_string());
    bar
}

/// Runs [`corrugation::optimize::assess_with_progress`] behind a spinner.
fn assess_with_spinner(
    model: &ModalModel,
    limits: &PolicyLimits,
    settings: &OptimizeSettings,
) -> Result<Assessment> {
    let bar = spinner("optimising the speed policy");
    let a = assess_with_progress(model, limits, settings, &mut |p| {
        match p {
            Progress::LpSolve {
                iteration,
                relative_gap,
            } => bar.set_message(format!(
                "LP solve {iteration}: relative gap {relative_gap:.2e}"
            )),
            Progress::Comparing => bar.set_message("comparing with the conventional distributions"),
        }
        bar.tick();
    });
    bar.finish_and_clear();
    Ok(a?)
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<()> {
    if args.format != Format::Json {
        bail!("--format {:?}: optimize writes json only", args.format);
    }
    let model = load_model(&args.model)?;
    let flags = PolicyFlags {
        min_ratio: args.min_ratio,
        max_ratio: args.max_ratio,
        max_std: args.max_std,
        timetable: args.timetable,
        speed_precision: args.speed_precision,
        robust_damping: args
            .robust_damping
            .as_deref()
            .map(|s| parse_range("--robust-damping", s))
            .transpose()?,
        robust_frequency: args
            .robust_frequency
            .as_deref()
            .map(|s| parse_range("--robust-frequency", s))
            .transpose()?,
        // The flag's 0 means automatic.
        atoms: (args.atoms != 0).then_some(args.atoms),
        tolerance: args.tolerance,
        fmin: args.fmin,
        fmax: args.fmax,
    };
    let (limits, settings) = settings_from(&flags)?;
    let a = assess_with_spinner(&model, &limits, &settings)?;
    let value = a.to_value();
    if let Some(png) = &args.plot {
        let bytes = policy_plot(&a)?;
        write_atomic(png, &bytes)?;
    }
    emit(&to_json(&value)?, args.out.as_deref())
}

/// The optimize plot: the policy's probabilities (left) and the log growth
/// per pass against frequency for the policy, constant speed and the
/// candidates (right).
fn policy_plot(a: &Assessment) -> Result<Vec<u8>> {
    let p = &a.policy;
    let tf = PassTransfer::new(&p.models[p.peak_model]);
    let fpk = p.peak_frequency_hz;
    let (f0, f1) = (0.8 * fpk, 1.25 * fpk);
    let freqs: Vec<f64> = (0..=1200)
        .map(|k| f0 * (f1 / f0).powf(k as f64 / 1200.0))
        .collect();
    let curve = |m: &SpeedMixture| -> Vec<(f64, f64)> {
        freqs
            .iter()
            .map(|&f| (f, 1e6 * m.expected_log_gain(&tf, std::f64::consts::TAU * f)))
            .collect()
    };
    let mut series = vec![Series {
        label: format!("optimum (G_r {:.3e})", p.growth_rate),
        points: curve(&p.realised),
        color: (200, 30, 30),
    }];
    let colors = [
        (30, 90, 200),
        (30, 150, 60),
        (150, 60, 160),
        (120, 120, 120),
    ];
    for (cmp, col) in a.comparisons.iter().zip(colors) {
        series.push(Series {
            label: format!(
                "{} (G_r {:.3e})",
                cmp.candidate.name,
                cmp.growth.log_growth.exp_m1()
            ),
            points: curve(&cmp.candidate.mixture),
            color: col,
        });
    }
    let ymax = 1e6 * p.log_growth * 3.0;
    let bars: Vec<(f64, f64)> = p
        .speed_ratio
        .iter()
        .zip(&p.probability)
        .map(|(&x, &q)| (x, q))
        .collect();
    let panels = vec![
        Panel {
            title: format!("optimal policy ({} atoms)", bars.len()),
            x_label: "speed ratio x".into(),
            y_label: "probability".into(),
            series: vec![],
            bars,
            y_range: None,
        },
        Panel {
            title: format!(
                "growth per pass (constant speed: G_r {:.3e})",
                a.baseline.log_growth.exp_m1()
            ),
            x_label: "frequency at mean speed, Hz".into(),
            y_label: "E[ln|A|] per pass x 1e6".into(),
            series,
            bars: vec![],
            y_range: Some((-ymax, ymax)),
        },
    ];
    render_png(1400, 560, &panels)
}
