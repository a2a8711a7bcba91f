//! Figure data: what a chart shows, independent of how it is drawn. The
//! paper's figures are computed into these types by [`crate::paper`]; the
//! command line renders them (PNG, SVG) and writes their data as CSV.

use serde::{Deserialize, Serialize};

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
        }
    }

    /// The curve with the given label, if any.
    pub fn curve(&self, label: &str) -> Option<&Curve> {
        self.curves.iter().find(|c| c.label == label)
    }
}
