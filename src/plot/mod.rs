//! Headless PNG plotting for soilbag studies.
//!
//! Pure Rust (plotters' bitmap backend with an embedded DejaVu Sans font), so
//! it needs no system font libraries and gives the same bytes for the same
//! input. Two kinds of figure are provided:
//!
//! * [`LinePlot`]: x–y curves (lines, markers, dashed theory lines) with a
//!   legend and automatic ranges; several can share one image through
//!   [`save_multi_png`].
//! * [`SegmentPlot`]: line segments coloured by a value (e.g. a bag outline
//!   coloured by tension) with a colour bar, at equal aspect by default.
//!
//! ```no_run
//! use soilbag::plot::LinePlot;
//! LinePlot::new("Compression", "axial strain (%)", "stress (kPa)")
//!     .line("50 kPa", vec![(0.0, 0.0), (1.0, 80.0), (2.0, 120.0)])
//!     .dashed("theory", vec![(0.0, 0.0), (2.0, 130.0)])
//!     .save_png("out/compression.png", 800, 600)
//!     .unwrap();
//! ```

use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::{register_font, FontStyle, FontTransform};

/// The embedded font (DejaVu Sans, see `assets/DejaVuSans-LICENSE.txt`).
pub(crate) static FONT_BYTES: &[u8] = include_bytes!(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/DejaVuSans.ttf"));

/// Font family name used for every text drawn by this module.
pub(crate) const FONT: &str = "sans-serif";

/// Smallest accepted image side, in pixels.
const MIN_SIDE: u32 = 64;
/// Largest accepted image side, in pixels.
const MAX_SIDE: u32 = 16_384;
/// Smallest accepted panel size (width, height), in pixels.
const MIN_PANEL: (u32, u32) = (120, 100);

/// Registers the embedded font with plotters exactly once.
pub(crate) fn ensure_font() -> Result<(), PlotError> {
    static REGISTERED: OnceLock<Result<(), String>> = OnceLock::new();
    REGISTERED
        .get_or_init(|| {
            // plotters looks fonts up by family name and falls back to the
            // Normal style, so one registration per family covers bold etc.
            for family in ["sans-serif", "serif", "monospace"] {
                register_font(family, FontStyle::Normal, FONT_BYTES)
                    .map_err(|_| "embedded font DejaVuSans.ttf is invalid".to_string())?;
            }
            Ok(())
        })
        .clone()
        .map_err(PlotError::Font)
}

// ---------------------------------------------------------------------------
// Errors
// ---------------------------------------------------------------------------

/// Why a plot could not be produced.
#[derive(Debug, Clone, PartialEq)]
pub enum PlotError {
    /// There is nothing to draw (no series, or a series without points).
    Empty(String),
    /// A coordinate or value is NaN or infinite.
    NonFinite(String),
    /// An argument is out of range (image size, axis range, column count, file name).
    InvalidInput(String),
    /// The embedded font could not be registered.
    Font(String),
    /// Drawing or writing the image failed.
    Draw {
        /// The file being written (`<memory>` for in-memory renders).
        path: PathBuf,
        /// The underlying plotters / image error.
        message: String,
    },
}

impl fmt::Display for PlotError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PlotError::Empty(m) => write!(f, "nothing to plot: {m}"),
            PlotError::NonFinite(m) => write!(f, "non-finite data: {m}"),
            PlotError::InvalidInput(m) => write!(f, "invalid plot input: {m}"),
            PlotError::Font(m) => write!(f, "font error: {m}"),
            PlotError::Draw { path, message } => {
                write!(f, "failed to draw {}: {message}", path.display())
            }
        }
    }
}

impl std::error::Error for PlotError {}

/// Internal drawing result: plotters errors flattened to a message, given a
/// path later.
type DrawResult = Result<(), String>;

fn de<E: std::error::Error + Send + Sync>(e: DrawingAreaErrorKind<E>) -> String {
    e.to_string()
}

// ---------------------------------------------------------------------------
// Colours
// ---------------------------------------------------------------------------

/// Okabe–Ito colour-blind-friendly palette (yellow moved last: it is faint on white).
pub const PALETTE: [(u8, u8, u8); 8] = [
    (0, 114, 178),   // blue
    (213, 94, 0),    // vermillion
    (0, 158, 115),   // bluish green
    (230, 159, 0),   // orange
    (204, 121, 167), // reddish purple
    (86, 180, 233),  // sky blue
    (0, 0, 0),       // black
    (240, 228, 66),  // yellow
];

/// Colour of a series.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Colour {
    /// Palette entry chosen by the series' position in its plot.
    #[default]
    Auto,
    /// Entry of [`PALETTE`] (taken modulo its length).
    Palette(usize),
    /// Explicit red, green, blue.
    Rgb(u8, u8, u8),
}

