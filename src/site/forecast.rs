//! The spectrum forecast and the time to the limit of a site assessment:
//! each line of the measured profile grown by [`LineGrowth`] under the
//! observed speeds and the optimal policy, band levels and the depth over
//! time, and the first crossing of the limit ([`first_crossing`]).

use crate::error::{Error, Result};
use crate::growth::limit::central_range;
use crate::optimize::SpeedMixture;
use crate::roughness::{LineSpectrum, MIN_PROFILE_SAMPLES, Profile, ThirdOctaveBand, level_db};

use super::dynamics::SiteTransfer;
use super::inputs::{Limit, SiteInputs, in_context};
use super::report::{
    BandForecast, CrossingReport, FirstBand, Forecast, LimitBand, LimitReport, LinearModel,
    ProfileSummary, TimeToLimit,
};
use super::{Crossing, LineGrowth, first_crossing};

const METHOD: &str = "line spectrum of the end-matched profile (no window); each line's mean square grows by the power mean over its bin of exp(2 n ln g) (ln g sampled at relative step zeta/8); bands sum their lines; depth is the peak-to-peak of the band-limited profile rebuilt with grown amplitudes and unchanged phases";

/// 20 log10(e): dB per neper of amplitude.
const DB_PER_NEPER: f64 = 20.0 / std::f64::consts::LN_10;

/// Metres to millimetres for the report: m * 1e3, with the rounding of a
/// millimetre input's conversion to metres (an ulp or two) undone where
/// the value is a decimal of at most 12 significant digits.
pub(super) fn report_mm(m: f64) -> f64 {
    let mm = m * 1e3;
    let short: f64 = format!("{mm:.11e}").parse().unwrap_or(mm);
    if (short - mm).abs() <= 4.0 * f64::EPSILON * mm.abs() {
        short
    } else {
        mm
    }
}

/// What the profile allows, checked before any growth is computed.
pub(super) struct Plan {
    spectrum: LineSpectrum,
    bands: Vec<ThirdOctaveBand>,
    samples: usize,
    spacing: f64,
    /// The shortest wavelength whose lines are grown, m.
    shortest: f64,
    /// For a spectrum limit: the bands the profile resolves, with levels.
    used: Vec<(ThirdOctaveBand, f64)>,
    /// Nominal mm of the limit bands the profile does not resolve.
    skipped: Vec<f64>,
}

/// Largest peak-to-peak height (m) of a measured roughness profile after
/// end-matching (the straight line through the first and last samples
/// removed, as the analysis does): 5 mm. Rail roughness and corrugation are
/// micrometres to a few millimetres; a profile beyond is a unit mistake (a
/// header `x,z` means metres), not a rail "already beyond the limit". The
/// same bound as the profile reader's check (docs/formats.md).
pub const MAX_ROUGHNESS_RANGE_M: f64 = 5e-3;

/// Smallest non-zero peak-to-peak height (m) of a measured roughness
/// profile after end-matching: 1 nm, below any rail roughness instrument.
pub const MIN_ROUGHNESS_RANGE_M: f64 = 1e-9;

/// Refuses a profile whose end-matched peak-to-peak height is outside
/// [`MIN_ROUGHNESS_RANGE_M`, `MAX_ROUGHNESS_RANGE_M`] (a flat profile
/// passes), naming the likely unit mistake.
fn check_plausible(profile: &Profile, label: &str) -> Result<()> {
    let z = &profile.heights;
    let n = z.len();
    if n < MIN_PROFILE_SAMPLES {
        return Err(in_context(
            Error::invalid(
                "profile",
                format!("{n} samples"),
                format!("a roughness profile needs at least {MIN_PROFILE_SAMPLES} samples"),
            ),
            label,
        ));
    }
    let slope = (z[n - 1] - z[0]) / (n - 1).max(1) as f64;
    let (lo, hi) = z
        .iter()
        .enumerate()
        .map(|(j, v)| v - (z[0] + slope * j as f64))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    let range = hi - lo;
    let reason = if range.is_nan() || range > MAX_ROUGHNESS_RANGE_M {
        format!(
            "not a rail roughness (at most {MAX_ROUGHNESS_RANGE_M} m peak to peak): heights are read in metres under a header z or z_m; if they are millimetres name the column z_mm, if micrometres z_um"
        )
    } else if range > 0.0 && range < MIN_ROUGHNESS_RANGE_M {
        format!(
            "below any roughness measurement (at least {MIN_ROUGHNESS_RANGE_M} m peak to peak): if the heights are metres under a header z_um or z_mm, name the column z"
        )
    } else {
        return Ok(());
    };
    Err(in_context(
        Error::invalid(
            "profile heights",
            format!("{range:.3e} m peak to peak"),
            reason,
        ),
        label,
    ))
}

