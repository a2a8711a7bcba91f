//! The charts of `corrugation`: [`corrugation::figures::Figure`]s drawn as
//! PNG (embedded DejaVu Sans through ab_glyph, so no system font is
//! involved) and SVG, one figure to a file ([`Chart`]) or several as the
//! panels of one plot ([`PlotFormat::render`]). The figures' data and
//! their CSV are the library's; this crate only draws, so that the core
//! and the Python package build without a plotting dependency.
//!
//! The ab_glyph backend cannot rotate text, so the y-axis quantity is written
//! horizontally above the axis in both formats, the same way.

use std::sync::Once;

pub mod paper;
pub mod receptance;

use anyhow::{Context, Result, anyhow};
use plotters::coord::Shift;
use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint};
use plotters::coord::types::RangedCoordf64;
use plotters::element::DashedPathElement;
use plotters::prelude::*;

use corrugation::figures::{CurveStyle, DifferenceSeries, Figure, LogAxis, LogTick, Scale};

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
/// A figure with a difference panel is taller, so that its main panel keeps
/// about the height of the others'.
const SIZE_WITH_DIFFERENCE: (u32, u32) = (960, 860);
/// Share of the plot area (under the title) given to the main panel when a
/// difference panel is drawn under it.
const MAIN_SHARE: f64 = 0.66;
/// Dash pattern of [`CurveStyle::Dashed`], in pixels along the drawn path.
const DASH_ON_PX: f64 = 10.0;
const DASH_OFF_PX: f64 = 6.0;
const Y_LABEL_AREA: u32 = 84;
const NOTE_COLOR: RGBColor = RGBColor(90, 90, 90);
const DIFFERENCE_COLOR: RGBColor = RGBColor(40, 40, 40);

/// An axis as drawn: linear over a range, linear over a range the figure
/// fixes (values held to it), or log10 over whole decades (positions are
/// then log10 of the values).
#[derive(Debug, Clone, Copy)]
enum Axis {
    Linear(f64, f64),
    Held(f64, f64),
    Log(LogAxis),
}

impl Axis {
    /// Where a data point with coordinate `v` is drawn; NaN where it is not
    /// drawn (v <= 0 on a log axis).
    fn point(&self, v: f64) -> f64 {
        match *self {
            Axis::Linear(..) => v,
            Axis::Held(a, b) if !v.is_nan() => v.clamp(a, b),
            Axis::Held(..) => v,
            Axis::Log(a) if v > 0.0 => a.position(v),
            Axis::Log(_) => f64::NAN,
        }
    }

    /// Where the end `v` of an error bar (or the foot of a bar) is drawn:
    /// held to the axis.
    fn bar_end(&self, v: f64) -> f64 {
        match self {
            Axis::Log(a) => a.position(v),
            _ => self.point(v),
        }
    }

    /// The axis range in drawing positions.
    fn range(&self) -> (f64, f64) {
        match *self {
            Axis::Linear(a, b) | Axis::Held(a, b) => (a, b),
            Axis::Log(a) => (f64::from(a.lo), f64::from(a.hi)),
        }
    }

    /// The coordinate plotters maps it with.
    fn coord(&self) -> AxisCoord {
        match *self {
            Axis::Linear(a, b) | Axis::Held(a, b) => AxisCoord::Linear((a..b).into()),
            Axis::Log(axis) => {
                let ticks = axis.ticks();
                let (bold, light): (Vec<&LogTick>, Vec<&LogTick>) =
                    ticks.iter().partition(|t| t.major || t.label.is_some());
                AxisCoord::Log(LogCoord {
                    lo: f64::from(axis.lo),
                    hi: f64::from(axis.hi),
                    bold: bold.iter().map(|t| t.log10).collect(),
                    light: light.iter().map(|t| t.log10).collect(),
                })
            }
        }
    }

    /// The tick labels: [`tick`] on a linear axis, the labels of
    /// [`LogAxis::ticks`] (none between them) on a log axis.
    fn formatter(&self) -> Box<dyn Fn(&f64) -> String> {
        match *self {
            Axis::Linear(a, b) | Axis::Held(a, b) => Box::new(move |v: &f64| tick(*v, (a, b))),
            Axis::Log(axis) => {
                let ticks = axis.ticks();
                Box::new(move |v: &f64| {
                    ticks
                        .iter()
                        .find(|t| (t.log10 - v).abs() < 1e-9)
                        .and_then(|t| t.label.clone())
                        .unwrap_or_default()
                })
            }
        }
    }
}

