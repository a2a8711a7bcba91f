//! The depth figure of a site assessment: the peak-to-peak depth of the
//! depth band over time on a log10 axis, so that the limit, the linear
//! limit and the forecast are all visible however far apart they lie; the
//! forecast past the end of the linear model is a separate, dashed curve.

use crate::figures::{Curve, CurveStyle, Figure, LogAxis, Scale};

use super::LineGrowth;
use super::report::{LimitReport, LinearModel, SiteAssessment};

/// Points of each depth curve over the figure's time span.
const POINTS: usize = 60;

/// The extrapolation past the linear model is drawn up to this many times
/// the largest of the limit, the linear limit and the forecast within the
/// model (the axis is held there; the figure's data keeps the values).
const EXTRAPOLATION_SPAN: f64 = 1e3;

/// Colour indices of the site's figures (the chart's palette), shared by
/// the depth figure and the others of `site.png` (`super::plot`).
pub(super) const OPTIMAL: usize = 0;
pub(super) const OBSERVED: usize = 1;
pub(super) const LIMIT: usize = 2;
pub(super) const MEASURED: usize = 3;
pub(super) const LINEAR_LIMIT: usize = 4;

impl SiteAssessment {
    /// The peak-to-peak depth (mm) of the depth band against days of
    /// traffic ([`LineGrowth::depth`]), under the observed speeds and the
    /// optimal policy, from now to 1.5 times the last forecast time (at most
    /// the horizon), on a log10 y axis ([`Scale::Log10`]). Each curve is
    /// split where its linear model ends (the first pass at which a band
    /// reaches its linear limit, `time_to_limit.*.linear_model_passes`):
    /// solid within it, dashed past it (labelled an extrapolation, outside
    /// the model). A depth limit is drawn as a line, and so is the linear
    /// limit as a depth: 2 Z_lim, the peak-to-peak of a sine at the linear
    /// limit amplitude Z_lim of the critical band of the depth band under
    /// the observed speeds (the one whose level at the last forecast time is
    /// highest above, or least below, its linear limit). `None` without a
    /// profile.
    pub fn depth_figure(&self) -> Option<Figure> {
        let f = self.forecast.as_ref()?;
        let c = &self.curves;
        let (obs, opt, (lo, hi)) = c.lines.as_ref()?;
        let last = f.times_days.last().copied().unwrap_or(0.0);
        let span = (1.5 * last).min(c.horizon_days).max(1.0);
        let mut fig = Figure::new(
            "site_depth",
            format!(
                "peak-to-peak depth, {}-{} mm band",
                f.profile.depth_band_mm[0], f.profile.depth_band_mm[1]
            ),
            "days",
            "depth, mm",
        );
        let ppd = c.passes_per_day;
        for (name, g, lm, color) in [
            ("observed speeds", obs, c.ends.0, OBSERVED),
            ("optimal policy", opt, c.ends.1, OPTIMAL),
        ] {
            fig.curves
                .extend(depth_curves(name, g, (*lo, *hi), lm, (span, ppd), color));
        }
        if let Some(LimitReport::Depth {
            peak_to_peak_mm: d, ..
        }) = self.time_to_limit.as_ref().map(|t| &t.limit)
        {
            let label = format!("limit {d} mm");
            fig.curves
                .push(level(label, *d, span, CurveStyle::Line, LIMIT));
        }
        let linear = critical_band(f, (*lo, *hi));
        if let Some((d, band)) = linear {
            let label = format!("linear limit 2 Z_lim {d:.2e} mm ({band} mm band)");
            fig.curves
                .push(level(label, d, span, CurveStyle::Dashed, LINEAR_LIMIT));
        }
        fig.y_scale = Scale::Log10(depth_axis(&fig.curves));
        fig.note = Some(match c.ends.0 {
            LinearModel::Unknown => "log10 depth axis; the model has no wheel_load, so the linear limit is unknown and the forecast is not checked against it".into(),
            _ => "log10 depth axis; dashed: the linear forecast past the first band's linear limit, outside the model (an extrapolation, not a prediction)".into(),
        });
        Some(fig)
    }
}

/// The critical band of the depth band [`lo`, `hi`] (m): the greatest
/// observed level at the last forecast time less the band's linear limit
/// (dB); its 2 Z_lim (mm) and nominal wavelength (mm). `None` without
/// linear limits.
fn critical_band(f: &super::Forecast, (lo, hi): (f64, f64)) -> Option<(f64, f64)> {
    let last = f.observed_db.last()?;
    f.bands
        .iter()
        .zip(last)
        .filter(|(b, _)| b.centre_m >= lo && b.centre_m <= hi)
        .filter_map(|(b, l)| {
            let (z, db) = (b.linear_limit_amplitude_m?, b.linear_limit_db?);
            Some((l - db, 2e3 * z, b.nominal_mm))
        })
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, d, band)| (d, band))
}

/// The depth curve of one set of speeds, split at the end of its linear
/// model `lm`: (days, mm) on [0, span] days at `POINTS` + 1 times and at the
/// end itself; within the model (solid), and past it (dashed) where the
/// span reaches it.
fn depth_curves(
    name: &str,
    g: &LineGrowth,
    (lo, hi): (f64, f64),
    lm: LinearModel,
    (span, ppd): (f64, f64),
    color: usize,
) -> Vec<Curve> {
    let mut days: Vec<f64> = (0..=POINTS)
        .map(|k| span * k as f64 / POINTS as f64)
        .collect();
    let end = lm.end().map(|n| n / ppd).filter(|d| *d <= span);
    if let Some(d) = end
        && !days.contains(&d)
    {
        days.push(d);
        days.sort_by(f64::total_cmp);
    }
    let depth = |d: f64| g.depth(lo, hi, d * ppd) * 1e3;
    let (within, past): (Vec<f64>, Vec<f64>) = match end {
        Some(e) => (
            days.iter().copied().filter(|d| *d <= e).collect(),
            days.iter().copied().filter(|d| *d >= e).collect(),
        ),
        None => (days, Vec::new()),
    };
    let mut out = Vec::new();
    if within.len() > 1 {
        let y = within.iter().map(|&d| depth(d)).collect();
        out.push(Curve::new(name, within, y, CurveStyle::Line, color));
    }
    if past.len() > 1 {
        let y = past.iter().map(|&d| depth(d)).collect();
        let label = format!("{name}, outside the model (past the linear limit)");
        out.push(Curve::new(label, past, y, CurveStyle::Dashed, color));
    }
    out
}

/// A horizontal line at `value` over [0, span] days.
fn level(label: String, value: f64, span: f64, style: CurveStyle, color: usize) -> Curve {
    Curve::new(label, vec![0.0, span], vec![value, value], style, color)
}

/// The decades of the depth axis: every value of the figure, those of the
/// extrapolation (dashed depth curves) held to [`EXTRAPOLATION_SPAN`] times
/// the largest other value.
fn depth_axis(curves: &[Curve]) -> LogAxis {
    let dashed = |c: &Curve| c.style == CurveStyle::Dashed && c.color != LINEAR_LIMIT;
    let top = curves
        .iter()
        .filter(|c| !dashed(c))
        .flat_map(|c| c.y.iter().copied())
        .filter(|v| v.is_finite())
        .fold(0.0, f64::max);
    let cap = EXTRAPOLATION_SPAN * top;
    let values = curves.iter().flat_map(|c| {
        let held = dashed(c) && top > 0.0;
        c.y.iter().map(move |&v| if held { v.min(cap) } else { v })
    });
    LogAxis::fit(values).unwrap_or(LogAxis { lo: -3, hi: 0 })
}