impl Plan {
    /// Checks that the profile is a plausible roughness and resolves a
    /// band, the depth band and (for a spectrum limit) one of the limit's
    /// bands.
    pub(super) fn new(inputs: &SiteInputs, profile: &Profile) -> Result<Self> {
        let label = &inputs.labels;
        check_plausible(profile, &label.roughness)?;
        let spectrum = LineSpectrum::of(profile);
        let bands = spectrum.resolvable_bands();
        if bands.is_empty() {
            return Err(in_context(
                Error::invalid(
                    "profile",
                    format!("{} samples at {} m", profile.heights.len(), profile.spacing),
                    "resolves no one-third-octave band",
                ),
                &label.roughness,
            ));
        }
        let (dlo, dhi) = inputs.depth_band_m;
        if dlo < 4.0 * profile.spacing || dhi > spectrum.length() / 3.0 {
            return Err(Error::invalid(
                "depth band",
                format!("{}-{} mm", report_mm(dlo), report_mm(dhi)),
                format!(
                    "outside what the profile resolves ({:.1} to {:.1} mm)",
                    4.0 * profile.spacing * 1e3,
                    spectrum.length() / 3.0 * 1e3
                ),
            ));
        }
        let mut used = Vec::new();
        let mut skipped = Vec::new();
        if let Some(Limit::Spectrum(lb)) = &inputs.limit {
            for (b, l) in lb {
                if bands.iter().any(|x| x.index == b.index) {
                    used.push((*b, *l));
                } else {
                    skipped.push(b.nominal_mm);
                }
            }
            if used.is_empty() {
                return Err(in_context(
                    Error::invalid(
                        "limit spectrum",
                        format!("{} band{}", lb.len(), if lb.len() == 1 { "" } else { "s" }),
                        "none of its bands is resolved by the profile",
                    ),
                    &label.limit_spectrum,
                ));
            }
        }
        let shortest = bands.last().map_or(dlo, |b| b.lower_m).min(dlo);
        Ok(Plan {
            spectrum,
            bands,
            samples: profile.heights.len(),
            spacing: profile.spacing,
            shortest,
            used,
            skipped,
        })
    }
}

impl Plan {
    /// Samples of ln g over the bins of the lines the forecast grows, at
    /// the relative step `step_at(omega)` of [`LineGrowth::with_step_at`]
    /// (mean speed `v`, m/s).
    pub(super) fn line_samples(&self, v: f64, step_at: &dyn Fn(f64) -> f64) -> f64 {
        let l = self.spectrum.length();
        let dk = std::f64::consts::TAU / l;
        (1..=super::line_count(&self.spectrum, self.shortest))
            .map(|k| super::bin_samples(k, step_at(v * dk * (k as f64 + 0.5))) as f64)
            .sum()
    }
}

/// The growth per real pass under the observed speeds and the optimal
/// policy: ln g(w) = E[ln|A(i w; x)|] / F (eq 13, F the wear acceleration).
pub(super) struct Rates<'a> {
    /// The transfer the optimal policy is averaged over.
    pub transfer: &'a SiteTransfer,
    /// The transfer the observed speeds are averaged over (the same but
    /// on a traffic, whose observed mix pass carries each type's ratios).
    pub observed_transfer: &'a SiteTransfer,
    pub observed: &'a SpeedMixture,
    pub optimal: &'a SpeedMixture,
    pub wear_acceleration: f64,
    pub mean_speed: f64,
    /// Whether the model has a wheel load P0 (else the linear limits are null).
    pub has_wheel_load: bool,
    /// Whether the model applies the contact filter H(k).
    pub filtered: bool,
}

impl Rates<'_> {
    fn observed(&self, w: f64) -> f64 {
        self.observed.expected_log_gain(self.observed_transfer, w) / self.wear_acceleration
    }

    fn optimal(&self, w: f64) -> f64 {
        self.optimal.expected_log_gain(self.transfer, w) / self.wear_acceleration
    }
}

