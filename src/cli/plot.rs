//! Charts for figures and reports: PNG (embedded DejaVu Sans through
//! ab_glyph, so no system font is involved), SVG, and the plotted data as CSV.
//!
//! The ab_glyph backend cannot rotate text, so the y-axis quantity is written
//! horizontally above the axis in both formats, the same way.

use std::path::{Path, PathBuf};
use std::sync::Once;

use anyhow::{Context, Result, anyhow};
use plotters::coord::Shift;
use plotters::prelude::*;

use corrugation::figures::{CurveStyle, Figure};

use super::common::{fmt_f64, write_atomic};

static FONT: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

fn register_font() {
    REGISTER.call_once(|| {
        // The embedded font is a valid TTF; a failure here would be a build defect.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
];

const SIZE: (u32, u32) = (960, 640);

/// Renders and saves [`Figure`]s.
pub struct Chart<'a>(pub &'a Figure);

impl Chart<'_> {
    fn ranges(&self) -> Result<((f64, f64), (f64, f64))> {
        let mut xr = (f64::INFINITY, f64::NEG_INFINITY);
        let mut yr = (f64::INFINITY, f64::NEG_INFINITY);
        for s in &self.0.curves {
            for (k, (&x, &y)) in s.x.iter().zip(&s.y).enumerate() {
                if !(x.is_finite() && y.is_finite()) {
                    continue;
                }
                let e = s.yerr.as_ref().map_or(0.0, |e| e[k]);
                xr = (xr.0.min(x), xr.1.max(x));
                yr = (yr.0.min(y - e), yr.1.max(y + e));
            }
        }
        if !xr.0.is_finite() || !yr.0.is_finite() {
            return Err(anyhow!("chart '{}' has no finite data", self.0.title));
        }
        if self.0.y_from_zero {
            yr = (yr.0.min(0.0), yr.1.max(0.0));
        }
        let pad = |(a, b): (f64, f64), frac: f64| {
            let w = if b > a {
                b - a
            } else {
                a.abs().max(1e-300) * 0.1
            };
            (a - frac * w, b + frac * w)
        };
        Ok((pad(xr, 0.0), pad(yr, 0.06)))
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let err =
            |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow!("drawing '{}': {e:?}", self.0.title);
        root.fill(&WHITE).map_err(err)?;
        let ((x0, x1), (y0, y1)) = self.ranges()?;
        let (title_area, rest) = root.split_vertically(if self.0.note.is_some() { 62 } else { 40 });
        title_area
            .draw(&Text::new(
                self.0.title.clone(),
                (14, 8),
                ("sans-serif", 22).into_font(),
            ))
            .map_err(err)?;
        if let Some(note) = &self.0.note {
            title_area
                .draw(&Text::new(
                    note.clone(),
                    (14, 38),
                    ("sans-serif", 15).into_font().color(&RGBColor(90, 90, 90)),
                ))
                .map_err(err)?;
        }
        rest.draw(&Text::new(
            self.0.y_label.clone(),
            (14, 2),
            ("sans-serif", 16).into_font(),
        ))
        .map_err(err)?;
        let mut chart = ChartBuilder::on(&rest)
            .margin_left(14)
            .margin_right(28)
            .margin_top(26)
            .margin_bottom(10)
            .x_label_area_size(48)
            .y_label_area_size(84)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc(self.0.x_label.clone())
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 16))
            .x_label_formatter(&|v| tick(snap(*v, x1 - x0)))
            .y_label_formatter(&|v| tick(snap(*v, y1 - y0)))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(err)?;
        for s in &self.0.curves {
            let color = PALETTE[s.color % PALETTE.len()];
            let pts: Vec<(f64, f64)> =
                s.x.iter()
                    .zip(&s.y)
                    .filter(|(x, y)| x.is_finite() && y.is_finite())
                    .map(|(&x, &y)| (x, y))
                    .collect();
            let style = ShapeStyle::from(&color).stroke_width(2);
            let anno = match s.style {
                CurveStyle::Line => chart
                    .draw_series(LineSeries::new(pts, style))
                    .map_err(err)?,
                CurveStyle::Dashed => {
                    // Every other segment of a finely resampled polyline.
                    let dashes = dash(&pts, (x1 - x0) / 120.0);
                    chart
                        .draw_series(dashes.into_iter().map(|seg| PathElement::new(seg, style)))
                        .map_err(err)?
                }
                CurveStyle::Points => chart
                    .draw_series(
                        pts.iter()
                            .map(|&p| Circle::new(p, 4, ShapeStyle::from(&color).filled())),
                    )
                    .map_err(err)?,
                CurveStyle::ErrorBars => {
                    let e = s.yerr.clone().unwrap_or_else(|| vec![0.0; s.y.len()]);
                    let bars =
                        s.x.iter()
                            .zip(&s.y)
                            .zip(&e)
                            .filter(|((x, y), e)| x.is_finite() && y.is_finite() && e.is_finite());
                    chart
                        .draw_series(bars.map(|((&x, &y), &e)| {
                            ErrorBar::new_vertical(
                                x,
                                y - e,
                                y,
                                y + e,
                                ShapeStyle::from(&color).filled(),
                                8,
                            )
                        }))
                        .map_err(err)?
                }
            };
            let legend_style = style;
            let markers = matches!(s.style, CurveStyle::Points | CurveStyle::ErrorBars);
            anno.label(s.label.clone()).legend(move |(x, y)| {
                if markers {
                    Circle::new((x + 9, y), 4, legend_style.filled()).into_dyn()
                } else {
                    PathElement::new(vec![(x, y), (x + 18, y)], legend_style).into_dyn()
                }
            });
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(180, 180, 180))
            .label_font(("sans-serif", 15))
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(err)?;
        root.present().map_err(err)?;
        Ok(())
    }

    /// Renders the chart as PNG bytes.
    pub fn png(&self) -> Result<Vec<u8>> {
        register_font();
        let (w, h) = SIZE;
        let mut rgb = vec![0u8; (w * h * 3) as usize];
        {
            let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
            self.draw(&root)?;
        }
        let mut out = Vec::new();
        {
            let mut enc = png::Encoder::new(&mut out, w, h);
            enc.set_color(png::ColorType::Rgb);
            enc.set_depth(png::BitDepth::Eight);
            let mut writer = enc.write_header().context("PNG header")?;
            writer.write_image_data(&rgb).context("PNG data")?;
        }
        Ok(out)
    }

    /// Renders the chart as an SVG document.
    pub fn svg(&self) -> Result<String> {
        register_font();
        let mut s = String::new();
        {
            let root = SVGBackend::with_string(&mut s, SIZE).into_drawing_area();
            self.draw(&root)?;
        }
        Ok(s)
    }

    /// The plotted data in long form: `series,x,y,yerr`.
    pub fn csv(&self) -> String {
        let mut out = format!(
            "series,{},{},yerr\n",
            csv_field(&self.0.x_label),
            csv_field(&self.0.y_label)
        );
        for s in &self.0.curves {
            for (k, (&x, &y)) in s.x.iter().zip(&s.y).enumerate() {
                let e = s.yerr.as_ref().map_or(String::new(), |e| fmt_f64(e[k]));
                out.push_str(&format!(
                    "{},{},{},{}\n",
                    csv_field(&s.label),
                    fmt_f64(x),
                    fmt_f64(y),
                    e
                ));
            }
        }
        out
    }

    /// Writes `<stem>.png`, `<stem>.svg` and `<stem>.csv` into `dir`
    /// (each atomically) and returns their paths.
    pub fn save(&self, dir: &Path, stem: &str) -> Result<Vec<PathBuf>> {
        let files = [
            (dir.join(format!("{stem}.png")), self.png()?),
            (dir.join(format!("{stem}.svg")), self.svg()?.into_bytes()),
            (dir.join(format!("{stem}.csv")), self.csv().into_bytes()),
        ];
        let mut paths = Vec::new();
        for (p, bytes) in files {
            write_atomic(&p, &bytes)?;
            paths.push(p);
        }
        Ok(paths)
    }
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// A tick value that is zero up to the rounding of the tick positions
/// (1e-9 of the axis span) is shown as 0.
fn snap(v: f64, span: f64) -> f64 {
    if v.abs() <= 1e-9 * span.abs() { 0.0 } else { v }
}

