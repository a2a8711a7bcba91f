//! The result of a site assessment ([`super::assess`]) as typed,
//! serialisable structs: `serde_json::to_value` of a [`SiteAssessment`] is
//! the JSON `corrugation site` prints (keys in alphabetical order). Growth
//! rates are G_r = expm1(peak ln g) (eq 34) per model pass unless named
//! `_per_real_pass`; frequencies Hz at the observed mean speed; levels
//! dB re 1 um; depths mm, as the keys say.

use serde::Serialize;

use crate::growth::track_report::{TrackModelReport, TrainReport};
use crate::optimize::track::TrackPolicyReport;
use crate::optimize::{PolicyReport, SpeedMixture};
use crate::roughness::ThirdOctaveBand;

use super::LineGrowth;
use super::dynamics::SiteTransfer;
use super::screen::{ExcludedRow, OutlierRule};

/// Where the limits of the optimal policy come from.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LimitsFrom {
    /// The lowest speed ratio of the policy.
    pub min_ratio: f64,
    /// The highest.
    pub max_ratio: f64,
    /// `"given"` or `"0.5 % quantile of the kept speeds"`.
    pub min_from: String,
    /// `"given"` or `"99.5 % quantile of the kept speeds"`.
    pub max_from: String,
    /// The limits as speeds, km/h (ratio x observed mean).
    pub speed_range_kmh: [f64; 2],
    /// Kept passes slower than the lower limit.
    pub passes_below: usize,
    /// Kept passes faster than the upper limit.
    pub passes_above: usize,
}

/// Growth under the observed speeds (their empirical distribution).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ObservedGrowth {
    /// Observed passes kept: the rows of the log less those left out as
    /// outliers (`excluded_rows`); every result is of these.
    pub passes: usize,
    /// Rows of the speed log, kept and left out.
    pub log_rows: usize,
    /// Rows left out as outliers: farther than 5 interquartile ranges from
    /// the median speed (see `outlier_rule`), in log order.
    pub excluded_rows: Vec<ExcludedRow>,
    /// The outlier rule as applied to this log.
    pub outlier_rule: OutlierRule,
    /// The optimal policy's limits and where they come from.
    pub limits_from: LimitsFrom,
    /// Their mean speed, m/s: the mean speed V of the assessment.
    pub mean_speed_ms: f64,
    /// The same in km/h.
    pub mean_speed_kmh: f64,
    /// Standard deviation of the speed ratios.
    pub speed_ratio_std: f64,
    /// [lowest, highest] kept speed ratio.
    pub speed_ratio_range: [f64; 2],
    /// G_r (eq 34) by the growth analysis.
    pub growth_rate: f64,
    /// G_r per real pass (the model's wear acceleration F divided out).
    pub growth_rate_per_real_pass: f64,
    /// Error bound of the growth analysis on ln(1 + G_r).
    pub error_estimate: f64,
    /// Frequency of the growth peak, Hz.
    pub dominant_frequency_hz: f64,
    /// Its wavelength, m.
    pub dominant_wavelength_m: f64,
    /// Real passes per neper of growth at the peak (1 / ln g); `None`
    /// where nothing grows.
    pub passes_per_neper: Option<f64>,
    /// The same in days of traffic.
    pub days_per_neper: Option<f64>,
    /// ln(1 + G_r(constant)) / ln(1 + G_r(observed)) (fig 13); `None`
    /// where unbounded or undefined.
    pub grind_interval_factor: Option<f64>,
    /// A train's G_r per wheel, expm1(ln(1 + G_r) / N) (as `growth
    /// --train`); absent without a train.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub growth_rate_per_wheel: Option<f64>,
}

/// Growth at constant speed (every pass at the mean speed).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ConstantSpeedGrowth {
    /// G_r (eq 34).
    pub growth_rate: f64,
    /// Frequency of the growth peak, Hz.
    pub dominant_frequency_hz: f64,
    /// Its wavelength, m.
    pub dominant_wavelength_m: f64,
    /// A train's G_r per wheel; absent without a train.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub growth_rate_per_wheel: Option<f64>,
}

