//! The report of an [`Assessment`]: the JSON object `corrugation optimize`
//! prints (and `corrugation site` nests under `optimal.policy`), as typed,
//! serialisable structs. Growth rates are G_r = expm1(peak ln g) (eq 34);
//! frequencies are Hz at mean speed, wavelengths m.

use serde::Serialize;

use crate::growth::limit::{LinearLimitKeys, central_range, linear_limit_over};

use crate::growth::grind_interval_factor;
use crate::speed::SpeedDistribution;

use super::{Assessment, Comparison, MeanConstraint};

/// A conventional distribution's parameters (speed ratios, before the
/// timetable's rescaling); absent parameters are left out.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DistributionReport {
    /// `uniform`, `triangular`, `truncated_normal` or `normal`.
    pub family: String,
    /// Lower bound.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lower: Option<f64>,
    /// Mode (triangular).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mode: Option<f64>,
    /// Upper bound.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub upper: Option<f64>,
    /// Centre (truncated normal).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub center: Option<f64>,
    /// Standard deviation parameter (normal, truncated normal).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub std: Option<f64>,
}

impl DistributionReport {
    fn of(d: &SpeedDistribution) -> Self {
        let blank = |family: &str| DistributionReport {
            family: family.to_string(),
            lower: None,
            mode: None,
            upper: None,
            center: None,
            std: None,
        };
        match *d {
            SpeedDistribution::Uniform { lower, upper } => DistributionReport {
                lower: Some(lower),
                upper: Some(upper),
                ..blank("uniform")
            },
            SpeedDistribution::Triangular { lower, mode, upper } => DistributionReport {
                lower: Some(lower),
                mode: Some(mode),
                upper: Some(upper),
                ..blank("triangular")
            },
            SpeedDistribution::TruncatedNormal {
                center,
                std,
                lower,
                upper,
            } => DistributionReport {
                center: Some(center),
                std: Some(std),
                lower: Some(lower),
                upper: Some(upper),
                ..blank("truncated_normal")
            },
            SpeedDistribution::Normal { std } => DistributionReport {
                std: Some(std),
                ..blank("normal")
            },
            ref other => blank(&format!("{other:?}")),
        }
    }
}

/// One comparison of the report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ComparisonReport {
    /// The candidate's name.
    pub name: &'static str,
    /// Whether it meets every limit.
    pub feasible: bool,
    /// Its parameters.
    pub distribution: DistributionReport,
    /// The timetable's factor on every ratio (1 for the mean-speed form).
    pub timetable_scale: f64,
    /// E(x) as driven.
    pub mean: f64,
    /// E(1/x) as driven.
    pub mean_inverse: f64,
    /// Standard deviation of x as driven.
    pub std: f64,
    /// [lowest, highest] ratio; `None` for an unbounded (infeasible) one.
    pub support: Option<[f64; 2]>,
    /// G_r by the growth analysis (worst model).
    pub growth_rate: f64,
    /// Its peak ln g per pass.
    pub log_growth: f64,
    /// Frequency of that peak, Hz.
    pub peak_frequency_hz: f64,
    /// G_r by the mixture quadrature (cross-check).
    pub cross_check_growth_rate: f64,
    /// ln(1 + G_r(constant)) / ln(1 + G_r) (fig 13); `None` where unbounded
    /// or undefined.
    pub grind_interval_factor: Option<f64>,
    /// Why the factor is `None`.
    pub grind_interval_factor_note: Option<String>,
    /// Whether the optimum's peak is within the tolerance of this one's.
    pub optimum_no_worse: bool,
}

/// The limits as reported.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LimitsReport {
    /// Lowest speed ratio.
    pub min_ratio: f64,
    /// Highest speed ratio.
    pub max_ratio: f64,
    /// Spread cap, if any.
    pub max_std: Option<f64>,
    /// `mean_speed` (E(x) = 1) or `running_time` (E(1/x) = 1).
    pub mean_constraint: &'static str,
}

/// Moments and range of the realised (smeared) policy.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RealisedReport {
    /// E(x).
    pub mean: f64,
    /// E(1/x).
    pub mean_inverse: f64,
    /// Standard deviation of x.
    pub std: f64,
    /// sqrt(E[(x - 1)^2]).
    pub rms_deviation_from_one: f64,
    /// Lowest realised ratio.
    pub min_ratio: f64,
    /// Highest realised ratio.
    pub max_ratio: f64,
}

