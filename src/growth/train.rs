//! The growth analyses of a train ([`TrainPass`], one more implementation
//! of [`PassModel`]): the pass of N wheels coupled through the rail, at one
//! speed per train (docs/model.md, "The pass of a train"). G_r is per train
//! pass; the speed distribution is of trains.
//!
//! The search is that of one wheel on a track ([`growth_rate_on`]) with a
//! finer grid: the interference of the wheels, e^{-i k (s_j - s_l)}, is
//! fixed by the wavelength, so a spread of speeds does not smooth it
//! ([`LogGain::wavelength_step`]).

use super::limit::{LinearLimit, max_over_ratios, speed_range};
use super::receptance::{
    Band, LogGain, expected_log_gain_on, growth_rate_on, require_decided, speed_support,
};
use super::source::{GrowthRequest, ModelReport, PassModel, Peak, require_track_options};
use super::track_report::{TrackModelReport, TrainModelReport, TrainReport};
use crate::error::{Error, Result};
use crate::pass::train::{TrainTabulation, TrainTransfer};
use crate::physical::hertz::HertzContact;
use crate::physical::track::TrackDerivation;
use crate::physical::train::TrainDerivation;
use crate::speed::SpeedDistribution;

impl LogGain for TrainTransfer {
    fn log_gain(&self, omega: f64, speed_ratio: f64) -> f64 {
        TrainTransfer::log_gain(self, omega, speed_ratio)
    }
    fn wear_gain(&self) -> f64 {
        TrainTransfer::wear_gain(self)
    }
    fn wavelength_step(&self, omega_max: f64) -> Option<f64> {
        Some(self.grid_step(omega_max))
    }
    fn fast_scan(
        &self,
        nodes: &[(f64, f64)],
        grid: &[f64],
        smooth_step: f64,
    ) -> Option<Result<Vec<(f64, f64)>>> {
        Some(TrainTransfer::fast_scan(self, nodes, grid, smooth_step))
    }
    fn fast_scan_top(
        &self,
        nodes: &[(f64, f64)],
        grid: &[f64],
        smooth_step: f64,
    ) -> Option<Result<Option<(usize, f64)>>> {
        Some(TrainTransfer::fast_scan_top(self, nodes, grid, smooth_step))
    }
    /// Under a normal spread the coarse speed average by the convolution
    /// on the rail table's grid ([`TrainTransfer::fast_scan_top_spread`]).
    fn fast_scan_top_on(
        &self,
        dist: &SpeedDistribution,
        nodes: &[(f64, f64)],
        grid: &[f64],
        smooth_step: f64,
    ) -> Option<Result<Option<(usize, f64)>>> {
        Some(match dist {
            SpeedDistribution::Normal { std } => {
                let range = speed_support(dist);
                self.fast_scan_top_spread(*std, range, nodes, grid, smooth_step)
            }
            _ => TrainTransfer::fast_scan_top(self, nodes, grid, smooth_step),
        })
    }
}

/// The share of the error the rail table leaves in ln|A_train|
/// ([`TrainTransfer::table_error`]), to be averaged over the speeds.
struct TableError<'a> {
    tf: &'a TrainTransfer,
    eps: f64,
}

impl LogGain for TableError<'_> {
    fn log_gain(&self, omega: f64, speed_ratio: f64) -> f64 {
        self.tf.table_error(omega, speed_ratio, self.eps)
    }
    fn wear_gain(&self) -> f64 {
        self.tf.wear_gain()
    }
}

/// A train on a track searched over a band, its rail receptances tabulated
/// once for the widest distribution of the analysis.
#[derive(Debug, Clone)]
pub struct TrainPass<'a> {
    track: &'a TrackDerivation,
    train: &'a TrainDerivation,
    transfer: TrainTransfer,
    table: TrainTabulation,
    band: Band,
}

impl<'a> TrainPass<'a> {
    /// The train `t` on the track of `d` searched over `band` (mean-speed
    /// Hz) under distributions no wider than `widest`; the modal options of
    /// `request` must be the defaults.
    ///
    /// # Example
    /// A two-axle bogie (2.5 m) on the example track at constant speed:
    /// the growth per train pass and per wheel.
    /// ```
    /// use corrugation::growth::receptance::Band;
    /// use corrugation::growth::report::{GrowthRequest, report_growth};
    /// use corrugation::growth::train::TrainPass;
    /// use corrugation::physical::{track::derive_track, train::derive_train};
    /// use corrugation::speed::SpeedDistribution;
    /// use corrugation::train::Train;
    /// let d = derive_track(include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/track-60e1-physical.toml")), None, None)?;
    /// let t = derive_train(&d, &Train::at_offsets(&[0.0, 2.5])?)?;
    /// let dist = SpeedDistribution::Constant;
    /// let band = Band { fmin_hz: 100.0, fmax_hz: 1500.0 };
    /// let request = GrowthRequest::named("constant");
    /// let r = report_growth(&TrainPass::new(&d, &t, &band, &dist, &request)?, &dist, &request)?;
    /// assert_eq!(r.wheels, 2);
    /// assert!((r.growth_rate_per_wheel - (r.log_gain_peak / 2.0).exp_m1()).abs() < 1e-20);
    /// # Ok::<(), corrugation::Error>(())
    /// ```
    pub fn new(
        d: &'a TrackDerivation,
        t: &'a TrainDerivation,
        band: &Band,
        widest: &SpeedDistribution,
        request: &GrowthRequest,
    ) -> Result<Self> {
        require_track_options(request)?;
        band.validate()?;
        let mut transfer = t.transfer.clone();
        let (lo, hi) = band.wheel_band(widest);
        let step = transfer.receptance_step();
        let table = transfer.tabulate(lo, hi, step)?;
        Ok(TrainPass {
            track: d,
            train: t,
            transfer,
            table,
            band: *band,
        })
    }

