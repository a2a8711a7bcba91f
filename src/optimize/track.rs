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
//!
//! The track is one implementation of the trait the loop is written
//! against ([`TrackPolicyPass`] of [`super::PolicyPass`]); its document,
//! [`policy_on_band`], is written against [`super::BandPolicyPass`], so a
//! new kind of dynamics without modes (a train of wheels coupled through
//! the rail) gets the same document by implementing the two traits.

use serde::Serialize;

use std::borrow::Cow;

use super::mixture::log_grid_with_seeds;
use super::{
    BandPolicyPass, DistributionGrowth, MeanConstraint, OptimizeSettings, PolicyLimits, PolicyPass,
    Resolution, RobustRange, SpeedMixture, candidates, check_settings,
};
use crate::error::{Error, Result};
use crate::growth::grind_interval_factor;
use crate::growth::limit::{
    LinearLimit, LinearLimitKeys, central_range, linear_limit_on_track_over,
};
use crate::growth::receptance::{Band, growth_rate_on};
use crate::growth::source::ModelReport;
use crate::growth::track_report::TrackModelReport;
use crate::pass::ReceptanceTransfer;
use crate::pass::receptance::Tabulation;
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
    /// What the analysis used (a track's summary, [`TrackModelReport`]; a
    /// fitted model's form and band; absent for the mode form).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub model: Option<ModelReport>,
}

/// A track's pass transfer on receptances prepared for one optimisation
/// (module documentation): its rail receptance tabulated over every wheel
/// frequency x f the policy needs (the band widened by the atoms' smearing,
/// 6 speed precisions), the receptance's step s
/// ([`ReceptanceTransfer::grid_step`]) setting the atoms (spacing 4 s), the
/// panels (2 s min_ratio) and the verification grid (uniform in ln w at
/// step s over the band).
#[derive(Debug, Clone)]
pub struct TrackPolicyPass<'a> {
    derivation: &'a TrackDerivation,
    tf: ReceptanceTransfer,
    table: Option<Tabulation>,
    band: BandGrid,
}

/// The band of a policy on receptances (the track's, a train's, a
/// traffic's) and its verification grid, uniform in ln w at the step
/// `step` over the band: the part of [`PolicyPass`] they share.
#[derive(Debug, Clone)]
pub(crate) struct BandGrid {
    band: Band,
    step: f64,
    grid: Vec<f64>,
}

impl BandGrid {
    /// `band` with its grid at `step` in ln w.
    pub(crate) fn new(band: &Band, step: f64) -> BandGrid {
        let tau = std::f64::consts::TAU;
        let grid = log_grid_with_seeds(tau * band.fmin_hz, tau * band.fmax_hz, step.exp_m1(), &[]);
        BandGrid {
            band: *band,
            step,
            grid,
        }
    }
    /// The band.
    pub(crate) fn band(&self) -> &Band {
        &self.band
    }
    /// The scales of ln|A| of a receptance of step `atom_step` in ln w:
    /// atoms 8 steps wide, panels 2, the verification grid's own step.
    pub(crate) fn resolution(&self, atom_step: f64) -> Resolution {
        Resolution {
            atom_zeta: 8.0 * atom_step,
            panel: 2.0 * atom_step,
            relative_step: self.step.exp_m1(),
        }
    }
    /// [`PolicyPass::band_hz`].
    pub(crate) fn band_hz(&self) -> (f64, f64) {
        (self.band.fmin_hz, self.band.fmax_hz)
    }
    /// [`PolicyPass::initial_frequencies`]: a 5 % grid of the band.
    pub(crate) fn initial_frequencies(&self) -> Vec<f64> {
        let tau = std::f64::consts::TAU;
        log_grid_with_seeds(tau * self.band.fmin_hz, tau * self.band.fmax_hz, 0.05, &[])
    }
    /// [`PolicyPass::verification_grid`]: the grid.
    pub(crate) fn verification_grid(&self) -> Cow<'_, [f64]> {
        Cow::Borrowed(&self.grid)
    }
}

