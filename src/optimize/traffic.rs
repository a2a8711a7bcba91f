//! A traffic of several train types on one track (`[[traffic]]` in the
//! site TOML; docs/model.md, "Traffic of several train types"): the growth
//! of a mix pass, and its speed policy ([`TrafficPolicyPass`], one more
//! implementation of [`super::PolicyPass`] and [`super::BandPolicyPass`]).
//!
//! Type i runs `n_i` passes a day at its own mean speed V_i; at a
//! reference speed V_ref a wavenumber k is the angular frequency
//! w = k V_ref, and type i meets it at w V_i / V_ref. With w_i = n_i / N
//! (N = sum n_i) the growth of one mix pass under a common speed ratio a
//! (every type at a V_i), each type's own ratios a_ij (weights p_ij) about
//! it, is
//!
//! ```text
//! ln g_mix(w, a) = sum_i w_i sum_j p_ij ln|A_i(i w V_i / V_ref; a a_ij)|
//! ```
//!
//! and the growth per day is N ln g_mix. The policy's objective is the
//! same with every type's own spread the atom a_ij = 1; the observed
//! traffic is a = 1 with each type's observed ratios as its spread.

use std::borrow::Cow;

use super::pass::{BandPolicyPass, DistributionGrowth, PolicyPass, Resolution};
use super::track::BandGrid;
use super::{OptimizeSettings, PolicyLimits, SpeedMixture};
use crate::error::{Error, Result};
use crate::growth::limit::{LinearLimit, central_range};
use crate::growth::receptance::{
    Band, BandGrowth, LogGain, expected_log_gain_on, growth_rate_on, require_decided,
};
use crate::growth::source::ModelReport;
use crate::growth::train::train_linear_limit_of;
use crate::pass::train::TrainTransfer;
use crate::physical::hertz::HertzContact;
use crate::speed::SpeedDistribution;

/// One train type of a traffic: its pass transfer at its own mean speed,
/// its share of the passes, and its own speed ratios about the common one.
#[derive(Debug, Clone)]
pub struct TrafficMember {
    /// Its label.
    pub name: String,
    /// The train's pass on the track at the type's mean speed V_i.
    pub transfer: TrainTransfer,
    /// Each wheel's Hertz contact (its load P0,j and k_c,j), front first.
    pub contacts: Vec<HertzContact>,
    /// V_i / V_ref.
    pub scale: f64,
    /// w_i = n_i / N, the type's share of the passes.
    pub weight: f64,
    /// The type's speed ratios about the common ratio (the atom 1 for the
    /// policy, the observed ratios for the observed traffic).
    pub spread: SpeedMixture,
    /// The largest relative error of the transfer's rail table (0 where
    /// not tabulated).
    pub table_error: f64,
}

impl TrafficMember {
    /// The type `name` with transfer `transfer` (at V_i) and contacts,
    /// `scale` V_i / V_ref and `weight` w_i, its spread the atom 1, not
    /// tabulated.
    pub fn new(
        name: &str,
        transfer: TrainTransfer,
        contacts: Vec<HertzContact>,
        scale: f64,
        weight: f64,
    ) -> Self {
        TrafficMember {
            name: name.to_string(),
            transfer,
            contacts,
            scale,
            weight,
            spread: SpeedMixture::atom(1.0),
            table_error: 0.0,
        }
    }

    /// The member with its rail tabulated over every wheel frequency the
    /// mean-speed (V_ref) band `band` needs under common ratios as wide as
    /// `widest` and the member's spread, at the receptance's step.
    pub fn tabulated(mut self, band: &Band, widest: &SpeedDistribution) -> Result<Self> {
        let (lo, hi) = band.wheel_band(widest);
        let (slo, shi) = self.spread.range();
        let step = self.transfer.receptance_step();
        let t = self
            .transfer
            .tabulate(lo * self.scale * slo, hi * self.scale * shi, step)?;
        self.table_error = t.interpolation_error;
        Ok(self)
    }
}

/// The pass of a mix of train types (module documentation): ln g_mix.
#[derive(Debug, Clone)]
pub struct TrafficTransfer {
    members: Vec<TrafficMember>,
    mean_speed: f64,
}

impl TrafficTransfer {
    /// The mix of `members` at the reference speed `mean_speed` (m/s):
    /// at least one member, each scale > 0, weights > 0 summing to 1
    /// within 1e-9.
    pub fn new(members: Vec<TrafficMember>, mean_speed: f64) -> Result<Self> {
        crate::error::require_positive("mean_speed", mean_speed)?;
        if members.is_empty() {
            return Err(Error::invalid("traffic", 0, "at least one train type"));
        }
        for (i, m) in members.iter().enumerate() {
            for (what, v) in [("scale", m.scale), ("weight", m.weight)] {
                if !(v.is_finite() && v > 0.0) {
                    return Err(Error::invalid(
                        format!("traffic[{i}].{what}"),
                        v,
                        "must be a finite number > 0",
                    ));
                }
            }
        }
        let total: f64 = members.iter().map(|m| m.weight).sum();
        if (total - 1.0).abs() > 1e-9 {
            return Err(Error::invalid(
                "traffic weights",
                total,
                "the shares of the passes must sum to 1",
            ));
        }
        Ok(TrafficTransfer {
            members,
            mean_speed,
        })
    }