/// Tick labels: plain for moderate magnitudes, scientific otherwise.
fn tick(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 {
        "0".into()
    } else if (1e-3..1e5).contains(&a) {
        let s = format!("{v:.4}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        s.to_string()
    } else {
        format!("{v:.2e}")
    }
}

/// Splits a polyline into dashes of length about `dash_len` in x.
fn dash(pts: &[(f64, f64)], dash_len: f64) -> Vec<Vec<(f64, f64)>> {
    let mut out = Vec::new();
    if pts.len() < 2 || dash_len <= 0.0 {
        return out;
    }
    let mut cur = vec![pts[0]];
    let mut acc = 0.0;
    let mut on = true;
    for w in pts.windows(2) {
        let (p, q) = (w[0], w[1]);
        acc += (q.0 - p.0).abs();
        if on {
            cur.push(q);
        }
        if acc >= dash_len {
            acc = 0.0;
            if on {
                out.push(std::mem::take(&mut cur));
            } else {
                cur = vec![q];
            }
            on = !on;
        }
    }
    if on && cur.len() > 1 {
        out.push(cur);
    }
    out
}

// ---------------------------------------------------------------------------
// Multi-panel PNGs (line and bar panels side by side), used by `optimize` and `site`.

/// One line of a plot.
pub(crate) struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    pub color: (u8, u8, u8),
}