/// Growth under the optimal policy within the policy limits.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OptimalGrowth {
    /// Verified G_r of the realised policy (eq 34).
    pub growth_rate: f64,
    /// G_r per real pass.
    pub growth_rate_per_real_pass: f64,
    /// Frequency of the growth peak, Hz.
    pub dominant_frequency_hz: f64,
    /// Its wavelength, m.
    pub dominant_wavelength_m: f64,
    /// Real passes per neper of growth at the peak; `None` where nothing
    /// grows.
    pub passes_per_neper: Option<f64>,
    /// ln g(observed) / ln g(optimal) at their peaks; `None` where the
    /// optimum does not grow.
    pub improvement_over_observed: Option<f64>,
    /// A train's G_r per wheel; absent without a train.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub growth_rate_per_wheel: Option<f64>,
    /// The optimisation's full report (as `corrugation optimize` gives it,
    /// `optimize --physical` on a track).
    pub policy: SitePolicyReport,
}

/// The optimal policy's report: a modal model's or a track's (serialised
/// as the inner report, untagged).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum SitePolicyReport {
    /// As `corrugation optimize` on a modal model gives it.
    Modal(Box<PolicyReport>),
    /// As `corrugation optimize --physical` on a track gives it.
    Track(Box<TrackPolicyReport>),
}

/// The optimal policy in the terms the site's report shows.
#[derive(Debug, Clone, PartialEq)]
pub struct PolicySummary {
    /// Lowest and highest speed ratio allowed.
    pub ratio_range: (f64, f64),
    /// G_r of the policy, per model pass.
    pub growth_rate: f64,
    /// ln(1 + G_r(constant)) / ln(1 + G_r(policy)).
    pub grind_interval_factor: Option<f64>,
    /// The conventional distributions of the same limits: name, whether
    /// within the limits, G_r, grind-interval factor against constant speed.
    pub comparisons: Vec<(&'static str, bool, f64, Option<f64>)>,
}

impl SitePolicyReport {
    /// What the report shows of the policy (either kind).
    pub fn summary(&self) -> PolicySummary {
        match self {
            SitePolicyReport::Modal(p) => PolicySummary {
                ratio_range: (p.limits.min_ratio, p.limits.max_ratio),
                growth_rate: p.growth_rate,
                grind_interval_factor: p.grind_interval_factor,
                comparisons: p
                    .comparisons
                    .iter()
                    .map(|c| (c.name, c.feasible, c.growth_rate, c.grind_interval_factor))
                    .collect(),
            },
            SitePolicyReport::Track(p) => {
                let base = p.baseline_growth_rate.ln_1p();
                PolicySummary {
                    ratio_range: (p.min_ratio, p.max_ratio),
                    growth_rate: p.growth_rate,
                    grind_interval_factor: p.grind_interval_factor,
                    comparisons: p
                        .comparisons
                        .iter()
                        .map(|c| {
                            let f =
                                crate::growth::grind_interval_factor(base, c.growth_rate.ln_1p());
                            (c.name, c.feasible, c.growth_rate, f.factor)
                        })
                        .collect(),
                }
            }
        }
    }

    /// LP solves of the optimisation.
    pub fn iterations(&self) -> usize {
        match self {
            SitePolicyReport::Modal(p) => p.iterations,
            SitePolicyReport::Track(p) => p.iterations,
        }
    }
}

/// The measured profile the forecast starts from.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ProfileSummary {
    /// Its label (file name).
    pub file: String,
    /// Samples.
    pub samples: usize,
    /// Sample spacing, m.
    pub spacing_m: f64,
    /// Length analysed, m.
    pub length_m: f64,
    /// Wavelength band of the peak-to-peak depth, mm.
    pub depth_band_mm: [f64; 2],
    /// Peak-to-peak depth of that band now, mm.
    pub peak_to_peak_mm_now: f64,
}

