//! The documents of `growth` and `sweep` (docs/formats.md): one place that
//! forms their keys, so that every front end (the command line's JSON, the
//! Python package's dicts) gives the same names and the same numbers.
//!
//! [`growth_report`] is G_r under one speed distribution (eq 33-34) beside
//! the constant-speed baseline and the grind-interval factor
//! f = ln(1 + G_r(constant)) / ln(1 + G_r) (fig 13); [`sweep_report`] is
//! the same against the spread of speeds (figs 9, 11-13). Both serialise
//! (serde) in the key order the command line prints.

use serde::Serialize;

use super::limit::{LinearLimitKeys, SweepLimitKeys};
use super::receptance::Band;
pub use super::source::{GrowthRequest, options_for};
use super::source::{ModalPass, ModelReport, PassModel, TrackPass};
use super::sweep::sweep_on;
use super::{SpreadMeasure, Sweep, grind_interval_factor};
use crate::error::{Error, Result};
use crate::modal::ModalModel;
use crate::physical::track::TrackDerivation;
use crate::speed::{Family, SpeedDistribution, Spread};

/// The smallest damping ratio of a mode (after a damping scale) that the
/// growth commands take: below it the peak of ln g is narrower than the
/// quadrature resolves (at 1e-8 the error estimate exceeds G_r itself).
pub const MIN_DAMPING_RATIO: f64 = 1e-6;

/// The largest damping ratio of a mode (after a damping scale) that the
/// growth commands take.
pub const MAX_DAMPING_RATIO: f64 = 1e6;

/// The first mode of `model` whose damping ratio is outside
/// [[`MIN_DAMPING_RATIO`], [`MAX_DAMPING_RATIO`]], as (0-based index,
/// damping ratio); `None` when every mode is inside.
pub fn damping_out_of_range(model: &ModalModel) -> Option<(usize, f64)> {
    model
        .modes
        .iter()
        .map(|m| m.damping_ratio)
        .enumerate()
        .find(|(_, z)| !(MIN_DAMPING_RATIO..=MAX_DAMPING_RATIO).contains(z))
}

/// The document of `growth --format json` (keys in docs/formats.md).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GrowthReport {
    /// Distribution family as named by the user.
    pub dist: String,
    /// Mean speed ratio of the distribution (1 unless given by bounds).
    pub mean_speed_ratio: f64,
    /// G_r per model pass, eq (34).
    pub growth_rate: f64,
    /// Peak frequency at mean speed, Hz.
    pub peak_frequency_hz: f64,
    /// Peak wavelength V / f, m.
    pub peak_wavelength_m: f64,
    /// ln(1 + G_r(constant)) / ln(1 + G_r); `None` where unbounded.
    pub grind_interval_factor: Option<f64>,
    /// Why the factor is `None`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub grind_interval_factor_reason: Option<String>,
    /// ln(1 + G_r).
    pub log_gain_peak: f64,
    /// Upper bound on the absolute error of `growth_rate`.
    pub error_estimate: f64,
    /// True where nothing grows and G_r is the supremum at a band edge.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub peak_at_search_edge: bool,
    /// G_r per real pass, where the model is accelerated (F > 1).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub growth_rate_per_real_pass: Option<f64>,
    /// Real passes per model pass F.
    pub wear_acceleration: f64,
    /// The wheels N one pass stands for (a train's; 1 for one wheel).
    pub wheels: usize,
    /// expm1(ln(1 + G_r) / N): the growth per wheel of the train.
    pub growth_rate_per_wheel: f64,
    /// Standard deviation of the speed ratio.
    pub std: f64,
    /// Variance of the speed ratio, eq (37).
    pub variance: f64,
    /// Width of the central interval holding 95 % of passes.
    pub width95: f64,
    /// Mean speed of the model used, m/s.
    pub mean_speed: f64,
    /// What the analysis used: a fitted model's form and the searched band,
    /// or a track's summary (absent for the mode form).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub model: Option<ModelReport>,
    /// The model's own mean speed, where an observed log replaced it, m/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub model_mean_speed: Option<f64>,
    /// The number of observed speeds of an empirical distribution.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub speeds_count: Option<usize>,
    /// Factor applied to every damping ratio.
    pub damping_scale: f64,
    /// Whether the independent-mode form was used.
    pub independent_modes: bool,
    /// G_r at constant speed, same model.
    pub baseline_growth_rate: f64,
    /// ln(1 + G_r) at constant speed.
    pub baseline_log_gain_peak: f64,
    /// Peak frequency at constant speed, Hz.
    pub baseline_peak_frequency_hz: f64,
    /// Where the linear model ends at the peak ([`super::limit::linear_limit_amplitude`]).
    #[serde(flatten)]
    pub linear_limit: LinearLimitKeys,
    /// Points of the search grid (a band search: fitted model, track).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub search_points: Option<usize>,
    /// On a band search (a track), `fmin`/`fmax` where the largest value
    /// lies at that end of the band, null inside: the alias, for one
    /// release, of the track document's key before `peak_at_search_edge`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub peak_at_edge: Option<Option<&'static str>>,
    /// As `peak_at_edge`, at constant speed (alias, for one release).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub baseline_peak_at_edge: Option<Option<&'static str>>,
}