impl Colour {
    fn resolve(self, index: usize) -> RGBColor {
        let (r, g, b) = match self {
            Colour::Auto => PALETTE[index % PALETTE.len()],
            Colour::Palette(i) => PALETTE[i % PALETTE.len()],
            Colour::Rgb(r, g, b) => (r, g, b),
        };
        RGBColor(r, g, b)
    }
}

/// Viridis anchors at 0, 0.1, …, 1 (matplotlib).
const VIRIDIS: [(u8, u8, u8); 11] = [
    (68, 1, 84),
    (72, 36, 117),
    (65, 68, 135),
    (53, 95, 141),
    (42, 120, 142),
    (33, 145, 140),
    (34, 168, 132),
    (68, 191, 112),
    (122, 209, 81),
    (189, 223, 38),
    (253, 231, 37),
];

/// Viridis-like colour map: `t` in [0, 1] (clamped; NaN maps to 0) to RGB.
pub fn viridis(t: f64) -> (u8, u8, u8) {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let x = t * (VIRIDIS.len() - 1) as f64;
    let i = (x.floor() as usize).min(VIRIDIS.len() - 2);
    let f = x - i as f64;
    let lerp = |a: u8, b: u8| (a as f64 + (b as f64 - a as f64) * f).round() as u8;
    let (a, b) = (VIRIDIS[i], VIRIDIS[i + 1]);
    (lerp(a.0, b.0), lerp(a.1, b.1), lerp(a.2, b.2))
}

// ---------------------------------------------------------------------------
// Line plots
// ---------------------------------------------------------------------------

/// An axis (or value) range `(lo, hi)` with `lo < hi`.
pub type AxisRange = (f64, f64);

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SeriesStyle {
    /// Solid line through the points.
    #[default]
    Line,
    /// Dashed line (e.g. for theory curves).
    Dashed,
    /// Markers only.
    Markers,
    /// Solid line with markers.
    LineMarkers,
}

/// One curve of a [`LinePlot`].
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend text; an empty label gives no legend entry.
    pub label: String,
    /// The (x, y) points, drawn in order.
    pub points: Vec<(f64, f64)>,
    /// Line / marker style.
    pub style: SeriesStyle,
    /// Colour ([`Colour::Auto`] picks a palette entry by position).
    pub colour: Colour,
}

impl Series {
    /// A series with automatic colour.
    pub fn new(label: impl Into<String>, points: impl IntoIterator<Item = (f64, f64)>, style: SeriesStyle) -> Self {
        Series { label: label.into(), points: points.into_iter().collect(), style, colour: Colour::Auto }
    }

    /// Sets the colour.
    pub fn colour(mut self, colour: Colour) -> Self {
        self.colour = colour;
        self
    }
}

/// Where the legend of a [`LinePlot`] goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LegendPosition {
    /// Inside the plot, top left.
    UpperLeft,
    /// Inside the plot, top right.
    #[default]
    UpperRight,
    /// Inside the plot, bottom left.
    LowerLeft,
    /// Inside the plot, bottom right.
    LowerRight,
    /// No legend.
    Hidden,
}

/// An x–y plot of one or more series, built with chained calls.
#[derive(Debug, Clone, PartialEq)]
pub struct LinePlot {
    /// Title above the plot; empty for none.
    pub title: String,
    /// x-axis caption.
    pub x_label: String,
    /// y-axis caption.
    pub y_label: String,
    /// The curves, drawn in order.
    pub series: Vec<Series>,
    /// Fixed x range, or `None` for automatic.
    pub x_range: Option<(f64, f64)>,
    /// Fixed y range, or `None` for automatic.
    pub y_range: Option<(f64, f64)>,
    /// Legend placement.
    pub legend: LegendPosition,
}

impl LinePlot {
    /// An empty plot with the given title and axis captions.
    pub fn new(title: impl Into<String>, x_label: impl Into<String>, y_label: impl Into<String>) -> Self {
        LinePlot {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            series: Vec::new(),
            x_range: None,
            y_range: None,
            legend: LegendPosition::default(),
        }
    }

    /// Adds a series.
    pub fn series(mut self, series: Series) -> Self {
        self.series.push(series);
        self
    }

    /// Adds a solid line.
    pub fn line(self, label: impl Into<String>, points: impl IntoIterator<Item = (f64, f64)>) -> Self {
        self.series(Series::new(label, points, SeriesStyle::Line))
    }

    /// Adds a dashed line.
    pub fn dashed(self, label: impl Into<String>, points: impl IntoIterator<Item = (f64, f64)>) -> Self {
        self.series(Series::new(label, points, SeriesStyle::Dashed))
    }

    /// Adds markers without a line.
    pub fn markers(self, label: impl Into<String>, points: impl IntoIterator<Item = (f64, f64)>) -> Self {
        self.series(Series::new(label, points, SeriesStyle::Markers))
    }

    /// Adds a line with markers.
    pub fn line_markers(self, label: impl Into<String>, points: impl IntoIterator<Item = (f64, f64)>) -> Self {
        self.series(Series::new(label, points, SeriesStyle::LineMarkers))
    }