impl<'a> TrackPolicyPass<'a> {
    /// The track of `d` prepared for a policy within `limits` under
    /// `settings` over the mean-speed band `band` (the limits, settings and
    /// band checked; robust ranges refused; `settings.band_hz` ignored).
    pub fn new(
        d: &'a TrackDerivation,
        limits: &PolicyLimits,
        settings: &OptimizeSettings,
        band: &Band,
    ) -> Result<Self> {
        check_inputs(limits, settings, band)?;
        let (lo, hi) = policy_ratio_range(limits, settings);
        let mut tf = d.transfer.clone();
        let step = tf.grid_step();
        let table = tf.tabulate(band.fmin_hz * lo, band.fmax_hz * hi, step)?;
        Ok(TrackPolicyPass {
            derivation: d,
            tf,
            table,
            band: BandGrid::new(band, step),
        })
    }
}

impl PolicyPass for TrackPolicyPass<'_> {
    type Gain = ReceptanceTransfer;
    fn gains(&self) -> &[ReceptanceTransfer] {
        std::slice::from_ref(&self.tf)
    }
    fn resolution(&self) -> Resolution {
        self.band.resolution(self.band.step)
    }
    fn band_hz(&self) -> (f64, f64) {
        self.band.band_hz()
    }
    /// A 5 % grid of the band.
    fn initial_frequencies(&self, _atoms: &[f64]) -> Vec<f64> {
        self.band.initial_frequencies()
    }
    fn verification_grid(&self, _k: usize, _mixture: &SpeedMixture) -> Cow<'_, [f64]> {
        self.band.verification_grid()
    }
}

impl BandPolicyPass for TrackPolicyPass<'_> {
    fn mean_speed(&self) -> f64 {
        self.tf.mean_speed()
    }
    fn growth(&self, dist: &SpeedDistribution) -> Result<DistributionGrowth> {
        let tf = &self.tf;
        let g = growth_rate_on(tf, tf.mean_speed(), dist, self.band.band(), self.band.step)?;
        Ok(DistributionGrowth {
            growth_rate: g.growth_rate,
            log_gain_peak: g.log_gain_peak,
            peak_frequency_hz: g.peak_frequency_hz,
        })
    }
    fn linear_limit_over(&self, range: (f64, f64), omega: f64) -> Result<LinearLimit> {
        let load = self.derivation.contact.load;
        linear_limit_on_track_over(&self.tf, load, range, omega, self.band.step)
    }
    fn model_report(&self) -> Option<ModelReport> {
        let r = TrackModelReport::of(
            self.derivation,
            &self.tf,
            self.table.as_ref(),
            self.band.band(),
        );
        Some(ModelReport::Track(Box::new(r)))
    }
}