/// G_r of `model` under `dist` and at constant speed, and the
/// grind-interval factor between them (eq 33-34, fig 13), as the document
/// of `growth`. `model` is the one computed on: damping already scaled and
/// the mean speed already that of an observed log, as `request` records.
///
/// # Example
///
/// Table 1 under a normal spread of 5 %: G_r = 1.4836e-6 per pass at
/// 317.85 Hz, a grind interval 15.63 times as long as at constant speed.
///
/// ```
/// use corrugation::growth::report::{GrowthRequest, growth_report};
/// use corrugation::speed::SpeedDistribution;
/// let model = corrugation::physical::table1_model();
/// let dist = SpeedDistribution::Normal { std: 0.05 };
/// let r = growth_report(&model, &dist, &GrowthRequest::named("normal"))?;
/// assert!((r.growth_rate / 1.48355e-6 - 1.0).abs() < 1e-4);
/// assert!((r.grind_interval_factor.unwrap() - 15.63).abs() < 0.01);
/// assert_eq!(r.baseline_log_gain_peak / r.log_gain_peak, r.grind_interval_factor.unwrap());
/// # Ok::<(), corrugation::Error>(())
/// ```
pub fn growth_report(
    model: &ModalModel,
    dist: &SpeedDistribution,
    request: &GrowthRequest,
) -> Result<GrowthReport> {
    report_growth(&ModalPass::new(model, request)?, dist, request)
}