    /// Fixes the x range.
    pub fn x_range(mut self, lo: f64, hi: f64) -> Self {
        self.x_range = Some((lo, hi));
        self
    }

    /// Fixes the y range.
    pub fn y_range(mut self, lo: f64, hi: f64) -> Self {
        self.y_range = Some((lo, hi));
        self
    }

    /// Sets the legend placement.
    pub fn legend(mut self, position: LegendPosition) -> Self {
        self.legend = position;
        self
    }

    /// Checks the data and returns the (x, y) axis ranges that would be used.
    pub fn ranges(&self) -> Result<(AxisRange, AxisRange), PlotError> {
        let name = |s: &Series, i: usize| {
            if s.label.is_empty() {
                format!("series #{i}")
            } else {
                format!("series #{i} \"{}\"", s.label)
            }
        };
        if self.series.is_empty() {
            return Err(PlotError::Empty(format!("plot \"{}\" has no series", self.title)));
        }
        for (i, s) in self.series.iter().enumerate() {
            if s.points.is_empty() {
                return Err(PlotError::Empty(format!("{} of plot \"{}\" has no points", name(s, i), self.title)));
            }
            if let Some(k) = s.points.iter().position(|p| !(p.0.is_finite() && p.1.is_finite())) {
                return Err(PlotError::NonFinite(format!(
                    "point {k} {:?} of {} in plot \"{}\"",
                    s.points[k],
                    name(s, i),
                    self.title
                )));
            }
        }
        let all = || self.series.iter().flat_map(|s| s.points.iter());
        let inside = |v: f64, r: Option<(f64, f64)>| r.is_none_or(|(lo, hi)| lo <= v && v <= hi);
        let x = match self.x_range {
            Some(r) => check_range(r, "x")?,
            None => auto_range(all().filter(|p| inside(p.1, self.y_range)).map(|p| p.0)),
        };
        let y = match self.y_range {
            Some(r) => check_range(r, "y")?,
            None => auto_range(all().filter(|p| inside(p.0, self.x_range)).map(|p| p.1)),
        };
        if !(x.1 - x.0).is_finite() || !(y.1 - y.0).is_finite() {
            return Err(PlotError::NonFinite(format!("axis span overflows in plot \"{}\"", self.title)));
        }
        Ok((x, y))
    }

    /// Writes the plot as a PNG (the path must end in `.png`).
    pub fn save_png(&self, path: impl AsRef<Path>, width: u32, height: u32) -> Result<(), PlotError> {
        save_multi_png(std::slice::from_ref(self), 1, path, width, height)
    }

    /// Renders the plot to an RGB buffer (`width * height * 3` bytes, row-major).
    pub fn render_rgb(&self, width: u32, height: u32) -> Result<Vec<u8>, PlotError> {
        render_multi_rgb(std::slice::from_ref(self), 1, width, height)
    }

    fn draw(&self, area: &DrawingArea<BitMapBackend<'_>, Shift>) -> DrawResult {
        let ((x0, x1), (y0, y1)) = self.ranges().map_err(|e| e.to_string())?;
        let (w, h) = area.dim_in_pixel();
        let s = scale(w, h);
        let px = |v: f64| (v * s).round().max(1.0) as u32;

        let mut builder = ChartBuilder::on(area);
        builder.margin(px(12.0)).margin_right(px(22.0)).x_label_area_size(px(48.0)).y_label_area_size(px(70.0));
        if !self.title.is_empty() {
            builder.caption(&self.title, (FONT, px(22.0)));
        }
        let mut chart = builder.build_cartesian_2d(x0..x1, y0..y1).map_err(de)?;
        let (fx, fy) = (tick_formatter(x0, x1), tick_formatter(y0, y1));
        chart
            .configure_mesh()
            .x_desc(&self.x_label)
            .y_desc(&self.y_label)
            .x_label_formatter(&fx)
            .y_label_formatter(&fy)
            .label_style((FONT, px(14.0)))
            .axis_desc_style((FONT, px(16.0)))
            .bold_line_style(BLACK.mix(0.12))
            .light_line_style(BLACK.mix(0.04))
            .x_labels(8)
            .y_labels(8)
            .draw()
            .map_err(de)?;

        let lw = px(2.0);
        let r = px(4.0) as i32;
        let mut entries = Vec::new();
        for (i, series) in self.series.iter().enumerate() {
            let colour = series.colour.resolve(i);
            let line_style = colour.stroke_width(lw);
            let pts = &series.points;
            let marker = Marker::for_index(i);
            let has_line = series.style != SeriesStyle::Markers;
            // A single point has no line to draw: show it as a marker.
            let has_markers = matches!(series.style, SeriesStyle::Markers | SeriesStyle::LineMarkers) || pts.len() == 1;
            let dashed = series.style == SeriesStyle::Dashed;

            if has_line && pts.len() > 1 {
                // plotters clamps out-of-range points onto the frame; clip instead.
                for run in clip_polyline(pts, (x0, x1), (y0, y1)) {
                    if dashed {
                        chart
                            .draw_series(DashedLineSeries::new(run, px(9.0) as i32, px(6.0) as i32, line_style))
                            .map_err(de)?;
                    } else {
                        chart.draw_series(LineSeries::new(run, line_style)).map_err(de)?;
                    }
                }
            }
            if has_markers {
                // Markers are drawn in pixel space so every shape matches the legend.
                let plot_area = chart.plotting_area();
                let pixels = plot_area.strip_coord_spec();
                let (ox, oy) = pixels.get_base_pixel();
                let (tx, ty) = (1e-9 * (x1 - x0), 1e-9 * (y1 - y0));
                for &p in pts {
                    if p.0 < x0 - tx || p.0 > x1 + tx || p.1 < y0 - ty || p.1 > y1 + ty {
                        continue;
                    }
                    let (bx, by) = plot_area.map_coordinate(&p);
                    draw_marker(&pixels, (bx - ox, by - oy), marker, colour, lw, r)?;
                }
            }
            if !series.label.is_empty() {
                entries.push(LegendEntry {
                    label: series.label.clone(),
                    colour,
                    line: has_line && pts.len() > 1,
                    dashed,
                    marker: has_markers.then_some(marker),
                });
            }
        }

        if self.legend != LegendPosition::Hidden && !entries.is_empty() {
            draw_legend(&chart.plotting_area().strip_coord_spec(), &entries, self.legend, s)?;
        }
        Ok(())
    }
}

