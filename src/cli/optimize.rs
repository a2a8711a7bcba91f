//! `corrugation optimize`: the speed policy with the least growth (minimax
//! LP, see `corrugation::optimize`), compared with the conventional
//! distributions of the same limits; optional PNG plot.
//!
//! Also holds the small PNG plotting helper used by `corrugation site`.

use std::io::IsTerminal;
use std::path::PathBuf;

use anyhow::{Result, bail};
use clap::Args as ClapArgs;
use corrugation::ModalModel;
use corrugation::optimize::{
    MeanConstraint, OptimalPolicy, OptimizeSettings, PolicyLimits, RobustRange, SpeedMixture,
    candidates, grind_interval_factor, optimal_policy_with_progress, verify_mixture, worst_growth,
};
use corrugation::pass::PassTransfer;
use corrugation::speed::SpeedDistribution;
use serde_json::{Value, json};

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

/// One comparison: the candidate, its G_r by the growth analysis (peak
/// ln g, Hz) and by this module's mixture quadrature (cross-check).
pub(crate) struct Comparison {
    pub candidate: corrugation::optimize::Candidate,
    pub log_growth: f64,
    pub peak_frequency_hz: f64,
    pub cross_check: corrugation::optimize::Verified,
}

/// Everything the optimum and its comparisons give, as JSON.
pub(crate) struct Assessment {
    pub policy: OptimalPolicy,
    pub baseline_log_growth: f64,
    pub baseline_peak_hz: f64,
    pub comparisons: Vec<Comparison>,
}

/// Runs the optimisation and the comparisons (shared with `site`).
pub(crate) fn assess(
    model: &ModalModel,
    limits: &PolicyLimits,
    settings: &OptimizeSettings,
) -> Result<Assessment> {
    let bar = spinner("optimising the speed policy");
    let policy = optimal_policy_with_progress(model, limits, settings, &mut |i, gap| {
        bar.set_message(format!("LP solve {i}: relative gap {gap:.2e}"));
        bar.tick();
    })?;
    bar.set_message("comparing with the conventional distributions");
    let baseline = worst_growth(&policy.models, &SpeedDistribution::Constant)?;
    let zeta = ModalModel::min_damping_ratio_of(&policy.models);
    let panel = 0.5 * zeta * limits.min_ratio;
    let mut comparisons = Vec::new();
    for c in candidates(limits, panel)? {
        let cross_check = verify_mixture(
            &policy.models,
            &c.mixture,
            policy.band_hz,
            policy.relative_step,
        );
        let (log_growth, peak_frequency_hz, _) = worst_growth(&policy.models, &c.as_driven())?;
        comparisons.push(Comparison {
            candidate: c,
            log_growth,
            peak_frequency_hz,
            cross_check,
        });
    }
    bar.finish_and_clear();
    Ok(Assessment {
        policy,
        baseline_log_growth: baseline.0,
        baseline_peak_hz: baseline.1,
        comparisons,
    })
}

fn factor_json(baseline: f64, log_growth: f64) -> (Value, Option<String>) {
    match grind_interval_factor(baseline, log_growth) {
        Ok(f) => (json!(f), None),
        Err(reason) => (Value::Null, Some(reason)),
    }
}

fn distribution_json(d: &SpeedDistribution) -> Value {
    match d {
        SpeedDistribution::Uniform { lower, upper } => {
            json!({"family": "uniform", "lower": lower, "upper": upper})
        }
        SpeedDistribution::Triangular { lower, mode, upper } => {
            json!({"family": "triangular", "lower": lower, "mode": mode, "upper": upper})
        }
        SpeedDistribution::TruncatedNormal {
            center,
            std,
            lower,
            upper,
        } => {
            json!({"family": "truncated_normal", "center": center, "std": std, "lower": lower, "upper": upper})
        }
        SpeedDistribution::Normal { std } => json!({"family": "normal", "std": std}),
        other => json!({"family": format!("{other:?}")}),
    }
}

