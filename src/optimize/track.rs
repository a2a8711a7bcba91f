//! The best speed policy on a physical model with a track: the minimax LP
//! of the module documentation with the rows E_j[ln|A(i w; x)|] on the pass
//! transfer on receptances ([`ReceptanceTransfer`]), no modes
//! (docs/model.md, "Speed policy on a real track").
//!
//! Without modes there are no resonances to seed the grids. The features of
//! ln|A| are those of the receptances, of relative width eta / 2 in the
//! wheel's frequency (eta the smallest loss factor); a speed ratio scales
//! the wheel's frequency, so the same relative width holds in x. Hence:
//!
//! * the verification grid is uniform in ln w over the searched band
//!   (mean-speed Hz, default 20-3000 as for `growth`), at the receptance's
//!   step s = [`ReceptanceTransfer::grid_step`] (eta / 16), each local
//!   maximum within 2 % of the LP's bound refined by Brent's method;
//! * the first LP rows are a 5 % grid of the band; cuts are added at the
//!   verified local maxima above the bound, as for a modal model;
//! * the automatic atom spacing is 4 s (eta / 4: two atoms across a
//!   feature), 41 to 401 atoms, and a smeared atom's panels are 2 s wide
//!   times the lowest ratio.
//!
//! Robust ranges scale modes, which a track has not: they are refused.
//! The comparisons' G_r are computed by the adaptive growth analysis
//! ([`crate::growth::receptance::growth_rate_on`]) beside the policy's.

use serde::Serialize;

use super::mixture::{log_grid_with_seeds, refined_maxima};
use super::{
    Columns, MeanConstraint, OptimizeSettings, PolicyLimits, RobustRange, SpeedMixture, atom_count,
    candidates, check_settings, row_scale, solve_lp,
};
use crate::error::{Error, Result};
use crate::growth::grind_interval_factor;
use crate::growth::limit::{LinearLimitKeys, central_range, linear_limit_on_track_over};
use crate::growth::receptance::{Band, growth_rate_on};
use crate::growth::track_report::TrackModelReport;
use crate::pass::ReceptanceTransfer;
use crate::physical::track::TrackDerivation;
use crate::speed::SpeedDistribution;

/// A conventional distribution beside the optimum.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrackComparison {
    /// `uniform`, `triangular`, `truncated_normal` or `normal`.
    pub name: &'static str,
    /// Whether it meets every limit (the normal's unbounded support does not).
    pub feasible: bool,
    /// Standard deviation of the speed ratio as driven.
    pub std: f64,
    /// G_r by the adaptive growth analysis, per model pass.
    pub growth_rate: f64,
    /// Its peak frequency at mean speed, Hz.
    pub peak_frequency_hz: f64,
    /// ln(1 + G_r(candidate)) / ln(1 + G_r(policy)): how much longer the
    /// policy's grind interval is; `None` where the policy does not grow.
    pub policy_advantage: Option<f64>,
}

/// The document of `optimize --physical` with a track (docs/formats.md).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrackPolicyReport {
    /// The policy's speed ratios (atoms with positive probability).
    pub speed_ratio: Vec<f64>,
    /// Their probabilities.
    pub probability: Vec<f64>,
    /// Mean of the realised speeds' ratio.
    pub mean_speed_ratio: f64,
    /// Standard deviation of the realised speeds' ratio.
    pub std: f64,
    /// Verified G_r of the realised policy, per model pass.
    pub growth_rate: f64,
    /// Its ln(1 + G_r).
    pub log_growth: f64,
    /// The LP's bound t (a lower bound of the optimum on the atom grid).
    pub lp_log_growth: f64,
    /// Peak frequency at mean speed, Hz.
    pub peak_frequency_hz: f64,
    /// Peak wavelength V / f, m.
    pub peak_wavelength_m: f64,
    /// `fmin`/`fmax` where the verified peak lies at that end of the band.
    pub peak_at_edge: Option<&'static str>,
    /// G_r at constant speed (adaptive growth analysis).
    pub baseline_growth_rate: f64,
    /// ln(1 + G_r(constant)) / ln(1 + G_r(policy)); `None` where unbounded.
    pub grind_interval_factor: Option<f64>,
    /// LP solves.
    pub iterations: usize,
    /// Frequency rows of the final LP.
    pub lp_rows: usize,
    /// Atoms of the LP.
    pub atoms: usize,
    /// Points of the verification grid.
    pub verified_grid_points: usize,
    /// Relative step of the verification grid (ln w).
    pub relative_step: f64,
    /// Lowest speed ratio allowed.
    pub min_ratio: f64,
    /// Highest speed ratio allowed.
    pub max_ratio: f64,
    /// The spread cap, if any.
    pub max_std: Option<f64>,
    /// `mean_speed` (E x = 1) or `running_time` (E 1/x = 1).
    pub mean_constraint: &'static str,
    /// Speed-holding precision by which each atom is smeared.
    pub speed_precision: f64,
    /// The conventional distributions of the same limits.
    pub comparisons: Vec<TrackComparison>,
    /// The linear limit at the peak over the realised policy's central 99 %.
    #[serde(flatten)]
    pub linear_limit: LinearLimitKeys,
    /// What the analysis used.
    pub model: TrackModelReport,
}