/// The document of `growth` on any dynamics of a pass ([`PassModel`]: a
/// modal or fitted model, a track): G_r under `dist` and at constant speed,
/// the grind-interval factor between them (refused where a sign or bound
/// would be decided inside the error estimate) and the linear limit at the
/// peak. `request` names the distribution, echoes the damping options and,
/// for an observed log, the model's own mean speed and the count.
///
/// # Example
///
/// The example track (60E1, discrete, midspan, filter on) under a 5 %
/// normal spread: G_r = 8.871e-8 at 281.7 Hz, 1.76 times the
/// constant-speed grind interval, and the contact force touches zero above
/// a few um.
/// ```
/// use corrugation::growth::receptance::Band;
/// use corrugation::growth::report::{GrowthRequest, report_growth};
/// use corrugation::growth::source::TrackPass;
/// use corrugation::physical::track::derive_track;
/// use corrugation::speed::SpeedDistribution;
/// let d = derive_track(include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/track-60e1-physical.toml")), None, None)?;
/// let dist = SpeedDistribution::Normal { std: 0.05 };
/// let request = GrowthRequest::named("normal");
/// let pass = TrackPass::new(&d, &Band::default(), &dist, &request)?;
/// let r = report_growth(&pass, &dist, &request)?;
/// assert!((r.growth_rate / 8.8708e-8 - 1.0).abs() < 1e-4);
/// assert!((r.peak_frequency_hz - 281.71).abs() < 0.01);
/// assert!((r.grind_interval_factor.unwrap() - 1.7612).abs() < 1e-4);
/// assert!(r.linear_limit.linear_limit_amplitude_m.unwrap() > 1e-7);
/// # Ok::<(), corrugation::Error>(())
/// ```
pub fn report_growth(
    pass: &dyn PassModel,
    dist: &SpeedDistribution,
    request: &GrowthRequest,
) -> Result<GrowthReport> {
    pass.check(dist)?;
    let result = pass.peak(dist)?;
    let baseline = pass.constant_peak()?;
    let f = super::grind_interval_factor_within(
        baseline.log_gain_peak,
        baseline.error_estimate,
        result.log_gain_peak,
        result.error_estimate,
    );
    let (damping_scale, independent_modes) = pass.modal_options();
    let wear_acceleration = pass.wear_acceleration();
    Ok(GrowthReport {
        dist: request.dist_name.clone(),
        mean_speed_ratio: dist.mean(),
        growth_rate: result.growth_rate,
        peak_frequency_hz: result.peak_frequency_hz,
        peak_wavelength_m: result.peak_wavelength_m,
        grind_interval_factor: f.factor,
        grind_interval_factor_reason: f.reason,
        log_gain_peak: result.log_gain_peak,
        error_estimate: result.error_estimate,
        peak_at_search_edge: result.peak_at_search_edge,
        growth_rate_per_real_pass: (wear_acceleration > 1.0)
            .then_some(result.growth_rate_per_real_pass),
        wear_acceleration,
        wheels: pass.wheels(),
        growth_rate_per_wheel: (result.log_gain_peak / pass.wheels() as f64).exp_m1(),
        std: dist.std(),
        variance: dist.variance(),
        width95: dist.width95(),
        mean_speed: pass.mean_speed(),
        model: pass.model_report(dist)?,
        model_mean_speed: request.model_mean_speed,
        speeds_count: request.speeds_count,
        damping_scale,
        independent_modes,
        baseline_growth_rate: baseline.growth_rate,
        baseline_log_gain_peak: baseline.log_gain_peak,
        baseline_peak_frequency_hz: baseline.peak_frequency_hz,
        linear_limit: LinearLimitKeys::of(pass.linear_limit(dist, result.peak_angular_frequency)),
        search_points: result.search_points,
        peak_at_edge: result.band_edge,
        baseline_peak_at_edge: baseline.band_edge,
    })
}

/// G_r of the track model `d` under `dist` and at constant speed over
/// `band`, as the document of `growth --physical` ([`report_growth`] on a
/// [`TrackPass`] tabulated for `dist`).
pub fn track_growth_report(
    d: &TrackDerivation,
    dist: &SpeedDistribution,
    request: &GrowthRequest,
    band: &Band,
) -> Result<GrowthReport> {
    report_growth(&TrackPass::new(d, band, dist, request)?, dist, request)
}

/// The name of a symmetric family as `sweep --dist` takes it.
pub fn family_name(family: Family) -> &'static str {
    match family {
        Family::Constant => "constant",
        Family::Normal => "normal",
        Family::Uniform => "uniform",
        Family::Triangular => "triangular",
    }
}

/// The name of a spread measure as the sweep document's `spread_measure`
/// (and its column) gives it.
pub fn measure_name(measure: SpreadMeasure) -> &'static str {
    match measure {
        SpreadMeasure::Std => "std",
        SpreadMeasure::Variance => "variance",
        SpreadMeasure::Width95 => "width95",
    }
}