    /// The tabulated transfer the analysis evaluates.
    pub fn transfer(&self) -> &TrainTransfer {
        &self.transfer
    }

    /// The linear limit of the train over the speed ratios `range` at
    /// `omega` (rad/s at mean speed): the smallest over its wheels.
    pub fn linear_limit_over(&self, range: (f64, f64), omega: f64) -> Result<LinearLimit> {
        train_linear_limit(self, range, omega)
    }
}

impl PassModel for TrainPass<'_> {
    fn mean_speed(&self) -> f64 {
        self.transfer.mean_speed()
    }
    fn wear_acceleration(&self) -> f64 {
        self.track.wear_acceleration
    }
    fn check(&self, dist: &SpeedDistribution) -> Result<()> {
        dist.validate()
    }
    fn peak(&self, dist: &SpeedDistribution) -> Result<Peak> {
        let tf = &self.transfer;
        let mut g = growth_rate_on(tf, tf.mean_speed(), dist, &self.band, tf.receptance_step())?;
        let term = TableError {
            tf,
            eps: self.table.interpolation_error,
        };
        let omega = std::f64::consts::TAU * g.peak_frequency_hz;
        let e = expected_log_gain_on(&term, dist, omega, true)?.value;
        g.error_estimate += if e.is_finite() { e.abs() } else { f64::NAN };
        require_decided(g.log_gain_peak, g.error_estimate, g.peak_frequency_hz)?;
        Ok(Peak::of_band(g, self.wear_acceleration()))
    }
    fn linear_limit(&self, dist: &SpeedDistribution, omega: f64) -> Result<LinearLimit> {
        train_linear_limit(self, speed_range(dist)?, omega)
    }
    fn model_report(&self, _widest: &SpeedDistribution) -> Result<Option<ModelReport>> {
        let mut track = TrackModelReport::of(self.track, &self.track.transfer, None, &self.band);
        track.receptance_table_points = Some(self.table.points);
        track.receptance_interpolation_error = Some(self.table.interpolation_error);
        track.mean_speed = self.transfer.mean_speed();
        let train = train_report(self.train, &self.transfer, &self.band);
        Ok(Some(ModelReport::Train(Box::new(TrainModelReport {
            track,
            train,
        }))))
    }
    fn wheels(&self) -> usize {
        self.transfer.wheels().len()
    }
}

/// The linear limit of a train (docs/model.md, "The pass of a train"):
/// [`train_linear_limit_of`] its transfer and contacts.
fn train_linear_limit(pass: &TrainPass, range: (f64, f64), omega: f64) -> Result<LinearLimit> {
    train_linear_limit_of(&pass.transfer, &pass.train.contacts, range, omega)
}

/// The linear limit of the train of `tf` with each wheel's Hertz contact
/// `contacts` (front first): for each wheel Z_j = min_a P0_j / (k_c,j
/// |p_j / k_c,j|) over the speed ratios `range` at `omega` (rad/s at mean
/// speed); the smallest over the wheels, with that wheel's gain and speed.
pub fn train_linear_limit_of(
    tf: &TrainTransfer,
    contacts: &[HertzContact],
    range: (f64, f64),
    omega: f64,
) -> Result<LinearLimit> {
    if contacts.len() != tf.wheels().len() {
        return Err(Error::invalid(
            "contacts",
            contacts.len(),
            format!(
                "need one contact per wheel of the train ({})",
                tf.wheels().len()
            ),
        ));
    }
    let step = tf.receptance_step();
    let mut best: Option<(f64, f64, f64)> = None;
    for (j, c) in contacts.iter().enumerate() {
        let (a, gain) = max_over_ratios(|a| tf.compression_gains(omega, a)[j], range, step, &[]);
        if !(gain.is_finite() && gain > 0.0) {
            return Err(Error::Accuracy {
                reason: format!(
                    "wheel {}: the contact compression per unit amplitude {gain} at {:.6} Hz is \
                     not a finite positive number",
                    j + 1,
                    omega / std::f64::consts::TAU
                ),
            });
        }
        let z = c.load / (c.contact_stiffness * gain);
        if best.is_none_or(|(bz, _, _)| z < bz) {
            best = Some((z, gain, a));
        }
    }
    let Some((z, gain, a)) = best else {
        return Err(Error::invalid(
            "contacts",
            0,
            "a train has at least one wheel",
        ));
    };
    Ok(LinearLimit {
        amplitude_m: Some(z),
        reason: None,
        compression_gain: gain,
        speed_ratio: a,
        speed_range: range,
        angular_frequency: omega,
    })
}

/// The `model.train` of a document on the train `t` analysed with the
/// transfer `tf` over `band`.
pub fn train_report(t: &TrainDerivation, tf: &TrainTransfer, band: &Band) -> TrainReport {
    TrainReport {
        contact_stiffness: tf.wheels().iter().map(|w| w.contact_stiffness).collect(),
        contact_semi_axis_m: t.contacts.iter().map(|c| c.semi_axis_rolling).collect(),
        name: t.train.name().map(str::to_string),
        offsets_m: tf.wheels().iter().map(|w| w.offset).collect(),
        phase_grid_step: tf.grid_step(std::f64::consts::TAU * band.fmax_hz),
        rail_entries: tf.entries(),
        wear_gain: tf.wheels().iter().map(|w| w.wear_gain).collect(),
        wheel_load_n: t.contacts.iter().map(|c| c.load).collect(),
        wheel_mass_kg: t.masses.clone(),
        wheel_receptance: (t.train.wheels().iter())
            .map(|w| w.receptance_file().map(str::to_string))
            .collect(),
        wheels: tf.wheels().len(),
    }
}