/// The verified peak of `mixture` on `grid`: (top, grid points).
fn verify(
    tf: &ReceptanceTransfer,
    mixture: &SpeedMixture,
    grid: &[f64],
    refine_above: f64,
) -> (Vec<super::LocalMax>, usize) {
    let f = |w: f64| mixture.expected_log_gain(tf, w);
    refined_maxima(&f, grid, refine_above, 1)
}

/// The conventional candidates of `limits` on `tf` over `band`, their G_r
/// by the adaptive growth analysis, beside the policy's peak ln g
/// `policy_log_growth`.
fn compare(
    tf: &ReceptanceTransfer,
    limits: &PolicyLimits,
    band: &Band,
    policy_log_growth: f64,
) -> Result<Vec<TrackComparison>> {
    let step = tf.grid_step();
    candidates(limits, 2.0 * step * limits.min_ratio)?
        .into_iter()
        .map(|c| {
            let g = growth_rate_on(tf, tf.mean_speed(), &c.as_driven(), band, step)?;
            Ok(TrackComparison {
                name: c.name,
                feasible: c.feasible,
                std: c.mixture.std(),
                growth_rate: g.growth_rate,
                peak_frequency_hz: g.peak_frequency_hz,
                policy_advantage: grind_interval_factor(g.log_gain_peak, policy_log_growth).factor,
            })
        })
        .collect()
}

/// The limits, the settings and the band checked; robust ranges refused.
fn check_inputs(limits: &PolicyLimits, settings: &OptimizeSettings, band: &Band) -> Result<()> {
    limits.validate()?;
    check_settings(settings)?;
    band.validate()?;
    if settings.robust != RobustRange::default() {
        return Err(Error::invalid(
            "robust_damping, robust_frequency",
            "given",
            "robust ranges scale a modal model's damping ratios and mode frequencies; a track has no modes (vary its loss factors in the [track] table instead)",
        ));
    }
    Ok(())
}

