//! What the assessment takes from the inputs before any growth: the speed
//! log screened and checked ([`screened_speeds`], [`screened_log`]), the
//! band searched on a track ([`track_band`]) and its check against a
//! measured receptance's band ([`within_measured`]); where an assessment
//! is ([`SiteProgress`]).

use crate::error::{Error, Result};
use crate::growth::receptance::Band;
use crate::growth::track_report::support_of;
use crate::optimize;
use crate::speed::SpeedDistribution;

use super::inputs::{SiteInputs, in_context};
use super::screen::{Screened, screen};

/// Checks the speeds (at least 2, each finite and > 0, one row each where
/// rows are given) and screens them for outliers.
pub(super) fn screened_speeds(inputs: &SiteInputs) -> Result<Screened> {
    screened_log(
        &inputs.speeds,
        &inputs.speed_rows,
        &inputs.labels.speeds_log,
    )
}

/// [`screened_speeds`] of the log `v` with rows `rows` labelled `label`.
pub(super) fn screened_log(v: &[f64], rows: &[usize], label: &str) -> Result<Screened> {
    if v.len() < 2 {
        return Err(in_context(
            Error::invalid("speeds", v.len(), "at least 2 observed speeds are needed"),
            label,
        ));
    }
    if !rows.is_empty() && rows.len() != v.len() {
        return Err(Error::invalid(
            "speed_rows",
            rows.len(),
            format!("need one row per speed ({}) or none", v.len()),
        ));
    }
    if let Some(k) = v.iter().position(|x| !(x.is_finite() && *x > 0.0)) {
        return Err(in_context(
            Error::invalid(
                format!("speed of row {}", rows.get(k).copied().unwrap_or(k + 1)),
                v[k],
                "a pass speed must be a finite number of m/s > 0",
            ),
            label,
        ));
    }
    let screened = screen(v, rows);
    let median = screened.rule.median_kmh / 3.6;
    if median > MAX_MEDIAN_SPEED {
        return Err(in_context(
            Error::invalid(
                "median speed",
                format!("{:.1} km/h", median * 3.6),
                format!(
                    "faster than any train ({MAX_MEDIAN_SPEED} m/s, {:.0} km/h, is above the rail speed record of 574.8 km/h): check the unit (a column `speed` and bare numbers are read in km/h unless the speed unit says ms; speed_kmh, speed_ms name it)",
                    MAX_MEDIAN_SPEED * 3.6
                ),
            ),
            label,
        ));
    }
    Ok(screened)
}

/// Fastest plausible median pass speed of a log, m/s (576 km/h): above
/// the rail speed record, so a log beyond it is in the wrong unit.
pub const MAX_MEDIAN_SPEED: f64 = 160.0;

/// `band` checked against the band `measured` (Hz) where the site's
/// receptances are measured (a track's, [`measured_band`](crate::growth::track_report::measured_band), or a train's
/// wheels', [`train_measured_band`](crate::growth::track_report::train_measured_band)): every wheel frequency x f it needs,
/// for f in `band` and the speed ratios x of `dist`, must have been
/// measured (a measured receptance is not extrapolated); refused, naming
/// both bands, before any work.
pub(super) fn within_measured(
    band: Band,
    measured: Option<(f64, f64)>,
    dist: &SpeedDistribution,
) -> Result<Band> {
    let Some((lo, hi)) = measured else {
        return Ok(band);
    };
    let (xlo, xhi) = support_of(std::slice::from_ref(dist));
    let (need_lo, need_hi) = (band.fmin_hz * xlo, band.fmax_hz * xhi);
    if need_lo < lo * (1.0 - 1e-12) || need_hi > hi * (1.0 + 1e-12) {
        return Err(Error::refused(format!(
            "the site needs the wheel's frequencies {need_lo:.4} to {need_hi:.4} Hz (its band \
             {:.1} to {:.1} Hz of mean-speed frequencies, up to the profile's shortest wavelength, at \
             the observed speed ratios {xlo:.4} to {xhi:.4}), and the measured receptance holds \
             {lo} to {hi} Hz only (it is not extrapolated): measure a wider band",
            band.fmin_hz, band.fmax_hz
        )));
    }
    Ok(band)
}

/// The band of mean-speed frequencies searched on a track: the growth
/// analysis's default (20-3000 Hz), its top raised to the profile's
/// shortest grown wavelength where that is higher.
pub(super) fn track_band(inputs: &SiteInputs, mean_speed: f64) -> Band {
    let d = Band::default();
    let top = inputs
        .profile
        .as_ref()
        .map_or(0.0, |p| mean_speed / (2.0 * p.spacing));
    Band {
        fmin_hz: d.fmin_hz,
        fmax_hz: d.fmax_hz.max(top),
    }
}

/// Where [`assess_with_progress`](super::assess_with_progress) is (for a progress display).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SiteProgress {
    /// Growth under the observed speeds.
    ObservedGrowth,
    /// The optimal policy and its comparisons.
    Policy(optimize::Progress),
    /// The spectrum forecast and the time to the limit.
    Forecast,
}