/// The range (lo, hi) of `values` (finite ones; zero included when
/// `from_zero`), widened by `frac` of its width on each side. `None` when no
/// value is finite.
fn padded_range(
    values: impl IntoIterator<Item = f64>,
    from_zero: bool,
    frac: f64,
) -> Option<(f64, f64)> {
    let (mut a, mut b) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.into_iter().filter(|v| v.is_finite()) {
        a = a.min(v);
        b = b.max(v);
    }
    if !a.is_finite() {
        return None;
    }
    if from_zero {
        (a, b) = (a.min(0.0), b.max(0.0));
    }
    let w = if b > a {
        b - a
    } else if a != 0.0 {
        a.abs() * 0.1
    } else {
        // All zero (a difference of identical curves): a unit range about 0.
        return Some((-1.0, 1.0));
    };
    Some((a - frac * w, b + frac * w))
}

/// A log axis's coordinate: positions log10(v) mapped linearly, with the
/// ticks of [`LogAxis::ticks`] as its key points (labelled ones bold, the
/// others light).
struct LogCoord {
    lo: f64,
    hi: f64,
    bold: Vec<f64>,
    light: Vec<f64>,
}

/// The coordinate of an [`Axis`]: plotters' own on a linear axis, a
/// [`LogCoord`] on a log axis.
enum AxisCoord {
    Linear(RangedCoordf64),
    Log(LogCoord),
}

impl Ranged for AxisCoord {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, v: &f64, limit: (i32, i32)) -> i32 {
        match self {
            AxisCoord::Linear(r) => r.map(v, limit),
            AxisCoord::Log(c) => {
                let frac = (v - c.lo) / (c.hi - c.lo);
                limit.0 + (f64::from(limit.1 - limit.0) * frac).round() as i32
            }
        }
    }

    fn key_points<H: KeyPointHint>(&self, hint: H) -> Vec<f64> {
        match self {
            AxisCoord::Linear(r) => r.key_points(hint),
            AxisCoord::Log(c) if hint.weight().allow_light_points() => c.light.clone(),
            AxisCoord::Log(c) => c.bold.clone(),
        }
    }

    fn range(&self) -> std::ops::Range<f64> {
        match self {
            AxisCoord::Linear(r) => r.range(),
            AxisCoord::Log(c) => c.lo..c.hi,
        }
    }
}

/// Renders and saves [`Figure`]s.
pub struct Chart<'a>(pub &'a Figure);