/// The best speed policy within `limits` on the track model `d` over the
/// mean-speed band `band` (module documentation), with the conventional
/// candidates beside it. `settings.band_hz` is ignored (the band is
/// `band`); robust ranges are refused.
///
/// # Example
/// The example track (60E1, discrete, midspan, filter on), speeds within
/// 0.8-1.2 of the mean: the policy grows more slowly than constant speed
/// and than the uniform spread over the whole range.
/// ```
/// use corrugation::growth::receptance::Band;
/// use corrugation::optimize::track::optimal_track_policy;
/// use corrugation::optimize::{MeanConstraint, OptimizeSettings, PolicyLimits};
/// use corrugation::physical::track::derive_track;
/// let d = derive_track(include_str!("../../examples/track-60e1-physical.toml"), None, None)?;
/// let limits = PolicyLimits { min_ratio: 0.8, max_ratio: 1.2, max_std: None, mean: MeanConstraint::MeanSpeed };
/// let p = optimal_track_policy(&d, &limits, &OptimizeSettings::default(), &Band::default())?;
/// assert!(p.growth_rate < p.baseline_growth_rate);
/// let uniform = p.comparisons.iter().find(|c| c.name == "uniform").unwrap();
/// assert!(p.growth_rate <= uniform.growth_rate * (1.0 + 1e-3));
/// assert!((p.probability.iter().sum::<f64>() - 1.0).abs() < 1e-9);
/// # Ok::<(), corrugation::Error>(())
/// ```
pub fn optimal_track_policy(
    d: &TrackDerivation,
    limits: &PolicyLimits,
    settings: &OptimizeSettings,
    band: &Band,
) -> Result<TrackPolicyReport> {
    check_inputs(limits, settings, band)?;
    let (lo, hi) = (limits.min_ratio, limits.max_ratio);
    let mut tf = d.transfer.clone();
    let smear = 6.0 * settings.speed_precision;
    let step = tf.grid_step();
    let tab = tf.tabulate(
        band.fmin_hz * (lo - smear).max(1e-3),
        band.fmax_hz * (hi + smear),
        step,
    )?;
    let atoms = atom_count(settings, 8.0 * step, lo, hi)?;
    let cols = Columns::build(lo, hi, atoms, settings.speed_precision, 2.0 * step * lo)?;
    let mean_coef = match limits.mean {
        MeanConstraint::MeanSpeed => cols.moments(|x| x),
        MeanConstraint::RunningTime => cols.moments(|x| 1.0 / x),
    };
    let second = cols.moments(|x| (x - 1.0) * (x - 1.0));
    let tau = std::f64::consts::TAU;
    let (wlo, whi) = (tau * band.fmin_hz, tau * band.fmax_hz);
    let grid = log_grid_with_seeds(wlo, whi, step.exp_m1(), &[]);
    let spread = limits.max_std.map(|s| (second.as_slice(), s * s));
    let CuttingPlanes {
        t,
        q,
        realised,
        top,
        points,
        iterations,
        lp_rows,
    } = cutting_planes(&tf, &cols, (wlo, whi), &grid, &mean_coef, spread, settings)?;
    let v = tf.mean_speed();
    let baseline = growth_rate_on(&tf, v, &SpeedDistribution::Constant, band, step)?;
    let comparisons = compare(&tf, limits, band, top.value)?;
    let (speed_ratio, probability) = support(&cols.atoms, &q);
    let edge = peak_edge(top.omega, &grid);
    let f = top.omega / tau;
    let range = central_range(&realised.ratios, &realised.weights);
    let limit = linear_limit_on_track_over(&tf, d.contact.load, range, top.omega, step);
    Ok(TrackPolicyReport {
        speed_ratio,
        probability,
        mean_speed_ratio: realised.mean(),
        std: realised.std(),
        growth_rate: top.value.exp_m1(),
        log_growth: top.value,
        lp_log_growth: t,
        peak_frequency_hz: f,
        peak_wavelength_m: v / f,
        peak_at_edge: edge,
        baseline_growth_rate: baseline.growth_rate,
        grind_interval_factor: grind_interval_factor(baseline.log_gain_peak, top.value).factor,
        iterations,
        lp_rows,
        atoms: cols.atoms.len(),
        verified_grid_points: points,
        relative_step: step.exp_m1(),
        min_ratio: lo,
        max_ratio: hi,
        max_std: limits.max_std,
        mean_constraint: match limits.mean {
            MeanConstraint::MeanSpeed => "mean_speed",
            MeanConstraint::RunningTime => "running_time",
        },
        speed_precision: settings.speed_precision,
        comparisons,
        linear_limit: LinearLimitKeys::of(limit),
        model: TrackModelReport::of(d, &tf, tab.as_ref(), band),
    })
}

/// The outcome of the cutting-plane loop: the LP's bound t (ln g) and its
/// atom probabilities q, the realised (smeared) policy, its verified top
/// local maximum and the grid points evaluated, the LP solves and rows.
struct CuttingPlanes {
    t: f64,
    q: Vec<f64>,
    realised: SpeedMixture,
    top: super::LocalMax,
    points: usize,
    iterations: usize,
    lp_rows: usize,
}