/// The forecast, the time to the limit, and the line growth for the plots.
pub(super) struct Forecasted {
    pub forecast: Forecast,
    pub time_to_limit: Option<TimeToLimit>,
    pub lines: (LineGrowth, LineGrowth, (f64, f64)),
    /// Where the linear model ends: observed speeds, optimal policy.
    pub ends: (LinearModel, LinearModel),
}

/// The note of a time to the limit outside the linear model.
const LIMIT_OUTSIDE_NOTE: &str = "the time to the limit is outside the model: the linear forecast passes a band's linear limit (the contact force of the linearised contact touches zero) before it reaches the limit, so no number of days is given (time_to_limit status beyond_linear_limit; the forecast past that point, marked outside, is an extrapolation). The nonlinear contact is not continued here: the Hertz pass (`simulate --contact hertz`, fig 14 of `corrugation paper`) shows that on Table 1's contact the growth saturates near 14 um at the resonant wavelength after it passes the linear limit, so a deeper limit may never be reached by this wear mechanism";

/// `CrossingReport::status` values.
const ALREADY: &str = "already";
const WITHIN: &str = "within_linear_model";
const BEYOND: &str = "beyond_linear_limit";
const NOT_WITHIN: &str = "not_within_horizon";
const UNKNOWN: &str = "linear_limit_unknown";

/// Why the time to the limit is outside the linear model that ends after
/// `m` passes in the band `band` mm.
fn outside_note(m: f64, band: f64, passes_per_day: f64) -> String {
    if m == 0.0 {
        format!(
            "outside the linear model: the measured roughness is already at or beyond the linear limit of the {band} mm band (where the linearised contact force touches zero), so the linear forecast of the time to the limit is no prediction"
        )
    } else {
        format!(
            "outside the linear model: the forecast reaches the linear limit of the {band} mm band after {m} passes ({:.0} days), before the limit; past it the linear forecast of the time to the limit is no prediction",
            m / passes_per_day
        )
    }
}

/// The crossing `c` as reported, with the end of the linear model `lm`:
/// a crossing at or after the end (or none within the horizon past it) is
/// outside the model, and its passes and days are null (docs/formats.md).
pub(super) fn crossing_report(c: Crossing, passes_per_day: f64, lm: LinearModel) -> CrossingReport {
    let (lm_passes, lm_band) = match lm {
        LinearModel::EndsAfter { passes, band_mm } => (Some(passes), Some(band_mm)),
        _ => (None, None),
    };
    let report = |passes: Option<f64>, status: &'static str, note: Option<String>| CrossingReport {
        passes,
        days: passes.map(|n| n / passes_per_day),
        note,
        status,
        linear_model_passes: lm_passes,
        linear_model_days: lm_passes.map(|n| n / passes_per_day),
        linear_limit_band_mm: lm_band,
    };
    let (m, band) = (lm_passes.unwrap_or(f64::INFINITY), lm_band.unwrap_or(0.0));
    match c {
        Crossing::Already => report(
            Some(0.0),
            ALREADY,
            Some("already at or beyond the limit".into()),
        ),
        Crossing::After(n) if m <= n => {
            report(None, BEYOND, Some(outside_note(m, band, passes_per_day)))
        }
        Crossing::After(n) => report(
            Some(n),
            if lm == LinearModel::Unknown {
                UNKNOWN
            } else {
                WITHIN
            },
            None,
        ),
        Crossing::NotWithin(h) if m <= h => report(
            None,
            BEYOND,
            Some(format!(
                "not reached within the linear model, which ends after {m} passes ({:.0} days) when the {band} mm band reaches its linear limit; past it the forecast is outside the model",
                m / passes_per_day
            )),
        ),
        Crossing::NotWithin(h) => report(
            None,
            NOT_WITHIN,
            Some(format!(
                "not reached within the horizon ({h} passes, {:.1} years)",
                h / passes_per_day / 365.25
            )),
        ),
    }
}

/// Whether crossing `c` lies outside the linear model `lm` (as
/// [`crossing_report`] decides).
fn outside_at(c: Crossing, lm: LinearModel) -> bool {
    match c {
        Crossing::Already => false,
        Crossing::After(n) | Crossing::NotWithin(n) => lm.outside(n),
    }
}