/// One one-third-octave band of the forecast.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BandForecast {
    /// Nominal wavelength, mm.
    pub nominal_mm: f64,
    /// Exact centre wavelength, m.
    pub centre_m: f64,
    /// Lower edge, m.
    pub lower_m: f64,
    /// Upper edge, m.
    pub upper_m: f64,
    /// Spectral lines of the profile in the band.
    pub lines: usize,
    /// Level now, dB re 1 um.
    pub initial_db: f64,
    /// Frequency of the centre at the mean speed, Hz.
    pub centre_frequency_hz: f64,
    /// 20 log10(e) 1000 ln g per real pass at the centre, observed speeds.
    pub observed_db_per_1000_passes_at_centre: f64,
    /// The largest over the band's lines, observed speeds.
    pub observed_db_per_1000_passes_peak: f64,
    /// At the centre, optimal policy.
    pub optimal_db_per_1000_passes_at_centre: f64,
    /// The largest over the band's lines, optimal policy.
    pub optimal_db_per_1000_passes_peak: f64,
    /// Whether the band is shorter than twice the contact length, where the
    /// missing contact filter overstates the growth; always false where
    /// the model applies the filter (`forecast.contact_filter`).
    pub contact_filter_warning: bool,
    /// The linear limit at the centre under the observed speeds
    /// (`growth::linear_limit_over`, their central 99 %): the amplitude of a
    /// sine at the centre wavelength at which the linearised contact force
    /// touches zero, m; `None` without the model's `wheel_load`.
    pub linear_limit_amplitude_m: Option<f64>,
    /// The same as a band level, dB re 1 um: a sine of amplitude Z has the
    /// rms Z / sqrt 2, so 20 log10(Z_lim / (sqrt 2 x 1 um)).
    pub linear_limit_db: Option<f64>,
    /// The linear limit under the optimal policy's speeds, m.
    pub optimal_linear_limit_amplitude_m: Option<f64>,
    /// Its band level, dB re 1 um.
    pub optimal_linear_limit_db: Option<f64>,
    /// On a traffic: the type whose wheels set the linear limit under the
    /// observed speeds (the smallest over the types); absent otherwise.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub linear_limit_traffic: Option<String>,
    /// The same under the optimal policy.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub optimal_linear_limit_traffic: Option<String>,
    /// Days until the band's level under the observed speeds reaches its
    /// linear limit (0: already; `None`: not within the horizon, or no
    /// limit). Beyond it the forecast is outside the linear model.
    pub observed_linear_limit_days: Option<f64>,
    /// The same under the optimal policy.
    pub optimal_linear_limit_days: Option<f64>,
}

/// The forecast of the roughness spectrum and depth over time.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Forecast {
    /// The profile.
    pub profile: ProfileSummary,
    /// The bands the profile resolves, longest wavelength first.
    pub bands: Vec<BandForecast>,
    /// Times of the forecast, days from now.
    pub times_days: Vec<f64>,
    /// Band levels (dB re 1 um) under the observed speeds: one row per time,
    /// one column per band.
    pub observed_db: Vec<Vec<f64>>,
    /// The same under the optimal policy.
    pub optimal_db: Vec<Vec<f64>>,
    /// Peak-to-peak depth (mm) of the depth band at each time, observed.
    pub observed_peak_to_peak_mm: Vec<f64>,
    /// The same under the optimal policy.
    pub optimal_peak_to_peak_mm: Vec<f64>,
    /// Per time and band (as `observed_db`): whether the level is at or
    /// beyond the band's linear limit, so outside the linear model (all
    /// false without a limit).
    pub observed_beyond_linear_limit: Vec<Vec<bool>>,
    /// The same under the optimal policy.
    pub optimal_beyond_linear_limit: Vec<Vec<bool>>,
    /// Per time (as `observed_peak_to_peak_mm`): whether the time is at or
    /// past the first pass at which a band reached its linear limit under
    /// the observed speeds (`time_to_limit.observed.linear_model_passes`,
    /// the same with or without a limit), so that the depth is an
    /// extrapolation outside the linear model (all false without a wheel
    /// load).
    pub observed_depth_outside_linear_model: Vec<bool>,
    /// The same under the optimal policy.
    pub optimal_depth_outside_linear_model: Vec<bool>,
    /// Why the linear limits are null (the model has no wheel load).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub linear_limit_reason: Option<String>,
    /// `"hertz"` where the model applies the contact filter H(k) (then no
    /// band carries `contact_filter_warning`: the filter models the patch
    /// averaging the flag warns about); absent where it has none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub contact_filter: Option<&'static str>,
    /// How the forecast is formed.
    pub method: &'static str,
}

