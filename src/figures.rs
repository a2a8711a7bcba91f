//! Figure data: what a chart shows, independent of how it is drawn. The
//! paper's figures are computed into these types by [`crate::paper`]; the
//! command line renders them (PNG, SVG) and writes their data as CSV.
//!
//! Two aids make a figure readable at a glance: a [`Difference`] of two
//! curves that coincide, drawn in a panel of its own under the main one and
//! written as CSV columns, and a companion drawn on a log10 y axis
//! ([`Figure::log_view`], with the decade ticks of [`LogAxis`]) for curves
//! whose tails are flat on a linear axis.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// How a curve is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum CurveStyle {
    /// Solid line.
    Line,
    /// Dashed line.
    Dashed,
    /// Markers only.
    Points,
    /// Markers with vertical error bars (`yerr` set).
    ErrorBars,
    /// Vertical bars from zero to each y at its x (a distribution's
    /// probabilities).
    Bars,
}

/// One data series of a figure.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Curve {
    /// Legend label.
    pub label: String,
    /// Abscissae.
    pub x: Vec<f64>,
    /// Ordinates.
    pub y: Vec<f64>,
    /// Half-heights of error bars, for [`CurveStyle::ErrorBars`].
    pub yerr: Option<Vec<f64>>,
    /// Drawing style.
    pub style: CurveStyle,
    /// Colour index; curves with the same index share a colour.
    pub color: usize,
}

impl Curve {
    /// A curve without error bars.
    pub fn new(
        label: impl Into<String>,
        x: Vec<f64>,
        y: Vec<f64>,
        style: CurveStyle,
        color: usize,
    ) -> Self {
        Curve {
            label: label.into(),
            x,
            y,
            yerr: None,
            style,
            color,
        }
    }
}

/// A figure: its file stem (`fig08_...`), title, axis quantities with
/// units, curves and an optional line of small print.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Figure {
    /// File stem, e.g. `fig08_densities_matched_variance`.
    pub stem: String,
    /// Title.
    pub title: String,
    /// x-axis quantity and unit.
    pub x_label: String,
    /// y-axis quantity and unit.
    pub y_label: String,
    /// The data.
    pub curves: Vec<Curve>,
    /// Small print under the title (method, acceleration, settings).
    pub note: Option<String>,
    /// Make the y range include zero.
    pub y_from_zero: bool,
    /// The scale of the y axis.
    #[serde(default)]
    pub y_scale: Scale,
    /// The scale of the x axis ([`Scale::Log10`]: x > 0 drawn at log10 x,
    /// other points not drawn).
    #[serde(default)]
    pub x_scale: Scale,
    /// A fixed range of a linear y axis (lo < hi): the curves are held to
    /// it where they leave it. `None`: the data's range.
    #[serde(default)]
    pub y_limits: Option<(f64, f64)>,
    /// A difference of two curves, drawn in a panel under the main one and
    /// written as the last columns of the CSV.
    #[serde(default)]
    pub difference: Option<Difference>,
    /// When set, the figure is also drawn on a log10 y axis
    /// ([`Figure::log_view`], file `<stem>_log`); the string names the
    /// plotted quantity (e.g. `G_r`) in the note that counts the points left
    /// out.
    #[serde(default)]
    pub log_companion: Option<String>,
}

impl Figure {
    /// An empty figure.
    pub fn new(
        stem: impl Into<String>,
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        Figure {
            stem: stem.into(),
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            curves: Vec::new(),
            note: None,
            y_from_zero: false,
            y_scale: Scale::Linear,
            x_scale: Scale::Linear,
            y_limits: None,
            difference: None,
            log_companion: None,
        }
    }

    /// The curve with the given label, if any.
    pub fn curve(&self, label: &str) -> Option<&Curve> {
        self.curves.iter().find(|c| c.label == label)
    }