/// The conventional candidates of `limits` (on the panels of `pass`'s
/// resolution), their G_r by the adaptive growth analysis, beside the
/// policy's peak ln g `policy_log_growth`.
fn compare<P: BandPolicyPass + ?Sized>(
    pass: &P,
    limits: &PolicyLimits,
    policy_log_growth: f64,
) -> Result<Vec<TrackComparison>> {
    candidates(limits, pass.resolution().panel * limits.min_ratio)?
        .into_iter()
        .map(|c| {
            let g = pass.growth(&c.as_driven())?;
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

/// The widest speed ratios a policy within `limits` drives: the limits
/// widened by six speed precisions (the reach of a smeared atom), the
/// lower at least 1e-3.
pub(crate) fn policy_ratio_range(limits: &PolicyLimits, settings: &OptimizeSettings) -> (f64, f64) {
    let smear = 6.0 * settings.speed_precision;
    (
        (limits.min_ratio - smear).max(1e-3),
        limits.max_ratio + smear,
    )
}

/// The speed ratios a policy on the track `d` needs receptances at: the
/// range a policy drives (the limits widened by
/// six speed precisions), and the support of every conventional
/// candidate it is compared with ([`super::candidates`], on panels of
/// twice the transfer's grid step times `min_ratio`; the normal's reaches
/// furthest). The candidates' refusal names the fields of the limits.
pub fn policy_support(
    d: &TrackDerivation,
    limits: &PolicyLimits,
    settings: &OptimizeSettings,
) -> Result<(f64, f64)> {
    let lp = policy_ratio_range(limits, settings);
    let panel = 2.0 * d.transfer.grid_step() * limits.min_ratio;
    let dists: Vec<SpeedDistribution> = super::candidates(limits, panel)?
        .iter()
        .map(|c| c.as_driven())
        .collect();
    let (lo, hi) = crate::growth::track_report::support_of(&dists);
    Ok((lp.0.min(lo), lp.1.max(hi)))
}

/// The limits, the settings and the band checked; robust ranges refused.
pub(crate) fn check_inputs(
    limits: &PolicyLimits,
    settings: &OptimizeSettings,
    band: &Band,
) -> Result<()> {
    limits.validate()?;
    check_settings(settings)?;
    band.validate()?;
    if settings.robust != RobustRange::default() {
        return Err(Error::refused(crate::message![
            super::assess::fields::ROBUST_DAMPING,
            ", ",
            super::assess::fields::ROBUST_FREQUENCY,
            " = given: robust ranges scale a modal model's damping ratios and mode frequencies; a track has no modes (vary its loss factors in the [track] table instead)"
        ]));
    }
    Ok(())
}

/// The best speed policy within `limits` on the track model `d` over the
/// mean-speed band `band` (module documentation), with the conventional
/// candidates beside it: [`policy_on_band`] on a [`TrackPolicyPass`].
/// `settings.band_hz` is ignored (the band is `band`); robust ranges are
/// refused.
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
/// let d = derive_track(include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/track-60e1-physical.toml")), None, None)?;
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
    let pass = TrackPolicyPass::new(d, limits, settings, band)?;
    policy_on_band(&pass, limits, settings, &mut |_, _| {})
}

/// The band document of the best speed policy within `limits` on `pass`
/// ([`super::cutting_planes`]), for any dynamics ([`BandPolicyPass`]): the
/// verified policy, the growth at constant speed and of the conventional
/// candidates by the adaptive growth analysis, the linear limit at the peak
/// over the realised policy's central 99 %, and the `model` of `pass`.
/// `progress` is told `(solve, relative gap)` after every LP solve.
pub fn policy_on_band<P: BandPolicyPass + ?Sized>(
    pass: &P,
    limits: &PolicyLimits,
    settings: &OptimizeSettings,
    progress: &mut dyn FnMut(usize, f64),
) -> Result<TrackPolicyReport> {
    let o = super::cutting_planes(pass, limits, settings, progress)?;
    let (top, realised) = (o.top, &o.realised);
    let v = pass.mean_speed();
    let baseline = pass.growth(&SpeedDistribution::Constant)?;
    let comparisons = compare(pass, limits, top.value)?;
    let (speed_ratio, probability) = o.support();
    let edge = peak_edge(top.omega, &pass.verification_grid(o.peak_model, realised));
    let f = top.omega / std::f64::consts::TAU;
    let range = central_range(&realised.ratios, &realised.weights);
    let limit = pass.linear_limit_over(range, top.omega);
    Ok(TrackPolicyReport {
        speed_ratio,
        probability,
        mean_speed_ratio: realised.mean(),
        std: realised.std(),
        growth_rate: top.value.exp_m1(),
        log_growth: top.value,
        lp_log_growth: o.lp_log_growth,
        peak_frequency_hz: f,
        peak_wavelength_m: v / f,
        peak_at_edge: edge,
        baseline_growth_rate: baseline.growth_rate,
        grind_interval_factor: grind_interval_factor(baseline.log_gain_peak, top.value).factor,
        iterations: o.iterations,
        lp_rows: o.lp_rows,
        atoms: o.atoms.len(),
        verified_grid_points: o.grid_points,
        relative_step: pass.resolution().relative_step,
        min_ratio: limits.min_ratio,
        max_ratio: limits.max_ratio,
        max_std: limits.max_std,
        mean_constraint: match limits.mean {
            MeanConstraint::MeanSpeed => "mean_speed",
            MeanConstraint::RunningTime => "running_time",
        },
        speed_precision: settings.speed_precision,
        comparisons,
        linear_limit: LinearLimitKeys::of(limit),
        model: pass.model_report(),
    })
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