/// The document of `sweep --format json` (keys in docs/formats.md): one
/// entry per point, in order.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepReport {
    /// Distribution family.
    pub dist: &'static str,
    /// What the abscissa measures: `std`, `variance` or `width95`.
    pub spread_measure: &'static str,
    /// Factor applied to every damping ratio.
    pub damping_scale: f64,
    /// Whether the independent-mode form was used.
    pub independent_modes: bool,
    /// The wheels N one pass stands for (a train's; 1 for one wheel).
    pub wheels: usize,
    /// Standard deviation of each point.
    pub std: Vec<f64>,
    /// Variance of each point, eq (37).
    pub variance: Vec<f64>,
    /// 95 % width of each point.
    pub width95: Vec<f64>,
    /// G_r per model pass.
    pub growth_rate: Vec<f64>,
    /// expm1(ln(1 + G_r) / N) of each point: the growth per wheel.
    pub growth_rate_per_wheel: Vec<f64>,
    /// Grind-interval factor against constant speed; `None` where unbounded.
    pub grind_interval_factor: Vec<Option<f64>>,
    /// Why a factor is `None`.
    pub grind_interval_factor_reason: Vec<Option<String>>,
    /// Peak frequency at mean speed, Hz.
    pub peak_frequency_hz: Vec<f64>,
    /// Peak wavelength, m.
    pub peak_wavelength_m: Vec<f64>,
    /// ln(1 + G_r).
    pub log_gain_peak: Vec<f64>,
    /// Upper bound on the error of each G_r.
    pub error_estimate: Vec<f64>,
    /// G_r at constant speed.
    pub baseline_growth_rate: f64,
    /// Peak frequency at constant speed, Hz.
    pub baseline_peak_frequency_hz: f64,
    /// Where the linear model ends at each point's peak.
    #[serde(flatten)]
    pub linear_limit: SweepLimitKeys,
    /// What the analysis used: a fitted model's form and the band searched
    /// at the widest point, or a track's summary (absent for the mode form).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub model: Option<ModelReport>,
    /// On a band search (a track), per point, `fmin`/`fmax` where the
    /// largest value lies at that end of the band, null inside (the track
    /// document's key, kept).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub peak_at_edge: Option<Vec<Option<&'static str>>>,
}

/// The sweep of `points` spreads of `measure` from 0 to `max_spread` for
/// `family` ([`super::sweep()`]), as the document of `sweep`. `model` has its
/// damping already scaled by `damping_scale` (echoed).
///
/// # Example
///
/// Table 1, a normal spread from 0 to 5 %: the factor is 1 at constant
/// speed and 15.63 at 5 %.
///
/// ```
/// use corrugation::growth::SpreadMeasure;
/// use corrugation::growth::report::sweep_report;
/// use corrugation::speed::Family;
/// let model = corrugation::physical::table1_model();
/// let s = sweep_report(&model, Family::Normal, SpreadMeasure::Std, 0.05, 2, 1.0, false)?;
/// assert_eq!(s.grind_interval_factor[0], Some(1.0));
/// assert!((s.grind_interval_factor[1].unwrap() - 15.63).abs() < 0.01);
/// assert_eq!(s.spread_measure, "std");
/// # Ok::<(), corrugation::Error>(())
/// ```
pub fn sweep_report(
    model: &ModalModel,
    family: Family,
    measure: SpreadMeasure,
    max_spread: f64,
    points: usize,
    damping_scale: f64,
    independent_modes: bool,
) -> Result<SweepReport> {
    let values = sweep_values(family, max_spread, points)?;
    let request = GrowthRequest {
        damping_scale,
        independent_modes,
        ..GrowthRequest::named(family_name(family))
    };
    let pass = ModalPass::new(model, &request)?;
    model.validate()?;
    report_sweep(&pass, family, measure, &values)
}

/// The spread values of a sweep from 0 to `max_spread` in `points` equal
/// steps, refused for a family without a spread, a negative or non-finite
/// end, or no point.
pub fn sweep_values(family: Family, max_spread: f64, points: usize) -> Result<Vec<f64>> {
    if family == Family::Constant {
        return Err(Error::invalid(
            "dist",
            "constant",
            "a sweep needs a family with a spread: normal, uniform or triangular",
        ));
    }
    super::sweep::spread_values(max_spread, points)
}