/// One panel of a plot: lines and/or bars (x, height).
pub(crate) struct Panel {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
    pub bars: Vec<(f64, f64)>,
    pub y_range: Option<(f64, f64)>,
}

/// Renders panels side by side to PNG bytes with the embedded DejaVu Sans.
pub(crate) fn render_png(width: u32, height: u32, panels: &[Panel]) -> Result<Vec<u8>> {
    use plotters::prelude::*;
    register_font();
    let mut buf = vec![255u8; (width * height * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (width, height)).into_drawing_area();
        root.fill(&WHITE)
            .map_err(|e| anyhow::anyhow!("plot: {e}"))?;
        let areas = root.split_evenly((1, panels.len().max(1)));
        for (area, panel) in areas.iter().zip(panels) {
            let mut xs: Vec<f64> = panel
                .series
                .iter()
                .flat_map(|s| s.points.iter().map(|p| p.0))
                .chain(panel.bars.iter().map(|b| b.0))
                .filter(|v| v.is_finite())
                .collect();
            let mut ys: Vec<f64> = panel
                .series
                .iter()
                .flat_map(|s| s.points.iter().map(|p| p.1))
                .chain(panel.bars.iter().map(|b| b.1))
                .chain(std::iter::once(0.0))
                .filter(|v| v.is_finite())
                .collect();
            xs.sort_by(f64::total_cmp);
            ys.sort_by(f64::total_cmp);
            let (mut x0, mut x1) = (*xs.first().unwrap_or(&0.0), *xs.last().unwrap_or(&1.0));
            if x1 <= x0 {
                x0 -= 0.5;
                x1 += 0.5;
            }
            if !panel.bars.is_empty() {
                let pad = 0.03 * (x1 - x0);
                x0 -= pad;
                x1 += pad;
            }
            let (y0, y1) = panel.y_range.unwrap_or_else(|| {
                let (a, b) = (*ys.first().unwrap_or(&0.0), *ys.last().unwrap_or(&1.0));
                let pad = 0.05 * (b - a).max(1e-300);
                (a - pad, b + pad)
            });
            let font = |size: u32| ("sans-serif", size).into_font();
            let mut chart = ChartBuilder::on(area)
                .caption(&panel.title, font(18))
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(70)
                .build_cartesian_2d(x0..x1, y0..y1)
                .map_err(|e| anyhow::anyhow!("plot: {e}"))?;
            chart
                .configure_mesh()
                .x_desc(panel.x_label.as_str())
                .y_desc(panel.y_label.as_str())
                .label_style(font(13))
                .axis_desc_style(font(14))
                .draw()
                .map_err(|e| anyhow::anyhow!("plot: {e}"))?;
            let bw = if panel.bars.len() > 1 {
                0.4 * (panel.bars[1].0 - panel.bars[0].0).abs().max(1e-9)
            } else {
                0.002 * (x1 - x0)
            };
            let bw = bw.max(0.002 * (x1 - x0));
            chart
                .draw_series(panel.bars.iter().map(|&(x, h)| {
                    Rectangle::new([(x - bw, 0.0), (x + bw, h)], RGBColor(200, 30, 30).filled())
                }))
                .map_err(|e| anyhow::anyhow!("plot: {e}"))?;
            for s in &panel.series {
                let color = RGBColor(s.color.0, s.color.1, s.color.2);
                chart
                    .draw_series(LineSeries::new(
                        s.points
                            .iter()
                            .map(|&(x, y)| (x, y.clamp(y0, y1)))
                            .filter(|p| p.0.is_finite() && p.1.is_finite()),
                        color.stroke_width(2),
                    ))
                    .map_err(|e| anyhow::anyhow!("plot: {e}"))?
                    .label(s.label.as_str())
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2))
                    });
            }
            if !panel.series.is_empty() {
                chart
                    .configure_series_labels()
                    .label_font(font(12))
                    .background_style(WHITE.mix(0.85))
                    .border_style(BLACK)
                    .draw()
                    .map_err(|e| anyhow::anyhow!("plot: {e}"))?;
            }
        }
        root.present().map_err(|e| anyhow::anyhow!("plot: {e}"))?;
    }
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, width, height);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut w = enc.write_header()?;
        w.write_image_data(&buf)?;
        w.finish()?;
    }
    Ok(out)
}