impl Assessment {
    /// The JSON object of the contract.
    pub(crate) fn to_value(
        &self,
        model: &ModalModel,
        limits: &PolicyLimits,
        settings: &OptimizeSettings,
    ) -> Value {
        let p = &self.policy;
        let (factor, factor_note) = factor_json(self.baseline_log_growth, p.log_growth);
        let comparisons: Vec<Value> = self
            .comparisons
            .iter()
            .map(|cmp| {
                let c = &cmp.candidate;
                let (f, note) = factor_json(self.baseline_log_growth, cmp.log_growth);
                let (lo, hi) = c.mixture.range();
                json!({
                    "name": c.name,
                    "feasible": c.feasible,
                    "distribution": distribution_json(&c.distribution),
                    "timetable_scale": c.scale,
                    "mean": c.mixture.mean(),
                    "mean_inverse": c.mixture.mean_inverse(),
                    "std": c.mixture.std(),
                    "support": if c.feasible { json!([lo, hi]) } else { Value::Null },
                    "growth_rate": cmp.log_growth.exp_m1(),
                    "log_growth": cmp.log_growth,
                    "peak_frequency_hz": cmp.peak_frequency_hz,
                    "cross_check_growth_rate": cmp.cross_check.log_growth.exp_m1(),
                    "grind_interval_factor": f,
                    "grind_interval_factor_note": note,
                    "optimum_no_worse": p.log_growth <= cmp.log_growth * (1.0 + settings.tolerance),
                })
            })
            .collect();
        let r = &p.realised;
        let (rlo, rhi) = r.range();
        let mut notes = vec![
            "growth_rate is G_r = expm1(max_w E[ln|A(i w; x)|]) of the realised policy, verified on a fine logarithmic grid (relative step zeta_min/8, every atom's resonance added, local maxima refined by golden-section search); lp_growth_rate is the LP's lower bound over the atom grid".to_string(),
            "baseline and comparison growth rates come from the growth analysis (growth::growth_rate, adaptive quadrature); cross_check_growth_rate is the same distribution through this command's own composite Gauss-Legendre quadrature and fine grid".to_string(),
            "the model has no contact filter: A -> alpha = 1 + K_b at short wavelengths, so wavelengths shorter than the contact patch grow at K_b per pass under any policy".to_string(),
        ];
        if settings.speed_precision > 0.0 {
            notes.push(format!(
                "each atom is smeared by N(x_j, {}^2), cut at 6 std and truncated to the limits: the realised speeds span {} .. {}",
                settings.speed_precision, rlo, rhi
            ));
        }
        if p.models.len() > 1 {
            notes.push(format!(
                "robust: growth figures are the worst over {} models (damping and per-mode frequency levels across the given ranges; frequency scaling keeps K_ci / w_i^2); the continuum between levels is not verified",
                p.models.len()
            ));
        }
        let nominal = verify_mixture(&p.models[..1], r, p.band_hz, p.relative_step);
        json!({
            "growth_rate": p.growth_rate,
            "log_growth": p.log_growth,
            "lp_growth_rate": p.lp_log_growth.exp_m1(),
            "tolerance": settings.tolerance,
            "speed_ratio": p.speed_ratio,
            "probability": p.probability,
            "grind_interval_factor": factor,
            "grind_interval_factor_note": factor_note,
            "baseline_growth_rate": self.baseline_log_growth.exp_m1(),
            "baseline_peak_frequency_hz": self.baseline_peak_hz,
            "comparisons": comparisons,
            "verified_grid_points": p.verified_grid_points,
            "iterations": p.iterations,
            "lp_rows": p.lp_rows,
            "atoms": p.atoms,
            "peak_frequency_hz": p.peak_frequency_hz,
            "peak_wavelength_m": model.mean_speed / p.peak_frequency_hz,
            "band_hz": [p.band_hz.0, p.band_hz.1],
            "limits": {
                "min_ratio": limits.min_ratio,
                "max_ratio": limits.max_ratio,
                "max_std": limits.max_std,
                "mean_constraint": match limits.mean {
                    MeanConstraint::MeanSpeed => "mean_speed",
                    MeanConstraint::RunningTime => "running_time",
                },
            },
            "speed_precision": settings.speed_precision,
            "realised": {
                "mean": r.mean(),
                "mean_inverse": r.mean_inverse(),
                "std": r.std(),
                "rms_deviation_from_one": r.rms_deviation_from_one(),
                "min_ratio": rlo,
                "max_ratio": rhi,
            },
            "robust": {
                "models": p.models.len(),
                "damping_scale": settings.robust.damping_scale.map(|(a, b)| [a, b]),
                "frequency_scale": settings.robust.frequency_scale.map(|(a, b)| [a, b]),
                "worst_model": p.peak_model,
                "nominal_growth_rate": nominal.log_growth.exp_m1(),
            },
            "notes": notes,
        })
    }
}