/// Marker shapes, cycled by series index so curves differ by more than colour.
#[derive(Clone, Copy)]
enum Marker {
    Circle,
    Square,
    Triangle,
    Cross,
}

impl Marker {
    fn for_index(i: usize) -> Self {
        [Marker::Circle, Marker::Square, Marker::Triangle, Marker::Cross][i % 4]
    }
}

/// One legend row.
struct LegendEntry {
    label: String,
    colour: RGBColor,
    line: bool,
    dashed: bool,
    marker: Option<Marker>,
}

/// Draws a legend box into `area` (pixel coordinates of the plotting area).
fn draw_legend(
    area: &DrawingArea<BitMapBackend<'_>, Shift>,
    entries: &[LegendEntry],
    position: LegendPosition,
    s: f64,
) -> DrawResult {
    let px = |v: f64| (v * s).round().max(1.0) as i32;
    let font = TextStyle::from((FONT, px(14.0)).into_font()).color(&BLACK);
    let (aw, ah) = area.dim_in_pixel();
    let (aw, ah) = (aw as i32, ah as i32);
    let (lw, r) = (px(2.0) as u32, px(4.0));
    let half = px(15.0);
    let (pad, gap, row, m) = (px(7.0), px(8.0), px(20.0), px(10.0));
    let mut text_w = 0;
    for e in entries {
        let (w, _) = area.estimate_text_size(&e.label, &font).map_err(de)?;
        text_w = text_w.max(w as i32);
    }
    let bw = 2 * pad + 2 * half + gap + text_w;
    let bh = 2 * pad + row * entries.len() as i32;
    let left = matches!(position, LegendPosition::UpperLeft | LegendPosition::LowerLeft);
    let upper = matches!(position, LegendPosition::UpperLeft | LegendPosition::UpperRight);
    let x0 = if left { m } else { aw - m - bw };
    let y0 = if upper { m } else { ah - m - bh };
    let rect = [(x0, y0), (x0 + bw, y0 + bh)];
    area.draw(&Rectangle::new(rect, WHITE.mix(0.85).filled())).map_err(de)?;
    area.draw(&Rectangle::new(rect, BLACK.mix(0.5).stroke_width(1))).map_err(de)?;
    for (k, e) in entries.iter().enumerate() {
        let cy = y0 + pad + row * k as i32 + row / 2;
        let cx = x0 + pad + half;
        let style = e.colour.stroke_width(lw);
        let ends = vec![(cx - half, cy), (cx + half, cy)];
        if e.line && e.dashed {
            area.draw(&DashedPathElement::new(ends, 2 * r + 1, r + 1, style)).map_err(de)?;
        } else if e.line {
            area.draw(&PathElement::new(ends, style)).map_err(de)?;
        }
        if let Some(marker) = e.marker {
            draw_marker(area, (cx, cy), marker, e.colour, lw, r)?;
        }
        let text_style = font.pos(Pos::new(HPos::Left, VPos::Center));
        area.draw(&Text::new(e.label.clone(), (cx + half + gap, cy), text_style)).map_err(de)?;
    }
    Ok(())
}

