//! The wavelength bands of EN 13231-3 (rail acceptance: longitudinal
//! profile, 10-30, 30-100, 100-300 and 300-1000 mm) in a site assessment:
//! per band the peak growth per (train) pass and its wavelength, under the
//! observed speeds and the optimal policy; with a profile the peak-to-peak
//! depth of the profile band-limited to the band now and at the forecast
//! times ([`LineGrowth::depth`]); with `en13231_limits_mm` the time to each
//! band's limit ([`first_crossing`]). The standard's numeric limits are not
//! defaulted (docs/model.md, "Site assessment").

use crate::optimize::SpeedMixture;

use super::dynamics::SiteTransfer;
use super::forecast::crossing_report;
use super::inputs::EN13231_BANDS_MM;
use super::report::{En13231Band, LinearModel};
use super::{LineGrowth, first_crossing};

/// The growth of the site at one set of speeds: ln g(w) per real pass.
pub(super) struct Speeds<'a> {
    pub transfer: &'a SiteTransfer,
    pub mixture: &'a SpeedMixture,
    pub wear_acceleration: f64,
}

/// The grid of a scan over wavelengths [lo, hi] (m) at mean speed `v`:
/// angular frequencies from 2 pi v / hi, each the last times
/// exp(`step_at(w)`), to 2 pi v / lo (both ends included).
pub(super) fn scan_grid(v: f64, lo: f64, hi: f64, step_at: &dyn Fn(f64) -> f64) -> Vec<f64> {
    let tau = std::f64::consts::TAU;
    let (w_lo, w_hi) = (tau * v / hi, tau * v / lo);
    let mut grid = vec![w_lo];
    let mut w = w_lo;
    while w < w_hi {
        w = (w * step_at(w).exp()).min(w_hi);
        grid.push(w);
    }
    grid
}

/// The largest ln g per real pass over wavelengths [lo, hi] (m) at mean
/// speed `v`: (value, wavelength m, points), on [`scan_grid`] at the
/// forecast's relative step ([`SiteTransfer::relative_step_at`], which
/// resolves a train's phases).
pub(super) fn peak_in(s: &Speeds, v: f64, lo: f64, hi: f64) -> (f64, f64, usize) {
    use crate::numeric::par;
    let grid = scan_grid(v, lo, hi, &|w| s.transfer.relative_step_at(w));
    // The first of the largest values, folded in order (rayon's ordered
    // reduce gave the same: a NaN never replaces the -inf start).
    let (value, w) = par::map(grid.len(), &|i| {
        let w = grid[i];
        (
            s.mixture.expected_log_gain(s.transfer, w) / s.wear_acceleration,
            w,
        )
    })
    .into_iter()
    .fold(
        (f64::NEG_INFINITY, 0.0),
        |a, b| if b.0 > a.0 { b } else { a },
    );
    (value, std::f64::consts::TAU * v / w, grid.len())
}

/// What the forecast gives the bands: the line growth under both speeds,
/// the times, the passes a day, the horizon (passes) and where the linear
/// model ends.
pub(super) struct Lines<'a> {
    pub observed: &'a LineGrowth,
    pub optimal: &'a LineGrowth,
    pub times_days: &'a [f64],
    pub passes_per_day: f64,
    pub horizon_passes: f64,
    pub ends: (LinearModel, LinearModel),
}

/// Whether the profile of `g` resolves [lo, hi] (m): at least 4 samples
/// a wavelength, at most a third of its length, every line grown.
fn resolves(g: &LineGrowth, lo: f64, hi: f64) -> bool {
    let sp = g.spectrum();
    let l = sp.length();
    lo >= 4.0 * sp.spacing && hi <= l / 3.0 && (l / lo).floor() as usize <= g.lines()
}

/// The EN 13231-3 bands of a site: the peaks under `observed` and
/// `optimal` (mean speed `v`), and with the forecast's `lines` the depths
/// and the times to `limits_m` (m, one a band).
pub(super) fn en13231_bands(
    observed: &Speeds,
    optimal: &Speeds,
    v: f64,
    lines: Option<&Lines>,
    limits_m: Option<[f64; 4]>,
) -> Vec<En13231Band> {
    EN13231_BANDS_MM
        .iter()
        .enumerate()
        .map(|(i, &[lo_mm, hi_mm])| {
            let (lo, hi) = (lo_mm * 1e-3, hi_mm * 1e-3);
            let sampled = lines
                .filter(|l| resolves(l.observed, lo, hi))
                .and_then(|l| {
                    let o = l.observed.peak_in_wavelengths(lo, hi)?;
                    let p = l.optimal.peak_in_wavelengths(lo, hi)?;
                    Some((o, p))
                });
            let ((ov, ow), (pv, pw), n) = match sampled {
                Some((o, p)) => (o, p, None),
                None => {
                    let (ov, ow, n) = peak_in(observed, v, lo, hi);
                    let (pv, pw, _) = peak_in(optimal, v, lo, hi);
                    ((ov, ow), (pv, pw), Some(n))
                }
            };
            let mut band = En13231Band {
                band_mm: [lo_mm, hi_mm],
                observed_peak_log_gain_per_pass: ov,
                observed_peak_wavelength_m: ow,
                optimal_peak_log_gain_per_pass: pv,
                optimal_peak_wavelength_m: pw,
                scan_points: n,
                resolved: None,
                note: Some("no roughness profile: the depths need one".into()),
                observed_peak_to_peak_mm: None,
                optimal_peak_to_peak_mm: None,
                limit_mm: limits_m.map(|l| l[i] * 1e3),
                observed_limit: None,
                optimal_limit: None,
            };
            if let Some(lines) = lines {
                with_depths(&mut band, lines, (lo, hi), limits_m.map(|l| l[i]));
            }
            band
        })
        .collect()
}

/// The depths of `band` ([lo, hi] m) at the forecast times and the times
/// to its limit `limit` (m), where the profile resolves it.
fn with_depths(band: &mut En13231Band, lines: &Lines, (lo, hi): (f64, f64), limit: Option<f64>) {
    let ok = resolves(lines.observed, lo, hi);
    band.resolved = Some(ok);
    if !ok {
        let sp = lines.observed.spectrum();
        band.note = Some(format!(
            "not resolved by the profile ({} samples at {} m resolve {:.1} to {:.1} mm): no depth",
            sp.samples,
            sp.spacing,
            4.0 * sp.spacing * 1e3,
            sp.length() / 3.0 * 1e3
        ));
        return;
    }
    band.note = None;
    let ppd = lines.passes_per_day;
    let depths = |g: &LineGrowth| -> Vec<f64> {
        lines
            .times_days
            .iter()
            .map(|d| g.depth(lo, hi, d * ppd) * 1e3)
            .collect()
    };
    band.observed_peak_to_peak_mm = Some(depths(lines.observed));
    band.optimal_peak_to_peak_mm = Some(depths(lines.optimal));
    if let Some(lim) = limit {
        let when = |g: &LineGrowth, lm: LinearModel| {
            let c = first_crossing(&|n| g.depth(lo, hi, n), lim, lines.horizon_passes);
            crossing_report(c, ppd, lm)
        };
        band.observed_limit = Some(when(lines.observed, lines.ends.0));
        band.optimal_limit = Some(when(lines.optimal, lines.ends.1));
    }
}
