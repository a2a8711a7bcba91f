//! The figures of a site's plot (`site.png`), side by side: the growth per
//! 1000 passes against wavelength, with a profile the one-third-octave
//! spectrum now and at the last forecast time (with the limit spectrum and
//! the linear limit), and the depth over time
//! ([`SiteAssessment::depth_figure`]). Pure data: the command line draws
//! them.

use crate::figures::{Curve, CurveStyle, Figure, LogAxis, Scale};

use super::Forecast;
use super::report::{LimitReport, SiteAssessment};

use super::figure::{LIMIT, LINEAR_LIMIT, MEASURED, OBSERVED, OPTIMAL};

/// Points of the growth curve over 20-200 mm (log-spaced).
const GROWTH_POINTS: usize = 600;

impl SiteAssessment {
    /// The figures of the site's plot, left to right: the growth per 1000
    /// passes ([`SiteAssessment::growth_figure`]), and with a profile the
    /// spectrum ([`SiteAssessment::spectrum_figure`]) and the depth over
    /// time ([`SiteAssessment::depth_figure`]).
    pub fn plot_figures(&self) -> Vec<Figure> {
        let mut out = vec![self.growth_figure()];
        out.extend(self.spectrum_figure());
        out.extend(self.depth_figure());
        out
    }

    /// Growth per 1000 passes (dB, [`SiteAssessment::growth_db_per_1000_passes`])
    /// against wavelength, 20 mm to 200 mm, under the observed speeds and
    /// the optimal policy; the y axis symmetric about zero at 1.2 times the
    /// observed peak.
    pub fn growth_figure(&self) -> Figure {
        let lam: Vec<f64> = (0..=GROWTH_POINTS)
            .map(|k| 0.02 * 10f64.powf(k as f64 / GROWTH_POINTS as f64))
            .collect();
        let g = self.growth_db_per_1000_passes(&lam);
        let mm: Vec<f64> = lam.iter().map(|l| l * 1e3).collect();
        let mut fig = Figure::new(
            "site_growth",
            "growth per 1000 passes",
            "wavelength, mm",
            "dB per 1000 passes",
        );
        for (label, y, color) in [
            (
                format!("observed (G_r {:.3e})", self.observed.growth_rate),
                g.observed_db.clone(),
                OBSERVED,
            ),
            (
                format!("optimal (G_r {:.3e})", self.optimal.growth_rate),
                g.optimal_db,
                OPTIMAL,
            ),
        ] {
            fig.curves
                .push(Curve::new(label, mm.clone(), y, CurveStyle::Line, color));
        }
        let ymax = g.observed_db.iter().copied().fold(0.0, f64::max) * 1.2;
        fig.y_limits = (ymax > 0.0).then_some((-ymax, ymax));
        fig
    }

    /// The one-third-octave spectrum (dB re 1 um) against the band centre
    /// (mm, on a log10 axis): measured now, and at the last forecast time under the
    /// observed speeds and the optimal policy; the linear limit of each band
    /// under the observed speeds where the model has a wheel load, and a
    /// limit spectrum where it is the limit. `None` without a profile.
    pub fn spectrum_figure(&self) -> Option<Figure> {
        let f = self.forecast.as_ref()?;
        let xs: Vec<f64> = f.bands.iter().map(|b| b.centre_m * 1e3).collect();
        let t_last = f.times_days.len() - 1;
        let last_day = f.times_days[t_last];
        let mut fig = Figure::new(
            "site_spectrum",
            "roughness spectrum, one-third octaves",
            "wavelength, mm",
            "level, dB re 1 um",
        );
        let line = |label: String, v: &[f64], color| {
            Curve::new(label, xs.clone(), v.to_vec(), CurveStyle::Line, color)
        };
        fig.curves = vec![
            line("measured now".into(), &f.observed_db[0], MEASURED),
            line(
                format!("observed speeds, {last_day:.0} days"),
                &f.observed_db[t_last],
                OBSERVED,
            ),
            line(
                format!("optimal policy, {last_day:.0} days"),
                &f.optimal_db[t_last],
                OPTIMAL,
            ),
        ];
        fig.curves.extend(linear_limit_curve(f, &xs));
        fig.curves.extend(self.limit_spectrum_curve(f, &xs));
        fig.x_scale = LogAxis::fit(xs).map_or(Scale::Linear, Scale::Log10);
        Some(fig)
    }

    /// A limit spectrum's band levels at the forecast's bands, where it is
    /// the limit.
    fn limit_spectrum_curve(&self, f: &Forecast, xs: &[f64]) -> Option<Curve> {
        let Some(LimitReport::Spectrum { bands, .. }) =
            self.time_to_limit.as_ref().map(|t| &t.limit)
        else {
            return None;
        };
        let (x, y): (Vec<f64>, Vec<f64>) = xs
            .iter()
            .zip(&f.bands)
            .filter_map(|(&x, b)| {
                bands
                    .iter()
                    .find(|l| l.nominal_mm == b.nominal_mm)
                    .map(|l| (x, l.level_db))
            })
            .unzip();
        (!x.is_empty()).then(|| Curve::new("limit spectrum", x, y, CurveStyle::Line, LIMIT))
    }
}

/// The band levels of the linear limit under the observed speeds, where
/// the model has a wheel load: the forecast above this line is outside the
/// linear model.
fn linear_limit_curve(f: &Forecast, xs: &[f64]) -> Option<Curve> {
    let (x, y): (Vec<f64>, Vec<f64>) = xs
        .iter()
        .zip(&f.bands)
        .filter_map(|(&x, b)| b.linear_limit_db.map(|l| (x, l)))
        .unzip();
    (!x.is_empty()).then(|| {
        Curve::new(
            "linear limit (observed speeds): above it, outside the model",
            x,
            y,
            CurveStyle::Line,
            LINEAR_LIMIT,
        )
    })
}