/// The policy flags shared by `optimize` and `site`.
pub(crate) struct PolicyFlags<'a> {
    pub min_ratio: f64,
    pub max_ratio: f64,
    pub max_std: Option<f64>,
    pub timetable: bool,
    pub speed_precision: f64,
    pub robust_damping: Option<&'a str>,
    pub robust_frequency: Option<&'a str>,
    pub atoms: usize,
    pub tolerance: f64,
}

/// Builds the limits and settings from the flags (shared with `site`).
pub(crate) fn settings_from(flags: &PolicyFlags) -> Result<(PolicyLimits, OptimizeSettings)> {
    let PolicyFlags {
        min_ratio,
        max_ratio,
        max_std,
        timetable,
        speed_precision,
        robust_damping,
        robust_frequency,
        atoms,
        tolerance,
    } = *flags;
    for (flag, v) in [("--min-ratio", min_ratio), ("--max-ratio", max_ratio)] {
        if !v.is_finite() || v <= 0.0 {
            bail!("{flag} = {v}: must be a finite number > 0");
        }
    }
    if min_ratio >= 1.0 || max_ratio <= 1.0 {
        bail!(
            "--min-ratio = {min_ratio}, --max-ratio = {max_ratio}: need min < 1 < max so that the mean ratio 1 can be kept"
        );
    }
    if let Some(s) = max_std
        && !(s.is_finite() && s > 0.0)
    {
        bail!("--max-std = {s}: must be a finite number > 0");
    }
    if !(speed_precision.is_finite() && speed_precision >= 0.0) {
        bail!("--speed-precision = {speed_precision}: must be a finite number >= 0");
    }
    if !(tolerance.is_finite() && tolerance > 0.0 && tolerance < 0.1) {
        bail!("--tolerance = {tolerance}: must be in (0, 0.1)");
    }
    if atoms != 0 && !(3..=5000).contains(&atoms) {
        bail!("--atoms = {atoms}: must be 0 (automatic) or between 3 and 5000");
    }
    let limits = PolicyLimits {
        min_ratio,
        max_ratio,
        max_std,
        mean: if timetable {
            MeanConstraint::RunningTime
        } else {
            MeanConstraint::MeanSpeed
        },
    };
    let robust = RobustRange {
        damping_scale: robust_damping
            .map(|s| parse_range("--robust-damping", s))
            .transpose()?,
        frequency_scale: robust_frequency
            .map(|s| parse_range("--robust-frequency", s))
            .transpose()?,
    };
    let settings = OptimizeSettings {
        atoms,
        speed_precision,
        robust,
        band_hz: None,
        tolerance,
        max_iterations: 60,
    };
    Ok((limits, settings))
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<()> {
    if args.format != Format::Json {
        bail!("--format {:?}: optimize writes json only", args.format);
    }
    let model = load_model(&args.model)?;
    let (limits, mut settings) = settings_from(&PolicyFlags {
        min_ratio: args.min_ratio,
        max_ratio: args.max_ratio,
        max_std: args.max_std,
        timetable: args.timetable,
        speed_precision: args.speed_precision,
        robust_damping: args.robust_damping.as_deref(),
        robust_frequency: args.robust_frequency.as_deref(),
        atoms: args.atoms,
        tolerance: args.tolerance,
    })?;
    match (args.fmin, args.fmax) {
        (None, None) => {}
        (Some(a), Some(b)) if a.is_finite() && b.is_finite() && a > 0.0 && b > a => {
            settings.band_hz = Some((a, b))
        }
        (a, b) => bail!("--fmin = {a:?}, --fmax = {b:?}: give both, finite, 0 < fmin < fmax"),
    }
    let a = assess(&model, &limits, &settings)?;
    let value = a.to_value(&model, &limits, &settings);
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
                cmp.log_growth.exp_m1()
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
                a.baseline_log_growth.exp_m1()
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
