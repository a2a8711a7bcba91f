//! The speed policy of a train ([`TrainPolicyPass`], one more
//! implementation of [`super::PolicyPass`] and [`super::BandPolicyPass`]):
//! the policy is one of train speeds, its growth per train pass
//! (docs/model.md, "The pass of a train"); the verification grid resolves
//! the wheels' interference and is ranked by the train's fast scan.

use std::borrow::Cow;

use super::pass::{BandPolicyPass, DistributionGrowth, PolicyPass, Resolution};
use super::track::BandGrid;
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
    band: BandGrid,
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
        let (lower, upper) = super::track::policy_ratio_range(limits, settings);
        let widest = SpeedDistribution::Uniform { lower, upper };
        let pass = TrainPass::new(d, t, band, &widest, &GrowthRequest::named("policy"))?;
        let step = pass
            .transfer()
            .grid_step(std::f64::consts::TAU * band.fmax_hz);
        Ok(TrainPolicyPass {
            pass,
            band: BandGrid::new(band, step),
        })
    }
}

impl PolicyPass for TrainPolicyPass<'_> {
    type Gain = TrainTransfer;
    fn gains(&self) -> &[TrainTransfer] {
        std::slice::from_ref(self.pass.transfer())
    }
    fn resolution(&self) -> Resolution {
        self.band.resolution(self.pass.transfer().receptance_step())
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