/// The minimax LP by cutting planes (module documentation): first rows on
/// a 5 % grid of [wlo, whi] (rad/s), each LP's policy verified on `grid`,
/// cuts at up to 40 verified maxima above the bound t (1 + tolerance);
/// done when none is left or the relative gap (peak - t) / |t| is within
/// `settings.tolerance`; an `Error::Accuracy` after `max_iterations` solves.
fn cutting_planes(
    tf: &ReceptanceTransfer,
    cols: &Columns,
    (wlo, whi): (f64, f64),
    grid: &[f64],
    mean_coef: &[f64],
    spread: Option<(&[f64], f64)>,
    settings: &OptimizeSettings,
) -> Result<CuttingPlanes> {
    let mut rows: Vec<Vec<f64>> = log_grid_with_seeds(wlo, whi, 0.05, &[])
        .iter()
        .map(|&w| cols.row(tf, w))
        .collect::<Result<_>>()?;
    let scale = row_scale(&rows)?;
    let mut iterations = 0;
    loop {
        iterations += 1;
        let (t, q) = solve_lp(&rows, scale, mean_coef, spread)?;
        let realised = cols.realised(&q)?;
        let (maxima, points) = verify(tf, &realised, grid, t - 0.02 * t.abs());
        let top = *maxima.first().ok_or_else(|| Error::Accuracy {
            reason: "the verification found no maximum".to_string(),
        })?;
        let threshold = t + settings.tolerance * t.abs();
        let cuts: Vec<Vec<f64>> = maxima
            .iter()
            .filter(|m| m.value > threshold)
            .take(40)
            .map(|m| cols.row(tf, m.omega))
            .collect::<Result<_>>()?;
        let gap = (top.value - t) / t.abs();
        if cuts.is_empty() || gap <= settings.tolerance {
            let lp_rows = rows.len();
            return Ok(CuttingPlanes {
                t,
                q,
                realised,
                top,
                points,
                iterations,
                lp_rows,
            });
        }
        rows.extend(cuts);
        if iterations >= settings.max_iterations {
            return Err(Error::Accuracy {
                reason: format!(
                    "the cutting-plane loop did not converge in {iterations} LP solves: verified peak {} vs LP bound {t} (relative gap {gap:.3e} > tolerance {})",
                    top.value, settings.tolerance
                ),
            });
        }
    }
}

/// The atoms x_j (speed ratio) with q_j > 0 and their probabilities q_j.
fn support(atoms: &[f64], q: &[f64]) -> (Vec<f64>, Vec<f64>) {
    atoms
        .iter()
        .zip(q)
        .filter(|&(_, &p)| p > 0.0)
        .map(|(&x, &p)| (x, p))
        .unzip()
}

/// `fmin` or `fmax` when the peak omega (rad/s) lies at the first or last
/// point of the verification grid, else none.
fn peak_edge(omega: f64, grid: &[f64]) -> Option<&'static str> {
    if omega <= grid[0] {
        Some("fmin")
    } else {
        (omega >= grid[grid.len() - 1]).then_some("fmax")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physical::track::derive_track;

    /// The LP's bound is a lower bound of the verified peak (within the
    /// tolerance 1e-4), the policy keeps its mean, and the LP optimum over
    /// the atoms is no worse than any single candidate built from the same
    /// limits: the verified policy peak is at most the best feasible
    /// candidate's G_r plus the tolerance and the two methods' difference
    /// (verification grid against adaptive quadrature, 1e-3 relative).
    #[test]
    fn policy_is_no_worse_than_the_candidates() {
        let d = derive_track(
            include_str!("../../examples/track-60e1-physical.toml"),
            None,
            None,
        )
        .unwrap();
        let limits = PolicyLimits {
            min_ratio: 0.85,
            max_ratio: 1.15,
            max_std: Some(0.06),
            mean: MeanConstraint::MeanSpeed,
        };
        let p = optimal_track_policy(&d, &limits, &OptimizeSettings::default(), &Band::default())
            .unwrap();
        assert!(p.log_growth >= p.lp_log_growth * (1.0 - 1e-12));
        assert!(p.log_growth <= p.lp_log_growth * (1.0 + 1e-4) + 1e-18);
        assert!(
            (p.mean_speed_ratio - 1.0).abs() < 1e-9,
            "{}",
            p.mean_speed_ratio
        );
        assert!(p.std <= 0.06 * (1.0 + 1e-9));
        let best = p
            .comparisons
            .iter()
            .filter(|c| c.feasible)
            .map(|c| c.growth_rate)
            .fold(f64::INFINITY, f64::min);
        assert!(
            p.growth_rate <= best * (1.0 + 1e-3),
            "{} vs {best}",
            p.growth_rate
        );
        assert!(p.linear_limit.linear_limit_amplitude_m.unwrap() > 0.0);
        let robust = OptimizeSettings {
            robust: RobustRange {
                damping_scale: Some((0.5, 2.0)),
                frequency_scale: None,
            },
            ..OptimizeSettings::default()
        };
        let e = optimal_track_policy(&d, &limits, &robust, &Band::default()).unwrap_err();
        assert!(e.to_string().contains("no modes"), "{e}");
    }
}