/// The robustness part of the report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RobustReport {
    /// Models the policy was verified on.
    pub models: usize,
    /// Damping scale range, if any.
    pub damping_scale: Option<[f64; 2]>,
    /// Frequency scale range, if any.
    pub frequency_scale: Option<[f64; 2]>,
    /// Index of the model with the peak.
    pub worst_model: usize,
    /// G_r of the realised policy on the nominal model alone.
    pub nominal_growth_rate: f64,
}

/// The report of an [`Assessment`] (the JSON of `corrugation optimize`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PolicyReport {
    /// Verified G_r of the realised policy.
    pub growth_rate: f64,
    /// Its peak ln g per pass.
    pub log_growth: f64,
    /// The LP's lower bound, as G_r.
    pub lp_growth_rate: f64,
    /// Relative tolerance of the loop.
    pub tolerance: f64,
    /// Atom speed ratios with positive probability.
    pub speed_ratio: Vec<f64>,
    /// Their probabilities.
    pub probability: Vec<f64>,
    /// ln(1 + G_r(constant)) / ln(1 + G_r) (fig 13); `None` where unbounded
    /// or undefined.
    pub grind_interval_factor: Option<f64>,
    /// Why the factor is `None`.
    pub grind_interval_factor_note: Option<String>,
    /// G_r at constant speed (worst model).
    pub baseline_growth_rate: f64,
    /// Frequency of the constant-speed peak, Hz.
    pub baseline_peak_frequency_hz: f64,
    /// The conventional distributions.
    pub comparisons: Vec<ComparisonReport>,
    /// Frequencies of the final verification, per model.
    pub verified_grid_points: usize,
    /// LP solves.
    pub iterations: usize,
    /// Frequency rows of the final LP.
    pub lp_rows: usize,
    /// Atoms of the LP.
    pub atoms: usize,
    /// Frequency of the verified peak, Hz.
    pub peak_frequency_hz: f64,
    /// Its wavelength at mean speed, m.
    pub peak_wavelength_m: f64,
    /// Search band, Hz.
    pub band_hz: [f64; 2],
    /// The limits.
    pub limits: LimitsReport,
    /// Speed-holding precision.
    pub speed_precision: f64,
    /// The realised policy.
    pub realised: RealisedReport,
    /// Robustness.
    pub robust: RobustReport,
    /// What the numbers mean and what they leave out.
    pub notes: Vec<String>,
    /// The linear limit of the nominal model at the verified peak over the
    /// central 99 % of the realised speeds
    /// ([`crate::growth::linear_limit_over`]).
    #[serde(flatten)]
    pub linear_limit: LinearLimitKeys,
}

impl Assessment {
    fn comparison_report(&self, cmp: &Comparison) -> ComparisonReport {
        let c = &cmp.candidate;
        let f = grind_interval_factor(self.baseline.log_growth, cmp.growth.log_growth);
        let (lo, hi) = c.mixture.range();
        ComparisonReport {
            name: c.name,
            feasible: c.feasible,
            distribution: DistributionReport::of(&c.distribution),
            timetable_scale: c.scale,
            mean: c.mixture.mean(),
            mean_inverse: c.mixture.mean_inverse(),
            std: c.mixture.std(),
            support: c.feasible.then_some([lo, hi]),
            growth_rate: cmp.growth.log_growth.exp_m1(),
            log_growth: cmp.growth.log_growth,
            peak_frequency_hz: cmp.growth.peak_frequency_hz,
            cross_check_growth_rate: cmp.cross_check.log_growth.exp_m1(),
            grind_interval_factor: f.factor,
            grind_interval_factor_note: f.reason,
            optimum_no_worse: self.policy.log_growth
                <= cmp.growth.log_growth * (1.0 + self.settings.tolerance),
        }
    }