/// A one-third-octave band's limit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LimitBand {
    /// Nominal wavelength, mm.
    pub nominal_mm: f64,
    /// Limit level, dB re 1 um.
    pub level_db: f64,
}

/// The limit as reported (`kind` names the variant).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum LimitReport {
    /// A peak-to-peak depth of the depth band.
    Depth {
        /// The depth, mm.
        peak_to_peak_mm: f64,
        /// The band, mm.
        band_mm: [f64; 2],
    },
    /// Band levels.
    Spectrum {
        /// Its label (file name).
        file: String,
        /// The bands the profile resolves, with their limits.
        bands: Vec<LimitBand>,
    },
}

/// The band that reaches its limit first.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FirstBand {
    /// Under the observed speeds (nominal mm); `None` if none within the
    /// horizon, or where the crossing is outside the linear model
    /// (`observed.status` `"beyond_linear_limit"`).
    pub observed_nominal_mm: Option<f64>,
    /// Under the optimal policy.
    pub optimal_nominal_mm: Option<f64>,
}

/// When the limit is reached under one set of speeds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CrossingReport {
    /// Passes until the limit (0 if already reached); `None` if not within
    /// the horizon, or where the forecast passes a band's linear limit
    /// first (`status` `"beyond_linear_limit"`: the time is outside the
    /// model, not a number).
    pub passes: Option<f64>,
    /// The same in days of traffic.
    pub days: Option<f64>,
    /// Why `passes` is 0 or `None`.
    pub note: Option<String>,
    /// `"within_linear_model"` (the limit is reached before any band's
    /// linear limit), `"beyond_linear_limit"` (a band reaches its linear
    /// limit first, or is beyond it now: `passes` and `days` null),
    /// `"already"` (the measured profile is at the limit),
    /// `"not_within_horizon"`, or `"linear_limit_unknown"` (the model has
    /// no wheel load: `passes` is the linear forecast's, unchecked).
    pub status: &'static str,
    /// Real passes until the forecast first reaches a band's linear limit,
    /// where the linear model ends (0: beyond it now); `None` where no band
    /// reaches it within the horizon or the model has no wheel load.
    pub linear_model_passes: Option<f64>,
    /// The same in days of traffic.
    pub linear_model_days: Option<f64>,
    /// The band (nominal mm) that reaches its linear limit first.
    pub linear_limit_band_mm: Option<f64>,
}

/// The time to the limit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TimeToLimit {
    /// The limit.
    pub limit: LimitReport,
    /// For a spectrum limit, the band that reaches its limit first.
    pub first_band: Option<FirstBand>,
    /// Under the observed speeds.
    pub observed: CrossingReport,
    /// Under the optimal policy.
    pub optimal: CrossingReport,
    /// The horizon searched, years of 365.25 days.
    pub horizon_years: f64,
}

/// Growth per 1000 real passes, dB, against wavelength (see
/// [`SiteAssessment::growth_db_per_1000_passes`]).
#[derive(Debug, Clone, PartialEq)]
pub struct GrowthCurve {
    /// Under the observed speeds, one value per wavelength asked for.
    pub observed_db: Vec<f64>,
    /// Under the optimal policy.
    pub optimal_db: Vec<f64>,
}