    /// The figure's [`Difference`] evaluated: `of - minus` at each abscissa,
    /// in the unit of y (and relative to `minus` where asked). `None` when
    /// the figure has no difference; an error when a named curve is missing
    /// or the two curves do not share their abscissae.
    ///
    /// # Example
    ///
    /// ```
    /// use corrugation::figures::{Curve, CurveStyle, Difference, Figure};
    ///
    /// let mut f = Figure::new("fig", "title", "x", "y, m");
    /// f.curves.push(Curve::new("numerical", vec![1.0, 2.0], vec![4.0, 8.0], CurveStyle::Line, 0));
    /// f.curves.push(Curve::new("analytic", vec![1.0, 2.0], vec![5.0, 8.0], CurveStyle::Dashed, 1));
    /// f.difference = Some(Difference::new("analytic", "numerical", "analytic - numerical, m", true));
    /// let d = f.difference_series()?.unwrap();
    /// assert_eq!(d.absolute, vec![1.0, 0.0]);
    /// assert_eq!(d.relative, Some(vec![0.25, 0.0]));
    /// # Ok::<(), corrugation::Error>(())
    /// ```
    pub fn difference_series(&self) -> Result<Option<DifferenceSeries>> {
        let Some(d) = &self.difference else {
            return Ok(None);
        };
        let find = |label: &str| {
            self.curve(label).ok_or_else(|| {
                Error::invalid(
                    "difference",
                    label,
                    format!("no curve of that label in figure '{}'", self.stem),
                )
            })
        };
        let (a, b) = (find(&d.of)?, find(&d.minus)?);
        if a.x != b.x || a.y.len() != a.x.len() || b.y.len() != b.x.len() {
            return Err(Error::invalid(
                "difference",
                format!("{} - {}", d.of, d.minus),
                format!(
                    "the two curves of figure '{}' do not share their abscissae",
                    self.stem
                ),
            ));
        }
        let absolute: Vec<f64> = a.y.iter().zip(&b.y).map(|(p, q)| p - q).collect();
        let relative = d
            .relative
            .then(|| absolute.iter().zip(&b.y).map(|(e, q)| e / q).collect());
        Ok(Some(DifferenceSeries {
            x: a.x.clone(),
            absolute,
            relative,
        }))
    }

    /// The companion of this figure on a log10 y axis, when
    /// [`Figure::log_companion`] is set: stem `<stem>_log`, every point with
    /// y <= 0 left out (set to NaN, which breaks the line there), the axis
    /// spanning whole decades around the positive data, and the note saying
    /// how many points were left out ("points with G_r <= 0 omitted: N of M")
    /// and how many error bars reach below the axis (drawn to its bottom).
    ///
    /// # Example
    ///
    /// ```
    /// use corrugation::figures::{Curve, CurveStyle, Figure, LogAxis, Scale};
    ///
    /// let mut f = Figure::new("fig07", "Fig 7", "std", "G_r");
    /// f.curves.push(Curve::new("theory", vec![0.0, 0.05, 0.1], vec![2.3e-5, 1.5e-6, -1e-9], CurveStyle::Line, 0));
    /// f.log_companion = Some("G_r".into());
    /// let log = f.log_view().unwrap();
    /// assert_eq!(log.stem, "fig07_log");
    /// assert_eq!(log.y_scale, Scale::Log10(LogAxis { lo: -6, hi: -4 }));
    /// assert!(log.curves[0].y[2].is_nan());
    /// assert!(log.note.unwrap().contains("points with G_r <= 0 omitted: 1 of 3"));
    /// ```
    pub fn log_view(&self) -> Option<Figure> {
        let (axis, note) = self.log_summary()?;
        let mut curves = self.curves.clone();
        for c in &mut curves {
            for y in c.y.iter_mut().filter(|y| **y <= 0.0) {
                *y = f64::NAN;
            }
        }
        Some(Figure {
            stem: format!("{}_log", self.stem),
            title: format!("{}, log axis", self.title),
            x_label: self.x_label.clone(),
            y_label: self.y_label.clone(),
            curves,
            note: Some(match &self.note {
                Some(n) => format!("{n}. {note}"),
                None => note,
            }),
            y_from_zero: false,
            y_scale: Scale::Log10(axis),
            x_scale: self.x_scale,
            y_limits: None,
            difference: None,
            log_companion: None,
        })
    }