/// The document of `sweep` on any dynamics of a pass ([`PassModel`]): G_r
/// at each spread value of `measure` for `family` ([`sweep_on`]), the
/// grind-interval factor against constant speed, and the linear limit at
/// each point's peak.
///
/// # Example
///
/// The example track at constant speed and under a 5 % normal spread: the
/// factor is 1, then 1.761 (as [`report_growth`]).
/// ```
/// use corrugation::growth::SpreadMeasure;
/// use corrugation::growth::receptance::Band;
/// use corrugation::growth::report::{GrowthRequest, report_sweep};
/// use corrugation::growth::source::TrackPass;
/// use corrugation::physical::track::derive_track;
/// use corrugation::speed::{Family, SpeedDistribution};
/// let d = derive_track(include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/track-60e1-physical.toml")), None, None)?;
/// let widest = SpeedDistribution::Normal { std: 0.05 };
/// let pass = TrackPass::new(&d, &Band::default(), &widest, &GrowthRequest::named("normal"))?;
/// let s = report_sweep(&pass, Family::Normal, SpreadMeasure::Std, &[0.0, 0.05])?;
/// assert_eq!(s.grind_interval_factor[0], Some(1.0));
/// assert!((s.grind_interval_factor[1].unwrap() - 1.7612).abs() < 1e-4);
/// # Ok::<(), corrugation::Error>(())
/// ```
pub fn report_sweep(
    pass: &dyn PassModel,
    family: Family,
    measure: SpreadMeasure,
    values: &[f64],
) -> Result<SweepReport> {
    let s = sweep_on(pass, family, measure, values)?;
    let widest = match s.std.last() {
        Some(&std) => {
            pass.model_report(&SpeedDistribution::symmetric(family, Spread::Std(std))?)?
        }
        None => None,
    };
    let reasons = s
        .log_gain_peak
        .iter()
        .map(|&lg| grind_interval_factor(s.baseline.log_gain_peak, lg).reason)
        .collect();
    let linear_limit = sweep_limits(pass, family, &s);
    let (damping_scale, independent_modes) = pass.modal_options();
    Ok(SweepReport {
        linear_limit,
        model: widest,
        dist: family_name(family),
        spread_measure: measure_name(measure),
        damping_scale,
        independent_modes,
        wheels: pass.wheels(),
        growth_rate_per_wheel: s
            .log_gain_peak
            .iter()
            .map(|&lg| (lg / pass.wheels() as f64).exp_m1())
            .collect(),
        baseline_growth_rate: s.baseline.growth_rate,
        baseline_peak_frequency_hz: s.baseline.peak_frequency_hz,
        peak_at_edge: s.band_edge.iter().copied().collect(),
        std: s.std,
        variance: s.variance,
        width95: s.width95,
        growth_rate: s.growth_rate,
        grind_interval_factor: s.grind_interval_factor,
        grind_interval_factor_reason: reasons,
        peak_frequency_hz: s.peak_frequency_hz,
        peak_wavelength_m: s.peak_wavelength_m,
        log_gain_peak: s.log_gain_peak,
        error_estimate: s.error_estimate,
    })
}

/// The linear limit of each sweep point: its distribution (rebuilt from its
/// standard deviation) at its own peak frequency.
fn sweep_limits(pass: &dyn PassModel, family: Family, s: &Sweep) -> SweepLimitKeys {
    let points = s
        .std
        .iter()
        .zip(&s.peak_frequency_hz)
        .map(|(&std, &f)| {
            LinearLimitKeys::of(
                SpeedDistribution::symmetric(family, Spread::Std(std))
                    .and_then(|d| pass.linear_limit(&d, std::f64::consts::TAU * f)),
            )
        })
        .collect();
    SweepLimitKeys::collect(points)
}
