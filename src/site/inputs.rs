//! The inputs of a site assessment, typed and in SI units
//! ([`SiteInputs`], with the limit, the policy and the labels), their
//! checks, and the context an error is set in. Read by the assessment
//! (`assess.rs`) and the forecast (`forecast.rs`) alike.

use crate::error::{Error, Message, Piece, Result, require_positive};
use crate::roughness::{Profile, ThirdOctaveBand};

use super::dynamics::SiteDynamics;

/// The limit the forecast is held against.
#[derive(Debug, Clone, PartialEq)]
pub enum Limit {
    /// Peak-to-peak depth (m) of the profile band-limited to the depth band.
    Depth(f64),
    /// Band levels (dB re 1 um) on standard one-third-octave bands: reached
    /// when the first band reaches its level.
    Spectrum(Vec<(ThirdOctaveBand, f64)>),
}

/// The bands of EN 13231-3, [lo, hi] mm.
pub const EN13231_BANDS_MM: [[f64; 2]; 4] =
    [[10.0, 30.0], [30.0, 100.0], [100.0, 300.0], [300.0, 1000.0]];

/// Plausible depth limits of a band, mm: a corrugation limit is tens of
/// micrometres to tenths of a millimetre; outside [0.001, 1] a value is a
/// unit slip (micrometres or metres written as millimetres).
pub const EN13231_LIMIT_RANGE_MM: (f64, f64) = (0.001, 1.0);

/// Most wheel passes a day over one rail position (a wheel every 0.086 s,
/// all day): a larger figure is a slip, not traffic.
pub const MAX_PASSES_PER_DAY: f64 = 1e6;

/// Longest forecast horizon, years.
pub const MAX_HORIZON_YEARS: f64 = 1000.0;

/// Names of the inputs, for the report and the errors (file names at the
/// command line); empty where not known.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SiteLabels {
    /// The site description, if any.
    pub site: Option<String>,
    /// The model.
    pub model: String,
    /// The speed log.
    pub speeds_log: String,
    /// The roughness profile.
    pub roughness: String,
    /// The limit spectrum.
    pub limit_spectrum: String,
}

/// Limits of the optimal policy; `None` ratios default to the observed
/// range.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SitePolicy {
    /// Lowest speed ratio (default: the 0.5 % quantile of the kept
    /// speeds over their mean).
    pub min_ratio: Option<f64>,
    /// Highest speed ratio (default: the 99.5 % quantile of the kept
    /// speeds over their mean).
    pub max_ratio: Option<f64>,
    /// Cap on the standard deviation of the speed ratio.
    pub max_std: Option<f64>,
    /// Speed-holding precision (std of the speed ratio), >= 0.
    pub speed_precision: f64,
}

/// The inputs of a site assessment, parsed and in SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct SiteInputs {
    /// The model (modal, or a track); its mean speed is replaced by the
    /// observed mean.
    pub model: SiteDynamics,
    /// Observed pass speeds, m/s (at least two, each > 0), in log order.
    /// Rows far from the bulk are left out of every result (see the
    /// module documentation of [`crate::site`], "Measured data"). With a
    /// traffic ([`SiteDynamics::Traffic`]) each type carries its own log
    /// and this is the site's log if one was given (else empty), unused.
    pub speeds: Vec<f64>,
    /// The row of each speed (the line of the file, as
    /// [`crate::formats::parse_speed_log_rows`] gives it), for the report
    /// of the rows left out; empty: the speeds are rows 1, 2, ...
    pub speed_rows: Vec<usize>,
    /// The measured roughness profile, if any.
    pub profile: Option<Profile>,
    /// The limit, if any (needs a profile).
    pub limit: Option<Limit>,
    /// Wheel passes per day over the site (with a train, train passes;
    /// with a traffic, N = sum n_i of its types).
    pub passes_per_day: f64,
    /// Wavelength band [lo, hi] of the peak-to-peak depth, m.
    pub depth_band_m: (f64, f64),
    /// Contact patch length, m: bands shorter than twice it carry the
    /// contact-filter warning.
    pub contact_length_m: f64,
    /// Forecast horizon, years of 365.25 days.
    pub horizon_years: f64,
    /// Limits of the optimal policy.
    pub policy: SitePolicy,
    /// Names of the inputs.
    pub labels: SiteLabels,
    /// Peak-to-peak depth limits (m) of the EN 13231-3 bands 10-30,
    /// 30-100, 100-300, 300-1000 mm, if any (needs a profile; none
    /// defaulted).
    pub en13231_limits_m: Option<[f64; 4]>,
}

