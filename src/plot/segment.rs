//! Segment plots: line segments coloured by a value, with a colour bar.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::axes::{check_range, extent, pad_range, widen_flat, AxisRange, Mesh};
use super::canvas::{check_size, relabel, render, save_figure, Figure, MIN_PANEL};
use super::colour_bar::draw_colour_bar;
use super::error::{de, DrawResult};
use super::style::{scale, viridis, FONT};
use super::PlotError;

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
                let (lo, hi) = extent(self.segments.iter().map(|s| s.2));
                widen_flat(lo, hi).unwrap_or((lo, hi))
            }
        };
        if !(v.1 - v.0).is_finite() {
            return Err(PlotError::NonFinite(format!("value span overflows in plot \"{}\"", self.title)));
        }
        Ok((x, y, v))
    }

    /// Writes the plot as a PNG (the path must end in `.png`), and the same figure as SVG
    /// beside it (the name ending in `.svg`).
    pub fn save_png(&self, path: impl AsRef<Path>, width: u32, height: u32) -> Result<(), PlotError> {
        let path = path.as_ref();
        self.check(width, height).map_err(|e| relabel(e, path))?;
        save_figure(path, width, height, self)
    }

    /// Renders the plot to an RGB buffer (`width * height * 3` bytes, row-major).
    pub fn render_rgb(&self, width: u32, height: u32) -> Result<Vec<u8>, PlotError> {
        self.check(width, height)?;
        render(width, height, self)
    }

    /// Checks the image size and the ranges before anything is drawn.
    fn check(&self, width: u32, height: u32) -> Result<(), PlotError> {
        if width < MIN_PANEL.0 + 60 || height < MIN_PANEL.1 {
            check_size(width, height)?;
            return Err(PlotError::InvalidInput(format!(
                "segment plot of {width}×{height} px is smaller than {}×{} px",
                MIN_PANEL.0 + 60,
                MIN_PANEL.1
            )));
        }
        self.ranges().map(|_| ())
    }
}

impl Figure for SegmentPlot {
    fn draw_on<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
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
        let mesh = Mesh { x_label: &self.x_label, y_label: &self.y_label, grid: (0.10, 0.0), ticks: 7 };
        mesh.draw(&mut chart, ((x0, x1), (y0, y1)), s)?;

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