impl Chart<'_> {
    fn size(&self) -> (u32, u32) {
        if self.0.difference.is_some() {
            SIZE_WITH_DIFFERENCE
        } else {
            SIZE
        }
    }

    /// The x and y axes of the drawn points: linear over the data (and zero
    /// in y with `y_from_zero`; widened for bars), the figure's fixed y
    /// range, or its log10 axes.
    fn axes(&self) -> Result<(Axis, Axis)> {
        let no_data = || anyhow!("chart '{}' has no finite data", self.0.title);
        let drawn = |v: f64, scale: Scale| match scale {
            Scale::Linear => v.is_finite(),
            Scale::Log10(_) => v.is_finite() && v > 0.0,
        };
        let mut xs = Vec::new();
        let mut ys = Vec::new();
        for s in &self.0.curves {
            for (k, (&x, &y)) in s.x.iter().zip(&s.y).enumerate() {
                if drawn(x, self.0.x_scale) && drawn(y, self.0.y_scale) {
                    let e = s.yerr.as_ref().map_or(0.0, |e| e[k]);
                    xs.push(x);
                    ys.extend([y - e, y + e]);
                }
            }
        }
        let bars = self.0.curves.iter().any(|c| c.style == CurveStyle::Bars);
        let x = match self.0.x_scale {
            Scale::Linear => {
                let pad = if bars { 0.03 } else { 0.0 };
                let (a, b) = padded_range(xs, false, pad).ok_or_else(no_data)?;
                Axis::Linear(a, b)
            }
            Scale::Log10(axis) if !xs.is_empty() => Axis::Log(axis),
            Scale::Log10(_) => return Err(no_data()),
        };
        let y = match (self.0.y_limits, self.0.y_scale) {
            (Some((a, b)), Scale::Linear) if a < b => Axis::Held(a, b),
            (_, Scale::Linear) => {
                let (a, b) = padded_range(ys, self.0.y_from_zero, 0.06).ok_or_else(no_data)?;
                Axis::Linear(a, b)
            }
            (_, Scale::Log10(axis)) => Axis::Log(axis),
        };
        Ok((x, y))
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let err = drawing_error::<DB>(&self.0.title);
        root.fill(&WHITE).map_err(err)?;
        let (x, y) = self.axes()?;
        let rest = self.header(root)?;
        match self.0.difference_series()? {
            Some(diff) => {
                let h = f64::from(rest.dim_in_pixel().1);
                let (main, lower) = rest.split_vertically((MAIN_SHARE * h).round() as u32);
                self.main_panel(&main, x, y, false)?;
                let label = self.0.difference.as_ref().map(|d| d.panel_label());
                self.difference_panel(&lower, x, &diff, &label.unwrap_or_default())?;
            }
            None => self.main_panel(&rest, x, y, true)?,
        }
        root.present().map_err(err)?;
        Ok(())
    }

    /// Draws the title and the note (wrapped to the width) and returns the
    /// area under them.
    fn header<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<DrawingArea<DB, Shift>>
    where
        DB::ErrorType: 'static,
    {
        let err = drawing_error::<DB>(&self.0.title);
        let note_font = ("sans-serif", 15).into_font().color(&NOTE_COLOR);
        let width = f64::from(root.dim_in_pixel().0) - 28.0;
        let lines = match &self.0.note {
            Some(n) => wrap(n, |t| {
                root.estimate_text_size(t, &note_font)
                    .map_or(f64::INFINITY, |(w, _)| f64::from(w))
                    <= width
            }),
            None => Vec::new(),
        };
        let height = 40 + 22 * lines.len() as u32;
        let (title_area, rest) = root.split_vertically(height);
        title_area
            .draw(&Text::new(
                self.0.title.clone(),
                (14, 8),
                ("sans-serif", 22).into_font(),
            ))
            .map_err(err)?;
        for (k, line) in lines.into_iter().enumerate() {
            title_area
                .draw(&Text::new(
                    line,
                    (14, 38 + 20 * k as i32),
                    note_font.clone(),
                ))
                .map_err(err)?;
        }
        Ok(rest)
    }

    /// The main panel: the y-axis quantity above it, the mesh, the curves and
    /// their legend; the x-axis quantity under it when `x_desc`.
    fn main_panel<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        x: Axis,
        y: Axis,
        x_desc: bool,
    ) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let err = drawing_error::<DB>(&self.0.title);
        area.draw(&Text::new(
            self.0.y_label.clone(),
            (14, 2),
            ("sans-serif", 16).into_font(),
        ))
        .map_err(err)?;
        let x_label = if x_desc {
            self.0.x_label.clone()
        } else {
            String::new()
        };
        let mut chart = ChartBuilder::on(area)
            .margin_left(14)
            .margin_right(28)
            .margin_top(26)
            .margin_bottom(10)
            .x_label_area_size(if x_desc { 48 } else { 28 })
            .y_label_area_size(Y_LABEL_AREA)
            .build_cartesian_2d(x.coord(), y.coord())
            .map_err(err)?;
        let (xfmt, yfmt) = (x.formatter(), y.formatter());
        chart
            .configure_mesh()
            .x_desc(x_label)
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 16))
            .x_label_formatter(&*xfmt)
            .y_label_formatter(&*yfmt)
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(err)?;
        self.curves_and_legend(&mut chart, x, y)
    }

    /// Draws every curve of the figure on `chart` (positions from `x` and
    /// `y`), then the legend.
    fn curves_and_legend<'a, DB>(
        &self,
        chart: &mut ChartContext<'a, DB, Cartesian2d<AxisCoord, AxisCoord>>,
        x: Axis,
        y: Axis,
    ) -> Result<()>
    where
        DB: DrawingBackend + 'a,
        DB::ErrorType: 'static,
    {
        let err = drawing_error::<DB>(&self.0.title);
        // Pixels per unit of the x and the y position, for the dash pattern.
        let (px, py) = chart.plotting_area().get_pixel_range();
        let ((x0, x1), (y0, y1)) = (x.range(), y.range());
        let scale = (
            f64::from(px.end - px.start) / (x1 - x0),
            f64::from(py.end - py.start) / (y1 - y0),
        );
        for s in &self.0.curves {
            let color = PALETTE[s.color % PALETTE.len()];
            let style = ShapeStyle::from(&color).stroke_width(2);
            let anno = self.draw_curve(chart, s, (x, y), scale, color)?;
            let kind = s.style;
            // The legend's mark: a marker, a bar, a dash pair or a line.
            anno.label(s.label.clone())
                .legend(move |(x, y)| match kind {
                    CurveStyle::Points | CurveStyle::ErrorBars => {
                        Circle::new((x + 9, y), 4, style.filled()).into_dyn()
                    }
                    CurveStyle::Bars => {
                        Rectangle::new([(x + 3, y - 5), (x + 15, y + 5)], style.filled()).into_dyn()
                    }
                    CurveStyle::Dashed => {
                        DashedPathElement::new(vec![(x, y), (x + 18, y)], 7, 4, style).into_dyn()
                    }
                    CurveStyle::Line => {
                        PathElement::new(vec![(x, y), (x + 18, y)], style).into_dyn()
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
        Ok(())
    }

    /// Draws one curve on `chart` in its style and `color` (positions from
    /// the axes; `scale` the pixels per unit of the x and the y position,
    /// for the dash pattern): a line, dashes or markers along each finite
    /// run, error bars at the finite points, or bars from zero; returns its
    /// series for the legend.
    fn draw_curve<'a, 'b, DB>(
        &self,
        chart: &'b mut ChartContext<'a, DB, Cartesian2d<AxisCoord, AxisCoord>>,
        s: &corrugation::figures::Curve,
        (x, y): (Axis, Axis),
        scale: (f64, f64),
        color: RGBColor,
    ) -> Result<&'b mut plotters::chart::SeriesAnno<'a, DB>>
    where
        DB: DrawingBackend + 'a,
        DB::ErrorType: 'static,
    {
        let err = drawing_error::<DB>(&self.0.title);
        let style = ShapeStyle::from(&color).stroke_width(2);
        let pts: Vec<(f64, f64)> =
            s.x.iter()
                .zip(&s.y)
                .map(|(&u, &v)| (x.point(u), y.point(v)))
                .collect();
        let runs = finite_runs(&pts);
        Ok(match s.style {
            CurveStyle::Line => chart
                .draw_series(runs.into_iter().map(|r| PathElement::new(r, style)))
                .map_err(err)?,
            CurveStyle::Dashed => {
                let dashes = runs
                    .iter()
                    .flat_map(|r| dash(r, scale, DASH_ON_PX, DASH_OFF_PX));
                chart
                    .draw_series(dashes.map(|seg| PathElement::new(seg, style)))
                    .map_err(err)?
            }
            CurveStyle::Points => chart
                .draw_series(
                    runs.iter()
                        .flatten()
                        .map(|&p| Circle::new(p, 4, ShapeStyle::from(&color).filled())),
                )
                .map_err(err)?,
            CurveStyle::Bars => {
                let (w, foot) = (bar_half_width(&pts, x.range()), y.bar_end(0.0));
                chart
                    .draw_series(
                        runs.iter().flatten().map(|&(u, v)| {
                            Rectangle::new([(u - w, foot), (u + w, v)], color.filled())
                        }),
                    )
                    .map_err(err)?
            }
            CurveStyle::ErrorBars => {
                let e = s.yerr.clone().unwrap_or_else(|| vec![0.0; s.y.len()]);
                let bars = s.x.iter().zip(&s.y).zip(&e).filter(|((u, v), e)| {
                    x.point(**u).is_finite() && y.point(**v).is_finite() && e.is_finite()
                });
                chart
                    .draw_series(bars.map(|((&u, &v), &e)| {
                        ErrorBar::new_vertical(
                            x.point(u),
                            y.bar_end(v - e),
                            y.point(v),
                            y.bar_end(v + e),
                            ShapeStyle::from(&color).filled(),
                            8,
                        )
                    }))
                    .map_err(err)?
            }
        })
    }

    /// The difference panel under the main one: `label` above it, the
    /// difference as a line against the shared x axis, a zero line, and the
    /// x-axis quantity under it.
    fn difference_panel<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        x: Axis,
        diff: &DifferenceSeries,
        label: &str,
    ) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let err = drawing_error::<DB>(&self.0.title);
        let d = diff.drawn();
        let (y0, y1) = padded_range(d.iter().copied(), true, 0.08)
            .ok_or_else(|| anyhow!("chart '{}': no finite difference", self.0.title))?;
        let y = Axis::Linear(y0, y1);
        area.draw(&Text::new(
            label.to_string(),
            (14, 2),
            ("sans-serif", 16).into_font(),
        ))
        .map_err(err)?;
        let mut chart = ChartBuilder::on(area)
            .margin_left(14)
            .margin_right(28)
            .margin_top(26)
            .margin_bottom(10)
            .x_label_area_size(48)
            .y_label_area_size(Y_LABEL_AREA)
            .build_cartesian_2d(x.coord(), y.coord())
            .map_err(err)?;
        let (xfmt, yfmt) = (x.formatter(), y.formatter());
        chart
            .configure_mesh()
            .x_desc(self.0.x_label.clone())
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 16))
            .x_label_formatter(&*xfmt)
            .y_label_formatter(&*yfmt)
            .y_labels(6)
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(err)?;
        let (x0, x1) = x.range();
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(x0, 0.0), (x1, 0.0)],
                RGBColor(150, 150, 150),
            )))
            .map_err(err)?;
        let pts: Vec<(f64, f64)> = diff
            .x
            .iter()
            .map(|&u| x.point(u))
            .zip(d.iter().copied())
            .collect();
        chart
            .draw_series(
                finite_runs(&pts)
                    .into_iter()
                    .map(|r| PathElement::new(r, DIFFERENCE_COLOR.stroke_width(1))),
            )
            .map_err(err)?;
        Ok(())
    }
    /// Renders the chart as PNG bytes.
    pub fn png(&self) -> Result<Vec<u8>> {
        register_font();
        let (w, h) = self.size();
        let mut rgb = vec![0u8; (w * h * 3) as usize];
        {
            let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
            self.draw(&root)?;
        }
        encode_png(&rgb, w, h)
    }

    /// Renders the chart as an SVG document.
    pub fn svg(&self) -> Result<String> {
        register_font();
        let mut s = String::new();
        {
            let root = SVGBackend::with_string(&mut s, self.size()).into_drawing_area();
            self.draw(&root)?;
        }
        Ok(s)
    }
}