/// Peak-to-peak depth of the depth band against time (see
/// [`SiteAssessment::depth_mm`]).
#[derive(Debug, Clone, PartialEq)]
pub struct DepthCurve {
    /// Under the observed speeds, mm, one value per time asked for.
    pub observed_mm: Vec<f64>,
    /// Under the optimal policy, mm.
    pub optimal_mm: Vec<f64>,
}

/// What the curves of a plot are computed from (not reported).
#[derive(Debug, Clone)]
pub(super) struct CurveState {
    /// The pass transfer of the model at the observed mean speed (the
    /// optimal policy's).
    pub transfer: SiteTransfer,
    /// The transfer of the observed speeds (the same but on a traffic).
    pub observed_transfer: SiteTransfer,
    /// The observed mean speed, m/s.
    pub mean_speed: f64,
    /// The wear acceleration F.
    pub wear_acceleration: f64,
    /// The observed speed ratios.
    pub observed: SpeedMixture,
    /// The optimal policy as driven.
    pub optimal: SpeedMixture,
    /// Line growth under the observed speeds and the optimal policy, and the
    /// depth band (m), when a profile was given.
    pub lines: Option<(LineGrowth, LineGrowth, (f64, f64))>,
    /// Wheel passes per day.
    pub passes_per_day: f64,
    /// Where the linear model ends: observed speeds, optimal policy.
    pub ends: (LinearModel, LinearModel),
    /// The horizon searched, days.
    pub horizon_days: f64,
}

/// A site assessment: growth under constant, observed and optimal speeds
/// (with the conventional distributions in `optimal.policy`), the forecast
/// of the roughness spectrum, the time to the limit, and the notes.
#[derive(Debug, Clone, Serialize)]
pub struct SiteAssessment {
    /// Label of the site description (its file name), if any.
    pub site: Option<String>,
    /// Label of the model.
    pub model: String,
    /// Label of the speed log.
    pub speeds_log: String,
    /// Passes per day (wheel passes; with a train, train passes).
    pub passes_per_day: f64,
    /// Growth under the observed speeds.
    pub observed: ObservedGrowth,
    /// Growth at constant speed.
    pub constant_speed: ConstantSpeedGrowth,
    /// Growth under the optimal policy.
    pub optimal: OptimalGrowth,
    /// The spectrum forecast; `None` without a profile.
    pub forecast: Option<Forecast>,
    /// The time to the limit; `None` without a limit.
    pub time_to_limit: Option<TimeToLimit>,
    /// On a track: what the analysis used (k_c, K_b, the contact semi-axis,
    /// the filter, the track), as `growth --physical` reports it; absent
    /// for a modal model.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub track: Option<TrackModelReport>,
    /// With a train: the wheels N one pass stands for (every growth rate
    /// is per train pass, `passes_per_day` counts train passes); absent
    /// without one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wheels: Option<usize>,
    /// With a train: its wheels as the growth JSON's `model.train` gives
    /// them; absent without one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub train: Option<TrainReport>,
    /// With a train: the label of its file.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub train_file: Option<String>,
    /// With a train or a traffic (`[[traffic]]`): each train type, its
    /// passes, mean speed and own growth (one entry for a train); absent
    /// without one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub traffic: Option<Vec<TrafficReport>>,
    /// With a train or a traffic: the growth per day and per mix pass, the
    /// reference speed; absent without one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub traffic_growth: Option<TrafficGrowth>,
    /// The wavelength bands of EN 13231-3 (10-30, 30-100, 100-300,
    /// 300-1000 mm): peak growth per pass, depths, times to their limits.
    pub en13231_bands: Vec<En13231Band>,
    /// What the numbers rest on and leave out.
    pub notes: Vec<String>,
    #[serde(skip)]
    pub(super) curves: CurveState,
}