    /// The axis of the log companion and what it leaves out, as the note
    /// says it ("log10 y axis; points with G_r <= 0 omitted: N of M", and
    /// the error bars that reach below the axis); `None` without a
    /// [`Figure::log_companion`].
    pub(crate) fn log_summary(&self) -> Option<(LogAxis, String)> {
        let symbol = self.log_companion.as_deref()?;
        let positive = |v: f64| v.is_finite() && v > 0.0;
        let mut values = Vec::new();
        for c in &self.curves {
            for (k, &y) in c.y.iter().enumerate().filter(|(_, y)| positive(**y)) {
                values.push(y);
                if let Some(e) = &c.yerr {
                    values.push(y + e[k]);
                }
            }
        }
        let axis = LogAxis::fit(values).unwrap_or(LogAxis { lo: 0, hi: 1 });
        let bottom = 10f64.powi(axis.lo);
        let (mut omitted, mut total, mut cut) = (0, 0, 0);
        for c in &self.curves {
            for (k, &y) in c.y.iter().enumerate().filter(|(_, y)| y.is_finite()) {
                total += 1;
                if y <= 0.0 {
                    omitted += 1;
                } else if c.yerr.as_ref().is_some_and(|e| y - e[k] < bottom) {
                    cut += 1;
                }
            }
        }
        let mut note =
            format!("log10 y axis; points with {symbol} <= 0 omitted: {omitted} of {total}");
        if cut > 0 {
            note.push_str(&format!(
                "; {cut} error bars reach below {} and are drawn to the axis bottom",
                LogAxis::label(1.0, axis.lo)
            ));
        }
        Some((axis, note))
    }
}

/// The scale of a figure's axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Scale {
    /// A linear axis over the data (and zero, with [`Figure::y_from_zero`]).
    #[default]
    Linear,
    /// A log10 axis over the given decades; values <= 0 are not drawn.
    Log10(LogAxis),
}

/// A log10 axis from 10^lo to 10^hi (whole decades).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct LogAxis {
    /// log10 of the axis bottom.
    pub lo: i32,
    /// log10 of the axis top (> lo).
    pub hi: i32,
}

/// One tick of a [`LogAxis`].
#[derive(Debug, Clone, PartialEq)]
pub struct LogTick {
    /// log10 of the tick's value (its position on the axis).
    pub log10: f64,
    /// A decade (10^k) rather than an intermediate m 10^k.
    pub major: bool,
    /// The printed label, if the tick has one.
    pub label: Option<String>,
}

impl LogAxis {
    /// The whole decades around the positive finite `values`: from the
    /// decade at or below the least to the one at or above the greatest (at
    /// least one decade); `None` when no value is positive. A value within
    /// 1e-9 (in log10) of a decade counts as on it.
    ///
    /// # Example
    ///
    /// ```
    /// use corrugation::figures::LogAxis;
    /// // Fig 7's G_r: 2.3e-5 at constant speed down to 7.4e-7 at 10 %.
    /// let axis = LogAxis::fit([2.3e-5, 7.4e-7, 0.0, -1.0]).unwrap();
    /// assert_eq!(axis, LogAxis { lo: -7, hi: -4 });
    /// assert_eq!(LogAxis::fit([1e-5]), Some(LogAxis { lo: -5, hi: -4 }));
    /// assert_eq!(LogAxis::fit([-1.0, f64::NAN]), None);
    /// ```
    pub fn fit(values: impl IntoIterator<Item = f64>) -> Option<LogAxis> {
        let snapped = |v: f64| {
            let l = v.log10();
            if (l - l.round()).abs() < 1e-9 {
                l.round()
            } else {
                l
            }
        };
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for v in values.into_iter().filter(|v| v.is_finite() && *v > 0.0) {
            let l = snapped(v);
            lo = lo.min(l);
            hi = hi.max(l);
        }
        if !lo.is_finite() {
            return None;
        }
        let (lo, mut hi) = (lo.floor() as i32, hi.ceil() as i32);
        if hi <= lo {
            hi = lo + 1;
        }
        Some(LogAxis { lo, hi })
    }