fn crossing_passes(c: Crossing) -> Option<f64> {
    match c {
        Crossing::Already => Some(0.0),
        Crossing::After(n) => Some(n),
        Crossing::NotWithin(_) => None,
    }
}

/// The first band of `used` to reach its level under `g`, and when.
fn first_band(
    g: &LineGrowth,
    used: &[(ThirdOctaveBand, f64)],
    horizon: f64,
) -> (Crossing, Option<f64>) {
    let mut best: (Crossing, Option<f64>) = (Crossing::NotWithin(horizon.ceil()), None);
    for (b, l) in used {
        let c = first_crossing(&|n| g.band_level(b, n), *l, horizon);
        let better = match (crossing_passes(c), crossing_passes(best.0)) {
            (Some(a), Some(bb)) => a < bb,
            (Some(_), None) => true,
            _ => false,
        };
        if better {
            best = (c, Some(b.nominal_mm));
        }
    }
    best
}

/// The time to the limit under the observed speeds (`obs`) and the optimal
/// policy (`opt`), each checked against the end of its linear model
/// (`ends`: observed, optimal); `None` without a limit.
fn time_to_limit(
    inputs: &SiteInputs,
    plan: &Plan,
    (obs, opt): (&LineGrowth, &LineGrowth),
    ends: (LinearModel, LinearModel),
) -> Option<TimeToLimit> {
    let ppd = inputs.passes_per_day;
    let horizon = inputs.horizon_years * 365.25 * ppd;
    let (dlo, dhi) = inputs.depth_band_m;
    let (oc, pc, limit, first) = match inputs.limit.as_ref()? {
        Limit::Depth(lim) => (
            first_crossing(&|n| obs.depth(dlo, dhi, n), *lim, horizon),
            first_crossing(&|n| opt.depth(dlo, dhi, n), *lim, horizon),
            LimitReport::Depth {
                peak_to_peak_mm: report_mm(*lim),
                band_mm: [report_mm(dlo), report_mm(dhi)],
            },
            None,
        ),
        Limit::Spectrum(_) => {
            let (oc, ob) = first_band(obs, &plan.used, horizon);
            let (pc, pb) = first_band(opt, &plan.used, horizon);
            let bands = plan
                .used
                .iter()
                .map(|(b, l)| LimitBand {
                    nominal_mm: b.nominal_mm,
                    level_db: *l,
                })
                .collect();
            let limit = LimitReport::Spectrum {
                file: inputs.labels.limit_spectrum.clone(),
                bands,
            };
            // The first band of a crossing outside the linear model is no
            // prediction either.
            let first = FirstBand {
                observed_nominal_mm: ob.filter(|_| !outside_at(oc, ends.0)),
                optimal_nominal_mm: pb.filter(|_| !outside_at(pc, ends.1)),
            };
            (oc, pc, limit, Some(first))
        }
    };
    Some(TimeToLimit {
        limit,
        first_band: first,
        observed: crossing_report(oc, ppd, ends.0),
        optimal: crossing_report(pc, ppd, ends.1),
        horizon_years: inputs.horizon_years,
    })
}

/// The linear limit at angular frequency `w` (rad/s) under the central
/// 99 % of `mixture`: (amplitude m, band level dB re 1 um), the level being
/// that of a sine of that amplitude (rms = amplitude / sqrt 2), and on a
/// traffic the type that sets it.
fn band_limit(
    tf: &SiteTransfer,
    mixture: &SpeedMixture,
    w: f64,
) -> Option<(f64, f64, Option<String>)> {
    let range = central_range(&mixture.ratios, &mixture.weights);
    let (z, by) = tf.linear_limit_by(range, w).ok()?;
    let z = z?;
    Some((
        z,
        20.0 * (z / (std::f64::consts::SQRT_2 * 1e-6)).log10(),
        by,
    ))
}

/// Passes until the level of band `b` under `g` reaches `limit_db` (0:
/// already; `None`: not within the horizon).
fn limit_passes(
    g: &LineGrowth,
    b: &ThirdOctaveBand,
    limit_db: f64,
    inputs: &SiteInputs,
) -> Option<f64> {
    let horizon = inputs.horizon_years * 365.25 * inputs.passes_per_day;
    crossing_passes(first_crossing(&|n| g.band_level(b, n), limit_db, horizon))
}