/// Draws one marker centred at pixel `c`.
fn draw_marker(
    area: &DrawingArea<BitMapBackend<'_>, Shift>,
    c: (i32, i32),
    marker: Marker,
    colour: RGBColor,
    lw: u32,
    r: i32,
) -> DrawResult {
    let fill = colour.filled();
    match marker {
        Marker::Circle => area.draw(&Circle::new(c, r, fill)),
        Marker::Square => area.draw(&Rectangle::new([(c.0 - r + 1, c.1 - r + 1), (c.0 + r - 1, c.1 + r - 1)], fill)),
        Marker::Triangle => area.draw(&TriangleMarker::new(c, r + 1, fill)),
        Marker::Cross => area.draw(&Cross::new(c, r, colour.stroke_width(lw))),
    }
    .map_err(de)
}

/// Clips a polyline to a rectangle, returning the visible runs.
fn clip_polyline(pts: &[(f64, f64)], (x0, x1): (f64, f64), (y0, y1): (f64, f64)) -> Vec<Vec<(f64, f64)>> {
    let mut runs: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut open = false;
    for w in pts.windows(2) {
        let (a, b) = (w[0], w[1]);
        match clip_segment(a, b, (x0, x1), (y0, y1)) {
            Some([ca, cb]) => {
                if !(open && ca == a) {
                    runs.push(vec![ca]);
                }
                if let Some(run) = runs.last_mut() {
                    run.push(cb);
                }
                open = cb == b;
            }
            None => open = false,
        }
    }
    runs
}

/// Liang–Barsky clipping of segment `a`–`b`; `None` when it is fully outside.
fn clip_segment(a: (f64, f64), b: (f64, f64), (x0, x1): (f64, f64), (y0, y1): (f64, f64)) -> Option<[(f64, f64); 2]> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0_f64, 1.0_f64);
    for (p, q) in [(-dx, a.0 - x0), (dx, x1 - a.0), (-dy, a.1 - y0), (dy, y1 - a.1)] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    if t0 > t1 {
        return None;
    }
    let at = |t: f64| {
        if t == 0.0 {
            a
        } else if t == 1.0 {
            b
        } else {
            (a.0 + t * dx, a.1 + t * dy)
        }
    };
    Some([at(t0), at(t1)])
}

/// Tick label formatter for an axis spanning `span`: enough decimals for
/// the span, trailing zeros trimmed, no "-0", scientific for extreme magnitudes.
fn tick_formatter(lo: f64, hi: f64) -> impl Fn(&f64) -> String {
    let span = (hi - lo).abs().max(f64::MIN_POSITIVE);
    let big = lo.abs().max(hi.abs());
    let sci = !(1e-3..1e6).contains(&big) || span / big < 1e-4;
    let decimals = (3 - span.log10().floor() as i32).clamp(0, 12) as usize;
    move |v: &f64| {
        let v = if v.abs() < 1e-9 * span { 0.0 } else { *v };
        if sci && v != 0.0 {
            let t = format!("{v:.3e}");
            let (m, e) = t.split_once('e').unwrap_or((&t, "0"));
            let m = if m.contains('.') { m.trim_end_matches('0').trim_end_matches('.') } else { m };
            return format!("{m}e{e}");
        }
        let t = format!("{v:.decimals$}");
        let t = if t.contains('.') { t.trim_end_matches('0').trim_end_matches('.').to_string() } else { t };
        if t == "-0" {
            "0".to_string()
        } else {
            t
        }
    }
}

/// Font and stroke scale for a panel of `w` × `h` pixels (1 at about 600 × 450).
fn scale(w: u32, h: u32) -> f64 {
    (f64::from(w) / 600.0).min(f64::from(h) / 450.0).clamp(0.5, 4.0)
}

fn check_range((lo, hi): (f64, f64), axis: &str) -> Result<(f64, f64), PlotError> {
    if !(lo.is_finite() && hi.is_finite()) {
        return Err(PlotError::NonFinite(format!("{axis} range ({lo}, {hi})")));
    }
    if lo >= hi {
        return Err(PlotError::InvalidInput(format!("{axis} range ({lo}, {hi}) must have lo < hi")));
    }
    Ok((lo, hi))
}

/// Automatic axis range: data span with 5 % margins; extended to 0 when the
/// data stay on one side of 0 and 0 is within 30 % of the far end, and no
/// margin is added beyond a bound that is exactly 0.
fn auto_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    if !(lo.is_finite() && hi.is_finite()) {
        return (0.0, 1.0);
    }
    if lo >= 0.0 && lo <= 0.3 * hi {
        lo = 0.0;
    } else if hi <= 0.0 && hi >= 0.3 * lo {
        hi = 0.0;
    }
    let span = hi - lo;
    if span <= f64::EPSILON * hi.abs().max(lo.abs()).max(f64::MIN_POSITIVE) {
        let d = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
        return (lo - d, hi + d);
    }
    let pad = 0.05 * span;
    let lo = if lo == 0.0 { 0.0 } else { lo - pad };
    let hi = if hi == 0.0 { 0.0 } else { hi + pad };
    (lo, hi)
}