impl SiteInputs {
    /// Inputs with the command line's defaults: no profile and no limit,
    /// depth band 10-100 mm, contact length 12.5 mm (twice Table 1's Hertz
    /// semi-axis), horizon 50 years, policy within the observed range.
    pub fn new(model: impl Into<SiteDynamics>, speeds: Vec<f64>, passes_per_day: f64) -> Self {
        SiteInputs {
            model: model.into(),
            speeds,
            speed_rows: Vec::new(),
            profile: None,
            limit: None,
            passes_per_day,
            depth_band_m: (10.0 * 1e-3, 100.0 * 1e-3),
            contact_length_m: 12.5 * 1e-3,
            horizon_years: 50.0,
            policy: SitePolicy::default(),
            labels: SiteLabels::default(),
            en13231_limits_m: None,
        }
    }

    /// Each speed log's mean (m/s) beside the mean speed of the model it
    /// drives, for the plausibility check of the observed mean
    /// ([`crate::plausible::check_observed_mean`]): `(log label, observed
    /// mean, model mean)`, one per traffic type with a traffic
    /// ([`SiteDynamics::Traffic`]), else the site's log. A mean that is NaN
    /// or above [`crate::modal::MAX_MEAN_SPEED`] is left out: the
    /// assessment refuses it by that rule, with its own message.
    ///
    /// # Example
    ///
    /// ```
    /// use corrugation::site::SiteInputs;
    /// let inputs = SiteInputs::new(corrugation::physical::table1_model(), vec![20.0, 22.0], 100.0);
    /// let means = inputs.observed_means();
    /// assert_eq!((means[0].1, means[0].2), (21.0, 22.22));
    /// ```
    pub fn observed_means(&self) -> Vec<(String, f64, f64)> {
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
        let logs: Vec<(String, f64, f64)> = match &self.model {
            SiteDynamics::Traffic(t) => t
                .types
                .iter()
                .map(|ty| {
                    let model_mean = t.track.transfer.mean_speed();
                    (ty.speeds_log.clone(), mean(&ty.speeds), model_mean)
                })
                .collect(),
            m => vec![(
                self.labels.speeds_log.clone(),
                mean(&self.speeds),
                m.mean_speed(),
            )],
        };
        logs.into_iter()
            .filter(|(_, m, _)| !m.is_nan() && *m <= crate::modal::MAX_MEAN_SPEED)
            .collect()
    }