impl SiteAssessment {
    /// Growth per 1000 real passes in dB, 20 log10(e) 1000 E[ln|A(i w; x)|] / F
    /// (eq 13 per real pass, F the wear acceleration), at each wavelength
    /// (m) at the observed mean speed (w = 2 pi V / wavelength), under the
    /// observed speeds and under the optimal policy (see the example of
    /// [`super::assess_with_progress`]).
    pub fn growth_db_per_1000_passes(&self, wavelengths_m: &[f64]) -> GrowthCurve {
        let c = &self.curves;
        let db_per_np = 20.0 / std::f64::consts::LN_10;
        let f_acc = c.wear_acceleration;
        let curve = |m: &SpeedMixture, tf: &SiteTransfer| -> Vec<f64> {
            wavelengths_m
                .iter()
                .map(|&l| {
                    let w = std::f64::consts::TAU * c.mean_speed / l;
                    db_per_np * 1000.0 * m.expected_log_gain(tf, w) / f_acc
                })
                .collect()
        };
        GrowthCurve {
            observed_db: curve(&c.observed, &c.observed_transfer),
            optimal_db: curve(&c.optimal, &c.transfer),
        }
    }

    /// Peak-to-peak depth (mm) of the depth band after each number of days
    /// of traffic, under the observed speeds and the optimal policy (as in
    /// [`LineGrowth::depth`]); `None` without a profile (see the example of
    /// [`super::assess_with_progress`]).
    pub fn depth_mm(&self, days: &[f64]) -> Option<DepthCurve> {
        let c = &self.curves;
        let (obs, opt, (lo, hi)) = c.lines.as_ref()?;
        let curve = |g: &LineGrowth| -> Vec<f64> {
            days.iter()
                .map(|d| g.depth(*lo, *hi, d * c.passes_per_day) * 1e3)
                .collect()
        };
        Some(DepthCurve {
            observed_mm: curve(obs),
            optimal_mm: curve(opt),
        })
    }

    /// The assessment as a JSON value (object keys in alphabetical order,
    /// the form `corrugation site` prints; see the example of
    /// [`super::assess_with_progress`]).
    pub fn to_value(&self) -> serde_json::Value {
        serde_json::to_value(self).expect("a report of numbers and strings serialises")
    }
}

/// Where the linear forecast under one set of speeds ends: the first pass
/// at which some band's level reaches its linear limit (the level of a
/// sine at the band's centre whose linearised contact force touches zero,
/// the forecast's `band_limit`). Past it the contact is nonlinear (or lost) and the
/// linear growth is an extrapolation, not a prediction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum LinearModel {
    /// The model has no wheel load P0: the linear limits are unknown.
    Unknown,
    /// No band reaches its linear limit within the horizon.
    HoldsToHorizon,
    /// The first band (nominal mm) reaches its linear limit after `passes`
    /// real passes (0: the measured roughness is already beyond it).
    EndsAfter {
        /// Real passes.
        passes: f64,
        /// Nominal wavelength of the band, mm.
        band_mm: f64,
    },
}

impl LinearModel {
    /// The earliest of the bands' crossings of their linear limits:
    /// `passes[i]` for band `i` (`None`: not within the horizon).
    pub(super) fn of(known: bool, bands: &[ThirdOctaveBand], passes: &[Option<f64>]) -> Self {
        if !known {
            return LinearModel::Unknown;
        }
        bands
            .iter()
            .zip(passes)
            .filter_map(|(b, p)| p.map(|n| (n, b.nominal_mm)))
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .map_or(LinearModel::HoldsToHorizon, |(passes, band_mm)| {
                LinearModel::EndsAfter { passes, band_mm }
            })
    }

    /// The pass at which the linear model ends, if within the horizon.
    pub(super) fn end(self) -> Option<f64> {
        match self {
            LinearModel::EndsAfter { passes, .. } => Some(passes),
            _ => None,
        }
    }

    /// Whether the forecast after `n` passes is outside the linear model
    /// (at or past [`LinearModel::end`]).
    pub(super) fn outside(self, n: f64) -> bool {
        self.end().is_some_and(|m| n >= m)
    }
}