fn check_size(width: u32, height: u32) -> Result<(), PlotError> {
    for (name, v) in [("width", width), ("height", height)] {
        if !(MIN_SIDE..=MAX_SIDE).contains(&v) {
            return Err(PlotError::InvalidInput(format!("image {name} {v} px is outside {MIN_SIDE}..={MAX_SIDE}")));
        }
    }
    Ok(())
}

fn check_png_path(path: &Path) -> Result<(), PlotError> {
    let ok = path.extension().and_then(|e| e.to_str()).is_some_and(|e| e.eq_ignore_ascii_case("png"));
    if ok {
        Ok(())
    } else {
        Err(PlotError::InvalidInput(format!("{} does not end in .png", path.display())))
    }
}

/// Renders into a white RGB buffer; `draw` gets the whole image area.
fn render<F>(width: u32, height: u32, draw: F) -> Result<Vec<u8>, PlotError>
where
    F: FnOnce(&DrawingArea<BitMapBackend<'_>, Shift>) -> DrawResult,
{
    check_size(width, height)?;
    ensure_font()?;
    let draw_err = |message: String| PlotError::Draw { path: PathBuf::from("<memory>"), message };
    let mut buf = vec![255u8; width as usize * height as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| draw_err(de(e)))?;
        draw(&root).map_err(draw_err)?;
        root.present().map_err(|e| draw_err(de(e)))?;
    }
    Ok(buf)
}

/// Writes an RGB buffer as PNG; the file is only touched once drawing succeeded.
fn write_png(path: &Path, width: u32, height: u32, rgb: &[u8]) -> Result<(), PlotError> {
    let err = |message: String| PlotError::Draw { path: path.to_path_buf(), message };
    let mut backend = BitMapBackend::new(path, (width, height));
    backend.blit_bitmap((0, 0), (width, height), rgb).map_err(|e| err(e.to_string()))?;
    backend.present().map_err(|e| err(e.to_string()))
}

/// Renders `panels` in a grid of `cols` columns to an RGB buffer.
pub fn render_multi_rgb(panels: &[LinePlot], cols: usize, width: u32, height: u32) -> Result<Vec<u8>, PlotError> {
    if panels.is_empty() {
        return Err(PlotError::Empty("no panels".into()));
    }
    if cols == 0 {
        return Err(PlotError::InvalidInput("cols must be at least 1".into()));
    }
    let cols = cols.min(panels.len());
    let rows = panels.len().div_ceil(cols);
    let (pw, ph) = (width / cols as u32, height / rows as u32);
    if pw < MIN_PANEL.0 || ph < MIN_PANEL.1 {
        check_size(width, height)?;
        return Err(PlotError::InvalidInput(format!(
            "panels of {pw}×{ph} px are smaller than {}×{} px",
            MIN_PANEL.0, MIN_PANEL.1
        )));
    }
    // Validate everything before drawing anything.
    for p in panels {
        p.ranges()?;
    }
    render(width, height, |root| {
        for (p, area) in panels.iter().zip(root.split_evenly((rows, cols))) {
            p.draw(&area)?;
        }
        Ok(())
    })
}

/// Writes `panels` in a grid of `cols` columns (rows as needed) to one PNG.
pub fn save_multi_png(
    panels: &[LinePlot],
    cols: usize,
    path: impl AsRef<Path>,
    width: u32,
    height: u32,
) -> Result<(), PlotError> {
    let path = path.as_ref();
    check_png_path(path)?;
    let rgb = render_multi_rgb(panels, cols, width, height).map_err(|e| relabel(e, path))?;
    write_png(path, width, height, &rgb)
}

/// Puts the real path into a drawing error raised on the in-memory buffer.
fn relabel(e: PlotError, path: &Path) -> PlotError {
    match e {
        PlotError::Draw { message, .. } => PlotError::Draw { path: path.to_path_buf(), message },
        other => other,
    }
}

// ---------------------------------------------------------------------------
// Segment plots
// ---------------------------------------------------------------------------

/// A segment from one point to another carrying a value: `(a, b, value)`.
pub type ValueSegment = ((f64, f64), (f64, f64), f64);

/// Line segments coloured by value (viridis) with a colour bar.
#[derive(Debug, Clone, PartialEq)]
pub struct SegmentPlot {
    /// Title above the plot; empty for none.
    pub title: String,
    /// x-axis caption.
    pub x_label: String,
    /// y-axis caption.
    pub y_label: String,
    /// The segments, drawn in order.
    pub segments: Vec<ValueSegment>,
    /// Caption of the colour bar.
    pub value_label: String,
    /// Fixed value range of the colour map, or `None` for the data range.
    pub value_range: Option<(f64, f64)>,
    /// Same scale on both axes (default `true`).
    pub equal_aspect: bool,
    /// Segment stroke width in pixels at the reference size (default 3).
    pub line_width: u32,
}