    fn notes(&self) -> Vec<String> {
        let p = &self.policy;
        let (rlo, rhi) = p.realised.range();
        let mut notes = vec![
            "growth_rate is G_r = expm1(max_w E[ln|A(i w; x)|]) of the realised policy, verified on a fine logarithmic grid (relative step zeta_min/8, every atom's resonance added, local maxima refined by golden-section search); lp_growth_rate is the LP's lower bound over the atom grid".to_string(),
            "baseline and comparison growth rates come from the growth analysis (growth::growth_rate, adaptive quadrature); cross_check_growth_rate is the same distribution through this command's own composite Gauss-Legendre quadrature and fine grid".to_string(),
        ];
        let nominal = &p.models[0];
        if matches!(nominal.filter(), crate::pass::ContactFilter::None) {
            notes.push("the model has no contact filter: A -> alpha = 1 + K_b at short wavelengths, so wavelengths shorter than the contact patch grow at K_b per pass under any policy".to_string());
        }
        if let Some([flo, fhi]) = nominal.fit_band_hz() {
            notes.push(format!(
                "fitted model: the sections hold on fit_band_hz = [{flo}, {fhi}] Hz only, so band_hz keeps x f inside it for every speed ratio x in [min_ratio, max_ratio]; the resonances seeding the grids are the second-order sections' (natural frequency sqrt(a0) / 2 pi, damping ratio a1 / (2 sqrt(a0)))"
            ));
        }
        if self.settings.speed_precision > 0.0 {
            notes.push(format!(
                "each atom is smeared by N(x_j, {}^2), cut at 6 std and truncated to the limits: the realised speeds span {} .. {}",
                self.settings.speed_precision, rlo, rhi
            ));
        }
        if p.models.len() > 1 {
            notes.push(format!(
                "robust: growth figures are the worst over {} models (damping and per-mode frequency levels across the given ranges; frequency scaling keeps K_ci / w_i^2); the continuum between levels is not verified",
                p.models.len()
            ));
        }
        notes
    }

    /// The report: the policy, its grind-interval factor against constant
    /// speed ([`grind_interval_factor`], fig 13), the comparisons, limits,
    /// realised moments and robustness. The wavelength of the peak is at the
    /// nominal model's mean speed. (See the examples of [`super::assess`]
    /// and [`super::assess_with_progress`].)
    pub fn report(&self) -> PolicyReport {
        let p = &self.policy;
        let f = grind_interval_factor(self.baseline.log_growth, p.log_growth);
        let r = &p.realised;
        let (rlo, rhi) = r.range();
        PolicyReport {
            growth_rate: p.growth_rate,
            log_growth: p.log_growth,
            lp_growth_rate: p.lp_log_growth.exp_m1(),
            tolerance: self.settings.tolerance,
            speed_ratio: p.speed_ratio.clone(),
            probability: p.probability.clone(),
            grind_interval_factor: f.factor,
            grind_interval_factor_note: f.reason,
            baseline_growth_rate: self.baseline.log_growth.exp_m1(),
            baseline_peak_frequency_hz: self.baseline.peak_frequency_hz,
            comparisons: self
                .comparisons
                .iter()
                .map(|c| self.comparison_report(c))
                .collect(),
            verified_grid_points: p.verified_grid_points,
            iterations: p.iterations,
            lp_rows: p.lp_rows,
            atoms: p.atoms,
            peak_frequency_hz: p.peak_frequency_hz,
            peak_wavelength_m: p.models[0].mean_speed / p.peak_frequency_hz,
            band_hz: [p.band_hz.0, p.band_hz.1],
            limits: LimitsReport {
                min_ratio: self.limits.min_ratio,
                max_ratio: self.limits.max_ratio,
                max_std: self.limits.max_std,
                mean_constraint: match self.limits.mean {
                    MeanConstraint::MeanSpeed => "mean_speed",
                    MeanConstraint::RunningTime => "running_time",
                },
            },
            speed_precision: self.settings.speed_precision,
            realised: RealisedReport {
                mean: r.mean(),
                mean_inverse: r.mean_inverse(),
                std: r.std(),
                rms_deviation_from_one: r.rms_deviation_from_one(),
                min_ratio: rlo,
                max_ratio: rhi,
            },
            robust: RobustReport {
                models: p.models.len(),
                damping_scale: self.settings.robust.damping_scale.map(|(a, b)| [a, b]),
                frequency_scale: self.settings.robust.frequency_scale.map(|(a, b)| [a, b]),
                worst_model: p.peak_model,
                nominal_growth_rate: self.nominal.log_growth.exp_m1(),
            },
            notes: self.notes(),
            linear_limit: LinearLimitKeys::of(linear_limit_over(
                &p.models[0],
                central_range(&p.realised.ratios, &p.realised.weights),
                std::f64::consts::TAU * p.peak_frequency_hz,
            )),
        }
    }

    /// The report as a JSON value (object keys in alphabetical order, the
    /// form `corrugation optimize` prints; see the example of
    /// [`super::assess_with_progress`]).
    pub fn to_value(&self) -> serde_json::Value {
        serde_json::to_value(self.report()).expect("a report of numbers and strings serialises")
    }
}