    /// The types, in the order given.
    pub fn members(&self) -> &[TrafficMember] {
        &self.members
    }

    /// V_ref, m/s.
    pub fn mean_speed(&self) -> f64 {
        self.mean_speed
    }

    /// The finest receptance step of the types (ln f).
    pub fn receptance_step(&self) -> f64 {
        self.members
            .iter()
            .map(|m| m.transfer.receptance_step())
            .fold(f64::INFINITY, f64::min)
    }

    /// The grid step in ln w that resolves every type's receptances and
    /// wheel phases up to `omega_max` (rad/s at V_ref): the smallest of
    /// [`TrainTransfer::grid_step`] at each type's own frequency.
    pub fn grid_step(&self, omega_max: f64) -> f64 {
        self.members
            .iter()
            .map(|m| m.transfer.grid_step(omega_max * m.scale))
            .fold(f64::INFINITY, f64::min)
    }

    /// The contribution of type `i` to ln g_mix at (`omega`, `a`), Np per
    /// mix pass: w_i sum_j p_ij ln|A_i(i omega V_i / V_ref; a a_ij)|.
    pub fn member_log_gain(&self, i: usize, omega: f64, speed_ratio: f64) -> f64 {
        let m = &self.members[i];
        let w = omega * m.scale;
        let s = &m.spread;
        let sum: f64 = (s.ratios.iter().zip(&s.weights))
            .map(|(&x, &p)| p * m.transfer.log_gain(w, speed_ratio * x))
            .sum();
        m.weight * sum
    }

    /// The bound on ln g_mix's error that the rail tables leave at
    /// (`omega`, `a`): sum_i w_i sum_j p_ij of
    /// [`TrainTransfer::table_error`].
    pub fn table_error(&self, omega: f64, speed_ratio: f64) -> f64 {
        self.members
            .iter()
            .filter(|m| m.table_error > 0.0)
            .map(|m| {
                let s = &m.spread;
                let e: f64 = (s.ratios.iter().zip(&s.weights))
                    .map(|(&x, &p)| {
                        let w = omega * m.scale;
                        p * m.transfer.table_error(w, speed_ratio * x, m.table_error)
                    })
                    .sum();
                m.weight * e
            })
            .sum()
    }

    /// The linear limit of the mix over common speed ratios `range` at
    /// `omega` (rad/s at V_ref): the smallest over the types of their
    /// trains' limits ([`train_linear_limit_of`], each type over `range`
    /// times the central 99 % of its spread, at its own frequency), and the
    /// index of the type that sets it. The limit's `angular_frequency` is
    /// `omega`.
    pub fn linear_limit(&self, range: (f64, f64), omega: f64) -> Result<(LinearLimit, usize)> {
        let mut best: Option<(LinearLimit, usize)> = None;
        for (i, m) in self.members.iter().enumerate() {
            let (lo, hi) = central_range(&m.spread.ratios, &m.spread.weights);
            let r = (range.0 * lo, range.1 * hi);
            let l = train_linear_limit_of(&m.transfer, &m.contacts, r, omega * m.scale)?;
            let z = l.amplitude_m.unwrap_or(f64::INFINITY);
            if best
                .as_ref()
                .is_none_or(|(b, _)| z < b.amplitude_m.unwrap_or(f64::INFINITY))
            {
                best = Some((l, i));
            }
        }
        let (mut l, i) = best.ok_or_else(|| Error::invalid("traffic", 0, "no train type"))?;
        l.angular_frequency = omega;
        Ok((l, i))
    }
}

impl LogGain for TrafficTransfer {
    /// ln g_mix(omega, a) (module documentation), summed in type order.
    fn log_gain(&self, omega: f64, speed_ratio: f64) -> f64 {
        (0..self.members.len())
            .map(|i| self.member_log_gain(i, omega, speed_ratio))
            .sum()
    }
    fn wear_gain(&self) -> f64 {
        self.members
            .iter()
            .map(|m| m.transfer.wear_gain())
            .fold(0.0, f64::max)
    }
    fn wavelength_step(&self, omega_max: f64) -> Option<f64> {
        Some(self.grid_step(omega_max))
    }
    /// Each type's own fast scan ([`TrainTransfer::fast_scan`]) on the grid
    /// moved to its frequencies (ln w + ln(V_i / V_ref)) with the nodes
    /// times its spread, weighted by w_i and summed, values and bounds.
    fn fast_scan(
        &self,
        nodes: &[(f64, f64)],
        grid: &[f64],
        smooth_step: f64,
    ) -> Option<Result<Vec<(f64, f64)>>> {
        if grid.is_empty() {
            return Some(Ok(Vec::new()));
        }
        let mut total = vec![(0.0, 0.0); grid.len()];
        for m in &self.members {
            let s = &m.spread;
            let own: Vec<(f64, f64)> = nodes
                .iter()
                .flat_map(|&(a, q)| {
                    (s.ratios.iter().zip(&s.weights)).map(move |(&x, &p)| (a * x, q * p))
                })
                .collect();
            let shifted: Vec<f64> = grid.iter().map(|nu| nu + m.scale.ln()).collect();
            let values = match m.transfer.fast_scan(&own, &shifted, smooth_step) {
                Ok(v) => v,
                Err(e) => return Some(Err(e)),
            };
            if values.len() != grid.len() {
                return Some(Err(Error::Accuracy {
                    reason: format!(
                        "the fast scan of train type {} gave {} values on a grid of {}",
                        m.name,
                        values.len(),
                        grid.len()
                    ),
                }));
            }
            for (t, (v, b)) in total.iter_mut().zip(values) {
                t.0 += m.weight * v;
                t.1 += m.weight * b;
            }
        }
        Some(Ok(total))
    }
}