    /// The position of value `v` on the axis, log10(v) held to [lo, hi]: a
    /// value <= 0 sits at the bottom (the lower end of an error bar that
    /// reaches zero); NaN stays NaN.
    ///
    /// # Example
    ///
    /// ```
    /// use corrugation::figures::LogAxis;
    /// let axis = LogAxis { lo: -7, hi: -4 };
    /// assert!((axis.position(1e-6) + 6.0).abs() < 1e-12);
    /// assert_eq!(axis.position(-3e-7), -7.0);
    /// assert_eq!(axis.position(1.0), -4.0);
    /// ```
    pub fn position(&self, v: f64) -> f64 {
        if v.is_nan() {
            v
        } else if v <= 0.0 {
            f64::from(self.lo)
        } else {
            v.log10().clamp(f64::from(self.lo), f64::from(self.hi))
        }
    }

    /// The ticks: every decade labelled (every n-th beyond 8 decades, so
    /// that at most about 8 labels are printed), and 2..9 x 10^k between them
    /// unlabelled (none beyond 6 decades), except 2 and 5 x 10^k, labelled,
    /// on an axis of one decade.
    ///
    /// # Example
    ///
    /// ```
    /// use corrugation::figures::LogAxis;
    /// let ticks = LogAxis { lo: -7, hi: -4 }.ticks();
    /// let majors: Vec<_> = ticks.iter().filter(|t| t.major).collect();
    /// assert_eq!(majors.len(), 4);
    /// assert_eq!(majors[0].label.as_deref(), Some("1e-7"));
    /// assert_eq!(ticks.len(), 4 + 3 * 8);
    /// let one = LogAxis { lo: 0, hi: 1 }.ticks();
    /// let labels: Vec<_> = one.iter().filter_map(|t| t.label.clone()).collect();
    /// assert_eq!(labels, ["1", "2", "5", "10"]);
    /// ```
    pub fn ticks(&self) -> Vec<LogTick> {
        let span = self.hi - self.lo;
        let every = ((span + 7) / 8).max(1);
        let mut out = Vec::new();
        for k in self.lo..=self.hi {
            out.push(LogTick {
                log10: f64::from(k),
                major: true,
                label: ((k - self.lo) % every == 0).then(|| Self::label(1.0, k)),
            });
            if k == self.hi || span > 6 {
                continue;
            }
            for m in 2..=9 {
                let m = f64::from(m);
                out.push(LogTick {
                    log10: f64::from(k) + m.log10(),
                    major: false,
                    label: (span == 1 && (m == 2.0 || m == 5.0)).then(|| Self::label(m, k)),
                });
            }
        }
        out
    }

    /// The label of m x 10^k: plain decimals from 1e-3 to 1e4 (`0.002`,
    /// `50`), `me-k` otherwise (`2e-5`, `1e-7`).
    ///
    /// # Example
    ///
    /// ```
    /// use corrugation::figures::LogAxis;
    /// assert_eq!(LogAxis::label(1.0, -7), "1e-7");
    /// assert_eq!(LogAxis::label(2.0, -3), "0.002");
    /// assert_eq!(LogAxis::label(5.0, 1), "50");
    /// ```
    pub fn label(m: f64, k: i32) -> String {
        if (-3..=4).contains(&k) {
            let v = m * 10f64.powi(k);
            let decimals = (-k).max(0) as usize;
            format!("{v:.decimals$}")
        } else {
            format!("{m}e{k}")
        }
    }
}