    pub(super) fn validate(&self) -> Result<()> {
        require_positive("passes_per_day", self.passes_per_day)?;
        require_positive("contact_length_m", self.contact_length_m)?;
        require_positive("horizon_years", self.horizon_years)?;
        if self.passes_per_day > MAX_PASSES_PER_DAY {
            return Err(Error::invalid(
                "passes_per_day",
                self.passes_per_day,
                format!(
                    "must be at most {MAX_PASSES_PER_DAY:e}: more than a wheel every 0.1 s all day is not traffic over one rail position (count wheel passes: trains a day x axles)"
                ),
            ));
        }
        if self.horizon_years > MAX_HORIZON_YEARS {
            return Err(Error::invalid(
                "horizon_years",
                self.horizon_years,
                format!(
                    "must be at most {MAX_HORIZON_YEARS}: a rail is ground or renewed within decades, and the linear model's forecast means nothing past that"
                ),
            ));
        }
        let (lo, hi) = self.depth_band_m;
        if !(lo > 0.0 && hi > lo && hi.is_finite()) {
            return Err(Error::invalid(
                "depth_band_m",
                format!("{lo},{hi}"),
                "need 0 < LO < HI",
            ));
        }
        match &self.limit {
            Some(Limit::Depth(d)) => require_positive("limit depth (m)", *d)?,
            Some(Limit::Spectrum(bands)) => {
                if bands.is_empty() {
                    return Err(Error::invalid("limit spectrum", 0, "no bands"));
                }
                if let Some((b, l)) = bands.iter().find(|(_, l)| !l.is_finite()) {
                    return Err(Error::invalid(
                        format!("limit spectrum, {} mm band", b.nominal_mm),
                        l,
                        "must be finite",
                    ));
                }
            }
            None => {}
        }
        if let Some(l) = &self.en13231_limits_m {
            check_en13231_limits(l, 1e-3, "en13231_limits_m")?;
            if self.profile.is_none() {
                return Err(Error::invalid(
                    "en13231_limits_m",
                    "given",
                    "the EN 13231-3 band limits need a measured profile to start from",
                ));
            }
        }
        if self.limit.is_some() && self.profile.is_none() {
            return Err(Error::invalid(
                "limit",
                "given",
                "a limit needs a measured profile to start from",
            ));
        }
        Ok(())
    }
}

/// Checks the EN 13231-3 band limits `l` (their unit `mm` millimetres:
/// 1 for mm, 1e-3 for m), each finite and within
/// [`EN13231_LIMIT_RANGE_MM`]; a value outside names the unit slip
/// it looks like. `key` names the list (`en13231_limits_mm[2]`).
pub(super) fn check_en13231_limits(l: &[f64; 4], mm: f64, key: &str) -> Result<()> {
    let (lo, hi) = EN13231_LIMIT_RANGE_MM;
    for (i, &v) in l.iter().enumerate() {
        let x = v / mm;
        let band = EN13231_BANDS_MM[i];
        let field = format!("{key}[{i}] ({}-{} mm band)", band[0], band[1]);
        if !(x.is_finite() && x > 0.0) {
            return Err(Error::invalid(field, v, "must be a finite depth > 0"));
        }
        let slip = if x > hi {
            format!(
                "above {hi} mm, deeper than any corrugation limit: micrometres written as millimetres? ({x} um = {} mm)",
                x * 1e-3
            )
        } else if x < lo {
            format!(
                "below {lo} mm (1 um), shallower than any roughness instrument resolves as a limit: metres written as millimetres? ({x} m = {} mm)",
                x * 1e3
            )
        } else {
            continue;
        };
        return Err(Error::invalid(
            field,
            v,
            format!("a plausible band limit is {lo} to {hi} mm peak to peak; {slip}"),
        ));
    }
    Ok(())
}

/// `context: ` before the field (or what) of an error, so that it reads
/// `context: field = value: reason`.
pub(super) fn in_context(e: Error, context: &str) -> Error {
    if context.is_empty() {
        return e;
    }
    match e {
        // The field stays a piece of its own (a front end names it).
        Error::InvalidParameter {
            field,
            value,
            reason,
        } => {
            let mut pieces = vec![
                Piece::Text(format!("{context}: ")),
                Piece::Field(field),
                Piece::Text(format!(" = {value}: ")),
            ];
            pieces.extend(reason.pieces().iter().cloned());
            Error::Refused {
                message: Message::from_pieces(pieces),
            }
        }
        Error::Parse { what, reason } => Error::Parse {
            what: format!("{context}: {what}"),
            reason,
        },
        Error::Accuracy { reason } => Error::Accuracy {
            reason: format!("{context}: {reason}"),
        },
        Error::Refused { message } => Error::Refused {
            message: message.prefixed(&format!("{context}: ")),
        },
        e @ Error::Cancelled { .. } => e,
        Error::Line {
            what,
            line,
            column,
            reason,
        } => Error::Line {
            what: format!("{context}: {what}"),
            line,
            column,
            reason,
        },
    }
}