/// The band rows of the forecast, and where the linear model ends under
/// the observed speeds and the optimal policy ([`LinearModel::of`] the
/// bands' crossings of their linear limits).
fn band_rows(
    inputs: &SiteInputs,
    plan: &Plan,
    rates: &Rates,
    obs: &LineGrowth,
    opt: &LineGrowth,
) -> (Vec<BandForecast>, (LinearModel, LinearModel)) {
    let v = rates.mean_speed;
    let ppd = inputs.passes_per_day;
    let mut ends: (Vec<Option<f64>>, Vec<Option<f64>>) = (Vec::new(), Vec::new());
    let rows = plan
        .bands
        .iter()
        .map(|b| {
            let wc = std::f64::consts::TAU * v / b.centre_m;
            let ol = band_limit(rates.observed_transfer, rates.observed, wc);
            let pl = band_limit(rates.transfer, rates.optimal, wc);
            let on = ol.as_ref().and_then(|l| limit_passes(obs, b, l.1, inputs));
            let pn = pl.as_ref().and_then(|l| limit_passes(opt, b, l.1, inputs));
            ends.0.push(on);
            ends.1.push(pn);
            BandForecast {
                nominal_mm: b.nominal_mm,
                centre_m: b.centre_m,
                lower_m: b.lower_m,
                upper_m: b.upper_m,
                lines: plan.spectrum.lines_in(b).len(),
                initial_db: level_db(plan.spectrum.band_mean_square(b)),
                centre_frequency_hz: v / b.centre_m,
                observed_db_per_1000_passes_at_centre: DB_PER_NEPER * 1000.0 * rates.observed(wc),
                observed_db_per_1000_passes_peak: DB_PER_NEPER * 1000.0 * obs.peak_rate_in(b),
                optimal_db_per_1000_passes_at_centre: DB_PER_NEPER * 1000.0 * rates.optimal(wc),
                optimal_db_per_1000_passes_peak: DB_PER_NEPER * 1000.0 * opt.peak_rate_in(b),
                contact_filter_warning: !rates.filtered
                    && b.centre_m < inputs.contact_length_m * 2.0,
                linear_limit_amplitude_m: ol.as_ref().map(|l| l.0),
                linear_limit_db: ol.as_ref().map(|l| l.1),
                optimal_linear_limit_amplitude_m: pl.as_ref().map(|l| l.0),
                optimal_linear_limit_db: pl.as_ref().map(|l| l.1),
                linear_limit_traffic: ol.as_ref().and_then(|l| l.2.clone()),
                optimal_linear_limit_traffic: pl.as_ref().and_then(|l| l.2.clone()),
                observed_linear_limit_days: on.map(|n| n / ppd),
                optimal_linear_limit_days: pn.map(|n| n / ppd),
            }
        })
        .collect();
    let known = rates.has_wheel_load;
    let lms = (
        LinearModel::of(known, &plan.bands, &ends.0),
        LinearModel::of(known, &plan.bands, &ends.1),
    );
    (rows, lms)
}

/// The forecast times: now, 1, 2, 5 and 10 years, and the day the
/// observed speeds reach the limit (if within the horizon, within the
/// linear model and not now) or else the day their forecast leaves the
/// linear model (if within the horizon and not now).
fn forecast_days(observed_days: Option<f64>) -> Vec<f64> {
    let mut days: Vec<f64> = vec![0.0, 365.25, 2.0 * 365.25, 5.0 * 365.25, 10.0 * 365.25];
    if let Some(d) = observed_days
        && d > 0.0
        && !days.contains(&d)
    {
        days.push(d);
        days.sort_by(f64::total_cmp);
    }
    days
}