/// Which two curves of a figure are compared, and how the difference is
/// labelled: `of - minus` at each shared abscissa (eq: d(x) = y_of(x) -
/// y_minus(x), in the unit of y), optionally relative, d / y_minus.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Difference {
    /// Label of the curve subtracted from (e.g. `analytic`).
    pub of: String,
    /// Label of the curve subtracted (e.g. `numerical`).
    pub minus: String,
    /// Axis label and CSV column of the absolute difference, with the unit
    /// of y (e.g. `analytic - numerical, nm`).
    pub label: String,
    /// Also the relative difference d / y_minus, drawn in the panel instead
    /// of the absolute one.
    pub relative: bool,
}

impl Difference {
    /// `of - minus`, labelled `label`, relative as well when `relative`.
    ///
    /// # Example
    ///
    /// ```
    /// use corrugation::figures::Difference;
    /// let d = Difference::new("analytic", "numerical", "analytic - numerical, nm", false);
    /// assert_eq!((d.of.as_str(), d.minus.as_str()), ("analytic", "numerical"));
    /// assert!(!d.relative);
    /// ```
    pub fn new(
        of: impl Into<String>,
        minus: impl Into<String>,
        label: impl Into<String>,
        relative: bool,
    ) -> Self {
        Difference {
            of: of.into(),
            minus: minus.into(),
            label: label.into(),
            relative,
        }
    }

    /// Axis label and CSV column of the relative difference,
    /// `(of - minus) / minus`.
    ///
    /// # Example
    ///
    /// ```
    /// use corrugation::figures::Difference;
    /// let d = Difference::new("analytic", "numerical", "analytic - numerical, m", true);
    /// assert_eq!(d.relative_label(), "(analytic - numerical) / numerical");
    /// ```
    pub fn relative_label(&self) -> String {
        format!("({} - {}) / {}", self.of, self.minus, self.minus)
    }

    /// The label of what the panel draws: the relative difference when
    /// asked for, the absolute one otherwise.
    ///
    /// # Example
    ///
    /// ```
    /// use corrugation::figures::Difference;
    /// let profile = Difference::new("analytic", "numerical", "analytic - numerical, nm", false);
    /// assert_eq!(profile.panel_label(), "analytic - numerical, nm");
    /// let spectrum = Difference::new("analytic", "numerical", "analytic - numerical, m", true);
    /// assert_eq!(spectrum.panel_label(), "(analytic - numerical) / numerical");
    /// ```
    pub fn panel_label(&self) -> String {
        if self.relative {
            self.relative_label()
        } else {
            self.label.clone()
        }
    }
}

/// A [`Difference`] evaluated ([`Figure::difference_series`]).
#[derive(Debug, Clone, PartialEq)]
pub struct DifferenceSeries {
    /// The shared abscissae.
    pub x: Vec<f64>,
    /// y_of - y_minus, in the unit of y.
    pub absolute: Vec<f64>,
    /// (y_of - y_minus) / y_minus, when the difference is relative.
    pub relative: Option<Vec<f64>>,
}

impl DifferenceSeries {
    /// What the difference panel draws: the relative difference if present,
    /// the absolute one otherwise.
    ///
    /// # Example
    ///
    /// ```
    /// use corrugation::figures::DifferenceSeries;
    /// let d = DifferenceSeries { x: vec![1.0], absolute: vec![2e-14], relative: Some(vec![2e-4]) };
    /// assert_eq!(d.drawn(), [2e-4]);
    /// ```
    pub fn drawn(&self) -> &[f64] {
        self.relative.as_deref().unwrap_or(&self.absolute)
    }
}