/// The error mapper of a drawing on backend `DB`, naming the chart.
fn drawing_error<DB: DrawingBackend>(
    title: &str,
) -> impl Fn(DrawingAreaErrorKind<DB::ErrorType>) -> anyhow::Error + Copy + '_
where
    DB::ErrorType: 'static,
{
    move |e| anyhow!("drawing '{title}': {e:?}")
}

/// Encodes 8-bit RGB pixels as PNG, deflated at zlib level 1 (the png
/// crate's adaptive filter kept): the same pixels as its default level 6
/// in about an eighth of the encoder's time, the files about 1.4 times
/// the size (`paper`'s 35 PNGs: 3.1 MB against 2.2 MB; the encoder 1.1 %
/// of `paper`'s CPU time against 4.6 %, perf, one thread; docs/architecture.md,
/// "The charts").
fn encode_png(rgb: &[u8], w: u32, h: u32) -> Result<Vec<u8>> {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_deflate_compression(png::DeflateCompression::Level(1));
        let mut writer = enc.write_header().context("PNG header")?;
        writer.write_image_data(rgb).context("PNG data")?;
        writer.finish().context("PNG end")?;
    }
    Ok(out)
}

/// Greedy word wrap: the longest lines of whole words for which `fits`
/// holds (a word too long for a line gets a line of its own).
fn wrap(text: &str, fits: impl Fn(&str) -> bool) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    let mut cur = String::new();
    for word in text.split_whitespace() {
        let candidate = if cur.is_empty() {
            word.to_string()
        } else {
            format!("{cur} {word}")
        };
        if cur.is_empty() || fits(&candidate) {
            cur = candidate;
        } else {
            lines.push(std::mem::replace(&mut cur, word.to_string()));
        }
    }
    if !cur.is_empty() {
        lines.push(cur);
    }
    lines
}