/// The rail tables' share of the error of ln g_mix, to be averaged over
/// the common speed ratios.
struct TableTerm<'a>(&'a TrafficTransfer);

impl LogGain for TableTerm<'_> {
    fn log_gain(&self, omega: f64, speed_ratio: f64) -> f64 {
        self.0.table_error(omega, speed_ratio)
    }
    fn wear_gain(&self) -> f64 {
        self.0.wear_gain()
    }
}

/// The peak of E_a[ln g_mix(w, a)] over `band` (Hz at V_ref) under the
/// common distribution `dist` by the adaptive growth analysis
/// ([`growth_rate_on`] at the types' finest receptance step), its error
/// bound with the rail tables' share at the peak added; refused where the
/// sign of ln g is not decided.
pub fn traffic_peak(
    tf: &TrafficTransfer,
    dist: &SpeedDistribution,
    band: &Band,
) -> Result<BandGrowth> {
    let mut g = growth_rate_on(tf, tf.mean_speed(), dist, band, tf.receptance_step())?;
    let omega = std::f64::consts::TAU * g.peak_frequency_hz;
    let e = expected_log_gain_on(&TableTerm(tf), dist, omega, true)?.value;
    g.error_estimate += if e.is_finite() { e.abs() } else { f64::NAN };
    require_decided(g.log_gain_peak, g.error_estimate, g.peak_frequency_hz)?;
    Ok(g)
}

/// A traffic prepared for a policy of common speed ratios: every type's
/// rail tabulated over the wheel frequencies the policy needs, the
/// verification grid at the finest step of the types.
#[derive(Debug, Clone)]
pub struct TrafficPolicyPass {
    gain: TrafficTransfer,
    band: BandGrid,
}

impl TrafficPolicyPass {
    /// The types `members` (their spreads set to the atom 1: the policy is
    /// of common ratios) at reference speed `mean_speed` prepared for a
    /// policy within `limits` under `settings` over the mean-speed band
    /// `band` (robust ranges refused, as on a track).
    pub fn new(
        members: Vec<TrafficMember>,
        mean_speed: f64,
        limits: &PolicyLimits,
        settings: &OptimizeSettings,
        band: &Band,
    ) -> Result<Self> {
        super::track::check_inputs(limits, settings, band)?;
        let (lower, upper) = super::track::policy_ratio_range(limits, settings);
        let widest = SpeedDistribution::Uniform { lower, upper };
        let members = members
            .into_iter()
            .map(|m| {
                TrafficMember {
                    spread: SpeedMixture::atom(1.0),
                    ..m
                }
                .tabulated(band, &widest)
            })
            .collect::<Result<Vec<_>>>()?;
        let gain = TrafficTransfer::new(members, mean_speed)?;
        let step = gain.grid_step(std::f64::consts::TAU * band.fmax_hz);
        Ok(TrafficPolicyPass {
            gain,
            band: BandGrid::new(band, step),
        })
    }

    /// The mix the policy holds on.
    pub fn transfer(&self) -> &TrafficTransfer {
        &self.gain
    }
}

impl PolicyPass for TrafficPolicyPass {
    type Gain = TrafficTransfer;
    fn gains(&self) -> &[TrafficTransfer] {
        std::slice::from_ref(&self.gain)
    }
    fn resolution(&self) -> Resolution {
        self.band.resolution(self.gain.receptance_step())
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

impl BandPolicyPass for TrafficPolicyPass {
    fn mean_speed(&self) -> f64 {
        self.gain.mean_speed()
    }
    fn growth(&self, dist: &SpeedDistribution) -> Result<DistributionGrowth> {
        let g = traffic_peak(&self.gain, dist, self.band.band())?;
        Ok(DistributionGrowth {
            growth_rate: g.growth_rate,
            log_gain_peak: g.log_gain_peak,
            peak_frequency_hz: g.peak_frequency_hz,
        })
    }
    fn linear_limit_over(&self, range: (f64, f64), omega: f64) -> Result<LinearLimit> {
        Ok(self.gain.linear_limit(range, omega)?.0)
    }
    /// None: the types' trains are reported by the site (`traffic`).
    fn model_report(&self) -> Option<ModelReport> {
        None
    }
}