/// One EN 13231-3 band of a site assessment (`en13231_bands[i]`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct En13231Band {
    /// [lo, hi], mm.
    pub band_mm: [f64; 2],
    /// Peak ln g per real (train) pass over the band's wavelengths under
    /// the observed speeds, Np (the largest sampled: of the forecast's line
    /// samples in the band where a profile resolves it, else of a scan).
    pub observed_peak_log_gain_per_pass: f64,
    /// Its wavelength, m.
    pub observed_peak_wavelength_m: f64,
    /// The same under the optimal policy.
    pub optimal_peak_log_gain_per_pass: f64,
    /// Its wavelength, m.
    pub optimal_peak_wavelength_m: f64,
    /// Points of the scan of ln g over the band (at the forecast's
    /// relative step); `None` where the peaks are the largest of the
    /// forecast's samples over the lines of a profile that resolves the
    /// band (the same step).
    pub scan_points: Option<usize>,
    /// With a profile: whether it resolves the band (wavelengths from 4
    /// samples to a third of its length, every line grown); `None` without
    /// one.
    pub resolved: Option<bool>,
    /// Why the depths are null: no profile, or the band not resolved.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub note: Option<String>,
    /// Peak-to-peak depth of the profile band-limited to the band, mm, at
    /// each forecast time (`forecast.times_days`), observed speeds.
    pub observed_peak_to_peak_mm: Option<Vec<f64>>,
    /// The same under the optimal policy.
    pub optimal_peak_to_peak_mm: Option<Vec<f64>>,
    /// The band's limit (`en13231_limits_mm`), mm; absent without limits.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub limit_mm: Option<f64>,
    /// When the observed speeds reach the limit (as `time_to_limit`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub observed_limit: Option<CrossingReport>,
    /// When the optimal policy reaches it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub optimal_limit: Option<CrossingReport>,
}

/// One train type of a site's traffic in its report (`traffic[i]`): its
/// passes, its speeds and its own growth.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrafficReport {
    /// Its label.
    pub name: String,
    /// The train file's label.
    pub train: String,
    /// Its train passes a day, n_i.
    pub passes_per_day: f64,
    /// n_i / N.
    pub share_of_passes: f64,
    /// Its speed log's label.
    pub speeds_log: String,
    /// Kept passes of its log.
    pub passes: usize,
    /// Rows of its log left out as outliers.
    pub excluded_rows: usize,
    /// Its mean speed V_i (of the kept passes), m/s.
    pub mean_speed_ms: f64,
    /// The same in km/h.
    pub mean_speed_kmh: f64,
    /// Wheels of its train.
    pub wheels: usize,
    /// Its own peak growth per train pass under its own speeds, G_r.
    pub growth_rate: f64,
    /// The error bound on its ln g there, Np.
    pub error_estimate: f64,
    /// Wavelength of its own peak, m.
    pub peak_wavelength_m: f64,
    /// Frequency of its own peak at its own mean speed, Hz.
    pub peak_frequency_hz: f64,
    /// Its part of the per-day growth at the traffic's peak wavelength
    /// (`traffic_growth.peak_wavelength_m`): n_i E_i[ln|A_i|] / F, Np a
    /// day.
    pub log_growth_per_day_at_peak: f64,
    /// That part over the traffic's per-day peak growth.
    pub share_of_peak_growth: f64,
}

/// The growth of a site's traffic as a whole (`traffic_growth`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrafficGrowth {
    /// N = sum n_i, train passes a day (the site's `passes_per_day`).
    pub passes_per_day: f64,
    /// The reference speed V_ref = sum_i (n_i / N) V_i, m/s: frequencies
    /// of the site are at it (wavelength = V_ref / f).
    pub reference_speed_ms: f64,
    /// Peak growth per day under the observed speeds, N ln g_mix / F, Np
    /// a day.
    pub log_growth_per_day: f64,
    /// The same per mix pass, ln g_mix / F, Np (`observed.growth_rate` is
    /// its expm1 per model pass).
    pub log_growth_per_mix_pass: f64,
    /// Its wavelength, m.
    pub peak_wavelength_m: f64,
    /// Peak growth per day under the optimal policy, Np a day.
    pub optimal_log_growth_per_day: f64,
}