/// A tick value that is zero up to the rounding of the tick positions
/// (1e-9 of the axis span) is shown as 0.
fn snap(v: f64, span: f64) -> f64 {
    if v.abs() <= 1e-9 * span.abs() { 0.0 } else { v }
}

/// Tick labels of an axis from `lo` to `hi`: plain when the axis's largest
/// magnitude is moderate (1e-2 to 1e5), scientific otherwise, the same for
/// every tick of the axis.
fn tick(v: f64, (lo, hi): (f64, f64)) -> String {
    let v = snap(v, hi - lo);
    if v == 0.0 {
        "0".into()
    } else if (1e-2..1e5).contains(&lo.abs().max(hi.abs())) {
        let s = format!("{v:.4}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        s.to_string()
    } else {
        format!("{v:.2e}")
    }
}

/// The runs of consecutive finite points of a polyline (a non-finite point
/// breaks the line; a run of one point is kept, for markers).
fn finite_runs(pts: &[(f64, f64)]) -> Vec<Vec<(f64, f64)>> {
    pts.split(|p| !(p.0.is_finite() && p.1.is_finite()))
        .filter(|r| !r.is_empty())
        .map(<[(f64, f64)]>::to_vec)
        .collect()
}

/// Splits a polyline into dashes `on` pixels long with gaps of `off`
/// pixels, measured along the path as drawn (`scale` = pixels per unit of x
/// and of y). Every vertex inside a dash is kept and the dash ends are
/// interpolated on the path, so the drawn dashes follow the line exactly
/// and no stretch of it longer than `off` pixels goes undrawn: a narrow peak
/// is drawn to within `off` / 2 pixels of its top. (Dashes cut by the
/// distance in x alone, as before, left out every vertex in a gap: the
/// single-bin peak of fig 3(b) fell into one, and the analytic line showed
/// its neighbour, 3.5 % lower.)
fn dash(pts: &[(f64, f64)], scale: (f64, f64), on: f64, off: f64) -> Vec<Vec<(f64, f64)>> {
    let mut out = Vec::new();
    if pts.len() < 2 || on <= 0.0 || off <= 0.0 {
        return out;
    }
    let mut cur = vec![pts[0]];
    let mut drawing = true;
    let mut left = on;
    for w in pts.windows(2) {
        let (p, q) = (w[0], w[1]);
        let len = ((q.0 - p.0) * scale.0).hypot((q.1 - p.1) * scale.1);
        if len == 0.0 {
            continue;
        }
        let mut t = 0.0;
        while len * (1.0 - t) >= left {
            t += left / len;
            let c = (p.0 + t * (q.0 - p.0), p.1 + t * (q.1 - p.1));
            if drawing {
                cur.push(c);
                out.push(std::mem::take(&mut cur));
            } else {
                cur = vec![c];
            }
            drawing = !drawing;
            left = if drawing { on } else { off };
        }
        left -= len * (1.0 - t);
        if drawing {
            cur.push(q);
        }
    }
    if drawing && cur.len() > 1 {
        out.push(cur);
    }
    out
}

// ---------------------------------------------------------------------------
// Several figures as the panels of one plot (`optimize`, `site`, `receptance`).

/// The half-width of the bars at the positions `pts` (x, y): 0.4 of the
/// spacing of the first two, at least 0.2 % of the axis `(x0, x1)`.
fn bar_half_width(pts: &[(f64, f64)], (x0, x1): (f64, f64)) -> f64 {
    let floor = 0.002 * (x1 - x0);
    match pts {
        [a, b, ..] => (0.4 * (b.0 - a.0).abs()).max(floor),
        _ => floor,
    }
}

/// How the panels of a plot are laid out.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Arrangement {
    /// Side by side, left to right.
    Row,
    /// Stacked, top to bottom.
    Column,
}