impl SegmentPlot {
    /// An empty segment plot with axis captions "x (m)" and "y (m)".
    pub fn new(title: impl Into<String>, value_label: impl Into<String>) -> Self {
        SegmentPlot {
            title: title.into(),
            x_label: "x (m)".into(),
            y_label: "y (m)".into(),
            segments: Vec::new(),
            value_label: value_label.into(),
            value_range: None,
            equal_aspect: true,
            line_width: 3,
        }
    }

    /// Sets the axis captions.
    pub fn axes(mut self, x_label: impl Into<String>, y_label: impl Into<String>) -> Self {
        self.x_label = x_label.into();
        self.y_label = y_label.into();
        self
    }

    /// Adds one segment.
    pub fn segment(mut self, a: (f64, f64), b: (f64, f64), value: f64) -> Self {
        self.segments.push((a, b, value));
        self
    }

    /// Adds several segments.
    pub fn segments(mut self, segments: impl IntoIterator<Item = ValueSegment>) -> Self {
        self.segments.extend(segments);
        self
    }

    /// Fixes the value range of the colour map (values outside are clamped).
    pub fn value_range(mut self, lo: f64, hi: f64) -> Self {
        self.value_range = Some((lo, hi));
        self
    }

    /// Chooses equal (`true`) or free axis scaling.
    pub fn equal_aspect(mut self, equal: bool) -> Self {
        self.equal_aspect = equal;
        self
    }

    /// Checks the data and returns the (x, y, value) ranges before aspect fitting.
    pub fn ranges(&self) -> Result<(AxisRange, AxisRange, AxisRange), PlotError> {
        if self.segments.is_empty() {
            return Err(PlotError::Empty(format!("segment plot \"{}\" has no segments", self.title)));
        }
        if let Some(k) =
            self.segments.iter().position(|&(a, b, v)| ![a.0, a.1, b.0, b.1, v].iter().all(|c| c.is_finite()))
        {
            return Err(PlotError::NonFinite(format!("segment {k} {:?} of plot \"{}\"", self.segments[k], self.title)));
        }
        let xs = || self.segments.iter().flat_map(|s| [s.0 .0, s.1 .0]);
        let ys = || self.segments.iter().flat_map(|s| [s.0 .1, s.1 .1]);
        let x = pad_range(xs());
        let y = pad_range(ys());
        if !(x.1 - x.0).is_finite() || !(y.1 - y.0).is_finite() {
            return Err(PlotError::NonFinite(format!("coordinate span overflows in plot \"{}\"", self.title)));
        }
        let v = match self.value_range {
            Some(r) => check_range(r, "value")?,
            None => {
                let (lo, hi) =
                    self.segments.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), s| (a.min(s.2), b.max(s.2)));
                if hi - lo <= f64::EPSILON * hi.abs().max(lo.abs()).max(f64::MIN_POSITIVE) {
                    let d = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
                    (lo - d, hi + d)
                } else {
                    (lo, hi)
                }
            }
        };
        if !(v.1 - v.0).is_finite() {
            return Err(PlotError::NonFinite(format!("value span overflows in plot \"{}\"", self.title)));
        }
        Ok((x, y, v))
    }

    /// Writes the plot as a PNG (the path must end in `.png`).
    pub fn save_png(&self, path: impl AsRef<Path>, width: u32, height: u32) -> Result<(), PlotError> {
        let path = path.as_ref();
        check_png_path(path)?;
        let rgb = self.render_rgb(width, height).map_err(|e| relabel(e, path))?;
        write_png(path, width, height, &rgb)
    }

    /// Renders the plot to an RGB buffer (`width * height * 3` bytes, row-major).
    pub fn render_rgb(&self, width: u32, height: u32) -> Result<Vec<u8>, PlotError> {
        if width < MIN_PANEL.0 + 60 || height < MIN_PANEL.1 {
            check_size(width, height)?;
            return Err(PlotError::InvalidInput(format!(
                "segment plot of {width}×{height} px is smaller than {}×{} px",
                MIN_PANEL.0 + 60,
                MIN_PANEL.1
            )));
        }
        self.ranges()?;
        render(width, height, |root| self.draw(root))
    }

    fn draw(&self, root: &DrawingArea<BitMapBackend<'_>, Shift>) -> DrawResult {
        let ((mut x0, mut x1), (mut y0, mut y1), (v0, v1)) = self.ranges().map_err(|e| e.to_string())?;
        let (w, h) = root.dim_in_pixel();
        let s = scale(w, h);
        let px = |v: f64| (v * s).round().max(1.0) as u32;

        let area = if self.title.is_empty() {
            root.clone()
        } else {
            root.titled(&self.title, (FONT, px(22.0))).map_err(de)?
        };
        let (aw, _) = area.dim_in_pixel();
        let bar_w = (px(110.0)).min(aw / 3);
        let (main, bar) = area.split_horizontally(aw - bar_w);

        let margin = px(12.0);
        let x_area = px(48.0);
        let y_area = px(70.0);
        let top = px(8.0) + margin;

        if self.equal_aspect {
            let (mw, mh) = main.dim_in_pixel();
            let pw = f64::from(mw.saturating_sub(2 * margin + y_area).max(1));
            let ph = f64::from(mh.saturating_sub(margin + top + x_area).max(1));
            let upp = ((x1 - x0) / pw).max((y1 - y0) / ph);
            let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
            (x0, x1) = (cx - 0.5 * upp * pw, cx + 0.5 * upp * pw);
            (y0, y1) = (cy - 0.5 * upp * ph, cy + 0.5 * upp * ph);
        }

        let mut chart = ChartBuilder::on(&main)
            .margin(margin)
            .margin_top(top)
            .x_label_area_size(x_area)
            .y_label_area_size(y_area)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(de)?;
        let (fx, fy) = (tick_formatter(x0, x1), tick_formatter(y0, y1));
        chart
            .configure_mesh()
            .x_desc(&self.x_label)
            .y_desc(&self.y_label)
            .x_label_formatter(&fx)
            .y_label_formatter(&fy)
            .label_style((FONT, px(14.0)))
            .axis_desc_style((FONT, px(16.0)))
            .bold_line_style(BLACK.mix(0.10))
            .light_line_style(BLACK.mix(0.0))
            .x_labels(7)
            .y_labels(7)
            .draw()
            .map_err(de)?;

        let lw = ((f64::from(self.line_width.max(1)) * s).round() as u32).max(1);
        let colour_of = |v: f64| {
            let (r, g, b) = viridis((v - v0) / (v1 - v0));
            RGBColor(r, g, b)
        };
        chart
            .draw_series(
                self.segments.iter().map(|&(a, b, v)| PathElement::new(vec![a, b], colour_of(v).stroke_width(lw))),
            )
            .map_err(de)?;

        draw_colour_bar(&bar, (v0, v1), &self.value_label, margin, top, x_area, s)
    }
}