impl Figure {
    /// The plotted data in long form: `series,x,y,yerr`, then, when the
    /// figure has a [`Difference`], its absolute (and
    /// relative) difference at the row's abscissa on the rows of the two
    /// curves compared (empty on other rows).
    pub fn csv(&self) -> Result<String> {
        let diff = self.difference.as_ref();
        let series = self.difference_series()?;
        let mut out = format!(
            "series,{},{},yerr",
            csv_field(&self.x_label),
            csv_field(&self.y_label)
        );
        if let Some(d) = diff {
            out.push_str(&format!(",{}", csv_field(&d.label)));
            if d.relative {
                out.push_str(&format!(",{}", csv_field(&d.relative_label())));
            }
        }
        out.push('\n');
        for s in &self.curves {
            let compared = diff.is_some_and(|d| s.label == d.of || s.label == d.minus);
            for (k, (&x, &y)) in s.x.iter().zip(&s.y).enumerate() {
                let e = s.yerr.as_ref().map_or(String::new(), |e| round_trip(e[k]));
                out.push_str(&format!(
                    "{},{},{},{}",
                    csv_field(&s.label),
                    round_trip(x),
                    round_trip(y),
                    e
                ));
                if let Some(ds) = &series {
                    let cell = |v: &[f64]| {
                        if compared {
                            round_trip(v[k])
                        } else {
                            String::new()
                        }
                    };
                    out.push_str(&format!(",{}", cell(&ds.absolute)));
                    if let Some(r) = &ds.relative {
                        out.push_str(&format!(",{}", cell(r)));
                    }
                }
                out.push('\n');
            }
        }
        Ok(out)
    }
}