/// Draws `figures` as [`Chart`] draws each, in equal areas of `root`, and
/// presents it.
fn draw_figures<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    figures: &[Figure],
    arrangement: Arrangement,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(plot_error)?;
    let n = figures.len().max(1);
    let areas = match arrangement {
        Arrangement::Row => root.split_evenly((1, n)),
        Arrangement::Column => root.split_evenly((n, 1)),
    };
    for (area, figure) in areas.iter().zip(figures) {
        Chart(figure).draw(area)?;
    }
    root.present().map_err(plot_error)
}

/// The format of a plot file, picked by its extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlotFormat {
    /// `.png`
    Png,
    /// `.svg`
    Svg,
}
impl PlotFormat {
    /// The format named by the extension of `path` (`png` or `svg`, any
    /// case); refuses another or none, naming the flag.
    pub fn of(flag: &str, path: &std::path::Path) -> Result<Self> {
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase());
        match ext.as_deref() {
            Some("png") => Ok(PlotFormat::Png),
            Some("svg") => Ok(PlotFormat::Svg),
            other => Err(anyhow!(
                "{flag} {}: {}; the extension picks the format: .png or .svg",
                path.display(),
                match other {
                    Some(e) => format!("unknown plot extension .{e}"),
                    None => "no extension".to_string(),
                }
            )),
        }
    }

    /// Renders `figures` in this format, `size` pixels (width, height),
    /// each drawn as [`Chart`] draws it.
    pub fn render(
        self,
        (width, height): (u32, u32),
        figures: &[Figure],
        arrangement: Arrangement,
    ) -> Result<Vec<u8>> {
        register_font();
        match self {
            PlotFormat::Png => {
                let mut buf = vec![255u8; (width * height * 3) as usize];
                draw_figures(
                    BitMapBackend::with_buffer(&mut buf, (width, height)).into_drawing_area(),
                    figures,
                    arrangement,
                )?;
                encode_png(&buf, width, height)
            }
            PlotFormat::Svg => {
                let mut s = String::new();
                draw_figures(
                    SVGBackend::with_string(&mut s, (width, height)).into_drawing_area(),
                    figures,
                    arrangement,
                )?;
                Ok(s.into_bytes())
            }
        }
    }
}

