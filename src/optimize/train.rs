//! The speed policy of a train ([`TrainPolicyPass`], one more
//! implementation of [`super::PolicyPass`] and [`super::BandPolicyPass`]):
//! the policy is one of train speeds, its growth per train pass
//! (docs/model.md, "The pass of a train"); the verification grid resolves
//! the wheels' interference and is ranked by the train's fast scan.

use std::borrow::Cow;

use super::mixture::log_grid_with_seeds;
use super::pass::{BandPolicyPass, DistributionGrowth, PolicyPass, Resolution};
use super::{OptimizeSettings, PolicyLimits, SpeedMixture};
use crate::error::Result;
use crate::growth::limit::LinearLimit;
use crate::growth::receptance::Band;
use crate::growth::source::{GrowthRequest, ModelReport, PassModel};
use crate::growth::train::TrainPass;
use crate::pass::train::TrainTransfer;
use crate::physical::track::TrackDerivation;
use crate::physical::train::TrainDerivation;
use crate::speed::SpeedDistribution;

/// A train on a track prepared for a policy: its rail tabulated over every
/// wheel frequency the policy needs, the verification grid at the train's
/// step.
#[derive(Debug, Clone)]
pub struct TrainPolicyPass<'a> {
    pass: TrainPass<'a>,
    band: Band,
    grid: Vec<f64>,
}

impl<'a> TrainPolicyPass<'a> {
    /// The train `t` on the track of `d` prepared for a policy within
    /// `limits` under `settings` over the mean-speed band `band` (robust
    /// ranges refused, as on a track).
    pub fn new(
        d: &'a TrackDerivation,
        t: &'a TrainDerivation,
        limits: &PolicyLimits,
        settings: &OptimizeSettings,
        band: &Band,
    ) -> Result<Self> {
        super::track::check_inputs(limits, settings, band)?;
        let smear = 6.0 * settings.speed_precision;
        let widest = SpeedDistribution::Uniform {
            lower: (limits.min_ratio - smear).max(1e-3),
            upper: limits.max_ratio + smear,
        };
        let pass = TrainPass::new(d, t, band, &widest, &GrowthRequest::named("policy"))?;
        let tau = std::f64::consts::TAU;
        let step = pass.transfer().grid_step(tau * band.fmax_hz);
        let grid = log_grid_with_seeds(tau * band.fmin_hz, tau * band.fmax_hz, step.exp_m1(), &[]);
        Ok(TrainPolicyPass {
            pass,
            band: *band,
            grid,
        })
    }
}

impl PolicyPass for TrainPolicyPass<'_> {
    type Gain = TrainTransfer;
    fn gains(&self) -> &[TrainTransfer] {
        std::slice::from_ref(self.pass.transfer())
    }
    fn resolution(&self) -> Resolution {
        let step = self.pass.transfer().receptance_step();
        let tau = std::f64::consts::TAU;
        Resolution {
            atom_zeta: 8.0 * step,
            panel: 2.0 * step,
            relative_step: self
                .pass
                .transfer()
                .grid_step(tau * self.band.fmax_hz)
                .exp_m1(),
        }
    }
    fn band_hz(&self) -> (f64, f64) {
        (self.band.fmin_hz, self.band.fmax_hz)
    }
    /// A 5 % grid of the band.
    fn initial_frequencies(&self, _atoms: &[f64]) -> Vec<f64> {
        let tau = std::f64::consts::TAU;
        log_grid_with_seeds(tau * self.band.fmin_hz, tau * self.band.fmax_hz, 0.05, &[])
    }
    fn verification_grid(&self, _k: usize, _mixture: &SpeedMixture) -> Cow<'_, [f64]> {
        Cow::Borrowed(&self.grid)
    }
}

impl BandPolicyPass for TrainPolicyPass<'_> {
    fn mean_speed(&self) -> f64 {
        self.pass.transfer().mean_speed()
    }
    fn growth(&self, dist: &SpeedDistribution) -> Result<DistributionGrowth> {
        let g = self.pass.peak(dist)?;
        Ok(DistributionGrowth {
            growth_rate: g.growth_rate,
            log_gain_peak: g.log_gain_peak,
            peak_frequency_hz: g.peak_frequency_hz,
        })
    }
    fn linear_limit_over(&self, range: (f64, f64), omega: f64) -> Result<LinearLimit> {
        self.pass.linear_limit_over(range, omega)
    }
    fn model_report(&self) -> Option<ModelReport> {
        self.pass
            .model_report(&SpeedDistribution::Constant)
            .ok()
            .flatten()
    }
}