/// Grows the profile's lines under both rates: the forecast at
/// [`forecast_days`], the time to the limit, and the notes on skipped limit
/// bands and on the contact filter.
pub(super) fn forecast(
    inputs: &SiteInputs,
    plan: &Plan,
    rates: &Rates,
    notes: &mut Vec<String>,
) -> Forecasted {
    let step = |w: f64| rates.transfer.relative_step_at(w);
    let v = rates.mean_speed;
    let obs_rate = |w: f64| rates.observed(w);
    let opt_rate = |w: f64| rates.optimal(w);
    let obs = LineGrowth::with_step_at(&plan.spectrum, plan.shortest, v, &step, &obs_rate);
    let opt = LineGrowth::with_step_at(&plan.spectrum, plan.shortest, v, &step, &opt_rate);
    if !plan.skipped.is_empty() {
        notes.push(format!(
            "limit bands not resolved by the profile, ignored: {:?} mm",
            plan.skipped
        ));
    }
    let (bands, ends) = band_rows(inputs, plan, rates, &obs, &opt);
    let ttl = time_to_limit(inputs, plan, (&obs, &opt), ends);
    let ppd = inputs.passes_per_day;
    let observed_days = ttl
        .as_ref()
        .and_then(|t| t.observed.passes)
        .or(ends.0.end())
        .map(|n| n / ppd);
    let days = forecast_days(observed_days);
    let levels = |g: &LineGrowth| -> Vec<Vec<f64>> {
        days.iter()
            .map(|d| {
                plan.bands
                    .iter()
                    .map(|b| g.band_level(b, d * ppd))
                    .collect()
            })
            .collect()
    };
    let (dlo, dhi) = inputs.depth_band_m;
    let depths = |g: &LineGrowth| -> Vec<f64> {
        days.iter()
            .map(|d| g.depth(dlo, dhi, d * ppd) * 1e3)
            .collect()
    };
    let outside =
        |lm: LinearModel| -> Vec<bool> { days.iter().map(|d| lm.outside(d * ppd)).collect() };
    let (observed_db, optimal_db) = (levels(&obs), levels(&opt));
    let forecast = Forecast {
        observed_beyond_linear_limit: beyond(&observed_db, &bands, false),
        optimal_beyond_linear_limit: beyond(&optimal_db, &bands, true),
        observed_depth_outside_linear_model: outside(ends.0),
        optimal_depth_outside_linear_model: outside(ends.1),
        linear_limit_reason: (!rates.has_wheel_load)
            .then(|| crate::growth::limit::NO_WHEEL_LOAD.to_string()),
        contact_filter: rates.filtered.then_some("hertz"),
        profile: ProfileSummary {
            file: inputs.labels.roughness.clone(),
            samples: plan.samples,
            spacing_m: plan.spacing,
            length_m: plan.spectrum.length(),
            depth_band_mm: [report_mm(dlo), report_mm(dhi)],
            peak_to_peak_mm_now: obs.depth(dlo, dhi, 0.0) * 1e3,
        },
        bands,
        observed_db,
        optimal_db,
        observed_peak_to_peak_mm: depths(&obs),
        optimal_peak_to_peak_mm: depths(&opt),
        times_days: days.clone(),
        method: METHOD,
    };
    forecast_notes(inputs, plan, rates, ttl.as_ref(), notes);
    Forecasted {
        forecast,
        time_to_limit: ttl,
        lines: (obs, opt, (dlo, dhi)),
        ends,
    }
}

/// Per time and band of `levels`: whether the level is at or beyond the
/// band's linear limit (the observed speeds', or the optimal policy's).
fn beyond(levels: &[Vec<f64>], bands: &[BandForecast], optimal: bool) -> Vec<Vec<bool>> {
    levels
        .iter()
        .map(|row| {
            row.iter()
                .zip(bands)
                .map(|(&l, b)| {
                    let lim = if optimal {
                        b.optimal_linear_limit_db
                    } else {
                        b.linear_limit_db
                    };
                    lim.is_some_and(|lim| l >= lim)
                })
                .collect()
        })
        .collect()
}

/// The notes of the forecast: the contact filter, and a time to the limit
/// outside the linear model.
fn forecast_notes(
    inputs: &SiteInputs,
    plan: &Plan,
    rates: &Rates,
    ttl: Option<&TimeToLimit>,
    notes: &mut Vec<String>,
) {
    let contact = inputs.contact_length_m;
    if rates.filtered {
        notes.push(format!(
            "the model applies the Hertz contact filter H(k) to the profile seen and the wear laid: the averaging over the contact patch (~{:.2} mm) is in the forecast, so no band is flagged as overstated (contact_filter_warning false throughout)",
            report_mm(contact)
        ));
    } else if plan.bands.iter().any(|b| b.centre_m < 2.0 * contact) {
        notes.push(format!(
            "bands shorter than {} mm are within reach of the contact patch: their forecast growth (K_b per pass) ignores the contact filter the model lacks",
            2.0 * report_mm(contact)
        ));
    }
    if ttl.is_some_and(|t| t.observed.status == BEYOND || t.optimal.status == BEYOND) {
        notes.push(LIMIT_OUTSIDE_NOTE.into());
    }
}