fn plot_error<E: std::fmt::Display>(e: E) -> anyhow::Error {
    anyhow!("plot: {e}")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The drawn path of `dashes` is the polyline's: every dash point lies
    /// on it, and the parts left undrawn are at most `off` pixels long.
    #[test]
    fn dashes_follow_the_path_and_keep_a_narrow_peak() {
        // A one-sample spike, as fig 3(b)'s peak: 1 px per unit in x and y.
        let mut pts: Vec<(f64, f64)> = (0..200).map(|k| (f64::from(k), 0.0)).collect();
        pts[101].1 = 100.0;
        for shift in 0..16 {
            // Every phase of the pattern against the spike.
            let mut p = pts.clone();
            p.insert(0, (-f64::from(shift), 0.0));
            let dashes = dash(&p, (1.0, 1.0), DASH_ON_PX, DASH_OFF_PX);
            let top = dashes
                .iter()
                .flatten()
                .map(|q| q.1)
                .fold(f64::NEG_INFINITY, f64::max);
            // The top of the spike is drawn to within off / 2 pixels (its
            // flanks are nearly vertical).
            assert!(
                top >= 100.0 - DASH_OFF_PX / 2.0 - 0.1,
                "shift {shift}: top {top}"
            );
            for d in &dashes {
                let len: f64 = d
                    .windows(2)
                    .map(|w| (w[1].0 - w[0].0).hypot(w[1].1 - w[0].1))
                    .sum();
                assert!(len <= DASH_ON_PX + 1e-9, "dash of {len} px");
            }
        }
    }

    #[test]
    fn dashes_alternate_on_and_off_along_a_straight_line() {
        let pts = [(0.0, 0.0), (100.0, 0.0)];
        let dashes = dash(&pts, (1.0, 1.0), 10.0, 6.0);
        // 100 px = 6 full periods of 16 px (96 px) and a 4 px start of a dash.
        assert_eq!(dashes.len(), 7);
        for (k, d) in dashes.iter().enumerate() {
            assert!((d[0].0 - 16.0 * k as f64).abs() < 1e-9, "{d:?}");
        }
        assert!((dashes[6].last().unwrap().0 - 100.0).abs() < 1e-9);
        // The pattern is measured in pixels: a y scale of 0 px per unit
        // makes a vertical line one point long, drawn as nothing.
        assert!(dash(&[(0.0, 0.0), (0.0, 5.0)], (1.0, 0.0), 10.0, 6.0).is_empty());
    }

    #[test]
    fn non_finite_points_break_a_line() {
        let pts = [
            (0.0, 1.0),
            (1.0, f64::NAN),
            (2.0, 3.0),
            (3.0, 4.0),
            (4.0, f64::INFINITY),
        ];
        assert_eq!(
            finite_runs(&pts),
            vec![vec![(0.0, 1.0)], vec![(2.0, 3.0), (3.0, 4.0)]]
        );
    }

    #[test]
    fn notes_wrap_at_words() {
        let lines = wrap("aa bb cc ddddddd e", |t| t.len() <= 5);
        assert_eq!(lines, ["aa bb", "cc", "ddddddd", "e"]);
        assert!(wrap("", |_| true).is_empty());
    }

    #[test]
    fn ticks_of_one_axis_share_a_format() {
        assert_eq!(tick(8e-4, (0.0, 1.05e-3)), "8.00e-4");
        assert_eq!(tick(0.0, (-1e-4, 1.05e-3)), "0");
        assert_eq!(tick(0.25, (0.0, 1.0)), "0.25");
        assert_eq!(tick(1e-12, (0.0, 1.0)), "0");
    }

    #[test]
    fn a_log_figure_and_a_difference_figure_render() {
        use corrugation::figures::{Curve, Difference};
        let mut f = Figure::new("fig", "t", "x", "G_r");
        f.curves.push(Curve::new(
            "a",
            vec![0.0, 1.0, 2.0],
            vec![1e-5, 1e-6, -1e-7],
            CurveStyle::Line,
            0,
        ));
        f.curves.push(Curve::new(
            "b",
            vec![0.0, 1.0, 2.0],
            vec![1.1e-5, 1e-6, 1e-7],
            CurveStyle::Dashed,
            1,
        ));
        f.log_companion = Some("G_r".into());
        let log = f.log_view().unwrap();
        assert!(Chart(&log).svg().unwrap().contains("1e-7"));
        f.difference = Some(Difference::new("b", "a", "b - a", false));
        let png = Chart(&f).png().unwrap();
        assert_eq!(&png[1..4], b"PNG");
    }

    #[test]
    fn bars_a_log_x_axis_and_held_limits_render() {
        use corrugation::figures::Curve;
        let mut bars = Figure::new("p", "policy", "x", "probability");
        bars.curves.push(Curve::new(
            "probability",
            vec![0.9, 1.0, 1.1],
            vec![0.2, 0.5, 0.3],
            CurveStyle::Bars,
            1,
        ));
        let mut log = Figure::new("g", "receptance", "frequency, Hz", "dB");
        log.curves.push(Curve::new(
            "midspan",
            vec![20.0, 300.0, 3000.0],
            vec![-160.0, -175.0, -1e9],
            CurveStyle::Line,
            0,
        ));
        log.x_scale = Scale::Log10(LogAxis { lo: 1, hi: 4 });
        log.y_limits = Some((-200.0, -150.0));
        let (x, y) = Chart(&log).axes().unwrap();
        // The last point is held to the bottom of the fixed range, the
        // abscissae drawn at log10 f.
        assert_eq!(y.point(-1e9), -200.0);
        assert!((x.point(300.0) - 300f64.log10()).abs() < 1e-12);
        assert!(x.point(-1.0).is_nan());
        let svg = PlotFormat::Svg
            .render((900, 400), &[bars, log.clone()], Arrangement::Row)
            .unwrap();
        let svg = String::from_utf8(svg).unwrap();
        for label in ["probability", "midspan", "1000", "100"] {
            assert!(svg.contains(label), "{label}");
        }
        let png = PlotFormat::Png
            .render((600, 800), &[log], Arrangement::Column)
            .unwrap();
        assert_eq!(&png[1..4], b"PNG");
    }
}