/// A CSV field: quoted (quotes doubled) where it holds a comma, a quote or
/// a newline.
fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// A double as the shortest text that reads back to it (Rust's `{:?}`).
fn round_trip(x: f64) -> String {
    format!("{x:?}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_axis_spans_whole_decades_around_the_positive_data() {
        // On a decade: no extra decade from rounding of log10.
        assert_eq!(LogAxis::fit([1e-5, 1e-3]), Some(LogAxis { lo: -5, hi: -3 }));
        assert_eq!(
            LogAxis::fit([0.999e-5, 1.001e-3]),
            Some(LogAxis { lo: -6, hi: -2 })
        );
        // One value, or values in one decade: one decade.
        assert_eq!(LogAxis::fit([3.0, 7.0]), Some(LogAxis { lo: 0, hi: 1 }));
        // Non-positive and non-finite values are ignored.
        assert_eq!(
            LogAxis::fit([0.0, -2.0, f64::INFINITY, f64::NAN, 20.0]),
            Some(LogAxis { lo: 1, hi: 2 })
        );
    }

    #[test]
    fn log_ticks_are_decades_with_unlabelled_intermediates() {
        let ticks = LogAxis { lo: -7, hi: -4 }.ticks();
        let majors: Vec<f64> = ticks.iter().filter(|t| t.major).map(|t| t.log10).collect();
        assert_eq!(majors, [-7.0, -6.0, -5.0, -4.0]);
        assert!(ticks.iter().all(|t| t.major == t.label.is_some()));
        // 2..9 x 10^k between the decades, in order, none outside the axis.
        let minors: Vec<f64> = ticks.iter().filter(|t| !t.major).map(|t| t.log10).collect();
        assert_eq!(minors.len(), 24);
        assert!((minors[0] - (-7.0 + 2f64.log10())).abs() < 1e-12);
        assert!(minors.iter().all(|&v| (-7.0..-4.0).contains(&v)));
        // A wide axis: no intermediates, at most 8 labelled decades plus the ends.
        let wide = LogAxis { lo: -20, hi: 0 }.ticks();
        assert!(wide.iter().all(|t| t.major));
        let labelled = wide.iter().filter(|t| t.label.is_some()).count();
        assert!((2..=8).contains(&labelled), "{labelled}");
        assert_eq!(wide[0].label.as_deref(), Some("1e-20"));
    }

    #[test]
    fn log_position_clips_to_the_axis() {
        let a = LogAxis { lo: -7, hi: -4 };
        assert_eq!(a.position(0.0), -7.0);
        assert_eq!(a.position(-1.0), -7.0);
        assert_eq!(a.position(1e-9), -7.0);
        assert_eq!(a.position(1e3), -4.0);
        assert!(a.position(f64::NAN).is_nan());
        assert!((a.position(5e-6) - 5e-6f64.log10()).abs() < 1e-15);
    }

    #[test]
    fn log_view_omits_non_positive_points_and_counts_cut_error_bars() {
        let mut f = Figure::new("fig07", "Fig 7", "std", "G_r");
        f.note = Some("settings".into());
        f.curves.push(Curve::new(
            "theory",
            vec![0.0, 0.05, 0.1],
            vec![2e-5, 1e-6, 0.0],
            CurveStyle::Line,
            0,
        ));
        let mut mc = Curve::new(
            "MC",
            vec![0.05, 0.1],
            vec![1.2e-6, -1e-7],
            CurveStyle::ErrorBars,
            1,
        );
        mc.yerr = Some(vec![1.5e-6, 1e-7]);
        f.curves.push(mc);
        assert!(f.log_view().is_none(), "no companion unless asked for");
        f.log_companion = Some("G_r".into());
        let log = f.log_view().unwrap();
        // Axis from the positive points and the bars' tops: 1e-6 .. 2.7e-6 .. 2e-5.
        assert_eq!(log.y_scale, Scale::Log10(LogAxis { lo: -6, hi: -4 }));
        assert!(log.curves[0].y[2].is_nan() && log.curves[1].y[1].is_nan());
        assert_eq!(log.curves[0].y[..2], f.curves[0].y[..2]);
        let note = log.note.unwrap();
        assert!(note.starts_with("settings. log10 y axis"), "{note}");
        assert!(
            note.contains("points with G_r <= 0 omitted: 2 of 5"),
            "{note}"
        );
        assert!(note.contains("1 error bars reach below 1e-6"), "{note}");
        assert!(log.log_companion.is_none() && log.difference.is_none());
    }

    #[test]
    fn difference_needs_both_curves_on_the_same_abscissae() {
        let mut f = Figure::new("fig", "t", "x", "y");
        f.curves.push(Curve::new(
            "a",
            vec![0.0, 1.0],
            vec![1.0, 2.0],
            CurveStyle::Line,
            0,
        ));
        f.curves.push(Curve::new(
            "b",
            vec![0.0, 2.0],
            vec![1.0, 2.0],
            CurveStyle::Line,
            1,
        ));
        assert_eq!(f.difference_series().unwrap(), None);
        f.difference = Some(Difference::new("a", "b", "a - b", false));
        assert!(f.difference_series().is_err());
        f.difference = Some(Difference::new("a", "c", "a - c", false));
        assert!(f.difference_series().is_err());
    }

    #[test]
    fn difference_columns_follow_the_old_ones() {
        let mut f = Figure::new("fig03", "t", "f, Hz", "amplitude, m");
        f.curves.push(Curve::new(
            "numerical",
            vec![1.0, 2.0],
            vec![4.0, 8.0],
            CurveStyle::Line,
            0,
        ));
        f.curves.push(Curve::new(
            "analytic",
            vec![1.0, 2.0],
            vec![5.0, 8.0],
            CurveStyle::Dashed,
            1,
        ));
        let plain = f.csv().unwrap();
        f.difference = Some(Difference::new(
            "analytic",
            "numerical",
            "analytic - numerical, m",
            true,
        ));
        let csv = f.csv().unwrap();
        assert_eq!(
            csv,
            "series,\"f, Hz\",\"amplitude, m\",yerr,\"analytic - numerical, m\",(analytic - numerical) / numerical\n\
             numerical,1.0,4.0,,1.0,0.25\nnumerical,2.0,8.0,,0.0,0.0\n\
             analytic,1.0,5.0,,1.0,0.25\nanalytic,2.0,8.0,,0.0,0.0\n"
        );
        // Each line is the old line and two new fields.
        assert_eq!(csv.lines().count(), plain.lines().count());
        for (new, old) in csv.lines().zip(plain.lines()) {
            let rest = new
                .strip_prefix(old)
                .unwrap_or_else(|| panic!("{new} / {old}"));
            assert_eq!(
                rest.matches(',').count(),
                2 + usize::from(rest.contains('"')),
                "{rest}"
            );
        }
    }
}