/// Pads a coordinate range by 5 % (or by a fixed amount when degenerate).
fn pad_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    let span = hi - lo;
    if span <= f64::EPSILON * hi.abs().max(lo.abs()).max(f64::MIN_POSITIVE) {
        let d = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
        (lo - d, hi + d)
    } else {
        (lo - 0.05 * span, hi + 0.05 * span)
    }
}

fn draw_colour_bar(
    bar: &DrawingArea<BitMapBackend<'_>, Shift>,
    (v0, v1): (f64, f64),
    label: &str,
    margin: u32,
    top: u32,
    x_area: u32,
    s: f64,
) -> DrawResult {
    let px = |v: f64| (v * s).round().max(1.0) as u32;
    let (bw, _) = bar.dim_in_pixel();
    let strip = px(18.0).min(bw / 4).max(1);
    let desc_w = px(30.0).min(bw / 4);
    let right = bw.saturating_sub(strip + px(4.0) + desc_w);
    let mut chart: ChartContext<'_, BitMapBackend<'_>, Cartesian2d<RangedCoordf64, RangedCoordf64>> =
        ChartBuilder::on(bar)
            .margin_top(top)
            .margin_bottom(margin)
            .margin_left(px(4.0))
            .margin_right(desc_w)
            .x_label_area_size(x_area)
            .right_y_label_area_size(right)
            .build_cartesian_2d(0.0..1.0, v0..v1)
            .map_err(de)?;
    let fv = tick_formatter(v0, v1);
    chart
        .configure_mesh()
        .disable_x_mesh()
        .disable_y_mesh()
        .disable_x_axis()
        .x_labels(0)
        .y_labels(7)
        .y_label_formatter(&fv)
        .label_style((FONT, px(14.0)))
        .draw()
        .map_err(de)?;
    // The caption is drawn by hand: plotters puts a right-hand axis caption
    // on the very edge of the area, half clipped.
    if !label.is_empty() {
        let (_, y_mid) = chart.plotting_area().map_coordinate(&(0.5, 0.5 * (v0 + v1)));
        let (_, by) = bar.get_base_pixel();
        let style = TextStyle::from((FONT, px(16.0)).into_font())
            .color(&BLACK)
            .transform(FontTransform::Rotate270)
            .pos(Pos::new(HPos::Center, VPos::Center));
        let x = bw as i32 - (desc_w / 2) as i32;
        bar.draw(&Text::new(label.to_string(), (x, y_mid - by), style)).map_err(de)?;
    }
    const STEPS: usize = 256;
    chart
        .draw_series((0..STEPS).map(|i| {
            let a = v0 + (v1 - v0) * i as f64 / STEPS as f64;
            let b = v0 + (v1 - v0) * (i + 1) as f64 / STEPS as f64;
            let (r, g, bl) = viridis((i as f64 + 0.5) / STEPS as f64);
            Rectangle::new([(0.0, a), (1.0, b)], RGBColor(r, g, bl).filled())
        }))
        .map_err(de)?;
    chart.plotting_area().draw(&Rectangle::new([(0.0, v0), (1.0, v1)], BLACK.stroke_width(1))).map_err(de)?;
    Ok(())
}
